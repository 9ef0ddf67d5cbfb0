"""What no controller can beat: bounds on the best achievable sensitivity peak of one plant.

For an m x m plant P with right-half-plane (RHP) poles p_i and RHP transmission zeros z_j,
every stabilising LTI controller K (passive or not) has

    ||(I + P K)^-1||_inf >= sqrt(1 + sigma_max(Q_p^-1/2 Q_zp^H Q_z^-1/2)^2)      (Chen 2000)

with the output directions y_z (y_z^H P(z) = 0) and y_p (y_p = C t, A t = p t), unit length,
[Q_z]_ij = y_zi^H y_zj / (conj(z_i) + z_j), [Q_p]_ij = y_pi^H y_pj / (conj(p_i) + p_j),
[Q_zp]_ij = y_zi^H y_pj / (conj(z_i) - p_j) (Skogestad & Postlethwaite, Multivariable
Feedback Control, 2nd ed., Theorem 6.5; for one zero and one pole it is
sqrt(sin^2 phi + cos^2 phi |z + p|^2 / |z - p|^2), phi the angle between the directions,
and for SISO eq. (6.8), |z + conj(p)| / |z - p|). Complex poles and zeros enter with their
conjugates. Without both an RHP pole and an RHP zero the bound is 1 (the value of S at
infinity for a strictly proper loop). Zeros on the imaginary axis (the two at s = 0 of a
velocity output) are not RHP zeros and do not enter.

An upper estimate of the same infimum comes from H-infinity syntheses (slycot sb10ad on
python-control's augw plant) minimising ||[S; w KS]||_inf, with a small weight w on K S that
makes the problem regular; the exact ||S||_inf of a loop they return is achievable, hence an
upper bound on the infimum. The two bracket the unstructured optimum.

References
----------
J. Chen, "Logarithmic integrals, interpolation bounds, and performance limitations in MIMO
feedback systems", IEEE TAC 45(6) (2000) 1098-1115. S. Skogestad, I. Postlethwaite,
Multivariable Feedback Control, 2nd ed. (Wiley 2005), Section 6.2 and Theorem 6.5.
"""

from __future__ import annotations

from dataclasses import dataclass

import math
import warnings

import control
import numpy as np
import scipy.linalg
import slycot

from synth.compensator import balance_realization
from synth.certify.design import problem_scaling
from synth.exceptions import InvalidInputError, SolverFailedError
from synth.certify.norms import hinf_norm, sensitivity_matrices
from synth.validation import check_positive, check_statespace

__all__ = ["RhpPoint", "rhp_poles", "rhp_zeros", "sensitivity_lower_bound",
           "sensitivity_upper_estimate", "KS_WEIGHTS", "RHP_RTOL"]

#: A pole or zero is in the RHP when Re > RHP_RTOL max(1, |s|) (rad/s): the plants' axis
#: zeros (s = 0 of a velocity output) come out of the generalised eigenvalue problem at
#: about 1e-12 relative, and no physical RHP pole or zero is that close to the axis.
RHP_RTOL = 1e-8

#: Weights on K S (relative to the plant's gain level) of the H-infinity syntheses of the
#: upper estimate, the best loop kept: small enough that the estimate is driven by ||S||,
#: large enough that the synthesis stays regular (on the bridge plants at 69 m/s, 1e-2 gives
#: ||S|| = 1.088 and 1e-1 gives 1.041, both achievable, so both are tried).
KS_WEIGHTS = (1e-1, 1e-2)
#: gamma bisection of sb10ad: start (above any gamma these problems need) and tolerance.
HINF_GAMMA_START = 1e3
HINF_GTOL = 1e-4


@dataclass(frozen=True)
class RhpPoint:
    """An RHP pole or zero (rad/s, complex) and its unit output direction (complex m-vector)."""

    value: complex
    direction: np.ndarray


def _matrices(plant):
    return tuple(np.asarray(X, dtype=float) for X in (plant.A, plant.B, plant.C, plant.D))


def _in_rhp(s: np.ndarray) -> np.ndarray:
    return np.isfinite(s) & (s.real > RHP_RTOL * np.maximum(1.0, np.abs(s)))


def rhp_poles(plant) -> list[RhpPoint]:
    """The RHP poles of ``plant`` with their output directions y_p = C t / ||C t||."""
    check_statespace(plant, "plant")
    A, _, C, _ = _matrices(plant)
    if A.shape[0] == 0:
        return []
    lam, T = np.linalg.eig(A)
    out = []
    for k in np.flatnonzero(_in_rhp(lam)):
        y = C @ T[:, k]
        norm = np.linalg.norm(y)
        if norm == 0.0:        # unobservable at the output: no limitation from this pole
            continue
        out.append(RhpPoint(complex(lam[k]), y / norm))
    return out


def rhp_zeros(plant) -> list[RhpPoint]:
    """The RHP transmission zeros of a square plant and their output directions.

    Zeros: finite generalised eigenvalues of the Rosenbrock pencil
    ([[A, B], [C, D]], [[I, 0], [0, 0]]); the output direction is the output part y_z of its
    left eigenvector [x_z; y_z] ([x_z; y_z]^H [[A - zI, B], [C, D]] = 0, so y_z^H P(z) = 0
    where P(z) exists), unit length (Skogestad & Postlethwaite, Section 4.5).
    """
    check_statespace(plant, "plant")
    A, B, C, D = _matrices(plant)
    n = A.shape[0]
    pencil = np.block([[A, B], [C, D]])
    E = scipy.linalg.block_diag(np.eye(n), np.zeros((D.shape[0], B.shape[1])))
    with np.errstate(divide="ignore", invalid="ignore"):     # the infinite zeros
        zeros, left = scipy.linalg.eig(pencil, E, left=True, right=False)
    out = []
    for k in np.flatnonzero(_in_rhp(zeros)):
        y = left[n:, k]
        out.append(RhpPoint(complex(zeros[k]), y / np.linalg.norm(y)))
    return out


def _gram(a: list[RhpPoint], b: list[RhpPoint], sign: float) -> np.ndarray:
    """[G]_ij = a_i.dir^H b_j.dir / (conj(a_i) + sign b_j)."""
    return np.array([[np.vdot(x.direction, y.direction) / (np.conj(x.value) + sign * y.value)
                      for y in b] for x in a], dtype=complex).reshape(len(a), len(b))


def _inverse_sqrt(Q: np.ndarray) -> np.ndarray:
    w, V = np.linalg.eigh(0.5 * (Q + Q.conj().T))
    if w.min() <= 0.0:
        raise SolverFailedError("sensitivity_lower_bound: a pole or zero Gram matrix is not "
                                "positive definite (repeated RHP poles or zeros with equal "
                                "directions are not covered by the bound)", status="singular")
    return V @ np.diag(w ** -0.5) @ V.conj().T


def sensitivity_lower_bound(plant) -> float:
    """Chen's bound on inf over stabilising K of ||(I + P K)^-1||_inf (module docstring).

    Returns 1.0 when the plant lacks an RHP pole or an RHP zero.

    Raises
    ------
    InvalidInputError
        Not a square continuous-time StateSpace.
    SolverFailedError
        Repeated RHP poles or zeros whose Gram matrix is singular, or an RHP zero at an
        RHP pole.
    """
    poles, zeros = rhp_poles(plant), rhp_zeros(plant)
    if not poles or not zeros:
        return 1.0
    if min(abs(z.value - p.value) for z in zeros for p in poles) <= RHP_RTOL * max(
            abs(x.value) for x in zeros + poles):
        raise SolverFailedError("sensitivity_lower_bound: an RHP zero coincides with an RHP "
                                "pole; the bound (which divides by z - p) does not apply",
                                status="coincident")
    Qz, Qp, Qzp = _gram(zeros, zeros, 1.0), _gram(poles, poles, 1.0), _gram(zeros, poles, -1.0)
    M = _inverse_sqrt(Qp) @ Qzp.conj().T @ _inverse_sqrt(Qz)
    return float(np.sqrt(1.0 + np.linalg.svd(M, compute_uv=False)[0] ** 2))


def sensitivity_upper_estimate(plant, *, ks_weights=KS_WEIGHTS) -> float:
    """The smallest ||(I + P K)^-1||_inf of H-infinity controllers K for [S; w K S].

    For each weight w of ``ks_weights`` (relative to the plant's gain level), slycot's
    sb10ad synthesises K for the generalised plant of control.augw(P, 1, w sigma) by
    gamma bisection (job 1; python-control's mixsyn uses job 3, whose scan from a huge
    initial gamma did not finish in minutes on the bridge plants). The exact ||S||_inf of
    each loop (:func:`synth.certify.norms.hinf_norm`) is achievable, so the smallest is an upper
    bound on the infimum that :func:`sensitivity_lower_bound` bounds from below. The loop is
    u = -K y (augw's convention, that of synth).

    Raises
    ------
    InvalidInputError
        Bad plant or weights.
    SolverFailedError
        No weight gave a stabilising controller (slycot's errors quoted).
    """
    check_statespace(plant, "plant")
    weights = [check_positive(w, "ks_weights") for w in np.atleast_1d(ks_weights)]
    A, B, C, D = _matrices(plant)
    A, B, C = balance_realization(A, B, C)
    P = control.ss(A, B, C, D)
    m = D.shape[0]
    sigma = problem_scaling([P]).sigma
    best, errors = math.inf, []
    for w in weights:
        with warnings.catch_warnings():
            # python-control's own deprecation notice inside augw (connect())
            warnings.simplefilter("ignore", FutureWarning)
            aug = control.augw(P, control.tf(1.0, 1.0), control.tf(w * sigma, 1.0))
        n, inputs, outputs = aug.A.shape[0], aug.B.shape[1], aug.C.shape[0]
        try:
            out = slycot.sb10ad(n, inputs, outputs, m, m, HINF_GAMMA_START, aug.A, aug.B,
                                aug.C, aug.D, job=1, gtol=HINF_GTOL)
        except Exception as error:      # slycot's own error types; quote any of them
            errors.append(f"w = {w:g}: {str(error).strip()}")
            continue
        Ak, Bk, Ck, Dk = out[1:5]
        value, _ = hinf_norm(control.ss(*sensitivity_matrices(A, B, C, D, Ak, Bk, Ck, Dk)))
        best = min(best, value)
    if not np.isfinite(best):
        raise SolverFailedError("sensitivity_upper_estimate: no stabilising H-infinity "
                                f"controller ({'; '.join(errors) or 'unstable loops'})",
                                status="hinfsyn_failed")
    return float(best)
