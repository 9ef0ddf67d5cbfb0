"""Tests of synth/certify/margins.py: margins guaranteed by ||S||_inf, the balanced disk margin."""

import json
import math

import control
import numpy as np
import pytest
from numpy.testing import assert_allclose

from synth.compensator import PassiveCompensator
from synth.examples import family_mimo, family_siso
from synth.exceptions import InvalidInputError
from synth.start.initial import initial_compensator
from synth.certify.margins import DiskMargin, disk_margin, guaranteed_margins
from synth.certify.norms import (HINF_RTOL, frequency_response_matrices, hinf_norm,
                                 sensitivity_matrices, sensitivity_norms, sensitivity_statespace)

# hinf_norm's documented accuracy (ab13dd to LINFNORM_TOL 1e-10, accepted by a Hamiltonian
# check at 1 + 1e-8, else the bisection): alpha = 1 / ||S - I/2|| inherits it.
EXACT_RTOL = HINF_RTOL


def _gain_rtol(alpha):
    """EXACT_RTOL carried to the gains (1 -+ alpha/2)/(1 +- alpha/2): |d ln g / d ln alpha|
    = alpha / (1 - alpha^2 / 4), up to 3.9 for the alphas below."""
    return EXACT_RTOL * max(1.0, alpha / (1 - alpha ** 2 / 4))


# The grids below (1000 points a decade) have a point ratio <= 10^(1/1000) = 1.0023, so a
# quadratic peak is missed by <~ 1e-5 relative; 1e-4 leaves room for sharper peaks.
GRID_RTOL = 1e-4


@pytest.fixture(scope="module")
def siso():
    plants = family_siso(5)
    return plants, initial_compensator(plants, order=1)


@pytest.fixture(scope="module")
def mimo():
    plants = family_mimo(4)
    return plants, initial_compensator(plants, order=2)


def _grid_around(frequency, *, zero=True):
    """Log grid over 6 decades (and w = 0 if ``zero``) plus a fine grid around a critical
    frequency."""
    w = np.logspace(-3, 3, 6001)
    if np.isfinite(frequency) and frequency > 0:
        w = np.concatenate([w, frequency * np.linspace(0.98, 1.02, 2001)])
    return np.sort(np.concatenate([[0.0], w]) if zero else w)


def _balanced_response(plant, comp, omega):
    """S(j w) - I/2 on a grid, from P(j w) and K(j w) (no state space of S)."""
    P = frequency_response_matrices(plant, omega)
    K = comp.frequency_response(omega)
    m = P.shape[1]
    S = np.linalg.inv(np.eye(m) + P * K[:, None, :])
    return S - 0.5 * np.eye(m)


def _perturbed_poles(plant, comp, G):
    """Closed-loop poles of u = -K G y for a constant (complex) gain matrix G on y."""
    Ak, Bk, Ck, Dk = comp.realization()
    G = np.asarray(G, dtype=complex)
    mats = [np.asarray(X, dtype=float) for X in (plant.A, plant.B, plant.C, plant.D)]
    A, _, _, _ = sensitivity_matrices(*mats, Ak.astype(complex), Bk @ G, Ck.astype(complex),
                                      Dk @ G)
    return np.linalg.eigvals(A)


# --- guaranteed margins -------------------------------------------------------------------

def test_guaranteed_margins_closed_forms():
    # gamma = 2: GM = 2/(2 - 1) = 2, lower 2/3, PM = 2 arcsin(1/4) (exact closed forms).
    gm, pm = guaranteed_margins(2.0)
    # the same closed forms, one or two roundings (1e-15 = 4.5 eps)
    assert gm == 2.0
    assert_allclose(pm, 2 * math.asin(0.25), rtol=1e-15)
    assert_allclose(math.degrees(pm), 28.955, atol=5e-4)   # 28.955 deg (3 decimals)
    assert_allclose(guaranteed_margins(2.0).lower_gain_margin, 2 / 3, rtol=1e-15)
    # gamma = 1: infinite upper gain margin, lower 1/2, PM = 2 arcsin(1/2) = 60 deg exactly.
    margins = guaranteed_margins(1)
    assert margins.gain_margin == math.inf
    assert margins.lower_gain_margin == 0.5
    assert_allclose(margins.phase_margin, math.pi / 3, rtol=1e-15)
    # gamma = 1.5: GM 3, lower 0.6.
    assert_allclose(guaranteed_margins(np.float64(1.5)).gain_margin, 3.0, rtol=1e-15)
    assert_allclose(guaranteed_margins(1.5).lower_gain_margin, 0.6, rtol=1e-15)


@pytest.mark.parametrize("family", ["siso", "mimo"])
def test_guaranteed_margins_hold_for_independent_loop_perturbations(family, request):
    # Every plant, every loop its own complex gain g_j with |1 - 1/g_j| < 1/gamma (the set the
    # docstring derives, at 0.99 of its radius), gamma = max_i ||S_i||: every closed loop is
    # stable. Closed-loop eigenvalues, not the norm that gave gamma.
    plants, comp = request.getfixturevalue(family)
    gamma = float(np.max(sensitivity_norms(plants, comp)[0]))
    gm, pm = guaranteed_margins(gamma)
    lower = guaranteed_margins(gamma).lower_gain_margin
    rng = np.random.default_rng(11)
    m = comp.n_channels
    corners = [np.full(m, 0.999 * gm), np.full(m, 1.001 * lower),
               np.exp(1j * 0.999 * pm * np.ones(m)), np.exp(-1j * 0.999 * pm * np.ones(m))]
    draws = [1 / (1 - 0.99 / gamma * np.sqrt(rng.uniform(0, 1, m))
                  * np.exp(2j * np.pi * rng.uniform(0, 1, m))) for _ in range(20)]
    for g in corners + draws:
        for plant in plants:
            assert np.max(_perturbed_poles(plant, comp, np.diag(g)).real) < 0


# --- disk margin: SISO ---------------------------------------------------------------------

@pytest.mark.parametrize("a, k", [(-1.0, 3.0), (-0.5, 4.0), (-2.0, 2.5)])
def test_disk_margin_first_order_closed_form(a, k):
    # L = k/(s + a), a < 0 < a + k (unstable plant, stable loop): S - 1/2 = (s + a - k) /
    # (2 (s + a + k)), |.|^2 = (w^2 + (a - k)^2) / (4 (w^2 + (a + k)^2)) falls from
    # (k - a)/(2 (k + a)) at w = 0 to 1/2: alpha = 2 (k + a)/(k - a) exactly, at w = 0.
    plant = control.ss([[-a]], [[1.0]], [[1.0]], [[0.0]])
    comp = PassiveCompensator.symmetric((k,), (1.0,), 1)
    dm = disk_margin(plant, comp)
    alpha = 2 * (k + a) / (k - a)
    assert_allclose(dm.alpha, alpha, rtol=EXACT_RTOL)
    # ab13dd's candidates include omega = 0, where this monotone |S - 1/2| peaks; the
    # Hamiltonian check then ends the search there
    assert dm.frequency == pytest.approx(0.0, abs=1e-6)
    lo, hi = dm.gain_interval
    assert_allclose(lo, (1 - alpha / 2) / (1 + alpha / 2), rtol=_gain_rtol(alpha))
    assert_allclose(hi, (1 + alpha / 2) / (1 - alpha / 2), rtol=_gain_rtol(alpha))
    # d ln(2 atan(alpha/2)) / d ln alpha <= 1
    assert_allclose(dm.phase_margin, 2 * math.atan(alpha / 2), rtol=EXACT_RTOL)
    # The critical point is real (w = 0), so the lower gain is exact: the closed-loop pole
    # -(a + g k) crosses 0 at g = -a/k, which is (1 - alpha/2)/(1 + alpha/2) = -a/k.
    assert_allclose(lo, -a / k, rtol=_gain_rtol(alpha))
    # 1e-3 of lo moves that pole by 1e-3 |a|, far beyond the eigenvalue's rounding
    assert np.max(_perturbed_poles(plant, comp, [[lo * 1.001]]).real) < 0
    assert np.max(_perturbed_poles(plant, comp, [[lo * 0.999]]).real) > 0


def test_disk_margin_first_order_stable_plant():
    # a > 0, k > 0: |S - 1/2| rises to 1/2 at w = infinity: alpha = 2, upper gain infinite,
    # phase 90 deg.
    plant = control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]])
    dm = disk_margin(plant, PassiveCompensator.symmetric((3.0,), (1.0,), 1))
    assert_allclose(dm.alpha, 2.0, rtol=EXACT_RTOL)
    # (1 + alpha/2)/(1 - alpha/2) with alpha within EXACT_RTOL of 2: above 2 / EXACT_RTOL
    assert dm.gain_interval[1] > 1e7
    assert_allclose(dm.phase_margin, math.pi / 2, rtol=EXACT_RTOL)


def test_disk_margin_siso_matches_python_control(siso):
    # python-control 0.10.2 disk_margins(L, omega, skew=0): min over the grid of 1/|S - 1/2|,
    # its gain margin in dB and phase margin in degrees. The grid value is an upper bound of
    # the exact alpha and agrees to the grid's accuracy.
    plants, comp = siso
    for plant in plants[2:]:          # the members where the margin is below 2 (unstable P)
        dm = disk_margin(plant, comp)
        w = _grid_around(dm.frequency)
        L = plant * comp.to_statespace()
        dm_pc, dgm_pc, dpm_pc = control.disk_margins(L, w, skew=0.0)
        assert dm.alpha < 2
        assert dm.alpha <= dm_pc * (1 + EXACT_RTOL)
        assert_allclose(dm_pc, dm.alpha, rtol=GRID_RTOL)
        assert_allclose(dgm_pc, 20 * np.log10(dm.gain_interval[1]), rtol=GRID_RTOL)
        # reciprocal closed forms of one alpha: a few eps (1e-12 allows d ln g / d ln alpha
        # up to ~100)
        assert_allclose(1 / dm.gain_interval[0], dm.gain_interval[1], rtol=1e-12)
        assert_allclose(dpm_pc, np.degrees(dm.phase_margin), rtol=GRID_RTOL)


def test_disk_margin_siso_is_tight_at_critical_frequency(siso):
    # delta = 1/(S(j w*) - 1/2) (|delta| = alpha) gives g = (1 + delta/2)/(1 - delta/2) a
    # closed-loop pole at j w*; 0.99 delta keeps every pole in the left half-plane.
    plants, comp = siso
    plant = plants[-1]
    dm = disk_margin(plant, comp)
    M = _balanced_response(plant, comp, [dm.frequency])[0, 0, 0]
    # S at the peak by two evaluations (rounding ~1e-14) against the norm's EXACT_RTOL
    assert_allclose(abs(M), 1 / dm.alpha, rtol=EXACT_RTOL)
    delta = 1 / M
    g = (1 + delta / 2) / (1 - delta / 2)
    poles = _perturbed_poles(plant, comp, [[g]])
    # exactly on the axis; Bauer-Fike after balancing, eps ||A|| kappa, is ~1e-15 here
    assert np.min(np.abs(poles - 1j * dm.frequency)) < 1e-6
    delta *= 0.99
    g = (1 + delta / 2) / (1 - delta / 2)
    assert np.max(_perturbed_poles(plant, comp, [[g]]).real) < 0


def test_disk_margin_invariant_under_rescaling(siso):
    # Plant in other units (forces x 10, velocities / 0.1) with K scaled back: the same loop,
    # the same margin.
    plants, comp = siso
    f, v = 10.0, 0.1
    scaled = family_siso(5, scale=(f, v), state_scale=1e3)
    comp_scaled = PassiveCompensator(num=tuple(tuple(c * v / f for c in n) for n in comp.num),
                                     den=comp.den)
    for p, q in zip(plants[2:], scaled[2:]):
        a, b = disk_margin(p, comp), disk_margin(q, comp_scaled)
        # one loop in two realisations (equal up to the scaling's rounding), each norm to
        # EXACT_RTOL. A peak frequency is known only to the level set of ab13dd's 1e-10:
        # sqrt(2e-10 / c) <= 1.6e-5 relative for these peaks' curvatures
        # c = -d^2 ln sigma / d (ln w)^2 >= 0.8, each
        assert_allclose(b.alpha, a.alpha, rtol=1e-7)
        assert_allclose(b.frequency, a.frequency, rtol=1e-4)


# --- disk margin: MIMO ---------------------------------------------------------------------

@pytest.mark.parametrize("springs", [False, True])
def test_disk_margin_mimo_matches_dense_grid(mimo, springs):
    # 1 / max_w sigma_max(S(j w) - I/2) from P(j w) and K(j w) on a dense grid: an upper bound
    # of alpha, equal to the grid's accuracy, and sigma_max at the reported frequency is 1/alpha.
    # With springs to ground K/s + c (absorbed into the plant by sensitivity_statespace), the
    # grid leaves out w = 0, where K(j w) is infinite.
    plants, comp = mimo
    if springs:
        comp = initial_compensator(plants, order=1, springs=True)
        assert all(k > 0 for k in comp.springs)
    for plant in plants:
        dm = disk_margin(plant, comp)
        w = _grid_around(dm.frequency, zero=not springs)
        sig = np.linalg.svd(_balanced_response(plant, comp, w), compute_uv=False)[:, 0]
        alpha_grid = 1 / np.max(sig)
        assert dm.alpha <= alpha_grid * (1 + EXACT_RTOL)
        assert_allclose(alpha_grid, dm.alpha, rtol=GRID_RTOL)
        if np.isfinite(dm.frequency):
            at_peak = np.linalg.svd(_balanced_response(plant, comp, [dm.frequency])[0],
                                    compute_uv=False)[0]
            # S at the peak by two evaluations (rounding ~1e-14) against the norm's accuracy
            assert_allclose(at_peak, 1 / dm.alpha, rtol=EXACT_RTOL)


def test_disk_margin_mimo_lower_bound_of_diagonal_and_single_loop_margins(mimo):
    # Full-block alpha <= 1/mu(S - I/2) (python-control: mu upper bound by ab13md, so its
    # margin is a lower bound of the diagonal one, and still >= alpha) <= the margin of each
    # loop alone with the other closed, 1/||S_jj - 1/2||_inf (exact, a 1x1 state space).
    plants, comp = mimo
    for plant in plants[2:]:
        dm = disk_margin(plant, comp)
        w = _grid_around(dm.frequency)
        L = plant * comp.to_statespace()
        dm_mu, _, _ = control.disk_margins(L, w, skew=0.0)
        # mu's upper bound is at most sigma_max (D = I is among its scalings) up to ab13md's
        # own rounding, and alpha is good to EXACT_RTOL: 1e-6 covers both
        assert dm.alpha <= dm_mu * (1 + 1e-6)
        S = sensitivity_statespace(plant, comp)
        for j in range(comp.n_channels):
            Sjj = control.ss(S.A, S.B[:, [j]], S.C[[j], :], S.D[j, j] - 0.5)
            single = 1 / hinf_norm(Sjj)[0]
            assert dm.alpha <= single * (1 + EXACT_RTOL)


def test_disk_margin_mimo_full_block_is_tight(mimo):
    # At w*, Delta = v u^H / sigma_max (SVD of S(j w*) - I/2, ||Delta|| = alpha) makes
    # I - Delta (S - I/2) singular: G = (I + Delta/2)(I - Delta/2)^-1 on y puts a closed-loop
    # pole at j w*. Diagonal perturbations of norm 0.99 alpha leave every pole stable.
    plants, comp = mimo
    plant = plants[-1]
    dm = disk_margin(plant, comp)
    m = comp.n_channels
    M = _balanced_response(plant, comp, [dm.frequency])[0]
    U, s, Vh = np.linalg.svd(M)
    Delta = np.outer(Vh[0].conj(), U[:, 0].conj()) / s[0]
    # 1 / sigma_max(S(j w*) - I/2) by our evaluation against the norm's EXACT_RTOL
    assert_allclose(np.linalg.norm(Delta, 2), dm.alpha, rtol=EXACT_RTOL)
    G = (np.eye(m) + Delta / 2) @ np.linalg.inv(np.eye(m) - Delta / 2)
    poles = _perturbed_poles(plant, comp, G)
    # as in the SISO case: on the axis to Bauer-Fike's ~1e-15
    assert np.min(np.abs(poles - 1j * dm.frequency)) < 1e-6
    rng = np.random.default_rng(5)
    for _ in range(20):
        delta = 0.99 * dm.alpha * np.exp(2j * np.pi * rng.uniform(0, 1, m))
        g = (1 + delta / 2) / (1 - delta / 2)
        assert np.max(_perturbed_poles(plant, comp, np.diag(g)).real) < 0


# --- disk margin versus gamma ----------------------------------------------------------------

@pytest.mark.parametrize("family", ["siso", "mimo"])
def test_disk_margin_bracketed_by_sensitivity_peak(family, request):
    # | ||S - I/2|| - ||S|| | <= ||I/2|| = 1/2, so 2/(2 gamma + 1) <= alpha <= 2/(2 gamma - 1),
    # and the disk-margin phase is >= 2 arctan(1/(2 gamma + 1)).
    plants, comp = request.getfixturevalue(family)
    gammas = sensitivity_norms(plants, comp)[0]
    for plant, gamma in zip(plants, gammas):
        dm = disk_margin(plant, comp)
        assert 2 / (2 * gamma + 1) * (1 - EXACT_RTOL) <= dm.alpha
        assert dm.alpha <= 2 / (2 * gamma - 1) * (1 + EXACT_RTOL)
        assert dm.phase_margin >= 2 * math.atan(1 / (2 * gamma + 1)) * (1 - EXACT_RTOL)


@pytest.mark.parametrize("gamma", [1.0, 1.05, 1.4647, 2.0, 10.0])
def test_balanced_disk_from_gamma_lies_inside_guaranteed_set(gamma):
    # The balanced disk gamma alone guarantees (alpha = 2/(2 gamma + 1)) shares the lower gain
    # gamma/(gamma + 1) with the guaranteed set and reaches less far: gains (gamma + 1)/gamma
    # <= gamma/(gamma - 1), phase 2 arctan(1/(2 gamma + 1)) <= 2 arcsin(1/(2 gamma)).
    margins = guaranteed_margins(gamma)
    disk = DiskMargin.from_alpha(2 / (2 * gamma + 1), 0.0)
    # closed forms of one gamma: a few roundings, times d ln g / d ln alpha < 1 here
    assert_allclose(disk.gain_interval[0], margins.lower_gain_margin, rtol=1e-14)
    assert_allclose(disk.gain_interval[1], (gamma + 1) / gamma, rtol=1e-14)
    assert disk.gain_interval[1] <= margins.gain_margin
    assert disk.phase_margin <= margins.phase_margin


# --- results and errors ----------------------------------------------------------------------

def test_disk_margin_json_is_strict_and_round_trips(siso):
    plants, comp = siso
    stable_plant = control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]])
    unstable_loop = disk_margin(control.ss([[1.0]], [[1.0]], [[1.0]], [[0.0]]),
                                PassiveCompensator.symmetric((0.5,), (1.0,), 1))
    assert unstable_loop.alpha == 0.0 and math.isnan(unstable_loop.frequency)
    assert unstable_loop.gain_interval == (1.0, 1.0) and unstable_loop.phase_margin == 0.0
    cases = [disk_margin(plants[-1], comp), unstable_loop, DiskMargin.from_alpha(2.0, math.inf),
             disk_margin(stable_plant, PassiveCompensator.symmetric((3.0,), (1.0,), 1))]
    for dm in cases:
        text = json.dumps(dm.to_json_dict(), allow_nan=False)
        back = DiskMargin.from_json_dict(json.loads(text))
        assert back.alpha == dm.alpha and back.gain_interval == dm.gain_interval
        assert back.phase_margin == dm.phase_margin
        assert back.frequency == dm.frequency or (math.isnan(back.frequency)
                                                  and math.isnan(dm.frequency))
    assert DiskMargin.from_alpha(2.0, math.inf).to_json_dict()["gain_interval"] == [0.0, None]


@pytest.mark.parametrize("gamma", [0.5, 0.999, -1.0, math.inf, math.nan, "2", None, True])
def test_guaranteed_margins_rejects_bad_gamma(gamma):
    with pytest.raises(InvalidInputError, match=r"^gamma: expected a finite .* >= 1, found"):
        guaranteed_margins(gamma)


def test_disk_margin_rejects_bad_inputs(siso, mimo):
    plants, comp = siso
    with pytest.raises(InvalidInputError, match="^plant: expected a control.StateSpace"):
        disk_margin("not a plant", comp)
    with pytest.raises(InvalidInputError, match="^comp: expected a PassiveCompensator"):
        disk_margin(plants[0], "not a compensator")
    with pytest.raises(InvalidInputError, match="plant is 1x1 but comp has 2 channels"):
        disk_margin(plants[0], mimo[1])
    with pytest.raises(InvalidInputError, match="^plant: expected a continuous-time"):
        disk_margin(control.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]], 0.1), comp)
    with pytest.raises(InvalidInputError, match="^alpha: expected a number >= 0"):
        DiskMargin.from_alpha(-0.1, 0.0)
    with pytest.raises(InvalidInputError, match="^d: expected a dict with keys"):
        DiskMargin.from_json_dict({"alpha": 1.0})
    with pytest.raises(InvalidInputError, match="^d: expected numbers or None"):
        DiskMargin.from_json_dict({"alpha": "wide", "gain_interval": [0.0, None],
                                   "phase_margin": 1.0, "frequency": 1.0})
