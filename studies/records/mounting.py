"""The mounting study's record (studies.mounting): flaps on each mounting of the networks'
far side, and the tuned mass damper of the same mass."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from .base import Compensator, Finite, FloatOrInf, Record
from .evaluation import CriticalKind
from .shared import Conventions

__all__ = ["FlapMounting", "AnchorTuning", "TuningCandidate", "MassMotion", "RoundedDesign", "MountingRow", "TmdRow", "TuningGrid",
           "MountingResult"]

#: The mountings the study designs flaps on (models.FAR_SIDES, with the deck reaction): the
#: inertial ground (no mass), a compliant ground anchor, a proof mass carried by the deck, or
#: the flap hinge (a hinge impedance, no mass).
FlapMounting = Literal["ground", "anchor", "proof", "hinge"]


class AnchorTuning(Record):
    """A mass per rack and its suspension (models.AnchorParameters)."""

    mass: Finite = Field(description="m_a [kg/m], each of the two masses")
    frequency: Finite = Field(description="omega_a [rad/s]")
    damping_ratio: Finite = Field(description="zeta_a [-]")


class TuningCandidate(Record):
    """One tuning of the masses and the margin speed of its best certified design."""

    frequency: Finite = Field(description="omega_a [rad/s]")
    damping_ratio: Finite = Field(description="zeta_a [-]")
    critical_speed_margin: Finite | None = Field(
        description="margin critical speed [m/s] of the tuning's design at the row's order; "
                    "null: stable up to searched_up_to, or no design (searched_up_to null)")
    searched_up_to: Finite | None = Field(
        description="end of that design's critical-speed search [m/s]; null: no design")


class MassMotion(Record):
    """A proof mass pair under turbulence at one wind speed (studies.mass_motion)."""

    speed: Finite = Field(description="U [m/s]")
    stable: bool = Field(description="the loop is stable there (else no stationary response)")
    stroke: tuple[Finite, Finite] | None = Field(
        description="RMS stroke of each mass (le, te) relative to the deck at its pivot [m]; "
                    "null: unstable")
    force: tuple[Finite, Finite] | None = Field(
        description="RMS inertial force m_a x_a'' of each mass (le, te), the whole force it "
                    "puts on the section [N/m]; null: unstable")


class RoundedDesign(Record):
    """A chosen design with its element values rounded to three significant digits."""

    rounding: Literal["elements", "coefficients"] = Field(
        description="elements: every spring, damper and inerter of the realised network "
                    "(synth.realize_admittance) and the anchor's mass, frequency and damping "
                    "ratio rounded; coefficients: the network is not series-parallel, so the "
                    "admittance's coefficients are rounded instead")
    compensator: Compensator = Field(description="the admittance of the rounded network")
    critical_speed: Finite | None = Field(description="exact first instability [m/s]; null: "
                                                      "kind none")
    critical_speed_margin: Finite | None = Field(
        description="the margin critical speed [m/s] (studies.damping_margin)")
    kind: CriticalKind = Field(description="what the exact first instability is")


class MountingRow(Record):
    """The certified design that maximises the critical speed on one mounting, mass and
    order (issue 21 item 6)."""

    mounting: FlapMounting = Field(description="where the networks' far side is")
    mass_ratio: Finite | None = Field(description="each mass m_a over the deck's mass per "
                                                  "metre m_d [-]; null: no mass")
    order: int = Field(ge=1, description="McMillan degree of each channel's Y")
    critical_speed: Finite | None = Field(
        description="exact first instability of the loop (quartic C, the crossing test) "
                    "[m/s]; null: stable up to searched_up_to (kind none)")
    critical_speed_margin: Finite | None = Field(
        description="margin critical speed [m/s]: where the last stretch of speeds below "
                    "critical_speed begins on which a mode other than a flap mode has a "
                    "damping ratio below damping_margin (studies.damping_margin); "
                    "<= critical_speed")
    kind: CriticalKind = Field(description="what the exact first instability is")
    searched_up_to: Finite = Field(description="end of the critical-speed search [m/s]")
    top_speed: Finite = Field(description="the design's top design speed U_top [m/s] (the "
                                          "plants it was designed on: 4, 9, ... below it and "
                                          "U_top)")
    index: FloatOrInf = Field(description="index (11) over the design speeds [-] (exact "
                                          "norms); null: inf")
    certified: bool = Field(description="every channel passed the positive-real certificate "
                                        "and every design plant's loop is stable")
    method: str = Field(description="how the design was made: loop (the convex-concave "
                                    "loop from phase 1), phase1 (the loop failed: phase 1's "
                                    "compensator verified), tmd_start (the TMD start, a "
                                    "damper of tmd_start_damping, beat every synthesis)")
    limit: str = Field(description="what limits U_top (synth.max_stabilized_parameter)")
    compensator: Compensator = Field(description="the design at full precision")
    flap_chord: Finite = Field(description="both flaps' chord [m]")
    pinion_radius: Finite = Field(description="pinion radius r [m]")
    anchor: AnchorTuning | None = Field(description="the chosen mass and suspension; null: "
                                                    "no mass")
    conventions: Conventions = Field(description="inertia and mounting of the model")
    tmd_benefit: Finite | None = Field(
        description="critical_speed_margin minus the better TMD's (free or locked flaps) of "
                    "the same mass [m/s]; null: no mass or no value")
    rounded: RoundedDesign = Field(description="the design as built to three digits")
    motion: tuple[MassMotion, ...] = Field(
        description="the proof masses under turbulence (proof-mass rows only; else empty)")
    tunings: tuple[TuningCandidate, ...] = Field(
        description="the masses' tunings designed at this order, each with its design's "
                    "margin speed (the row is the best of them and, for a proof mass, the TMD "
                    "start); the star at the lowest order, the tuning chosen there at the "
                    "others; empty without a mass")
    diagnostics: tuple[str, ...] = Field(
        description="what the tool reported on the way: the loop's warnings (e.g. its "
                    "iteration cap), and failures (a loop and a verification that both failed "
                    "at a U_top, which then stepped down by one resolution: no evidence about "
                    "whether a design exists there)")


class TmdRow(Record):
    """The best-tuned TMD of one mass with the flaps free or locked (issue 21 item 6)."""

    mass_ratio: Finite = Field(description="each TMD's mass over m_d [-]")
    critical_speed: Finite | None = Field(description="exact first instability [m/s]")
    critical_speed_margin: Finite | None = Field(description="margin critical speed [m/s], "
                                                             "the tuning's objective")
    kind: CriticalKind
    frequency: Finite = Field(description="omega_a [rad/s] of the best tuning")
    damping_ratio: Finite = Field(description="zeta_a [-] of the best tuning")
    flaps: Literal["free", "locked"]
    flap_chord: Finite = Field(description="[m]")
    divergence_speed: FloatOrInf = Field(description="static divergence of the section with "
                                                     "its TMDs [m/s]; null: inf")
    motion: tuple[MassMotion, ...] = Field(
        description="the TMD masses under turbulence (flaps free only: the buffeting model "
                    "has no locked flaps; else empty)")


class TuningGrid(Record):
    """The evidence of a tuning: the margin critical speed on a grid of (omega_a, zeta_a)."""

    mass_ratio: Finite
    flaps: Literal["free", "locked"]
    stage: Literal["coarse", "fine"]
    frequency_ratios: tuple[Finite, ...] = Field(description="omega_a / omega_h [-]")
    damping_ratios: tuple[Finite, ...] = Field(description="zeta_a [-]")
    margin_speeds: tuple[tuple[Finite | None, ...], ...] = Field(
        description="[frequency][damping] margin critical speed [m/s]; null: stable up to "
                    "the search's end")


class MountingResult(Record):
    """studies.mounting: what flaps add over a TMD of the same mass."""

    ceiling: Finite = Field(description="static divergence of the section with free flaps "
                                        "(quartic C) [m/s]: no network without springs "
                                        "passes it")
    damping_margin: Finite = Field(description="zeta_m [-] of the margin critical speeds")
    tmd_start_damping: Finite = Field(
        description="the TMD start's damper, relative to the suspension's c_a [-]")
    mountings: tuple[MountingRow, ...]
    tmd: tuple[TmdRow, ...]
    tuning_grids: tuple[TuningGrid, ...]
    wall_time: Finite = Field(description="[s]")
