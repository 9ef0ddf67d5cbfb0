"""Positive-realness certificates for scalar compensator channels Y(s).

A proper real rational Y(s) is positive real (PR) when it is analytic in
Re s > 0 and Re Y(s) >= 0 there; for the loop u = -K y of synth/ this is what
makes the network passive (it can only absorb energy). Two independent tests
are combined, and a channel passes only when both say so:

1. the positive-real (Kalman-Yakubovich-Popov) lemma: for a minimal realisation
   Y = D + C (sI - A)^-1 B, Y is PR iff some P = P^T > 0 satisfies
   [[A^T P + P A, P B - C^T], [B^T P - C, -(D + D^T)]] <= 0 (an LMI, solved with
   cvxpy/Clarabel, then re-checked with numpy eigenvalues);
2. without any LMI solver: Y is PR iff the scattering function
   S = (1 - Y)/(1 + Y) is stable with ||S||_inf <= 1 (exact norm by slycot
   ab13dd), the Cayley-transform characterisation.

Both tests are exact for lossless poles (simple poles of Y on the imaginary
axis with positive residue, e.g. a spring k/s): S stays stable (S = -1 at the
pole) and the PR lemma holds with a (non-strict) P > 0; an axis pole with a
negative residue or a double axis pole makes S unstable or |S| > 1.

Springs, Y = K/s + Y0 (den[-1] == 0 exactly). The lemma needs no stable A: it
asks for a minimal realisation and P > 0 only. For Y = K/s, A = 0, B = 1, C = K,
D = 0: the LMI reads [[0, P - K], [P - K, 0]] <= 0, i.e. P B = C^T, so P = K,
which is > 0 iff K > 0, with KYP margin 0 (lossless, hence the non-strict
test: ``_solve_kyp`` maximises a margin t and t* = 0 is accepted). For K/s + Y0
with Y0 PR, P = diag(K, P0) in the coordinates (x_spring, x_0) is a solution,
with P0 that of Y0; the lemma is exact for it. What changes with the eigenvalue
0 of A: (i) ``scalar_realization`` keeps the pole (it cancels only a common
root of num and den, e.g. K = 0); (ii) ``_lmi_realization`` skips the Gramian
balancing (A is not clearly stable, ``MARGINAL_RTOL``) and keeps the diagonally
balanced form; (iii) a pole of order >= 2 at s = 0 admits no P at all (a Jordan
block on the axis makes x^T P x grow) and is decided from the coefficients, not
sent to the solver (nor is a right-half-plane pole); (iv) the grid point w = 0
is infinite and left out of min_real_part (Re Y(j w) = Re Y0(j w) for w > 0),
and a failing Y names a negative residue or a multiple pole at s = 0 in its
reason.

Normalisation: PR-ness is invariant under Y(s) -> c Y(s / w0) for c, w0 > 0,
so every test runs on Y_n(s) = c Y(w0 s), with w0 the geometric mean of the
nonzero pole and zero magnitudes and c = 1 / |Y(j w_c)| at the frequency w_c
where the phase of Y is closest to +-90 degrees beyond the right half-plane
(the critical frequency), and again with c = 1 / median |Y(jw)| (the one
whose realisation carries the KYP matrix P, being the better scaled). At
w_c, |Y_n| = 1 and ||S|| <= 1 + pr_rtol reads cos(phase Y) >= -pr_rtol: the
tolerance is a scale-free bound on how far the phase may exceed 90 degrees.
"""

from __future__ import annotations

import functools
import logging
import math
import warnings
from dataclasses import dataclass, field

import control
import cvxpy as cp
import numpy as np
import scipy.optimize

from synth.compensator import (PR_RTOL, PassiveCompensator, normalize_coefficients,
                               scalar_realization)
from synth.exceptions import InvalidInputError
from synth.serialization import finite_or_none, number_or
from synth.certify.norms import STABILITY_BOUNDARY, hinf_norm
from synth.validation import check_nonnegative

__all__ = ["Certificate", "certify_positive_real", "certify_compensator", "FEAS_TOL", "METHODS"]

logger = logging.getLogger(__name__)

#: The tests a verdict can rest on (Certificate.method): "kyp+scattering", the PR-lemma LMI
#: (its P re-checked by numpy, or its absence decided exactly from the coefficients) and the
#: scattering test, which must agree; "scattering", the scattering test alone, where the LMI
#: was skipped (``lmi=False``) or solved only to "optimal_inaccurate".
METHODS = ("kyp+scattering", "scattering")

#: The numpy re-check of the KYP matrix accepts lambda_max(M(P)) up to
#: FEAS_TOL times the size of its terms (||P|| (||A|| + ||B||) + ||C|| + |D|):
#: Clarabel's default feasibility tolerance is 1e-8, so 1e-7 absorbs its residual.
FEAS_TOL = 1e-7

#: P must have lambda_min(P) > P_RTOL ||P|| to count as positive definite.
P_RTOL = 1e-10

#: Eigenvalues of A with real part above -MARGINAL_RTOL ||A|| count as on the axis for
#: the choice of LMI coordinates (no Gramian balancing): an exact pole at s = 0 comes
#: back from eigvals with a rounding error of order 1e-16 ||A||.
MARGINAL_RTOL = 1e-12

#: cvxpy statuses that are an answer of the LMI (anything else, e.g. a
#: Clarabel numerical failure, triggers a retry with another normalisation).
LMI_VERDICT_STATUSES = ("optimal", "optimal_inaccurate", "infeasible", "infeasible_inaccurate",
                        "not solved (D < 0)")

#: The critical-frequency gain may differ from the median-|Y| gain by at most
#: this factor: beyond it the LMI and norm data would be badly scaled, and it
#: only happens where Y(j w) -> 0 or infinity (axis zeros and poles).
GAIN_RANGE = 1e3

#: Dense frequency grid for the critical frequency and the min Re Y diagnostic:
#: normalised frequencies 1e-4 .. 1e4 (w0 sits in the middle), 250 per decade,
#: widened to GRID_ROOT_MARGIN beyond the smallest and largest nonzero pole or
#: zero magnitude when those lie outside (see ``_grid_span``).
GRID_DECADES = 4.0
GRID_POINTS = 2001
GRID_POINTS_PER_DECADE = (GRID_POINTS - 1) / (2.0 * GRID_DECADES)

#: Decades beyond the outermost nonzero pole/zero magnitude that the grid covers.
#: Why: w0 is a geometric mean, so poles and zeros spread over more than
#: 2 GRID_DECADES put some outside 1e-4 .. 1e4; with a spring K/s the phase of Y
#: is most critical near the lowest pole or zero of the rest of Y (below it,
#: cos(phase Y) ~ Re Y(0+) w / K shrinks with w), which could then be missed.
GRID_ROOT_MARGIN = 2.0


@dataclass(frozen=True, eq=False)
class Certificate:
    """Verdict and evidence of positive-realness for one scalar Y(s).

    Attributes
    ----------
    passed : bool
        True only if the tests of ``method`` find Y positive real: the KYP/LMI certificate
        (re-checked by numpy) and the scattering test both, or the scattering test alone.
    reason : str
        "" if passed, else why not (names the frequency in rad/s where
        Re Y(jw) < 0 when there is one).
    P : ndarray or None
        KYP matrix for ``realization`` (the normalised Y_n), None if the LMI
        was not solved (``lmi=False`` or no states).
    kyp_margin : float
        lambda_min of -[[A^T P + P A, P B - C^T], [B^T P - C, -2 D]] at P,
        computed by numpy (>= -FEAS_TOL * scale accepted; 0 for lossless or
        strictly proper Y is the best possible). ``nan`` if no P.
    p_margin : float
        lambda_min(P) (numpy); ``inf`` for a static Y, ``nan`` if no P.
    scattering_norm : float
        max over the gain normalisations c of ||(1 - c Y(w0 s))/(1 + c Y(w0 s))||_inf
        (exact, ab13dd; ``inf`` if unstable); <= 1 iff Y is PR.
    min_real_part : float
        min over a dense grid (and a local refinement) of Re Y(jw), original units; the
        grid has w > 0 only where Y(j0) is infinite (a spring K/s adds nothing to Re Y).
    method : {"kyp+scattering", "scattering"}
        Which tests decided ``passed`` (``METHODS``): both, or the scattering test alone.
    solver_status : str
        cvxpy status of the LMI, "skipped", "not needed (no states)", "not solved (D < 0)",
        "not solved (pole of order k at s = 0)" (k >= 2) or "not solved (pole in the open
        right half-plane)" (no KYP matrix exists in either case).
    realization : tuple of ndarray
        (A, B, C, D) of Y_n(s) = gain_scale * Y(frequency_scale * s), minimal and balanced.
    gain_scale, frequency_scale : float
        c (1/units of Y) and w0 (rad/s) of the normalisation.
    lmi_margin : float
        Optimal t of the margin-maximising LMI (> 0: strictly feasible); ``nan`` if not solved.
    """

    passed: bool
    reason: str
    P: np.ndarray | None
    kyp_margin: float
    p_margin: float
    scattering_norm: float
    min_real_part: float
    method: str
    solver_status: str
    realization: tuple = field(default=())
    gain_scale: float = 1.0
    frequency_scale: float = 1.0
    lmi_margin: float = float("nan")

    def to_json_dict(self) -> dict:
        """Strict-JSON form (arrays as nested lists). A non-finite number is null: for
        ``scattering_norm`` an infinite norm (unstable scattering function), for the
        margins and ``min_real_part`` a value that is not defined or was not computed."""
        num = finite_or_none
        return {
            "passed": bool(self.passed), "reason": self.reason,
            "P": None if self.P is None else np.asarray(self.P).tolist(),
            "kyp_margin": num(self.kyp_margin), "p_margin": num(self.p_margin),
            "scattering_norm": num(self.scattering_norm), "min_real_part": num(self.min_real_part),
            "method": self.method, "solver_status": self.solver_status,
            "realization": [np.asarray(X).tolist() for X in self.realization],
            "gain_scale": self.gain_scale, "frequency_scale": self.frequency_scale,
            "lmi_margin": num(self.lmi_margin),
        }

    @classmethod
    def from_json_dict(cls, d: dict) -> "Certificate":
        """Inverse of ``to_json_dict``."""
        keys = {"passed", "reason", "P", "kyp_margin", "p_margin", "scattering_norm", "min_real_part",
                "method", "solver_status", "realization", "gain_scale", "frequency_scale",
                "lmi_margin"}
        if not isinstance(d, dict) or set(d) != keys:
            found = sorted(d) if isinstance(d, dict) else type(d).__name__
            raise InvalidInputError(f"d: expected a dict with keys {sorted(keys)}, found {found}")
        n = len(d["realization"][0]) if d["realization"] else 0
        shapes = ((n, n), (n, 1), (1, n), (1, 1))
        real = tuple(np.asarray(X, dtype=float).reshape(shp) for X, shp in zip(d["realization"], shapes))
        return cls(passed=bool(d["passed"]), reason=str(d["reason"]),
                   P=None if d["P"] is None else np.asarray(d["P"], dtype=float),
                   kyp_margin=number_or(d["kyp_margin"], math.nan),
                   p_margin=number_or(d["p_margin"], math.nan),
                   scattering_norm=number_or(d["scattering_norm"], math.inf),
                   min_real_part=number_or(d["min_real_part"], math.nan),
                   method=str(d["method"]), solver_status=str(d["solver_status"]),
                   realization=real,
                   gain_scale=float(d["gain_scale"]), frequency_scale=float(d["frequency_scale"]),
                   lmi_margin=number_or(d["lmi_margin"], math.nan))


def _strip(c: tuple[float, ...]) -> np.ndarray:
    a = np.asarray(c, dtype=float)
    nz = np.flatnonzero(a)
    return a[nz[0]:] if nz.size else a[-1:]


def _frequency_scale(num, den) -> float:
    """Geometric mean of the nonzero pole and zero magnitudes (rad/s); 1 if none."""
    roots = np.concatenate([np.roots(_strip(num)), np.roots(_strip(den))])
    mags = np.abs(roots)
    mags = mags[mags > 0]
    return float(np.exp(np.mean(np.log(mags)))) if mags.size else 1.0


def _scale_frequency(coeffs: tuple[float, ...], w0: float) -> np.ndarray:
    """Coefficients of p(w0 s) from those of p(s) (descending powers)."""
    a = np.asarray(coeffs, dtype=float)
    return a * w0 ** np.arange(a.size - 1, -1, -1)


def _evaluate(num, den, x) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.polyval(num, 1j * x) / np.polyval(den, 1j * x)


def _refine_min(f, x: np.ndarray, k: int) -> tuple[float, float]:
    """Local minimum of f on log-frequency around grid point k (x > 0 only)."""
    if x[k] <= 0 or not 0 < k < x.size - 1:
        return float(x[k]), float(f(x[k]))
    lo = x[k - 1] if x[k - 1] > 0 else x[k] ** 2 / x[k + 1]
    res = scipy.optimize.minimize_scalar(lambda u: f(np.exp(u)), bounds=(np.log(lo), np.log(x[k + 1])),
                                         method="bounded", options={"xatol": 1e-12})
    if res.fun < f(x[k]):
        return float(np.exp(res.x)), float(res.fun)
    return float(x[k]), float(f(x[k]))


def _scattering_norm(A, B, C, D) -> tuple[float, float, bool]:
    """||(1 - Y)/(1 + Y)||_inf for Y = (A, B, C, D): (value, peak frequency, stable)."""
    d = float(D[0, 0])
    if 1.0 + d <= 0.0:
        return np.inf, np.inf, False
    # S = -1 + 2 (1 + Y)^-1 and (1 + Y)^-1 = (A - B C/(1+d), B/(1+d), -C/(1+d), 1/(1+d)).
    AS = A - B @ C / (1.0 + d)
    if AS.shape[0] and np.max(np.linalg.eigvals(AS).real) >= STABILITY_BOUNDARY:
        return np.inf, np.nan, False
    value, peak = hinf_norm(control.ss(AS, B / (1.0 + d), -2.0 * C / (1.0 + d),
                                       np.array([[(1.0 - d) / (1.0 + d)]])))
    return value, peak, True


#: How many PR-lemma LMI solutions `_solve_kyp` keeps (the latest used), per process.
KYP_MEMO_SIZE = 1024


def _solve_kyp(A, B, C, D) -> tuple[str, np.ndarray | None, float]:
    """Margin-maximising PR-lemma LMI (`_kyp_lmi`); returns (status, P, t), P a fresh copy.

    A realisation solved before in this process is not solved again (the last
    KYP_MEMO_SIZE are kept, by their exact bytes): cvxpy and Clarabel are deterministic, so
    a repeat gives the same numbers. The synthesis certifies each start and each result,
    and a warm start is mostly a result already certified (in the main job 227 of 393
    solves were repeats).
    """
    status, P, t = _kyp_memo(*((X.shape, X.tobytes()) for X in
                               (np.asarray(X, dtype=float) for X in (A, B, C, D))))
    return status, None if P is None else P.copy(), t


@functools.lru_cache(maxsize=KYP_MEMO_SIZE)
def _kyp_memo(*matrices) -> tuple[str, np.ndarray | None, float]:
    """`_kyp_lmi` of the (shape, bytes) of A, B, C, D (hashable, exact)."""
    return _kyp_lmi(*(np.frombuffer(data).reshape(shape) for shape, data in matrices))


def _kyp_lmi(A, B, C, D) -> tuple[str, np.ndarray | None, float]:
    """Margin-maximising PR-lemma LMI; returns (status, P, t).

    Notes
    -----
    The lemma's LMI is homogeneous in P, so P is normalised by trace(P) = n
    and C is multiplied by a free s >= 0 (P / s is then the KYP matrix of Y):
        maximise t  s.t.  [[A^T P + P A, P B - s C^T], [., -2 s D]] + t W <= 0,
                          P >= t I,  trace P = n,
    with W = I when D > 0 and W = diag(I, 0) when D = 0 (the strictly proper
    case: the lower-right block is then 0 and forces P B = s C^T, which is the
    KYP condition for D = 0). For D > 0 the problem is always feasible and
    bounded (t <= 1); Y is strictly PR iff t > 0, and t = 0 for PR functions
    on the boundary (lossless poles, Re Y touching 0). For D = 0 the equality
    P B = s C^T can make it infeasible, which proves Y is not PR; D < 0 is
    not PR either and is not sent to the solver.
    """
    n = A.shape[0]
    d = float(D[0, 0])
    P = cp.Variable((n, n), symmetric=True)
    s = cp.Variable(nonneg=True)
    t = cp.Variable()
    M = cp.bmat([[A.T @ P + P @ A, P @ B - s * C.T], [B.T @ P - s * C, -2.0 * s * D]])
    W = np.eye(n + 1)
    if d <= 0.0:
        W[n, n] = 0.0
    constraints = [0.5 * (M + M.T) + t * W << 0, P >> t * np.eye(n), cp.trace(P) == n]
    problem = cp.Problem(cp.Maximize(t), constraints)
    if d < 0.0:  # -2 s D > 0 forces s = 0, then P B = 0 with P > 0 is impossible
        return "not solved (D < 0)", None, np.nan
    try:
        with warnings.catch_warnings():
            # cvxpy's generic "may be inaccurate" warning: the status is handled below.
            warnings.simplefilter("ignore", UserWarning)
            problem.solve(solver=cp.CLARABEL)
    except cp.error.SolverError as exc:
        logger.info("PR-lemma LMI: Clarabel failed (%s)", exc)
        return "solver_error", None, np.nan
    status = problem.status
    if status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or P.value is None or s.value is None:
        return status, None, np.nan
    sv = float(s.value)
    if sv <= 0.0:
        return status, None, float(t.value)
    Pv = P.value / sv
    return status, 0.5 * (Pv + Pv.T), float(t.value)


def _lmi_realization(A, B, C, D):
    """Gramian-balanced realisation (slycot ab09ad, no truncation) when Y is stable.

    Why: Y whose poles and zeros span many decades give companion-form LMIs
    that Clarabel cannot solve even after diagonal balancing; in balanced
    coordinates both Gramians equal diag(Hankel singular values) and the KYP
    matrix is close to a multiple of I. Y with poles on or right of the axis
    keep the diagonally balanced realisation (no Gramians exist).
    """
    n = A.shape[0]
    # A spring K/s puts an exact eigenvalue 0 in A, which eigvals may return as -1e-17:
    # only clearly stable A get Gramians (near the axis they are unbounded); the others
    # keep the diagonally balanced companion form, which is always valid.
    if n == 0 or np.max(np.linalg.eigvals(A).real) >= -MARGINAL_RTOL * np.linalg.norm(A, 2):
        return A, B, C, D
    bal = control.balred(control.ss(A, B, C, D), n, method="truncate")
    if bal.nstates != n:
        return A, B, C, D
    return np.asarray(bal.A), np.asarray(bal.B), np.asarray(bal.C), np.asarray(bal.D)


def _kyp_check(A, B, C, D, P, feas_tol: float) -> tuple[float, float, bool]:
    """numpy re-check of a KYP matrix: (kyp_margin, p_margin, accepted)."""
    M = np.block([[A.T @ P + P @ A, P @ B - C.T], [B.T @ P - C, -2.0 * D]])
    kyp_margin = float(np.min(np.linalg.eigvalsh(-0.5 * (M + M.T))))
    p_margin = float(np.min(np.linalg.eigvalsh(P)))
    size = np.linalg.norm(P, 2) * (np.linalg.norm(A, 2) + np.linalg.norm(B, 2)) + np.linalg.norm(C, 2) + abs(D[0, 0])
    ok = p_margin > P_RTOL * np.linalg.norm(P, 2) and kyp_margin >= -feas_tol * size
    return kyp_margin, p_margin, ok


def certify_positive_real(num, den, *, feas_tol: float = FEAS_TOL,
                          pr_rtol: float = PR_RTOL, lmi: bool = True) -> Certificate:
    """Certify that Y(s) = num(s)/den(s) is positive real.

    Parameters
    ----------
    num, den : sequence of float
        Coefficients in descending powers of s (leading zeros of num allowed).
    feas_tol : float
        Relative residual accepted in the numpy re-check of the KYP matrix
        (see ``FEAS_TOL``).
    pr_rtol : float
        Tight-case tolerance of the scattering test (see ``synth.compensator.PR_RTOL``).
    lmi : bool
        Also solve the PR-lemma LMI (default). With ``lmi=False`` only the
        solver-free scattering test decides, ``P`` is None and
        ``solver_status`` is "skipped" (used for large randomised test runs).

    Returns
    -------
    Certificate

    Raises
    ------
    InvalidInputError
        Empty, non-finite, improper, zero leading den coefficient (including a
        zero constant denominator), or a negative/non-finite tolerance.

    Notes
    -----
    Steps: (a) normalise Y_n(s) = c Y(w0 s) (module docstring) and realise it
    minimally (``scalar_realization``); (b) PR-lemma LMI with a maximised
    margin, P re-checked by numpy; "optimal_inaccurate" gives a warning and the
    scattering test decides; (c) scattering test, stability of S and
    ||S||_inf <= 1 + pr_rtol for each gain normalisation. When (b) and (c)
    disagree, ``passed`` is False and ``reason`` says so.

    References
    ----------
    B. D. O. Anderson and S. Vongpanitlerd, Network Analysis and Synthesis
    (1973), sec. 5.2 (positive real lemma) and sec. 2.8 (scattering matrix).
    """
    num, den = normalize_coefficients(num, den, name="Y")
    feas_tol = check_nonnegative(feas_tol, "feas_tol")
    pr_rtol = check_nonnegative(pr_rtol, "pr_rtol")
    g = _grid_facts(num, den)
    realizations = [scalar_realization(c * g.num_w, g.den_w) for c in g.gains]
    if g.exact_critical_gain is not None and g.cos_critical < -pr_rtol:  # scattering only (_grid_facts)
        realizations.append(scalar_realization(g.exact_critical_gain * g.num_w, g.den_w))
    at_zero = _pole_at_zero(num, den)
    scat, scat_ok, scat_reason = _scattering_verdict(realizations, g, pr_rtol, at_zero)

    # (b) PR-lemma LMI on the median-gain normalisation (the better scaled one).
    A, B, C, D = _lmi_realization(*realizations[0])
    gain = g.gains[0]
    P, kyp_margin, p_margin, lmi_margin = None, np.nan, np.nan, np.nan
    if not lmi:
        status, lmi_ok = "skipped", None
    elif A.shape[0] == 0:
        status = "not needed (no states)"
        kyp_margin, p_margin = 2.0 * float(D[0, 0]), np.inf
        lmi_ok = float(D[0, 0]) >= 0.0
    elif at_zero[0] >= 2:
        # P > 0 with A^T P + P A <= 0 makes x^T P x non-increasing along x' = A x, so A
        # can have no Jordan block on the axis; a minimal realisation of a pole of order
        # >= 2 at s = 0 has one, so no KYP matrix exists. Decided exactly from the
        # coefficients (like D < 0) instead of by the solver: for a small K2/s^2 beside
        # a large Y0 Clarabel returned t* = -1.8e-6 and a P that the FEAS_TOL re-check
        # accepted.
        status, lmi_ok = f"not solved (pole of order {at_zero[0]} at s = 0)", False
    elif np.max(np.linalg.eigvals(A).real) > MARGINAL_RTOL * np.linalg.norm(A, 2):
        # Same argument: P > 0 and A^T P + P A <= 0 make A Lyapunov stable, so a minimal
        # realisation with a right-half-plane pole has no KYP matrix. Not left to the
        # solver: K/s - 0.0055/(s - 0.0032) + (a biquad of gain ~50) got t* = -3e-9 and
        # a P (lambda_min 1e-8) that the FEAS_TOL re-check accepted.
        status, lmi_ok = "not solved (pole in the open right half-plane)", False
    else:
        status, P, lmi_margin = _solve_kyp(A, B, C, D)
        # A numerical failure (not a verdict) is retried once per other gain:
        # the critical-frequency one and, when D > 0, the one giving D_n = 1.
        retries = list(g.gains[1:]) + ([gain / float(D[0, 0])] if D[0, 0] > 0 else [])
        while status not in LMI_VERDICT_STATUSES and retries:
            gain = retries.pop(0)
            A, B, C, D = _lmi_realization(*scalar_realization(gain * g.num_w, g.den_w))
            logger.info("PR-lemma LMI: retrying with gain %.6g after status %s", gain, status)
            status, P, lmi_margin = _solve_kyp(A, B, C, D)
        if P is None:
            lmi_ok = False
        else:
            kyp_margin, p_margin, lmi_ok = _kyp_check(A, B, C, D, P, feas_tol)
            # t* < 0 is the solver's own claim that no P (trace n) satisfies the LMI; beyond
            # feas_tol it is an infeasibility verdict, trusted like status "infeasible". The
            # re-check of P / s alone is relative to ||P|| ||A|| + ||C|| and accepted, for
            # 40/s + (0.0029 s - 0.0068)/(s + 0.0094) (cos(phase Y) down to -8e-5), a P at
            # t* = -1.1e-6. PR functions on the boundary give |t*| ~ 1e-8 (Clarabel's accuracy).
            lmi_ok = lmi_ok and not lmi_margin < -feas_tol
        if status == cp.OPTIMAL_INACCURATE:
            # an internal event, not news: the certificate records the status and the
            # scattering test decides
            logger.debug("PR-lemma LMI solved only to status %r; the verdict rests on the "
                         "scattering test (KYP re-check %s)", status,
                         "passed" if lmi_ok else "failed")
            lmi_ok = None

    if lmi_ok is None or lmi_ok == scat_ok:
        passed, reason = scat_ok, scat_reason
    else:
        passed = False
        reason = ("the PR-lemma LMI and the scattering test disagree: "
                  + (f"scattering passed (norm {scat:.9g}) but the KYP matrix failed the check "
                     f"(kyp_margin {kyp_margin:.3g}, p_margin {p_margin:.3g}, status {status})" if scat_ok
                     else f"the LMI passed but {scat_reason}"))
    if not passed and g.re_min < 0 and "Re Y" not in reason:
        reason += f"; Re Y(j w) = {g.re_min:.6g} < 0 at w = {g.w_re:.6g} rad/s"
    return Certificate(passed=bool(passed), reason=reason, P=P, kyp_margin=float(kyp_margin),
                       p_margin=float(p_margin), scattering_norm=float(scat),
                       min_real_part=float(g.re_min),
                       method=METHODS[0] if lmi_ok is not None else METHODS[1],
                       solver_status=str(status),
                       realization=(A, B, C, D), gain_scale=float(gain),
                       frequency_scale=g.w0, lmi_margin=float(lmi_margin))


@dataclass(frozen=True)
class _GridFacts:
    """Normalisation and dense-grid diagnostics of one Y (internal)."""

    w0: float            # frequency scale (rad/s)
    num_w: np.ndarray    # coefficients of Y(w0 s), divided by a common factor
    den_w: np.ndarray
    gains: tuple         # c values: median-|Y| first, then the critical-frequency one
    re_min: float        # min Re Y(jw), original units (Y(w0 s) at x equals Y at w = w0 x)
    w_re: float          # where (rad/s; inf for w -> inf)
    y_inf: float         # Y(j inf) = D
    exact_critical_gain: float | None = None  # 1/|Y(j w_c)| when GAIN_RANGE clipped it, else None
    cos_critical: float = 1.0  # cos(phase Y(j w_c)), the grid's (refined) minimum

    def re_y(self, x: float) -> float:
        """Re Y(j w0 x) (x: normalised frequency)."""
        return _re_y(self.num_w, self.den_w, x)


def _re_y(num_w, den_w, x: float) -> float:
    return float(np.real(_evaluate(num_w, den_w, np.atleast_1d(x)))[0])


def _grid_facts(num, den) -> _GridFacts:
    w0 = _frequency_scale(num, den)
    num_w, den_w = _scale_frequency(num, w0), _scale_frequency(den, w0)
    top = max(np.max(np.abs(num_w)), np.max(np.abs(den_w)))
    num_w, den_w = num_w / top, den_w / top
    lo, hi = _grid_span(num, den, w0)
    x = np.concatenate([[0.0], np.logspace(lo, hi, int(round((hi - lo) * GRID_POINTS_PER_DECADE)) + 1)])
    Yx = _evaluate(num_w, den_w, x)
    finite = np.isfinite(Yx)
    mag = np.abs(Yx)

    def re_y(xx):
        return _re_y(num_w, den_w, xx)

    def cos_phase(xx):
        y = _evaluate(num_w, den_w, np.atleast_1d(xx))[0]
        # At an exact zero or pole of Y on the axis (the refinement can land on one)
        # the phase is undefined: 0, the touching value, instead of a 0/0 RuntimeWarning.
        return float(y.real / abs(y)) if np.isfinite(y) and y != 0 else 0.0

    x_re, re_min = _refine_min(re_y, x, int(np.argmin(np.where(finite, Yx.real, np.inf))))
    y_inf = float(num_w[0] / den_w[0])
    if y_inf < re_min:
        x_re, re_min = np.inf, y_inf
    usable = finite & (mag > 0)
    exact_gain, cos_c = None, 1.0
    if not np.any(usable):  # Y = 0: lossless, trivially PR (S = 1)
        gains = (1.0,)
    else:
        cosphi = np.where(usable, Yx.real / np.where(usable, mag, 1.0), np.inf)
        x_c, cos_c = _refine_min(cos_phase, x, int(np.argmin(cosphi)))
        y_c = abs(_evaluate(num_w, den_w, np.array([x_c]))[0])
        c_med = 1.0 / float(np.median(mag[usable]))
        # Near a zero or pole of Y on the axis |Y(j w_c)| is not a usable
        # scale: keep the critical gain within GAIN_RANGE of the median one.
        c_exact = 1.0 / y_c if np.isfinite(y_c) and y_c > 0 else c_med
        c_crit = float(np.clip(c_exact, c_med / GAIN_RANGE, c_med * GAIN_RANGE))
        gains = (c_med, c_crit) if c_crit != c_med else (c_med,)
        # The clipped gain keeps the LMI data well scaled, but at |c Y(j w_c)| = r != 1
        # the scattering test only sees ||S|| - 1 ~ -2 r cos(phase)/(1 + r^2), i.e. it
        # would accept cos(phase Y) down to -pr_rtol (1 + r^2)/(2 r) ~ -pr_rtol GAIN_RANGE/2.
        # That happens away from axis poles too: with a spring K/s, |Y| is large where
        # the phase is critical (K/s + Y0 with Re Y0(0) < 0 was certified PR at a
        # cos(phase) of -4e-4). The scattering test then also runs at the exact gain
        # (certify_positive_real, only if cos(phase Y(j w_c)) < -pr_rtol: near an axis
        # zero or pole of a PR Y that gain is unbounded and its S numerically unstable).
        if c_crit != c_exact:
            exact_gain = float(c_exact)
    return _GridFacts(w0=w0, num_w=num_w, den_w=den_w, gains=gains, re_min=re_min,
                      w_re=x_re * w0, y_inf=y_inf, exact_critical_gain=exact_gain, cos_critical=cos_c)


def _grid_span(num, den, w0: float) -> tuple[float, float]:
    """log10 of the normalised grid's ends: +-GRID_DECADES, widened to GRID_ROOT_MARGIN
    decades beyond the nonzero pole and zero magnitudes (divided by w0)."""
    mags = np.abs(np.concatenate([np.roots(_strip(num)), np.roots(_strip(den))])) / w0
    mags = mags[mags > 0]
    if not mags.size:
        return -GRID_DECADES, GRID_DECADES
    return (min(-GRID_DECADES, float(np.floor(np.log10(mags.min()))) - GRID_ROOT_MARGIN),
            max(GRID_DECADES, float(np.ceil(np.log10(mags.max()))) + GRID_ROOT_MARGIN))


def _scattering_verdict(realizations, g: _GridFacts, pr_rtol: float,
                        at_zero: tuple[int, float] = (0, math.nan)) -> tuple[float, bool, str]:
    """(c): S_c = (1 - c Y)/(1 + c Y) stable with ||S_c|| <= 1 + pr_rtol for every c.

    ``at_zero`` is ``_pole_at_zero(num, den)``: a failing Y with a double pole or a
    negative residue at s = 0 gets that named first in the reason."""
    scat, ok, reason = 0.0, True, ""
    for A, B, C, D in realizations:
        value, peak, stable = _scattering_norm(A, B, C, D)
        scat = max(scat, value)
        if not ok:
            continue
        if not stable:
            ok = False
            reason = (f"Re Y(j inf) = {g.y_inf:.6g} < 0" if float(D[0, 0]) <= -1.0 else
                      "(1 - Y)/(1 + Y) is unstable (a right-half-plane zero of 1 + cY, or an "
                      "imaginary-axis pole of Y with negative residue or multiplicity > 1)")
        elif value > 1.0 + pr_rtol:
            ok = False
            # Name the most negative Re Y found; if the grid missed the dip,
            # the scattering peak (where Re Y < 0 as well) instead.
            if g.re_min < 0:
                w, r = g.w_re, g.re_min
            else:
                w, r = peak * g.w0, g.re_y(peak) if np.isfinite(peak) else g.y_inf
            reason = f"Re Y(j w) = {r:.6g} < 0 at w = {w:.6g} rad/s (scattering norm {value:.9g} > 1 + pr_rtol)"
    A = realizations[0][0]
    poles = np.linalg.eigvals(A) * g.w0 if A.shape[0] else np.zeros(0)
    # The exact poles at s = 0 (den[-1] == 0, a spring K/s) come out of eigvals as
    # +-1e-17 or so: leave the `order` smallest ones out of the right-half-plane test.
    order, residue = at_zero
    poles = poles[np.argsort(np.abs(poles))][min(order, poles.size):]
    rhp = poles[poles.real > 0]
    if not ok and rhp.size:  # the most basic reason first
        reason = f"Y has a pole at s = {rhp[0]:.6g} in the open right half-plane"
    elif not ok and order >= 2:
        reason = (f"Y has a {'double' if order == 2 else f'{order}-fold'} pole at s = 0 (a pole on "
                  f"the imaginary axis must be simple); {reason}")
    elif not ok and order == 1 and residue < 0:
        reason = (f"Y has a pole at s = 0 with negative residue {residue:.6g} (a spring K/s needs "
                  f"K >= 0); {reason}")
    return scat, ok, reason


def _pole_at_zero(num, den) -> tuple[int, float]:
    """(order, residue) of the pole of Y = num/den at s = 0, from the exact trailing zeros
    of the coefficients (order 0 and residue nan if none; residue nan if order > 1)."""
    num, den = np.asarray(num, dtype=float), np.asarray(den, dtype=float)
    if not np.any(num):
        return 0, math.nan
    zeros_num = num.size - np.flatnonzero(num)[-1] - 1
    zeros_den = den.size - np.flatnonzero(den)[-1] - 1
    order = int(zeros_den - zeros_num)
    if order != 1:
        return max(order, 0), math.nan
    # Y = s^-1 n1(s)/d1(s) with n1(0) = num[-1 - zeros_num], d1(0) = den[-1 - zeros_den]
    return 1, float(num[-1 - zeros_num] / den[-1 - zeros_den])


def certify_compensator(comp: PassiveCompensator, *, feas_tol: float = FEAS_TOL,
                        pr_rtol: float = PR_RTOL, lmi: bool = True) -> tuple[Certificate, ...]:
    """One ``certify_positive_real`` certificate per channel (identical channels solved once).

    ``lmi=False`` skips the PR-lemma LMI (the solver-free scattering test decides alone):
    the synthesis loop screens its candidates so, and certifies the returned design fully.
    """
    if not isinstance(comp, PassiveCompensator):
        raise InvalidInputError(f"comp: expected a PassiveCompensator, found {type(comp).__name__}")
    cache: dict = {}
    for n, d in zip(comp.num, comp.den):
        if (n, d) not in cache:
            cache[(n, d)] = certify_positive_real(n, d, feas_tol=feas_tol, pr_rtol=pr_rtol,
                                                  lmi=lmi)
    return tuple(cache[(n, d)] for n, d in zip(comp.num, comp.den))
