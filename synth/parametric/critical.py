"""The largest top parameter a certified positive-real compensator reaches (e.g. a top wind
speed), found by bisection with phase 1, then the design there by the loop.

For a family p -> plant (e.g. the wind speed U -> the linear plant) and design points
p_1 < p_2 < ..., a top parameter p_top asks one compensator to stabilise the plants at every
design point below p_top and at p_top itself (the studies' U_i = 4, 9, ... below U_top, plus
U_top). :func:`max_stabilized_parameter` finds the largest such p_top in [lower, upper] to a
resolution:

1. phase 1 (:func:`synth.start.stabilize.stabilize`) at ``lower`` and at ``upper``: if ``upper`` is
   reached, that is the answer; if ``lower`` is not, there is none;
2. bisection on p_top between the highest success and the lowest failure, each phase 1 run
   warm-started from the compensators of both ends (the last success first), and stopped
   as soon as its margin reaches STOP_DECAY of the plants' frequency unit;
3. at the highest success, phase 1 maximises the decay rate fully (warm-started from that
   success), and the convex-concave loop (:func:`synth.loop.convex_concave.synthesize`)
   minimises the index from it; the design is verified like every design. (Near the limit
   the sensitivity is large, ~1e3 on a bridge, and the loop's convex step may fail; phase
   1's compensator is then verified and returned as the design, with the loop's error.)
4. if the verification refuses that design (its norm is not known to one digit at that
   conditioning, or the two exact norm methods disagree beyond what the conditioning
   allows: :func:`synth.certify.design.verify_design`), the search steps back to the next
   highest success and designs there, and so on: the answer is the highest p_top whose
   design passes verification, and the tops refused on the way are recorded with the reason.
   A stable loop whose norm cannot be certified is no design: its index is a number that
   rounding decides, and a loop that close to the axis is one model error from unstable.
   No cap on the index itself is imposed: the search answers how far a certified design
   reaches, and the index (with the accuracy it is known to, ``PassiveDesign.norm_rtols``)
   says how good it is there.

A bisection is only as good as the monotonicity of its test: a phase-1 failure is a failure
to find, not a proof. The record of every trial is returned, and the result states what
limits p_top: phase 1's best margin at the lowest failure, and the plants there that no
compensator without springs can stabilise (:func:`synth.start.stabilize.static_obstructions`, a
proof).
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import control

from synth.loop.convex_concave import GAMMA_RTOL, MAX_ITER, synthesize
from synth.certify.design import MIN_DECAY, PassiveDesign, problem_scaling, verify_design
from synth.exceptions import InvalidInputError, SolverFailedError, SynthError
from synth.serialization import finite_or_none
from synth.start.stabilize import RANDOM_STARTS, SHAPE_STARTS, StabilizationResult, stabilize
from synth.validation import (check_bool, check_integer, check_nonnegative, check_positive,
                              check_statespace)

__all__ = ["CriticalTrial", "CriticalParameterResult", "max_stabilized_parameter"]

logger = logging.getLogger(__name__)

#: A bisection trial stops once phase 1's margin reaches this many units of the plants'
#: frequency (synth.certify.design.Scaling.omega0, so 1e-3 omega0 in 1/s) above min_decay: enough
#: to decide "a stabilising compensator exists" well clear of rounding, at a fraction of a
#: full maximisation's cost.
STOP_DECAY = 1e-3
#: A design point within this (relative to max(1, |p_top|)) of p_top is p_top itself.
SAME_POINT_RTOL = 1e-9
#: The statuses of synth.certify.design.verify_design's refusals of a stabilising passive
#: compensator (its norms): the search steps back from a top whose design they refuse.
REFUSED_STATUSES = ("norm_mismatch", "ill_conditioned")


@dataclass(frozen=True)
class CriticalTrial:
    """One phase-1 run of the search.

    Attributes
    ----------
    top : float
        The p_top tried.
    stabilizes : bool
        Phase 1 found a compensator stabilising every plant of that p_top.
    margin : float
        Its best margin (1/s): -max_i spectral abscissa.
    failing : tuple of int
        Design points (indices into the trial's parameters) it left unstable.
    time : float
        Wall time of the trial (s).
    """

    top: float
    stabilizes: bool
    margin: float
    failing: tuple[int, ...]
    time: float

    def to_json_dict(self) -> dict:
        """Plain-JSON form (a non-finite margin is null)."""
        return {"top": self.top, "stabilizes": self.stabilizes,
                "margin": finite_or_none(self.margin), "failing": list(self.failing),
                "time": self.time}


@dataclass(frozen=True)
class CriticalParameterResult:
    """The largest p_top found, its design and what limits it.

    Attributes
    ----------
    top : float or None
        The largest p_top with a certified stabilising compensator (None if not even
        ``lower`` has one).
    parameters : tuple of float
        The plants' parameters at ``top``: the design points below it, then ``top``.
    stabilization : StabilizationResult or None
        Phase 1's full maximisation at ``top`` (the loop's start).
    design : PassiveDesign or None
        The loop's verified design at ``top``; if the loop failed (``loop_error`` says why),
        phase 1's compensator verified as it is (method "phase1"); None if there is no
        ``top`` or the loop was not asked for.
    limit : str
        What limits ``top``: the upper end reached, or "phase 1 found no stabilising
        compensator above X (best margin ...)", with a static obstruction when one is proved.
    first_failure : float or None
        The lowest p_top tried without a stabilising compensator (X); None if ``upper``
        was reached.
    failure : StabilizationResult or None
        Phase 1's answer at ``first_failure``.
    trials : tuple of CriticalTrial
        Every phase-1 trial of the search, in the order run.
    resolution : float
        The bisection's resolution (units of p): first_failure - top <= resolution.
    loop_error : str
        The loop's error message if it failed ("" otherwise).
    time : float
        Wall time (s).
    refused : tuple of str
        The higher successes whose designs the verification refused, each "p_top: reason"
        (the search stepped back from them, module docstring); empty if none. With any,
        first_failure - top may exceed the resolution.
    """

    top: float | None
    parameters: tuple[float, ...]
    stabilization: StabilizationResult | None
    design: PassiveDesign | None
    limit: str
    first_failure: float | None
    failure: StabilizationResult | None
    trials: tuple[CriticalTrial, ...]
    resolution: float
    loop_error: str
    time: float
    refused: tuple[str, ...] = ()

    def to_json_dict(self) -> dict:
        """Strict-JSON form of the whole record (designs and phase-1 answers included)."""
        return {
            "top": self.top, "parameters": list(self.parameters),
            "stabilization": None if self.stabilization is None
            else self.stabilization.to_json_dict(),
            "design": None if self.design is None else self.design.to_json_dict(),
            "limit": self.limit, "first_failure": self.first_failure,
            "failure": None if self.failure is None else self.failure.to_json_dict(),
            "trials": [t.to_json_dict() for t in self.trials], "resolution": self.resolution,
            "loop_error": self.loop_error, "time": self.time, "refused": list(self.refused),
        }


def _check_points(design_points) -> tuple[float, ...]:
    try:
        points = tuple(float(p) for p in design_points)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"design_points: expected a sequence of numbers, found "
                                f"{design_points!r}") from exc
    if not points or not all(math.isfinite(p) for p in points):
        raise InvalidInputError(f"design_points: expected a non-empty sequence of finite "
                                f"numbers, found {list(points)}")
    if any(b <= a for a, b in zip(points[:-1], points[1:])):
        raise InvalidInputError(f"design_points: expected strictly increasing values, found "
                                f"{list(points)}")
    return points


def max_stabilized_parameter(
    plant_of: Callable[[float], control.StateSpace],
    design_points: Sequence[float],
    *,
    order: int,
    resolution: float,
    lower: float | None = None,
    upper: float | None = None,
    symmetric: bool = True,
    springs: bool = False,
    max_spring: float | None = None,
    min_decay: float = MIN_DECAY,
    seed: int = 0,
    shape_starts: int = SHAPE_STARTS,
    random_starts: int = RANDOM_STARTS,
    gamma_rtol: float = GAMMA_RTOL,
    max_iter: int = MAX_ITER,
    run_loop: bool = True,
    upper_first: bool = True,
) -> CriticalParameterResult:
    """The largest p_top for which one certified PR compensator stabilises every design point
    below p_top and p_top itself; then the loop's design there.

    Parameters
    ----------
    plant_of : callable p -> control.StateSpace
        The family (e.g. wind speed [m/s] -> plant), m x m, continuous time.
    design_points : sequence of float
        Strictly increasing parameters the design must hold at (e.g. the design speeds).
    order : int
        Order of every channel (counting the spring's pole with ``springs``).
    resolution : float
        > 0: the bisection stops when the lowest failure is within this of the highest
        success (units of p).
    lower, upper : float, optional
        The range of p_top searched; default the first and last design points.
    symmetric, springs, max_spring, min_decay, shape_starts, random_starts
        As in :func:`synth.start.stabilize.stabilize`.
    seed : int
        Seed of every phase-1 run (trial k uses seed + k), so the search is reproducible.
    gamma_rtol, max_iter
        Of the loop (:func:`synth.loop.convex_concave.synthesize`).
    run_loop : bool
        Run the loop at the answer (default); False returns phase 1's answer only.
    upper_first : bool
        Try the upper end right after the lower one (default: two trials settle a family
        stabilisable up to it). False bisects from the lower end with the upper end
        presumed to fail and tries it only if the bisection comes within ``resolution`` of
        it: the same answer, without a trial at the upper end where it fails (near a static
        limit phase 1 spends its every start there, the search's dearest trial).

    Returns
    -------
    CriticalParameterResult

    Raises
    ------
    InvalidInputError
        Bad arguments (named), or a plant_of that does not return a StateSpace.
    """
    start = time.perf_counter()
    if not callable(plant_of):
        raise InvalidInputError(f"plant_of: expected a callable p -> control.StateSpace, "
                                f"found {type(plant_of).__name__}")
    points = _check_points(design_points)
    order = check_integer(order, "order", minimum=1)
    resolution = check_positive(resolution, "resolution")
    seed = check_integer(seed, "seed", minimum=0)
    min_decay = check_nonnegative(min_decay, "min_decay", unit="1/s")
    check_bool(run_loop, "run_loop")
    check_bool(upper_first, "upper_first")
    lower = points[0] if lower is None else lower
    upper = points[-1] if upper is None else upper
    try:
        lower, upper = float(lower), float(upper)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"lower, upper: expected numbers, found ({lower!r}, "
                                f"{upper!r})") from exc
    if not (math.isfinite(lower) and math.isfinite(upper) and lower <= upper):
        raise InvalidInputError(f"lower, upper: expected finite lower <= upper, found "
                                f"({lower}, {upper})")
    cache: dict[float, control.StateSpace] = {}

    def plant(p: float) -> control.StateSpace:
        if p not in cache:
            cache[p] = check_statespace(plant_of(p), f"plant_of({p:g})")
        return cache[p]

    def parameters(top: float) -> tuple[float, ...]:
        # a design point equal to top up to rounding is top itself
        return tuple(p for p in points if p < top - SAME_POINT_RTOL * max(1.0, abs(top))) + (top,)

    options = dict(order=order, symmetric=symmetric, springs=springs, max_spring=max_spring,
                   min_decay=min_decay, shape_starts=shape_starts, random_starts=random_starts)
    # the stopping decay of a trial, in 1/s: STOP_DECAY of the frequency unit of the widest
    # family (the scaling is a matter of units, so one family's is as good as another's)
    stop = min_decay + STOP_DECAY * problem_scaling([plant(p) for p in parameters(upper)]).omega0
    trials: list[CriticalTrial] = []
    results: dict[float, StabilizationResult] = {}

    def trial(top: float, warm: list[StabilizationResult]) -> StabilizationResult:
        began = time.perf_counter()
        plants = [plant(p) for p in parameters(top)]
        result = stabilize(plants, initial=[r.compensator for r in warm], seed=seed + len(trials),
                           stop_margin=stop, **options)
        trials.append(CriticalTrial(top=top, stabilizes=result.stabilizes, margin=result.margin,
                                    failing=result.failing, time=time.perf_counter() - began))
        results[top] = result
        logger.debug("critical search: p_top %.6g: %s", top, result.summary())
        return result

    low = trial(lower, [])
    if not low.stabilizes:
        return CriticalParameterResult(
            top=None, parameters=parameters(lower), stabilization=None, design=None,
            limit=f"phase 1 found no stabilising compensator at the lower end {lower:g}: "
                  f"{low.summary()}", first_failure=lower, failure=low, trials=tuple(trials),
            resolution=resolution, loop_error="", time=time.perf_counter() - start)
    lo, hi = lower, None

    def try_upper() -> None:
        nonlocal lo, hi
        if trial(upper, [results[lo]]).stabilizes:
            lo, hi = upper, None
        else:
            hi = upper

    if upper > lower:
        if upper_first:
            try_upper()
        else:
            hi = upper                      # presumed to fail until tried
    while hi is not None and hi - lo > resolution:
        mid = (lo + hi) / 2
        result = trial(mid, [results[lo]] + ([results[hi]] if hi in results else []))
        if result.stabilizes:
            lo = mid
        else:
            hi = mid
    if hi is not None and hi not in results:  # the bisection reached the untried upper end
        try_upper()
    if hi is None:
        limit = f"phase 1 stabilised every design point up to the upper end {upper:g}"
    else:
        failure = results[hi]
        limit = (f"phase 1 found no stabilising compensator above {hi:g} ({failure.margin_name} "
                 f"{failure.margin:.4g} 1/s at {hi:g}, plants at "
                 f"{[parameters(hi)[i] for i in failure.failing]} left unstable)")
        if failure.obstructed:
            limit += (f"; no compensator without springs can stabilise the plants at "
                      f"{[parameters(hi)[i] for i in failure.obstructed]} (P(0) = 0 and "
                      "det(-A) < 0: a static divergence)")

    def design_at(top: float) -> tuple[StabilizationResult, PassiveDesign | None, str]:
        """Phase 1's full run at ``top``, then the loop's verified design (or phase 1's)."""
        plants = [plant(p) for p in parameters(top)]
        best = stabilize(plants, initial=[results[top].compensator], seed=seed + len(trials),
                         **options)
        if not best.stabilizes:           # the full run cannot lose what its warm start had
            best = results[top]
        if not run_loop:
            return best, None, ""
        try:
            return best, synthesize(plants, order=order, symmetric=symmetric,
                                    initial=best.compensator, springs=springs,
                                    max_spring=max_spring, min_decay=min_decay,
                                    gamma_rtol=gamma_rtol, max_iter=max_iter), ""
        except SynthError as error:
            # near the limit the sensitivity is large and the loop's convex step can fail
            # (Clarabel); phase 1's compensator, verified as it is, is then the design
            loop_error = f"{type(error).__name__}: {error}"
            logger.debug("critical search: the loop failed at p_top %.6g (%s); returning "
                         "phase 1's compensator, verified", top, loop_error)
            return best, verify_design(plants, best.compensator, gamma_history=(),
                                       solver_statuses=(), iteration_times=(), iterations=0,
                                       converged=False, method="phase1", min_decay=min_decay,
                                       start="phase1"), loop_error

    refused: list[str] = []
    successes = sorted((t for t, r in results.items() if r.stabilizes), reverse=True)
    for k, top in enumerate(successes):
        try:
            best, design, loop_error = design_at(top)
            break
        except SolverFailedError as error:
            if error.status not in REFUSED_STATUSES or k == len(successes) - 1:
                raise
            refused.append(f"{top:g}: {error}")
            logger.debug("critical search: the verification refused the design at p_top %.6g "
                         "(%s); stepping back to %.6g", top, error, successes[k + 1])
    if refused:
        limit += (f"; the verification refused the designs at {len(refused)} higher top(s) "
                  f"({'; '.join(refused)}), so the answer steps back to {top:g}")
    return CriticalParameterResult(
        top=top, parameters=parameters(top), stabilization=best, design=design, limit=limit,
        first_failure=hi, failure=None if hi is None else results[hi], trials=tuple(trials),
        resolution=resolution, loop_error=loop_error, time=time.perf_counter() - start,
        refused=tuple(refused))
