"""The main job in quick mode: every study runs and the report has its tables and figures."""

import json

import pytest

from studies import reproduce


@pytest.mark.slow
def test_quick_reproduction_writes_the_report(tmp_path, capfd):
    assert reproduce.main(["--out", str(tmp_path), "--quick"]) == 0
    out, err = capfd.readouterr()
    # the console: progress bars on stderr (nothing else: no warning), one summary line
    bars = [line for line in err.replace("\r", "\n").splitlines() if line.strip()]
    assert all(line.startswith("design points") for line in bars), bars
    assert out.strip().splitlines() == [out.strip()]
    assert out.startswith(f"report: {tmp_path / 'report.md'}") and "solved" in out
    text = (tmp_path / "report.md").read_text()
    for heading in ("Paper versus ours", "first versus second order",
                    "Symmetric versus independent", "Conventions of errata", "Figures",
                    "Between the design speeds", "Limits: any controller", "Monte Carlo: none",
                    "Wall time", "peak resident memory"):
        assert heading in text
    for study in ("open_loop", "baseline", "first_order", "second_order", "limits"):
        assert (tmp_path / study / "result.json").exists()
        assert (tmp_path / study / "meta.json").exists()
    first = json.loads((tmp_path / "first_order" / "result.json").read_text())
    second = json.loads((tmp_path / "second_order" / "result.json").read_text())
    assert first["certificate"]["passed"] and second["certificate"]["passed"]
    # Quick mode runs few iterations, so only require that both beat the paper's design.
    assert first["index"] < first["baseline_index"]
    assert second["index"] < second["baseline_index"]
    for line in text.splitlines():
        if line.startswith("!["):
            assert (tmp_path / line.split("(")[1].rstrip(")")).exists(), line
