"""Flaps on each mounting of the networks' far side, against a TMD of the same mass (issue 21).

    python -m studies.mounting --out DIR [--deck FILE] [--mass-ratios LIST] [--orders LIST]
                               [--mountings LIST] [--damping-margin Z] [--quick | --reduced]
                               [--jobs N] [--scheduler ADDRESS] [-v]

Model: the physically consistent one (flap inertia "physical"; the deck reaction on every
mounting, models.Mounting). Geometry: both flap chords 1.5579 m (the
paper's) and pinion radius r = 1 m (the headline bound), fixed: the geometry is not searched
here, the mass's tuning is. Mountings:

* "ground": the inertial ground, the reference (no mass);
* "anchor": a compliant ground anchor per rack (a mass on a spring and damper to the ground);
* "proof": a proof mass per rack carried by the deck at the hinge line (`models.plant`);
* "hinge": the network across the flap hinge (no mass);
* and the TMD baseline: the same proof masses with no network, flaps free or locked
  (`models.tmd`), tuned on a coarse and then a fine grid over (omega_a / omega_h, zeta_a)
  for the highest margin critical speed (`studies.tmd_tuning`; no synthesis).

Each mass m_a (one per rack, two in all) is `mass_ratio` times the deck's mass per metre m_d.
For each mounting, mass and order the design is the certified one that maximises the top
design speed U_top (synth.max_stabilized_parameter: one PR compensator stabilising the
plants at 4, 9, ... below U_top and at U_top; then the loop's index there). A mass's tuning
is a design variable: the candidates are a star of factors around a start (the tuned free-flap
TMD for a proof mass, `models.default_anchor`'s frequency and damping for a ground anchor: the
start, its omega_a scaled at its zeta_a, its zeta_a scaled at its omega_a), at every mass
ratio. At every order, every candidate gets its certified design and is judged by that
design's margin critical speed, the quantity the rows compare (the start first, so ties keep
it); the row at that order is the best of them, and lists that order's candidates' margin
speeds in `tunings`.

The critical speeds are reported two ways: exact (the first crossing, `first_instability`) and
with a damping margin (`studies.damping_margin`: where the last stretch of speeds below the
exact one begins on which some mode other than the free flaps' hinge modes has a damping ratio
below zeta_m); the mountings are compared on the margin value. A design stable at its
design speeds can still have an instability window between them; where its exact critical
speed lies below U_top, that speed is added to the design speeds and the search run again
(`window_rounds` times). A proof-mass design also has the TMD start as a candidate, a damper
of `TMD_START_DAMPING` c_a on each rack (Y = 0 is the TMD itself, and a damper that small is
positive real and moves no critical speed by a printed digit): the row is the candidate with
the highest margin speed, so the proof-mass flap design is never below its TMD start.

Motion under turbulence (`studies.mass_motion`, the buffeting study's default von Karman
turbulence): each proof mass's RMS stroke relative to the deck and its inertial force, at
`motion_speeds`, for every proof-mass row and for the free-flap TMD beside it.

The units of work are one design (`_synthesized`: one mounting, mass, tuning and order) and
one mass's TMD tuning (`_tmd_rows`); they run in `Config.n_jobs` processes (joblib, the dearest
first: the anchor's designs, then the proof mass's and the hinge's, the ground's; the TMD
tunings before all of them, as the proof masses' tunings start from them), and the rows are assembled from them in the serial order; BLAS runs on one thread
throughout (`ONE_BLAS_THREAD`), so that the result does not depend on n_jobs. With a store
(the CLI's DIR/points, a studies.common.PointStore) every finished unit is saved at once
under a key of canonical JSON of all that determines it (`STORE_SCHEMA`, the unit, the
section's digest and the Config fields it depends on): a rerun into the same DIR reads the
saved units back instead of computing them again. A design unit is saved as its
synth.PassiveDesign records (`to_json_dict`, no re-verification on reading) with its U_top,
limit, method and critical speeds; a TMD unit as its TmdRow and TuningGrid records.

DIR/result.json is studies.records.MountingResult (its schema in DIR/schema.json), DIR/table.md
its tables as the README quotes them (studies.mounting_tables);
DIR/mounting.png the critical speed against mass ratio per mounting, DIR/tmd_tuning.png the
TMD tuning grids, DIR/meta.json the configuration, DIR/points the saved units.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import math
import sys
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from joblib import Parallel, delayed
from threadpoolctl import threadpool_limits

from models import (AnchorParameters, BridgeSection, ControlledSection, FlutterPoint, Mounting,
                    divergence_speed, linearize)
from synth import (InvalidInputError, NotPositiveRealError, PassiveCompensator, PassiveDesign,
                   SynthError, max_stabilized_parameter, realize_admittance, synthesize,
                   verify_design)
from synth.loop.convex_concave import GAMMA_RTOL, MAX_ITER
from synth.start.stabilize import RANDOM_STARTS, SHAPE_STARTS
from synth.networks.elements import Element, Network

from .common import (PointStore, add_sweep_arguments, base_parser, cli, configure_logging,
                     progress_bar, sweep_backend, to_jsonable, write_study)
from .damping_margin import DEFAULT_DAMPING_MARGIN, loop_flap_modes, margin_critical_speed
from .designs import (SEARCH_LOWER, SPEED_START, SPEED_STEP, base_section, deck_anchor,
                      design_section, first_instability, loop_coefficients, sweep_end)
from .exceptions import InvalidConfigError
from .mass_motion import mass_motion
from .mounting_tables import markdown_tables
from .records import (TABLE_FILE, AnchorTuning, Conventions, MassMotion, MountingResult,
                      MountingRow, RoundedDesign, TmdRow, TuningCandidate, TuningGrid,
                      critical_kind)
from .tmd_tuning import tune

logger = logging.getLogger(__name__)

__all__ = ["MOUNTINGS", "Config", "quick_config", "reduced_config", "run", "plot", "main",
           "round_significant", "rounded_compensator", "TMD_START_DAMPING"]

#: The section of every design: physical flap inertia (the mounting is per row).
PHYSICAL = Conventions("physical", "ground")

#: The TMD start's damper on each rack, relative to the suspension's damper c_a: PR (a damper),
#: and so small that the loop is the TMD's to ~1e-6 relative in every matrix entry it touches.
TMD_START_DAMPING = 1e-6
#: The top design speed stays this far below the static divergence ceiling [m/s]: a plant
#: at the ceiling itself has a pole at s = 0 that no network without springs moves.
CEILING_GAP = 0.1
#: How many times U_top steps down by one resolution where the tool fails at it.
BACKOFFS = 3
#: The flap mountings (module docstring), in the order the study designs them.
MOUNTINGS = ("ground", "hinge", "anchor", "proof")
#: Three significant digits: "as built hardware would have them" (issue 21 item 5).
SIGNIFICANT_DIGITS = 3


@dataclass(frozen=True)
class Config:
    """Every knob of the study.

    deck_file : optional TOML deck; None = Akashi-Kaikyo defaults.
    flap_chord, pinion_radius : the fixed geometry [m] (the paper's chord, r = 1 m).
    mass_ratios : each mass over the deck's mass per metre m_d [-], each > 0.
    orders : McMillan degrees of Y per channel, each >= 1.
    damping_margin : zeta_m [-] of the margin critical speeds, in (0, 1).
    tmd_frequency_ratios, tmd_damping_ratios : the TMD's coarse grid, omega_a / omega_h [-]
        (> 0) and zeta_a [-] (in [0, 1)).
    tmd_fine_count : points per axis of the fine grid around the coarse optimum (1: none).
    anchor_frequency_factors, anchor_damping_factors : the flap designs' tuning candidates,
        a star around the start: each factor on the start's omega_a at its zeta_a, and on
        its zeta_a at its omega_a (each > 0; 1 is the start itself).
    mountings : the flap mountings designed, a subset of MOUNTINGS (the TMD rows always are).
    speed_spacing : the design points' spacing [m/s] (4, 4 + spacing, ... below U_top).
    resolution : bisection resolution of U_top of the designs [m/s].
    window_rounds : re-designs with an instability window's speed added (see the module).
    shape_starts, random_starts : phase 1's starts per trial (synth.start.stabilize).
    motion_speeds : where the proof masses' motion under turbulence is computed [m/s]
        (studies.mass_motion; the buffeting study's default turbulence).
    gamma_rtol, max_iter : the loop's stopping rule.
    n_jobs : processes of the units of work (joblib; -1: one per core). The result does not
        depend on it.
    """

    deck_file: str | None = None
    mountings: tuple = MOUNTINGS
    flap_chord: float = 1.5579
    pinion_radius: float = 1.0
    mass_ratios: tuple = (0.005, 0.01, 0.02, 0.05, 0.1)
    orders: tuple = (1, 2, 3)
    damping_margin: float = DEFAULT_DAMPING_MARGIN
    tmd_frequency_ratios: tuple = (0.6, 0.8, 1.0, 1.25, 1.5, 1.75, 2.0, 2.5)
    tmd_damping_ratios: tuple = (0.02, 0.05, 0.1, 0.2, 0.3)
    tmd_fine_count: int = 5
    anchor_frequency_factors: tuple = (0.8, 1.0, 1.25)
    anchor_damping_factors: tuple = (0.5, 1.0, 2.0)
    speed_spacing: float = SPEED_STEP
    resolution: float = 0.5
    window_rounds: int = 1
    shape_starts: int = SHAPE_STARTS
    random_starts: int = RANDOM_STARTS
    motion_speeds: tuple = (30.0, 40.0, 50.0)
    gamma_rtol: float = GAMMA_RTOL
    max_iter: int = MAX_ITER
    n_jobs: int = 1


def quick_config(deck_file: str | None = None) -> Config:
    """One mass ratio (2 %), order 1, a 3 x 2 coarse and a 3 x 3 fine TMD grid, the tuning
    start alone, design points 10 m/s apart, U_top to 4 m/s, no window round, phase 1 from
    two shapes and no random start, the loop stopped at 1e-2 or 3 steps."""
    return Config(deck_file=deck_file, mass_ratios=(0.02,), orders=(1,),
                  tmd_frequency_ratios=(1.0, 1.5, 2.0), tmd_damping_ratios=(0.05, 0.2),
                  tmd_fine_count=3, anchor_frequency_factors=(1.0,),
                  anchor_damping_factors=(1.0,), speed_spacing=10.0, resolution=4.0,
                  window_rounds=0, shape_starts=2, random_starts=0,
                  gamma_rtol=1e-2, max_iter=3)


def reduced_config(deck_file: str | None = None) -> Config:
    """The main job's reduced form (~10 s of CPU): flaps on a proof mass of 2 % of m_d at
    order 1, at the tuned free-flap TMD's own tuning (no star), against the TMD with free and
    locked flaps on the full study's grids (so the TMD rows are the full study's); design
    points 10 m/s apart, U_top to 2 m/s, no window round, phase 1 from two shapes and no
    random start, the loop stopped at 1e-2 or 3 steps."""
    return Config(deck_file=deck_file, mountings=("proof",), mass_ratios=(0.02,), orders=(1,),
                  anchor_frequency_factors=(1.0,), anchor_damping_factors=(1.0,),
                  speed_spacing=10.0, resolution=2.0, window_rounds=0, shape_starts=2,
                  random_starts=0, gamma_rtol=1e-2, max_iter=3)


def _check_config(cfg: Config) -> None:
    """Validate once at the public entry; the message names the field."""
    def numbers(name, accept, expected):
        values = getattr(cfg, name)
        values = values if isinstance(values, tuple) else (values,)
        for v in values:
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (
                    math.isfinite(v) and accept(v)):
                raise InvalidConfigError(f"Config.{name}: expected {expected}, found {v!r}")
        if not values:
            raise InvalidConfigError(f"Config.{name}: expected at least one value, found none")

    if (not isinstance(cfg.mountings, tuple) or not cfg.mountings
            or not set(cfg.mountings) <= set(MOUNTINGS)):
        raise InvalidConfigError(f"Config.mountings: expected a non-empty tuple of {MOUNTINGS}, "
                                 f"found {cfg.mountings!r}")
    numbers("mass_ratios", lambda v: v > 0, "mass ratios > 0 (each mass over m_d)")
    numbers("tmd_frequency_ratios", lambda v: v > 0,
            "frequency ratios omega_a / omega_h > 0")
    numbers("tmd_damping_ratios", lambda v: 0 <= v < 1, "damping ratios zeta_a in [0, 1)")
    numbers("damping_margin", lambda v: 0 < v < 1, "a damping ratio zeta_m in (0, 1)")
    for name in ("anchor_frequency_factors", "anchor_damping_factors", "motion_speeds"):
        numbers(name, lambda v: v > 0, "factors > 0")
    for name in ("flap_chord", "pinion_radius", "speed_spacing", "resolution", "gamma_rtol"):
        numbers(name, lambda v: v > 0, "a positive finite number")
    for name, minimum in (("orders", 1), ("tmd_fine_count", 1), ("window_rounds", 0),
                          ("shape_starts", 0), ("random_starts", 0), ("max_iter", 1),
                          ("n_jobs", 1)):
        values = getattr(cfg, name)
        for v in values if isinstance(values, tuple) else (values,):
            if isinstance(v, bool) or not isinstance(v, int) or (
                    v < minimum and not (name == "n_jobs" and v == -1)):
                extra = " (or -1: one per core)" if name == "n_jobs" else ""
                raise InvalidConfigError(f"Config.{name}: expected integers >= {minimum}"
                                         f"{extra}, found {v!r}")


# -- critical speeds --------------------------------------------------------------------------
@dataclass(frozen=True)
class _Speeds:
    critical: object            # models.FlutterPoint or None
    margin: float | None
    searched_up_to: float

    @property
    def objective(self) -> float:
        return self.searched_up_to if self.margin is None else self.margin


def _loop_speeds(section, comp, radius, mounting, zeta_m) -> _Speeds:
    coefficients = loop_coefficients(section, comp, radius, mounting)
    end = sweep_end(section, comp.springs, radius, mounting)
    critical = first_instability(coefficients, upper=end)
    return _Speeds(critical, margin_critical_speed(coefficients, critical, zeta_m,
                                                   lower=SEARCH_LOWER,
                                                   modes=loop_flap_modes(section, mounting)),
                   end)


# -- rounding ---------------------------------------------------------------------------------
def round_significant(value: float, digits: int = SIGNIFICANT_DIGITS) -> float:
    """`value` to `digits` significant digits (0 stays 0)."""
    if value == 0.0 or not math.isfinite(value):
        return float(value)
    return float(f"{value:.{digits - 1}e}")


def _rational(node) -> tuple[np.ndarray, np.ndarray]:
    """(num, den) polynomials, highest power first, of a series-parallel network's Y(s)."""
    if isinstance(node, Element):
        if node.kind == "spring":
            return np.array([node.value]), np.array([1.0, 0.0])
        if node.kind == "inerter":
            return np.array([node.value, 0.0]), np.array([1.0])
        return np.array([node.value]), np.array([1.0])
    parts = [_rational(p) for p in node.parts]
    num, den = parts[0]
    for n, d in parts[1:]:
        if node.connection == "parallel":         # Y1 + Y2
            num, den = np.polyadd(np.polymul(num, d), np.polymul(n, den)), np.polymul(den, d)
        else:                                     # Y1 Y2 / (Y1 + Y2)
            num, den = (np.polymul(num, n),
                        np.polyadd(np.polymul(num, d), np.polymul(n, den)))
    return num, den


def _rounded_node(node):
    if isinstance(node, Element):
        return Element(node.kind, round_significant(node.value))
    return Network(node.connection, tuple(_rounded_node(p) for p in node.parts))


def rounded_compensator(comp: PassiveCompensator) -> tuple[PassiveCompensator, str]:
    """The compensator of `comp`'s realised networks with every element value rounded to
    three significant digits ("elements"), or, where a channel's network is not
    series-parallel, its coefficients rounded ("coefficients")."""
    nums, dens, how = [], [], "elements"
    for num, den in zip(comp.num, comp.den):
        network = realize_admittance(num, den).network
        if isinstance(network, (Element, Network)):
            n, d = _rational(_rounded_node(network))
            scale = d[0]
            nums.append(tuple(float(v) for v in n / scale))
            dens.append(tuple(float(v) for v in d / scale))
        else:
            how = "coefficients"
            nums.append(tuple(round_significant(v) for v in num))
            dens.append(tuple(round_significant(v) for v in den))
    return PassiveCompensator(num=tuple(nums), den=tuple(dens)), how


def _rounded_anchor(anchor: AnchorParameters | None) -> AnchorParameters | None:
    if anchor is None:
        return None
    return dataclasses.replace(anchor, mass=round_significant(anchor.mass),
                               frequency=round_significant(anchor.frequency),
                               damping_ratio=round_significant(anchor.damping_ratio))


# -- designs ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Mount:
    """A mounting at one mass and tuning: its section and models.Mounting."""

    section: BridgeSection
    mounting: Mounting
    mass_ratio: float | None

    @property
    def name(self) -> str:
        """The mounting's name (MOUNTINGS)."""
        return self.mounting.name

    @property
    def conventions(self) -> Conventions:
        return Conventions(PHYSICAL.inertia, self.mounting.name)


def _points(top: float, spacing: float) -> tuple[float, ...]:
    """The design points 4, 4 + spacing, ... up to `top` [m/s]."""
    count = int(math.floor((top - SPEED_START) / spacing)) + 1
    return tuple(SPEED_START + spacing * k for k in range(max(count, 1)))


def _plant_of(mount: _Mount, radius: float):
    def plant(speed):
        return linearize(ControlledSection(mount.section, pinion_radius=radius,
                                           mounting=mount.mounting), float(speed))
    return plant


@dataclass(frozen=True)
class _Candidate:
    mount: _Mount
    design: object               # synth.PassiveDesign
    top_speed: float
    limit: str
    method: str
    speeds: _Speeds


def _design_at(cfg: Config, plants, order: int, start: PassiveCompensator):
    """The loop from phase 1's compensator at U_top, or, if the loop fails, phase 1's
    compensator verified as it is (as synth.max_stabilized_parameter does): (design,
    method, errors). A failure of the tool in both gives design None."""
    errors = []
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            design = synthesize(plants, order=order, symmetric=True, initial=start,
                                gamma_rtol=cfg.gamma_rtol, max_iter=cfg.max_iter)
        errors += [f"loop warned: {w.message}" for w in caught]
        return design, "loop", errors
    except InvalidInputError:
        raise
    except SynthError as error:
        errors.append(f"loop: {type(error).__name__}: {error}")
    try:
        design = verify_design(plants, start, gamma_history=(), solver_statuses=(),
                               iteration_times=(), iterations=0, converged=False,
                               method="phase1", start="phase1")
        return design, "phase1", errors
    except InvalidInputError:
        raise
    except SynthError as error:
        errors.append(f"phase 1 verified: {type(error).__name__}: {error}")
    return None, "", errors


def _synthesized(cfg: Config, mount: _Mount, order: int, ceiling: float):
    """max_stabilized_parameter's U_top (phase 1), then the loop's design there: the first,
    then one per window round; where the tool fails at U_top (a loop and a verification
    that both fail, e.g. two exact norms of a ~1e5 sensitivity that disagree) or in the
    search for it (phase 1's answer failing its own positive-real certificate, a loss of
    precision), U_top's upper bound steps down by one resolution, at most BACKOFFS times.
    Returns (candidates, tool failures)."""
    upper = ceiling - CEILING_GAP
    points = _points(upper, cfg.speed_spacing)
    plant_of = _plant_of(mount, cfg.pinion_radius)
    out, failures = [], []
    for _ in range(cfg.window_rounds + 1):
        top_upper, design = upper, None
        for _ in range(BACKOFFS + 1):
            try:
                result = max_stabilized_parameter(
                    plant_of, points, order=order, resolution=cfg.resolution,
                    lower=SPEED_START, upper=top_upper, run_loop=False,
                    shape_starts=cfg.shape_starts, random_starts=cfg.random_starts)
            except NotPositiveRealError as error:      # phase 1's own answer, not the input
                failures.append(f"{mount.name} order {order}, U_top searched up to "
                                f"{top_upper:g} m/s: {type(error).__name__}: {error}")
                top_upper -= cfg.resolution
                if top_upper < SPEED_START:
                    break
                continue
            if result.top is None:
                break
            plants = [plant_of(p) for p in result.parameters]
            design, method, errors = _design_at(cfg, plants, order,
                                                result.stabilization.compensator)
            failures += [f"{mount.name} order {order} at U_top {result.top:g} m/s: {e}"
                         for e in errors]       # the loop's warnings too (diagnostics)
            if design is not None:
                break
            top_upper = result.top - cfg.resolution
            if top_upper < SPEED_START:
                break
        if design is None:
            break
        speeds = _loop_speeds(mount.section, design.compensator, cfg.pinion_radius,
                              mount.mounting, cfg.damping_margin)
        out.append(_Candidate(mount, design, float(result.top), result.limit, method, speeds))
        window = speeds.critical
        if window is None or not window.speed < result.top - cfg.resolution:
            break
        points = tuple(sorted(set(points) | {round(float(window.speed), 3)}))
    return out, failures


def _tmd_start(cfg: Config, mount: _Mount, ceiling: float) -> _Candidate | None:
    """The TMD start: a damper of TMD_START_DAMPING c_a on each rack, verified on the design
    points below its own first instability."""
    c = TMD_START_DAMPING * mount.mounting.anchor.damping
    if not c > 0:
        return None
    comp = PassiveCompensator.symmetric((c,), (1.0,), 2)
    speeds = _loop_speeds(mount.section, comp, cfg.pinion_radius, mount.mounting,
                          cfg.damping_margin)
    stable_to = ceiling if speeds.critical is None else speeds.critical.speed
    points = tuple(p for p in _points(ceiling - CEILING_GAP, cfg.speed_spacing) if p < stable_to)
    if not points:
        return None
    plants = [_plant_of(mount, cfg.pinion_radius)(p) for p in points]
    design = verify_design(plants, comp, gamma_history=(), solver_statuses=(),
                           iteration_times=(), iterations=0, converged=False,
                           method="tmd_start", start="tmd_start")
    return _Candidate(mount, design, points[-1], "the TMD start: a damper of "
                      f"{TMD_START_DAMPING:g} c_a, stable below {stable_to:.4f} m/s",
                      "tmd_start", speeds)


def _tuned_mount(name, section, mass, frequency, damping, mass_ratio) -> _Mount:
    anchor = AnchorParameters(mass=mass, frequency=frequency, damping_ratio=damping)
    return _Mount(section, Mounting(name, anchor=anchor), mass_ratio)


def _star(cfg: Config, start) -> list[tuple[float, float]]:
    """The tunings (omega_a, zeta_a), a star around `start` (the start first, so ties keep
    it); as many for every start."""
    omega, zeta = start
    tunings = [(omega, zeta)]
    tunings += [(omega * f, zeta) for f in cfg.anchor_frequency_factors if f != 1.0]
    tunings += [(omega, min(zeta * g, 0.99)) for g in cfg.anchor_damping_factors if g != 1.0]
    return tunings


def _tuning_mounts(cfg: Config, name, section, mass, start, mass_ratio) -> list[_Mount]:
    """The tuning candidates (`_star`) as mounts."""
    return [_tuned_mount(name, section, mass, frequency, damping, mass_ratio)
            for frequency, damping in _star(cfg, start)]


@dataclass(frozen=True)
class _Designs:
    """Every tuning's designs at one order: the candidates, the tool's failures, and each
    tuning's best margin speed (TuningCandidate records)."""

    candidates: list
    failures: list
    tunings: tuple


def _designs(mounts: list, units: list, order: int) -> _Designs:
    """The designs at `order` of every mount of `mounts` (the tunings of one mass), from
    each one's unit (`_synthesized`'s candidates and failures, in the order of `mounts`)."""
    candidates, failures, tunings = [], [], []
    for mount, (found, failed) in zip(mounts, units):
        candidates += found
        failures += failed
        anchor = mount.mounting.anchor
        best = max(found, key=lambda c: c.speeds.objective, default=None)
        if anchor is not None:
            tunings.append(TuningCandidate(
                frequency=anchor.frequency, damping_ratio=anchor.damping_ratio,
                critical_speed_margin=None if best is None else best.speeds.margin,
                searched_up_to=None if best is None else best.speeds.searched_up_to))
        logger.info("%s mass %s order %d: tuning %s: margin speed %s", mount.name,
                    mount.mass_ratio, order, None if anchor is None else
                    (anchor.frequency, anchor.damping_ratio),
                    None if best is None else best.speeds.objective)
    return _Designs(candidates, failures, tuple(tunings))


def _row(cfg: Config, designs: _Designs, order: int, tmd_best: float | None,
         extra: tuple = ()):
    """The row at `order`: the design with the highest margin speed among `designs` and the
    `extra` candidates (a proof mass's TMD start)."""
    candidates = list(designs.candidates) + list(extra)
    if not candidates:
        logger.info("order %d: no design (%s)", order, designs.failures)
        return None
    chosen = max(candidates, key=lambda c: c.speeds.objective)   # first of equals
    design, speeds, mount = chosen.design, chosen.speeds, chosen.mount
    comp = design.compensator
    rounded_comp, how = rounded_compensator(comp)
    anchor = mount.mounting.anchor
    rounded_mounting = dataclasses.replace(mount.mounting, anchor=_rounded_anchor(anchor))
    rounded = _loop_speeds(mount.section, rounded_comp, cfg.pinion_radius, rounded_mounting,
                           cfg.damping_margin)
    certified = (all(c.passed for c in design.certificates)
                 and max(design.spectral_abscissae) < 0.0)
    benefit = (None if tmd_best is None or speeds.margin is None
               else speeds.margin - tmd_best)
    return MountingRow(
        mounting=mount.name, mass_ratio=mount.mass_ratio, order=order,
        critical_speed=None if speeds.critical is None else float(speeds.critical.speed),
        critical_speed_margin=speeds.margin, kind=critical_kind(speeds.critical),
        searched_up_to=speeds.searched_up_to, top_speed=chosen.top_speed,
        index=float(design.index), certified=bool(certified), method=chosen.method,
        limit=chosen.limit, compensator=comp, flap_chord=float(cfg.flap_chord),
        pinion_radius=float(cfg.pinion_radius),
        anchor=None if anchor is None else AnchorTuning(
            mass=anchor.mass, frequency=anchor.frequency, damping_ratio=anchor.damping_ratio),
        conventions=mount.conventions, tmd_benefit=benefit,
        diagnostics=tuple(designs.failures), tunings=designs.tunings,
        motion=(_motion(cfg, mount.section, (comp.num, comp.den), mount.mounting)
                if mount.name == "proof" else ()),
        rounded=RoundedDesign(
            rounding=how, compensator=rounded_comp,
            critical_speed=None if rounded.critical is None else float(rounded.critical.speed),
            critical_speed_margin=rounded.margin, kind=critical_kind(rounded.critical)))


def _motion(cfg: Config, section, num_den, mounting) -> tuple:
    return tuple(MassMotion(**entry) for entry in mass_motion(
        section, num_den, cfg.pinion_radius, mounting, cfg.motion_speeds))


def _tmd_rows(cfg: Config, section: BridgeSection, ratio: float):
    """The TMD rows of one mass (flaps free, then locked) and their tuning grids."""
    rows, grids = [], []
    mass = ratio * section.deck.mass
    for flaps in ("free", "locked"):
        point, stages = tune(section, mass, flaps, coarse_ratios=cfg.tmd_frequency_ratios,
                             coarse_dampings=cfg.tmd_damping_ratios,
                             fine_count=cfg.tmd_fine_count, zeta_m=cfg.damping_margin)
        rows.append(TmdRow(
            mass_ratio=float(ratio),
            critical_speed=None if point.critical is None else float(point.critical.speed),
            critical_speed_margin=point.margin_speed, kind=critical_kind(point.critical),
            frequency=point.frequency, damping_ratio=point.damping_ratio, flaps=flaps,
            flap_chord=float(cfg.flap_chord), divergence_speed=float(point.divergence_speed),
            motion=_motion(cfg, section, None, Mounting("proof", anchor=AnchorParameters(
                mass=mass, frequency=point.frequency, damping_ratio=point.damping_ratio)))
            if flaps == "free" else ()))
        grids += [TuningGrid(mass_ratio=float(ratio), flaps=flaps, stage=stage,
                             frequency_ratios=tuple(map(float, ratios)),
                             damping_ratios=tuple(map(float, dampings)),
                             margin_speeds=tuple(tuple(p.margin_speed for p in line)
                                                 for line in points))
                  for stage, ratios, dampings, points in stages]
    return rows, grids


# -- the units of work: in parallel, saved ----------------------------------------------------
#: Version of the saved units (DIR/points): part of every key, so that a unit written by an
#: older version is computed again, not misread. Raise it whenever the stored form or the
#: meaning of its numbers changes.
STORE_SCHEMA = 1
#: The Config fields a design unit (`_synthesized`) depends on, beside its mounting, mass,
#: tuning, order and the section.
DESIGN_FIELDS = ("deck_file", "flap_chord", "pinion_radius", "damping_margin", "speed_spacing",
                 "resolution", "window_rounds", "shape_starts", "random_starts", "gamma_rtol",
                 "max_iter")
#: The Config fields a TMD unit (`_tmd_rows`) depends on, beside its mass and the section.
TMD_FIELDS = ("deck_file", "flap_chord", "pinion_radius", "damping_margin",
              "tmd_frequency_ratios", "tmd_damping_ratios", "tmd_fine_count", "motion_speeds")
#: BLAS threads of the study's arithmetic, wherever it runs (this process, joblib's workers
#: with cpu_count // n_jobs threads, a dask worker): a multi-threaded BLAS sums in another
#: order (the TMD's critical speeds moved by ~1e-13 m/s), and the result must not depend on
#: n_jobs or on the machine. One is also what the main job's process beside the designs has.
ONE_BLAS_THREAD = 1
#: The units' cost rank, dearest first, for the order in which they are handed to the
#: processes (the higher order first within a rank). CPU per design at 2 % and order 1 with
#: the default Config: anchor 26 s, proof mass 16 s, hinge 14 s; the ground's three orders
#: 20 s in all, a TMD tuning 4 s; orders 2 and 3 together cost 3.3-3.5 times order 1.
_COST_RANK = {"anchor": 0, "proof": 1, "hinge": 1, "ground": 2, "tmd": 3}


def _canonical(value):
    """Plain JSON values that identify `value` exactly: every number a float (its JSON text
    is the shortest repr that round-trips, so equal texts are equal doubles), sequences
    lists, mappings with string keys."""
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, (int, float, np.integer, np.floating)):
        return float(value)
    if isinstance(value, dict):
        return {str(k): _canonical(v) for k, v in value.items()}
    return [_canonical(v) for v in value]


def _unit_key(cfg: Config, section: BridgeSection, unit: str, fields: tuple, **what) -> str:
    """The store key of one unit: canonical JSON of the schema, the unit (`what`), the
    section's digest and the Config `fields` it depends on."""
    digest = hashlib.sha256(json.dumps(section.to_json_dict(), sort_keys=True)
                            .encode()).hexdigest()[:16]
    return json.dumps(_canonical({"schema": STORE_SCHEMA, "unit": unit, "section": digest,
                                  "config": {f: getattr(cfg, f) for f in fields}, **what}),
                      sort_keys=True)


def _design_key(cfg: Config, mount: _Mount, order: int, ceiling: float) -> str:
    anchor = mount.mounting.anchor
    return _unit_key(cfg, mount.section, "design", DESIGN_FIELDS, mounting=mount.name,
                     mass_ratio=mount.mass_ratio, order=order, ceiling=ceiling,
                     tuning=None if anchor is None else [anchor.frequency,
                                                         anchor.damping_ratio])


def _number(value):
    """A float as JSON: itself if finite, else its repr (nan, inf); `float` reads both."""
    return float(value) if math.isfinite(value) else repr(float(value))


def _design_unit(cfg: Config, mount: _Mount, order: int, ceiling: float) -> dict:
    """One design unit, `_synthesized`, in its saved form (`_read_design`)."""
    found, failures = _synthesized(cfg, mount, order, ceiling)
    return to_jsonable({"failures": list(failures), "candidates": [{
        "design": c.design.to_json_dict(), "top_speed": c.top_speed, "limit": c.limit,
        "method": c.method,
        "critical": None if c.speeds.critical is None else [
            _number(c.speeds.critical.speed), _number(c.speeds.critical.frequency)],
        "margin": None if c.speeds.margin is None else _number(c.speeds.margin),
        "searched_up_to": _number(c.speeds.searched_up_to)} for c in found]})


def _read_design(mount: _Mount, saved: dict) -> tuple[list, list]:
    """`_synthesized`'s (candidates, failures) from a design unit's saved form."""
    found = []
    for c in saved["candidates"]:
        critical = None if c["critical"] is None else FlutterPoint(*map(float, c["critical"]))
        speeds = _Speeds(critical, None if c["margin"] is None else float(c["margin"]),
                         float(c["searched_up_to"]))
        found.append(_Candidate(mount, PassiveDesign.from_json_dict(c["design"]),
                                float(c["top_speed"]), c["limit"], c["method"], speeds))
    return found, list(saved["failures"])


def _tmd_unit(cfg: Config, section: BridgeSection, ratio: float) -> dict:
    """One TMD unit, `_tmd_rows`, in its saved form (`_read_tmd`)."""
    rows, grids = _tmd_rows(cfg, section, ratio)
    return {"rows": [json.loads(r.model_dump_json()) for r in rows],
            "grids": [json.loads(g.model_dump_json()) for g in grids]}


def _read_tmd(saved: dict) -> tuple[list, list]:
    return ([TmdRow.model_validate_json(json.dumps(r)) for r in saved["rows"]],
            [TuningGrid.model_validate_json(json.dumps(g)) for g in saved["grids"]])


def _unit_call(position: int, function, args) -> tuple:
    """(position, ``function(*args)``) with BLAS on one thread, in whichever process it runs
    (`ONE_BLAS_THREAD`)."""
    with threadpool_limits(limits=ONE_BLAS_THREAD):
        return position, function(*args)


def _run_units(cfg: Config, units: list, store, step) -> list:
    """The saved form of every unit of `units` [(key, rank, function, args)], in their order:
    from `store` where it has the key, else computed in cfg.n_jobs processes, the lowest rank
    first, and saved there the moment it is done; ``step()`` after each unit."""
    values = [None] * len(units)
    todo = []
    for position, (key, rank, _, _) in enumerate(units):
        if store is not None and key in store:
            values[position] = store[key]
            step()
        else:
            todo.append((rank, position))
    todo.sort()                           # stable: equal ranks keep the serial order
    jobs = (delayed(_unit_call)(p, units[p][2], units[p][3]) for _, p in todo)
    for position, value in (Parallel(n_jobs=cfg.n_jobs, return_as="generator_unordered")(jobs)
                            if todo else ()):
        values[position] = value
        if store is not None:
            store[units[position][0]] = value
        step()
    return values


def run(cfg: Config, *, progress=None, store=None) -> MountingResult:
    """The study (module docstring); ``progress(done, total)`` after each unit of work.

    Parameters
    ----------
    cfg : Config
    progress : callable (done, total), optional
    store : mutable mapping str -> JSON-ready dict, optional
        The saved units (e.g. studies.common.PointStore): read where they are there, written
        as they are done.

    Raises
    ------
    InvalidConfigError
        A bad field of ``cfg`` (named).

    Notes
    -----
    BLAS runs on one thread throughout (`ONE_BLAS_THREAD`), so the numbers are the same
    whatever n_jobs and wherever the units run.
    """
    _check_config(cfg)
    with threadpool_limits(limits=ONE_BLAS_THREAD):
        return _run(cfg, progress, store)


def _run(cfg: Config, progress, store) -> MountingResult:
    wall = time.perf_counter()
    base = base_section(cfg.deck_file)
    section = design_section(base, cfg.flap_chord, PHYSICAL)
    ceiling = float(divergence_speed(ControlledSection(section)))
    ratios = tuple(sorted(float(r) for r in cfg.mass_ratios))
    orders = tuple(sorted(set(cfg.orders)))
    star = len(_star(cfg, (1.0, 0.5)))
    total = len(ratios) + len(orders) * (len({"ground", "hinge"} & set(cfg.mountings))
                                         + len({"anchor", "proof"} & set(cfg.mountings))
                                         * len(ratios) * star)
    done = 0

    def step():
        nonlocal done
        done += 1
        if progress is not None:
            progress(done, total)

    if progress is not None:
        progress(0, total)
    # the TMD tunings first: the proof masses' tuning starts from them
    tmd_units = [(_unit_key(cfg, section, "tmd", TMD_FIELDS, mass_ratio=ratio),
                  _COST_RANK["tmd"], _tmd_unit, (cfg, section, ratio)) for ratio in ratios]
    tmd_of = dict(zip(ratios, map(_read_tmd, _run_units(cfg, tmd_units, store, step))))
    # the flap designs: groups of (mounts, the rows' TMD speed, extra candidates), serial order
    groups = [([_Mount(section, Mounting(name), None)], None, ())
              for name in ("ground", "hinge") if name in cfg.mountings]
    default = deck_anchor(cfg.deck_file)
    for ratio in ratios:
        mass = ratio * section.deck.mass
        rows = tmd_of[ratio][0]
        tmd_best = max((r.critical_speed_margin for r in rows
                        if r.critical_speed_margin is not None), default=None)
        free = next(r for r in rows if r.flaps == "free")
        starts = {"anchor": ((default.frequency, default.damping_ratio) if default else
                             (section.deck.heave_frequency, 0.02)),
                  "proof": (free.frequency, free.damping_ratio)}
        tmd_start = _tmd_start(cfg, _tuned_mount("proof", section, mass, *starts["proof"], ratio),
                               ceiling)
        for name, start in starts.items():
            if name in cfg.mountings:
                extra = (tmd_start,) if name == "proof" and tmd_start is not None else ()
                groups.append((_tuning_mounts(cfg, name, section, mass, start, ratio),
                               tmd_best, extra))
    units = [(_design_key(cfg, mount, order, ceiling), (_COST_RANK[mount.name], -order),
              _design_unit, (cfg, mount, order, ceiling))
             for mounts, _, _ in groups for order in orders for mount in mounts]
    saved = iter(_run_units(cfg, units, store, step))
    rows = []
    for mounts, tmd_best, extra in groups:
        for order in orders:
            found = [_read_design(mount, next(saved)) for mount in mounts]
            row = _row(cfg, _designs(mounts, found, order), order, tmd_best, extra)
            rows += [] if row is None else [row]
    return MountingResult(ceiling=ceiling, damping_margin=float(cfg.damping_margin),
                          tmd_start_damping=TMD_START_DAMPING, mountings=tuple(rows),
                          tmd=tuple(r for ratio in ratios for r in tmd_of[ratio][0]),
                          tuning_grids=tuple(g for ratio in ratios for g in tmd_of[ratio][1]),
                          wall_time=time.perf_counter() - wall)


# -- figures ----------------------------------------------------------------------------------
def _best_by_ratio(result: MountingResult, name: str) -> tuple[list, list]:
    best = {}
    for row in result.mountings:
        if row.mounting == name and row.critical_speed_margin is not None:
            key = row.mass_ratio
            best[key] = max(best.get(key, -math.inf), row.critical_speed_margin)
    keys = sorted(k for k in best if k is not None)
    return keys, [best[k] for k in keys]


def report_section(result: MountingResult) -> list[str]:
    """Markdown lines of the main job's mounting section: each TMD row and each flap design,
    margin and exact critical speeds, and what the flaps add over the better TMD."""
    def speed(value) -> str:
        return "-" if value is None else f"{value:.2f}"

    lines = ["## Mountings (reduced form): flaps against a tuned mass damper", "",
             f"Critical speeds [m/s] with the damping margin zeta_m = "
             f"{100 * result.damping_margin:g} % and exact (the first crossing), physically "
             f"consistent model; ceiling: the static divergence with free flaps, "
             f"{result.ceiling:.2f} m/s. The full study (`python -m studies.mounting`) has "
             "every mass ratio, mounting and order 1-3, the tuning searched.", "",
             "| configuration | mass [% of m_d, each] | omega_a [rad/s], zeta_a | margin / "
             "exact [m/s] (kind) | over the better TMD [m/s] |", "|---|---|---|---|---|"]
    for t in result.tmd:
        lines.append(f"| TMD, flaps {t.flaps} | {100 * t.mass_ratio:g} | {t.frequency:.4f}, "
                     f"{t.damping_ratio:.3f} | {speed(t.critical_speed_margin)} / "
                     f"{speed(t.critical_speed)} ({t.kind}) | - |")
    for m in result.mountings:
        mass = "-" if m.mass_ratio is None else f"{100 * m.mass_ratio:g}"
        tuning = ("-" if m.anchor is None
                  else f"{m.anchor.frequency:.4f}, {m.anchor.damping_ratio:.3f}")
        benefit = "-" if m.tmd_benefit is None else f"{m.tmd_benefit:+.2f}"
        lines.append(f"| flaps, {m.mounting}, order {m.order} | {mass} | {tuning} | "
                     f"{speed(m.critical_speed_margin)} / {speed(m.critical_speed)} "
                     f"({m.kind}) | {benefit} |")
    return lines


def plot(result: MountingResult, out: Path) -> list[Path]:
    """DIR/mounting.png (margin critical speed against mass ratio, the best order per
    mounting) and DIR/tmd_tuning.png (the TMD grids), from the result alone."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    figure, axis = plt.subplots(figsize=(6.6, 4.6))
    for name, style in (("proof", "o-C0"), ("anchor", "s-C1")):
        x, y = _best_by_ratio(result, name)
        axis.plot([100 * v for v in x], y, style[:-2], color=style[-2:],
                  label=f"flaps on a {'proof mass' if name == 'proof' else 'ground anchor'}")
    for flaps, style in (("free", "v--"), ("locked", "^--")):
        rows = sorted((r for r in result.tmd if r.flaps == flaps), key=lambda r: r.mass_ratio)
        axis.plot([100 * r.mass_ratio for r in rows],
                  [math.nan if r.critical_speed_margin is None else r.critical_speed_margin
                   for r in rows], style, color="C3" if flaps == "free" else "C4",
                  label=f"TMD, flaps {flaps}")
    for name, color, label in (("ground", "k", "inertial ground (no mass)"),
                               ("hinge", "C2", "hinge network (no mass)")):
        speeds = [r.critical_speed_margin for r in result.mountings
                  if r.mounting == name and r.critical_speed_margin is not None]
        if speeds:
            axis.axhline(max(speeds), color=color, ls="-.", lw=0.9, label=label)
    axis.axhline(result.ceiling, color="0.5", ls=":", lw=1.0,
                 label=f"static divergence ceiling {result.ceiling:.2f} m/s")
    axis.set(xscale="log", xlabel="each mass / deck mass per metre [%]",
             ylabel=f"critical speed, damping margin {100 * result.damping_margin:g} % [m/s]",
             title="Flaps on each mounting against a TMD of the same mass")
    axis.grid(True, lw=0.3, which="both")
    axis.legend(fontsize=7, loc="best")
    figure.tight_layout()
    paths = [out / "mounting.png"]
    figure.savefig(paths[0], dpi=130)
    plt.close(figure)

    fine = [g for g in result.tuning_grids if g.stage == "fine"] or list(result.tuning_grids)
    if fine:
        figure, axes = plt.subplots(1, len(fine), figsize=(3.2 * len(fine), 3.2), squeeze=False)
        for axis, grid in zip(axes[0], fine):
            values = np.array([[math.nan if v is None else v for v in line]
                               for line in grid.margin_speeds])
            mesh = axis.pcolormesh(grid.damping_ratios, grid.frequency_ratios, values,
                                   shading="nearest")
            figure.colorbar(mesh, ax=axis, label="margin speed [m/s]")
            axis.set(xlabel="zeta_a", ylabel="omega_a / omega_h",
                     title=f"{100 * grid.mass_ratio:g} %, flaps {grid.flaps}")
        figure.tight_layout()
        paths.append(out / "tmd_tuning.png")
        figure.savefig(paths[1], dpi=110)
        plt.close(figure)
    return paths


# -- CLI --------------------------------------------------------------------------------------
def _list_of(kind, what):
    def parse(text: str):
        import argparse
        try:
            values = tuple(kind(v) for v in text.split(","))
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a comma list of {what}, got "
                                             f"{text!r}") from None
        return values
    return parse


def _fmt(value, digits=2) -> str:
    return "none" if value is None else f"{value:.{digits}f}"


@cli
def main(argv=None) -> int:
    parser = base_parser(__doc__.splitlines()[0])
    parser.add_argument("--deck", type=str, default=None, help="TOML deck file")
    parser.add_argument("--mass-ratios", type=_list_of(float, "mass ratios (fractions of m_d)"),
                        default=None, help="each mass over the deck's mass per metre, a comma "
                                           "list of fractions (default 0.005,0.01,0.02,0.05,0.1)")
    parser.add_argument("--orders", type=_list_of(int, "integers"), default=None,
                        help="orders of Y per channel (default 1,2,3)")
    parser.add_argument("--mountings", type=_list_of(str, "mountings"), default=None,
                        help=f"the flap mountings designed, a comma list of {','.join(MOUNTINGS)} "
                             "(default all; the TMD rows always)")
    parser.add_argument("--reduced", action="store_true",
                        help="the main job's reduced form (reduced_config): a proof mass of "
                             "2 %%, order 1, at the TMD's tuning, against the TMD")
    parser.add_argument("--damping-margin", type=float, default=None,
                        help=f"zeta_m of the margin speeds (default {DEFAULT_DAMPING_MARGIN})")
    add_sweep_arguments(parser)
    args = parser.parse_args(argv)
    configure_logging(args.verbose)
    cfg = (quick_config(args.deck) if args.quick else reduced_config(args.deck) if args.reduced
           else Config(deck_file=args.deck))
    changes = {k: v for k, v in (("mass_ratios", args.mass_ratios), ("orders", args.orders),
                                 ("mountings", args.mountings),
                                 ("damping_margin", args.damping_margin)) if v is not None}
    cfg = dataclasses.replace(cfg, n_jobs=args.jobs, **changes)
    _check_config(cfg)
    args.out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    with sweep_backend(args.scheduler), progress_bar("mounting units") as progress:
        result = run(cfg, progress=progress, store=PointStore(args.out / "points"))
    write_study(args.out, result, lambda d: plot(result, d), cfg,
                wall_time=time.perf_counter() - start)
    (args.out / TABLE_FILE).write_text(markdown_tables(result) + "\n")
    print(f"static divergence ceiling {result.ceiling:.2f} m/s; damping margin "
          f"{100 * result.damping_margin:g} %")
    for row in result.tmd:
        print(f"TMD {100 * row.mass_ratio:g} % flaps {row.flaps}: margin "
              f"{_fmt(row.critical_speed_margin)} m/s, exact {_fmt(row.critical_speed)} m/s "
              f"({row.kind}), omega_a {row.frequency:.4f} rad/s, zeta_a {row.damping_ratio:.4f}")
    for row in result.mountings:
        mass = "-" if row.mass_ratio is None else f"{100 * row.mass_ratio:g} %"
        print(f"{row.mounting} {mass} order {row.order}: margin "
              f"{_fmt(row.critical_speed_margin)} m/s, exact {_fmt(row.critical_speed)} m/s "
              f"({row.kind}), index {row.index:.4g}, {row.method}, rounded "
              f"{_fmt(row.rounded.critical_speed_margin)} m/s, over the TMD "
              f"{_fmt(row.tmd_benefit)} m/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
