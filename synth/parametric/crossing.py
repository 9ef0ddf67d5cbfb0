"""Every parameter at which a matrix polynomial A(p) has an eigenvalue on the imaginary axis.

For A(p) = A_0 + p A_1 + ... + p^d A_d (n x n, real), an eigenvalue of A(p) lies on the
imaginary axis only if

* it is 0: det A(p) = 0, a polynomial eigenvalue problem in p of size n (divergence: a real
  eigenvalue crossing 0), or
* it is one of a pair +-j omega: then lambda_i + lambda_j = 0 for two eigenvalues, i.e. the
  bialternate sum 2 A(p) (.) I (dimension n(n-1)/2, eigenvalues lambda_i + lambda_j, i < j)
  is singular: a polynomial eigenvalue problem of size n(n-1)/2 (flutter).

This is the guardian map of Saydy, Tits & Abed (1990) for the open left half-plane,
nu(A) = det(A) det(2 A (.) I), which vanishes exactly on the matrices with an eigenvalue on
the imaginary axis (or a pair lambda, -lambda: those are rejected below); after Fuller
(1968), who introduced the bialternate sum for this purpose. Both problems are linear in the
coefficients of A, so each is solved by one generalised eigenvalue problem of its companion
linearisation (scipy.linalg.eig), with no sweep over p. Each real root is then refined and
verified on A(p) itself (Newton on Re lambda(p) with the exact derivative
Re(u^H A'(p) v) / (u^H v), run until it stops moving), classified (flutter with its
frequency, or divergence) and given its direction: destabilising if Re lambda increases
through 0 with p, stabilising if it decreases.

What "verified" means. Let s(p) = sum_k |p|^k ||A_k||_F, the size of the terms that make
A(p) (after the balancing of :func:`find_crossings`), and delta(p) = BACKWARD_FACTOR n eps
s(p), a bound on the rounding of A(p)'s evaluation and of its eigendecomposition (both
backward stable). A crossing is listed only if, at its refined parameter p, an eigenvalue
lambda of A(p) has sigma_min(A(p) - j omega I) <= delta(p), with omega = Im lambda (0 for a
divergence): a perturbation of A(p) no larger than its own rounding puts an eigenvalue
exactly at j omega. That test is invariant under the units of time (A -> c A) and of the
parameter (p -> q p), and, through the balancing, nearly so under a change of the states'
units (a diagonal similarity); it depends on the eigenvalue's own scale only through the
rounding: a real root of the bialternate sum that is no crossing (lambda_i = -lambda_j real
and nonzero) has sigma_min of order |lambda_i| / kappa and is rejected as soon as
|lambda_i| exceeds the eigenvalue's error bound e = kappa delta (kappa: its condition
number), however small it is beside ||A(p)||. A near miss by less than e cannot be told
from a touching in double precision and is listed (a tangency): that errs on the safe side,
an extra cut between pieces of the same stability. The true crossing lies within
``uncertainty`` = 2 (|Re lambda| + e) / |d Re lambda / dp| of the listed parameter, to first
order in the rounding (the factor 2 also covers a tangency, where Re lambda is quadratic).

Bridge-agnostic: any family A(p) polynomial in its parameter. A closed loop of plants whose
state matrix is polynomial in the parameter is one (:mod:`synth.parametric.polynomial_family`).

References
----------
L. Saydy, A. L. Tits, E. H. Abed, "Guardian maps and the generalized stability of
parametrized families of matrices and polynomials", Math. Control Signals Systems 3 (1990)
345-371. A. T. Fuller, "Conditions for a matrix to have only characteristic roots with
negative real parts", J. Math. Anal. Appl. 23 (1968) 71-98. W. Govaerts, Numerical Methods
for Bifurcations of Dynamical Equilibria (SIAM 2000), Sec. 2.4 (the bialternate product).
F. Tisseur, K. Meerbergen, "The quadratic eigenvalue problem", SIAM Rev. 43 (2001) 235-286
(companion linearisations).
"""

from __future__ import annotations

import dataclasses
import logging
import time
from collections.abc import Sequence
from dataclasses import dataclass
from math import comb

import numpy as np
import scipy.linalg

from synth.exceptions import InvalidInputError
from synth.certify.norms import STABILITY_BOUNDARY
from synth.validation import check_interval

__all__ = ["Crossing", "CrossingResult", "bialternate_sum", "find_crossings"]

logger = logging.getLogger(__name__)

#: A root t of a linearisation counts as real (a candidate) if |Im t| <= this (1 + |t|):
#: a simple real root comes back with an imaginary part of order eps times its condition
#: number, a double one (a tangency) of order sqrt(eps) times it; 1e-5 keeps both, and a
#: near-real complex root that slips in is rejected by the verification on A(p).
CANDIDATE_IMAG_RTOL = 1e-5
EPS = np.finfo(float).eps
#: The rounding of A(p) and of its eigendecomposition is taken as at most this times
#: n eps s(p) (module docstring): Horner's evaluation errs by at most d eps s(p) entrywise,
#: LAPACK's QR algorithm (geev) and the SVD are backward stable with a backward error of a
#: small multiple of n eps ||A||_F (Golub & Van Loan, Matrix Computations, 4th ed., Secs. 7.5
#: and 8.6), and Newton stopped at the noise floor leaves sigma_min at about twice that (its
#: real part is zero to within the eigenvalue's error). 8 covers these with a margin: on 890
#: crossings of random families (3 to 11 states) sigma_min was at most 0.36 n eps s(p). A
#: candidate that is no crossing has sigma_min of the order of its eigenvalues, far above.
BACKWARD_FACTOR = 8.0
#: Newton stops when its step is below this relative to max(|p|, half-width): p is then at
#: its own rounding.
STEP_RTOL = 4 * EPS
#: ... or when a step fails to reduce |Re lambda| while |Re lambda| is already within the
#: eigenvalue's error bound (the noise floor: further steps are noise). Above that bound a
#: step of a fraction alpha of Newton's must reduce |Re lambda| at least by the factor
#: 1 - alpha / 2 (Armijo's condition with c = 1/2: a full step near a simple root takes
#: |Re lambda| to rounding, near a tangency to a quarter, a short one to 1 - alpha in the
#: linear regime); a step that fails is halved, at most this many times. When none passes,
#: Newton's model does not hold down to 1/64 of its step: |Re lambda| is at a local minimum
#: off 0 (a near miss) or rounding dominates, and Newton stops, left to the verification.
BACKTRACKS = 6
#: A cap that is never reached in practice: from the linearisation's root Newton converges
#: quadratically in a few steps, linearly (halving the distance) at a tangency, from a start
#: within sqrt(eps) of it. Reaching it is a DEBUG event; the verification still decides.
MAX_NEWTON_STEPS = 60
#: Newton may leave the interval by this times its half-width on either side. A candidate lies
#: within CANDIDATE_IMAG_RTOL of the interval, so its root is never far outside: the reach
#: lets Newton converge to a root just beyond an end (which is then not listed) instead of
#: stalling there, and keeps a candidate that wanders (a root of the bialternate sum that is
#: no crossing) from evaluating A(p) far away; one half-width is generous for the former.
NEWTON_REACH = 1.0
#: The rate d Re lambda / dp decides a crossing's direction when it exceeds this times the
#: size of the derivative's terms, sum_k k |p|^(k-1) ||A_k||_F. A tangency (a double root)
#: is located only to ~sqrt(eps) relative, where its rate is of that order, ~1e-8; 1e-6 keeps
#: such rates out. Below it the direction comes from the unstable counts on either side.
RATE_RTOL = 1e-6
#: Two verified crossings are one (two candidates refined to one root: a conjugate pair of
#: roots, the two roots of a tangency, one root found by both problems, or a root of the
#: bialternate sum that Newton took to a crossing of a complex pair) if they have the same
#: kind, frequencies equal to within their eigenvalues' error bounds, and parameters within
#: this times the half-width (far above the rounding of p, below any resolvable pair of
#: crossings), or within the sum of their uncertainties with the same sign of rate (the
#: sign keeps the two ends of a narrow window apart). Two crossings of different eigenvalues
#: that agree in all of this are not told apart, and one cut serves both.
MERGE_RTOL = 1e-7
#: A linearisation is singular (det vanishing for every p: a persistent eigenvalue 0 or pair
#: +-j omega) if a QZ pair (alpha, beta) has both below this times the pencil's norm: QZ is
#: backward stable, so such a pair of a singular pencil comes back at eps times the norm
#: times a modest factor, while a regular pencil has no such pair.
SINGULAR_RTOL = 1e-10


@dataclass(frozen=True)
class Crossing:
    """One parameter at which an eigenvalue of A(p) is on the imaginary axis.

    Attributes
    ----------
    parameter : float
        p (units of the family's parameter, e.g. m/s for a wind speed).
    kind : str
        "flutter" (a complex pair +-j omega) or "divergence" (a real eigenvalue at 0).
    frequency : float
        omega = |Im lambda| (rad/s if A is in 1/s); 0 for a divergence.
    rate : float
        d Re(lambda) / dp at the crossing (1/s per unit of p).
    direction : int
        +1 destabilising (Re lambda increases through 0 as p increases), -1 stabilising,
        0 touching. From the sign of ``rate`` where it is clear (RATE_RTOL), else from the
        number of unstable eigenvalues on either side (a tangency: the same on both).
    residual : float
        sigma_min(A(p) - j omega I) / s(p) at the refined parameter: the relative backward
        error of the crossing (module docstring), at most BACKWARD_FACTOR n eps.
    uncertainty : float
        Bound on |p - p_true| (units of p), first order in the rounding:
        2 (|Re lambda| + e) / |rate|, e the eigenvalue's error bound (module docstring); inf
        if the rate is 0.
    """

    parameter: float
    kind: str
    frequency: float
    rate: float
    direction: int
    residual: float
    uncertainty: float

    def to_json_dict(self) -> dict:
        """Plain-JSON form."""
        return {"parameter": self.parameter, "kind": self.kind, "frequency": self.frequency,
                "rate": self.rate, "direction": self.direction, "residual": self.residual,
                "uncertainty": self.uncertainty}


@dataclass(frozen=True)
class CrossingResult:
    """All crossings of A(p) in an interval, and the stability of the pieces between them.

    Attributes
    ----------
    interval : tuple of float
        (lower, upper) searched.
    crossings : tuple of Crossing
        Sorted by parameter.
    pieces : tuple of (float, float, int)
        The interval cut at the crossings: (start, end, number of eigenvalues with
        Re lambda >= STABILITY_BOUNDARY at its midpoint).
    candidates : int
        Real roots of the two linearisations in the interval.
    rejected : int
        Candidates that were not crossings (pairs lambda, -lambda of the bialternate sum,
        near-real complex roots, or roots whose refinement ends outside the interval).
    time : float
        Wall time (s).
    """

    interval: tuple[float, float]
    crossings: tuple[Crossing, ...]
    pieces: tuple[tuple[float, float, int], ...]
    candidates: int
    rejected: int
    time: float

    @property
    def stable_intervals(self) -> tuple[tuple[float, float], ...]:
        """The maximal runs of pieces on which A(p) is Hurwitz (no eigenvalue with
        Re >= STABILITY_BOUNDARY), adjacent ones (split at a tangency) joined."""
        runs: list[list[float]] = []
        for a, b, count in self.pieces:
            if count:
                continue
            if runs and runs[-1][1] == a:
                runs[-1][1] = b
            else:
                runs.append([a, b])
        return tuple((a, b) for a, b in runs)

    def first_instability(self) -> float | None:
        """The start of the first piece on which A(p) is unstable: the critical parameter
        of a family stable at the lower end, the lower end itself if it is unstable there,
        or None if A(p) is stable on the whole interval."""
        return next((a for a, _, count in self.pieces if count), None)

    def to_json_dict(self) -> dict:
        """Plain-JSON form."""
        return {"interval": list(self.interval),
                "crossings": [c.to_json_dict() for c in self.crossings],
                "pieces": [list(p) for p in self.pieces], "candidates": self.candidates,
                "rejected": self.rejected, "time": self.time}


def bialternate_sum(A: np.ndarray) -> np.ndarray:
    """2 A (.) I: the map X -> A X + X A^T on antisymmetric n x n matrices.

    Its eigenvalues are lambda_i + lambda_j, i < j, over the eigenvalues of A (Govaerts 2000,
    Sec. 2.4). In the basis E_pq = e_p e_q^T - e_q e_p^T (p > q, ordered as
    np.tril_indices(n, -1)) its entries are
    [A E_rs + E_rs A^T]_pq = a_pr d_qs - a_ps d_qr + d_pr a_qs - d_ps a_qr (d: Kronecker).

    Parameters
    ----------
    A : ndarray, shape (n, n)

    Returns
    -------
    ndarray, shape (n(n-1)/2, n(n-1)/2)
    """
    A = np.asarray(A)
    p, q = np.tril_indices(A.shape[0], -1)
    P, Q = p[:, None], q[:, None]
    R, S = p[None, :], q[None, :]
    return (A[P, R] * (Q == S) - A[P, S] * (Q == R) + (P == R) * A[Q, S] - (P == S) * A[Q, R])


def _check(coefficients, interval) -> tuple[list[np.ndarray], float, float]:
    if isinstance(coefficients, np.ndarray) or not isinstance(coefficients, Sequence):
        raise InvalidInputError(f"coefficients: expected a sequence of square matrices "
                                f"A_0, A_1, ..., found {type(coefficients).__name__}")
    mats = []
    for k, A in enumerate(coefficients):
        try:
            A = np.asarray(A, dtype=float)
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(f"coefficients[{k}]: expected a real matrix, found "
                                    f"{type(A).__name__}") from exc
        if A.ndim != 2 or A.shape[0] != A.shape[1] or A.shape[0] == 0:
            raise InvalidInputError(f"coefficients[{k}]: expected a non-empty square matrix, "
                                    f"found shape {A.shape}")
        if mats and A.shape != mats[0].shape:
            raise InvalidInputError(f"coefficients[{k}]: expected shape {mats[0].shape} like "
                                    f"coefficients[0], found {A.shape}")
        if not np.all(np.isfinite(A)):
            raise InvalidInputError(f"coefficients[{k}]: expected finite entries")
        mats.append(A)
    if len(mats) < 2:
        raise InvalidInputError(f"coefficients: expected at least A_0 and A_1, found "
                                f"{len(mats)} matrix(es)")
    lo, hi = check_interval(interval)
    return mats, lo, hi


def _shifted(mats, centre: float, half: float) -> list[np.ndarray]:
    """Coefficients in t of A(centre + half t) (binomial expansion)."""
    d = len(mats) - 1
    return [sum(comb(j, k) * centre ** (j - k) * half ** k * mats[j] for j in range(k, d + 1))
            for k in range(d + 1)]


def _evaluate(mats, p: float) -> np.ndarray:
    out = np.zeros_like(mats[0])
    for A in reversed(mats):
        out = out * p + A
    return out


def _derivative(mats, p: float) -> np.ndarray:
    return _evaluate([k * A for k, A in enumerate(mats)][1:], p) if len(mats) > 1 else 0 * mats[0]


def _real_roots(mats, what: str) -> np.ndarray:
    """Real roots t in [-1, 1] (widened by rounding) of det(sum t^k M_k) = 0, by the first
    companion linearisation (Tisseur & Meerbergen 2001, Sec. 3.4).

    Raises
    ------
    InvalidInputError
        The determinant vanishes for every t: the pencil is singular, seen in the QZ form
        as a pair (alpha, beta) both at rounding level (a regular pencil's zero and
        infinite eigenvalues have only one of them there).
    """
    while len(mats) > 1 and not np.any(mats[-1]):
        mats = mats[:-1]                           # a lower degree than written
    d, N = len(mats) - 1, mats[0].shape[0]
    scale = max(np.linalg.norm(M, 1) for M in mats)
    if d == 0:
        singular = np.linalg.svd(mats[0], compute_uv=False)[-1] <= SINGULAR_RTOL * scale
        alpha = beta = np.zeros(0)
    else:
        Ac = np.zeros((d * N, d * N))
        Bc = np.eye(d * N)
        Ac[:-N, N:] = np.eye((d - 1) * N)
        for k in range(d):
            Ac[-N:, k * N:(k + 1) * N] = -mats[k] / scale
        Bc[-N:, -N:] = mats[d] / scale
        alpha, beta = scipy.linalg.eig(Ac, Bc, right=False, homogeneous_eigvals=True)
        singular = np.any((np.abs(alpha) <= SINGULAR_RTOL * np.linalg.norm(Ac, 1))
                          & (np.abs(beta) <= SINGULAR_RTOL * np.linalg.norm(Bc, 1)))
    if singular:
        keeps = "an eigenvalue at 0" if what == "A(p)" else \
            "a pair of eigenvalues lambda, -lambda (e.g. +-j omega, or a double 0)"
        raise InvalidInputError(f"coefficients: {what} is singular for every parameter (A(p) "
                                f"keeps {keeps} whatever p is), so no crossing is defined")
    finite = np.abs(beta) > np.finfo(float).eps * np.abs(alpha)
    t = alpha[finite] / beta[finite]
    real = np.abs(t.imag) <= CANDIDATE_IMAG_RTOL * (1 + np.abs(t))
    t = t[real].real
    return np.sort(t[np.abs(t) <= 1 + CANDIDATE_IMAG_RTOL])


def _nearest_axis_eigenvalue(A, kind: str, previous=None):
    """(lambda, u, v) of A whose real part is nearest 0 (for a divergence, the one nearest 0
    itself; with ``previous``, the one nearest it): u, v unit left and right eigenvectors."""
    w, vl, vr = scipy.linalg.eig(A, left=True, right=True)
    if previous is not None:
        j = int(np.argmin(np.abs(w - previous)))
    elif kind == "divergence":
        j = int(np.argmin(np.abs(w)))
    else:
        j = int(np.argmin(np.abs(w.real) + (w.imag == 0) * np.abs(w).max()))
    return w[j], vl[:, j], vr[:, j]


def _rate(mats, p, u, v) -> float:
    return float(np.real(u.conj() @ _derivative(mats, p) @ v / (u.conj() @ v)))


def _size(mats, p: float) -> float:
    """s(p) = sum_k |p|^k ||A_k||_F: the size of the terms of A(p), the scale of its rounding."""
    return float(sum(abs(p) ** k * np.linalg.norm(M) for k, M in enumerate(mats)))


def _eigenvalue_error(mats, p: float, u, v) -> float:
    """e = kappa BACKWARD_FACTOR n eps s(p): a bound on the error of the computed eigenvalue
    with unit eigenvectors u, v (kappa = 1 / |u^H v|, Wilkinson's condition number)."""
    kappa = 1.0 / max(abs(u.conj() @ v), np.finfo(float).tiny)
    return kappa * BACKWARD_FACTOR * mats[0].shape[0] * EPS * _size(mats, p)


def _refine(mats, p0: float, kind: str, box: tuple[float, float], step_floor: float):
    """Newton on Re lambda(p) from p0, tracking one eigenvalue, until it stops moving.

    Stops when a step is below ``step_floor``, when a step fails to reduce |Re lambda| at the
    noise floor (|Re lambda| within the eigenvalue's error bound), when no halving of a
    failed step helps (a local minimum of |Re lambda|), or at MAX_NEWTON_STEPS. p stays in
    ``box``. Returns (p, lambda, u, v, rate)."""
    p = p0
    lam, u, v = _nearest_axis_eigenvalue(_evaluate(mats, p), kind)
    for _ in range(MAX_NEWTON_STEPS):
        rate = _rate(mats, p, u, v)
        if rate == 0.0 or not np.isfinite(rate):
            break
        step = lam.real / rate
        at_floor = abs(lam.real) <= _eigenvalue_error(mats, p, u, v)
        moved, alpha = False, 1.0
        for _ in range(BACKTRACKS + 1):
            p_new = min(max(p - alpha * step, box[0]), box[1])
            if p_new == p:
                break
            lam_new, u_new, v_new = _nearest_axis_eigenvalue(_evaluate(mats, p_new), kind, lam)
            if abs(lam_new.real) <= (1 - alpha / 2) * abs(lam.real) or (
                    at_floor and abs(lam_new.real) < abs(lam.real)):
                moved = True
                break
            if at_floor:                     # noise: p is as good as Re lambda can say
                break
            alpha /= 2                       # an overshoot: damp the step
        if not moved:
            break
        p, lam, u, v = p_new, lam_new, u_new, v_new
        if abs(alpha * step) <= step_floor:
            break
    else:
        logger.debug("find_crossings: Newton from p = %.17g reached %d steps at p = %.17g "
                     "(Re lambda = %.3g)", p0, MAX_NEWTON_STEPS, p, lam.real)
    return p, lam, u, v, _rate(mats, p, u, v)


def _verified(mats, p: float, lam, u, v, rate: float):
    """(crossing, its eigenvalue's error bound e) at a refined p, or None if A(p) is not
    within its rounding delta(p) of a matrix with an eigenvalue at j omega (module
    docstring)."""
    A = _evaluate(mats, p)
    n = A.shape[0]
    scale = _size(mats, p)
    error = _eigenvalue_error(mats, p, u, v)
    real = abs(lam.imag) <= error
    omega = 0.0 if real else float(abs(lam.imag))
    sigma = float(scipy.linalg.svdvals(A - 1j * omega * np.eye(n))[-1])
    if not sigma <= BACKWARD_FACTOR * n * EPS * scale:
        return None
    size = sum(k * abs(p) ** (k - 1) * np.linalg.norm(M) for k, M in enumerate(mats) if k)
    direction = int(np.sign(rate)) if abs(rate) > RATE_RTOL * size else 0   # 0: see below
    uncertainty = 2 * (abs(lam.real) + error) / abs(rate) if rate else np.inf
    return Crossing(parameter=float(p), kind="divergence" if real else "flutter",
                    frequency=omega, rate=rate, direction=direction,
                    residual=sigma / scale if scale else 0.0,
                    uncertainty=float(uncertainty)), error


def _count_change(pieces, crossing: Crossing) -> int:
    """sign(count after - count before) across a crossing's parameter (0 at the ends)."""
    before = [count for a, b, count in pieces if b == crossing.parameter]
    after = [count for a, b, count in pieces if a == crossing.parameter]
    return int(np.sign(after[0] - before[0])) if before and after else 0


def _count_unstable(mats, p: float) -> int:
    return int(np.sum(np.linalg.eigvals(_evaluate(mats, p)).real >= STABILITY_BOUNDARY))


def find_crossings(coefficients: Sequence[np.ndarray], interval: tuple[float, float]
                   ) -> CrossingResult:
    """Every p in the interval at which A(p) = sum_k p^k A_k has an eigenvalue on the
    imaginary axis, certified by the guardian map (module docstring), not by a sweep.

    Parameters
    ----------
    coefficients : sequence of ndarray
        A_0, A_1, ..., A_d (each n x n, real, d >= 1).
    interval : (float, float)
        lower < upper, the parameter range searched.

    Returns
    -------
    CrossingResult
        The verified crossings with their kind, frequency and direction, and the stability
        of the pieces between them (eigenvalues of A(p) at each piece's midpoint).

    Raises
    ------
    InvalidInputError
        Malformed coefficients or interval, or a family that keeps an eigenvalue at 0 (or a
        pair on the axis) for every p, for which crossings are not defined.

    Notes
    -----
    With p = c + h t (c, h the interval's centre and half-width) the coefficients are
    rewritten in t in [-1, 1] and balanced by one diagonal similarity (scipy's
    matrix_balance on sum_k |A_k|, which leaves every eigenvalue of every A(p) unchanged),
    so that the linearisations are well scaled. Cost: one generalised eigenproblem of size
    d n and one of size d n (n - 1)/2, plus small n x n eigenproblems per candidate.
    """
    start = time.perf_counter()
    mats, lo, hi = _check(coefficients, interval)
    centre, half = (lo + hi) / 2, (hi - lo) / 2
    shifted = _shifted(mats, centre, half)
    _, (scaling, _) = scipy.linalg.matrix_balance(sum(np.abs(M) for M in shifted),
                                                  permute=False, separate=True)
    shifted = [M * scaling[None, :] / scaling[:, None] for M in shifted]
    # refined and verified in the same coordinates (the same eigenvalues for every p)
    balanced = [M * scaling[None, :] / scaling[:, None] for M in mats]
    candidates = [(t, "divergence") for t in _real_roots(shifted, "A(p)")]
    candidates += [(t, "flutter") for t in _real_roots([bialternate_sum(M) for M in shifted],
                                                      "the bialternate sum of A(p)")]
    box = (lo - NEWTON_REACH * half, hi + NEWTON_REACH * half)
    found: list[tuple[Crossing, float]] = []           # with the eigenvalue's error bound
    rejected = 0
    for t, kind in candidates:
        p0 = min(max(centre + half * t, lo), hi)
        p, lam, u, v, rate = _refine(balanced, p0, kind, box,
                                     STEP_RTOL * max(abs(p0), half))
        verified = _verified(balanced, p, lam, u, v, rate)
        if verified is None or not (lo - verified[0].uncertainty <= p
                                    <= hi + verified[0].uncertainty):
            rejected += 1                    # no crossing, or one outside the interval
            continue
        crossing, error = verified
        crossing = dataclasses.replace(crossing, parameter=float(min(max(p, lo), hi)))
        same = [k for k, (c, e) in enumerate(found)
                if c.kind == crossing.kind and abs(c.frequency - crossing.frequency) <= e + error
                and (abs(c.parameter - crossing.parameter) <= MERGE_RTOL * half
                     or (np.sign(c.rate) == np.sign(crossing.rate)
                         and abs(c.parameter - crossing.parameter)
                         <= c.uncertainty + crossing.uncertainty))]
        if not same:
            found.append((crossing, error))
        elif crossing.uncertainty < found[same[0]][0].uncertainty:
            found[same[0]] = (crossing, error)       # one crossing: keep the sharper fix
    found = [c for c, _ in found]
    found.sort(key=lambda c: c.parameter)
    cuts = [lo] + [c.parameter for c in found if lo < c.parameter < hi] + [hi]
    pieces = tuple((a, b, _count_unstable(mats, (a + b) / 2))
                   for a, b in zip(cuts[:-1], cuts[1:]) if b > a)
    # an unclear rate: the direction is the change of the unstable count across the crossing
    found = [c if c.direction else dataclasses.replace(c, direction=_count_change(pieces, c))
             for c in found]
    result = CrossingResult(interval=(lo, hi), crossings=tuple(found), pieces=pieces,
                            candidates=len(candidates), rejected=rejected,
                            time=time.perf_counter() - start)
    logger.debug("find_crossings: %d crossings (%d candidates, %d rejected) in %.3f s",
                 len(found), len(candidates), rejected, result.time)
    return result
