"""The baseline study: the paper's design on our model."""

import json

import numpy as np
import pytest

from models import BridgeSection, ControlledSection, divergence_speed, linearize
from studies import baseline
from studies.designs import PAPER_DESIGN, first_order_network
from studies.records import BaselineResult
from synth.certify.norms import HINF_RTOL
from models import PAPER_MOUNTING


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    out = tmp_path_factory.mktemp("baseline")
    assert baseline.main(["--out", str(out), "--quick"]) == 0
    assert (out / "closed_loop_root_locus.png").exists() and (out / "sensitivity.png").exists()
    assert json.loads((out / "meta.json").read_text())["config"]["k"] == PAPER_DESIGN["k"]
    return json.loads((out / "result.json").read_text())


def test_index_is_within_two_percent_of_the_paper(result):
    """Paper Section 4: index 1.4937 (5 digits; our model is 1% off, the issue asks for 2%).
    Each per-speed norm is checked here by a dense frequency sweep of
    sigma_max((I + P K)^-1), P from models.linearize and K from the paper's k, z0, p0
    (a lower bound, within the sweep's resolution of the exact norm)."""
    evaluation = result["evaluation"]
    assert abs(evaluation["index"] / 1.4937 - 1.0) < 0.02  # a model difference (docstring)
    assert BaselineResult.model_validate_json(json.dumps(result)).evaluation.stable is True
    per_speed = evaluation["per_speed_norm"]
    assert [row["wind_speed"] for row in per_speed] == list(np.arange(4.0, 70.0, 5.0))
    section = BridgeSection().with_flaps(leading_edge_chord=PAPER_DESIGN["flap_chord"],
                                         trailing_edge_chord=PAPER_DESIGN["flap_chord"])
    k, z0, p0 = PAPER_DESIGN["k"], PAPER_DESIGN["z0"], PAPER_DESIGN["p0"]
    for row in per_speed:
        plant = linearize(ControlledSection(section, pinion_radius=PAPER_DESIGN["pinion_radius"]),
                          row["wind_speed"])
        omega = np.concatenate([np.logspace(-3, 3, 3000),
                                row["peak_frequency"] * (1 + np.linspace(-1e-3, 1e-3, 201))])
        A, B, C, D = (np.asarray(X) for X in (plant.A, plant.B, plant.C, plant.D))
        swept = 0.0
        for w in omega:
            P = C @ np.linalg.solve(1j * w * np.eye(A.shape[0]) - A, B) + D
            Y = k * (1j * w + z0) / (1j * w + p0)
            swept = max(swept, 1.0 / np.linalg.svd(np.eye(2) + P * Y, compute_uv=False)[-1])
        # a sweep is below the norm, which hinf_norm gives to HINF_RTOL; around ab13dd's
        # peak frequency it is spaced 1e-5 relative, so it misses the peak by
        # ~(5e-6)^2 c / 2 (c the peak's curvature in log w), below 1e-6 for c < 8e4
        assert swept <= row["norm"] * (1 + HINF_RTOL)
        assert swept >= row["norm"] * (1 - 1e-6)


def test_closed_loop_critical_speed_is_about_70(result):
    """Paper Fig. 8: "approximately 70 m/s", read off a plot (hence +-2 m/s); and on our
    model exactly the static divergence of the deck with free flaps, since the lag's
    finite Y(0) exerts no static force (to the 1e-3 m/s of the critical-speed bisection)."""
    critical = result["evaluation"]["critical"]
    assert abs(critical["speed"] - 70.0) < 2.0  # the paper's plot (docstring)
    assert critical["frequency"] == 0.0 and critical["kind"] == "divergence"
    # the bisection stops at SPEED_RTOL (1e-9, 7e-8 m/s) and the crossing eigenvalue's
    # rounding moves it by ~1e-8 relative (tests/models/test_analysis.py): far inside 1e-3
    assert critical["speed"] == pytest.approx(divergence_speed(ControlledSection(BridgeSection())),
                                              abs=1e-3)
    assert result["conventions"] == {"inertia": "paper", "mounting": "paper"}


def test_network_is_fig_7():
    network = first_order_network(2.0, 3.0, 0.5)
    # Y = D1 + K1 D2 / (D2 s + K1) must equal k (s + z0)/(s + p0) at any s.
    for s in (0.3j, 1.0 + 2.0j, 10.0):
        y_network = network.D1 + network.K1 * network.D2 / (network.D2 * s + network.K1)
        # element values in a few roundings, the admittance in a few complex operations
        # whose terms cancel by at most (|D1| + |...|) / |Y| < 1.2 at these s: ~1e-15
        assert y_network == pytest.approx(2.0 * (s + 3.0) / (s + 0.5), rel=1e-14)


def test_result_network_realises_the_paper_lag(result):
    """The written element values, put into the network's admittance here,
    D1 + K1 D2 / (D2 s + K1), give the paper's Y = k (s + z0)/(s + p0) (eq. (12))."""
    k, z0, p0 = PAPER_DESIGN["k"], PAPER_DESIGN["z0"], PAPER_DESIGN["p0"]
    n = result["fig7_elements"]
    for s in (0.05j, 0.3j, 1.0 + 2.0j, 10.0):
        y_network = n["D1"] + n["K1"] * n["D2"] / (n["D2"] * s + n["K1"])
        # as in test_network_is_fig_7 (cancellation < 1.2), after a JSON round trip (exact)
        assert y_network == pytest.approx(k * (s + z0) / (s + p0), rel=1e-12)


def test_figures_redraw_from_the_reloaded_result(result, tmp_path):
    paths = baseline.plot(BaselineResult.model_validate_json(json.dumps(result)), tmp_path)
    assert sorted(str(p.relative_to(tmp_path)) for p in paths) == [
        "closed_loop_root_locus.png", "networks/baseline.png", "sensitivity.png"]
    assert all(p.stat().st_size > 10_000 for p in paths)


def test_a_loop_unstable_at_the_lowest_speed_is_not_reported_stable():
    import math

    from models import BridgeSection
    from studies.designs import closed_loop_critical_speed, evaluate
    from synth.compensator import PassiveCompensator

    active = PassiveCompensator.symmetric((-2.0e4,), (1.0,), 2)  # a "negative damper"
    point = closed_loop_critical_speed(BridgeSection(), active, 0.4868, PAPER_MOUNTING)
    assert point.speed == 4.0 and math.isnan(point.frequency)
    evaluation = evaluate(BridgeSection(), active, 0.4868, PAPER_MOUNTING, speeds=(4.0, 9.0))
    assert evaluation.stable is False and math.isinf(evaluation.index)
    assert evaluation.exact_theodorsen.stable is False
    assert math.isinf(evaluation.exact_theodorsen.index)


def test_fig_7_rejects_a_lead():
    with pytest.raises(ValueError, match=r"z0 > p0 > 0"):
        first_order_network(1.0, 0.5, 2.0)


def test_frequency_domain_peak_equals_the_state_space_norm_with_the_quartic():
    """The exact-C index path, run with the quartic, must reproduce the slycot norms."""
    from models import BridgeSection, closed_loop_sensitivity_peak
    from studies.designs import lag_compensator, network_admittance, plant_family
    from synth.certify.norms import sensitivity_norms

    section, comp = BridgeSection(), lag_compensator()
    speeds = (9.0, 44.0, 64.0)
    norms, peaks = sensitivity_norms(plant_family(section, speeds, 0.4868, PAPER_MOUNTING), comp)
    for speed, norm, peak in zip(speeds, norms, peaks):
        value, frequency = closed_loop_sensitivity_peak(
            ControlledSection(section, pinion_radius=0.4868,
                              mounting=PAPER_MOUNTING), network_admittance(comp), speed,
            approximation="quartic")
        # the polished grid peak (xatol 1e-10 w: ~1e-20 in value) of P by the
        # frequency-domain construction (Skeel's bound < 1e-11, tests/models/test_plant.py)
        # against ab13dd's HINF_RTOL; a peak frequency is known only to the level set of
        # its value: sqrt(2e-10 / c) from ab13dd, Brent's sqrt(eps) from the polish, below
        # 1e-3 for curvatures c = -d^2 ln sigma / d (ln w)^2 > 1e-3
        assert value == pytest.approx(norm, rel=1e-7)
        assert frequency == pytest.approx(peak, rel=1e-3)


def test_exact_closed_loop_flutter_with_a_vanishing_network_is_open_loop_flutter():
    """Y -> 0 leaves the free-flap deck, whose exact-C flutter point models already knows."""
    from models import (BridgeSection, closed_loop_critical_speed_exact, flutter_point,
                        flutter_point_exact)
    from studies.designs import closed_loop_critical_speed, network_admittance
    from synth.compensator import PassiveCompensator

    section = BridgeSection()
    tiny = PassiveCompensator.symmetric((1e-9,), (1.0,), 2)
    quartic = closed_loop_critical_speed(section, tiny, 0.4868, PAPER_MOUNTING)
    # 1e-9 N s/m moves the loop by ~1e-14 relative; both bisect to SPEED_RTOL (1e-9) and
    # the eigenvalue's rounding adds ~1e-9 (tests/models/test_analysis.py)
    assert quartic.speed == pytest.approx(flutter_point(section).speed, rel=1e-7)
    exact = closed_loop_critical_speed_exact(
        ControlledSection(section, pinion_radius=0.4868,
                          mounting=PAPER_MOUNTING), network_admittance(tiny),
        start_speed=quartic.speed, start_frequency=quartic.frequency)
    reference = flutter_point_exact(section)
    # both iterations stop at relative steps of 1e-12; the damper changes the scaled
    # determinant by ~1e-20
    assert exact.speed == pytest.approx(reference.speed, rel=1e-8)
    assert exact.frequency == pytest.approx(reference.frequency, rel=1e-8)
