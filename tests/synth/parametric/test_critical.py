"""Tests of synth/parametric/critical.py (the largest top parameter phase 1 reaches, then the loop).

The reference family has an analytic limit. P_p(s) = s / (s^2 - 0.02 s + (1 - p)): a
negatively damped oscillator (a damper fixes it) whose stiffness 1 - p vanishes at p = 1.
Without springs no positive-real Y stabilises it beyond p = 1: the closed loop's
characteristic polynomial at s = 0 is 1 - p (synth.start.stabilize.static_obstructions). A spring
K/s adds K to the stiffness, so with K <= K_max the limit is p = 1 + K_max.
"""

from __future__ import annotations

import json

import control
import numpy as np
import pytest

from synth.parametric.critical import max_stabilized_parameter
from synth.exceptions import InvalidInputError, SolverFailedError
from synth.start.initial import SPRING_BOUND_RTOL

#: Design points avoiding p = 1 itself (where P has a pole-zero cancellation at s = 0).
POINTS = tuple(np.round(np.arange(0.05, 1.5, 0.1), 10))
RESOLUTION = 0.02
QUICK = dict(shape_starts=1, random_starts=1)


def _oscillator(p):
    return control.ss([[0.0, 1.0], [-(1.0 - p), 0.02]], [[0.0], [1.0]], [[0.0, 1.0]], [[0.0]])


def _closed_loop_abscissa(p, comp):
    """Independent of synth's loop: the characteristic polynomial written out,
    (s^2 - 0.02 s + 1 - p) d0(s) + s^2 n0(s) + K d0(s) for Y = K/s + n0/d0."""
    num, den = np.asarray(comp.num[0]), np.asarray(comp.den[0])
    char = np.polyadd(np.polymul([1.0, -0.02, 1.0 - p], den), np.polymul([1.0, 0.0], num))
    if den[-1] == 0.0:                   # Y = num / (s d0): multiply through by s
        char = np.polyadd(np.polymul([1.0, -0.02, 1.0 - p], den[:-1]), num)
    return float(np.roots(char).real.max())


def _check_monotone(result):
    successes = [t.top for t in result.trials if t.stabilizes]
    failures = [t.top for t in result.trials if not t.stabilizes]
    assert max(successes) == result.top
    if failures:
        assert max(successes) < min(failures) == result.first_failure
        assert result.first_failure - result.top <= result.resolution


# just below the divergence the sensitivity is large and the loop may stall (it says so)
@pytest.mark.filterwarnings("ignore:synthesize. stalled:RuntimeWarning")
def test_without_springs_the_limit_is_the_static_divergence():
    result = max_stabilized_parameter(_oscillator, POINTS, order=1, resolution=RESOLUTION,
                                      **QUICK)
    _check_monotone(result)
    # the analytic limit p = 1, to the bisection's resolution
    assert 1.0 - RESOLUTION <= result.top < 1.0 < result.first_failure <= 1.0 + RESOLUTION
    assert "no compensator without springs can stabilise" in result.limit
    assert "static divergence" in result.limit
    design = result.design
    assert design is not None and all(c.passed for c in design.certificates)
    assert design.start == "given"
    assert result.parameters[-1] == result.top and len(result.parameters) == len(design.norms)
    for p in result.parameters:
        assert _closed_loop_abscissa(p, design.compensator) < 0


@pytest.mark.filterwarnings("ignore:synthesize. stalled:RuntimeWarning")
def test_with_springs_the_limit_moves_by_the_largest_spring():
    k_max = 0.3
    result = max_stabilized_parameter(_oscillator, POINTS, order=1, resolution=RESOLUTION,
                                      springs=True, max_spring=k_max, **QUICK)
    _check_monotone(result)
    limit = 1.0 + k_max * (1 - SPRING_BOUND_RTOL)      # the springs stay that far below
    assert limit - RESOLUTION <= result.top < limit < result.first_failure <= limit + RESOLUTION
    comp = result.design.compensator
    assert all(0 < k <= k_max for k in comp.springs)
    for p in result.parameters:
        assert _closed_loop_abscissa(p, comp) < 0


def test_reaching_the_upper_end_and_reproducibility():
    runs = [max_stabilized_parameter(_oscillator, POINTS[:5], order=1, resolution=RESOLUTION,
                                     seed=3, run_loop=False, **QUICK) for _ in range(2)]
    first, second = runs
    assert first.top == POINTS[4] and first.first_failure is None
    assert first.limit.startswith("phase 1 stabilised every design point up to the upper end")
    assert first.design is None and first.stabilization.stabilizes
    assert [(t.top, t.stabilizes, t.margin) for t in first.trials] == \
        [(t.top, t.stabilizes, t.margin) for t in second.trials]
    assert first.stabilization.compensator == second.stabilization.compensator
    record = json.loads(json.dumps(first.to_json_dict()))         # strict JSON
    assert record["top"] == first.top and len(record["trials"]) == len(first.trials)


@pytest.mark.parametrize("points", [POINTS, POINTS[:5]], ids=["limit inside", "upper end"])
def test_bisecting_first_gives_the_same_answer_and_tries_a_failing_upper_end_never(points):
    """upper_first=False: the same top (the analytic limit inside the range, or the upper end
    when the family is stabilisable up to it), with the upper end tried only when the
    bisection reaches it."""
    runs = {first: max_stabilized_parameter(_oscillator, points, order=1,
                                            resolution=RESOLUTION, run_loop=False,
                                            upper_first=first, **QUICK)
            for first in (True, False)}
    for result in runs.values():
        _check_monotone(result)
    if points[-1] > 1.0:
        assert 1.0 - RESOLUTION <= runs[False].top < 1.0 < runs[False].first_failure
        assert points[-1] not in [t.top for t in runs[False].trials]
        assert points[-1] in [t.top for t in runs[True].trials]
    else:
        assert runs[False].top == runs[True].top == points[-1]
        assert runs[False].trials[-1].top == points[-1]


def test_bad_input_rejected():
    with pytest.raises(InvalidInputError, match="design_points: expected strictly increasing"):
        max_stabilized_parameter(_oscillator, (0.5, 0.2), order=1, resolution=0.1)
    with pytest.raises(InvalidInputError, match="resolution: expected a positive number"):
        max_stabilized_parameter(_oscillator, POINTS, order=1, resolution=0.0)
    with pytest.raises(InvalidInputError, match="plant_of: expected a callable"):
        max_stabilized_parameter(None, POINTS, order=1, resolution=0.1)
    with pytest.raises(InvalidInputError, match="lower, upper: expected finite lower <= upper"):
        max_stabilized_parameter(_oscillator, POINTS, order=1, resolution=0.1, lower=2.0,
                                 upper=1.0)
    with pytest.raises(InvalidInputError, match=r"plant_of\(0.05\): expected a control"):
        max_stabilized_parameter(lambda p: np.eye(2), POINTS, order=1, resolution=0.1)
    with pytest.raises(InvalidInputError, match="upper_first: expected a bool"):
        max_stabilized_parameter(_oscillator, POINTS, order=1, resolution=0.1, upper_first=1)


def test_a_failing_loop_leaves_phase_1_design_verified(monkeypatch):
    import synth.parametric.critical

    def failing(*args, **kwargs):
        raise SolverFailedError("convex-concave step: Clarabel returned status 'solver_error'",
                                status="solver_error")
    monkeypatch.setattr(synth.parametric.critical, "synthesize", failing)
    result = max_stabilized_parameter(_oscillator, POINTS[:3], order=1, resolution=RESOLUTION,
                                      **QUICK)
    assert result.loop_error.startswith("SolverFailedError: convex-concave step")
    design = result.design
    assert design.method == "phase1" and design.start == "phase1" and not design.converged
    assert design.compensator == result.stabilization.compensator
    assert all(c.passed for c in design.certificates)
    assert max(design.spectral_abscissae) < 0


def _refusing_above(monkeypatch, limit):
    """The loop fails (as near a limit) and the verification refuses every design whose plant
    set reaches above ``limit``, as verify_design refuses a norm it cannot certify."""
    import synth.parametric.critical as critical
    verify = critical.verify_design

    def failing(*args, **kwargs):
        raise SolverFailedError("convex-concave step: Clarabel returned status 'solver_error'",
                                status="solver_error")

    def refusing(plants, comp, **options):
        if min(-float(p.A[1, 0]) for p in plants) < 1.0 - limit:   # the stiffness is 1 - p
            raise SolverFailedError("plant 2: its sensitivity norm is known only to 0.2",
                                    status="ill_conditioned")
        return verify(plants, comp, **options)
    monkeypatch.setattr(critical, "synthesize", failing)
    monkeypatch.setattr(critical, "verify_design", refusing)


def test_a_refused_design_steps_back_to_the_next_success(monkeypatch):
    """The answer is the highest top whose design passes verification: the refused tops are
    recorded, and the design is verified at the one stepped back to."""
    _refusing_above(monkeypatch, 0.4)
    result = max_stabilized_parameter(_oscillator, POINTS[:6], order=1, resolution=0.1,
                                      lower=0.05, upper=0.55, **QUICK)
    successes = sorted(t.top for t in result.trials if t.stabilizes)
    assert result.first_failure is None and max(successes) == 0.55     # phase 1 reaches 0.55
    assert result.top == max(t for t in successes if t <= 0.4)
    assert len(result.refused) == sum(t > 0.4 for t in successes)
    assert all("known only" in r for r in result.refused)
    assert "steps back to" in result.limit
    assert result.design.method == "phase1" and max(result.design.spectral_abscissae) < 0
    assert max(result.parameters) == result.top
    assert json.loads(json.dumps(result.to_json_dict()))["refused"] == list(result.refused)


def test_refused_everywhere_is_an_error_not_a_design(monkeypatch):
    _refusing_above(monkeypatch, 0.0)
    with pytest.raises(SolverFailedError, match="known only") as error:
        max_stabilized_parameter(_oscillator, POINTS[:3], order=1, resolution=0.1, **QUICK)
    assert error.value.status == "ill_conditioned"
