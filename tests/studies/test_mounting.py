"""The mounting study (studies.mounting): the quick run end to end, the TMD as the proof mass's
special case, the never-below-TMD construction, margin <= exact speeds, rounding, typed errors
(the damping-margin speed itself: test_damping_margin.py)."""

import dataclasses
import json

import jsonschema
import numpy as np
import pytest

from models import AnchorParameters, ControlledSection, Mounting, tmd_critical_speed
from studies import mounting
from studies.designs import design_section
from studies.exceptions import InvalidConfigError
from studies.mounting_tables import markdown_tables
from studies.records import RESULT_FILE, SCHEMA_FILE, MountingResult, read_result, schema_of
from synth import PassiveCompensator


@pytest.fixture(scope="module")
def output(tmp_path_factory):
    out = tmp_path_factory.mktemp("mounting")
    assert mounting.main(["--out", str(out), "--quick"]) == 0
    return out


@pytest.fixture(scope="module")
def result(output):
    return read_result(MountingResult, output / RESULT_FILE)


def test_cli_writes_a_result_that_its_schema_validates(output, result):
    schema = json.loads((output / SCHEMA_FILE).read_text())
    assert schema == schema_of(MountingResult)
    data = json.loads((output / RESULT_FILE).read_text())
    jsonschema.validators.validator_for(schema)(schema).validate(data)
    assert json.loads(result.model_dump_json()) == data      # exact: shortest float reprs
    meta = json.loads((output / "meta.json").read_text())
    assert meta["figures"] == ["mounting.png", "tmd_tuning.png"]
    assert (output / "table.md").read_text() == markdown_tables(result) + "\n"
    assert (output / "mounting.png").stat().st_size > 10_000
    assert {row.mounting for row in result.mountings} == {"ground", "anchor", "proof", "hinge"}
    # each row's conventions name its own mounting (they said "grounded" on a mass before)
    assert all(row.conventions.mounting == row.mounting for row in result.mountings)
    assert {(row.mass_ratio, row.flaps) for row in result.tmd} == {(0.02, "free"),
                                                                    (0.02, "locked")}
    assert result.damping_margin == 0.005


def test_every_design_is_certified(result):
    assert all(row.certified for row in result.mountings)


def test_margin_speed_is_never_above_the_exact_one(result):
    rows = list(result.mountings) + list(result.tmd)
    for row in rows:
        assert row.critical_speed is not None
        assert row.critical_speed_margin <= row.critical_speed
    for row in result.mountings:
        assert row.rounded.critical_speed_margin <= row.rounded.critical_speed


def test_the_proof_mass_flaps_are_never_below_the_tmd(result):
    """The TMD with free flaps is the proof-mass loop with Y = 0, the proof-mass rows' TMD
    start; the row is the best candidate, so it is not below that TMD."""
    free = {row.mass_ratio: row for row in result.tmd if row.flaps == "free"}
    proof = [row for row in result.mountings if row.mounting == "proof"]
    assert proof
    for row in proof:
        # the TMD start's damper moves the margin speed by O(1e-6 c_a): far below 1e-4 m/s
        assert row.critical_speed_margin >= free[row.mass_ratio].critical_speed_margin - 1e-4
        best = max(r.critical_speed_margin for r in result.tmd if r.mass_ratio == row.mass_ratio)
        assert row.tmd_benefit == pytest.approx(row.critical_speed_margin - best, abs=1e-12)


def test_tmd_row_is_the_proof_loop_with_a_vanishing_damper(result):
    """The TMD's exact critical speed (the crossing test on its own matrices) against the
    proof-mass loop closed by the TMD start, and against models.tmd_critical_speed's sweep."""
    row = next(r for r in result.tmd if r.flaps == "free")
    section = design_section(mounting.base_section(None), row.flap_chord, mounting.PHYSICAL)
    tuned = Mounting("proof", anchor=AnchorParameters(
        mass=row.mass_ratio * section.deck.mass, frequency=row.frequency,
        damping_ratio=row.damping_ratio))
    c = mounting.TMD_START_DAMPING * tuned.anchor.damping
    loop = mounting._loop_speeds(section, PassiveCompensator.symmetric((c,), (1.0,), 2), 1.0,
                                 tuned, result.damping_margin)
    # a damper of 1e-6 c_a perturbs A by ~1e-6 of the suspension's terms; the crossing moves
    # by that times its sensitivity, well below 1e-3 m/s
    assert loop.critical.speed == pytest.approx(row.critical_speed, abs=1e-3)
    swept = tmd_critical_speed(ControlledSection(section, mounting=tuned), flaps="free", lower=4.0)
    # the sweep bisects its bracket to models.first_unstable_speed's tolerance (< 1e-6 m/s)
    assert swept.speed == pytest.approx(row.critical_speed, abs=1e-4)


def test_rounded_designs_are_reported(result):
    for row in result.mountings:
        assert row.rounded.rounding in ("elements", "coefficients")
        # three significant digits move an element by < 0.5e-2 relative: the critical speed
        # moves by a few m/s at most on these loops (a loose bound that catches a mix-up)
        assert abs(row.rounded.critical_speed - row.critical_speed) < 5.0


def test_round_significant_reference_values():
    # exact decimal reference values, by hand
    assert mounting.round_significant(9157.3) == 9160.0
    assert mounting.round_significant(0.0012345) == 0.00123
    assert mounting.round_significant(-35412.0) == -35400.0
    assert mounting.round_significant(0.0) == 0.0


def test_rounding_a_network_of_three_digit_elements_changes_nothing():
    """Y = c1 + (k c2 / (c2 s + k))? A damper c1 in parallel with a spring k in series with
    a damper c2: its elements have three digits already, so rounding leaves Y as it is."""
    k, c1, c2 = 9160.0, 1230.0, 35400.0
    # Y = c1 + k c2 / (c2 s + k) = (c1 c2 s + c1 k + k c2) / (c2 s + k), monic in s
    num = (c1, (c1 * k + k * c2) / c2)
    den = (1.0, k / c2)
    comp = PassiveCompensator.symmetric(num, den, 2)
    rounded, how = mounting.rounded_compensator(comp)
    assert how == "elements"
    s = np.array([0.1j, 1j, 10j])
    for (n0, d0), (n1, d1) in zip(zip(comp.num, comp.den), zip(rounded.num, rounded.den)):
        # the realisation's self-check holds to 1e-8 (synth.networks.check); rounding to
        # three digits of values that have three digits returns them to ~1e-16 relative
        np.testing.assert_allclose(np.polyval(n1, s) / np.polyval(d1, s),
                                   np.polyval(n0, s) / np.polyval(d0, s), rtol=1e-7)


@pytest.mark.parametrize("field, value, match", [
    ("mass_ratios", (0.0,), r"Config\.mass_ratios: expected mass ratios > 0.*found 0\.0"),
    ("mass_ratios", (-0.01,), r"Config\.mass_ratios: expected mass ratios > 0.*-0\.01"),
    ("tmd_damping_ratios", (1.0,), r"Config\.tmd_damping_ratios: expected damping ratios "
                                   r"zeta_a in \[0, 1\), found 1\.0"),
    ("tmd_damping_ratios", (-0.1,), r"Config\.tmd_damping_ratios: .*found -0\.1"),
    ("tmd_frequency_ratios", (0.0,), r"Config\.tmd_frequency_ratios: expected frequency "
                                     r"ratios omega_a / omega_h > 0, found 0\.0"),
    ("damping_margin", 1.0, r"Config\.damping_margin: expected a damping ratio"),
    ("orders", (0,), r"Config\.orders: expected integers >= 1, found 0"),
    ("n_jobs", 0, r"Config\.n_jobs: expected integers >= 1 \(or -1: one per core\), found 0"),
    ("mountings", ("proof", "roof"), r"Config\.mountings: expected a non-empty tuple of "
                                     r"\('ground', 'hinge', 'anchor', 'proof'\), found "
                                     r"\('proof', 'roof'\)"),
])
def test_bad_configs_are_typed_errors(field, value, match):
    cfg = dataclasses.replace(mounting.quick_config(), **{field: value})
    with pytest.raises(InvalidConfigError, match=match):
        mounting.run(cfg)


def test_reduced_config_is_the_proof_mass_at_the_tmd_tuning_against_the_tmd():
    """The main job's reduced form: one proof-mass row (2 %, order 1) at the tuned free-flap
    TMD's own tuning (one candidate, no star), certified, not below that TMD, beside both TMD
    rows."""
    cfg = mounting.reduced_config()
    result = mounting.run(cfg)
    (row,) = result.mountings
    assert (row.mounting, row.mass_ratio, row.order) == ("proof", 0.02, 1)
    free = next(r for r in result.tmd if r.flaps == "free")
    assert {r.flaps for r in result.tmd} == {"free", "locked"}
    assert [(t.frequency, t.damping_ratio) for t in row.tunings] == [(free.frequency,
                                                                       free.damping_ratio)]
    assert row.certified
    # the TMD start is a candidate: its damper of 1e-6 c_a moves the margin speed far below
    # 1e-4 m/s
    assert row.critical_speed_margin >= free.critical_speed_margin - 1e-4


@pytest.mark.slow
def test_the_row_is_the_best_tuning_by_its_design_margin_speed_at_every_order():
    """With a star of two frequencies, the proof-mass row at each order is the tuning whose
    certified design at that order has the highest margin speed (or the TMD start, not below
    it): every order designs both tunings."""
    cfg = dataclasses.replace(mounting.quick_config(), mountings=("proof",), orders=(1, 2),
                              anchor_frequency_factors=(1.0, 1.25))
    result = mounting.run(cfg)
    rows = sorted(result.mountings, key=lambda r: r.order)
    assert [r.order for r in rows] == [1, 2]
    free = next(r for r in result.tmd if r.flaps == "free")
    for row in rows:
        assert [(t.frequency, t.damping_ratio) for t in row.tunings] == [
            (free.frequency, free.damping_ratio), (1.25 * free.frequency, free.damping_ratio)]
        margins = [t.critical_speed_margin for t in row.tunings if t.critical_speed_margin]
        assert margins and row.critical_speed_margin >= max(margins)


def _numbers(result):
    """A result's JSON without its wall time (the one entry that is not a result)."""
    data = json.loads(result.model_dump_json())
    data.pop("wall_time")
    return data


def test_a_serial_run_gives_the_parallel_rows_bitwise(result):
    """The CLI's quick run (--jobs 2, the default) against n_jobs = 1 on its ground and TMD
    units: each unit is computed alone, so its rows do not depend on the other mountings."""
    serial = mounting.run(dataclasses.replace(mounting.quick_config(), mountings=("ground",),
                                              n_jobs=1))
    parallel, alone = _numbers(result), _numbers(serial)
    # exact equality: the same arithmetic in another process, no tolerance
    assert alone["mountings"] == [r for r in parallel["mountings"] if r["mounting"] == "ground"]
    assert {k: v for k, v in alone.items() if k != "mountings"} == {
        k: v for k, v in parallel.items() if k != "mountings"}


@pytest.mark.slow
def test_the_whole_quick_run_is_the_same_with_one_process(result):
    serial = mounting.run(dataclasses.replace(mounting.quick_config(), n_jobs=1))
    assert _numbers(serial) == _numbers(result)        # exact: the same arithmetic


def test_a_rerun_into_the_same_directory_reuses_every_saved_unit(output, tmp_path,
                                                                  monkeypatch):
    """The quick run's saved units (DIR/points) copied to a fresh DIR: the rerun, with the
    synthesis and the TMD tuning made to fail, gives the same numbers from them alone."""
    import shutil

    def fail(*args, **kwargs):
        raise AssertionError("a saved unit was computed again")

    shutil.copytree(output / "points", tmp_path / "points")
    monkeypatch.setattr(mounting, "_synthesized", fail)
    monkeypatch.setattr(mounting, "tune", fail)
    # --jobs 1: a unit that were not saved would run in this process, where it fails
    assert mounting.main(["--out", str(tmp_path), "--quick", "--jobs", "1"]) == 0
    again = read_result(MountingResult, tmp_path / RESULT_FILE)
    first = read_result(MountingResult, output / RESULT_FILE)
    assert _numbers(again) == _numbers(first)          # exact: read back, not recomputed


def test_unit_keys_are_canonical_json_of_what_determines_the_unit():
    """The key of a design unit is the same for 1 and 1.0 and for any n_jobs or mountings
    (none of which the unit depends on), and differs where a field it depends on does."""
    cfg = mounting.quick_config()
    section = design_section(mounting.base_section(None), cfg.flap_chord, mounting.PHYSICAL)
    mount = mounting._tuned_mount("proof", section, 1000.0, 0.6, 0.1, 0.02)
    key = mounting._design_key(cfg, mount, 1, 68.0)
    data = json.loads(key)
    assert data["schema"] == mounting.STORE_SCHEMA
    assert (data["mounting"], data["mass_ratio"], data["order"], data["tuning"]) == (
        "proof", 0.02, 1.0, [0.6, 0.1])
    assert set(data["config"]) == set(mounting.DESIGN_FIELDS)
    same = dataclasses.replace(cfg, n_jobs=2, mountings=("proof",), max_iter=3,
                               resolution=int(cfg.resolution))
    assert mounting._design_key(same, mount, 1, 68.0) == key
    assert mounting._design_key(dataclasses.replace(cfg, resolution=2.0), mount, 1,
                                68.0) != key
    other = mounting._tuned_mount("proof", section, 1000.0, 0.6, 0.2, 0.02)
    assert mounting._design_key(cfg, other, 1, 68.0) != key


def test_bad_cli_arguments_are_one_line_errors(tmp_path, capsys):
    assert mounting.main(["--out", str(tmp_path), "--quick", "--mass-ratios", "-0.01"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Config.mass_ratios" in err and "-0.01" in err
    with pytest.raises(SystemExit) as stop:        # argparse's own one-line error
        mounting.main(["--out", str(tmp_path), "--quick", "--mass-ratios", "a,b"])
    assert stop.value.code == 2
    assert "expected a comma list" in capsys.readouterr().err


def test_mass_motion_is_reported_and_the_tmd_is_the_loop_with_a_vanishing_damper(result):
    """The free TMD's motion (no network in the buffeting model) against the proof-mass loop
    closed by the TMD start (a network of 1e-6 c_a), another path through the model."""
    from studies.mass_motion import mass_motion

    for row in [r for r in result.mountings if r.mounting == "proof"] + [
            r for r in result.tmd if r.flaps == "free"]:
        assert [m.speed for m in row.motion] == [30.0, 40.0, 50.0]
        assert all(m.stable and min(m.stroke) > 0 and min(m.force) > 0 for m in row.motion)
    assert all(r.motion == () for r in result.mountings if r.mounting != "proof")
    row = next(r for r in result.tmd if r.flaps == "free")
    section = design_section(mounting.base_section(None), row.flap_chord, mounting.PHYSICAL)
    tuned = Mounting("proof", anchor=AnchorParameters(
        mass=row.mass_ratio * section.deck.mass, frequency=row.frequency,
        damping_ratio=row.damping_ratio))
    c = mounting.TMD_START_DAMPING * tuned.anchor.damping
    loop = mass_motion(section, (((c,), (c,)), ((1.0,), (1.0,))), 1.0, tuned, (40.0,))[0]
    tmd = next(m for m in row.motion if m.speed == 40.0)
    # a damper of 1e-6 c_a changes the covariance by ~1e-6 relative (far from the flutter
    # speed, where the Lyapunov solution is well conditioned): 1e-4 is a wide bound
    np.testing.assert_allclose(loop["stroke"], tmd.stroke, rtol=1e-4)
    np.testing.assert_allclose(loop["force"], tmd.force, rtol=1e-4)


def test_the_main_job_reports_its_reduced_mounting_study(main_job_quick, main_job_quick_result):
    """The quick main job runs mounting.reduced_config into DIR/mounting and its report has
    the section, one row per TMD and per flap design, from the result alone."""
    out, _ = main_job_quick
    result = main_job_quick_result.mounting
    text = (out / "report.md").read_text()
    section = mounting.report_section(result)
    assert "\n".join(section) in text
    assert len([line for line in section if line.startswith("| TMD")]) == len(result.tmd)
    assert len([line for line in section if line.startswith("| flaps")]) == len(result.mountings)
    assert (out / "mounting" / "mounting.png").is_file()


def test_a_phase_1_answer_that_fails_its_certificate_is_a_failure_of_the_unit(monkeypatch):
    """Phase 1's own answer failing its positive-real certificate (a loss of precision) in
    the search for U_top: the unit steps its upper bound down, at most BACKOFFS times, and
    reports each failure instead of ending the study."""
    from synth import NotPositiveRealError

    uppers = []

    def failing(plant_of, points, *, upper, **options):
        uppers.append(upper)
        raise NotPositiveRealError("phase 1: its answer failed the positive-real certificate")

    monkeypatch.setattr(mounting, "max_stabilized_parameter", failing)
    cfg = mounting.quick_config()
    section = design_section(mounting.base_section(None), cfg.flap_chord, mounting.PHYSICAL)
    mount = mounting._tuned_mount("proof", section, 1000.0, 0.6, 0.1, 0.02)
    found, failures = mounting._synthesized(cfg, mount, 2, 60.0)
    assert found == []
    assert len(failures) == len(uppers) == mounting.BACKOFFS + 1
    assert all("NotPositiveRealError" in f and "proof order 2" in f for f in failures)
    # each retry lowers the bound by one resolution; a difference of two doubles near 60
    # is within a few ulps (~1e-14) of it
    np.testing.assert_allclose(np.diff(uppers), -cfg.resolution, rtol=0, atol=1e-12)
