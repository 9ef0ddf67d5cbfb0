"""The design study's variants of its headline design.

`_variants` makes them all: independent compensators (Y_l != Y_t) and the other conventions
of errata E3/E4 (`_variant`), the speed-refined designs of every bound (`_speed_refined`,
keyed by `speed_refined_key`; `_agrees_between_speeds` where no round is needed) and the
designs with springs to ground (SPRING_VARIANTS, studies.passive_design.springs).
"""

from __future__ import annotations

import dataclasses
import math
import time
import warnings
from pathlib import Path

from joblib import Parallel, delayed

from synth import NoDesignError, PassiveCompensator, SynthError, synthesize

from ..designs import (Conventions, base_section, continuous_index, design_mounting,
                       design_section)
from ..exceptions import InvalidConfigError
from ..records import DesignEntry, DesignVariant, SpeedRefinement, VariantFailure, VariantKey
from .config import Config, design_speeds_of
from .entry import _design_entry, _tool_failure
from .search import _feasibility, make_plants
from .springs import spring_variant


#: The designs with springs to ground (Y = K/s + Y0, synth.synthesize(springs=True)) of
#: every design study, at the headline bound: the physically consistent model (physical
#: inertia, mounting "ground") with the pitch support share bounded (Config.max_support_share),
#: the paper's model for comparison, and two more mountings of the networks' far side: a
#: compliant anchor ("anchor": the deck file's [anchor] or models.default_anchor) and the
#: deck itself ("hinge", a hinge impedance).
SPRING_VARIANTS = tuple(VariantKey(kind="springs", conventions=c) for c in (
    Conventions("physical", "ground"), Conventions("paper", "paper"),
    Conventions("physical", "anchor"), Conventions("physical", "hinge")))


def spring_variants_of(cfg: Config) -> tuple[VariantKey, ...]:
    """The designs with springs a study makes: cfg.spring_variants's labels among
    SPRING_VARIANTS (every one when None), in SPRING_VARIANTS's order.

    Raises
    ------
    InvalidConfigError
        A label that is not one of SPRING_VARIANTS's.
    """
    if cfg.spring_variants is None:
        return SPRING_VARIANTS
    labels = [key.label for key in SPRING_VARIANTS]
    unknown = [label for label in cfg.spring_variants if label not in labels]
    if unknown:
        raise InvalidConfigError(f"spring_variants: expected labels among {labels}, found "
                                 f"{unknown}")
    return tuple(key for key in SPRING_VARIANTS if key.label in cfg.spring_variants)


def _variants(cfg: Config, headline: DesignEntry, conventions: Conventions,
              store_dir: Path | None = None, others=()) -> tuple[DesignVariant, ...]:
    """Independent compensators, the other E3/E4 conventions, the designs with springs and
    the speed-refined designs (`_speed_refined`, keyed by `speed_refined_key`: the
    ``headline`` design's and the design's of every other bound in ``others``, each a
    DesignEntry; `_agrees_between_speeds` when it needs no round).

    The designs at the headline geometry are independent of each other and run in parallel
    (joblib); with ``cfg.spring_search`` the spring designs search their own geometry
    (each search is parallel itself), one after another.
    """
    params = {"flap_chord": headline.flap_chord, "pinion_radius": headline.pinion_radius}
    comp = headline.compensator
    cases = [(VariantKey(kind="independent", conventions=conventions), False)] + [
        (VariantKey(kind="conventions", conventions=other), True)
        for other in (Conventions("physical", "paper"), Conventions("paper", "ground"),
                      Conventions("physical", "ground"))]
    jobs = {key: delayed(_variant)(cfg, params, comp, key.conventions, symmetric)
            for key, symmetric in cases}
    agreed = {}     # the bounds' designs that are their own speed-refined designs
    for entry in [headline, *others]:
        bound = entry.pinion_radius_bound
        key = speed_refined_key(bound, cfg.headline_bound)
        reused = _agrees_between_speeds(cfg, entry)
        if reused is not None:
            agreed[key] = jobs[key] = reused
        else:
            jobs[key] = delayed(_speed_refined)(
                dataclasses.replace(cfg, headline_bound=bound),
                {"flap_chord": entry.flap_chord, "pinion_radius": entry.pinion_radius},
                entry.compensator, conventions)
    if not cfg.spring_search:
        jobs.update({key: delayed(spring_variant)(cfg, params, key.conventions, None)
                     for key in spring_variants_of(cfg)})
    # the dearest first (`_cost_rank`), so that the processes end together; the entries
    # keep the order above
    slow_first = sorted((key for key in jobs if key not in agreed), key=_cost_rank)
    done = dict(zip(slow_first, Parallel(n_jobs=cfg.n_jobs)(jobs[k] for k in slow_first)))
    entries = [DesignVariant(key=key, outcome=agreed[key] if key in agreed else done[key])
               for key in jobs]
    if cfg.spring_search:
        entries += [DesignVariant(key=key, outcome=spring_variant(cfg, params,
                                                                  key.conventions, store_dir))
                    for key in spring_variants_of(cfg)]
    return tuple(entries)


#: The variants' usual cost, dearest first (the main job's: the top-speed search of the
#: springs on a compliant anchor, 7-18 s; the independent channels' 45-47 convex steps, 9-10
#: s; the springs across the hinge, 6 s; every other variant, 0.5-3 s). Longest first is what
#: lets two processes end together: the anchor's search started last left one core idle.
_DEAREST = (("springs", "anchor"), ("independent", None), ("springs", "hinge"),
            ("springs", None))


def _cost_rank(key: VariantKey) -> int:
    """The position of ``key`` in _DEAREST (mounting None: any), len(_DEAREST) if absent."""
    return next((rank for rank, (kind, mounting) in enumerate(_DEAREST)
                 if key.kind == kind and mounting in (None, key.conventions.mounting)),
                len(_DEAREST))


def _variant(cfg: Config, params: dict, comp: PassiveCompensator, conventions: Conventions,
             symmetric: bool) -> DesignEntry | VariantFailure:
    """One variant's design: independent channels started from the headline design, or a
    symmetric design from a cold start under other conventions (with the static
    feasibility evidence when none is found)."""
    start = time.perf_counter()
    plants = make_plants(params, deck_file=cfg.deck_file,
                         conventions=dataclasses.astuple(conventions),
                         speeds=design_speeds_of(cfg))
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            design = synthesize(plants, order=cfg.order, symmetric=symmetric,
                                initial=None if symmetric else comp,
                                gamma_rtol=cfg.gamma_rtol, max_iter=cfg.max_iter)
        return _design_entry(design, params, cfg.headline_bound, cfg, conventions,
                             time.perf_counter() - start,
                             warnings=tuple(sorted({str(w.message) for w in caught})))
    except NoDesignError as error:
        message = f"{type(error).__name__}: {error}"
        if not symmetric:
            return VariantFailure(error=message)
        return VariantFailure(error=message, conventions=conventions, feasibility=_feasibility(
            dataclasses.replace(cfg, feasibility_chords=(params["flap_chord"],)),
            conventions, params["pinion_radius"]))
    except SynthError as error:
        return _tool_failure(error, conventions if symmetric else None)


def speed_refined_key(bound: float, headline_bound: float) -> VariantKey:
    """The variant key of the speed-refined design of the bound ``bound`` on r [m] (the
    headline's conventions): no bound in the key for the headline bound (label
    ``speed_refined``), else the bound (``speed_refined,bound=B``)."""
    return VariantKey(kind="speed_refined", conventions=Conventions(),
                      pinion_radius_bound=None if bound == headline_bound else float(bound))


#: Issue 11's agreement of a speed-refined design: its continuous index within 0.1 % of
#: the index over its plant set.
SPEED_REFINED_RTOL = 1e-3
#: Designs a speed refinement may make; each adds one speed, and the worst speed of the
#: designs so far has needed at most three.
SPEED_REFINED_ROUNDS = 6


def _agrees_between_speeds(cfg: Config, entry: DesignEntry) -> DesignEntry | None:
    """A bound's design as its own speed-refined design, when `_speed_refined` would end
    with its first round: without a speed margin its plant set is the U_i, so its index is
    the set's, and its continuous index (its evaluation's: studies.designs.continuous_index
    over the same U_i) already agrees within SPEED_REFINED_RTOL. That first round would
    only design it again from itself on the same plants (in the main job's runs measured, to
    the last digit) and evaluate it again. None when a round is needed (or a margin is set).
    """
    found = entry.evaluation.index_continuous
    if cfg.speed_margin != 0 or found is None or not math.isfinite(entry.index):
        return None
    agreement = found.index / entry.index - 1.0
    if agreement > SPEED_REFINED_RTOL:
        return None
    return entry.model_copy(update={
        "wall_time": 0.0, "refinement": None,
        "speed_refinement": SpeedRefinement(added_speeds=(), set_index=entry.index,
                                            agreement=float(agreement), rounds=0,
                                            converged=True)})


def _speed_refined(cfg: Config, params: dict, comp: PassiveCompensator,
                   conventions: Conventions) -> DesignEntry | VariantFailure:
    """The headline design redone until the gaps between the U_i cannot be exploited.

    The index (11) takes the U_i only. Here the worst speed between them (studies.designs.
    continuous_index) joins the plant set and the design is repeated, warm-started from the
    last one, until the continuous index is within SPEED_REFINED_RTOL of the index over the
    set. The entry's ``index`` is the index over the U_i (exact norms, the evaluation's);
    ``speed_refinement`` records the added speeds and the set's index.
    """
    start = time.perf_counter()
    section = design_section(base_section(cfg.deck_file), params["flap_chord"], conventions)
    added, design = [], None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for rounds in range(1, SPEED_REFINED_ROUNDS + 1):
            if design is not None:      # the worst speed of the last design joins the set
                added.append(worst.wind_speed)
            plants = make_plants(params, deck_file=cfg.deck_file,
                                 conventions=dataclasses.astuple(conventions),
                                 speeds=tuple(sorted(design_speeds_of(cfg) + tuple(added))))
            try:
                design = synthesize(plants, order=cfg.order, symmetric=True,
                                    initial=comp if design is None else design.compensator,
                                    gamma_rtol=cfg.gamma_rtol, max_iter=cfg.max_iter)
            except NoDesignError as error:
                return VariantFailure(error=f"{type(error).__name__}: {error}")
            except SynthError as error:
                return _tool_failure(error)
            worst = continuous_index(section, design.compensator, params["pinion_radius"],
                                     design_mounting(conventions, section, cfg.deck_file),
                                     cfg.speeds)
            agreement = worst.index / design.index - 1.0
            if agreement <= SPEED_REFINED_RTOL:
                break
    return _design_entry(design, params, cfg.headline_bound, cfg, conventions,
                         time.perf_counter() - start,
                         warnings=tuple(sorted({str(w.message) for w in caught})),
                         speed_refinement=SpeedRefinement(
                             added_speeds=tuple(map(float, added)),
                             set_index=float(design.index), agreement=float(agreement),
                             rounds=rounds, converged=bool(agreement <= SPEED_REFINED_RTOL)))
