"""Generalised aerodynamic forces on the deck with LE and TE flaps (paper eqs (5)-(9)).

Coordinates q = (h [m], alpha, beta, gamma [rad]); h and the lift L positive down,
alpha, gamma and the moments positive clockwise, the LE flap angle beta positive
anti-clockwise; elastic axis at mid-chord; LE hinge at x = c_l b, TE hinge at x = c_t b.
The generalised forces are (L, M, M^beta, M^gamma), i.e. the virtual-work duals of q.

The loads are Theodorsen-Garrick's wing-aileron-tab loads (NACA Rep. 736) after the
substitution h -> h + c_l b beta, alpha -> alpha - beta, with TG aileron hinge c = c_l and
tab hinge d = c_t (errata E2).  The printed (5)-(9) use only T(c_t), Y(c_t, c_t); here
the T-functions of the beta terms, of the h and alpha terms of M^beta and of its
circulatory factor take c_l; those of the gamma terms take c_t (in (8) too); every Y takes
(c_l, c_t); and the bare hinge factors (from h -> h + c_l b beta and
M^beta = M_beta,TG + c_l b L - M) are c_l.  This reading is the one that agrees, entry by
entry and to rounding, with a direct quadrature of the mode shapes
(tests/models/test_aero.py); the printed equations differ from it by O(1).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from models.exceptions import InvalidParameterError
from models.thin_aerofoil import t_functions, y_functions
from models.validation import check_frequencies, check_interval, check_positive, check_real

__all__ = ["AeroCoefficients", "aero_coefficients", "aero_matrix"]


def _readonly(value) -> np.ndarray:
    arr = np.array(value, dtype=float)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class AeroCoefficients:
    """Generalised aerodynamic forces on q = (h, alpha, beta, gamma), Theodorsen-Garrick form.

        F_aero = -(mass @ qdd + U * damping @ qd + U**2 * stiffness @ q) + U * circulation * (C Q)
        Q = downwash_rate @ qd + U * downwash_displacement @ q        [m/s]

    C is the Theodorsen function acting on Q (exact C(k) in the frequency domain, or the
    quartic).  F_aero = (L [N/m], M, M^beta, M^gamma [N m/m]) per unit span; U [m/s].

    Attributes
    ----------
    mass : ndarray, shape (n, n)
        Apparent (added) mass [kg/m, kg, kg m], symmetric.
    damping : ndarray, shape (n, n)
        Noncirculatory damping per unit U.
    stiffness : ndarray, shape (n, n)
        Noncirculatory stiffness per unit U**2.
    circulation : ndarray, shape (n,)
        Circulatory load per unit U and unit (C Q).
    downwash_rate : ndarray, shape (n,)
        dQ/dqd.
    downwash_displacement : ndarray, shape (n,)
        dQ/dq per unit U.

    n is 4 for the full deck; a subset of coordinates (n < 4) is allowed so that a plant
    can drop a zero-chord flap.
    """

    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    circulation: np.ndarray
    downwash_rate: np.ndarray
    downwash_displacement: np.ndarray

    def __post_init__(self):
        for name in ("mass", "damping", "stiffness", "circulation", "downwash_rate",
                     "downwash_displacement"):
            object.__setattr__(self, name, _readonly(getattr(self, name)))
        n = self.circulation.shape[0] if self.circulation.ndim == 1 else -1
        for name in ("mass", "damping", "stiffness"):
            if getattr(self, name).shape != (n, n):
                raise InvalidParameterError(
                    f"{name} must have shape (n, n) with n = len(circulation) = {n}; "
                    f"found {getattr(self, name).shape}"
                )
        for name in ("downwash_rate", "downwash_displacement"):
            if getattr(self, name).shape != (n,):
                raise InvalidParameterError(
                    f"{name} must have shape ({n},); found {getattr(self, name).shape}"
                )


def _hinges(le_hinge, te_hinge) -> tuple[float, float]:
    cl, ct = (check_interval(value, name, -1.0, 1.0, unit="half chords")
              for name, value in (("le_hinge", le_hinge), ("te_hinge", te_hinge)))
    if not cl < ct:
        raise InvalidParameterError(
            f"le_hinge must be < te_hinge (-1 <= c_l < c_t <= 1); found le_hinge={cl!r}, "
            f"te_hinge={ct!r}"
        )
    return cl, ct


def aero_coefficients(half_chord: float, air_density: float, le_hinge: float,
                      te_hinge: float) -> AeroCoefficients:
    """Thin-aerofoil aerodynamic coefficients of the flapped deck, eqs (5)-(9) with errata E2.

    Parameters
    ----------
    half_chord : float
        b [m], half the deck width including both flaps; > 0.
    air_density : float
        rho [kg/m^3]; > 0.
    le_hinge : float
        c_l, LE hinge position / b, in [-1, 1) (c_l = -1: no LE flap; its rows and columns
        then vanish to rounding, about 1e-14 of the largest entry).
    te_hinge : float
        c_t, TE hinge position / b, in (c_l, 1] (c_t = 1: no TE flap, likewise).

    Returns
    -------
    AeroCoefficients
        4x4 matrices and 4-vectors on q = (h, alpha, beta, gamma).

    Raises
    ------
    InvalidParameterError
        If b or rho is not finite and positive, a hinge is outside [-1, 1] or not finite,
        or c_l >= c_t.

    Notes
    -----
    Each row below is one equation of the paper, read as
    F = -(mass qdd + U damping qd + U^2 stiffness q) + U circulation C Q:
    the entries inside the braces -rho b^2 {...} of (5), (7), (9) appear with a plus sign,
    those inside +rho b^2 {...} of (8) with a minus sign.  tests/models/test_aero.py checks
    the whole result against a direct quadrature of the mode shapes that uses no T or Y.
    """
    b = check_positive(half_chord, "half_chord", unit="m")
    rho = check_positive(air_density, "air_density", unit="kg/m^3")
    cl, ct = _hinges(le_hinge, te_hinge)
    tl = t_functions(cl)  # LE flap: beta terms and all of M^beta (E2)
    tt = t_functions(ct)  # TE flap: gamma terms outside M^beta (E2)
    y = y_functions(cl, ct)  # every Y takes (c_l, c_t) (E2)
    pi = math.pi
    b2 = b**2
    k = rho * b2

    # eq (6): Q = hd + U alpha + b/2 alphad + (T10(c_l)/pi - 1) U beta
    #             + (T11(c_l)/(2 pi) + c_l - 1/2) b betad + T10(c_t)/pi U gamma
    #             + T11(c_t)/(2 pi) b gammad
    downwash_rate = [1.0, b / 2, (tl.T11 / (2 * pi) + cl - 0.5) * b, tt.T11 / (2 * pi) * b]
    downwash_displacement = [0.0, 1.0, tl.T10 / pi - 1.0, tt.T10 / pi]

    mass = np.zeros((4, 4))
    damping = np.zeros((4, 4))
    stiffness = np.zeros((4, 4))
    # eq (5), lift L = -rho b^2 {pi hdd + U pi alphad - (U T4(c_l) + U pi) betad
    #   - (T1(c_l) b - pi c_l b) betadd - U T4(c_t) gammad - T1(c_t) b gammadd} - 2 pi rho U b C Q
    mass[0] = k * np.array([pi, 0.0, -(tl.T1 - pi * cl) * b, -tt.T1 * b])
    damping[0] = k * np.array([0.0, pi, -(tl.T4 + pi), -tt.T4])
    # eq (7), moment M = -rho b^2 {pi/2 U b alphad + pi/8 b^2 alphadd + T15(c_l) U^2 beta
    #   + (T16(c_l) - pi/2) U b betad + (2 T13(c_l) - pi/8) b^2 betadd + T15(c_t) U^2 gamma
    #   + T16(c_t) U b gammad + 2 T13(c_t) b^2 gammadd} + pi rho U b^2 C Q
    mass[1] = k * np.array([0.0, pi / 8 * b2, (2 * tl.T13 - pi / 8) * b2, 2 * tt.T13 * b2])
    damping[1] = k * np.array([0.0, pi / 2 * b, (tl.T16 - pi / 2) * b, tt.T16 * b])
    stiffness[1] = k * np.array([0.0, 0.0, tl.T15, tt.T15])
    # eq (8), LE flap hinge moment
    #   M^beta = +rho b^2 {...} - (pi + T12(c_l) + 2 pi c_l) rho U b^2 C Q
    mass[2] = -k * np.array([
        (tl.T1 - pi * cl) * b,                                              # hdd
        (pi / 8 - 2 * tl.T13) * b2,                                         # alphadd
        (4 * tl.T13 - pi / 8 + tl.T3 / pi + tl.T1 * cl + cl * (tl.T1 - pi * cl)) * b2,  # betadd
        (2 * tt.T13 + y.Y6 / pi + cl * tt.T1) * b2,                         # gammadd
    ])
    damping[2] = -k * np.array([
        0.0,
        (pi / 2 - tl.T17 - pi * cl) * b,                                    # alphad
        (tl.T16 - pi / 2 - tl.T19 / pi + tl.T17 + cl * (tl.T4 + pi)) * b,   # betad
        (tt.T16 - y.Y10 / pi + cl * tt.T4) * b,                             # gammad
    ])
    stiffness[2] = -k * np.array([0.0, 0.0, tl.T15 - tl.T18 / pi, tt.T15 - y.Y9 / pi])
    # eq (9), TE flap hinge moment M^gamma = -rho b^2 {-T1(c_t) b hdd + T17(c_t) U b alphad
    #   + 2 T13(c_t) b^2 alphadd + Y17/pi U^2 beta + (Y18/pi - T17(c_t)) U b betad
    #   - (Y6/pi + T1(c_t) c_l + 2 T13(c_t)) b^2 betadd + T18(c_t)/pi U^2 gamma
    #   + T19(c_t)/pi U b gammad - T3(c_t)/pi b^2 gammadd} - T12(c_t) rho U b^2 C Q
    mass[3] = k * np.array([
        -tt.T1 * b, 2 * tt.T13 * b2, -(y.Y6 / pi + tt.T1 * cl + 2 * tt.T13) * b2, -tt.T3 / pi * b2,
    ])
    damping[3] = k * np.array([0.0, tt.T17 * b, (y.Y18 / pi - tt.T17) * b, tt.T19 / pi * b])
    stiffness[3] = k * np.array([0.0, 0.0, y.Y17 / pi, tt.T18 / pi])

    # circulatory terms of (5), (7), (8), (9), per unit U and unit C Q
    circulation = [
        -2 * pi * rho * b,
        pi * rho * b2,
        -(pi + tl.T12 + 2 * pi * cl) * rho * b2,
        -tt.T12 * rho * b2,
    ]
    return AeroCoefficients(
        mass=mass,
        damping=damping,
        stiffness=stiffness,
        circulation=circulation,
        downwash_rate=downwash_rate,
        downwash_displacement=downwash_displacement,
    )


def aero_matrix(coeffs: AeroCoefficients, wind_speed: float, omega,
                theodorsen_value) -> np.ndarray:
    """Complex generalised aerodynamic force matrix G with F_aero = G q at s = j omega.

    Parameters
    ----------
    coeffs : AeroCoefficients
    wind_speed : float
        U [m/s], > 0.
    omega : float or 1-D array_like
        Circular frequency [rad/s], finite (any sign: G(-j omega) = conj G(j omega) when
        `theodorsen_value` is conjugated too); an array gives G at each frequency.
    theodorsen_value : complex or 1-D array_like
        C evaluated at the reduced frequency k = omega b / U (e.g. `theodorsen(k)`, or the
        quartic), one per frequency; passed in so that the caller chooses exact or
        approximate C.

    Returns
    -------
    ndarray, shape (n, n), or (len(omega), n, n) for an array, complex
        G = omega^2 mass - j omega U damping - U^2 stiffness
            + U C circulation (j omega downwash_rate + U downwash_displacement)^T.

    Raises
    ------
    InvalidParameterError
        If `coeffs` is not AeroCoefficients, U is not finite and positive, omega or C is
        not finite, or they differ in shape.
    """
    if not isinstance(coeffs, AeroCoefficients):
        raise InvalidParameterError(
            f"coeffs must be AeroCoefficients; found {type(coeffs).__name__}"
        )
    U = check_positive(wind_speed, "wind_speed", unit="m/s")
    if np.ndim(omega) == 0:
        omega = np.asarray(check_real(omega, "omega", unit="rad/s"))
    else:
        omega = check_frequencies(omega, "omega", positive=False)
    try:
        C = np.asarray(theodorsen_value, dtype=complex)
    except (TypeError, ValueError):
        raise InvalidParameterError(
            f"theodorsen_value must be a complex number; found {theodorsen_value!r}"
        ) from None
    if C.shape != omega.shape:
        raise InvalidParameterError(f"theodorsen_value must have omega's shape {omega.shape}; "
                                    f"found {C.shape}")
    if not np.all(np.isfinite(C)):
        raise InvalidParameterError(f"theodorsen_value must be finite; found {theodorsen_value!r}")
    s = 1j * omega[..., None, None]
    downwash = s[..., 0] * coeffs.downwash_rate + U * coeffs.downwash_displacement
    return (-(s * s * coeffs.mass + s * U * coeffs.damping + U**2 * coeffs.stiffness)
            + U * C[..., None, None] * (coeffs.circulation[:, None] * downwash[..., None, :]))
