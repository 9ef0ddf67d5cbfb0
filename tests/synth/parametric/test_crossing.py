"""Tests of synth/parametric/crossing.py (imaginary-axis crossings of A(p) by the guardian map)
and of synth/parametric/polynomial_family.py (plant families polynomial in their parameter, their
closed loops).

References are analytic (families built with known crossings) or independent of the method:
eigenvalues of A(p) on a fine scan, and synth.certify.norms' closed-loop poles for the glue.
"""

from __future__ import annotations

import control
import numpy as np
import pytest

from synth.compensator import PassiveCompensator
from synth.parametric.crossing import bialternate_sum, find_crossings
from synth.examples import mass_spring_chain
from synth.exceptions import InvalidInputError
from synth.certify.norms import loop_eigenvalues
from synth.parametric.polynomial_family import (PolynomialPlant, closed_loop_coefficients,
                                                polynomial_plant)


def _at(mats, p):
    return sum(p ** k * M for k, M in enumerate(mats))


def _unstable_counts(mats, ps):
    return np.array([int(np.sum(np.linalg.eigvals(_at(mats, p)).real >= 0)) for p in ps])


def _embedded(blocks, rng, n_stable=4):
    """A(p) = T blockdiag(blocks(p), stable constant) T^-1 for a random T: the crossings of
    the blocks' eigenvalues, hidden in a dense matrix. ``blocks``: (B0, B1, B2)."""
    k = blocks[0].shape[0]
    n = k + n_stable
    T = np.eye(n) + 0.3 * rng.normal(size=(n, n))
    Tinv = np.linalg.inv(T)
    mats = []
    for j, B in enumerate(blocks):
        M = np.zeros((n, n))
        M[:k, :k] = B
        if j == 0:
            M[k:, k:] = -np.diag(rng.uniform(0.5, 3.0, n_stable)) + 0.2 * np.triu(
                rng.normal(size=(n_stable, n_stable)), 1)
        mats.append(T @ M @ Tinv)
    return mats


def test_bialternate_sum_has_the_pairwise_sums_as_eigenvalues():
    A = np.random.default_rng(0).normal(size=(6, 6))
    lam = np.linalg.eigvals(A)
    sums = np.array([lam[i] + lam[j] for i in range(6) for j in range(i)])
    mu = np.linalg.eigvals(bialternate_sum(A))
    assert mu.size == 15
    # each computed sum is a simple eigenvalue of a 15 x 15 matrix of norm ~10: accurate to
    # ~1e-13 for these well-separated values (eps ||A|| cond)
    for value in mu:
        assert np.min(np.abs(sums - value)) <= 1e-9
    for value in sums:
        assert np.min(np.abs(mu - value)) <= 1e-9


def _window(centre, width, omega):
    """Re lambda = width^2 - (p - centre)^2 on a pair +-j omega: unstable only on
    (centre - width, centre + width)."""
    B0 = np.array([[width ** 2 - centre ** 2, omega], [-omega, width ** 2 - centre ** 2]])
    B1 = 2 * centre * np.eye(2)
    B2 = -np.eye(2)
    return B0, B1, B2


def test_narrow_window_a_half_step_sweep_misses_is_found():
    rng = np.random.default_rng(1)
    centre, width, omega = 3.27, 0.05, 1.3
    mats = _embedded(_window(centre, width, omega), rng)
    sweep = np.arange(0.0, 10.0 + 1e-9, 0.5)
    assert np.all(_unstable_counts(mats, sweep) == 0)          # the sweep sees nothing
    result = find_crossings(mats, (0.0, 10.0))
    assert [c.kind for c in result.crossings] == ["flutter", "flutter"]
    assert [c.direction for c in result.crossings] == [1, -1]
    # simple roots refined by Newton on A(p) itself: accurate to eps cond(T) ~ 1e-14; the
    # similarity T (cond ~10) is what limits, hence 1e-10
    np.testing.assert_allclose([c.parameter for c in result.crossings],
                               [centre - width, centre + width], rtol=1e-10)
    np.testing.assert_allclose([c.frequency for c in result.crossings], [omega, omega],
                               rtol=1e-10)
    assert [count for *_, count in result.pieces] == [0, 2, 0]
    assert result.stable_intervals[0][1] == pytest.approx(centre - width, rel=1e-10)
    assert result.first_instability() == pytest.approx(centre - width, rel=1e-10)


def test_divergence_and_flutter_with_directions():
    rng = np.random.default_rng(2)
    # a real eigenvalue p - 2 (divergence at 2, destabilising) beside a pair with real part
    # 1 - p (stabilising flutter crossing at 1, frequency 2)
    B0 = np.array([[-2.0, 0, 0], [0, 1.0, 2.0], [0, -2.0, 1.0]])
    B1 = np.diag([1.0, -1.0, -1.0])
    mats = _embedded((B0, B1, np.zeros((3, 3))), rng)
    result = find_crossings(mats, (0.0, 4.0))
    kinds = [(c.kind, c.direction) for c in result.crossings]
    assert kinds == [("flutter", -1), ("divergence", 1)]
    # simple roots of well-conditioned problems: eps times cond(T), 1e-10 as above
    np.testing.assert_allclose([c.parameter for c in result.crossings], [1.0, 2.0], rtol=1e-10)
    assert result.crossings[0].frequency == pytest.approx(2.0, rel=1e-10)
    assert result.crossings[1].frequency == 0.0
    # d Re lambda / dp: -1 for the pair and +1 for the real one, exact for these blocks up to
    # eigenvector rounding (cond ~10)
    np.testing.assert_allclose([c.rate for c in result.crossings], [-1.0, 1.0], rtol=1e-8)
    assert [count for *_, count in result.pieces] == [2, 0, 1]


def _assert_agrees_with_a_scan(result, reference, lo, hi, points=6001):
    """find_crossings' ``result`` against a scan of the eigenvalues of ``reference`` (the
    same family, or its slow block alone: the stiff mode is stable and has no crossing)."""
    ps = np.linspace(lo, hi, points)
    values = np.linalg.eigvals(_at(reference, ps[:, None, None]))
    counts = np.sum(values.real >= 0, axis=1)
    crossings = result.crossings
    # every listed crossing is one: at its parameter the reference has an eigenvalue within
    # |rate| x uncertainty of j omega (the documented bound: Re lambda moves by the rate times
    # the distance to the true crossing, and |Im lambda| is as accurate as lambda), plus the
    # reference's own rounding (eps times its norm, ~1e-15 relative)
    for c in crossings:
        near = np.linalg.eigvals(_at(reference, c.parameter))
        scale = max(np.linalg.norm(M) for M in reference)
        assert np.min(np.abs(near - 1j * c.frequency)) <= abs(c.rate) * c.uncertainty \
            + 1e-12 * scale, f"no eigenvalue near {1j * c.frequency} at p = {c.parameter}"
    # the pieces' counts hold at every scan point outside the crossings' uncertainties
    for p, count in zip(ps, counts):
        if any(abs(c.parameter - p) <= c.uncertainty for c in crossings):
            continue
        assert count == next(c for a, b, c in result.pieces if a <= p <= b)
    # every change of the scan's count lies within one step of crossings whose directions
    # (a pair counts twice) account for it
    step = ps[1] - ps[0]
    for k in np.flatnonzero(np.diff(counts)):
        near = [c for c in crossings if ps[k] - 1e-9 <= c.parameter <= ps[k + 1] + 1e-9]
        assert near, f"scan change at {ps[k]:.4f} without a crossing"
        assert sum((2 if c.kind == "flutter" else 1) * c.direction for c in near) \
            == counts[k + 1] - counts[k]
        assert all(abs(c.parameter - ps[k]) <= step + 1e-9 for c in near)


def _random_quadratic(rng, n, scale=1.0, shift=2.0):
    return [scale * (rng.normal(size=(n, n)) - shift * np.eye(n)),
            scale * 0.5 * rng.normal(size=(n, n)), scale * 0.1 * rng.normal(size=(n, n))]


def _random_family_agrees_with_a_fine_scan(seed):
    mats = _random_quadratic(np.random.default_rng(seed), 6)
    _assert_agrees_with_a_scan(find_crossings(mats, (-3.0, 3.0)), mats, -3.0, 3.0)


def _badly_scaled_random_family_agrees_with_a_scan_of_its_slow_part(seed):
    # a random slow part (eigenvalues ~SLOW) beside the stiff mode: the scan of the slow part
    # alone is the reference (its eigenvalues come at eps SLOW accuracy), and the family's
    # crossings are exactly its crossings
    rng = np.random.default_rng(seed)
    slow = _random_quadratic(rng, 5, scale=SLOW, shift=1.0)
    mats = _stiff(slow, rng)
    _assert_agrees_with_a_scan(find_crossings(mats, (-3.0, 3.0)), slow, -3.0, 3.0)


@pytest.mark.parametrize("seed", range(6))
def test_random_families_agree_with_a_fine_scan(seed):
    _random_family_agrees_with_a_fine_scan(seed)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(6, 80))
def test_many_random_families_agree_with_a_fine_scan(seed):
    _random_family_agrees_with_a_fine_scan(seed)


@pytest.mark.parametrize("seed", range(4))
def test_badly_scaled_random_families_agree_with_a_scan_of_their_slow_part(seed):
    _badly_scaled_random_family_agrees_with_a_scan_of_its_slow_part(seed)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(4, 80))
def test_many_badly_scaled_random_families_agree_with_a_scan_of_their_slow_part(seed):
    _badly_scaled_random_family_agrees_with_a_scan_of_its_slow_part(seed)


def test_cost_sized_system_of_twenty_states():
    # the size of a bridge closed loop (16 plant states and 4 of a network): the
    # linearisations are of size 40 and 380; no timing is asserted (the benchmark reports it)
    rng = np.random.default_rng(7)
    n = 20
    mats = [rng.normal(size=(n, n)) - 3.0 * np.eye(n), 0.3 * rng.normal(size=(n, n)),
            0.05 * rng.normal(size=(n, n))]
    result = find_crossings(mats, (0.0, 5.0))
    ps = np.linspace(0.0, 5.0, 501)
    counts = _unstable_counts(mats, ps)
    for p, count in zip(ps, counts):
        if all(abs(c.parameter - p) > 1e-6 for c in result.crossings):
            assert count == next(c for a, b, c in result.pieces if a <= p <= b)
    assert result.time > 0


def test_bad_input_rejected():
    with pytest.raises(InvalidInputError, match="expected at least A_0 and A_1"):
        find_crossings([np.eye(2)], (0.0, 1.0))
    with pytest.raises(InvalidInputError, match=r"coefficients\[1\]: expected shape \(2, 2\)"):
        find_crossings([np.eye(2), np.eye(3)], (0.0, 1.0))
    with pytest.raises(InvalidInputError, match="expected a sequence of square matrices"):
        find_crossings(np.eye(2), (0.0, 1.0))
    with pytest.raises(InvalidInputError, match="interval: expected finite lower < upper"):
        find_crossings([np.eye(2), np.eye(2)], (1.0, 1.0))
    # a conserved zero mode: det A(p) = 0 for every p
    A0, A1 = -np.eye(3), np.zeros((3, 3))
    A0[0, 0] = 0.0
    A1[1, 2] = 1.0
    with pytest.raises(InvalidInputError, match="A\\(p\\) is singular for every parameter"):
        find_crossings([A0, A1], (0.0, 1.0))
    # a conserved oscillation +-j: the bialternate sum is singular for every p
    A0 = np.zeros((4, 4))
    A0[:2, :2] = [[0.0, 1.0], [-1.0, 0.0]]
    A0[2:, 2:] = -np.eye(2)
    A1 = np.zeros((4, 4))
    A1[2:, 2:] = [[0.5, 1.0], [0.0, -0.3]]
    with pytest.raises(InvalidInputError, match="bialternate sum of A\\(p\\) is singular"):
        find_crossings([A0, A1], (0.0, 1.0))


# --- the glue: plant families polynomial in p ------------------------------------------------

def _chain(p):
    """2-mass chain, collocated at mass 1: damping 0.02 - 0.06 p (negative beyond 1/3) and
    the coupling spring softening as 1 - 0.2 p^2: A(p) is quadratic in p."""
    return mass_spring_chain(2, 0.02 - 0.06 * p, stiffness=[1.0, 1.0 - 0.2 * p ** 2])


def test_polynomial_plant_recovers_the_coefficients_and_the_displacement():
    family = polynomial_plant(_chain, degree=2, interval=(0.0, 2.0))
    for p in (0.0, 0.37, 1.9, 3.0):        # inside and outside the fitting interval
        # interpolation of exact quadratic samples at 3 nodes: rounding times the Lebesgue
        # constant and the monomial conversion, ~1e-14 for entries of order 1
        np.testing.assert_allclose(family.state_matrix(p), _chain(p).A, atol=1e-12)
    # the chain's displacement output: the positions of the collocated masses, y = d/dt q_1
    np.testing.assert_allclose(family.displacement, [[1.0, 0.0, 0.0, 0.0]], atol=1e-12)
    with pytest.raises(InvalidInputError, match="expected A\\(p\\) polynomial of degree 1"):
        polynomial_plant(_chain, degree=1, interval=(0.0, 2.0))

    def moving_input(p):
        plant = _chain(p)
        return control.ss(plant.A, (1 + p) * plant.B, plant.C, plant.D)
    with pytest.raises(InvalidInputError, match="expected B independent of p"):
        polynomial_plant(moving_input, degree=2, interval=(0.0, 2.0))
    with pytest.raises(InvalidInputError, match="degree: expected an integer >= 1"):
        polynomial_plant(_chain, degree=0, interval=(0.0, 2.0))


@pytest.mark.parametrize("comp", [
    PassiveCompensator(num=((0.05, 0.02),), den=((1.0, 0.4),)),           # a lag
    PassiveCompensator(num=((0.05, 0.3),), den=((1.0, 0.0),)),            # spring + damper
])
def test_closed_loop_coefficients_match_synths_closed_loop(comp):
    family = polynomial_plant(_chain, degree=2, interval=(0.0, 2.0))
    coeffs = closed_loop_coefficients(family, comp)
    for p in (0.1, 0.8, 1.7):
        ours = np.sort_complex(np.linalg.eigvals(_at(coeffs, p)))
        theirs = np.sort_complex(loop_eigenvalues(_chain(p), comp))
        # the same poles from two realisations (synth.certify.norms absorbs springs its own way):
        # eigenvalues of 5-6 state loops of norm ~1, accurate to ~1e-14
        np.testing.assert_allclose(ours, theirs, atol=1e-9)


def test_closed_loop_crossing_agrees_with_synths_spectral_abscissa():
    family = polynomial_plant(_chain, degree=2, interval=(0.0, 3.0))
    comp = PassiveCompensator(num=((0.02, 0.02),), den=((1.0, 1.0),))      # a weak damper
    result = find_crossings(closed_loop_coefficients(family, comp), (0.0, 3.0))
    critical = result.first_instability()
    assert critical is not None and result.crossings[0].direction == 1

    def abscissa(p):
        return loop_eigenvalues(_chain(p), comp).real.max()
    # a simple crossing with a nonzero rate: stable just below, unstable just above, by an
    # eigenvalue computation independent of the guardian map
    assert abscissa(critical - 1e-6) < 0 < abscissa(critical + 1e-6)


def test_closed_loop_coefficients_bad_input():
    family = polynomial_plant(_chain, degree=2, interval=(0.0, 2.0))
    with pytest.raises(InvalidInputError, match="comp: expected 1 channels"):
        closed_loop_coefficients(family, PassiveCompensator.symmetric((1.0,), (1.0,), 2))
    with pytest.raises(InvalidInputError, match="plant: expected a PolynomialPlant"):
        closed_loop_coefficients(_chain(0.0), PassiveCompensator.symmetric((1.0,), (1.0,), 1))
    assert isinstance(family, PolynomialPlant)


def test_a_tangency_is_found_and_is_not_an_instability():
    rng = np.random.default_rng(4)
    # Re lambda = -(p - 2)^2 <= 0 on a pair +-2j: touches the axis at p = 2 only
    B0 = np.array([[-4.0, 2.0], [-2.0, -4.0]])
    mats = _embedded((B0, 4.0 * np.eye(2), -np.eye(2)), rng)
    result = find_crossings(mats, (0.0, 5.0))
    assert [c.kind for c in result.crossings] == ["flutter"]
    touch = result.crossings[0]
    # a double root: the linearisation gives it to ~sqrt(eps) and Newton converges only
    # linearly on it, so the parameter is good to ~1e-7 and Re lambda to its square
    assert touch.parameter == pytest.approx(2.0, abs=1e-6) and touch.direction == 0
    assert abs(touch.parameter - 2.0) <= touch.uncertainty     # the bound covers a tangency
    assert result.first_instability() is None
    assert result.stable_intervals == ((0.0, 5.0),)


# --- badly scaled families: ||A||_F large beside the crossing's own scale ---------------------
# A slow part (eigenvalues and rates of order SLOW 1/s) beside a stiff mode (-STIFF 1/s), hidden
# in a dense matrix: ||A(p)||_F ~ STIFF, 1e9 times the slow eigenvalues. Double precision still
# resolves the slow eigenvalues to eps STIFF cond ~ 1e-9 1/s, a millionth of their size, so the
# crossings (and the absence of one) are decidable; a test relative to ||A||_F is not.
SLOW, STIFF = 1e-3, 1e6


def _stiff(blocks, rng, stiff=STIFF):
    """A(p) = T blockdiag(blocks(p), -stiff) T^-1 for a random T (cond ~10)."""
    k = blocks[0].shape[0]
    T = np.eye(k + 1) + 0.3 * rng.normal(size=(k + 1, k + 1))
    Tinv = np.linalg.inv(T)
    mats = []
    for j, B in enumerate(blocks):
        M = np.zeros((k + 1, k + 1))
        M[:k, :k] = B
        M[k, k] = -stiff if j == 0 else 0.0
        mats.append(T @ M @ Tinv)
    return mats


def _no_crossing_blocks(s):
    """Two real eigenvalues that never reach 0 on [0, 2]: r1 = s (1 + p) > 0 and
    r2 = -s ((p - 1.5)^2 + 0.05) <= -0.05 s. Their sum vanishes at p = 2 - sqrt(1.4) ~ 0.817,
    a real root of the bialternate sum that is no crossing (r1 = -r2 = 1.82 s there)."""
    return (np.diag([s, -2.3 * s]), np.diag([s, 3.0 * s]), np.diag([0.0, -s]))


@pytest.mark.parametrize("seed", [0, 1])
def test_a_root_of_the_bialternate_sum_that_is_no_crossing_is_not_listed_when_badly_scaled(seed):
    # at ceb49d9 seed 1 listed a divergence at p = 1.4943 (nearest real eigenvalue -0.05 s,
    # accepted at 4.8e-11 ||A||_F) and seed 0 one at the end p = 0 (r1 = s there, 7.4e-10)
    mats = _stiff(_no_crossing_blocks(SLOW), np.random.default_rng(seed))
    result = find_crossings(mats, (0.0, 2.0))
    assert result.crossings == ()
    assert result.rejected == result.candidates >= 1
    assert result.pieces == ((0.0, 2.0, 1),)            # r1 > 0 throughout


def _slow_flutter_blocks(s):
    """A pair s (p - 0.5) +- 2 s j: a destabilising flutter crossing at p = 0.5, omega = 2 s."""
    return (np.array([[-0.5 * s, 2.0 * s], [-2.0 * s, -0.5 * s]]), s * np.eye(2))


@pytest.mark.parametrize("stiff", [1.0, STIFF])
def test_a_slow_flutter_crossing_beside_a_stiff_mode_keeps_its_kind_place_and_frequency(stiff):
    # at ceb49d9, with STIFF, this crossing was listed as a divergence (|Im lambda| = 2e-3
    # below 1e-8 ||A||_F) with frequency 0
    mats = _stiff(_slow_flutter_blocks(SLOW), np.random.default_rng(3), stiff=stiff)
    result = find_crossings(mats, (0.0, 2.0))
    assert [(c.kind, c.direction) for c in result.crossings] == [("flutter", 1)]
    crossing = result.crossings[0]
    # the documented bound holds and stays informative: 2 x 8 n eps kappa s(p) / rate is
    # ~1.5e-5 with STIFF (the error itself ~1e-8: eps STIFF cond / rate), ~1.5e-11 without
    assert abs(crossing.parameter - 0.5) <= crossing.uncertainty <= 1e-3
    # |Im lambda| is as accurate as lambda itself: eps STIFF cond ~ 1e-9 1/s at worst (2e-11
    # seen)
    assert crossing.frequency == pytest.approx(2.0 * SLOW, abs=1e-8)
    assert [count for *_, count in result.pieces] == [0, 2]


@pytest.mark.parametrize("factor", [1e-6, 1e6])
def test_rescaling_time_and_parameter_gives_the_same_crossings(factor):
    # c A(p / q) has the crossings q p_k with frequencies c omega_k: the verdicts must not
    # depend on the units of time (c = factor) or of the parameter (q = 1 / factor)
    q = 1.0 / factor
    for blocks, seed in ((_slow_flutter_blocks(SLOW), 3), (_no_crossing_blocks(SLOW), 1)):
        mats = _stiff(blocks, np.random.default_rng(seed))
        reference = find_crossings(mats, (0.0, 2.0))
        scaled = find_crossings([factor * M / q ** k for k, M in enumerate(mats)], (0.0, 2.0 * q))
        assert [(c.kind, c.direction) for c in scaled.crossings] == \
            [(c.kind, c.direction) for c in reference.crossings]
        for a, b in zip(reference.crossings, scaled.crossings):
            # the same computation up to the rounding of the scaled coefficients (eps
            # relative), which moves a crossing by less than its uncertainty and a frequency
            # by less than the eigenvalue's error, eps STIFF cond ~ 1e-9 1/s (7e-11 seen)
            assert abs(b.parameter / q - a.parameter) <= a.uncertainty
            assert b.frequency / factor == pytest.approx(a.frequency, abs=1e-8)


def test_a_crossing_just_beyond_the_interval_is_not_listed_at_its_end():
    # the window (2.5, 3.5) starts 1e-9 above the interval's end: its root is a candidate
    # (t within CANDIDATE_IMAG_RTOL of 1), Newton converges to it outside, and it is not
    # listed; at ceb49d9 it was listed at the end (Newton clipped there, Re lambda = 2e-10
    # ||A||_F accepted). The crossing is located to ~1e-14 (eps cond / rate, rate 1), far
    # below the gap.
    upper = 2.5 - 1e-9
    mats = _embedded(_window(3.0, 0.5, 1.3), np.random.default_rng(1))
    result = find_crossings(mats, (0.0, upper))
    assert result.crossings == () and result.candidates >= 1
    assert result.pieces == ((0.0, upper, 0),)
