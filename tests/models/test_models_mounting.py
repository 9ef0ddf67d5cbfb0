"""models.Mounting: one validated value for where each network's far side is attached.

One test per rule of `Mounting.__post_init__` (each combination that the old coupling string
and `BridgeSection.anchor` let one build and that failed deep inside, or not at all), the
names, and the mountings the plant builds from it (ports, coordinates, forces).
"""

import numpy as np
import pytest

from models import (FAR_SIDES, MASS_FAR_SIDES, MOUNTING_NAMES, PAPER_MOUNTING, BridgeSection,
                    ControlledSection, InvalidParameterError, Mounting, default_anchor, linearize)
from models.plant import aeroelastic_model

ANCHOR = default_anchor(BridgeSection())


def test_far_sides_and_names():
    assert FAR_SIDES == ("ground", "hinge", "anchor", "proof")
    assert MASS_FAR_SIDES == ("anchor", "proof")
    assert MOUNTING_NAMES == ("paper", "ground", "hinge", "anchor", "proof")
    mountings = [PAPER_MOUNTING, Mounting("ground"), Mounting("hinge"),
                 Mounting("anchor", anchor=ANCHOR), Mounting("proof", anchor=ANCHOR)]
    assert tuple(m.name for m in mountings) == MOUNTING_NAMES
    assert [m.has_mass for m in mountings] == [False, False, False, True, True]
    assert [m.is_proof_mass for m in mountings] == [False, False, False, False, True]
    assert [m.senses_pivot for m in mountings] == [True, True, False, True, True]
    assert PAPER_MOUNTING == Mounting("ground", deck_reaction=False)
    # frozen and hashable: the models cache their matrices by it
    assert len({Mounting("ground"), Mounting("ground"), PAPER_MOUNTING}) == 2
    with pytest.raises(AttributeError):
        PAPER_MOUNTING.far_side = "hinge"


@pytest.mark.parametrize("far_side, shown", [("grounded", "str 'grounded'"),
                                             ("deck", "str 'deck'"), ("Ground", "str 'Ground'"),
                                             (None, "NoneType None"), (1, "int 1")])
def test_far_side_must_be_one_of_the_far_sides(far_side, shown):
    with pytest.raises(InvalidParameterError,
                       match=rf"^mounting\.far_side: expected one of \('ground', 'hinge', "
                             rf"'anchor', 'proof'\), found {shown}$"):
        Mounting(far_side)


@pytest.mark.parametrize("value, shown", [(1, "int 1"), ("no", "str 'no'"),
                                          (None, "NoneType None")])
def test_deck_reaction_must_be_a_bool(value, shown):
    with pytest.raises(InvalidParameterError,
                       match=rf"^mounting\.deck_reaction: expected a bool, found {shown}$"):
        Mounting("ground", deck_reaction=value)
    # a numpy bool is a bool, stored as one
    assert Mounting("ground", deck_reaction=np.bool_(False)) == PAPER_MOUNTING
    assert type(Mounting("ground", deck_reaction=np.bool_(True)).deck_reaction) is bool


@pytest.mark.parametrize("far_side, anchor", [("hinge", None), ("anchor", ANCHOR),
                                              ("proof", ANCHOR)])
def test_only_the_ground_can_leave_the_deck_reaction_out(far_side, anchor):
    """The old Conventions("physical", "paper", "compliant") and an anchored section with the
    "paper" coupling: a torque-only network on a mass or across the hinge."""
    with pytest.raises(InvalidParameterError,
                       match=rf"^mounting\.deck_reaction: expected True with far side "
                             rf"'{far_side}' .*found False$"):
        Mounting(far_side, deck_reaction=False, anchor=anchor)


@pytest.mark.parametrize("far_side", MASS_FAR_SIDES)
def test_a_mass_needs_its_parameters(far_side):
    with pytest.raises(InvalidParameterError,
                       match=rf"^mounting\.anchor: expected AnchorParameters .* with far side "
                             rf"'{far_side}', found None$"):
        Mounting(far_side)


@pytest.mark.parametrize("anchor, shown", [({"mass": 1.0}, "dict"), (3360.0, "float")])
def test_a_mass_s_parameters_must_be_anchor_parameters(anchor, shown):
    with pytest.raises(InvalidParameterError,
                       match=rf"^mounting\.anchor: expected AnchorParameters, found {shown}$"):
        Mounting("anchor", anchor=anchor)


@pytest.mark.parametrize("far_side, deck_reaction", [("ground", False), ("ground", True),
                                                     ("hinge", True)])
def test_no_mass_parameters_without_a_mass(far_side, deck_reaction):
    """The old anchored section with the "deck" coupling: a hinge network on an anchor."""
    with pytest.raises(InvalidParameterError,
                       match=rf"^mounting\.anchor: expected None with far side '{far_side}' "
                             rf".*found AnchorParameters\(mass=3360\.0"):
        Mounting(far_side, deck_reaction=deck_reaction, anchor=ANCHOR)


def test_each_mounting_s_ports():
    """G = dy/dq' and B_u per mounting (models.plant's docstring), on the paper's deck: the
    paper's B_u is the flap torque alone, every other mounting's is G^T; the hinge senses no
    pivot motion; a mass adds its coordinate with -1 in its own port's row."""
    section = BridgeSection()
    b, c_l, c_t = section.deck.half_chord, section.le_hinge, section.te_hinge
    r = 0.5
    pivot = np.array([[1.0, c_l * b, -r, 0.0], [1.0, c_t * b, 0.0, -r]])
    hinge = np.array([[0.0, 0.0, -r, 0.0], [0.0, 0.0, 0.0, -r]])
    torque = np.array([[0.0, 0.0], [0.0, 0.0], [-r, 0.0], [0.0, -r]])
    expected = {"paper": (pivot, torque), "ground": (pivot, pivot.T), "hinge": (hinge, hinge.T)}
    for mounting in (PAPER_MOUNTING, Mounting("ground"), Mounting("hinge")):
        model = aeroelastic_model(ControlledSection(section, pinion_radius=r, mounting=mounting))
        G, B_u = expected[mounting.name]
        # exact: products of the literals with 1, 0 and -1 only (c b rounds the same way)
        np.testing.assert_array_equal(model.port_velocity, G)
        np.testing.assert_array_equal(model.port_force, B_u)
    for far_side in MASS_FAR_SIDES:
        model = aeroelastic_model(ControlledSection(section, pinion_radius=r,
                                                    mounting=Mounting(far_side, anchor=ANCHOR)))
        assert model.anchors == ("anchor_le", "anchor_te")
        G = np.hstack([pivot, -np.eye(2)])
        np.testing.assert_array_equal(model.port_velocity, G)
        np.testing.assert_array_equal(model.port_force, G.T)
