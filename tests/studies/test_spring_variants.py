"""The designs with springs to ground of the design studies (studies.passive_design).

At the paper's chord and r = 1 m, first order, on the paper's U_i = 4..69 m/s (the physics
depends on the top speed, so the speeds are not reduced): the physically consistent model has
a certified design with pitch support share <= 0.1, stable with the quartic and the exact C;
the paper's model with the exact C has none (a spring cannot help there); the compliant
anchor and the deck-mounted networks meet only lower top speeds (the critical-speed search's),
with the static evidence recorded.
"""

from __future__ import annotations

import dataclasses
import json

import pytest

from models import ControlledSection, divergence_speed
from studies import passive_design
from studies.designs import Conventions, base_section, design_section, support_shares
from studies.records import DesignEntry, SupportShares
from synth.certify.norms import HINF_RTOL
from models import PAPER_MOUNTING, Mounting

GROUND = Mounting("ground")

PARAMS = {"flap_chord": 1.5579, "pinion_radius": 1.0}
CFG = passive_design.Config(order=1, spring_search=False, gamma_rtol=1e-3, max_iter=20)
#: The conventions of each spring variant, by its label (VariantKey.label).
CONVENTIONS = {key.label: key.conventions for key in passive_design.SPRING_VARIANTS}


@pytest.fixture(scope="module")
def variants():
    return {name: passive_design.spring_variant(CFG, PARAMS, conventions, None)
            for name, conventions in CONVENTIONS.items()}


def test_physically_consistent_model_has_a_certified_design_within_the_support_share(variants):
    entry = variants["inertia=physical,mounting=ground,springs"]
    assert isinstance(entry, DesignEntry)
    springs = entry.springs
    assert entry.certificate.passed and entry.evaluation.stable
    assert springs.top_speed == 69.0 and springs.evidence is None
    assert entry.evaluation.critical.speed > 69.0
    exact = entry.evaluation.exact_theodorsen
    assert exact.stable and exact.critical.speed > 69.0
    # springs kept <= max_spring exactly; the share is computed back from them (a few
    # roundings, far inside 1e-9)
    assert springs.support_shares.pitch <= CFG.max_support_share * (1 + 1e-9)
    assert max(springs.spring_stiffness) <= springs.max_spring_stiffness
    # the shares are what the springs add: recomputed from the model's matrices
    section = design_section(base_section(None), PARAMS["flap_chord"],
                             Conventions("physical", "ground"))
    assert support_shares(section, springs.spring_stiffness, 1.0, GROUND) == \
        pytest.approx(springs.support_shares.model_dump(), rel=1e-12)
    # without springs that deck diverges below the top speed; the springs lift it
    assert divergence_speed(ControlledSection(section)) < 69.0 < springs.divergence_speed
    assert springs.divergence_speed == pytest.approx(entry.evaluation.critical.speed, rel=1e-6)
    assert springs.flutter_speed is None or springs.flutter_speed > springs.divergence_speed


def test_paper_model_with_exact_c_has_no_stable_design_and_springs_lower_divergence(variants):
    entry = variants["inertia=paper,mounting=paper,springs"]
    assert isinstance(entry, DesignEntry)
    assert entry.evaluation.stable                     # quartic C: stable at every U_i
    assert not entry.evaluation.exact_theodorsen.stable
    assert entry.evaluation.exact_theodorsen.critical.speed < 69.0
    assert entry.springs.support_shares == SupportShares(pitch=0.0, heave=0.0)
    section = design_section(base_section(None), PARAMS["flap_chord"], Conventions())
    free = divergence_speed(ControlledSection(section), approximation="exact")
    assert free < 69.0
    assert divergence_speed(ControlledSection(section, pinion_radius=1.0, mounting=PAPER_MOUNTING),
                            approximation="exact", rack_stiffness=1e3) < free


@pytest.mark.parametrize("name", ["inertia=physical,mounting=anchor,springs",
                                  "inertia=physical,mounting=hinge,springs"])
def test_other_mountings_meet_a_lower_top_speed_with_the_static_evidence(variants, name):
    """Below 69 m/s, at the top speed of the critical-speed search (studies.top_speed): the
    design's U_i are those below it plus it, the design is certified and stable there, and
    the search says what limits it, its first failure within its resolution above."""
    entry = variants[name]
    assert isinstance(entry, DesignEntry)
    springs, search = entry.springs, entry.springs.top_speed_search
    assert springs.top_speed < 69.0 and springs.evidence is not None
    assert search.top_speed == springs.top_speed
    assert entry.certificate.passed and entry.evaluation.stable
    assert entry.evaluation.wind_speeds == tuple(
        u for u in CFG.speeds if u < springs.top_speed) + (springs.top_speed,)
    assert entry.evaluation.critical.speed > springs.top_speed
    assert search.limited_by in ("phase1", "static_divergence") and search.limit
    assert springs.top_speed < search.first_failure <= springs.top_speed + search.resolution
    failures = [t.top_speed for t in search.trials if not t.stabilizes]
    assert min(failures) == search.first_failure


def test_a_design_with_springs_round_trips_through_json(variants):
    entry = variants["inertia=physical,mounting=ground,springs"]
    data = json.loads(entry.model_dump_json())
    assert set(data["springs"]) >= {"spring_stiffness", "support_shares", "divergence_speed",
                                    "flutter_speed", "top_speed", "max_spring_stiffness"}
    assert set(data["evaluation"]["exact_theodorsen"]) >= {"index", "stable", "critical"}
    again = DesignEntry.model_validate_json(json.dumps(data))
    assert again == entry
    deck = variants["inertia=physical,mounting=hinge,springs"]
    assert DesignEntry.model_validate_json(deck.model_dump_json()) == deck


def test_the_geometry_search_of_a_spring_design_is_no_worse_than_its_grid(variants):
    """spring_search: grid (chords 1.5579 and 2 m, r 0.5 and 1 m) then refinement; the
    headline-geometry design (1.5579 m, 1 m) is a grid point, so the search ends no worse."""
    cfg = dataclasses.replace(CFG, spring_search=True, flap_chords=(1.5579, 2.0),
                              pinion_radii=(0.5, 1.0), refine_xatol=0.1,
                              grid_gamma_rtol=1e-2, grid_max_iter=10)
    name = "inertia=physical,mounting=ground,springs"
    entry = passive_design.spring_variant(cfg, PARAMS, CONVENTIONS[name], None)
    assert isinstance(entry, DesignEntry) and entry.refinement is not None
    assert entry.refinement.solves >= 4
    # the refinement keeps its best, started from the grid's; the two indices are
    # hinf_norm values by two paths, each to HINF_RTOL
    assert entry.index <= entry.refinement.grid_index * (1 + HINF_RTOL)
    # the variant's design at the headline geometry stopped at gamma_rtol (1e-3), the
    # search's grid loops at grid_gamma_rtol (1e-2) before refining: 1e-3 is that stop
    assert entry.index <= variants[name].index * (1 + 1e-3)
    assert entry.pinion_radius <= cfg.headline_bound
    assert entry.springs.support_shares.pitch <= cfg.max_support_share * (1 + 1e-9)  # above
    assert entry.evaluation.exact_theodorsen.stable


def test_a_study_makes_the_spring_variants_it_names_and_refuses_others():
    from studies.exceptions import InvalidConfigError
    from studies.passive_design.variants import spring_variants_of

    keys = passive_design.SPRING_VARIANTS
    assert spring_variants_of(CFG) == keys
    chosen = dataclasses.replace(CFG, spring_variants=(keys[2].label, keys[0].label))
    assert spring_variants_of(chosen) == (keys[0], keys[2])      # in SPRING_VARIANTS's order
    bad = dataclasses.replace(CFG, spring_variants=("springs on the moon",))
    with pytest.raises(InvalidConfigError, match="spring_variants: expected labels among"):
        spring_variants_of(bad)
    with pytest.raises(InvalidConfigError, match="spring_variants"):    # before any design
        passive_design.run(bad)
