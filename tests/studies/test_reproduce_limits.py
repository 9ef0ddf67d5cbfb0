"""The main job's limits section (studies.reproduce): the reduced robustness result in the
report, and the Monte Carlo and robust design of a studies.robustness run in DIR/robustness."""

import json
import re

import pytest

from studies import reproduce, reproduce_report, robustness


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """A main job's folder holding a quick studies.robustness run in robustness/."""
    out = tmp_path_factory.mktemp("main")
    assert robustness.main(["--out", str(out / "robustness"), "--quick", "--samples", "4"]) == 0
    return out


def _table(section: str, header: str) -> list[list[str]]:
    block = section.split(header, 1)[1].split("\n\n", 1)[0]
    return [[c.strip() for c in line.strip("|").split("|")] for line in block.splitlines()
            if line.startswith("| ") and not line.startswith("|---")]


def test_the_report_reads_the_robustness_run_of_its_folder(folder):
    found = reproduce.read_robustness(folder)
    assert found.monte_carlo is not None and found.monte_carlo.samples == 4
    assert found.robust_design is not None
    assert reproduce.read_robustness(folder / "elsewhere") is None


def test_an_unreadable_robustness_result_is_said_not_hidden(tmp_path):
    (tmp_path / "robustness").mkdir()
    (tmp_path / "robustness" / "result.json").write_text('{"geometry": 1}')
    said = reproduce.read_robustness(tmp_path)
    assert isinstance(said, str) and "could not be read" in said


def test_the_limits_section_shows_the_result_it_is_given(folder):
    result = reproduce.read_robustness(folder)
    text = "\n".join(reproduce_report._limits_section(result, result))
    rows = _table(text, "| U [m/s] |")
    assert [float(r[0]) for r in rows] == [r.wind_speed for r in result.lower_bound]
    # the report prints 4 decimals (_fmt), percentages 2, springs 0: half a unit of the last
    for cells, row in zip(rows, result.lower_bound):
        assert float(cells[3]) == pytest.approx(row.lower, abs=5e-5)
        assert cells[4] == "none" or float(cells[4]) == pytest.approx(row.upper, abs=5e-5)
        assert len(cells) == 5 + len(result.design_norms)
    orders = _table(text, "| r [m] | chord [m] | order |")
    assert [int(r[2]) for r in orders] == [r.order for r in result.by_order]
    margins = _table(text, "| design | index | gain margin |")
    assert [r[0] for r in margins] == [m.name for m in result.margins]
    carlo = _table(text, "| design | critical speed [m/s] |")
    assert [r[0] for r in carlo] == [d.name for d in result.monte_carlo.designs]
    assert "robust" in [r[0] for r in carlo]
    robust = result.robust_design
    # printed with 4 decimals, the percentage with 2, the springs with 0 (half a unit each)
    sentence = re.search(r"nominal index is ([0-9.]+) against the headline's ([0-9.]+) "
                         r"\(([+-][0-9.]+)%\)", text)
    assert float(sentence.group(1)) == pytest.approx(robust.index, abs=5e-5)
    assert float(sentence.group(3)) == pytest.approx(100 * robust.nominal_cost, abs=5e-3)
    springs = result.spring_design
    said = re.search(r"rack springs of ([0-9, ]+) N/m per metre \(pitch support share "
                     r"([0-9.]+)\) and nominal index ([0-9.]+)", text)
    assert [float(k) for k in said.group(1).split(", ")] == pytest.approx(
        list(springs.springs.spring_stiffness), abs=0.5)
    assert float(said.group(3)) == pytest.approx(springs.index, abs=5e-5)


def test_without_a_monte_carlo_the_section_says_how_to_get_one(folder):
    result = reproduce.read_robustness(folder)
    text = "\n".join(reproduce_report._limits_section(result, None))
    assert "Monte Carlo: none in this folder" in text and "| design | critical speed" not in text
    said = "\n".join(reproduce_report._limits_section(result, "x could not be read (bad)"))
    assert "Monte Carlo: x could not be read (bad)" in said


def test_the_geometry_comes_from_a_design_study(tmp_path, capsys, one_error_line,
                                               first_order_quick):
    """--geometry-from takes the headline and widest-bound geometries of a first-order
    study's result (what the main job passes), and a bad file is one line, exit 2."""
    from studies.records import DesignStudyResult, read_result

    first, _ = first_order_quick
    study = read_result(DesignStudyResult, first / "result.json")
    out = tmp_path / "robustness"
    assert robustness.main(["--out", str(out), "--quick", "--samples", "1",
                            "--geometry-from", str(first / "result.json")]) == 0
    data = json.loads((out / "result.json").read_text())
    widest = max(study.by_radius_bound, key=lambda e: e.pinion_radius_bound)
    assert data["geometry"] == {"pinion_radius": study.headline.pinion_radius,
                                "flap_chord": study.headline.flap_chord}
    assert {(r["pinion_radius_bound"], r["flap_chord"]) for r in data["by_order"]} == {
        (study.headline.pinion_radius, study.headline.flap_chord),
        (widest.pinion_radius, widest.flap_chord)}
    capsys.readouterr()
    (tmp_path / "bad.json").write_text('{"order": 1}')
    assert robustness.main(["--out", str(tmp_path / "x"), "--quick",
                            "--geometry-from", str(tmp_path / "bad.json")]) == 2
    one_error_line(r"bad\.json: not a DesignStudyResult: \w+: Field required")
