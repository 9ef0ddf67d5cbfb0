"""Numerical failures are not read as physics (issue 18 item 7): in the design studies'
variants and spring searches (and the top-speed searches: tests/studies/test_top_speed.py),
only synth's "no design" verdict (NoDesignError) means no design; any other SynthError is recorded as a failure of the tool
or raised, never taken for "no design"."""

from __future__ import annotations

from types import SimpleNamespace


from studies import passive_design
from studies.passive_design import springs as design_springs
from studies.passive_design import variants as design_variants
from studies.designs import Conventions
from studies.records import (DesignVariant, Geometry, GeometryTable, TableRow, VariantFailure,
                             VariantKey)
from synth.exceptions import NoStabilizingCompensatorError, SolverFailedError
from synth.loop.geometry import NO_DESIGN, TOOL_FAILURE

PARAMS = {"flap_chord": 1.5579, "pinion_radius": 1.0}
CFG = passive_design.Config(order=1, spring_search=False, gamma_rtol=1e-2, max_iter=5,
                            speeds=(4.0, 24.0, 49.0, 69.0), exact=False)


def _raising(error):
    def raise_(*args, **kwargs):
        raise error
    return raise_


SOLVER_FAILED = SolverFailedError("convex-concave step: Clarabel returned status "
                                  "'numerical_error'", status="numerical_error")
NO_START = NoStabilizingCompensatorError("no damper or lead/lag network stabilises plant 3")


def test_a_spring_variant_whose_top_speed_search_fails_is_a_failure_of_the_tool(monkeypatch):
    """The first design fails by verdict (so the static evidence is gathered and the
    critical-speed search starts), then the search's solver fails: the variant says the
    tool failed, and its search record says so too."""
    from studies import top_speed
    monkeypatch.setattr(design_springs, "_spring_design", _raising(NO_START))
    monkeypatch.setattr(top_speed, "max_stabilized_parameter", _raising(SOLVER_FAILED))
    entry = passive_design.spring_variant(CFG, PARAMS, Conventions("physical", "ground"),
                                          None)
    assert isinstance(entry, VariantFailure)
    assert entry.failure == TOOL_FAILURE and "SolverFailedError: " in entry.error
    assert entry.conventions == Conventions("physical", "ground")
    assert entry.top_speed_search.limited_by == "tool_failure"
    assert entry.feasibility is not None            # the static evidence, gathered first


def test_a_variant_without_a_stabilising_start_is_no_design(monkeypatch):
    monkeypatch.setattr(design_variants, "synthesize", _raising(NO_START))
    entry = design_variants._variant(CFG, PARAMS, None, Conventions("physical", "ground"),
                                    True)
    assert isinstance(entry, VariantFailure) and entry.failure == NO_DESIGN
    assert entry.feasibility is not None            # the static evidence of why


def test_a_variant_whose_solver_fails_is_a_failure_of_the_tool(monkeypatch):
    monkeypatch.setattr(design_variants, "synthesize", _raising(SOLVER_FAILED))
    entry = design_variants._variant(CFG, PARAMS, None, Conventions("physical", "ground"),
                                    True)
    assert isinstance(entry, VariantFailure) and entry.failure == TOOL_FAILURE
    assert entry.feasibility is None                 # no evidence claimed for a failure


def test_a_study_lists_where_the_tool_failed():
    result = SimpleNamespace(
        geometry_tables=(GeometryTable(pinion_radius_bound=1.0, rows=(
            TableRow(params=Geometry(flap_chord=1.3, pinion_radius=1.0), index=float("inf"),
                     stage="grid", error="SolverFailedError: x", failure=TOOL_FAILURE),
            TableRow(params=Geometry(flap_chord=1.5, pinion_radius=1.0), index=float("inf"),
                     stage="grid", error="NoStabilizingCompensatorError: y",
                     failure=NO_DESIGN))),),
        variants=(_variant("independent", Conventions(),
                           VariantFailure(error="SolverFailedError: z", failure=TOOL_FAILURE)),
                  _variant("conventions", Conventions("physical", "paper"),
                           VariantFailure(error="no start"))))
    assert passive_design.tool_failures(result) == [
        "r <= 1.0 m, grid {'flap_chord': 1.3, 'pinion_radius': 1.0}: SolverFailedError: x",
        "variant independent: SolverFailedError: z"]


def _variant(kind, conventions, outcome) -> DesignVariant:
    return DesignVariant(key=VariantKey(kind=kind, conventions=conventions), outcome=outcome)


def test_the_main_job_s_report_lists_the_failures_of_the_tool():
    from studies.reproduce_report import _tool_failures_section
    study = SimpleNamespace(geometry_tables=(), variants=(
        _variant("independent", Conventions(),
                 VariantFailure(error="SolverFailedError: z", failure=TOOL_FAILURE)),))
    clean_search = SimpleNamespace(limited_by="static_divergence", limit="static divergence")
    row = SimpleNamespace(share=0.1, search=SimpleNamespace(
        limited_by="tool_failure", limit="failure of the tool: SolverFailedError: w"))
    result = SimpleNamespace(no_springs=SimpleNamespace(share=0.0, search=clean_search),
                             by_share=(row,), paper_coupling=None)
    lines = _tool_failures_section([("first order", study)], result)
    assert "## Failures of the tool" in lines
    assert "- first order: variant independent: SolverFailedError: z" in lines
    assert "- frontier, share 0.1: failure of the tool: SolverFailedError: w" in lines
    clean = SimpleNamespace(geometry_tables=(), variants=())
    quiet = SimpleNamespace(no_springs=SimpleNamespace(share=0.0, search=clean_search),
                            by_share=(), paper_coupling=None)
    assert _tool_failures_section([("first order", clean)], quiet)[-1].startswith("None: ")
