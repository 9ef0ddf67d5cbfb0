"""Bridge-free example plant families, for the synth tests and the synthesis benchmark.

Every plant is a collocated mass-spring chain: inputs are forces on the first
``n_inputs`` masses, outputs are the velocities of the same masses, so a plain
damper ``u = -c y`` (c > 0) removes energy and the force-to-velocity map is
positive real whenever the chain's own damping is nonnegative.

The families sweep a parameter ``p`` in [0, 1] (think: wind speed) along which
the chain's own damping falls from positive to negative, the way aerodynamic
damping erodes a bridge deck's structural damping, while the coupling spring
softens slightly so that the members differ in frequency too. The last members
are open-loop unstable; every member is stabilised by a damper on each input
(checked in tests/synth/certify/test_norms.py).

Chain layout (``n`` masses, all masses ``mass``, all springs ``stiffness``)::

    wall --k-- m_1 --k-- m_2 --k-- ... --k-- m_n   (free end)

States are ``x = [q_1..q_n * state_scale, v_1..v_n]`` (positions, velocities),
inputs are forces ``f_1..f_m``, outputs velocities ``v_1..v_m``.
"""

from __future__ import annotations

from collections.abc import Sequence

import control
import numpy as np

from synth.exceptions import InvalidInputError

#: Damping of every mass at p = 0 and p = 1 (N s/m in the normalised chain).
#: Negative at p = 1 so the end of the sweep is open-loop unstable (zero only
#: at p = 20/57, never a grid point for fewer than 58 plants); small
#: enough that a damper on the first mass alone still stabilises the SISO chain.
DAMPING_START = 0.02
DAMPING_END = -0.037

#: Relative softening of the coupling springs over the sweep.
SOFTENING = 0.3


def mass_spring_chain(
    n_masses: int,
    damping: float | Sequence[float],
    *,
    n_inputs: int = 1,
    mass: float = 1.0,
    stiffness: float | Sequence[float] = 1.0,
    scale: tuple[float, float] = (1.0, 1.0),
    state_scale: float = 1.0,
) -> control.StateSpace:
    """Collocated force-to-velocity model of a mass-spring chain.

    Parameters
    ----------
    n_masses : int
        Number of masses, >= 1.
    damping : float or sequence of float
        Damping of each mass to ground (N s/m; one value for all masses or
        one per mass). Negative values destabilise (negative damping).
    n_inputs : int
        m, the number of collocated force/velocity pairs (first m masses).
    mass : float
        Every mass (kg).
    stiffness : float or sequence of float
        The n springs, from the wall to mass 1 first (N/m).
    scale : (force_scale, velocity_scale)
        Units of the returned plant: it maps forces in units of
        ``force_scale`` to velocities in units of ``velocity_scale``, i.e. the
        transfer function is ``force_scale / velocity_scale`` times the one in
        the base units. A compensator K for the base plant corresponds to
        ``K * velocity_scale / force_scale`` for the scaled one (same loop).
    state_scale : float
        Positions are stored as ``q * state_scale``; changes the realisation
        (matrix entries over many decades) but not the transfer function.

    Returns
    -------
    control.StateSpace
        m x m, continuous time, 2 n states.
    """
    n = int(n_masses)
    m = int(n_inputs)
    if n < 1 or not 1 <= m <= n:
        raise InvalidInputError(f"n_inputs: expected 1 <= n_inputs <= n_masses = {n}, got {m}")
    c = np.broadcast_to(np.asarray(damping, dtype=float), (n,))
    k = np.broadcast_to(np.asarray(stiffness, dtype=float), (n,))
    K = np.zeros((n, n))
    for i in range(n):  # spring i joins mass i-1 (or the wall) to mass i
        K[i, i] += k[i]
        if i > 0:
            K[i - 1, i - 1] += k[i]
            K[i - 1, i] -= k[i]
            K[i, i - 1] -= k[i]
    Minv = np.eye(n) / mass
    T = state_scale
    A = np.block([[np.zeros((n, n)), T * np.eye(n)],
                  [-Minv @ K / T, -Minv @ np.diag(c)]])
    E = np.eye(n)[:, :m]
    force_scale, velocity_scale = scale
    B = np.vstack([np.zeros((n, m)), Minv @ E]) * force_scale
    C = np.hstack([np.zeros((m, n)), E.T]) / velocity_scale
    return control.ss(A, B, C, np.zeros((m, m)))


def sweep_parameter(n_plants: int) -> np.ndarray:
    """The sweep parameter p of each family member, evenly spaced in [0, 1]."""
    if n_plants < 2:
        raise InvalidInputError(
            f"n_plants: expected >= 2 to include an unstable member, got {n_plants}")
    return np.linspace(0.0, 1.0, int(n_plants))


def _family(n_plants: int, n_masses: int, n_inputs: int, scale, state_scale):
    plants = []
    for p in sweep_parameter(n_plants):
        damping = DAMPING_START + (DAMPING_END - DAMPING_START) * p
        stiffness = np.full(n_masses, 1.0)
        stiffness[1:] *= 1.0 - SOFTENING * p
        plants.append(mass_spring_chain(n_masses, damping, n_inputs=n_inputs,
                                        stiffness=stiffness, scale=scale,
                                        state_scale=state_scale))
    return plants


def family_siso(n_plants: int, *, scale: tuple[float, float] = (1.0, 1.0),
                state_scale: float = 1.0) -> list[control.StateSpace]:
    """1x1 family: 2-mass chain, force and velocity at mass 1 (4 states)."""
    return _family(n_plants, 2, 1, scale, state_scale)


def family_mimo(n_plants: int, *, scale: tuple[float, float] = (1.0, 1.0),
                state_scale: float = 1.0) -> list[control.StateSpace]:
    """2x2 family: 3-mass chain, forces and velocities at masses 1 and 2 (6 states)."""
    return _family(n_plants, 3, 2, scale, state_scale)


def modal_plant(modes: Sequence[tuple[float, float, float]]) -> control.StateSpace:
    """SISO P(s) = sum_k r_k s / (s^2 + 2 zeta_k omega_k s + omega_k^2), 2 states per mode.

    Parameters
    ----------
    modes : sequence of (r, zeta, omega)
        Residue (output per input, e.g. m/s per N per unit of s), damping ratio (negative:
        unstable) and natural frequency (rad/s) of each mode. A mode with r > 0 is
        collocated (a damper on it removes energy); one with r < 0 is not, and feeding its
        velocity back through Re Y(j omega) > 0 takes damping away from it.
    """
    n = len(modes)
    if n < 1:
        raise InvalidInputError("modes: expected at least one (r, zeta, omega), found none")
    A, B, C = np.zeros((2 * n, 2 * n)), np.zeros((2 * n, 1)), np.zeros((1, 2 * n))
    for k, (r, zeta, omega) in enumerate(modes):
        A[2 * k:2 * k + 2, 2 * k:2 * k + 2] = [[0.0, 1.0], [-omega**2, -2.0 * zeta * omega]]
        B[2 * k + 1, 0] = 1.0
        C[0, 2 * k + 1] = r
    return control.ss(A, B, C, np.zeros((1, 1)))


#: The modes of :func:`family_narrow_band` other than the unstable one: a non-collocated mode
#: at 1 rad/s (3% damping) and a fast collocated one at 100 rad/s that puts the plants'
#: median pole modulus, where synth.start.initial centres its lead/lag shapes, at 2 rad/s.
NARROW_BAND_MODES = ((-1.0, 0.03, 1.0), (1.0, 0.05, 100.0))
#: Damping ratios of the unstable collocated mode at 2 rad/s over the family.
NARROW_BAND_DAMPING = (-0.03, -0.05)


def family_narrow_band(n_plants: int) -> list[control.StateSpace]:
    """SISO plants that need Re Y(j2) large and Re Y(j1) small: a lead in a narrow band.

    Each plant has an unstable collocated mode at 2 rad/s (damping ratio from -0.03 to
    -0.05 over the family, :data:`NARROW_BAND_DAMPING`) beside :data:`NARROW_BAND_MODES`.
    Near each lightly damped mode the closed loop's damping changes by r Re Y(j omega), so
    Y must give the mode at 2 rad/s at least 2 |zeta| 2 / 1 of real part and the one at
    1 rad/s at most 2 (0.03) 1 / 1: a ratio Re Y(j2) / Re Y(j1) of up to 3.3, while a
    first-order c (s + z)/(s + p) reaches at most 4 (z -> 0, p -> inf) and the shapes of
    synth.start.initial (centred at 2 rad/s, z/p >= 0.1) at most 1.5. So no shape stabilises
    the family (checked in tests/synth/start/test_stabilize.py), while a high-pass
    c s / (s + p) with p in a narrow band does.
    """
    if n_plants < 1:
        raise InvalidInputError(f"n_plants: expected >= 1, got {n_plants}")
    zetas = np.linspace(*NARROW_BAND_DAMPING, int(n_plants))
    return [modal_plant(((1.0, float(z), 2.0),) + NARROW_BAND_MODES) for z in zetas]
