"""Tuning a pair of TMDs at the hinge lines for the highest margin critical speed.

No synthesis: each tuning (omega_a, zeta_a) of the masses m_a is judged by its loop's exact
first instability (`studies.designs.first_instability` on `models.tmd_state_matrix_coefficients`)
and the margin critical speed (`studies.damping_margin`), which is the objective. A coarse grid
over (omega_a / omega_h, zeta_a) is followed by a fine grid centred on the coarse optimum, with
half the coarse spacing on each side (so the fine grid brackets the optimum unless it lies on
the coarse grid's edge, which the result's grids show).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from models import (AnchorParameters, BridgeSection, ControlledSection, CriticalSpeedNotFoundError,
                    Mounting, divergence_speed, tmd_divergence_speed, tmd_model,
                    tmd_state_matrix_coefficients)

from .damping_margin import FlapModes, margin_critical_speed
from .designs import SEARCH_LOWER, SWEEP_DIVERGENCE_FACTOR, first_instability

__all__ = ["TmdPoint", "tmd_point", "fine_axis", "tune"]


@dataclass(frozen=True)
class TmdPoint:
    """One tuning and its critical speeds [m/s] (None: stable up to `searched_up_to`)."""

    frequency: float
    damping_ratio: float
    critical: object        # models.FlutterPoint or None
    margin_speed: float | None
    searched_up_to: float
    divergence_speed: float

    @property
    def objective(self) -> float:
        """The margin critical speed, the end of the search where there is none."""
        return self.searched_up_to if self.margin_speed is None else self.margin_speed


def _divergence(section: BridgeSection, mounting: Mounting, flaps: str) -> float:
    try:
        return tmd_divergence_speed(ControlledSection(section, mounting=mounting), flaps=flaps)
    except CriticalSpeedNotFoundError:
        return float("inf")


def tmd_point(section: BridgeSection, mass: float, frequency: float, damping_ratio: float,
              flaps: str, zeta_m: float) -> TmdPoint:
    """The TMDs of mass `mass` [kg/m] at (`frequency` [rad/s], `damping_ratio`) on `section`,
    flaps "free" or "locked"."""
    tuned = Mounting("proof", anchor=AnchorParameters(mass=mass, frequency=frequency,
                                                      damping_ratio=damping_ratio))
    coefficients = tmd_state_matrix_coefficients(ControlledSection(section, mounting=tuned),
                                                 flaps=flaps)
    divergence = _divergence(section, tuned, flaps)
    bare = ControlledSection(section.without_flaps())
    end = SWEEP_DIVERGENCE_FACTOR * (divergence if np.isfinite(divergence)
                                     else divergence_speed(bare))
    critical = first_instability(coefficients, upper=end)
    model = tmd_model(ControlledSection(section, mounting=tuned), flaps=flaps)
    margin = margin_critical_speed(coefficients, critical, zeta_m, lower=SEARCH_LOWER,
                                   modes=FlapModes(tuple(model.coordinates), model.mass))
    return TmdPoint(frequency=float(frequency), damping_ratio=float(damping_ratio),
                    critical=critical, margin_speed=margin, searched_up_to=end,
                    divergence_speed=divergence)


def fine_axis(coarse, best: int, count: int, *, floor: float, ceiling: float) -> tuple:
    """`count` values centred on coarse[best], spanning half the coarse spacing each side,
    clipped to [floor, ceiling]."""
    coarse = np.asarray(coarse, dtype=float)
    left = coarse[best] - coarse[max(best - 1, 0)]
    right = coarse[min(best + 1, len(coarse) - 1)] - coarse[best]
    spacing = max(left, right)
    values = np.linspace(coarse[best] - spacing / 2, coarse[best] + spacing / 2, count)
    return tuple(float(v) for v in np.clip(values, floor, ceiling))


def _grid(section, mass, omega_h, ratios, dampings, flaps, zeta_m):
    return [[tmd_point(section, mass, r * omega_h, z, flaps, zeta_m) for z in dampings]
            for r in ratios]


def _argbest(points) -> tuple[int, int]:
    values = np.array([[p.objective for p in row] for row in points])
    i, j = np.unravel_index(int(np.argmax(values)), values.shape)
    return int(i), int(j)


def tune(section: BridgeSection, mass: float, flaps: str, *, coarse_ratios, coarse_dampings,
         fine_count: int, zeta_m: float):
    """The best tuning: the coarse grid, then a fine one around its optimum.

    Returns
    -------
    best : TmdPoint
    grids : list of (stage, ratios, dampings, points)
        Both grids (points[i][j] at ratios[i] omega_h, dampings[j]).
    """
    omega_h = section.deck.heave_frequency
    coarse = _grid(section, mass, omega_h, coarse_ratios, coarse_dampings, flaps, zeta_m)
    i, j = _argbest(coarse)
    grids = [("coarse", tuple(coarse_ratios), tuple(coarse_dampings), coarse)]
    best = coarse[i][j]
    if fine_count > 1:
        ratios = fine_axis(coarse_ratios, i, fine_count, floor=1e-3, ceiling=np.inf)
        dampings = fine_axis(coarse_dampings, j, fine_count, floor=1e-4, ceiling=0.99)
        fine = _grid(section, mass, omega_h, ratios, dampings, flaps, zeta_m)
        k, m = _argbest(fine)
        grids.append(("fine", ratios, dampings, fine))
        if fine[k][m].objective > best.objective:
            best = fine[k][m]
    return best, grids
