"""The main job: reproduce the paper's design study, then beat it, in one command.

    python -m studies.reproduce --out DIR [--quick] [--deck NAME|FILE] [--device-spacing L] [-v]

Runs studies.open_loop, studies.baseline, studies.first_order and studies.second_order into
DIR/<study>/ (each with its own result.json, figures and meta.json; the design studies keep
their solved points in DIR/<study>/points and resume from them; the second order starts from
the first-order designs instead of a grid), and the reduced forms of studies.frontier,
studies.buffeting, studies.robustness (DIR/limits: the bracket, index versus order and
margins, no Monte Carlo) and studies.mounting (DIR/mounting: flaps on a proof mass of 2 % of
the deck's mass against a TMD of the same mass), then writes DIR/report.md: paper versus ours, first versus second
order, symmetric versus independent, both wind directions, quartic versus exact C(k), both
conventions of errata E3/E4, the index between the design speeds and the speed-refined
designs, the limits, the geometry refinement, every design's network (drawn in
DIR/<study>/networks/; values per metre of span and per device every L m), with the figures,
the run time, the peak memory and (full run on the default deck) the cost of one symmetric
design (studies.benchmark_synth.run_profile). A Monte Carlo in DIR/robustness (``python -m
studies.robustness --out DIR/robustness``) is summarised in the report too.

This module runs the studies and writes their files (Config, run, write, the CLI); the
report's text is studies.reproduce_report's, from the results alone.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import dataclasses
import functools
import logging
import os
import resource
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import threadpoolctl
from joblib import Parallel, delayed
from joblib.externals import loky

from models import PAPER_MOUNTING

from . import (baseline, benchmark_synth, buffeting, frontier, mounting, open_loop,
               passive_design, robustness)
from .common import (add_deck_argument, add_device_spacing_argument, add_speeds_argument,
                     add_support_share_argument, add_sweep_arguments, base_parser, cli,
                     configure_logging,
                     progress_bar,
                     run_metadata, sweep_backend, write_json_atomic, write_study)
from .designs import (Conventions, base_section, closed_loop_locus, design_section,
                      design_speeds, quick_speeds)
from .exceptions import InvalidResultError
from .figures import plot_root_locus
from .records import (BaselineResult, BuffetingResult, CostResult, DesignStudyResult,
                      FrontierResult, Locus, MountingResult, OpenLoopResult, RobustnessResult,
                      read_result)
from .reproduce_report import report

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class Config:
    """quick: the reduced studies; deck_file: a shipped deck's name or a TOML deck file
    (models.load_deck; None: the paper's Akashi-Kaikyo deck); speeds: the design speeds U_i
    [m/s] (None: the deck's, studies.designs.design_speeds); n_jobs: local processes of the
    design sweeps; max_support_share: the bound on the pitch support share of the designs
    with springs to ground; device_spacing:
    the span L [m] between two devices, for the per-device element values of the report's
    networks (studies.passive_design.network_per_device; passed on to the design studies'
    configs)."""

    quick: bool = False
    deck_file: str | None = None
    speeds: tuple | None = None
    n_jobs: int = 2
    max_support_share: float = passive_design.Config.max_support_share
    device_spacing: float = passive_design.Config.device_spacing

    def design_speeds(self) -> tuple[float, ...]:
        return (tuple(self.speeds) if self.speeds is not None
                else design_speeds(base_section(self.deck_file)))


@dataclass(frozen=True)
class Result:
    """Every study of the main job, typed; ``cost`` is None in quick runs and other decks;
    ``frontier`` is the reduced frontier (frontier.quick_config) at the first-order headline
    geometry (the full one is ``python -m studies.frontier``); ``buffeting`` the reduced
    buffeting study (buffeting.reduced_config) of the open loop, the paper's design and both
    headline designs; ``limits`` the robustness study without its Monte Carlo
    (`_limits_config`: the bracket, index versus order and the margins at the first-order
    designs' geometries; ``python -m studies.robustness`` adds the Monte Carlo);
    ``mounting`` the reduced mounting study (mounting.reduced_config; the full one is
    ``python -m studies.mounting``)."""

    open_loop: OpenLoopResult
    baseline: BaselineResult
    first_order: DesignStudyResult
    second_order: DesignStudyResult
    cost: CostResult | None
    frontier: FrontierResult
    buffeting: BuffetingResult
    limits: RobustnessResult
    mounting: MountingResult


#: The cases of the cost benchmark that the main job runs (the independent one, about 6 s,
#: is left to ``python -m studies.benchmark_synth --profile``; the job's own independent
#: designs are timed in their entries).
COST_CASES = tuple(c for c in benchmark_synth.PROFILE_CASES if c[2])


def _design_config(cfg: Config, order: int) -> passive_design.Config:
    speeds = cfg.design_speeds()
    chosen = (passive_design.quick_config(order, speeds) if cfg.quick
              else passive_design.Config(order=order, speeds=speeds))
    # the main job's reduced form of the designs with springs: at the headline geometry
    # (the design studies' own commands search chord and r for them too); the second
    # order starts from the first-order designs alone (passive_design.Config.search_grid);
    # the grid leaves the chord max_flap_chord (2 m) to the refinement, whose bracket from
    # the longest grid chord below it reaches max_flap_chord (passive_design.search._refine;
    # on the paper's deck 2 m is the grid's worst chord at every r); the top-speed searches
    # of the designs with springs end at a 1 m/s bracket (the design studies' own commands:
    # 0.5 m/s; each halving is a phase-1 trial next to the limit, the search's dearest); the
    # grid's points are not re-solved from their neighbours (the grid only has to find the
    # basin, and each refinement starts from its best point's design); the refinement scans
    # each bracket at three points, not five (ends and middle: on the paper's deck every
    # bracket of both orders shows one basin, at the chord's lower limit and r's bound); the
    # second order leaves out the networks across the hinge, whose top-speed search is the
    # dearest variant (about 25 s of CPU; `python -m studies.second_order` makes it, and
    # `python -m studies.benchmark_synth --phase1` searches that mounting at orders 1-3)
    chords = tuple(c for c in chosen.flap_chords if c < chosen.max_flap_chord)
    springs = None if order == 1 else tuple(
        key.label for key in passive_design.SPRING_VARIANTS if key.conventions.mounting != "hinge")
    return dataclasses.replace(chosen, deck_file=cfg.deck_file, n_jobs=cfg.n_jobs,
                               flap_chords=chords or chosen.flap_chords,
                               spring_search=False, search_grid=order == 1,
                               top_speed_resolution=1.0, grid_warm_starts=False,
                               refine_scan_points=3, spring_variants=springs,
                               max_support_share=cfg.max_support_share,
                               device_spacing=cfg.device_spacing)


def _baseline_config(cfg: Config) -> baseline.Config:
    """The paper's design evaluated at this run's design speeds (the paper's, on its deck)."""
    chosen = baseline.quick_config(cfg.deck_file) if cfg.quick else baseline.Config(
        deck_file=cfg.deck_file)
    speeds = cfg.design_speeds()
    step = 5.0 if cfg.quick else 0.5
    return dataclasses.replace(chosen, speeds=speeds, locus_speeds=tuple(
        np.arange(5.0, max(speeds) + 1.0 + step / 2, step)))


def run(cfg: Config, *, store_dir: Path | None = None, progress=None, client=None) -> Result:
    """Run every study; ``store_dir`` keeps the design studies' solved points (resume);
    ``client``: a dask.distributed client (studies.common.sweep_backend) that takes the
    studies run beside the designs (`_beside_designs`).

    The design studies run one after the other (the second order starts from the first's
    designs), each in cfg.n_jobs processes. The studies that need neither design (the
    mountings, the paper's design, the open loop) start at once beside them, the limits and
    the frontier once the first order is done (they take its geometry): their processes
    fill the cores that the design studies leave idle between their stages. The studies that
    need both designs (the buffeting) and the cost benchmark (on the default deck, whose
    family it times; each of its designs a single process, as when it runs alone) follow in
    cfg.n_jobs processes.
    """
    ol_cfg = (open_loop.quick_config(cfg.deck_file) if cfg.quick
              else open_loop.Config(deck_file=cfg.deck_file))
    designs, beside = {}, {}
    with _beside_designs(cfg, client) as submit:
        beside["mounting"] = submit(mounting.run, mounting.reduced_config(cfg.deck_file))
        beside["baseline"] = submit(baseline.run, _baseline_config(cfg))
        beside["open_loop"] = submit(open_loop.run, ol_cfg)
        for name, order in (("first_order", 1), ("second_order", 2)):
            start = time.perf_counter()
            seeds = passive_design.seeds_from(designs["first_order"]) if order == 2 else None
            result = passive_design.run(
                _design_config(cfg, order),
                store_dir=None if store_dir is None else store_dir / name / "points",
                progress=progress, seeds=seeds)
            designs[name] = result.model_copy(update={
                "locus": _design_locus(result, cfg),
                "wall_time_total": time.perf_counter() - start})
            if order == 1:
                beside["limits"] = submit(robustness.run,
                                          _limits_config(cfg, designs["first_order"]))
                beside["frontier"] = submit(frontier.run,
                                            _frontier_config(cfg, designs["first_order"]))
        tasks = {"buffeting": delayed(buffeting.run)(
            buffeting.reduced_config(cfg.deck_file),
            headlines=[(name.replace("_", " "), study.headline)
                       for name, study in designs.items()])}
        if cfg.deck_file is None and not cfg.quick:
            tasks["cost"] = delayed(benchmark_synth.run_profile)(benchmark_synth.Config(),
                                                                 cases=COST_CASES)
        done = dict(zip(tasks, Parallel(n_jobs=cfg.n_jobs)(tasks.values())))
        done.update({name: future.result() for name, future in beside.items()})
    done.setdefault("cost", None)
    return Result(first_order=designs["first_order"], second_order=designs["second_order"],
                  **done)


#: The environment of the process beside the design studies: BLAS on one thread, as in
#: joblib's worker processes (cpu_count // n_jobs threads each, one on 2 cores).
ONE_THREAD = {name: "1" for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS",
                                      "MKL_NUM_THREADS")}


@contextlib.contextmanager
def _beside_designs(cfg: Config, client=None):
    """``submit(function, *args) -> future`` (``future.result()`` its value) for the studies
    run beside the design studies: on ``client``'s cluster when there is one; in this
    process, at once, with ``cfg.n_jobs`` = 1 (studies.main_job_cost clocks every part in
    one process); else in one process of their own (`ONE_THREAD`), which takes them one
    after another. On leaving, work not yet done is cancelled."""
    if client is not None:
        futures = []

        def submit(function, *args):
            futures.append(client.submit(function, *args, pure=False))
            return futures[-1]
        try:
            yield submit
        finally:
            client.cancel([future for future in futures if not future.done()])
    elif cfg.n_jobs == 1:
        def submit(function, *args):
            future = concurrent.futures.Future()
            future.set_result(function(*args))
            return future
        yield submit
    else:
        executor = loky.ProcessPoolExecutor(max_workers=1, env=ONE_THREAD)
        try:
            yield executor.submit
        finally:
            executor.shutdown(wait=True, kill_workers=True)


def _limits_config(cfg: Config, first_order: DesignStudyResult) -> robustness.Config:
    """The robustness study without samples at the first-order headline geometry and at the
    geometry of the widest bound's design (studies.robustness's second geometry), its own
    sweeps serial (it runs in the one process beside the design studies, `_beside_designs`)."""
    chosen = (robustness.quick_config(cfg.deck_file) if cfg.quick
              else robustness.Config(deck_file=cfg.deck_file))
    speeds = cfg.design_speeds()
    return dataclasses.replace(chosen, **robustness.geometry_of(first_order), samples=0,
                               jobs=1,
                               speeds=quick_speeds(speeds) if cfg.quick else speeds)


def _frontier_config(cfg: Config, first_order: DesignStudyResult) -> frontier.Config:
    """The reduced frontier at the first-order headline geometry (fits the time budget), its
    rows one after another (as `_limits_config`)."""
    headline = first_order.headline
    return frontier.quick_config(cfg.deck_file, flap_chord=headline.flap_chord,
                                 pinion_radius=headline.pinion_radius,
                                 n_jobs=1)


def write(result: Result, cfg: Config, out: Path) -> None:
    """Each study's files under ``out``/<study> (result.json, schema.json, figures,
    meta.json); the studies are independent, so they are written in cfg.n_jobs processes
    (each is sent only its own result)."""
    out = Path(out)
    studies = [
        ("open_loop", result.open_loop, functools.partial(open_loop.plot, result.open_loop),
         open_loop.quick_config(cfg.deck_file) if cfg.quick
         else open_loop.Config(deck_file=cfg.deck_file)),
        ("baseline", result.baseline, functools.partial(baseline.plot, result.baseline),
         _baseline_config(cfg))]
    studies += [(name, getattr(result, name), _design_figures(getattr(result, name)),
                 _design_config(cfg, order))
                for name, order in (("first_order", 1), ("second_order", 2))]
    if result.cost is not None:
        studies.append(("cost", result.cost, _no_figures, benchmark_synth.Config()))
    studies += [
        ("frontier", result.frontier, functools.partial(frontier.plot, result.frontier),
         _frontier_config(cfg, result.first_order)),
        ("buffeting", result.buffeting, functools.partial(buffeting.plot, result.buffeting),
         buffeting.reduced_config(cfg.deck_file)),
        ("limits", result.limits, functools.partial(robustness.plot, result.limits),
         _limits_config(cfg, result.first_order)),
        ("mounting", result.mounting, functools.partial(mounting.plot, result.mounting),
         mounting.reduced_config(cfg.deck_file))]
    Parallel(n_jobs=cfg.n_jobs)(delayed(write_study)(out / name, study, plot, config)
                                for name, study, plot, config in studies)


def _no_figures(directory: Path) -> list:
    """The cost benchmark's figures: none."""
    return []


def _design_locus(result: DesignStudyResult, cfg: Config) -> Locus:
    """Closed-loop root locus (5 m/s to 1 m/s past the top U_i) of a study's headline design."""
    headline = result.headline
    section = design_section(base_section(cfg.deck_file), headline.flap_chord, Conventions())
    step = 5.0 if cfg.quick else 0.5
    speeds = np.arange(5.0, max(cfg.design_speeds()) + 1.0 + step / 2, step)
    locus = closed_loop_locus(section, headline.compensator, headline.pinion_radius,
                              PAPER_MOUNTING, speeds)
    return Locus.of(speeds, locus)


def _design_figures(result: DesignStudyResult):
    """The design study's own figures plus the closed-loop root locus of its headline."""
    def draw(directory):
        return list(passive_design.plot(result, directory)) + [plot_root_locus(
            result.locus.speeds, result.locus.eigenvalues(),
            f"Closed loop, order-{result.order} design",
            directory / "closed_loop_root_locus.png")]
    return draw


def read_robustness(out: Path) -> RobustnessResult | str | None:
    """``out``/robustness/result.json (a studies.robustness run) read back, None if there is
    none, or a sentence saying why it could not be read."""
    path = Path(out) / "robustness" / "result.json"
    if not path.exists():
        return None
    try:
        return read_result(RobustnessResult, path)
    except (OSError, InvalidResultError) as error:
        return f"{path} could not be read ({error})"


def saved_points(out: Path) -> int:
    """How many design points of this version the studies under `out` have saved."""
    return sum(1 for _ in Path(out).glob(f"*/points/v{passive_design.POINT_SCHEMA}_*/*.json"))


def _peak_memory_mb() -> float:
    """An upper bound (MB) on the peak resident memory of this process tree.

    The sum of the own peaks (VmHWM, /proc/PID/status) of this process and of its live
    descendants (joblib's worker processes stay alive for reuse), plus the largest peak of
    the children already reaped (getrusage). Peaks of different processes need not
    coincide, so the true peak of the tree is at most this. Linux only.
    """
    def hwm_kib(pid) -> int:
        try:
            status = Path(f"/proc/{pid}/status").read_text()
        except OSError:
            return 0
        return next((int(line.split()[1]) for line in status.splitlines()
                     if line.startswith("VmHWM:")), 0)

    parents = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        parents[int(stat.parent.name)] = int(fields[1])
    tree, frontier = {os.getpid()}, [os.getpid()]
    while frontier:
        pid = frontier.pop()
        children = [c for c, p in parents.items() if p == pid and c not in tree]
        tree.update(children)
        frontier += children
    reaped = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return (sum(hwm_kib(pid) for pid in tree) + reaped) / 1024.0


def _blas_threads(cfg: Config):
    """BLAS on one thread in this process while it runs beside worker processes
    (cfg.n_jobs > 1), each of which has one already (joblib's, `ONE_THREAD`): more threads
    here only oversubscribe the cores, since OpenBLAS's threads spin between calls. Every
    number of the main job's result files is the same either way (checked on a full run).
    With one process (``--jobs 1``) nothing changes."""
    if cfg.n_jobs == 1:
        return contextlib.nullcontext()
    return threadpoolctl.threadpool_limits(limits=1, user_api="blas")


@cli
def main(argv=None) -> int:
    parser = base_parser(__doc__.splitlines()[0])
    add_deck_argument(parser)
    add_speeds_argument(parser)
    add_support_share_argument(parser)
    add_device_spacing_argument(parser)
    add_sweep_arguments(parser)
    args = parser.parse_args(argv)
    configure_logging(args.verbose)
    options = {name: value for name, value in (("max_support_share", args.max_support_share),
                                               ("device_spacing", args.device_spacing))
               if value is not None}
    cfg = Config(quick=args.quick, deck_file=args.deck, speeds=args.speeds, n_jobs=args.jobs,
                 **options)
    base_section(cfg.deck_file)            # a bad deck file is reported before any work
    reused = saved_points(args.out)
    start = time.perf_counter()
    with _blas_threads(cfg), sweep_backend(args.scheduler) as client, \
            progress_bar("design points") as progress:
        results = run(cfg, store_dir=args.out, progress=progress, client=client)
        write(results, cfg, args.out)
    wall_time = time.perf_counter() - start
    memory = _peak_memory_mb()
    solved = saved_points(args.out) - reused
    (args.out / "report.md").write_text(report(results, cfg, wall_time=wall_time,
                                              peak_memory_mb=memory,
                                              points_solved=solved, points_reused=reused,
                                              robustness_run=read_robustness(args.out)))
    write_json_atomic(args.out / "meta.json", run_metadata(
        dataclasses.asdict(cfg), wall_time=wall_time, peak_memory_mb=memory,
        scheduler=args.scheduler))
    print(f"report: {args.out / 'report.md'} ({wall_time:.0f} s, at most {memory:.0f} MB; "
          f"design points: {solved} solved, {reused} reused)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
