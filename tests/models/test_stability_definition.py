"""models.analysis: one definition of stability, and a flutter search whose end follows from
the deck instead of a fixed 150 m/s (issue 18 item 7)."""

import dataclasses

import numpy as np
import pytest

from models import (BridgeSection, ControlledSection, CriticalSpeedNotFoundError, divergence_speed,
                    first_unstable_speed, flutter_point, flutter_search_upper, is_stable,
                    state_matrix)
from models.analysis import FLUTTER_SEARCH_FACTOR, STABILITY_TOL
from models.exceptions import InvalidParameterError


def test_stability_is_no_real_part_above_the_tolerance():
    assert is_stable([]) and is_stable(np.array([-1.0, -2.0 + 3.0j]))
    assert is_stable([1e-17, -1.0])                 # a conserved mode's rounding
    assert is_stable([STABILITY_TOL]) and not is_stable([2 * STABILITY_TOL, -1.0])


def test_both_critical_speed_searches_use_that_definition():
    """A branch that stays at Re = STABILITY_TOL / 2 is stable to both searches, and one that
    crosses STABILITY_TOL at U = 3 m/s is found there by both (to their bisection's 1e-9)."""
    def spectrum(u):
        return np.array([0.5 * STABILITY_TOL + 0.0j, -1.0 + 2.0j])
    with pytest.raises(CriticalSpeedNotFoundError, match=r"stable on \[1\.0, 5\.0\] m/s"):
        first_unstable_speed(spectrum, lower=1.0, upper=5.0, step=1.0)

    def crossing(u):
        return np.array([STABILITY_TOL + 1e-3 * (u - 3.0) + 1.0j, -1.0])
    point = first_unstable_speed(crossing, lower=1.0, upper=5.0, step=1.0)
    assert point.speed == pytest.approx(3.0, rel=1e-8)   # bisected to SPEED_RTOL = 1e-9


def stiff_deck() -> BridgeSection:
    """The paper's bare deck with three times its heave and pitch frequencies: flutter
    scales with them, to about 154 m/s, above the earlier fixed end of 150 m/s."""
    section = BridgeSection().without_flaps()
    deck = section.deck
    return dataclasses.replace(section, deck=dataclasses.replace(
        deck, heave_frequency=3 * deck.heave_frequency,
        pitch_frequency=3 * deck.pitch_frequency))


def test_the_flutter_search_ends_past_a_deck_s_divergence_not_at_a_fixed_speed():
    section = stiff_deck()
    assert flutter_search_upper(section) == (FLUTTER_SEARCH_FACTOR
                                             * divergence_speed(ControlledSection(section)))
    point = flutter_point(section)
    assert point.speed > 150.0
    # a crossing, checked on the spectrum itself: the branch nearest the flutter frequency
    # is stable just below the speed and unstable just above (1e-6 relative: far beyond the
    # bisection's 1e-9, far below the branch's 0.5 m/s sweep)
    def growth(u):
        values = np.linalg.eigvals(state_matrix(section, u))
        return values[np.argmin(np.abs(values - 1j * point.frequency))].real
    assert growth(point.speed * (1 - 1e-6)) < 0.0 < growth(point.speed * (1 + 1e-6))


def test_a_section_without_divergence_needs_an_explicit_end(monkeypatch):
    import models.analysis as analysis

    def never(section):
        raise CriticalSpeedNotFoundError("the static stiffness never becomes singular")
    monkeypatch.setattr(analysis, "divergence_speed", never)
    with pytest.raises(InvalidParameterError, match=r"upper: .* give upper \[m/s\]"):
        flutter_point(BridgeSection())
