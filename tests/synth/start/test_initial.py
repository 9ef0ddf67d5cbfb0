"""Tests of synth/start/initial.py (the stabilising passive starting compensator)."""

from __future__ import annotations

import re

import control
import numpy as np
import pytest

from synth.examples import family_mimo, family_siso
from synth.exceptions import InvalidInputError, NoStabilizingCompensatorError
from synth.start.initial import initial_compensator

DENSE = np.logspace(-4, 4, 20001)


def _closed_loop_abscissa(plant, comp) -> float:
    loop = control.feedback(plant, comp.to_statespace(), sign=-1)
    return float(np.linalg.eigvals(loop.A).real.max())


@pytest.mark.parametrize("family, order", [(family_siso, 1), (family_siso, 3), (family_mimo, 2)])
def test_stabilises_every_member_and_is_passive(family, order):
    plants = family(5)
    assert max(np.linalg.eigvals(p.A).real.max() for p in plants) > 0
    comp = initial_compensator(plants, order=order)
    assert comp.n_channels == plants[0].ninputs
    assert comp.order == order
    assert comp.is_symmetric()
    assert comp.frequency_response(DENSE).real.min() >= 0
    for plant in plants:
        assert _closed_loop_abscissa(plant, comp) < 0


def test_min_decay_is_met():
    plants = family_siso(3)
    comp = initial_compensator(plants, order=1)
    best = -max(_closed_loop_abscissa(p, comp) for p in plants)
    strict = initial_compensator(plants, order=1, min_decay=0.5 * best)
    assert max(_closed_loop_abscissa(p, strict) for p in plants) < -0.5 * best
    with pytest.raises(NoStabilizingCompensatorError, match="decay rate > "):
        initial_compensator(plants, order=1, min_decay=10 * best)


def test_plant_no_passive_compensator_can_stabilise_is_named():
    # P = -1/(s - 1): 1 + P Y = (s - 1 - Y)/(s - 1); for a damper Y = c > 0 the pole is
    # at 1 + c, and a positive-real Y only pushes it further right.
    bad = control.ss([[1.0]], [[1.0]], [[-1.0]], [[0.0]])
    plants = family_siso(2) + [bad]
    with pytest.raises(NoStabilizingCompensatorError, match=re.escape("plant(s) [2]")):
        initial_compensator(plants, order=1)


def test_bad_input_rejected():
    with pytest.raises(InvalidInputError, match="order: expected an integer >= 1"):
        initial_compensator(family_siso(2), order=0)
    with pytest.raises(InvalidInputError, match=r"plants\[0\]: expected a control.StateSpace"):
        initial_compensator([np.eye(2)], order=1)
