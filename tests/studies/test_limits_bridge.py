"""The bracket of the best achievable sensitivity peak on the bridge plants (synth.certify.limits).

At the paper's geometry and conventions: at every U_i lower = 1 where a plant lacks an RHP
pole or an RHP zero, and the paper's passive design is never below the bound; lower <= upper
(the H-infinity estimate, about 2.5 s a speed) at a speed below flutter and two above.
"""

from __future__ import annotations


from studies.designs import (PAPER_DESIGN, PAPER_SPEEDS, Conventions, base_section,
                             design_section, lag_compensator, plant_family)
from synth.certify.limits import (rhp_poles, rhp_zeros, sensitivity_lower_bound,
                                  sensitivity_upper_estimate)
from synth.certify.norms import HINF_RTOL, sensitivity_norms
from models import PAPER_MOUNTING

UPPER_SPEEDS = (44.0, 59.0, 69.0)


def test_bracket_and_the_paper_design_per_speed():
    section = design_section(base_section(None), PAPER_DESIGN["flap_chord"], Conventions())
    plants = plant_family(section, PAPER_SPEEDS, PAPER_DESIGN["pinion_radius"], PAPER_MOUNTING)
    norms, _ = sensitivity_norms(plants, lag_compensator())
    for speed, plant, norm in zip(PAPER_SPEEDS, plants, norms):
        lower = sensitivity_lower_bound(plant)
        if not (rhp_poles(plant) and rhp_zeros(plant)):
            assert lower == 1.0
        # achieved norms are >= the infimum lower gives (exactly 1 without an RHP pole-zero
        # pair, as at 44 m/s where the upper estimate reaches it); each achieved norm is
        # hinf_norm's, to HINF_RTOL
        assert lower >= 1.0 and norm * (1 + HINF_RTOL) >= lower, speed
        if speed in UPPER_SPEEDS:
            assert lower <= sensitivity_upper_estimate(plant) * (1 + HINF_RTOL), speed
    # above the flutter speed (about 51 m/s) the plants have the flutter pair, and at this
    # geometry an RHP real zero too: the bound is above 1 at the top speed
    assert sensitivity_lower_bound(plants[-1]) > 1.0
