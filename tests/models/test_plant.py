"""Tests of models/plant.py: ports, sign convention, two constructions, reversed wind."""

import math

import control
import numpy as np
import pytest
from numpy.testing import assert_allclose

from models.exceptions import InvalidParameterError
from models.parameters import BridgeSection
from models.plant import frequency_response_exact, linearize
from models import PAPER_MOUNTING, ControlledSection, Mounting

GROUND = Mounting("ground")
HINGE = Mounting("hinge")

OMEGA = np.array([0.05, 0.3, 0.9, 2.0, 7.0, 30.0, 120.0])


def response(plant: control.StateSpace, omega) -> np.ndarray:
    """P(j omega) as (len(omega), p, m), by solving (j w I - A) x = B directly."""
    A, B, C, D = (np.asarray(m) for m in (plant.A, plant.B, plant.C, plant.D))
    eye = np.eye(A.shape[0])
    return np.array([C @ np.linalg.solve(1j * w * eye - A, B) + D for w in omega])


def test_names_and_sizes():
    plant = linearize(ControlledSection(BridgeSection()), 40.0)
    assert plant.ninputs == plant.noutputs == 2 and plant.nstates == 12
    assert plant.input_labels == ["force_le", "force_te"]
    assert plant.output_labels == ["rack_velocity_le", "rack_velocity_te"]
    assert plant.state_labels[:4] == ["h", "alpha", "beta", "gamma"]
    assert plant.state_labels[-1] == "lag_4"
    one = linearize(ControlledSection(BridgeSection().with_flaps(leading_edge_chord=0.0)), 40.0)
    assert one.ninputs == 1 and one.nstates == 10 and one.input_labels == ["force_te"]


@pytest.mark.parametrize("mounting", [PAPER_MOUNTING, GROUND, HINGE], ids=lambda m: m.name)
@pytest.mark.parametrize("speed", [8.0, 45.0, 69.0])
def test_state_space_equals_frequency_domain_construction(mounting, speed):
    """linearize (first-order form) and the dynamic-stiffness form agree with the quartic C."""
    section = BridgeSection().with_flaps(leading_edge_chord=1.1, trailing_edge_chord=1.9)
    plant = linearize(ControlledSection(section, pinion_radius=0.6, mounting=mounting), speed)
    direct = frequency_response_exact(ControlledSection(section, pinion_radius=0.6,
                                                         mounting=mounting), speed, OMEGA,
                                       approximation="quartic")
    # both are backward-stable solves: Skeel's componentwise bound n eps |C||M^-1||M||M^-1 B|
    # (blind to the units' scaling, unlike cond(j w I - A) ~ 2e9) is below 1/400 of this
    # tolerance for both forms, every coupling and speed here
    assert_allclose(response(plant, OMEGA), direct, rtol=1e-9,
                    atol=1e-12 * np.abs(direct).max())


@pytest.mark.parametrize("speed, measured", [(10.0, 0.0037), (40.0, 0.0058), (60.0, 0.0055)])
def test_exact_and_quartic_responses_are_close(speed, measured):
    """The quartic is within 0.0022 of C(k) (Table 1's fit, about 0.3% of |C|); near the
    aeroelastic modes the plant amplifies that to 0.4-0.6% of max |P| (measured, the
    second parameter). The bound 1% fails for a fit twice as poor; the lower bound, for a
    plant that ignores the approximation asked for."""
    section = BridgeSection()
    exact = frequency_response_exact(ControlledSection(section), speed, OMEGA)
    quartic = frequency_response_exact(ControlledSection(section), speed, OMEGA,
                                       approximation="quartic")
    relative = np.max(np.abs(exact - quartic)) / np.max(np.abs(exact))
    # a model difference, bounded as the docstring says (Table 1's fit), not rounding
    assert 0.5 * measured < relative < 0.01


def test_grounded_coupling_without_air_is_positive_real():
    """Force in, collocated velocity out, no air: P + P^H >= 0, so u = -c y with c > 0 damps."""
    section = BridgeSection().with_deck(air_density=1e-12, pitch_damping_ratio=0.01,
                                        heave_damping_ratio=0.01)
    omega = np.logspace(-2, 2.5, 300)
    P = frequency_response_exact(ControlledSection(section, mounting=GROUND), 30.0, omega)
    hermitian_part = P + np.conj(np.transpose(P, (0, 2, 1)))
    # exactly >= 0; the structural damping keeps it above 1e-9 max|P| here, and the computed
    # value errs by Weyl's few eps ||H|| plus P's rounding (Skeel's bound, < 1e-10 max|P|)
    assert np.min(np.linalg.eigvalsh(hermitian_part)) > -1e-12 * np.abs(P).max()


@pytest.mark.parametrize("mounting", [PAPER_MOUNTING, GROUND, HINGE], ids=lambda m: m.name)
def test_a_plain_damper_adds_damping(mounting):
    """The convention u = -Y y: a damper Y = c moves the weakly damped poles left at low wind."""
    section = BridgeSection()
    plant = linearize(ControlledSection(section, mounting=mounting), 10.0)
    damper = 2.0e4  # N s/m, the order of the paper's k
    closed = control.feedback(plant, damper * np.eye(2), sign=-1)
    assert np.max(closed.poles().real) < 0.0
    flap_open = np.sort(np.abs(plant.poles().real))[-1]
    # The flap modes (30 rad/s springs) get damping c r^2 / I from the rack damper.
    assert np.min(closed.poles().real) < -flap_open
    negative = control.feedback(plant, -damper * np.eye(2), sign=-1)
    assert np.max(negative.poles().real) > 0.0  # an active "negative damper" destabilises


def test_symmetric_deck_reversed_wind_swaps_the_ports():
    section = BridgeSection()
    forward = response(linearize(ControlledSection(section), 50.0), OMEGA)
    reverse = response(linearize(ControlledSection(section, reverse_wind=True), 50.0), OMEGA)
    swap = np.array([[0.0, 1.0], [1.0, 0.0]])
    # two backward-stable solves on mirrored matrices: Skeel's bound is below 1/600 of this
    assert_allclose(reverse, swap @ forward @ swap, rtol=1e-9, atol=1e-12 * np.abs(forward).max())


def test_asymmetric_deck_reversed_wind_differs_and_keeps_physical_states():
    section = BridgeSection().with_flaps(leading_edge_chord=0.5, trailing_edge_chord=2.0)
    forward = linearize(ControlledSection(section), 50.0)
    reverse = linearize(ControlledSection(section, reverse_wind=True), 50.0)
    assert reverse.state_labels == forward.state_labels
    # Same structure, different aerodynamics: the mass-spring part (no air) is identical.
    still = section.with_deck(air_density=1e-14)
    still_reverse = response(linearize(ControlledSection(still, reverse_wind=True), 50.0), OMEGA)
    still_forward = response(linearize(ControlledSection(still), 50.0), OMEGA)
    # relative to each frequency's largest entry (the cross terms are up to 1e5 smaller): the
    # air left (1e-14 of Table 2's) moves P by ~2e-12 of it, rounding by less than Skeel's
    # componentwise bound n eps |C||M^-1||M||M^-1 B|, < 2e-11 of it; 1e-9 is 50 times that
    scale = np.abs(still_forward).max(axis=(1, 2), keepdims=True)
    assert_allclose(still_reverse / scale, still_forward / scale, rtol=0, atol=1e-9)
    difference = np.abs(response(reverse, OMEGA) - response(forward, OMEGA)).max()
    # aerodynamics of an asymmetric deck, not rounding (which is below 1e-12 of max |P|)
    assert difference > 1e-3 * np.abs(response(forward, OMEGA)).max()


@pytest.mark.parametrize("kwargs, match", [
    ({"wind_speed": 0.0}, r"wind_speed must be finite and > 0 m/s, got 0\.0"),
    ({"wind_speed": -5.0}, r"wind_speed must be finite and > 0 m/s, got -5\.0"),
    ({"wind_speed": math.nan}, r"wind_speed must be finite and > 0"),
    ({"wind_speed": "40"}, r"wind_speed must be a real number in m/s, got str"),
])
def test_bad_arguments(kwargs, match):
    with pytest.raises(InvalidParameterError, match=match):
        linearize(ControlledSection(BridgeSection()), **kwargs)


def test_no_flap_has_no_port():
    with pytest.raises(InvalidParameterError, match=r"no controller port"):
        linearize(ControlledSection(BridgeSection().without_flaps()), 40.0)
    with pytest.raises(InvalidParameterError,
                       match=r"^controlled: expected a models\.ControlledSection, found str$"):
        linearize("akashi", 40.0)


def test_frequency_response_rejects_bad_frequencies():
    with pytest.raises(InvalidParameterError, match=r"omega must be .* > 0 rad/s"):
        frequency_response_exact(ControlledSection(BridgeSection()), 40.0, [0.0, 1.0])
    with pytest.raises(InvalidParameterError, match=r"approximation must be 'exact' or"):
        frequency_response_exact(ControlledSection(BridgeSection()), 40.0, [1.0],
                                 approximation="pade")
