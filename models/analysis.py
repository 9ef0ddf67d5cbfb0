"""Stability of the uncontrolled section versus wind speed: flutter and torsional divergence.

Flutter is a complex pair of eigenvalues of A(U) crossing into the right half-plane;
divergence is a real eigenvalue crossing zero, i.e. the static stiffness K + U^2 K_static
becoming singular. Both are located by bisection (errata E5: the paper reads them off plots).
The quartic C of Table 1 is used for the eigenvalues; `flutter_point_exact` solves the
neutral-stability condition det Z(j omega) = 0 with the exact C(k) instead.

The sweeps here (`flutter_point`, `first_unstable_speed`) step over an instability window
narrower than their step. The critical speeds the studies report come instead from the exact
crossing test on the state matrix as a polynomial in U (`models.plant_coefficients`,
studies.designs.first_instability, which models cannot import: it uses synth); the sweeps
stay as the independent cross-check of the tests and as `flutter_point_exact`'s default start.
`divergence_speed` is exact: an eigenproblem of the static stiffness, no sweep.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.optimize import OptimizeResult, linear_sum_assignment, root

from .exceptions import InvalidParameterError, ModelError, OutsideTableError
from .controlled import DEFAULT_PINION_RADIUS, ControlledSection, check_controlled
from .mounting import PAPER_MOUNTING
from .parameters import BridgeSection
from .plant import (_check_wind_speed, _model, _open_loop_model, dynamic_stiffness, state_matrix,
                    stiffness_with_rack_springs)
from .theodorsen import theodorsen, theodorsen_quartic

__all__ = ["FlutterPoint", "eigenvalues_vs_wind", "track_eigenvalues", "flutter_point",
           "first_unstable_speed", "UnstableAtLowerSpeedError", "is_stable",
           "STABILITY_TOL", "flutter_search_upper",
           "divergence_speed", "flutter_point_exact", "CriticalSpeedNotFoundError"]

logger = logging.getLogger(__name__)

#: Relative width of the bisection bracket at which a critical speed is accepted: far below
#: the 0.1 m/s comparisons the studies make (1e-9 of ~50 m/s is 5e-8 m/s).
SPEED_RTOL = 1e-9
#: An eigenvalue whose |Im| is below this fraction of its modulus counts as real (a
#: divergence crossing, not flutter).
REAL_EIGENVALUE_TOL = 1e-6
#: A spectrum is stable iff no eigenvalue has a real part above this [1/s] (`is_stable`):
#: the one definition of stability in this package, used by every critical-speed search.
#: A critical speed is where an eigenvalue starts to grow. A conserved mode (an eigenvalue at
#: exactly 0, which a spectrum passed in from elsewhere may have) does not grow, and the
#: real part computed for it is rounding, about 1e-16 times the matrix norm (~1e2 here), far
#: below this; an exact 0 must not decide stability by the sign of its rounding. The
#: project's own loops have no such mode (a network's springs to ground act on the rack
#: displacement without an integrator state: models.closed_loop_poles,
#: synth.certify.norms.loop_matrices). synth, which models must not import, certifies internal
#: stability and so counts such a pole as unstable (synth.certify.norms.STABILITY_BOUNDARY, strict);
#: on the spectra of this project, which have none, the two agree. A crossing is bisected to
#: where the branch's real part equals this value, 1e-10 / (d Re / dU) from the neutral
#: point Re = 0: about 2e-8 m/s at the flutter of the paper's bare deck (slope 0.0045 1/s
#: per m/s), below SPEED_RTOL.
STABILITY_TOL = 1e-10

#: The end of the flutter search of `flutter_point` when none is given, as a multiple of the
#: section's own static divergence speed (quartic C): the flutter of the decks shipped with
#: the project lies below their divergence (0.74 of it on the paper's deck, 0.85 on the
#: Great Belt-like one), and twice it leaves room for a deck where it does not (139 m/s on
#: the paper's deck, close to the earlier fixed 150 m/s).
FLUTTER_SEARCH_FACTOR = 2.0


def is_stable(spectrum) -> bool:
    """Whether every eigenvalue of ``spectrum`` has a real part <= STABILITY_TOL [1/s] (see
    there why an eigenvalue at exactly 0 counts as stable); an empty spectrum is stable."""
    values = np.asarray(spectrum, dtype=complex)
    return values.size == 0 or bool(np.max(values.real) <= STABILITY_TOL)


class CriticalSpeedNotFoundError(ModelError):
    """No instability was found in the requested wind-speed range."""


class UnstableAtLowerSpeedError(CriticalSpeedNotFoundError):
    """The system is already unstable at the lowest speed of the range (no crossing in it)."""


@dataclass(frozen=True)
class FlutterPoint:
    """A critical point: wind speed [m/s] and frequency [rad/s] of the crossing mode."""

    speed: float
    frequency: float


def _check_range(lower: float, upper: float, step: float) -> None:
    _check_wind_speed(lower)
    _check_wind_speed(upper)
    if not upper > lower:
        raise InvalidParameterError(f"upper must exceed lower, got {lower!r} and {upper!r}")
    if not (math.isfinite(step) and 0.0 < step <= upper - lower):
        raise InvalidParameterError(f"step must be in (0, upper - lower], got {step!r}")


def eigenvalues_vs_wind(section: BridgeSection, wind_speeds) -> np.ndarray:
    """Eigenvalues of the uncontrolled A(U) at each speed, tracked along the sweep.

    Returns
    -------
    ndarray, shape (len(wind_speeds), n_states), complex
        Column j follows one branch (see `track_eigenvalues`).
    """
    speeds = np.asarray(wind_speeds, dtype=float)
    return track_eigenvalues([np.linalg.eigvals(state_matrix(section, u)) for u in speeds])


def track_eigenvalues(spectra) -> np.ndarray:
    """Order each spectrum so that column j is one continuous branch.

    Successive spectra are matched by the assignment that minimises the total distance to a
    linear prediction from the two previous points (Hungarian algorithm), which does not jump
    between branches that pass close by as long as the sweep resolves them.
    """
    spectra = [np.asarray(s, dtype=complex) for s in spectra]
    tracked = [spectra[0]]
    for current in spectra[1:]:
        previous = tracked[-1]
        prediction = 2 * previous - tracked[-2] if len(tracked) > 1 else previous
        cost = np.abs(prediction[:, None] - current[None, :])
        rows, cols = linear_sum_assignment(cost)
        ordered = np.empty_like(current)
        ordered[rows] = current[cols]
        tracked.append(ordered)
    return np.array(tracked)


def _nearest(spectrum: np.ndarray, target: complex) -> complex:
    return complex(spectrum[np.argmin(np.abs(spectrum - target))])


def flutter_search_upper(section: BridgeSection) -> float:
    """The default end [m/s] of `flutter_point`'s sweep: FLUTTER_SEARCH_FACTOR times the
    section's static divergence speed (quartic C).

    Raises
    ------
    InvalidParameterError
        The section never diverges, so there is nothing to derive the end from.
    """
    try:
        return FLUTTER_SEARCH_FACTOR * divergence_speed(ControlledSection(section))
    except CriticalSpeedNotFoundError:
        raise InvalidParameterError(
            "upper: the section's static stiffness never becomes singular, so the end of "
            "the flutter search cannot follow from its divergence speed; give upper [m/s]"
        ) from None


def flutter_point(section: BridgeSection, *, lower: float = 1.0, upper: float | None = None,
                  step: float = 0.5) -> FlutterPoint:
    """Lowest wind speed at which a complex mode becomes unstable (quartic C).

    The spectrum is swept from `lower` to `upper` in steps `step` with branch tracking; the
    first oscillatory branch whose real part rises above STABILITY_TOL is bisected to
    `SPEED_RTOL`, each bisection point continuing the branch from the bracket.

    Parameters
    ----------
    section : BridgeSection
    lower, upper, step : float
        Sweep range and resolution [m/s]; ``upper`` None: `flutter_search_upper` (twice the
        section's static divergence speed).

    Only oscillatory crossings count; for the first instability of any kind (a closed loop,
    say) use `first_unstable_speed`.

    Raises
    ------
    CriticalSpeedNotFoundError
        No oscillatory mode crosses in [lower, upper] (the message gives both).
    UnstableAtLowerSpeedError
        A mode is already unstable at `lower`.
    """
    if upper is None:
        upper = flutter_search_upper(section)
    _check_range(lower, upper, step)

    def matrix(u):
        return state_matrix(section, u)

    speeds = np.arange(lower, upper + 0.5 * step, step)
    branches = track_eigenvalues([np.linalg.eigvals(matrix(u)) for u in speeds])
    real = branches.real
    if not is_stable(branches[0]):
        raise UnstableAtLowerSpeedError(f"already unstable at the lower speed {lower} m/s")
    for k in range(len(speeds) - 1):
        crossing = (real[k] <= STABILITY_TOL) & (real[k + 1] > STABILITY_TOL)
        oscillatory = np.abs(branches[k + 1].imag) > REAL_EIGENVALUE_TOL * np.abs(branches[k + 1])
        candidates = np.flatnonzero(crossing & oscillatory & (branches[k + 1].imag > 0.0))
        if candidates.size:
            j = candidates[np.argmax(real[k + 1, candidates])]
            return _bisect_branch(matrix, speeds[k], branches[k, j], speeds[k + 1],
                                  branches[k + 1, j])
    raise CriticalSpeedNotFoundError(
        f"no oscillatory mode becomes unstable between {lower} and {upper} m/s"
    )


def _bisect_branch(matrix, u_lo, lam_lo, u_hi, lam_hi) -> FlutterPoint:
    while u_hi - u_lo > SPEED_RTOL * u_hi:
        u_mid = 0.5 * (u_lo + u_hi)
        lam_mid = _nearest(np.linalg.eigvals(matrix(u_mid)), 0.5 * (lam_lo + lam_hi))
        if lam_mid.real <= STABILITY_TOL:
            u_lo, lam_lo = u_mid, lam_mid
        else:
            u_hi, lam_hi = u_mid, lam_mid
    return FlutterPoint(speed=float(0.5 * (u_lo + u_hi)),
                        frequency=float(abs(0.5 * (lam_lo + lam_hi).imag)))


def first_unstable_speed(spectrum_at: Callable[[float], np.ndarray], *, lower: float,
                         upper: float, step: float) -> FlutterPoint:
    """Lowest wind speed at which any eigenvalue reaches the closed right half-plane.

    For a system whose instability may be flutter or divergence (a closed loop, say): the
    spectral abscissa max Re(spectrum_at(U)) is swept and its first sign change bisected to
    `SPEED_RTOL`. The returned frequency is |Im| of the crossing eigenvalue (0 for a real
    one, i.e. divergence).

    Parameters
    ----------
    spectrum_at : callable
        U [m/s] -> array of eigenvalues.
    lower, upper, step : float
        Sweep range and resolution [m/s]; the system must be stable at `lower`.

    Raises
    ------
    UnstableAtLowerSpeedError
        Unstable already at `lower`.
    CriticalSpeedNotFoundError
        Stable up to `upper`.

    Notes
    -----
    "Unstable" is `is_stable` False, Re > `STABILITY_TOL`, so that an exact zero eigenvalue
    (a conserved mode of a spectrum given from elsewhere) does not decide stability by the
    sign of its rounding.
    """
    _check_range(lower, upper, step)

    def abscissa(u):
        spectrum = np.asarray(spectrum_at(u))
        j = int(np.argmax(spectrum.real))
        return spectrum[j]

    if abscissa(lower).real > STABILITY_TOL:
        raise UnstableAtLowerSpeedError(f"already unstable at the lower speed {lower} m/s")
    previous = lower
    for u in np.arange(lower + step, upper + 0.5 * step, step):
        if abscissa(u).real > STABILITY_TOL:
            u_lo, u_hi = previous, float(u)
            while u_hi - u_lo > SPEED_RTOL * u_hi:
                u_mid = 0.5 * (u_lo + u_hi)
                if abscissa(u_mid).real <= STABILITY_TOL:
                    u_lo = u_mid
                else:
                    u_hi = u_mid
            crossing = abscissa(u_hi)
            return FlutterPoint(speed=float(0.5 * (u_lo + u_hi)),
                                frequency=float(abs(crossing.imag)))
        previous = float(u)
    raise CriticalSpeedNotFoundError(f"stable on [{lower}, {upper}] m/s")


def _static_aero_stiffness(model, steady_theodorsen: float) -> np.ndarray:
    """K_static per unit U^2: the aerodynamic stiffness with q' = 0 and C = C(0).

    On a section with a derivative table the (h, alpha) block is the rational fit's at
    omega = 0 with either approximation: omega = 0 lies beyond every table
    (`models.tabulated_aero`).
    """
    aero = model.aero
    static = aero.stiffness - steady_theodorsen * np.outer(aero.circulation,
                                                           aero.downwash_displacement)
    if model.deck_loads is not None:
        static[:2, :2] = model.deck_loads.static_stiffness()
    return static


def divergence_speed(controlled: ControlledSection, *, approximation: str = "quartic",
                     rack_stiffness=None) -> float:
    """Torsional divergence speed [m/s]: lowest U with det(K + K_r + U^2 K_static) = 0.

    Parameters
    ----------
    controlled : ControlledSection
        The section and its ports: pinion radius and mounting, as in `models.linearize`
        (used only with `rack_stiffness`), the wind from the front. A mounting's masses count
        only with `rack_stiffness`: without a spring nothing holds a ground anchor to the
        section statically, and a proof mass (carried by the deck) follows its pivot,
        x_a = z_p, storing no energy, so it changes nothing.
    approximation : {"quartic", "exact"}
        C(0) of the Table 1 quartic (0.99592), by default the divergence of the state-space
        plant of `models.linearize` (`ControlledSection`, Notes), or the exact C(0) = 1.
    rack_stiffness : float or sequence of float, optional
        Springs on the racks [N/m], one per port (a scalar for all): the static part
        K0 = lim s Y(s) of networks with a pole at s = 0. The loop u = -Y y gives the static
        force u = -K0 (rack displacement), i.e. K_r = B_u diag(K0) dy/dq'
        (`models.plant.stiffness_with_rack_springs`). A network with finite Y(0) exerts no
        static force, so it leaves the divergence speed where it is.

    Raises
    ------
    InvalidParameterError
        A bad approximation or rack stiffness, not a ControlledSection, or one with
        ``reverse_wind`` True.
    CriticalSpeedNotFoundError
        The static stiffness never becomes singular.

    Notes
    -----
    With the mounting "hinge" K_r is a hinge spring r^2 K0 on each flap. With a mass the
    spring K0 runs from the rack to the anchor, held by k_a: the anchor coordinate carries
    no aerodynamic load, so eliminating it statically leaves the rack spring
    K0 k_a / (K0 + k_a) of the two in series on inertial ground, or, on a proof mass (k_a to
    the pivot), between the rack and the pivot: the hinge spring r^2 K0 k_a / (K0 + k_a).
    """
    steady = _steady_theodorsen(approximation)
    c = check_controlled(controlled, function="divergence_speed")
    if rack_stiffness is None:
        # its stiffness is the structure's alone
        model = _model(c.section, DEFAULT_PINION_RADIUS, PAPER_MOUNTING)
        stiffness = np.array(model.stiffness)
    else:
        model = _model(c.section, c.pinion_radius, c.mounting)
        stiffness = stiffness_with_rack_springs(model, _rack_springs(rack_stiffness, model))
    return _static_divergence_speed(model, stiffness, steady)


def _steady_theodorsen(approximation: str) -> float:
    """C(0) of `approximation`: 1 for "exact", the Table 1 quartic's 0.99592 for "quartic"."""
    if approximation not in ("quartic", "exact"):
        raise InvalidParameterError(
            f"approximation must be 'quartic' or 'exact', got {approximation!r}"
        )
    return 1.0 if approximation == "exact" else float(theodorsen_quartic(np.array([0.0]))[0].real)


def _static_divergence_speed(model, stiffness: np.ndarray, steady_theodorsen: float) -> float:
    """Lowest U [m/s] with det(stiffness + U^2 K_static(model)) = 0 (`divergence_speed`).

    Raises
    ------
    CriticalSpeedNotFoundError
        The static stiffness never becomes singular.
    """
    K_static = _static_aero_stiffness(model, steady_theodorsen)
    # det(K + U^2 Ks) = 0  <=>  -K^-1 Ks v = v / U^2.
    mu = np.linalg.eigvals(-np.linalg.solve(stiffness, K_static))
    positive = [m.real for m in mu if abs(m.imag) <= 1e-12 * abs(m) and m.real > 0.0]
    if not positive:
        raise CriticalSpeedNotFoundError("the static stiffness never becomes singular")
    return float(1.0 / math.sqrt(max(positive)))


def _rack_springs(rack_stiffness, model) -> np.ndarray:
    """`rack_stiffness` as one value >= 0 N/m per port of `model`."""
    springs = np.atleast_1d(np.asarray(rack_stiffness, dtype=float))
    if springs.size == 1:
        springs = np.full(len(model.ports), springs[0])
    if springs.shape != (len(model.ports),) or not np.all(np.isfinite(springs)) \
            or np.any(springs < 0.0):
        raise InvalidParameterError(
            f"rack_stiffness must be one finite value >= 0 N/m or one per port "
            f"({len(model.ports)}), got {rack_stiffness!r}")
    return springs


def _neutral_point(model, start: FlutterPoint, *, xtol: float, stiffness=dynamic_stiffness):
    """Solve det Z(j omega; U, C(omega b / U)) = 0 for real (U, omega), from `start`.

    The determinant method at neutral stability, where the exact C(k) is defined; shared by the
    open loop (`flutter_point_exact`) and the closed loop (`models.closed_loop`).

    Parameters
    ----------
    model : AeroelasticModel
    start : FlutterPoint
        Initial (U [m/s], omega [rad/s]).
    xtol : float
        Relative step tolerance of scipy's hybr.
    stiffness : callable
        (model, U, omega, C) -> Z, ndarray (n, n) complex; the open-loop
        `models.plant.dynamic_stiffness` by default.

    Returns
    -------
    scipy.optimize.OptimizeResult
        ``x`` = (U, omega); the caller decides whether it is acceptable. ``success`` is False
        also when an iterate leaves U > 0, omega >= 0 (where C(k) is not defined), with ``x``
        that iterate.

    Notes
    -----
    Z is scaled by diag(K)^-1/2 on both sides (K the structural stiffness) so that the
    determinant is dimensionless and of order one.
    """
    scale = 1.0 / np.sqrt(np.diag(model.stiffness))

    def residual(x):
        speed, frequency = x
        if not (speed > 0.0 and frequency >= 0.0):
            raise _OutsideDomain(np.array(x, dtype=float))
        c_value = theodorsen(np.array([frequency * model.half_chord / speed]))[0]
        Z = stiffness(model, speed, frequency, c_value)
        det = np.linalg.det(scale[:, None] * Z * scale[None, :])
        return [det.real, det.imag]

    try:
        return root(residual, [start.speed, start.frequency], method="hybr",
                    options={"xtol": xtol})
    except _OutsideDomain as outside:
        return OptimizeResult(x=outside.point, success=False,
                              message=f"the iteration left U > 0, omega >= 0 at "
                                      f"{outside.point.tolist()}")


class _OutsideDomain(Exception):
    """An iterate of `_neutral_point` with U <= 0 or omega < 0 (C(k) needs k >= 0)."""

    def __init__(self, point: np.ndarray):
        super().__init__(point)
        self.point = point


def flutter_point_exact(section: BridgeSection, *, initial: FlutterPoint | None = None,
                        xtol: float = 1e-12) -> FlutterPoint:
    """Flutter speed and frequency with the exact Theodorsen function C(k).

    Solves det Z(j omega; U, C(omega b / U)) = 0 for real (U, omega) (the determinant method
    at neutral stability, where C(k) is defined), started from the quartic-C flutter point.
    Z is scaled by diag(K)^-1/2 on both sides so the determinant is dimensionless.

    On a section with a derivative table the deck block is the table's interpolant
    (`models.tabulated_aero`; structural damping is in Z as always).

    Raises
    ------
    ModelError
        The iteration does not converge to a neutral point.
    OutsideTableError
        With a derivative table, a neutral point whose reduced velocity lies outside the
        table's range (it would rest on the rational fit assumed there).
    """
    if not isinstance(section, BridgeSection):
        raise InvalidParameterError(
            f"section must be a BridgeSection, got {type(section).__name__}")
    start = initial or flutter_point(section)
    return _open_loop_flutter_exact(_open_loop_model(section, PAPER_MOUNTING), start, xtol=xtol)


def _open_loop_flutter_exact(model, start: FlutterPoint, *, xtol: float) -> FlutterPoint:
    """`flutter_point_exact` of the open loop of `model` (an AeroelasticModel), from `start`."""
    solution = _neutral_point(model, start, xtol=xtol)
    speed, frequency = solution.x
    if not solution.success or speed <= 0.0 or frequency <= 0.0:
        raise ModelError(f"exact-C flutter iteration failed: {solution.message}")
    if model.deck_loads is not None and not model.deck_loads.covers(speed, frequency):
        lo, hi = model.deck_loads.table.reduced_velocity_range
        raise OutsideTableError(
            f"the frequency-domain flutter point ({speed:.6g} m/s, {frequency:.6g} rad/s) has "
            f"reduced velocity {model.deck_loads.reduced_velocity(speed, frequency):.6g}, "
            f"outside the flutter-derivative table's range [{lo:g}, {hi:g}]")
    logger.debug("exact flutter: %s (from %s)", solution.x, start)
    return FlutterPoint(speed=float(speed), frequency=float(frequency))
