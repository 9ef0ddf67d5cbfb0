"""The verified result of a passive design (:class:`PassiveDesign`) and its verification.

Both design methods (the convex-concave loop, :func:`synth.loop.convex_concave.synthesize`,
and the local SLSQP search, :func:`synth.loop.local_search.local_search`) return this type, built
only through :func:`verify_design`, so a design in hand has always been re-checked:

* every channel of the compensator carries a passed positive-real certificate
  (:func:`synth.certify.positive_real.certify_compensator`);
* every closed loop u = -K(s) y is stable (eigenvalues, spectral abscissa < -min_decay);
* every sensitivity norm ||(I + P_i K)^-1||_inf is computed by two exact methods that
  must agree to what the data support: slycot ``ab13dd`` through
  :func:`synth.certify.norms.hinf_norm` and a Hamiltonian bisection,
  :func:`synth.certify.norms.hinf_norm_hamiltonian`, to max(``norm_rtol``, n u kappa_i)
  relative (:func:`norm_agreement_rtol`). (Where ``hinf_norm``'s own Hamiltonian test shows
  that ab13dd missed a peak, it already returns the larger bisection value, so the two then
  agree by construction; that case is logged by synth.certify.norms.)

Why the agreement follows the conditioning: both methods are backward stable, so each returns
the norm of a realisation within about n u of the one given, and the norm moves by kappa times
that (:func:`synth.certify.norms.hinf_norm_condition`). On a loop with a pole near the axis at
the peak, kappa grows like ||A|| / distance, faster where poles coalesce. On the deck hinge at
order 3 (U_top = 58.69 m/s, index 1.27e4, a closed-loop pole at Re s = -1.3e-3 1/s beside
another 4e-4 rad/s away, ||A|| = 3.3e4 balanced) kappa is 5.1e12 and n u kappa 9.0e-3 (16
states); three backward-stable evaluations of sigma_max(G(j w)) at the same frequency (dense
LU, Hessenberg as in ab13dd, Schur) differ by 1e-4 relative, and ab13dd and the bisection by
4e-5 (the bisection's value is sigma_max at its peak, which a 50-digit evaluation of the same
realisation confirms to 3e-10; ab13dd's is 4e-5 above sigma_max at its own peak frequency, the
value of its Hessenberg evaluation there). A fixed 1e-6 there demands digits that no
double-precision method has, and rejects a correct design as a failure of the tool. Where kappa
is moderate (on that design, the design speeds up to 39 m/s: n u kappa <= 1e-6) the fixed
``norm_rtol`` still decides. Where n u kappa exceeds MAX_NORM_RTOL the norm is not known to one
digit, and the design is refused (status "ill_conditioned"): a certificate needs a number. The
price of the rule is stated, not hidden: the design records each norm's accuracy
(``PassiveDesign.norm_rtols``), so a report can say to how many digits an index is known.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import control
import numpy as np

from synth.compensator import PassiveCompensator
from synth.exceptions import (
    NotPositiveRealError,
    NotStabilizingError,
    SolverFailedError,
)
from synth.certify.norms import (
    STABILITY_BOUNDARY,
    frequency_response_matrices,
    hinf_norm_condition,
    hinf_norm_hamiltonian,
    hinf_norm_reporting,
    sensitivity_statespace,
    spectral_abscissa,
)
from synth.certify.positive_real import Certificate, certify_compensator
from synth.serialization import finite_or_none, number_or
from synth.validation import check_nonnegative, check_positive

logger = logging.getLogger(__name__)

#: Agreement demanded between the two exact H-infinity norm methods. Both are
#: accurate to ~1e-9 relative on the families we solve, so 1e-6 leaves a thousandfold
#: margin for rounding while still catching any disagreement that could change a
#: reported index at the finest stopping tolerance the studies use (gamma_rtol 1e-6).
NORM_RTOL = 1e-6

#: The backward error of either exact norm method, per state, in units of the unit roundoff
#: u = eps / 2: Householder reduction to Hessenberg form (ab13dd) and LU with partial pivoting
#: of j w I - A (the bisection's evaluations) are backward stable with bounds of the form
#: c n u ||data|| (Higham 2002, Accuracy and Stability of Numerical Algorithms, chs. 9 and 19);
#: the worst-case constants are larger, the errors seen in practice are below n u, so c = 1:
#: the agreement asked is what both methods can deliver, not what the worst case allows.
NORM_BACKWARD_ERROR = 1.0

#: The largest relative accuracy bound a verified norm may have: beyond it the norm is not
#: known to one significant digit, so no certificate of it can be given.
MAX_NORM_RTOL = 0.1

#: Default required decay rate (1/s): every closed-loop pole at Re s < -min_decay. Zero
#: asks for stability alone (spectral abscissa below synth.certify.norms.STABILITY_BOUNDARY),
#: the problem as posed: minimise the index over stabilising passive K. A decay margin
#: is an extra requirement that the caller states.
MIN_DECAY = 0.0


@dataclass(frozen=True)
class PassiveDesign:
    """A passive compensator with its re-verified performance and diagnostics.

    Attributes
    ----------
    compensator : PassiveCompensator
        K = diag(Y_1..Y_m), loop u = -K(s) y.
    index : float
        max_i ||S_i||_inf, S_i = (I + P_i K)^-1 (dimensionless).
    norms : tuple of float
        ||S_i||_inf per plant (slycot ab13dd).
    peak_frequencies : tuple of float
        Frequency of each plant's sensitivity peak (rad/s).
    certificates : tuple of Certificate
        One passed positive-real certificate per channel.
    spectral_abscissae : tuple of float
        max Re of the closed-loop poles per plant (1/s), all < -min_decay.
    gamma_history : tuple of float
        Index of every accepted iterate, starting with the initial compensator's.
    solver_statuses : tuple of str
        Status of every inner solve (cvxpy/Clarabel, or scipy SLSQP messages).
    iteration_times : tuple of float
        Wall time of every iteration (s).
    iterations : int
        Number of iterations run.
    converged : bool
        False if the iteration cap or time budget stopped the method.
    method : str
        "convex_concave", "slsqp", or "phase1" (phase 1's compensator verified as it is,
        :mod:`synth.parametric.critical`).
    solver_iterations : tuple of int
        Interior-point iterations of every convex step (empty for SLSQP).
    timings : dict str -> float
        Wall time (s) by part of the method and of this verification ("verify"). For the
        loop: the "initial" search, the convex steps' data ("step_data") and Clarabel
        ("step_solve"), and the checks of the candidates ("candidates"); "pr_screen",
        "eigenvalues" and "norms" split the checks of every candidate, the initial one's
        included, so they add up to part of "initial" + "candidates".
    norm_fallbacks : int
        Plants whose verified norm is the Hamiltonian method's because ab13dd alone missed
        the peak (synth.certify.norms.hinf_norm's cross-check).
    start : str
        Where the method started: "shapes" (:func:`synth.start.initial.initial_compensator`),
        "phase1" (:func:`synth.start.stabilize.stabilize`) or "given" (the caller's ``initial``).
    norm_rtols : tuple of float
        Per plant, the relative agreement the two exact norm methods were held to,
        max(norm_rtol, n u kappa) (:func:`norm_agreement_rtol`): the accuracy to which that
        norm is known. Empty in records from before it was kept.
    """

    compensator: PassiveCompensator
    index: float
    norms: tuple[float, ...]
    peak_frequencies: tuple[float, ...]
    certificates: tuple[Certificate, ...]
    spectral_abscissae: tuple[float, ...]
    gamma_history: tuple[float, ...]
    solver_statuses: tuple[str, ...]
    iteration_times: tuple[float, ...]
    iterations: int
    converged: bool
    method: str
    solver_iterations: tuple[int, ...] = ()
    timings: Mapping[str, float] = field(default_factory=dict)
    norm_fallbacks: int = 0
    start: str = "shapes"
    norm_rtols: tuple[float, ...] = ()

    def to_json_dict(self) -> dict:
        """Strict-JSON form (arrays as nested lists); a peak frequency that is null is the
        norm attained as w -> infinity (synth.serialization)."""
        return {
            "compensator": self.compensator.to_json_dict(),
            "index": self.index,
            "norms": list(self.norms),
            "peak_frequencies": [finite_or_none(w) for w in self.peak_frequencies],
            "certificates": [c.to_json_dict() for c in self.certificates],
            "spectral_abscissae": list(self.spectral_abscissae),
            "gamma_history": list(self.gamma_history),
            "solver_statuses": list(self.solver_statuses),
            "iteration_times": list(self.iteration_times),
            "iterations": self.iterations,
            "converged": self.converged,
            "method": self.method,
            "solver_iterations": list(self.solver_iterations),
            "timings": dict(self.timings),
            "norm_fallbacks": self.norm_fallbacks,
            "start": self.start,
            "norm_rtols": list(self.norm_rtols),
        }

    @classmethod
    def from_json_dict(cls, d: dict) -> PassiveDesign:
        """Inverse of :meth:`to_json_dict` (no re-verification: the data are the record)."""
        return cls(
            compensator=PassiveCompensator.from_json_dict(d["compensator"]),
            index=float(d["index"]),
            norms=tuple(float(v) for v in d["norms"]),
            peak_frequencies=tuple(number_or(v, math.inf) for v in d["peak_frequencies"]),
            certificates=tuple(Certificate.from_json_dict(c) for c in d["certificates"]),
            spectral_abscissae=tuple(float(v) for v in d["spectral_abscissae"]),
            gamma_history=tuple(float(v) for v in d["gamma_history"]),
            solver_statuses=tuple(str(s) for s in d["solver_statuses"]),
            iteration_times=tuple(float(v) for v in d["iteration_times"]),
            iterations=int(d["iterations"]),
            converged=bool(d["converged"]),
            method=str(d["method"]),
            solver_iterations=tuple(int(v) for v in d["solver_iterations"]),
            timings={str(k): float(v) for k, v in d["timings"].items()},
            norm_fallbacks=int(d["norm_fallbacks"]),
            start=str(d.get("start", "shapes")),    # records from before phase 1: the shapes
            norm_rtols=tuple(float(v) for v in d.get("norm_rtols", ())),
        )


def require_passive_stabilizing(plants, compensator, *, min_decay: float, name: str):
    """Certificates and closed-loop spectral abscissae, or an error if either check fails.

    Raises
    ------
    NotPositiveRealError
        A channel's certificate did not pass (the reasons are quoted).
    NotStabilizingError
        Some closed loops decay slower than `min_decay` (or grow); names the plants.
    """
    certificates = certify_compensator(compensator)
    failed = [j for j, c in enumerate(certificates) if not c.passed]
    if failed:
        reasons = "; ".join(f"channel {j}: {certificates[j].reason}" for j in failed)
        raise NotPositiveRealError(f"{name}: expected a positive-real compensator, but it is "
                                   f"not certified positive real ({reasons})")
    abscissae = np.array([spectral_abscissa(p, compensator) for p in plants])
    unstable = np.flatnonzero(~(abscissae < STABILITY_BOUNDARY - min_decay))
    if unstable.size:
        raise NotStabilizingError(
            f"{name}: expected every closed loop stable with decay rate > {min_decay}, but "
            f"plant(s) {unstable.tolist()} have spectral abscissa "
            f"{abscissae[unstable].tolist()}")
    return certificates, abscissae


def norm_agreement_rtol(sens: control.StateSpace, peak: float, norm_rtol: float) -> float:
    """The relative agreement two exact H-infinity norm methods can be held to on ``sens``.

    Parameters
    ----------
    sens : control.StateSpace
        A stable system (a closed loop's sensitivity).
    peak : float
        Its peak frequency [rad/s] (inf: attained as w -> infinity).
    norm_rtol : float
        The agreement asked where the data support it.

    Returns
    -------
    float
        max(norm_rtol, NORM_BACKWARD_ERROR n u kappa): n states, u = eps / 2, kappa the norm's
        relative condition number at the peak (:func:`synth.certify.norms.hinf_norm_condition`).
        Two backward-stable methods each return the norm of a realisation within
        NORM_BACKWARD_ERROR n u of ``sens``, so their values differ by up to this much
        (to first order) even when both are right (module docstring).
    """
    unit_roundoff = np.finfo(float).eps / 2
    kappa = hinf_norm_condition(sens, peak)
    return max(norm_rtol, NORM_BACKWARD_ERROR * max(sens.nstates, 1) * unit_roundoff * kappa)


def verify_design(
    plants: Sequence[control.StateSpace],
    compensator: PassiveCompensator,
    *,
    gamma_history: Sequence[float],
    solver_statuses: Sequence[str],
    iteration_times: Sequence[float],
    iterations: int,
    converged: bool,
    method: str,
    min_decay: float = MIN_DECAY,
    norm_rtol: float = NORM_RTOL,
    solver_iterations: Sequence[int] = (),
    timings: Mapping[str, float] | None = None,
    start: str = "shapes",
) -> PassiveDesign:
    """Re-check a compensator from scratch and wrap it as a :class:`PassiveDesign`.

    Parameters
    ----------
    plants : sequence of control.StateSpace
        The m x m plants the design is for.
    compensator : PassiveCompensator
        The candidate.
    min_decay : float
        Required decay rate (1/s): every closed-loop pole must have Re < -min_decay.
    norm_rtol : float
        Agreement demanded between the two exact norm methods where the problem's
        conditioning supports it; on an ill-conditioned loop the bound of
        :func:`norm_agreement_rtol` (recorded as ``norm_rtols``) replaces it.
    Other parameters are stored as given (diagnostics of the method that made it, and
    ``start``, where it started); the time of this verification is added to ``timings``
    as "verify".

    Raises
    ------
    NotPositiveRealError
        A channel's certificate did not pass.
    NotStabilizingError
        A closed loop is not stable enough; names the plant indices.
    SolverFailedError
        The two exact norm methods disagree by more than :func:`norm_agreement_rtol`
        (status "norm_mismatch"), or that bound exceeds MAX_NORM_RTOL (status
        "ill_conditioned").
    """
    clock = time.perf_counter()
    min_decay = check_nonnegative(min_decay, "min_decay", unit="1/s")
    norm_rtol = check_positive(norm_rtol, "norm_rtol")
    certificates, abscissae = require_passive_stabilizing(plants, compensator,
                                                          min_decay=min_decay,
                                                          name="compensator")
    norms, peaks, rtols, fallbacks = [], [], [], 0
    for i, plant in enumerate(plants):
        sens = sensitivity_statespace(plant, compensator)
        value, peak, fell_back = hinf_norm_reporting(sens)
        fallbacks += fell_back
        check, check_peak = hinf_norm_hamiltonian(sens)
        # the conditioning at the bisection's peak: its value is sigma_max there (an exact
        # lower bound of the realisation's norm up to rounding), ab13dd's need not be
        rtol = norm_agreement_rtol(sens, check_peak, norm_rtol)
        if rtol > MAX_NORM_RTOL:
            raise SolverFailedError(
                f"plant {i}: its sensitivity norm ({check!r}) is known only to {rtol:.3g} "
                f"relative at this conditioning, more than MAX_NORM_RTOL = {MAX_NORM_RTOL:g}",
                status="ill_conditioned")
        if not abs(value - check) <= rtol * max(abs(value), abs(check)):
            raise SolverFailedError(
                f"plant {i}: exact sensitivity norms disagree (ab13dd {value!r}, "
                f"Hamiltonian {check!r}, rtol {rtol:.3g}: norm_rtol {norm_rtol:g} or the "
                f"accuracy the conditioning allows)", status="norm_mismatch")
        norms.append(float(value))
        peaks.append(float(peak))
        rtols.append(float(rtol))
    logger.debug("verified %s design: index %.6g", method, max(norms))
    return PassiveDesign(
        compensator=compensator,
        index=float(max(norms)),
        norms=tuple(norms),
        peak_frequencies=tuple(peaks),
        certificates=tuple(certificates),
        spectral_abscissae=tuple(float(a) for a in abscissae),
        gamma_history=tuple(float(g) for g in gamma_history),
        solver_statuses=tuple(solver_statuses),
        iteration_times=tuple(float(t) for t in iteration_times),
        iterations=int(iterations),
        converged=bool(converged),
        method=method,
        solver_iterations=tuple(int(k) for k in solver_iterations),
        timings={**dict(timings or {}), "verify": time.perf_counter() - clock},
        norm_fallbacks=fallbacks,
        start=start,
        norm_rtols=tuple(rtols),
    )


@dataclass(frozen=True)
class Scaling:
    """Internal units of a design problem: s = omega0 * s', P = sigma * P', K = K' / sigma.

    Attributes
    ----------
    omega0 : float
        Frequency unit (rad/s): the median modulus of the plants' nonzero poles.
    sigma : float
        Gain unit of the plants (output per input): the median of sigma_max P_i(j w)
        over the plants and the base grid. The loop gain P K = P' K' is unchanged.

    Notes
    -----
    Both are equivariant: plants in other units (P -> a P, or time t -> t / b so that
    s -> b s) give scaled data that differ only by rounding, hence the same design.
    """

    omega0: float
    sigma: float


#: Base frequency grid in units of omega0: four decades either side would waste
#: points; the plants' own resonances and the adaptive peaks are added on top.
BASE_GRID = np.logspace(-2.0, 2.0, 41)

#: Poles below this fraction of the largest pole modulus count as zero (free masses,
#: integrators) when choosing omega0.
_POLE_FLOOR = 1e-9


def problem_scaling(plants: Sequence[control.StateSpace]) -> Scaling:
    """Choose the internal frequency and gain units of a plant family (see :class:`Scaling`)."""
    moduli = [np.abs(np.linalg.eigvals(p.A)) for p in plants if p.nstates]
    moduli = np.concatenate(moduli) if moduli else np.zeros(0)     # static plants: omega0 = 1
    if moduli.size and moduli.max() > 0:
        moduli = moduli[moduli > _POLE_FLOOR * moduli.max()]
        omega0 = float(np.median(moduli))
    else:
        omega0 = 1.0
    gains = np.concatenate([
        np.linalg.svd(frequency_response_matrices(p, omega0 * BASE_GRID), compute_uv=False)[:, 0]
        for p in plants])
    gains = gains[np.isfinite(gains) & (gains > 0)]
    sigma = float(np.median(gains)) if gains.size else 1.0
    return Scaling(omega0=omega0, sigma=sigma)
