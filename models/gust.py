"""Loads of a sinusoidal vertical gust on the flapped deck, from the thin-aerofoil theory of the
motion loads (models.aero), the Sears function, and a rational fit of the gust-load vector.

The gust is w(x, t) = w0 exp(j omega (t - b x / U)), w0 [m/s] upward positive, x in units of
the half chord b, phase referred to mid-chord (x = 0), frozen and convected with the wind U over
the deck and both flaps (which are undeflected by the gust itself). An upward gust is seen by
the plate as a downward normal velocity of the plate: it adds v(x) = w(x, t) to the downwash
v = Dz/Dt of the motion (z positive down), and nothing else. With k = omega b / U and the
kernel and notation of models.thin_aerofoil (A[f, g] = (1/pi) int int f K g), the generalised
force on mode phi_j of any downwash v(x) exp(j omega t) is

    F_j = -2 rho b U (j k A[phi_j, v] - A[phi_j', v] + B_j Q[v]) + U w_j C(k) Q[v],
    Q[v] = (1/pi) int v(x) sqrt((1 + x)/(1 - x)) dx,    B_j = int phi_j'(x) sqrt(1 - x^2) dx,

(' = d/dx, x dimensionless; w_j = AeroCoefficients.circulation). The first bracket is the
non-circulatory part and the quasi-steady wake term that does not carry C; the last term is the
circulatory part. For the motion downwash v = phi_i q_i' + (U/b) phi_i' q_i this is exactly
models.aero (mass 2 rho b^2 A[phi_j, phi_i], ..., tests/models/aero_quadrature.py); the gust
enters the same two parts with v = w0 exp(-j k x), for which Q = w0 (J0(k) - j J1(k)) and, by
the sine series of the kernel K = sum (2/n) sin n theta sin n phi,

    A[f, exp(-j k x)] = sum_n (-j)^(n-1) F_n (J_(n-1)(k) + J_(n+1)(k)) / n,
    F_n = int_0^pi f(cos theta) sin(n theta) sin(theta) d theta   (closed form for the modes).

On the bare plate this is the Sears lift 2 pi rho U b w0 S(k) (upward) with no moment about the
quarter chord. The sum turns out to be the load of the pressure 2 rho U w0 S(k)
sqrt((1-x)/(1+x)) (upward), whose chordwise shape does not depend on k (a property of the
incompressible gust problem); so every generalised gust force, the flap hinge moments included,
is its steady value times S(k): the flaps see no delay of their own beyond the mid-chord phase
reference (tests/models/test_gust.py checks this against a vortex-lattice computation that
assumes nothing of the kind). Referred to the leading edge (the gust w_LE(t) = w(-b, t) that
reaches the deck first) the loads are F exp(-j k), causal; a rational function cannot advance
the mid-chord gust by b/U, so the rational fit (`fit_gust_loads`) is made on that form.

References
----------
W. R. Sears, Some aspects of non-stationary airfoil theory and its practical application,
J. Aeronaut. Sci. 8 (1941) 104-108. T. Theodorsen, NACA Rep. 496 (1935). B. Gustavsen and
A. Semlyen, Rational approximation of frequency domain responses by vector fitting, IEEE
Trans. Power Delivery 14 (1999) 1052-1061.
"""
from __future__ import annotations

import functools
import logging
import math
from dataclasses import dataclass

import numpy as np
from scipy.special import hankel2, jv

from .aero import aero_coefficients
from .exceptions import InvalidParameterError
from .parameters import BridgeSection
from .structure import ALL_DOFS, degrees_of_freedom
from .theodorsen import theodorsen, theodorsen_quartic
from .validation import check_positive

__all__ = ["GUST_REFERENCES", "sears", "gust_loads", "section_gust_loads", "GustLoadFit",
           "fit_gust_loads"]

logger = logging.getLogger(__name__)

#: Where the gust's phase is referred to: mid-chord (the issue's w0) or the leading edge.
GUST_REFERENCES = ("mid_chord", "leading_edge")

#: Terms of the Bessel series beyond n = k: J_n(k) < 1e-17 for n > k + 12 k^(1/3) + 30, so the
#: series is exact to rounding (F_n is O(1/n) and bounded by 2).
_SERIES_MARGIN = 30


def _reduced(k) -> np.ndarray:
    k_arr = np.atleast_1d(np.asarray(k, dtype=float))
    if k_arr.ndim != 1 or not np.all(np.isfinite(k_arr)) or np.any(k_arr < 0.0):
        raise InvalidParameterError(
            f"k (reduced frequency omega b / U) must be finite and >= 0, got {k!r}")
    return k_arr


def sears(k) -> np.ndarray | complex:
    """The Sears function S(k) = 2 / (pi k (H0(k) - j H1(k))), H_n Hankel of the second kind.

    Parameters
    ----------
    k : float or array_like
        Reduced frequency omega b / U >= 0.

    Returns
    -------
    complex or ndarray
        S(k) with the gust phase referred to mid-chord (time factor exp(j omega t)); S(0) = 1.

    Raises
    ------
    InvalidParameterError
        Negative or non-finite k.

    Notes
    -----
    Equal to (J0 - j J1) C + j J1 (tests/models/test_gust.py checks the identity); the Hankel
    form is used here so that the test compares two constructions.
    """
    k_arr = _reduced(k)
    out = np.ones(k_arr.shape, dtype=complex)
    pos = k_arr > 1e-100
    kp = k_arr[pos]
    out[pos] = 2.0 / (np.pi * kp * (hankel2(0, kp) - 1j * hankel2(1, kp)))
    return out[0] if np.ndim(k) == 0 else out


def _mode_pieces(b: float, cl: float, ct: float):
    """Mode shapes phi_j(x) [m per unit q_j] and slopes d phi_j / dx, as (p0, p1, lo, hi)
    pieces meaning p0 + p1 x on [lo, hi] (z = h + b x alpha + b (c_l - x) H(c_l - x) beta
    + b (x - c_t) H(x - c_t) gamma, errata E2)."""
    shapes = [((1.0, 0.0, -1.0, 1.0),), ((0.0, b, -1.0, 1.0),),
              ((b * cl, -b, -1.0, cl),), ((-b * ct, b, ct, 1.0),)]
    slopes = [(), ((b, 0.0, -1.0, 1.0),), ((-b, 0.0, -1.0, cl),), ((b, 0.0, ct, 1.0),)]
    return shapes, slopes


def _cos_integral(m: np.ndarray, t1: float, t2: float) -> np.ndarray:
    """int_t1^t2 cos(m t) dt for integer m of any sign."""
    m = np.abs(m).astype(float)
    out = np.full(m.shape, t2 - t1)
    nz = m != 0
    out[nz] = (np.sin(m[nz] * t2) - np.sin(m[nz] * t1)) / m[nz]
    return out


def _sine_coefficients(pieces, n: np.ndarray) -> np.ndarray:
    """F_n = int_0^pi f(cos t) sin(n t) sin(t) dt for piecewise-linear f (closed form)."""
    total = np.zeros(n.shape)
    for p0, p1, lo, hi in pieces:
        if hi <= lo:
            continue
        t1, t2 = math.acos(hi), math.acos(lo)
        # sin t sin nt = (cos(n-1)t - cos(n+1)t)/2, cos t sin t sin nt = (cos(n-2)t - cos(n+2)t)/4
        total += p0 * 0.5 * (_cos_integral(n - 1, t1, t2) - _cos_integral(n + 1, t1, t2))
        total += p1 * 0.25 * (_cos_integral(n - 2, t1, t2) - _cos_integral(n + 2, t1, t2))
    return total


def _chord_weight(pieces) -> float:
    """int f sqrt(1 - x^2) dx for piecewise-constant f (p1 = 0)."""
    def primitive(x):
        return 0.5 * (x * math.sqrt(max(1.0 - x * x, 0.0)) + math.asin(x))
    return sum(p0 * (primitive(hi) - primitive(lo)) for p0, _, lo, hi in pieces if hi > lo)


def _gust_kernel(pieces, k: np.ndarray, bessel: np.ndarray, n: np.ndarray) -> np.ndarray:
    """A[f, exp(-j k x)] for each k (the Bessel series of the module docstring)."""
    if not pieces:
        return np.zeros(k.shape, dtype=complex)
    F = _sine_coefficients(pieces, n)
    phase = (-1j) ** ((n - 1) % 4)
    weights = (phase * F / n)[:, None]
    return np.sum(weights * (bessel[:-2] + bessel[2:]), axis=0)


def _check_reference(reference: str) -> str:
    if reference not in GUST_REFERENCES:
        raise InvalidParameterError(f"reference must be one of {GUST_REFERENCES}, got "
                                    f"{reference!r}")
    return reference


def _check_approximation(approximation: str) -> str:
    if approximation not in ("exact", "quartic"):
        raise InvalidParameterError(
            f"approximation must be 'exact' or 'quartic', got {approximation!r}")
    return approximation


def gust_loads(half_chord: float, air_density: float, le_hinge: float, te_hinge: float,
               wind_speed: float, omega, *, reference: str = "mid_chord",
               approximation: str = "exact") -> np.ndarray:
    """Generalised gust forces (L, M, M^beta, M^gamma) per unit gust amplitude w0.

    Parameters
    ----------
    half_chord, air_density, le_hinge, te_hinge
        As in `models.aero.aero_coefficients` (b [m], rho [kg/m^3], c_l, c_t in units of b).
    wind_speed : float
        U [m/s] > 0.
    omega : array_like, shape (m,)
        Frequencies [rad/s] >= 0 (omega = 0: a steady upward wind w0).
    reference : {"mid_chord", "leading_edge"}
        Where w0 is the gust velocity: x = 0 (the issue's convention, Sears' S) or the leading
        edge x = -1 (the causal form, F_mid exp(-j k)).
    approximation : {"exact", "quartic"}
        C(k) in the circulatory part: exact or the Table 1 quartic.

    Returns
    -------
    ndarray, complex, shape (m, 4)
        F / w0 on q = (h, alpha, beta, gamma): [N/m per m/s] for L (positive down),
        [N m/m per m/s] for the moments (signs of models.aero). An upward gust gives an
        upward lift: F_h = -2 pi rho U b S(k) w0 on a plate without flaps.

    Raises
    ------
    InvalidParameterError
        Bad geometry or air (as aero_coefficients), U not > 0, omega not finite >= 0, or an
        unknown reference or approximation.
    """
    aero = aero_coefficients(half_chord, air_density, le_hinge, te_hinge)
    U = check_positive(wind_speed, "wind_speed", unit="m/s")
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    if omega.ndim != 1 or not np.all(np.isfinite(omega)) or np.any(omega < 0.0):
        raise InvalidParameterError(f"omega must be finite frequencies >= 0 in rad/s, got "
                                    f"{omega!r}")
    _check_reference(reference)
    _check_approximation(approximation)
    b, rho = float(half_chord), float(air_density)
    k = omega * b / U
    n = np.arange(1, int(np.ceil(k.max(initial=0.0) + 12.0 * np.cbrt(k.max(initial=0.0))))
                  + _SERIES_MARGIN + 1)
    bessel = jv(np.arange(0, n[-1] + 2)[:, None], k[None, :])  # J_0 .. J_(N+1)
    downwash = bessel[0] - 1j * bessel[1]  # Q / w0 = J0 - j J1
    C = theodorsen(k) if approximation == "exact" else theodorsen_quartic(k)
    shapes, slopes = _mode_pieces(b, float(le_hinge), float(te_hinge))
    loads = np.empty((k.size, 4), dtype=complex)
    for j in range(4):
        noncirculatory = (1j * k * _gust_kernel(shapes[j], k, bessel, n)
                          - _gust_kernel(slopes[j], k, bessel, n)
                          + _chord_weight(slopes[j]) * downwash)
        loads[:, j] = (-2.0 * rho * b * U * noncirculatory
                       + U * aero.circulation[j] * C * downwash)
    if reference == "leading_edge":
        loads *= np.exp(-1j * k)[:, None]
    return loads


def section_gust_loads(section: BridgeSection, wind_speed: float, omega, *,
                       reference: str = "mid_chord", approximation: str = "exact") -> np.ndarray:
    """`gust_loads` of a section on its coordinates present (`models.degrees_of_freedom`).

    Returns
    -------
    ndarray, complex, shape (m, n_dofs)
        Columns in the order of `degrees_of_freedom(section)` (a zero-chord flap's column is
        dropped, as the plant drops its coordinate).
    """
    if not isinstance(section, BridgeSection):
        raise InvalidParameterError(
            f"section must be a BridgeSection, got {type(section).__name__}")
    loads = gust_loads(section.deck.half_chord, section.deck.air_density, section.le_hinge,
                       section.te_hinge, wind_speed, omega, reference=reference,
                       approximation=approximation)
    keep = [ALL_DOFS.index(name) for name in degrees_of_freedom(section)]
    return loads[:, keep]


# ---------------------------------------------------------------------------------------------
# Rational fit of the leading-edge-referred gust-load vector (vector fitting, common poles).

#: Reduced frequencies of the fit: the structural and flap modes of the shipped decks
#: (models/decks/) at 5-70 m/s lie at k = omega b / U <= ~ 90, but the von Karman spectrum there is ~1e-3 of its
#: value at the flutter modes; the fit is made on k <= FIT_MAX_K (the band that carries the
#: response, checked by the RMS comparison of models.buffeting) and rolls off above it.
FIT_MAX_K = 12.0
#: Order (number of poles) of the fit: S(k) exp(-j k) on k <= 12 needs 12 poles for a relative
#: error of 3e-5 (8 poles: 6e-4; 16 poles: 1e-6; tests/models/test_gust.py checks < 1e-4).
FIT_ORDER = 12
#: Vector-fitting pole relocations: the poles settle in 5-10 iterations on these functions.
FIT_ITERATIONS = 10


@dataclass(frozen=True)
class GustLoadFit:
    """A rational, causal model of the leading-edge gust-load vector in s_hat = s b / U.

        F(s) / (rho U b w_LE) = diag(scale) (C_hat (s_hat I - A_hat)^-1 B_hat + D_hat)

    Attributes
    ----------
    A, B, C, D : ndarray
        Real realisation in the reduced variable s_hat (A (r, r), B (r, 1), C (4, r),
        D (4, 1)); in physical time at wind speed U the states obey x' = (U/b)(A x + B w_LE)
        and F = rho U b diag(scale) (C x + D w_LE).
    scale : ndarray, shape (4,)
        1 for the lift, b [m] for the moments.
    half_chord : float
        b [m].
    air_density : float
        rho [kg/m^3].
    max_k : float
        The reduced frequencies of the fit are 0 <= k <= max_k.
    max_error : float
        max over k <= max_k and over the four loads of |fit - exact| / max_k |exact| (per load).
    poles : ndarray, complex
        Eigenvalues of A (stable).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    scale: np.ndarray
    half_chord: float
    air_density: float
    max_k: float
    max_error: float
    poles: np.ndarray

    def frequency_response(self, wind_speed: float, omega) -> np.ndarray:
        """F / w_LE [N/m per m/s] of the fit at s = j omega, shape (m, 4)."""
        U = check_positive(wind_speed, "wind_speed", unit="m/s")
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        s_hat = 1j * omega * self.half_chord / U
        eye = np.eye(self.A.shape[0])
        values = np.array([(self.C @ np.linalg.solve(s * eye - self.A, self.B) + self.D)[:, 0]
                           for s in s_hat])
        return self.air_density * U * self.half_chord * values * self.scale

    def state_space(self, wind_speed: float):
        """(A, B, C, D) in physical time at U: x' = A x + B w_LE, F = C x + D w_LE [N/m]."""
        U = check_positive(wind_speed, "wind_speed", unit="m/s")
        rate = U / self.half_chord
        gain = self.air_density * U * self.half_chord * self.scale[:, None]
        return rate * self.A, rate * self.B, gain * self.C, gain * self.D


def _basis(s: np.ndarray, poles: np.ndarray) -> np.ndarray:
    """Real partial-fraction basis (m, r): 1/(s-a) for a real pole; for a pair a, a*:
    1/(s-a) + 1/(s-a*) and j/(s-a) - j/(s-a*)."""
    columns = []
    for a in poles:
        if a.imag == 0.0:
            columns.append(1.0 / (s - a.real))
        elif a.imag > 0.0:
            columns.append(1.0 / (s - a) + 1.0 / (s - np.conj(a)))
            columns.append(1j / (s - a) - 1j / (s - np.conj(a)))
    return np.stack(columns, axis=1)


def _pole_matrices(poles: np.ndarray):
    """Real (A, b) whose A - b c^T has the zeros of 1 + sum c_i basis_i as eigenvalues."""
    r = len(poles)  # real poles once, each pair a, a* twice
    A = np.zeros((r, r))
    bvec = np.zeros(r)
    i = 0
    for a in poles:
        if a.imag == 0.0:
            A[i, i] = a.real
            bvec[i] = 1.0
            i += 1
        elif a.imag > 0.0:
            A[i:i + 2, i:i + 2] = [[a.real, a.imag], [-a.imag, a.real]]
            bvec[i:i + 2] = [2.0, 0.0]
            i += 2
    return A, bvec


def _stack_real(matrix: np.ndarray) -> np.ndarray:
    return np.concatenate([matrix.real, matrix.imag], axis=0)


def _vector_fit(s: np.ndarray, values: np.ndarray, weights: np.ndarray, poles: np.ndarray,
                iterations: int):
    """Common-pole fit values (m, p) ~ sum_i c_i basis_i(s) + d (strictly proper: d = 0 not
    imposed; d fitted). Returns (poles, residue matrix (p, r), d (p,))."""
    m, p = values.shape
    for _ in range(iterations):
        phi = _basis(s, poles)
        r = phi.shape[1]
        # Unknowns: per output (c_j (r), d_j), shared sigma residues (r).
        blocks = []
        rhs = []
        for j in range(p):
            row = np.zeros((m, p * (r + 1) + r), dtype=complex)
            row[:, j * (r + 1): j * (r + 1) + r] = phi
            row[:, j * (r + 1) + r] = 1.0
            row[:, p * (r + 1):] = -values[:, j:j + 1] * phi
            blocks.append(weights[:, None] * row)
            rhs.append(weights * values[:, j])
        lhs = _stack_real(np.concatenate(blocks))
        rhs_real = _stack_real(np.concatenate(rhs)[:, None])[:, 0]
        scale = np.linalg.norm(lhs, axis=0)
        scale[scale == 0.0] = 1.0
        solution = np.linalg.lstsq(lhs / scale, rhs_real, rcond=None)[0] / scale
        sigma = solution[p * (r + 1):]
        A, bvec = _pole_matrices(poles)
        new = np.linalg.eigvals(A - np.outer(bvec, sigma))
        new = np.where(new.real > 0.0, -np.conj(new), new)  # reflect unstable poles
        new = np.where(new.real == 0.0, new - 1e-6, new)
        poles = _canonical_poles(new)
    phi = _basis(s, poles)
    r = phi.shape[1]
    design = _stack_real(weights[:, None] * np.concatenate([phi, np.ones((m, 1))], axis=1))
    residues = np.empty((p, r))
    direct = np.empty(p)
    for j in range(p):
        sol = np.linalg.lstsq(design, _stack_real((weights * values[:, j])[:, None])[:, 0],
                              rcond=None)[0]
        residues[j], direct[j] = sol[:r], sol[r]
    return poles, residues, direct


def _canonical_poles(poles: np.ndarray) -> np.ndarray:
    """Real poles, and one of each conjugate pair with Im > 0 followed by its conjugate."""
    real = poles[np.abs(poles.imag) <= 1e-12 * np.maximum(np.abs(poles), 1.0)].real
    upper = poles[poles.imag > 1e-12 * np.maximum(np.abs(poles), 1.0)]
    out = [complex(a) for a in np.sort(real)]
    for a in upper[np.argsort(upper.imag)]:
        out += [complex(a), complex(np.conj(a))]
    return np.array(out, dtype=complex)


def _realize(poles: np.ndarray, residues: np.ndarray, direct: np.ndarray):
    """State space (A, B, C, D) of sum_i c_i basis_i + d (the basis of `_basis`)."""
    A, bvec = _pole_matrices(poles)
    # basis_i(s) = e_i^T (sI - A)^-1 b for this block form (1/(s-a); 2 Re, 2 Im parts).
    return A, bvec[:, None], residues, direct[:, None]


def fit_gust_loads(section: BridgeSection, *, max_k: float = FIT_MAX_K,
                   order: int = FIT_ORDER, points: int = 300) -> GustLoadFit:
    """Fit the leading-edge gust-load vector of `section` by one common set of stable poles.

    Parameters
    ----------
    section : BridgeSection
    max_k : float
        Largest reduced frequency fitted (> 0).
    order : int
        Number of poles (even: complex pairs), >= 2.
    points : int
        Reduced frequencies in [0, max_k] (denser at low k), >= 4 * order.

    Returns
    -------
    GustLoadFit
        All four loads (zero columns for absent flaps), with their achieved error.

    Raises
    ------
    InvalidParameterError
        Bad section or settings.

    Notes
    -----
    Vector fitting (Gustavsen & Semlyen 1999) of f(j k) = F_LE(k) / (rho U b scale w_LE), a
    function of k alone, on k in [0, max_k] with relative weights per load (each load divided
    by its largest magnitude). The leading-edge reference makes the loads causal; a rational
    function cannot advance the mid-chord gust by b/U. Results are cached per arguments
    (a section is immutable).
    """
    if not isinstance(section, BridgeSection):
        raise InvalidParameterError(
            f"section must be a BridgeSection, got {type(section).__name__}")
    return _cached_fit(section, max_k, order, points)


@functools.lru_cache(maxsize=64)
def _cached_fit(section: BridgeSection, max_k, order, points) -> GustLoadFit:
    if not isinstance(section, BridgeSection):
        raise InvalidParameterError(
            f"section must be a BridgeSection, got {type(section).__name__}")
    max_k = check_positive(max_k, "max_k")
    if isinstance(order, bool) or not isinstance(order, int) or order < 2 or order % 2:
        raise InvalidParameterError(f"order must be an even integer >= 2, got {order!r}")
    if isinstance(points, bool) or not isinstance(points, int) or points < 4 * order:
        raise InvalidParameterError(f"points must be an integer >= 4 order = {4 * order}, "
                                    f"got {points!r}")
    b, rho = section.deck.half_chord, section.deck.air_density
    scale = np.array([1.0, b, b, b])
    # Dense at low k (where the spectrum and C(k) vary most), linear above.
    k = np.unique(np.concatenate([[0.0], np.geomspace(1e-3, max_k, points // 2),
                                  np.linspace(0.0, max_k, points - points // 2)]))
    U = 1.0  # f depends on k only; evaluate at U = 1 m/s, omega = k U / b
    loads = gust_loads(b, rho, section.le_hinge, section.te_hinge, U, k * U / b,
                       reference="leading_edge") / (rho * U * b * scale)
    present = np.max(np.abs(loads), axis=0) > 1e-12
    norms = np.where(present, np.max(np.abs(loads), axis=0), 1.0)
    values = loads / norms
    beta = np.linspace(0.05, max_k, order // 2)
    start = np.concatenate([[-0.05 * w + 1j * w, -0.05 * w - 1j * w] for w in beta])
    weights = np.ones(k.size)
    weights[0] = 10.0  # the static load (steady gust) exactly
    poles, residues, direct = _vector_fit(1j * k, values[:, present], weights,
                                          _canonical_poles(start), FIT_ITERATIONS)
    A, B, Cp, Dp = _realize(poles, residues, direct)
    C = np.zeros((4, A.shape[0]))
    D = np.zeros((4, 1))
    C[present] = Cp * norms[present, None]
    D[present] = Dp * norms[present, None]
    fit = GustLoadFit(A=A, B=B, C=C, D=D, scale=scale, half_chord=b, air_density=rho,
                      max_k=max_k, max_error=math.nan, poles=np.linalg.eigvals(A))
    error = np.abs(fit.frequency_response(U, k * U / b) / (rho * U * b * scale)
                   - loads) / norms
    error = float(np.max(error[:, present])) if present.any() else 0.0
    logger.debug("gust-load fit: %d poles, max relative error %.2e on k <= %g", A.shape[0],
                 error, max_k)
    return GustLoadFit(A=A, B=B, C=C, D=D, scale=scale, half_chord=b, air_density=rho,
                       max_k=max_k, max_error=error, poles=fit.poles)
