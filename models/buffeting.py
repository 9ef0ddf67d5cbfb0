"""Buffeting: the random response of the section, with or without its networks, to vertical
turbulence, exactly (C(k), gust loads, von Karman spectrum) and by a rational state space.

Per metre of span and fully correlated along the span: the gust w(t) is the same on every
section of the deck, so these are the responses of a section (or of a deck whose modes are
uniform along a span much shorter than the turbulence's lateral scale). A spanwise coherence
coh(dy, omega) (e.g. Davenport's exp(-c omega dy / (2 pi U))) reduces the generalised gust force
of a mode of shape psi(y) by the joint acceptance int int psi psi coh dy dy' / (int psi dy)^2
< 1, most at high frequency: the RMS here are upper bounds, closest at the low frequencies of
heave and pitch, and most conservative for the 30 rad/s flap modes and for the short-wavelength
content of the network forces.

Exact (frequency domain): with the dynamic stiffness Z_cl(j omega) of models.closed_loop
(Z of models.plant with the networks' j omega B_u K G) and the gust-load vector F_g(omega)
(models.gust, per unit gust amplitude), q = Z_cl^-1 F_g w. The outputs are the coordinates
(heave h [m], pitch alpha, flap angles beta, gamma [rad]), each network's stroke (the
displacement across it, G q [m]), its force (Y(j omega) j omega G q [N/m]; the paper's F = Y v)
and the mean power it dissipates, E[F v] = int Re Y |v|^2 S_w d omega [W/m]. Variances are
int_0^inf |H(j omega)|^2 S_w(omega) d omega on a grid dense around every lightly damped pole.

Rational: the shaping filter (models.turbulence) -> the gust-load fit (models.gust, leading-edge
reference, which changes no spectrum) -> the plant with the quartic C (models.plant) and the
networks (springs as rack stiffness, the proper remainder realised, as models.closed_loop), and
the covariance from a Lyapunov equation; `simulate_buffeting` integrates the same system
exactly over each time step (Van Loan) driven by seeded white noise.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm, solve_continuous_lyapunov

from .closed_loop import NetworkAdmittance, _network_state_space
from .controlled import ControlledSection, check_controlled
from .exceptions import InvalidParameterError, ModelError
from .gust import fit_gust_loads, section_gust_loads
from .plant import (_state_space_matrices, aeroelastic_model, dynamic_stiffness, linearize,
                    open_loop_model)
from .structure import degrees_of_freedom
from .theodorsen import theodorsen
from .turbulence import TurbulenceParameters, shaping_filter, von_karman_spectrum
from .validation import check_positive

__all__ = ["BuffetingRMS", "UnstableLoopError", "buffeting_frequency_response",
           "buffeting_rms_exact", "buffeting_rms_rational", "buffeting_state_space",
           "simulate_buffeting", "frequency_grid"]

logger = logging.getLogger(__name__)

_COORDINATE_NAMES = {"h": "heave", "alpha": "pitch", "beta": "le_flap", "gamma": "te_flap"}

#: Points of the base logarithmic frequency grid [rad/s] from BASE_LOW to the top frequency.
BASE_POINTS = 1200
BASE_LOW = 1e-4
#: Points per lightly damped pole, equally spaced in the phase of its resonance
#: (omega = omega_d + |sigma| tan theta), which resolves a peak of any damping.
PEAK_POINTS = 161
#: The grid stops at TOP_FACTOR times the largest modal frequency (>= 60 rad/s); the von Karman
#: spectrum there is < 1e-4 of its peak and every response is past its last resonance.
TOP_FACTOR = 4.0
#: Modes with damping ratio below this (free flaps: ~1e-5, all aerodynamic) get a uniform band
#: of NEAR_UNDAMPED_POINTS over +-NEAR_UNDAMPED_BAND of their frequency as well.
NEAR_UNDAMPED = 1e-3
NEAR_UNDAMPED_BAND = 0.02
NEAR_UNDAMPED_POINTS = 4001


class UnstableLoopError(ModelError, ValueError):
    """The section (with its networks) is unstable at the wind speed asked: no stationary
    response exists."""


@dataclass(frozen=True)
class BuffetingRMS:
    """RMS responses at one wind speed [per metre of span].

    heave [m], pitch, le_flap, te_flap [rad] (None for an absent flap); per network (port order
    of the plant, "le" then "te"): stroke [m], network_force [N/m] (RMS) and power [W/m] (mean
    dissipated, >= 0 for a passive network).
    """

    heave: float
    pitch: float
    le_flap: float | None
    te_flap: float | None
    stroke: tuple
    network_force: tuple
    power: tuple

    def to_json_dict(self) -> dict:
        return {"heave": self.heave, "pitch": self.pitch, "le_flap": self.le_flap,
                "te_flap": self.te_flap, "stroke": list(self.stroke),
                "network_force": list(self.network_force), "power": list(self.power)}

    def values(self) -> np.ndarray:
        """Every number present, in a fixed order (for comparisons)."""
        flat = [self.heave, self.pitch, self.le_flap, self.te_flap, *self.stroke,
                *self.network_force, *self.power]
        return np.array([v for v in flat if v is not None], dtype=float)


def _setup(controlled, network):
    check_controlled(controlled, function="the buffeting responses")
    if network is None:
        return open_loop_model(controlled), None  # a proof mass stays (a TMD)
    if not isinstance(network, NetworkAdmittance):
        raise InvalidParameterError(
            f"network must be a models.NetworkAdmittance or None, got {type(network).__name__}")
    model = aeroelastic_model(controlled)
    if not model.ports:
        raise InvalidParameterError("network given but the section has no flap (no port)")
    if network.n_channels != len(model.ports):
        raise InvalidParameterError(
            f"network: expected one channel per port ({len(model.ports)}), found "
            f"{network.n_channels}")
    return model, network


def _padded_gust(section, model, wind_speed, omega, reference="mid_chord"):
    loads = section_gust_loads(section, wind_speed, omega, reference=reference)
    out = np.zeros((loads.shape[0], len(model.coordinates)), dtype=complex)
    out[:, :loads.shape[1]] = loads  # anchors follow the dofs and carry no air load
    return out


def buffeting_frequency_response(controlled: ControlledSection, wind_speed: float, omega, *,
                                 network: NetworkAdmittance | None = None) -> dict:
    """Exact transfer functions from the mid-chord gust w [m/s] to every output.

    Parameters
    ----------
    controlled : ControlledSection
        The section, its pinion radius and mounting, as in `models.linearize` (the wind from
        the front); without a network only a proof mass counts (a TMD).
    wind_speed : float
        U [m/s] > 0.
    omega : array_like, shape (m,)
        Frequencies [rad/s] > 0.
    network : NetworkAdmittance or None
        The networks on the ports (None: the open loop, flaps free; a proof mass is then a
        tuned mass damper, `models.plant.open_loop_model`).

    Returns
    -------
    dict of ndarray
        "coordinates" (m, n) [m or rad per m/s] over `model.coordinates`; "stroke", "velocity",
        "force" (m, p) per network [m, m/s, N/m per m/s]; "admittance" (m, p, p) K(j omega).
    """
    model, network = _setup(controlled, network)
    U = check_positive(wind_speed, "wind_speed", unit="m/s")
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    if omega.ndim != 1 or not np.all(np.isfinite(omega)) or np.any(omega <= 0.0):
        raise InvalidParameterError(f"omega must be finite frequencies > 0 rad/s, got {omega!r}")
    loads = _padded_gust(controlled.section, model, U, omega)
    C = np.atleast_1d(theodorsen(omega * model.half_chord / U))
    p = len(model.ports) if network is not None else 0
    Y = (network.frequency_response(omega) if network is not None
         else np.zeros((omega.size, 0, 0)))
    Z = dynamic_stiffness(model, U, omega, C)
    if p:
        Z = Z + (1j * omega[:, None, None] * model.port_force) @ Y @ model.port_velocity
    q = np.linalg.solve(Z, loads[..., None])[..., 0]
    stroke = q @ model.port_velocity.T if p else np.zeros((omega.size, 0), dtype=complex)
    velocity = 1j * omega[:, None] * stroke
    force = np.einsum("kij,kj->ki", Y, velocity)   # u = K(j omega) y at each frequency
    return {"coordinates": q, "stroke": stroke, "velocity": velocity, "force": force,
            "admittance": Y, "coordinate_names": model.coordinates, "ports": model.ports[:p]}


def buffeting_state_space(controlled: ControlledSection, wind_speed: float,
                          turbulence: TurbulenceParameters = TurbulenceParameters(), *,
                          network: NetworkAdmittance | None = None):
    """The rational closed loop driven by white noise: x' = A x + B n.

    Returns
    -------
    A, B : ndarray
        States: shaping filter, gust-load fit, plant (q, q', 4 lag states), network remainder.
        n is white noise of two-sided intensity `noise_intensity` (= pi).
    outputs : dict of ndarray
        Row blocks of output matrices on x: "coordinates" (n, N), "stroke", "velocity",
        "force" (p, N) per network.
    noise_intensity : float
    """
    model, network = _setup(controlled, network)
    U = check_positive(wind_speed, "wind_speed", unit="m/s")
    n = len(model.coordinates)
    filt = shaping_filter(U, turbulence)
    section = controlled.section
    fit = fit_gust_loads(section)
    Ag, Bg, Cg, Dg = fit.state_space(U)
    keep = [("h", "alpha", "beta", "gamma").index(d) for d in degrees_of_freedom(section)]
    Cg_n = np.zeros((n, Cg.shape[1]))
    Dg_n = np.zeros((n, 1))
    Cg_n[:len(keep)], Dg_n[:len(keep)] = Cg[keep], Dg[keep]
    if network is not None:
        springs = np.array(network.springs)
        plant = linearize(controlled, U)
        Ap, Bp, Cp = (np.asarray(m) for m in (plant.A, plant.B, plant.C))
        G = model.port_velocity
        Ap = Ap.copy()
        Ap[:, :n] -= Bp @ np.diag(springs) @ G  # u = -K G q: the springs on the racks
        A0, B0, C0, D0 = _network_state_space(network)
    else:
        Ap = _state_space_matrices(model, U)[0]   # open_loop_model's: a proof mass stays
        Bp = np.zeros((Ap.shape[0], 0))
        Cp = np.zeros((0, Ap.shape[0]))
        springs = np.zeros(0)
        G = np.zeros((0, n))
        A0, B0, C0, D0 = (np.zeros((0, 0)), np.zeros((0, 0)), np.zeros((0, 0)),
                          np.zeros((0, 0)))
    inv_mass = np.linalg.inv(model.mass + model.aero.mass)
    BF = np.zeros((Ap.shape[0], n))
    BF[n:2 * n] = inv_mass  # generalised gust forces enter the momentum equations
    nf, ng, npl, nz = filt.A.shape[0], Ag.shape[0], Ap.shape[0], A0.shape[0]
    N = nf + ng + npl + nz
    f, g, pl, z = (slice(0, nf), slice(nf, nf + ng), slice(nf + ng, nf + ng + npl),
                   slice(nf + ng + npl, N))
    A = np.zeros((N, N))
    A[f, f] = filt.A
    A[g, f] = Bg @ filt.C
    A[g, g] = Ag
    A[pl, f] = BF @ Dg_n @ filt.C
    A[pl, g] = BF @ Cg_n
    A[pl, pl] = Ap - Bp @ D0 @ Cp
    if nz:
        A[pl, z] = -Bp @ C0
        A[z, pl] = B0 @ Cp
        A[z, z] = A0
    B = np.zeros((N, 1))
    B[f] = filt.B
    out_q = np.zeros((n, N))
    out_q[:, nf + ng: nf + ng + n] = np.eye(n)
    stroke = G @ out_q
    velocity = np.zeros((G.shape[0], N))
    velocity[:, pl] = Cp
    force = np.diag(springs) @ stroke + D0 @ velocity if G.shape[0] else np.zeros((0, N))
    if nz:
        force[:, z] += C0
    outputs = {"coordinates": out_q, "stroke": stroke, "velocity": velocity, "force": force}
    return A, B, outputs, filt.noise_intensity


def _summary(model, network, variances, cross_power) -> BuffetingRMS:
    coordinates = dict(zip(model.coordinates, np.sqrt(variances["coordinates"])))
    p = 0 if network is None else len(model.ports)
    return BuffetingRMS(
        heave=float(coordinates["h"]), pitch=float(coordinates["alpha"]),
        le_flap=float(coordinates["beta"]) if "beta" in coordinates else None,
        te_flap=float(coordinates["gamma"]) if "gamma" in coordinates else None,
        stroke=tuple(float(v) for v in np.sqrt(variances["stroke"][:p])),
        network_force=tuple(float(v) for v in np.sqrt(variances["force"][:p])),
        power=tuple(float(v) for v in cross_power[:p]))


def buffeting_rms_rational(controlled: ControlledSection, wind_speed: float,
                           turbulence: TurbulenceParameters = TurbulenceParameters(), *,
                           network: NetworkAdmittance | None = None) -> BuffetingRMS:
    """RMS responses of the rational model by the Lyapunov equation A X + X A^T + pi B B^T = 0.

    Raises
    ------
    UnstableLoopError
        The rational closed loop has an eigenvalue with Re >= 0 at this wind speed.
    """
    model, network = _setup(controlled, network)
    A, B, outputs, intensity = buffeting_state_space(
        controlled, wind_speed, turbulence, network=network)
    growth = float(np.max(np.linalg.eigvals(A).real))
    if growth >= 0.0:
        raise UnstableLoopError(f"wind_speed {wind_speed} m/s: the loop is unstable (an "
                                f"eigenvalue with real part {growth:.3g} 1/s); no stationary "
                                f"buffeting response")
    X = solve_continuous_lyapunov(A, -intensity * B @ B.T)
    X = 0.5 * (X + X.T)
    variances = {key: np.einsum("ij,jk,ik->i", M, X, M) for key, M in outputs.items()}
    power = np.einsum("ij,jk,ik->i", outputs["force"], X, outputs["velocity"])
    return _summary(model, network, variances, power)


def frequency_grid(controlled: ControlledSection, wind_speed: float, *,
                   network: NetworkAdmittance | None = None) -> np.ndarray:
    """The integration grid [rad/s]: log-spaced from 1e-4 rad/s, dense round each pole of the
    rational closed loop (the exact loop's peaks lie within a fraction of their width)."""
    A, _, _, _ = buffeting_state_space(controlled, wind_speed, network=network)
    poles = np.linalg.eigvals(A)
    modal = poles[(poles.imag > 1e-6)]
    top = max(60.0, TOP_FACTOR * float(np.max(np.abs(modal.imag), initial=0.0)))
    grids = [np.geomspace(BASE_LOW, top, BASE_POINTS)]
    theta = np.linspace(-0.5 * math.pi, 0.5 * math.pi, PEAK_POINTS + 2)[1:-1]
    for pole in modal:
        if abs(pole.real) < 0.5 * pole.imag:  # a resonance, not an overdamped lag
            grids.append(pole.imag + abs(pole.real) * np.tan(theta))
        if abs(pole.real) < NEAR_UNDAMPED * pole.imag:
            # the exact-C pole may sit many widths from the quartic's: a uniform band
            grids.append(pole.imag * np.linspace(1 - NEAR_UNDAMPED_BAND, 1 + NEAR_UNDAMPED_BAND,
                                                 NEAR_UNDAMPED_POINTS))
    grid = np.unique(np.concatenate(grids))
    return grid[(grid >= BASE_LOW) & (grid <= top)]


def buffeting_rms_exact(controlled: ControlledSection, wind_speed: float,
                        turbulence: TurbulenceParameters = TurbulenceParameters(), *,
                        network: NetworkAdmittance | None = None, omega=None) -> BuffetingRMS:
    """RMS responses with the exact C(k), exact gust loads and the exact spectrum.

    The variance int_0^inf |H|^2 S_w d omega is integrated by the trapezoidal rule on
    `frequency_grid` (or `omega` [rad/s] if given); the loop must be stable (checked on the
    rational model's poles; the caller keeps U below the exact critical speed).

    Raises
    ------
    UnstableLoopError
        As `buffeting_rms_rational`.
    """
    model, network = _setup(controlled, network)
    if omega is None:
        A, _, _, _ = buffeting_state_space(controlled, wind_speed, turbulence, network=network)
        growth = float(np.max(np.linalg.eigvals(A).real))
        if growth >= 0.0:
            raise UnstableLoopError(f"wind_speed {wind_speed} m/s: the loop is unstable (an "
                                    f"eigenvalue with real part {growth:.3g} 1/s)")
        omega = frequency_grid(controlled, wind_speed, network=network)
    response = buffeting_frequency_response(controlled, wind_speed, omega, network=network)
    S = von_karman_spectrum(omega, wind_speed, turbulence)

    def integral(values):
        return np.trapezoid(values * S[:, None], omega, axis=0)

    variances = {key: integral(np.abs(response[key]) ** 2)
                 for key in ("coordinates", "stroke", "force")}
    # each network's mean power Re(conj(v_j) u_j), Re Y_j |v_j|^2 for separate networks
    power = integral(np.real(np.conj(response["velocity"]) * response["force"]))
    return _summary(model, network, variances, power)


def simulate_buffeting(controlled: ControlledSection, wind_speed: float,
                       turbulence: TurbulenceParameters = TurbulenceParameters(), *,
                       duration: float = 600.0, time_step: float = 0.02, seed: int = 0,
                       network: NetworkAdmittance | None = None) -> dict:
    """A seeded time history of the rational model in turbulence, started in its stationary
    distribution.

    The state is advanced exactly over each step: x_{k+1} = Phi x_k + xi_k with
    Phi = exp(A dt) and xi_k Gaussian of covariance int_0^dt e^{A s} pi B B^T e^{A^T s} ds
    (Van Loan's block exponential), drawn from np.random.default_rng(seed); x_0 is drawn from
    the Lyapunov covariance, so there is no start-up transient.

    Returns
    -------
    dict
        "time" (m,) [s]; "gust" (m,) [m/s] (the leading-edge gust); "coordinates" (m, n);
        "stroke", "force" (m, p); and the names of the coordinates and ports.
    """
    model, network = _setup(controlled, network)
    duration = check_positive(duration, "duration", unit="s")
    dt = check_positive(time_step, "time_step", unit="s")
    A, B, outputs, intensity = buffeting_state_space(
        controlled, wind_speed, turbulence, network=network)
    if float(np.max(np.linalg.eigvals(A).real)) >= 0.0:
        raise UnstableLoopError(f"wind_speed {wind_speed} m/s: the loop is unstable")
    N = A.shape[0]
    van_loan = expm(np.block([[-A, intensity * B @ B.T], [np.zeros((N, N)), A.T]]) * dt)
    Phi = van_loan[N:, N:].T
    Q = Phi @ van_loan[:N, N:]
    rng = np.random.default_rng(seed)
    noise_factor = _psd_factor(0.5 * (Q + Q.T))
    X = solve_continuous_lyapunov(A, -intensity * B @ B.T)
    steps = int(round(duration / dt))
    x = _psd_factor(0.5 * (X + X.T)) @ rng.standard_normal(N)
    draws = rng.standard_normal((steps, noise_factor.shape[1])) @ noise_factor.T
    states = np.empty((steps + 1, N))
    states[0] = x
    for i in range(steps):
        x = Phi @ x + draws[i]
        states[i + 1] = x
    shaping = shaping_filter(wind_speed, turbulence)
    gust = states[:, :shaping.A.shape[0]] @ shaping.C[0]
    p = 0 if network is None else len(model.ports)
    return {"time": dt * np.arange(steps + 1), "gust": gust,
            "coordinates": states @ outputs["coordinates"].T,
            "stroke": states @ outputs["stroke"][:p].T, "force": states @ outputs["force"][:p].T,
            "coordinate_names": model.coordinates, "ports": model.ports[:p]}


def _psd_factor(matrix: np.ndarray) -> np.ndarray:
    """F with F F^T = matrix for a symmetric positive semi-definite matrix (eigen-factor)."""
    values, vectors = np.linalg.eigh(matrix)
    return vectors * np.sqrt(np.clip(values, 0.0, None))
