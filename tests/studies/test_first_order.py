"""The first-order design study: keys, verified certificate, better than the baseline, resume."""

import json
import os
import signal
import subprocess
import sys
import time

import control
import numpy as np
import pytest

from models import ControlledSection, divergence_speed, linearize
from studies import first_order, passive_design
from studies.designs import Conventions, base_section, design_section
from studies.passive_design import chord_lower_limit, quick_config
from studies.records import DesignStudyResult, read_result
from synth.compensator import PassiveCompensator
from synth.certify.norms import HINF_RTOL, hinf_norm_hamiltonian
from synth.certify.positive_real import certify_compensator
from models import PAPER_MOUNTING


def first_order_config():
    return quick_config(1)

#: The keys of result.json the README names: the study's and each design's.
KEYS = {"order", "headline_bound", "baseline_index", "by_radius_bound", "variants"}
ENTRY_KEYS = {"compensator", "pinion_radius", "pinion_radius_bound", "flap_chord",
              "conventions", "evaluation", "certificate", "network", "wall_time"}


@pytest.fixture
def quick(first_order_quick):
    """(DIR, result.json as a dict) of the session's quick first-order study (conftest.py;
    read only)."""
    return first_order_quick


@pytest.fixture
def study(first_order_quick) -> DesignStudyResult:
    """The same result.json read through its record."""
    return read_result(DesignStudyResult, first_order_quick[0] / "result.json")


def test_result_has_the_documented_keys(quick):
    out, result = quick
    assert KEYS <= set(result)
    for entry in result["by_radius_bound"]:
        assert ENTRY_KEYS <= set(entry)
        assert {"num", "den"} == set(entry["compensator"])
        assert {"index", "per_speed_norm", "critical"} <= set(entry["evaluation"])
        # inside its bound up to the rounding of the refinement's parametrisation (a few eps
        # of a ~0.5 m radius)
        assert entry["pinion_radius"] <= entry["pinion_radius_bound"] + 1e-12
        assert entry["conventions"] == {"inertia": "paper", "mounting": "paper"}
    for name in ("gamma_history.png", "sensitivity.png", "geometry_grid.png", "meta.json",
                 "schema.json"):
        assert (out / name).exists()


def test_design_is_certified_stable_and_beats_the_baseline(quick):
    """The headline compensator re-checked here from result.json alone: a fresh
    positive-real certificate, stable closed loops (python-control feedback of
    models.linearize plants at every U_i, built here), the index recomputed by the
    Hamiltonian norm, and better than the paper's design."""
    _, data = quick
    result = next(e for e in data["by_radius_bound"]
                  if e["pinion_radius_bound"] == data["headline_bound"])
    comp = PassiveCompensator.from_json_dict(result["compensator"])
    assert all(c.passed for c in certify_compensator(comp))
    section = design_section(base_section(None), result["flap_chord"], Conventions())
    identity = control.ss(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((2, 0)), np.eye(2))
    norms = []
    for speed in first_order_config().speeds:
        plant = linearize(ControlledSection(section, pinion_radius=result["pinion_radius"]), speed)
        loop = control.feedback(identity, plant * comp.to_statespace())
        assert np.linalg.eigvals(loop.A).real.max() < 0
        norms.append(hinf_norm_hamiltonian(loop)[0])
    # two norm methods on two realisations: the agreement the design demands (NORM_RTOL)
    assert max(norms) == pytest.approx(result["evaluation"]["index"], rel=1e-6)
    assert result["evaluation"]["index"] < data["baseline_index"]
    history = result["gamma_history"]
    assert all(b <= a for a, b in zip(history, history[1:]))  # never increases


def test_refinement_is_no_worse_than_the_grid_and_within_the_limits(study):
    """Each bound's refined point is at least as good as its best grid point, lies inside
    the bound and above the chord where open-loop divergence reaches max U_i, and its
    stability margin is its critical speed minus max U_i."""
    cfg = first_order_config()
    for entry in study.by_radius_bound:
        refinement = entry.refinement
        assert entry.index <= refinement.grid_index
        assert entry.pinion_radius <= entry.pinion_radius_bound + 1e-12  # as above
        assert entry.flap_chord <= cfg.max_flap_chord
        section = design_section(base_section(None), entry.flap_chord, Conventions())
        assert divergence_speed(ControlledSection(section)) > max(cfg.speeds)
        # the record's property is this subtraction; exact (JSON keeps doubles exactly)
        assert entry.stability_margin == entry.evaluation.critical.speed - max(cfg.speeds)
        assert refinement.solves >= 2


def test_internal_events_are_counted_in_the_diagnostics(study):
    """One solver status per convex step, counted; norm fall-backs counted (not warned)."""
    for entry in study.by_radius_bound:
        diagnostics = entry.diagnostics
        assert sum(diagnostics.solver_statuses.values()) == entry.iterations
        assert set(diagnostics.solver_statuses) <= {"optimal", "optimal_inaccurate"}
        assert 0 <= diagnostics.norm_fallbacks <= len(entry.evaluation.per_speed_norm)


def test_symmetric_designs_are_insensitive_to_the_wind_direction(study):
    """On the symmetric default deck a symmetric network sees the same plants, ports swapped,
    when the wind turns round: equal index and critical speed both ways (a mirror that
    forgot to swap the ports, or a design with Y_l != Y_t, would differ)."""
    for entry in study.by_radius_bound:
        assert entry.symmetric is True
        evaluation = entry.evaluation
        # the same loops up to the rounding of the mirrored deck's matrices: each index is
        # an hinf_norm value (HINF_RTOL); each speed is bisected to SPEED_RTOL (1e-9, 7e-8
        # m/s) and moved ~1e-8 relative by the eigenvalues' rounding: within 1e-6 m/s
        assert evaluation.reverse.index == pytest.approx(entry.index, rel=HINF_RTOL)
        assert evaluation.reverse.critical_speed == pytest.approx(evaluation.critical.speed,
                                                                  abs=1e-6)


def test_figures_redraw_from_the_reloaded_result(quick, tmp_path):
    """plot() needs nothing but result.json: every figure of the run is drawn again from
    the file alone (read through its type)."""
    out, _ = quick
    reloaded = read_result(DesignStudyResult, out / "result.json")
    paths = passive_design.plot(reloaded, tmp_path)
    assert ({str(p.relative_to(tmp_path)) for p in paths}
            == {str(p.relative_to(out)) for p in out.rglob("*.png")})
    assert all(p.stat().st_size > 10_000 for p in paths)


def test_result_files_are_strict_json(quick):
    """No Infinity/NaN tokens in result.json or the saved points (non-finite numbers are
    null), and no "inf"/"nan" strings anywhere in them (synth's saved designs included)."""
    out, _ = quick
    def refuse(token):
        raise AssertionError(f"non-strict JSON token {token}")
    files = [out / "result.json", out / "schema.json"] + sorted((out / "points").glob("*/*.json"))
    assert len(files) > 1
    for path in files:
        json.loads(path.read_text(), parse_constant=refuse)
    def strings(value):
        if isinstance(value, dict):
            return [s for v in value.values() for s in strings(v)]
        if isinstance(value, list):
            return [s for v in value for s in strings(v)]
        return [value] if isinstance(value, str) else []
    for path in files:
        found = set(strings(json.loads(path.read_text()))) & {"inf", "-inf", "nan"}
        assert not found, (path, found)


def test_points_of_another_schema_version_are_not_reused(quick, study, tmp_path):
    """Saved points live under a store named with POINT_SCHEMA: a store of another version
    (here the quick run's own points, renamed and with every index corrupted) is ignored,
    and the rerun ends with the fresh result."""
    out, _ = quick
    rerun = tmp_path / "rerun"
    (rerun / "points").mkdir(parents=True)
    for store in (out / "points").iterdir():
        assert store.name.startswith(f"v{passive_design.POINT_SCHEMA}_")
        old = rerun / "points" / store.name.replace(f"v{passive_design.POINT_SCHEMA}_", "v1_", 1)
        old.mkdir()
        for point in store.glob("*.json"):
            entry = json.loads(point.read_text())
            entry["value"]["index"] = 0.5
            (old / point.name).write_text(json.dumps(entry))
    assert first_order.main(["--out", str(rerun), "--quick"]) == 0
    again = read_result(DesignStudyResult, rerun / "result.json")
    # the same computation again, the same number on one machine (a reused corrupted
    # point would give 0.5)
    assert again.headline.index == pytest.approx(study.headline.index, rel=1e-12)


def test_chord_lower_limit_is_where_divergence_reaches_the_top_speed():
    cfg = first_order_config()
    limit = chord_lower_limit(cfg, Conventions(), 1.5579)
    top = max(cfg.speeds)
    # 1e-4 m of chord moves divergence by far more than its rounding (a few eps of 70 m/s)
    below = design_section(base_section(None), limit - 1e-4, Conventions())
    above = design_section(base_section(None), limit + 1e-4, Conventions())
    assert (divergence_speed(ControlledSection(below)) < top
            < divergence_speed(ControlledSection(above)))


def _strip_times(value):
    if isinstance(value, dict):
        return {k: _strip_times(v) for k, v in value.items()
                if k not in ("wall_time", "wall_time_total", "iteration_times")}
    if isinstance(value, list):
        return [_strip_times(v) for v in value]
    return value


@pytest.mark.slow
def test_killed_run_resumes_to_the_same_result(tmp_path, quick):
    """Kill a run after its first saved design point; the rerun reuses it and agrees."""
    _, reference = quick
    out = tmp_path / "interrupted"
    command = [sys.executable, "-m", "studies.first_order", "--out", str(out), "--quick"]
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    process = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL, start_new_session=True)
    points = out / "points"
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and not list(points.rglob("*.json")):
        time.sleep(0.2)
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    saved = {p.name: p.read_text() for p in points.rglob("*.json")}
    assert saved, "no design point was saved before the kill"
    assert not (out / "result.json").exists()
    subprocess.run(command, env=env, check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    for name, text in saved.items():  # the saved points were reused, not rewritten
        assert next(points.rglob(name)).read_text() == text
    resumed = json.loads((out / "result.json").read_text())
    assert _strip_times(resumed) == _strip_times(reference)


def test_the_paper_index_of_a_study_is_that_of_the_paper_s_evaluation():
    """passive_design.paper_index computes only the index of studies.designs.evaluate: the
    same plants and the same exact norms, so the same number to the last bit."""
    from studies.designs import PAPER_DESIGN, evaluate, lag_compensator
    cfg = quick_config(1)
    section = design_section(base_section(None), PAPER_DESIGN["flap_chord"], Conventions())
    expected = evaluate(section, lag_compensator(), PAPER_DESIGN["pinion_radius"], PAPER_MOUNTING,
                        speeds=cfg.speeds, exact=False).index
    assert passive_design.paper_index(cfg, Conventions()) == expected
