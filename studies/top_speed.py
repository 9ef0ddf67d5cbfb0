"""The highest top design speed of a design family, by synth's critical-parameter search.

A top design speed U_top asks one symmetric passive compensator to hold at the design speeds
U_i below U_top and at U_top itself (studies.frontier.top_design_speeds). The highest one is
found by :func:`synth.max_stabilized_parameter` on the wind-speed family U -> plant:
bisection on U_top with phase 1 (synth.stabilize: does a stabilising positive-real
compensator of the order exist?), then the convex-concave loop's design at the highest
success, verified like every design. The range of U_top ends at the statics' bound when the
caller knows one (the static divergence of the deck with the largest admissible springs: no
passive network is stable above it, so phase 1 is not run there), and the first range
searched is the ``window`` below that end; only if phase 1 finds no stabilising compensator
at the window's lower end is the rest of the range, down to ``lower``, searched too (on the
bridge families here the window holds the answer, so a search is a few trials, not a
bisection of the whole range).

The answer says what limits it (studies.records.TopSpeedLimit.limited_by): the statics (the
first failure at or above the static divergence: a proof, to the resolution), phase 1 (no
stabilising compensator found at the first failure, below the statics' bound: evidence, not
proof; the text quotes its best margin), the range's upper end, or a failure of the tool.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass

from models import BridgeSection, ControlledSection, Mounting, linearize, plant_coefficients
from synth import (CriticalParameterResult, InvalidInputError, PassiveDesign, SynthError,
                   max_stabilized_parameter)

from .designs import first_instability
from .records import TopSpeedLimit, TopSpeedTrial

__all__ = ["TopSpeedProblem", "TopSpeedOutcome", "bridge_plants", "free_flap_limit",
           "search_top_speed"]

logger = logging.getLogger(__name__)

#: The range of U_top ends this fraction of the resolution below the static divergence: at
#: the divergence itself the loop has a pole at s = 0 whatever the network (so no design),
#: and phase 1's verdict there is a matter of rounding; just below it, the answer is limited
#: by the statics to the resolution.
STATIC_GAP = 1e-2


@dataclass(frozen=True)
class TopSpeedProblem:
    """The knobs of one search (picklable, so that searches can run in worker processes).

    order : compensator order per channel (with springs it counts the pole at s = 0).
    springs, max_spring : synth's springs to ground and their bound [N/m per metre of span].
    points : the design speeds U_i [m/s], strictly increasing: those below U_top plus U_top
        are the plant set of a U_top.
    lower, upper : the range of U_top [m/s]; the search lowers upper to static_divergence.
    window : the first range searched is [upper - window, upper] [m/s].
    resolution : the bisection's final bracket [m/s].
    static_divergence : the statics' bound [m/s] (inf: none known).
    gamma_rtol, max_iter : the loop's stopping rule at the answer.
    shape_starts, random_starts, seed : phase 1's starts and seed (synth.stabilize).
    upper_first : try the range's upper end right after its lower end (True), or bisect first
        and try it only if the bisection reaches it (False: where the upper end usually
        fails, as just below a static limit; synth.max_stabilized_parameter).
    """

    order: int
    springs: bool
    max_spring: float | None
    points: tuple[float, ...]
    lower: float
    upper: float
    window: float
    resolution: float
    static_divergence: float
    gamma_rtol: float
    max_iter: int
    shape_starts: int
    random_starts: int
    seed: int = 0
    upper_first: bool = True


@dataclass(frozen=True)
class TopSpeedOutcome:
    """The search's record and its verified design (None without one)."""

    record: TopSpeedLimit
    design: PassiveDesign | None


def _trials(points: tuple[float, ...], result: CriticalParameterResult) -> list[TopSpeedTrial]:
    """The record of each phase-1 trial; its failing plants named by their speeds."""
    out = []
    for trial in result.trials:
        below = [p for p in points if p < trial.top]
        out.append(TopSpeedTrial(
            top_speed=float(trial.top), stabilizes=bool(trial.stabilizes),
            margin=float(trial.margin) if math.isfinite(trial.margin) else None,
            failing_speeds=tuple(float(below[i]) if i < len(below) else float(trial.top)
                                 for i in trial.failing),
            wall_time=float(trial.time)))
    return out


def _limit(search: TopSpeedProblem, upper: float, result: CriticalParameterResult | None,
           error: str) -> tuple[str, str]:
    """(limited_by, limit): what stops the search's answer (module docstring)."""
    if result is None:
        return "tool_failure", f"failure of the tool (nothing known about a design): {error}"
    statics = (f"static divergence at {search.static_divergence:.4g} m/s (statics: no passive "
               "network with the admissible springs is stable above it)")
    if result.first_failure is None:
        if upper < search.upper:
            return "static_divergence", (f"{statics}; phase 1 stabilised every design speed "
                                         f"up to {upper:.4g} m/s, just below it")
        return "upper_end", f"the upper end of the range, {upper:.4g} m/s, was reached"
    if result.first_failure >= upper and upper < search.upper:
        return "static_divergence", (f"{statics}; phase 1 stabilised up to {result.top:.4g} "
                                     f"m/s and found no stabilising compensator at "
                                     f"{result.first_failure:.4g} m/s, just below it"
                                     if result.top is not None else
                                     f"{statics}; phase 1 found no stabilising compensator "
                                     f"at the lower end, {result.first_failure:.4g} m/s")
    return "phase1", result.limit


def free_flap_limit(section: BridgeSection, pinion_radius: float, mounting: Mounting,
                    upper: float) -> float:
    """The first speed [m/s] at which the section with free flaps (no network: Y = 0, a
    positive-real network with no elements) is unstable, quartic C, by the crossing test
    (studies.designs.first_instability on models.plant_coefficients); ``upper`` if none is
    below it. Every top design speed below it has a design (Y = 0 itself), so a search for
    the highest one need not look lower."""
    point = first_instability(plant_coefficients(ControlledSection(section,
                                                                    pinion_radius=pinion_radius,
                                                                    mounting=mounting)).A,
                               upper=upper)
    return float(upper) if point is None else float(point.speed)


def bridge_plants(section: BridgeSection, pinion_radius: float, mounting: Mounting):
    """The wind-speed family U [m/s] -> models.linearize plant (quartic C) of a deck with its
    flaps and inertia convention (studies.designs.design_section), pinion radius r [m] and
    mounting (studies.designs.design_mounting)."""
    def plant_of(speed: float):
        return linearize(ControlledSection(section, pinion_radius=pinion_radius, mounting=mounting),
                         float(speed))
    return plant_of


def search_top_speed(plant_of, search: TopSpeedProblem) -> TopSpeedOutcome:
    """The highest U_top with a certified design of ``search``'s kind.

    Parameters
    ----------
    plant_of : callable U -> control.StateSpace
        The family (e.g. :func:`bridge_plants`), U in m/s.
    search : TopSpeedProblem
        The design speeds, the range and the stopping rules.

    Returns
    -------
    TopSpeedOutcome
        The record (limited_by says what limits it) and the design at its top speed.

    Raises
    ------
    synth.InvalidInputError
        Bad arguments (a bug of the caller, not a failure of the tool).
    """
    start = time.perf_counter()
    static_end = search.static_divergence - STATIC_GAP * search.resolution
    upper = min(float(search.upper), float(static_end))
    lower = min(float(search.lower), upper)
    first_lower = max(lower, upper - float(search.window))

    def critical(low: float, high: float) -> CriticalParameterResult:
        return max_stabilized_parameter(
            plant_of, search.points, order=search.order, resolution=search.resolution,
            lower=low, upper=high, springs=search.springs,
            max_spring=search.max_spring if search.springs else None, seed=search.seed,
            shape_starts=search.shape_starts, random_starts=search.random_starts,
            gamma_rtol=search.gamma_rtol, max_iter=search.max_iter,
            upper_first=search.upper_first)

    trials: list[TopSpeedTrial] = []
    result, error = None, ""
    try:
        result = critical(first_lower, upper)
        trials += _trials(search.points, result)
        if result.top is None and first_lower > lower:
            result = critical(lower, first_lower)
            trials += _trials(search.points, result)
    except InvalidInputError:
        raise
    except SynthError as exc:
        error = f"{type(exc).__name__}: {exc}"
        logger.debug("top-speed search: the tool failed: %s", error)
    limited_by, limit = _limit(search, upper, result, error)
    if result is not None and result.refused and limited_by != "phase1":  # phase 1's says it
        limit += (f"; the verification refused the designs at {len(result.refused)} higher "
                  f"U_top, so the answer steps back to {result.top:.4g} m/s")
    design = None if result is None else result.design
    record = TopSpeedLimit(
        top_speed=None if design is None else float(result.top),
        first_failure=(None if result is None or result.first_failure is None
                       else float(result.first_failure)),
        lower=lower, upper=upper, resolution=float(search.resolution),
        static_divergence=float(search.static_divergence), limited_by=limited_by,
        limit=limit, design_method="" if design is None else design.method,
        loop_error="" if result is None else result.loop_error, trials=tuple(trials),
        wall_time=time.perf_counter() - start,
        refused=() if result is None else tuple(result.refused))
    logger.info("top-speed search: U_top %s (%s), %d phase-1 trials, %.1f s",
                record.top_speed, limited_by, len(trials), record.wall_time)
    return TopSpeedOutcome(record=record, design=design)
