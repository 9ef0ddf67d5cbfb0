"""Tests of synth/loop/local_search.py (multi-start SLSQP) and the comparison it exists for."""

from __future__ import annotations

import logging

import control
import numpy as np
import pytest

from synth.examples import family_mimo, family_siso
from synth.loop.convex_concave import synthesize
from synth.exceptions import InvalidInputError
from synth.loop.local_search import _pr_margin, local_search
from synth.certify.design import NORM_RTOL
from synth.certify.norms import hinf_norm_hamiltonian

DENSE = np.logspace(-4, 4, 20001)


@pytest.fixture(autouse=True)
def _quiet_norm_cross_checks(caplog):
    # SLSQP probes nearly unstable points whose huge norms make synth.certify.norms log
    # ab13dd/Hamiltonian disagreements; those points never become the answer.
    caplog.set_level(logging.ERROR, logger="synth.certify.norms")


def _check_verified(plants, design):
    comp = design.compensator
    assert all(c.passed for c in design.certificates)
    # exactly >= 0 for a certified Y; Horner's rounding is a few eps of |Y| (<~ 10 here)
    assert comp.frequency_response(DENSE).real.min() >= -1e-12
    for plant in plants:
        loop = control.feedback(plant, comp.to_statespace(), sign=-1)
        assert np.linalg.eigvals(loop.A).real.max() < 0
    ham = [hinf_norm_hamiltonian(control.feedback(
        control.ss([], [], [], np.eye(p.ninputs)), p * comp.to_statespace()))[0] for p in plants]
    # two norm methods on two realisations: the agreement the design demands (NORM_RTOL)
    assert design.index == pytest.approx(max(ham), rel=NORM_RTOL)
    assert np.all(np.diff(design.gamma_history) <= 0)


@pytest.mark.parametrize("order, n_starts, budget", [(1, 2, None), (2, 1, 3.0)])
def test_local_search_design_is_verified(order, n_starts, budget):
    # order 2 SLSQP runs into its iteration cap (~20 s): a budget keeps the test short
    plants = family_siso(3)
    design = local_search(plants, order=order, n_starts=n_starts, seed=1, time_budget=budget)
    _check_verified(plants, design)
    assert design.method == "slsqp"
    assert design.iterations == n_starts
    assert design.compensator.order == order


def test_local_search_is_reproducible_with_a_seed():
    plants = family_siso(2)
    a = local_search(plants, order=1, n_starts=2, seed=3)
    b = local_search(plants, order=1, n_starts=2, seed=3)
    assert a.compensator == b.compensator


def test_time_budget_stops_and_reports():
    plants = family_siso(3)
    design = local_search(plants, order=2, n_starts=50, time_budget=1.0)
    # the budget stopped the starts (no wall-clock assertion: timings belong in benchmarks)
    assert design.iterations < 50
    assert not design.converged
    assert design.solver_statuses[-1] == "time budget spent"
    _check_verified(plants, design)


@pytest.mark.parametrize("family, order", [
    (family_siso, 1),
    # 10-17 s each: the slow suite's
    pytest.param(family_siso, 2, marks=pytest.mark.slow),
    pytest.param(family_mimo, 1, marks=pytest.mark.slow)])
def test_two_algorithms_reach_the_same_optimum(family, order):
    """The loop and SLSQP (8 starts) are independent algorithms on the same index: they end
    at the same optimum to 0.5% on these small families (the bridge benchmark finds 0.01%),
    and the loop is no worse than SLSQP's start from the same initial compensator.
    (Replaces a wall-clock comparison, which tested the machine.)"""
    plants = family(3)
    loop = synthesize(plants, order=order)
    slsqp = local_search(plants, order=order, n_starts=8, seed=0)
    first = local_search(plants, order=order, n_starts=1, seed=0)
    # not rounding but two stopping rules: the loop stops at relative progress GAMMA_RTOL
    # (1e-4), within ~1e-4 / (1 - rate) of its optimum for a linear rate, SLSQP at its
    # own; 0.5% allows rates up to 0.98. The loop against SLSQP's single start: 1e-3 is
    # ten GAMMA_RTOL
    assert loop.index == pytest.approx(slsqp.index, rel=5e-3)
    assert loop.index <= first.index * (1 + 1e-3)


def test_biquadratic_condition_matches_its_closed_form():
    # (s^2 + 2 s + 1)/(s^2 + s + 4): a1 d1 = 2 >= (1 - 2)^2 = 1 -> PR; a1 = 0.5 -> not
    assert _pr_margin(np.array([1.0, 2.0, 1.0, 1.0, 4.0])) > 0
    assert _pr_margin(np.array([1.0, 0.5, 1.0, 1.0, 4.0])) < 0


@pytest.mark.parametrize("kwargs, match", [
    ({"order": 3}, "orders 1 and 2; got 3"),
    ({"order": 0}, "order: expected an integer >= 1"),
    ({"order": 1, "n_starts": 0}, "n_starts: expected an integer >= 1"),
    ({"order": 1, "time_budget": -1.0}, "time_budget: expected a positive number"),
])
def test_bad_input_rejected(kwargs, match):
    with pytest.raises(InvalidInputError, match=match):
        local_search(family_siso(2), **kwargs)
