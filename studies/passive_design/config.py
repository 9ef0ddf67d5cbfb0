"""The design study's configuration (Config) and the checks of its speeds.

`Config` holds every knob of a design study, `quick_config` its reduced form. The speed
margin (Config.speed_margin): `margin_speed_of` U_m, `design_speeds_of` the plant sets'
speeds, `largest_divergence` the highest divergence speed no design without springs can
pass, `_check_speeds` the validation at the study's entry, `_grid_chords` the grid's chords
that can give a design, and `meets_speed_margin` / `_margin_warning` a design's verdict.
"""

from __future__ import annotations

import logging
import math
import numbers
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from models import ControlledSection, CriticalSpeedNotFoundError, divergence_speed
from synth.loop.geometry import SCAN_POINTS

from ..common import check_support_share
from ..designs import PAPER_SPEEDS, Conventions, base_section, design_section, quick_speeds
from ..exceptions import InfeasibleSpecificationError, InvalidConfigError
from ..records import DesignEntry

logger = logging.getLogger(__name__)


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
        alone sets divergence, so `study.run` rejects an M whose U_m is at or above the highest
        open-loop divergence speed over chords in (0, max_flap_chord]
        (`largest_divergence`), and grid chords that diverge at or below U_m are left out
        of the grid (the best chord if none is left).
    max_flap_chord : upper bound of the chord refinement [m] (the paper's 2 m).
    refine_xatol : resolution of the refinement in chord and r [m].
    refine_scan_points : points of the refinement's coarse scan of each bracket
        (synth.refine_geometry's scan_points; synth.loop.geometry.SCAN_POINTS by default).
    grid_gamma_rtol, grid_max_iter : stopping rule of synth.synthesize on the grid, which only
        has to find the basin: the refinement continues from its best design.
    grid_warm_starts : re-solve each grid point from its best better neighbour
        (synth.search_geometry's warm_starts); False leaves the grid's cold solves, enough
        to find the basin from which each refinement continues (the main job's reduced
        form).
    gamma_rtol, max_iter : stopping rule of the refinement and the variants.
    variants : also design independent compensators, the other conventions and the designs
        with springs to ground (`variants.SPRING_VARIANTS`).
    spring_variants : the labels (VariantKey.label) of the designs with springs to make;
        None: every one of `variants.SPRING_VARIANTS`.
    max_support_share : the bound on the pitch support share of the designs with springs
        (studies.designs.support_shares; the issue's default 0.1).
    search_grid : search the grid of chords and radii; False: start the search only from
        the seeds given to `study.run` (the main job's second order, seeded with the first-order
        designs: in every full run so far each bound's best second-order start was its
        first-order design, the grid's solves never better).
    spring_search : search chord and r (r <= headline bound) for the designs with springs,
        as for the headline; False: design them at the headline geometry (the main job's
        reduced form).
    top_speed_resolution : the bisection's final bracket [m/s] of the top-speed search of a
        design with springs that meets not every U_i (studies.passive_design.springs).
    exact : also evaluate with the exact C(k).
    n_jobs : parallel processes of the geometry search.
    device_spacing : the span L [m] between two devices. Y and every element value of the
        networks are per metre of span (the plant's inputs are forces per metre); a device
        every L m carries L times them (`networks.network_per_device`). Only the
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
    refine_scan_points: int = SCAN_POINTS
    grid_gamma_rtol: float = 1e-3
    grid_warm_starts: bool = True
    grid_max_iter: int = 30
    gamma_rtol: float = 1e-4
    max_iter: int = 50
    variants: bool = True
    spring_variants: tuple | None = None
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


# --- The speed margin (Config.speed_margin) -------------------------------------------------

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
        return divergence_speed(ControlledSection(design_section(base, chord, conventions)))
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
    """Validate Config.speeds, speed_margin and max_support_share once, at `study.run`'s entry.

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
    only fail (see `search.chord_lower_limit`); if none is, the chord of `largest_divergence`. A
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
