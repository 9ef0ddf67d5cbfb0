"""Where each rack network's far side is attached: one validated value, `Mounting`.

The equations of every mounting are in `models.plant`'s docstring (paper Section 3, errata
E4, and the compliant anchors after Limebeer et al. 2011). In brief, per controller port:

- far side "ground", `deck_reaction` False: the network between the rack and the inertial
  frame, acting only through the torque -r u on its flap; the pinion's reaction on the deck
  is left out, as the paper does (errata E4, the paper's Sections 3 and 5);
- far side "ground", `deck_reaction` True: the same inertial ground, the network also pushing
  on the deck at the pivot (the collocated, physically consistent loop);
- "hinge": the far side fixed to the deck at the flap hinge, so the network is a passive
  hinge impedance sensing the flap's rotation relative to the deck;
- "anchor": the far side on a mass m_a per rack suspended from the inertial frame (a
  compliant ground anchor);
- "proof": the far side on a mass m_a per rack suspended from the deck at the hinge line
  (a proof mass; with no network a tuned mass damper, `models.tmd`).

Every mounting but the paper's includes the deck reaction, so `deck_reaction` is False only
on "ground". The masses' parameters (`AnchorParameters`) are part of the mounting exactly
when its far side is a mass. A deck file's ``[anchor]`` table (`models.load_anchor`) gives the
anchor hardware a deck offers; a mounting of far side "anchor" or "proof" is built from it
(or from `models.default_anchor`); a section itself never carries one.
"""

from __future__ import annotations

from dataclasses import dataclass

from .exceptions import InvalidParameterError
from .parameters import AnchorParameters
from .validation import check_bool

__all__ = ["FAR_SIDES", "MASS_FAR_SIDES", "MOUNTING_NAMES", "Mounting", "PAPER_MOUNTING"]

#: What a network's far side can be attached to (module docstring).
FAR_SIDES = ("ground", "hinge", "anchor", "proof")
#: The far sides that are a mass per rack, with `AnchorParameters`: suspended from the
#: inertial frame ("anchor") or from the deck at the hinge line ("proof").
MASS_FAR_SIDES = ("anchor", "proof")
#: The short names of the mountings (`Mounting.name`): "paper" is the ground without the deck
#: reaction (errata E4), every other name is the far side.
MOUNTING_NAMES = ("paper",) + FAR_SIDES


@dataclass(frozen=True)
class Mounting:
    """Where the far side of each rack network is attached, the same for both ports.

    Parameters
    ----------
    far_side : {"ground", "hinge", "anchor", "proof"}
        The inertial frame, the deck at the flap hinge, a mass suspended from the inertial
        frame, or a mass suspended from the deck at the hinge line (module docstring).
    deck_reaction : bool
        Whether the network's force on the rack also acts on the deck at the pivot (by virtual
        work, u on h and c b u on alpha besides the flap torque). False is the paper's
        convention (errata E4) and only legal with far side "ground"; True by default. A
        numpy bool is stored as a bool.
    anchor : AnchorParameters or None
        The mass m_a [kg/m], its suspension's frequency omega_a [rad/s] and damping ratio
        zeta_a [-], one per rack: given exactly when `far_side` is "anchor" or "proof".

    Raises
    ------
    InvalidParameterError
        `far_side` not one of `FAR_SIDES`; `deck_reaction` not a bool, or False with a far
        side other than "ground"; `anchor` missing for a mass, given for a far side that is
        not one, or not `AnchorParameters`. The message names the field (``mounting.<field>``),
        what was expected and what was found.

    Examples
    --------
    >>> PAPER_MOUNTING.name, Mounting("ground").name, Mounting("hinge").name
    ('paper', 'ground', 'hinge')
    """

    far_side: str
    deck_reaction: bool = True
    anchor: AnchorParameters | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.far_side, str) or self.far_side not in FAR_SIDES:
            raise InvalidParameterError(
                f"mounting.far_side: expected one of {FAR_SIDES}, found "
                f"{type(self.far_side).__name__} {self.far_side!r}")
        object.__setattr__(self, "deck_reaction",
                           check_bool(self.deck_reaction, "mounting.deck_reaction"))
        if not self.deck_reaction and self.far_side != "ground":
            raise InvalidParameterError(
                f"mounting.deck_reaction: expected True with far side {self.far_side!r} "
                f"(only a network on inertial ground can leave the deck reaction out, the "
                f"paper's convention of errata E4), found False")
        if self.far_side in MASS_FAR_SIDES:
            if self.anchor is None:
                raise InvalidParameterError(
                    f"mounting.anchor: expected AnchorParameters (the mass and suspension per "
                    f"rack) with far side {self.far_side!r}, found None")
            if not isinstance(self.anchor, AnchorParameters):
                raise InvalidParameterError(
                    f"mounting.anchor: expected AnchorParameters, found "
                    f"{type(self.anchor).__name__}")
        elif self.anchor is not None:
            raise InvalidParameterError(
                f"mounting.anchor: expected None with far side {self.far_side!r} (a mass "
                f"exists only with far side 'anchor' or 'proof'), found {self.anchor!r}")

    @property
    def name(self) -> str:
        """"paper" for the ground without the deck reaction, else the far side
        (`MOUNTING_NAMES`)."""
        return self.far_side if self.deck_reaction else "paper"

    @property
    def has_mass(self) -> bool:
        """Whether the far side is a mass (an extra coordinate ``anchor_<port>`` per rack)."""
        return self.far_side in MASS_FAR_SIDES

    @property
    def is_proof_mass(self) -> bool:
        """Whether the deck carries the masses: their suspensions then connect them to the
        section even without a network (a tuned mass damper, `models.tmd`)."""
        return self.far_side == "proof"

    @property
    def senses_pivot(self) -> bool:
        """Whether the rack moves with the pivot (every far side but the hinge, whose network
        senses only the flap's rotation relative to the deck)."""
        return self.far_side != "hinge"


#: The paper's mounting (errata E4): inertial ground, the deck reaction left out; the
#: default of `models.ControlledSection`.
PAPER_MOUNTING = Mounting("ground", deck_reaction=False)
