"""The frontier study: the quick run end to end, its search, and checks of its answers
made without the search that found them."""

import dataclasses
import json
import re

import numpy as np
import pytest

from models import ControlledSection, closed_loop_poles
from studies import frontier
from studies.designs import base_section, design_section, network_admittance
from studies.exceptions import InvalidResultError
from studies.records import FrontierResult, read_result
from synth.certify.positive_real import certify_compensator
from models import Mounting

GROUND = Mounting("ground")


def _strict(text):
    """json.loads that rejects NaN/Infinity tokens (strict JSON)."""
    def reject(token):
        raise ValueError(f"non-strict JSON token {token}")
    return json.loads(text, parse_constant=reject)


@pytest.fixture(scope="module")
def output(tmp_path_factory):
    out = tmp_path_factory.mktemp("frontier")
    assert frontier.main(["--out", str(out), "--quick"]) == 0
    return out


@pytest.fixture(scope="module")
def data(output):
    return _strict((output / "result.json").read_text())


@pytest.fixture(scope="module")
def result(output):
    return read_result(FrontierResult, output / "result.json")


def _rows(result):
    return (result.no_springs,) + result.by_share


def test_cli_writes_result_figure_and_meta(output, data):
    assert (output / "frontier.png").stat().st_size > 10_000
    meta = json.loads((output / "meta.json").read_text())
    assert meta["figures"] == ["frontier.png"]
    # exact: the config's values, through JSON
    assert meta["config"]["shares"] == [0.05, 0.1] and meta["config"]["resolution"] == 1.0
    assert data["conventions"] == {"inertia": "physical", "mounting": "ground"}
    assert data["flap_chord"] == 1.5579 and data["pinion_radius"] == 1.0


def test_json_round_trips(data, result):
    """Exactly: each float is written as its shortest repr, which reads back to the same
    double on any IEEE-754 machine."""
    again = _strict(result.model_dump_json())
    assert again == data
    assert FrontierResult.model_validate_json(json.dumps(again)) == result


def test_a_mismatched_result_names_the_field(data, tmp_path):
    broken = json.loads(json.dumps(data))
    broken["by_share"][1]["critical"]["kind"] = "wobble"
    path = tmp_path / "result.json"
    path.write_text(json.dumps(broken))
    with pytest.raises(InvalidResultError, match=r"by_share\.1\.critical\.kind: Input should be"):
        read_result(FrontierResult, path)
    broken["by_share"][1]["critical"]["kind"] = data["by_share"][1]["critical"]["kind"]
    del broken["no_springs"]["search"]["trials"]
    path.write_text(json.dumps(broken))
    with pytest.raises(InvalidResultError, match=r"no_springs\.search\.trials: Field required"):
        read_result(FrontierResult, path)


def test_springs_raise_the_frontier_and_the_network_adds_to_the_support(result):
    """A spring bound only enlarges the set of admissible networks, so U_top cannot fall;
    the support alone (springs, no dampers) is stable no further than the network with
    the same springs (the network may always add nothing but damping)."""
    by_share = {row.share: row for row in result.by_share}
    # exact: speeds of the bisections' common grid
    assert by_share[0.1].top_speed >= result.no_springs.top_speed
    assert by_share[0.1].top_speed >= by_share[0.05].top_speed
    for row in _rows(result):
        assert row.support_only.speed <= row.top_speed
        assert row.support_only.kind == "flutter"


def test_no_network_with_finite_y0_passes_static_divergence(result):
    """README: the deck with free flaps and physical inertia diverges at 68.31 m/s (4
    digits); without springs the frontier stays below that, and with springs below the
    divergence of the deck with the design's springs (models.divergence_speed)."""
    assert result.divergence_speed == pytest.approx(68.31, abs=0.005)  # 4 digits: half a unit
    assert result.no_springs.top_speed < result.divergence_speed
    for row in _rows(result):
        assert row.top_speed < row.divergence_speed
        assert row.critical.kind == "divergence"
        # bisected to SPEED_RTOL (1e-9, 7e-8 m/s), moved ~1e-8 relative by the crossing
        # eigenvalue's rounding (tests/models/test_analysis.py): far inside 1e-3 m/s
        assert row.critical.speed == pytest.approx(row.divergence_speed, abs=1e-3)


def test_frontier_designs_are_passive_and_stable_by_an_independent_check(result):
    """Each frontier design re-certified from its JSON coefficients (certify_compensator)
    and its closed loops checked with models.closed_loop_poles (the model's own
    interconnection, not synth's) at every design speed of its U_top, and just past the
    reported critical speed: a real eigenvalue in the right half-plane."""
    section = design_section(base_section(None), result.flap_chord, frontier.PHYSICAL)
    search = result.search
    for row in _rows(result):
        assert all(c.passed for c in certify_compensator(row.compensator))
        network = network_admittance(row.compensator)
        speeds = frontier.top_design_speeds(row.top_speed, search.speed_start,
                                            search.speed_spacing)

        def poles(u):
            return closed_loop_poles(ControlledSection(section, pinion_radius=result.pinion_radius,
                                                       mounting=GROUND), network, u)
        assert all(poles(u).real.max() < 0 for u in speeds)
        above = poles(row.critical.speed + 0.01)
        crossing = above[np.argmax(above.real)]
        assert crossing.real > 0 and crossing.imag == 0.0
        if row.springs_allowed:
            # the synthesis keeps K <= max_spring exactly (SPRING_BOUND_RTOL below it in its
            # steps), and the share is a monotone function of K computed back from it: a few
            # roundings; 1e-6 only spares those
            assert max(row.spring_stiffness) <= row.max_spring_stiffness * (1 + 1e-6)
            assert row.support_shares.pitch <= row.share * (1 + 1e-6)


def test_every_row_says_what_limits_it_and_reaches_the_statics(result):
    """On the default deck phase 1 stabilises every row up to just below the static
    divergence its springs allow (the proof that nothing passes it): each row is limited by
    the statics, within one resolution below the bound, and its trials bracket it."""
    cfg = frontier.quick_config()
    for row in _rows(result) + (result.paper_coupling.no_springs,):
        search = row.search
        assert search.limited_by == "static_divergence" and "static divergence" in search.limit
        assert search.upper < row.divergence_speed == search.static_divergence
        assert row.divergence_speed - cfg.resolution <= row.top_speed <= search.upper
        successes = [t.top_speed for t in search.trials if t.stabilizes]
        failures = [t.top_speed for t in search.trials if not t.stabilizes]
        assert max(successes) == row.top_speed
        assert not failures or min(failures) > row.top_speed
        assert search.design_method in ("convex_concave", "phase1")
        assert (search.design_method == "phase1") == bool(search.loop_error)


def test_paper_coupling_springs_only_lower_divergence(result):
    """With the torque-only coupling a spring pulls the flaps, not the deck: divergence
    falls below the free-flap 69.012 m/s of the README (5 digits) with every spring, and
    the frontier without springs stays below it."""
    paper = result.paper_coupling
    assert paper.divergence_speed == pytest.approx(69.012, abs=5e-4)  # 5 digits: half a unit
    assert [r.spring_stiffness for r in paper.divergence_with_rack_spring] == [
        row.max_spring_stiffness for row in result.by_share]
    assert all(r.divergence_speed < paper.divergence_speed
               for r in paper.divergence_with_rack_spring)
    assert paper.no_springs.top_speed < paper.divergence_speed
    assert paper.no_springs.max_spring_stiffness is None
    assert paper.no_springs.spring_stiffness == (0.0, 0.0)


def test_each_row_records_the_speed_margin_it_makes_possible(data, result):
    """speed_margin = U_top / max U_i - 1, max U_i = 69 m/s (the paper's U_i, Section 4);
    without springs it stays below the margin the free-flap divergence at the widest chord
    allows (passive_design.largest_divergence), with springs it is larger."""
    from studies.designs import PAPER_SPEEDS, Conventions
    from studies.passive_design import largest_divergence, quick_config

    top = max(PAPER_SPEEDS)
    rows = _rows(result) + (result.paper_coupling.no_springs,)
    for row in rows:
        assert row.top_speed is not None
        # the same formula (JSON keeps doubles exactly): a rounding at most
        assert row.speed_margin == pytest.approx(row.top_speed / top - 1, rel=1e-12, abs=1e-15)
    limit, _ = largest_divergence(quick_config(1), Conventions())
    assert result.no_springs.speed_margin < limit / top - 1
    assert max(r.speed_margin for r in result.by_share) > result.no_springs.speed_margin
    assert data["no_springs"]["speed_margin"] == result.no_springs.speed_margin


def test_figure_redraws_from_the_reloaded_result(result, tmp_path):
    (path,) = frontier.plot(result, tmp_path)
    assert path.name == "frontier.png" and path.stat().st_size > 10_000


def test_top_design_speeds():
    """U_top = 69 m/s gives the paper's 4, 9, ..., 69 m/s (Section 4)."""
    assert frontier.top_design_speeds(69.0) == tuple(float(u) for u in range(4, 70, 5))
    assert frontier.top_design_speeds(70.5, 4.0, 10.0) == (4.0, 14.0, 24.0, 34.0, 44.0, 54.0,
                                                           64.0, 70.5)
    assert frontier.top_design_speeds(3.0) == (3.0,)


@pytest.mark.parametrize("fields, match", [
    ({"window": 0.0}, r"Config\.window: expected a positive"),
    ({"shape_starts": 0, "random_starts": 0}, r"Config\.shape_starts, random_starts"),
    ({"pinion_radius": -1.0}, r"Config\.pinion_radius: expected a positive"),
    ({"shares": (0.1, -0.1)}, r"Config\.shares"),
    ({"order": 0}, r"Config\.order"),
])
def test_bad_config_is_named(fields, match):
    with pytest.raises(ValueError, match=match):
        frontier.run(dataclasses.replace(frontier.quick_config(), **fields))


@pytest.mark.parametrize("argv, match", [
    (["--pinion-radius", "-1"], r"argument --pinion-radius: expected a positive number"),
    (["--flap-chord", "nan"], r"argument --flap-chord: expected a positive number"),
    (["--order", "0"], r"argument --order: expected an integer >= 1"),
])
def test_bad_arguments_are_one_line(tmp_path, capsys, argv, match):
    with pytest.raises(SystemExit) as exit_:
        frontier.main(["--out", str(tmp_path / "out"), "--quick"] + argv)
    assert exit_.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and re.search(match, err[0]), err
