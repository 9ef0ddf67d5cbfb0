"""The decks shipped with the package, and how a deck is named: a shipped name or a file.

The shipped decks are the TOML files of models/decks/ (package data, with the CSV tables
they refer to), read through importlib.resources so that an installed wheel finds them as
the source tree does. A deck is named either by a shipped deck's name, the file's stem
(``"akashi"``, ``"greatbelt"``, ...), or by the path of a TOML file (`load_section`). A
string that is a shipped name always means the shipped deck, whatever files lie in the
working directory, so a result that names its deck that way means one deck everywhere.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from .exceptions import InvalidParameterError
from .parameters import AnchorParameters, BridgeSection, load_anchor, load_section

__all__ = ["shipped_decks", "deck_path", "load_deck", "load_deck_anchor"]

#: The folder of the shipped decks inside this package (package data).
DECK_FOLDER = "decks"
#: The ending of a deck file; a shipped deck's name is its file name without it.
DECK_SUFFIX = ".toml"


def _folder():
    # pip installs a wheel unpacked on the file system, so this is a pathlib.Path there as in
    # the source tree (load_section reads a deck's CSV table beside its file).
    return resources.files(__package__).joinpath(DECK_FOLDER)


def shipped_decks() -> tuple[str, ...]:
    """The names of the shipped decks, sorted: the stems of models/decks/*.toml."""
    return tuple(sorted(entry.name[:-len(DECK_SUFFIX)] for entry in _folder().iterdir()
                        if entry.name.endswith(DECK_SUFFIX)))


def deck_path(deck: str | Path, *, argument: str = "deck") -> Path:
    """The TOML file of a deck.

    Parameters
    ----------
    deck : str or Path
        A shipped deck's name (`shipped_decks`; a string only) or the path of a deck file.
    argument : str
        The name the error message gives the argument (e.g. a CLI's ``--deck``).

    Returns
    -------
    Path
        The shipped deck's file in the installed package, or `deck` as a Path.

    Raises
    ------
    InvalidParameterError
        `deck` is neither a shipped name nor an existing file; the message names
        `argument`, the shipped decks and what was found.
    """
    names = shipped_decks()
    if isinstance(deck, str) and deck in names:
        return Path(_folder().joinpath(deck + DECK_SUFFIX))
    if isinstance(deck, (str, Path)) and Path(deck).is_file():
        return Path(deck)
    raise InvalidParameterError(
        f"{argument}: expected a shipped deck ({', '.join(names)}) or the path of an existing "
        f"deck file, got {str(deck)!r}")


def load_deck(deck: str | Path) -> BridgeSection:
    """The section of a deck named as `deck_path` takes it (a shipped name or a TOML file).

    Raises
    ------
    InvalidParameterError
        Neither a shipped name nor an existing file (`deck_path`), or a file that
        `load_section` rejects (unreadable, malformed, unknown keys, invalid values).
    InvalidFlutterDerivativesError
        A bad flutter-derivative table (`load_section`).
    """
    return load_section(deck_path(deck))


def load_deck_anchor(deck: str | Path) -> AnchorParameters | None:
    """The anchor hardware (``[anchor]``, `load_anchor`) of a deck named as `deck_path`
    takes it, or None for a deck without one.

    Raises
    ------
    InvalidParameterError, InvalidFlutterDerivativesError
        As `load_deck`.
    """
    return load_anchor(deck_path(deck))
