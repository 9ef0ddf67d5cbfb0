"""Tests of models.closed_loop_poles: a network K0(s) and springs to ground on the racks.

The expected spectra are built here from `models.linearize`'s state space: python-control's
feedback interconnection with a network realised by hand, and for springs the plant with the
static feedback u = -K G q (the spring force on the rack displacement) written into its state
matrix, with G read off the plant's output matrix. Nothing of models.closed_loop is reused.
"""

import control
import numpy as np
import pytest
from spectra import assert_same_spectrum as _assert_same_spectrum

from models import (PAPER_MOUNTING, BridgeSection, ControlledSection, InvalidParameterError,
                    Mounting, closed_loop_poles, default_anchor, linearize)
from networks import diagonal_network, static_network

GROUND, HINGE = Mounting("ground"), Mounting("hinge")

SECTION = BridgeSection().with_flaps(leading_edge_chord=1.2, trailing_edge_chord=1.9)
ANCHORED = Mounting("anchor", anchor=default_anchor(SECTION))
R = 0.6  # pinion radius [m]
SPRINGS = (1.0e3, 2.5e3)  # N/m, the order of the README's 1 kN/m rack springs
# (section, mounting, reverse_wind): every mounting without a mass, anchors, both wind
# directions.
CASES = [(SECTION, PAPER_MOUNTING, False), (SECTION, GROUND, False), (SECTION, HINGE, False),
         (SECTION, GROUND, True), (SECTION, HINGE, True), (SECTION, ANCHORED, False),
         (SECTION, ANCHORED, True)]
IDS = ["paper", "grounded", "deck", "grounded-reverse", "deck-reverse", "anchored",
       "anchored-reverse"]
# A rtol of 1e-9: both sides are eigenvalues of 12-22 state matrices built in different ways;
# geev balances first, and Bauer-Fike on the balanced matrices, max_k eps ||A|| kappa_k, is
# below 7e-15 of the largest |eigenvalue| for every expected matrix here (kappa_k the
# eigenvalue condition numbers), so 1e-9 leaves 1e5 for the other side's construction.
RTOL = 1e-9


def assert_same_spectrum(actual, expected):
    _assert_same_spectrum(actual, expected, rtol=RTOL)


def plant_of(section, mounting, reverse, speed=30.0):
    return linearize(ControlledSection(section, pinion_radius=R, mounting=mounting,
                                       reverse_wind=reverse), speed)


def with_springs(plant, springs):
    """The plant with u = -diag(K) G q added: G q is the rack displacement, G = C[:, q']."""
    n = plant.state_labels.index("lag_1") // 2
    A, B, C = (np.asarray(m) for m in (plant.A, plant.B, plant.C))
    A = A.copy()
    A[:, :n] -= B @ np.diag(springs) @ C[:, n:2 * n]
    return control.ss(A, B, C, np.zeros((C.shape[0], B.shape[1])))


def lag_ss(a, p):
    """diag of a / (s + p) on both channels, by hand."""
    return control.append(*[control.ss([[-p]], [[1.0]], [[a]], [[0.0]])] * 2)


@pytest.mark.parametrize("section, mounting, reverse", CASES, ids=IDS)
def test_without_springs_equals_the_feedback_interconnection(section, mounting, reverse):
    # The paper's lag k (s + z0) / (s + p0), eq. (12), = k + k (z0 - p0) / (s + p0).
    k, z0, p0 = 20936.0141, 1.2639, 0.2687
    network = diagonal_network(((k, k * z0),) * 2, ((1.0, p0),) * 2)
    realised = control.append(*[control.ss([[-p0]], [[1.0]], [[k * (z0 - p0)]], [[k]])] * 2)
    expected = control.feedback(plant_of(section, mounting, reverse), realised).poles()
    got = closed_loop_poles(ControlledSection(section, pinion_radius=R, mounting=mounting,
                                              reverse_wind=reverse), network, 30.0)
    assert_same_spectrum(got, expected)


@pytest.mark.parametrize("section, mounting, reverse", CASES, ids=IDS)
def test_pure_springs_are_the_plant_with_augmented_stiffness(section, mounting, reverse):
    network = static_network((0.0, 0.0), springs=SPRINGS)
    plant = plant_of(section, mounting, reverse)
    got = closed_loop_poles(ControlledSection(section, pinion_radius=R, mounting=mounting,
                                              reverse_wind=reverse), network, 30.0)
    # As many eigenvalues as plant states: the springs add none (no integrator state).
    assert got.size == plant.nstates
    assert_same_spectrum(got, np.linalg.eigvals(with_springs(plant, SPRINGS).A))
    # and they do move the spectrum (the test could fail): physics, far above RTOL's rounding
    assert np.abs(np.sort_complex(got) - np.sort_complex(plant.poles())).max() > 1e-6


@pytest.mark.parametrize("section, mounting, reverse", CASES, ids=IDS)
def test_spring_and_damper(section, mounting, reverse):
    """Y = K/s + c = (c s + K) / s: springs in the stiffness, u = -c y on the rest."""
    c = 1.5e4  # N s/m
    network = static_network((c, c), springs=SPRINGS)
    springy = with_springs(plant_of(section, mounting, reverse), SPRINGS)
    expected = control.feedback(springy, c * np.eye(2)).poles()
    got = closed_loop_poles(ControlledSection(section, pinion_radius=R, mounting=mounting,
                                              reverse_wind=reverse), network, 30.0)
    assert_same_spectrum(got, expected)


@pytest.mark.parametrize("section, mounting, reverse", CASES, ids=IDS)
def test_spring_and_lag(section, mounting, reverse):
    """Y = K/s + a/(s + p): one network state per channel."""
    a, p = 8.0e3, 0.4
    network = diagonal_network(((a,),) * 2, ((1.0, p),) * 2, springs=SPRINGS)
    springy = with_springs(plant_of(section, mounting, reverse), SPRINGS)
    expected = control.feedback(springy, lag_ss(a, p)).poles()
    got = closed_loop_poles(ControlledSection(section, pinion_radius=R, mounting=mounting,
                                              reverse_wind=reverse), network, 30.0)
    assert got.size == springy.nstates + 2
    assert_same_spectrum(got, expected)


def test_an_integrator_realisation_adds_only_a_zero_eigenvalue_per_spring():
    """Realising K/s + a/(s + p) with an integrator (python-control's own tf2ss) gives the
    same spectrum plus one eigenvalue at 0 per channel: the conserved mode w - G q."""
    a, p = 8.0e3, 0.4
    # K/s + a/(s + p) = ((a + K) s + K p) / (s (s + p))
    channels = [((a + k, k * p), (1.0, p, 0.0)) for k in SPRINGS]
    network = diagonal_network(((a,),) * 2, ((1.0, p),) * 2, springs=SPRINGS)
    realised = control.append(*[control.tf2ss(list(n), list(d)) for n, d in channels])
    plant = plant_of(SECTION, GROUND, False)
    with_integrators = control.feedback(plant, realised).poles()
    smallest = np.argsort(np.abs(with_integrators))[:2]
    # Bauer-Fike for the two zero eigenvalues after balancing: eps ||A|| kappa < 3e-14
    assert np.abs(with_integrators[smallest]).max() < 1e-9
    got = closed_loop_poles(ControlledSection(SECTION, pinion_radius=R, mounting=GROUND), network,
                            30.0)
    assert_same_spectrum(got, np.delete(with_integrators, smallest))
    assert np.abs(got).min() > 1e-3  # no spurious zero (a rounded zero would be ~1e-14)


def test_symmetric_network_on_a_symmetric_deck_is_direction_insensitive():
    section, network = BridgeSection(), static_network((2e4, 2e4), springs=(3e3, 3e3))
    forward, backward = (closed_loop_poles(ControlledSection(section, pinion_radius=R,
                                                              mounting=GROUND, reverse_wind=rev),
                                            network, 40.0) for rev in (False, True))
    assert_same_spectrum(backward, forward)


# --- bad input -----------------------------------------------------------------------------

NETWORK = static_network((1.0e4, 1.0e4))


@pytest.mark.parametrize("kwargs, match", [
    ({"network": "damper"}, r"network: expected a models\.NetworkAdmittance, found str"),
    ({"network": static_network((1.0,))},
     r"network: expected one channel per port \(2: le, te\), found 1"),
    ({"wind_speed": 0.0}, r"wind_speed must be finite and > 0 m/s, got 0\.0"),
    ({"section": BridgeSection().without_flaps()}, r"section: expected at least one flap"),
])
def test_bad_arguments(kwargs, match):
    arguments = {"section": SECTION, "network": NETWORK, "wind_speed": 30.0, **kwargs}
    controlled = ControlledSection(arguments["section"], pinion_radius=R, mounting=GROUND)
    with pytest.raises(InvalidParameterError, match=match):
        closed_loop_poles(controlled, arguments["network"], arguments["wind_speed"])
