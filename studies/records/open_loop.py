"""The open-loop study's record (studies.open_loop): flutter and divergence of the
uncontrolled section (paper Fig. 6)."""

from __future__ import annotations

from pydantic import Field, model_validator

from .base import Finite, FloatOrInf, Record, Section
from .shared import Locus

__all__ = ["CriticalSpeeds", "FlutterReducedVelocity", "TabulatedAerodynamics",
           "OpenLoopResult"]


class CriticalSpeeds(Record):
    """Critical speeds and flutter frequencies of one configuration: the state space
    (quartic C, or a derivative table's rational fit) and the frequency domain (exact C(k),
    or the table)."""

    flutter_speed: Finite | None = Field(description="state space [m/s]; null: no "
                                                     "oscillatory mode is unstable up to "
                                                     "flutter_searched_up_to")
    flutter_frequency: Finite | None = Field(description="state space [rad/s]; null as "
                                                         "flutter_speed")
    flutter_speed_exact: Finite | None = Field(description="frequency domain [m/s]; null as "
                                                           "flutter_speed")
    flutter_frequency_exact: Finite | None = Field(description="frequency domain [rad/s]; "
                                                               "null as flutter_speed")
    flutter_speed_agreement: Finite | None = Field(
        description="|flutter_speed / flutter_speed_exact - 1| [-]; null as flutter_speed")
    flutter_searched_up_to: Finite = Field(description="where the flutter search ended [m/s]")
    divergence_speed: FloatOrInf = Field(description="quartic C [m/s]; null: inf, none")
    divergence_speed_exact: FloatOrInf = Field(description="exact C(k) [m/s]; null: inf, "
                                                           "none")

    @model_validator(mode="after")
    def _flutter_fields_together(self) -> CriticalSpeeds:
        values = [self.flutter_speed, self.flutter_frequency, self.flutter_speed_exact,
                  self.flutter_frequency_exact, self.flutter_speed_agreement]
        if any(v is None for v in values) != all(v is None for v in values):
            raise ValueError("flutter_*: expected all set (a flutter point) or all null (none "
                             "up to flutter_searched_up_to)")
        return self


class FlutterReducedVelocity(Record):
    """V_r = U / (f B) of each frequency-domain flutter point [-]; null: no flutter."""

    bare_deck: Finite | None
    free_flaps: Finite | None


class TabulatedAerodynamics(Record):
    """What the open loop reports on a deck with a flutter-derivative table
    (models.tabulated_aero)."""

    assumption: str = Field(description="the hybrid model's (HYBRID_ASSUMPTION)")
    source: str = Field(description="the table's file")
    reduced_velocity_range: tuple[Finite, Finite] = Field(description="[V_r min, V_r max] "
                                                                      "of the table [-]")
    lag_terms: int = Field(ge=1, description="N, the Roger lags of the rational fit")
    lags: tuple[Finite, ...] = Field(description="gamma_l [in s b / U]")
    fit_error: Finite = Field(description="the fit's largest error, in units of each "
                                          "derivative's scale [-]")
    fit_errors: dict[str, Finite] = Field(description="per derivative (H1..A4) [-]")
    flutter_reduced_velocity: FlutterReducedVelocity


class OpenLoopResult(Record):
    """The bare deck (flaps absent) and the deck with free flaps (no controller)."""

    section: Section = Field(description="the deck with its flaps")
    quartic_fit_error: Finite = Field(description="max |C(k) - C_quartic(k)| on k in "
                                                  "[0.01, 5] [-]")
    bare_deck: CriticalSpeeds
    free_flaps: CriticalSpeeds
    bare_deck_locus: Locus = Field(description="tracked eigenvalues of the bare deck")
    free_flaps_locus: Locus = Field(description="tracked eigenvalues with free flaps")
    aerodynamics: TabulatedAerodynamics | None = Field(
        description="null: the thin-aerofoil deck of the paper (no derivative table)")
