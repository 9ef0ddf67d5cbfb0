"""Tests of synth/certify/norms.py (and the plant families of synth/examples.py)."""

import logging

import control
import numpy as np
import pytest
from numpy.testing import assert_allclose

from synth.examples import family_mimo, family_siso, mass_spring_chain
from synth.compensator import PassiveCompensator
from synth.exceptions import InvalidInputError
from synth.certify.norms import (
    EIGVEC_COND_MAX,
    HAMILTONIAN_RTOL,
    HINF_RTOL,
    loop_eigenvalues,
    frequency_response_matrices,
    hinf_norm,
    hinf_norm_condition,
    hinf_norm_hamiltonian,
    sensitivity_norms,
    sensitivity_response,
    sensitivity_statespace,
    spectral_abscissa,
)

DAMPER = 0.5  # N s/m: stabilises every member of both families (checked below)
EPS = np.finfo(float).eps
#: Error bound of frequency_response_matrices' diagonalised path relative to the response's
#: scale: cond(V) eps with cond(V) <= EIGVEC_COND_MAX (else it solves; synth.certify.norms).
RESPONSE_RTOL = EIGVEC_COND_MAX * EPS


def _damper(m, c=DAMPER):
    return PassiveCompensator.symmetric((c,), (1.0,), m)


def _random_stable(rng, n, p, q, decay=0.05):
    A = rng.standard_normal((n, n))
    A -= (np.max(np.linalg.eigvals(A).real) + decay) * np.eye(n)
    return control.ss(A, rng.standard_normal((n, q)), rng.standard_normal((p, n)), rng.standard_normal((p, q)))


def test_frequency_response_matches_control():
    rng = np.random.default_rng(1)
    w = np.logspace(-2, 2, 80)
    for n, p, q in [(1, 1, 1), (5, 2, 3), (8, 3, 3)]:
        sys = _random_stable(rng, n, p, q)
        ref = np.moveaxis(sys.frequency_response(w).frdata, 2, 0)
        # ours errs by at most RESPONSE_RTOL of the scale; control's solves by far less
        assert_allclose(frequency_response_matrices(sys, w), ref, rtol=RESPONSE_RTOL,
                        atol=RESPONSE_RTOL * np.abs(ref).max())


def test_frequency_response_defective_A_uses_solve_path():
    # Jordan block: eigenvector matrix singular, so diagonalisation is unusable.
    A = np.array([[-1.0, 1.0, 0.0], [0.0, -1.0, 1.0], [0.0, 0.0, -1.0]])
    sys = control.ss(A, np.ones((3, 1)), np.array([[1.0, 2.0, 3.0]]), 0.0)
    w = np.logspace(-2, 2, 30)
    ref = np.moveaxis(sys.frequency_response(w).frdata, 2, 0)
    # two backward-stable 3x3 solves of j w I - A, whose condition number is at most ~10 for
    # this Jordan block (|j w + 1| >= 1): a few eps times 10, below 1e-12 by a hundred
    assert_allclose(frequency_response_matrices(sys, w), ref, rtol=1e-12)


@pytest.mark.parametrize("zeta", [0.02, 0.1, 0.3, 0.6])
def test_textbook_second_order_peak(zeta):
    # 1/(s^2 + 2 zeta s + 1): |G| peaks at 1/(2 zeta sqrt(1 - zeta^2)) at w = sqrt(1 - 2 zeta^2)
    # (exact closed form, valid for zeta < 1/sqrt(2)).
    sys = control.ss(control.tf([1.0], [1.0, 2 * zeta, 1.0]))
    value = 1 / (2 * zeta * np.sqrt(1 - zeta**2))
    peak = np.sqrt(1 - 2 * zeta**2)
    v1, w1 = hinf_norm(sys)
    v2, w2 = hinf_norm_hamiltonian(sys)
    # each method's documented accuracy (synth.certify.norms: HINF_RTOL; the Hamiltonian iteration's
    # [value, value (1 + 2 rtol)]); the closed form itself is a few u
    assert_allclose(v1, value, rtol=HINF_RTOL)
    assert_allclose(v2, value, rtol=2 * HAMILTONIAN_RTOL)
    # A peak frequency is where a value within delta of the norm was found: |G|^-2 =
    # f(x) = f* + (x - x*)^2 exactly (x = w^2, f* = 4 zeta^2 (1 - zeta^2)), so
    # |x - x*| <= sqrt(f* ((1 + delta)^2 - 1)) and w within that of sqrt(x*).
    def w_rtol(delta):
        dx = np.sqrt(4 * zeta**2 * (1 - zeta**2) * ((1 + delta) ** 2 - 1))
        return 1 - np.sqrt(1 - dx / peak**2)
    assert_allclose(w1, peak, rtol=w_rtol(HINF_RTOL))
    assert_allclose(w2, peak, rtol=w_rtol(2 * HAMILTONIAN_RTOL))


def check_exact_methods_agree(seed: int, count: int = 40) -> None:
    """``count`` random stable systems (seed ``seed``): hinf_norm and the Hamiltonian
    iteration agree to their documented accuracies, and a grid stays below both."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        n = int(rng.integers(1, 11))
        p, q = (int(x) for x in rng.integers(1, 4, size=2))
        sys = _random_stable(rng, n, p, q, decay=float(rng.uniform(1e-3, 0.5)))
        v1, _ = hinf_norm(sys)
        v2, _ = hinf_norm_hamiltonian(sys)
        # each is within its documented accuracy of the norm, HINF_RTOL and 2 HAMILTONIAN_RTOL
        # upwards (downwards only the rounding of one frequency response, ~1e-13 at most here)
        assert_allclose(v2, v1, rtol=HINF_RTOL)
        # and the grid value is a lower bound (up to the same rounding, far below HINF_RTOL)
        g = np.max(np.linalg.svd(frequency_response_matrices(sys, np.logspace(-3, 3, 300)),
                                 compute_uv=False)[:, 0])
        assert g <= v1 * (1 + HINF_RTOL)


def test_exact_methods_agree_on_random_stable_systems():
    check_exact_methods_agree(2024)


@pytest.mark.parametrize("family", [family_siso, family_mimo])
def test_family_has_unstable_member_and_damper_stabilises_all(family):
    plants = family(9)
    m = plants[0].ninputs
    open_loop = [np.max(np.linalg.eigvals(p.A).real) for p in plants]
    assert open_loop[0] < 0 and open_loop[-1] > 0
    closed = [spectral_abscissa(p, _damper(m)) for p in plants]
    assert max(closed) < 0
    # closed-loop poles are those of the textbook A - B c C for a static damper
    for p in plants:
        M = p.A - DAMPER * p.B @ p.C
        ref, V = np.linalg.eig(M)
        # the same matrix up to the rounding of its entries: by Bauer-Fike the eigenvalues
        # agree to cond(V) times a few eps ||M|| (10 eps covers the products and the QR)
        atol = 10 * EPS * np.linalg.cond(V) * np.linalg.norm(M, 2)
        assert_allclose(np.sort_complex(loop_eigenvalues(p, _damper(m))), np.sort_complex(ref),
                        rtol=0, atol=atol)


@pytest.mark.parametrize("family", [family_siso, family_mimo])
def test_sensitivity_norms_agree_on_families(family):
    plants = family(6)
    m = plants[0].ninputs
    # a first-order lag 2/(s + 3) per channel: dynamic compensator states
    comp = PassiveCompensator.symmetric((2.0,), (1.0, 3.0), m)
    exact, peaks = sensitivity_norms(plants, comp)
    ham = [hinf_norm_hamiltonian(sensitivity_statespace(p, comp)) for p in plants]
    assert_allclose([h[0] for h in ham], exact, rtol=HINF_RTOL)  # both within their accuracy
    grid, gpeaks = sensitivity_norms(plants, comp, method="grid")
    assert np.all(grid <= exact * (1 + HINF_RTOL))  # a grid is a lower bound of the norm
    # and misses a peak by at most (h/2)^2 |d^2 log sigma / d (log w)^2| / 2 (log spacing h):
    # 3/8 of the largest second difference of log sigma on the grid (3: its variation)
    w = np.logspace(-4, 3, 1401)  # 200 points per decade, as the default grid
    log_sigma = np.log(sensitivity_response(plants, comp, w))
    miss = 3 / 8 * np.abs(np.diff(log_sigma, 2, axis=1)).max(axis=1)
    assert np.all(exact <= grid * np.exp(miss) * (1 + HINF_RTOL))
    # sigma_max S at the exact peak equals the exact norm (consistency of the two code
    # paths): ab13dd's evaluation there and ours (at most RESPONSE_RTOL of the scale, times
    # cond(I + P K) <= ||S|| ~ the norms here, below 10)
    at_peak = [sensitivity_response([p], comp, [w])[0, 0] for p, w in zip(plants, peaks)]
    assert_allclose(at_peak, exact, rtol=10 * RESPONSE_RTOL + HINF_RTOL)


def test_sensitivity_response_matches_direct_inverse():
    plants = family_mimo(3)
    comp = PassiveCompensator(num=((1.0, 0.2), (0.5,)), den=((1.0, 2.0), (1.0,)))
    w = np.array([0.0, 0.3, 0.9, 4.0])
    sig = sensitivity_response(plants, comp, w)
    for i, p in enumerate(plants):
        for k, wk in enumerate(w):
            P = p.C @ np.linalg.solve(1j * wk * np.eye(p.nstates) - p.A, p.B) + p.D
            K = np.diag(comp.frequency_response([wk])[0])
            S = np.linalg.inv(np.eye(2) + P @ K)
            # ours: P(jw) to RESPONSE_RTOL, amplified by cond(I + P K) in the inverse
            rtol = 4 * RESPONSE_RTOL * np.linalg.cond(np.eye(2) + P @ K)
            assert_allclose(sig[i, k], np.linalg.norm(S, 2), rtol=rtol)


def test_unstable_closed_loop_reports_infinity():
    plants = family_siso(4)
    weak = _damper(1, c=1e-3)  # too little damping for the negative-damping members
    assert spectral_abscissa(plants[-1], weak) > 0
    assert spectral_abscissa(plants[0], weak) < 0
    for method in ("exact", "grid"):
        norms, peaks = sensitivity_norms(plants, weak, method=method)
        assert np.isinf(norms[-1]) and np.isnan(peaks[-1])
        assert np.isfinite(norms[0])
    unstable = sensitivity_statespace(plants[-1], weak)
    value, peak = hinf_norm(unstable)
    assert np.isinf(value) and np.isnan(peak)
    assert np.isinf(hinf_norm_hamiltonian(unstable)[0])


@pytest.mark.parametrize("family", [family_siso, family_mimo])
def test_si_scaled_plants_give_the_same_norms(family):
    # Other force and velocity units and positions scaled by 1e7: entries of A, B, C
    # span 1e-7 .. 1e7 and P is 1e-6 times the base plant.
    force_scale, velocity_scale = 1e-3, 1e3
    base = family(5)
    scaled = family(5, scale=(force_scale, velocity_scale), state_scale=1e7)
    m = base[0].ninputs
    comp = PassiveCompensator.symmetric((2.0, 0.1), (1.0, 3.0), m)
    k = velocity_scale / force_scale
    comp_scaled = PassiveCompensator.symmetric((2.0 * k, 0.1 * k), (1.0, 3.0), m)
    entries = np.abs(np.concatenate([np.ravel(scaled[0].A), np.ravel(scaled[0].B), np.ravel(scaled[0].C)]))
    assert entries[entries > 0].min() <= 1e-6 and entries.max() >= 1e7
    for method in ("exact", "grid"):
        n0, w0 = sensitivity_norms(base, comp, method=method)
        n1, w1 = sensitivity_norms(scaled, comp_scaled, method=method)
        # the agreement the design demands of two norm evaluations (synth.certify.design.NORM_RTOL);
        # the grids differ by the rounding of the poles they are built from
        assert_allclose(n1, n0, rtol=1e-6)
    ham0 = [hinf_norm_hamiltonian(sensitivity_statespace(p, comp))[0] for p in base]
    ham1 = [hinf_norm_hamiltonian(sensitivity_statespace(p, comp_scaled))[0] for p in scaled]
    assert_allclose(ham1, ham0, rtol=HINF_RTOL)  # one norm, each to 2 HAMILTONIAN_RTOL
    # one closed loop in other units: after balancing, its poles agree to eps cond(V)
    # ||A|| / |lambda| (Bauer-Fike); 1e-8 allows cond(V) ||A|| / |lambda| up to 4e7
    assert_allclose([spectral_abscissa(p, comp_scaled) for p in scaled],
                    [spectral_abscissa(p, comp) for p in base], rtol=1e-8)


def test_bad_input_names_what():
    comp = _damper(1)
    square = mass_spring_chain(2, 0.1)
    non_square = control.ss(square.A, np.hstack([square.B, square.B]), square.C, np.zeros((1, 2)))
    with pytest.raises(InvalidInputError, match=r"plants\[1\]: expected a square plant, found 1 outputs x 2 inputs"):
        sensitivity_norms([square, non_square], comp)
    two = family_mimo(2)
    with pytest.raises(InvalidInputError, match=r"plants\[0\] is 2x2 but comp has 1 channels"):
        sensitivity_response(two, comp, [1.0])
    with pytest.raises(InvalidInputError, match="plant is 2x2 but comp has 1 channels"):
        sensitivity_statespace(two[0], comp)
    with pytest.raises(InvalidInputError, match="plants: expected a non-empty sequence"):
        sensitivity_norms(square, comp)
    with pytest.raises(InvalidInputError, match="plants: expected a non-empty sequence"):
        sensitivity_norms([], comp)
    with pytest.raises(InvalidInputError, match=r"plants\[0\]: expected a control.StateSpace, found TransferFunction"):
        sensitivity_norms([control.tf([1.0], [1.0, 1.0])], comp)
    with pytest.raises(InvalidInputError, match="expected a continuous-time system"):
        loop_eigenvalues(control.ss(square.A, square.B, square.C, square.D, 0.1), comp)
    with pytest.raises(InvalidInputError, match="method: expected 'exact' or 'grid', found 'fast'"):
        sensitivity_norms([square], comp, method="fast")
    with pytest.raises(InvalidInputError, match="comp: expected a PassiveCompensator"):
        spectral_abscissa(square, 0.5)
    with pytest.raises(InvalidInputError, match="omega: expected a non-empty finite 1-D"):
        frequency_response_matrices(square, [[1.0]])
    with pytest.raises(InvalidInputError, match="non-finite entries in A"):
        hinf_norm(control.ss(np.array([[np.nan]]), [[1.0]], [[1.0]], [[0.0]]))


def test_hinf_norm_catches_ab13dd_missing_a_peak(caplog, monkeypatch):
    # The scattering function (1 - Y)/(1 + Y) of a nearly lossless Y, found by the
    # property tests of positive_real: slycot 0.6's ab13dd returns |D| = 0.99614 and misses
    # the peak just above 1 near 1 rad/s (slycot 0.7 finds it). Reference: a dense grid (a
    # lower bound). The miss is replayed below whatever slycot is installed.
    A = np.array([[-0.12409378, -0.03079853], [0.5, 0.0]])
    B = np.array([[1.0], [0.0]])
    C = np.array([[0.97966796, 0.25105938]])
    d = 0.00193352
    S = control.ss(A - B @ C / (1 + d), B / (1 + d), -2 * C / (1 + d), [[(1 - d) / (1 + d)]])
    w = np.linspace(0.9, 1.1, 20001)
    gains = np.abs(frequency_response_matrices(S, w)[:, 0, 0])
    grid = gains.max()
    assert grid > 1.0001
    # the grid misses the peak by at most (h/2)^2 max|g''| / 2 (spacing h, Taylor at the
    # grid point nearest the peak); the largest second difference estimates max|g''|, and
    # the factor 3 covers its variation over one spacing
    h = w[1] - w[0]
    resolution = 3 * (h / 2) ** 2 * (np.abs(np.diff(gains, 2)).max() / h ** 2) / 2
    caplog.set_level(logging.DEBUG, logger="synth.certify.norms")
    for missed in (False, True):
        if missed:
            monkeypatch.setattr("synth.certify.norms.ab13dd_norm",
                                lambda A, B, C, D: (abs(D[0, 0]), 0.0))
        value, peak = hinf_norm(S)
        # the grid is a lower bound of the norm, at most value (1 + HINF_RTOL) (the accuracy
        # hinf_norm documents; the grid's own rounding, ~1e-15, is far below it) ...
        assert grid <= value * (1 + HINF_RTOL)
        # ... and value (at most the norm, up to the same rounding) exceeds the grid by at
        # most the grid's resolution of the peak
        assert value <= grid + resolution + HINF_RTOL * grid
        assert 0.9 < peak < 1.1
    assert "ab13dd returned" in caplog.text


def test_ill_posed_loop_raises():
    plant = control.ss(-np.eye(1), [[1.0]], [[1.0]], [[1.0]])  # D_P = 1
    with pytest.raises(InvalidInputError, match="I \\+ D_P D_K is singular"):
        sensitivity_statespace(plant, PassiveCompensator.symmetric((-1.0,), (1.0,), 1))


def test_hamiltonian_peak_at_infinity_and_static():
    # (s + 2)/(s + 1) has |G| decreasing from 2 at w = 0 to 1; 2 (s + 1)/(s + 2) increases to 2 at infinity
    v, w = hinf_norm_hamiltonian(control.ss(control.tf([1.0, 2.0], [1.0, 1.0])))
    # G(0) or D of O(1) first-order systems: a handful of roundings, well below 1e-12
    assert_allclose(v, 2.0, rtol=1e-12)
    assert w == 0.0
    v, w = hinf_norm_hamiltonian(control.ss(control.tf([2.0, 2.0], [1.0, 2.0])))
    assert_allclose(v, 2.0, rtol=1e-12)
    assert np.isinf(w)
    v, w = hinf_norm_hamiltonian(control.ss([], [], [], [[3.0, 4.0]]))
    assert_allclose(v, 5.0, rtol=1e-15)  # the SVD of a 1x2 row: its 2-norm to a few u


def test_example_families_reject_bad_sizes():
    import pytest

    from synth.examples import family_siso, mass_spring_chain
    from synth.exceptions import InvalidInputError

    with pytest.raises(InvalidInputError, match=r"n_plants: expected >= 2"):
        family_siso(1)
    with pytest.raises(InvalidInputError, match=r"n_inputs: expected 1 <= n_inputs"):
        mass_spring_chain(2, 0.1, n_inputs=3)


@pytest.mark.parametrize("call, match", [
    (lambda S: hinf_norm(S, check_rtol=-1e-8), r"check_rtol: expected a positive"),
    (lambda S: hinf_norm(S, check_rtol=float("nan")), r"check_rtol"),
    (lambda S: hinf_norm_hamiltonian(S, rtol=0.0), r"rtol: expected a positive"),
    (lambda S: hinf_norm_hamiltonian(S, max_iter=0), r"max_iter: expected an integer >= 1"),
    (lambda S: hinf_norm_hamiltonian(S, max_iter=2.5), r"max_iter"),
])
def test_norm_tolerances_are_checked(call, match):
    S = control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]])
    with pytest.raises(InvalidInputError, match=match):
        call(S)


# --- the norm's condition number (the accuracy verify_design holds the two methods to) ----

@pytest.mark.parametrize("a", [0.1, 3.0, 1e3])
def test_condition_of_a_first_order_lag_is_three(a):
    # G = b c / (s + a), peak at w = 0: sigma = |bc| / a, ||u^H C R|| = |c| / a,
    # ||R B v|| = |b| / a, so kappa = (a |bc| / a^2 + |b| |c| / a + |c| |b| / a) / (|bc| / a)
    # = 3 exactly, for any a and any split of bc (balancing); only rounding of a few
    # operations on numbers of order 1 remains
    sys = control.ss([[-a]], [[2.0]], [[0.5]], [[0.0]])
    value, peak = hinf_norm_hamiltonian(sys)
    assert_allclose(hinf_norm_condition(sys, peak), 3.0, rtol=1e-12)


def _oscillator(zeta):
    return control.ss([[0.0, 1.0], [-1.0, -2.0 * zeta]], [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]])


def test_condition_grows_like_one_over_the_distance_of_the_pole():
    # a simple pole at distance zeta from the axis: kappa ~ ||A|| / zeta (its Notes) with
    # ||A|| ~ 1, so a tenfold lighter damping makes it tenfold larger, up to terms O(zeta)
    kappas = []
    for zeta in (1e-3, 1e-4):
        sys = _oscillator(zeta)
        kappas.append(hinf_norm_condition(sys, hinf_norm_hamiltonian(sys)[1]))
    assert_allclose(kappas[1] / kappas[0], 10.0, rtol=1e-2)   # O(zeta) = 1e-3 terms, 10x margin


def test_condition_bounds_the_norm_change_under_relative_perturbations():
    # the first-order bound |d norm| <= kappa eps norm, checked on random normwise relative
    # perturbations of size eps = 1e-7: second-order terms are (eps kappa)^2 ~ 4e-8 of the
    # norm, the bisection's own error 2 HAMILTONIAN_RTOL = 2e-9 of it, i.e. 0.02 in units of
    # eps; and the bound is not vacuous: random directions reach a tenth of it
    rng = np.random.default_rng(3)
    sys = _oscillator(1e-3)
    value, peak = hinf_norm_hamiltonian(sys)
    kappa = hinf_norm_condition(sys, peak)
    eps, worst = 1e-7, 0.0
    for _ in range(50):
        data = (sys.A, sys.B, sys.C, sys.D)
        steps = [rng.standard_normal(X.shape) for X in data]
        moved = [X + eps * np.linalg.norm(X, 2) * d / np.linalg.norm(d, 2)
                 for X, d in zip(data, steps)]
        worst = max(worst, abs(hinf_norm_hamiltonian(control.ss(*moved))[0] - value)
                    / (eps * value))
    assert 0.1 * kappa <= worst <= kappa * (1 + 1e-3) + 0.1


def test_condition_of_a_static_gain_and_at_infinity():
    # the norm is sigma_max(D) there: kappa = ||D|| / sigma = 1 (0 for D = 0)
    assert hinf_norm_condition(control.ss([], [], [], [[2.0]]), 0.0) == 1.0
    assert hinf_norm_condition(control.ss([[-1.0]], [[1.0]], [[1.0]], [[3.0]]), np.inf) == 1.0
