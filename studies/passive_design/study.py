"""The design study itself: `run`, `plot` and the CLI of studies.first_order/second_order.

`run` validates the configuration, runs the grid search and the refinements of every
bound on r (studies.passive_design.search), evaluates each bound's design, and adds the
headline's variants (studies.passive_design.variants); `plot` draws the study's figures from
its result alone; `main` is the CLI the two study commands share. `seeds_from`,
`tool_failures` and `paper_index` serve other studies and the report.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import numpy as np
from joblib import Parallel, delayed

from synth import NoDesignError, sensitivity_norms, sensitivity_response
from synth.loop.geometry import TOOL_FAILURE

from ..common import (add_deck_argument, add_device_spacing_argument, add_speed_margin_argument,
                      add_speeds_argument, add_support_share_argument, add_sweep_arguments,
                      base_parser, configure_logging, progress_bar, sweep_backend, write_study)
from ..designs import PAPER_DESIGN, Conventions, base_section, design_speeds, lag_compensator
from ..exceptions import InvalidConfigError, NoDesignFoundError
from ..records import (Curves, DesignStudyResult, GeometryTable, Refinement, TableRow,
                       VariantFailure, local_optima_of, read_result)
from ..tolerances import at_most
from .config import (Config, _check_speeds, _critical_text, _grid_chords, design_speeds_of,
                     margin_speed_of, meets_speed_margin, quick_config)
from .entry import _design_entry
from .networks import _network_summary, network_anchor, network_designs, plot_networks
from .search import _best_within, _feasibility, _geometry, _refine, _search, make_plants
from .variants import _variants, spring_variants_of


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
    (`search.chord_lower_limit`, synth.refine_geometry), the bounds in parallel.
    ``store_dir``: where solved points are kept (the search's checkpoint), so that a rerun
    resumes.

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
        (`config.largest_divergence`); raised before any design is tried.
    """
    if cfg.headline_bound not in cfg.radius_bounds:
        raise InvalidConfigError(f"headline_bound: expected one of radius_bounds "
                                 f"{cfg.radius_bounds}, got {cfg.headline_bound!r}")
    if not cfg.search_grid and not seeds:
        raise InvalidConfigError("search_grid: False (no grid) needs seeds to start from, "
                                 "got none")
    spring_variants_of(cfg)                     # a bad label is refused before any work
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


def plot(result: DesignStudyResult, out: Path) -> list[Path]:
    """gamma versus iteration per bound, the index over the geometry grid, sigma_max(S), and
    every design's network in networks/ (`network_designs`, `plot_networks`)."""
    import matplotlib.pyplot as plt

    from ..figures import plot_gamma_history, plot_sensitivity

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


def main(argv, *, order: int) -> int:
    """CLI shared by studies.first_order and studies.second_order."""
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
