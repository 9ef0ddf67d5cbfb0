"""The section with its rack-and-pinion networks connected, with the exact Theodorsen C(k).

The networks close the loop u = -K(s) y of `models.plant` (module docstring there): y are the
rack velocities [m/s], u the forces the networks exert on the racks [N per metre of span], and
K(s) their admittance [N s/m], given as a python-control LTI object with the springs to ground
apart (`NetworkAdmittance`: K(s) = diag(K_j) / s + K0(s)), so that models never depends on how
a network was designed and checks no coefficients of its own (synth.PassiveCompensator gives
both parts: ``springs`` and ``remainder().to_statespace()``).

With the exact C(k) the plant has no finite state space, so the closed loop is studied in the
frequency domain. Substituting u = -K(j omega) y, y = j omega G q into Z(j omega) q = B_u u
(G = dy/dq', B_u the generalised forces per unit rack force) gives the closed-loop dynamic
stiffness

    Z_cl(j omega) = Z(j omega) + j omega B_u K(j omega) G,

neutral stability is det Z_cl(j omega; U) = 0 for real (U, omega), and the sensitivity at the
plant input is S(j omega) = (I + P(j omega) K(j omega))^-1.

On a section with a flutter-derivative table the table's interpolant is the exact counterpart
of C(k) for the deck block, its rational fit that of the quartic (`models.tabulated_aero`):
"exact" here means the table wherever the reduced velocity lies in its range.

References
----------
Zhao, Limebeer & Graham, "Modelling and Control of a Suspended-Span Bridge Section": the
equations of motion (1)-(9), the quartic C of Table 1 (eq. (10), errata E1) and the index (11).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import control
import numpy as np
from scipy.optimize import minimize_scalar

from .analysis import FlutterPoint, _neutral_point, divergence_speed
from .exceptions import InvalidParameterError
from .controlled import ControlledSection, check_controlled
from .plant import (AeroelasticModel, _check_wind_speed, _model, _plant_matrices,
                    dynamic_stiffness, frequency_response_exact)
from .theodorsen import theodorsen, theodorsen_quartic
from .validation import check_frequencies, check_per_port

__all__ = ["NetworkAdmittance", "closed_loop_poles", "closed_loop_stiffness",
           "closed_loop_critical_speed_exact", "closed_loop_sensitivity_peak",
           "EXACT_SPEED_RTOL"]

logger = logging.getLogger(__name__)

#: How far [relative] the exact-C closed-loop neutral point may lie from the quartic-C start
#: before it is taken for another mode's: the quartic's C differs from C(k) by < 0.5%, so the
#: crossings it predicts move by far less than 5%.
EXACT_SPEED_RTOL = 0.05

#: A start frequency below this [rad/s] is a real crossing (static divergence):
#: `models.first_unstable_speed` reports |Im| = 0 exactly for a real eigenvalue, and an
#: oscillatory crossing of this deck has omega ~ 0.1-10 rad/s.
STATIC_FREQUENCY_TOL = 1e-9

#: Step tolerance of the neutral-point iteration (scipy's hybr `xtol`, relative): as
#: `models.flutter_point_exact`, 1e-12 of ~50 m/s is far below any comparison the studies make.
NEUTRAL_POINT_XTOL = 1e-12

#: Frequency grid [rad/s] of the sensitivity peak: 800 log points over 1e-3..1e3 rad/s space
#: successive points by 1.7%, resolving every peak of the deck (structural modes 0.4-3 rad/s,
#: flap modes ~30 rad/s, the lag networks' corners ~0.01-1 rad/s); the best grid point is then
#: polished by a bounded scalar search between its neighbours.
PEAK_GRID = np.logspace(-3, 3, 800)
PEAK_GRID.flags.writeable = False


@dataclass(frozen=True)
class NetworkAdmittance:
    """K(s) = diag(K_1, ..., K_m) / s + K0(s): the rack networks, one channel per port.

    Parameters
    ----------
    admittance : control.StateSpace or control.TransferFunction
        K0(s), m inputs (the rack velocities y [m/s]) and m outputs (the forces u [N per metre
        of span]), continuous time: the networks without their springs to ground, so finite
        at s = 0 (a state space is proper by construction). Any m x m LTI object of
        python-control; it is kept as a control.StateSpace (control.ss). It may couple the
        channels; a set of separate networks is diagonal (e.g.
        synth.PassiveCompensator.remainder().to_statespace()).
    springs : sequence of float, optional
        K_j [N/m per metre of span], the spring to ground on rack j, lim s K_jj(s) of the whole
        network (synth.PassiveCompensator.springs); default none. They act on the rack
        displacements, so the loop needs no integrator state for them.

    Raises
    ------
    InvalidParameterError
        `admittance` is not a continuous-time python-control LTI object with as many inputs
        as outputs, or `springs` is not one finite real number per channel.

    Notes
    -----
    Channel j is the j-th port of `models.linearize` (``force_le`` then ``force_te`` on a
    section with both flaps). Nothing here checks passivity; the coefficients are
    python-control's and whoever made them (synth) validated them.
    """

    admittance: control.StateSpace
    springs: tuple = ()

    def __post_init__(self):
        if not isinstance(self.admittance, (control.StateSpace, control.TransferFunction)):
            raise InvalidParameterError(
                f"network admittance: expected a python-control StateSpace or TransferFunction, "
                f"found {type(self.admittance).__name__}")
        if not control.isctime(self.admittance):
            raise InvalidParameterError(
                f"network admittance: expected a continuous-time system, found dt = "
                f"{self.admittance.dt}")
        m = self.admittance.ninputs
        if self.admittance.noutputs != m:
            raise InvalidParameterError(
                f"network admittance: expected as many outputs as inputs (one force per rack "
                f"velocity), found {self.admittance.noutputs} outputs and {m} inputs")
        springs = check_per_port(np.zeros(m) if len(self.springs) == 0 else self.springs,
                                 "network springs", ports=m, unit="N/m")
        object.__setattr__(self, "admittance", control.ss(self.admittance))
        object.__setattr__(self, "springs", tuple(float(k) for k in springs))

    @property
    def n_channels(self) -> int:
        """m, the number of networks (ports)."""
        return self.admittance.ninputs

    def frequency_response(self, omega) -> np.ndarray:
        """K(j omega) = diag(springs) / (j omega) + K0(j omega).

        Parameters
        ----------
        omega : array_like, shape (k,)
            Angular frequencies [rad/s], finite and > 0 (with springs K(0) is infinite).

        Returns
        -------
        ndarray, complex, shape (k, m, m)
            Admittances [N s/m].

        Raises
        ------
        InvalidParameterError
            `omega` is not a non-empty finite 1-D array of positive frequencies
            (`models.validation.check_frequencies`).
        """
        return self._response(check_frequencies(omega))

    def _response(self, w: np.ndarray) -> np.ndarray:
        A, B, C, D = (np.asarray(X, dtype=float) for X in (self.admittance.A, self.admittance.B,
                                                           self.admittance.C, self.admittance.D))
        s = 1j * w
        K = np.broadcast_to(D.astype(complex), (w.size, *D.shape)).copy()
        if A.shape[0]:
            # C (s I - A)^-1 B at every s at once
            pencil = s[:, None, None] * np.eye(A.shape[0]) - A
            K += C @ np.linalg.solve(pencil, np.broadcast_to(B, (w.size, *B.shape)))
        return K + np.diag(self.springs)[None, :, :] / s[:, None, None]


def _checked_model(controlled, network, *, function: str,
                   reverse_wind: bool = False) -> AeroelasticModel:
    """The section's model, checked to have ports and one network channel per port (the
    reverse wind only if `function` builds it)."""
    c = check_controlled(controlled, function=function, reverse_wind=reverse_wind)
    if not isinstance(network, NetworkAdmittance):
        raise InvalidParameterError(
            f"network: expected a models.NetworkAdmittance, found {type(network).__name__}")
    model = _model(c.section, c.pinion_radius, c.mounting)
    if not model.ports:
        raise InvalidParameterError(
            "section: expected at least one flap (a controller port), found both flap chords 0")
    if network.n_channels != len(model.ports):
        raise InvalidParameterError(
            f"network: expected one channel per port ({len(model.ports)}: "
            f"{', '.join(model.ports)}), found {network.n_channels}")
    return model


def _is_real(value) -> bool:
    return not isinstance(value, bool) and isinstance(value, (int, float, np.integer, np.floating))


def _check_approximation(approximation: str) -> None:
    if approximation not in ("exact", "quartic"):
        raise InvalidParameterError(
            f"approximation: expected 'exact' or 'quartic', found {approximation!r}")


def _closed_loop_stiffness_at(model: AeroelasticModel, network: NetworkAdmittance,
                              wind_speed: float, omega: float, theodorsen_value: complex,
                              approximation: str = "exact") -> np.ndarray:
    """Z_cl(j omega) at one frequency, C = `theodorsen_value`, a table's deck block by
    `approximation` (`models.plant.dynamic_stiffness`; no validation)."""
    Z = dynamic_stiffness(model, wind_speed, omega, theodorsen_value,
                          approximation=approximation)
    K = network._response(np.array([omega]))[0]
    # u = -K y with y = j omega G q moves B_u u to the left-hand side of Z q = B_u u.
    return Z + 1j * omega * model.port_force @ K @ model.port_velocity


def _network_state_space(network: NetworkAdmittance):
    """(A0, B0, C0, D0) of K0, the network without its springs, as numpy arrays."""
    K0 = network.admittance
    return tuple(np.asarray(X, dtype=float) for X in (K0.A, K0.B, K0.C, K0.D))


def closed_loop_poles(controlled: ControlledSection, network: NetworkAdmittance,
                      wind_speed: float) -> np.ndarray:
    """Eigenvalues of the section with its networks connected, quartic C (Table 1).

    Parameters
    ----------
    controlled : ControlledSection
        A section with at least one flap, its pinion radius r [m], its mounting (where the
        networks' far sides are attached, `models.plant`, masses included) and the wind's
        direction (`models.linearize`; with the reverse wind channel j stays the real port j).
    network : NetworkAdmittance
        One channel per port of the section: K0(s) and the springs K_j on the racks.
    wind_speed : float
        U [m/s] > 0.

    Returns
    -------
    ndarray, complex, shape (n_plant + n_network,)
        The closed-loop eigenvalues [rad/s], in no particular order: n_plant = 2 n + 4 states
        of `models.linearize` (n coordinates, four lag states) and n_network, the states of
        K0 (``network.admittance.nstates``). No eigenvalue stands for the springs.

    Raises
    ------
    InvalidParameterError
        Not a ControlledSection, a bad network or wind speed.

    Notes
    -----
    The network is K(s) = diag(K_j) / s + K0(s) (`NetworkAdmittance`: the springs
    K_j = lim s K_jj(s) apart, K0 with finite K0(0)). The rack velocity is y = G q'
    (G = dy/dq', `models.plant`), so K_j / s acting on y_j is K_j (G q)_j: a spring on the rack
    displacement G q. The loop u = -K(s) y is thus

        u = -diag(K_j) G q - K0(s) y.

    The first term is static in q; moved to the left of M q'' + C q' + K_s q = B_u u + F_aero
    it turns the structural stiffness into K_s + B_u diag(K_j) G, exactly the K_r of
    `models.divergence_speed(rack_stiffness=...)`. With the plant (A, B, C) of `linearize`
    rebuilt with that stiffness (x' = A x + B u, y = C x), and K0 the state space
    z' = A0 z + B0 y, K0 y = C0 z + D0 y of ``network.admittance``, the remaining loop
    u = -(C0 z + D0 y) gives

        [x']   [A - B D0 C   -B C0] [x]
        [z'] = [B0 C          A0  ] [z],

    whose eigenvalues are returned. Realising K_j / s by an integrator instead would add a
    state w_j with w_j' = y_j, i.e. w_j - (G q)_j conserved, and an eigenvalue exactly 0 per
    spring that carries no information about stability; this form has none, and since the
    springs come apart from K0 no tolerance decides which poles are springs.
    """
    model = _checked_model(controlled, network, function="closed_loop_poles", reverse_wind=True)
    wind_speed = _check_wind_speed(wind_speed)
    c = controlled
    A, B, C, _ = _plant_matrices(c.section, wind_speed, c.pinion_radius, c.mounting,
                                 c.reverse_wind, springs=np.array(network.springs))
    A0, B0, C0, D0 = _network_state_space(network)
    closed = np.block([[A - B @ D0 @ C, -B @ C0], [B0 @ C, A0]])
    logger.debug("closed loop at %g m/s: %d plant and %d network states (%s)", wind_speed,
                 A.shape[0], A0.shape[0], ", ".join(model.ports))
    return np.linalg.eigvals(closed)


def closed_loop_stiffness(controlled: ControlledSection, network: NetworkAdmittance,
                          wind_speed: float, omega, *,
                          approximation: str = "exact") -> np.ndarray:
    """Closed-loop dynamic stiffness Z_cl(j omega) = Z(j omega) + j omega B_u K(j omega) G.

    Parameters
    ----------
    controlled : ControlledSection
        A section with at least one flap, its pinion radius r [m] and mounting (where the
        networks' far sides are attached, errata E4, `models.plant`); the wind from the
        front only.
    network : NetworkAdmittance
        One channel per port of the section.
    wind_speed : float
        U [m/s] > 0.
    omega : array_like, shape (k,)
        Frequencies [rad/s], finite and > 0.
    approximation : {"exact", "quartic"}
        C(k) exactly (Hankel functions) or by the Table 1 quartic, k = omega b / U; on a section
        with a derivative table, the deck block by the table or by its rational fit (the
        table's exact counterpart, `models.tabulated_aero`).

    Returns
    -------
    ndarray, complex, shape (k, n, n)
        Generalised force per unit coordinate amplitude over the coordinates of
        `models.degrees_of_freedom(section)`, then the masses' if any (N/m, N, N m per
        unit h or x_a [m] or angle [rad], per metre of span). With the networks connected,
        the harmonic equations of motion (1)-(9) read Z_cl(j omega) q = 0.

    Raises
    ------
    InvalidParameterError
        Not a ControlledSection (or one with ``reverse_wind`` True), a bad network, wind
        speed, frequency or approximation.

    Notes
    -----
    Z(j omega) = -omega^2 M + j omega C + K - G_aero(j omega) is the open-loop dynamic
    stiffness (`models.plant.dynamic_stiffness`, eqs (1)-(9)); u = -K(j omega) y with the
    rack velocities y = j omega G q gives the network term j omega B_u K G, with
    G = dy/dq' and B_u the generalised forces per unit rack force.
    """
    model = _checked_model(controlled, network, function="closed_loop_stiffness")
    wind_speed = _check_wind_speed(wind_speed)
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    if omega.ndim != 1 or not np.all(np.isfinite(omega)) or np.any(omega <= 0.0):
        raise InvalidParameterError(
            f"omega: expected a 1-D array of finite frequencies > 0 rad/s, found {omega!r}")
    _check_approximation(approximation)
    k = omega * model.half_chord / wind_speed
    values = theodorsen(k) if approximation == "exact" else theodorsen_quartic(k)
    return np.array([_closed_loop_stiffness_at(model, network, wind_speed, w, c_value,
                                               approximation)
                     for w, c_value in zip(omega, np.atleast_1d(values))])


def closed_loop_critical_speed_exact(controlled: ControlledSection,
                                     network: NetworkAdmittance, *, start_speed: float,
                                     start_frequency: float, xtol: float = NEUTRAL_POINT_XTOL,
                                     speed_rtol: float = EXACT_SPEED_RTOL) -> FlutterPoint:
    """Closed-loop critical speed with the exact C(k), from the quartic-C crossing.

    Parameters
    ----------
    controlled : ControlledSection
        A section with at least one flap, its pinion radius r [m] and mounting (where the
        networks' far sides are attached, errata E4, `models.plant`); the wind from the
        front only.
    network : NetworkAdmittance
        One channel per port of the section.
    start_speed, start_frequency : float
        The quartic-C closed-loop crossing [m/s, rad/s] (e.g. from `models.first_unstable_speed`
        on the closed-loop eigenvalues); a frequency below `STATIC_FREQUENCY_TOL` is a real
        crossing, i.e. static divergence.
    xtol : float
        Relative step tolerance of the neutral-point iteration (scipy hybr).
    speed_rtol : float
        Largest relative distance of the exact-C neutral point from the start, in speed and in
        frequency, for it to count as the same crossing.

    Returns
    -------
    FlutterPoint
        Speed [m/s] and frequency [rad/s] of the exact-C crossing; frequency 0 for static
        divergence. Both are nan when the iteration finds no neutral point within
        `speed_rtol` of the start (it failed, or converged to another mode's): then there is no
        exact-C counterpart of the quartic crossing nearby (logged at INFO with the solver's
        message), which is not a proof of stability.

    Raises
    ------
    InvalidParameterError
        Not a ControlledSection (or one with ``reverse_wind`` True), a bad network, start
        point or tolerance.
    CriticalSpeedNotFoundError
        Static case only: the static stiffness never becomes singular.

    Notes
    -----
    Static case: divergence with C(0) = 1 and the networks' springs to ground
    K_r = B_u diag(K_j) G (`NetworkAdmittance.springs`, zero for networks with finite K(0)), by
    `models.divergence_speed`. Oscillatory case: det Z_cl(j omega; U) = 0
    (`closed_loop_stiffness`, eqs (1)-(9) with u = -K y) solved for real (U, omega), Z_cl
    scaled on both sides by the inverse square root of the structural stiffness's diagonal,
    by the determinant iteration of `models.flutter_point_exact`.
    """
    model = _checked_model(controlled, network, function="closed_loop_critical_speed_exact")
    for name, value, expected, positive in (
            ("start_speed", start_speed, "a finite speed > 0 m/s", True),
            ("start_frequency", start_frequency, "a finite frequency >= 0 rad/s", False),
            ("xtol", xtol, "a finite number > 0", True),
            ("speed_rtol", speed_rtol, "a finite number > 0", True)):
        if (not _is_real(value) or not math.isfinite(value)
                or (value <= 0.0 if positive else value < 0.0)):
            raise InvalidParameterError(f"{name}: expected {expected}, found {value!r}")
    start_speed, start_frequency = float(start_speed), float(start_frequency)
    if start_frequency < STATIC_FREQUENCY_TOL:
        speed = divergence_speed(controlled, approximation="exact",
                                 rack_stiffness=np.array(network.springs))
        return FlutterPoint(speed=speed, frequency=0.0)

    def stiffness(model, wind_speed, omega, theodorsen_value):
        return _closed_loop_stiffness_at(model, network, wind_speed, omega, theodorsen_value)

    start = FlutterPoint(speed=start_speed, frequency=start_frequency)
    solution = _neutral_point(model, start, xtol=xtol, stiffness=stiffness)
    speed, frequency = solution.x
    # The quartic is within 0.5% of C(k): a neutral point far from the quartic's belongs to
    # another mode, and is not this crossing.
    if (not solution.success or speed <= 0.0 or frequency <= 0.0
            or abs(speed / start_speed - 1.0) > speed_rtol
            or abs(frequency / start_frequency - 1.0) > speed_rtol):
        logger.info("no exact-C closed-loop neutral point near (%g m/s, %g rad/s): %s "
                    "(iteration ended at %s)", start_speed, start_frequency, solution.message,
                    solution.x)
        return FlutterPoint(speed=math.nan, frequency=math.nan)
    return FlutterPoint(speed=float(speed), frequency=float(frequency))


def closed_loop_sensitivity_peak(controlled: ControlledSection, network: NetworkAdmittance,
                                 wind_speed: float, *,
                                 approximation: str = "exact") -> tuple[float, float]:
    """sup_omega sigma_max(S(j omega)), S = (I + P(j omega) K(j omega))^-1, and where.

    Parameters
    ----------
    controlled : ControlledSection
        A section with at least one flap, its pinion radius r [m] and mounting (where the
        networks' far sides are attached, errata E4, `models.plant`); the wind from the
        front only.
    network : NetworkAdmittance
        One channel per port of the section.
    wind_speed : float
        U [m/s] > 0.
    approximation : {"exact", "quartic"}
        C(k) of P (`models.frequency_response_exact`). With "quartic" the peak is the
        H-infinity norm of the state-space sensitivity of `models.linearize` (to the accuracy
        of the search) when the loop is stable.

    Returns
    -------
    peak : float
        The largest singular value of S found (dimensionless; the paper's index (11) is its
        maximum over the wind speeds U_i).
    frequency : float
        Where it is attained [rad/s].

    Raises
    ------
    InvalidParameterError
        Not a ControlledSection (or one with ``reverse_wind`` True), a bad network, wind
        speed or approximation.

    Notes
    -----
    No state space exists for the exact C(k), so this is a grid maximum (`PEAK_GRID`, 800 log
    points over 1e-3..1e3 rad/s) polished by a bounded scalar search between the best grid
    point's neighbours; a peak narrower than the grid spacing (1.7%), or outside
    1e-3..1e3 rad/s, can be missed. It does not check closed-loop stability: for an unstable
    loop the value is a peak of sigma_max(S(j omega)), not a norm of a stable system.
    """
    model = _checked_model(controlled, network, function="closed_loop_sensitivity_peak")
    wind_speed = _check_wind_speed(wind_speed)
    _check_approximation(approximation)
    eye = np.eye(len(model.ports))

    def sigma(omega):
        omega = np.asarray(omega, dtype=float)
        P = frequency_response_exact(controlled, wind_speed, omega,
                                     approximation=approximation)
        K = network._response(omega)
        # sigma_max(S) = 1 / sigma_min(I + P K)
        return 1.0 / np.linalg.svd(eye + P @ K, compute_uv=False)[:, -1]

    grid = PEAK_GRID
    values = sigma(grid)
    j = int(np.argmax(values))
    lo, hi = grid[max(j - 1, 0)], grid[min(j + 1, grid.size - 1)]
    best = minimize_scalar(lambda w: -sigma([w])[0], bounds=(lo, hi), method="bounded",
                           options={"xatol": 1e-10 * hi})
    if -best.fun >= values[j]:
        return float(-best.fun), float(best.x)
    return float(values[j]), float(grid[j])
