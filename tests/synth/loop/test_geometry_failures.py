"""synth/loop/geometry.py: a failure of the tool is not a "no design" verdict, and checkpoint keys
identify their options exactly (issue 18 item 7)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import synth.loop.geometry as geometry
from synth.examples import mass_spring_chain
from synth.exceptions import NoDesignError, SolverFailedError, SynthError
from synth.loop.geometry import (NO_DESIGN, START_REJECTED, TOOL_FAILURE, GeometryPoint,
                                 _task_key, best_point, search_geometry)


def chain_family(params: dict) -> list:
    """A 2-mass SISO family (synth.examples), stabilisable by a damper at every ``a``."""
    return [mass_spring_chain(2, damping, stiffness=[1.0, 0.8])
            for damping in np.linspace(0.02, -0.01, 3)]


def unstabilisable(params: dict) -> list:
    """y = u / (s - 1) fed back with the wrong sign: no passive network stabilises it."""
    import control
    return [control.ss([[1.0]], [[1.0]], [[-1.0]], [[0.0]])]


@pytest.fixture
def solver_fails_at(monkeypatch):
    """Make synthesize fail like a solver without a usable answer at the given values of
    "a" (n_jobs=1 runs the points in this process, so the patch reaches them)."""
    def install(*values):
        real = geometry.synthesize

        def synthesize(plants, **options):
            if install.current in values:
                raise SolverFailedError("convex-concave step: Clarabel returned status "
                                        "'max_iterations'", status="max_iterations")
            return real(plants, **options)

        def make_plants(params):
            install.current = params["a"]
            return chain_family(params)

        monkeypatch.setattr(geometry, "synthesize", synthesize)
        return make_plants
    install.current = None
    return install


def test_a_failure_of_the_tool_is_recorded_as_such_and_the_search_goes_on(solver_fails_at):
    make_plants = solver_fails_at(2.0)
    out = search_geometry(make_plants, {"a": [1.0, 2.0]}, order=1, n_jobs=1)
    by_value = {dict(p.params)["a"]: p for p in out.table if p.stage == "grid"}
    assert by_value[2.0].design is None and by_value[2.0].failure == TOOL_FAILURE
    assert by_value[2.0].error.startswith("SolverFailedError: ")
    assert by_value[1.0].design is not None and by_value[1.0].failure == ""
    assert out.best_params == {"a": 1.0}


def test_only_failures_of_the_tool_raise_a_failure_not_a_verdict(solver_fails_at):
    make_plants = solver_fails_at(1.0, 2.0)
    with pytest.raises(SynthError, match=r"2 of 2 failed for numerical reasons") as caught:
        search_geometry(make_plants, {"a": [1.0, 2.0]}, order=1, n_jobs=1)
    assert not isinstance(caught.value, NoDesignError)


def test_no_stabilising_network_anywhere_is_a_verdict():
    with pytest.raises(NoDesignError, match=r"no point gave a design; first verdict: "
                                            r"\{'a': 1\.0\}: NoStabilizingCompensatorError"):
        search_geometry(unstabilisable, {"a": [1.0]}, order=1, n_jobs=1)


def test_the_kind_of_failure_round_trips_through_json():
    point = GeometryPoint((("a", 1.0),), float("inf"), None, "grid", "NoStabilizing...",
                          NO_DESIGN)
    assert GeometryPoint.from_json_dict(json.loads(json.dumps(
        point.to_json_dict()))).failure == NO_DESIGN


def test_arrays_that_differ_past_numpy_print_threshold_get_different_keys():
    """numpy prints an array of more than 1000 entries with "...", so repr() of two grids
    that differ only in the middle is the same text; the key must not be."""
    omega = np.logspace(-2, 2, 2001)
    other = omega.copy()
    other[1000] *= 1 + 1e-12
    assert repr(omega) == repr(other)     # what made the old keys collide
    assert (_task_key({"a": 1.0}, "grid", None, {"omega": omega})
            != _task_key({"a": 1.0}, "grid", None, {"omega": other}))


def test_numpy_scalars_and_python_numbers_give_the_same_key():
    plain = _task_key({"a": 1.0}, "grid", None,
                      {"gamma_rtol": 1e-3, "max_iter": 30, "max_spring": 1157.25})
    numpy = _task_key({"a": np.float64(1.0)}, "grid", None,
                      {"gamma_rtol": np.float64(1e-3), "max_iter": np.int64(30),
                       "max_spring": np.float32(1157.25)})
    assert plain == numpy


def _old_key(params, stage, initial, options) -> str:
    """The version-1 key (repr() of each option), as the checkpoints before issue 18 hold."""
    start = None if initial is None else [list(initial.num), list(initial.den)]
    return json.dumps({"stage": stage, "params": params, "initial": start,
                       "options": {k: repr(v) for k, v in sorted(options.items())}},
                      sort_keys=True)


def test_a_point_saved_under_the_old_key_format_is_solved_again():
    """A checkpoint holding a point under a version-1 key (here with a planted index no
    solve gives) is not read back: the point is solved again."""
    options = {"order": 1, "symmetric": True}
    store = {_old_key({"a": 1.0}, "grid", None, options): GeometryPoint(
        (("a", 1.0),), 0.123, None, "grid", "planted").to_json_dict()}
    out = search_geometry(chain_family, {"a": [1.0]}, order=1, n_jobs=1, checkpoint=store)
    assert out.table[0].error == "" and out.table[0].index != 0.123
    assert len(store) == 2


def test_best_point_takes_the_least_index_and_tells_a_tool_failure_from_a_verdict():
    """The choice search_geometry and the design studies make of a table (a stand-in design:
    best_point reads only whether a point has one, and its index)."""
    def point(a, index=math.inf, design=None, failure=""):
        return GeometryPoint(params=(("a", a),), index=index, design=design, stage="grid",
                             error="why", failure=failure)
    table = [point(1.0, 2.0, design="d1"), point(2.0, 1.5, design="d2"),
             point(3.0, failure=NO_DESIGN)]
    assert best_point(table, "here") is table[1]
    failed = r"^here: no point gave a design, and 1 of 2 failed for numerical reasons .*; first: "
    with pytest.raises(SynthError, match=failed + r"\{'a': 4\.0\}: why$") as raised:
        best_point([point(3.0, failure=NO_DESIGN), point(4.0, failure=TOOL_FAILURE)], "here")
    assert not isinstance(raised.value, NoDesignError)
    with pytest.raises(NoDesignError,
                       match=r"^here: no point gave a design; first verdict: \{'a': 3\.0\}: why$"):
        best_point([point(5.0, failure=START_REJECTED), point(3.0, failure=NO_DESIGN)], "here")
