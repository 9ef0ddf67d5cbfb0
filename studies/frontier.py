"""The flutter-speed frontier: the highest top design speed a certified passive network reaches.

    python -m studies.frontier --out DIR [--deck NAME|FILE] [--quick] [--order N]
                               [--flap-chord C] [--pinion-radius R] [--jobs N] [-v]

At one geometry (both flap chords ``flap_chord``, pinions of radius ``pinion_radius``) and
the physically consistent model (flap inertia "physical", mounting "ground", errata
E3/E4), the study finds the highest top design speed U_top with a certified design, i.e. a
symmetric passive compensator, certified positive real, with every closed loop stable at the
design speeds U_i = 4, 9, ... below U_top plus U_top itself, by the critical-speed search of
studies.top_speed (synth.max_stabilized_parameter: bisection on U_top with phase 1, which
asks whether a stabilising positive-real compensator exists, to ``resolution``; then the
convex-concave loop's design at the highest success). Each row's range of U_top ends just
below the static divergence its springs allow (below) and is searched first in the
``window`` below that end. This is done

* without springs (finite Y(0): the network exerts no static force, so the static
  divergence of the deck with free flaps bounds it), and
* with a spring to ground on each rack (Y = K/s + Y0, synthesize(springs=True)), K bounded
  by the equal rack spring with pitch support share 0.02, 0.05, 0.1, 0.2
  (studies.designs.max_spring_for_share): how much of the deck's own pitch stiffness the
  springs may add.

Each row also records the speed margin it makes possible, U_top / max U_i - 1 with max U_i
the deck's top default design speed: the largest ``--speed-margin`` of the design studies
(studies.first_order, second_order) that a design of the row's kind meets at this geometry
(their plant set with a margin, U_i and U_m, is the frontier's at U_top = U_m).

For each frontier design the result records its index, its closed-loop first instability
(``critical``: quartic C, the first instability from 4 m/s to its ``searched_up_to``
(studies.designs.sweep_end) by the exact crossing test, studies.designs.first_instability;
kind divergence if the crossing eigenvalue is real, flutter otherwise), its
springs (``spring_stiffness``) and their
support shares. Beside it, the same springs as a plain support, with the network's dampers
removed (Y = K/s on both racks): its first unstable speed (``support_only``, quartic C,
the same crossing test on the same range), the highest U_top at which that
support alone is stable at every design speed; the difference is what the network adds.
On the paper's mounting, torque only (conventions "paper", "paper"), the frontier without springs is
computed too, with the open-loop divergence speed of the deck with each row's rack spring,
which only lowers it there (a spring pulls the flaps, not the deck).

A phase-1 failure means phase 1 found no stabilising compensator, not a proof that none
exists; a search that fails for numerical reasons is recorded as a failure of the tool
(the row's ``search.limited_by`` "tool_failure") and reported. The proof comes from
statics: a passive network acts statically only through its springs K <= max_spring, so
no design is stable above the open-loop divergence speed of the deck with springs
max_spring on the racks (on the mounting "ground" it rises with K; each row's
``divergence_speed``), which is where each row's search ends; each row says what limits
it (``search.limited_by``, ``search.limit``). On the default deck phase 1 stabilises every
row up to that end, so every frontier is the statics' bound to the resolution.

DIR/result.json is studies.records.FrontierResult (its JSON Schema in DIR/schema.json); the
top design speed U_top is ``top_speed`` there. DIR/frontier.png shows U_top against the
support share (the network frontier, the support alone, and the static divergence of the
deck with the springs); DIR/meta.json the configuration.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from joblib import Parallel, delayed

from models import ControlledSection, divergence_speed
from synth import PassiveCompensator
from synth.loop.convex_concave import GAMMA_RTOL, MAX_ITER
from synth.start.stabilize import RANDOM_STARTS, SHAPE_STARTS

from .common import (add_deck_argument, add_sweep_arguments, base_parser, cli, configure_logging,
                     positive_integer, positive_number, progress_bar, sweep_backend, write_study)
from .designs import (SPEED_START, SPEED_STEP, Conventions, base_section,
                      closed_loop_critical_speed, design_mounting, design_section,
                      first_instability,
                      design_speeds, divergence_or_none, max_spring_for_share,
                      loop_coefficients, support_shares, sweep_end)
from .records import (CriticalPoint, FrontierResult, FrontierRow, PaperCouplingFrontier,
                      QuarticSpringRow, SupportShares, TopSpeedSearch)
from .top_speed import TopSpeedOutcome, TopSpeedProblem, bridge_plants, search_top_speed

logger = logging.getLogger(__name__)

__all__ = ["Config", "quick_config", "run", "plot", "main", "top_design_speeds",
           "search_row", "speed_margin_of", "PHYSICAL", "PAPER"]

#: The physically consistent model (errata E3 flap inertia, E4 grounded reaction).
PHYSICAL = Conventions("physical", "ground")

#: The paper-literal model: printed flap inertia, the paper's mounting (torque only).
PAPER = Conventions("paper", "paper")

#: A design speed within this of U_top [m/s] is U_top itself.
SPEED_TOL = 1e-9

#: Phase 1's shape starts and random starts per trial in the quick frontier (one of each:
#: on the default deck the first shape start already stabilises wherever a design exists).
QUICK_STARTS = 1


@dataclass(frozen=True)
class Config:
    """Every knob of the frontier.

    deck_file : optional shipped deck name or TOML file (models.load_deck); None = Akashi-Kaikyo
        defaults.
    flap_chord, pinion_radius : the geometry [m] (default: the paper's chord and the
        headline bound r = 1 m; the main job passes its headline design's geometry).
    order : compensator order per channel (with springs it counts the pole at s = 0:
        order 1 is K/s + c).
    shares : bounds on the springs' pitch support share (studies.designs.support_shares).
    window : each row's search starts in the range this far below its end [m/s] (the end:
        its static divergence, or highest_top; studies.top_speed).
    resolution : the bisection's final bracket [m/s].
    lowest_top, highest_top : the range of U_top searched [m/s]; highest_top None: the end of
        the critical-speed sweeps of the row that can reach highest (studies.designs.
        sweep_end of its section with its largest springs: 1.75 times the static divergence
        speed that bounds every design of the row). Each row's range ends at its static
        divergence where that is lower.
    speed_start, speed_spacing : design speeds U_i = speed_start + k speed_spacing below
        U_top, plus U_top [m/s] (the paper's 4, 9, 14, ...).
    gamma_rtol, max_iter : stopping rule of the loop at each row's U_top (synthesize's
        defaults).
    shape_starts, random_starts : phase 1's starts per trial (synth.stabilize's defaults).
    paper_coupling : also the frontier without springs under the paper's conventions.
    n_jobs : parallel processes for the rows' searches (joblib, one row per process).
    """

    deck_file: str | None = None
    flap_chord: float = 1.5579
    pinion_radius: float = 1.0
    order: int = 1
    shares: tuple = (0.02, 0.05, 0.1, 0.2)
    window: float = 5.0
    resolution: float = 0.5
    lowest_top: float = SPEED_START
    highest_top: float | None = None
    speed_start: float = SPEED_START
    speed_spacing: float = SPEED_STEP
    gamma_rtol: float = GAMMA_RTOL
    max_iter: int = MAX_ITER
    shape_starts: int = SHAPE_STARTS
    random_starts: int = RANDOM_STARTS
    paper_coupling: bool = True
    n_jobs: int = 2


def quick_config(deck_file: str | None = None, **geometry) -> Config:
    """A reduced run for CI and the quick main job (about 12 s of CPU).

    What it reduces: two shares (0.05, 0.1) instead of four; a window of 2 m/s and a
    resolution of 1 m/s instead of 5 and 0.5; every other design speed (4, 14, 24, ...
    below U_top, plus U_top) instead of every one; phase 1 from one shape and one random
    start instead of three each; the loop stopped at gamma_rtol 1e-2 or 10 iterations. On
    the default deck phase 1 stabilises every row up to its range's end, just below the
    static divergence, as in the full frontier (the range's end moves with the resolution:
    0.01 m/s below it instead of 0.005); its indices are not converged. ``geometry``: any
    other field of Config (e.g. flap_chord, pinion_radius, order, n_jobs).
    """
    return Config(deck_file=deck_file, shares=(0.05, 0.1), window=2.0, resolution=1.0,
                  speed_spacing=2 * SPEED_STEP, gamma_rtol=1e-2, max_iter=10,
                  shape_starts=QUICK_STARTS, random_starts=QUICK_STARTS, **geometry)


def _check_config(cfg: Config) -> None:
    """Validate once at the public entry; the message names the field."""
    def positive(name):
        value = getattr(cfg, name)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
                math.isfinite(value) and value > 0):
            raise ValueError(f"Config.{name}: expected a positive finite number, got {value!r}")

    for name in ("flap_chord", "pinion_radius", "window", "resolution", "lowest_top",
                 "speed_start", "speed_spacing", "gamma_rtol"):
        positive(name)
    if cfg.highest_top is not None:
        positive("highest_top")
    for name in ("order", "max_iter", "n_jobs", "shape_starts", "random_starts"):
        value = getattr(cfg, name)
        least = 0 if name.endswith("_starts") else 1
        if isinstance(value, bool) or not isinstance(value, int) or (
                value < least and not (name == "n_jobs" and value == -1)):
            raise ValueError(f"Config.{name}: expected an integer >= {least}, got {value!r}")
    if cfg.shape_starts + cfg.random_starts < 1:
        raise ValueError(f"Config.shape_starts, random_starts: expected at least one phase-1 "
                         f"start, got {cfg.shape_starts} and {cfg.random_starts}")
    if not all(isinstance(s, (int, float)) and math.isfinite(s) and s > 0
               for s in cfg.shares):
        raise ValueError(f"Config.shares: expected positive finite shares, got {cfg.shares!r}")
    if cfg.highest_top is not None and not cfg.lowest_top < cfg.highest_top:
        raise ValueError(f"Config.lowest_top: expected below highest_top {cfg.highest_top}, "
                         f"got {cfg.lowest_top}")


def top_design_speeds(top_speed: float, speed_start: float = SPEED_START,
                      speed_spacing: float = SPEED_STEP) -> tuple[float, ...]:
    """The design speeds of a top speed U_top [m/s]: speed_start + k speed_spacing below
    U_top, then U_top (4, 9, ..., 64, 69 for U_top = 69 m/s: the paper's U_i)."""
    speeds = []
    u = speed_start
    while u < top_speed - SPEED_TOL:
        speeds.append(float(u))
        u = speed_start + speed_spacing * len(speeds)
    return tuple(speeds) + (float(top_speed),)


@dataclass(frozen=True)
class _RowSpec:
    conventions: Conventions
    share: float
    max_spring: float | None
    springs: bool


@dataclass(frozen=True)
class _RowTask:
    """One row's search, with everything a worker process needs (picklable)."""

    deck_file: str | None
    conventions: tuple
    flap_chord: float
    pinion_radius: float
    problem: TopSpeedProblem


def search_row(task: _RowTask) -> TopSpeedOutcome:
    """The highest U_top of one row (studies.top_speed.search_top_speed at the row's
    geometry and conventions): its record and its verified design."""
    conventions = Conventions(*task.conventions)
    section = design_section(base_section(task.deck_file), task.flap_chord, conventions)
    mounting = design_mounting(conventions, section, task.deck_file)
    return search_top_speed(bridge_plants(section, task.pinion_radius, mounting), task.problem)


def _search(cfg: Config, highest: float, specs: list[_RowSpec], divergences: list[float],
            progress) -> list[TopSpeedOutcome]:
    """Every row's search, up to at most ``highest`` and its static divergence [m/s], one
    row per worker process (joblib)."""
    points = top_design_speeds(highest, cfg.speed_start, cfg.speed_spacing)
    tasks = [_RowTask(deck_file=cfg.deck_file, conventions=dataclasses.astuple(spec.conventions),
                      flap_chord=cfg.flap_chord, pinion_radius=cfg.pinion_radius,
                      problem=TopSpeedProblem(
                          order=cfg.order, springs=spec.springs, max_spring=spec.max_spring,
                          points=points, lower=float(cfg.lowest_top), upper=highest,
                          window=float(cfg.window), resolution=float(cfg.resolution),
                          static_divergence=divergence, gamma_rtol=cfg.gamma_rtol,
                          max_iter=cfg.max_iter, shape_starts=cfg.shape_starts,
                          random_starts=cfg.random_starts))
             for spec, divergence in zip(specs, divergences)]
    outcomes = []
    if progress is not None:
        progress(0, len(tasks))
    for spec, outcome in zip(specs, Parallel(n_jobs=cfg.n_jobs, return_as="generator")(
            delayed(search_row)(task) for task in tasks)):
        logger.info("%s share %g: U_top %s m/s (%s)", spec.conventions, spec.share,
                    outcome.record.top_speed, outcome.record.limited_by)
        outcomes.append(outcome)
        if progress is not None:
            progress(len(outcomes), len(tasks))
    return outcomes


def _spring_network(springs) -> PassiveCompensator:
    """Y_j = K_j / s on every rack: springs to ground and nothing else (Y_j = 0 for K_j = 0,
    the common factor s cancelled by PassiveCompensator)."""
    return PassiveCompensator(num=tuple((float(k),) for k in springs),
                              den=tuple((1.0, 0.0) for _ in springs))


def _static_divergence(section, springs, pinion_radius, mounting) -> float:
    """Quartic-C divergence with the rack springs [m/s]; inf where there is none."""
    speed = divergence_or_none(section, approximation="quartic", rack_stiffness=list(springs),
                               pinion_radius=pinion_radius, mounting=mounting)
    return math.inf if speed is None else speed


def speed_margin_of(top_speed: float | None, max_design_speed: float) -> float | None:
    """The speed margin a frontier makes possible, top_speed / max_design_speed - 1 [-]
    (None without a design): the largest ``--speed-margin`` of a design study with top
    design speed ``max_design_speed`` [m/s] that a design of the row's kind meets at this
    geometry, to the frontier's resolution."""
    return None if top_speed is None else top_speed / max_design_speed - 1.0


def _bound(spec: _RowSpec) -> tuple[float, float]:
    """The row's largest springs on both racks [N/m per metre] (zeros without springs)."""
    return (float(spec.max_spring or 0.0),) * 2


def _row(cfg: Config, spec: _RowSpec, outcome: TopSpeedOutcome, top_speed: float) -> FrontierRow:
    """A row's frontier design evaluated, and its springs alone as a support; its speed
    margin over ``top_speed``, the deck's top default design speed [m/s]."""
    radius = cfg.pinion_radius
    section = design_section(base_section(cfg.deck_file), cfg.flap_chord, spec.conventions)
    mounting = design_mounting(spec.conventions, section, cfg.deck_file)
    found = outcome.design
    design = None if found is None else found.compensator
    critical, springs, shares = None, (), None
    if design is not None:
        critical = CriticalPoint.of(closed_loop_critical_speed(section, design, radius,
                                                               mounting),
                                    sweep_end(section, design.springs, radius, mounting))
        springs = tuple(float(k) for k in design.springs)
        shares = SupportShares(**support_shares(section, springs, radius, mounting))
    support = springs if spec.springs and design is not None else _bound(spec)
    network = _spring_network(support)
    end = sweep_end(section, support, radius, mounting)
    alone = first_instability(loop_coefficients(section, network, radius, mounting), upper=end)
    return FrontierRow(
        share=float(spec.share), max_spring_stiffness=spec.max_spring,
        springs_allowed=spec.springs, search=outcome.record,
        index=math.inf if found is None else float(found.index),
        converged=found is not None and bool(found.converged),
        compensator=design, critical=critical, spring_stiffness=springs,
        support_shares=shares, support_only_spring_stiffness=tuple(map(float, support)),
        support_only=CriticalPoint.of(alone, end),
        speed_margin=speed_margin_of(outcome.record.top_speed, top_speed))


def _highest_top(cfg: Config, base, specs: list[_RowSpec]) -> float:
    """Config.highest_top, or where it is None the largest `sweep_end` over the rows (each
    row's section with its spring bound on every rack): no design of a row is stable past
    its static divergence, which that end lies well beyond."""
    if cfg.highest_top is not None:
        return float(cfg.highest_top)
    sections = [design_section(base, cfg.flap_chord, spec.conventions) for spec in specs]
    return max(sweep_end(section, (float(spec.max_spring or 0.0),) * 2, cfg.pinion_radius,
                         design_mounting(spec.conventions, section, cfg.deck_file))
               for spec, section in zip(specs, sections))


def run(cfg: Config, *, progress=None) -> FrontierResult:
    """The frontiers (see the module docstring); ``progress(done, total)`` after each round.

    Raises
    ------
    ValueError
        A bad field of ``cfg`` (named).
    models.exceptions.ModelError
        A deck or geometry the models reject (e.g. overlapping flaps).
    """
    _check_config(cfg)
    wall = time.perf_counter()
    base = base_section(cfg.deck_file)
    top_speed = float(design_speeds(base)[-1])
    physical = design_section(base, cfg.flap_chord, PHYSICAL)
    shares = tuple(sorted(float(s) for s in cfg.shares))
    specs = [_RowSpec(PHYSICAL, 0.0, None, False)] + [
        _RowSpec(PHYSICAL, s, max_spring_for_share(
            physical, s, cfg.pinion_radius, design_mounting(PHYSICAL, physical, cfg.deck_file)),
            True)
        for s in shares]
    if cfg.paper_coupling:
        specs.append(_RowSpec(PAPER, 0.0, None, False))
    highest = _highest_top(cfg, base, specs)
    if not cfg.lowest_top < highest:
        raise ValueError(f"Config.lowest_top: expected below the highest top speed "
                         f"{highest:g} m/s, got {cfg.lowest_top}")
    divergences = [_static_divergence(section, _bound(spec), cfg.pinion_radius,
                                      design_mounting(spec.conventions, section, cfg.deck_file))
                   for spec, section in ((spec, design_section(base, cfg.flap_chord,
                                                               spec.conventions))
                                         for spec in specs)]
    outcomes = _search(cfg, highest, specs, divergences, progress)
    rows = [_row(cfg, spec, outcome, top_speed) for spec, outcome in zip(specs, outcomes)]
    paper = None
    if cfg.paper_coupling:
        section = design_section(base, cfg.flap_chord, PAPER)
        mounting = design_mounting(PAPER, section, cfg.deck_file)
        paper = PaperCouplingFrontier(
            conventions=PAPER, no_springs=rows[-1],
            divergence_speed=_static_divergence(section, (0.0, 0.0), cfg.pinion_radius,
                                                mounting),
            divergence_with_rack_spring=tuple(
                QuarticSpringRow(spring_stiffness=spec.max_spring,
                                 divergence_speed=_static_divergence(
                                     section, (spec.max_spring,) * 2, cfg.pinion_radius,
                                     mounting))
                for spec in specs[1:len(shares) + 1]))
    return FrontierResult(
        conventions=PHYSICAL, flap_chord=float(cfg.flap_chord),
        pinion_radius=float(cfg.pinion_radius), order=cfg.order,
        search=TopSpeedSearch(window=float(cfg.window), resolution=float(cfg.resolution),
                              lowest=float(cfg.lowest_top), highest=highest,
                              speed_start=float(cfg.speed_start),
                              speed_spacing=float(cfg.speed_spacing),
                              gamma_rtol=float(cfg.gamma_rtol), max_iter=cfg.max_iter,
                              shape_starts=cfg.shape_starts,
                              random_starts=cfg.random_starts),
        divergence_speed=divergence_speed(ControlledSection(physical)),
        no_springs=rows[0], by_share=tuple(rows[1:len(shares) + 1]), paper_coupling=paper,
        wall_time=time.perf_counter() - wall)


def plot(result: FrontierResult, out: Path) -> list[Path]:
    """U_top against the springs' pitch support share (0: no springs), from the result."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def value(x):
        return math.nan if x is None or not math.isfinite(x) else x

    rows = (result.no_springs,) + tuple(result.by_share)
    shares = [row.share for row in rows]
    figure, axis = plt.subplots(figsize=(6.4, 4.4))
    axis.plot(shares, [value(r.top_speed) for r in rows], "o-", color="C0",
              label="certified passive network (frontier U_top)")
    axis.plot(shares, [value(r.divergence_speed) for r in rows], ":", color="C2",
              label="static divergence with the springs (open loop)")
    axis.plot(shares, [value(r.support_only.speed) for r in rows], "s--", color="C1",
              label="springs alone, no network (first unstable speed)")
    paper = result.paper_coupling
    if paper is not None and paper.no_springs.top_speed is not None:
        axis.axhline(paper.no_springs.top_speed, color="k", ls="-.", lw=0.8,
                     label="paper's torque-only coupling, no springs")
    axis.axhline(result.divergence_speed, color="0.5", ls="--", lw=0.8,
                 label="divergence, free flaps")
    axis.set(xlabel="pitch support share of the rack springs (0: no springs)",
             ylabel="top design speed U_top [m/s]",
             title=(f"Frontier, order {result.order}, chord {result.flap_chord:g} m, "
                    f"r = {result.pinion_radius:g} m"))
    axis.grid(True, lw=0.3)
    axis.legend(fontsize=7, loc="best")
    figure.tight_layout()
    path = Path(out) / "frontier.png"
    figure.savefig(path, dpi=130)
    plt.close(figure)
    return [path]


def _format(speed) -> str:
    return "none" if speed is None else f"{speed:.2f} m/s"


def _format_margin(row: FrontierRow) -> str:
    return "none" if row.speed_margin is None else f"{100 * row.speed_margin:+.2f} %"


@cli
def main(argv=None) -> int:
    parser = base_parser(__doc__.splitlines()[0])
    add_deck_argument(parser)
    parser.add_argument("--order", type=positive_integer, default=1,
                        help="compensator order per channel (default 1)")
    parser.add_argument("--flap-chord", type=positive_number("m"), default=Config.flap_chord,
                        help=f"both flap chords [m] (default {Config.flap_chord})")
    parser.add_argument("--pinion-radius", type=positive_number("m"), default=Config.pinion_radius,
                        help=f"pinion radius r [m] (default {Config.pinion_radius})")
    add_sweep_arguments(parser)
    args = parser.parse_args(argv)
    configure_logging(args.verbose)
    geometry = {"flap_chord": args.flap_chord, "pinion_radius": args.pinion_radius,
                "order": args.order, "n_jobs": args.jobs}
    cfg = (quick_config(args.deck, **geometry) if args.quick
           else Config(deck_file=args.deck, **geometry))
    args.out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    with sweep_backend(args.scheduler), progress_bar("frontier rows") as progress:
        result = run(cfg, progress=progress)
    write_study(args.out, result, lambda d: plot(result, d), cfg,
                wall_time=time.perf_counter() - start, scheduler=args.scheduler)
    top = design_speeds(base_section(args.deck))[-1]
    print(f"free flaps diverge at {result.divergence_speed:.2f} m/s; frontier without "
          f"springs: U_top {_format(result.no_springs.top_speed)}, speed margin "
          f"{_format_margin(result.no_springs)} over max U_i = {top:g} m/s (support alone: "
          f"{_format(result.no_springs.support_only.speed)})")
    for row in result.by_share:
        critical = ("no design" if row.critical is None
                    else f"{_format(row.critical.speed)} ({row.critical.kind})")
        print(f"share {row.share:g} (K <= {row.max_spring_stiffness:.1f} N/m): U_top "
              f"{_format(row.top_speed)}, speed margin {_format_margin(row)}, index "
              f"{row.index:.4f}, critical {critical}; springs alone "
              f"{_format(row.support_only.speed)} ({row.support_only.kind})")
    for row in (result.no_springs,) + tuple(result.by_share) + (
            (result.paper_coupling.no_springs,) if result.paper_coupling else ()):
        print(f"  share {row.share:g}: limited by {row.search.limited_by}: "
              f"{row.search.limit[:300]}")
    if result.paper_coupling is not None:
        paper = result.paper_coupling
        print(f"paper's coupling: U_top {_format(paper.no_springs.top_speed)} without springs "
              f"(speed margin {_format_margin(paper.no_springs)}); "
              f"divergence {paper.divergence_speed:.3f} m/s, with springs "
              + ", ".join(f"{r.divergence_speed:.3f}" for r in paper.divergence_with_rack_spring)
              + " m/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
