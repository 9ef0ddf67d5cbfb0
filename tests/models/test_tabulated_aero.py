"""The hybrid section with a flutter-derivative table (models.tabulated_aero and its uses).

The issue's requirement: a table of the flat plate's own derivatives reproduces today's
thin-aerofoil flutter speed of the same deck within 0.3%, by the frequency-domain route
(determinant iteration with the table) and by the rational one (the state space's fit).
"""

import dataclasses
import math

import numpy as np
import pytest

from models import (BridgeSection, ControlledSection, divergence_speed, flutter_point,
                    flutter_point_exact, frequency_response_exact, linearize, state_matrix)
from models.exceptions import OutsideTableError
from models.flutter_derivatives import (DERIVATIVE_NAMES, FlutterDerivativeTable,
                                        flat_plate_derivatives, flat_plate_table)
from models.parameters import AerodynamicParameters
from models.plant import aeroelastic_model, dynamic_stiffness
from models.tabulated_aero import HYBRID_ASSUMPTION, SCALE_FLOOR
from models.theodorsen import theodorsen
from models import PAPER_MOUNTING, Mounting

GROUND = Mounting("ground")

#: 50 rows over V_r 2..40: the rational fit follows the table's PCHIP interpolant to within
#: 2e-3 of each derivative's scale (asserted below).
PLATE = flat_plate_table(np.geomspace(2.0, 40.0, 50))


def _with_table(section: BridgeSection, table=PLATE) -> BridgeSection:
    return dataclasses.replace(section, aerodynamics=AerodynamicParameters(table))


@pytest.fixture(scope="module")
def flutter_points():
    """(thin aerofoil, with the flat plate's table) x (state space, frequency domain), for the
    bare deck and the deck with free flaps, with and without structural damping."""
    damped = BridgeSection().with_deck(heave_damping_ratio=0.005, pitch_damping_ratio=0.005)
    points = {}
    for name, base in (("bare", BridgeSection().without_flaps()), ("flaps", BridgeSection()),
                       ("damped", damped.without_flaps())):
        for kind, section in (("plate", base), ("table", _with_table(base))):
            rational = flutter_point(section)
            points[name, kind] = (rational, flutter_point_exact(section, initial=rational))
    return points


@pytest.mark.parametrize("name", ["bare", "flaps", "damped"])
def test_flat_plate_table_reproduces_the_thin_aerofoil_flutter_speed(flutter_points, name):
    (plate_ss, plate_fd), (table_ss, table_fd) = flutter_points[name, "plate"], \
        flutter_points[name, "table"]
    # the 0.3%: the table's interpolation and fit errors (< 2e-3 of each derivative's
    # scale, test_fit_error_is_small_and_stated) move the loads, hence the speed, by less
    assert table_fd.speed == pytest.approx(plate_fd.speed, rel=3e-3)
    assert table_ss.speed == pytest.approx(plate_ss.speed, rel=3e-3)
    assert table_fd.frequency == pytest.approx(plate_fd.frequency, rel=3e-3)
    # the two routes on the table agree as the quartic and the exact C do (0.1%, paper deck)
    assert table_ss.speed == pytest.approx(table_fd.speed, rel=1e-3)


def test_structural_damping_enters_the_frequency_domain_flutter_speed(flutter_points):
    """Damping ratios of 0.5% raise the table's frequency-domain flutter speed, and by as much
    as they raise the thin-aerofoil one (the same structural Z in both)."""
    bare, damped = flutter_points["bare", "table"][1], flutter_points["damped", "table"][1]
    assert damped.speed > bare.speed + 0.1
    plate_rise = (flutter_points["damped", "plate"][1].speed
                  - flutter_points["bare", "plate"][1].speed)
    # both rises are differences of two 0.3%-agreeing speeds ~51 m/s: within 2 * 0.3% of 51
    assert damped.speed - bare.speed == pytest.approx(plate_rise, abs=2 * 3e-3 * 51.3)


def test_fit_error_is_small_and_stated():
    loads = aeroelastic_model(ControlledSection(_with_table(BridgeSection()))).deck_loads
    assert set(loads.fit_errors) == {"H1", "H2", "H3", "H4", "A1", "A2", "A3", "A4"}
    assert loads.fit_error < 2e-3  # the fit's bound for PLATE (its comment), not rounding
    # the rows are among the fit's points: there the error cannot exceed the stated one
    scale = np.abs(PLATE.values).max(axis=0)
    scale = np.maximum(scale, SCALE_FLOOR * scale.max())
    at_rows = np.abs(loads.rational_derivatives(PLATE.reduced_velocity) - PLATE.values) / scale
    # (1e-15: the stated error is this O(1) quotient, perhaps evaluated in another order)
    assert np.all(at_rows.max(axis=0) <= np.array(list(loads.fit_errors.values())) + 1e-15)
    assert loads.lag_terms == 3 and np.all(loads.fit.lags > 0.0)


def test_hybrid_equals_thin_aerofoil_at_the_table_rows():
    """In the frequency domain, at a row's reduced velocity the interpolant is the data, so the
    whole 4x4 dynamic stiffness (flap terms thin-aerofoil in both) is today's model's."""
    section = BridgeSection()
    plate = aeroelastic_model(ControlledSection(section))
    table = aeroelastic_model(ControlledSection(_with_table(section)))
    b, U = section.deck.half_chord, 40.0
    for v in PLATE.reduced_velocity[::7]:
        omega = math.pi * U / (b * v)
        C = theodorsen(omega * b / U)
        expected = dynamic_stiffness(plate, U, omega, C)
        # identical loads up to the rounding of two evaluations of the closed form
        np.testing.assert_allclose(dynamic_stiffness(table, U, omega, C), expected,
                                   rtol=1e-11, atol=1e-11 * np.abs(expected).max())


@pytest.mark.parametrize("mounting, reverse", [(PAPER_MOUNTING, False), (GROUND, False),
                                               (GROUND, True)])
def test_state_space_is_the_rational_frequency_response(mounting, reverse):
    """linearize's plant (quartic plate + Roger lags) equals the "quartic" frequency-domain
    formula, which evaluates TabulatedDeckLoads.rational_matrix: two constructions."""
    section = _with_table(BridgeSection())
    omega = np.array([0.2, 0.7, 1.5, 4.0, 30.0])
    plant = linearize(ControlledSection(section, mounting=mounting, reverse_wind=reverse), 45.0)
    response = np.array([plant(1j * w) for w in omega])
    if reverse:  # the reversed plant of the deck is the plant of the mirrored deck
        mirrored = linearize(ControlledSection(section.mirrored(), mounting=mounting), 45.0)
        expected = np.array([mirrored(1j * w)[::-1, ::-1] for w in omega])
    else:
        expected = frequency_response_exact(ControlledSection(section, mounting=mounting), 45.0,
                                            omega,
                                            approximation="quartic")
    # backward-stable solves of size <= 22 in each: Skeel's componentwise bound
    # n eps |C||M^-1||M||M^-1 B| (blind to the states' scaling over ~6 decades) is below
    # 1/4000 of this tolerance for every form here
    np.testing.assert_allclose(response, expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())
    labels = plant.state_labels
    assert labels[-6:] == ["deck_lag_1_h", "deck_lag_1_alpha", "deck_lag_2_h",
                           "deck_lag_2_alpha", "deck_lag_3_h", "deck_lag_3_alpha"]


def test_outside_the_table_the_rational_fit_is_assumed():
    loads = aeroelastic_model(ControlledSection(_with_table(BridgeSection()))).deck_loads
    U, b = 40.0, 15.0
    outside = math.pi * U / (b * 50.0)   # V_r = 50 > 40
    np.testing.assert_array_equal(loads.matrix(U, outside), loads.rational_matrix(U, outside))
    inside = math.pi * U / (b * 10.0)
    assert not np.array_equal(loads.matrix(U, inside), loads.rational_matrix(U, inside))
    np.testing.assert_array_equal(loads.matrix(U, -inside), np.conj(loads.matrix(U, inside)))


def test_flutter_outside_the_table_is_refused():
    """The paper deck flutters at V_r ~ 15; a table over 2..10 cannot give its speed."""
    section = _with_table(BridgeSection().without_flaps(),
                          flat_plate_table(np.geomspace(2.0, 10.0, 20)))
    with pytest.raises(OutsideTableError, match=r"reduced velocity 15\.\d+, outside the "
                                                r"flutter-derivative table's range \[2, 10\]"):
        flutter_point_exact(section)


def test_divergence_of_a_bare_table_deck_is_one_number():
    """omega = 0 is beyond every table: both approximations take the fit's static block, so on
    the bare deck (no thin-aerofoil term left) they agree to rounding, and near the plate's."""
    section = _with_table(BridgeSection().without_flaps())
    quartic = divergence_speed(ControlledSection(section))
    # exact: the same matrices in both (C(0) multiplies only thin-aerofoil terms, none here),
    # so the same eigenvalue computation
    assert divergence_speed(ControlledSection(section), approximation="exact") == quartic
    # the fit's static limit is an extrapolation beyond V_r = 40: within 0.5% (C's quartic)
    bare = ControlledSection(BridgeSection().without_flaps())
    assert quartic == pytest.approx(divergence_speed(bare), rel=5e-3)


def test_state_matrix_grows_by_two_states_per_lag():
    plain = state_matrix(BridgeSection(), 30.0)
    hybrid = state_matrix(_with_table(BridgeSection()), 30.0)
    assert hybrid.shape[0] == plain.shape[0] + 2 * 3


def test_section_json_states_the_assumption_and_round_trips():
    section = _with_table(BridgeSection())
    data = section.to_json_dict()
    assert data["aerodynamics"]["assumption"] == HYBRID_ASSUMPTION
    assert BridgeSection.from_json_dict(data) == section
    assert "aerodynamics" not in BridgeSection().to_json_dict()


def test_a_non_flat_table_gives_no_spurious_flap_flutter():
    """A table unlike the flat plate (H1 x0.8, H3 x1.2, A1 x1.1, A2 + 0.03 V_r: a bluffer,
    torsionally less damped section), over V_r 1..16: the free flaps' 30 rad/s modes, which
    see the fit beyond the table (V_r ~ 0.4), stay stable, and the deck flutters in its own
    mode by both routes."""
    v = np.linspace(1.0, 16.0, 16)
    d = flat_plate_derivatives(v)
    d[:, 0] *= 0.8
    d[:, 2] *= 1.2
    d[:, 4] *= 1.1
    d[:, 5] += 0.03 * v
    table = FlutterDerivativeTable(reduced_velocity=v, source="test",
                                   **{n: d[:, j] for j, n in enumerate(DERIVATIVE_NAMES)})
    section = _with_table(BridgeSection(), table)
    loads = aeroelastic_model(ControlledSection(section)).deck_loads
    assert np.all(loads.fit.coefficients[1:3] == 0.0) and loads.fit_error < 0.1
    rational = flutter_point(section)
    exact = flutter_point_exact(section, initial=rational)
    assert rational.frequency < 2.0 and exact.frequency < 2.0   # the deck's mode, not a flap's
    # U_f^2 scales the loads: a relative load error e (at most the fit error) moves U_f by ~e/2
    assert rational.speed == pytest.approx(exact.speed, rel=loads.fit_error)
