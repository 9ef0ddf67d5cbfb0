"""The design studies' speed margin (issue 11 item 5): every design stable up to
U_m = (1 + M) max U_i, the static limit without springs, and the CLI's errors."""

import dataclasses
import hashlib
import json
import re
import subprocess
import sys

import numpy as np
import pytest

from models import ControlledSection, closed_loop_poles, divergence_speed
from studies import first_order, passive_design, second_order
from studies.passive_design import config as design_config
from studies.passive_design import search as design_search
from studies.passive_design import springs as design_springs
from studies.passive_design import study as design_study
from studies.designs import (PAPER_SPEEDS, Conventions, base_section, design_mounting,
                             design_section, network_admittance, plant_family)
from studies.exceptions import InfeasibleSpecificationError, InvalidConfigError, StudyError
from studies.passive_design import (design_speeds_of, largest_divergence, margin_speed_of,
                                    meets_speed_margin, quick_config)

#: The issue's bound: "no chord up to 2 m gives more than 69.12 m/s" (4 significant digits,
#: so within half a unit of the last one).
ISSUE_LARGEST_DIVERGENCE, ISSUE_DIGITS_TOL = 69.12, 0.005


class _Started(Exception):
    """Raised by a stand-in for the study's first piece of work."""


def _stop_at_first_work(monkeypatch):
    def started(*args, **kwargs):
        raise _Started
    monkeypatch.setattr(design_study, "paper_index", started)   # run()'s first work


def _free_divergence(chord):
    return divergence_speed(ControlledSection(design_section(base_section(None), chord,
                                                             Conventions())))


# --- the static limit without springs --------------------------------------------------------

def test_largest_divergence_is_the_issue_value_and_bounds_a_finer_scan():
    cfg = quick_config(1)
    speed, chord = largest_divergence(cfg, Conventions())
    assert speed == pytest.approx(ISSUE_LARGEST_DIVERGENCE, abs=ISSUE_DIGITS_TOL)
    assert 0 < chord <= cfg.max_flap_chord
    # the same divergence_speed of a section rebuilt from the same chord: a few eps
    assert _free_divergence(chord) == pytest.approx(speed, rel=1e-12)
    # an independent, finer and offset scan finds nothing higher
    scan = [_free_divergence(c) for c in np.linspace(0.0037, cfg.max_flap_chord, 541)]
    assert max(scan) <= speed + 1e-9


def test_the_largest_feasible_margin_is_tight(monkeypatch):
    """Just below the static limit the check passes (the study starts its work); just above
    it the study is rejected before any work."""
    _stop_at_first_work(monkeypatch)
    cfg = quick_config(1)
    limit = max(_free_divergence(c) for c in np.linspace(0.01, cfg.max_flap_chord, 200))
    largest = limit / max(cfg.speeds) - 1.0
    with pytest.raises(_Started):
        passive_design.run(dataclasses.replace(cfg, speed_margin=largest * (1 - 1e-3)))
    with pytest.raises(InfeasibleSpecificationError, match="speed_margin"):
        passive_design.run(dataclasses.replace(cfg, speed_margin=largest * (1 + 1e-3)))


# --- bad and infeasible margins ---------------------------------------------------------------

def test_an_infeasible_margin_is_rejected_before_any_work(monkeypatch):
    _stop_at_first_work(monkeypatch)
    cfg = dataclasses.replace(quick_config(1), speed_margin=0.01)
    with pytest.raises(InfeasibleSpecificationError) as error:
        passive_design.run(cfg)
    message = str(error.value)
    assert isinstance(error.value, StudyError) and isinstance(error.value, ValueError)
    assert "\n" not in message and message.startswith("speed_margin")
    best = _free_divergence(cfg.max_flap_chord)     # the paper's deck: highest at 2 m
    assert f"{1.01 * max(PAPER_SPEEDS):.4f} m/s" in message            # U_m asked
    assert f"{best:.4f} m/s" in message and "chord 2 m" in message     # best divergence
    assert f"{best / max(PAPER_SPEEDS) - 1:.6f}" in message            # largest margin
    assert "springs to ground raise divergence" in message
    assert "python -m studies.frontier" in message


@pytest.mark.parametrize("margin", [-0.01, float("nan"), float("inf"), "0.1", True])
def test_a_bad_margin_is_a_typed_error_naming_the_field(monkeypatch, margin):
    _stop_at_first_work(monkeypatch)
    with pytest.raises(InvalidConfigError, match=r"speed_margin: expected a finite number >= 0"):
        passive_design.run(dataclasses.replace(quick_config(1), speed_margin=margin))


@pytest.mark.parametrize("value", ["-0.01", "abc", "nan", "-inf", ""])
@pytest.mark.parametrize("study", [first_order, second_order])
def test_bad_margin_on_the_cli_is_one_line(tmp_path, one_error_line, study, value):
    with pytest.raises(SystemExit) as exit_:
        study.main(["--out", str(tmp_path / "out"), "--quick", f"--speed-margin={value}"])
    assert exit_.value.code == 2
    one_error_line(r"--speed-margin: expected a finite number >= 0")


def test_infeasible_margin_on_the_cli_is_one_line(tmp_path, one_error_line):
    assert first_order.main(["--out", str(tmp_path / "out"), "--quick",
                             "--speed-margin", "0.01"]) == 2
    one_error_line(r"^error: speed_margin: 0\.01 .*studies\.frontier")


def test_infeasible_margin_from_the_module_entry_point(tmp_path):
    run = subprocess.run([sys.executable, "-m", "studies.first_order", "--quick", "--out",
                          str(tmp_path / "out"), "--speed-margin", "0.01"],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 2
    assert run.stderr.startswith("error: speed_margin") and "Traceback" not in run.stderr
    assert len(run.stderr.strip().splitlines()) == 1


# --- no margin: nothing changes ---------------------------------------------------------------

def _recipe_store_name(cfg, conventions, speeds):
    """The store's name by the recipe from before the speed margin existed (POINT_SCHEMA 4),
    with today's schema version and conventions (inertia and mounting)."""
    family = json.dumps({"section": base_section(cfg.deck_file).to_json_dict(),
                         "speeds": list(speeds)}, sort_keys=True)
    digest = hashlib.sha256(family.encode()).hexdigest()[:12]
    return (f"v{passive_design.POINT_SCHEMA}_order{cfg.order}_{conventions.inertia}_"
            f"{conventions.mounting}_symmetric_{digest}")


def test_no_margin_leaves_plants_and_store_name_unchanged():
    cfg, conventions = quick_config(1), Conventions()
    assert cfg.speed_margin == 0 and margin_speed_of(cfg) == max(cfg.speeds)
    assert design_speeds_of(cfg) == cfg.speeds
    params = {"flap_chord": 1.5579, "pinion_radius": 1.0}
    plants = design_search._plants_of(cfg, conventions)(params)
    section = design_section(base_section(None), 1.5579, conventions)
    reference = plant_family(section, cfg.speeds, 1.0, design_mounting(conventions, section))
    assert len(plants) == len(reference) == len(cfg.speeds)
    for plant, expected in zip(plants, reference):
        for name in "ABCD":
            np.testing.assert_array_equal(getattr(plant, name), getattr(expected, name))
    assert design_search._store_name(cfg, conventions) == _recipe_store_name(
        cfg, conventions, cfg.speeds)


def test_a_margin_changes_the_plants_and_the_store_name():
    cfg, conventions = dataclasses.replace(quick_config(1), speed_margin=1e-3), Conventions()
    u_m = 1.001 * max(cfg.speeds)
    # (1 + 1e-3) U against 1.001 U: a rounding or two each (1e-15 = 4.5 eps)
    assert margin_speed_of(cfg) == pytest.approx(u_m, rel=1e-15)
    assert design_speeds_of(cfg) == pytest.approx(cfg.speeds + (u_m,), rel=1e-15)
    plants = design_search._plants_of(cfg, conventions)({"flap_chord": 2.0,
                                                          "pinion_radius": 1.0})
    assert len(plants) == len(cfg.speeds) + 1
    name = design_search._store_name(cfg, conventions)
    other = design_search._store_name(dataclasses.replace(cfg, speed_margin=5e-4), conventions)
    assert name != _recipe_store_name(cfg, conventions, cfg.speeds) and name != other


# --- a feasible margin: a quick design that meets it ------------------------------------------

@pytest.fixture(scope="module")
def feasible(tmp_path_factory):
    """A quick first-order study with half the largest feasible margin, in one process
    (n_jobs=1) so that the plant sets handed to the search and the refinement are seen."""
    base = quick_config(1)
    limit, _ = largest_divergence(base, Conventions())
    cfg = dataclasses.replace(base, speed_margin=0.5 * (limit / max(base.speeds) - 1),
                              n_jobs=1)
    seen = []

    def recording(original):
        def wrapper(plants_of, *args, **kwargs):
            seen.append(tuple(plants_of.keywords["speeds"]))
            return original(plants_of, *args, **kwargs)
        return wrapper

    store = tmp_path_factory.mktemp("margin") / "points"
    with pytest.MonkeyPatch.context() as patch:
        for name in ("search_geometry", "refine_geometry"):
            patch.setattr(design_search, name, recording(getattr(design_search, name)))
        result = passive_design.run(cfg, store_dir=store)
    return cfg, result, seen, store


def test_every_synthesis_sees_the_plant_at_the_margin_speed(feasible):
    cfg, _, seen, _ = feasible
    u_m = (1 + cfg.speed_margin) * max(cfg.speeds)
    assert len(seen) == 1 + len(cfg.radius_bounds)          # the search, each refinement
    for speeds in seen:
        # (1 + m) U computed here and in the study: the same product, a rounding at most
        assert speeds[:-1] == cfg.speeds and speeds[-1] == pytest.approx(u_m, rel=1e-15)


def test_the_designs_are_stable_up_to_the_margin_speed(feasible):
    cfg, result, _, _ = feasible
    u_m = (1 + cfg.speed_margin) * max(cfg.speeds)
    # the same product, a rounding at most
    assert result.feasibility.max_wind_speed == pytest.approx(u_m, rel=1e-15)
    for entry in result.by_radius_bound:
        assert entry.evaluation.critical.speed >= u_m
        assert meets_speed_margin(entry, u_m)
        assert not any("speed margin" in w for w in entry.warnings)
        # free-flap divergence of the chord is above U_m (a design without springs cannot
        # move it), and the closed loop at U_m is stable by its eigenvalues
        assert _free_divergence(entry.flap_chord) > u_m
        section = design_section(base_section(None), entry.flap_chord, entry.conventions)
        poles = closed_loop_poles(ControlledSection(section, pinion_radius=entry.pinion_radius,
                                                     mounting=design_mounting(entry.conventions,
                                                                               section)),
                                   network_admittance(entry.compensator), u_m)
        assert poles.real.max() < 0
        # the reported index is the one over the U_i
        assert entry.index == entry.evaluation.index
        assert list(entry.evaluation.wind_speeds) == list(cfg.speeds)


def test_a_margin_store_is_apart_from_the_one_without(feasible):
    cfg, _, _, store = feasible
    names = [p.name for p in store.iterdir()]
    assert names and _recipe_store_name(cfg, Conventions(), cfg.speeds) not in names


def test_a_design_short_of_the_margin_says_so(feasible):
    cfg, result, _, _ = feasible
    entry = result.headline
    critical = entry.evaluation.critical.speed
    assert meets_speed_margin(entry, critical) and not meets_speed_margin(entry, critical + 1e-9)
    short = dataclasses.replace(cfg, speed_margin=critical * (1 + 1e-6) / max(cfg.speeds) - 1)
    flagged = design_config._margin_warning(short, entry.evaluation)
    assert len(flagged) == 1
    assert re.match(r"speed margin .* not met: closed-loop critical speed", flagged[0])
    assert design_config._margin_warning(cfg, entry.evaluation) == ()


def test_the_designs_with_springs_see_the_plant_at_the_margin_speed(monkeypatch):
    """A design with springs at a fixed geometry (spring_search False: one synthesis) gets
    U_m in its plant set, and its closed loop is stable there by its eigenvalues."""
    cfg = dataclasses.replace(quick_config(1), speed_margin=1e-3, spring_search=False)
    u_m = 1.001 * max(cfg.speeds)
    conventions = Conventions("physical", "ground")
    params = {"flap_chord": 2.0, "pinion_radius": 1.0}
    counts = []

    def recording(plants, **options):
        counts.append(len(plants))
        return synthesize(plants, **options)

    synthesize = design_springs.synthesize
    monkeypatch.setattr(design_springs, "synthesize", recording)
    design, _, _ = design_springs._spring_design(cfg, params, conventions, None)
    assert counts == [len(cfg.speeds) + 1]
    section = design_section(base_section(None), 2.0, conventions)
    poles = closed_loop_poles(ControlledSection(section, pinion_radius=1.0,
                                                 mounting=design_mounting(conventions, section)),
                               network_admittance(design.compensator), u_m)
    assert poles.real.max() < 0
