"""studies/main_job_cost.py: every CPU second of the run is charged to exactly one part (the
innermost running), syntheses are counted where they are made, and the clocks come off."""

import sys
import types

import pytest

from studies import main_job_cost, reproduce
from studies.records import MainJobCostResult
from synth.loop import convex_concave


@pytest.fixture
def toy(monkeypatch):
    """A module of two nested parts and a stand-in for synth.synthesize, and a main job
    that runs the outer part twice; the clocks are put on these instead of the real parts."""
    module = types.ModuleType("studies._toy_parts")
    module.synthesize = lambda: None
    exec("def inner():\n    synthesize()\n    synthesize()\n\n"
         "def outer():\n    synthesize()\n    inner()\n", module.__dict__)
    monkeypatch.setitem(sys.modules, module.__name__, module)
    monkeypatch.setattr(convex_concave, "synthesize", module.synthesize)
    monkeypatch.setattr(main_job_cost, "PARTS", (("outer", module.__name__, "outer"),
                                                 ("inner", module.__name__, "inner")))
    seen = []

    def main(argv):
        seen.append(argv)
        module.outer()
        module.outer()
        return 0

    monkeypatch.setattr(reproduce, "main", main)
    return module, seen


def test_parts_partition_the_cpu_time_and_count_the_designs_inside(toy, tmp_path):
    module, seen = toy
    originals = (module.outer, module.inner, module.synthesize)
    result = main_job_cost.run(tmp_path, quick=True)
    assert seen == [["--out", str(tmp_path), "--jobs", "1", "--quick"]]
    parts = {p.part: p for p in result.parts}
    assert list(parts) == ["outer", "inner", main_job_cost.OTHER]
    assert (parts["outer"].calls, parts["inner"].calls) == (2, 2)
    assert (parts["outer"].design_points, parts["inner"].design_points) == (2, 4)
    # the charges telescope: their sum is the run's CPU time up to a few roundings of
    # numbers of order 1 s
    assert sum(p.cpu_seconds for p in result.parts) == pytest.approx(result.cpu_seconds,
                                                                     abs=1e-9)
    assert (module.outer, module.inner, module.synthesize) == originals
    assert "| inner | 2 | 4 |" in main_job_cost.report(result)
    assert MainJobCostResult.model_validate_json(result.model_dump_json()) == result


def test_a_failed_main_job_is_an_error_and_the_clocks_still_come_off(toy, tmp_path,
                                                                     monkeypatch):
    module, _ = toy
    outer = module.outer
    monkeypatch.setattr(reproduce, "main", lambda argv: 2)
    with pytest.raises(RuntimeError, match="exit status 2"):
        main_job_cost.run(tmp_path)
    assert module.outer is outer


def test_every_part_names_a_function_where_it_is_defined():
    """Each part's (module, function) is the function's own module, so a move of the
    function (the split of studies.passive_design) cannot leave a part clocking a stale
    copy or nothing."""
    import importlib
    for label, module, name in main_job_cost.PARTS:
        function = getattr(importlib.import_module(module), name)
        assert function.__module__ == module, label


def test_the_cli_writes_the_printed_table_beside_the_result(toy, tmp_path, capsys):
    """DIR/table.md is `report` of the result read back from DIR/result.json, and is what
    the run printed."""
    from studies.records import TABLE_FILE, read_result

    assert main_job_cost.main(["--out", str(tmp_path)]) == 0
    table = main_job_cost.report(read_result(MainJobCostResult, tmp_path / "result.json"))
    assert (tmp_path / TABLE_FILE).read_text() == table + "\n"
    assert table in capsys.readouterr().out
    assert "| inner | 2 | 4 |" in table
