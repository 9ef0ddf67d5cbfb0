"""Critical speeds with a damping margin: where the modes' damping ratios last rise to zeta_m below the critical speed.

The exact critical speed U_c of a loop (`studies.designs.first_instability`) is where one mode
crosses the imaginary axis; a mode that sits just left of it is stable on paper and not in
rounded hardware. The margin critical speed is

    U_m = sup { U in [lower, U_c] : zeta_min(U) >= zeta_m }    (lower if the set is empty),

where zeta_min(U) is the least damping ratio zeta = -Re(lambda) / |lambda| over every eigenvalue
of A(U) except the flap modes (`FlapModes`): U_m is where the last stretch of speeds below U_c
on which some mode has less than zeta_m begins. It is defined by the spectrum as a set, so it
does not depend on which mode is which: two modes that cross or swap do not change it, and no
mode is followed in speed.

Why the last stretch and not the first speed at which zeta_min < zeta_m: the shipped decks have
no structural damping, so at low wind speeds the deck's modes have only the air's damping,
which vanishes with U (the pitch mode of a deck with a weak hinge network has zeta ~ 0.1 % at
4 m/s and passes 0.5 % near 10 m/s). A real deck's own structural damping covers that; the
margin is about the approach to the instability. A dip below zeta_m that recovers before the
last stretch is therefore not counted.

Why the flap modes are left out: the free flaps have no structural damping either, and their
~30 rad/s hinge modes have zeta ~ 1e-5 at every speed, so with them zeta_min < zeta_m on the
whole range of every loop whose flaps a network barely touches (the TMD with free flaps, the
TMD start). A mode is a flap mode when more than `FLAP_SHARE` of its kinetic energy is in the
flaps' rotations (`FlapModes.is_flap`): on the shipped deck the hinge modes have shares above
0.98 and every deck, mass and network mode below 0.02.

A divergence (a real eigenvalue through 0) has zeta = 1 on its approach (a negative real
eigenvalue), so alone it gives U_m = U_c: a damping margin says nothing about a static
instability, but another mode below zeta_m in the stretch before it still sets U_m. A flutter
of a flap mode is left out in the same way.

Evaluation: zeta_min at U_c - step, U_c - 2 step, ... down to the first speed at which it is at
least zeta_m, then bisection between that speed and the next one up. A recovery above zeta_m
narrower than `step` inside the last stretch is not seen.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import block_diag

from models import FlutterPoint, degrees_of_freedom, mass_matrix

__all__ = ["DEFAULT_DAMPING_MARGIN", "SCAN_STEP", "FLAP_SHARE", "FLAP_COORDINATES", "FlapModes",
           "loop_flap_modes", "margin_critical_speed", "damping_ratio", "least_damping_ratio"]

#: zeta_m, the issue's default (0.5 %): about the structural damping a steel deck is credited
#: with, so a mode below it is one that the rounding of a real structure can destabilise.
DEFAULT_DAMPING_MARGIN = 0.005
#: The scan's step [m/s]: small beside the speed over which a bridge mode's damping ratio
#: changes by zeta_m (~1 m/s near flutter on the shipped decks, several m/s elsewhere).
SCAN_STEP = 0.1
#: Bisection tolerance on the margin speed [m/s] (far below any number the study prints).
SPEED_XTOL = 1e-6
#: A mode with more than this share of its kinetic energy in the flap rotations is a flap
#: mode: the middle of a gap that runs from < 0.01 (deck, mass, network modes) to > 0.99
#: (hinge modes) on the shipped decks.
FLAP_SHARE = 0.5
#: The flap rotations among the models' coordinates (models.degrees_of_freedom).
FLAP_COORDINATES = ("beta", "gamma")


def damping_ratio(eigenvalue: complex) -> float:
    """zeta = -Re(lambda) / |lambda| [-] (1 for lambda = 0 approached from the left, by
    convention of a static mode)."""
    size = abs(eigenvalue)
    return 1.0 if size == 0.0 else -eigenvalue.real / size


@dataclass(frozen=True)
class FlapModes:
    """Which modes of a state matrix are flap modes (module docstring).

    Attributes
    ----------
    coordinates : tuple of str
        The generalised coordinates q, which are the first ``len(coordinates)`` states (the
        models' layout: q, then q', then lag, network and other states).
    mass : ndarray (n, n)
        The structural mass matrix over `coordinates` [kg/m, kg m, ...]: a mode's kinetic
        energy is |lambda|^2 q^H M q / 2, shared out over the coordinates by the rows of
        Re(conj(q) * (M q)).
    """

    coordinates: tuple
    mass: np.ndarray = field(repr=False)

    def is_flap(self, vectors: np.ndarray) -> np.ndarray:
        """Per eigenvector (a column of `vectors`, states x modes): a flap mode? (bool array)."""
        n = len(self.coordinates)
        q = np.asarray(vectors)[:n]
        parts = np.real(np.conj(q) * (np.asarray(self.mass) @ q))
        rows = [k for k, name in enumerate(self.coordinates) if name in FLAP_COORDINATES]
        total = parts.sum(axis=0)
        flap = parts[rows].sum(axis=0)
        with np.errstate(divide="ignore", invalid="ignore"):
            share = np.where(total > 0.0, flap / np.where(total > 0.0, total, 1.0), 0.0)
        return share > FLAP_SHARE


def loop_flap_modes(section, mounting) -> FlapModes:
    """The coordinates and mass matrix of the plant of
    `models.linearize(models.ControlledSection(section, mounting=mounting), ...)`:
    ``degrees_of_freedom(section)`` and, on a mass (a models.Mounting of
    far side "anchor" or "proof"), one ``anchor_<port>`` of mass m_a per flap's port
    (models.plant's layout)."""
    dofs = tuple(degrees_of_freedom(section))
    mass = np.asarray(mass_matrix(section), dtype=float)
    if not mounting.has_mass:
        return FlapModes(dofs, mass)
    ports = [port for port, flap in (("le", "beta"), ("te", "gamma")) if flap in dofs]
    return FlapModes(dofs + tuple(f"anchor_{port}" for port in ports),
                     block_diag(mass, mounting.anchor.mass * np.eye(len(ports))))


def _matrix(coefficients, speed: float) -> np.ndarray:
    out = np.zeros_like(coefficients[-1])
    for A in reversed(coefficients):
        out = out * speed + A
    return out


def least_damping_ratio(coefficients, speed: float, modes: FlapModes | None) -> float:
    """zeta_min(speed): the least damping ratio of A(speed) over every mode but the flap modes
    of `modes` (None: over every mode) [-]; 1 for a matrix with no other mode."""
    A = _matrix(coefficients, speed)
    if modes is None:
        values = np.linalg.eigvals(A)
    else:
        values, vectors = np.linalg.eig(A)
        values = values[~modes.is_flap(vectors)]
    return min((damping_ratio(complex(v)) for v in values), default=1.0)


def _is_above(coefficients, speed: float, zeta_m: float, modes: FlapModes | None) -> bool:
    """zeta_min(speed) >= zeta_m: `least_damping_ratio`'s verdict, with the eigenvector of
    each eigenvalue below zeta_m (one of each conjugate pair) from one step of inverse
    iteration at that eigenvalue instead of a full eigendecomposition."""
    A = _matrix(coefficients, speed)
    values = np.linalg.eigvals(A)
    low = [v for v in values if v.imag >= 0.0 and damping_ratio(complex(v)) < zeta_m]
    if not low:
        return True
    if modes is None:
        return False
    start = np.linspace(1.0, 2.0, A.shape[0])
    for value in low:
        try:
            # (A - lambda I)^-1 b: the eigenvector's component grows by gap / eps(lambda)
            vector = np.linalg.solve(A - value * np.eye(A.shape[0]), start)
        except np.linalg.LinAlgError:           # lambda exact in floating point: eig's vector
            return least_damping_ratio(coefficients, speed, modes) >= zeta_m
        if not modes.is_flap(vector[:, None])[0]:
            return False
    return True


def margin_critical_speed(coefficients, critical: FlutterPoint | None, zeta_m: float, *,
                          lower: float, modes: FlapModes | None = None,
                          step: float = SCAN_STEP) -> float | None:
    """The margin critical speed U_m [m/s] of a loop whose exact first instability is
    `critical` (module docstring).

    Parameters
    ----------
    coefficients : sequence of ndarray
        A_0, A_1, ... of the loop's state matrix A(U) = sum U^k A_k (quartic C).
    critical : models.FlutterPoint or None
        The exact first instability (`studies.designs.first_instability`); None: stable up to
        the search's end, and then there is no margin speed either (None).
    zeta_m : float
        The damping margin [-], in (0, 1).
    lower : float
        The search's start [m/s]: zeta_min below zeta_m all the way down to it gives `lower`.
    modes : FlapModes or None
        The flap modes left out (None: none).
    step : float
        The scan's step [m/s].

    Returns
    -------
    float or None
        U_m <= critical.speed; critical.speed itself where zeta_min >= zeta_m up to it (a
        divergence of a loop whose other modes keep their margin); `lower` for a loop
        unstable at `lower` (frequency nan).
    """
    if critical is None:
        return None
    end = float(critical.speed)
    if not math.isfinite(critical.frequency) or end <= lower:
        return float(lower)

    def above(speed):
        return _is_above(coefficients, speed, zeta_m, modes)

    # down from U_c to the first speed with every non-flap mode at zeta_m or more
    bad, good = end, None
    for k in range(1, int(math.ceil((end - lower) / step)) + 1):
        speed = max(end - k * step, lower)
        if above(speed):
            good = speed
            break
        bad = speed
    if good is None:
        return float(lower)
    # bisect [good, bad]: zeta_min >= zeta_m at good, < zeta_m at bad (or bad = U_c, where
    # the critical mode reaches zeta = 0 for a flutter; a divergence keeps bad = U_c)
    while bad - good > SPEED_XTOL:
        middle = 0.5 * (good + bad)
        if above(middle):
            good = middle
        else:
            bad = middle
    return float(end if bad == end else good)
