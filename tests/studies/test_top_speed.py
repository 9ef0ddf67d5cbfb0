"""studies.top_speed: the critical-speed search of a top design speed, its range, and what
it says limits the answer, on a family with an analytic limit.

P_p(s) = s / (s^2 - 0.02 s + (1 - p)) (as in tests/synth/test_critical.py): a negatively
damped oscillator that a damper stabilises, whose stiffness 1 - p vanishes at p = 1, so
that no positive-real Y without a spring stabilises it from p = 1 on (the closed loop's
characteristic polynomial at s = 0 is 1 - p): a static divergence at p = 1.
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from studies import top_speed
from studies.records import TopSpeedLimit
from synth.exceptions import SolverFailedError

#: Design points avoiding p = 1 itself (a pole-zero cancellation at s = 0 there).
POINTS = tuple(np.round(np.arange(0.05, 1.5, 0.2), 10))
RESOLUTION = 0.05


def _oscillator(p):
    return control.ss([[0.0, 1.0], [-(1.0 - p), 0.02]], [[0.0], [1.0]], [[0.0, 1.0]], [[0.0]])


def _problem(**fields) -> top_speed.TopSpeedProblem:
    values = dict(order=1, springs=False, max_spring=None, points=POINTS, lower=0.05,
                  upper=1.45, window=0.2, resolution=RESOLUTION, static_divergence=math.inf,
                  gamma_rtol=1e-2, max_iter=5, shape_starts=1, random_starts=1)
    return top_speed.TopSpeedProblem(**(values | fields))


def _bracketed(record: TopSpeedLimit) -> None:
    successes = [t.top_speed for t in record.trials if t.stabilizes]
    failures = [t.top_speed for t in record.trials if not t.stabilizes]
    assert max(successes) == record.top_speed < min(failures) == record.first_failure
    assert record.first_failure - record.top_speed <= RESOLUTION


# just below the limit the sensitivity is large and the loop may stall (it says so)
@pytest.mark.filterwarnings("ignore:synthesize. stalled:RuntimeWarning")
@pytest.mark.filterwarnings("ignore:synthesize. reached max_iter:RuntimeWarning")
def test_without_a_known_bound_phase1_limits_it_below_the_window():
    """The window [1.25, 1.45] has no stabilising compensator, so the rest of the range is
    searched; the answer is the analytic p = 1 to the resolution, limited by phase 1 (which
    proves the static obstruction at the first failure, and says so)."""
    outcome = top_speed.search_top_speed(_oscillator, _problem())
    record = outcome.record
    assert record.limited_by == "phase1"
    assert "phase 1 found no stabilising compensator above" in record.limit
    assert "static divergence" in record.limit                  # synth's obstruction proof
    assert 1.0 - RESOLUTION <= record.top_speed < 1.0 < record.first_failure
    _bracketed(record)
    # the window's lower end first (1.45 - 0.2, a rounding), then the rest from the lowest
    first, second = record.trials[:2]
    assert first.top_speed == pytest.approx(1.25, abs=1e-12) and not first.stabilizes
    assert second.top_speed == 0.05 and second.stabilizes
    assert all(c.passed for c in outcome.design.certificates)
    assert record.design_method == outcome.design.method
    assert TopSpeedLimit.model_validate_json(record.model_dump_json()) == record


@pytest.mark.filterwarnings("ignore:synthesize. stalled:RuntimeWarning")
@pytest.mark.filterwarnings("ignore:synthesize. reached max_iter:RuntimeWarning")
def test_a_known_static_bound_ends_the_range_and_limits_it():
    """With the bound p = 1 given, the range ends STATIC_GAP resolutions below it, the
    window holds the answer (two trials), and the statics limit it."""
    record = top_speed.search_top_speed(_oscillator, _problem(static_divergence=1.0)).record
    end = 1.0 - top_speed.STATIC_GAP * RESOLUTION
    assert record.upper == end and record.lower == 0.05
    assert record.limited_by == "static_divergence" and record.top_speed == end
    assert record.first_failure is None and len(record.trials) == 2
    assert "static divergence at 1 " in record.limit


def test_the_upper_end_when_nothing_limits_it():
    """Below p = 1 every top parameter has a stabilising damper: the range's end is it."""
    record = top_speed.search_top_speed(_oscillator, _problem(upper=0.65)).record
    assert record.limited_by == "upper_end" and record.top_speed == 0.65
    assert record.first_failure is None


def test_a_failure_of_the_tool_is_recorded_not_read_as_no_design(monkeypatch):
    def fail(*args, **kwargs):
        raise SolverFailedError("convex-concave step: Clarabel returned status "
                                "'solver_error'", status="solver_error")
    monkeypatch.setattr(top_speed, "max_stabilized_parameter", fail)
    outcome = top_speed.search_top_speed(_oscillator, _problem())
    assert outcome.design is None and outcome.record.top_speed is None
    assert outcome.record.limited_by == "tool_failure" and outcome.record.design_method == ""
    assert "SolverFailedError: convex-concave step" in outcome.record.limit


def test_the_record_refuses_inconsistent_fields():
    fields = dict(top_speed=None, first_failure=None, lower=0.0, upper=1.0, resolution=0.1,
                  static_divergence=math.inf, limited_by="upper_end", limit="", design_method="",
                  loop_error="", trials=(), wall_time=0.0)
    with pytest.raises(ValueError, match="limited_by: 'upper_end' only with a design"):
        TopSpeedLimit(**fields)
    with pytest.raises(ValueError, match="top_speed, design_method"):
        TopSpeedLimit(**(fields | dict(limited_by="phase1", design_method="phase1")))


@pytest.mark.slow
def test_the_deck_hinge_at_order_3_has_a_certified_design():
    """issue 20: this search (studies.benchmark_synth --phase1) ended as a failure of the tool:
    at its top the two exact norm methods were 4e-5 apart on a norm of 1.27e4, against a
    fixed 1e-6. The norm is known there only to n u kappa (synth.certify.design), so the
    verification holds them to that, records it, and the design exists."""
    from studies.benchmark_synth import BRIDGE_GEOMETRY, BRIDGE_SEARCH, _bridge
    from studies.designs import PAPER_SPEEDS
    from synth.certify.design import NORM_RTOL
    from synth.certify.norms import sensitivity_response
    from synth.loop.convex_concave import GAMMA_RTOL, MAX_ITER
    from synth.start.stabilize import RANDOM_STARTS, SHAPE_STARTS

    section, mounting, max_spring = _bridge("bridge: deck hinge")
    plant_of = top_speed.bridge_plants(section, BRIDGE_GEOMETRY[1], mounting)
    outcome = top_speed.search_top_speed(plant_of, top_speed.TopSpeedProblem(
        order=3, springs=True, max_spring=max_spring, points=PAPER_SPEEDS, **BRIDGE_SEARCH,
        static_divergence=math.inf, gamma_rtol=GAMMA_RTOL, max_iter=MAX_ITER,
        shape_starts=SHAPE_STARTS, random_starts=RANDOM_STARTS))
    record, design = outcome.record, outcome.design
    assert record.limited_by == "phase1" and design is not None and not record.refused
    assert 0 < record.first_failure - record.top_speed <= record.resolution
    # at the top the conditioning, not the fixed norm_rtol, set the agreement
    assert design.norm_rtols[-1] > NORM_RTOL
    # the index is a true norm: sigma_max at its own peak, evaluated apart from both norm
    # methods, is no larger (to the accuracy recorded for that norm)
    top = plant_of(record.top_speed)
    at_peak = sensitivity_response([top], design.compensator, [design.peak_frequencies[-1]])
    assert at_peak[0, 0] <= design.norms[-1] * (1 + design.norm_rtols[-1])
