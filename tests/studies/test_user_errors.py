"""Errors in the user's terms (issue 18 items 6 and 7): design speeds past static divergence,
support shares outside (0, 1], and failures of the tool told apart from bad input."""

import dataclasses

import numpy as np
import pytest

from models import ControlledSection, ModelError, divergence_speed
from studies import first_order, passive_design, reproduce
from studies.passive_design import study as design_study
from studies.common import EXIT_BAD_INPUT, EXIT_TOOL_FAILURE, exit_status
from studies.designs import Conventions, base_section, design_section
from studies.exceptions import InfeasibleSpecificationError, InvalidConfigError
from synth.exceptions import (InvalidInputError, NoStabilizingCompensatorError,
                              SolverFailedError)


class _Started(Exception):
    """Raised by a stand-in for the study's first piece of work."""


@pytest.fixture
def stop_at_first_work(monkeypatch):
    def started(*args, **kwargs):
        raise _Started
    monkeypatch.setattr(design_study, "paper_index", started)   # run()'s first work


def _largest_free_divergence() -> float:
    """The paper's deck with free flaps (paper conventions): the highest divergence speed
    over chords up to 2 m, by a scan of our own (it rises with the chord, so it is at 2 m;
    the scan checks that nothing in between is higher)."""
    base = base_section(None)
    speeds = [divergence_speed(ControlledSection(design_section(base, c, Conventions())))
              for c in np.linspace(0.01, 2.0, 200)]
    assert speeds[-1] == max(speeds)
    return speeds[-1]


@pytest.mark.parametrize("study", [first_order, reproduce])
def test_a_design_speed_past_static_divergence_is_refused_in_the_user_s_terms(
        tmp_path, one_error_line, study):
    assert study.main(["--out", str(tmp_path / "out"), "--quick", "--speeds", "200"]) == 2
    limit = _largest_free_divergence()
    one_error_line(rf"^error: speeds: the top design speed 200 m/s is at or above the static "
                   rf"divergence speed of this deck: .* above {limit:.4f} m/s .*cannot move "
                   rf"that speed; give design speeds below {limit:.4f} m/s \(--speeds\); "
                   rf"springs to ground raise divergence")


def test_the_refusal_is_tight(stop_at_first_work):
    """Just below the largest divergence the study starts its work, just above it the
    specification is refused before any. The limit is the divergence at the 2 m end of the
    chord range by the same models.divergence_speed on both sides, so relative steps of
    1e-6 (about 1e10 roundings of the eigenvalue that sets it) decide both cases."""
    cfg = passive_design.quick_config(1)
    limit = _largest_free_divergence()
    with pytest.raises(_Started):
        passive_design.run(dataclasses.replace(cfg, speeds=(4.0, limit * (1 - 1e-6))))
    with pytest.raises(InfeasibleSpecificationError, match=r"^speeds: the top design speed"):
        passive_design.run(dataclasses.replace(cfg, speeds=(4.0, limit * (1 + 1e-6))))


@pytest.mark.parametrize("speeds", [(), (9.0, 4.0), (4.0, float("nan")), (-1.0, 4.0)])
def test_bad_speeds_in_a_config_are_a_typed_error(stop_at_first_work, speeds):
    with pytest.raises(InvalidConfigError, match=r"^speeds: expected increasing positive"):
        passive_design.run(dataclasses.replace(passive_design.quick_config(1), speeds=speeds))


@pytest.mark.parametrize("share", [5.0, 1.0001, 0.0, -0.1, float("inf"), "0.1", True])
def test_a_support_share_outside_0_1_in_a_config_is_a_typed_error(stop_at_first_work, share):
    with pytest.raises(InvalidConfigError, match=r"^max_support_share: expected a pitch "
                                                 r"support share in \(0, 1\]"):
        passive_design.run(dataclasses.replace(passive_design.quick_config(1),
                                               max_support_share=share))


def test_a_support_share_of_1_is_accepted(stop_at_first_work):
    with pytest.raises(_Started):
        passive_design.run(dataclasses.replace(passive_design.quick_config(1),
                                               max_support_share=1.0))


# --- exit status: bad input 2, a failure of the tool 1 ------------------------------------

@pytest.mark.parametrize("error, status", [
    (InvalidInputError("order: expected >= 1"), EXIT_BAD_INPUT),
    (NoStabilizingCompensatorError("no damper"), EXIT_BAD_INPUT),
    (InvalidConfigError("speeds: expected"), EXIT_BAD_INPUT),
    (OSError("cannot write"), EXIT_BAD_INPUT),
    (SolverFailedError("Clarabel returned status 'max_iterations'", status="max_iterations"),
     EXIT_TOOL_FAILURE),
    (ModelError("exact-C flutter iteration failed"), EXIT_TOOL_FAILURE),
    (KeyError("a bug"), None),
])
def test_exit_status_tells_bad_input_from_a_failure_of_the_tool(error, status):
    assert exit_status(error) == status


def _failing_run(error):
    def run(*args, **kwargs):
        raise error
    return run


def test_a_failure_of_the_tool_exits_1_in_one_line(tmp_path, monkeypatch, one_error_line):
    monkeypatch.setattr(design_study, "run", _failing_run(SolverFailedError(
        "plant 3: exact sensitivity norms disagree", status="norm_mismatch")))
    assert first_order.main(["--out", str(tmp_path / "out"), "--quick"]) == 1
    one_error_line(r"^error: the computation failed \(a failure of the tool, not of the "
                   r"input\): SolverFailedError: plant 3: exact sensitivity norms disagree "
                   r"\(--debug shows the traceback\)$")


def test_with_debug_a_failure_of_the_tool_keeps_its_traceback(tmp_path, monkeypatch):
    monkeypatch.setattr(design_study, "run", _failing_run(SolverFailedError(
        "norms disagree", status="norm_mismatch")))
    with pytest.raises(SolverFailedError, match="norms disagree"):
        first_order.main(["--out", str(tmp_path / "out"), "--quick", "--debug"])


def test_a_no_design_verdict_is_bad_input(tmp_path, monkeypatch, one_error_line):
    monkeypatch.setattr(design_study, "run", _failing_run(NoStabilizingCompensatorError(
        "no damper or lead/lag network gives every closed loop a decay rate > 0")))
    assert first_order.main(["--out", str(tmp_path / "out"), "--quick"]) == 2
    one_error_line(r"^error: no damper or lead/lag network")


def test_the_robustness_study_refuses_a_support_share_above_1():
    from studies import robustness
    with pytest.raises(InvalidConfigError, match=r"^Config\.max_support_share: expected a "
                                                 r"pitch support share in \(0, 1\] .*, got 5$"):
        robustness.run(dataclasses.replace(robustness.quick_config(), max_support_share=5))
