"""Critical speeds with a damping margin: where the critical mode's damping ratio falls below zeta_m.

The exact critical speed U_c of a loop (`studies.designs.first_instability`) is where one mode
crosses the imaginary axis; a mode that sits just left of it is stable on paper and not in
rounded hardware. The margin critical speed is the highest speed U_m <= U_c below which the
mode that becomes unstable at U_c, followed back in speed, has a damping ratio
zeta = -Re(lambda) / |lambda| of at least zeta_m: the critical mode's damping first drops below
zeta_m at U_m on its way to zero at U_c.

Why that mode and not the least-damped of all: on the shipped decks the free flaps have no
structural damping, and their 30 rad/s hinge modes have zeta ~ 1e-5 at every speed, so "every
mode above zeta_m" would fail at the lowest speed for every loop with free flaps. The mode
that loses stability is the one whose margin matters.

A divergence (a real eigenvalue through 0) has zeta = 1 on its approach (a negative real
eigenvalue), so its margin speed is its exact speed: a damping margin says nothing about a
static instability.
"""

from __future__ import annotations

import math

import numpy as np

from models import FlutterPoint

__all__ = ["DEFAULT_DAMPING_MARGIN", "TRACK_STEP", "margin_critical_speed", "damping_ratio"]

#: zeta_m, the issue's default (0.5 %): about the structural damping a steel deck is credited
#: with, so a mode below it is one that the rounding of a real structure can destabilise.
DEFAULT_DAMPING_MARGIN = 0.005
#: The step [m/s] of the backward continuation of the critical mode: small beside the speed
#: over which a bridge mode's eigenvalue moves by its distance to the nearest other one.
TRACK_STEP = 0.1
#: Bisection tolerance on the margin speed [m/s] (far below any number the study prints).
SPEED_XTOL = 1e-6


def damping_ratio(eigenvalue: complex) -> float:
    """zeta = -Re(lambda) / |lambda| [-] (1 for lambda = 0 approached from the left, by
    convention of a static mode)."""
    size = abs(eigenvalue)
    return 1.0 if size == 0.0 else -eigenvalue.real / size


def _matrix(coefficients, speed: float) -> np.ndarray:
    out = np.zeros_like(coefficients[-1])
    for A in reversed(coefficients):
        out = out * speed + A
    return out


def _nearest(coefficients, speed: float, target: complex) -> complex:
    """The eigenvalue of A(speed) nearest `target`, in the upper half-plane (a pair's
    representative)."""
    values = np.linalg.eigvals(_matrix(coefficients, speed))
    values = np.where(values.imag < 0.0, values.conj(), values)
    return complex(values[np.argmin(np.abs(values - target))])


def margin_critical_speed(coefficients, critical: FlutterPoint | None, zeta_m: float, *,
                          lower: float, step: float = TRACK_STEP) -> float | None:
    """The margin critical speed [m/s] of a loop whose exact first instability is `critical`.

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
        The search's start [m/s]: a critical mode below zeta_m all the way down to it gives
        `lower`.
    step : float
        The continuation's step [m/s].

    Returns
    -------
    float or None
        U_m <= critical.speed (module docstring); critical.speed for a divergence and for a
        loop already unstable at `lower` (frequency nan).
    """
    if critical is None:
        return None
    speed = float(critical.speed)
    if not math.isfinite(critical.frequency) or critical.frequency == 0.0:
        return speed
    track = complex(0.0, critical.frequency)
    above = speed
    while True:
        below = max(above - step, lower)
        eigenvalue = _nearest(coefficients, below, track)
        if damping_ratio(eigenvalue) >= zeta_m:
            break
        if below <= lower:
            return float(lower)
        above, track = below, eigenvalue
    # bisect on [below, above]: zeta >= zeta_m at below, < zeta_m at above (or 0 at U_c)
    anchor = track
    while above - below > SPEED_XTOL:
        middle = 0.5 * (below + above)
        if damping_ratio(_nearest(coefficients, middle, anchor)) >= zeta_m:
            below = middle
        else:
            above = middle
    return float(below)
