"""The flutter-speed frontier: the highest top design speed a certified passive network reaches.

    python -m studies.frontier --out DIR [--deck NAME|FILE] [--quick] [--order N]
                               [--flap-chord C] [--pinion-radius R] [--jobs N] [-v]

At one geometry (both flap chords ``flap_chord``, pinions of radius ``pinion_radius``) and
the physically consistent model (flap inertia "physical", coupling "grounded", errata
E3/E4), the study finds the highest top design speed U_top for which synth.synthesize
returns a design, i.e. a symmetric passive compensator, certified positive real, with every
closed loop stable at the design speeds U_i = 4, 9, ... below U_top plus U_top itself.
U_top starts at the deck's top default design speed (69 m/s on the paper's deck), steps up
by ``step`` until a synthesis fails (or down until one succeeds), and is then bisected
between the last success and the first failure to ``resolution``, on the grid
start + k resolution, so that a design exists at U_top and none at U_top + resolution
(both tried). This is done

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
Under the paper's torque-only coupling ("paper", "paper") the frontier without springs is
computed too, with the open-loop divergence speed of the deck with each row's rack spring,
which only lowers it there (a spring pulls the flaps, not the deck).

"No design" means synth.synthesize found none (synth's NoDesignError; on the default deck
always its initial search: NoStabilizingCompensatorError), not a proof that none exists;
a synthesis that fails for numerical reasons is recorded as a failure of the tool (the
trial's ``failure``), counts as not reached, and is reported. The proof comes from
statics: a passive network acts statically only through its springs K <= max_spring, so
no design is stable above the open-loop divergence speed of the deck with springs
max_spring on the racks (with the grounded coupling it rises with K; each row's
``divergence_speed``); on the default deck every frontier lies within one resolution
below it.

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
import warnings
from dataclasses import dataclass
from pathlib import Path

from joblib import Parallel, delayed

from models import divergence_speed
from synth import InvalidInputError, NoDesignError, PassiveCompensator, SynthError, synthesize
from synth.loop.convex_concave import GAMMA_RTOL, MAX_ITER
from synth.loop.geometry import NO_DESIGN, TOOL_FAILURE

from .common import (add_deck_argument, add_sweep_arguments, base_parser, cli, configure_logging,
                     positive_integer, positive_number, progress_bar, sweep_backend, write_study)
from .designs import (SPEED_START, SPEED_STEP, Conventions, base_section,
                      closed_loop_critical_speed, design_section, first_instability,
                      design_speeds, divergence_or_none, max_spring_for_share, plant_family,
                      loop_coefficients, support_shares, sweep_end)
from .records import (CriticalPoint, FrontierResult, FrontierRow, FrontierTrial,
                      PaperCouplingFrontier, QuarticSpringRow, SupportShares, TopSpeedSearch)

logger = logging.getLogger(__name__)

__all__ = ["Config", "quick_config", "run", "plot", "main", "top_design_speeds",
           "synthesize_at", "speed_margin_of", "PHYSICAL", "PAPER"]

#: The physically consistent model (errata E3 flap inertia, E4 grounded reaction).
PHYSICAL = Conventions("physical", "grounded")

#: The paper-literal model: printed flap inertia, torque-only coupling.
PAPER = Conventions("paper", "paper")

#: Tolerance on the speed grid [m/s]: a design speed within it of U_top is U_top itself,
#: and step / resolution must be an integer to it (relative).
SPEED_TOL = 1e-9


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
    start : the first U_top tried [m/s]; None = the deck's top default design speed
        (studies.designs.design_speeds: 69 m/s on the paper's deck).
    step : the step of U_top up (or down) until the first failure (success) [m/s].
    resolution : the bisection's final bracket [m/s]; step must be a multiple of it.
    lowest_top, highest_top : the range of U_top tried [m/s]; highest_top None: the end of
        the critical-speed sweeps of the row that can reach highest (studies.designs.
        sweep_end of its section with its largest springs: 1.75 times the static divergence
        speed that bounds every design of the row).
    speed_start, speed_spacing : design speeds U_i = speed_start + k speed_spacing below
        U_top, plus U_top [m/s] (the paper's 4, 9, 14, ...).
    gamma_rtol, max_iter : stopping rule of synth.synthesize (its defaults).
    paper_coupling : also the frontier without springs under the paper's conventions.
    n_jobs : parallel processes for the syntheses (joblib; the rows' searches run side by
        side, one synthesis per row and round).
    """

    deck_file: str | None = None
    flap_chord: float = 1.5579
    pinion_radius: float = 1.0
    order: int = 1
    shares: tuple = (0.02, 0.05, 0.1, 0.2)
    start: float | None = None
    step: float = 5.0
    resolution: float = 0.5
    lowest_top: float = SPEED_START
    highest_top: float | None = None
    speed_start: float = SPEED_START
    speed_spacing: float = SPEED_STEP
    gamma_rtol: float = GAMMA_RTOL
    max_iter: int = MAX_ITER
    paper_coupling: bool = True
    n_jobs: int = 2


def quick_config(deck_file: str | None = None, **geometry) -> Config:
    """A reduced run for CI and the quick main job (about 5-10 s on 2 cores).

    What it reduces: two shares (0.05, 0.1) instead of four; U_top stepped by 8 m/s and
    bisected to 2 m/s instead of 5 and 0.5; every other design speed (4, 14, 24, ... below
    U_top, plus U_top) instead of every one; the loop stopped at gamma_rtol 1e-2 or 10
    iterations. On the default deck every failure is synth's initial search finding no
    stabilising network (NoStabilizingCompensatorError), which the loop's tolerance does
    not touch, so the quick frontier is the full one rounded down to the coarser grid
    (67, 69, 69 m/s against 68, 69.5, 70.5 m/s without springs and at shares 0.05, 0.1);
    its indices are not converged. ``geometry``: any other field of Config (e.g.
    flap_chord, pinion_radius, order, n_jobs).
    """
    return Config(deck_file=deck_file, shares=(0.05, 0.1), step=8.0, resolution=2.0,
                  speed_spacing=2 * SPEED_STEP, gamma_rtol=1e-2, max_iter=10,
                  **geometry)


def _check_config(cfg: Config) -> None:
    """Validate once at the public entry; the message names the field."""
    def positive(name):
        value = getattr(cfg, name)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
                math.isfinite(value) and value > 0):
            raise ValueError(f"Config.{name}: expected a positive finite number, got {value!r}")

    for name in ("flap_chord", "pinion_radius", "step", "resolution", "lowest_top",
                 "speed_start", "speed_spacing", "gamma_rtol"):
        positive(name)
    for name in ("start", "highest_top"):
        if getattr(cfg, name) is not None:
            positive(name)
    for name in ("order", "max_iter", "n_jobs"):
        value = getattr(cfg, name)
        if isinstance(value, bool) or not isinstance(value, int) or (
                value < 1 and not (name == "n_jobs" and value == -1)):
            raise ValueError(f"Config.{name}: expected an integer >= 1, got {value!r}")
    if not all(isinstance(s, (int, float)) and math.isfinite(s) and s > 0
               for s in cfg.shares):
        raise ValueError(f"Config.shares: expected positive finite shares, got {cfg.shares!r}")
    ratio = cfg.step / cfg.resolution
    if abs(ratio - round(ratio)) > SPEED_TOL * ratio:
        raise ValueError(f"Config.step: expected a multiple of resolution {cfg.resolution}, "
                         f"got {cfg.step}")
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
class _Task:
    """One synthesis, with everything a worker process needs (picklable)."""

    deck_file: str | None
    conventions: tuple
    flap_chord: float
    pinion_radius: float
    order: int
    springs: bool
    max_spring: float | None
    top_speed: float
    speed_start: float
    speed_spacing: float
    gamma_rtol: float
    max_iter: int


def synthesize_at(task: _Task) -> tuple[FrontierTrial, PassiveCompensator | None]:
    """Run synth.synthesize at one top design speed: the trial's record and its design.

    synth's verdict (NoDesignError: NoStabilizingCompensatorError when no initial
    stabilising network exists, an infeasible convex step) means "no design" (failure
    NO_DESIGN); any other synth error but a bad input (InvalidInputError, a bug here, is
    raised) is a failure of the tool (TOOL_FAILURE: a solver without a usable answer, a norm
    mismatch), which says nothing about whether a design exists. Either way its type and
    message are recorded.
    """
    start = time.perf_counter()
    conventions = Conventions(*task.conventions)
    section = design_section(base_section(task.deck_file), task.flap_chord, conventions)
    speeds = top_design_speeds(task.top_speed, task.speed_start, task.speed_spacing)
    plants = plant_family(section, speeds, task.pinion_radius, conventions.coupling)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            design = synthesize(plants, order=task.order, symmetric=True,
                                springs=task.springs,
                                max_spring=task.max_spring if task.springs else None,
                                gamma_rtol=task.gamma_rtol, max_iter=task.max_iter)
        except InvalidInputError:
            raise
        except NoDesignError as error:
            design, message, failure = None, f"{type(error).__name__}: {error}", NO_DESIGN
        except SynthError as error:
            design, message, failure = None, f"{type(error).__name__}: {error}", TOOL_FAILURE
            logger.debug("frontier at U_top %g m/s: the tool failed: %s", task.top_speed,
                         message)
    seen = tuple(sorted({str(w.message) for w in caught}))
    wall = time.perf_counter() - start
    if design is None:
        return FrontierTrial(top_speed=task.top_speed, exists=False, index=math.inf,
                             converged=False, iterations=0, error=message, warnings=seen,
                             wall_time=wall, failure=failure), None
    return FrontierTrial(top_speed=task.top_speed, exists=True, index=float(design.index),
                         converged=bool(design.converged), iterations=int(design.iterations),
                         error="", failure="", warnings=seen,
                         wall_time=wall), design.compensator


class _Bracket:
    """The search of one row on the grid U(k) = start + k resolution (k an integer).

    Step k by step / resolution from 0 up while designs exist (down while they do not),
    then bisect between the highest success ``ok`` and the lowest failure ``fail`` above
    it until fail = ok + 1. Every new k lies strictly between them, so ok < fail always.
    """

    def __init__(self, cfg: Config, start: float, highest: float):
        self.start, self.resolution = start, cfg.resolution
        self.step = int(round(cfg.step / cfg.resolution))
        self.low = math.ceil((cfg.lowest_top - start) / cfg.resolution - SPEED_TOL)
        self.high = math.floor((highest - start) / cfg.resolution + SPEED_TOL)
        self.ok: int | None = None
        self.fail: int | None = None
        self.trials: list[FrontierTrial] = []
        self.designs: dict[int, tuple[FrontierTrial, PassiveCompensator]] = {}
        self.next: int | None = min(max(0, self.low), self.high)

    def speed(self, k: int) -> float:
        return float(round(self.start + k * self.resolution, 9))

    def record(self, k: int, trial: FrontierTrial, design) -> None:
        self.trials.append(trial)
        if trial.exists:
            self.ok, self.designs[k] = k, (trial, design)
        else:
            self.fail = k
        if self.ok is not None and self.fail is not None:
            self.next = (self.ok + self.fail) // 2 if self.fail - self.ok > 1 else None
        elif self.ok is not None:
            up = min(self.ok + self.step, self.high)
            self.next = up if up > self.ok else None
        else:
            down = max(self.fail - self.step, self.low)
            self.next = down if down < self.fail else None

    def remaining(self) -> int:
        """An estimate of the syntheses still to run (for the progress bar)."""
        if self.next is None:
            return 0
        if self.ok is not None and self.fail is not None:
            return math.ceil(math.log2(self.fail - self.ok))
        return 1 + math.ceil(math.log2(max(self.step, 1)))


@dataclass(frozen=True)
class _RowSpec:
    conventions: Conventions
    share: float
    max_spring: float | None
    springs: bool


def _search(cfg: Config, start: float, highest: float, specs: list[_RowSpec],
            progress) -> list[_Bracket]:
    """Every row's search, from ``start`` to at most ``highest`` [m/s], side by side: each
    round runs the next synthesis of every row still searching, in parallel (joblib, one
    pool for the whole search)."""
    brackets = [_Bracket(cfg, start, highest) for _ in specs]
    done = 0
    with Parallel(n_jobs=cfg.n_jobs) as parallel:
        while True:
            active = [(i, b.next) for i, b in enumerate(brackets) if b.next is not None]
            if not active:
                break
            if progress is not None:
                progress(done, done + sum(b.remaining() for b in brackets))
            tasks = [_Task(deck_file=cfg.deck_file,
                           conventions=dataclasses.astuple(specs[i].conventions),
                           flap_chord=cfg.flap_chord, pinion_radius=cfg.pinion_radius,
                           order=cfg.order, springs=specs[i].springs,
                           max_spring=specs[i].max_spring, top_speed=brackets[i].speed(k),
                           speed_start=cfg.speed_start, speed_spacing=cfg.speed_spacing,
                           gamma_rtol=cfg.gamma_rtol, max_iter=cfg.max_iter)
                     for i, k in active]
            outcomes = parallel(delayed(synthesize_at)(task) for task in tasks)
            for (i, k), task, (trial, design) in zip(active, tasks, outcomes):
                logger.info("%s share %g: U_top %.2f m/s %s", specs[i].conventions,
                            specs[i].share, task.top_speed,
                            f"index {trial.index:.4f}" if trial.exists else trial.error[:80])
                brackets[i].record(k, trial, design)
            done += len(active)
    if progress is not None:
        progress(done, done)
    return brackets


def _spring_network(springs) -> PassiveCompensator:
    """Y_j = K_j / s on every rack: springs to ground and nothing else (Y_j = 0 for K_j = 0,
    the common factor s cancelled by PassiveCompensator)."""
    return PassiveCompensator(num=tuple((float(k),) for k in springs),
                              den=tuple((1.0, 0.0) for _ in springs))


def _static_divergence(section, springs, pinion_radius, coupling) -> float:
    """Quartic-C divergence with the rack springs [m/s]; inf where there is none."""
    speed = divergence_or_none(section, approximation="quartic", rack_stiffness=list(springs),
                               pinion_radius=pinion_radius, coupling=coupling)
    return math.inf if speed is None else speed


def speed_margin_of(top_speed: float | None, max_design_speed: float) -> float | None:
    """The speed margin a frontier makes possible, top_speed / max_design_speed - 1 [-]
    (None without a design): the largest ``--speed-margin`` of a design study with top
    design speed ``max_design_speed`` [m/s] that a design of the row's kind meets at this
    geometry, to the frontier's resolution."""
    return None if top_speed is None else top_speed / max_design_speed - 1.0


def _row(cfg: Config, spec: _RowSpec, bracket: _Bracket, top_speed: float) -> FrontierRow:
    """A row's frontier design evaluated, and its springs alone as a support; its speed
    margin over ``top_speed``, the deck's top default design speed [m/s]."""
    coupling, radius = spec.conventions.coupling, cfg.pinion_radius
    section = design_section(base_section(cfg.deck_file), cfg.flap_chord, spec.conventions)
    trial, design = (None, None) if bracket.ok is None else bracket.designs[bracket.ok]
    critical, springs, shares = None, (), None
    if design is not None:
        critical = CriticalPoint.of(closed_loop_critical_speed(section, design, radius,
                                                               coupling),
                                    sweep_end(section, design.springs, radius, coupling))
        springs = tuple(float(k) for k in design.springs)
        shares = SupportShares(**support_shares(section, springs, radius, coupling))
    n_ports = design.n_channels if design is not None else 2
    bound = (float(spec.max_spring or 0.0),) * n_ports   # zeros for a row without springs
    support = springs if spec.springs and design is not None else bound
    network = _spring_network(support)
    end = sweep_end(section, support, radius, coupling)
    alone = first_instability(loop_coefficients(section, network, radius, coupling), upper=end)
    reached = None if bracket.ok is None else bracket.speed(bracket.ok)
    return FrontierRow(
        share=float(spec.share), max_spring_stiffness=spec.max_spring,
        springs_allowed=spec.springs, top_speed=reached,
        first_failure=(None if bracket.ok is None or bracket.fail is None
                       else bracket.speed(bracket.fail)),
        index=math.inf if trial is None else trial.index,
        compensator=design, critical=critical, spring_stiffness=springs,
        support_shares=shares, support_only_spring_stiffness=tuple(map(float, support)),
        support_only=CriticalPoint.of(alone, end),
        divergence_speed=_static_divergence(section, bound, radius, coupling),
        trials=tuple(bracket.trials), speed_margin=speed_margin_of(reached, top_speed))


def _highest_top(cfg: Config, base, specs: list[_RowSpec]) -> float:
    """Config.highest_top, or where it is None the largest `sweep_end` over the rows (each
    row's section with its spring bound on every rack): no design of a row is stable past
    its static divergence, which that end lies well beyond."""
    if cfg.highest_top is not None:
        return float(cfg.highest_top)
    return max(sweep_end(design_section(base, cfg.flap_chord, spec.conventions),
                         (float(spec.max_spring or 0.0),) * 2, cfg.pinion_radius,
                         spec.conventions.coupling) for spec in specs)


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
    start = float(cfg.start if cfg.start is not None else top_speed)
    physical = design_section(base, cfg.flap_chord, PHYSICAL)
    shares = tuple(sorted(float(s) for s in cfg.shares))
    specs = [_RowSpec(PHYSICAL, 0.0, None, False)] + [
        _RowSpec(PHYSICAL, s, max_spring_for_share(physical, s, cfg.pinion_radius,
                                                    PHYSICAL.coupling), True)
        for s in shares]
    if cfg.paper_coupling:
        specs.append(_RowSpec(PAPER, 0.0, None, False))
    highest = _highest_top(cfg, base, specs)
    if not cfg.lowest_top < highest:
        raise ValueError(f"Config.lowest_top: expected below the highest top speed "
                         f"{highest:g} m/s, got {cfg.lowest_top}")
    brackets = _search(cfg, start, highest, specs, progress)
    rows = [_row(cfg, spec, bracket, top_speed) for spec, bracket in zip(specs, brackets)]
    paper = None
    if cfg.paper_coupling:
        section = design_section(base, cfg.flap_chord, PAPER)
        paper = PaperCouplingFrontier(
            conventions=PAPER, no_springs=rows[-1],
            divergence_speed=_static_divergence(section, (0.0, 0.0), cfg.pinion_radius,
                                                PAPER.coupling),
            divergence_with_rack_spring=tuple(
                QuarticSpringRow(spring_stiffness=spec.max_spring,
                                 divergence_speed=_static_divergence(
                                     section, (spec.max_spring,) * 2, cfg.pinion_radius,
                                     PAPER.coupling))
                for spec in specs[1:len(shares) + 1]))
    return FrontierResult(
        conventions=PHYSICAL, flap_chord=float(cfg.flap_chord),
        pinion_radius=float(cfg.pinion_radius), order=cfg.order,
        search=TopSpeedSearch(start=start, step=float(cfg.step),
                              resolution=float(cfg.resolution),
                              lowest=float(cfg.lowest_top), highest=highest,
                              speed_start=float(cfg.speed_start),
                              speed_spacing=float(cfg.speed_spacing),
                              gamma_rtol=float(cfg.gamma_rtol), max_iter=cfg.max_iter),
        divergence_speed=divergence_speed(physical),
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
    with sweep_backend(args.scheduler), progress_bar("frontier syntheses") as progress:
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
    failed = [(row.share, trial) for row in (result.no_springs,) + tuple(result.by_share)
              + ((result.paper_coupling.no_springs,) if result.paper_coupling else ())
              for trial in row.trials if trial.failure == TOOL_FAILURE]
    if failed:
        print(f"failures of the tool (numerical: counted as not reached, not evidence that "
              f"no design exists; in result.json): {len(failed)}; first at share "
              f"{failed[0][0]:g}, U_top {failed[0][1].top_speed:g} m/s: {failed[0][1].error}")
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
