"""The linear aeroelastic plant of the section at one wind speed, with its controller ports.

Equations of motion, paper eqs (1)-(4) with the loads (5)-(9) (errata E2):

    M q'' + C q' + K q = F_aero + B_u u,
    F_aero = -(M_a q'' + U D_a q' + U^2 K_a q) + U w (C Q),   Q = r^T q' + U d^T q,

where C Q is the Theodorsen function acting on the downwash Q: in the time domain its quartic
approximation of Table 1 (four lag states), in the frequency domain optionally the exact C(k).

Controller ports (paper Section 3, errata E4). Each flap carries a pinion of radius r on its
hinge; the rack meshing with it runs vertically to a passive network grounded in the inertial
frame. The rack velocity, which the network senses, is

    y_l = h' + c_l b alpha' - r beta',   y_t = h' + c_t b alpha' - r gamma',

and u_l, u_t are the forces the networks exert on the racks. A network of admittance Y closes
the loop as u = -Y(s) y, so a plain damper (Y = c > 0) takes power c y^2 out of the structure:
this is the sign convention of `synth` (S = (I + P K)^-1 with K = diag(Y_l, Y_t)). The paper's
force-velocity law F = Y v is F = -u, and its flap torque r F = -r u.

Coupling options:

- "paper": the network acts only through the torque -r u on its flap (K = r Y, Section 3);
- "grounded": the network, grounded in the inertial frame, also pushes on the deck at the pivot;
  by virtual work the generalised force is (dy/dq')^T u, i.e. u on h and c b u on alpha besides
  the flap torque. This loop is collocated: y = (dy/dq') q' and B_u = (dy/dq')^T.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import control
import numpy as np

from .aero import AeroCoefficients, aero_coefficients, aero_matrix
from .exceptions import InvalidParameterError
from .parameters import BridgeSection
from .structure import (ALL_DOFS, damping_matrix, degrees_of_freedom, mass_matrix,
                        stiffness_matrix)
from .theodorsen import quartic_realization, theodorsen, theodorsen_quartic
from .validation import check_frequencies, check_positive

__all__ = ["COUPLINGS", "DEFAULT_PINION_RADIUS", "AeroelasticModel", "aeroelastic_model",
           "linearize", "state_matrix", "frequency_response_exact", "dynamic_stiffness"]

#: Names of the controller couplings (errata E4).
COUPLINGS = ("paper", "grounded")

#: The paper's optimal pinion radius r [m] (Section 4), used when none is given.
DEFAULT_PINION_RADIUS = 0.4868

_PORTS = (("le", "beta"), ("te", "gamma"))
#: Wind from the other side is the same wind on the mirrored deck (x -> -x): heave is
#: unchanged, pitch changes sign, and the flaps exchange roles (a clockwise TE flap is seen
#: as an anticlockwise LE flap). Map of (coordinate, sign) from a real to a mirrored coordinate.
_MIRROR = {"h": ("h", 1.0), "alpha": ("alpha", -1.0), "beta": ("gamma", 1.0),
           "gamma": ("beta", 1.0)}


def _check_wind_speed(wind_speed: float) -> float:
    return check_positive(wind_speed, "wind_speed", unit="m/s")


def _check_options(pinion_radius: float, coupling: str) -> None:
    check_positive(pinion_radius, "pinion_radius", unit="m")
    if coupling not in COUPLINGS:
        raise InvalidParameterError(f"coupling must be one of {COUPLINGS}, got {coupling!r}")


@dataclass(frozen=True)
class AeroelasticModel:
    """Wind-independent matrices of the section over its coordinates `dofs`.

    Attributes
    ----------
    dofs : tuple of str
        Coordinates present, a sub-sequence of ("h", "alpha", "beta", "gamma").
    ports : tuple of str
        Controller ports present, "le" and/or "te".
    mass, damping, stiffness : ndarray (n, n)
        Structural M, C, K of eqs (1)-(4).
    aero : AeroCoefficients
        Aerodynamic coefficients restricted to `dofs`.
    port_velocity : ndarray (p, n)
        dy/dq': row k gives the rack velocity of port k from q'.
    port_force : ndarray (n, p)
        B_u: generalised forces per unit rack force, for the chosen coupling.
    half_chord : float
        b [m].
    """

    dofs: tuple
    ports: tuple
    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    aero: AeroCoefficients
    port_velocity: np.ndarray
    port_force: np.ndarray
    half_chord: float


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.array(array, dtype=float)
    array.flags.writeable = False
    return array


@functools.lru_cache(maxsize=512)
def _cached_model(section: BridgeSection, pinion_radius: float,
                  coupling: str) -> AeroelasticModel:
    return _build_model(section, pinion_radius, coupling)


def aeroelastic_model(section: BridgeSection, *, pinion_radius: float = DEFAULT_PINION_RADIUS,
                      coupling: str = "paper") -> AeroelasticModel:
    """Collect the structural, aerodynamic and port matrices of `section`.

    Parameters
    ----------
    section : BridgeSection
    pinion_radius : float
        r [m], radius of both pinions.
    coupling : {"paper", "grounded"}
        How the network forces enter (module docstring, errata E4).
    """
    if not isinstance(section, BridgeSection):
        raise InvalidParameterError(
            f"section must be a BridgeSection, got {type(section).__name__}"
        )
    _check_options(pinion_radius, coupling)
    # Sweeps over wind speed ask for the same wind-independent matrices many times.
    return _cached_model(section, float(pinion_radius), coupling)


def _build_model(section: BridgeSection, pinion_radius: float,
                 coupling: str) -> AeroelasticModel:
    dofs = degrees_of_freedom(section)
    keep = [ALL_DOFS.index(name) for name in dofs]
    b = section.deck.half_chord
    full = aero_coefficients(b, section.deck.air_density, section.le_hinge, section.te_hinge)
    aero = AeroCoefficients(
        mass=_frozen(full.mass[np.ix_(keep, keep)]),
        damping=_frozen(full.damping[np.ix_(keep, keep)]),
        stiffness=_frozen(full.stiffness[np.ix_(keep, keep)]),
        circulation=_frozen(full.circulation[keep]),
        downwash_rate=_frozen(full.downwash_rate[keep]),
        downwash_displacement=_frozen(full.downwash_displacement[keep]),
    )
    hinges = {"le": section.le_hinge, "te": section.te_hinge}
    ports = tuple(port for port, flap in _PORTS if flap in dofs)
    velocity = np.zeros((len(ports), len(dofs)))
    for row, port in enumerate(ports):
        flap = dict(_PORTS)[port]
        velocity[row, dofs.index("h")] = 1.0
        velocity[row, dofs.index("alpha")] = hinges[port] * b
        velocity[row, dofs.index(flap)] = -pinion_radius
    if coupling == "grounded":
        force = velocity.T.copy()
    else:
        force = np.zeros_like(velocity.T)
        for row, port in enumerate(ports):
            flap = dofs.index(dict(_PORTS)[port])
            force[flap, row] = velocity[row, flap]
    return AeroelasticModel(dofs=dofs, ports=ports, mass=_frozen(mass_matrix(section)),
                            damping=_frozen(damping_matrix(section)),
                            stiffness=_frozen(stiffness_matrix(section)), aero=aero,
                            port_velocity=_frozen(velocity), port_force=_frozen(force),
                            half_chord=b)


def _state_space_matrices(model: AeroelasticModel, wind_speed: float):
    """(A, B, C) of the first-order form x = (q, q', lag states) at wind speed U."""
    n, p = len(model.dofs), len(model.ports)
    U, b, aero = wind_speed, model.half_chord, model.aero
    lag_a, lag_b, lag_c, lag_d = (np.atleast_2d(m) for m in quartic_realization())
    n_lag = lag_a.shape[0]
    lag_b = lag_b.reshape(n_lag, 1)
    lag_c = lag_c.reshape(1, n_lag)
    lag_d = float(np.asarray(lag_d).ravel()[0])
    # Q = r^T q' + U d^T q (eq. (6)); C Q = lag_c x_a + lag_d Q.
    q_of_pos = U * aero.downwash_displacement.reshape(1, n)
    q_of_vel = aero.downwash_rate.reshape(1, n)
    w = U * aero.circulation.reshape(n, 1)
    total_mass = model.mass + aero.mass
    force_pos = -(model.stiffness + U**2 * aero.stiffness) + lag_d * w @ q_of_pos
    force_vel = -(model.damping + U * aero.damping) + lag_d * w @ q_of_vel
    force_lag = w @ lag_c
    inv_mass = np.linalg.inv(total_mass)
    rate = U / b  # the quartic is a function of s_hat = s b / U (Table 1)
    A = np.zeros((2 * n + n_lag, 2 * n + n_lag))
    A[:n, n:2 * n] = np.eye(n)
    A[n:2 * n, :n] = inv_mass @ force_pos
    A[n:2 * n, n:2 * n] = inv_mass @ force_vel
    A[n:2 * n, 2 * n:] = inv_mass @ force_lag
    A[2 * n:, :n] = rate * lag_b @ q_of_pos
    A[2 * n:, n:2 * n] = rate * lag_b @ q_of_vel
    A[2 * n:, 2 * n:] = rate * lag_a
    B = np.zeros((2 * n + n_lag, p))
    B[n:2 * n, :] = inv_mass @ model.port_force
    C = np.zeros((p, 2 * n + n_lag))
    C[:, n:2 * n] = model.port_velocity
    return A, B, C


def state_matrix(section: BridgeSection, wind_speed: float) -> np.ndarray:
    """State matrix A(U) of the uncontrolled section (quartic C), any flap configuration.

    States: the coordinates of `degrees_of_freedom(section)`, their rates, four lag states.
    """
    wind_speed = _check_wind_speed(wind_speed)
    return _state_space_matrices(aeroelastic_model(section), wind_speed)[0]


def _mirror_map(section: BridgeSection) -> tuple[np.ndarray, np.ndarray]:
    """Signed permutations from real to mirrored coordinates (n x n) and ports (p x p)."""
    real = degrees_of_freedom(section)
    mirrored = degrees_of_freedom(section.mirrored())
    T = np.zeros((len(real), len(real)))
    for col, name in enumerate(real):
        image, sign = _MIRROR[name]
        T[mirrored.index(image), col] = sign
    real_ports = [port for port, flap in _PORTS if flap in real]
    mirror_ports = [port for port, flap in _PORTS if flap in mirrored]
    swap = {"le": "te", "te": "le"}
    Pi = np.zeros((len(real_ports), len(real_ports)))
    for col, port in enumerate(real_ports):
        Pi[mirror_ports.index(swap[port]), col] = 1.0
    return T, Pi


def linearize(section: BridgeSection, wind_speed: float, *,
              pinion_radius: float = DEFAULT_PINION_RADIUS, coupling: str = "paper",
              reverse_wind: bool = False) -> control.StateSpace:
    """The plant from rack forces to rack velocities at wind speed U (quartic C(s b/U)).

    Parameters
    ----------
    section : BridgeSection
        Must have at least one flap (otherwise there is no port; use `state_matrix`).
    wind_speed : float
        U [m/s] > 0.
    pinion_radius : float
        r [m].
    coupling : {"paper", "grounded"}
        Errata E4, see the module docstring.
    reverse_wind : bool
        Wind from the other side: the mirrored deck, its coordinates and ports mapped back to
        the real ones (states keep their physical meaning; port "le" stays the real LE flap).

    Returns
    -------
    control.StateSpace
        States ``h, alpha[, beta][, gamma]``, their ``*_dot``, and ``lag_1..lag_4``;
        inputs ``force_le``/``force_te`` [N/m]; outputs ``rack_velocity_le``/``_te`` [m/s].
        The loop with networks Y_l, Y_t is closed as u = -diag(Y_l, Y_t) y.
    """
    wind_speed = _check_wind_speed(wind_speed)
    if not isinstance(reverse_wind, (bool, np.bool_)):
        raise InvalidParameterError(f"reverse_wind must be a bool, got {reverse_wind!r}")
    model = aeroelastic_model(section, pinion_radius=pinion_radius, coupling=coupling)
    if not model.ports:
        raise InvalidParameterError(
            "section has no flap (both flap chords are 0), so the plant has no controller port"
        )
    if reverse_wind:
        mirrored = aeroelastic_model(section.mirrored(), pinion_radius=pinion_radius,
                                     coupling=coupling)
        A, B, C = _state_space_matrices(mirrored, wind_speed)
        T, Pi = _mirror_map(section)
        n = T.shape[0]
        Tx = np.eye(A.shape[0])
        Tx[:n, :n] = T
        Tx[n:2 * n, n:2 * n] = T
        # x_mirror = Tx x and u_mirror = Pi u, y = Pi^T y_mirror (T, Pi orthogonal).
        A, B, C = Tx.T @ A @ Tx, Tx.T @ B @ Pi, Pi.T @ C @ Tx
    else:
        A, B, C = _state_space_matrices(model, wind_speed)
    n_lag = A.shape[0] - 2 * len(model.dofs)
    states = (list(model.dofs) + [f"{name}_dot" for name in model.dofs]
              + [f"lag_{k + 1}" for k in range(n_lag)])
    return control.ss(A, B, C, np.zeros((C.shape[0], B.shape[1])), states=states,
                      inputs=[f"force_{port}" for port in model.ports],
                      outputs=[f"rack_velocity_{port}" for port in model.ports],
                      name=f"bridge_U{wind_speed:g}".replace(".", "_"))


def dynamic_stiffness(model: AeroelasticModel, wind_speed: float, omega: float,
                      theodorsen_value: complex) -> np.ndarray:
    """Z(j omega) = -omega^2 M + j omega C + K - G(j omega), with G of `models.aero.aero_matrix`.

    With `theodorsen_value` the exact C(k) at k = omega b / U, Z(j omega) q = B_u u is the exact
    frequency-domain form of the equations of motion (module docstring).
    """
    structural = -omega**2 * model.mass + 1j * omega * model.damping + model.stiffness
    return structural - aero_matrix(model.aero, wind_speed, omega, theodorsen_value)


def frequency_response_exact(section: BridgeSection, wind_speed: float, omega, *,
                             pinion_radius: float = DEFAULT_PINION_RADIUS,
                             coupling: str = "paper", approximation: str = "exact") -> np.ndarray:
    """P(j omega) from rack forces to rack velocities with the exact C(k) (or the quartic).

    Parameters
    ----------
    omega : array_like
        Frequencies [rad/s], > 0: a non-empty 1-D array, or a scalar for one.
    approximation : {"exact", "quartic"}
        "quartic" evaluates the Table 1 approximation in the same formula, which must equal
        `linearize`'s frequency response (a consistency check of the two constructions).

    Returns
    -------
    ndarray, shape (len(omega), p, p), complex
    """
    wind_speed = _check_wind_speed(wind_speed)
    omega = check_frequencies(omega)
    if approximation not in ("exact", "quartic"):
        raise InvalidParameterError(
            f"approximation must be 'exact' or 'quartic', got {approximation!r}"
        )
    model = aeroelastic_model(section, pinion_radius=pinion_radius, coupling=coupling)
    if not model.ports:
        raise InvalidParameterError("section has no flap, so the plant has no controller port")
    k = omega * model.half_chord / wind_speed
    values = theodorsen(k) if approximation == "exact" else theodorsen_quartic(k)
    response = np.empty((omega.size, len(model.ports), len(model.ports)), dtype=complex)
    for index, (w, c_value) in enumerate(zip(omega, values)):
        Z = dynamic_stiffness(model, wind_speed, w, c_value)
        response[index] = 1j * w * model.port_velocity @ np.linalg.solve(Z, model.port_force)
    return response
