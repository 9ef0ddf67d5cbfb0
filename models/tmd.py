"""Tuned mass dampers at the hinge lines: a section's proof masses with no network.

A deck can carry one inertial reference, a mass; hung from the deck on a spring and a damper
it is also the standard passive flutter countermeasure, a tuned mass damper (TMD). The TMD
baseline of a proof-mass design (a `models.Mounting` of far side "proof", `models.plant`) is
the same masses on the same suspensions at the same hinge lines with no network, so that a
flap design's loop u = -Y y with Y = 0 is the TMD with its flaps free. With the flaps locked to
the deck instead (the deck a flat plate carrying the flaps' mass), the free flaps' own
dynamics, which may help or hurt, are gone; both variants are offered, and the better of the
two is the baseline.

Flaps "free": `models.plant.open_loop_model` of the section on the proof masses without its
ports, i.e. the
proof-mass plant's matrices with no network (its state matrix is `linearize`'s A exactly).

Flaps "locked": the constraint beta = gamma = 0 (the flaps move with the deck). With q = T q_r,
T the columns of the identity kept (h, alpha and the masses' x_a), Lagrange's equations of the
constrained system have T^T M T, T^T C T, T^T K T and the loads T^T F_aero(T q_r): the rows
and columns of the flap coordinates removed from every matrix, the aerodynamic ones included
(what remains, the loads on h and alpha due to h and alpha, is thin-aerofoil theory of the
whole chord as one flat plate). The flaps' mass stays in m, S_alpha and I_alpha, and the
masses hang from the same hinge lines c_l b, c_t b as with free flaps.

The critical speeds of either variant follow from the existing analysis: the spectra
``np.linalg.eigvals(tmd_state_matrix(controlled, U, flaps=...))`` in `models.first_unstable_speed`
(`tmd_critical_speed`), its continuation to the exact C(k) (`tmd_flutter_point_exact`, the
determinant method of `models.flutter_point_exact`), and the static divergence
(`tmd_divergence_speed`; a TMD stores no energy statically, so free flaps give
`models.divergence_speed` and locked flaps the flap-locked plate's).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .aero import AeroCoefficients
from .analysis import (FLUTTER_SEARCH_FACTOR, CriticalSpeedNotFoundError, FlutterPoint,
                       _open_loop_flutter_exact, _static_divergence_speed, _steady_theodorsen,
                       first_unstable_speed)
from .controlled import ControlledSection, check_controlled
from .exceptions import InvalidParameterError
from .plant import (AeroelasticModel, _check_wind_speed, _frozen, _state_space_coefficients,
                    _state_space_matrices, open_loop_model)

__all__ = ["TMD_FLAPS", "tmd_model", "tmd_state_matrix", "tmd_state_matrix_coefficients",
           "tmd_critical_speed",
           "tmd_divergence_speed", "tmd_flutter_point_exact"]

#: The flap variants of the TMD baseline: the flaps free on their hinges (the proof-mass
#: loop with Y = 0) or locked to the deck (beta = gamma = 0).
TMD_FLAPS = ("free", "locked")

#: The flap coordinates that locking removes.
_FLAP_COORDINATES = ("beta", "gamma")

def _check_section(controlled) -> ControlledSection:
    check_controlled(controlled, function="the TMD models")
    section, mounting = controlled.section, controlled.mounting
    if not mounting.is_proof_mass:
        raise InvalidParameterError(
            f"controlled.mounting: expected a models.Mounting of far side 'proof' (the TMDs' "
            f"masses and suspensions), found {mounting!r}")
    if not (section.has_le_flap or section.has_te_flap):
        raise InvalidParameterError(
            "section has no flap (both flap chords are 0), so no hinge line carries a TMD")
    return controlled


def _check_flaps(flaps) -> str:
    if not isinstance(flaps, str) or flaps not in TMD_FLAPS:
        raise InvalidParameterError(f"flaps must be one of {TMD_FLAPS}, got {flaps!r}")
    return flaps


def tmd_model(controlled: ControlledSection, *, flaps: str) -> AeroelasticModel:
    """The wind-independent matrices of the section with TMDs at its hinge lines.

    Parameters
    ----------
    controlled : ControlledSection
        A section with at least one flap, on a mounting of far side "proof": its `anchor`
        gives m_a [kg/m], omega_a [rad/s] and zeta_a of each TMD, one per flap's hinge line.
        With no network the pinion radius plays no part; the wind from the front only.
    flaps : {"free", "locked"}
        The flaps free on their hinges, or locked to the deck (module docstring).

    Returns
    -------
    AeroelasticModel
        Coordinates ``h, alpha[, beta][, gamma], anchor_le[, anchor_te]`` (no ``beta``,
        ``gamma`` with locked flaps); no ports (``ports`` (), `port_velocity` (0, n),
        `port_force` (n, 0)): no network.

    Raises
    ------
    InvalidParameterError
        Not a ControlledSection, one with ``reverse_wind`` True, a mounting that is not proof
        masses, no flap, or `flaps` not in `TMD_FLAPS`.
    """
    _check_section(controlled)
    flaps = _check_flaps(flaps)
    model = open_loop_model(controlled)
    if flaps == "locked":
        model = _locked(model)
    n = len(model.coordinates)
    return dataclasses.replace(model, ports=(), port_velocity=_frozen(np.zeros((0, n))),
                               port_force=_frozen(np.zeros((n, 0))))  # no network


def _locked(model: AeroelasticModel) -> AeroelasticModel:
    """`model` with beta = gamma = 0: T^T (.) T of every matrix (module docstring)."""
    keep = [k for k, name in enumerate(model.coordinates) if name not in _FLAP_COORDINATES]

    def restricted(array):
        """Rows (and, for a square matrix, columns) of `array` on the kept coordinates."""
        array = np.asarray(array)
        return _frozen(array[np.ix_(keep, keep)] if array.ndim == 2 else array[keep])

    aero = AeroCoefficients(**{field.name: restricted(getattr(model.aero, field.name))
                               for field in dataclasses.fields(AeroCoefficients)})
    return dataclasses.replace(
        model, dofs=tuple(name for name in model.dofs if name not in _FLAP_COORDINATES),
        mass=restricted(model.mass), damping=restricted(model.damping),
        stiffness=restricted(model.stiffness), aero=aero)


def tmd_state_matrix(controlled: ControlledSection, wind_speed: float, *,
                     flaps: str) -> np.ndarray:
    """State matrix A(U) of the section with its TMDs (quartic C), open loop.

    Parameters
    ----------
    controlled, flaps
        As in `tmd_model`.
    wind_speed : float
        U [m/s] > 0.

    Returns
    -------
    ndarray, shape (N, N)
        States: the coordinates of `tmd_model`, their rates, four lag states (and a derivative
        table's deck lags, `models.linearize`). With free flaps this is the A of
        `models.linearize(controlled, U)`, the proof-mass plant with Y = 0.

    Raises
    ------
    InvalidParameterError
        As `tmd_model`, or a bad wind speed.
    """
    wind_speed = _check_wind_speed(wind_speed)
    return _state_space_matrices(tmd_model(controlled, flaps=flaps),
                                 wind_speed)[0]


def tmd_state_matrix_coefficients(controlled: ControlledSection, *, flaps: str) -> tuple:
    """(A_0, A_1, A_2) with `tmd_state_matrix`(controlled, U, ...) = A_0 + U A_1 + U^2 A_2
    for every U (quartic C): the polynomial the exact crossing test takes.

    Parameters
    ----------
    controlled, flaps
        As in `tmd_model`.

    Raises
    ------
    InvalidParameterError
        As `tmd_model`.
    """
    A, _, _ = _state_space_coefficients(tmd_model(controlled, flaps=flaps))
    return tuple(_frozen(Ak) for Ak in A)


def tmd_divergence_speed(controlled: ControlledSection, *, flaps: str,
                         approximation: str = "quartic") -> float:
    """Static divergence speed [m/s] of the section with its TMDs (`models.divergence_speed`).

    A TMD follows its pivot statically (x_a = z_p, no energy in its suspension), so with free
    flaps this is the bare section's divergence speed, and with locked flaps the flap-locked
    plate's.

    Parameters
    ----------
    controlled, flaps
        As in `tmd_model`.
    approximation : {"quartic", "exact"}
        C(0) of the Table 1 quartic or the exact C(0) = 1.

    Raises
    ------
    InvalidParameterError
        As `tmd_model`, or a bad approximation.
    CriticalSpeedNotFoundError
        The static stiffness never becomes singular.
    """
    steady = _steady_theodorsen(approximation)
    model = tmd_model(controlled, flaps=flaps)
    return _static_divergence_speed(model, np.array(model.stiffness), steady)


def tmd_critical_speed(controlled: ControlledSection, *, flaps: str,
                       lower: float = 1.0, upper: float | None = None,
                       step: float = 0.5) -> FlutterPoint:
    """The lowest wind speed at which the section with its TMDs loses stability (quartic C).

    `models.first_unstable_speed` on the spectra of `tmd_state_matrix`: flutter (frequency
    > 0) or divergence (frequency 0), whichever comes first.

    Parameters
    ----------
    controlled, flaps
        As in `tmd_model`.
    lower, upper, step : float
        Sweep range and resolution [m/s]; ``upper`` None:
        `models.analysis.FLUTTER_SEARCH_FACTOR` times `tmd_divergence_speed` (quartic), as
        `models.flutter_search_upper` for the bare section.

    Raises
    ------
    InvalidParameterError
        As `tmd_model`, or a bad range.
    CriticalSpeedNotFoundError, UnstableAtLowerSpeedError
        As `models.first_unstable_speed`.
    """
    model = tmd_model(controlled, flaps=flaps)
    if upper is None:
        upper = FLUTTER_SEARCH_FACTOR * _static_divergence_speed(
            model, np.array(model.stiffness), _steady_theodorsen("quartic"))

    def spectrum(wind_speed):
        return np.linalg.eigvals(_state_space_matrices(model, wind_speed)[0])

    return first_unstable_speed(spectrum, lower=lower, upper=upper, step=step)


#: The exact-C iteration's relative step tolerance, as `models.flutter_point_exact`'s default.
EXACT_XTOL = 1e-12


def tmd_flutter_point_exact(controlled: ControlledSection, *, flaps: str,
                            initial: FlutterPoint | None = None) -> FlutterPoint:
    """Flutter speed [m/s] and frequency [rad/s] of the section with its TMDs, exact C(k).

    det Z(j omega; U, C(omega b / U)) = 0 for real (U, omega) on `tmd_model`'s matrices (as
    `models.flutter_point_exact`), started from `initial` or from `tmd_critical_speed`.

    Parameters
    ----------
    controlled, flaps
        As in `tmd_model`.
    initial : FlutterPoint, optional
        Start (U [m/s], omega [rad/s]) of the iteration.

    Raises
    ------
    InvalidParameterError
        As `tmd_model`.
    CriticalSpeedNotFoundError
        The first instability (quartic C) is static divergence, not flutter: see
        `tmd_divergence_speed`.
    ModelError, OutsideTableError
        As `models.flutter_point_exact`.
    """
    model = tmd_model(controlled, flaps=flaps)
    start = initial or tmd_critical_speed(controlled, flaps=flaps)
    if start.frequency <= 0.0:
        raise CriticalSpeedNotFoundError(
            f"the TMD's first instability at {start.speed:.6g} m/s is static divergence, not "
            f"flutter (tmd_divergence_speed gives it)")
    return _open_loop_flutter_exact(model, start, xtol=EXACT_XTOL)
