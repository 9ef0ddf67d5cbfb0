"""studies/main_job_time.py: each run is its own process in a fresh folder, its wall and CPU
time and design points are measured from outside, failures and bad arguments are one-line
errors; the real main job (quick, one run) is timed in the slow suite."""

import json
import re
import statistics

import jsonschema
import pytest

from studies import main_job_time, passive_design
from studies.exceptions import InvalidConfigError, SubprocessFailedError
from studies.records import TABLE_FILE, MainJobTimeResult, read_result, schema_of

#: CPU seconds the stand-in burns: enough to be far above the kernel's accounting tick.
BURN = 0.3

#: A stand-in for the main job's command (python -c SCRIPT --out FOLDER [--quick]): saves
#: {points} design points where the main job saves its own, writes a meta.json like the
#: main job's, burns BURN s of CPU, and fails with status 3 if {fail} is true.
STAND_IN = """
import json, pathlib, sys, time
out = pathlib.Path(sys.argv[sys.argv.index("--out") + 1])
if {fail}:
    print("boom: the stand-in failed on purpose")
    sys.exit(3)
points = out / "first_order" / "points" / "{prefix}stand_in"
points.mkdir(parents=True)
for k in range({points}):
    (points / f"{{k}}.json").write_text("{{}}")
while time.process_time() < {burn}:
    pass
(out / "meta.json").write_text(json.dumps({{"wall_time": 0.5, "peak_memory_mb": 12.0,
                                            "quick": "--quick" in sys.argv}}))
"""


@pytest.fixture
def stand_in(monkeypatch):
    """set(points=..., fail=...): the timed command becomes the stand-in."""
    def set_stand_in(points=4, fail=False):
        script = STAND_IN.format(fail=fail, points=points, burn=BURN,
                                 prefix=f"v{passive_design.POINT_SCHEMA}_")
        monkeypatch.setattr(main_job_time, "COMMAND", ("-c", script))
    return set_stand_in


def test_each_run_is_timed_in_its_own_fresh_folder(stand_in, tmp_path):
    stand_in(points=4)
    result = main_job_time.run(main_job_time.Config(runs=2, quick=True), tmp_path)
    assert [r.folder for r in result.runs] == ["run-1", "run-2"]
    assert result.command[-3:] == ("--out", "DIR/run-K", "--quick")
    for r in result.runs:
        assert json.loads((tmp_path / r.folder / "meta.json").read_text())["quick"]
        assert r.design_points == 4
        assert (r.job_wall_time, r.peak_memory_mb) == (0.5, 12.0)
        # the child burned BURN s of its own CPU time; the kernel accounts it in ticks of at
        # most 10 ms (HZ >= 100), so the child's usage seen from here is at least BURN - 0.01
        assert r.cpu_seconds >= BURN - 0.01
        assert r.wall_time >= BURN        # one thread: its CPU time cannot exceed wall time
        assert (tmp_path / f"{r.folder}.log").exists()
    assert result.median_wall_time == statistics.median(r.wall_time for r in result.runs)
    assert result.median_cpu_seconds == statistics.median(r.cpu_seconds for r in result.runs)
    assert result.machine.usable_cores <= result.machine.cores
    assert re.fullmatch(r"[0-9a-f]{40}(\+dirty)?|unknown", result.commit)


def test_the_cli_writes_result_schema_table_and_meta(stand_in, tmp_path, capsys):
    stand_in(points=2)
    assert main_job_time.main(["--out", str(tmp_path), "--runs", "1"]) == 0
    result = read_result(MainJobTimeResult, tmp_path / "result.json")
    jsonschema.validate(json.loads((tmp_path / "result.json").read_text()),
                        json.loads((tmp_path / "schema.json").read_text()))
    assert json.loads((tmp_path / "schema.json").read_text()) == schema_of(MainJobTimeResult)
    table = main_job_time.report(result)
    assert (tmp_path / TABLE_FILE).read_text() == table + "\n"
    assert table in capsys.readouterr().out
    assert f"| 1 | {result.runs[0].wall_time:.1f} | 0.5 |" in table
    assert not result.quick and "--quick" not in result.command
    meta = json.loads((tmp_path / "meta.json").read_text())
    assert meta["config"] == {"runs": 1, "quick": False}
    assert set(meta["environment"]) == set(main_job_time.THREAD_VARIABLES)


def test_a_failed_run_is_a_failure_of_the_tool_quoting_its_log(stand_in, tmp_path,
                                                               one_error_line):
    stand_in(fail=True)
    with pytest.raises(SubprocessFailedError, match=r"(?s)run 1: .* exit status 3; its log .*"
                                                    r"run-1\.log ends: boom"):
        main_job_time.run(main_job_time.Config(runs=2), tmp_path / "a")
    assert not (tmp_path / "a" / "run-2").exists()
    assert main_job_time.main(["--out", str(tmp_path / "b")]) == 1
    one_error_line(r"a failure of the tool.*SubprocessFailedError: run 1: .*exit status 3")


def test_a_folder_with_runs_in_it_is_refused(stand_in, tmp_path, one_error_line):
    stand_in()
    (tmp_path / "run-2").mkdir()
    with pytest.raises(InvalidConfigError, match=r"--out: expected a folder without .*run-2"):
        main_job_time.run(main_job_time.Config(runs=2), tmp_path)
    assert not (tmp_path / "run-1").exists()
    assert main_job_time.main(["--out", str(tmp_path), "--runs", "3"]) == 2
    one_error_line(r"--out: expected a folder without the runs' folders run-K .*run-2")


@pytest.mark.parametrize("runs", [0, -1, True, 1.5, "3"])
def test_bad_config_is_a_typed_error(tmp_path, runs):
    with pytest.raises(InvalidConfigError, match=r"runs: expected an integer >= 1 .*found"):
        main_job_time.run(main_job_time.Config(runs=runs), tmp_path)
    with pytest.raises(InvalidConfigError, match=r"quick: expected True or False, found 1"):
        main_job_time.run(main_job_time.Config(quick=1), tmp_path)
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("value", ["0", "-2", "x", "1.5"])
def test_bad_runs_argument_is_one_line(tmp_path, one_error_line, value):
    with pytest.raises(SystemExit) as exit_:
        main_job_time.main(["--out", str(tmp_path), "--runs", value])
    assert exit_.value.code == 2
    one_error_line(rf"argument --runs: expected an integer >= 1, got '{re.escape(value)}'")


@pytest.mark.slow
def test_the_real_main_job_quick_once(tmp_path):
    """The README's command itself, --quick, one run: about 30 s on an idle 2-core machine,
    128 s at load 10 (hence slow)."""
    assert main_job_time.main(["--out", str(tmp_path), "--runs", "1", "--quick"]) == 0
    data = json.loads((tmp_path / "result.json").read_text())
    jsonschema.validate(data, json.loads((tmp_path / "schema.json").read_text()))
    result = MainJobTimeResult.model_validate_json((tmp_path / "result.json").read_text())
    run, = result.runs
    report = (tmp_path / "run-1" / "report.md").read_text()
    assert f"Design points: {run.design_points} solved in this run, 0 reused" in report
    assert run.design_points > 0
    assert 0 < run.job_wall_time < run.wall_time   # the job's clock starts after the imports
    assert run.cpu_seconds > 0 and run.peak_memory_mb > 0
