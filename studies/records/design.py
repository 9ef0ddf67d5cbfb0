"""The design studies' records (studies.first_order, studies.second_order through
studies.passive_design): one design, its variants, and the study."""

from __future__ import annotations

from typing import Annotated, Any, Literal, Union

from pydantic import Discriminator, Field, Tag, model_validator

from .base import Compensator, Finite, FloatOrInf, Record
from .certificate import CertificateSummary, Diagnostics
from .evaluation import Evaluation
from .network import DesignNetwork
from .shared import Conventions, Curves, Geometry, Locus, SupportShares, VariantKey
from .top_speed import TopSpeedLimit

__all__ = ["LocalOptimum", "local_optima_of", "Refinement", "SpeedRefinement", "SpringRow", "DivergenceRow", "Feasibility",
           "SpringSummary", "DesignEntry", "VariantFailure", "DesignOrFailure",
           "DesignVariant", "TableRow", "GeometryTable", "DesignStudyResult"]


class LocalOptimum(Record):
    """One local optimum the refinement of one parameter saw: the best solve of one basin
    of its coarse scan (synth.refine_geometry)."""

    value: Finite = Field(description="the parameter's value there [m]")
    index: FloatOrInf = Field(description="the index there [-]; null: inf, no design")


def local_optima_of(seen) -> dict[str, tuple[LocalOptimum, ...]]:
    """The records of synth.GeometryRefinement.local_optima (name -> (value, index) pairs)."""
    return {str(name): tuple(LocalOptimum(value=float(v), index=float(f)) for v, f in pairs)
            for name, pairs in seen.items()}


class Refinement(Record):
    """How a bound's design was refined (synth.refine_geometry): where it started and what
    the search found."""

    grid_best: Geometry = Field(description="the best grid point under the bound")
    grid_index: FloatOrInf = Field(description="its index [-]; null: inf, no design")
    active_bounds: dict[str, Literal["lower", "upper", ""]] = Field(
        description="per refined parameter, the bound it ends on (\"\": inside)")
    solves: int = Field(ge=0, description="designs solved by the search")
    local_optima: dict[str, tuple[LocalOptimum, ...]] = Field(
        description="per refined parameter, the local optima its search saw, by increasing "
                    "value (the index need not be unimodal in a parameter: more than one "
                    "says so; one for a parameter that ends on a bound)")


class SpeedRefinement(Record):
    """How a speed-refined design's plant set grew: the worst speed between the U_i joined
    the set until the continuous index agreed with the set's index."""

    added_speeds: tuple[Finite, ...] = Field(description="speeds added to the U_i [m/s], "
                                                         "in the order they were added")
    set_index: FloatOrInf = Field(description="the index over the U_i and the added speeds "
                                              "[-]; null: inf")
    agreement: FloatOrInf = Field(description="continuous index / set_index - 1 at the end "
                                              "[-]; null: inf")
    rounds: int = Field(ge=0, description="designs made (0: the bound's own design already "
                                          "agreed, passive_design.variants._agrees_between_speeds)")
    converged: bool = Field(description="agreement within passive_design."
                                        "SPEED_REFINED_RTOL within the rounds allowed")


class SpringRow(Record):
    """Open-loop static divergence with a spring to ground on each rack."""

    spring_stiffness: Finite = Field(description="K per rack [N/m per metre of span]")
    divergence_speed: FloatOrInf = Field(description="quartic C [m/s]; null: inf, none")
    divergence_speed_exact: FloatOrInf = Field(description="exact C [m/s]; null: inf, none")


class DivergenceRow(Record):
    """Open-loop static divergence of one flap chord, free and with rack springs."""

    flap_chord: Finite = Field(description="[m]")
    divergence_speed: FloatOrInf = Field(description="quartic C [m/s]; null: inf, none")
    divergence_speed_exact: FloatOrInf = Field(description="exact C [m/s]; null: inf, none")
    divergence_with_rack_spring: tuple[SpringRow, ...]


class Feasibility(Record):
    """Static evidence: divergence per chord against the highest speed a design must meet."""

    max_wind_speed: Finite = Field(description="max U_i, or U_m with a speed margin "
                                               "(studies.passive_design.Config.speed_margin)"
                                               " [m/s]")
    pinion_radius: Finite = Field(description="[m]")
    conventions: Conventions
    divergence_by_chord: tuple[DivergenceRow, ...]

    @property
    def feasible_without_spring(self) -> list[float]:
        """Chords [m] that diverge above max_wind_speed with free flaps."""
        return [r.flap_chord for r in self.divergence_by_chord
                if r.divergence_speed > self.max_wind_speed]

    @property
    def feasible_with_some_spring(self) -> list[float]:
        """Chords [m] that diverge above max_wind_speed with one of the tabulated springs."""
        return [r.flap_chord for r in self.divergence_by_chord
                if max(x.divergence_speed for x in r.divergence_with_rack_spring)
                > self.max_wind_speed]


class SpringSummary(Record):
    """What the springs to ground of a design do (designs with springs only)."""

    spring_stiffness: tuple[Finite, ...] = Field(
        description="K_j = lim s Y_j(s) per channel [N/m per metre of span]")
    support_shares: SupportShares
    max_support_share: Finite | None = Field(
        description="the design's bound on the pitch share [-]; null: on this mounting "
                    "springs add no pitch support, so the share bounds nothing")
    max_spring_stiffness: Finite | None = Field(
        description="the bound on each K that max_support_share gives [N/m per metre]; null "
                    "as max_support_share")
    divergence_speed: Finite | None = Field(
        description="static divergence of the deck with the springs, quartic C [m/s]; null: "
                    "none up to the search limit")
    divergence_speed_exact: Finite | None = Field(description="the same with the exact C")
    flutter_speed: Finite | None = Field(
        description="the first oscillatory instability of the closed loop on the "
                    "critical-speed search [m/s]; null: none up to the search's end (the "
                    "design's evaluation.critical.searched_up_to)")
    top_speed: Finite = Field(description="the highest design speed U_i of this design [m/s]")
    evidence: Feasibility | None = Field(
        description="null: the design meets every U_i of the study; else the static "
                    "evidence (with the stiffest admissible spring among its rack springs) of "
                    "why none does, the design then being made at the highest top speed "
                    "the critical-speed search reaches below the static limit that evidence "
                    "shows (top_speed_search)")
    top_speed_search: TopSpeedLimit | None = Field(
        None, description="null: the design meets every U_i of the study; else the "
                          "critical-speed search (studies.top_speed) that set top_speed, with "
                          "what limits it (limited_by, limit)")


class DesignEntry(Record):
    """One verified design with its geometry and evaluation (studies.passive_design)."""

    compensator: Compensator
    pinion_radius: Finite = Field(description="r [m]")
    pinion_radius_bound: Finite = Field(description="the bound on r it was designed under [m]")
    flap_chord: Finite = Field(description="[m]")
    conventions: Conventions
    evaluation: Evaluation = Field(description="its evaluation over the study's U_i; its "
                                               "index is the design's")
    certificate: CertificateSummary
    gamma_history: tuple[FloatOrInf, ...] = Field(description="the loop's gamma per "
                                                              "iteration [-]")
    iterations: int = Field(ge=0)
    converged: bool = Field(description="the loop stopped on its tolerance, not its cap")
    diagnostics: Diagnostics
    network: DesignNetwork = Field(description="the realised network, values per metre of "
                                               "span")
    wall_time: Finite = Field(description="[s]")
    refinement: Refinement | None = Field(None, description="null: not refined")
    warnings: tuple[str, ...] = Field((), description="what the synthesis warned")
    springs: SpringSummary | None = Field(None, description="null: no springs to ground")
    speed_refinement: SpeedRefinement | None = Field(
        None, description="null: not a speed-refined design")

    @property
    def index(self) -> float:
        """The design's index (11) over the U_i, the evaluation's [-] (inf: unstable)."""
        return self.evaluation.index

    @property
    def symmetric(self) -> bool:
        return self.compensator.is_symmetric()

    @property
    def stability_margin(self) -> float | None:
        """The closed-loop critical speed minus max U_i [m/s]; None: no critical speed up
        to the search's top."""
        speed = self.evaluation.critical.speed
        return None if speed is None else speed - max(self.evaluation.wind_speeds)


class VariantFailure(Record):
    """A variant without a design: the error, and for a convention the static evidence."""

    error: str = Field(description="the synth error's type and message")
    failure: Literal["no_design", "tool_failure"] = Field(
        "no_design", description="why, as synth.loop.geometry names it: the synthesis's verdict "
                                 "that it found none, or a numerical failure of the tool "
                                 "(nothing is known about whether a design exists)")
    conventions: Conventions | None = Field(None, description="null: the headline's")
    feasibility: Feasibility | None = Field(None, description="null: not tabulated "
                                                              "(independent channels)")
    top_speed_search: TopSpeedLimit | None = Field(
        None, description="a design with springs: the critical-speed search that found no "
                          "top speed with a design, and what limits it; null: none ran")


def _outcome(value: Any) -> str:
    keys = value if isinstance(value, dict) else getattr(type(value), "model_fields", {})
    return "failure" if "error" in keys else "design"


#: A design, or why there is none.
DesignOrFailure = Annotated[Union[Annotated[DesignEntry, Tag("design")],
                                  Annotated[VariantFailure, Tag("failure")]],
                            Discriminator(_outcome)]


class DesignVariant(Record):
    """One variant of a design study and its outcome."""

    key: VariantKey
    outcome: DesignOrFailure


class TableRow(Record):
    """One solve of a geometry search."""

    params: Geometry
    index: FloatOrInf = Field(description="[-]; null: inf, no design")
    stage: Literal["grid", "seed", "warm", "refine"] = Field(
        description="synth.GeometryPoint.stage")
    error: str = Field(description="why no design was found (\"\" with one)")
    failure: Literal["", "no_design", "start_rejected", "tool_failure"] = Field(
        description="synth.GeometryPoint.failure: \"\" with a design, else the kind of "
                    "failure")


class GeometryTable(Record):
    """Every solve of the grid and the refinement that one bound's design saw."""

    pinion_radius_bound: Finite = Field(description="[m]")
    rows: tuple[TableRow, ...]


class DesignStudyResult(Record):
    """A design study: one refined design per bound on r, the variants and the evidence."""

    order: int = Field(ge=1, description="compensator order per channel")
    headline_bound: Finite = Field(description="the bound on r [m] of the headline design")
    baseline_index: FloatOrInf = Field(
        description="the paper's lag design's index on the same plants [-]; null: inf")
    by_radius_bound: tuple[DesignEntry, ...] = Field(
        min_length=1, description="one refined design per bound on r, by increasing bound")
    geometry_tables: tuple[GeometryTable, ...] = Field(description="per bound, every solve")
    feasibility: Feasibility = Field(description="the static evidence at the headline's r")
    variants: tuple[DesignVariant, ...] = Field(
        description="independent channels, the other conventions of errata E3/E4, the "
                    "designs with springs and the speed-refined designs (empty: not asked)")
    sensitivity: Curves = Field(description="the headline's sigma_max(S) per U_i")
    locus: Locus | None = Field(None, description="the headline's closed-loop root locus; "
                                                  "null: not drawn (the main job draws it)")
    wall_time_total: Finite | None = Field(None, description="[s]; null: not measured "
                                                             "(only the CLI measures it)")

    @model_validator(mode="after")
    def _headline_and_keys(self) -> DesignStudyResult:
        bounds = [e.pinion_radius_bound for e in self.by_radius_bound]
        if self.headline_bound not in bounds:
            raise ValueError(f"headline_bound: expected one of the designs' bounds {bounds}, "
                             f"found {self.headline_bound!r}")
        labels = [v.key.label for v in self.variants]
        if len(set(labels)) != len(labels):
            raise ValueError(f"variants: expected distinct keys, found {labels}")
        return self

    @property
    def headline(self) -> DesignEntry:
        """The design of the headline bound."""
        return next(e for e in self.by_radius_bound
                    if e.pinion_radius_bound == self.headline_bound)

    def variant(self, key: VariantKey) -> DesignEntry | VariantFailure:
        """The outcome of the variant ``key``.

        Raises
        ------
        KeyError
            No such variant (e.g. variants were not asked).
        """
        for variant in self.variants:
            if variant.key == key:
                return variant.outcome
        raise KeyError(key.label)

    def designs(self) -> list[tuple[VariantKey, DesignEntry]]:
        """The variants that have a design, in order."""
        return [(v.key, v.outcome) for v in self.variants
                if isinstance(v.outcome, DesignEntry)]
