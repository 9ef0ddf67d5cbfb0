"""A design evaluated like the paper's (studies.designs.evaluate): the index, per-speed
norms, and the closed loop's first instability, each with an explicit kind."""

from __future__ import annotations

import math
from typing import Literal

from pydantic import Field, model_validator

from .base import Finite, FloatOrInf, Record

__all__ = ["CriticalKind", "DIVERGENCE_FREQUENCY", "critical_kind", "CriticalPoint",
           "SpeedNorm", "Reverse", "ExactTheodorsen", "ContinuousIndex", "Evaluation"]

#: What a loop's first instability in a wind-speed search is: a static divergence
#: (frequency 0), a flutter (frequency > 0), unstable already at the search's lowest speed,
#: "none" (stable up to ``searched_up_to``), or "not_found" (exact C(k) only: no exact-C
#: neutral point near the quartic crossing, which is not a proof of stability).
CriticalKind = Literal["divergence", "flutter", "unstable_at_lowest", "none", "not_found"]

#: A crossing with |Im lambda| at most this [rad/s] is a static divergence: the crossing
#: eigenvalue of a divergence is real, and LAPACK's real eigensolver gives Im exactly 0.
DIVERGENCE_FREQUENCY = 1e-6


def critical_kind(point) -> CriticalKind:
    """What the first instability ``point`` of a search is (a models.FlutterPoint, or None:
    stable up to the search's end).

    A point with a nan frequency is the search's "unstable at the lowest speed"
    (studies.designs.first_instability); one with a nan speed is an exact-C search that found
    no neutral point (models.closed_loop_critical_speed_exact).
    """
    if point is None:
        return "none"
    if math.isnan(point.speed):
        return "not_found"
    if math.isnan(point.frequency):
        return "unstable_at_lowest"
    return "divergence" if point.frequency <= DIVERGENCE_FREQUENCY else "flutter"


class CriticalPoint(Record):
    """The first unstable wind speed of a loop, and what kind of instability it is.

    Replaces a pair of nullable numbers whose null meant either "stable throughout" or
    "unstable already at the lowest speed" (or, for the exact C(k), "not found").
    """

    kind: CriticalKind = Field(description="what the instability is (CriticalKind)")
    speed: Finite | None = Field(
        description="the first unstable wind speed [m/s] (the search's lowest speed for "
                    "unstable_at_lowest); null exactly when kind is none or not_found")
    frequency: Finite | None = Field(
        description="|Im lambda| of the crossing there [rad/s] (0 for divergence); null "
                    "exactly when kind is none, not_found or unstable_at_lowest")
    searched_up_to: Finite = Field(
        description="where the critical-speed search ends [m/s] (studies.designs."
                    "sweep_end): with kind none the loop is stable up to here")

    @model_validator(mode="after")
    def _consistent(self) -> CriticalPoint:
        speed = self.kind not in ("none", "not_found")
        frequency = speed and self.kind != "unstable_at_lowest"
        if (self.speed is not None) != speed or (self.frequency is not None) != frequency:
            raise ValueError(f"kind {self.kind!r}: expected speed {'set' if speed else 'null'}"
                             f" and frequency {'set' if frequency else 'null'}, found "
                             f"{self.speed!r} and {self.frequency!r}")
        if self.kind == "divergence" and self.frequency > DIVERGENCE_FREQUENCY:
            raise ValueError(f"kind 'divergence': expected frequency <= "
                             f"{DIVERGENCE_FREQUENCY:g} rad/s, found {self.frequency!r}")
        return self

    @classmethod
    def of(cls, point, searched_up_to: float) -> CriticalPoint:
        """From a models.FlutterPoint of a search (or None: stable up to ``searched_up_to``),
        classified by `critical_kind`."""
        kind = critical_kind(point)
        speed = None if kind in ("none", "not_found") else float(point.speed)
        frequency = (None if kind in ("none", "not_found", "unstable_at_lowest")
                     else float(point.frequency))
        return cls(kind=kind, speed=speed, frequency=frequency,
                   searched_up_to=float(searched_up_to))


class SpeedNorm(Record):
    """||S||_inf of the closed loop at one design speed."""

    wind_speed: Finite = Field(description="U_i [m/s]")
    norm: FloatOrInf = Field(description="||S(U_i)||_inf [-]; null: inf, the loop is "
                                         "unstable there")
    peak_frequency: Finite | None = Field(description="where the peak is [rad/s]; null: "
                                                      "the loop is unstable there")


class Reverse(Record):
    """The same design with the wind from the other side."""

    index: FloatOrInf = Field(description="the index (11) [-]; null: inf, unstable at some "
                                          "U_i")
    critical_speed: Finite | None = Field(
        description="the closed loop's first unstable wind speed (quartic C) [m/s] (the "
                    "search's lowest speed if unstable there); null: none up to the "
                    "evaluation's critical.searched_up_to (the same search's end)")


class ExactTheodorsen(Record):
    """The design with the exact Theodorsen function C(k) instead of its quartic fit."""

    index: FloatOrInf = Field(description="the index (11) [-]; null: inf, unstable at some "
                                          "U_i")
    stable: bool = Field(description="no exact-C crossing at or below max U_i")
    critical: CriticalPoint = Field(description="the exact-C crossing near the quartic one "
                                                "(kind none: the quartic loop has none)")
    per_speed_norm: tuple[FloatOrInf, ...] = Field(
        description="the exact-C ||S||_inf per U_i, in the evaluation's order [-] (empty "
                    "when the loop is unstable already at the lowest speed)")
    index_stable_speeds: Finite | None = Field(
        description="the index over the U_i below the exact-C critical speed [-]; null: "
                    "there is none")


class ContinuousIndex(Record):
    """The largest ||S||_inf over the whole range min U_i..max U_i (studies.designs.
    continuous_index), not only at the U_i."""

    index: FloatOrInf = Field(description="[-]; null: inf, a loop in the range is unstable")
    wind_speed: Finite = Field(description="where it is attained [m/s]")


class Evaluation(Record):
    """A design evaluated like the paper's (studies.designs.evaluate)."""

    index: FloatOrInf = Field(description="the paper's index (11): max_i ||S(U_i)||_inf by "
                                          "exact norms [-]; null: inf, a loop is unstable")
    per_speed_norm: tuple[SpeedNorm, ...] = Field(min_length=1,
                                                  description="||S||_inf per U_i")
    critical: CriticalPoint = Field(description="the closed loop's first instability "
                                                "(quartic C)")
    reverse: Reverse
    exact_theodorsen: ExactTheodorsen | None = Field(description="null: not asked")
    index_continuous: ContinuousIndex | None = Field(
        description="null: not computed, because the index is already inf")

    @property
    def stable(self) -> bool:
        """Every loop is stable at the U_i (the index is finite)."""
        return math.isfinite(self.index)

    @property
    def wind_speeds(self) -> tuple[float, ...]:
        """The design speeds U_i [m/s]."""
        return tuple(row.wind_speed for row in self.per_speed_norm)
