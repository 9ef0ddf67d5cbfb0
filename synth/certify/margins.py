"""Stability margins of the loop u = -K(s) y: guaranteed by ||S||_inf, and the disk margin.

Conventions of synth/ (see :mod:`synth.certify.norms`): a plant P is an m x m continuous-time
``control.StateSpace``, K = diag(Y_1..Y_m) a :class:`~synth.compensator.PassiveCompensator`,
the loop is u = -K y and S = (I + P K)^-1 is the sensitivity at the plant outputs y (which
are the inputs of K). Every margin here is a margin at that point of the loop: the loop
transfer is L = P K, and the perturbation is a gain matrix G on the signals y,

    y -> G y  (u = -K G y),   or equivalently   P -> G P,

the two giving the same closed-loop poles, since det(I + P K G) = det(I + G P K). For m > 1
this is not the same as a perturbation at the plant inputs u (the input sensitivity
(I + K P)^-1, which these functions do not bound). Each G_jj = g_j is "the gain and phase
of loop j"; a real g_j is a gain change, g_j = exp(j phi) a phase change.

Two results:

* :func:`guaranteed_margins`: from gamma = ||S||_inf alone (a design's index), the gain and
  phase changes every loop tolerates simultaneously and independently (the disk margin of
  skew 1, based on S).
* :func:`disk_margin`: the balanced (skew 0) disk margin alpha = 1 / ||S - I/2||_inf, computed
  exactly from a state-space model of S - I/2 (:func:`synth.certify.norms.hinf_norm`).

How they relate (both valid; neither implies the other, see :func:`disk_margin`, Notes):
2 / (2 gamma + 1) <= alpha <= 2 / (2 gamma - 1).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import NamedTuple

import control
import numpy as np

from synth.exceptions import InvalidInputError
from synth.certify.norms import hinf_norm, sensitivity_statespace
from synth.serialization import finite_or_none

__all__ = [
    "DiskMargin",
    "GuaranteedMargins",
    "disk_margin",
    "guaranteed_margins",
]

logger = logging.getLogger(__name__)


class GuaranteedMargins(NamedTuple):
    """Margins implied by a sensitivity peak gamma; unpacks as ``(gain_margin, phase_margin)``.

    Attributes
    ----------
    gain_margin : float
        Upper gain margin gamma / (gamma - 1) (a factor, not dB); ``inf`` at gamma = 1.
    phase_margin : float
        2 arcsin(1 / (2 gamma)) (rad).
    """

    gain_margin: float
    phase_margin: float

    @property
    def lower_gain_margin(self) -> float:
        """gamma / (gamma + 1): the smallest gain factor tolerated (from the upper margin,
        since gamma = g / (g - 1) for g = gain_margin)."""
        if math.isinf(self.gain_margin):
            return 0.5  # gamma = 1
        gamma = self.gain_margin / (self.gain_margin - 1.0)
        return gamma / (gamma + 1.0)


def _check_gamma(gamma) -> float:
    """gamma: a finite real number >= 1 (a sensitivity peak of a loop with margins)."""
    real = not isinstance(gamma, bool) and isinstance(gamma, (int, float, np.integer, np.floating))
    if not (real and math.isfinite(gamma) and gamma >= 1.0):
        found = repr(gamma.item() if isinstance(gamma, np.generic) else gamma) if real \
            else f"{type(gamma).__name__} {gamma!r}"
        raise InvalidInputError("gamma: expected a finite sensitivity peak ||S||_inf >= 1, "
                                f"found {found}")
    return float(gamma)


def guaranteed_margins(gamma) -> GuaranteedMargins:
    """Simultaneous gain and phase margins of every loop, from gamma = ||S||_inf.

    Parameters
    ----------
    gamma : float
        The sensitivity peak ||S||_inf = ||(I + P K)^-1||_inf of a stable closed loop
        (for a family: max_i ||S_i||_inf, the margins then hold at every plant), >= 1.

    Returns
    -------
    GuaranteedMargins
        ``(gain_margin, phase_margin)``: every loop tolerates any gain factor g with
        gamma / (gamma + 1) < g < gamma / (gamma - 1) (``lower_gain_margin``, upper
        ``gain_margin``, ``inf`` at gamma = 1) and any phase change |phi| <
        2 arcsin(1 / (2 gamma)) (rad), all loops at once, each by its own amount.

    Raises
    ------
    InvalidInputError
        ``gamma`` is not a real number, not finite, or below 1.

    Notes
    -----
    SISO. ||S||_inf = gamma says |1 + L(j w)| >= 1 / gamma for every w (infinity included):
    the Nyquist plot of L = P K stays out of the open disk of radius 1/gamma about -1. With
    the loop gain changed to g L, a closed-loop pole is on the imaginary axis iff
    1 + g L(j w) = 0, i.e. L(j w) = -1/g. Along g(tau) = 1 / (1 - tau delta), tau in [0, 1],
    the point -1/g(tau) = -1 + tau delta stays inside that disk whenever |delta| < 1/gamma,
    so no pole crosses the axis (the number of closed-loop poles is fixed as the loop stays
    well posed, 1 + g L(inf) != 0) and the loop, stable at tau = 0, stays stable. So every g
    with |1 - 1/g| < 1/gamma is tolerated. Real g: 1 - 1/gamma < 1/g < 1 + 1/gamma, i.e.
    gamma / (gamma + 1) < g < gamma / (gamma - 1). Phase, g = exp(-j phi):
    |1 - exp(j phi)| = 2 |sin(phi / 2)| < 1/gamma, i.e. |phi| < 2 arcsin(1 / (2 gamma)).

    MIMO. Let G = diag(g_j) act on y, the outputs of P and inputs of K (u = -K G y, or
    P -> G P: same closed-loop poles, det(I + P K G) = det(I + G P K)). Write
    G = (I - Delta)^-1. Then I + G P K = G (I - Delta + P K) = G (I - Delta S)(I + P K), so
    with a stable nominal loop a pole of the perturbed one is on the axis iff
    det(I - Delta S(j w)) = 0, impossible while ||Delta|| ||S||_inf < 1; the same homotopy
    (Delta -> tau Delta) gives stability. A diagonal Delta = diag(delta_j) with every
    |delta_j| < 1/gamma has ||Delta|| < 1/gamma: each loop j may take its own g_j with
    |1 - 1/g_j| < 1/gamma (the SISO set above), all at once. The guarantee is at the plant
    outputs y, where S = (I + P K)^-1 is the sensitivity; it holds for any full matrix
    Delta too (cross-couplings), and it says nothing about gains at the plant inputs u.

    References
    ----------
    S. Skogestad and I. Postlethwaite, Multivariable Feedback Control, 2nd ed., Wiley 2005,
    chapter 2 (GM >= M_S / (M_S - 1), PM >= 2 arcsin(1 / (2 M_S)) from the peak M_S of |S|).
    P. Seiler, A. Packard and P. Gahinet, "An introduction to disk margins", IEEE Control
    Systems Magazine 40(5), 2020 (the disk of skew sigma = 1).
    """
    gamma = _check_gamma(gamma)
    gain = math.inf if gamma == 1.0 else gamma / (gamma - 1.0)
    return GuaranteedMargins(gain_margin=gain, phase_margin=2.0 * math.asin(1.0 / (2.0 * gamma)))


@dataclass(frozen=True)
class DiskMargin:
    """Balanced (skew 0) disk margin of one loop at the plant outputs (:func:`disk_margin`).

    Attributes
    ----------
    alpha : float
        1 / ||S - I/2||_inf, dimensionless; 0 for an unstable closed loop (``inf`` only for
        S = I/2 exactly).
    gain_interval : (float, float)
        (lower, upper) gain factors tolerated, ((1 - alpha/2)/(1 + alpha/2),
        (1 + alpha/2)/(1 - alpha/2)); upper ``inf`` when alpha >= 2 (the lower one is then
        <= 0: the loop may even be opened). (1, 1) for an unstable closed loop.
    phase_margin : float
        2 arctan(alpha / 2) (rad): phase changes |phi| below this are tolerated.
    frequency : float
        Where sigma_max(S(j w) - I/2) peaks (rad/s): the frequency of the critical point;
        ``inf`` if the peak is at infinity, ``nan`` for an unstable closed loop.
    """

    alpha: float
    gain_interval: tuple[float, float]
    phase_margin: float
    frequency: float

    @classmethod
    def from_alpha(cls, alpha: float, frequency: float) -> "DiskMargin":
        """The gain interval and phase margin of the disk of radius ``alpha`` (skew 0).

        ``alpha`` in [0, inf]: ``inf`` only for S = I/2 exactly (the static loop L = I),
        which no disk bounds (gains (-1, inf), phase pi).
        """
        alpha = float(alpha)
        if not alpha >= 0.0:
            raise InvalidInputError(f"alpha: expected a number >= 0, found {alpha!r}")
        if math.isinf(alpha):
            return cls(alpha=alpha, gain_interval=(-1.0, math.inf), phase_margin=math.pi,
                       frequency=float(frequency))
        half = alpha / 2.0
        upper = math.inf if half >= 1.0 else (1.0 + half) / (1.0 - half)
        return cls(alpha=alpha, gain_interval=((1.0 - half) / (1.0 + half), upper),
                   phase_margin=2.0 * math.atan(half), frequency=float(frequency))

    def to_json_dict(self) -> dict:
        """Strict JSON: {"alpha", "gain_interval": [lower, upper], "phase_margin" (rad),
        "frequency" (rad/s)}; non-finite values (an infinite upper gain, a peak at
        infinity, the nan frequency of an unstable loop) as None."""
        return {"alpha": finite_or_none(self.alpha),
                "gain_interval": [finite_or_none(g) for g in self.gain_interval],
                "phase_margin": self.phase_margin,
                "frequency": finite_or_none(self.frequency)}

    @classmethod
    def from_json_dict(cls, d: dict) -> "DiskMargin":
        """Inverse of :meth:`to_json_dict`: a None alpha is ``inf``; a None frequency is
        ``inf`` (a peak at infinity) where 0 < alpha < inf, else ``nan`` (no critical point).
        The gain interval and phase margin are recomputed from alpha (they are functions of it).
        """
        keys = {"alpha", "gain_interval", "phase_margin", "frequency"}
        if not isinstance(d, dict) or set(d) != keys:
            found = sorted(d) if isinstance(d, dict) else type(d).__name__
            raise InvalidInputError(f"d: expected a dict with keys {sorted(keys)}, found {found}")
        try:
            alpha = math.inf if d["alpha"] is None else float(d["alpha"])
            frequency = None if d["frequency"] is None else float(d["frequency"])
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(f"d: expected numbers or None for 'alpha' and 'frequency', "
                                    f"found {d['alpha']!r} and {d['frequency']!r}") from exc
        if frequency is None:
            frequency = math.inf if 0.0 < alpha < math.inf else math.nan
        return cls.from_alpha(alpha, frequency)


def disk_margin(plant, comp) -> DiskMargin:
    """Balanced disk margin alpha = 1 / ||S - I/2||_inf of the loop u = -K y, exactly.

    Parameters
    ----------
    plant : control.StateSpace
        m x m, continuous time.
    comp : PassiveCompensator
        m channels (springs to ground allowed, as in :func:`synth.sensitivity_statespace`).

    Returns
    -------
    DiskMargin
        alpha, the gain interval, the phase margin (rad) and the critical frequency (rad/s);
        alpha = 0 if the closed loop is unstable (||S||_inf = inf, as in synth.certify.norms).

    Raises
    ------
    InvalidInputError
        A bad plant or compensator (:func:`synth.sensitivity_statespace`), or an
        ill-posed loop.

    Notes
    -----
    The perturbation is G = (I + Delta/2)(I - Delta/2)^-1 on the plant outputs y (the inputs
    of K; equivalently P -> G P). Since I - L = 2 I - (I + L) with L = P K,

        I + G L = (I - Delta/2)^-1 (I - Delta (S - I/2)) (I + L),

    so the perturbed loop has a closed-loop pole on the imaginary axis iff
    det(I - Delta (S(j w) - I/2)) = 0, and (homotopy Delta -> tau Delta, as in
    :func:`guaranteed_margins`) it stays stable for every complex Delta with
    ||Delta|| < alpha = 1 / ||S - I/2||_inf.

    SISO: g = (1 + delta/2)/(1 - delta/2) with |delta| < alpha is the disk margin of skew 0
    (python-control's ``disk_margins(L, omega, skew=0)``, 0.5 (S - T) = -(S - 1/2)). Real g:
    (1 - alpha/2)/(1 + alpha/2) < g < (1 + alpha/2)/(1 - alpha/2); g = exp(j phi):
    delta/2 = j tan(phi/2), so |phi| < 2 arctan(alpha/2). alpha is exact here: at the
    critical frequency w*, delta = 1 / (S(j w*) - 1/2) (|delta| = alpha) puts a closed-loop
    pole at j w*.

    MIMO: alpha is the exact margin for an unstructured (full-block) complex Delta, i.e.
    perturbations that may also couple the loops (at w*, Delta = v u^H / sigma_max from the
    SVD of S(j w*) - I/2 makes I - Delta (S - I/2) singular). It is a lower bound, not the
    value, of the all-loop (simultaneous, independent) disk margin, whose Delta is diagonal:
    that one is 1 / mu(S - I/2) >= alpha (mu: structured singular value for diagonal complex
    blocks; python-control computes an upper bound of mu with slycot ab13md), and each loop
    alone, the others closed, has 1 / ||S_jj - 1/2||_inf >= 1 / mu >= alpha (a Delta with
    one nonzero entry, det(I - Delta M) = 1 - delta_j M_jj, and |M_jj| <= sigma_max(M)).

    Relation to gamma = ||S||_inf: ||S - I/2|| differs from ||S|| by at most ||I/2|| = 1/2,
    so 2 / (2 gamma + 1) <= alpha <= 2 / (2 gamma - 1). From gamma alone the balanced disk
    is therefore at least of radius 2 / (2 gamma + 1): gains in (gamma/(gamma + 1),
    (gamma + 1)/gamma), phase 2 arctan(1 / (2 gamma + 1)). That disk of gains lies inside
    the set gamma guarantees directly (:func:`guaranteed_margins`; both are disks on the
    real axis through gamma / (gamma + 1), the other reaching gamma / (gamma - 1)), so the
    guaranteed margins are not implied by the balanced disk margin bound: the two are
    separate guarantees, and an actual alpha can exceed either.

    References
    ----------
    P. Seiler, A. Packard and P. Gahinet, "An introduction to disk margins", IEEE Control
    Systems Magazine 40(5), 2020 (balanced disk, skew 0; MIMO multiloop margins via mu).
    """
    S = sensitivity_statespace(plant, comp)     # validates plant and comp
    m = S.noutputs
    # S - I/2: only the feedthrough changes (the balanced sensitivity, skew 0).
    shifted = control.ss(S.A, S.B, S.C, np.asarray(S.D, dtype=float) - 0.5 * np.eye(m))
    value, peak = hinf_norm(shifted)
    if not math.isfinite(value):
        logger.debug("disk_margin: closed loop unstable, alpha = 0")
        return DiskMargin.from_alpha(0.0, math.nan)
    if value == 0.0:   # S = I/2 exactly (the static loop L = I): no critical point
        return DiskMargin.from_alpha(math.inf, math.nan)
    return DiskMargin.from_alpha(1.0 / value, peak)
