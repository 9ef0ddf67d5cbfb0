"""The section with its controller hardware: one validated value, `ControlledSection`.

Every models function that closes a loop on the racks, or builds the plant they drive, needs
the same things besides the deck: the pinion radius, where the networks' far sides are
attached (`models.Mounting`) and from which side the wind blows. They are one object, built
and checked once, instead of keywords repeated (with their defaults) by every function.

The choice of C(k) is not part of it: it is a choice of method, not of hardware, and stays a
keyword (``approximation``) of the functions that offer both. Its default depends on the
function family, and is documented on `ControlledSection`.
"""

from __future__ import annotations

from dataclasses import dataclass

from .exceptions import InvalidParameterError
from .mounting import PAPER_MOUNTING, Mounting
from .parameters import BridgeSection
from .validation import check_bool, check_positive

__all__ = ["DEFAULT_PINION_RADIUS", "ControlledSection"]

#: The paper's optimal pinion radius r [m] (Section 4), used when none is given.
DEFAULT_PINION_RADIUS = 0.4868


@dataclass(frozen=True)
class ControlledSection:
    """A bridge section with its rack-and-pinion hardware and the wind's direction.

    Parameters
    ----------
    section : BridgeSection
        The deck and its flaps.
    mounting : Mounting
        Where each rack network's far side is attached (`models.mounting`, errata E4); the
        paper's (`PAPER_MOUNTING`) by default.
    pinion_radius : float
        r [m] > 0, the radius of both pinions; the paper's optimum `DEFAULT_PINION_RADIUS`
        by default. Stored as a float.
    reverse_wind : bool
        Wind from the other side (the mirrored deck, `models.linearize`); False by default.
        A numpy bool is stored as a bool. Only the state-space plant and its closed-loop
        eigenvalues are built for the reverse wind (`models.linearize`,
        `models.plant_coefficients`, `models.closed_loop_poles`); every other function raises
        `InvalidParameterError` when it is True rather than answer for the wrong wind.

    Raises
    ------
    InvalidParameterError
        A field of the wrong type or out of range; the message names the field
        (``controlled.<field>``), what was expected and what was found.

    Notes
    -----
    The ``approximation`` keyword (``"exact"`` C(k) or the ``"quartic"`` of Table 1) keeps,
    per function family, the default it had before this object existed:

    - frequency-domain functions (`models.frequency_response_exact`,
      `models.closed_loop_stiffness`, `models.closed_loop_sensitivity_peak`, the buffeting
      responses): ``"exact"``, since the frequency domain is where the exact C(k) exists;
    - static divergence (`models.divergence_speed`, `models.tmd_divergence_speed`):
      ``"quartic"``, the divergence of the state-space plant, i.e. the real crossing that the
      eigenvalue sweeps (`models.first_unstable_speed`) see; ``"exact"`` takes C(0) = 1.

    Examples
    --------
    >>> from models import BridgeSection, Mounting
    >>> ControlledSection(BridgeSection(), mounting=Mounting("hinge")).mounting.name
    'hinge'
    """

    section: BridgeSection
    mounting: Mounting = PAPER_MOUNTING
    pinion_radius: float = DEFAULT_PINION_RADIUS
    reverse_wind: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.section, BridgeSection):
            raise InvalidParameterError(
                f"controlled.section: expected a models.BridgeSection, found "
                f"{type(self.section).__name__}")
        if not isinstance(self.mounting, Mounting):
            raise InvalidParameterError(
                f"controlled.mounting: expected a models.Mounting, found "
                f"{type(self.mounting).__name__} {self.mounting!r}")
        object.__setattr__(self, "pinion_radius",
                           check_positive(self.pinion_radius, "controlled.pinion_radius",
                                          unit="m"))
        object.__setattr__(self, "reverse_wind",
                           check_bool(self.reverse_wind, "controlled.reverse_wind"))


def check_controlled(controlled, *, function: str, reverse_wind: bool = False) -> \
        ControlledSection:
    """`controlled` if it is a `ControlledSection` that `function` can answer for.

    Parameters
    ----------
    controlled : object
        The argument.
    function : str
        The public function's name, quoted in the message.
    reverse_wind : bool
        Whether `function` builds the reverse wind; if not, ``controlled.reverse_wind`` must
        be False.

    Raises
    ------
    InvalidParameterError
        Not a ControlledSection, or a reverse wind that `function` does not build.
    """
    if not isinstance(controlled, ControlledSection):
        raise InvalidParameterError(
            f"controlled: expected a models.ControlledSection, found "
            f"{type(controlled).__name__}")
    if controlled.reverse_wind and not reverse_wind:
        raise InvalidParameterError(
            f"controlled.reverse_wind: expected False ({function} is for the wind from the "
            f"front only; linearize, plant_coefficients and closed_loop_poles build the "
            f"reverse wind), found True")
    return controlled
