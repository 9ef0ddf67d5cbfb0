"""models.ControlledSection: the section with its hardware, one validated value.

One test per field's rule (a typed error naming the field, what was expected and what was
found), the defaults, that every function that does not build the reverse wind refuses it
rather than answer for the front wind, and that the object is the only signature (a bare
section is refused by name).
"""

import dataclasses
import math

import numpy as np
import pytest

from models import (DEFAULT_PINION_RADIUS, PAPER_MOUNTING, BridgeSection, ControlledSection,
                    InvalidParameterError, Mounting, closed_loop_poles,
                    closed_loop_sensitivity_peak, closed_loop_stiffness, default_anchor,
                    divergence_speed, frequency_response_exact, linearize, open_loop_model,
                    plant_coefficients, tmd_model)
from models.buffeting import buffeting_rms_rational
from models.plant import aeroelastic_model
from tests.models.networks import static_network

SECTION = BridgeSection()


def test_defaults_are_the_papers():
    controlled = ControlledSection(SECTION)
    assert controlled.mounting == PAPER_MOUNTING
    assert controlled.pinion_radius == DEFAULT_PINION_RADIUS == 0.4868  # paper, Section 4
    assert controlled.reverse_wind is False
    # frozen and hashable, like its parts
    assert len({ControlledSection(SECTION), ControlledSection(SECTION, pinion_radius=0.4868),
                ControlledSection(SECTION, reverse_wind=True)}) == 2
    with pytest.raises(dataclasses.FrozenInstanceError):
        controlled.pinion_radius = 1.0


def test_values_are_stored_as_the_physics_uses_them():
    controlled = ControlledSection(SECTION, pinion_radius=np.float32(0.5),
                                   reverse_wind=np.bool_(True))
    assert type(controlled.pinion_radius) is float and controlled.pinion_radius == 0.5
    assert controlled.reverse_wind is True
    assert type(ControlledSection(SECTION, pinion_radius=1).pinion_radius) is float


@pytest.mark.parametrize("section, shown", [("akashi", "str"), (None, "NoneType"),
                                            (Mounting("ground"), "Mounting")])
def test_section_must_be_a_bridge_section(section, shown):
    with pytest.raises(InvalidParameterError,
                       match=rf"^controlled\.section: expected a models\.BridgeSection, "
                             rf"found {shown}$"):
        ControlledSection(section)


@pytest.mark.parametrize("mounting, shown", [
    ("paper", "str 'paper'"), ("grounded", "str 'grounded'"), (None, "NoneType None"),
    (default_anchor(SECTION), r"AnchorParameters AnchorParameters\(mass=3360\.0.*\)")])
def test_mounting_must_be_a_mounting(mounting, shown):
    with pytest.raises(InvalidParameterError,
                       match=rf"^controlled\.mounting: expected a models\.Mounting, "
                             rf"found {shown}$"):
        ControlledSection(SECTION, mounting=mounting)


@pytest.mark.parametrize("radius, match", [
    (0.0, r"^controlled\.pinion_radius must be finite and > 0 m, got 0\.0$"),
    (-1.0, r"^controlled\.pinion_radius must be finite and > 0 m, got -1\.0$"),
    (math.inf, r"^controlled\.pinion_radius must be finite and > 0 m, got inf$"),
    (math.nan, r"^controlled\.pinion_radius must be finite and > 0 m, got nan$"),
    ("0.4", r"^controlled\.pinion_radius must be a real number in m, got str '0\.4'$"),
    (True, r"^controlled\.pinion_radius must be a real number in m, got bool True$"),
])
def test_pinion_radius_must_be_positive_and_finite(radius, match):
    with pytest.raises(InvalidParameterError, match=match):
        ControlledSection(SECTION, pinion_radius=radius)


@pytest.mark.parametrize("value, shown", [(1, "int 1"), ("yes", "str 'yes'"),
                                          (None, "NoneType None")])
def test_reverse_wind_must_be_a_bool(value, shown):
    with pytest.raises(InvalidParameterError,
                       match=rf"^controlled\.reverse_wind: expected a bool, found {shown}$"):
        ControlledSection(SECTION, reverse_wind=value)


NETWORK = static_network((1.0e4, 1.0e4))
PROOF = Mounting("proof", anchor=default_anchor(SECTION))
FRONT_ONLY = {
    "aeroelastic_model": lambda c: aeroelastic_model(c),
    "open_loop_model": lambda c: open_loop_model(c),
    "frequency_response_exact": lambda c: frequency_response_exact(c, 30.0, [1.0]),
    "divergence_speed": lambda c: divergence_speed(c),
    "closed_loop_stiffness": lambda c: closed_loop_stiffness(c, NETWORK, 30.0, [1.0]),
    "closed_loop_sensitivity_peak": lambda c: closed_loop_sensitivity_peak(c, NETWORK, 30.0),
    "the buffeting responses": lambda c: buffeting_rms_rational(c, 30.0),
    "the TMD models": lambda c: tmd_model(c, flaps="free"),
}


@pytest.mark.parametrize("name", sorted(FRONT_ONLY))
def test_functions_for_the_front_wind_refuse_the_reverse_wind(name):
    reverse = ControlledSection(SECTION, mounting=PROOF, reverse_wind=True)
    with pytest.raises(InvalidParameterError,
                       match=rf"^controlled\.reverse_wind: expected False \({name} is for the "
                             rf"wind from the front only; .*\), found True$"):
        FRONT_ONLY[name](reverse)
    FRONT_ONLY[name](dataclasses.replace(reverse, reverse_wind=False))  # the front wind works


@pytest.mark.parametrize("call", [
    lambda s: linearize(s, 30.0), lambda s: plant_coefficients(s),
    lambda s: closed_loop_poles(s, NETWORK, 30.0), lambda s: divergence_speed(s),
    lambda s: closed_loop_stiffness(s, NETWORK, 30.0, [1.0]),
    lambda s: buffeting_rms_rational(s, 30.0), lambda s: tmd_model(s, flaps="free"),
])
def test_a_bare_section_is_refused_by_name(call):
    with pytest.raises(InvalidParameterError,
                       match=r"^controlled: expected a models\.ControlledSection, "
                             r"found BridgeSection$"):
        call(SECTION)


def test_reverse_wind_is_built_where_offered():
    """The three functions that build the reverse wind give the mirrored deck's plant: on the
    paper's symmetric deck with equal flaps, the same spectrum (the mirror is a similarity)."""
    forward = ControlledSection(SECTION, mounting=Mounting("ground"))
    reverse = dataclasses.replace(forward, reverse_wind=True)
    network = static_network((2e4, 2e4), springs=(3e3, 3e3))
    for build in (lambda c: np.linalg.eigvals(linearize(c, 40.0).A),
                  lambda c: np.linalg.eigvals(plant_coefficients(c).state_matrix(40.0)),
                  lambda c: closed_loop_poles(c, network, 40.0)):
        a, b = np.sort_complex(build(forward)), np.sort_complex(build(reverse))
        # eigenvalues of similar matrices of norm ~1e3, to a few hundred epsilon of that norm
        np.testing.assert_allclose(b, a, rtol=1e-9, atol=1e-9)
