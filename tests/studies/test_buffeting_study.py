"""Tests of studies/buffeting.py: the result's keys and nulls, the deck without flaps, errors,
and the confidence intervals of the simulation's sample RMS."""
import dataclasses
import json

import numpy as np
import pytest

from studies import buffeting
from studies.designs import base_section
from studies.records import RMS_FIELDS, BuffetingResult, read_result
from models import ControlledSection


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("buffeting")
    code = buffeting.main(["--out", str(out), "--speeds", "30,55"])
    assert code == 0
    return out, json.loads((out / "result.json").read_text())


def test_result_keys_and_nulls_above_each_critical_speed(quick_run):
    out, data = quick_run
    assert {"wind_speeds", "designs", "turbulence"} <= set(data)
    assert data["wind_speeds"] == [30.0, 55.0]
    names = [d["name"] for d in data["designs"]]
    assert names == ["open loop (flaps free)", "paper's lag design"]
    open_loop, paper = data["designs"]
    assert set(open_loop["rms"]) == set(RMS_FIELDS)
    assert open_loop["critical_speed"] < 55.0 < paper["critical_speed"]
    assert open_loop["rms"]["heave"][1] is None and paper["rms"]["heave"][1] is not None
    assert len(paper["rms"]["stroke"][0]) == 2 and paper["rms"]["power"][0][0] > 0
    assert data["turbulence"]["intensity"] == 0.05  # exact: the config's value, through JSON
    # the study's documented agreement of the rational and exact RMS (RATIONAL_RTOL), a
    # model difference, not rounding
    assert all(d <= buffeting.RATIONAL_RTOL for d in paper["rational_deviation"])
    result = read_result(BuffetingResult, out / "result.json")
    assert buffeting.check_agreement(result) == []
    assert result.comparison and result.comparison[0].heave_ratio < 1.0
    lines = buffeting.report_section(result)
    assert lines[0] == "## Buffeting" and any("paper's lag design" in l for l in lines)
    for name in ("rms.png", "spectra.png", "simulation.png", "meta.json", "schema.json"):
        assert (out / name).exists()


def test_deck_without_flaps_has_the_open_loop_only(tmp_path):
    deck = tmp_path / "bare.toml"
    deck.write_text("[flaps]\nleading_edge_chord = 0.0\ntrailing_edge_chord = 0.0\n")
    code = buffeting.main(["--out", str(tmp_path / "out"), "--deck", str(deck),
                           "--speeds", "20"])
    assert code == 0
    data = json.loads((tmp_path / "out" / "result.json").read_text())
    assert [d["name"] for d in data["designs"]] == ["open loop (flaps free)"]
    rms = data["designs"][0]["rms"]
    assert rms["le_flap"] == [None] and rms["stroke"] == [[]]


@pytest.mark.parametrize("argv, match", [
    (["--intensity", "-0.1"], "intensity"),
    (["--length-scale", "0"], "length_scale"),
    (["--speeds", "80"], "speeds"),
])
def test_bad_inputs_are_one_line_errors(tmp_path, capsys, argv, match):
    assert buffeting.main(["--out", str(tmp_path)] + argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:") and match in err[0]


# --- The simulation's sample RMS and their intervals (issue 18 item 5) ----------------------

def test_correlation_time_of_an_ornstein_uhlenbeck_process():
    """x' = -a x + n: R(tau) = sigma^2 e^{-a |tau|} with sigma^2 = q / (2 a), so
    int R^2 dtau = sigma^4 / a and T_c = 1 / a exactly."""
    a, q = 0.37, 2.0
    variance, correlation = buffeting.stationary_statistics(
        np.array([[-a]]), np.array([[1.0]]), q, np.array([1.0]))
    # scalar Lyapunov solves: a few rounding errors of order eps each
    assert variance == pytest.approx(q / (2 * a), rel=1e-13)
    assert correlation == pytest.approx(1 / a, rel=1e-13)


def test_correlation_time_of_a_damped_oscillator():
    """x'' + 2 zeta w x' + w^2 x = n: R(tau) = sigma^2 e^{-alpha |tau|} (cos beta tau +
    (alpha / beta) sin beta |tau|) with alpha = zeta w, beta = w sqrt(1 - zeta^2),
    sigma^2 = q / (4 zeta w^3); integrating its square term by term (k = alpha / beta):
    int_0^inf R^2 / sigma^4 = (1 + k^2) / (4 alpha) + (1 - k^2) alpha / (4 w^2)
    + alpha / (2 w^2), and T_c is twice that."""
    zeta, w, q = 0.05, 0.8, 3.0
    A = np.array([[0.0, 1.0], [-w ** 2, -2 * zeta * w]])
    variance, correlation = buffeting.stationary_statistics(
        A, np.array([[0.0], [1.0]]), q, np.array([1.0, 0.0]))
    alpha, beta = zeta * w, w * np.sqrt(1 - zeta ** 2)
    k = alpha / beta
    expected = 2 * ((1 + k ** 2) / (4 * alpha) + (1 - k ** 2) * alpha / (4 * w ** 2)
                    + alpha / (2 * w ** 2))
    # backward-stable 2x2 Lyapunov solves (Bartels-Stewart) with condition ~ 1/zeta = 20:
    # relative errors ~ 1e2 eps, far below 1e-10
    assert variance == pytest.approx(q / (4 * zeta * w ** 3), rel=1e-10)
    assert correlation == pytest.approx(expected, rel=1e-10)


def test_the_spread_of_simulated_mean_squares_is_the_predicted_one():
    """Mean squares of the open loop's heave at 45 m/s over 100 pieces of 150 s of one
    record (T / T_c = 31): their mean is sigma^2 and their standard deviation
    sigma^2 sqrt(2 T_c / T) (`stationary_statistics`), within what 100 pieces can tell.
    Adjacent pieces' mean squares correlate only through R near their common end, of order
    T_c / T = 3%; the record is sampled every 0.1 s (its steps are exact for any step), far
    below the 15 s heave period that shapes R, so each piece's sum is its time average."""
    from models.buffeting import buffeting_state_space, simulate_buffeting

    cfg, section = buffeting.reduced_config(), base_section(None)
    A, B, outputs, intensity = buffeting_state_space(ControlledSection(section), 45.0,
                                                     cfg.turbulence())
    variance, correlation = buffeting.stationary_statistics(A, B, intensity,
                                                            outputs["coordinates"][0])
    piece, pieces, step = 150.0, 100, 0.1
    heave = simulate_buffeting(ControlledSection(section), 45.0, cfg.turbulence(),
                               duration=piece * pieces,
                               time_step=step, seed=cfg.seed)["coordinates"][1:, 0]
    squares = np.mean(heave.reshape(pieces, -1) ** 2, axis=1)
    spread = variance * np.sqrt(2 * correlation / piece)
    # 100 pieces: their mean has standard error spread / 10, so 4 of those; their standard
    # deviation has relative standard error ~ 1 / sqrt(2 (n - 1)) = 0.071 (nearly Gaussian
    # mean squares), so 0.25 is 3.5 of those (and excludes a spread off by sqrt(2))
    assert abs(squares.mean() - variance) < 4 * spread / np.sqrt(pieces)
    assert squares.std(ddof=1) / spread == pytest.approx(1.0, abs=0.25)


@pytest.fixture(scope="module")
def reduced_run():
    """The main job's buffeting study (its record length) at one speed, open loop and the
    paper's design."""
    return buffeting.run(dataclasses.replace(buffeting.reduced_config(), speeds=(40.0,)))


def test_the_main_jobs_record_ranks_the_paper_design_below_the_open_loop(reduced_run):
    """The Lyapunov heave RMS at 45 m/s: 1.31 m open loop, 1.08 m with the paper's design.
    The main job's 120 s record had them the wrong way round (1.09 m against 1.21 m); its
    record is now long enough for the heave intervals to lie apart, in the right order,
    and each interval holds its Lyapunov value."""
    sim = reduced_run.simulation
    assert sim.duration == buffeting.REDUCED_DURATION and sim.confidence == 0.95
    assert [d.name for d in sim.designs] == ["open loop (flaps free)", "paper's lag design"]
    open_loop, paper = sim.designs
    assert open_loop.lyapunov_rms.heave > paper.lyapunov_rms.heave
    assert paper.sample_rms_interval.heave[1] < open_loop.sample_rms_interval.heave[0]
    for history in (open_loop, paper):
        lo, hi = history.sample_rms_interval.heave
        assert lo < history.sample_rms.heave < hi
        assert lo < history.lyapunov_rms.heave < hi
    text = buffeting.report_section(reduced_run)[-2]
    assert "sample RMS with their 95% intervals" in text
    assert "The record ranks these below the open loop (flaps free) in heave" in text
    lo, hi = paper.sample_rms_interval.heave
    assert f"heave {paper.sample_rms.heave:.3g} m ({lo:.3g}-{hi:.3g}; Lyapunov" in text


def test_a_short_record_says_it_does_not_rank(reduced_run):
    """The same intervals for the quick study's 120 s: wider by sqrt(3600 / 120), they
    overlap, and the report says the record does not rank the designs."""
    short = buffeting.run(dataclasses.replace(buffeting.reduced_config(), speeds=(40.0,),
                                              duration=120.0))
    sim, long = short.simulation, reduced_run.simulation
    for history, same in zip(sim.designs, long.designs, strict=True):
        assert history.name == same.name
        lo, hi = history.sample_rms_interval.heave
        long_lo, long_hi = same.sample_rms_interval.heave
        # the same half-width formula with T 30 times shorter; a few roundings apart
        assert (hi - lo) / (long_hi - long_lo) == pytest.approx(np.sqrt(30.0), rel=1e-9)
    assert "(not ranked by this record): paper's lag design." in buffeting.report_section(
        short)[-2]
