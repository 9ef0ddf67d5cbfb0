"""Any deck end to end: the Great Belt-like example deck designs for its own speeds."""

import json
import pytest

from models import ControlledSection, divergence_speed, load_deck
from studies import reproduce

#: The quick main job on another deck takes ~30 s: the slow suite's, beside the smoke runs of
#: every shipped deck through every study CLI (tests/studies/test_shipped_decks.py).
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("greatbelt")
    assert reproduce.main(["--out", str(out), "--quick", "--deck", "greatbelt"]) == 0
    return out, (out / "report.md").read_text()


def test_designs_reach_the_decks_own_top_speed(run):
    """Its bare-deck divergence is 90.65 m/s: U_i run to 89 m/s (not the paper's 69), and
    every design is stable there."""
    out, text = run
    top = divergence_speed(ControlledSection(load_deck("greatbelt").without_flaps()))
    assert 89.0 < top < 94.0
    for study in ("first_order", "second_order"):
        result = json.loads((out / study / "result.json").read_text())
        for entry in result["by_radius_bound"]:
            evaluation = entry["evaluation"]
            assert max(r["wind_speed"] for r in evaluation["per_speed_norm"]) == 89.0
            assert evaluation["index"] is not None          # finite: stable at every U_i
            assert evaluation["critical"]["speed"] > 89.0
    baseline = json.loads((out / "baseline" / "result.json").read_text())
    assert baseline["evaluation"]["per_speed_norm"][-1]["wind_speed"] == 89.0


def test_the_report_names_the_deck_and_makes_no_paper_comparison(run):
    _, text = run
    assert text.startswith("# bridgeflap report: deck greatbelt")
    assert "half_chord': 15.5" in text
    assert "Design speeds U_i: 4, 9, 14" in text and "89 m/s (4, 9, ... below the bare deck" in text
    assert "Paper versus ours" not in text and "1.4937" not in text
