"""Sensitivity functions of a plant family under a diagonal compensator, and H-infinity norms.

Conventions (shared by synth/): every plant is an m x m continuous-time
``control.StateSpace``; the loop is ``u = -K(s) y`` with K = diag(Y_1..Y_m) a
``PassiveCompensator``; the sensitivity of plant i is S_i = (I + P_i K)^-1,
the map from an output disturbance d to y = d + P_i u.

Two ways to get ||S_i||_inf are provided on purpose: a vectorised frequency
sweep (fast, a lower bound, for use inside an optimisation loop) and exact
state-space norms (slycot ``ab13dd`` via ``control.linfnorm``, and an
independent Hamiltonian level-set iteration) for verification.

An unstable closed loop has an infinite H-infinity sensitivity norm: both
``sensitivity_norms`` methods report ``inf`` (peak frequency ``nan``) for a
plant whose closed-loop spectral abscissa is not below ``STABILITY_BOUNDARY`` (0).
"""

from __future__ import annotations

import logging

import control
import numpy as np
import slycot

from synth.compensator import PassiveCompensator, balance_realization
from synth.exceptions import InvalidInputError
from synth.validation import (check_frequencies, check_integer, check_plants, check_positive,
                              check_statespace)

__all__ = [
    "HAMILTONIAN_RTOL",
    "HINF_RTOL",
    "FrequencyResponse",
    "ab13dd_norm",
    "loop_eigenvalues",
    "frequency_response_matrices",
    "hinf_norm",
    "hinf_norm_condition",
    "hinf_norm_hamiltonian",
    "hinf_norm_reporting",
    "loop_matrices",
    "spring_absorption",
    "sensitivity_norms",
    "sensitivity_gains",
    "sensitivity_matrices",
    "sensitivity_response",
    "sensitivity_statespace",
    "spectral_abscissa",
    "STABILITY_BOUNDARY",
]

logger = logging.getLogger(__name__)

#: Tolerance passed to slycot ab13dd (relative accuracy of the norm); well
#: below the 1e-6 agreement the synthesis loop relies on.
LINFNORM_TOL = 1e-10

#: hinf_norm accepts ab13dd's value if the Hamiltonian at (1 + this) times it
#: has no imaginary eigenvalues: looser than LINFNORM_TOL so that a correct
#: answer is never sent to the fallback, tight enough for the 1e-6 agreement.
HINF_CHECK_RTOL = 1e-8

#: Default accuracy of hinf_norm_hamiltonian: it stops when (1 + 2 this) times its lower
#: bound is an upper bound, so the norm lies in [value, value (1 + 2 this)].
HAMILTONIAN_RTOL = 1e-9

#: Relative accuracy of hinf_norm at its defaults (its Notes): the true norm lies in
#: [value (1 - rounding), value (1 + HINF_RTOL)].
HINF_RTOL = (1.0 + HINF_CHECK_RTOL) * (1.0 + 2.0 * HAMILTONIAN_RTOL) - 1.0

#: A Hamiltonian eigenvalue counts as imaginary if |Re| <= this times
#: max(1, ||H||_1): rounding in the eigensolver is ~1e-16 ||H||, and eigenvalues
#: of a nearly-touching level set split as sqrt(perturbation), so 1e-8 (the
#: square root of machine precision) is the natural detection threshold.
IMAG_AXIS_RTOL = 1e-8

#: If the eigenvector matrix of A is worse conditioned than this, the fast
#: frequency response falls back from diagonalisation (error ~ cond(V) eps,
#: so <= 2e-10 relative here) to batched LU solves (3-100x slower).
EIGVEC_COND_MAX = 1e6

#: Points per decade of the default frequency grid of the "grid" norm method.
GRID_POINTS_PER_DECADE = 200

#: A system is stable iff its spectral abscissa (the largest real part of its poles, 1/s)
#: is below this: the one definition of stability in synth, which every check of the
#: package compares with (minus ``min_decay`` where a decay rate is asked). Exactly 0, no
#: tolerance: synth certifies internal stability, so a pole on the imaginary axis counts as
#: unstable even when the input-output map hides it (a conserved mode), and a tolerance
#: would only let rounding decide such poles. The loops synth builds have none (a spring to
#: ground acts on the integral of y without an integrator state, :func:`loop_matrices`). A
#: decay margin is asked for explicitly (``min_decay``, :data:`synth.certify.design.MIN_DECAY`).
#: (models, which locates critical speeds and may not import synth, has its own definition,
#: models.analysis.STABILITY_TOL, which lets such a pole pass; on spectra without one they
#: agree.)
STABILITY_BOUNDARY = 0.0


def _check_comp(comp, n_channels: int, name: str) -> None:
    """``comp`` is a PassiveCompensator with one channel per input of the plant(s) ``name``."""
    if not isinstance(comp, PassiveCompensator):
        raise InvalidInputError(f"comp: expected a PassiveCompensator, found {type(comp).__name__}")
    if comp.n_channels != n_channels:
        raise InvalidInputError(f"{name} is {n_channels}x{n_channels} but comp has "
                                f"{comp.n_channels} channels; expected them to match")


def _check_pair(plant, comp) -> None:
    check_statespace(plant, "plant")
    _check_comp(comp, plant.ninputs, "plant")


def _check_plants(plants, comp) -> list[control.StateSpace]:
    plants, m = check_plants(plants)
    _check_comp(comp, m, "plants[0]")
    return plants


class FrequencyResponse:
    """G(j omega) of one realisation, diagonalised once and evaluated on any grid.

    Parameters
    ----------
    A, B, C, D : array_like
        A realisation (n x n, n x q, p x n, p x q), balanced here.

    Notes
    -----
    A is diagonalised once, A = V diag(lambda) V^-1, so that
    G(jw) = C V diag(1 / (jw - lambda)) V^-1 B + D costs one small matrix
    product per frequency. If V is ill conditioned (near-defective A) a batched
    LU solve of (jw I - A) X = B is used instead.
    """

    def __init__(self, A, B, C, D):
        self.A, self.B, self.C = balance_realization(A, B, C)
        self.D = np.asarray(D, dtype=float)
        self.modal = None
        if self.A.shape[0]:
            lam, V = np.linalg.eig(self.A)
            if np.linalg.cond(V) < EIGVEC_COND_MAX:
                self.modal = (lam, self.C @ V, np.linalg.solve(V, self.B))

    def __call__(self, omega: np.ndarray) -> np.ndarray:
        """G(j omega), complex, shape (len(omega), p, q); omega (rad/s) already validated."""
        w = np.asarray(omega, dtype=float)
        n = self.A.shape[0]
        if n == 0:
            return np.broadcast_to(self.D.astype(complex), (w.size,) + self.D.shape).copy()
        if self.modal is not None:
            lam, CV, VinvB = self.modal
            resolvent = 1.0 / (1j * w[:, None] - lam[None, :])  # (k, n)
            return np.einsum("pn,kn,nq->kpq", CV, resolvent, VinvB) + self.D
        M = 1j * w[:, None, None] * np.eye(n) - self.A
        X = np.linalg.solve(M, np.broadcast_to(self.B, (w.size,) + self.B.shape))
        return self.C @ X + self.D


def frequency_response_matrices(plant, omega) -> np.ndarray:
    """P(j omega) at many frequencies at once (see :class:`FrequencyResponse`).

    Parameters
    ----------
    plant : control.StateSpace
        p x q, continuous time.
    omega : array_like, shape (k,)
        Angular frequencies (rad/s).

    Returns
    -------
    ndarray, complex, shape (k, p, q)
    """
    check_statespace(plant, "plant", square=False)
    w = check_frequencies(omega)
    return FrequencyResponse(plant.A, plant.B, plant.C, plant.D)(w)


def sensitivity_statespace(plant, comp) -> control.StateSpace:
    """State-space model of S = (I + P K)^-1 (output disturbance d -> y).

    Parameters
    ----------
    plant : control.StateSpace
        m x m.
    comp : PassiveCompensator
        m channels.

    Returns
    -------
    control.StateSpace
        States [x_P; x_K] (not reduced, so its eigenvalues are all the
        closed-loop poles, hidden modes included), balanced; with springs on a plant
        whose DC gain vanishes, the realisation of :func:`loop_matrices` (no integrator
        for the springs, no spurious conserved mode).
    """
    _check_pair(plant, comp)
    matrices = (np.asarray(X, dtype=float) for X in (plant.A, plant.B, plant.C, plant.D))
    A, B, C, D = loop_matrices(*matrices, comp)
    A, B, C = balance_realization(A, B, C)
    return control.ss(A, B, C, D)


def sensitivity_matrices(Ap, Bp, Cp, Dp, Ak, Bk, Ck, Dk):
    """(A, B, C, D) of S = (I + P K)^-1 from realisations of P and K (numpy, unbalanced).

    The compensator's matrices may carry leading batch dimensions (a stack of compensators
    of one state size, e.g. the initial search's candidates): the results then carry them
    too, each slice the same numbers, bit for bit, as the 2-D call with that slice (numpy's
    matmul runs the same BLAS call per slice).

    Notes
    -----
    With u = -(C_K x_K + D_K y), x_K' = A_K x_K + B_K y and
    y = C_P x_P + D_P u + d, eliminating y gives E = (I + D_P D_K)^-1 and
    y = E (C_P x_P - D_P C_K x_K + d).

    Raises
    ------
    InvalidInputError
        I + D_P D_K is singular (the loop is ill-posed).
    """
    batch = np.broadcast_shapes(Ak.shape[:-2], Bk.shape[:-2], Ck.shape[:-2], Dk.shape[:-2])
    m, n, k = Dp.shape[0], Ap.shape[0], Ak.shape[-1]
    if Dp.any() or np.iscomplexobj(Dp) or np.iscomplexobj(Dk):
        F = np.eye(m) + Dp @ Dk
        if np.any(np.linalg.cond(F) > 1.0 / np.finfo(float).eps):
            raise InvalidInputError("plant and comp: I + D_P D_K is singular, the loop is "
                                    "ill-posed (D_P D_K has an eigenvalue -1: "
                                    f"{np.linalg.eigvals(Dp @ Dk).tolist()})")
        E = np.linalg.inv(F)
    else:       # a real strictly proper plant: F = I and its inverse are exact
        E = np.eye(m)
    # y = Cy x + E d, with x = [x_P; x_K]; the blocks are written into preallocated arrays
    # of the stacked blocks' dtype (the same arithmetic as stacking them, which cost more
    # than it: this runs for every candidate of the loop)
    Cy = np.empty(batch + (m, n + k), dtype=np.result_type(Cp, Dp, Ck))
    Cy[..., :n], Cy[..., n:] = Cp, -Dp @ Ck
    Cy = E @ Cy
    # u = -Ck x_K - Dk y
    Cu = np.zeros(batch + (m, n + k), dtype=Ck.dtype)
    Cu[..., n:] = -Ck
    Cu = Cu - Dk @ Cy
    Du = -Dk @ E
    BCu, BCy = Bp @ Cu, Bk @ Cy
    A = np.zeros(batch + (n + k, n + k), dtype=np.result_type(Ap, Ak, BCu, BCy))
    A[..., :n, :n], A[..., n:, n:] = Ap, Ak
    A[..., :n, :] += BCu
    A[..., n:, :] += BCy
    BDu, BE = Bp @ Du, Bk @ E
    B = np.empty(batch + (n + k, m), dtype=np.result_type(BDu, BE))
    B[..., :n, :], B[..., n:, :] = BDu, BE
    return A, B, Cy, E


#: A spring K_j / s of channel j is absorbed into the plant's states (no integrator, see
#: :func:`loop_matrices`) when the plant's DC gain column P(0) e_j vanishes to this accuracy,
#: relative to the size of its terms (||C|| ||A^-1 B e_j|| + ||D e_j||). For a velocity
#: output P(0) = 0 exactly; forming D - C A^-1 B leaves rounding of order 1e-16 cond(A),
#: so 1e-9 separates "zero" from any DC gain a physical plant has.
DC_GAIN_RTOL = 1e-9


def spring_absorption(Ap, Bp, Cp, Dp) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """What :func:`loop_matrices` needs to absorb springs into a plant, computed once.

    Returns
    -------
    (zero_dc, CAinv, AB) or None
        ``zero_dc`` (m,) bool: channels whose DC gain column P(0) e_j vanishes
        (DC_GAIN_RTOL), where a spring needs no integrator; C A^-1 and A B. None when A
        is singular or empty (P(0) does not exist, or there are no states).
    """
    if Ap.shape[0] == 0:
        return None
    try:
        AinvB = np.linalg.solve(Ap, Bp)
        CAinv = np.linalg.solve(Ap.T, Cp.T).T
    except np.linalg.LinAlgError:
        return None
    dc = Dp - Cp @ AinvB
    scale = np.linalg.norm(Cp, 2) * np.linalg.norm(AinvB, axis=0) + np.linalg.norm(Dp, axis=0)
    return np.linalg.norm(dc, axis=0) <= DC_GAIN_RTOL * scale, CAinv, Ap @ Bp


def loop_matrices(Ap, Bp, Cp, Dp, comp: PassiveCompensator, absorption=None):
    """(A, B, C, D) of S = (I + P K)^-1 for a compensator that may carry springs to ground.

    Without springs (:attr:`PassiveCompensator.springs` all 0) this is
    :func:`sensitivity_matrices` of the compensator's realisation, states [x_P; x_K].
    ``absorption``: :func:`spring_absorption` of the plant if already computed.

    Notes
    -----
    With springs, K = K_s / s + K_0(s), K_s = diag(K_j). Realising K_s / s by an integrator
    of y would add a conserved quantity when P(0) K_s = 0 (a velocity output, the case of a
    rack spring): the integrator state and the displacement C A^-1 x differ by a constant of
    the motion, an exact eigenvalue 0 that is not a mode of the mechanism (the spring is a
    stiffness on the displacement). It is removed exactly. For P(0) K_s = 0,
    P(s) - P(0) = s C A^-1 (sI - A)^-1 B, so P K_s / s = C A^-1 (sI - A)^-1 B K_s, and
    P K_0 = D K_0 + C A^-1 (sI - A)^-1 A B K_0 (A^-1 and (sI - A)^-1 commute). Hence the loop
    gain L = P K has the realisation, states w (n_P) and x_0 (those of K_0 = (A0, B0, C0, D0)),

        w' = A w + (B K_s + A B D0) e + A B C0 x_0,   x_0' = A0 x_0 + B0 e,
        L e = C A^-1 w + D C0 x_0 + D D0 e,

    without any integrator, and S = (I + L)^-1 follows by closing e = d - L e. Its
    characteristic polynomial is det(sI - A) det(sI - A0) det(I + P K) / det(I + D D0), and
    det(I + P K) = det(I + K P) = det(I + K_s Q + K_0 P) with Q = C A^-1 (sI - A)^-1 B the
    displacement output: the poles are exactly those of the mechanism with the springs
    modelled as stiffnesses on the displacement, u = -K_s Q u_total - K_0 y. Springs on
    channels whose DC gain is not zero (:func:`spring_absorption`) are genuine integral
    action and keep their integrator in K_0.
    """
    springs = np.asarray(comp.springs)
    if not np.any(springs):
        return sensitivity_matrices(Ap, Bp, Cp, Dp, *comp.realization())
    if absorption is None:
        absorption = spring_absorption(Ap, Bp, Cp, Dp)
    absorbed = (springs != 0) & (absorption[0] if absorption is not None else False)
    if not np.any(absorbed):
        return sensitivity_matrices(Ap, Bp, Cp, Dp, *comp.realization())
    _, CAinv, AB = absorption
    K0 = comp.remainder()
    if not np.array_equal(absorbed, springs != 0):
        K0 = PassiveCompensator(
            num=tuple(K0.num[j] if absorbed[j] else comp.num[j] for j in range(comp.n_channels)),
            den=tuple(K0.den[j] if absorbed[j] else comp.den[j] for j in range(comp.n_channels)))
    A0, B0, C0, D0 = K0.realization()
    n, k, m = Ap.shape[0], A0.shape[0], Dp.shape[0]
    AL = np.zeros((n + k, n + k))
    AL[:n, :n], AL[:n, n:], AL[n:, n:] = Ap, AB @ C0, A0
    BL = np.vstack([Bp * np.where(absorbed, springs, 0.0)[None, :] + AB @ D0, B0])
    CL = np.hstack([CAinv, Dp @ C0])
    DL = Dp @ D0
    if not np.any(DL):
        return AL - BL @ CL, BL, -CL, np.eye(m)
    F = np.eye(m) + DL
    if np.linalg.cond(F) > 1.0 / np.finfo(float).eps:
        raise InvalidInputError("plant and comp: I + D_P D_K is singular, the loop is ill-posed")
    E = np.linalg.inv(F)
    return AL - BL @ E @ CL, BL @ E, -E @ CL, E


def loop_eigenvalues(plant, comp) -> np.ndarray:
    """Eigenvalues of the state matrix of the loop u = -K y on this realisation of ``plant``.

    The A of :func:`sensitivity_statespace`, states [x_P; x_K] (springs to ground absorbed
    as stiffnesses, :func:`loop_matrices`): every mode of the realisation, hidden ones
    included, which is what internal stability asks of (:func:`spectral_abscissa`). They are
    a physical system's closed-loop poles only as far as ``plant`` realises that system.

    Returns
    -------
    ndarray, complex, shape (n_P + n_K,)
        [rad/s], in no particular order; n_K counts the states of K without its absorbed
        springs.
    """
    return np.linalg.eigvals(sensitivity_statespace(plant, comp).A)


def spectral_abscissa(plant, comp) -> float:
    """Largest real part of the closed-loop poles (1/s); stable below STABILITY_BOUNDARY.

    A loop without states (static plant and compensator) returns -inf.
    """
    poles = loop_eigenvalues(plant, comp)
    return float(np.max(poles.real)) if poles.size else -np.inf


def sensitivity_response(plants, comp, omega) -> np.ndarray:
    """sigma_max(S_i(j omega)) for every plant and frequency.

    Parameters
    ----------
    plants : sequence of control.StateSpace
        n_plants plants, each m x m.
    comp : PassiveCompensator
        m channels.
    omega : array_like, shape (k,)
        rad/s.

    Returns
    -------
    ndarray, shape (n_plants, k)
        1 / sigma_min(I + P_i(jw) K(jw)); ``inf`` where I + P K is singular.
        Stability is not checked (see ``sensitivity_norms``).
    """
    plants = _check_plants(plants, comp)
    w = check_frequencies(omega)
    Kd = comp.frequency_response(w)  # (k, m) diagonal entries
    return np.stack([sensitivity_gains(frequency_response_matrices(p, w), Kd) for p in plants])


def sensitivity_gains(P: np.ndarray, K: np.ndarray) -> np.ndarray:
    """sigma_max((I + P K)^-1) = 1 / sigma_min(I + P K) per frequency (inf where singular).

    Parameters
    ----------
    P : ndarray, shape (k, m, m)
        P(jw) on a grid.
    K : ndarray, shape (k, m)
        The diagonal entries of K(jw) on the same grid.
    """
    F = np.eye(K.shape[1]) + P * K[:, None, :]  # P @ diag(K): scale columns
    smin = np.linalg.svd(F, compute_uv=False)[..., -1]
    with np.errstate(divide="ignore"):
        return 1.0 / smin


def _default_grid(plants, comp) -> np.ndarray:
    """Log grid two decades beyond every open- and closed-loop pole magnitude."""
    mags = []
    for p in plants:
        mags.append(np.abs(loop_eigenvalues(p, comp)))
        mags.append(np.abs(np.linalg.eigvals(p.A)) if p.nstates else np.zeros(0))
    mags = np.concatenate(mags)
    mags = mags[mags > 0]
    lo, hi = (mags.min() / 100.0, mags.max() * 100.0) if mags.size else (1e-2, 1e2)
    n = int(np.ceil(GRID_POINTS_PER_DECADE * np.log10(hi / lo))) + 1
    return np.concatenate([[0.0], np.logspace(np.log10(lo), np.log10(hi), n)])


def sensitivity_norms(plants, comp, *, method: str = "exact", omega=None) -> tuple[np.ndarray, np.ndarray]:
    """||S_i||_inf and its peak frequency for every plant.

    Parameters
    ----------
    plants : sequence of control.StateSpace
    comp : PassiveCompensator
    method : {"exact", "grid"}
        "exact": slycot ab13dd (``hinf_norm``); "grid": max of
        ``sensitivity_response`` over ``omega`` (a lower bound of the true norm).
    omega : array_like, optional
        Grid for ``method="grid"`` (rad/s); default: 200 points per decade two
        decades beyond all open- and closed-loop pole magnitudes, plus 0.

    Returns
    -------
    norms, peak_freqs : ndarray, shape (n_plants,)
        ``inf`` and ``nan`` for a plant whose closed loop is not stable.
    """
    plants = _check_plants(plants, comp)
    if method not in ("exact", "grid"):
        raise InvalidInputError(f"method: expected 'exact' or 'grid', found {method!r}")
    norms = np.full(len(plants), np.inf)
    peaks = np.full(len(plants), np.nan)
    stable = np.array([spectral_abscissa(p, comp) < STABILITY_BOUNDARY for p in plants])
    if method == "exact":
        for i, p in enumerate(plants):
            if stable[i]:
                norms[i], peaks[i] = hinf_norm(sensitivity_statespace(p, comp))
        return norms, peaks
    w = _default_grid(plants, comp) if omega is None else check_frequencies(omega)
    sig = sensitivity_response(plants, comp, w)
    idx = np.argmax(sig, axis=1)
    norms[stable] = sig[stable, idx[stable]]
    peaks[stable] = w[idx[stable]]
    return norms, peaks


def _is_stable(A: np.ndarray) -> bool:
    return A.shape[0] == 0 or bool(np.max(np.linalg.eigvals(A).real) < STABILITY_BOUNDARY)


def hinf_norm(sys, *, check_rtol: float = HINF_CHECK_RTOL) -> tuple[float, float]:
    """Exact H-infinity norm by slycot ``ab13dd`` (:func:`ab13dd_norm`), cross-checked.

    ``(value, peak)`` of :func:`hinf_norm_reporting`, which also says whether the
    Hamiltonian fall-back decided the value.

    Notes
    -----
    Accuracy: value <= ||G||_inf (1 + rho) and ||G||_inf <= value (1 + check_rtol)
    (1 + 2 HAMILTONIAN_RTOL), i.e. HINF_RTOL at the default ``check_rtol``. The upper side is
    the certificate: ab13dd's value is kept only if the Hamiltonian at (1 + check_rtol) value
    has no imaginary eigenvalue, or if the Hamiltonian iteration's value v2, whose norm lies
    in [v2, v2 (1 + 2 HAMILTONIAN_RTOL)], is below (1 + check_rtol) value; otherwise v2 is
    returned. The lower side: either value is sigma_max(G(j w)) at one frequency computed in
    double, so rho is the rounding of one frequency response (of order n u times the
    condition number of j w I - A at that frequency).
    """
    value, peak, _ = hinf_norm_reporting(sys, check_rtol=check_rtol)
    return value, peak


def hinf_norm_reporting(sys, *, check_rtol: float = HINF_CHECK_RTOL) -> tuple[float, float, bool]:
    """:func:`hinf_norm` and whether ab13dd missed the peak (its value was replaced).

    Parameters
    ----------
    sys : control.StateSpace
        Continuous time, any shape.
    check_rtol : float
        The ab13dd value is accepted only if the Hamiltonian at the level
        (1 + check_rtol) * value has no imaginary eigenvalue (i.e. the value is
        an upper bound to that accuracy); otherwise ``hinf_norm_hamiltonian``
        is run and the larger of the two values is returned (logged at DEBUG:
        the answer is right either way).

    Returns
    -------
    value, peak_frequency : float
        The norm and the frequency (rad/s) where it is attained; ``(inf, nan)``
        if ``sys`` is not stable (H-infinity norm infinite by definition).
    fell_back : bool
        True if the Hamiltonian value replaced ab13dd's.

    Notes
    -----
    The cross-check is not paranoia: on nearly all-pass systems (the
    scattering functions of nearly lossless positive-real Y) ab13dd can
    return |D| and miss a peak above it (seen with slycot 0.6 on a 2-state
    example, tests/synth/certify/test_norms.py).
    """
    check_statespace(sys, "sys", square=False)
    check_positive(check_rtol, "check_rtol")
    A, B, C = balance_realization(sys.A, sys.B, sys.C)
    D = np.asarray(sys.D, dtype=float)
    if not _is_stable(A):
        return np.inf, np.nan, False
    value, peak = ab13dd_norm(A, B, C, D)
    if A.shape[0] == 0 or not np.isfinite(value):  # inf: a pole within rounding of the axis
        return value, peak, False
    sigma_D = np.linalg.svd(D, compute_uv=False)[0] if D.size else 0.0
    level = max(value * (1.0 + check_rtol), sigma_D * (1.0 + check_rtol), np.finfo(float).tiny)
    if _imaginary_axis_crossings(A, B, C, D, level).size == 0:
        return value, peak, False
    v2, p2 = hinf_norm_hamiltonian(control.ss(A, B, C, D))
    if v2 <= value * (1.0 + check_rtol):  # crossings from rounding only (flat peak)
        return value, peak, False
    logger.debug("hinf_norm: ab13dd returned %.12g at %.6g rad/s but the Hamiltonian test finds "
                   "%.12g at %.6g rad/s; returning the larger", value, peak, v2, p2)
    return (v2, p2, True) if v2 > value else (value, peak, False)


def hinf_norm_condition(sys, peak: float) -> float:
    """Relative condition number of ||G||_inf at its peak: how much a normwise relative
    perturbation of the realisation moves the norm.

    Parameters
    ----------
    sys : control.StateSpace
        Continuous time, stable (balanced here, as both exact norm methods balance it).
    peak : float
        The frequency where the norm is attained [rad/s] (inf: as w -> infinity).

    Returns
    -------
    float
        kappa >= 0 such that a perturbation of (A, B, C, D) by (dA, dB, dC, dD) with
        ||dX|| <= eps ||X|| moves the norm by at most kappa eps ||G||_inf, to first order in
        eps (2-norms; ||A|| counts as ||A|| + peak, the norm of j w I - A).

    Notes
    -----
    With R = (j w I - A)^-1 at the peak and u, v the singular vectors of the largest (simple)
    singular value sigma of G(j w), first-order perturbation of a singular value (Stewart &
    Sun 1990, Matrix Perturbation Theory, ch. IV) gives d sigma = Re u^H dG v with
    dG = C R dA R B + C R dB + dC R B + dD; the peak frequency moves too, but sigma is
    stationary there, so that adds nothing to first order. Hence
    kappa = ((||A|| + w) ||u^H C R|| ||R B v|| + ||B|| ||u^H C R|| + ||C|| ||R B v|| + ||D||)
    / sigma. A backward-stable method computes the norm of a realisation within about
    n u of the data (n states, u the unit roundoff), so its value is known to about n u kappa
    relative, and two such methods can be asked to agree to no better
    (:func:`synth.certify.design.verify_design`). A simple pole at distance delta from the
    axis at the peak adds ~1/delta to sigma and ~1/delta^2 to the product of the two
    resolvent gains, so kappa grows like ||A|| / delta; faster where poles coalesce there (a
    near-defective pair: 1/delta^2 and more). On a barely stable loop the norm's last digits
    are rounding, whichever method computes it.
    """
    check_statespace(sys, "sys", square=False)
    A, B, C = balance_realization(sys.A, sys.B, sys.C)
    D = np.asarray(sys.D, dtype=float)
    norm_D = float(np.linalg.norm(D, 2)) if D.size else 0.0
    if A.shape[0] == 0 or not np.isfinite(peak):
        return 1.0 if norm_D > 0 else 0.0     # the norm is sigma_max(D): kappa = ||D|| / sigma
    M = 1j * float(peak) * np.eye(A.shape[0]) - A
    RB = np.linalg.solve(M, B)
    U, S, Vh = np.linalg.svd(C @ RB + D)
    if S[0] == 0:
        return 0.0
    right = np.linalg.norm(RB @ Vh[0].conj())
    left = np.linalg.norm(np.linalg.solve(M.conj().T, C.conj().T @ U[:, 0]))
    norm_A = float(np.linalg.norm(A, 2)) + abs(float(peak))
    return float((norm_A * left * right + np.linalg.norm(B, 2) * left
                  + np.linalg.norm(C, 2) * right + norm_D) / S[0])


def ab13dd_norm(A, B, C, D) -> tuple[float, float]:
    """L-infinity norm and peak frequency (rad/s) of a continuous realisation by slycot ab13dd.

    The same call as ``control.linfnorm`` (equilibrated, tolerance LINFNORM_TOL) on numpy
    arrays, so that the synthesis loop needs no StateSpace objects. No stability check.
    """
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    if n == 0:
        return float(np.linalg.svd(D, compute_uv=False)[0]) if D.size else 0.0, 0.0
    jobd = "Z" if not np.any(D) else "D"
    value, peak = slycot.ab13dd("C", "I", "S", jobd, n, m, p, A, np.eye(n), B, C, D,
                                LINFNORM_TOL)
    return float(value), float(peak)


def _sigma_max(A, B, C, D, omega: np.ndarray) -> np.ndarray:
    n = A.shape[0]
    s = 1j * np.asarray(omega, dtype=float)
    X = np.linalg.solve(s[:, None, None] * np.eye(n) - A, np.broadcast_to(B, (s.size,) + B.shape))
    return np.linalg.svd(C @ X + D, compute_uv=False)[:, 0]


def _imaginary_axis_crossings(A, B, C, D, gamma: float) -> np.ndarray:
    """Frequencies w >= 0 where sigma_max(G(jw)) = gamma (Hamiltonian eigenvalues j w).

    The Hamiltonian of the level gamma > sigma_max(D) (Boyd, Balakrishnan and
    Kabamba 1989, Theorem 1) with R = gamma^2 I - D^T D is
    H = [[A + B R^-1 D^T C, gamma B R^-1 B^T], [-gamma C^T S^-1 C, -(A + B R^-1 D^T C)^T]],
    S = gamma^2 I - D D^T; it has the eigenvalue j w iff gamma is a singular
    value of G(j w).
    """
    p, m = D.shape
    R = gamma**2 * np.eye(m) - D.T @ D
    S = gamma**2 * np.eye(p) - D @ D.T
    F = A + B @ np.linalg.solve(R, D.T @ C)
    H = np.block([[F, gamma * B @ np.linalg.solve(R, B.T)],
                  [-gamma * C.T @ np.linalg.solve(S, C), -F.T]])
    lam = np.linalg.eigvals(H)
    tol = IMAG_AXIS_RTOL * max(1.0, np.linalg.norm(H, 1))
    return np.unique(np.abs(lam[np.abs(lam.real) <= tol].imag))


def hinf_norm_hamiltonian(sys, *, rtol: float = HAMILTONIAN_RTOL,
                          max_iter: int = 100) -> tuple[float, float]:
    """H-infinity norm by Hamiltonian level sets, independent of slycot.

    Parameters
    ----------
    sys : control.StateSpace
        Continuous time, any shape.
    rtol : float
        Relative accuracy of the returned value (the true norm lies in
        [value, value (1 + 2 rtol)]).
    max_iter : int
        Cap on level-set iterations (each one eigen-decomposes a 2n x 2n matrix).

    Returns
    -------
    value, peak_frequency : float
        ``(inf, nan)`` if ``sys`` is not stable.

    Notes
    -----
    The Boyd-Balakrishnan / Bruinsma-Steinbuch iteration: gamma_lb is the
    largest sigma_max(G(jw)) found so far. At gamma = (1 + 2 rtol) gamma_lb the
    Hamiltonian's imaginary eigenvalues j w_k mark where sigma_max crosses gamma;
    if there are none, gamma is an upper bound and we stop; otherwise sigma_max
    at the midpoints of the crossing intervals raises gamma_lb (this converges
    quadratically, where plain bisection on gamma would converge linearly with
    the same certificate).
    """
    check_statespace(sys, "sys", square=False)
    check_positive(rtol, "rtol")
    max_iter = check_integer(max_iter, "max_iter", minimum=1)
    A, B, C = balance_realization(sys.A, sys.B, sys.C)
    D = np.asarray(sys.D, dtype=float)
    if not _is_stable(A):
        return np.inf, np.nan
    sigma_D = np.linalg.svd(D, compute_uv=False)[0] if D.size else 0.0
    if A.shape[0] == 0:
        return float(sigma_D), 0.0
    lam = np.linalg.eigvals(A)
    # Start at 0, at each pole's undamped frequency and on a coarse log grid.
    mags = np.abs(lam)
    pos = mags[mags > 0]
    lo, hi = (pos.min() / 10, pos.max() * 10) if pos.size else (1e-3, 1e3)
    cand = np.concatenate([[0.0], np.abs(lam.imag), mags, np.logspace(np.log10(lo), np.log10(hi), 40)])
    sig = _sigma_max(A, B, C, D, cand)
    k = int(np.argmax(sig))
    lb, peak = float(sig[k]), float(cand[k])
    if sigma_D >= lb:
        lb, peak = float(sigma_D), np.inf
    for _ in range(max_iter):
        gamma = (1.0 + 2.0 * rtol) * lb
        w = _imaginary_axis_crossings(A, B, C, D, gamma)
        if w.size == 0:
            return lb, peak
        # sigma_max < gamma at 0 and at infinity (both <= gamma_lb), so the
        # level set is a union of intervals between consecutive crossings.
        mids = (w[:-1] + w[1:]) / 2 if w.size > 1 else w
        sig = _sigma_max(A, B, C, D, mids)
        k = int(np.argmax(sig))
        if sig[k] <= lb:
            # Crossings only from rounding (gamma is within rtol of the peak).
            return lb, peak
        lb, peak = float(sig[k]), float(mids[k])
    logger.warning("hinf_norm_hamiltonian: %d iterations without convergence; returning the lower "
                   "bound %.12g at %.6g rad/s", max_iter, lb, peak)
    return lb, peak
