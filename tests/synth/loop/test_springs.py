"""Springs to ground in synth: Y = K/s + Y0, its closed loop without a conserved mode, designs.

The reference mechanism is built independently: a spring K on a collocated velocity port is a
stiffness on the port's displacement, so the chain with that spring added to its wall spring
(synth.examples.mass_spring_chain with a stiffer first spring) closed by Y0 alone must have
exactly the closed-loop poles of the chain closed by K/s + Y0.
"""

from __future__ import annotations

import control
import numpy as np
import pytest
from numpy.testing import assert_allclose

from synth import PassiveCompensator, synthesize
from synth.examples import mass_spring_chain
from synth.exceptions import InvalidInputError, NoStabilizingCompensatorError
from synth.start.initial import initial_compensator, static_springs
from tests.models.spectra import assert_same_spectrum
from synth.certify.norms import (EIGVEC_COND_MAX, HINF_RTOL, loop_eigenvalues,
                                 frequency_response_matrices, hinf_norm, hinf_norm_hamiltonian,
                                 sensitivity_statespace)


def _spring_plus(spring: float, num0, den0) -> tuple[tuple, tuple]:
    """Coefficients of K/s + num0/den0 (descending powers)."""
    num = np.polyadd(np.append(num0, 0.0), spring * np.asarray(den0, dtype=float))
    return tuple(num), tuple(np.append(den0, 0.0))


@pytest.mark.parametrize("num0, den0", [((3.0,), (1.0,)), ((2.0, 1.75), (1.0, 4.0)),
                                        ((1.0, 0.5, 2.0), (1.0, 1.0, 3.0))])
def test_springs_and_remainder_split_the_admittance_exactly(num0, den0):
    num, den = _spring_plus(1.25, num0, den0)
    comp = PassiveCompensator(num=(num,), den=(den,))
    assert comp.springs == pytest.approx((1.25,), rel=1e-15)  # a product and a quotient
    rest = comp.remainder()
    w = np.logspace(-2, 2, 7)
    # Horner's few eps of |Y| and of 1.25/(jw), over |Y0| (the difference cancels by up to
    # |Y| / |Y0| < 300 on this grid): ~1e-13; the remainder's coefficients from the division
    # are exact in binary here, so against num0/den0 Horner's few eps alone
    assert_allclose(rest.frequency_response(w)[:, 0],
                    comp.frequency_response(w)[:, 0] - 1.25 / (1j * w), rtol=1e-12)
    assert_allclose(rest.frequency_response(w)[:, 0],
                    np.polyval(num0, 1j * w) / np.polyval(den0, 1j * w), rtol=1e-12)


def test_no_spring_is_read_from_a_cancelled_factor_and_a_double_pole_raises():
    plain = PassiveCompensator(num=((2.0, 0.0),), den=((1.0, 0.0),))     # 2 s / s
    assert plain.springs == (0.0,)
    # the common root 0 is cancelled exactly: Y = 2, one Horner step each
    assert plain.remainder().frequency_response([1.0])[0, 0] == pytest.approx(2.0, rel=1e-15)
    with pytest.raises(InvalidInputError, match="simple pole at s = 0"):
        PassiveCompensator(num=((1.0,),), den=((1.0, 0.0, 0.0),)).springs


@pytest.mark.parametrize("num0, den0", [((0.4,), (1.0,)), ((0.3, 0.2), (1.0, 0.5))])
def test_spring_loop_has_the_poles_of_the_mechanism_with_a_stiffness(num0, den0):
    """K/s + Y0 on a velocity port equals the wall spring stiffened by K, closed by Y0:
    same poles to 1e-9, and no extra (conserved) zero eigenvalue."""
    spring = 0.7
    plant = mass_spring_chain(3, 0.02, stiffness=[1.0, 0.8, 0.6])
    stiffened = mass_spring_chain(3, 0.02, stiffness=[1.0 + spring, 0.8, 0.6])
    comp = PassiveCompensator(*((c,) for c in _spring_plus(spring, num0, den0)))
    rest = PassiveCompensator(num=(tuple(num0),), den=(tuple(den0),))
    poles = loop_eigenvalues(plant, comp)
    direct = loop_eigenvalues(stiffened, rest)
    assert poles.size == plant.nstates + len(den0) - 1
    # eigenvalues of two 6-7 state loops of norm ~2 built differently: Bauer-Fike after
    # balancing (eps ||A|| kappa, kappa < 1.4) is ~4e-16 of the largest; 1e-9 is far
    assert_same_spectrum(poles, direct, rtol=1e-9)
    assert np.min(np.abs(poles)) > 1e-3           # no spurious mode at s = 0 (rounding: 1e-15)


def test_spring_loop_sensitivity_is_one_over_one_plus_pk_and_its_norms_agree():
    plant = mass_spring_chain(2, [0.05, 0.1], n_inputs=2, stiffness=[1.0, 0.7])
    comp = PassiveCompensator.symmetric(*_spring_plus(0.6, (0.5, 0.3), (1.0, 0.8)), 2)
    S = sensitivity_statespace(plant, comp)
    w = np.array([1e-4, 0.3, 1.0, 4.0])
    P = frequency_response_matrices(plant, w)
    K = comp.frequency_response(w)
    expected = np.linalg.inv(np.eye(2) + P * K[:, None, :])
    # frequency_response_matrices errs by at most EIGVEC_COND_MAX eps = 2.2e-10 of the scale
    # (its diagonalised path, else LU) for S and for P, and the inverse multiplies P's by
    # cond(I + P K) < 3 here: 1e-9 covers the sum
    assert 4 * EIGVEC_COND_MAX * np.finfo(float).eps < 1e-9
    assert_allclose(frequency_response_matrices(S, w), expected, rtol=1e-9, atol=1e-12)
    # the static limit S(0) = (I + Q(0) K_s)^-1, Q(0) = -C A^-2 B the static compliance
    A, B, C = plant.A, plant.B, plant.C
    Q0 = -C @ np.linalg.solve(A, np.linalg.solve(A, B))
    # two solves with cond(A) ~ 6 and S(0) by its own path (as above): far inside 1e-9
    assert_allclose(frequency_response_matrices(S, [0.0])[0],
                    np.linalg.inv(np.eye(2) + 0.6 * Q0), rtol=1e-9)
    value, _ = hinf_norm(S)
    check, _ = hinf_norm_hamiltonian(S)
    # each within its documented accuracy of the norm: HINF_RTOL, 2 HAMILTONIAN_RTOL
    assert value == pytest.approx(check, rel=HINF_RTOL)


def test_a_spring_on_a_plant_with_dc_gain_keeps_its_integrator():
    """P(0) != 0: K/s is genuine integral action; the loop has the extra state."""
    plant = control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]])          # 1 / (s + 1)
    comp = PassiveCompensator(num=((0.5, 2.0),), den=((1.0, 0.0),))  # 0.5 + 2/s
    poles = loop_eigenvalues(plant, comp)
    # 1 + (0.5 s + 2) / (s (s + 1)) = 0  <=>  s^2 + 1.5 s + 2 = 0; a simple pair of a
    # 2-state loop of norm ~2 by eig against np.roots' companion eig: a few eps each
    assert_allclose(np.sort_complex(poles), np.sort_complex(np.roots([1.0, 1.5, 2.0])),
                    rtol=1e-12)


def _unstable_chain(wall: float, damping: float = 0.05) -> control.StateSpace:
    """Two masses, force and velocity on mass 1; wall spring ``wall`` < 0.5 diverges."""
    return mass_spring_chain(2, damping, stiffness=[wall, 1.0])


def test_static_springs_is_the_closed_form_crossing():
    """Stiffness [[k1 + 1, -1], [-1, 1]] with a spring K on mass 1: det = k1 + K, so the
    static crossing is K = -k1 (a wall spring k1 < 0 diverges)."""
    plants = [_unstable_chain(-0.3), _unstable_chain(-0.5), _unstable_chain(0.2)]
    crossings = static_springs(plants)
    # -1 / lambda for the eigenvalue of a 1 x 1 compliance from two solves with cond(A) < 25:
    # a few eps; +-0.01 around 0.5 below moves the real pole by far more than rounding
    assert_allclose(crossings, [0.3, 0.5], rtol=1e-10)
    below = PassiveCompensator(num=((0.2, 0.49),), den=((1.0, 0.0),))
    above = PassiveCompensator(num=((0.2, 0.51),), den=((1.0, 0.0),))
    assert np.max(loop_eigenvalues(plants[1], below).real) > 0
    assert np.max(loop_eigenvalues(plants[1], above).real) < 0


def _spring_family():
    return [_unstable_chain(k) for k in (-0.4, -0.2, 0.1, 0.3)]


def test_a_diverging_family_needs_springs_and_gets_a_certified_design():
    plants = _spring_family()
    with pytest.raises(NoStabilizingCompensatorError):
        initial_compensator(plants, order=1)
    for order in (1, 2):
        design = synthesize(plants, order=order, springs=True)
        assert design.converged
        assert all(c.passed for c in design.certificates)
        assert max(design.spectral_abscissae) < 0
        assert design.index < design.gamma_history[0] or design.iterations == 1
        (spring,) = design.compensator.springs
        assert spring > 0.4                      # past the largest static crossing
        assert design.compensator.order == order


def test_max_spring_bounds_the_design_and_too_small_a_bound_fails():
    plants = _spring_family()
    bounded = synthesize(plants, order=1, springs=True, max_spring=0.8)
    assert bounded.compensator.springs[0] <= 0.8
    free = synthesize(plants, order=1, springs=True)
    # a bound can only raise the optimum: this holds when both loops reach it (each stops at
    # GAMMA_RTOL progress), up to the indices' HINF_RTOL; 1e-6 is a hundred of those
    assert bounded.index >= free.index * (1 - 1e-6)
    with pytest.raises(NoStabilizingCompensatorError, match="spring"):
        synthesize(plants, order=1, springs=True, max_spring=0.35)


def test_spring_arguments_are_checked():
    plants = _spring_family()[2:]
    with pytest.raises(InvalidInputError, match="max_spring"):
        synthesize(plants, order=1, max_spring=1.0)
    with pytest.raises(InvalidInputError, match="springs"):
        synthesize(plants, order=1, springs="yes")
    with pytest.raises(InvalidInputError, match="max_spring"):
        synthesize(plants, order=1, springs=True, max_spring=-1.0)
    spring = PassiveCompensator(num=((0.5, 1.0),), den=((1.0, 0.0),))
    with pytest.raises(InvalidInputError, match="spring to ground"):
        synthesize(plants, order=1, initial=spring)
    with pytest.raises(InvalidInputError, match="max_spring"):
        synthesize(plants, order=1, initial=spring, springs=True, max_spring=0.5)
