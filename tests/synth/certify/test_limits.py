"""Bounds on the best achievable sensitivity peak (synth.certify.limits) against closed forms.

SISO with one RHP pole p and one RHP zero z: inf_K ||S||_inf = |z + p| / |z - p| (Skogestad &
Postlethwaite eq. (6.8)); the H-infinity upper estimate must lie just above it. MIMO with one
pole and one zero: sqrt(sin^2 phi + cos^2 phi |z + p|^2 / |z - p|^2), phi the angle between
the output directions (Theorem 6.5 for one pair), with the directions built into the plant.
"""

from __future__ import annotations

import control
import numpy as np
import pytest

from synth.examples import mass_spring_chain
from synth.exceptions import InvalidInputError
from synth.start.initial import initial_compensator
from synth.certify.limits import (rhp_poles, rhp_zeros, sensitivity_lower_bound,
                                  sensitivity_upper_estimate)
from synth.certify.norms import HINF_RTOL, sensitivity_norms


def _siso(z: float, p: float, a: float = 3.0) -> control.StateSpace:
    return control.ss(control.tf([1.0, -z], np.polymul([1.0, -p], [1.0, a])))


@pytest.mark.parametrize("z, p", [(2.0, 0.5), (0.3, 1.2), (5.0, 4.0)])
def test_siso_one_pole_one_zero_is_the_closed_form_and_hinfsyn_comes_close(z, p):
    plant = _siso(z, p)
    lower = sensitivity_lower_bound(plant)
    # p and z by eig and QZ of 2-state realisations: Bauer-Fike eps ||A|| kappa < 1e-15 of
    # them (kappa < 2), moving the bound by that over |z - p| >= 1: a few eps; 1e-10 is far
    assert lower == pytest.approx(abs(z + p) / abs(z - p), rel=1e-10)
    upper = sensitivity_upper_estimate(plant)
    # an achieved norm is >= the infimum (= lower, to the few eps above); hinf_norm gives it
    # to HINF_RTOL. Above: sb10ad's loops with the small KS_WEIGHTS come within 1% here,
    # which is what "close" means for the estimate
    assert lower <= upper * (1 + HINF_RTOL) and upper <= lower * 1.05


def test_complex_pole_pair_with_a_real_zero():
    """|z + conj(p)| / |z - p| for each of a conjugate pair: the SISO product formula."""
    z, p = 1.5, 0.4 + 2.0j
    den = np.real(np.poly([p, np.conj(p), -2.0]))
    plant = control.ss(control.tf([1.0, -z], den))
    expected = np.sqrt(1.0 + np.linalg.svd(_siso_gram(z, [p, np.conj(p)]),
                                           compute_uv=False)[0] ** 2)
    # poles and zero by eig and QZ (Bauer-Fike: eps ||A|| kappa < 3e-15 of |p|), then 2 x 2
    # Gram matrices by eigh and svd (Weyl, a few eps): both sides to ~1e-14; 1e-9 is far
    assert sensitivity_lower_bound(plant) == pytest.approx(expected, rel=1e-9)
    # SISO with several poles: prod_j |z + conj(p_j)| / |z - p_j| (eq. (6.8))
    product = np.prod([abs(z + np.conj(q)) / abs(z - q) for q in (p, np.conj(p))])
    assert sensitivity_lower_bound(plant) == pytest.approx(product, rel=1e-9)


def _siso_gram(z, poles):
    """Q_p^-1/2 Q_zp^H Q_z^-1/2 for scalar directions, written out."""
    poles = np.asarray(poles)
    Qp = 1.0 / (np.conj(poles)[:, None] + poles[None, :])
    Qz = np.array([[1.0 / (2 * z)]])
    Qzp = (1.0 / (z - poles))[None, :]
    w, V = np.linalg.eigh(Qp)
    return V @ np.diag(w ** -0.5) @ V.conj().T @ Qzp.conj().T * np.sqrt(2 * z)


@pytest.mark.parametrize("phi", [0.2, 0.4, 1.0, np.pi / 2])
def test_mimo_one_pole_one_zero_depends_on_the_angle_of_the_directions(phi):
    """P = diag((s - z)/(s + 1)^2, 1/(s + 2)) then an output rotation R(phi) on the pole's
    channel: the zero's output direction is e_1, the pole's R(phi)^T-rotated e_1."""
    z, p = 2.0, 0.5
    zero_part = control.ss(control.tf([1.0, -z], [1.0, 2.0, 1.0]))
    pole_part = control.ss(control.tf([1.0], [1.0, -p]))
    c, s = np.cos(phi), np.sin(phi)
    # y = [zero_part u1 + c pole_part u2 ; s pole_part u2 + u2/(s + 4)]
    A = np.diag([zero_part.A[0, 0], zero_part.A[1, 1], pole_part.A[0, 0], -4.0])
    A[0, 1], A[1, 0] = zero_part.A[0, 1], zero_part.A[1, 0]
    B = np.zeros((4, 2))
    B[:2, 0] = zero_part.B[:, 0]
    B[2, 1] = pole_part.B[0, 0]
    B[3, 1] = 1.0
    C = np.zeros((2, 4))
    C[0, :2] = zero_part.C[0]
    C[0, 2] = c * pole_part.C[0, 0]
    C[1, 2] = s * pole_part.C[0, 0]
    C[1, 3] = 1.0
    plant = control.ss(A, B, C, np.zeros((2, 2)))
    (pole,), (zero,) = rhp_poles(plant), rhp_zeros(plant)
    # simple, separated values of a 4-state A and its Rosenbrock pencil, entries O(1):
    # eig and QZ to a few eps of them
    assert pole.value == pytest.approx(p, rel=1e-12) and zero.value == pytest.approx(z, rel=1e-12)
    P_z = plant.C @ np.linalg.solve(z * np.eye(4) - plant.A, plant.B)
    # the left null vector to the pencil's rounding, a few eps times ||P(z)|| (< 1) and the
    # zero's condition number (~1 here): ~1e-16
    assert np.linalg.norm(zero.direction.conj() @ P_z) <= 1e-10
    cos2 = abs(np.vdot(zero.direction, pole.direction)) ** 2
    ratio2 = ((z + p) / (z - p)) ** 2
    # the same few eps as in the SISO case, and an achieved norm above the infimum up to
    # hinf_norm's HINF_RTOL
    assert sensitivity_lower_bound(plant) == pytest.approx(
        np.sqrt((1 - cos2) + cos2 * ratio2), rel=1e-10)
    assert sensitivity_upper_estimate(plant) * (1 + HINF_RTOL) >= sensitivity_lower_bound(plant)


def test_no_rhp_pole_or_zero_gives_one_and_axis_zeros_do_not_count():
    plant = mass_spring_chain(3, 0.02, n_inputs=2)   # collocated: zeros at s = 0, stable
    assert rhp_zeros(plant) == [] and rhp_poles(plant) == []
    assert sensitivity_lower_bound(plant) == 1.0
    unstable_minimum_phase = control.ss(control.tf([1.0, 2.0], [1.0, -1.0, 4.0]))
    assert sensitivity_lower_bound(unstable_minimum_phase) == 1.0


def test_every_stabilising_passive_design_is_at_or_above_the_lower_bound():
    """On a family with an RHP pole-zero pair, a stabilising passive compensator's norm
    is never below the bound (checked on a SISO plant with a stabilising damper)."""
    plant = control.ss(control.tf([-1.0, 6.0], np.polymul([1.0, -0.2], [1.0, 2.0, 10.0])))
    assert rhp_zeros(plant) and rhp_poles(plant)
    comp = initial_compensator([plant], order=1)
    norm = sensitivity_norms([plant], comp)[0][0]
    # an achieved norm (hinf_norm's, to HINF_RTOL) is never below the infimum
    assert norm * (1 + HINF_RTOL) >= sensitivity_lower_bound(plant)


def test_bad_plants_and_weights_are_typed_errors():
    with pytest.raises(InvalidInputError):
        sensitivity_lower_bound("plant")
    with pytest.raises(InvalidInputError, match="ks_weights"):
        sensitivity_upper_estimate(_siso(2.0, 0.5), ks_weights=(-1.0,))
