"""Tests of synth/start/stabilize.py (phase 1: the worst closed-loop decay rate maximised over
positive-real compensators) and of synthesize's fallback to it.

The reference for the narrow-band family is independent of synth: the closed-loop
characteristic polynomial of the modal plant with c (s + z)/(s + p), written out here, its
roots from companion matrices, a log grid and Nelder-Mead from the grid's best points.
"""

from __future__ import annotations

import itertools
import json
import re
import warnings

import control
import numpy as np
import pytest
import scipy.optimize

from synth.compensator import PassiveCompensator
from synth.loop.convex_concave import synthesize
from synth.certify.design import verify_design
from synth.examples import (NARROW_BAND_DAMPING, NARROW_BAND_MODES, family_mimo,
                            family_narrow_band, family_siso)
from synth.exceptions import InvalidInputError, NoStabilizingCompensatorError
from synth.start.initial import initial_compensator
from synth.start.stabilize import StabilizationResult, stabilize, static_obstructions


def _closed_loop_abscissa(plant, comp) -> float:
    """From control's own interconnection, not synth's closed-loop matrices. Springs act on
    the displacements of the example chains (their first n states, synth.examples), as
    stiffnesses: A - B diag(K) [I 0], with the rest of Y fed back by control.feedback."""
    springs = np.asarray(comp.springs)
    if np.any(springs):
        n = plant.nstates // 2
        Cd = np.hstack([np.eye(n)[:plant.ninputs], np.zeros((plant.ninputs, n))])
        plant = control.ss(plant.A - plant.B @ np.diag(springs) @ Cd, plant.B, plant.C, plant.D)
        comp = comp.remainder()
    loop = control.feedback(plant, comp.to_statespace(), sign=-1)
    return float(np.linalg.eigvals(loop.A).real.max())


def _modal_polynomials(zeta):
    """num/den of the narrow-band plant with damping ratio zeta of its unstable mode."""
    num, den = np.zeros(1), np.ones(1)
    for r, z, w in ((1.0, zeta, 2.0),) + NARROW_BAND_MODES:
        d = np.array([1.0, 2 * z * w, w * w])
        num = np.polyadd(np.polymul(num, d), r * np.polymul([1.0, 0.0], den))
        den = np.polymul(den, d)
    return num, den


def _margins(zetas, c, z, p):
    """Worst decay rate of c (s + z)/(s + p) over the plants: roots of
    den (s + p) + c num (s + z) by batched companion matrices."""
    worst = np.full(c.size, -np.inf)
    for zeta in zetas:
        num, den = _modal_polynomials(zeta)
        num = np.concatenate([np.zeros(den.size - num.size), num])
        chars = (np.outer(np.ones_like(c), np.append(den, 0.0)) + np.outer(p, np.append(0.0, den))
                 + np.outer(c, np.append(num, 0.0)) + np.outer(c * z, np.append(0.0, num)))
        n = chars.shape[1] - 1
        companion = np.zeros((c.size, n, n))
        companion[:, 0, :] = -chars[:, 1:] / chars[:, :1]
        companion[:, 1:, :-1] = np.eye(n - 1)
        worst = np.maximum(worst, np.linalg.eigvals(companion).real.max(axis=1))
    return -worst


def _brute_force_margin(zetas) -> float:
    """The best first-order margin by brute force: a log grid over (c, z, p), then
    Nelder-Mead in log coordinates from its two best points."""
    axes = (np.logspace(-1, 1.5, 24), np.logspace(-5, 1, 13), np.logspace(-0.5, 2, 24))
    grid = np.array(list(itertools.product(*axes)))
    margins = _margins(zetas, *grid.T)
    best = -np.inf
    for start in grid[np.argsort(margins)[-2:]]:
        res = scipy.optimize.minimize(
            lambda q: -_margins(zetas, *np.exp(q)[:, None])[0], np.log(start),
            method="Nelder-Mead", options={"xatol": 1e-4, "fatol": 1e-7, "maxiter": 400})
        best = max(best, -res.fun)
    return best


def test_narrow_band_family_defeats_the_shapes_but_not_phase_1():
    plants = family_narrow_band(3)
    assert min(np.linalg.eigvals(p.A).real.max() for p in plants) > 0     # all unstable
    with pytest.raises(NoStabilizingCompensatorError):
        initial_compensator(plants, order=1)
    result = stabilize(plants, order=1)
    assert result.stabilizes and result.failing == ()
    assert all(c.passed for c in result.certificates)
    for plant, alpha in zip(plants, result.abscissae):
        # control.feedback's state space and synth's balanced loop have the same poles up to
        # rounding of a 7 x 7 eigenproblem (cond of the modal basis ~1e3)
        assert _closed_loop_abscissa(plant, result.compensator) == pytest.approx(alpha, abs=1e-9)
        assert alpha < 0
    assert result.margin == -max(result.abscissae)  # exact: its definition
    # the brute force over the same class: phase 1 must come within 2% of its best margin
    # (a quality threshold for the method, not a rounding tolerance; both maximise the same
    # nonsmooth function, and the optimum sits on the class's boundary z -> 0, which phase 1
    # approaches only to its strict-passivity margin)
    reference = _brute_force_margin(np.linspace(*NARROW_BAND_DAMPING, 3))
    assert reference > 0
    assert result.margin >= 0.98 * reference


def test_phase_1_design_is_certified_like_every_design():
    plants = family_narrow_band(2)
    result = stabilize(plants, order=2, shape_starts=1, random_starts=2)
    design = verify_design(plants, result.compensator, gamma_history=(), solver_statuses=(),
                           iteration_times=(), iterations=0, converged=True, method="phase1")
    assert all(c.passed for c in design.certificates)
    # one loop's abscissae by synth's per-plant and batched paths: at most Bauer-Fike's
    # ~1e-12 (as above) apart, against |margin| ~ 0.4
    assert max(design.spectral_abscissae) == pytest.approx(-result.margin, rel=1e-9)


@pytest.mark.parametrize("kwargs", [dict(symmetric=False), dict(springs=True),
                                    dict(springs=True, symmetric=False, max_spring=0.5)])
def test_mimo_options_stabilise_and_respect_the_form(kwargs):
    plants = family_mimo(3)
    result = stabilize(plants, order=2, shape_starts=1, random_starts=0, max_iter=100, **kwargs)
    comp = result.compensator
    assert result.stabilizes and comp.order == 2
    assert comp.is_symmetric() == kwargs.get("symmetric", True)
    if kwargs.get("springs"):
        assert all(d[-1] == 0.0 for d in comp.den)
        assert all(0 < k < kwargs.get("max_spring", np.inf) for k in comp.springs)
    for plant in plants:
        assert _closed_loop_abscissa(plant, comp) < 0


def test_unstabilisable_plant_is_named_and_best_effort_returned():
    # P = -1/(s - 1): 1 + P Y = (s - 1 - Y)/(s - 1), and a positive-real Y only pushes the
    # real pole further right, so no passive compensator stabilises it
    bad = control.ss([[1.0]], [[1.0]], [[-1.0]], [[0.0]])
    plants = family_siso(2) + [bad]
    result = stabilize(plants, order=1, shape_starts=1, random_starts=1)
    assert not result.stabilizes and result.failing == (2,)
    assert result.abscissae[0] < 0 and result.abscissae[1] < 0     # the others are kept
    assert result.margin < 0
    assert all(c.passed for c in result.certificates)
    assert re.search(r"no compensator stabilising plant\(s\) \[2\] \(best margin -", result.summary())


def test_min_decay_and_stop_margin():
    plants = family_siso(3)
    free = stabilize(plants, order=1, shape_starts=1, random_starts=0)
    strict = stabilize(plants, order=1, shape_starts=1, random_starts=0,
                       min_decay=2 * free.margin)
    assert not strict.stabilizes and strict.margin < 2 * free.margin
    quick = stabilize(plants, order=1, shape_starts=1, random_starts=0,
                      stop_margin=0.5 * free.margin)
    assert quick.stabilizes and quick.iterations <= free.iterations


def test_result_is_reproducible_for_a_seed():
    plants = family_narrow_band(2)
    runs = [stabilize(plants, order=1, shape_starts=1, random_starts=1, seed=4) for _ in range(2)]
    assert runs[0].compensator == runs[1].compensator
    assert runs[0].start_margins == runs[1].start_margins


def test_warm_start_is_tried_first():
    plants = family_siso(3)
    start = initial_compensator(plants, order=1)
    result = stabilize(plants, order=2, initial=[start], shape_starts=0, random_starts=0)
    assert result.source == "warm[0]" and result.stabilizes
    assert result.margin >= -max(_closed_loop_abscissa(p, start) for p in plants)


def test_bad_input_rejected():
    plants = family_siso(2)
    with pytest.raises(InvalidInputError, match="order: expected an integer >= 1"):
        stabilize(plants, order=0)
    with pytest.raises(InvalidInputError, match="springs: expected a bool"):
        stabilize(plants, order=1, springs=1)
    with pytest.raises(InvalidInputError, match="max_spring: only meaningful with springs"):
        stabilize(plants, order=1, max_spring=1.0)
    with pytest.raises(InvalidInputError, match="seed: expected an integer >= 0"):
        stabilize(plants, order=1, seed=-1)
    with pytest.raises(InvalidInputError, match=r"initial\[0\]: expected a PassiveCompensator"):
        stabilize(plants, order=1, initial=[1.0])
    with pytest.raises(InvalidInputError, match="initial: expected a sequence"):
        stabilize(plants, order=1, initial=PassiveCompensator.symmetric((1.0,), (1.0,), 1))
    with pytest.raises(InvalidInputError, match="expected at least one start"):
        stabilize(plants, order=1, shape_starts=0, random_starts=0)
    with pytest.raises(InvalidInputError, match=r"plants\[0\]: expected a control.StateSpace"):
        stabilize([np.eye(2)], order=1)


# --- synthesize's fallback -----------------------------------------------------------------

def test_synthesize_falls_back_to_phase_1_by_default_and_off_keeps_the_old_error():
    plants = family_narrow_band(2)
    with warnings.catch_warnings():
        # from the phase-1 start, whose margin is small, the loop may stall (and say so)
        warnings.simplefilter("ignore", RuntimeWarning)
        design = synthesize(plants, order=1, max_iter=5, gamma_rtol=1e-2)   # the default
    assert design.start == "phase1"
    assert all(c.passed for c in design.certificates)
    for plant in plants:
        assert _closed_loop_abscissa(plant, design.compensator) < 0
    with pytest.raises(NoStabilizingCompensatorError, match="no damper or lead/lag network"):
        synthesize(plants, order=1, phase1="off")


def test_synthesize_keeps_the_shapes_result_where_they_succeed():
    plants = family_siso(3)
    default = synthesize(plants, order=1)
    off = synthesize(plants, order=1, phase1="off")
    assert default.start == off.start == "shapes"
    assert default.compensator == off.compensator and default.index == off.index
    both = synthesize(plants, order=1, phase1="both")
    assert both.index <= default.index
    assert both.start in ("shapes", "phase1")


def test_synthesize_reports_both_failures():
    bad = control.ss([[1.0]], [[1.0]], [[-1.0]], [[0.0]])
    with pytest.raises(NoStabilizingCompensatorError,
                       match=r"stayed unstable; phase 1 found no compensator stabilising "
                             r"plant\(s\) \[2\]"):
        synthesize(family_siso(2) + [bad], order=1, phase1="fallback")
    with pytest.raises(InvalidInputError, match="phase1: expected one of"):
        synthesize(family_siso(2), order=1, phase1="sometimes")


def test_static_obstructions_are_the_plants_with_det_minus_A_negative():
    # s / (s^2 + 0.1 s + k): det(-A) = k, and P(0) = 0 (a velocity output)
    def oscillator(k):
        return control.ss([[0.0, 1.0], [-k, -0.1]], [[0.0], [1.0]], [[0.0, 1.0]], [[0.0]])
    plants = [oscillator(1.0), oscillator(-0.5), oscillator(2.0)]
    assert static_obstructions(plants, springs=False) == (1,)
    assert static_obstructions(plants, springs=True) == ()
    # a DC gain that does not vanish (position output): the argument does not apply
    position = control.ss([[0.0, 1.0], [0.5, -0.1]], [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]])
    assert static_obstructions([position], springs=False) == ()
    result = stabilize(plants, order=1, shape_starts=1, random_starts=0, continuation=False)
    assert result.failing == (1,) and result.obstructed == (1,)
    assert "none without springs can stabilise plant(s) [1]" in result.summary()


def test_stabilize_does_not_optimise_a_statically_obstructed_family(monkeypatch):
    # plant 1, s / (s^2 + 0.1 s - 0.5), diverges: det(-A) = -0.5 < 0 with P(0) = 0, so no
    # compensator without springs stabilises it (static_obstructions), and nothing is tried
    def oscillator(k):
        return control.ss([[0.0, 1.0], [-k, -0.1]], [[0.0], [1.0]], [[0.0, 1.0]], [[0.0]])
    plants = [oscillator(1.0), oscillator(-0.5), oscillator(2.0)]
    calls = []
    monkeypatch.setattr("synth.start.stabilize.minimize_nonsmooth",
                        lambda *args, **kwargs: calls.append(args) or pytest.fail("optimised"))
    result = stabilize(plants, order=2)
    assert calls == [] and result.iterations == 0 and result.evaluations == 0
    assert not result.stabilizes and not result.optimised
    assert result.obstructed == (1,) and result.failing == (1,)
    assert all(c.passed for c in result.certificates)
    assert re.fullmatch(r"(shape|random)\[\d\]", result.source)
    # the best start as it is: control's own closed loops agree on which plants it holds
    assert result.margin == -max(result.abscissae)
    assert [_closed_loop_abscissa(p, result.compensator) < 0 for p in plants] == [True, False,
                                                                                 True]
    assert result.summary() == ("phase 1 did not search, as none without springs can "
                                "stabilise plant(s) [1]: P(0) = 0 and det(-A) < 0 "
                                "(static_obstructions)")
    # synthesize's default fallback gives the shapes' error and this verdict, unoptimised
    with pytest.raises(NoStabilizingCompensatorError,
                       match=r"none without springs can stabilise plant\(s\) \[1\]"):
        synthesize(plants, order=1)
    # springs lift the obstruction, so phase 1 searches (and the stub above fails it)
    with pytest.raises(pytest.fail.Exception, match="optimised"):
        stabilize(plants, order=1, springs=True, shape_starts=1, random_starts=0)


def test_result_round_trips_through_json():
    result = stabilize(family_siso(2), order=1, shape_starts=1, random_starts=0)
    again = StabilizationResult.from_json_dict(json.loads(json.dumps(result.to_json_dict())))
    assert again.compensator == result.compensator and again.margin == result.margin
    assert again.abscissae == result.abscissae and again.source == result.source
    assert [c.passed for c in again.certificates] == [c.passed for c in result.certificates]
