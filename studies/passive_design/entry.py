"""The records a design study's synthesis becomes: a design entry, or a failure of the tool.

`_design_entry` evaluates a verified design like the paper's (studies.designs.evaluate) and
records it with its certificate, diagnostics and network (a DesignEntry); `_tool_failure`
records a synthesis that failed for numerical reasons (a VariantFailure of kind
TOOL_FAILURE), never as "no design".
"""

from __future__ import annotations

import logging

from synth import SynthError
from synth.loop.geometry import TOOL_FAILURE

from ..designs import Conventions, base_section, design_mounting, design_section, evaluate
from ..records import CertificateSummary, DesignEntry, Diagnostics, VariantFailure
from .config import Config, _margin_warning
from .networks import network_record

logger = logging.getLogger(__name__)


def _design_entry(design, params, bound, cfg: Config, conventions: Conventions,
                  wall_time: float, **extra) -> DesignEntry:
    """One design, evaluated like the paper's (studies.designs.evaluate); ``extra`` sets the
    optional fields of DesignEntry (refinement, warnings, ...).

    Its ``index`` is the evaluation's, over the U_i (exact norms): the design's own when its
    plant set is the U_i (the same number), the paper's index when the set had more speeds
    (a speed margin's U_m, a speed-refined design's added speeds). With a speed margin a
    critical speed below U_m adds a warning (`_margin_warning`).
    """
    base = base_section(cfg.deck_file)
    section = design_section(base, params["flap_chord"], conventions)
    evaluation = evaluate(section, design.compensator, params["pinion_radius"],
                          design_mounting(conventions, section, cfg.deck_file),
                          speeds=cfg.speeds, exact=cfg.exact)
    extra["warnings"] = tuple(sorted(set(extra.get("warnings", ()))
                                     | set(_margin_warning(cfg, evaluation))))
    return DesignEntry(
        compensator=design.compensator,
        pinion_radius=float(params["pinion_radius"]), pinion_radius_bound=float(bound),
        flap_chord=float(params["flap_chord"]), conventions=conventions,
        evaluation=evaluation, certificate=CertificateSummary.of(design.certificates),
        gamma_history=tuple(map(float, design.gamma_history)),
        iterations=int(design.iterations), converged=bool(design.converged),
        diagnostics=Diagnostics.of(design),
        network=network_record(design.compensator),
        wall_time=float(wall_time), **extra)


def _tool_failure(error: SynthError, conventions: Conventions | None = None) -> VariantFailure:
    """A variant whose synthesis failed for numerical reasons: recorded as a failure of the
    tool (VariantFailure.failure TOOL_FAILURE, logged at DEBUG), never as "no design"."""
    logger.debug("variant %s: the tool failed: %s: %s", conventions, type(error).__name__,
                 error)
    return VariantFailure(error=f"{type(error).__name__}: {error}", conventions=conventions,
                          failure=TOOL_FAILURE)
