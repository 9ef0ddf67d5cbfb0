"""The README's benchmark tables have the generated tables' shape, and studies.readme_tables
replaces exactly their blocks from a result, a benchmark's, the main job's cost or its wall
times (records built here: the tool formats numbers, it does not compute them)."""

from pathlib import Path

import pytest

from studies import (benchmark_synth, main_job_cost, main_job_time, mounting_tables,
                     readme_tables)
from studies.exceptions import InvalidDocumentError
from studies.records import (Comparison, CostResult, Machine, MainJobCostResult, MainJobRun,
                             MainJobTimeResult, PartCost, Profile, write_result)

README = Path(__file__).resolve().parents[2] / "README.md"


def _full_result(part: str) -> CostResult:
    """A record of the rows that part's full run gives (its keys), with made-up numbers."""
    cfg = benchmark_synth.part_config(part)
    if part == "profiles":
        rows = [Profile(case=case, index=1.5, total_time=2.0, timings={"step_solve": 1.0},
                        solver_iterations=(30,) * 3)
                for case, order, _ in benchmark_synth.PROFILE_CASES]
    else:
        rows = [Comparison(flap_chord=chord, pinion_radius=radius, order=order,
                           loop_index=1.4, loop_time=1.0, loop_time_to_target=0.5,
                           slsqp_index=1.4, slsqp_time=30.0, slsqp_time_to_target=1.5)
                for chord, radius in cfg.geometries for order in cfg.orders]
    return benchmark_synth.cost_result(cfg, **{part: rows})


#: The leading columns that name a row: the design; the geometry and the order.
KEY_COLUMNS = {"profiles": 1, "comparisons": 3}


def _cells(table: str) -> list[list[str]]:
    return [[c.strip() for c in line.strip().strip("|").split("|")] for line in table.splitlines()]


@pytest.mark.parametrize("part", ["profiles", "comparisons"])
def test_readme_table_has_the_generated_columns_and_rows(part):
    """Same header, same rows (by their keys) and as many cells as the full run's table."""
    command = benchmark_synth.part_command(part)
    quoted = _cells(readme_tables.generated_blocks(README.read_text())[command])
    generated = _cells(benchmark_synth.markdown_tables(_full_result(part))[part])
    assert quoted[:2] == generated[:2]
    keys = KEY_COLUMNS[part]
    assert [row[:keys] for row in quoted[2:]] == [row[:keys] for row in generated[2:]]
    assert {len(row) for row in quoted} == {len(generated[0])}


#: The commands of the main job's blocks in the Cost section and of the mounting study's.
STUDY_COMMANDS = {main_job_cost.README_COMMAND, main_job_time.README_COMMAND,
                  mounting_tables.README_COMMAND}


def test_readme_has_no_other_generated_block():
    commands = {benchmark_synth.part_command(p) for p in benchmark_synth.PARTS}
    blocks = set(readme_tables.generated_blocks(README.read_text()))
    assert blocks <= commands | STUDY_COMMANDS
    assert STUDY_COMMANDS <= blocks


def test_readme_mounting_block_has_the_generated_headers():
    """The README's mounting tables have the headers of studies.mounting_tables (the rows
    come from the run, tests/studies/test_mounting_tables.py checks their form)."""
    quoted = readme_tables.generated_blocks(README.read_text())[mounting_tables.README_COMMAND]
    tables = quoted.split("\n\n")
    assert len(tables) == 5
    headers = [t.splitlines()[0] for t in tables[1:]]
    assert headers[0].startswith("| mass [% of m_d, each] | TMD, flaps free")
    assert headers[1].startswith("| mounting | order 1: margin / exact [m/s], index")
    assert headers[2].startswith("| mounting | mass [% of m_d] | order 1: as designed")
    assert headers[3].startswith("| mass [% of m_d] | U [m/s] | flaps on a proof mass")


def _cost_record(quick=False) -> MainJobCostResult:
    return MainJobCostResult(quick=quick, parts=(
        PartCost(part="designs: grid search", calls=2, design_points=21, cpu_seconds=31.6),
        PartCost(part=main_job_cost.OTHER, calls=0, design_points=0, cpu_seconds=1.2)),
        cpu_seconds=32.8, wall_time=40.0)


def _time_record(quick=False, runs=3) -> MainJobTimeResult:
    rows = tuple(MainJobRun(run=k, folder=f"run-{k}", wall_time=170.0 + k, cpu_seconds=320.0,
                            design_points=156, job_wall_time=160.0 + k, peak_memory_mb=700.0,
                            load_average=0.1) for k in range(1, runs + 1))
    return MainJobTimeResult(
        quick=quick, command=("-m", "studies.reproduce", "--out", "DIR/run-K"),
        commit="0" * 40, machine=Machine(cores=2, usable_cores=2, platform="Linux",
                                         python="3.11.7"),
        runs=rows, median_wall_time=172.0, median_cpu_seconds=320.0)


@pytest.mark.parametrize("record, command, report", [
    (_cost_record, main_job_cost.README_COMMAND, main_job_cost.report),
    (_time_record, main_job_time.README_COMMAND, main_job_time.report)])
def test_tool_replaces_the_main_job_blocks_and_nothing_else(tmp_path, capsys, record,
                                                             command, report):
    readme = tmp_path / "README.md"
    original = README.read_text()
    readme.write_text(original)
    result = record()
    write_result(tmp_path / "run", result)
    assert readme_tables.main(["--from", str(tmp_path / "run"), "--readme", str(readme)]) == 0
    assert command in capsys.readouterr().out
    text = readme.read_text()
    blocks, before = readme_tables.generated_blocks(text), readme_tables.generated_blocks(original)
    assert blocks[command] == report(result) != before[command]
    assert readme_tables.replace_blocks(text, {command: before[command]}) == original


@pytest.mark.parametrize("record, match", [
    (lambda: _cost_record(quick=True),
     r"quick: expected false, the full run of `python -m studies.main_job_cost --out DIR`"),
    (lambda: _time_record(quick=True),
     r"quick: expected false, the full run of `python -m studies.main_job_time --out DIR`"),
    (lambda: _time_record(runs=1),
     r"runs: expected the 3 runs of `python -m studies.main_job_time --out DIR` .* found 1")])
def test_tool_refuses_quick_main_job_results(tmp_path, one_error_line, record, match):
    readme = tmp_path / "README.md"
    readme.write_text(README.read_text())
    write_result(tmp_path, record())
    assert readme_tables.main(["--from", str(tmp_path), "--readme", str(readme)]) == 2
    one_error_line(match)
    assert readme.read_text() == README.read_text()


def test_a_result_of_another_study_is_refused_naming_the_types(tmp_path, one_error_line):
    (tmp_path / "result.json").write_text('{"quick": false}')
    readme = tmp_path / "README.md"
    readme.write_text(README.read_text())
    assert readme_tables.main(["--from", str(tmp_path), "--readme", str(readme)]) == 2
    one_error_line(r"result.json: expected the result of a study the README quotes "
                   r"\(CostResult, MainJobCostResult, MainJobTimeResult, MountingResult\), "
                   r"found none: not a CostResult: .*; not a MainJobCostResult: .*; not a "
                   r"MainJobTimeResult: .*; not a MountingResult")
    assert readme.read_text() == README.read_text()


def test_tool_replaces_the_block_of_the_result_and_nothing_else(tmp_path):
    readme = tmp_path / "README.md"
    original = README.read_text()
    readme.write_text(original)
    result = _full_result("profiles")
    write_result(tmp_path / "run", result)
    assert readme_tables.main(["--from", str(tmp_path / "run"), "--readme", str(readme)]) == 0
    text = readme.read_text()
    command = benchmark_synth.part_command("profiles")
    blocks, before = readme_tables.generated_blocks(text), readme_tables.generated_blocks(original)
    assert blocks[command] == benchmark_synth.markdown_tables(result)["profiles"]
    assert blocks[command] != before[command]
    assert {c: b for c, b in blocks.items() if c != command} == {
        c: b for c, b in before.items() if c != command}
    # Outside the blocks the file is unchanged: put the old blocks back and compare.
    assert readme_tables.replace_blocks(text, {command: before[command]}) == original
    assert readme_tables.main(["--from", str(tmp_path / "run"), "--readme", str(readme)]) == 0
    assert readme.read_text() == text


def test_tool_refuses_a_quick_run(tmp_path, capsys):
    readme = tmp_path / "README.md"
    readme.write_text(README.read_text())
    cfg = benchmark_synth.part_config("comparisons", quick=True)
    row = _full_result("comparisons").comparisons[0]
    write_result(tmp_path, benchmark_synth.cost_result(cfg, comparisons=(row,)))
    assert readme_tables.main(["--from", str(tmp_path), "--readme", str(readme)]) == 2
    error = capsys.readouterr().err
    assert "config.orders: expected (1, 2)" in error and "--compare" in error
    assert readme.read_text() == README.read_text()


def test_tool_refuses_a_record_with_other_rows(tmp_path, capsys):
    """The main job's cost record holds the symmetric profiles only."""
    readme = tmp_path / "README.md"
    readme.write_text(README.read_text())
    full = _full_result("profiles")
    write_result(tmp_path, benchmark_synth.cost_result(benchmark_synth.part_config("profiles"),
                                                       profiles=full.profiles[:2]))
    assert readme_tables.main(["--from", str(tmp_path), "--readme", str(readme)]) == 2
    assert "profiles: expected the 3 rows of `python -m studies.benchmark_synth --out DIR " \
           "--profile`, found 2" in capsys.readouterr().err
    assert readme.read_text() == README.read_text()


def test_tool_errors_name_the_file_and_the_block(tmp_path, capsys):
    readme = tmp_path / "README.md"
    readme.write_text("# no blocks here\n")
    write_result(tmp_path / "run", _full_result("profiles"))
    assert readme_tables.main(["--from", str(tmp_path / "run"), "--readme", str(readme)]) == 2
    assert "README.md: expected a block '<!-- generated by: python -m " in capsys.readouterr().err
    assert readme_tables.main(["--from", str(tmp_path / "none"), "--readme", str(readme)]) == 2
    assert "result.json" in capsys.readouterr().err
    with pytest.raises(InvalidDocumentError, match="occurs twice"):
        block = "<!-- generated by: x -->\n|a|\n<!-- end generated -->\n"
        readme_tables.generated_blocks(2 * block)
    with pytest.raises(InvalidDocumentError, match="1 begin comments and 0 complete"):
        readme_tables.generated_blocks("<!-- generated by: x -->\n|a|\n")

