"""The robustness study's record (studies.robustness): the unstructured bracket, the index
against the order, margins, the Monte Carlo over the deck and the robust design."""

from __future__ import annotations

import math

from pydantic import Field, model_validator

from .base import Compensator, Finite, FloatOrInf, Record
from .certificate import CertificateSummary, Diagnostics
from .design import DesignOrFailure
from .shared import Conventions, Geometry

__all__ = ["BracketRow", "DesignNorms", "OrderRow", "GuaranteedMargins", "WorstDiskMargin",
           "MarginRow", "Quantiles", "Spread", "MonteCarloDesign", "MonteCarloSummary",
           "AddedPlant", "RobustDesign", "RobustnessResult"]


class BracketRow(Record):
    """The unstructured optimum of one plant, bracketed (synth.certify.limits)."""

    wind_speed: Finite = Field(description="[m/s]")
    lower: Finite = Field(description="synth.sensitivity_lower_bound: a lower bound on "
                                      "||S||_inf over every stabilising LTI K [-] (1 without "
                                      "an RHP pole or zero)")
    upper: Finite | None = Field(description="synth.sensitivity_upper_estimate: ||S||_inf "
                                             "of a mixsyn controller, achievable [-]; null: "
                                             "that synthesis failed")
    rhp_poles: int = Field(ge=0)
    rhp_zeros: int = Field(ge=0)


class DesignNorms(Record):
    """A design's ||S||_inf per wind speed at the bracket's geometry."""

    name: str
    per_speed_norm: tuple[FloatOrInf, ...] = Field(
        description="||S(U_i)||_inf at the bracket's speeds [-]; null: inf, unstable there")


class OrderRow(Record):
    """A symmetric passive design of one order at one geometry (warm started from the order
    below)."""

    order: int = Field(ge=1)
    pinion_radius_bound: Finite = Field(description="[m] (r sits on its bound)")
    flap_chord: Finite = Field(description="[m]")
    index: Finite = Field(description="max_i ||S_i||_inf over the design speeds [-]")
    gap_to_lower: Finite = Field(description="index / max_i lower - 1 [-]")
    gap_to_upper: Finite | None = Field(description="index / max_i upper - 1 [-] (the price "
                                                    "of passivity); null: no upper estimate")
    converged: bool
    iterations: int = Field(ge=0)
    compensator: Compensator


class GuaranteedMargins(Record):
    """synth.guaranteed_margins(gamma) of a design's index gamma."""

    gain_margin: FloatOrInf = Field(description="upper gain factor gamma / (gamma - 1) [-]; "
                                                "null: inf (gamma = 1)")
    lower_gain_margin: Finite = Field(description="gamma / (gamma + 1) [-]")
    phase_margin: Finite = Field(description="2 arcsin(1 / (2 gamma)) [rad]")


class WorstDiskMargin(Record):
    """The worst (smallest alpha) balanced disk margin over a design's plants
    (synth.disk_margin)."""

    alpha: FloatOrInf = Field(description="1 / ||S - I/2||_inf [-]; null: inf (S = I/2)")
    gain_interval: tuple[Finite, FloatOrInf] = Field(
        description="(lower, upper) gain factors tolerated [-]; upper null: inf")
    phase_margin: Finite = Field(description="[rad]")
    frequency: FloatOrInf = Field(description="where the peak is [rad/s]; null: inf, the "
                                              "peak is at infinity")
    wind_speed: Finite = Field(description="the speed of the plant where it is worst [m/s]")


class MarginRow(Record):
    """A design's margins over its own plants (synth.certify.margins)."""

    name: str
    pinion_radius: Finite = Field(description="[m]")
    flap_chord: Finite = Field(description="[m]")
    index: FloatOrInf = Field(description="gamma = max_i ||S_i||_inf [-]; null: inf, a loop "
                                          "is unstable")
    guaranteed: GuaranteedMargins | None = Field(description="null: the index is inf")
    disk: WorstDiskMargin | None = Field(description="null: the index is inf (a loop is "
                                                     "unstable: disk margin alpha 0)")

    @model_validator(mode="after")
    def _margins_iff_stable(self) -> MarginRow:
        stable = math.isfinite(self.index)
        if (self.guaranteed is not None) != stable or (self.disk is not None) != stable:
            raise ValueError("guaranteed, disk: expected both set for a finite index and "
                             "both null for an infinite one")
        return self


class Quantiles(Record):
    """Sample quantiles (numpy "inverted_cdf": values of the samples, no interpolation)."""

    q05: FloatOrInf = Field(description="5 %; null: inf")
    q50: FloatOrInf = Field(description="50 %; null: inf")
    q95: FloatOrInf = Field(description="95 %; null: inf")


class Spread(Record):
    """The sampled spread: relative half-widths of uniform factors [-], and the range of the
    structural damping ratios."""

    mass: Finite
    inertia: Finite
    heave_frequency: Finite
    pitch_frequency: Finite
    air_density: Finite
    flap_frequency: Finite
    damping_ratio: tuple[Finite, Finite] = Field(description="(lowest, highest) [-]")


class MonteCarloDesign(Record):
    """One design over the Monte Carlo samples."""

    name: str = Field(description="the design's name")
    pinion_radius: Finite = Field(description="[m], its own geometry")
    flap_chord: Finite = Field(description="[m]")
    conventions: Conventions
    critical_speed_quantiles: Quantiles = Field(
        description="of the closed-loop critical speed [m/s] (inf: no instability up to the "
                    "search's end, studies.designs.sweep_end of the sample's section)")
    index_quantiles: Quantiles = Field(
        description="of the index over the design speeds below each sample's own free-flap "
                    "divergence speed (with springs: its divergence speed with them) [-] "
                    "(inf: unstable at one of them; the open loop's index is 1 where stable)")
    stable_fraction: Finite = Field(description="share of samples stable at every design "
                                                "speed [-]")
    divergence_fraction: Finite = Field(description="share whose first instability is a "
                                                    "static divergence [-]")
    critical_speeds: tuple[FloatOrInf, ...] = Field(description="per sample [m/s]; null as "
                                                                "in the quantiles")
    indices: tuple[FloatOrInf, ...] = Field(description="per sample [-]; null as in the "
                                                        "quantiles")


class MonteCarloSummary(Record):
    """The Monte Carlo over the deck and flap parameters."""

    samples: int = Field(ge=1)
    seed: int = Field(ge=0)
    spread: Spread
    divergence_speed_quantiles: Quantiles = Field(
        description="of the free-flap divergence speed at the headline chord [m/s]")
    designs: tuple[MonteCarloDesign, ...]


class AddedPlant(Record):
    """A training plant of the robust design's set."""

    sample: int = Field(ge=0, description="the training sample")
    wind_speed: Finite = Field(description="U [m/s]")


class RobustDesign(Record):
    """The robust first-order design: one synth.synthesize over the nominal plants and
    training plants of sampled decks, chosen by a cutting plane."""

    compensator: Compensator
    pinion_radius: Finite = Field(description="[m]")
    flap_chord: Finite = Field(description="[m]")
    conventions: Conventions
    index: FloatOrInf = Field(description="max_i ||S_i||_inf over the nominal plants at the "
                                          "U_i, exact norms [-]")
    certificate: CertificateSummary
    gamma_history: tuple[FloatOrInf, ...]
    iterations: int = Field(ge=0)
    converged: bool = Field(description="the synthesis converged and the cutting plane "
                                        "stopped by its rule, not its round cap")
    diagnostics: Diagnostics
    headline_index: FloatOrInf = Field(description="the nominal headline design's index [-]")
    seed: int = Field(ge=0, description="of the training stream")
    training_samples: int = Field(ge=1, description="sampled decks, each giving a plant at "
                                                    "every U_i below its own divergence")
    training_index: FloatOrInf = Field(description="the design's worst ||S||_inf over all "
                                                   "training plants [-]; null: inf")
    training_index_history: tuple[FloatOrInf, ...] = Field(
        description="that worst value for the design of every round, the headline's first")
    rounds: int = Field(ge=0, description="redesigns after the headline (0: the headline "
                                             "already met the training plants)")
    plants: int = Field(ge=1, description="plants of the final synthesis")
    added_plants: tuple[AddedPlant, ...]
    wall_time: Finite = Field(description="[s]")

    @property
    def symmetric(self) -> bool:
        return self.compensator.is_symmetric()

    @property
    def nominal_cost(self) -> float:
        """index / headline_index - 1 [-]: what robustness costs on the nominal deck."""
        return self.index / self.headline_index - 1.0


class RobustnessResult(Record):
    """How good a passive network can be, and how robust it is."""

    geometry: Geometry = Field(description="of the bracket's plants")
    conventions: Conventions
    wind_speeds: tuple[Finite, ...] = Field(description="the design speeds U_i [m/s]")
    lower_bound: tuple[BracketRow, ...] = Field(description="one per U_i")
    design_norms: tuple[DesignNorms, ...]
    by_order: tuple[OrderRow, ...]
    margins: tuple[MarginRow, ...]
    monte_carlo: MonteCarloSummary | None = Field(description="null: not run (no samples)")
    robust_design: RobustDesign | None = Field(description="null: not built (no samples)")
    spring_design: DesignOrFailure | None = Field(
        description="the Monte Carlo's design with springs to ground (studies.robustness."
                    "spring_design), or why there is none; null: not built (no samples)")
    wall_time: Finite = Field(description="of run [s]")
