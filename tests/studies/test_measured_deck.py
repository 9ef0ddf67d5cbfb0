"""The studies on a deck with a flutter-derivative table (the shipped greatbelt_tabulated)."""

import json
import pytest

from models import deck_path, load_deck, load_section
from models.tabulated_aero import HYBRID_ASSUMPTION
from studies import first_order, open_loop
from studies.records import DesignStudyResult, OpenLoopResult, read_result

EXAMPLE = deck_path("greatbelt_tabulated")


@pytest.fixture(scope="module")
def open_loop_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("open_loop_tabulated")
    assert open_loop.main(["--out", str(out), "--quick", "--deck", "greatbelt_tabulated"]) == 0
    return (json.loads((out / "result.json").read_text()),
            json.loads((out / "meta.json").read_text()))


def test_open_loop_states_the_hybrid_assumption_and_the_fit(open_loop_run):
    result, meta = open_loop_run
    assert result["aerodynamics"]["assumption"] == HYBRID_ASSUMPTION
    assert result["section"]["aerodynamics"]["assumption"] == HYBRID_ASSUMPTION
    assert meta["aerodynamics"] == HYBRID_ASSUMPTION
    # the Roger fit's accuracy on such a table (tests/models/test_tabulated_aero.py), an
    # approximation error, not rounding
    assert 0.0 < result["aerodynamics"]["fit_error"] < 2e-3
    lo, hi = result["aerodynamics"]["reduced_velocity_range"]
    assert lo < result["aerodynamics"]["flutter_reduced_velocity"]["bare_deck"] < hi
    typed = OpenLoopResult.model_validate_json(json.dumps(result))
    assert typed.aerodynamics.lag_terms == 1


def test_example_deck_reproduces_its_thin_aerofoil_twin(open_loop_run):
    """The example's table is the flat plate's, so both of its flutter speeds are those of
    the shipped greatbelt (thin-aerofoil, the same structure) to the issue's 0.3%."""
    result, _ = open_loop_run
    plain = open_loop.critical_speeds(load_deck("greatbelt").without_flaps(),
                                      open_loop.quick_config())
    bare = result["bare_deck"]
    # the table's PCHIP and fit errors (< 2e-3 of each derivative's scale) bound the change
    assert bare["flutter_speed_exact"] == pytest.approx(plain.flutter_speed_exact, rel=3e-3)
    assert bare["flutter_speed"] == pytest.approx(plain.flutter_speed, rel=3e-3)
    assert bare["flutter_speed_agreement"] < 1e-3


def test_a_bad_table_is_one_error_line(tmp_path, one_error_line):
    csv = (EXAMPLE.parent / "greatbelt_tabulated.csv").read_text().splitlines()
    header = next(i for i, line in enumerate(csv) if not line.startswith("#"))
    fields = csv[header + 2].split(",")
    fields[1] = "nan"
    csv[header + 2] = ",".join(fields)
    (tmp_path / "bad.csv").write_text("\n".join(csv) + "\n")
    deck = tmp_path / "bad.toml"
    deck.write_text(EXAMPLE.read_text().replace("greatbelt_tabulated.csv", "bad.csv"))
    assert open_loop.main(["--out", str(tmp_path / "out"), "--deck", str(deck)]) == 2
    one_error_line(r"bad.csv.*row 2, column H1: expected a finite number, found nan")


@pytest.mark.slow
def test_first_order_design_on_the_example_deck(tmp_path, open_loop_run):
    """The README's design command: a certified design whose closed-loop critical speed lies
    above the open-loop flutter speed of the deck with free flaps."""
    assert first_order.main(["--out", str(tmp_path), "--quick", "--deck", "greatbelt_tabulated"]) == 0
    headline = read_result(DesignStudyResult, tmp_path / "result.json").headline
    meta = json.loads((tmp_path / "meta.json").read_text())
    assert meta["aerodynamics"] == HYBRID_ASSUMPTION
    assert headline.certificate.passed
    assert (headline.evaluation.critical.speed
            > open_loop_run[0]["free_flaps"]["flutter_speed"] + 5.0)


def test_main_job_report_states_the_table_and_the_assumption():
    """report.md's deck line (studies.reproduce) names the table and quotes the assumption
    instead of printing the table inline; nothing is added on a thin-aerofoil deck."""
    from studies.reproduce_report import _aerodynamics_sentence

    sentence = _aerodynamics_sentence(load_section(EXAMPLE))
    assert "greatbelt_tabulated.csv (40 rows, reduced velocity 1..24; 1 Roger lag)" in sentence
    assert HYBRID_ASSUMPTION in sentence
    assert _aerodynamics_sentence(load_deck("greatbelt")) == ""
