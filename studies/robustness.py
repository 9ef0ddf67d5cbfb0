"""How good a passive network can be, and how robust it is (issue 11, items 1-4 and 6).

    python -m studies.robustness --out DIR [--samples N] [--seed S] [--quick] [--deck NAME|FILE]
        [--geometry-from FIRST_ORDER/result.json] [-v]

At the headline first-order geometry (flap chord 1.5180 m, r = 1.0 m, paper conventions, the
README's for the paper's deck; ``--geometry-from`` takes it from a first-order design study's
result instead, as the main job does, see `geometry_of`):

* ``lower_bound``: per design speed U_i the unstructured optimum inf_K ||(I + P_i K)^-1||_inf
  bracketed by synth.sensitivity_lower_bound (Chen's bound from the RHP poles and zeros) and
  synth.sensitivity_upper_estimate (mixsyn; each in its own process with a time limit, null
  when it does not finish), with every design's per-speed norm beside them (``design_norms``).
* ``by_order``: symmetric passive designs of order 1..4 at that geometry and at r = 5 m
  (chord 1.5330 m), each warm-started from the order below, and their gap to max_i lower and
  max_i upper ("the price of passivity").
* ``margins``: per design the margins guaranteed by its index (synth.guaranteed_margins) and
  its worst balanced disk margin over its plants (synth.disk_margin).
* ``monte_carlo``: seeded samples of the deck and flap parameters (mass, inertia, heave and
  pitch frequencies +-5 %, structural damping ratios 0-1 %, flap frequency +-10 %, air
  density +-5 %, uniform); per sample and design the closed-loop critical speed (divergence
  or flutter) and the index over the U_i below the sample's own divergence speed (free
  flaps; with the design's springs for a design that has them). Every sample is saved under
  DIR/samples as it finishes, so a rerun resumes. The designs: "open loop", "paper",
  "headline order 1", "headline order 2", "robust" and SPRING_NAME.
* ``spring_design`` (only with samples): the Monte Carlo's design with springs to ground,
  Y = K/s + Y0, first order at the headline geometry under Config.spring_conventions (the
  physically consistent model, where a rack spring supports the deck), the pitch support
  share at most Config.max_support_share (studies.passive_design.spring_variant). Without
  springs every design's first instability is the sample's free-flap divergence, which no
  network with finite Y(0) moves; with them the stable fraction can move.
* ``robust_design`` (only with samples): a first-order symmetric design at the headline
  geometry, synthesised over the nominal plants plus plants of *training* samples (a
  parameter stream of its own, never the Monte Carlo's, which stay fresh), each at the U_i
  below that sample's own free-flap divergence speed. A cutting plane picks the plants:
  starting from the nominal headline design, every round adds the training plants with the
  largest ||S||_inf (unstable first) and redesigns warm started, until the worst training
  index stops falling. Saved in the same store as the samples, so a rerun does not redo it.
  Its Monte Carlo entry "robust" is compared with "headline order 1" on the same samples;
  its ``nominal_cost`` is what that costs in nominal index.

Issue 11's other items live in the design studies: the continuous index (item 0,
studies.designs.continuous_index, every design's ``index_continuous``) and the speed margin
(item 5, ``--speed-margin``, studies.passive_design).
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import logging
import math
import numbers
import sys
import time
import warnings
from collections.abc import Callable, MutableMapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from models import ControlledSection, is_stable, plant_coefficients
from synth import (NotStabilizingError, PassiveCompensator, PassiveDesign, SolverFailedError,
                   disk_margin, guaranteed_margins, sensitivity_lower_bound, sensitivity_norms,
                   sensitivity_upper_estimate, synthesize)
from synth.certify.limits import rhp_poles, rhp_zeros

from . import passive_design
from .common import (PointStore, add_deck_argument, base_parser, check_support_share, cli,
                     configure_logging, positive_integer, progress_bar, write_study)
from .designs import (PAPER_DESIGN, PAPER_SPEEDS, Conventions, base_section,
                      closed_loop_critical_speed, design_mounting, design_section,
                      divergence_or_none, first_instability, lag_compensator, plant_family,
                      sweep_end)
from .exceptions import InvalidConfigError
from .records import (AddedPlant, BracketRow, CertificateSummary, DesignEntry, DesignNorms,
                      DesignStudyResult, Diagnostics, Geometry, GuaranteedMargins, MarginRow,
                      MonteCarloDesign, MonteCarloSummary, OrderRow, Quantiles, RobustDesign,
                      RobustnessResult, Spread, WorstDiskMargin, critical_kind, read_result)

logger = logging.getLogger(__name__)

__all__ = ["Config", "geometry_of", "quick_config", "run", "plot", "main", "sample_parameters",
           "training_parameters", "training_plants", "bracket", "order_sweep", "margins",
           "monte_carlo", "robust_design", "spring_design", "SCHEMA", "ROBUST_SCHEMA"]

#: Version of the saved samples' content; a change makes a rerun compute them again.
SCHEMA = 2
#: Version of the saved robust design's content (its store record), likewise. 2: the
#: RobustDesign record of studies.records (typed margins and added plants, no stored
#: nominal_cost), so that no record of the hand-written codecs is misread. 3: each
#: certificate names the tests that decided it (method).
ROBUST_SCHEMA = 3

#: The second entropy word of the training stream: its samples are drawn from
#: SeedSequence(entropy=[seed, TRAINING_STREAM], spawn_key=(index,)), the Monte Carlo's
#: from SeedSequence(entropy=seed, spawn_key=(index,)): different pools for every index
#: of the same seed, so no training sample is an evaluation sample (nor a child of one).
TRAINING_STREAM = 1

#: The cutting plane of robust_design stops when a round lowers the worst training index by
#: less than this fraction, or when the design's worst training plant is already in its set
#: to this fraction (then the design is also the minimax design over every training plant).
#: 1e-3 of an index near 1.6 is below the spread of the index over the samples by far.
ROBUST_RTOL = 1e-3

#: The sampled spread (issue 11 item 4): relative half-widths of uniform factors, and the
#: range of the structural damping ratios.
SPREAD = {"mass": 0.05, "inertia": 0.05, "heave_frequency": 0.05, "pitch_frequency": 0.05,
          "air_density": 0.05, "flap_frequency": 0.10, "damping_ratio": [0.0, 0.01]}


@dataclass(frozen=True)
class Config:
    """Every knob; the headline geometry and the paper's speeds and conventions by default."""

    deck_file: str | None = None
    flap_chord: float = 1.5180        # [m] headline first-order design (README)
    pinion_radius: float = 1.0        # [m]
    #: The second geometry of the order sweep: the r <= 5 m first-order design (README).
    other_geometry: tuple = (5.0, 1.5330)   # (pinion radius, flap chord) [m]
    speeds: tuple = PAPER_SPEEDS
    orders: tuple = (1, 2, 3, 4)
    samples: int = 1000
    seed: int = 0
    jobs: int = 2
    conventions: Conventions = field(default_factory=Conventions)
    #: int >= 1. Training samples of the robust design (training_parameters; the Monte
    #: Carlo's samples are never among them). The cutting plane makes the design nearly
    #: the minimax one over their plants, so what it bounds is roughly the 1 - 1/(n + 1)
    #: quantile of the index on fresh samples (a scenario argument, heuristic for this
    #: non-convex problem): 30 aims just above the 95 % quantile it is judged by.
    robust_training_samples: int = 30
    #: int >= 1. Round cap of the cutting plane (a design per round). On the paper's deck it
    #: stops by ROBUST_RTOL after 2-3 rounds; reaching the cap warns, converged=False.
    robust_rounds: int = 5
    #: int >= 1. Training plants added to the design's set per round: the ones with the
    #: largest ||S||_inf under the current design (unstable ones first). A few keep every
    #: synthesis small (14 nominal plants plus at most rounds x this).
    robust_plants_per_round: int = 3
    #: The spring design of the Monte Carlo (only with samples): first order, Y = K/s + Y0,
    #: at the headline geometry under these conventions (the physically consistent model,
    #: where a rack spring supports the deck and can move divergence; on the paper's
    #: mounting, torque only, it only lowers it), the spring bounded by this pitch support
    #: share (studies.passive_design.spring_variant, as the design studies' variant).
    spring_conventions: Conventions = field(
        default_factory=lambda: Conventions("physical", "ground"))
    max_support_share: float = 0.1


def geometry_of(study: DesignStudyResult) -> dict:
    """The Config fields of a first-order design study's geometry: ``flap_chord`` and
    ``pinion_radius`` of its headline, ``other_geometry`` (r, chord) of its widest bound's
    design (what the defaults copy from the README for the paper's deck)."""
    headline = study.headline
    widest = max(study.by_radius_bound, key=lambda e: e.pinion_radius_bound)
    return {"flap_chord": headline.flap_chord, "pinion_radius": headline.pinion_radius,
            "other_geometry": (widest.pinion_radius, widest.flap_chord)}


def quick_config(deck_file: str | None = None, *, seed: int = 0, samples: int = 8) -> Config:
    """A reduced run: orders 1-2, 8 samples; the robust design from 8 training samples in
    at most 2 rounds of 2 plants."""
    return Config(deck_file=deck_file, orders=(1, 2), samples=samples, seed=seed,
                  robust_training_samples=8, robust_rounds=2, robust_plants_per_round=2)


def _check_config(cfg: Config) -> None:
    """Validate the Monte Carlo's and the robust design's knobs once, at run's entry."""
    for name, low in (("samples", 0), ("seed", 0), ("robust_training_samples", 1),
                      ("robust_rounds", 1), ("robust_plants_per_round", 1)):
        value = getattr(cfg, name)
        if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < low:
            raise InvalidConfigError(f"Config.{name}: expected an integer >= {low}, "
                                     f"got {value!r}")
    check_support_share(cfg.max_support_share, "Config.max_support_share")


# --- 1. the bracket ---------------------------------------------------------------------

def _upper_estimate(plant) -> float | None:
    """synth.sensitivity_upper_estimate, or None where no H-infinity controller was found."""
    try:
        return sensitivity_upper_estimate(plant)
    except SolverFailedError as error:
        # recorded as a null upper estimate in the result; an internal event, not news
        logger.debug("no upper estimate: %s", error)
        return None


def bracket(plants, speeds) -> tuple[BracketRow, ...]:
    """The lower bound and upper estimate of the unstructured optimum per plant."""
    uppers = [_upper_estimate(p) for p in plants]
    return tuple(BracketRow(wind_speed=float(u), lower=sensitivity_lower_bound(p), upper=up,
                            rhp_poles=len(rhp_poles(p)), rhp_zeros=len(rhp_zeros(p)))
                 for u, p, up in zip(speeds, plants, uppers))


# --- 2. index versus order --------------------------------------------------------------

def order_sweep(plants, orders, pinion_radius: float, flap_chord: float,
                rows: tuple[BracketRow, ...]) -> list[tuple[OrderRow, object]]:
    """Symmetric passive designs of each order, warm-started from the order below."""
    max_lower = max(r.lower for r in rows)
    uppers = [r.upper for r in rows]
    max_upper = None if any(u is None for u in uppers) else max(uppers)
    out, previous = [], None
    for order in orders:
        design = synthesize(plants, order=order, initial=previous)
        previous = design.compensator
        logger.info("r = %g m, order %d: index %.5f", pinion_radius, order, design.index)
        out.append((OrderRow(order=order, pinion_radius_bound=float(pinion_radius),
                             flap_chord=float(flap_chord), index=float(design.index),
                             gap_to_lower=float(design.index / max_lower - 1.0),
                             gap_to_upper=None if max_upper is None
                             else float(design.index / max_upper - 1.0),
                             converged=bool(design.converged),
                             iterations=int(design.iterations),
                             compensator=design.compensator), design))
    return out


# --- 3. margins -------------------------------------------------------------------------

def margins(name: str, plants, speeds, comp, pinion_radius: float, flap_chord: float) -> MarginRow:
    """Guaranteed margins of the index and the worst disk margin over `plants` (both None
    where the index is inf: a loop is unstable, its disk margin alpha 0)."""
    norms, _ = sensitivity_norms(plants, comp, method="exact")
    gamma = float(np.max(norms))
    guaranteed = disk = None
    if math.isfinite(gamma):
        margin = guaranteed_margins(gamma)
        guaranteed = GuaranteedMargins(gain_margin=float(margin.gain_margin),
                                       lower_gain_margin=float(margin.lower_gain_margin),
                                       phase_margin=float(margin.phase_margin))
        disks = [disk_margin(p, comp) for p in plants]
        worst = int(np.argmin([d.alpha for d in disks]))
        least = disks[worst]
        disk = WorstDiskMargin(alpha=float(least.alpha),
                               gain_interval=tuple(float(g) for g in least.gain_interval),
                               phase_margin=float(least.phase_margin),
                               frequency=float(least.frequency),
                               wind_speed=float(speeds[worst]))
    return MarginRow(name=name, pinion_radius=float(pinion_radius),
                     flap_chord=float(flap_chord), index=gamma, guaranteed=guaranteed,
                     disk=disk)


# --- 4. Monte Carlo ---------------------------------------------------------------------

def sample_parameters(seed: int, index: int) -> dict:
    """Sample `index` of the run seeded `seed`: its own numpy Generator (the SeedSequence
    child `index` of `seed`), so a sample is the same whichever others are drawn."""
    return _draw(np.random.SeedSequence(entropy=seed, spawn_key=(index,)))


def training_parameters(seed: int, index: int) -> dict:
    """Training sample `index` of the robust design of the run seeded `seed`: the same
    distribution as sample_parameters, from the stream [seed, TRAINING_STREAM], so it is
    independent of every Monte Carlo sample."""
    return _draw(np.random.SeedSequence(entropy=[seed, TRAINING_STREAM], spawn_key=(index,)))


def _draw(sequence: np.random.SeedSequence) -> dict:
    """One draw of the SPREAD (the order of the draws is part of the saved samples)."""
    rng = np.random.default_rng(sequence)
    factor = {k: float(rng.uniform(1.0 - SPREAD[k], 1.0 + SPREAD[k]))
              for k in ("mass", "inertia", "heave_frequency", "pitch_frequency", "air_density",
                        "flap_frequency")}
    low, high = SPREAD["damping_ratio"]
    damping = {k: float(rng.uniform(low, high))
               for k in ("heave_damping_ratio", "pitch_damping_ratio", "flap_damping_ratio")}
    return {"factors": factor, "damping": damping}


def _sampled_base(base, parameters):
    f, z = parameters["factors"], parameters["damping"]
    deck = base.deck
    return base.with_deck(
        mass=deck.mass * f["mass"], inertia=deck.inertia * f["inertia"],
        heave_frequency=deck.heave_frequency * f["heave_frequency"],
        pitch_frequency=deck.pitch_frequency * f["pitch_frequency"],
        air_density=deck.air_density * f["air_density"],
        heave_damping_ratio=z["heave_damping_ratio"],
        pitch_damping_ratio=z["pitch_damping_ratio"]).with_flaps(
        frequency=base.flaps.frequency * f["flap_frequency"], damping_ratio=z["flap_damping_ratio"])


def _below_divergence(sampled, chord, radius, speeds, conventions, deck_file, springs=None):
    """The section at `chord` and its mounting (on a mass: the deck file's [anchor], else the
    default for the sampled deck: studies.designs.design_mounting), its divergence speed
    (None: none) with free flaps or, given ``springs`` (N/m per rack), with those rack
    springs (the static limit of a design that has them: no network passes it), the U_i
    below it and their plants."""
    section = design_section(sampled, chord, conventions)
    mounting = design_mounting(conventions, section, deck_file)
    diverge = divergence_or_none(section, approximation="quartic", rack_stiffness=springs,
                                 pinion_radius=radius, mounting=mounting)
    below = [float(u) for u in speeds if diverge is None or u < diverge]
    return (section, mounting, diverge, below,
            plant_family(section, below, radius, mounting))


def _evaluate_sample(base, parameters, designs, speeds, deck_file) -> dict:
    """Per design: critical speed and kind, divergence speed (with the design's springs to
    ground, if it has any), index below divergence."""
    sampled = _sampled_base(base, parameters)
    out = {}
    for name, comp, radius, chord, conventions in designs:
        springs = None if comp is None or comp.springs is None else comp.springs
        section, mounting, diverge, below, plants = _below_divergence(
            sampled, chord, radius, speeds, conventions, deck_file, springs)
        if comp is None:
            point = first_instability(plant_coefficients(
                ControlledSection(section, pinion_radius=radius, mounting=mounting)).A,
                upper=sweep_end(section, None, radius, mounting))
            index = 1.0 if all(is_stable(np.linalg.eigvals(np.asarray(p.A)))
                               for p in plants) else math.inf
        else:
            point = closed_loop_critical_speed(section, comp, radius, mounting)
            index = float(np.max(sensitivity_norms(plants, comp, method="exact")[0])) \
                if plants else math.inf
        out[name] = {"critical_speed": None if point is None else point.speed,
                     "kind": critical_kind(point), "divergence_speed": diverge,
                     "index": None if not math.isfinite(index) else index}
    return out


def _quantiles(values) -> Quantiles:
    """The 5, 50 and 95 % sample quantiles of ``values`` (None counts as inf)."""
    values = np.asarray([math.inf if v is None else v for v in values], dtype=float)
    return Quantiles(**{f"q{q:02d}": float(np.quantile(values, q / 100.0,
                                                        method="inverted_cdf"))
                        for q in (5, 50, 95)})


def _store_key(cfg: Config, designs, index: int) -> str:
    described = [(n, None if c is None else c.to_json_dict(), r, ch, dataclasses.astuple(cv))
                 for n, c, r, ch, cv in designs]
    digest = hashlib.sha256(json.dumps(
        {"deck": cfg.deck_file, "speeds": list(cfg.speeds), "designs": described},
        sort_keys=True).encode()).hexdigest()[:16]
    return f"robustness-sample:v{SCHEMA}:{digest}:seed{cfg.seed}:{index}"


def monte_carlo(cfg: Config, designs, *, store: MutableMapping | None = None,
                progress: Callable[[int, int], None] | None = None) -> MonteCarloSummary:
    """The Monte Carlo of item 4 over `designs` [(name, comp or None, r, chord, conventions)].

    Samples already in `store` are read back, the others computed (joblib, cfg.jobs
    processes) and saved there the moment each finishes.
    """
    from joblib import Parallel, delayed

    base = base_section(cfg.deck_file)
    store = {} if store is None else store
    keys = [_store_key(cfg, designs, i) for i in range(cfg.samples)]
    missing = [i for i, k in enumerate(keys) if k not in store]
    logger.info("Monte Carlo: %d samples, %d saved", cfg.samples, cfg.samples - len(missing))
    done = cfg.samples - len(missing)
    if progress is not None:
        progress(done, cfg.samples)
    tasks = (delayed(_evaluate_sample)(base, sample_parameters(cfg.seed, i), designs,
                                       cfg.speeds, cfg.deck_file) for i in missing)
    results = Parallel(n_jobs=cfg.jobs, return_as="generator")(tasks) if missing else []
    for i, value in zip(missing, results):
        store[keys[i]] = {"index": i, "parameters": sample_parameters(cfg.seed, i),
                          "designs": value}
        done += 1
        if progress is not None:
            progress(done, cfg.samples)
    records = [store[k]["designs"] for k in keys]
    summaries = []
    top = max(cfg.speeds)
    for name, _, radius, chord, conventions in designs:
        rows = [r[name] for r in records]
        critical = [math.inf if r["critical_speed"] is None else r["critical_speed"] for r in rows]
        summaries.append(MonteCarloDesign(
            name=name, pinion_radius=float(radius), flap_chord=float(chord),
            conventions=conventions,
            critical_speed_quantiles=_quantiles(critical),
            index_quantiles=_quantiles([r["index"] for r in rows]),
            stable_fraction=float(np.mean([c > top for c in critical])),
            divergence_fraction=float(np.mean([r["kind"] == "divergence" for r in rows])),
            critical_speeds=tuple(map(float, critical)),
            indices=tuple(math.inf if r["index"] is None else float(r["index"])
                          for r in rows)))
    headline = designs[0][0]
    divergence = [r[headline]["divergence_speed"] for r in records]
    return MonteCarloSummary(samples=cfg.samples, seed=cfg.seed,
                             spread=Spread(**{**SPREAD,
                                              "damping_ratio": tuple(SPREAD["damping_ratio"])}),
                             divergence_speed_quantiles=_quantiles(divergence),
                             designs=tuple(summaries))


# --- 5. the robust design ------------------------------------------------------------------

def training_plants(cfg: Config) -> list[tuple[int, float, object]]:
    """The robust design's training plants [(training sample, U [m/s], plant)]: per
    training sample (training_parameters(cfg.seed, i), i < cfg.robust_training_samples)
    the headline geometry's plant at every U_i below that sample's own free-flap
    divergence speed (as the Monte Carlo's index)."""
    base = base_section(cfg.deck_file)
    out = []
    for i in range(cfg.robust_training_samples):
        sampled = _sampled_base(base, training_parameters(cfg.seed, i))
        _, _, _, below, plants = _below_divergence(sampled, cfg.flap_chord, cfg.pinion_radius,
                                                   cfg.speeds, cfg.conventions, cfg.deck_file)
        out += [(i, u, p) for u, p in zip(below, plants)]
    return out


def _robust_key(cfg: Config, headline: PassiveCompensator) -> str:
    """The store key of the robust design: a digest of everything it depends on."""
    digest = hashlib.sha256(json.dumps(
        {"deck": cfg.deck_file, "speeds": [float(u) for u in cfg.speeds],
         "flap_chord": cfg.flap_chord, "pinion_radius": cfg.pinion_radius,
         "conventions": dataclasses.asdict(cfg.conventions), "spread": SPREAD,
         "headline": headline.to_json_dict(), "rtol": ROBUST_RTOL,
         "training_samples": cfg.robust_training_samples, "rounds": cfg.robust_rounds,
         "plants_per_round": cfg.robust_plants_per_round},
        sort_keys=True).encode()).hexdigest()[:16]
    return f"robust-design:v{ROBUST_SCHEMA}:{digest}:seed{cfg.seed}"


def _worst_norms(plants, comp) -> np.ndarray:
    """||S||_inf of every plant under `comp` (exact; inf where the loop is unstable)."""
    if not plants:
        return np.zeros(0)
    return np.asarray(sensitivity_norms(plants, comp, method="exact")[0], dtype=float)


def _redesign(plants, initial: PassiveCompensator) -> PassiveDesign:
    """synthesize over `plants`, warm started from `initial` where it stabilises them all,
    else from synth's own stabilising start."""
    try:
        return synthesize(plants, order=1, initial=initial)
    except NotStabilizingError as error:
        logger.info("robust design: the previous design does not stabilise a new plant "
                    "(%s); starting from synth.initial_compensator", error)
        return synthesize(plants, order=1)


def robust_design(cfg: Config, plants, headline: PassiveDesign, *,
                  store: MutableMapping | None = None) -> RobustDesign:
    """The robust first-order design of issue 11 item 4 (see the module docstring).

    Parameters
    ----------
    cfg : Config
        The geometry (flap_chord, pinion_radius, conventions), speeds, deck, seed and the
        robust_* knobs.
    plants : list of control.StateSpace
        The nominal plants at cfg.speeds (headline geometry).
    headline : PassiveDesign
        The nominal headline first-order design over `plants`: the start of the cutting
        plane and the reference of ``nominal_cost``.
    store : mutable mapping, optional
        Where the design is saved under a key naming its inputs; a design found there is
        returned without any synthesis.

    Returns
    -------
    RobustDesign
        The design of the round with the lowest worst training index (the nominal headline
        design itself if no round beats it).

    Notes
    -----
    A scenario design by cutting planes. With T the training plants and S_k the set of
    round k (S_0 empty), design K_k = argmin over passive K of max ||S||_inf over the
    nominal plants and S_k (synth.synthesize from K_{k-1}), and w_k = max over T of
    ||S||_inf under K_k. Stop when w_k <= index(K_k) (1 + ROBUST_RTOL): the worst training
    plant is no worse than the set's, so K_k is also a minimax design over the nominal
    plants and all of T; or when w_k >= w_{k-1} (1 - ROBUST_RTOL): the worst training
    index stopped falling. Else S_{k+1} adds the robust_plants_per_round plants of T with
    the largest norm under K_k.
    """
    key = _robust_key(cfg, headline.compensator)
    if store is not None and key in store:
        logger.info("robust design: read back from the store")
        # through JSON: a strict record reads a stored list as a tuple only from JSON
        return RobustDesign.model_validate_json(json.dumps(store[key]))
    start = time.perf_counter()
    training = training_plants(cfg)
    logger.info("robust design: %d training plants from %d samples", len(training),
                cfg.robust_training_samples)
    family = [p for _, _, p in training]
    current, chosen = headline, []
    history: list[float] = []
    best = None
    stopped = False
    for round_ in range(cfg.robust_rounds + 1):
        norms = _worst_norms(family, current.compensator)
        worst = float(np.max(norms)) if len(norms) else 1.0
        previous = history[-1] if history else math.inf
        history.append(worst)
        logger.info("robust design, round %d: index over its %d plants %.5f, worst training "
                    "index %.5f", round_, len(plants) + len(chosen), current.index, worst)
        if best is None or worst < best[0]:
            best = (worst, current, tuple(chosen))
        # an infinite worst (an unstable training plant) has not stopped falling
        if worst <= current.index * (1.0 + ROBUST_RTOL) or (
                math.isfinite(worst) and worst >= previous * (1.0 - ROBUST_RTOL)):
            stopped = True
            break
        if round_ == cfg.robust_rounds:
            break
        # unstable plants (inf) first, then by norm; a stable sort keeps the plant order
        ranked = [int(j) for j in np.argsort(-norms, kind="stable") if int(j) not in chosen]
        chosen = chosen + ranked[:cfg.robust_plants_per_round]
        current = _redesign(list(plants) + [family[j] for j in chosen], current.compensator)
    if not stopped:
        warnings.warn(f"robust design: the worst training index still fell after "
                      f"{cfg.robust_rounds} rounds (last {history[-2]:.5f} -> "
                      f"{history[-1]:.5f}); raise Config.robust_rounds", stacklevel=2)
    worst, design, chosen = best
    index = float(np.max(_worst_norms(plants, design.compensator)))
    result = RobustDesign(
        index=index, compensator=design.compensator, pinion_radius=float(cfg.pinion_radius),
        flap_chord=float(cfg.flap_chord), conventions=cfg.conventions,
        certificate=CertificateSummary.of(design.certificates),
        gamma_history=tuple(map(float, design.gamma_history)),
        iterations=int(design.iterations), converged=bool(stopped and design.converged),
        diagnostics=Diagnostics.of(design), headline_index=float(headline.index),
        seed=cfg.seed, training_samples=cfg.robust_training_samples, training_index=worst,
        training_index_history=tuple(history), rounds=len(history) - 1,
        plants=len(plants) + len(chosen),
        added_plants=tuple(AddedPlant(sample=training[j][0], wind_speed=float(training[j][1]))
                           for j in chosen),
        wall_time=time.perf_counter() - start)
    logger.info("robust design: nominal index %.5f (%+.2f %% on the headline's %.5f), worst "
                "training index %.5f, %d plants", index, 100 * result.nominal_cost,
                headline.index, worst, result.plants)
    if store is not None:
        store[key] = json.loads(result.model_dump_json())
    return result


# --- 6. the spring design ------------------------------------------------------------------

#: Version of the saved spring design's content (its store record). 2: the DesignEntry
#: record of studies.records, so that no entry of the hand-written codecs is misread. 3: each
#: certificate names the tests that decided it (method), the refinement its local optima.
SPRING_SCHEMA = 3

#: Its name in the Monte Carlo and the margins.
SPRING_NAME = "headline order 1, springs"


def spring_design(cfg: Config, *, store: MutableMapping | None = None):
    """The Monte Carlo's design with springs to ground (Config.spring_conventions, the pitch
    support share bounded by Config.max_support_share): studies.passive_design.spring_variant
    at the headline geometry, first order, the design studies' tolerances. Saved in `store`
    under a key naming its inputs. A DesignEntry, or the VariantFailure saying why there is
    none (then the Monte Carlo goes without it)."""
    conventions = cfg.spring_conventions
    key = "spring-design:v{}:{}".format(SPRING_SCHEMA, hashlib.sha256(json.dumps(
        {"deck": cfg.deck_file, "speeds": [float(u) for u in cfg.speeds],
         "flap_chord": cfg.flap_chord, "pinion_radius": cfg.pinion_radius,
         "conventions": dataclasses.asdict(conventions), "share": cfg.max_support_share,
         "point_schema": passive_design.POINT_SCHEMA},
        sort_keys=True).encode()).hexdigest()[:16])
    if store is not None and key in store:
        return DesignEntry.model_validate_json(json.dumps(store[key]))
    design_cfg = passive_design.Config(
        order=1, deck_file=cfg.deck_file, speeds=tuple(cfg.speeds),
        radius_bounds=(cfg.pinion_radius,), headline_bound=cfg.pinion_radius,
        spring_search=False, max_support_share=cfg.max_support_share)
    entry = passive_design.spring_variant(
        design_cfg, {"flap_chord": cfg.flap_chord, "pinion_radius": cfg.pinion_radius},
        conventions, None)
    if store is not None and isinstance(entry, DesignEntry):
        store[key] = json.loads(entry.model_dump_json())
    return entry


# --- the study --------------------------------------------------------------------------

def run(cfg: Config, *, store: MutableMapping | None = None,
        progress: Callable[[int, int], None] | None = None) -> RobustnessResult:
    """Items 1-4 (see the module docstring); `store` keeps the Monte Carlo samples and the
    robust design (built only with cfg.samples > 0).

    Raises
    ------
    InvalidConfigError
        A Monte Carlo or robust-design knob out of range (the message names it).
    """
    _check_config(cfg)
    start = time.perf_counter()
    base = base_section(cfg.deck_file)
    conv = cfg.conventions
    section = design_section(base, cfg.flap_chord, conv)
    plants = plant_family(section, cfg.speeds, cfg.pinion_radius,
                          design_mounting(conv, section, cfg.deck_file))
    logger.info("bracket at r = %g m, chord %g m", cfg.pinion_radius, cfg.flap_chord)
    rows = bracket(plants, cfg.speeds)
    headline = order_sweep(plants, cfg.orders, cfg.pinion_radius, cfg.flap_chord, rows)

    other_r, other_chord = cfg.other_geometry
    other_section = design_section(base, other_chord, conv)
    other_plants = plant_family(other_section, cfg.speeds, other_r,
                                design_mounting(conv, other_section, cfg.deck_file))
    # the gap at r = 5 m is to the lower bound there (the upper estimates only at the headline)
    other_rows = tuple(BracketRow(wind_speed=float(u), lower=sensitivity_lower_bound(p),
                                  upper=None, rhp_poles=len(rhp_poles(p)),
                                  rhp_zeros=len(rhp_zeros(p)))
                       for u, p in zip(cfg.speeds, other_plants))
    other = order_sweep(other_plants, cfg.orders, other_r, other_chord, other_rows)

    robust = None
    if cfg.samples > 0:
        nominal = next((d for r, d in headline if r.order == 1), None)
        if nominal is None:     # cfg.orders without 1: the headline design made for it
            nominal = synthesize(plants, order=1)
        robust = robust_design(cfg, plants, nominal, store=store)
    springs = spring_design(cfg, store=store) if cfg.samples > 0 else None

    paper = lag_compensator()
    named = [("paper", paper)] + [(f"headline order {r.order}", r.compensator)
                                  for r, _ in headline]
    named += [] if robust is None else [("robust", robust.compensator)]
    design_norms = tuple(DesignNorms(name=n, per_speed_norm=tuple(
        float(v) for v in sensitivity_norms(plants, c, method="exact")[0])) for n, c in named)

    paper_section = design_section(base, PAPER_DESIGN["flap_chord"], conv)
    paper_plants = plant_family(paper_section, cfg.speeds, PAPER_DESIGN["pinion_radius"],
                                design_mounting(conv, paper_section, cfg.deck_file))
    margin_rows = [margins("paper", paper_plants, cfg.speeds, paper,
                           PAPER_DESIGN["pinion_radius"], PAPER_DESIGN["flap_chord"])]
    margin_rows += [margins(f"headline order {r.order}", plants, cfg.speeds, r.compensator,
                            cfg.pinion_radius, cfg.flap_chord) for r, _ in headline]
    margin_rows += [margins(f"r {other_r:g} order {r.order}", other_plants, cfg.speeds,
                            r.compensator, other_r, other_chord) for r, _ in other]
    if robust is not None:
        margin_rows.append(margins("robust", plants, cfg.speeds, robust.compensator,
                                   cfg.pinion_radius, cfg.flap_chord))
    if isinstance(springs, DesignEntry):
        spring_section = design_section(base, cfg.flap_chord, springs.conventions)
        spring_plants = plant_family(spring_section, cfg.speeds, cfg.pinion_radius,
                                     design_mounting(springs.conventions, spring_section,
                                                     cfg.deck_file))
        margin_rows.append(margins(SPRING_NAME, spring_plants, cfg.speeds, springs.compensator,
                                   cfg.pinion_radius, cfg.flap_chord))

    mc = None
    if cfg.samples > 0:
        mc_designs = [("open loop", None, cfg.pinion_radius, cfg.flap_chord, conv),
                      ("paper", paper, PAPER_DESIGN["pinion_radius"], PAPER_DESIGN["flap_chord"],
                       conv)]
        mc_designs += [(f"headline order {r.order}", r.compensator, cfg.pinion_radius,
                        cfg.flap_chord, conv) for r, _ in headline if r.order <= 2]
        mc_designs.append(("robust", robust.compensator, cfg.pinion_radius, cfg.flap_chord,
                           conv))
        if isinstance(springs, DesignEntry):
            mc_designs.append((SPRING_NAME, springs.compensator, cfg.pinion_radius,
                               cfg.flap_chord, springs.conventions))
        # the first design names the chord of the divergence quantiles: the headline's
        mc = monte_carlo(cfg, mc_designs[2:3] + mc_designs[:2] + mc_designs[3:], store=store,
                         progress=progress)
    return RobustnessResult(
        geometry=Geometry(flap_chord=float(cfg.flap_chord),
                          pinion_radius=float(cfg.pinion_radius)),
        conventions=conv, wind_speeds=tuple(float(u) for u in cfg.speeds), lower_bound=rows,
        design_norms=design_norms,
        by_order=tuple(r for r, _ in headline) + tuple(r for r, _ in other),
        margins=tuple(margin_rows), monte_carlo=mc, wall_time=time.perf_counter() - start,
        robust_design=robust, spring_design=springs)


def plot(result: RobustnessResult, out: Path) -> list[Path]:
    """The bracket versus U with the designs' per-speed norms; critical-speed histograms."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    paths = []
    speeds = [r.wind_speed for r in result.lower_bound]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(speeds, [r.lower for r in result.lower_bound], "k-", lw=2, label="lower bound (any K)")
    ax.plot(speeds, [np.nan if r.upper is None else r.upper for r in result.lower_bound], "k--",
            lw=2, label="upper estimate (H-infinity)")
    for d in result.design_norms:
        ax.plot(speeds, [v if math.isfinite(v) else np.nan for v in d.per_speed_norm], "o-",
                ms=3,
                label=d.name)
    ax.set_xlabel("wind speed U [m/s]")
    ax.set_ylabel("||S||_inf")
    ax.set_title(f"r = {result.geometry.pinion_radius:g} m, "
                 f"chord {result.geometry.flap_chord:g} m")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    paths.append(out / "bracket.png")
    fig.savefig(paths[-1], dpi=120, bbox_inches="tight")
    plt.close(fig)
    if result.monte_carlo is not None:
        fig, ax = plt.subplots(figsize=(7, 4.5))
        for d in result.monte_carlo.designs:
            values = [v for v in d.critical_speeds if math.isfinite(v)]
            ax.hist(values, bins=30, histtype="step", lw=1.5, label=d.name)
        ax.axvline(max(result.wind_speeds), color="k", ls=":", label="top design speed")
        ax.set_xlabel("closed-loop critical speed [m/s]")
        ax.set_ylabel("samples")
        ax.set_title(f"Monte Carlo, {result.monte_carlo.samples} samples")
        ax.legend(fontsize=8)
        paths.append(out / "critical_speed_histogram.png")
        fig.savefig(paths[-1], dpi=120, bbox_inches="tight")
        plt.close(fig)
        paths.append(_index_histogram(result, out / "index_histogram.png", plt))
    return paths


def _index_histogram(result: RobustnessResult, path: Path, plt) -> Path:
    """The index below divergence over the samples per design without springs (the open
    loop's is 1 or inf; the spring design's, a static sensitivity near its divergence, is
    of another scale: in the result and the report), the 95 % quantiles dotted; unstable
    samples counted in the legend."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for d in result.monte_carlo.designs:
        if d.name in ("open loop", SPRING_NAME):
            continue
        values = [v for v in d.indices if math.isfinite(v)]
        unstable = len(d.indices) - len(values)
        if not values:
            continue
        line = ax.hist(values, bins=30, histtype="step", lw=1.5,
                       label=d.name + (f" ({unstable} unstable)" if unstable else ""))[2][0]
        q95 = d.index_quantiles.q95
        if math.isfinite(q95):
            ax.axvline(q95, color=line.get_edgecolor(), ls=":", lw=1.5)
    if result.robust_design is not None:
        robust = result.robust_design
        ax.set_title(f"Monte Carlo, {result.monte_carlo.samples} samples; robust design: "
                     f"nominal index {robust.index:.4f} ({100 * robust.nominal_cost:+.2f} %)")
    else:
        ax.set_title(f"Monte Carlo, {result.monte_carlo.samples} samples")
    ax.set_xlabel("index over the U_i below the sample's divergence speed (dotted: 95 %)")
    ax.set_ylabel("samples")
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path


def _seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {text!r}")
    return value


def _quantile_text(q: Quantiles) -> str:
    return f"5 % {q.q05:.4g}, 50 % {q.q50:.4g}, 95 % {q.q95:.4g}"


@cli
def main(argv=None) -> int:
    parser = base_parser(__doc__.splitlines()[0])
    parser.add_argument("--samples", type=positive_integer, default=None,
                        help="Monte Carlo samples (default 1000; 8 with --quick)")
    parser.add_argument("--seed", type=_seed, default=0, help="seed of the samples (default 0)")
    add_deck_argument(parser)
    parser.add_argument("--jobs", type=int, default=2, help="processes (default 2)")
    parser.add_argument("--geometry-from", type=Path, default=None, metavar="RESULT.json",
                        help="a first-order design study's result.json (e.g. DIR/first_order/"
                             "result.json of the main job): its headline and widest-bound "
                             "geometries (default: the README's, for the paper's deck)")
    args = parser.parse_args(argv)
    configure_logging(args.verbose)
    if args.deck is not None:
        base_section(args.deck)     # a bad deck file fails here, before any work
    if args.quick:
        cfg = quick_config(args.deck, seed=args.seed,
                           **({} if args.samples is None else {"samples": args.samples}))
    else:
        cfg = Config(deck_file=args.deck, seed=args.seed,
                     samples=1000 if args.samples is None else args.samples)
    cfg = dataclasses.replace(cfg, jobs=max(args.jobs, 1))
    if args.geometry_from is not None:
        cfg = dataclasses.replace(cfg, **geometry_of(
            read_result(DesignStudyResult, args.geometry_from)))
    out = Path(args.out)
    store = PointStore(out / "samples")
    start = time.perf_counter()
    with progress_bar("samples") as progress:
        result = run(cfg, store=store, progress=progress)
    write_study(out, result, lambda d: plot(result, d), cfg,
                wall_time=time.perf_counter() - start)
    top = max(r.lower for r in result.lower_bound)
    print(f"max_i lower bound {top:.4f}; by order: "
          + ", ".join(f"r {r.pinion_radius_bound:g} n{r.order} {r.index:.4f}"
                      for r in result.by_order))
    if result.monte_carlo is not None:
        for d in result.monte_carlo.designs:
            print(f"{d.name}: critical {_quantile_text(d.critical_speed_quantiles)}, index "
                  f"{_quantile_text(d.index_quantiles)}, stable {d.stable_fraction:.3f}")
    robust = result.robust_design
    if robust is not None:
        print(f"robust design: nominal index {robust.index:.4f} (headline order 1 "
              f"{robust.headline_index:.4f}, cost {100 * robust.nominal_cost:+.2f} %), "
              f"worst training index {robust.training_index:.4f} over "
              f"{robust.training_samples} training samples, {robust.plants} plants, "
              f"{robust.rounds} rounds")
    return 0


if __name__ == "__main__":
    sys.exit(main())
