"""models.plant_coefficients / state_matrix_coefficients: A(U) = A_0 + U A_1 + U^2 A_2 exactly.

The coefficients are a second assembly of the plant, in powers of U; here they are checked
against today's one-speed assembly (`linearize`, `state_matrix`, itself checked against the
dynamic-stiffness construction in tests/models/test_plant.py) at several speeds, on every
kind of deck: thin aerofoil, with a derivative table (Roger lags), each mounting (compliant
anchors and proof masses included), either wind direction.
"""


import numpy as np
import pytest

from models import (PAPER_MOUNTING, BridgeSection, ControlledSection, InvalidParameterError,
                    Mounting, WIND_DEGREE, linearize, load_deck, load_deck_anchor,
                    plant_coefficients, state_matrix, state_matrix_coefficients)
from models.plant import aeroelastic_model

SPEEDS = (0.7, 13.3, 51.2, 120.0)
EPS = np.finfo(float).eps


def _cases():
    akashi = BridgeSection().with_flaps(leading_edge_chord=1.1, trailing_edge_chord=1.9)
    tabulated = load_deck("greatbelt_tabulated")
    anchored, hardware = load_deck("akashi_anchored"), load_deck_anchor("akashi_anchored")
    for mounting in (PAPER_MOUNTING, Mounting("ground"), Mounting("hinge")):
        for reverse in (False, True):
            yield akashi, mounting, reverse
            yield tabulated, mounting, reverse
    for far_side in ("anchor", "proof"):
        for reverse in (False, True):
            yield anchored, Mounting(far_side, anchor=hardware), reverse


def _assert_sum_equals(coefficients, matrix, speed, model):
    """sum U^k A_k equals ``matrix``, the one-speed assembly of the same model, to rounding.

    Both assemblies form the velocity rows as (M + M_a)^-1 times a short sum of load terms;
    each such product is within (n + 3) eps ||(M + M_a)^-1|| ||F|| <= (n + 3) eps
    cond(M + M_a) ||A-row|| (Frobenius norms) of the exact one, and the sum of the
    WIND_DEGREE + 1 terms adds eps sum_k U^k ||A_k||. Twice that (two assemblies) bounds the
    difference on any IEEE-754 machine. With cond(M + M_a) ~ 8e4 (deck beside flaps) it is
    ~3e-10 relative: 1e6 times the difference seen here, and a wrong power of U in any
    block misses by a relative 1e-2 or more."""
    n = len(model.coordinates)
    total_mass = model.mass + model.aero.mass
    size = sum(speed**k * np.linalg.norm(A) for k, A in enumerate(coefficients))
    bound = 2 * (n + 3 + 1) * EPS * np.linalg.cond(total_mass, "fro") * size
    assert np.linalg.norm(sum(speed**k * A for k, A in enumerate(coefficients)) - matrix) \
        <= bound


@pytest.mark.parametrize("case", list(_cases()), ids=lambda c: f"{c[1].name}-{c[2]}")
def test_coefficients_give_the_plant_of_linearize(case):
    section, mounting, reverse = case
    poly = plant_coefficients(ControlledSection(section, pinion_radius=0.6, mounting=mounting,
                                                reverse_wind=reverse))
    assert len(poly.A) == WIND_DEGREE + 1
    for speed in SPEEDS:
        plant = linearize(ControlledSection(section, pinion_radius=0.6, mounting=mounting,
                                            reverse_wind=reverse), speed)
        _assert_sum_equals(poly.A, np.asarray(plant.A), speed,
                           aeroelastic_model(ControlledSection(section, pinion_radius=0.6,
                                                               mounting=mounting)))
        # B and C are the same arrays at every speed, from the same assembly
        np.testing.assert_array_equal(poly.B, np.asarray(plant.B))
        np.testing.assert_array_equal(poly.C, np.asarray(plant.C))


@pytest.mark.parametrize("case", list(_cases()), ids=lambda c: f"{c[1].name}-{c[2]}")
def test_displacement_is_the_integral_of_the_output(case):
    """C_d A(U) = C and C_d B = 0: y is the rate of C_d x, at every U."""
    section, mounting, reverse = case
    poly = plant_coefficients(ControlledSection(section, pinion_radius=0.6, mounting=mounting,
                                                reverse_wind=reverse))
    # C_d selects position states, C_d A(U) picks the velocity rows' identity block exactly
    # (products with 0 and 1 only), so equality holds to the last bit
    for speed in SPEEDS:
        np.testing.assert_array_equal(poly.displacement @ poly.state_matrix(speed), poly.C)
    np.testing.assert_array_equal(poly.displacement @ poly.B, 0.0)


@pytest.mark.parametrize("section", [BridgeSection(), BridgeSection().without_flaps(),
                                     load_deck("greatbelt_tabulated")],
                         ids=["akashi", "bare", "tabulated"])
def test_open_loop_coefficients_give_state_matrix(section):
    coefficients = state_matrix_coefficients(section)
    for speed in SPEEDS:
        _assert_sum_equals(coefficients, state_matrix(section, speed), speed,
                           aeroelastic_model(ControlledSection(section)))


@pytest.mark.parametrize("call, match", [
    (lambda: plant_coefficients(BridgeSection()),
     "^controlled: expected a models.ControlledSection, found BridgeSection$"),
    (lambda: plant_coefficients(ControlledSection(BridgeSection().without_flaps())),
     "no controller port"),
    (lambda: state_matrix_coefficients(None), "section must be a BridgeSection"),
])
def test_bad_input(call, match):
    with pytest.raises(InvalidParameterError, match=match):
        call()
