"""The flutter-speed frontier's record (studies.frontier): the highest top design speed of a
certified passive design, without springs and per bound on the springs."""

from __future__ import annotations

from pydantic import Field, model_validator

from .base import Compensator, Finite, FloatOrInf, Record
from .evaluation import CriticalPoint
from .shared import Conventions, SupportShares
from .top_speed import TopSpeedLimit, TopSpeedTrial

__all__ = ["TopSpeedSearch", "FrontierRow", "QuarticSpringRow",
           "PaperCouplingFrontier", "FrontierResult"]


class TopSpeedSearch(Record):
    """How U_top was searched (studies.frontier.Config), all speeds in m/s."""

    window: Finite = Field(description="each row's first range of U_top: this far below its "
                                       "end (the static divergence with its largest springs, "
                                       "or highest)")
    resolution: Finite = Field(description="the bisection's final bracket")
    lowest: Finite = Field(description="the lowest U_top searched")
    highest: Finite = Field(description="the highest U_top searched (a row ends lower at its "
                                        "static divergence)")
    speed_start: Finite = Field(description="U_i = speed_start + k speed_spacing below "
                                            "U_top, plus U_top")
    speed_spacing: Finite
    gamma_rtol: Finite = Field(description="the loop's stopping tolerance at U_top [-]")
    max_iter: int = Field(ge=1, description="the loop's iteration cap at U_top")
    shape_starts: int = Field(ge=0, description="phase 1's starts from the shapes "
                                                "(synth.stabilize)")
    random_starts: int = Field(ge=0, description="phase 1's random starts")


class FrontierRow(Record):
    """The highest top design speed with a passive design, at one bound on the springs."""

    share: Finite = Field(description="the bound on the springs' pitch support share [-] "
                                      "(0: no springs, finite Y(0))")
    springs_allowed: bool = Field(description="synthesize ran with springs=True")
    max_spring_stiffness: Finite | None = Field(
        description="the equal rack spring of that share [N/m per metre of span]; null: no "
                    "springs allowed, or a mounting where springs support nothing")
    search: TopSpeedLimit = Field(description="the search of U_top (studies.top_speed): its "
                                              "trials, and what limits it")
    index: FloatOrInf = Field(description="the index (11) of the design at top_speed [-]; "
                                          "null: inf, no design")
    converged: bool = Field(description="the loop's design at top_speed stopped on its "
                                        "tolerance (false: on its cap, phase 1's compensator, "
                                        "or no design)")
    compensator: Compensator | None = Field(description="that design; null: none")
    critical: CriticalPoint | None = Field(description="its closed loop's first instability "
                                                       "(quartic C); null: no design")
    spring_stiffness: tuple[Finite, ...] = Field(
        description="K per rack of the design [N/m per metre] (empty: no design)")
    support_shares: SupportShares | None = Field(description="of those springs; null: no "
                                                             "design")
    support_only_spring_stiffness: tuple[Finite, ...] = Field(
        description="the rack springs of the support-only deck [N/m per metre]: the design's "
                    "springs with its dampers removed (max_spring_stiffness on each rack "
                    "without a design; zeros for the row without springs)")
    support_only: CriticalPoint = Field(
        description="the first instability of the deck with just those springs and no "
                    "network (quartic C): below it the support alone is stable")
    speed_margin: Finite | None = Field(
        description="top_speed / max U_i - 1 [-], max U_i the deck's top default design "
                    "speed (negative: not even max U_i is reached); null: no design")

    @property
    def top_speed(self) -> float | None:
        """The highest U_top with a certified design [m/s] (search.top_speed)."""
        return self.search.top_speed

    @property
    def first_failure(self) -> float | None:
        """The lowest U_top tried above it without a stabilising compensator (search)."""
        return self.search.first_failure

    @property
    def divergence_speed(self) -> float:
        """Open-loop static divergence of the deck with max_spring_stiffness on each rack
        [m/s] (inf: none): no design of the row is stable above it (search.static_divergence,
        the end of its search)."""
        return self.search.static_divergence

    @property
    def trials(self) -> tuple[TopSpeedTrial, ...]:
        """Every phase-1 trial of the search (search.trials)."""
        return self.search.trials

    @model_validator(mode="after")
    def _design_fields_together(self) -> FrontierRow:
        designed = [self.top_speed is not None, self.compensator is not None,
                    self.critical is not None, self.support_shares is not None]
        if any(designed) != all(designed):
            raise ValueError("top_speed, compensator, critical, support_shares: expected all "
                             "set (a design) or all null (none)")
        return self


class QuarticSpringRow(Record):
    """Open-loop static divergence with a spring to ground on each rack, quartic C only."""

    spring_stiffness: Finite = Field(description="K per rack [N/m per metre of span]")
    divergence_speed: FloatOrInf = Field(description="[m/s]; null: inf, none")


class PaperCouplingFrontier(Record):
    """The frontier on the paper's mounting (errata E4: the flap torque only)."""

    conventions: Conventions
    no_springs: FrontierRow
    divergence_speed: FloatOrInf = Field(description="open-loop divergence of the deck with "
                                                     "free flaps [m/s]; null: inf")
    divergence_with_rack_spring: tuple[QuarticSpringRow, ...] = Field(
        description="the same with each physical row's rack spring on both racks: under "
                    "this mounting a spring pulls the flaps, not the deck, and only lowers it")


class FrontierResult(Record):
    """The highest top design speed of a certified passive design (studies.frontier)."""

    conventions: Conventions = Field(description="those of the rows")
    flap_chord: Finite = Field(description="[m]")
    pinion_radius: Finite = Field(description="[m]")
    order: int = Field(ge=1, description="per channel (with springs it counts the pole at "
                                         "s = 0)")
    search: TopSpeedSearch
    divergence_speed: FloatOrInf = Field(description="open-loop divergence of the deck with "
                                                     "free flaps [m/s]; null: inf")
    no_springs: FrontierRow
    by_share: tuple[FrontierRow, ...] = Field(description="one row per bound on the support "
                                                          "share, by increasing share")
    paper_coupling: PaperCouplingFrontier | None = Field(description="null: not asked")
    wall_time: Finite = Field(description="of run [s]")
