"""The cost benchmark's record (studies.benchmark_synth): the convex-concave loop's cost,
where it goes, and how it compares with SLSQP."""

from __future__ import annotations

from pydantic import Field

from .base import Finite, FloatOrInf, Record
from .evaluation import CriticalPoint
from .top_speed import TopSpeedLimit

__all__ = ["CostConfig", "Case", "Profile", "Comparison", "PhaseOneCase", "CriticalCase",
           "CostResult"]


class CostConfig(Record):
    """The benchmark's knobs (studies.benchmark_synth.Config)."""

    n_plants: tuple[int, ...] = Field(description="family sizes")
    orders: tuple[int, ...] = Field(description="compensator orders")
    family: str = Field(description="the plant family (benchmark_synth.FAMILIES)")
    gamma_rtol: Finite = Field(description="the loop's stopping tolerance [-]")
    max_iter: int = Field(ge=1)
    slsqp_starts: int = Field(ge=1)
    geometries: tuple[tuple[Finite, Finite], ...] = Field(
        description="(flap chord, pinion radius) [m] of the comparison")


class Case(Record):
    """One (family size, order) run of the loop."""

    n_plants: int = Field(ge=1)
    order: int = Field(ge=1)
    index: FloatOrInf = Field(description="[-]")
    iterations: int = Field(ge=0)
    converged: bool
    iteration_times: tuple[Finite, ...] = Field(description="per iteration [s]")
    total_time: Finite = Field(description="with the initial search and the verification [s]")
    gamma_history: tuple[FloatOrInf, ...] = Field(description="[-]")


class Profile(Record):
    """Where the time of one bridge design goes."""

    case: str
    index: FloatOrInf = Field(description="[-]")
    total_time: Finite = Field(description="[s]")
    timings: dict[str, Finite] = Field(description="seconds per phase "
                                                   "(synth.PassiveDesign.timings)")
    solver_iterations: tuple[int, ...] = Field(description="per convex step")


class Comparison(Record):
    """The loop and SLSQP on one problem: best index and time to within TARGET_RTOL."""

    flap_chord: Finite = Field(description="[m]")
    pinion_radius: Finite = Field(description="[m]")
    order: int = Field(ge=1)
    loop_index: FloatOrInf = Field(description="[-]")
    loop_time: Finite = Field(description="[s]")
    loop_time_to_target: Finite | None = Field(description="[s]; null: never within target")
    slsqp_index: FloatOrInf = Field(description="[-]")
    slsqp_time: Finite = Field(description="[s]")
    slsqp_time_to_target: Finite | None = Field(description="[s]; null: never within target")

    @property
    def speed_up(self) -> float | None:
        """SLSQP's time to the target over the loop's (None if either never gets there)."""
        if self.loop_time_to_target is None or self.slsqp_time_to_target is None:
            return None
        return self.slsqp_time_to_target / self.loop_time_to_target


class PhaseOneCase(Record):
    """Phase 1 (synth.stabilize) and the shapes (synth.initial_compensator) on one family."""

    family: str = Field(description="the plant family (benchmark_synth: a bridge mounting or "
                                    "a synthetic family)")
    order: int = Field(ge=1, description="per channel (with springs, counting the pole at 0)")
    n_plants: int = Field(ge=1)
    springs: bool = Field(description="springs to ground allowed (Y = K/s + Y0)")
    shapes_stabilize: bool = Field(description="a shape of synth.start.initial stabilises every "
                                               "plant")
    shapes_time: Finite = Field(description="wall time of the shapes' search [s]")
    stabilizes: bool = Field(description="phase 1 found a stabilising compensator")
    margin: Finite | None = Field(description="phase 1's best margin, -max_i spectral "
                                              "abscissa [1/s]; null: not finite")
    source: str = Field(description="the start phase 1's answer came from (warm[k], "
                                    "shape[k], random[k], continuation)")
    iterations: int = Field(ge=0, description="BFGS iterations over every start")
    time: Finite = Field(description="phase 1's wall time [s]")
    cpu_time: Finite = Field(description="phase 1's CPU time in this process [s]")


class CriticalCase(Record):
    """The critical-parameter search (studies.top_speed, synth.max_stabilized_parameter) on
    one family: the highest top parameter phase 1 reaches, and the loop's design there."""

    family: str
    order: int = Field(ge=1)
    springs: bool
    search: TopSpeedLimit = Field(description="the search (parameters in the family's units: "
                                              "m/s on the bridge)")
    index: FloatOrInf = Field(description="the design's index at the top [-]; null: inf, none")
    index_rtol: Finite | None = Field(
        default=None, description="the relative accuracy to which the index is known: the "
                                  "agreement its verification held the two exact norm methods "
                                  "to at the plant of the index (synth.certify.design."
                                  "norm_agreement_rtol, 1e-6 or coarser where the conditioning "
                                  "allows no better); null: no design")
    critical: CriticalPoint | None = Field(
        description="the design's closed-loop first instability (quartic C; bridge "
                    "families); null: a synthetic family, or no design")
    cpu_time: Finite = Field(description="the search's CPU time in this process [s]")


class CostResult(Record):
    """One part of the benchmark: cases, profiles, comparisons or phase 1's cases (the
    others empty)."""

    config: CostConfig
    cases: tuple[Case, ...] = ()
    profiles: tuple[Profile, ...] = ()
    comparisons: tuple[Comparison, ...] = ()
    phase1_cases: tuple[PhaseOneCase, ...] = ()
    critical_cases: tuple[CriticalCase, ...] = ()
