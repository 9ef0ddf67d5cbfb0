"""studies.robustness: the quick run's result, the bracket's order, index versus order, the
Monte Carlo's reproducibility and resumption (the robust design's too), and the CLI's errors.
The robust design's own checks are tests/studies/test_robust_design.py."""

import dataclasses
import json
import math
import re

import numpy as np
import pytest

from studies import robustness
from studies.common import PointStore
from studies.designs import Conventions, base_section, design_section, plant_family
from studies.records import Quantiles, RobustnessResult, read_result
from models import ControlledSection, divergence_speed
from synth.certify.limits import rhp_poles, rhp_zeros
from synth.certify.norms import HINF_RTOL, sensitivity_norms
from models import PAPER_MOUNTING, Mounting

GROUND = Mounting("ground")


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("robustness")
    assert robustness.main(["--out", str(out), "--quick", "--seed", "3"]) == 0
    return out, json.loads((out / "result.json").read_text(), parse_constant=pytest.fail)


def test_json_round_trip_and_keys(quick):
    out, data = quick
    assert {"geometry", "lower_bound", "by_order", "margins", "monte_carlo"} <= set(data)
    assert data["geometry"] == {"pinion_radius": 1.0, "flap_chord": 1.518}
    assert set(data["lower_bound"][0]) >= {"wind_speed", "lower", "upper"}
    assert set(data["by_order"][0]) >= {"order", "pinion_radius_bound", "index"}
    assert set(data["margins"][0]) >= {"index", "guaranteed", "disk"}
    assert set(data["margins"][0]["guaranteed"]) == {"gain_margin", "lower_gain_margin",
                                                     "phase_margin"}
    assert set(data["margins"][0]["disk"]) >= {"alpha", "gain_interval", "frequency"}
    mc = data["monte_carlo"]
    assert mc["samples"] == 8 and mc["seed"] == 3
    names = [d["name"] for d in mc["designs"]]
    assert sorted(names) == sorted(["open loop", "paper", "headline order 1",
                                    "headline order 2", "robust", robustness.SPRING_NAME])
    for d in mc["designs"]:
        assert set(d["critical_speed_quantiles"]) == set(Quantiles.model_fields)
        assert set(d["index_quantiles"]) == set(Quantiles.model_fields)
        assert 0.0 <= d["stable_fraction"] <= 1.0
    result = read_result(RobustnessResult, out / "result.json")
    # exactly: each float is written as its shortest repr (the same double again)
    assert json.loads(result.model_dump_json()) == data
    assert all((out / f).exists() for f in ("bracket.png", "critical_speed_histogram.png",
                                             "index_histogram.png"))
    robust = data["robust_design"]
    assert {"index", "compensator", "pinion_radius", "flap_chord", "conventions", "certificate",
            "iterations", "converged", "training_samples", "plants",
            "headline_index"} <= set(robust)
    assert robust["training_samples"] == robustness.quick_config().robust_training_samples
    # exact: the record's property is index / headline index - 1, and the headline index
    # is the order sweep's first-order index itself (JSON keeps doubles exactly)
    assert robust["headline_index"] == data["by_order"][0]["index"]
    assert result.robust_design.nominal_cost == robust["index"] / robust["headline_index"] - 1
    assert "robust" in {d["name"] for d in data["design_norms"]}
    assert "robust" in {m["name"] for m in data["margins"]}
    keys = [json.loads(f.read_text())["key"] for f in (out / "samples").glob("*.json")]
    assert sum(k.startswith("robustness-sample:") for k in keys) == 8
    assert sum(k.startswith("robust-design:") for k in keys) == 1
    assert sum(k.startswith("spring-design:") for k in keys) == 1


def test_evaluation_samples_are_not_training_samples(quick):
    """The Monte Carlo's saved samples (the robust design's fresh evaluation) against the
    robust design's training stream of the same seed."""
    out, data = quick
    saved = [json.loads(f.read_text())["value"] for f in (out / "samples").glob("*.json")]
    evaluated = [v["parameters"] for v in saved if "parameters" in v]
    assert len(evaluated) == data["monte_carlo"]["samples"]
    assert evaluated == [robustness.sample_parameters(3, v["index"]) for v in saved
                         if "parameters" in v]
    training = [robustness.training_parameters(3, i)
                for i in range(data["robust_design"]["training_samples"])]
    assert all(p not in training for p in evaluated)


def test_rerun_reads_the_robust_design_back(quick, monkeypatch):
    """run on the quick run's store: the robust design and every sample come from there (no
    synthesis over more than the nominal plants, no sample evaluated), same answers."""
    out, data = quick
    calls = []
    synthesize = robustness.synthesize

    def counting(plants, **kwargs):
        calls.append(len(plants))
        return synthesize(plants, **kwargs)

    monkeypatch.setattr(robustness, "synthesize", counting)
    monkeypatch.setattr(robustness, "_upper_estimate", lambda plant: None)   # not under test
    monkeypatch.setattr(robustness, "_evaluate_sample", pytest.fail)
    result = robustness.run(robustness.quick_config(seed=3), store=PointStore(out / "samples"))
    assert calls and max(calls) == len(data["wind_speeds"])     # the order sweeps only
    assert json.loads(result.robust_design.model_dump_json()) == data["robust_design"]
    assert json.loads(result.monte_carlo.model_dump_json()) == data["monte_carlo"]


def test_no_robust_design_without_samples(monkeypatch):
    """samples = 0 (the main job's reduced form): no robust design is attempted."""
    monkeypatch.setattr(robustness, "robust_design", pytest.fail)
    monkeypatch.setattr(robustness, "_upper_estimate", lambda plant: None)
    result = robustness.run(dataclasses.replace(robustness.quick_config(samples=0), orders=(1,)))
    assert result.robust_design is None and result.monte_carlo is None
    assert RobustnessResult.model_validate_json(
        result.model_dump_json()).robust_design is None


def test_bracket_order_and_designs_above_lower(quick):
    _, data = quick
    section = design_section(base_section(None), 1.518, Conventions())
    speeds = [r["wind_speed"] for r in data["lower_bound"]]
    plants = plant_family(section, speeds, 1.0, PAPER_MOUNTING)
    for row, plant in zip(data["lower_bound"], plants):
        if row["upper"] is not None:
            # an achieved norm (hinf_norm's, to HINF_RTOL) is >= the infimum lower bounds
            assert row["lower"] <= row["upper"] * (1 + HINF_RTOL), row
        if not (rhp_poles(plant) and rhp_zeros(plant)):
            assert row["lower"] == 1.0
    # on this geometry the RHP zero appears from 59 m/s, above the flutter speed
    assert any(r["lower"] > 1.0 for r in data["lower_bound"])
    for design in data["design_norms"]:
        for norm, row in zip(design["per_speed_norm"], data["lower_bound"]):
            # a null norm is an unstable loop (inf): above every bound
            # (an achieved norm, to HINF_RTOL, as above)
            assert norm is None or norm * (1 + HINF_RTOL) >= row["lower"], (design["name"], row)


def test_index_non_increasing_with_order(quick):
    _, data = quick
    for radius in {r["pinion_radius_bound"] for r in data["by_order"]}:
        rows = sorted((r for r in data["by_order"] if r["pinion_radius_bound"] == radius),
                      key=lambda r: r["order"])
        assert [r["order"] for r in rows] == [1, 2]
        indices = [r["index"] for r in rows]
        # order 2 starts from order 1's design and its loop never increases gamma; the two
        # indices are hinf_norm values, each to HINF_RTOL
        assert all(b <= a * (1 + HINF_RTOL) for a, b in zip(indices, indices[1:])), indices
        assert all(r["gap_to_lower"] >= 0.0 for r in rows)


def test_margins_follow_from_index(quick):
    _, data = quick
    for m in data["margins"]:
        gamma = m["index"]
        # the same closed forms of one gamma: a few roundings, times |d ln GM / d ln gamma|
        # = 1 / (gamma - 1) (~2 here)
        assert m["guaranteed"]["gain_margin"] == pytest.approx(gamma / (gamma - 1), rel=1e-12)
        assert m["guaranteed"]["phase_margin"] == pytest.approx(2 * math.asin(1 / (2 * gamma)),
                                                                rel=1e-12)
        # 2 / (2 gamma + 1) <= alpha (synth.disk_margin, Notes), the worst over plants
        # alpha and gamma each to HINF_RTOL (tests/synth/certify/test_margins.py)
        assert m["disk"]["alpha"] >= 2 / (2 * gamma + 1) * (1 - HINF_RTOL)


def test_samples_reproducible_from_seed():
    a = [robustness.sample_parameters(7, i) for i in range(3)]
    assert a == [robustness.sample_parameters(7, i) for i in range(3)]
    assert a != [robustness.sample_parameters(8, i) for i in range(3)]
    f = a[0]["factors"]
    # the sampling's ranges (bounds of the draws), not tolerances
    assert all(abs(v - 1) <= 0.10 for v in f.values())
    assert all(0.0 <= v <= 0.01 for v in a[0]["damping"].values())


def test_resumed_run_gives_same_summary(tmp_path, quick):
    _, data = quick
    from synth import PassiveCompensator
    comp = PassiveCompensator.from_json_dict(data["by_order"][0]["compensator"])
    cfg = robustness.Config(samples=3, seed=5, jobs=1)
    designs = [("headline order 1", comp, 1.0, 1.518, Conventions()),
               ("open loop", None, 1.0, 1.518, Conventions())]
    store = PointStore(tmp_path / "samples")
    first = robustness.monte_carlo(cfg, designs, store=store)
    saved = sorted((tmp_path / "samples").glob("*.json"))
    assert len(saved) == 3
    saved[1].unlink()
    kept = {p: p.stat().st_mtime_ns for p in saved if p.exists()}
    second = robustness.monte_carlo(cfg, designs, store=store)
    assert second == first
    assert all(p.stat().st_mtime_ns == t for p, t in kept.items())  # not redone
    assert len(list((tmp_path / "samples").glob("*.json"))) == 3


@pytest.mark.parametrize("args, match", [
    (["--samples", "0"], r"--samples.*>= 1"),
    (["--samples", "many"], r"--samples"),
    (["--seed", "-1"], r"--seed.*>= 0"),
    (["--seed", "x"], r"--seed"),
])
def test_cli_errors(tmp_path, capsys, args, match):
    with pytest.raises(SystemExit) as exit_info:
        robustness.main(["--out", str(tmp_path / "o"), "--quick", *args])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and re.search(match, err[0]), err


def test_bad_deck_is_one_line(tmp_path, capsys):
    deck = tmp_path / "deck.toml"
    deck.write_text("[deck]\nthickness = 1.0\n")
    assert robustness.main(["--out", str(tmp_path / "o"), "--quick", "--deck", str(deck)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and re.search(r"unknown key 'thickness'", err[0]), err


def test_the_spring_design_moves_the_stable_fraction(quick):
    """The physically consistent model's design with springs to ground (pitch share <= 0.1)
    is certified, its springs sit within the share, and on the same samples it is stable
    at every U_i more often than the designs without springs, whose critical speed is the
    sample's free-flap divergence; its index speeds stop at the divergence its springs
    allow, computed here again for one sample."""
    out, data = quick
    result = read_result(RobustnessResult, out / "result.json")
    entry = result.spring_design
    assert entry.certificate.passed and entry.springs is not None
    assert entry.conventions == Conventions("physical", "ground")
    # springs kept <= their bound exactly, the share computed back from them: a few
    # roundings, which 1e-6 spares (as in tests/studies/test_frontier.py)
    assert entry.springs.support_shares.pitch <= 0.1 * (1 + 1e-6)
    by_name = {d.name: d for d in result.monte_carlo.designs}
    springs, plain = by_name[robustness.SPRING_NAME], by_name["headline order 1"]
    assert springs.conventions == entry.conventions and plain.conventions == Conventions()
    assert springs.stable_fraction > plain.stable_fraction
    assert np.median(springs.critical_speeds) > np.median(plain.critical_speeds)
    # sample 0's divergence with the design's springs bounds the speeds of its index
    sampled = robustness._sampled_base(
        base_section(None), robustness.sample_parameters(data["monte_carlo"]["seed"], 0))
    section = design_section(sampled, entry.flap_chord, entry.conventions)
    limit = divergence_speed(ControlledSection(section, pinion_radius=entry.pinion_radius,
                                                mounting=GROUND),
                              rack_stiffness=entry.compensator.springs)
    below = [u for u in result.wind_speeds if u < limit]
    plants = plant_family(section, below, entry.pinion_radius, GROUND)
    norms, _ = sensitivity_norms(plants, entry.compensator, method="exact")
    assert springs.indices[0] == pytest.approx(float(np.max(norms)), rel=1e-9)
