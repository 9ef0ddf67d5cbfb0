"""Physical parameters of a bridge-deck section with leading- and trailing-edge flaps.

All quantities are SI and per unit span. The defaults are the Akashi-Kaikyo bridge section of
Table 2 of the reference paper (Zhao, Limebeer & Graham), with the paper's optimal flap chord
of 1.5579 m on both edges (Section 4).

Geometry (paper Fig. 2): the deck, flaps included, spans 2b; in units of the half chord b the
chord is -1 <= x <= 1, the leading-edge (LE) flap covers -1 <= x <= c_l and the trailing-edge
(TE) flap c_t <= x <= 1, so c_l = -1 + chord_LE / b and c_t = 1 - chord_TE / b. The elastic
axis and the origin O are at mid-chord (a = 0).
"""

from __future__ import annotations

import dataclasses
import difflib
import sys
from dataclasses import dataclass
from pathlib import Path

from .exceptions import InvalidFlutterDerivativesError, InvalidParameterError
from .flutter_derivatives import FlutterDerivativeTable, read_flutter_derivatives
from .tabulated_aero import DEFAULT_LAG_TERMS, HYBRID_ASSUMPTION
from .validation import check_interval, check_nonnegative, check_positive

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised only on Python 3.10
    import tomli as tomllib

__all__ = [
    "INERTIA_CONVENTIONS",
    "DeckParameters",
    "FlapParameters",
    "AnchorParameters",
    "AerodynamicParameters",
    "STRUCTURAL_KEYS",
    "BridgeSection",
    "default_anchor",
    "load_anchor",
    "load_section",
]

#: Names of the flap-inertia conventions of errata E3.
#: "paper": J = rho d l^3 / 3 (a thin plate about its hinge) and then the parallel-axis terms of
#: Section 2.1 on top, as printed (I_flap = 7/12 m l^2). "physical": the flap's own inertia is
#: about its centre, J = m l^2 / 12, so that I_flap = m l^2 / 3 about the hinge.
INERTIA_CONVENTIONS = ("paper", "physical")


def _set_checked(instance, owner: str, names, check) -> None:
    """Validate fields with one of the rules of `models.validation`; store them as float."""
    for name in names:
        object.__setattr__(instance, name, check(getattr(instance, name), f"{owner}.{name}"))


@dataclass(frozen=True)
class DeckParameters:
    """The main deck and the air (paper Table 2).

    Parameters
    ----------
    half_chord : float
        b [m], half the width of the whole section, flaps included.
    mass : float
        m_d [kg/m], mass of the deck without its flaps.
    inertia : float
        J_d [kg m^2/m], torsional inertia of the deck without its flaps about the deck's own
        centre of mass (the parallel-axis term m_d (b (c_t + c_l)/2)^2 of Section 2.1 is added
        to it; for equal flaps the centre is O and the distinction vanishes).
    heave_frequency : float
        omega_h [rad/s], K_h = m omega_h^2 with m the mass of the whole assembly.
    pitch_frequency : float
        omega_alpha [rad/s], K_alpha = I_alpha omega_alpha^2.
    air_density : float
        rho [kg/m^3].
    heave_damping_ratio, pitch_damping_ratio : float
        Structural damping ratios [-] (the paper uses none).

    Raises
    ------
    InvalidParameterError
        A field that is not a finite real number > 0 (>= 0 for the damping ratios); the
        fields are stored as float.
    """

    half_chord: float = 15.0
    mass: float = 33600.0
    inertia: float = 4.97e6
    heave_frequency: float = 0.427
    pitch_frequency: float = 0.917
    air_density: float = 1.23
    heave_damping_ratio: float = 0.0
    pitch_damping_ratio: float = 0.0

    def __post_init__(self) -> None:
        _set_checked(self, "deck", ("half_chord", "mass", "inertia", "heave_frequency",
                                    "pitch_frequency", "air_density"), check_positive)
        _set_checked(self, "deck", ("heave_damping_ratio", "pitch_damping_ratio"),
                     check_nonnegative)


@dataclass(frozen=True)
class FlapParameters:
    """The two flaps: thin steel plates hinged to the deck edges (paper Table 2, Section 4).

    Parameters
    ----------
    leading_edge_chord, trailing_edge_chord : float
        Flap chords (1 + c_l) b and (1 - c_t) b [m]; 0 means that flap is absent and its
        degree of freedom is removed.
    frequency : float
        omega_beta = omega_gamma [rad/s]; the flap springs are K = I_flap omega^2.
    density : float
        rho_beta = rho_gamma [kg/m^3], flap material density.
    thickness : float
        d_beta = d_gamma [m], average flap thickness; flap mass m = rho d chord [kg/m].
    inertia_convention : str
        "paper" or "physical" (errata E3, see `INERTIA_CONVENTIONS`).
    damping_ratio : float
        Structural damping ratio of the flap hinges [-].

    Raises
    ------
    InvalidParameterError
        A number field that is not a finite real number > 0 (>= 0 for the chords and the
        damping ratio; the number fields are stored as float), or an unknown
        `inertia_convention`.
    """

    leading_edge_chord: float = 1.5579
    trailing_edge_chord: float = 1.5579
    frequency: float = 30.0
    density: float = 7850.0
    thickness: float = 0.01
    inertia_convention: str = "paper"
    damping_ratio: float = 0.0

    def __post_init__(self) -> None:
        # a chord of 0 means that flap is absent
        _set_checked(self, "flaps", ("leading_edge_chord", "trailing_edge_chord", "damping_ratio"),
                     check_nonnegative)
        _set_checked(self, "flaps", ("frequency", "density", "thickness"), check_positive)
        if self.inertia_convention not in INERTIA_CONVENTIONS:
            raise InvalidParameterError(
                f"flaps.inertia_convention must be one of {INERTIA_CONVENTIONS}, "
                f"got {self.inertia_convention!r}"
            )


@dataclass(frozen=True)
class AnchorParameters:
    """A mass for the far side of each rack network, per metre of span, and its suspension.

    The hardware of a mounting whose far side is a mass (`models.Mounting`, far side
    "anchor" or "proof"): each port's network has its far side on a mass m_a, moving along
    the rack, on a spring k_a = m_a omega_a^2 and a damper c_a = 2 zeta_a m_a omega_a (its
    suspension) to the inertial frame (a compliant anchor) or to the deck at the network's
    pivot, the flap's hinge line (a proof mass; with no network it is a tuned mass damper,
    `models.tmd`). What the suspension hangs from is the mounting's far side, not a field
    here. Both ports get a mass with these parameters (see `models.plant` for the equations).
    A deck file's ``[anchor]`` table gives these (`load_anchor`).

    Parameters
    ----------
    mass : float
        m_a [kg/m], > 0.
    frequency : float
        omega_a [rad/s], > 0: the mass's natural frequency on its own suspension with what
        carries it held still.
    damping_ratio : float
        zeta_a [-] in [0, 1) (an underdamped suspension).

    Raises
    ------
    InvalidParameterError
        A field that is not a finite real number in its range; the message names the field
        (``anchor.mass`` ...). The fields are stored as float.
    """

    mass: float
    frequency: float
    damping_ratio: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "mass", check_positive(self.mass, "anchor.mass", unit="kg/m"))
        object.__setattr__(self, "frequency",
                           check_positive(self.frequency, "anchor.frequency", unit="rad/s"))
        object.__setattr__(self, "damping_ratio",
                           check_interval(self.damping_ratio, "anchor.damping_ratio", 0.0, 1.0,
                                          upper_open=True))

    @property
    def stiffness(self) -> float:
        """k_a = m_a omega_a^2 [N/m per metre of span], the suspension's spring."""
        return self.mass * self.frequency**2

    @property
    def damping(self) -> float:
        """c_a = 2 zeta_a m_a omega_a [N s/m per metre of span], the suspension's damper."""
        return 2.0 * self.damping_ratio * self.mass * self.frequency


@dataclass(frozen=True)
class AerodynamicParameters:
    """Measured aerodynamics of the deck's own motion: ``[aerodynamics]`` of a deck file.

    The section is then a hybrid (`models.tabulated_aero`, `HYBRID_ASSUMPTION`): the loads
    due to heave and pitch come from the flutter-derivative table, the flap terms from
    thin-aerofoil theory.

    Parameters
    ----------
    flutter_derivatives : FlutterDerivativeTable
        Scanlan's derivatives, B = 2 b of the section (`models.flutter_derivatives`).
    lag_terms : int
        N >= 1 Roger lags of the rational fit (`models.tabulated_aero`).

    Raises
    ------
    InvalidParameterError
        Not a table, or N not an integer >= 1.
    """

    flutter_derivatives: FlutterDerivativeTable
    lag_terms: int = DEFAULT_LAG_TERMS

    def __post_init__(self) -> None:
        if not isinstance(self.flutter_derivatives, FlutterDerivativeTable):
            raise InvalidParameterError(
                f"aerodynamics.flutter_derivatives must be a FlutterDerivativeTable, got "
                f"{type(self.flutter_derivatives).__name__}")
        if isinstance(self.lag_terms, bool) or not isinstance(self.lag_terms, int) \
                or self.lag_terms < 1:
            raise InvalidParameterError(
                f"aerodynamics.lag_terms must be an integer >= 1, got {self.lag_terms!r}")

    def to_json_dict(self) -> dict:
        """The table inline (so that a result reads back without the CSV), N, and the
        modelling assumption (`HYBRID_ASSUMPTION`, read back as a comment)."""
        return {"flutter_derivatives": self.flutter_derivatives.to_json_dict(),
                "lag_terms": self.lag_terms, "assumption": HYBRID_ASSUMPTION}


#: The ``[deck]`` keys a deck with a derivative table must give itself: the defaults are the
#: Akashi-Kaikyo section's, whose structure a table measured on another section does not fit.
STRUCTURAL_KEYS = ("half_chord", "mass", "inertia", "heave_frequency", "pitch_frequency")


#: The study defaults of `default_anchor`: anchor mass as a fraction of the deck's mass m_d
#: (heavy enough to matter, light beside the deck), and the anchor's damping ratio (a
#: lightly damped foundation).
DEFAULT_ANCHOR_MASS_RATIO = 0.1
DEFAULT_ANCHOR_DAMPING_RATIO = 0.02


def default_anchor(section: "BridgeSection") -> AnchorParameters:
    """The study's default anchor for `section`.

    Mass 10% of the deck's mass m_d (``section.deck.mass``, flaps excluded), frequency equal
    to the deck's heave frequency omega_h, damping ratio 0.02.

    Parameters
    ----------
    section : BridgeSection

    Returns
    -------
    AnchorParameters
    """
    if not isinstance(section, BridgeSection):
        raise InvalidParameterError(
            f"section must be a BridgeSection, got {type(section).__name__}")
    return AnchorParameters(mass=DEFAULT_ANCHOR_MASS_RATIO * section.deck.mass,
                            frequency=section.deck.heave_frequency,
                            damping_ratio=DEFAULT_ANCHOR_DAMPING_RATIO)


@dataclass(frozen=True)
class BridgeSection:
    """A deck section with its flaps; derived quantities follow paper Section 2.1.

    The derived properties are per unit span. Masses m_beta, m_gamma [kg/m]; static moments
    S [kg]; inertias J, I [kg m]. Subscripts: alpha about O, beta about the LE hinge c_l b,
    gamma about the TE hinge c_t b.

    Where the rack networks' far sides are attached is not part of the section: every
    function that closes a loop takes a `models.Mounting` (the paper's inertial ground by
    default), masses included.

    `aerodynamics` None (the default) is the thin-aerofoil deck of the paper; an
    `AerodynamicParameters` takes the loads due to the deck's own heave and pitch from a
    flutter-derivative table, the flap terms still from thin-aerofoil theory (a hybrid:
    `models.tabulated_aero`). The table is taken to hold for the wind from either side
    (`models.ControlledSection.reverse_wind`), i.e. for a section symmetric fore and aft.
    """

    deck: DeckParameters = dataclasses.field(default_factory=DeckParameters)
    flaps: FlapParameters = dataclasses.field(default_factory=FlapParameters)
    aerodynamics: AerodynamicParameters | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.deck, DeckParameters):
            raise InvalidParameterError(
                f"deck must be DeckParameters, got {type(self.deck).__name__}"
            )
        if not isinstance(self.flaps, FlapParameters):
            raise InvalidParameterError(
                f"flaps must be FlapParameters, got {type(self.flaps).__name__}"
            )
        if self.aerodynamics is not None and not isinstance(self.aerodynamics,
                                                            AerodynamicParameters):
            raise InvalidParameterError(
                f"aerodynamics must be AerodynamicParameters or None, got "
                f"{type(self.aerodynamics).__name__}")
        chord = 2.0 * self.deck.half_chord
        total = self.flaps.leading_edge_chord + self.flaps.trailing_edge_chord
        if total >= chord:
            raise InvalidParameterError(
                "flaps.leading_edge_chord + flaps.trailing_edge_chord must be less than the "
                f"deck width 2 b = {chord!r} m (the flaps would overlap), got {total!r} m"
            )

    # -- geometry --------------------------------------------------------------------------
    @property
    def le_hinge(self) -> float:
        """c_l [-], LE hinge position in units of b (-1 when there is no LE flap)."""
        return -1.0 + self.flaps.leading_edge_chord / self.deck.half_chord

    @property
    def te_hinge(self) -> float:
        """c_t [-], TE hinge position in units of b (1 when there is no TE flap)."""
        return 1.0 - self.flaps.trailing_edge_chord / self.deck.half_chord

    @property
    def has_le_flap(self) -> bool:
        return self.flaps.leading_edge_chord > 0.0

    @property
    def has_te_flap(self) -> bool:
        return self.flaps.trailing_edge_chord > 0.0

    # -- masses (Section 2.1, Section 4) ---------------------------------------------------
    @property
    def le_flap_mass(self) -> float:
        """m_beta = b (1 + c_l) rho_beta d_beta [kg/m] (Section 4)."""
        return self.flaps.leading_edge_chord * self.flaps.density * self.flaps.thickness

    @property
    def te_flap_mass(self) -> float:
        """m_gamma = b (1 - c_t) rho_gamma d_gamma [kg/m] (Section 4)."""
        return self.flaps.trailing_edge_chord * self.flaps.density * self.flaps.thickness

    @property
    def total_mass(self) -> float:
        """m = m_d + m_beta + m_gamma [kg/m]."""
        return self.deck.mass + self.le_flap_mass + self.te_flap_mass

    @property
    def static_moment_alpha(self) -> float:
        """S_alpha [kg] about O (Section 2.1)."""
        b, c_l, c_t = self.deck.half_chord, self.le_hinge, self.te_hinge
        return (b * self.deck.mass * (c_t + c_l) / 2.0
                - b * self.le_flap_mass * (1.0 - c_l) / 2.0
                + b * self.te_flap_mass * (1.0 + c_t) / 2.0)

    @property
    def static_moment_beta(self) -> float:
        """S_beta = b m_beta (1 + c_l)/2 [kg] about the LE hinge (Section 2.1)."""
        return self.deck.half_chord * self.le_flap_mass * (1.0 + self.le_hinge) / 2.0

    @property
    def static_moment_gamma(self) -> float:
        """S_gamma = b m_gamma (1 - c_t)/2 [kg] about the TE hinge (Section 2.1)."""
        return self.deck.half_chord * self.te_flap_mass * (1.0 - self.te_hinge) / 2.0

    def _flap_own_inertia(self, mass: float, chord: float) -> float:
        """J of a thin flap [kg m]: about its hinge ("paper", Section 4) or its centre."""
        if self.flaps.inertia_convention == "paper":
            return mass * chord**2 / 3.0  # = rho d l^3 / 3
        return mass * chord**2 / 12.0

    @property
    def le_flap_own_inertia(self) -> float:
        """J_beta [kg m] in the chosen convention (errata E3)."""
        return self._flap_own_inertia(self.le_flap_mass, self.flaps.leading_edge_chord)

    @property
    def te_flap_own_inertia(self) -> float:
        """J_gamma [kg m] in the chosen convention (errata E3)."""
        return self._flap_own_inertia(self.te_flap_mass, self.flaps.trailing_edge_chord)

    @property
    def inertia_alpha(self) -> float:
        """I_alpha [kg m] of the whole assembly about O (Section 2.1)."""
        b, c_l, c_t = self.deck.half_chord, self.le_hinge, self.te_hinge
        return (self.deck.inertia + self.le_flap_own_inertia + self.te_flap_own_inertia
                + self.deck.mass * (b * (c_t + c_l) / 2.0) ** 2
                + self.le_flap_mass * (b * (1.0 - c_l) / 2.0) ** 2
                + self.te_flap_mass * (b * (1.0 + c_t) / 2.0) ** 2)

    @property
    def inertia_beta(self) -> float:
        """I_beta = J_beta + m_beta (b (1 + c_l)/2)^2 [kg m] about the LE hinge (Section 2.1)."""
        return (self.le_flap_own_inertia
                + self.le_flap_mass * (self.flaps.leading_edge_chord / 2.0) ** 2)

    @property
    def inertia_gamma(self) -> float:
        """I_gamma = J_gamma + m_gamma (b (1 - c_t)/2)^2 [kg m] about the TE hinge (Section 2.1)."""
        return (self.te_flap_own_inertia
                + self.te_flap_mass * (self.flaps.trailing_edge_chord / 2.0) ** 2)

    # -- variants --------------------------------------------------------------------------
    def with_flaps(self, **changes) -> "BridgeSection":
        """A copy with some `FlapParameters` fields changed (validated again)."""
        return dataclasses.replace(self, flaps=dataclasses.replace(self.flaps, **changes))

    def with_deck(self, **changes) -> "BridgeSection":
        """A copy with some `DeckParameters` fields changed (validated again)."""
        return dataclasses.replace(self, deck=dataclasses.replace(self.deck, **changes))

    def mirrored(self) -> "BridgeSection":
        """The section seen with the wind from the other side: LE and TE flaps exchanged."""
        return self.with_flaps(leading_edge_chord=self.flaps.trailing_edge_chord,
                               trailing_edge_chord=self.flaps.leading_edge_chord)

    def without_flaps(self) -> "BridgeSection":
        """The bare deck: both flap chords zero (their degrees of freedom are removed)."""
        return self.with_flaps(leading_edge_chord=0.0, trailing_edge_chord=0.0)

    # -- JSON / TOML -----------------------------------------------------------------------
    def to_json_dict(self) -> dict:
        """``{"deck": {...}, "flaps": {...}[, "aerodynamics": {...}]}``.

        No "aerodynamics" key when None: omitting it keeps the JSON of a section what it was
        before it existed (saved points are keyed by it). The aerodynamics carry the table
        inline and the hybrid model's assumption (`AerodynamicParameters.to_json_dict`), so
        every result that records its section states it.
        """
        data = {"deck": dataclasses.asdict(self.deck), "flaps": dataclasses.asdict(self.flaps)}
        if self.aerodynamics is not None:
            data["aerodynamics"] = self.aerodynamics.to_json_dict()
        return data

    @classmethod
    def from_json_dict(cls, data: dict, *, source: str = "section",
                       base_directory: str | Path | None = None) -> "BridgeSection":
        """Build a section from ``{"deck": {...}, "flaps": {...}[, "aerodynamics": {...}]}``.

        Missing keys of "deck" and "flaps" take the Akashi-Kaikyo defaults. "aerodynamics"
        has "flutter_derivatives" (a CSV path, relative to `base_directory` (default: the
        working directory), or the inline table of `AerodynamicParameters.to_json_dict`),
        optionally "lag_terms" and "assumption" (a string, which is not read: it follows from
        the model); with it, "deck" must give every one of `STRUCTURAL_KEYS`. A section has no
        "anchor": where the networks are attached is a `models.Mounting` (a deck file's
        ``[anchor]`` is read by `load_anchor`).

        Raises
        ------
        InvalidParameterError
            Unknown tables or keys (with the nearest valid spelling), or invalid values.
        InvalidFlutterDerivativesError
            A bad derivative table, or one on a deck that lacks its structural parameters.
        """
        if not isinstance(data, dict):
            raise InvalidParameterError(f"{source} must be a table, got {type(data).__name__}")
        _reject_unknown(source, data.keys(), ("deck", "flaps", "aerodynamics"))
        section = cls(deck=DeckParameters(**_table(data, "deck", DeckParameters, source)),
                      flaps=FlapParameters(**_table(data, "flaps", FlapParameters, source)))
        if data.get("aerodynamics") is not None:
            section = dataclasses.replace(section, aerodynamics=_aerodynamics(
                data, source, Path(base_directory) if base_directory is not None else Path()))
        return section


def _aerodynamics(data: dict, source: str, base: Path) -> AerodynamicParameters:
    """The ``aerodynamics`` table of `data` (`BridgeSection.from_json_dict`)."""
    entries = data["aerodynamics"]
    if not isinstance(entries, dict):
        raise InvalidParameterError(
            f"{source}: [aerodynamics] must be a table, got {type(entries).__name__}")
    _reject_unknown(f"{source} [aerodynamics]", entries.keys(),
                    ("flutter_derivatives", "lag_terms", "assumption"))
    if "flutter_derivatives" not in entries:
        raise InvalidParameterError(
            f"{source} [aerodynamics]: missing key 'flutter_derivatives' (a CSV file of "
            f"flutter derivatives)")
    if not isinstance(entries.get("assumption", ""), str):
        raise InvalidParameterError(
            f"{source} [aerodynamics]: assumption must be a string, got "
            f"{entries['assumption']!r}")
    given = data.get("deck", {})
    lacking = [key for key in STRUCTURAL_KEYS if not isinstance(given, dict) or key not in given]
    if lacking:
        raise InvalidFlutterDerivativesError(
            f"{source}: a flutter-derivative table needs the deck's own structural parameters, "
            f"but [deck] lacks {', '.join(lacking)} (the defaults are the Akashi-Kaikyo "
            f"section's)")
    table = entries["flutter_derivatives"]
    if isinstance(table, str):
        table = read_flutter_derivatives(base / table)
    else:
        table = FlutterDerivativeTable.from_json_dict(
            table, where=f"{source} [aerodynamics] flutter_derivatives")
    return AerodynamicParameters(flutter_derivatives=table,
                                 lag_terms=entries.get("lag_terms", DEFAULT_LAG_TERMS))


def _table(data: dict, table: str, kind, source: str) -> dict:
    """The entries of ``data[table]`` (empty if absent), checked against `kind`'s fields."""
    entries = data.get(table, {})
    if not isinstance(entries, dict):
        raise InvalidParameterError(
            f"{source}: [{table}] must be a table, got {type(entries).__name__}"
        )
    _reject_unknown(f"{source} [{table}]", entries.keys(),
                    [f.name for f in dataclasses.fields(kind)])
    return entries


def _reject_unknown(where: str, found, allowed) -> None:
    allowed = list(allowed)
    for key in found:
        if key not in allowed:
            near = difflib.get_close_matches(key, allowed, n=1)
            hint = f" (did you mean {near[0]!r}?)" if near else ""
            raise InvalidParameterError(
                f"{where}: unknown key {key!r}{hint}; expected one of {allowed}"
            )


def _read_deck_file(path: str | Path) -> dict:
    """The tables of a deck file (TOML)."""
    path = Path(path)
    try:
        with path.open("rb") as handle:
            return tomllib.load(handle)
    except OSError as error:
        raise InvalidParameterError(f"deck file {str(path)!r} cannot be read: {error}") from error
    except tomllib.TOMLDecodeError as error:
        raise InvalidParameterError(f"deck file {str(path)!r} is not valid TOML: {error}") from error


def _anchor_table(data: dict, section: BridgeSection, source: str) -> AnchorParameters | None:
    """The ``[anchor]`` table of a deck file's `data`, its omitted keys `default_anchor`'s."""
    if data.get("anchor") is None:
        return None
    entries = _table(data, "anchor", AnchorParameters, source)
    return AnchorParameters(**{**dataclasses.asdict(default_anchor(section)), **entries})


def load_section(path: str | Path) -> BridgeSection:
    """Read a deck from a TOML file with tables ``[deck]``, ``[flaps]`` and optional
    ``[anchor]`` and ``[aerodynamics]``.

    Keys are the field names of `DeckParameters`, `FlapParameters` and `AnchorParameters`
    (SI units, see their docstrings); omitted keys of ``[deck]`` and ``[flaps]`` take the
    Akashi-Kaikyo defaults. ``[anchor]`` is the anchor hardware the deck offers, a mass per
    rack and its suspension: it is not part of the section (`load_anchor` reads it, and a
    `models.Mounting` of far side "anchor" or "proof" uses it), but it is checked here too, so
    that a deck file with a bad ``[anchor]`` is refused whichever is read.
    ``[aerodynamics] flutter_derivatives = "FILE.csv"`` (the path relative to the deck file;
    `models.flutter_derivatives` gives the columns) makes the section a hybrid
    (`AerodynamicParameters`); ``lag_terms = N`` sets its rational fit. Such a deck must give
    every one of `STRUCTURAL_KEYS` in ``[deck]``.

    Raises
    ------
    InvalidParameterError
        The file cannot be read or parsed, or has unknown keys or invalid values.
    InvalidFlutterDerivativesError
        A bad derivative table (the message names the row or column), or a table on a deck
        without its own structural parameters.
    """
    section, _ = _load(path)
    return section


def load_anchor(path: str | Path) -> AnchorParameters | None:
    """The anchor hardware of a deck file: its ``[anchor]`` table, or None without one.

    Keys are the fields of `AnchorParameters`; omitted keys take the values of
    `default_anchor` for the file's section. Where the masses hang (from the inertial frame
    or from the deck) is the mounting's far side, ``models.Mounting("anchor", anchor=...)``
    or ``models.Mounting("proof", anchor=...)``, not a key of the table.

    Raises
    ------
    InvalidParameterError, InvalidFlutterDerivativesError
        As `load_section` (the whole file is read and checked).
    """
    _, anchor = _load(path)
    return anchor


def _load(path: str | Path) -> tuple[BridgeSection, AnchorParameters | None]:
    """(section, anchor hardware or None) of a deck file."""
    path = Path(path)
    data = _read_deck_file(path)
    _reject_unknown(str(path), data.keys(), ("deck", "flaps", "anchor", "aerodynamics"))
    section = BridgeSection.from_json_dict({k: v for k, v in data.items() if k != "anchor"},
                                           source=str(path), base_directory=path.parent)
    return section, _anchor_table(data, section, str(path))
