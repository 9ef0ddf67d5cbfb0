"""The synthesis benchmark runs and records per-iteration times (no timing is asserted)."""

import json

from studies import benchmark_synth
from studies.records import Comparison, CostResult, read_result


def test_quick_benchmark_writes_every_case(tmp_path, capsys):
    assert benchmark_synth.main(["--out", str(tmp_path), "--quick"]) == 0
    result = json.loads((tmp_path / "result.json").read_text())
    cases = {(c["n_plants"], c["order"]) for c in result["cases"]}
    assert cases == {(2, 1), (2, 2), (4, 1), (4, 2)}
    for case in result["cases"]:
        assert len(case["iteration_times"]) >= 1 and case["total_time"] > 0
        assert all(b <= a for a, b in zip(case["gamma_history"], case["gamma_history"][1:]))
    assert "per-iteration s" in capsys.readouterr().out
    typed = read_result(CostResult, tmp_path / "result.json")
    assert json.loads(typed.model_dump_json()) == result
    assert (tmp_path / "schema.json").exists()
    # DIR/table.md is the markdown of the result read back: a header, a rule, one row a case.
    table = benchmark_synth.markdown_tables(typed)["cases"]
    assert (tmp_path / benchmark_synth.TABLE_FILE).read_text() == table + "\n"
    assert len(table.splitlines()) == 2 + len(result["cases"])


def test_profile_parts_add_up_to_no_more_than_the_design_time():
    """One bridge design: one Clarabel iteration count per convex step, and the timed parts
    (the checks of the candidates, the initial one's included, split part of 'initial' and
    'candidates') within the wall time."""
    result = benchmark_synth.run_profile(benchmark_synth.Config(),
                                         cases=benchmark_synth.PROFILE_CASES[:1])
    (profile,) = result.profiles
    t = profile.timings
    assert set(t) == {"initial", "step_data", "step_solve", "candidates", "pr_screen",
                      "eigenvalues", "norms", "verify"}
    assert t["pr_screen"] + t["eigenvalues"] + t["norms"] <= t["candidates"] + t["initial"]
    top_level = t["initial"] + t["step_data"] + t["step_solve"] + t["candidates"] + t["verify"]
    assert top_level <= profile.total_time
    assert len(profile.solver_iterations) >= 1 and min(profile.solver_iterations) > 0
    assert "convex steps" in benchmark_synth.report(result)
    assert CostResult.model_validate_json(result.model_dump_json()) == result


def test_time_to_target_reads_the_trace():
    trace = [(0.5, 1.6), (1.0, 1.51), (2.0, 1.5)]
    assert benchmark_synth._time_to(trace, 1.51) == 1.0
    assert benchmark_synth._time_to(trace, 1.4) is None


def test_comparison_round_trip_keeps_a_target_never_reached():
    row = Comparison(flap_chord=1.5, pinion_radius=1.0, order=1, loop_index=1.5, loop_time=1.0,
                     loop_time_to_target=0.5, slsqp_index=1.49, slsqp_time=9.0,
                     slsqp_time_to_target=None)
    result = benchmark_synth.cost_result(benchmark_synth.Config(), comparisons=(row,))
    data = json.loads(result.model_dump_json())
    assert data["comparisons"][0]["slsqp_time_to_target"] is None
    back = CostResult.model_validate_json(json.dumps(data))
    assert back == result and back.comparisons[0].speed_up is None
    assert result.config.geometries == benchmark_synth.Config().geometries


def test_quick_phase1_benchmark_records_phase1_where_the_shapes_fail(tmp_path, capsys):
    """The narrow band (synth.examples) has no stabilising shape but a stabilising
    first-order network, which phase 1 finds; the search on the divergent oscillator stops
    at its known limit p = 1 (a static divergence), within its resolution, and says that
    phase 1 found nothing above it."""
    assert benchmark_synth.main(["--out", str(tmp_path), "--quick", "--phase1"]) == 0
    result = read_result(CostResult, tmp_path / "result.json")
    (case,) = result.phase1_cases
    assert (case.family, case.order) == ("narrow_band", 1)
    assert not case.shapes_stabilize and case.stabilizes and case.margin > 0
    (search,) = result.critical_cases
    limit = search.search
    assert limit.limited_by == "phase1" and "static divergence" in limit.limit
    assert 1.0 - limit.resolution <= limit.top_speed < 1.0 < limit.first_failure
    assert search.cpu_time > 0 and limit.wall_time > 0
    out = capsys.readouterr().out
    assert "narrow_band" in out and "divergent oscillator" in out
