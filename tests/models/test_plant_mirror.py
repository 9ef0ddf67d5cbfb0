"""Reversed wind (models.plant.linearize(reverse_wind=True)) against a hand-mirrored deck.

With the wind from the other side, the flap that meets the wind first is the one that was
the trailing-edge flap. So the reversed-wind plant of a deck with flaps (c_l, c_t) must be
the forward plant of the deck built by hand with (c_t, c_l), its two network ports swapped
(the network on the original leading-edge flap now drives the trailing one). An asymmetric
deck makes the test able to fail: on the symmetric default deck both sides coincide.
"""

import numpy as np
import pytest

from models import BridgeSection, ControlledSection, linearize
from models import PAPER_MOUNTING, Mounting

GROUND = Mounting("ground")
HINGE = Mounting("hinge")


def _response(plant, omega):
    """C (j w I - A)^-1 B + D, written here (no synth code)."""
    A, B, C, D = (np.asarray(X, dtype=float) for X in (plant.A, plant.B, plant.C, plant.D))
    eye = np.eye(A.shape[0])
    return np.stack([C @ np.linalg.solve(1j * w * eye - A, B) + D for w in omega])


@pytest.mark.parametrize("mounting", [PAPER_MOUNTING, GROUND, HINGE], ids=lambda m: m.name)
@pytest.mark.parametrize("speed", [20.0, 45.0])
def test_reversed_wind_is_the_hand_mirrored_deck_with_ports_swapped(mounting, speed):
    deck = BridgeSection().with_flaps(leading_edge_chord=1.2, trailing_edge_chord=1.9)
    mirrored = BridgeSection().with_flaps(leading_edge_chord=1.9, trailing_edge_chord=1.2)
    omega = np.logspace(-2, 2, 40)
    reversed_wind = _response(linearize(ControlledSection(deck, mounting=mounting,
                                                          reverse_wind=True), speed), omega)
    by_hand = _response(linearize(ControlledSection(mirrored, mounting=mounting), speed),
                        omega)[:, ::-1, ::-1]
    # both are the same 13-state model in another state basis: equal to rounding
    scale = np.abs(by_hand).max()
    assert np.abs(reversed_wind - by_hand).max() <= 1e-10 * scale
    # and the asymmetry is real: the forward plant of the deck itself differs
    forward = _response(linearize(ControlledSection(deck, mounting=mounting), speed), omega)
    assert np.abs(forward - by_hand).max() > 1e-3 * scale
