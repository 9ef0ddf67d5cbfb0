"""The speed-refined redesign (studies.passive_design.variants._speed_refined, issue 11 item 0).

At r = 5 m, chord 1.533 m (about the first-order r <= 5 m design), the design on the paper's
U_i peaks between them (near 65.6 m/s). The redesign must add such speeds until its
continuous index agrees with its set's index to 0.1 %; both are checked here by other means:
the set's index by exact norms on the set's plants, the continuous index by a finer sweep.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from studies import passive_design
from studies.passive_design import variants as design_variants
from studies.designs import PAPER_SPEEDS, Conventions, base_section, design_section, plant_family
from studies.records import DesignEntry
from synth import synthesize
from synth.certify.norms import HINF_RTOL, sensitivity_norms
from models import PAPER_MOUNTING

PARAMS = {"flap_chord": 1.533, "pinion_radius": 5.0}
CFG = passive_design.Config(order=1, headline_bound=5.0)


def _plants(speeds):
    section = design_section(base_section(None), PARAMS["flap_chord"], Conventions())
    return plant_family(section, speeds, PARAMS["pinion_radius"], PAPER_MOUNTING)


@pytest.fixture(scope="module")
def grid_design():
    return synthesize(_plants(PAPER_SPEEDS), order=1, gamma_rtol=CFG.gamma_rtol,
                      max_iter=CFG.max_iter)


@pytest.fixture(scope="module")
def refined(grid_design):
    return design_variants._speed_refined(CFG, PARAMS, grid_design.compensator, Conventions())


def test_the_grid_design_exploits_the_gaps(grid_design, refined):
    """The case is one where refinement has work to do: added speeds lie between the U_i."""
    added = refined.speed_refinement.added_speeds
    assert added
    assert all(min(PAPER_SPEEDS) < u < max(PAPER_SPEEDS) and u not in PAPER_SPEEDS
               for u in added)


def test_continuous_and_set_index_agree_to_a_tenth_of_a_percent(refined):
    how = refined.speed_refinement
    assert how.converged and how.rounds == len(how.added_speeds) + 1
    # the refinement's own stopping rule (issue 11's 0.1%), an agreement of two indices far
    # above their HINF_RTOL, not a rounding tolerance
    assert how.agreement <= passive_design.SPEED_REFINED_RTOL
    assert refined.evaluation.index_continuous.index <= how.set_index * (
        1 + passive_design.SPEED_REFINED_RTOL)


def test_the_set_index_is_the_max_over_the_set_by_exact_norms(refined):
    speeds = tuple(sorted(PAPER_SPEEDS + refined.speed_refinement.added_speeds))
    norms, _ = sensitivity_norms(_plants(speeds), refined.compensator, method="exact")
    # one set's norms by the study's path and sensitivity_norms', each to HINF_RTOL
    assert refined.speed_refinement.set_index == pytest.approx(float(np.max(norms)), rel=1e-6)
    # the entry's index is the paper's, over the U_i only: at most the set's
    grid_norms, _ = sensitivity_norms(_plants(PAPER_SPEEDS), refined.compensator,
                                      method="exact")
    # hinf_norm values of the same loops, each to HINF_RTOL; the set holds the U_i
    assert refined.index == pytest.approx(float(np.max(grid_norms)), rel=HINF_RTOL)
    assert refined.index <= refined.speed_refinement.set_index * (1 + HINF_RTOL)


def test_a_finer_sweep_finds_nothing_above_the_set_index(refined, grid_design):
    """0.1 m/s over the top of the range (where the peaks are), exact norms: the refined
    design stays within the tolerance of its set's index; the grid design did not."""
    sweep = np.arange(54.0, 69.0 + 1e-9, 0.1)
    tolerance = 1 + passive_design.SPEED_REFINED_RTOL
    refined_norms, _ = sensitivity_norms(_plants(sweep), refined.compensator, method="exact")
    # the refinement's agreement (above), and a grid design that misses its peaks between
    # the U_i by more than that: optimisation effects, far above the norms' HINF_RTOL
    assert np.max(refined_norms) <= refined.speed_refinement.set_index * tolerance
    grid_norms, _ = sensitivity_norms(_plants(sweep), grid_design.compensator, method="exact")
    assert np.max(grid_norms) > grid_design.index * tolerance


def test_the_entry_round_trips_through_json(refined):
    data = json.loads(refined.model_dump_json())
    again = DesignEntry.model_validate_json(json.dumps(data))
    assert again.speed_refinement == refined.speed_refinement
    assert again == refined
    assert refined.certificate.passed
