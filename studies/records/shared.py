"""Records that several studies share: modelling conventions, a geometry, support shares,
sensitivity curves, a root locus and the typed key of a design variant."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Literal, get_args

import numpy as np
from pydantic import Field, model_validator

from ..exceptions import InvalidConfigError
from .base import Finite, FloatOrInf, Record

__all__ = ["Inertia", "MountingName", "Conventions", "Geometry", "SupportShares",
           "Curves", "Locus", "VariantKind", "VariantKey"]

#: Errata E3: the flap inertia of the paper's Table 2 or the physical one (models
#: INERTIA_CONVENTIONS).
Inertia = Literal["paper", "physical"]
#: Where the networks' far side is attached (models.Mounting, named as models.MOUNTING_NAMES,
#: errata E4): "paper" the inertial ground with the deck reaction left out (the paper's torque
#: only), "ground" the same ground with it, "hinge" the deck across the flap hinge, "anchor" /
#: "proof" a mass per rack hung from the inertial frame / from the deck
#: (studies.designs.design_mounting: the deck file's [anchor] or models.default_anchor).
MountingName = Literal["paper", "ground", "hinge", "anchor", "proof"]


@dataclass(frozen=True)
class Conventions:
    """The modelling choices of errata E3 (flap inertia) and E4 (where the networks' far side
    is attached, `MountingName`): one field each, so no contradictory pair can be built.

    A plain frozen dataclass (built positionally across the studies, taken apart with
    dataclasses.astuple), validated here and, inside a record, by pydantic from its types.
    """

    inertia: Annotated[Inertia, Field(description="flap inertia convention (errata E3)")] = \
        "paper"
    mounting: Annotated[MountingName, Field(
        description="where the networks' far side is attached (models.Mounting.name; errata "
                    "E4: 'paper' is the inertial ground without the deck reaction)")] = "paper"

    def __post_init__(self):
        for name, kind in (("inertia", Inertia), ("mounting", MountingName)):
            allowed = get_args(kind)
            if getattr(self, name) not in allowed:
                raise InvalidConfigError(f"conventions.{name}: expected one of {allowed}, "
                                         f"found {getattr(self, name)!r}")


class Geometry(Record):
    """A flap chord and a pinion radius."""

    flap_chord: Finite = Field(description="both flaps' chord [m]")
    pinion_radius: Finite = Field(description="pinion radius r [m]")


class SupportShares(Record):
    """The deck stiffness that springs to ground add (studies.designs.support_shares)."""

    pitch: Finite = Field(description="added pitch stiffness / (J_d omega_alpha^2) [-]")
    heave: Finite = Field(description="added heave stiffness / (m_d omega_h^2) [-]")


class Curves(Record):
    """sigma_max(S(j omega)) of a design, one row per design speed U_i."""

    omega: tuple[Finite, ...] = Field(description="frequencies [rad/s]")
    sigma: tuple[tuple[FloatOrInf, ...], ...] = Field(
        description="sigma_max(S(j omega)) [-] per U_i (rows) and frequency (columns); "
                    "null (inf) where the loop is unstable")

    @model_validator(mode="after")
    def _rows_match(self) -> Curves:
        if any(len(row) != len(self.omega) for row in self.sigma):
            raise ValueError(f"sigma: expected rows of {len(self.omega)} values (one per "
                             f"omega), found lengths {sorted({len(r) for r in self.sigma})}")
        return self


class Locus(Record):
    """Tracked eigenvalues of a loop along a wind sweep (a root locus)."""

    speeds: tuple[Finite, ...] = Field(description="wind speeds [m/s]")
    real: tuple[tuple[Finite, ...], ...] = Field(
        description="Re lambda [1/s], one row per speed, one column per tracked mode")
    imag: tuple[tuple[Finite, ...], ...] = Field(description="Im lambda [rad/s], as real")

    @model_validator(mode="after")
    def _shapes_match(self) -> Locus:
        if len(self.real) != len(self.speeds) or len(self.imag) != len(self.speeds) or any(
                len(a) != len(b) for a, b in zip(self.real, self.imag)):
            raise ValueError("real, imag: expected one row per speed, of equal lengths")
        return self

    @classmethod
    def of(cls, speeds, eigenvalues) -> Locus:
        """From speeds [m/s] and a (speeds, modes) array of complex eigenvalues."""
        values = np.asarray(eigenvalues, dtype=complex)
        return cls(speeds=tuple(float(u) for u in speeds),
                   real=tuple(map(tuple, values.real.tolist())),
                   imag=tuple(map(tuple, values.imag.tolist())))

    def eigenvalues(self) -> np.ndarray:
        """The (speeds, modes) complex eigenvalues [1/s]."""
        return np.asarray(self.real) + 1j * np.asarray(self.imag)


#: What a design variant is: independent channels at the headline's conventions, a
#: symmetric design under other conventions, a design with springs to ground, or the
#: headline (or another bound's design) redone over speeds added between the U_i.
VariantKind = Literal["independent", "conventions", "springs", "speed_refined"]


class VariantKey(Record):
    """Which variant a design or an evaluation is; ``slug`` names its files.

    Replaces the text keys that were parsed back by string surgery: the fields say what
    the variant is, ``label`` is the text the report shows, ``slug`` the file-name form.
    """

    kind: VariantKind = Field(description="what the variant is (VariantKind)")
    conventions: Conventions = Field(description="the conventions it is designed or "
                                                 "evaluated under")
    pinion_radius_bound: Finite | None = Field(
        None, description="speed-refined variants: the bound on r [m] of the design that "
                          "was refined; null: the headline bound (and for other kinds)")

    @model_validator(mode="after")
    def _bound_only_when_refined(self) -> VariantKey:
        if self.pinion_radius_bound is not None and self.kind != "speed_refined":
            raise ValueError(f"pinion_radius_bound: only a speed_refined variant has one, "
                             f"found kind {self.kind!r}")
        return self

    @property
    def label(self) -> str:
        """The variant as the report names it (e.g. "inertia=physical,mounting=ground,
        springs", without the line break)."""
        c = self.conventions
        if self.kind == "independent":
            return "independent"
        if self.kind == "speed_refined":
            bound = self.pinion_radius_bound
            return "speed_refined" + ("" if bound is None else f",bound={bound:g}")
        words = [f"inertia={c.inertia}", f"mounting={c.mounting}"]
        words += ["springs"] if self.kind == "springs" else []
        return ",".join(words)

    @property
    def slug(self) -> str:
        """A file-name form of the label ("=" -> "-", "," -> "_")."""
        return self.label.replace("=", "-").replace(",", "_")
