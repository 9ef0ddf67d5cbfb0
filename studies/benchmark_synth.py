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

Usage: ``python -m studies.benchmark_synth --out DIR [--family F] [--profile | --compare]
[--quick] [-v]``; DIR/result.json is studies.records.CostResult (its JSON Schema in
DIR/schema.json), DIR/table.md its table in markdown (:func:`markdown_tables`, from the
result alone), which the README quotes (``python -m studies.readme_tables --from DIR``).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from pathlib import Path

from studies.common import base_parser, cli, configure_logging, run_metadata, write_json_atomic
from synth import local_search, synthesize
from synth.loop.convex_concave import GAMMA_RTOL, MAX_ITER
from synth.examples import family_mimo, family_siso
from synth.loop.step import CLARABEL_SETTINGS

from .designs import PAPER_DESIGN, PAPER_SPEEDS, Conventions, base_section, design_section, plant_family
from .records import Case, Comparison, CostConfig, CostResult, Profile, write_result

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
    return plant_family(section, PAPER_SPEEDS[:n_plants], pinion_radius, "paper")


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
PARTS = {"cases": "", "profiles": " --profile", "comparisons": " --compare"}


def part_config(part: str, *, quick: bool = False, family: str = "siso") -> Config:
    """The configuration of one part's run (``part`` a key of PARTS), as ``main`` runs it."""
    if part == "comparisons":
        return (Config(orders=(1,), slsqp_starts=2, geometries=COMPARE_GEOMETRIES[:1],
                       gamma_rtol=COMPARE_GAMMA_RTOL, max_iter=COMPARE_MAX_ITER) if quick else
                Config(orders=(1, 2), gamma_rtol=COMPARE_GAMMA_RTOL, max_iter=COMPARE_MAX_ITER))
    if part == "profiles":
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
    return "\n".join(lines)


#: The markdown file of the run's table, beside result.json.
TABLE_FILE = "table.md"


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
    args = parser.parse_args(argv)
    configure_logging(args.verbose)
    if args.compare:
        result = run_compare(part_config("comparisons", quick=args.quick))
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
