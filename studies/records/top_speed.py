"""The record of a top-speed search (studies.top_speed): the highest top design speed a
certified passive design reaches, found by synth's critical-parameter search, and what
limits it."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from .base import Finite, FloatOrInf, Record

__all__ = ["TopSpeedTrial", "LimitedBy", "TopSpeedLimit"]


class TopSpeedTrial(Record):
    """One phase-1 run of the search (synth.CriticalTrial) at one top design speed."""

    top_speed: Finite = Field(description="U_top tried [m/s]: the design speeds are the U_i "
                                          "below it plus U_top")
    stabilizes: bool = Field(description="phase 1 found a positive-real compensator that "
                                         "stabilises every plant of that U_top")
    margin: Finite | None = Field(
        description="phase 1's best margin, -max_i spectral abscissa [1/s] (positive: "
                    "stable); null: not finite (no well-posed loop found)")
    failing_speeds: tuple[Finite, ...] = Field(
        description="the design speeds its best compensator left unstable [m/s]")
    wall_time: Finite = Field(description="[s]")


#: What limits a top speed: the statics (no passive network with the admissible springs is
#: stable above the static divergence), phase 1 (it found no stabilising compensator above
#: the first failure: evidence, not proof), the upper end of the searched range (reached),
#: or a failure of the tool (numerical: nothing known).
LimitedBy = Literal["static_divergence", "phase1", "upper_end", "tool_failure"]


class TopSpeedLimit(Record):
    """The highest top design speed U_top with a certified design, and what limits it."""

    top_speed: Finite | None = Field(
        description="the highest U_top phase 1 stabilised [m/s], at which the design is "
                    "made; null: none in the searched range (or a failure of the tool)")
    first_failure: Finite | None = Field(
        description="the lowest U_top tried above top_speed without a stabilising "
                    "compensator [m/s]; null: the upper end was reached, or no design")
    lower: Finite = Field(description="the lowest U_top searched [m/s]")
    upper: Finite = Field(description="the highest U_top searched [m/s]: the range's end, "
                                      "or just below static_divergence (studies.top_speed."
                                      "STATIC_GAP) if that is lower")
    resolution: Finite = Field(description="first_failure - top_speed <= resolution [m/s], "
                                           "unless designs were refused (refused)")
    static_divergence: FloatOrInf = Field(
        description="the statics' bound [m/s]: open-loop divergence of the deck with the "
                    "largest admissible springs on the racks (none: free flaps), above which "
                    "no passive network is stable; null: inf, no such bound")
    limited_by: LimitedBy = Field(
        description="static_divergence: the search reached the end of its range just "
                    "below static_divergence, or failed only there (a proof, to the "
                    "resolution); phase1: phase 1 found no stabilising compensator at "
                    "first_failure, below the statics' bound (evidence, not proof); "
                    "upper_end: the range's end was reached; tool_failure: the search "
                    "failed for numerical reasons")
    limit: str = Field(description="the same in words, with phase 1's best margin at the "
                                   "first failure and any static obstruction it proved")
    design_method: Literal["convex_concave", "phase1", ""] = Field(
        description="convex_concave: the loop's design at top_speed; phase1: the loop failed "
                    "there (loop_error) and phase 1's compensator, verified as it is, is the "
                    "design; \"\": no design")
    loop_error: str = Field(description="the loop's error at top_speed (\"\" if none)")
    trials: tuple[TopSpeedTrial, ...] = Field(description="every phase-1 run, in the order "
                                                          "run")
    wall_time: Finite = Field(description="of the whole search, the design included [s]")
    refused: tuple[str, ...] = Field(
        default=(), description="the higher U_top that phase 1 stabilised but whose designs "
                                "the verification refused (norms not certifiable at that "
                                "conditioning), each \"U_top: reason\"; the search stepped "
                                "back from them (synth.parametric.critical)")

    @model_validator(mode="after")
    def _consistent(self) -> TopSpeedLimit:
        if (self.top_speed is None) != (self.design_method == ""):
            raise ValueError("top_speed, design_method: expected both set (a design) or "
                             "null and \"\" (none)")
        if self.limited_by == "upper_end" and (self.first_failure is not None
                                               or self.top_speed is None):
            raise ValueError("limited_by: 'upper_end' only with a design and a null "
                             "first_failure")
        return self
