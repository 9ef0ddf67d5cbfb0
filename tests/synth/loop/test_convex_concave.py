"""Tests of synth/loop/convex_concave.py (the multi-plant convex-concave loop), and of the two
helper modules only it uses, synth/loop/polynomial_lmi.py and synth/certify/design.py.

Every check of a returned design is made here again by a method other than the one the
loop used to accept it: closed-loop eigenvalues from an independently assembled state
space, Re Y(jw) on a dense grid, and the Hamiltonian H-infinity norm.
"""

from __future__ import annotations

import re
import warnings

import clarabel
import control
import cvxpy as cp
import numpy as np
import pytest
import scipy.sparse

from synth.compensator import PassiveCompensator
from synth.loop.convex_concave import synthesize
from synth.loop.step import check_status, clarabel_settings
from synth.certify.design import NORM_RTOL, PassiveDesign, verify_design
from synth.exceptions import (
    InfeasibleError,
    InvalidInputError,
    NotPositiveRealError,
    NotStabilizingError,
    SolverFailedError,
)
from synth.start.initial import initial_compensator
from synth.certify.norms import HINF_RTOL, hinf_norm_hamiltonian, sensitivity_norms
from synth.loop.polynomial_lmi import imaginary_axis_maps, product_matrix, psd_on_real_line
from synth.examples import family_mimo, family_siso

DENSE = np.logspace(-4, 4, 20001)


def _closed_loop_A(plant: control.StateSpace, comp: PassiveCompensator) -> np.ndarray:
    """Closed-loop A of u = -K y, assembled here from control's own interconnection."""
    loop = control.feedback(plant, comp.to_statespace(), sign=-1)
    return loop.A


def _check_design(plants, design: PassiveDesign, initial_index: float):
    comp = design.compensator
    # gamma never increases, starts at the initial compensator's index, ends at the index
    history = np.asarray(design.gamma_history)
    assert np.all(np.diff(history) <= 0)
    # hinf_norm values of one closed loop in two realisations (the loop's batched one and
    # sensitivity_statespace), each within its documented HINF_RTOL of the norm
    assert history[0] == pytest.approx(initial_index, rel=HINF_RTOL)
    assert history[-1] == pytest.approx(design.index, rel=HINF_RTOL)
    # positive real: certificates passed, and Re Y(jw) >= 0 on a dense grid (exactly >= 0;
    # Horner's rounding is a few eps of |Y|, which is O(1) for these families)
    assert all(c.passed for c in design.certificates)
    assert comp.frequency_response(DENSE).real.min() >= -1e-12
    for den in comp.den:
        assert np.roots(den).real.max() < 0
    # every closed loop stable, by eigenvalues of control.feedback's interconnection
    for plant in plants:
        assert np.linalg.eigvals(_closed_loop_A(plant, comp)).real.max() < 0
    # index = max of the Hamiltonian-bisection norms (not the method the loop used)
    ham = [hinf_norm_hamiltonian(control.feedback(control.ss([], [], [], np.eye(p.ninputs)),
                                                  p * comp.to_statespace()))[0]
           for p in plants]
    # the agreement verify_design demands of two norm methods (NORM_RTOL); each is within
    # HINF_RTOL or 2 HAMILTONIAN_RTOL of the norm, and the realisations differ by rounding
    np.testing.assert_allclose(design.norms, ham, rtol=NORM_RTOL)
    assert design.index == pytest.approx(max(ham), rel=NORM_RTOL)


@pytest.mark.parametrize("order", [1, 2, 3])
def test_siso_family_design_is_verified_and_improves(order):
    plants = family_siso(3)
    assert max(np.linalg.eigvals(p.A).real.max() for p in plants) > 0  # unstable member
    initial = initial_compensator(plants, order=order)
    initial_index = sensitivity_norms(plants, initial)[0].max()
    design = synthesize(plants, order=order, initial=initial)
    _check_design(plants, design, initial_index)
    assert design.converged
    # a real improvement (about 10% here), 1e-3 being 1e5 times the norms' HINF_RTOL
    assert design.index < initial_index * (1 - 1e-3)
    assert len(design.solver_statuses) == design.iterations == len(design.iteration_times)


def test_mimo_symmetric_design_is_verified():
    plants = family_mimo(3)
    initial = initial_compensator(plants, order=1)
    initial_index = sensitivity_norms(plants, initial)[0].max()
    design = synthesize(plants, order=1, initial=initial)
    _check_design(plants, design, initial_index)
    assert design.compensator.is_symmetric()
    assert design.index < initial_index * (1 - 1e-3)  # as above: far beyond HINF_RTOL


@pytest.mark.slow
def test_mimo_independent_channels_no_worse_than_symmetric():
    plants = family_mimo(3)
    sym = synthesize(plants, order=2, symmetric=True)
    ind = synthesize(plants, order=2, symmetric=False, initial=sym.compensator)
    initial_index = sym.index
    _check_design(plants, ind, initial_index)
    assert ind.index <= sym.index


def test_higher_order_no_worse_than_first_when_warm_started():
    plants = family_siso(3)
    first = synthesize(plants, order=1)
    second = synthesize(plants, order=2, initial=first.compensator)
    assert second.index <= first.index
    assert second.compensator.order == 2


def _rescaled_design(plants, **kwargs):
    return synthesize(plants, order=2, **kwargs)


def test_rescaled_units_give_the_same_design():
    """SI-like units (entries 1e-6 .. 1e7) and a time unit change: same loop, same index."""
    base = family_siso(3)
    force, velocity, T = 1e3, 1e-3, 1e-6
    scaled = family_siso(3, scale=(force, velocity), state_scale=T)
    entries = np.abs(np.concatenate([np.ravel(m) for p in scaled for m in (p.A, p.B, p.C)]))
    entries = entries[entries > 0]
    # the data's range (not a tolerance): the rescaling really spans 1e-6 .. 1e7
    assert entries.min() <= 1e-5 and entries.max() >= 1e6
    b = 1e3  # time in ms: P2(s) = P(s / b)
    slow = [control.ss(b * p.A, b * p.B, p.C, p.D) for p in base]
    d0 = _rescaled_design(base)
    d1 = _rescaled_design(scaled)
    d2 = _rescaled_design(slow)
    # problem_scaling maps the three to one normalised problem up to the rounding of the
    # scales (powers of ten, inexact in binary): Clarabel solves each step to its 1e-8
    # gaps and feasibility, so iterates and indices agree to ~1e-8 times the steps'
    # conditioning (as long as no stopping test falls within that of GAMMA_RTOL);
    # NORM_RTOL (1e-6) allows a conditioning of 100, for the index and the coefficients
    assert d1.index == pytest.approx(d0.index, rel=1e-6)
    assert d2.index == pytest.approx(d0.index, rel=1e-6)
    # K1 = K0 * velocity / force (synth.examples docstring); K2(s) = K0(s / b)
    n = d0.compensator.order
    num0 = np.asarray(d0.compensator.num[0])
    den0 = np.asarray(d0.compensator.den[0])
    np.testing.assert_allclose(np.asarray(d1.compensator.num[0]), num0 * velocity / force,
                               rtol=1e-6, atol=1e-6 * np.abs(num0).max() * velocity / force)
    np.testing.assert_allclose(d1.compensator.den[0], den0, rtol=1e-6,
                               atol=1e-6 * np.abs(den0).max())
    powers = b ** np.arange(n + 1)  # descending coefficient k multiplies s^(n-k): * b^k
    np.testing.assert_allclose(np.asarray(d2.compensator.num[0]), num0 * powers, rtol=1e-6,
                               atol=1e-6 * np.abs(num0 * powers).max())
    np.testing.assert_allclose(np.asarray(d2.compensator.den[0]), den0 * powers, rtol=1e-6,
                               atol=1e-6 * np.abs(den0 * powers).max())


def test_max_iter_warns_and_reports_not_converged():
    plants = family_siso(3)
    with pytest.warns(RuntimeWarning, match="max_iter = 1 reached"):
        design = synthesize(plants, order=1, max_iter=1)
    assert not design.converged
    assert design.iterations == 1


def test_a_stalled_loop_warns_and_returns_its_verified_start(monkeypatch):
    """When no step along the convex direction is accepted and the grids do not change,
    the loop stops at once with a warning and converged=False, returning the initial
    compensator, verified. (Forced here by a candidate check that rejects every candidate
    after the initial one without adding grid points.)"""
    import synth.loop.convex_concave as loop

    original, calls = loop._candidate_index, []

    def reject_after_the_first(family, comp, min_decay, timings, max_spring=None):
        calls.append(comp)
        if len(calls) == 1:
            return original(family, comp, min_decay, timings, max_spring)
        return None, [np.zeros(0) for _ in range(len(family))]

    monkeypatch.setattr(loop, "_candidate_index", reject_after_the_first)
    plants = family_siso(3)
    initial = initial_compensator(plants, order=1)
    with pytest.warns(RuntimeWarning, match="stalled at iteration 1"):
        design = synthesize(plants, order=1, initial=initial)
    assert not design.converged and design.iterations == 1
    assert len(calls) == 1 + 1 + loop.MAX_HALVINGS     # the initial, the full step, halvings
    assert design.gamma_history == (design.index,)
    start = sensitivity_norms(plants, initial)[0].max()
    # one compensator's index by two hinf_norm paths, each to HINF_RTOL
    assert design.index == pytest.approx(start, rel=HINF_RTOL)


def test_a_loop_rejected_max_rejections_times_in_a_row_stops_though_its_grid_grows(monkeypatch):
    """Every candidate after the initial one rejected, each rejection adding a new frequency
    to every grid (as a pole the eigenvalue check rejects would): the grid keeps changing,
    so only MAX_REJECTIONS stops the loop, after that many iterations, not max_iter."""
    import synth.loop.convex_concave as loop

    original, calls = loop._candidate_index, []

    def reject_with_new_points(family, comp, min_decay, timings, max_spring=None):
        calls.append(comp)
        if len(calls) == 1:
            return original(family, comp, min_decay, timings, max_spring)
        return None, [np.array([0.1 + 0.01 * len(calls)]) for _ in range(len(family))]

    monkeypatch.setattr(loop, "_candidate_index", reject_with_new_points)
    plants = family_siso(3)
    with pytest.warns(RuntimeWarning, match=f"{loop.MAX_REJECTIONS} iterations in a row"):
        design = synthesize(plants, order=1, initial=initial_compensator(plants, order=1),
                            max_iter=5 * loop.MAX_REJECTIONS)
    assert not design.converged and design.iterations == loop.MAX_REJECTIONS
    assert design.gamma_history == (design.index,)


def test_progress_callback_sees_every_iteration():
    seen = []
    design = synthesize(family_siso(3), order=1, progress=lambda k, g: seen.append((k, g)))
    assert [k for k, _ in seen] == list(range(1, design.iterations + 1))
    # the loop's own norm of the last iterate and verify_design's: HINF_RTOL each
    assert seen[-1][1] == pytest.approx(design.index, rel=HINF_RTOL)


def test_json_round_trip():
    design = synthesize(family_siso(2), order=1)
    back = PassiveDesign.from_json_dict(design.to_json_dict())
    assert back.compensator == design.compensator
    assert back.gamma_history == design.gamma_history
    assert back.index == design.index
    assert back.certificates[0].passed
    np.testing.assert_array_equal(back.certificates[0].P, design.certificates[0].P)


# ---- bad input -------------------------------------------------------------------


def test_non_square_plant_rejected():
    bad = control.ss(-np.eye(2), np.ones((2, 1)), np.eye(2), np.zeros((2, 1)))
    with pytest.raises(InvalidInputError, match=r"plants\[1\]: expected a square plant"):
        synthesize([family_siso(2)[0], bad], order=1)


def test_mismatched_plants_rejected():
    with pytest.raises(InvalidInputError, match=r"plants\[1\]: expected 1 x 1"):
        synthesize([family_siso(2)[0], family_mimo(2)[0]], order=1)


def test_empty_family_rejected():
    with pytest.raises(InvalidInputError, match="plants: expected a non-empty"):
        synthesize([], order=1)


@pytest.mark.parametrize("order", [0, -1, 1.5, True])
def test_bad_order_rejected(order):
    with pytest.raises(InvalidInputError, match="order: expected an integer >= 1"):
        synthesize(family_siso(2), order=order)


def test_non_positive_real_initial_rejected():
    initial = PassiveCompensator(num=((1.0, -1.0),), den=((1.0, 1.0),))  # (s-1)/(s+1)
    with pytest.raises(NotPositiveRealError, match="initial: expected a positive-real"):
        synthesize(family_siso(2), order=1, initial=initial)


def test_non_stabilising_initial_names_the_plants():
    plants = family_siso(4)  # the last members are open-loop unstable
    weak = PassiveCompensator(num=((1e-9,),), den=((1.0,),))
    unstable = [i for i, p in enumerate(plants) if np.linalg.eigvals(p.A).real.max() > 0]
    assert unstable
    with pytest.raises(NotStabilizingError, match=re.escape(f"plant(s) {unstable}")):
        synthesize(plants, order=1, initial=weak)


def test_initial_of_higher_order_rejected():
    initial = PassiveCompensator(num=((1.0, 2.0, 1.0),), den=((1.0, 3.0, 1.0),))
    with pytest.raises(InvalidInputError, match="initial: expected order <= 1"):
        synthesize(family_siso(2), order=1, initial=initial)


def test_asymmetric_initial_for_symmetric_design_rejected():
    initial = PassiveCompensator(num=((1.0,), (2.0,)), den=((1.0,), (1.0,)))
    with pytest.raises(InvalidInputError, match="initial: expected equal channels"):
        synthesize(family_mimo(2), order=1, initial=initial)


def test_solver_failure_carries_status():
    with pytest.raises(SolverFailedError, match="Clarabel returned status") as info:
        synthesize(family_siso(2), order=1, solver_options={"max_iter": 1})
    assert info.value.status == "user_limit"


def test_infeasible_subproblem_raises():
    """The status mapping the loop uses (an infeasible step cannot be built from a
    stabilising PR iterate: it is always feasible, see the synthesize Notes): Clarabel's
    verdict on x >= 1, x <= 0."""
    A = scipy.sparse.csc_matrix(np.array([[-1.0], [1.0]]))
    solver = clarabel.DefaultSolver(scipy.sparse.csc_matrix((1, 1)), np.array([1.0]), A,
                                    np.array([-1.0, 0.0]), [clarabel.NonnegativeConeT(2)],
                                    clarabel_settings({}))
    with pytest.raises(InfeasibleError, match="subproblem is infeasible"):
        check_status(str(solver.solve().status), "test")


def test_unknown_solver_option_is_named():
    with pytest.raises(InvalidInputError, match="Clarabel has no setting 'tolerance'"):
        synthesize(family_siso(2), order=1, solver_options={"tolerance": 1e-3})


@pytest.mark.parametrize("kwargs, match", [
    ({"gamma_rtol": 0.0}, "gamma_rtol: expected a positive number"),
    ({"max_iter": 0}, "max_iter: expected an integer >= 1"),
    ({"min_decay": -1.0}, r"min_decay: expected a finite number >= 0"),
    ({"omega": [1.0, -2.0]}, "omega: expected a non-empty finite 1-D array"),
])
def test_bad_options_rejected(kwargs, match):
    with pytest.raises(InvalidInputError, match=match):
        synthesize(family_siso(2), order=1, **kwargs)


def test_min_decay_is_kept():
    plants = family_siso(3)
    free = synthesize(plants, order=1)
    rate = 0.5 * -max(free.spectral_abscissae)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        design = synthesize(plants, order=1, min_decay=rate)
    for plant in plants:
        assert np.linalg.eigvals(_closed_loop_A(plant, design.compensator)).real.max() < -rate


# ---- the loop's building blocks (synth/loop/polynomial_lmi.py, synth/certify/design.py) ----



def test_imaginary_axis_maps_match_direct_evaluation():
    c = np.array([1.0, 2.0, 3.0, 4.0])           # 1 + 2 s + 3 s^2 + 4 s^3, ascending
    re_map, im_map = imaginary_axis_maps(3)
    w = np.linspace(-3, 3, 13)
    direct = np.polyval(c[::-1], 1j * w)
    # exact: w are multiples of 1/2 and the coefficients small integers, so every
    # intermediate is a short dyadic number, represented exactly
    np.testing.assert_allclose(np.polyval((re_map @ c)[::-1], w), direct.real, rtol=0, atol=0)
    np.testing.assert_allclose(np.polyval((im_map @ c)[::-1], w), direct.imag, rtol=0, atol=0)


def test_product_matrix_is_convolution():
    rng = np.random.default_rng(0)
    a, b = rng.standard_normal(3), rng.standard_normal(4)
    # sums of at most 3 products, each side to 3 eps of sum |a_i b_j| (in any order)
    bound = 6 * np.finfo(float).eps * (np.abs(product_matrix(a, 3)) @ np.abs(b))
    assert np.all(np.abs(product_matrix(a, 3) @ b - np.convolve(a, b)) <= bound)


def _feasible(constraints) -> bool:
    problem = cp.Problem(cp.Minimize(0), constraints)
    problem.solve(solver=cp.CLARABEL)
    return problem.status == cp.OPTIMAL


# offsets of 1e-3: 1e5 times Clarabel's feasibility tolerance (1e-8), either side of the
# boundary; 0.0 is the boundary itself, where f is a perfect square (an exact certificate)
@pytest.mark.parametrize("offset, expected", [(1e-3, True), (0.0, True), (-1e-3, False)])
def test_sos_lmi_is_exact_for_a_quartic(offset, expected):
    # (w^2 - 1)^2 + offset >= 0 for all w iff offset >= 0 (minimum 0 at w = +-1)
    f = np.array([1.0 + offset, 0.0, -2.0, 0.0, 1.0])
    constraints, _ = psd_on_real_line([[f]], (2,))
    assert _feasible(constraints) is expected


# as above: slopes 1e-3 from the boundary, 1e5 times Clarabel's feasibility tolerance
@pytest.mark.parametrize("slope, expected", [(1.0, True), (0.999, True), (1.001, False)])
def test_sos_lmi_is_exact_for_a_schur_complement_form(slope, expected):
    # [[1 + w^2, slope w], [slope w, 1]] >= 0 for all w iff 1 + (1 - slope^2) w^2 >= 0
    F = [[np.array([1.0, 0.0, 1.0]), np.array([0.0, slope])], [None, np.array([1.0])]]
    constraints, _ = psd_on_real_line(F, (1, 0))
    assert _feasible(constraints) is expected


def test_verify_design_refuses_unverified_compensators():
    plants = family_siso(4)
    kwargs = dict(gamma_history=[1.0], solver_statuses=[], iteration_times=[], iterations=0,
                  converged=True, method="test")
    with pytest.raises(NotPositiveRealError, match="not certified positive real"):
        verify_design(plants, PassiveCompensator(num=((1.0, -1.0),), den=((1.0, 1.0),)),
                      **kwargs)
    with pytest.raises(NotStabilizingError, match=re.escape("plant(s) [2, 3]")):
        verify_design(plants, PassiveCompensator(num=((1e-9,),), den=((1.0,),)), **kwargs)


def test_a_static_plant_family_is_designed_not_refused_by_numpy():
    """Plants without states (P = 1, 2) used to reach np.concatenate with nothing to join;
    the scaling now takes omega0 = 1, and the verified index is sup_w 1 / |1 + Y(j w)| of
    the harder member P = 1, swept here."""
    static = [control.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[g]])
              for g in (1.0, 2.0)]
    design = synthesize(static, order=1)
    omega = np.concatenate([[0.0], np.logspace(-4, 4, 20001)])
    y = design.compensator.frequency_response(omega)[:, 0]
    swept = np.max(1.0 / np.abs(1.0 + 1.0 * y))          # P = 1 is the harder member
    # a grid is below the norm, which hinf_norm gives to HINF_RTOL; the sup lies at
    # omega -> inf for this design (Y's corners ~0.1 rad/s, 1e5 below the grid's end,
    # which misses it by ~1e-10): within the design's NORM_RTOL
    assert swept <= design.index * (1 + HINF_RTOL)
    assert design.index <= swept * (1 + NORM_RTOL)
    assert design.index < 0.1


@pytest.mark.parametrize("kwargs, match", [
    ({"min_decay": -0.1}, r"min_decay: expected a finite number >= 0"),
    ({"norm_rtol": 0.0}, r"norm_rtol: expected a positive"),
])
def test_verify_design_checks_its_tolerances(kwargs, match):
    plants = family_siso(2)
    comp = initial_compensator(plants, order=1)
    with pytest.raises(InvalidInputError, match=match):
        verify_design(plants, comp, gamma_history=(), solver_statuses=(), iteration_times=(),
                      iterations=0, converged=True, method="test", **kwargs)
