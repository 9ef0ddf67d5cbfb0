"""The geometry of the design study: plants, saved points, grid search, refinement, evidence.

`make_plants` builds the plant family of one geometry (flap chord, pinion radius),
`_store_name` / `_store` the saved points of one family (studies.common.PointStore, version
POINT_SCHEMA), `_search` the grid search (synth.search_geometry), `_refine` the continuous
refinement of a bound's best point (synth.refine_geometry) above `chord_lower_limit`, and
`_feasibility` the static divergence evidence of why a specification can fail.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import math
from pathlib import Path

from scipy.optimize import brentq

from models import ControlledSection, divergence_speed
from synth import NoDesignError, refine_geometry, search_geometry
from synth.loop.geometry import best_point
from synth.serialization import number_or

from ..common import PointStore
from ..designs import (Conventions, base_section, deck_anchor, design_mounting, design_section,
                       divergence_or_none, max_spring_for_share, plant_family)
from ..exceptions import NoDesignFoundError
from ..records import DivergenceRow, Feasibility, Geometry, SpringRow
from ..tolerances import at_most, is_close
from .config import Config, design_speeds_of


def make_plants(params: dict, *, deck_file, conventions: tuple, speeds: tuple,
                reverse_wind: bool = False) -> list:
    """Plant family of one grid point (module level, so joblib can pickle it)."""
    base = base_section(deck_file)
    conventions = Conventions(*conventions)
    section = design_section(base, params["flap_chord"], conventions)
    return plant_family(section, speeds, params["pinion_radius"],
                        design_mounting(conventions, section, deck_file),
                        reverse_wind=reverse_wind)


#: Version of the saved design points (DIR/points): part of every store's name, so that
#: points written by an older version are solved again, not misread. Raise it whenever the
#: stored form or the meaning of its numbers changes. 2: strict JSON (null for non-finite
#: numbers), the convex step of synth.loop.step, the refinement stage. 3: PassiveDesign records
#: its norm fall-backs. 4: the positive-real screen of springs (synth.certify.positive_real), the
#: anchor in the store name. 5: each point records the kind of its failure, under keys of
#: canonical JSON (synth.loop.geometry.TASK_KEY_VERSION 2), so that no old point is counted as
#: reused either. 6: each certificate names the tests that decided it (method).
POINT_SCHEMA = 6


def _store_name(cfg: Config, conventions: Conventions, springs: bool = False) -> str:
    """Directory of one plant family's saved points: schema, deck, speeds and conventions.

    The search's own keys name stage, geometry, warm start and options but not the plants,
    so the family is in the directory name, after the schema version (POINT_SCHEMA). Other
    code changes are not: after changing the model, start in a fresh output directory.
    The speeds are those of the plant sets (`design_speeds_of`): U_m joins them with a
    speed margin, and without one the name is that of a study without the option. The deck's
    anchor hardware (`deck_anchor`) is in the digest beside its section, as it was when
    sections carried it, so that a deck's saved points keep their digest.
    """
    deck = base_section(cfg.deck_file).to_json_dict()
    anchor = deck_anchor(cfg.deck_file)
    if anchor is not None:
        deck["anchor"] = dataclasses.asdict(anchor)
    family = json.dumps({"section": deck, "speeds": list(design_speeds_of(cfg))},
                        sort_keys=True)
    digest = hashlib.sha256(family.encode()).hexdigest()[:12]
    return (f"v{POINT_SCHEMA}_order{cfg.order}_{conventions.inertia}_{conventions.mounting}_"
            f"{'springs' if springs else 'symmetric'}_{digest}")


def _plants_of(cfg: Config, conventions: Conventions):
    """The picklable plant-family map of a study (chord and r -> plants at the U_i, and at
    U_m with a speed margin: `design_speeds_of`)."""
    return functools.partial(make_plants, deck_file=cfg.deck_file,
                             conventions=dataclasses.astuple(conventions),
                             speeds=design_speeds_of(cfg))


def _store(cfg: Config, conventions: Conventions, store_dir: Path | None, springs: bool = False):
    return None if store_dir is None else PointStore(
        Path(store_dir) / _store_name(cfg, conventions, springs))


def _search(cfg: Config, conventions: Conventions, bound: float, store_dir: Path | None,
            progress, seeds=()):
    """The grid search with r <= bound (one search serves every smaller bound too).

    synthesize's default phase 1 fallback applies at every point (and in `_refine`): a point
    the shapes cannot start may still get a design; at a chord that diverges statically
    below max U_i phase 1 returns at once (synth.static_obstructions)."""
    radii = tuple(r for r in cfg.pinion_radii if at_most(r, bound))
    grid = {"flap_chord": cfg.flap_chords, "pinion_radius": radii} if cfg.search_grid else None
    return search_geometry(_plants_of(cfg, conventions), grid,
                           order=cfg.order, symmetric=True, n_jobs=cfg.n_jobs,
                           gamma_rtol=cfg.grid_gamma_rtol, max_iter=cfg.grid_max_iter,
                           progress=progress, checkpoint=_store(cfg, conventions, store_dir),
                           seeds=seeds, warm_starts=cfg.grid_warm_starts)


def _best_within(table, bound: float):
    """The best solved point of a search table with r <= bound.

    Raises
    ------
    NoDesignFoundError
        None of those points has a design, each by the loop's verdict.
    synth.exceptions.SynthError
        None has a design and some failed for numerical reasons (a failure of the tool).
    """
    within = [p for p in table if at_most(dict(p.params)["pinion_radius"], bound)]
    try:
        return best_point(within, f"the grid with pinion radius <= {bound} m")
    except NoDesignError as verdict:
        raise NoDesignFoundError(str(verdict)) from verdict


def chord_lower_limit(cfg: Config, conventions: Conventions, chord: float) -> float:
    """The smallest chord [m] below ``chord`` at which open-loop divergence exceeds max U_i
    (U_m with a speed margin: the top of `design_speeds_of`).

    Divergence is static and a network with finite Y(0) exerts no static force, so below
    this chord no design can be stable at the top design speed. Found by bisection (brentq,
    to 1e-6 m) in the interval of ``feasibility_chords`` where the divergence speed crosses
    max U_i below ``chord``; the smallest tabulated chord if it never does.
    """
    base, top = base_section(cfg.deck_file), max(design_speeds_of(cfg))

    def margin(c):
        return divergence_speed(ControlledSection(design_section(base, c, conventions))) - top

    below = sorted(c for c in cfg.feasibility_chords if c < chord) + [chord]
    for lo, hi in zip(below[-2::-1], below[:0:-1]):
        if margin(lo) <= 0 < margin(hi):
            return float(brentq(margin, lo, hi, xtol=1e-6))
    return float(below[0])


def _spring_options(params: dict, *, deck_file, conventions: tuple, share: float) -> dict:
    """The loop's options at one geometry of a design with springs: max_spring from the
    pitch support share (module level, so joblib can pickle it)."""
    conventions = Conventions(*conventions)
    section = design_section(base_section(deck_file), params["flap_chord"], conventions)
    mounting = design_mounting(conventions, section, deck_file)
    return {"springs": True, "max_spring": max_spring_for_share(
        section, share, params["pinion_radius"], mounting)}


def _spring_options_of(cfg: Config, conventions: Conventions):
    return functools.partial(_spring_options, deck_file=cfg.deck_file,
                             conventions=dataclasses.astuple(conventions),
                             share=cfg.max_support_share)


def _refine(cfg: Config, conventions: Conventions, bound: float, start, store_dir,
            springs: bool = False):
    """synth.refine_geometry of one bound's best point in (chord, r), brackets from the grid.

    Without springs the chord stays above `chord_lower_limit`; with springs (which move
    divergence) only above the smallest tabulated chord.
    """
    chord, radius = start.params[0][1], start.params[1][1]
    radii = sorted(r for r in cfg.pinion_radii if at_most(r, bound))
    chords = sorted(cfg.flap_chords)
    lowest = (min(cfg.feasibility_chords) if springs
              else chord_lower_limit(cfg, conventions, chord))
    limits = {"flap_chord": (lowest, cfg.max_flap_chord),
              "pinion_radius": (min(radii), bound)}
    limits = {name: (lo, hi) for name, (lo, hi) in limits.items()   # a single admissible
              if hi - lo > cfg.refine_xatol}                        # value is not searched

    def neighbours(values, x, lo, hi):
        left = [v for v in values if v < x and not is_close(v, x)]
        right = [v for v in values if v > x and not is_close(v, x)]
        return (max(left[-1] if left else lo, lo), min(right[0] if right else hi, hi))

    grids = {"flap_chord": (chords, chord), "pinion_radius": (radii, radius)}
    brackets = {name: neighbours(*grids[name], *limits[name]) for name in limits}
    return refine_geometry(_plants_of(cfg, conventions), start, limits,
                           xatol={name: cfg.refine_xatol for name in limits},
                           brackets=brackets, order=cfg.order, symmetric=True,
                           gamma_rtol=cfg.gamma_rtol, max_iter=cfg.max_iter,
                           checkpoint=_store(cfg, conventions, store_dir, springs),
                           point_options=_spring_options_of(cfg, conventions) if springs else None,
                           scan_points=cfg.refine_scan_points)


#: Springs to ground on the racks [N/m] for the static evidence of `_feasibility`.
RACK_SPRINGS = (0.0, 1e2, 1e3, 1e4, 1e5)


def _feasibility(cfg: Config, conventions: Conventions, pinion_radius: float,
                 springs=RACK_SPRINGS) -> Feasibility:
    """Why a specification can fail: static divergence against the highest U_i.

    Divergence is static, and a passive network acts statically only through its spring to
    ground K0 = lim s Y(s) >= 0 (none if Y(0) is finite). So the open-loop divergence speed
    per chord, and its change with K0 at the given pinion radius (quartic and exact C), bound
    what any passive design can reach: if no admissible K0 >= 0 lifts divergence above
    max U_i, the specification "stable at every U_i" cannot be met. With a speed margin the
    specification reaches U_m, the Feasibility's ``max_wind_speed``.
    """
    base = base_section(cfg.deck_file)
    rows = []
    for chord in cfg.feasibility_chords:
        section = design_section(base, chord, conventions)
        mounting = design_mounting(conventions, section, cfg.deck_file)
        rows.append(DivergenceRow(
            flap_chord=float(chord), divergence_speed=divergence_speed(ControlledSection(section)),
            divergence_speed_exact=divergence_speed(ControlledSection(section),
                                                    approximation="exact"),
            divergence_with_rack_spring=tuple(
                SpringRow(spring_stiffness=float(k), **{
                    key: number_or(divergence_or_none(
                        section, approximation=approximation, rack_stiffness=k,
                        pinion_radius=pinion_radius, mounting=mounting), math.inf)
                    for key, approximation in (("divergence_speed", "quartic"),
                                               ("divergence_speed_exact", "exact"))})
                for k in springs)))
    return Feasibility(max_wind_speed=float(max(design_speeds_of(cfg))),
                       pinion_radius=float(pinion_radius), conventions=conventions,
                       divergence_by_chord=tuple(rows))


def _geometry(params) -> Geometry:
    """The Geometry record of a search's parameters (synth.GeometryPoint.params pairs or a
    dict of flap_chord and pinion_radius)."""
    params = dict(params)
    return Geometry(flap_chord=float(params["flap_chord"]),
                    pinion_radius=float(params["pinion_radius"]))
