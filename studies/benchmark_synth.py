"""Benchmark: cost of the convex-concave loop, where it goes, and how it compares with SLSQP.

Three parts, each its own run (not timed tests: the numbers depend on the machine):

* the default: :func:`synth.synthesize` on plant families of 2, 14 and 28 plants for
  compensator orders 1, 2 and 3, printing the wall time of every iteration and the total.
  Families (``--family``): ``siso``, synth.examples.family_siso, a collocated two-mass chain
  whose damping falls from +0.02 to -0.037 N s/m along the sweep while the coupling spring
  softens by 30 % (the last members are open-loop unstable, as a deck loses damping with
  wind speed); ``mimo``, synth.examples.family_mimo, a three-mass chain driven at masses 1
  and 2 (2 x 2); ``bridge``, the Akashi-Kaikyo deck of models/ at the paper's geometry
  (flap chord 1.5579 m, r = 0.4868 m), one plant per U_i of 4..69 m/s (14 at most; the
  family sizes are capped there).
* ``--profile``: one bridge design (14 plants, the paper's geometry) per case (order 1
  symmetric, order 2 symmetric, order 1 independent) with where its time goes: the
  initial search, the convex steps (their data, Clarabel's time and interior-point
  iterations), the checks of the candidates (positive-real screen, eigenvalues, exact
  norms) and the final verification, from ``PassiveDesign.timings``.
* ``--compare``: the loop against :func:`synth.loop.local_search` (multi-start SLSQP, 8
  starts) on the 14 bridge plants at three geometries, orders 1 and 2: each method's best
  index and the wall time it needs to come within 0.1 % of the best index either finds
  (first-order symmetric designs, as the paper's).

* ``--phase1``: phase 1 of the synthesis (synth.stabilize) and the critical-parameter search
  built on it (studies.top_speed, synth.max_stabilized_parameter): on the bridge families
  (the Akashi-Kaikyo deck at the first-order headline geometry, flap chord 1.5180 m and
  r = 1 m, U_i = 4..69 m/s, springs to ground bounded by the pitch support share 0.1, for
  each mounting: the paper's model and the physical model on the inertial ground, the
  compliant anchor, the deck hinge) and on synthetic families (synth.examples: siso, mimo
  and narrow_band, which no shape of synth.start.initial stabilises; for the search, the narrow
  band's unstable mode made ever less damped, and a divergent oscillator whose limit is
  known), orders 1-3: whether the shapes and phase 1 stabilise the family, phase 1's margin
  and cost, and the highest top parameter the search reaches, what limits it and its cost.

Usage: ``python -m studies.benchmark_synth --out DIR [--family F] [--profile | --compare |
--phase1 [--jobs N]] [--quick] [-v]``; DIR/result.json is studies.records.CostResult (its
JSON Schema in DIR/schema.json), DIR/table.md its table in markdown (:func:`markdown_tables`,
from the result alone), which the README quotes (``python -m studies.readme_tables --from
DIR``).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from pathlib import Path

import control
import numpy as np
from joblib import Parallel, delayed

from models import PAPER_MOUNTING
from studies.common import (base_parser, cli, configure_logging, positive_integer, run_metadata,
                            write_json_atomic)
from synth import (NoStabilizingCompensatorError, initial_compensator, local_search, stabilize,
                   synthesize)
from synth.examples import (NARROW_BAND_MODES, family_mimo, family_narrow_band, family_siso,
                            modal_plant)
from synth.loop.convex_concave import GAMMA_RTOL, MAX_ITER
from synth.loop.step import CLARABEL_SETTINGS
from synth.start.stabilize import RANDOM_STARTS, SHAPE_STARTS

from .designs import (PAPER_DESIGN, PAPER_SPEEDS, Conventions, base_section,
                      closed_loop_critical_speed, design_mounting, design_section,
                      max_spring_for_share, plant_family, sweep_end)
from .records import (Case, Comparison, CostConfig, CostResult, CriticalCase, CriticalPoint,
                      PhaseOneCase, Profile, TABLE_FILE, write_result)
from .top_speed import TopSpeedProblem, bridge_plants, search_top_speed

logger = logging.getLogger(__name__)

#: The comparison's target: within this fraction of the best index either method finds.
TARGET_RTOL = 1e-3
#: The loop's stopping rule in the comparison: both methods run to their own end (SLSQP's
#: 8 starts to convergence), and the loop's default GAMMA_RTOL = 1e-4 can stop on a flat
#: stretch that a few more iterations leave (order 2 at the paper's geometry: 1.4908 at
#: 1e-4, 1.4871 at 1e-6); the time to the target is read off each method's trace.
COMPARE_GAMMA_RTOL = 1e-6
COMPARE_MAX_ITER = 200
#: (flap chord [m], pinion radius [m]) of the comparison: the paper's, the headline
#: bound's grid point, and a long flap with a large pinion.
COMPARE_GEOMETRIES = ((PAPER_DESIGN["flap_chord"], PAPER_DESIGN["pinion_radius"]),
                      (1.5579, 1.0), (1.8, 2.0))


def bridge_family(n_plants: int = len(PAPER_SPEEDS), flap_chord: float = PAPER_DESIGN["flap_chord"],
                  pinion_radius: float = PAPER_DESIGN["pinion_radius"]) -> list:
    """The Akashi-Kaikyo rack-force -> rack-velocity plants at the first n_plants U_i."""
    section = design_section(base_section(None), flap_chord, Conventions())
    return plant_family(section, PAPER_SPEEDS[:n_plants], pinion_radius, PAPER_MOUNTING)


FAMILIES = {"siso": family_siso, "mimo": family_mimo, "bridge": bridge_family}


@dataclass(frozen=True)
class Config:
    """Every knob of the benchmark."""

    n_plants: tuple[int, ...] = (2, 14, 28)
    orders: tuple[int, ...] = (1, 2, 3)
    family: str = "siso"
    gamma_rtol: float = GAMMA_RTOL
    max_iter: int = MAX_ITER
    slsqp_starts: int = 8
    geometries: tuple = COMPARE_GEOMETRIES


#: The parts of the benchmark: the record's field each one fills, and its option.
PARTS = {"cases": "", "profiles": " --profile", "comparisons": " --compare",
         "phase1_cases": " --phase1"}


def part_config(part: str, *, quick: bool = False, family: str = "siso") -> Config:
    """The configuration of one part's run (``part`` a key of PARTS), as ``main`` runs it."""
    if part == "comparisons":
        return (Config(orders=(1,), slsqp_starts=2, geometries=COMPARE_GEOMETRIES[:1],
                       gamma_rtol=COMPARE_GAMMA_RTOL, max_iter=COMPARE_MAX_ITER) if quick else
                Config(orders=(1, 2), gamma_rtol=COMPARE_GAMMA_RTOL, max_iter=COMPARE_MAX_ITER))
    if part in ("profiles", "phase1_cases"):
        return Config()
    return (Config(n_plants=(2, 4), orders=(1, 2), family=family) if quick
            else Config(family=family))


def part_command(part: str, family: str = "siso") -> str:
    """The command of one part's full run, as the README names it."""
    option = f" --family {family}" if part == "cases" and family != "siso" else PARTS[part]
    return f"python -m studies.benchmark_synth --out DIR{option}"


def cost_result(cfg: Config, **parts) -> CostResult:
    """The record of one part of the benchmark (``parts``: cases, profiles or comparisons)
    run with ``cfg``."""
    config = CostConfig(n_plants=tuple(cfg.n_plants), orders=tuple(cfg.orders),
                        family=cfg.family, gamma_rtol=float(cfg.gamma_rtol),
                        max_iter=cfg.max_iter, slsqp_starts=cfg.slsqp_starts,
                        geometries=tuple((float(c), float(r)) for c, r in cfg.geometries))
    return CostResult(config=config, **{name: tuple(rows) for name, rows in parts.items()})


def run(cfg: Config) -> CostResult:
    """Solve every (family size, order) case; logs each iteration's wall time."""
    cases = []
    for n_plants in cfg.n_plants:
        if cfg.family == "bridge" and n_plants > len(PAPER_SPEEDS):
            continue
        plants = FAMILIES[cfg.family](n_plants)
        for order in cfg.orders:
            start = time.perf_counter()
            design = synthesize(plants, order=order, gamma_rtol=cfg.gamma_rtol,
                                max_iter=cfg.max_iter)
            total = time.perf_counter() - start
            cases.append(Case(n_plants=n_plants, order=order, index=float(design.index),
                              iterations=int(design.iterations),
                              converged=bool(design.converged),
                              iteration_times=tuple(map(float, design.iteration_times)),
                              total_time=total,
                              gamma_history=tuple(map(float, design.gamma_history))))
            logger.info("%d plants, order %d: index %.6g, %d iterations, %.2f s",
                        n_plants, order, design.index, design.iterations, total)
    return cost_result(cfg, cases=cases)


#: The designs of ``--profile``: (name, order, symmetric).
PROFILE_CASES = (("order 1, symmetric", 1, True), ("order 2, symmetric", 2, True),
                 ("order 1, independent channels", 1, False))


def run_profile(cfg: Config, cases=PROFILE_CASES) -> CostResult:
    """One bridge design (14 plants, the paper's geometry, cold start) per case, timed."""
    plants = bridge_family()
    profiles = []
    for case, order, symmetric in cases:
        start = time.perf_counter()
        design = synthesize(plants, order=order, symmetric=symmetric,
                            gamma_rtol=cfg.gamma_rtol, max_iter=cfg.max_iter)
        profiles.append(Profile(case=case, index=float(design.index),
                                total_time=time.perf_counter() - start,
                                timings={k: float(v) for k, v in design.timings.items()},
                                solver_iterations=tuple(map(int, design.solver_iterations))))
    return cost_result(cfg, profiles=profiles)


def _traced(method, plants, **options) -> tuple[float, float, list]:
    """(index, wall time, [(time, index), ...]) of a design method with a progress callback."""
    trace = []
    start = time.perf_counter()
    design = method(plants, progress=lambda _, index: trace.append(
        (time.perf_counter() - start, float(index))), **options)
    return design.index, time.perf_counter() - start, trace


def _time_to(trace: list, target: float) -> float | None:
    return next((t for t, index in trace if index <= target), None)


def run_compare(cfg: Config) -> CostResult:
    """The loop and multi-start SLSQP on the bridge plants at ``cfg.geometries``."""
    rows = []
    for chord, radius in cfg.geometries:
        plants = bridge_family(flap_chord=chord, pinion_radius=radius)
        for order in cfg.orders:
            loop = _traced(synthesize, plants, order=order, gamma_rtol=cfg.gamma_rtol,
                           max_iter=cfg.max_iter)
            slsqp = _traced(local_search, plants, order=order, n_starts=cfg.slsqp_starts)
            target = min(loop[0], slsqp[0]) * (1 + TARGET_RTOL)
            rows.append(Comparison(flap_chord=float(chord), pinion_radius=float(radius),
                                   order=order, loop_index=float(loop[0]), loop_time=loop[1],
                                   loop_time_to_target=_time_to(loop[2], target),
                                   slsqp_index=float(slsqp[0]), slsqp_time=slsqp[1],
                                   slsqp_time_to_target=_time_to(slsqp[2], target)))
            logger.info("chord %g m, r %g m, order %d: loop %.6g in %.1f s, SLSQP %.6g in "
                        "%.1f s", chord, radius, order, loop[0], loop[1], slsqp[0], slsqp[1])
    return cost_result(cfg, comparisons=rows)


#: The bridge families of ``--phase1``: a mounting each (studies.designs.Conventions).
BRIDGE_MOUNTINGS = {
    "bridge: paper's model": Conventions("paper", "paper"),
    "bridge: physical, inertial ground": Conventions("physical", "ground"),
    "bridge: compliant anchor": Conventions("physical", "anchor"),
    "bridge: deck hinge": Conventions("physical", "hinge"),
}
#: Their geometry (flap chord, pinion radius) [m]: the main job's first-order headline.
BRIDGE_GEOMETRY = (1.5180, 1.0)
#: The bound on the springs' pitch support share (passive_design.Config.max_support_share).
SUPPORT_SHARE = 0.1
#: The bridge search: U_top in [4, 69] m/s, first [49, 69], to 0.5 m/s (no static bound is
#: given, so that the search shows what phase 1 alone finds).
BRIDGE_SEARCH = {"lower": 4.0, "upper": 69.0, "window": 20.0, "resolution": 0.5}
#: The synthetic families of ``--phase1`` (plants per family) for phase 1 alone.
SYNTHETIC_FAMILIES = {"siso": (family_siso, 14), "mimo": (family_mimo, 14),
                      "narrow_band": (family_narrow_band, 3)}


def narrow_band_plant(damping: float) -> control.StateSpace:
    """The narrow band's plant (synth.examples.family_narrow_band) with its collocated mode
    at 2 rad/s at damping ratio -``damping``: the larger the parameter, the less of the
    narrow band in which a lead can stabilise it."""
    return modal_plant(((1.0, -float(damping), 2.0),) + NARROW_BAND_MODES)


def divergent_oscillator(p: float) -> control.StateSpace:
    """P_p(s) = s / (s^2 - 0.02 s + (1 - p)): a damper stabilises it while p < 1; at p = 1
    its stiffness vanishes, and no positive-real Y without a spring stabilises it from
    there on (a static divergence at p = 1: the known limit)."""
    return control.ss([[0.0, 1.0], [-(1.0 - p), 0.02]], [[0.0], [1.0]], [[0.0, 1.0]], [[0.0]])


#: The synthetic searches: (family, design points, lower, upper, window, resolution).
SYNTHETIC_SEARCHES = {
    "narrow_band (damping ratio)": (narrow_band_plant,
                                    tuple(np.round(np.arange(0.01, 0.305, 0.01), 10)),
                                    0.01, 0.3, 0.29, 0.005),
    "divergent oscillator": (divergent_oscillator,
                             tuple(np.round(np.arange(0.05, 1.5, 0.1), 10)), 0.05, 1.45, 1.4,
                             0.01),
}


def _bridge(name: str):
    """(section, models.Mounting, max_spring) of a bridge family."""
    conventions = BRIDGE_MOUNTINGS[name]
    chord, radius = BRIDGE_GEOMETRY
    section = design_section(base_section(None), chord, conventions)
    mounting = design_mounting(conventions, section)
    return section, mounting, max_spring_for_share(section, SUPPORT_SHARE, radius, mounting)


def _phase1_case(family: str, plants, order: int, springs: bool,
                 max_spring: float | None) -> PhaseOneCase:
    """The shapes and phase 1 on one family, each timed."""
    start = time.perf_counter()
    try:
        initial_compensator(plants, order=order, springs=springs, max_spring=max_spring)
        shapes = True
    except NoStabilizingCompensatorError:
        shapes = False
    shapes_time = time.perf_counter() - start
    cpu = time.process_time()
    result = stabilize(plants, order=order, springs=springs, max_spring=max_spring)
    case = PhaseOneCase(family=family, order=order, n_plants=len(plants), springs=springs,
                        shapes_stabilize=shapes, shapes_time=shapes_time,
                        stabilizes=bool(result.stabilizes),
                        margin=float(result.margin) if np.isfinite(result.margin) else None,
                        source=result.source, iterations=int(result.iterations),
                        time=float(result.time), cpu_time=time.process_time() - cpu)
    logger.info("phase 1, %s, order %d: %s", family, order, result.summary())
    return case


def _critical_case(family: str, plant_of, order: int, springs: bool, max_spring, points,
                   lower, upper, window, resolution, critical=None) -> CriticalCase:
    """The search on one family; ``critical``: compensator -> CriticalPoint of its design
    (bridge families), or None."""
    cpu = time.process_time()
    outcome = search_top_speed(plant_of, TopSpeedProblem(
        order=order, springs=springs, max_spring=max_spring, points=tuple(points),
        lower=lower, upper=upper, window=window, resolution=resolution,
        static_divergence=float("inf"), gamma_rtol=GAMMA_RTOL, max_iter=MAX_ITER,
        shape_starts=SHAPE_STARTS, random_starts=RANDOM_STARTS))
    logger.info("critical search, %s, order %d: top %s (%s)", family, order,
                outcome.record.top_speed, outcome.record.limited_by)
    design = outcome.design
    return CriticalCase(family=family, order=order, springs=springs, search=outcome.record,
                        index=float("inf") if design is None else float(design.index),
                        index_rtol=None if design is None else
                        float(design.norm_rtols[int(np.argmax(design.norms))]),
                        critical=None if design is None or critical is None
                        else critical(design.compensator),
                        cpu_time=time.process_time() - cpu)


def _phase1_task(kind: str, name: str, order: int) -> PhaseOneCase | CriticalCase:
    """One case of ``--phase1`` (module level, so that joblib can run it in a worker):
    ``kind`` "bridge" (phase 1 on the U_i), "bridge_search", "synthetic" or "search"."""
    if kind in ("bridge", "bridge_search"):
        section, mounting, max_spring = _bridge(name)
        plant_of = bridge_plants(section, BRIDGE_GEOMETRY[1], mounting)
        if kind == "bridge":
            return _phase1_case(name, [plant_of(u) for u in PAPER_SPEEDS], order, True,
                                max_spring)
        radius = BRIDGE_GEOMETRY[1]

        def critical(comp):
            return CriticalPoint.of(closed_loop_critical_speed(section, comp, radius, mounting),
                                    sweep_end(section, comp.springs, radius, mounting))
        return _critical_case(name, plant_of, order, True, max_spring, PAPER_SPEEDS,
                              **BRIDGE_SEARCH, critical=critical)
    if kind == "synthetic":
        family, n_plants = SYNTHETIC_FAMILIES[name]
        return _phase1_case(name, family(n_plants), order, False, None)
    plant_of, points, lower, upper, window, resolution = SYNTHETIC_SEARCHES[name]
    return _critical_case(name, plant_of, order, False, None, points, lower, upper, window,
                          resolution)


def run_phase1(cfg: Config, *, bridges=tuple(BRIDGE_MOUNTINGS),
               synthetic=tuple(SYNTHETIC_FAMILIES), searches=tuple(SYNTHETIC_SEARCHES),
               n_jobs: int = 1) -> CostResult:
    """Phase 1 and the critical search on the families named, for ``cfg.orders``, the
    cases in ``n_jobs`` processes (each case's CPU time is its own process's)."""
    # the searches on the bridge first: the longest, so that the processes end together
    tasks = ([("bridge_search", name, order) for name in bridges for order in cfg.orders]
             + [("bridge", name, order) for name in bridges for order in cfg.orders]
             + [("synthetic", name, order) for name in synthetic for order in cfg.orders]
             + [("search", name, order) for name in searches for order in cfg.orders])
    cases = Parallel(n_jobs=n_jobs)(delayed(_phase1_task)(*task) for task in tasks)
    return cost_result(cfg, phase1_cases=[c for c in cases if isinstance(c, PhaseOneCase)],
                       critical_cases=[c for c in cases if isinstance(c, CriticalCase)])


def _yes(flag: bool) -> str:
    return "yes" if flag else "no"


def _number(value: float | None) -> str:
    return "-" if value is None else f"{value:.4g}"


def _seconds(value: float | None) -> str:
    return "never" if value is None else f"{value:.2f}"


def report(result: CostResult) -> str:
    """The printed tables of whichever parts the result holds."""
    lines = []
    if result.cases:
        lines.append(f"{'plants':>6} {'order':>5} {'iters':>5} {'index':>10} {'total s':>8}  "
                     "per-iteration s")
        for c in result.cases:
            per = " ".join(f"{t:.2f}" for t in c.iteration_times)
            lines.append(f"{c.n_plants:>6} {c.order:>5} {c.iterations:>5} {c.index:>10.6f} "
                         f"{c.total_time:>8.2f}  {per}")
    for p in result.profiles:
        steps = p.solver_iterations
        lines += [f"{p.case}: index {p.index:.6f}, {p.total_time:.2f} s wall, {len(steps)} "
                  f"convex steps ({sum(steps)} Clarabel iterations: {list(steps)})"]
        lines += [f"  {name:<12} {seconds:7.3f} s" for name, seconds in p.timings.items()]
    if result.comparisons:
        lines.append(f"{'chord m':>7} {'r m':>6} {'order':>5} {'loop index':>10} {'loop s':>7} "
                     f"{'to 0.1%':>7} {'SLSQP index':>11} {'SLSQP s':>8} {'to 0.1%':>7} "
                     f"{'ratio':>6}")
        for c in result.comparisons:
            ratio = "-" if c.speed_up is None else f"{c.speed_up:.1f}"
            lines.append(f"{c.flap_chord:>7g} {c.pinion_radius:>6g} {c.order:>5} "
                         f"{c.loop_index:>10.6f} {c.loop_time:>7.2f} "
                         f"{_seconds(c.loop_time_to_target):>7} {c.slsqp_index:>11.6f} "
                         f"{c.slsqp_time:>8.1f} {_seconds(c.slsqp_time_to_target):>7} "
                         f"{ratio:>6}")
    if result.phase1_cases:
        lines.append(f"{'family':<34} {'order':>5} {'shapes':>6} {'phase 1':>7} "
                     f"{'margin 1/s':>10} {'source':>12} {'wall s':>7} {'CPU s':>6}")
        for c in result.phase1_cases:
            margin = "-" if c.margin is None else f"{c.margin:.3g}"
            lines.append(f"{c.family:<34} {c.order:>5} {_yes(c.shapes_stabilize):>6} "
                         f"{_yes(c.stabilizes):>7} {margin:>10} {c.source:>12} "
                         f"{c.time:>7.2f} {c.cpu_time:>6.2f}")
    if result.critical_cases:
        lines.append(f"{'family':<34} {'order':>5} {'top':>9} {'first fail':>10} "
                     f"{'limited by':>17} {'trials':>6} {'design':>14} {'index':>9} "
                     f"{'wall s':>7} {'CPU s':>6}")
        for c in result.critical_cases:
            s = c.search
            critical = ("" if c.critical is None else
                        f"critical {_number(c.critical.speed)} m/s ({c.critical.kind})")
            lines.append(f"{c.family:<34} {c.order:>5} {_number(s.top_speed):>9} "
                         f"{_number(s.first_failure):>10} {s.limited_by:>17} "
                         f"{len(s.trials):>6} {s.design_method or '-':>14} {c.index:>9.4g} "
                         f"{s.wall_time:>7.1f} {c.cpu_time:>6.1f}  {critical}")
    return "\n".join(lines)


def _markdown(header: tuple[str, ...], rows: list[tuple[str, ...]]) -> str:
    lines = [header, ("---",) * len(header), *rows]
    return "\n".join("| " + " | ".join(cells) + " |" for cells in lines)


def markdown_tables(result: CostResult) -> dict[str, str]:
    """{part: its markdown table} for every part (a key of PARTS) that the result holds."""
    tables = {}
    if result.cases:
        tables["cases"] = _markdown(
            ("plants", "order", "iterations", "converged", "index", "total [s]",
             "mean iteration [s]"),
            [(str(c.n_plants), str(c.order), str(c.iterations), "yes" if c.converged else "no",
              f"{c.index:.6f}", f"{c.total_time:.2f}",
              f"{sum(c.iteration_times) / len(c.iteration_times):.2f}" if c.iteration_times
              else "-") for c in result.cases])
    if result.profiles:
        tables["profiles"] = _markdown(
            ("design", "wall [s]", "index", "convex steps", "in Clarabel [s]"),
            [(p.case, f"{p.total_time:.2f}", f"{p.index:.6f}", str(len(p.solver_iterations)),
              f"{p.timings['step_solve']:.2f}") for p in result.profiles])
    if result.comparisons:
        tables["comparisons"] = _markdown(
            ("chord [m]", "r [m]", "order", "loop index", "loop [s]", "loop to 0.1% [s]",
             "SLSQP index", "SLSQP [s]", "SLSQP to 0.1% [s]", "ratio"),
            [(str(c.flap_chord), str(c.pinion_radius), str(c.order), f"{c.loop_index:.6f}",
              f"{c.loop_time:.2f}", _seconds(c.loop_time_to_target), f"{c.slsqp_index:.6f}",
              f"{c.slsqp_time:.1f}", _seconds(c.slsqp_time_to_target),
              "-" if c.speed_up is None else f"{c.speed_up:.1f}") for c in result.comparisons])
    if result.phase1_cases:
        # one part, one command: phase 1's cases, then the searches (both tables in its block)
        tables["phase1_cases"] = _markdown(
            ("family", "order", "shapes stabilise", "phase 1 stabilises", "margin [1/s]",
             "phase 1 wall [s]", "phase 1 CPU [s]"),
            [(c.family, str(c.order), _yes(c.shapes_stabilize), _yes(c.stabilizes),
              _number(c.margin), f"{c.time:.1f}", f"{c.cpu_time:.1f}")
             for c in result.phase1_cases]
        ) + "\n\n" + _markdown(
            ("family", "order", "top", "first failure", "limited by", "phase-1 trials",
             "design", "index", "index known to", "critical [m/s] (kind)", "search wall [s]",
             "search CPU [s]"),
            [(c.family, str(c.order), _number(c.search.top_speed),
              _number(c.search.first_failure), c.search.limited_by, str(len(c.search.trials)),
              c.search.design_method or "-", f"{c.index:.4g}",
              "-" if c.index_rtol is None else f"{c.index_rtol:.1g}",
              "-" if c.critical is None
              else f"{_number(c.critical.speed)} ({c.critical.kind})",
              f"{c.search.wall_time:.1f}", f"{c.cpu_time:.1f}") for c in result.critical_cases])
    return tables


@cli
def main(argv=None) -> int:
    parser = base_parser(__doc__.splitlines()[0])
    parser.add_argument("--family", choices=sorted(FAMILIES), default="siso",
                        help="plant family of the default run")
    part = parser.add_mutually_exclusive_group()
    part.add_argument("--profile", action="store_true",
                      help="where the time of one bridge design goes")
    part.add_argument("--compare", action="store_true",
                      help="the loop against multi-start SLSQP on the bridge plants")
    part.add_argument("--phase1", action="store_true",
                      help="phase 1 and the critical-parameter search on the bridge and "
                           "synthetic families")
    parser.add_argument("--jobs", type=positive_integer, default=2, metavar="N",
                        help="processes of --phase1's cases (default 2)")
    args = parser.parse_args(argv)
    configure_logging(args.verbose)
    if args.compare:
        result = run_compare(part_config("comparisons", quick=args.quick))
    elif args.phase1:
        result = (run_phase1(Config(orders=(1,)), bridges=(), synthetic=("narrow_band",),
                             searches=("divergent oscillator",))
                  if args.quick else run_phase1(part_config("phase1_cases"), n_jobs=args.jobs))
    elif args.profile:
        result = run_profile(part_config("profiles"))
    else:
        result = run(part_config("cases", quick=args.quick, family=args.family))
    print(report(result))
    out = Path(args.out)
    write_result(out, result)
    (out / TABLE_FILE).write_text("\n\n".join(markdown_tables(result).values()) + "\n")
    write_json_atomic(out / "meta.json", run_metadata(result.config.model_dump(),
                                                      solver={"name": "CLARABEL",
                                                              **CLARABEL_SETTINGS}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
