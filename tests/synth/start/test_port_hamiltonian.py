"""Tests of synth/start/port_hamiltonian.py: every parameter vector is a positive-real compensator,
and positive-real compensators map back to parameters of the same transfer function."""

from __future__ import annotations

import numpy as np
import pytest

from synth.compensator import PassiveCompensator
from synth.certify.design import Scaling
from synth.exceptions import InvalidInputError, NotPositiveRealError
from synth.start.port_hamiltonian import PH_MARGIN, PortHamiltonian
from synth.certify.positive_real import certify_compensator

DENSE = np.logspace(-4, 4, 4001)
SCALING = Scaling(omega0=3.0, sigma=0.5)


def _response_error(a: PassiveCompensator, b: PassiveCompensator) -> float:
    ya, yb = a.frequency_response(DENSE), b.frequency_response(DENSE)
    return float(np.max(np.abs(ya - yb) / np.abs(ya)))


@pytest.mark.parametrize("order, springs, symmetric", [
    (1, False, True), (2, False, False), (3, False, True), (1, True, True), (2, True, False),
    (3, True, True)])
def test_every_parameter_vector_is_positive_real(order, springs, symmetric):
    rng = np.random.default_rng(order + 10 * springs)
    form = PortHamiltonian(order=order, n_channels=2, symmetric=symmetric, springs=springs)
    for _ in range(4):
        comp = form.to_compensator(rng.normal(size=form.size), SCALING)
        assert comp.order == order and comp.is_symmetric() == symmetric
        # the independent certificate (KYP LMI re-checked by numpy, and the scattering norm)
        assert all(c.passed for c in certify_compensator(comp))
        # strictly passive: Re Y'(jw') >= PH_MARGIN in internal units, i.e.
        # Re Y(jw) >= PH_MARGIN / sigma; evaluating a degree <= 3 polynomial ratio at jw
        # loses at most ~1e3 eps relative to |Y|, hence the 1e-12 |Y| allowance
        Y = comp.frequency_response(DENSE)
        assert np.all(Y.real >= PH_MARGIN / SCALING.sigma - 1e-12 * np.abs(Y))
        if springs:
            assert all(k > 0 for k in comp.springs) and all(d[-1] == 0.0 for d in comp.den)


def test_spring_bound_holds_for_any_parameters():
    form = PortHamiltonian(order=2, n_channels=1, symmetric=True, springs=True, max_spring=0.7)
    rng = np.random.default_rng(5)
    for scale in (1e-2, 1.0, 1e2):
        comp = form.to_compensator(scale * rng.normal(size=form.size), SCALING)
        internal = comp.springs[0] * SCALING.sigma / SCALING.omega0
        assert 0.0 < internal < 0.7


@pytest.mark.parametrize("springs", [False, True])
def test_round_trip_keeps_the_transfer_function(springs):
    form = PortHamiltonian(order=2, n_channels=2, symmetric=False, springs=springs)
    comp = form.to_compensator(np.random.default_rng(2).normal(size=form.size), SCALING)
    again = form.to_compensator(form.from_compensator(comp, SCALING), SCALING)
    # the state change by the KYP matrix is exact up to its condition number times eps; a
    # start is only moved where [[R, P], [P^T, S]] - PH_MARGIN I is not PSD (by at most
    # PH_MARGIN, 1e-6 of the unit gain), which these strictly passive draws are not
    assert _response_error(comp, again) <= 1e-6


def test_lower_order_start_is_padded_with_decoupled_states():
    lag = PassiveCompensator.symmetric((2.0, 1.0), (1.0, 3.0), 2)      # 2 (s + 0.5)/(s + 3)
    form = PortHamiltonian(order=3, n_channels=2, symmetric=True)
    padded = form.to_compensator(form.from_compensator(lag, SCALING), SCALING)
    assert padded.order == 3
    # padding states are uncontrollable and unobservable: they cancel exactly in exact
    # arithmetic, and the Cholesky jitter (1e-12 of the trace) moves Y by about that much
    assert _response_error(lag, padded) <= 1e-9


def test_bad_starts_are_rejected():
    form = PortHamiltonian(order=1, n_channels=2, symmetric=True)
    with pytest.raises(InvalidInputError, match="initial: expected 2 channels, found 1"):
        form.from_compensator(PassiveCompensator.symmetric((1.0,), (1.0,), 1), SCALING)
    unequal = PassiveCompensator(num=((1.0,), (2.0,)), den=((1.0,), (1.0,)))
    with pytest.raises(InvalidInputError, match="expected equal channels"):
        form.from_compensator(unequal, SCALING)
    spring = PassiveCompensator.symmetric((1.0, 1.0), (1.0, 0.0), 2)    # 1 + 1/s
    with pytest.raises(InvalidInputError, match="expected no spring"):
        form.from_compensator(spring, SCALING)
    second = PassiveCompensator.symmetric((1.0, 1.0, 1.0), (1.0, 2.0, 1.0), 2)
    with pytest.raises(InvalidInputError, match="expected order <= 1, found a channel of order 2"):
        form.from_compensator(second, SCALING)
    active = PassiveCompensator.symmetric((1.0, -1.0), (1.0, 1.0), 2)   # (s - 1)/(s + 1)
    with pytest.raises(NotPositiveRealError, match="not certified positive real"):
        form.from_compensator(active, SCALING)
