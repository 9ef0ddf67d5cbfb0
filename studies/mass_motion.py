"""How far proof masses move under turbulence, and what force they put on the deck.

The buffeting module's rational closed loop (`models.buffeting.buffeting_state_space`:
von Karman shaping filter, fitted gust loads, quartic C, the network's states) driven by white
noise gives the stationary covariance X from the Lyapunov equation A X + X A^T + pi B B^T = 0.
Per rack p, with hinge c_p b:

* the stroke of the mass relative to the deck at its pivot, e_p = x_a - (h + c_p b alpha) [m]:
  the room the mass needs;
* the mass's inertial force m_a x_a'' [N/m], which is the whole force the mass (through its
  suspension and its network) puts on the section: x_a'' is the row of A of the mass's
  velocity state (the noise enters the shaping filter only, so A x is the acceleration).

Both as RMS, at each wind speed where the loop is stable (unstable: no stationary response).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import solve_continuous_lyapunov

from models import BridgeSection, ControlledSection, Mounting, TurbulenceParameters, open_loop_model
from models.buffeting import buffeting_state_space
from models.plant import aeroelastic_model
from synth import PassiveCompensator

from .designs import network_admittance

__all__ = ["mass_motion"]

_PORTS = (("le", "le_hinge"), ("te", "te_hinge"))


def mass_motion(section: BridgeSection, num_den, pinion_radius: float, mounting: Mounting,
                speeds, turbulence: TurbulenceParameters = TurbulenceParameters()) -> list[dict]:
    """RMS stroke [m] and inertial force [N/m] of each proof mass at each speed [m/s].

    Parameters
    ----------
    section : BridgeSection
    mounting : models.Mounting
        Proof masses (far side "proof").
    num_den : (num, den) per channel, or None
        The network (a synth.PassiveCompensator's coefficients); None: the TMD (no network).

    Returns
    -------
    list of dict
        {"speed", "stable", "stroke": (le, te) or None, "force": (le, te) or None}.
    """
    network = None if num_den is None else network_admittance(
        PassiveCompensator(num=num_den[0], den=num_den[1]))
    model = (open_loop_model(ControlledSection(section, mounting=mounting)) if network is None else
             aeroelastic_model(ControlledSection(section, pinion_radius=pinion_radius,
                                                 mounting=mounting)))
    names = list(model.coordinates)
    n, b, m_a = len(names), section.deck.half_chord, mounting.anchor.mass
    out = []
    for speed in speeds:
        A, B, outputs, intensity = buffeting_state_space(
            ControlledSection(section, pinion_radius=pinion_radius,
                              mounting=mounting), float(speed), turbulence, network=network)
        if np.max(np.linalg.eigvals(A).real) >= 0.0:
            out.append({"speed": float(speed), "stable": False, "stroke": None, "force": None})
            continue
        X = solve_continuous_lyapunov(A, -intensity * B @ B.T)
        X = 0.5 * (X + X.T)
        q = outputs["coordinates"]                       # (n, N): q = q_rows @ x
        offset = int(np.flatnonzero(q[0])[0])            # where the plant's q starts in x
        strokes, forces = [], []
        for port, hinge in _PORTS:
            k = names.index(f"anchor_{port}")
            row = q[k] - q[names.index("h")] - getattr(section, hinge) * b * q[
                names.index("alpha")]
            strokes.append(float(np.sqrt(row @ X @ row)))
            acceleration = A[offset + n + k]             # x_a'' = (A x) at x_a'
            forces.append(float(m_a * np.sqrt(acceleration @ X @ acceleration)))
        out.append({"speed": float(speed), "stable": True, "stroke": tuple(strokes),
                    "force": tuple(forces)})
    return out
