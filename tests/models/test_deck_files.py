"""models/deck_files.py: the shipped decks as package data, a deck named by name or by path."""

import dataclasses
import re
from pathlib import Path

import pytest

import models
from models import (BridgeSection, InvalidParameterError, deck_path, default_anchor, load_deck,
                    load_deck_anchor, load_section, shipped_decks)

#: The decks the README's "Deck files" section names as shipped.
README_DECKS = ("akashi", "akashi_anchored", "greatbelt", "greatbelt_tabulated")


def test_the_shipped_decks_are_the_readmes_and_lie_in_the_package():
    assert shipped_decks() == README_DECKS
    package = Path(models.__file__).resolve().parent
    for name in README_DECKS:
        path = deck_path(name)
        assert path.is_file() and path.name == f"{name}.toml"
        assert path.resolve().parent == package / "decks"


def test_each_shipped_deck_is_the_deck_its_comments_say():
    """akashi is the paper's defaults, akashi_anchored the same with the default anchor as its
    hardware,
    greatbelt_tabulated the greatbelt deck with its table (found beside its file)."""
    assert load_deck("akashi") == BridgeSection()
    assert load_deck("akashi_anchored") == BridgeSection()
    assert load_deck_anchor("akashi_anchored") == default_anchor(BridgeSection())
    tabulated, plain = load_deck("greatbelt_tabulated"), load_deck("greatbelt")
    assert plain != BridgeSection() and plain.aerodynamics is None
    assert tabulated.aerodynamics is not None
    assert dataclasses.replace(tabulated, aerodynamics=None) == plain


def test_a_path_is_read_as_a_file(tmp_path):
    deck = tmp_path / "mine.toml"
    deck.write_text("[deck]\nmass = 40000.0\n")
    for given in (deck, str(deck)):
        assert deck_path(given) == deck
        assert load_deck(given) == load_section(deck) == BridgeSection().with_deck(mass=40000.0)


def test_a_shipped_name_wins_over_a_file_of_that_name(tmp_path, monkeypatch):
    """A name means the shipped deck in any working directory; a Path is always a file."""
    monkeypatch.chdir(tmp_path)
    Path("greatbelt").write_text("[deck]\nmass = 40000.0\n")
    assert load_deck("greatbelt") == load_section(deck_path("greatbelt"))
    assert load_deck("greatbelt") != BridgeSection().with_deck(mass=40000.0)
    assert load_deck(Path("greatbelt")) == BridgeSection().with_deck(mass=40000.0)


@pytest.mark.parametrize("given", ["nowhere.toml", "akashi.toml", "Akashi", "", ".", 3.0])
def test_neither_a_shipped_name_nor_a_file_names_the_argument_and_the_decks(
        tmp_path, monkeypatch, given):
    monkeypatch.chdir(tmp_path)
    expected = (r"^deck: expected a shipped deck \(akashi, akashi_anchored, greatbelt, "
                r"greatbelt_tabulated\) or the path of an existing deck file, got ")
    with pytest.raises(InvalidParameterError, match=expected + re.escape(repr(str(given)))):
        load_deck(given)
    with pytest.raises(InvalidParameterError, match=r"^--deck: expected a shipped deck"):
        deck_path(given, argument="--deck")
