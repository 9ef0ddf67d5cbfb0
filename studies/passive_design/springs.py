"""The design study's designs with springs to ground (Y = K/s + Y0) and their top speeds.

`spring_variant` designs one at the headline bound (chord and r searched, or at the
headline geometry: `_spring_design`); where none meets every U_i it gathers the static
evidence and designs at the highest top speed the critical-speed search reaches
(`_top_speed_search`, studies.top_speed); `_spring_summary` records the springs, their
support shares, divergence and flutter.
"""

from __future__ import annotations

import dataclasses
import time
import warnings
from pathlib import Path

from synth import NoDesignError, PassiveCompensator, SynthError, search_geometry, synthesize
from synth.loop.geometry import NO_DESIGN, TOOL_FAILURE
from synth.start.stabilize import RANDOM_STARTS, SHAPE_STARTS

from ..designs import (Conventions, base_section, closed_loop_flutter_speed, design_mounting,
                       design_section, divergence_or_none, max_spring_for_share,
                       support_shares)
from ..records import (DesignEntry, Feasibility, Refinement, SpringSummary, SupportShares,
                       TopSpeedLimit, VariantFailure, local_optima_of)
from ..tolerances import at_most
from ..top_speed import (TopSpeedOutcome, TopSpeedProblem, bridge_plants, free_flap_limit,
                         search_top_speed)
from .config import Config, design_speeds_of
from .entry import _design_entry, _tool_failure
from .search import (RACK_SPRINGS, _feasibility, _geometry, _plants_of, _refine,
                     _spring_options_of, _store, make_plants)


def _spring_summary(cfg: Config, conventions: Conventions, params: dict,
                    comp: PassiveCompensator, evidence: Feasibility | None,
                    top_speed_search: TopSpeedLimit | None = None) -> SpringSummary:
    """The springs of a design, their support shares, and divergence and flutter apart; the
    top-speed search that set its U_i, if one did."""
    section = design_section(base_section(cfg.deck_file), params["flap_chord"], conventions)
    r = params["pinion_radius"]
    mounting = design_mounting(conventions, section, cfg.deck_file)
    springs = comp.springs
    share_bound = max_spring_for_share(section, cfg.max_support_share, r, mounting)
    divergence = {approximation: divergence_or_none(
        section, approximation=approximation, rack_stiffness=springs, pinion_radius=r,
        mounting=mounting) for approximation in ("quartic", "exact")}
    return SpringSummary(
        spring_stiffness=tuple(map(float, springs)),
        support_shares=SupportShares(**support_shares(section, springs, r, mounting)),
        max_support_share=None if share_bound is None else float(cfg.max_support_share),
        max_spring_stiffness=share_bound, divergence_speed=divergence["quartic"],
        divergence_speed_exact=divergence["exact"],
        flutter_speed=closed_loop_flutter_speed(section, comp, r, mounting),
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
        # phase1 "off": where the shapes fail, spring_variant's top-speed search runs phase 1
        # on these plants at this geometry (its bisection tries max U_i too, when it gets
        # there), so a phase-1 fallback here would only repeat its dearest trial first
        return synthesize(plants, order=cfg.order, symmetric=True, gamma_rtol=cfg.gamma_rtol,
                          max_iter=cfg.max_iter, phase1="off", **options(params)), params, None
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
    static limit is rare and phase 1's failure there its dearest trial. The bracket ends at
    cfg.top_speed_resolution. A phase-1 failure is evidence, not proof; the record says
    what limits U_top (``limited_by``)."""
    section = design_section(base_section(cfg.deck_file), params["flap_chord"], conventions)
    speeds = tuple(float(u) for u in cfg.speeds)
    r = params["pinion_radius"]
    mounting = design_mounting(conventions, section, cfg.deck_file)
    free = free_flap_limit(section, r, mounting, min(max(speeds), static_limit))
    lower = max(min(speeds), free - cfg.top_speed_resolution)
    problem = TopSpeedProblem(
        order=cfg.order, springs=True,
        max_spring=_spring_options_of(cfg, conventions)(params)["max_spring"], points=speeds,
        lower=lower, upper=max(speeds), window=max(speeds) - lower,
        resolution=cfg.top_speed_resolution, static_divergence=static_limit,
        gamma_rtol=cfg.gamma_rtol, max_iter=cfg.max_iter, shape_starts=SHAPE_STARTS,
        random_starts=RANDOM_STARTS, upper_first=False)
    return search_top_speed(bridge_plants(section, r, mounting), problem)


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
                stiffest = max_spring_for_share(
                    section, cfg.max_support_share, params["pinion_radius"],
                    design_mounting(conventions, section, cfg.deck_file))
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
