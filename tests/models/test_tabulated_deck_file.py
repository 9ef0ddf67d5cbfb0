"""[aerodynamics] in a deck file: the table path, the structural parameters it needs, JSON."""

import dataclasses
from pathlib import Path

import pytest

from models import BridgeSection, load_deck, load_section
from models.exceptions import InvalidFlutterDerivativesError, InvalidParameterError
from models.flutter_derivatives import FLUTTER_DERIVATIVE_COLUMNS, flat_plate_derivatives
from models.tabulated_aero import DEFAULT_LAG_TERMS


STRUCTURE = """[deck]
half_chord = 15.5
mass = 22740.0
inertia = 2.47e6
heave_frequency = 0.62832
pitch_frequency = 1.74673
"""


def _csv(path: Path, rows=6) -> Path:
    lines = [",".join(FLUTTER_DERIVATIVE_COLUMNS)]
    for v in [2.0 + 3.0 * i for i in range(rows)]:
        lines.append(",".join(str(x) for x in [v, *flat_plate_derivatives(v)]))
    path.write_text("\n".join(lines) + "\n")
    return path


def test_example_deck_loads_from_any_directory(tmp_path, monkeypatch):
    """The CSV path is relative to the deck file, not to the working directory; the example's
    structure and flaps are those of the shipped greatbelt deck."""
    monkeypatch.chdir(tmp_path)
    section = load_deck("greatbelt_tabulated")
    plain = load_deck("greatbelt")
    assert section.aerodynamics is not None and section.aerodynamics.lag_terms == 1
    assert len(section.aerodynamics.flutter_derivatives.reduced_velocity) == 40
    assert dataclasses.replace(section, aerodynamics=None) == plain


def test_variants_keep_the_table():
    section = load_deck("greatbelt_tabulated")
    for variant in (section.without_flaps(), section.mirrored(),
                    section.with_flaps(leading_edge_chord=1.0),
                    section.with_deck(pitch_damping_ratio=0.01)):
        assert variant.aerodynamics == section.aerodynamics


def test_json_carries_the_table_inline(tmp_path):
    section = load_deck("greatbelt_tabulated")
    again = BridgeSection.from_json_dict(section.to_json_dict())
    assert again == section and again.aerodynamics.flutter_derivatives.source.endswith(
        "greatbelt_tabulated.csv")


def test_default_lag_terms(tmp_path):
    _csv(tmp_path / "t.csv")
    deck = tmp_path / "d.toml"
    deck.write_text(STRUCTURE + '[aerodynamics]\nflutter_derivatives = "t.csv"\n')
    assert load_section(deck).aerodynamics.lag_terms == DEFAULT_LAG_TERMS


def test_a_table_on_a_deck_without_its_structural_parameters(tmp_path):
    _csv(tmp_path / "t.csv")
    deck = tmp_path / "d.toml"
    deck.write_text('[deck]\nhalf_chord = 15.5\nmass = 22740.0\n'
                    '[aerodynamics]\nflutter_derivatives = "t.csv"\n')
    with pytest.raises(InvalidFlutterDerivativesError,
                       match=r"d.toml: a flutter-derivative table needs the deck's own "
                             r"structural parameters, but \[deck\] lacks inertia, "
                             r"heave_frequency, pitch_frequency"):
        load_section(deck)
    deck.write_text('[aerodynamics]\nflutter_derivatives = "t.csv"\n')
    with pytest.raises(InvalidFlutterDerivativesError, match=r"lacks half_chord, mass"):
        load_section(deck)


def test_a_bad_table_in_a_deck_names_its_row(tmp_path):
    path = _csv(tmp_path / "t.csv")
    lines = path.read_text().splitlines()
    lines[3] = lines[3].replace(lines[3].split(",")[0], "1.0", 1)
    path.write_text("\n".join(lines) + "\n")
    deck = tmp_path / "d.toml"
    deck.write_text(STRUCTURE + '[aerodynamics]\nflutter_derivatives = "t.csv"\n')
    with pytest.raises(InvalidFlutterDerivativesError,
                       match=r"t.csv.*row 3, column reduced_velocity: expected values strictly "
                             r"increasing, found 1.0 after 5.0"):
        load_section(deck)


@pytest.mark.parametrize("table, match", [
    ('flutter_derivative = "t.csv"', r"unknown key 'flutter_derivative' \(did you mean "
                                     r"'flutter_derivatives'\?\)"),
    ("lag_terms = 2", r"missing key 'flutter_derivatives'"),
    ('flutter_derivatives = "t.csv"\nlag_terms = 0', r"aerodynamics.lag_terms must be an "
                                                     r"integer >= 1, got 0"),
    ('flutter_derivatives = "t.csv"\nlag_terms = 2.5', r"got 2.5"),
    ('flutter_derivatives = "none.csv"', r"none.csv: cannot be read"),
])
def test_bad_aerodynamics_tables(tmp_path, table, match):
    _csv(tmp_path / "t.csv")
    deck = tmp_path / "d.toml"
    deck.write_text(STRUCTURE + "[aerodynamics]\n" + table + "\n")
    with pytest.raises(InvalidParameterError, match=match):
        load_section(deck)
