"""studies/designs.py: the default design speeds of any deck, and which deck is the paper's."""

import numpy as np

import pytest

from models import BridgeSection, ControlledSection, divergence_speed, load_deck
from studies.designs import (PAPER_DESIGN, PAPER_SPEEDS, Conventions, base_section,
                             design_section, design_speeds, is_paper_deck, lag_compensator,
                             quick_speeds)
from synth.certify.norms import HINF_RTOL
from models import PAPER_MOUNTING

def test_the_paper_deck_gets_the_papers_speeds():
    # Section 4: U_i = 4, 9, ..., 69 m/s (bare-deck divergence 69.47 m/s)
    assert design_speeds(BridgeSection()) == tuple(float(u) for u in range(4, 70, 5))


@pytest.mark.parametrize("deck", ["akashi", "greatbelt"])
def test_speeds_stop_just_below_the_bare_deck_divergence(deck):
    section = load_deck(deck)
    speeds = design_speeds(section)
    top = divergence_speed(ControlledSection(section.without_flaps()))
    assert speeds[0] == 4.0 and all(b - a == 5.0 for a, b in zip(speeds, speeds[1:]))
    assert speeds[-1] < top <= speeds[-1] + 5.0
    # neither the flap chord nor the inertia convention moves them
    other = section.with_flaps(leading_edge_chord=0.8, trailing_edge_chord=2.0,
                               inertia_convention="physical")
    assert design_speeds(other) == speeds


def test_quick_speeds_keep_both_ends():
    assert quick_speeds(range(4, 90, 5)) == (4.0, 34.0, 59.0, 89.0)
    assert quick_speeds((10.0, 20.0)) == (10.0, 20.0)


def test_only_the_papers_parameters_are_the_paper_deck():
    assert is_paper_deck(BridgeSection())
    assert is_paper_deck(load_deck("akashi"))
    assert not is_paper_deck(load_deck("greatbelt"))
    assert not is_paper_deck(BridgeSection().with_flaps(leading_edge_chord=1.0))


def test_continuous_index_is_the_maximum_between_the_design_speeds():
    """index_continuous >= the grid index (the U_i are on its sweep), and no speed of a
    finer sweep around its maximum beats it by more than the refinement's accuracy."""
    from studies.designs import continuous_index, plant_family
    from synth.certify.norms import sensitivity_norms
    section = design_section(base_section(None), PAPER_DESIGN["flap_chord"], Conventions())
    comp, r = lag_compensator(), PAPER_DESIGN["pinion_radius"]
    found = continuous_index(section, comp, r, PAPER_MOUNTING, PAPER_SPEEDS)
    grid = max(sensitivity_norms(plant_family(section, PAPER_SPEEDS, r, PAPER_MOUNTING), comp)[0])
    # the same speeds' norms by two ab13dd paths (synth's family and sensitivity_norms),
    # each to HINF_RTOL
    assert found.index * (1 + HINF_RTOL) >= grid
    assert min(PAPER_SPEEDS) <= found.wind_speed <= max(PAPER_SPEEDS)
    nearby = np.linspace(max(found.wind_speed - 1.0, 4.0), min(found.wind_speed + 1.0, 69.0), 41)
    finer = max(sensitivity_norms(plant_family(section, nearby, r, PAPER_MOUNTING), comp)[0])
    # the maximum here is the sweep's end (69 m/s): one speed's norm by two paths
    # (HINF_RTOL); an interior one polished to CONTINUOUS_XTOL (1e-3 m/s) is missed by
    # ~(1e-3)^2 c / 2 relative, c = |d^2 ln N / dU^2|: 1e-6 allows c up to 2 per (m/s)^2
    assert finer <= found.index * (1 + 1e-6)
