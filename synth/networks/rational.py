"""Rational-function steps of network synthesis: scaling, axis poles, minimum real part, PR test.

A rational function f(s) = num(s) / den(s) is a pair of real coefficient arrays in
descending powers of s. The steps here are those of the Foster preamble of Bott & Duffin
(1949): the removal of poles on the imaginary axis (s = 0, s = infinity and pairs +-j w) and
of the minimum of Re f(j w). Each removal that creates an exact zero or lowers a degree does
so by dropping the coefficient that is zero in exact arithmetic, or by exact polynomial
division by the known factor, never by matching computed roots. Where a computed root must
be classified (on the imaginary axis or off it, in the right half-plane or not, real,
repeated), the verdict follows from its own accuracy (`root_uncertainty`, Wilkinson's
condition number of the root), not from a fixed tolerance.

References
----------
R. Bott and R. J. Duffin, "Impedance synthesis without use of transformers", J. Applied
Physics 20, 816, 1949.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from synth.compensator import PR_RTOL, _cancel_common_roots
from synth.exceptions import NotPositiveRealError, NotRealizableError

__all__ = ["AxisTerm", "ROOT_CAP", "ROOT_FACTOR", "check_positive_real", "evaluate",
           "minimum_real_part", "remove_axis_poles", "remove_pair", "root_uncertainty",
           "scale_frequency", "trim_rounding"]

#: Safety factor of `root_uncertainty` over the first-order bound u kappa(r) |r|. np.roots
#: is normwise backward stable (Edelman & Murakami 1995) with a modest constant: over the
#: 10500 roots of tests/synth/networks/test_rational.py::test_root_uncertainty_bounds_the_error
#: (Hurwitz and lossless products of degree 2-9) the error was at most 3.9 times the bound,
#: so 64 leaves a margin of more than ten.
ROOT_FACTOR = 64.0

#: A root known to no better than this fraction of its magnitude cannot be placed on or off
#: the imaginary axis to the accuracy the designs are computed to (that of
#: synth.networks.check.CHECK_CAP, 1e-6): Y is then too badly conditioned to realise.
ROOT_CAP = 1e-6

#: After frequency scaling (roots of order one), a root below this magnitude is at s = 0.
ZERO_ATOL = 1e-9

#: Unit roundoff of IEEE-754 double precision.
_U = np.finfo(float).eps / 2


def root_uncertainty(p, roots) -> np.ndarray:
    """Bound on the error of each of ``roots``, computed by np.roots from ``p``.

    Parameters
    ----------
    p : array_like
        Polynomial coefficients (descending powers), degree >= 1.
    roots : array_like
        Its roots as np.roots computed them.

    Returns
    -------
    ndarray
        ROOT_FACTOR u kappa(r) |r| for each root r, in the units of r; inf where p'(r) = 0.

    Notes
    -----
    A root r of p moves by |delta r| <= sum_i |delta a_i| |r|^i / |p'(r)| to first order when
    the coefficients a_i move by delta a_i (Wilkinson). np.roots takes the eigenvalues of the
    companion matrix, which are exact for coefficients each moved by a modest multiple of
    u max|a_i| (Edelman & Murakami 1995), so the normwise condition number
    kappa(r) = max|a_i| sum_i |r|^i / (|r| |p'(r)|) applies; ROOT_FACTOR covers the multiple.
    Evaluated at a computed root of a cluster (a double root split by ~sqrt(u)), the bound
    is of the order of the cluster's spread, so roots whose bounds overlap are one repeated
    root as far as double precision can tell.

    References
    ----------
    A. Edelman and H. Murakami, "Polynomial roots from companion matrix eigenvalues",
    Mathematics of Computation 64(210), 763-776, 1995.
    J. H. Wilkinson, "Rounding Errors in Algebraic Processes", Prentice-Hall, 1963, Ch. 2.
    """
    p = _trim(p)
    roots = np.asarray(roots, dtype=complex)
    magnitude = np.abs(roots)[:, None] ** np.arange(p.size - 1, -1, -1)[None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        return (ROOT_FACTOR * _U * np.max(np.abs(p)) * magnitude.sum(axis=1)
                / np.abs(np.polyval(np.polyder(p), roots)))


def _axis_roots(p, name: str) -> list[complex]:
    """The roots of ``p`` on the imaginary axis with Im > 0 (s = 0 apart), ascending, each
    simple (`root_uncertainty`: Re r within its bound, and no other root within both
    bounds).

    Raises
    ------
    NotPositiveRealError
        Two of them are one repeated root (a repeated pole of f on the axis).
    NotRealizableError
        A root within its bound of the axis whose bound exceeds ROOT_CAP |r|: it cannot be
        told on or off the axis.
    """
    roots = np.roots(p)
    radius = root_uncertainty(p, roots)
    axis = sorted((r.imag, rad) for r, rad in zip(roots, radius)
                  if r.imag > 0.0 and abs(r.real) <= rad)
    for k in range(1, len(axis)):
        (low, low_radius), (high, high_radius) = axis[k - 1], axis[k]
        if high - low <= low_radius + high_radius:
            raise NotPositiveRealError(f"{name} is not positive real: a repeated pole on the "
                                       f"imaginary axis at s = {1j * high:.4g}")
    for omega, rad in axis:
        if rad > ROOT_CAP * omega:
            raise NotRealizableError(f"{name}: the pole near s = {1j * omega:.4g} is known only "
                                     f"to {rad / omega:.2g} of its magnitude, on or off the "
                                     "imaginary axis; too badly conditioned to realise")
    return [1j * omega for omega, _ in axis]


@dataclass(frozen=True)
class AxisTerm:
    """One removed imaginary-axis pole of f: ``where`` is "zero", "infinity" or "pair".

    The term of f is value/s (zero), value*s (infinity) or value*s/(s^2 + omega^2) (pair,
    ``value`` = twice the residue at s = j omega); omega in rad/s of the scaled variable.
    """

    where: str
    value: float
    omega: float = 0.0


def evaluate(num, den, s):
    """num(s) / den(s) at complex frequencies ``s`` (no warnings at poles: inf or nan)."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        return np.polyval(num, s) / np.polyval(den, s)


def _trim(p: np.ndarray) -> np.ndarray:
    p = np.asarray(p, dtype=float)
    nonzero = np.flatnonzero(p)
    return p[nonzero[0]:] if nonzero.size else np.zeros(1)


#: A leading coefficient below this fraction of the largest coefficient of the polynomials
#: it was computed from is cancellation residue (the scaled ones have unit norm, and
#: subtraction leaves ~1e-16 where the exact result is zero); keeping it would put a root
#: at ~1e16 into the remainder.
TRIM_RTOL = 1e-12


def trim_rounding(p, reference: float) -> np.ndarray:
    """``p`` without leading coefficients below TRIM_RTOL * ``reference``."""
    p = np.asarray(p, dtype=float)
    big = np.flatnonzero(np.abs(p) > TRIM_RTOL * reference)
    return p[big[0]:] if big.size else np.zeros(1)


def scale_frequency(num, den):
    """f(s) = gain * num_n(s / omega0) / den_n(s / omega0) with O(1) roots and coefficients.

    Returns
    -------
    gain : float
        Units of f (those of Y for an admittance, their inverse for an impedance).
    omega0 : float
        Geometric mean of the magnitudes of the nonzero poles and zeros [rad/s].
    num_n, den_n : ndarray
        Coefficients of the scaled function (each of unit 2-norm).
    """
    num, den = _trim(num), _trim(den)
    roots = np.abs(np.concatenate([np.roots(num), np.roots(den)]))
    roots = roots[roots > 0]
    omega0 = float(np.exp(np.mean(np.log(roots)))) if roots.size else 1.0
    num_n = num * omega0 ** np.arange(num.size - 1, -1, -1)
    den_n = den * omega0 ** np.arange(den.size - 1, -1, -1)
    gain = np.linalg.norm(num_n) / np.linalg.norm(den_n)
    return float(gain), omega0, num_n / np.linalg.norm(num_n), den_n / np.linalg.norm(den_n)


def _reflect(p: np.ndarray) -> np.ndarray:
    """Coefficients of p(-s)."""
    signs = (-1.0) ** np.arange(p.size - 1, -1, -1)
    return p * signs


def _even_in_x(p: np.ndarray) -> np.ndarray:
    """q with Re p(j w) = q(w^2), for p(s) with real coefficients (descending in x = w^2)."""
    ascending = p[::-1]
    even = ascending[0::2] * (-1.0) ** np.arange((ascending.size + 1) // 2)
    return _trim(even[::-1])


def minimum_real_part(num, den) -> tuple[float, float]:
    """min over w >= 0 of Re f(j w), and where: (m, x*) with x* = w*^2 in [0, inf].

    ``f`` must be proper with no pole on the imaginary axis (remove them first).

    Notes
    -----
    Re f(j w) = E(x) / D(x), x = w^2, with E the even part of num(s) den(-s) and
    D = |den(j w)|^2. Its interior extrema are the nonnegative real roots of
    P = E' D - E D' (of degree 2 deg D - 2 at most when deg E = deg D: the leading terms
    cancel, and the coefficient is dropped), which are simple where E/D has a strict minimum,
    so np.roots places them to rounding (the double root of E - m D itself would be found only
    to sqrt(eps)). The candidates x = 0 and x = infinity are added and Re f evaluated at each
    directly.
    """
    num, den = _trim(num), _trim(den)
    E = _even_in_x(np.polymul(num, _reflect(den)))
    D = _even_in_x(np.polymul(den, _reflect(den)))
    P = np.polysub(np.polymul(np.polyder(E), D), np.polymul(E, np.polyder(D)))
    if E.size == D.size:  # P's leading terms cancel exactly: the residue is a spurious x ~ 1e16
        P = P[1:]
    P = _trim(P)
    candidates = [0.0]
    if P.size > 1 and np.any(P):
        stationary = np.roots(P)
        for x, radius in zip(stationary, root_uncertainty(P, stationary)):
            if abs(x.imag) <= radius and x.real > 0.0:
                x = x.real
                dP = np.polyder(P)
                for _ in range(2):  # Newton polish of a simple root
                    slope = np.polyval(dP, x)
                    if slope != 0.0:
                        x = x - np.polyval(P, x) / slope
                candidates.append(float(x))
    values = [float(evaluate(num, den, 1j * np.sqrt(x)).real) for x in candidates]
    candidates.append(np.inf)
    values.append(num[0] / den[0] if num.size == den.size else 0.0)
    k = int(np.argmin(values))
    return values[k], candidates[k]


def remove_axis_poles(num, den, name: str = "Y") -> tuple[list[AxisTerm], np.ndarray, np.ndarray]:
    """Split off every pole of f = num/den on the imaginary axis, infinity included.

    Parameters
    ----------
    num, den : array_like
        Coefficients of f (scaled: roots of order one), deg num <= deg den + 1.
    name : str
        How f is called in error messages.

    Returns
    -------
    terms : list of AxisTerm
        The removed terms, each with a positive value.
    num, den : ndarray
        The remainder f - sum(terms), with no pole on the axis.

    Raises
    ------
    NotPositiveRealError
        A repeated axis pole, or one whose residue is not real and positive.
    NotRealizableError
        A pole that cannot be told on or off the axis (`_axis_roots`).

    Notes
    -----
    A root of ``den`` whose real part is within its `root_uncertainty` is on the axis: it is
    snapped there (its omega is the computed imaginary part) and its pair divided out as the
    known factor s^2 + omega^2, the remainder of the division (rounding) dropped; the network
    built from it is judged by the self-check (synth.networks.check).
    """
    num, den = _trim(num), _trim(den)
    terms = []
    if num.size == den.size + 1:  # pole at s = infinity: f = b s + (num - b s den)/den
        b = num[0] / den[0]
        if not b > 0.0:
            raise NotPositiveRealError(f"{name} is not positive real: the pole at s = infinity "
                                       f"has a negative residue ({b:.3g})")
        reference = np.max(np.abs(num))
        num = trim_rounding(np.polysub(num, b * np.append(den, 0.0))[1:], reference)
        terms.append(AxisTerm("infinity", float(b)))
    if num.size > den.size:
        raise NotPositiveRealError(f"{name} is not positive real: a pole of order "
                                   f"{num.size - den.size + 1} at s = infinity")
    roots = np.roots(den)
    at_zero = int(np.sum(np.abs(roots) <= ZERO_ATOL))
    if at_zero > 1:
        raise NotPositiveRealError(f"{name} is not positive real: a pole of order {at_zero} "
                                   "at s = 0")
    if at_zero:  # f = K/s + (num - K d1)/(s d1), den = s d1 (its tiny constant is a rounding)
        d1 = den[:-1]
        K = num[-1] / d1[-1]
        if not K > 0.0:
            raise NotPositiveRealError(f"{name} is not positive real: the pole at s = 0 has a "
                                       f"negative residue ({K:.3g})")
        reference = np.max(np.abs(num))
        num, den = trim_rounding(np.polysub(num, K * d1)[:-1], reference), d1  # constant: 0
        terms.append(AxisTerm("zero", float(K)))
    for r in _axis_roots(den, name):  # each snapped onto the axis: exact division below
        omega = float(r.imag)
        d1, _ = np.polydiv(den, np.array([1.0, 0.0, omega ** 2]))
        residue = np.polyval(num, 1j * omega) / (np.polyval(d1, 1j * omega) * 2j * omega)
        if not (residue.real > 0.0 and abs(residue.imag) <= 1e-6 * abs(residue)):
            raise NotPositiveRealError(f"{name} is not positive real: the imaginary-axis pole "
                                       f"at s = {1j * omega:.4g} has residue {residue:.3g} "
                                       "(must be real and positive)")
        term, num = remove_pair(num, d1, omega)
        den = _trim(d1)
        terms.append(term)
    return terms, num, den


def remove_pair(num, d1, omega: float) -> tuple[AxisTerm, np.ndarray]:
    """Split f = num / ((s^2 + omega^2) d1) into value s/(s^2 + omega^2) + rest / d1.

    value is twice the real part of the residue at s = j omega (the imaginary part is
    rounding for a positive-real f), and rest comes from exact division by the known
    s^2 + omega^2, its remainder (rounding) dropped.
    """
    residue = np.polyval(num, 1j * omega) / (np.polyval(d1, 1j * omega) * 2j * omega)
    value = 2.0 * float(residue.real)
    rest, _ = np.polydiv(np.polysub(num, value * np.append(d1, 0.0)),
                         np.array([1.0, 0.0, omega ** 2]))
    return AxisTerm("pair", value, omega), trim_rounding(rest, np.max(np.abs(num)))


def check_positive_real(num, den, name: str = "Y") -> tuple[np.ndarray, np.ndarray]:
    """Test that num/den is positive real; return it with common factors cancelled.

    Parameters
    ----------
    num, den : array_like
        Validated coefficients (descending powers of s), not identically zero.
    name : str
        How the function is called in error messages.

    Returns
    -------
    num, den : ndarray
        Coprime (common pole-zero pairs cancelled), trimmed.

    Raises
    ------
    NotPositiveRealError
        Naming the failing condition: improper; a pole in the open right half-plane; a
        repeated pole, or a residue not real and positive, on the imaginary axis;
        Re f(j w) < 0 at a frequency (all in the original units of ``s``). A pole is in the
        right half-plane if its real part exceeds its `root_uncertainty`.
    NotRealizableError
        A pole too badly conditioned to be placed on or off the imaginary axis.

    Notes
    -----
    A real rational function analytic in Re s > 0 whose imaginary-axis poles (infinity
    included) are simple with positive residues, and with Re f(j w) >= 0 elsewhere on the
    axis, is positive real (the maximum principle for Re f); its zeros need no test.
    """
    num, den = _trim(num), _trim(den)
    if num.size > den.size:
        raise NotPositiveRealError(
            f"{name} is not positive real (as a proper function): improper, deg num = "
            f"{num.size - 1} > deg den = {den.size - 1} (a pole at s = infinity; only proper "
            "admittances are realised)")
    num, den = _cancel_common_roots(num, den)
    gain, omega0, num_n, den_n = scale_frequency(num, den)
    poles = np.roots(den_n)
    for r, radius in zip(poles, root_uncertainty(den_n, poles)):
        if r.real > radius:
            raise NotPositiveRealError(f"{name} is not positive real: a pole in the open right "
                                       f"half-plane at s = {r * omega0:.4g} rad/s")
    _, rest_num, rest_den = remove_axis_poles(num_n, den_n, name)
    if np.any(rest_num):
        m, x = minimum_real_part(rest_num, rest_den)
        omega = np.sqrt(x)
        size = max(1.0, abs(evaluate(rest_num, rest_den, 1j * omega)) if np.isfinite(x) else 1.0)
        if m < -PR_RTOL * size:
            where = "s = infinity" if not np.isfinite(x) else f"w = {omega * omega0:.4g} rad/s"
            raise NotPositiveRealError(f"{name} is not positive real: Re {name}(j w) = "
                                       f"{m * gain:.3g} < 0 at {where}")
    return num, den
