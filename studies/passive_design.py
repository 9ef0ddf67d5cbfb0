"""Our symmetric passive designs with the geometry searched: the engine of first_order/second_order.

For each bound on the pinion radius r, `synth.search_geometry` runs the convex-concave loop
(`synth.synthesize`) on a grid of (flap chord, r <= bound), both flaps with the same chord,
under the paper's constraints: closed loop stable at every U_i, Y positive real (certified),
chord in (0, 2] m. `synth.refine_geometry` then refines each bound's best grid point in
chord and r to 1 mm (or shows the optimum on a bound: r on its bound, the chord on its lower
limit, where the open-loop divergence speed reaches max U_i, since no network with finite
Y(0) can move divergence); the refinements of the bounds run in parallel. The refined design
per bound is evaluated like the paper's (studies.designs):
index by exact norms, closed-loop critical speed, wind from the other side, exact C(k). At the
headline geometry the study also designs independent compensators (Y_l != Y_t) and repeats the
design under the other conventions of errata E3/E4.

With a speed margin M (``--speed-margin M``, Config.speed_margin; 0 by default, as in the
paper) every design must also be stable up to U_m = (1 + M) max U_i: the plant at U_m joins
every synthesis's plant set (grid, refinement, variants with springs), while the index that
is reported stays the one over the U_i; each design's closed-loop critical speed is then
checked against U_m (a warning in its entry when it falls short). Without springs the chord
alone sets divergence, so a margin whose U_m no chord up to 2 m can reach is rejected before
any design (InfeasibleSpecificationError; on the paper's deck only margins below about
0.18 % are feasible): springs to ground raise divergence, and `python -m studies.frontier`
shows the margins they make possible.

Every solved grid point is written atomically to DIR/points (studies.common.PointStore), so an
interrupted run resumes from what it saved and ends with the same result.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import logging
import math
import numbers
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from joblib import Parallel, delayed
from scipy.optimize import brentq, minimize_scalar

from models import CriticalSpeedNotFoundError, divergence_speed
from synth import (NoDesignError, NotPositiveRealError, NotRealizableError, PassiveCompensator,
                   SynthError, realize_admittance, refine_geometry, search_geometry,
                   sensitivity_norms, sensitivity_response, synthesize)
from synth.loop.geometry import NO_DESIGN, TOOL_FAILURE, best_point
from synth.serialization import number_or
from synth.start.stabilize import RANDOM_STARTS, SHAPE_STARTS

from .common import PointStore, add_deck_argument, check_support_share
from .designs import (PAPER_DESIGN, PAPER_SPEEDS, Conventions, base_section,
                      closed_loop_flutter_speed, continuous_index, design_section,
                      design_speeds,
                      divergence_or_none, evaluate, lag_compensator, max_spring_for_share,
                      plant_family, quick_speeds, support_shares)
from .exceptions import InfeasibleSpecificationError, InvalidConfigError, NoDesignFoundError
from .records import (ELEMENT_UNITS, CertificateSummary, Curves, DesignEntry, DesignNetwork,
                      DesignStudyResult, DesignVariant, Diagnostics, DivergenceRow, Feasibility,
                      Geometry, GeometryTable, NotRealised, PerChannel, Realised, Refinement,
                      SpeedRefinement, SpringRow, SpringSummary, SupportShares, TableRow,
                      TopSpeedLimit, VariantFailure, VariantKey, local_optima_of)
from .tolerances import at_most, is_close
from .top_speed import (TopSpeedOutcome, TopSpeedProblem, bridge_plants, free_flap_limit,
                        search_top_speed)

logger = logging.getLogger(__name__)

__all__ = ["Config", "run", "make_plants", "quick_config", "seeds_from", "tool_failures",
           "network_record",
           "network_anchor", "network_designs", "network_drawings", "network_form",
           "plot_networks", "spring_variant", "speed_refined_key"]


@dataclass(frozen=True)
class Config:
    """Every knob of a design study.

    order : compensator order per channel (1: k (s + z)/(s + p), 2: biquadratic).
    flap_chords : grid of flap chords [m] (both flaps equal; the paper bounds them by 2 m).
        Chords whose open-loop divergence is below max U_i cannot give a design with a
        network of finite Y(0) (see `feasibility_chords`), so the grid starts above them;
        it includes the paper's 1.5579 m.
    feasibility_chords : chords [m] at which the static divergence evidence is tabulated.
    pinion_radii : grid of pinion radii r [m].
    radius_bounds : the bounds on r that are swept [m]; each gets its best design.
    headline_bound : the bound whose design is the study's headline (see README for why).
    speeds : U_i [m/s] of the index (11).
    speed_margin : M >= 0: every design must also be stable at U_m = (1 + M) max U_i
        (`margin_speed_of`; 0: none, as in the paper). With M > 0 the plant at U_m joins
        every synthesis's plant set (`design_speeds_of`: grid, refinement, variants with
        springs) and the store's name; the reported index stays the one over the U_i
        (studies.designs.evaluate), and a design whose closed-loop critical speed is below
        U_m says so in its ``warnings`` (`meets_speed_margin`). Without springs the chord
        alone sets divergence, so `run` rejects an M whose U_m is at or above the highest
        open-loop divergence speed over chords in (0, max_flap_chord]
        (`largest_divergence`), and grid chords that diverge at or below U_m are left out
        of the grid (the best chord if none is left).
    max_flap_chord : upper bound of the chord refinement [m] (the paper's 2 m).
    refine_xatol : resolution of the refinement in chord and r [m].
    grid_gamma_rtol, grid_max_iter : stopping rule of synth.synthesize on the grid, which only
        has to find the basin: the refinement continues from its best design.
    gamma_rtol, max_iter : stopping rule of the refinement and the variants.
    variants : also design independent compensators, the other conventions and the designs
        with springs to ground (`SPRING_VARIANTS`).
    max_support_share : the bound on the pitch support share of the designs with springs
        (studies.designs.support_shares; the issue's default 0.1).
    search_grid : search the grid of chords and radii; False: start the search only from
        the seeds given to `run` (the main job's second order, seeded with the first-order
        designs: in every full run so far each bound's best second-order start was its
        first-order design, the grid's solves never better).
    spring_search : search chord and r (r <= headline bound) for the designs with springs,
        as for the headline; False: design them at the headline geometry (the main job's
        reduced form).
    top_speed_resolution : the bisection's final bracket [m/s] of the top-speed search of a
        design with springs that meets not every U_i (`_top_speed_search`).
    exact : also evaluate with the exact C(k).
    n_jobs : parallel processes of the geometry search.
    device_spacing : the span L [m] between two devices. Y and every element value of the
        networks are per metre of span (the plant's inputs are forces per metre); a device
        every L m carries L times them (studies.reproduce.network_per_device). Only the
        reported per-device values depend on it.
    """

    order: int = 1
    deck_file: str | None = None
    flap_chords: tuple = (1.3, 1.5579, 1.8, 2.0)
    feasibility_chords: tuple = (0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0)
    pinion_radii: tuple = (0.25, 0.5, 1.0, 2.0, 5.0)
    radius_bounds: tuple = (0.5, 1.0, 2.0, 5.0)
    headline_bound: float = 1.0
    speeds: tuple = PAPER_SPEEDS
    speed_margin: float = 0.0
    max_flap_chord: float = 2.0
    refine_xatol: float = 1e-3
    grid_gamma_rtol: float = 1e-3
    grid_max_iter: int = 30
    gamma_rtol: float = 1e-4
    max_iter: int = 50
    variants: bool = True
    search_grid: bool = True
    max_support_share: float = 0.1
    spring_search: bool = True
    top_speed_resolution: float = 0.5
    exact: bool = True
    n_jobs: int = 2
    device_spacing: float = 1.0


def quick_config(order: int, speeds=PAPER_SPEEDS) -> Config:
    """A reduced study for CI and tests: one chord, two radii, four of the wind speeds."""
    return Config(order=order, flap_chords=(1.5579,), feasibility_chords=(1.0, 1.5579, 2.0),
                  pinion_radii=(0.5, 1.0),
                  radius_bounds=(0.5, 1.0), headline_bound=1.0,
                  speeds=quick_speeds(speeds), refine_xatol=2e-2, grid_gamma_rtol=1e-2,
                  grid_max_iter=10, gamma_rtol=1e-3, max_iter=20, variants=False, exact=False)


def make_plants(params: dict, *, deck_file, conventions: tuple, speeds: tuple,
                reverse_wind: bool = False) -> list:
    """Plant family of one grid point (module level, so joblib can pickle it)."""
    base = base_section(deck_file)
    section = design_section(base, params["flap_chord"], Conventions(*conventions))
    return plant_family(section, speeds, params["pinion_radius"], conventions[1],
                        reverse_wind=reverse_wind)


# --- The speed margin (Config.speed_margin) -------------------------------------------------

__all__ += ["margin_speed_of", "design_speeds_of", "largest_divergence", "meets_speed_margin"]

#: Chords scanned for the highest divergence speed without springs (`largest_divergence`):
#: divergence is smooth in the chord (on the paper's deck it rises monotonically, from 5 m/s
#: at 1 mm to 69.12 m/s at 2 m), so this many equal steps find the basin of the largest and
#: a bounded polish to DIVERGENCE_CHORD_XATOL does the rest, in about 0.2 s.
DIVERGENCE_SCAN = 200

#: Resolution [m] of that polish: the divergence speed changes by well under 1e-6 m/s over
#: it, far below any margin worth asking.
DIVERGENCE_CHORD_XATOL = 1e-6


def margin_speed_of(cfg: Config) -> float:
    """U_m = (1 + speed_margin) max U_i [m/s]: every design must be stable up to it (max U_i
    itself without a margin)."""
    return (1.0 + cfg.speed_margin) * max(cfg.speeds)


def design_speeds_of(cfg: Config) -> tuple:
    """The speeds of every synthesis's plant set [m/s]: the U_i, then U_m with a speed margin.

    Only the syntheses see U_m; the index that is reported stays the one over the U_i
    (studies.designs.evaluate with ``cfg.speeds``). Without a margin this is ``cfg.speeds``
    itself, so the plant sets and the store's name are those of a study without the option.
    """
    if cfg.speed_margin == 0:
        return cfg.speeds
    return tuple(cfg.speeds) + (margin_speed_of(cfg),)


def _free_divergence(base, chord: float, conventions: Conventions) -> float:
    """Open-loop divergence speed [m/s] with free flaps of ``chord`` [m] (quartic C; inf if
    the static stiffness never turns singular). A network with finite Y(0) leaves it there."""
    try:
        return divergence_speed(design_section(base, chord, conventions))
    except CriticalSpeedNotFoundError:
        return math.inf


def largest_divergence(cfg: Config, conventions: Conventions) -> tuple[float, float]:
    """(speed [m/s], chord [m]): the highest open-loop divergence speed of the deck with free
    flaps over chords in (0, cfg.max_flap_chord], and the chord that attains it.

    No design without springs is stable at or above it. A scan of DIVERGENCE_SCAN equal
    steps up to max_flap_chord (included), then a bounded scalar search (scipy
    minimize_scalar) between the best scanned chord's neighbours; the better of the two.
    """
    base = base_section(cfg.deck_file)
    chords = cfg.max_flap_chord * np.arange(1, DIVERGENCE_SCAN + 1) / DIVERGENCE_SCAN
    speeds = [_free_divergence(base, float(c), conventions) for c in chords]
    best = int(np.argmax(speeds))
    speed, chord = speeds[best], float(chords[best])
    if math.isinf(speed):
        return speed, chord
    polished = minimize_scalar(lambda c: -_free_divergence(base, c, conventions),
                               bounds=(chords[max(best - 1, 0)],
                                       chords[min(best + 1, DIVERGENCE_SCAN - 1)]),
                               method="bounded", options={"xatol": DIVERGENCE_CHORD_XATOL})
    if polished.success and -polished.fun > speed:
        speed, chord = float(-polished.fun), float(polished.x)
    return speed, chord


def _check_speeds(cfg: Config, conventions: Conventions) -> None:
    """Validate Config.speeds, speed_margin and max_support_share once, at `run`'s entry.

    The study's designs per bound on r have no springs: a network with a finite Y(0)
    exerts no static force, so it cannot move the static divergence of the deck with its
    free flaps, and none is stable at or above it. The top of the plant sets (max U_i, or
    U_m with a speed margin) must therefore lie below `largest_divergence`; the grid's
    chords are tried first (a few divergence speeds), the scan over every chord only when
    none of them diverges above the top.

    Raises
    ------
    InvalidConfigError
        Speeds that are not positive, finite and increasing; a margin that is not a finite
        number >= 0; a support share outside (0, 1] (studies.common.check_support_share).
    InfeasibleSpecificationError
        The top at or above `largest_divergence` (the message gives it, and the largest
        feasible margin when a margin was asked).
    """
    speeds = cfg.speeds
    if (not isinstance(speeds, (tuple, list)) or not speeds
            or not all(isinstance(u, numbers.Real) and not isinstance(u, bool)
                       and math.isfinite(u) and u > 0 for u in speeds)
            or any(b <= a for a, b in zip(speeds, speeds[1:]))):
        raise InvalidConfigError(f"speeds: expected increasing positive finite wind speeds "
                                 f"[m/s], got {speeds!r}")
    margin = cfg.speed_margin
    if (isinstance(margin, bool) or not isinstance(margin, numbers.Real)
            or not (math.isfinite(margin) and margin >= 0)):
        raise InvalidConfigError(f"speed_margin: expected a finite number >= 0, got {margin!r}")
    check_support_share(cfg.max_support_share, "max_support_share")
    top, target = max(cfg.speeds), margin_speed_of(cfg)
    base = base_section(cfg.deck_file)
    if any(_free_divergence(base, c, conventions) > target for c in cfg.flap_chords):
        return
    limit, chord = largest_divergence(cfg, conventions)
    if target < limit:
        return
    static = (f"no flap chord in (0, {cfg.max_flap_chord:g}] m lets the deck with free flaps "
              f"diverge above {limit:.4f} m/s (at chord {chord:.4g} m; {conventions.inertia} "
              f"flap inertia, quartic C), and a network with a finite Y(0), as every design "
              f"of this study's bounds on r is, exerts no static force and cannot move that "
              f"speed")
    springs = ("springs to ground raise divergence, by as much as the pitch support share "
               "allows (--max-support-share): this study designs them only as variants of "
               "its headline, and `python -m studies.frontier` gives the top design speed "
               "they reach")
    if margin == 0:
        raise InfeasibleSpecificationError(
            f"speeds: the top design speed {top:g} m/s is at or above the static divergence "
            f"speed of this deck: {static}; give design speeds below {limit:.4f} m/s "
            f"(--speeds); {springs}")
    raise InfeasibleSpecificationError(
        f"speed_margin: {margin:g} asks stability up to U_m = (1 + {margin:g}) x "
        f"{top:g} m/s = {target:.4f} m/s, but {static}, so the largest feasible margin is "
        f"below {limit / top - 1:.6f} ({100 * (limit / top - 1):.4f} %); {springs}")


def _grid_chords(cfg: Config, conventions: Conventions) -> tuple:
    """The grid's chords for the designs without springs: those of ``cfg.flap_chords`` whose
    open-loop divergence is above the top of the plant sets, max U_i or U_m with a speed
    margin (`margin_speed_of`): no design exists at the others, whose every solve would
    only fail (see `chord_lower_limit`); if none is, the chord of `largest_divergence`. A
    grid changed by a speed margin is logged at INFO (it follows from the margin asked,
    nothing to act on), one changed without a margin at DEBUG (the paper's grid chord 1.3 m
    diverges below the paper's 69 m/s); the result's geometry tables show the grid searched.
    """
    base, target = base_section(cfg.deck_file), margin_speed_of(cfg)
    kept = tuple(c for c in cfg.flap_chords if _free_divergence(base, c, conventions) > target)
    if kept != tuple(cfg.flap_chords):
        grid = kept or (largest_divergence(cfg, conventions)[1],)
        logger.log(logging.INFO if cfg.speed_margin > 0 else logging.DEBUG,
                   "speed margin %g: the grid chords %s m diverge at or below %.4f m/s and "
                   "cannot give a design without springs; the grid's chords are %s m",
                   cfg.speed_margin,
                   ", ".join(f"{c:g}" for c in cfg.flap_chords if c not in kept), target,
                   ", ".join(f"{c:.6g}" for c in grid))
        return grid
    return kept


def meets_speed_margin(entry: DesignEntry, speed: float) -> bool:
    """Whether a design is stable up to ``speed`` [m/s] (its U_m): its closed-loop critical
    speed (the evaluation's, quartic C) is at or above it, or it has none up to where the
    sweep ended (CriticalPoint.searched_up_to) and ``speed`` is not above that."""
    return _stable_up_to(entry.evaluation, speed)


def _stable_up_to(evaluation, speed: float) -> bool:
    critical = evaluation.critical
    if critical.speed is None:
        return speed <= critical.searched_up_to
    return critical.speed >= speed


def _critical_text(evaluation) -> str:
    """The closed-loop critical speed in words: "none up to X m/s" where the sweep found none."""
    critical = evaluation.critical
    if critical.speed is not None:
        return f"{critical.speed:.4f} m/s"
    return f"none up to {critical.searched_up_to:.4g} m/s"


def _margin_warning(cfg: Config, evaluation) -> tuple[str, ...]:
    """(the warning,) when a design's closed-loop critical speed is below its U_m (its
    study's `margin_speed_of`; a fall-back design with springs has fewer U_i), else ()."""
    target = margin_speed_of(cfg)
    if cfg.speed_margin == 0 or _stable_up_to(evaluation, target):
        return ()
    note = (f"speed margin {cfg.speed_margin:g} not met: closed-loop critical speed "
            f"{_critical_text(evaluation)}, below U_m = {target:.4f} m/s")
    logger.warning(note)
    return (note,)


#: The channels of a compensator K = diag(Y_l, Y_t), in its order: the leading- and the
#: trailing-edge flap's network.
CHANNELS = ("leading", "trailing")


def network_record(comp: PassiveCompensator) -> DesignNetwork:
    """The realised network of a design (a record's ``network``), values per metre of span.

    A symmetric design: the Realised record of its admittance (synth.networks.realize.
    realize_admittance). Independent channels: PerChannel, one record per channel in
    CHANNELS order, counts summed and largest values taken over the realised channels. A
    channel that cannot be realised is NotRealised with synth's reason.
    """
    def realise(num, den) -> Realised | NotRealised:
        try:
            return Realised.of(realize_admittance(num, den, units=ELEMENT_UNITS))
        except (NotRealizableError, NotPositiveRealError) as error:
            # the realisation tests positive realness again by its own computation (at the
            # certificate's tolerance, synth.compensator.PR_RTOL) and may refuse by rounding,
            # or find Y too badly conditioned: say so instead of drawing a network
            return NotRealised(reason=str(error))

    if comp.is_symmetric():
        return realise(comp.num[0], comp.den[0])
    return PerChannel.of([realise(n, d) for n, d in zip(comp.num, comp.den)])


def _design_entry(design, params, bound, cfg: Config, conventions: Conventions,
                  wall_time: float, **extra) -> DesignEntry:
    """One design, evaluated like the paper's (studies.designs.evaluate); ``extra`` sets the
    optional fields of DesignEntry (refinement, warnings, ...).

    Its ``index`` is the evaluation's, over the U_i (exact norms): the design's own when its
    plant set is the U_i (the same number), the paper's index when the set had more speeds
    (a speed margin's U_m, a speed-refined design's added speeds). With a speed margin a
    critical speed below U_m adds a warning (`_margin_warning`).
    """
    base = base_section(cfg.deck_file)
    section = design_section(base, params["flap_chord"], conventions)
    evaluation = evaluate(section, design.compensator, params["pinion_radius"],
                          conventions.coupling, speeds=cfg.speeds, exact=cfg.exact)
    extra["warnings"] = tuple(sorted(set(extra.get("warnings", ()))
                                     | set(_margin_warning(cfg, evaluation))))
    return DesignEntry(
        compensator=design.compensator,
        pinion_radius=float(params["pinion_radius"]), pinion_radius_bound=float(bound),
        flap_chord=float(params["flap_chord"]), conventions=conventions,
        evaluation=evaluation, certificate=CertificateSummary.of(design.certificates),
        gamma_history=tuple(map(float, design.gamma_history)),
        iterations=int(design.iterations), converged=bool(design.converged),
        diagnostics=Diagnostics.of(design),
        network=network_record(design.compensator),
        wall_time=float(wall_time), **extra)


#: Version of the saved design points (DIR/points): part of every store's name, so that
#: points written by an older version are solved again, not misread. Raise it whenever the
#: stored form or the meaning of its numbers changes. 2: strict JSON (null for non-finite
#: numbers), the convex step of synth.loop.step, the refinement stage. 3: PassiveDesign records
#: its norm fall-backs. 4: the positive-real screen of springs (synth.certify.positive_real), the
#: anchor in the store name. 5: each point records the kind of its failure, under keys of
#: canonical JSON (synth.loop.geometry.TASK_KEY_VERSION 2), so that no old point is counted as
#: reused either. 6: each certificate names the tests that decided it (method).
POINT_SCHEMA = 6


def _store_name(cfg: Config, conventions: Conventions, springs: bool = False) -> str:
    """Directory of one plant family's saved points: schema, deck, speeds and conventions.

    The search's own keys name stage, geometry, warm start and options but not the plants,
    so the family is in the directory name, after the schema version (POINT_SCHEMA). Other
    code changes are not: after changing the model, start in a fresh output directory.
    The speeds are those of the plant sets (`design_speeds_of`): U_m joins them with a
    speed margin, and without one the name is that of a study without the option.
    """
    family = json.dumps({"section": base_section(cfg.deck_file).to_json_dict(),
                         "speeds": list(design_speeds_of(cfg))}, sort_keys=True)
    digest = hashlib.sha256(family.encode()).hexdigest()[:12]
    return (f"v{POINT_SCHEMA}_order{cfg.order}_{conventions.inertia}_{conventions.coupling}_"
            f"{conventions.anchor}_{'springs' if springs else 'symmetric'}_{digest}")


def _plants_of(cfg: Config, conventions: Conventions):
    """The picklable plant-family map of a study (chord and r -> plants at the U_i, and at
    U_m with a speed margin: `design_speeds_of`)."""
    return functools.partial(make_plants, deck_file=cfg.deck_file,
                             conventions=dataclasses.astuple(conventions),
                             speeds=design_speeds_of(cfg))


def _store(cfg: Config, conventions: Conventions, store_dir: Path | None, springs: bool = False):
    return None if store_dir is None else PointStore(
        Path(store_dir) / _store_name(cfg, conventions, springs))


def _search(cfg: Config, conventions: Conventions, bound: float, store_dir: Path | None,
            progress, seeds=()):
    """The grid search with r <= bound (one search serves every smaller bound too)."""
    radii = tuple(r for r in cfg.pinion_radii if at_most(r, bound))
    grid = {"flap_chord": cfg.flap_chords, "pinion_radius": radii} if cfg.search_grid else None
    return search_geometry(_plants_of(cfg, conventions), grid,
                           order=cfg.order, symmetric=True, n_jobs=cfg.n_jobs,
                           gamma_rtol=cfg.grid_gamma_rtol, max_iter=cfg.grid_max_iter,
                           progress=progress, checkpoint=_store(cfg, conventions, store_dir),
                           seeds=seeds)


def _best_within(table, bound: float):
    """The best solved point of a search table with r <= bound.

    Raises
    ------
    NoDesignFoundError
        None of those points has a design, each by the loop's verdict.
    synth.exceptions.SynthError
        None has a design and some failed for numerical reasons (a failure of the tool).
    """
    within = [p for p in table if at_most(dict(p.params)["pinion_radius"], bound)]
    try:
        return best_point(within, f"the grid with pinion radius <= {bound} m")
    except NoDesignError as verdict:
        raise NoDesignFoundError(str(verdict)) from verdict


def chord_lower_limit(cfg: Config, conventions: Conventions, chord: float) -> float:
    """The smallest chord [m] below ``chord`` at which open-loop divergence exceeds max U_i
    (U_m with a speed margin: the top of `design_speeds_of`).

    Divergence is static and a network with finite Y(0) exerts no static force, so below
    this chord no design can be stable at the top design speed. Found by bisection (brentq,
    to 1e-6 m) in the interval of ``feasibility_chords`` where the divergence speed crosses
    max U_i below ``chord``; the smallest tabulated chord if it never does.
    """
    base, top = base_section(cfg.deck_file), max(design_speeds_of(cfg))

    def margin(c):
        return divergence_speed(design_section(base, c, conventions)) - top

    below = sorted(c for c in cfg.feasibility_chords if c < chord) + [chord]
    for lo, hi in zip(below[-2::-1], below[:0:-1]):
        if margin(lo) <= 0 < margin(hi):
            return float(brentq(margin, lo, hi, xtol=1e-6))
    return float(below[0])


def _spring_options(params: dict, *, deck_file, conventions: tuple, share: float) -> dict:
    """The loop's options at one geometry of a design with springs: max_spring from the
    pitch support share (module level, so joblib can pickle it)."""
    conventions = Conventions(*conventions)
    section = design_section(base_section(deck_file), params["flap_chord"], conventions)
    return {"springs": True, "max_spring": max_spring_for_share(
        section, share, params["pinion_radius"], conventions.coupling)}


def _spring_options_of(cfg: Config, conventions: Conventions):
    return functools.partial(_spring_options, deck_file=cfg.deck_file,
                             conventions=dataclasses.astuple(conventions),
                             share=cfg.max_support_share)


def _refine(cfg: Config, conventions: Conventions, bound: float, start, store_dir,
            springs: bool = False):
    """synth.refine_geometry of one bound's best point in (chord, r), brackets from the grid.

    Without springs the chord stays above `chord_lower_limit`; with springs (which move
    divergence) only above the smallest tabulated chord.
    """
    chord, radius = start.params[0][1], start.params[1][1]
    radii = sorted(r for r in cfg.pinion_radii if at_most(r, bound))
    chords = sorted(cfg.flap_chords)
    lowest = (min(cfg.feasibility_chords) if springs
              else chord_lower_limit(cfg, conventions, chord))
    limits = {"flap_chord": (lowest, cfg.max_flap_chord),
              "pinion_radius": (min(radii), bound)}
    limits = {name: (lo, hi) for name, (lo, hi) in limits.items()   # a single admissible
              if hi - lo > cfg.refine_xatol}                        # value is not searched

    def neighbours(values, x, lo, hi):
        left = [v for v in values if v < x and not is_close(v, x)]
        right = [v for v in values if v > x and not is_close(v, x)]
        return (max(left[-1] if left else lo, lo), min(right[0] if right else hi, hi))

    grids = {"flap_chord": (chords, chord), "pinion_radius": (radii, radius)}
    brackets = {name: neighbours(*grids[name], *limits[name]) for name in limits}
    return refine_geometry(_plants_of(cfg, conventions), start, limits,
                           xatol={name: cfg.refine_xatol for name in limits},
                           brackets=brackets, order=cfg.order, symmetric=True,
                           gamma_rtol=cfg.gamma_rtol, max_iter=cfg.max_iter,
                           checkpoint=_store(cfg, conventions, store_dir, springs),
                           point_options=_spring_options_of(cfg, conventions) if springs else None)


#: Springs to ground on the racks [N/m] for the static evidence of `_feasibility`.
RACK_SPRINGS = (0.0, 1e2, 1e3, 1e4, 1e5)


def _feasibility(cfg: Config, conventions: Conventions, pinion_radius: float,
                 springs=RACK_SPRINGS) -> Feasibility:
    """Why a specification can fail: static divergence against the highest U_i.

    Divergence is static, and a passive network acts statically only through its spring to
    ground K0 = lim s Y(s) >= 0 (none if Y(0) is finite). So the open-loop divergence speed
    per chord, and its change with K0 at the given pinion radius (quartic and exact C), bound
    what any passive design can reach: if no admissible K0 >= 0 lifts divergence above
    max U_i, the specification "stable at every U_i" cannot be met. With a speed margin the
    specification reaches U_m, the Feasibility's ``max_wind_speed``.
    """
    base = base_section(cfg.deck_file)
    rows = []
    for chord in cfg.feasibility_chords:
        section = design_section(base, chord, conventions)
        rows.append(DivergenceRow(
            flap_chord=float(chord), divergence_speed=divergence_speed(section),
            divergence_speed_exact=divergence_speed(section, approximation="exact"),
            divergence_with_rack_spring=tuple(
                SpringRow(spring_stiffness=float(k), **{
                    key: number_or(divergence_or_none(
                        section, approximation=approximation, rack_stiffness=k,
                        pinion_radius=pinion_radius, coupling=conventions.coupling), math.inf)
                    for key, approximation in (("divergence_speed", "quartic"),
                                               ("divergence_speed_exact", "exact"))})
                for k in springs)))
    return Feasibility(max_wind_speed=float(max(design_speeds_of(cfg))),
                       pinion_radius=float(pinion_radius), conventions=conventions,
                       divergence_by_chord=tuple(rows))


def seeds_from(result: DesignStudyResult) -> dict:
    """Per radius bound, (geometry, compensator) of a study's designs, to seed another study.

    A second-order search seeded with the first-order designs (embedded with a cancelling
    pole-zero pair by synth) ends no worse than them at their geometry.
    """
    return {float(e.pinion_radius_bound): ({"flap_chord": e.flap_chord,
                                            "pinion_radius": e.pinion_radius}, e.compensator)
            for e in result.by_radius_bound}


def tool_failures(result: DesignStudyResult) -> list[str]:
    """Where the tool failed in a study ("<where>: <error>", one per failed solve): the
    geometry searches' solves and the variants recorded as TOOL_FAILURE. These say nothing
    about whether a design exists there; the study went on without them."""
    found = []
    for table in result.geometry_tables:
        found += [f"r <= {table.pinion_radius_bound} m, {row.stage} "
                  f"{row.params.model_dump()}: {row.error}" for row in table.rows
                  if row.failure == TOOL_FAILURE]
    found += [f"variant {v.key.label}: {v.outcome.error}" for v in result.variants
              if isinstance(v.outcome, VariantFailure) and v.outcome.failure == TOOL_FAILURE]
    return found


def paper_index(cfg: Config, conventions: Conventions) -> float:
    """The index (11) of the paper's design (studies.designs.PAPER_DESIGN) over cfg.speeds,
    exact norms: the `studies.designs.evaluate` index alone, without the critical speeds,
    reverse wind and continuous index that the baseline study gives (the design studies
    report only the index beside their own)."""
    plants = make_plants(PAPER_DESIGN, deck_file=cfg.deck_file,
                         conventions=dataclasses.astuple(conventions), speeds=cfg.speeds)
    return float(np.max(sensitivity_norms(plants, lag_compensator(), method="exact")[0]))


def run(cfg: Config, *, store_dir: Path | None = None, progress=None,
        seeds: dict | None = None) -> DesignStudyResult:
    """Design per radius bound, the headline design, and its variants.

    seeds : optional {bound: (params, compensator)} (see `seeds_from`) started alongside the
    grid. One grid search with the largest bound serves every bound (its best point with
    r <= bound, warm re-solves included); every bound's best point is then refined
    (`chord_lower_limit`, synth.refine_geometry), the bounds in parallel. ``store_dir``: where
    solved points are kept (the search's checkpoint), so that a rerun resumes.

    With a speed margin (Config.speed_margin > 0) every synthesis also has the plant at U_m
    (`design_speeds_of`); every design entry then reports the index over the U_i (the
    evaluation's) and, if its closed-loop critical speed is below U_m, a warning saying so
    (`meets_speed_margin`; ``stability_margin`` is still the critical speed minus max U_i).

    Raises
    ------
    InvalidConfigError
        A speed margin that is not a finite number >= 0.
    InfeasibleSpecificationError
        A speed margin whose U_m no chord up to max_flap_chord can reach without springs
        (`largest_divergence`); raised before any design is tried.
    """
    if cfg.headline_bound not in cfg.radius_bounds:
        raise InvalidConfigError(f"headline_bound: expected one of radius_bounds "
                                 f"{cfg.radius_bounds}, got {cfg.headline_bound!r}")
    if not cfg.search_grid and not seeds:
        raise InvalidConfigError("search_grid: False (no grid) needs seeds to start from, "
                                 "got none")
    conventions = Conventions()
    _check_speeds(cfg, conventions)
    baseline_index = paper_index(cfg, conventions)
    bounds = sorted(cfg.radius_bounds, reverse=True)
    start = time.perf_counter()
    grid_cfg = dataclasses.replace(cfg, flap_chords=_grid_chords(cfg, conventions))
    try:
        search = _search(grid_cfg, conventions, max(bounds), store_dir, progress,
                         seeds=[seed for seed in (seeds or {}).values()])
    except NoDesignError as verdict:
        raise NoDesignFoundError(
            f"speeds: no passive network of order {cfg.order} without springs was found "
            f"that keeps every closed loop stable at the design speeds "
            f"{', '.join(f'{u:g}' for u in design_speeds_of(cfg))} m/s, at any geometry "
            f"tried (flap chords {', '.join(f'{c:g}' for c in grid_cfg.flap_chords)} m, "
            f"r up to {max(bounds):g} m): {verdict}. That is the synthesis's evidence, not "
            f"a proof; lower the top design speed (--speeds)") from verdict
    search_time = time.perf_counter() - start
    starts = {bound: _best_within(search.table, bound) for bound in bounds}
    start = time.perf_counter()
    refinements = Parallel(n_jobs=cfg.n_jobs)(
        delayed(_refine)(grid_cfg, conventions, bound, starts[bound], store_dir)
        for bound in bounds)
    refine_time = (time.perf_counter() - start) / len(bounds)
    # each bound's evaluation (exact C, both wind directions, the continuous index) is
    # independent of the others': cfg.n_jobs processes, as the refinements
    by_bound = Parallel(n_jobs=cfg.n_jobs)(
        delayed(_design_entry)(
            refinement.best.design, refinement.best_params, bound, cfg, conventions,
            search_time + refine_time,
            refinement=Refinement(grid_best=_geometry(starts[bound].params),
                                  grid_index=float(starts[bound].index),
                                  active_bounds=dict(refinement.active),
                                  solves=len(refinement.table),
                                  local_optima=local_optima_of(refinement.local_optima)))
        for bound, refinement in zip(bounds, refinements))
    tables = []
    for bound, refinement in zip(bounds, refinements):
        rows = [p for p in search.table if at_most(dict(p.params)["pinion_radius"], bound)]
        tables.append(GeometryTable(pinion_radius_bound=float(bound), rows=tuple(
            TableRow(params=_geometry(p.params), index=float(p.index), stage=p.stage,
                     error=p.error, failure=p.failure)
            for p in rows + list(refinement.table))))
    by_bound.sort(key=lambda e: e.pinion_radius_bound)
    tables.sort(key=lambda t: t.pinion_radius_bound)
    headline = next(e for e in by_bound if e.pinion_radius_bound == cfg.headline_bound)
    params = {"flap_chord": headline.flap_chord, "pinion_radius": headline.pinion_radius}
    headline_plants = make_plants(params, deck_file=cfg.deck_file,
                                  conventions=dataclasses.astuple(conventions), speeds=cfg.speeds)
    omega = np.logspace(-2, 2, 600)
    sigma = sensitivity_response(headline_plants, headline.compensator, omega)
    return DesignStudyResult(
        order=cfg.order, headline_bound=float(cfg.headline_bound),
        baseline_index=float(baseline_index), by_radius_bound=tuple(by_bound),
        geometry_tables=tuple(tables),
        feasibility=_feasibility(cfg, conventions, headline.pinion_radius),
        variants=(_variants(cfg, headline, conventions, store_dir,
                            others=[e for e in by_bound if e is not headline])
                  if cfg.variants else ()),
        sensitivity=Curves(omega=tuple(omega.tolist()),
                           sigma=tuple(tuple(row) for row in sigma.tolist())))


def _geometry(params) -> Geometry:
    """The Geometry record of a search's parameters (synth.GeometryPoint.params pairs or a
    dict of flap_chord and pinion_radius)."""
    params = dict(params)
    return Geometry(flap_chord=float(params["flap_chord"]),
                    pinion_radius=float(params["pinion_radius"]))


#: The designs with springs to ground (Y = K/s + Y0, synth.synthesize(springs=True)) of
#: every design study, at the headline bound: the physically consistent model (physical
#: inertia, grounded coupling) with the pitch support share bounded (Config.max_support_share),
#: the paper's model for comparison, and two mountings of the networks' far side: a
#: compliant anchor (models.default_anchor) and the deck itself (coupling "deck", a hinge
#: impedance).
SPRING_VARIANTS = tuple(VariantKey(kind="springs", conventions=c) for c in (
    Conventions("physical", "grounded"), Conventions("paper", "paper"),
    Conventions("physical", "grounded", "compliant"), Conventions("physical", "deck")))


def _variants(cfg: Config, headline: DesignEntry, conventions: Conventions,
              store_dir: Path | None = None, others=()) -> tuple[DesignVariant, ...]:
    """Independent compensators, the other E3/E4 conventions, the designs with springs and
    the speed-refined designs (`_speed_refined`, keyed by `speed_refined_key`: the
    ``headline`` design's and the design's of every other bound in ``others``, each a
    DesignEntry; `_agrees_between_speeds` when it needs no round).

    The designs at the headline geometry are independent of each other and run in parallel
    (joblib); with ``cfg.spring_search`` the spring designs search their own geometry
    (each search is parallel itself), one after another.
    """
    params = {"flap_chord": headline.flap_chord, "pinion_radius": headline.pinion_radius}
    comp = headline.compensator
    cases = [(VariantKey(kind="independent", conventions=conventions), False)] + [
        (VariantKey(kind="conventions", conventions=other), True)
        for other in (Conventions("physical", "paper"), Conventions("paper", "grounded"),
                      Conventions("physical", "grounded"))]
    jobs = {key: delayed(_variant)(cfg, params, comp, key.conventions, symmetric)
            for key, symmetric in cases}
    agreed = {}     # the bounds' designs that are their own speed-refined designs
    for entry in [headline, *others]:
        bound = entry.pinion_radius_bound
        key = speed_refined_key(bound, cfg.headline_bound)
        reused = _agrees_between_speeds(cfg, entry)
        if reused is not None:
            agreed[key] = jobs[key] = reused
        else:
            jobs[key] = delayed(_speed_refined)(
                dataclasses.replace(cfg, headline_bound=bound),
                {"flap_chord": entry.flap_chord, "pinion_radius": entry.pinion_radius},
                entry.compensator, conventions)
    if not cfg.spring_search:
        jobs.update({key: delayed(spring_variant)(cfg, params, key.conventions, None)
                     for key in SPRING_VARIANTS})
    # the slow ones first (independent channels, the springs' searches for their top
    # speeds), so that the two processes end together; the entries keep the order above
    slow_first = sorted((key for key in jobs if key not in agreed),
                        key=lambda key: key.kind not in ("independent", "springs"))
    done = dict(zip(slow_first, Parallel(n_jobs=cfg.n_jobs)(jobs[k] for k in slow_first)))
    entries = [DesignVariant(key=key, outcome=agreed[key] if key in agreed else done[key])
               for key in jobs]
    if cfg.spring_search:
        entries += [DesignVariant(key=key, outcome=spring_variant(cfg, params,
                                                                  key.conventions, store_dir))
                    for key in SPRING_VARIANTS]
    return tuple(entries)


def _variant(cfg: Config, params: dict, comp: PassiveCompensator, conventions: Conventions,
             symmetric: bool) -> DesignEntry | VariantFailure:
    """One variant's design: independent channels started from the headline design, or a
    symmetric design from a cold start under other conventions (with the static
    feasibility evidence when none is found)."""
    start = time.perf_counter()
    plants = make_plants(params, deck_file=cfg.deck_file,
                         conventions=dataclasses.astuple(conventions),
                         speeds=design_speeds_of(cfg))
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            design = synthesize(plants, order=cfg.order, symmetric=symmetric,
                                initial=None if symmetric else comp,
                                gamma_rtol=cfg.gamma_rtol, max_iter=cfg.max_iter)
        return _design_entry(design, params, cfg.headline_bound, cfg, conventions,
                             time.perf_counter() - start,
                             warnings=tuple(sorted({str(w.message) for w in caught})))
    except NoDesignError as error:
        message = f"{type(error).__name__}: {error}"
        if not symmetric:
            return VariantFailure(error=message)
        return VariantFailure(error=message, conventions=conventions, feasibility=_feasibility(
            dataclasses.replace(cfg, feasibility_chords=(params["flap_chord"],)),
            conventions, params["pinion_radius"]))
    except SynthError as error:
        return _tool_failure(error, conventions if symmetric else None)


def _tool_failure(error: SynthError, conventions: Conventions | None = None) -> VariantFailure:
    """A variant whose synthesis failed for numerical reasons: recorded as a failure of the
    tool (VariantFailure.failure TOOL_FAILURE, logged at DEBUG), never as "no design"."""
    logger.debug("variant %s: the tool failed: %s: %s", conventions, type(error).__name__,
                 error)
    return VariantFailure(error=f"{type(error).__name__}: {error}", conventions=conventions,
                          failure=TOOL_FAILURE)


def speed_refined_key(bound: float, headline_bound: float) -> VariantKey:
    """The variant key of the speed-refined design of the bound ``bound`` on r [m] (the
    headline's conventions): no bound in the key for the headline bound (label
    ``speed_refined``), else the bound (``speed_refined,bound=B``)."""
    return VariantKey(kind="speed_refined", conventions=Conventions(),
                      pinion_radius_bound=None if bound == headline_bound else float(bound))


#: Issue 11's agreement of a speed-refined design: its continuous index within 0.1 % of
#: the index over its plant set.
SPEED_REFINED_RTOL = 1e-3
#: Designs a speed refinement may make; each adds one speed, and the worst speed of the
#: designs so far has needed at most three.
SPEED_REFINED_ROUNDS = 6


def _agrees_between_speeds(cfg: Config, entry: DesignEntry) -> DesignEntry | None:
    """A bound's design as its own speed-refined design, when `_speed_refined` would end
    with its first round: without a speed margin its plant set is the U_i, so its index is
    the set's, and its continuous index (its evaluation's: studies.designs.continuous_index
    over the same U_i) already agrees within SPEED_REFINED_RTOL. That first round would
    only design it again from itself on the same plants (in the main job's runs measured, to
    the last digit) and evaluate it again. None when a round is needed (or a margin is set).
    """
    found = entry.evaluation.index_continuous
    if cfg.speed_margin != 0 or found is None or not math.isfinite(entry.index):
        return None
    agreement = found.index / entry.index - 1.0
    if agreement > SPEED_REFINED_RTOL:
        return None
    return entry.model_copy(update={
        "wall_time": 0.0, "refinement": None,
        "speed_refinement": SpeedRefinement(added_speeds=(), set_index=entry.index,
                                            agreement=float(agreement), rounds=0,
                                            converged=True)})


def _speed_refined(cfg: Config, params: dict, comp: PassiveCompensator,
                   conventions: Conventions) -> DesignEntry | VariantFailure:
    """The headline design redone until the gaps between the U_i cannot be exploited.

    The index (11) takes the U_i only. Here the worst speed between them (studies.designs.
    continuous_index) joins the plant set and the design is repeated, warm-started from the
    last one, until the continuous index is within SPEED_REFINED_RTOL of the index over the
    set. The entry's ``index`` is the index over the U_i (exact norms, the evaluation's);
    ``speed_refinement`` records the added speeds and the set's index.
    """
    start = time.perf_counter()
    section = design_section(base_section(cfg.deck_file), params["flap_chord"], conventions)
    added, design = [], None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for rounds in range(1, SPEED_REFINED_ROUNDS + 1):
            if design is not None:      # the worst speed of the last design joins the set
                added.append(worst.wind_speed)
            plants = make_plants(params, deck_file=cfg.deck_file,
                                 conventions=dataclasses.astuple(conventions),
                                 speeds=tuple(sorted(design_speeds_of(cfg) + tuple(added))))
            try:
                design = synthesize(plants, order=cfg.order, symmetric=True,
                                    initial=comp if design is None else design.compensator,
                                    gamma_rtol=cfg.gamma_rtol, max_iter=cfg.max_iter)
            except NoDesignError as error:
                return VariantFailure(error=f"{type(error).__name__}: {error}")
            except SynthError as error:
                return _tool_failure(error)
            worst = continuous_index(section, design.compensator, params["pinion_radius"],
                                     conventions.coupling, cfg.speeds)
            agreement = worst.index / design.index - 1.0
            if agreement <= SPEED_REFINED_RTOL:
                break
    return _design_entry(design, params, cfg.headline_bound, cfg, conventions,
                         time.perf_counter() - start,
                         warnings=tuple(sorted({str(w.message) for w in caught})),
                         speed_refinement=SpeedRefinement(
                             added_speeds=tuple(map(float, added)),
                             set_index=float(design.index), agreement=float(agreement),
                             rounds=rounds, converged=bool(agreement <= SPEED_REFINED_RTOL)))


def _spring_summary(cfg: Config, conventions: Conventions, params: dict,
                    comp: PassiveCompensator, evidence: Feasibility | None,
                    top_speed_search: TopSpeedLimit | None = None) -> SpringSummary:
    """The springs of a design, their support shares, and divergence and flutter apart; the
    top-speed search that set its U_i, if one did."""
    section = design_section(base_section(cfg.deck_file), params["flap_chord"], conventions)
    r, coupling = params["pinion_radius"], conventions.coupling
    springs = comp.springs
    share_bound = max_spring_for_share(section, cfg.max_support_share, r, coupling)
    divergence = {approximation: divergence_or_none(
        section, approximation=approximation, rack_stiffness=springs, pinion_radius=r,
        coupling=coupling) for approximation in ("quartic", "exact")}
    return SpringSummary(
        spring_stiffness=tuple(map(float, springs)),
        support_shares=SupportShares(**support_shares(section, springs, r, coupling)),
        max_support_share=None if share_bound is None else float(cfg.max_support_share),
        max_spring_stiffness=share_bound, divergence_speed=divergence["quartic"],
        divergence_speed_exact=divergence["exact"],
        flutter_speed=closed_loop_flutter_speed(section, comp, r, coupling),
        top_speed=float(max(cfg.speeds)), evidence=evidence,
        top_speed_search=top_speed_search)


def _spring_design(cfg: Config, params: dict, conventions: Conventions, store_dir):
    """(design, params, refinement) of a symmetric design with springs at the headline bound
    (see :func:`spring_variant`); raises synth's NoDesignError when it finds none (any other
    SynthError is a failure of the tool)."""
    options = _spring_options_of(cfg, conventions)
    if not cfg.spring_search:
        plants = make_plants(params, deck_file=cfg.deck_file,
                             conventions=dataclasses.astuple(conventions),
                             speeds=design_speeds_of(cfg))
        return synthesize(plants, order=cfg.order, symmetric=True, gamma_rtol=cfg.gamma_rtol,
                          max_iter=cfg.max_iter, **options(params)), params, None
    bound = cfg.headline_bound
    radii = tuple(r for r in cfg.pinion_radii if at_most(r, bound))
    search = search_geometry(
        _plants_of(cfg, conventions), {"flap_chord": cfg.flap_chords, "pinion_radius": radii},
        order=cfg.order, symmetric=True, n_jobs=cfg.n_jobs, gamma_rtol=cfg.grid_gamma_rtol,
        max_iter=cfg.grid_max_iter, checkpoint=_store(cfg, conventions, store_dir, springs=True),
        point_options=options)
    refined = _refine(cfg, conventions, bound, search.best, store_dir, springs=True)
    return refined.best.design, refined.best_params, Refinement(
        grid_best=_geometry(search.best_params), grid_index=float(search.best.index),
        active_bounds=dict(refined.active), solves=len(search.table) + len(refined.table),
        local_optima=local_optima_of(refined.local_optima))


def _static_limit(evidence: Feasibility, max_spring: float | None) -> float:
    """The highest divergence speed [m/s] the tabulated admissible springs give (quartic C)."""
    return max(row.divergence_speed for table in evidence.divergence_by_chord
               for row in table.divergence_with_rack_spring
               if max_spring is None or at_most(row.spring_stiffness, max_spring))


def _top_speed_search(cfg: Config, params: dict, conventions: Conventions,
                      static_limit: float) -> TopSpeedOutcome:
    """The highest top design speed U_top at the headline geometry for which a design with
    springs exists, and that design (studies.top_speed: synth.max_stabilized_parameter on
    U -> plant, with the U_i below U_top plus U_top as its design speeds, then the loop's
    design at U_top, verified). The range starts one resolution below the free flaps'
    critical speed (`studies.top_speed.free_flap_limit`: up to it Y = 0 is a design, so no
    top speed below it needs a trial) and ends at max U_i, or just below ``static_limit``
    [m/s] if that is lower; the bisection tries that end last, since a design just below a
    static limit is rare and phase 1's failure there its dearest trial. A phase-1 failure
    is evidence, not proof; the record says what limits U_top (``limited_by``)."""
    section = design_section(base_section(cfg.deck_file), params["flap_chord"], conventions)
    speeds = tuple(float(u) for u in cfg.speeds)
    r, coupling = params["pinion_radius"], conventions.coupling
    free = free_flap_limit(section, r, coupling, min(max(speeds), static_limit))
    lower = max(min(speeds), free - cfg.top_speed_resolution)
    problem = TopSpeedProblem(
        order=cfg.order, springs=True,
        max_spring=_spring_options_of(cfg, conventions)(params)["max_spring"], points=speeds,
        lower=lower, upper=max(speeds), window=max(speeds) - lower,
        resolution=cfg.top_speed_resolution, static_divergence=static_limit,
        gamma_rtol=cfg.gamma_rtol, max_iter=cfg.max_iter, shape_starts=SHAPE_STARTS,
        random_starts=RANDOM_STARTS, upper_first=False)
    return search_top_speed(bridge_plants(section, r, coupling), problem)


def spring_variant(cfg: Config, params: dict, conventions: Conventions,
                   store_dir: Path | None) -> DesignEntry | VariantFailure:
    """A symmetric design with springs to ground under ``conventions`` at the headline bound.

    With ``cfg.spring_search`` (and a ``store_dir`` to resume from, if given) chord and r are
    searched as for the headline (grid, then refinement), the spring bounded at every point
    by the pitch support share; otherwise the design is made at the headline geometry. When
    no design meets every U_i (the shapes of synth.initial_compensator find no stabilising
    start), the static evidence is recorded (divergence with the rack springs, the stiffest
    admissible one among them) and the design is made at the highest top design speed that
    the critical-speed search reaches at the headline geometry, below the static limit the
    evidence shows (:func:`_top_speed_search`; SpringSummary.top_speed, .top_speed_search,
    which says what limits it, and .evidence); a VariantFailure (with the search) only if
    there is none at all, or if the tool failed on the way (its ``failure`` says which).
    """
    start = time.perf_counter()
    evidence, top = None, None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            try:
                design, found, refinement = _spring_design(cfg, params, conventions, store_dir)
            except NoDesignError as error:
                message = f"{type(error).__name__}: {error}"
                section = design_section(base_section(cfg.deck_file), params["flap_chord"],
                                         conventions)
                stiffest = max_spring_for_share(section, cfg.max_support_share,
                                                params["pinion_radius"], conventions.coupling)
                evidence = _feasibility(
                    dataclasses.replace(cfg, feasibility_chords=(params["flap_chord"],)),
                    conventions, params["pinion_radius"],
                    springs=RACK_SPRINGS + (() if stiffest is None else (stiffest,)))
                search = _top_speed_search(cfg, params, conventions,
                                           _static_limit(evidence, stiffest))
                top = search.record
                if search.design is None:
                    failed = top.limited_by == "tool_failure"
                    return VariantFailure(
                        error=top.limit if failed else f"{message}; {top.limit}",
                        failure=TOOL_FAILURE if failed else NO_DESIGN, conventions=conventions,
                        feasibility=evidence, top_speed_search=top)
                cfg = dataclasses.replace(cfg, speeds=tuple(
                    u for u in cfg.speeds if u < top.top_speed) + (top.top_speed,))
                design, found, refinement = search.design, params, None
                if cfg.spring_search:                # chord and r searched at those U_i
                    design, found, refinement = _spring_design(cfg, params, conventions,
                                                               store_dir)
        except NoDesignError as error:   # the search over chord and r, at fewer speeds
            return VariantFailure(error=f"{type(error).__name__}: {error}",
                                  conventions=conventions, feasibility=evidence)
        except SynthError as error:
            return _tool_failure(error, conventions)
    return _design_entry(design, found, cfg.headline_bound, cfg, conventions,
                         time.perf_counter() - start, refinement=refinement,
                         warnings=tuple(sorted({str(w.message) for w in caught})),
                         springs=_spring_summary(cfg, conventions, found, design.compensator,
                                                 evidence, top))


def plot(result: DesignStudyResult, out: Path) -> list[Path]:
    """gamma versus iteration per bound, the index over the geometry grid, sigma_max(S), and
    every design's network in networks/ (`network_designs`, `plot_networks`)."""
    import matplotlib.pyplot as plt

    from .figures import plot_gamma_history, plot_sensitivity

    out = Path(out)
    order, headline = result.order, result.headline
    paths = [plot_gamma_history(
        {f"r <= {e.pinion_radius_bound:g} m": e.gamma_history for e in result.by_radius_bound},
        f"Order {order}: index per iteration (best geometry per bound)",
        out / "gamma_history.png")]
    paths.append(plot_sensitivity(result.sensitivity, headline.evaluation.per_speed_norm,
                                  f"Order {order} headline design: index {headline.index:.4f}",
                                  out / "sensitivity.png"))
    table = max(result.geometry_tables, key=lambda t: t.pinion_radius_bound)
    grid = [row for row in table.rows if row.stage == "grid"]
    chords = sorted({row.params.flap_chord for row in grid})
    radii = sorted({row.params.pinion_radius for row in grid})
    values = np.full((len(chords), len(radii)), np.nan)
    for row in grid:
        values[chords.index(row.params.flap_chord),
               radii.index(row.params.pinion_radius)] = (
            row.index if np.isfinite(row.index) else np.nan)
    figure, axis = plt.subplots(figsize=(6, 4))
    for i, chord in enumerate(chords):
        axis.semilogx(radii, values[i], "o-", label=f"flap chord {chord:g} m")
    axis.set_xticks(radii, [f"{r:g}" for r in radii])
    axis.minorticks_off()
    axis.axhline(result.baseline_index, color="k", ls="--", lw=0.8, label="paper's design")
    axis.set(xlabel="pinion radius r [m]", ylabel="index (cold-start grid solve)",
             title=f"Order {order}: index over the geometry grid (blank: infeasible)")
    axis.grid(True, which="both", lw=0.3)
    axis.legend(fontsize=7)
    figure.tight_layout()
    path = out / "geometry_grid.png"
    figure.savefig(path, dpi=130)
    plt.close(figure)
    paths.append(path)
    paths += plot_networks(
        [(stem, f"Order {order}, {label}", entry.network, network_anchor(entry.conventions))
         for stem, label, entry in network_designs(result)], out)
    return paths


def network_anchor(conventions: Conventions) -> str:
    """The far terminal of a design's network as drawn: "anchor" on a compliant anchor
    (models.default_anchor), "deck" for the hinge network of coupling "deck", else "ground"."""
    if conventions.anchor == "compliant":
        return "anchor"
    return "deck" if conventions.coupling == "deck" else "ground"


def network_designs(result: DesignStudyResult) -> list[tuple[str, str, DesignEntry]]:
    """(file stem, label, entry) of every design of a study: each bound on r (stem
    "r_le_<bound>m"), then each variant that has a design (VariantKey.slug and .label; a
    VariantFailure has no network, and a speed-refined design that added no speed is its
    bound's design, drawn once)."""
    designs = [(f"r_le_{e.pinion_radius_bound:g}m", f"r <= {e.pinion_radius_bound:g} m", e)
               for e in result.by_radius_bound]
    return designs + [(key.slug, key.label, entry) for key, entry in result.designs()
                      if entry.speed_refinement is None or entry.speed_refinement.added_speeds]


def network_drawings(stem: str, network: DesignNetwork) -> list[tuple[str, str | None, Realised]]:
    """(path relative to the study's folder, channel or None, realised network) of each
    drawing of one design's network (`network_record`): "networks/<stem>.png", or for
    independent channels "networks/<stem>_<channel>.png" per channel (CHANNELS); none for
    a network that was not realised."""
    if isinstance(network, PerChannel):
        return [(f"networks/{stem}_{channel}.png", channel, part)
                for channel, part in zip(CHANNELS, network.channels)
                if isinstance(part, Realised)]
    return [(f"networks/{stem}.png", None, network)] if isinstance(network, Realised) else []


def network_form(record: Realised) -> str:
    """The construction of a realised network (synth.Realization.form), in words."""
    form = record.form
    if form == "foster preamble":
        return "Bott-Duffin, no Richards step (Foster preamble)"
    if form.startswith("foster "):
        return f"Foster ({form.removeprefix('foster ')})"
    if form.startswith("cauer "):
        return f"Cauer ({form.removeprefix('cauer ')})"
    if form == "bott-duffin":
        steps = record.richards_steps
        return f"Bott-Duffin ({steps} Richards step{'s' if steps != 1 else ''})"
    return "bridge" if form == "bridge" else form


def plot_networks(designs, out: Path) -> list[Path]:
    """Draw each design's network (studies.figures.plot_network) into out/networks/.

    designs : iterable of (stem, title, network, anchor): the file stem, the figure's title,
        the `network_record` and the far terminal's label (`network_anchor`).
    """
    from .figures import plot_network

    out = Path(out)
    paths = []
    for stem, title, network, anchor in designs:
        for relative, channel, part in network_drawings(stem, network):
            (out / relative).parent.mkdir(parents=True, exist_ok=True)
            counts = ", ".join(f"{n} {kind}{'s' if n > 1 else ''}"
                               for kind, n in part.elements.model_dump().items() if n)
            where = f", {channel}-edge channel" if channel else ""
            paths.append(plot_network(
                part.network.model_dump(mode="json"),
                f"{title}{where}: {network_form(part)} ({counts})", out / relative,
                anchor=anchor))
    return paths


def main(argv, *, order: int) -> int:
    """CLI shared by studies.first_order and studies.second_order."""
    from .common import (add_device_spacing_argument, add_speed_margin_argument,
                         add_speeds_argument, add_support_share_argument,
                         add_sweep_arguments, base_parser,
                         configure_logging, progress_bar, sweep_backend, write_study)
    from .records import read_result

    parser = base_parser(f"Symmetric order-{order} passive design with the geometry searched")
    add_deck_argument(parser)
    parser.add_argument("--seed-from", type=Path, default=None,
                        help="result.json of a lower-order study whose designs seed this one")
    add_speeds_argument(parser)
    add_speed_margin_argument(parser)
    add_support_share_argument(parser)
    add_device_spacing_argument(parser)
    add_sweep_arguments(parser)
    args = parser.parse_args(argv)
    configure_logging(args.verbose)
    speeds = args.speeds or design_speeds(base_section(args.deck))
    cfg = quick_config(order, speeds) if args.quick else Config(order=order, speeds=speeds)
    if args.max_support_share is not None:
        cfg = dataclasses.replace(cfg, max_support_share=args.max_support_share)
    if args.device_spacing is not None:
        cfg = dataclasses.replace(cfg, device_spacing=args.device_spacing)
    if args.speed_margin is not None:
        cfg = dataclasses.replace(cfg, speed_margin=args.speed_margin)
    seeds = (seeds_from(read_result(DesignStudyResult, args.seed_from))
             if args.seed_from else None)
    cfg = dataclasses.replace(cfg, deck_file=args.deck, n_jobs=args.jobs)
    args.out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    with sweep_backend(args.scheduler), progress_bar(f"order {order} design points") as progress:
        result = run(cfg, store_dir=args.out / "points", progress=progress, seeds=seeds)
    result = result.model_copy(update={"wall_time_total": time.perf_counter() - start})
    write_study(args.out, result, lambda d: plot(result, d), cfg,
                wall_time=result.wall_time_total, scheduler=args.scheduler)
    for entry in result.by_radius_bound:
        print(f"order {order}, r <= {entry.pinion_radius_bound:g} m: index "
              f"{entry.index:.4f} (paper's design {result.baseline_index:.4f}) at chord "
              f"{entry.flap_chord:g} m, r = {entry.pinion_radius:g} m; certificate "
              f"{'passed' if entry.certificate.passed else 'FAILED'}; network: "
              f"{_network_summary(entry.network, cfg.device_spacing)}")
        if cfg.speed_margin > 0:
            print(f"  speed margin {cfg.speed_margin:g}: critical speed "
                  f"{_critical_text(entry.evaluation)}, "
                  f"U_m {margin_speed_of(cfg):.4f} m/s: "
                  f"{'met' if meets_speed_margin(entry, margin_speed_of(cfg)) else 'NOT met'}")
    failed = tool_failures(result)
    if failed:
        print(f"failures of the tool (numerical, not evidence that no design exists; "
              f"recorded in result.json): {len(failed)}; first: {failed[0]}")
    return 0


def _network_summary(network: DesignNetwork, spacing: float) -> str:
    """Element counts and the largest values of one device every ``spacing`` m of span
    (L times the per-metre values: see studies.reproduce.network_per_device)."""
    if isinstance(network, NotRealised):
        return f"none ({network.reason})"
    counts = ", ".join(f"{n} {kind}{'s' if n > 1 else ''}"
                       for kind, n in network.elements.model_dump().items() if n)
    values = ", ".join(f"{kind} {spacing * value:.4g} {ELEMENT_UNITS[kind]}"
                       for kind, value in network.largest.model_dump().items()
                       if value is not None)
    return f"{counts}; largest per device every {spacing:g} m of span: {values}"
