"""The linear aeroelastic plant of the section at one wind speed, with its controller ports.

Equations of motion, paper eqs (1)-(4) with the loads (5)-(9) (errata E2):

    M q'' + C q' + K q = F_aero + B_u u,
    F_aero = -(M_a q'' + U D_a q' + U^2 K_a q) + U w (C Q),   Q = r^T q' + U d^T q,

where C Q is the Theodorsen function acting on the downwash Q: in the time domain its quartic
approximation of Table 1 (four lag states), in the frequency domain optionally the exact C(k).

A section with a flutter-derivative table (`BridgeSection.aerodynamics`) is a hybrid
(`models.tabulated_aero`): the (h, alpha) block of the loads, i.e. the deck's loads due to its
own heave and pitch, comes from the table (frequency domain, "exact") or from its rational fit
(time domain, "quartic": the Table 1 quartic plate plus a Roger correction whose polynomial
part joins the aerodynamic mass, damping and stiffness and whose N lags add 2 N states
``deck_lag_<l>_h``, ``deck_lag_<l>_alpha`` after the four quartic ones); every flap term stays
thin-aerofoil theory.

Controller ports (paper Section 3, errata E4). Each flap carries a pinion of radius r on its
hinge; the rack meshing with it runs vertically to a passive network whose far side is in the
inertial frame (the paper's case; other attachments below). The rack velocity, which the
network senses, is

    y_l = h' + c_l b alpha' - r beta',   y_t = h' + c_t b alpha' - r gamma',

and u_l, u_t are the forces the networks exert on the racks. A network of admittance Y closes
the loop as u = -Y(s) y, so a plain damper (Y = c > 0) takes power c y^2 out of the structure:
this is the sign convention of `synth` (S = (I + P K)^-1 with K = diag(Y_l, Y_t)). The paper's
force-velocity law F = Y v is F = -u, and its flap torque r F = -r u.

Mountings (where the network's far side is attached, `models.Mounting`, named by
`Mounting.name`):

- "paper" (far side "ground", ``deck_reaction=False``): the network acts only through the
  torque -r u on its flap (K = r Y, Section 3), the pinion's reaction on the deck left out;
- "ground" (far side "ground"): the network, grounded in the inertial frame, also pushes on the
  deck at the pivot; by virtual work the generalised force is (dy/dq')^T u, i.e. u on h and
  c b u on alpha besides the flap torque. This loop is collocated: y = (dy/dq') q' and
  B_u = (dy/dq')^T.
- "hinge": the far side is fixed to the deck itself at the flap hinge, so the network is a
  passive hinge impedance: it senses only the flap's rotation relative to the deck,
  y_l = -r beta', y_t = -r gamma', and by virtual work exerts only the torque -r u on its flap
  (B_u = (dy/dq')^T again, collocated). A spring K on the rack is then a hinge spring r^2 K.
- "anchor" and "proof": a mass per rack, below.

With every mounting a spring K_j on rack j (the static part lim s Y_j(s) of a network with a
pole at s = 0) exerts u = -K_j (G q)_j, so the structural stiffness gains B_u diag(K) G with
G = dy/dq' (`stiffness_with_rack_springs`).

Masses (`Mounting.anchor`, far side "anchor" or "proof", after Limebeer et al. 2011; the
paper's Sections 3 and 5 assume inertial ground; the network pushes the rack and so the deck at
the pivot, as with "ground"). Each port's network has its far side on an anchor of mass m_a per
metre of span, held by a suspension, a spring k_a = m_a omega_a^2 and a damper
c_a = 2 zeta_a m_a omega_a, to what carries it (the far side): the inertial frame ("anchor", a
compliant anchor), or the deck at the network's pivot ("proof": a proof mass, the one inertial
reference a deck can carry). Its displacement x_a
(inertial, positive in the direction of positive rack velocity) is one more coordinate,
appended after the structural ones as "anchor_le"/"anchor_te"; the air does not act on it.
The network senses the relative velocity y_rel = y - x_a' and exerts u on the rack and -u on
the anchor, so G gains -1 in the anchor column of its own port and, by virtual work,
B_u = G^T still.

The equations follow from Lagrange's equations with, per port p (hinge c_p = c_l or c_t),

    T = T_s + m_a x_a'^2 / 2,   V = V_s + k_a e_p^2 / 2,   R = R_s + c_a e_p'^2 / 2,
    e_p = x_a - z_p,   z_p = h + c_p b alpha   ("proof"),   z_p = 0   ("anchor"),

(T_s, V_s, R_s the structure's energies and dissipation function of eqs (1)-(4); z_p the pivot's
displacement, the deck-side attachment of the rack, which moves with the hinge line and not
with the flap) and the network's virtual work u^T (G delta q), G including the -1 on x_a. Writing
d_p = dz_p/dq (e_h + c_p b e_alpha, or 0), they give

    M q'' + (C_s + c_a sum_p s_p s_p^T) q' + (K_s + k_a sum_p s_p s_p^T) q = F_aero + G^T u,
    s_p = e_{x_a,p} - d_p,

so the anchor's own equation is m_a x_a'' + c_a e_p' + k_a e_p = -u and, on a proof mass, the
suspension force k_a e_p + c_a e_p' acts on the deck at the pivot (on h, and times c_p b on
alpha). With no air (U = 0) the energy E = T + V (T with the air's added mass) changes at the
rate dE/dt = -2 R + u^T y_rel, the second term the networks' power into the section
(-c |y_rel|^2 for dampers c).

Limits of a proof mass. Soft suspension and a heavy mass (k_a, c_a -> 0, m_a -> inf): x_a''
-> 0, the mass is an inertial reference, and the loop tends to the mounting "ground" (with the
mass's own modes tending to s = 0). Rigid suspension (omega_a -> inf at fixed m_a): e_p -> 0,
so y_rel -> -r beta' and the network's forces on rack and mass cancel on the deck: the
mounting "hinge" (a hinge impedance), with the masses m_a added to the deck at the hinge lines
(and the mass's own modes going to |s| ~ omega_a). Without networks a proof mass is a
tuned mass damper at the hinge line (`models.tmd`), and a ground anchor is connected to
nothing on the section (`open_loop_model` drops it).
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass

import control
import numpy as np
from scipy.linalg import block_diag

from .aero import AeroCoefficients, aero_coefficients, aero_matrix
from .controlled import DEFAULT_PINION_RADIUS, ControlledSection, check_controlled
from .exceptions import InvalidParameterError
from .mounting import PAPER_MOUNTING, Mounting
from .parameters import BridgeSection
from .structure import (ALL_DOFS, damping_matrix, degrees_of_freedom, mass_matrix,
                        stiffness_matrix)
from .tabulated_aero import APPROXIMATIONS, TabulatedDeckLoads, tabulated_deck_loads
from .theodorsen import quartic_realization, theodorsen, theodorsen_quartic
from .validation import check_frequencies, check_per_port, check_positive

__all__ = ["AeroelasticModel", "aeroelastic_model",
           "open_loop_model", "linearize", "state_matrix", "frequency_response_exact",
           "dynamic_stiffness", "stiffness_with_rack_springs", "PlantCoefficients",
           "plant_coefficients", "state_matrix_coefficients", "WIND_DEGREE"]

_PORTS = (("le", "beta"), ("te", "gamma"))
#: Wind from the other side is the same wind on the mirrored deck (x -> -x): heave is
#: unchanged, pitch changes sign, and the flaps exchange roles (a clockwise TE flap is seen
#: as an anticlockwise LE flap). Map of (coordinate, sign) from a real to a mirrored coordinate.
_MIRROR = {"h": ("h", 1.0), "alpha": ("alpha", -1.0), "beta": ("gamma", 1.0),
           "gamma": ("beta", 1.0), "anchor_le": ("anchor_te", 1.0),
           "anchor_te": ("anchor_le", 1.0)}


def _check_wind_speed(wind_speed: float) -> float:
    return check_positive(wind_speed, "wind_speed", unit="m/s")


@dataclass(frozen=True)
class AeroelasticModel:
    """Wind-independent matrices of the section over its coordinates `dofs`.

    Every matrix is over `coordinates` = `dofs` + `anchors` (n entries).

    Attributes
    ----------
    dofs : tuple of str
        Structural coordinates present, a sub-sequence of ("h", "alpha", "beta", "gamma").
    ports : tuple of str
        Controller ports present, "le" and/or "te".
    anchors : tuple of str
        Anchor coordinates x_a [m], "anchor_<port>" per flap's port, or () on inertial
        ground (`models.tmd`'s models keep them with no ports).
    mass, damping, stiffness : ndarray (n, n)
        Structural M, C, K of eqs (1)-(4) with the anchors' m_a on their diagonal and their
        suspensions' c_a S^T S, k_a S^T S (module docstring): block-diagonal on ground, coupled
        to h and alpha through each pivot on a proof mass.
    aero : AeroCoefficients
        Aerodynamic coefficients restricted to `dofs`, zero on the anchors.
    port_velocity : ndarray (p, n)
        G = dy/dq': row k gives the velocity port k's network senses from q'.
    port_force : ndarray (n, p)
        B_u: generalised forces per unit rack force, for the chosen mounting.
    half_chord : float
        b [m].
    deck_loads : TabulatedDeckLoads or None
        The (h, alpha) block of a section with a derivative table (`models.tabulated_aero`),
        None for a thin-aerofoil section. With it, `aero` is the thin-aerofoil coefficients
        with the polynomial part of the Roger correction added to their (h, alpha) block.
    """

    dofs: tuple
    ports: tuple
    anchors: tuple
    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    aero: AeroCoefficients
    port_velocity: np.ndarray
    port_force: np.ndarray
    half_chord: float
    deck_loads: TabulatedDeckLoads | None = None

    @property
    def coordinates(self) -> tuple:
        """`dofs` followed by `anchors`: the order of every matrix's rows and columns."""
        return self.dofs + self.anchors


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.array(array, dtype=float)
    array.flags.writeable = False
    return array


@functools.lru_cache(maxsize=512)
def _cached_model(section: BridgeSection, pinion_radius: float,
                  mounting: Mounting) -> AeroelasticModel:
    return _build_model(section, pinion_radius, mounting)


def aeroelastic_model(controlled: ControlledSection) -> AeroelasticModel:
    """Collect the structural, aerodynamic and port matrices of a controlled section.

    Parameters
    ----------
    controlled : ControlledSection
        The section, its pinion radius r [m] and its mounting (module docstring, errata E4);
        for the wind from the front (the model is wind-independent; `linearize` mirrors it
        for the reverse wind).

    Raises
    ------
    InvalidParameterError
        Not a ControlledSection, or one with ``reverse_wind`` True.
    """
    check_controlled(controlled, function="aeroelastic_model")
    return _model(controlled.section, controlled.pinion_radius, controlled.mounting)


def _model(section: BridgeSection, pinion_radius: float, mounting: Mounting) -> \
        AeroelasticModel:
    """`aeroelastic_model` of validated parts."""
    # Sweeps over wind speed ask for the same wind-independent matrices many times.
    return _cached_model(section, float(pinion_radius), mounting)


def _build_model(section: BridgeSection, pinion_radius: float,
                 mounting: Mounting) -> AeroelasticModel:
    dofs = degrees_of_freedom(section)
    ports = tuple(port for port, flap in _PORTS if flap in dofs)
    anchors = tuple(f"anchor_{port}" for port in ports) if mounting.has_mass else ()
    velocity = _port_velocity(section, dofs + anchors, ports, pinion_radius, mounting)
    if not mounting.deck_reaction:  # the paper's: the flap torque only
        force = np.zeros_like(velocity.T)
        for row, port in enumerate(ports):
            flap = dofs.index(dict(_PORTS)[port])
            force[flap, row] = velocity[row, flap]
    else:
        force = velocity.T.copy()  # virtual work: collocated ports
    mass, damping, stiffness = _structure_with_anchors(section, dofs + anchors, ports,
                                                       mounting)
    aero, deck_loads = _aero_on(section, dofs, len(anchors)), None
    if section.aerodynamics is not None:
        deck_loads = tabulated_deck_loads(section.aerodynamics.flutter_derivatives,
                                          half_chord=section.deck.half_chord,
                                          air_density=section.deck.air_density,
                                          lag_terms=section.aerodynamics.lag_terms)
        aero = _with_correction(aero, deck_loads)
    return AeroelasticModel(dofs=dofs, ports=ports, anchors=anchors, mass=_frozen(mass),
                            damping=_frozen(damping), stiffness=_frozen(stiffness),
                            aero=aero, port_velocity=_frozen(velocity),
                            port_force=_frozen(force), half_chord=section.deck.half_chord,
                            deck_loads=deck_loads)


def _with_correction(aero: AeroCoefficients, deck_loads: TabulatedDeckLoads) -> AeroCoefficients:
    """`aero` with the Roger correction's mass, damping and stiffness on its (h, alpha) block
    (h and alpha are always the first two coordinates)."""
    added = dict(zip(("mass", "damping", "stiffness"), deck_loads.correction_matrices()))

    def corrected(name):
        matrix = np.array(getattr(aero, name))
        matrix[:2, :2] += added[name]
        return _frozen(matrix)

    return dataclasses.replace(aero, **{name: corrected(name) for name in added})


def _pivot_displacement(section: BridgeSection, coordinates: tuple, port: str) -> np.ndarray:
    """d_p = dz_p/dq (n,): the displacement of port's pivot, the point c_p b of the hinge line
    that carries the pinion, along the rack, z_p = h + c_p b alpha."""
    hinge = {"le": section.le_hinge, "te": section.te_hinge}[port]
    pivot = np.zeros(len(coordinates))
    pivot[coordinates.index("h")] = 1.0
    pivot[coordinates.index("alpha")] = hinge * section.deck.half_chord
    return pivot


def _port_velocity(section: BridgeSection, coordinates: tuple, ports: tuple,
                   pinion_radius: float, mounting: Mounting) -> np.ndarray:
    """G = dy/dq' (p x n): what each port's network senses, for `mounting` (module docstring)."""
    velocity = np.zeros((len(ports), len(coordinates)))
    for row, port in enumerate(ports):
        if mounting.senses_pivot:  # the rack moves with the pivot; "hinge" senses it relatively
            velocity[row] = _pivot_displacement(section, coordinates, port)
        velocity[row, coordinates.index(dict(_PORTS)[port])] = -pinion_radius
        if f"anchor_{port}" in coordinates:  # relative to the anchor: y_rel = y - x_a'
            velocity[row, coordinates.index(f"anchor_{port}")] = -1.0
    return velocity


def _suspension_stretch(section: BridgeSection, coordinates: tuple, ports: tuple,
                        mounting: Mounting) -> np.ndarray:
    """S (a x n): row k is s_p = de_p/dq, the stretch of anchor k's suspension per unit q,
    e_p = x_a - z_p on a proof mass, x_a on ground (module docstring)."""
    anchors = [port for port in ports if f"anchor_{port}" in coordinates]
    stretch = np.zeros((len(anchors), len(coordinates)))
    for row, port in enumerate(anchors):
        if mounting.is_proof_mass:
            stretch[row] = -_pivot_displacement(section, coordinates, port)
        stretch[row, coordinates.index(f"anchor_{port}")] = 1.0
    return stretch


def _structure_with_anchors(section: BridgeSection, coordinates: tuple, ports: tuple,
                            mounting: Mounting):
    """(M, C, K) over `coordinates`: the structure's of eqs (1)-(4) and the anchors', m_a on
    each anchor's own coordinate, c_a S^T S and k_a S^T S of the suspensions' stretch S."""
    matrices = (mass_matrix(section), damping_matrix(section), stiffness_matrix(section))
    n_anchors = len(coordinates) - matrices[0].shape[0]
    if not n_anchors:
        return matrices
    anchor = mounting.anchor
    mass, damping, stiffness = (block_diag(matrix, np.zeros((n_anchors, n_anchors)))
                                for matrix in matrices)
    mass[-n_anchors:, -n_anchors:] = anchor.mass * np.eye(n_anchors)
    stretch = _suspension_stretch(section, coordinates, ports, mounting)
    return (mass, damping + anchor.damping * stretch.T @ stretch,
            stiffness + anchor.stiffness * stretch.T @ stretch)


def _aero_on(section: BridgeSection, dofs: tuple, n_anchors: int) -> AeroCoefficients:
    """The aerodynamic coefficients on `dofs`, padded with zeros for the anchors (no air)."""
    keep = [ALL_DOFS.index(name) for name in dofs]
    full = aero_coefficients(section.deck.half_chord, section.deck.air_density,
                             section.le_hinge, section.te_hinge)

    def square(matrix):
        return _frozen(block_diag(matrix[np.ix_(keep, keep)], np.zeros((n_anchors, n_anchors))))

    def vector(values):
        return _frozen(np.concatenate([values[keep], np.zeros(n_anchors)]))

    return AeroCoefficients(
        mass=square(full.mass), damping=square(full.damping), stiffness=square(full.stiffness),
        circulation=vector(full.circulation), downwash_rate=vector(full.downwash_rate),
        downwash_displacement=vector(full.downwash_displacement),
    )


def stiffness_with_rack_springs(model: AeroelasticModel, springs) -> np.ndarray:
    """K + B_u diag(springs) G: the structural stiffness with a spring on each rack [N/m].

    Parameters
    ----------
    model : AeroelasticModel
    springs : array_like, shape (p,)
        K_j [N/m per metre of span] per port, any sign (a sign rule belongs to the caller:
        `models.divergence_speed` asks for >= 0).

    Returns
    -------
    ndarray, shape (n, n)

    Raises
    ------
    InvalidParameterError
        `springs` is not p finite real numbers.

    Notes
    -----
    The spring on rack j exerts u_j = -K_j (G q)_j, G q being the rack displacement (relative
    to the anchor, if any) whose rate is y; moving B_u u to the left of M q'' + ... + K q = B_u u
    adds B_u diag(K) G to K. With the mounting "hinge" that is r^2 K_j on the flap's diagonal; with
    an anchor it couples the rack to the anchor coordinate.
    """
    springs = check_per_port(springs, "springs", ports=len(model.ports), unit="N/m")
    return model.stiffness + model.port_force @ np.diag(springs) @ model.port_velocity


#: The degree of the state matrix in the wind speed U with a rational C: A(U) = A_0 + U A_1
#: + U^2 A_2 (`_state_space_coefficients`).
WIND_DEGREE = 2


def _state_space_coefficients(model: AeroelasticModel):
    """((A_0, A_1, A_2), B, C) of the first-order form x = (q, q', lag states):
    A(U) = A_0 + U A_1 + U^2 A_2 exactly, B and C independent of U.

    The same assembly as `_state_space_matrices`, block by block, written in powers of U.
    `linearize` keeps that one, so that every result computed from its plants stays the
    same to the last bit (the design loop amplifies a change of 2e-16 in the plant to 5e-5
    in a design's coefficients); the tests compare the two at several speeds.

    The powers of U come from the assembly, block by block: the structure (M, C, K) and the
    kinematics q' = q' carry U^0; the aerodynamic damping U D_a, the circulation U w acting
    on the downwash rate r^T q' and on the lag output, and the lags' own dynamics
    (U / b) A_lag (Table 1: the quartic is a function of s b / U) carry U^1; the aerodynamic
    stiffness U^2 K_a, the circulation U w on the downwash U d^T q (eq. (6)) and the lags'
    input (U / b) B_lag U d^T q carry U^2. The inverse of the total mass M + M_a does not
    depend on U, so each block row keeps its power.
    """
    n, p = len(model.coordinates), len(model.ports)
    b, aero = model.half_chord, model.aero
    lag_a, lag_b, lag_c, lag_d = (np.atleast_2d(m) for m in quartic_realization())
    n_lag = lag_a.shape[0]
    lag_b = lag_b.reshape(n_lag, 1)
    lag_c = lag_c.reshape(1, n_lag)
    lag_d = float(np.asarray(lag_d).ravel()[0])
    # Q = r^T q' + U d^T q (eq. (6)); C Q = lag_c x_a + lag_d Q; loads U w (C Q).
    d = aero.downwash_displacement.reshape(1, n)
    r = aero.downwash_rate.reshape(1, n)
    w = aero.circulation.reshape(n, 1)
    inv_mass = np.linalg.inv(model.mass + aero.mass)
    size = 2 * n + n_lag
    A0, A1, A2 = (np.zeros((size, size)) for _ in range(WIND_DEGREE + 1))
    pos, vel, lag = slice(0, n), slice(n, 2 * n), slice(2 * n, size)
    A0[pos, vel] = np.eye(n)
    A0[vel, pos] = -inv_mass @ model.stiffness
    A2[vel, pos] = inv_mass @ (-aero.stiffness + lag_d * w @ d)
    A0[vel, vel] = -inv_mass @ model.damping
    A1[vel, vel] = inv_mass @ (-aero.damping + lag_d * w @ r)
    A1[vel, lag] = inv_mass @ (w @ lag_c)
    A2[lag, pos] = lag_b @ d / b
    A1[lag, vel] = lag_b @ r / b
    A1[lag, lag] = lag_a / b
    A = (A0, A1, A2)
    if model.deck_loads is not None:
        A = _deck_lag_coefficients(A, model, inv_mass)
    B = np.zeros((A[0].shape[0], p))
    B[vel, :] = inv_mass @ model.port_force
    C = np.zeros((p, A[0].shape[0]))
    C[:, vel] = model.port_velocity
    return A, B, C


def _deck_lag_coefficients(A: tuple, model: AeroelasticModel, inv_mass: np.ndarray) -> tuple:
    """The coefficients A_k with the Roger lags of the deck block appended
    (`models.tabulated_aero`, eq. (T); as `_with_deck_lags`, in powers of U).

    Lag l has two states x_l (on h and alpha): x_l' = (h', alpha') - (U/b) gamma_l x_l
    (U^0 and U^1), and loads U^2 gain_l x_l on the h and alpha rows (U^2).
    """
    n = len(model.coordinates)
    loads = model.deck_loads
    gains = loads.lag_gains()
    start = A[0].shape[0]
    size = start + 2 * gains.shape[0]
    out = tuple(np.zeros((size, size)) for _ in A)
    for k, Ak in enumerate(A):
        out[k][:start, :start] = Ak
    for l, (gamma, gain) in enumerate(zip(loads.fit.lags, gains)):
        rows = slice(start + 2 * l, start + 2 * l + 2)
        force = np.zeros((n, 2))
        force[:2] = gain
        out[2][n:2 * n, rows] = inv_mass @ force
        out[0][rows, n:n + 2] = np.eye(2)
        out[1][rows, rows] = -(gamma / model.half_chord) * np.eye(2)
    return out


def _evaluate(coefficients, wind_speed: float) -> np.ndarray:
    """sum_k U^k A_k (Horner)."""
    out = np.zeros_like(coefficients[-1])
    for Ak in reversed(coefficients):
        out = out * wind_speed + Ak
    return out


def _state_space_matrices(model: AeroelasticModel, wind_speed: float):
    """(A, B, C) of the first-order form x = (q, q', lag states) at wind speed U."""
    n, p = len(model.coordinates), len(model.ports)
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
    if model.deck_loads is not None:
        A = _with_deck_lags(A, model, U, inv_mass)
    B = np.zeros((A.shape[0], p))
    B[n:2 * n, :] = inv_mass @ model.port_force
    C = np.zeros((p, A.shape[0]))
    C[:, n:2 * n] = model.port_velocity
    return A, B, C


def _with_deck_lags(A: np.ndarray, model: AeroelasticModel, U: float,
                    inv_mass: np.ndarray) -> np.ndarray:
    """A with the Roger lags of the deck block appended (`models.tabulated_aero`, eq. (T)).

    Lag l has two states x_l (on h and alpha): x_l' = (h', alpha') - (U/b) gamma_l x_l, and
    loads U^2 gain_l x_l on the h and alpha rows.
    """
    n = len(model.coordinates)
    loads = model.deck_loads
    gains = loads.lag_gains()
    extra = 2 * gains.shape[0]
    start = A.shape[0]
    out = np.zeros((start + extra, start + extra))
    out[:start, :start] = A
    for l, (gamma, gain) in enumerate(zip(loads.fit.lags, gains)):
        rows = slice(start + 2 * l, start + 2 * l + 2)
        force = np.zeros((n, 2))
        force[:2] = U**2 * gain
        out[n:2 * n, rows] = inv_mass @ force
        out[rows, n:n + 2] = np.eye(2)
        out[rows, rows] = -(U / model.half_chord) * gamma * np.eye(2)
    return out


def open_loop_model(controlled: ControlledSection) -> AeroelasticModel:
    """The section's model without networks, on its mounting.

    Without a network only a proof mass (far side "proof") changes the section: it hangs on
    the deck by its suspension and stays, a tuned mass damper at the hinge line
    (`models.tmd`), and the model has that mounting's ports, which nothing without a network
    uses. Every other mounting, a ground anchor included (connected to nothing on the section
    until a network is), gives the bare section's model.

    The pinion radius plays no part without a network: the model is built with
    `DEFAULT_PINION_RADIUS` whatever ``controlled.pinion_radius`` is.

    Raises
    ------
    InvalidParameterError
        Not a ControlledSection, or one with ``reverse_wind`` True.
    """
    check_controlled(controlled, function="open_loop_model")
    return _open_loop_model(controlled.section, controlled.mounting)


def _open_loop_model(section: BridgeSection, mounting: Mounting) -> AeroelasticModel:
    """`open_loop_model` of validated parts."""
    if mounting.is_proof_mass:
        return _model(section, DEFAULT_PINION_RADIUS, mounting)
    return _model(section, DEFAULT_PINION_RADIUS, PAPER_MOUNTING)


def state_matrix(section: BridgeSection, wind_speed: float) -> np.ndarray:
    """State matrix A(U) of the uncontrolled section (quartic C), any flap configuration.

    States: the coordinates of `degrees_of_freedom(section)`, their rates, four lag states
    (and a derivative table's deck lags). The section with proof masses and no network is a
    tuned mass damper on the deck: `models.tmd_state_matrix`.
    """
    wind_speed = _check_wind_speed(wind_speed)
    if not isinstance(section, BridgeSection):
        raise InvalidParameterError(
            f"section must be a BridgeSection, got {type(section).__name__}")
    return _state_space_matrices(_open_loop_model(section, PAPER_MOUNTING), wind_speed)[0]


def _mirror_map(real_model: AeroelasticModel,
                mirror_model: AeroelasticModel) -> tuple[np.ndarray, np.ndarray]:
    """Signed permutations from real to mirrored coordinates (n x n) and ports (p x p)."""
    real, mirrored = real_model.coordinates, mirror_model.coordinates
    T = np.zeros((len(real), len(real)))
    for col, name in enumerate(real):
        image, sign = _MIRROR[name]
        T[mirrored.index(image), col] = sign
    real_ports, mirror_ports = real_model.ports, mirror_model.ports
    swap = {"le": "te", "te": "le"}
    Pi = np.zeros((len(real_ports), len(real_ports)))
    for col, port in enumerate(real_ports):
        Pi[mirror_ports.index(swap[port]), col] = 1.0
    return T, Pi


def _ported_model(section: BridgeSection, pinion_radius: float,
                  mounting: Mounting) -> AeroelasticModel:
    """`aeroelastic_model`, checked to have at least one controller port."""
    model = _model(section, pinion_radius, mounting)
    if not model.ports:
        raise InvalidParameterError(
            "section has no flap (both flap chords are 0), so the plant has no controller port"
        )
    return model


def _with_springs(model: AeroelasticModel, springs) -> AeroelasticModel:
    if springs is None:
        return model
    return dataclasses.replace(model, stiffness=stiffness_with_rack_springs(model, springs))


def _mirrored(section: BridgeSection, pinion_radius: float, mounting: Mounting, springs):
    """(mirrored model with its springs, T, Pi): the wind from the other side is the
    mirrored deck, its coordinates q_mirror = T q and ports u_mirror = Pi u."""
    model = _ported_model(section, pinion_radius, mounting)
    mirrored = _model(section.mirrored(), pinion_radius, mounting)
    T, Pi = _mirror_map(model, mirrored)
    mirror_springs = None if springs is None else Pi @ np.asarray(springs, dtype=float)
    return _with_springs(mirrored, mirror_springs), T, Pi


def _state_map(T: np.ndarray, mirrored: AeroelasticModel, size: int) -> np.ndarray:
    """Tx with x_mirror = Tx x over the `size` states (T orthogonal, so Tx is)."""
    n = T.shape[0]
    Tx = np.eye(size)
    Tx[:n, :n] = T
    Tx[n:2 * n, n:2 * n] = T
    if mirrored.deck_loads is not None:  # each deck lag pair maps as (h, alpha)
        for start in range(size - 2 * mirrored.deck_loads.lag_terms, size, 2):
            Tx[start:start + 2, start:start + 2] = T[:2, :2]
    return Tx


def _plant_matrices(section: BridgeSection, wind_speed: float, pinion_radius: float,
                    mounting: Mounting, reverse_wind: bool, springs=None):
    """(A, B, C, model) of the plant in the real coordinates, rack springs included.

    No validation beyond the model's. `springs` (p,) [N/m], per real port, or None.
    """
    model = _ported_model(section, pinion_radius, mounting)
    if not reverse_wind:
        return (*_state_space_matrices(_with_springs(model, springs), wind_speed), model)
    mirrored, T, Pi = _mirrored(section, pinion_radius, mounting, springs)
    A, B, C = _state_space_matrices(mirrored, wind_speed)
    Tx = _state_map(T, mirrored, A.shape[0])
    # x_mirror = Tx x and u_mirror = Pi u, y = Pi^T y_mirror (T, Pi orthogonal).
    return Tx.T @ A @ Tx, Tx.T @ B @ Pi, Pi.T @ C @ Tx, model


def _plant_coefficients(section: BridgeSection, pinion_radius: float, mounting: Mounting,
                        reverse_wind: bool):
    """((A_0, A_1, A_2), B, C, model): `_plant_matrices` (no springs) in powers of U."""
    model = _ported_model(section, pinion_radius, mounting)
    if not reverse_wind:
        return (*_state_space_coefficients(model), model)
    mirrored, T, Pi = _mirrored(section, pinion_radius, mounting, None)
    A, B, C = _state_space_coefficients(mirrored)
    Tx = _state_map(T, mirrored, B.shape[0])
    return tuple(Tx.T @ Ak @ Tx for Ak in A), Tx.T @ B @ Pi, Pi.T @ C @ Tx, model


@dataclass(frozen=True)
class PlantCoefficients:
    """The plant of `linearize` as an exact polynomial in the wind speed U (quartic C):
    x' = (A_0 + U A_1 + U^2 A_2) x + B u, y = C x.

    Attributes
    ----------
    A : tuple of ndarray, each (N, N)
        A_0 [1/s], A_1 [1/m], A_2 [s/m^2], ascending in U [m/s]; from the assembly
        (`_state_space_coefficients`), not fitted from samples.
    B : ndarray (N, p)
        Independent of U.
    C : ndarray (p, N)
        Independent of U: the rack velocities.
    displacement : ndarray (p, N)
        C_d, the rack displacements: y = d/dt (C_d x), C_d A(U) = C and C_d B = 0 for every
        U (C's velocity block moved onto the positions). A spring to ground acts on it.
    """

    A: tuple
    B: np.ndarray
    C: np.ndarray
    displacement: np.ndarray

    def state_matrix(self, wind_speed: float) -> np.ndarray:
        """A(U) = sum_k U^k A_k at wind speed U [m/s]."""
        return _evaluate(self.A, float(wind_speed))


def plant_coefficients(controlled: ControlledSection) -> PlantCoefficients:
    """The plant of `linearize` with its state matrix as exact polynomial coefficients in U.

    ``linearize(controlled, U)`` has state matrix ``plant_coefficients(controlled)
    .state_matrix(U)`` (to rounding: the same assembly in powers of U,
    `_state_space_coefficients`) and the same B, C for every U > 0.

    Parameters
    ----------
    controlled : ControlledSection
        As in `linearize` (the reverse wind included).

    Returns
    -------
    PlantCoefficients

    Raises
    ------
    InvalidParameterError
        As `linearize` (not a ControlledSection, or no flap).
    """
    c = check_controlled(controlled, function="plant_coefficients", reverse_wind=True)
    A, B, C, model = _plant_coefficients(c.section, c.pinion_radius, c.mounting,
                                         c.reverse_wind)
    n = len(model.coordinates)
    displacement = np.zeros_like(C)
    displacement[:, :n] = C[:, n:2 * n]     # C = [0, G, 0]: y = G q' = d/dt (G q)
    return PlantCoefficients(A=tuple(_frozen(Ak) for Ak in A), B=_frozen(B), C=_frozen(C),
                             displacement=_frozen(displacement))


def state_matrix_coefficients(section: BridgeSection) -> tuple:
    """(A_0, A_1, A_2) with `state_matrix(section, U)` = A_0 + U A_1 + U^2 A_2 for every U.

    The uncontrolled section (quartic C), any flap configuration, as in `state_matrix`.
    """
    if not isinstance(section, BridgeSection):
        raise InvalidParameterError(
            f"section must be a BridgeSection, got {type(section).__name__}")
    model = _model(section, DEFAULT_PINION_RADIUS, PAPER_MOUNTING)
    A, _, _ = _state_space_coefficients(model)
    return tuple(_frozen(Ak) for Ak in A)


def linearize(controlled: ControlledSection, wind_speed: float) -> control.StateSpace:
    """The plant from rack forces to rack velocities at wind speed U (quartic C(s b/U)).

    Parameters
    ----------
    controlled : ControlledSection
        The section, which must have at least one flap (otherwise there is no port; use
        `state_matrix`); the pinion radius r [m]; the mounting, where the networks' far
        sides are attached (the module docstring; with a mass, far side "anchor" or "proof",
        one per port, suspended from the inertial frame or from the deck); and
        ``reverse_wind``, the wind from the other side: the mirrored deck, its coordinates
        and ports mapped back to the real ones (states keep their physical meaning; port
        "le" stays the real LE flap, and so does its anchor).
    wind_speed : float
        U [m/s] > 0.

    Returns
    -------
    control.StateSpace
        States ``h, alpha[, beta][, gamma][, anchor_le][, anchor_te]``, their ``*_dot``,
        ``lag_1..lag_4`` and, with a derivative table, ``deck_lag_<l>_h``,
        ``deck_lag_<l>_alpha`` for l = 1..N (module docstring); inputs
        ``force_le``/``force_te`` [N/m]; outputs
        ``rack_velocity_le``/``_te`` [m/s] (relative to the anchor, if any). The loop with
        networks Y_l, Y_t is closed as u = -diag(Y_l, Y_t) y. D = 0, and P(0) = 0 (velocity
        outputs).
    """
    c = check_controlled(controlled, function="linearize", reverse_wind=True)
    wind_speed = _check_wind_speed(wind_speed)
    A, B, C, model = _plant_matrices(c.section, wind_speed, c.pinion_radius, c.mounting,
                                     c.reverse_wind)
    coordinates = model.coordinates
    n_deck_lag = 0 if model.deck_loads is None else model.deck_loads.lag_terms
    n_lag = A.shape[0] - 2 * len(coordinates) - 2 * n_deck_lag
    states = (list(coordinates) + [f"{name}_dot" for name in coordinates]
              + [f"lag_{k + 1}" for k in range(n_lag)]
              + [f"deck_lag_{l + 1}_{dof}" for l in range(n_deck_lag) for dof in ("h", "alpha")])
    return control.ss(A, B, C, np.zeros((C.shape[0], B.shape[1])), states=states,
                      inputs=[f"force_{port}" for port in model.ports],
                      outputs=[f"rack_velocity_{port}" for port in model.ports],
                      name=f"bridge_U{wind_speed:g}".replace(".", "_"))


def dynamic_stiffness(model: AeroelasticModel, wind_speed: float, omega,
                      theodorsen_value, *, approximation: str = "exact") -> np.ndarray:
    """Z(j omega) = -omega^2 M + j omega C + K - G(j omega), with G of `models.aero.aero_matrix`.

    With `theodorsen_value` the exact C(k) at k = omega b / U, Z(j omega) q = B_u u is the exact
    frequency-domain form of the equations of motion (module docstring). On a section with a
    derivative table the (h, alpha) block of G is `TabulatedDeckLoads.matrix` with
    `approximation` ("exact": the table, "quartic": its rational fit, which with the quartic
    C as `theodorsen_value` is the frequency response of `linearize`). A 1-D array of
    frequencies (and of C values) gives Z at each, shape (len(omega), n, n).
    """
    w = np.asarray(omega, dtype=float)[..., None, None]
    structural = -w**2 * model.mass + 1j * w * model.damping + model.stiffness
    loads = aero_matrix(model.aero, wind_speed, omega, theodorsen_value)
    if model.deck_loads is not None:
        table = model.deck_loads.matrix
        loads[..., :2, :2] = (table(wind_speed, omega, approximation) if np.ndim(omega) == 0
                              else [table(wind_speed, x, approximation) for x in omega])
    return structural - loads


def frequency_response_exact(controlled: ControlledSection, wind_speed: float, omega, *,
                             approximation: str = "exact") -> np.ndarray:
    """P(j omega) from rack forces to rack velocities with the exact C(k) (or the quartic).

    Parameters
    ----------
    controlled, wind_speed
        As in `linearize` (masses included), the wind from the front only.
    omega : array_like
        Frequencies [rad/s], > 0: a non-empty 1-D array, or a scalar for one.
    approximation : {"exact", "quartic"}
        "quartic" evaluates the Table 1 approximation in the same formula, which must equal
        `linearize`'s frequency response (a consistency check of the two constructions). On a
        section with a derivative table, "exact" takes the deck block from the table and
        "quartic" from its rational fit (`dynamic_stiffness`).

    Returns
    -------
    ndarray, shape (len(omega), p, p), complex
    """
    c = check_controlled(controlled, function="frequency_response_exact")
    wind_speed = _check_wind_speed(wind_speed)
    omega = check_frequencies(omega)
    if approximation not in APPROXIMATIONS:
        raise InvalidParameterError(
            f"approximation must be 'exact' or 'quartic', got {approximation!r}"
        )
    model = _ported_model(c.section, c.pinion_radius, c.mounting)
    k = omega * model.half_chord / wind_speed
    values = theodorsen(k) if approximation == "exact" else theodorsen_quartic(k)
    Z = dynamic_stiffness(model, wind_speed, omega, values, approximation=approximation)
    return (1j * omega[:, None, None] * model.port_velocity) @ np.linalg.solve(Z, model.port_force)
