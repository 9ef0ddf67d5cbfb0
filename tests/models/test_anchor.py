"""Compliant anchors: AnchorParameters, a deck file's [anchor], and the plant on
Mounting("anchor").

Each rack network's far side sits on an anchor mass m_a held by k_a = m_a omega_a^2 and
c_a = 2 zeta_a m_a omega_a to the inertial frame; the network senses y - x_a' and pushes the
anchor with -u. Checks derived here: without networks the anchors are free oscillators;
a rigid network carries its anchor along; statically the anchor spring is in series with
a rack spring; the two constructions of the plant agree; reversed wind is the mirrored deck.
"""

import math

import control
import numpy as np
import pytest
from numpy.testing import assert_allclose
from networks import static_network
from spectra import assert_same_spectrum

from models import (AnchorParameters, BridgeSection, ControlledSection, InvalidParameterError,
                    Mounting, closed_loop_poles, closed_loop_sensitivity_peak,
                    closed_loop_stiffness, default_anchor, divergence_speed,
                    frequency_response_exact, linearize, load_anchor, load_deck, load_deck_anchor,
                    load_section)
from models.plant import aeroelastic_model

BASE = BridgeSection().with_flaps(leading_edge_chord=1.2, trailing_edge_chord=1.9)
ANCHOR = AnchorParameters(mass=2500.0, frequency=0.6, damping_ratio=0.05)
ANCHORED = Mounting("anchor", anchor=ANCHOR)
GROUND = Mounting("ground")
R = 0.6  # pinion radius [m]
OMEGA = np.array([0.05, 0.3, 0.6, 0.9, 2.0, 7.0, 30.0, 120.0])


def response(plant, omega):
    """C (j w I - A)^-1 B + D, written here."""
    A, B, C, D = (np.asarray(m) for m in (plant.A, plant.B, plant.C, plant.D))
    eye = np.eye(A.shape[0])
    return np.array([C @ np.linalg.solve(1j * w * eye - A, B) + D for w in omega])


# --- parameters ----------------------------------------------------------------------------

def test_anchor_springs_and_dampers():
    # products of two or three doubles: three roundings and the literal's, < 4.5 eps = 1e-15
    assert ANCHOR.stiffness == pytest.approx(2500.0 * 0.36, rel=1e-15)
    assert ANCHOR.damping == pytest.approx(2.0 * 0.05 * 2500.0 * 0.6, rel=1e-15)


def test_default_anchor_is_a_tenth_of_the_deck_mass_at_the_heave_frequency():
    section = BridgeSection()
    anchor = default_anchor(section)
    # exact: 0.1 * 33600 rounds to 3360.0 and the other fields are copied
    assert anchor == AnchorParameters(mass=3360.0, frequency=0.427, damping_ratio=0.02)


@pytest.mark.parametrize("field, value, match", [
    ("mass", -1.0, r"^anchor\.mass must be finite and > 0 kg/m, got -1\.0$"),
    ("mass", 0.0, r"^anchor\.mass must be finite and > 0 kg/m, got 0\.0$"),
    ("mass", math.nan, r"^anchor\.mass must be finite and > 0 kg/m, got nan$"),
    ("mass", "3360", r"^anchor\.mass must be a real number in kg/m, got str '3360'$"),
    ("frequency", 0.0, r"^anchor\.frequency must be finite and > 0 rad/s, got 0\.0$"),
    ("frequency", math.inf, r"^anchor\.frequency must be finite and > 0 rad/s, got inf$"),
    ("damping_ratio", -0.01, r"^anchor\.damping_ratio must be finite and in \[0, 1\), got -0\.01$"),
    ("damping_ratio", 1.0, r"^anchor\.damping_ratio must be finite and in \[0, 1\), got 1\.0$"),
    ("damping_ratio", True, r"^anchor\.damping_ratio must be a real number, got bool True$"),
])
def test_bad_anchor_fields_are_named(field, value, match):
    fields = {"mass": 3360.0, "frequency": 0.427, "damping_ratio": 0.02, field: value}
    with pytest.raises(InvalidParameterError, match=match):
        AnchorParameters(**fields)


def test_a_section_carries_no_anchor():
    """Where the networks hang is the mounting's: a section's JSON has no "anchor", and a
    section table with one is refused (the key is named)."""
    assert set(BASE.to_json_dict()) == {"deck", "flaps"}
    assert BridgeSection.from_json_dict(BASE.to_json_dict()) == BASE
    with pytest.raises(InvalidParameterError, match=r"section: unknown key 'anchor'"):
        BridgeSection.from_json_dict({**BASE.to_json_dict(), "anchor": None})


def test_deck_file_anchor_is_the_deck_s_hardware(tmp_path):
    """akashi_anchored is akashi's section with the default anchor as its hardware."""
    assert load_deck("akashi_anchored") == BridgeSection()
    assert load_deck_anchor("akashi_anchored") == default_anchor(BridgeSection())
    assert load_deck_anchor("akashi") is None
    partial = tmp_path / "partial.toml"
    partial.write_text("[deck]\nmass = 40000.0\n[anchor]\ndamping_ratio = 0.1\n")
    # omitted anchor keys take default_anchor of the section read: 4000 kg/m, omega_h
    assert load_anchor(partial) == AnchorParameters(4000.0, 0.427, 0.1)
    assert load_section(partial) == BridgeSection().with_deck(mass=40000.0)


@pytest.mark.parametrize("text, match", [
    ("[anchor]\nmas = 3.0\n", r"\[anchor\]: unknown key 'mas' \(did you mean 'mass'\?\)"),
    ("[anchor]\nmass = -1.0\n", r"anchor\.mass must be finite and > 0 kg/m, got -1\.0"),
    ("[anchor]\ndamping_ratio = 1.5\n", r"anchor\.damping_ratio must be finite and in \[0, 1\)"),
    ("anchor = 3\n", r"\[anchor\] must be a table, got int"),
])
def test_bad_anchor_tables(tmp_path, text, match):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    for load in (load_section, load_anchor):   # the whole file is checked by either
        with pytest.raises(InvalidParameterError, match=match):
            load(path)


# --- the anchored plant --------------------------------------------------------------------

def test_anchor_coordinates_and_ports():
    m = aeroelastic_model(ControlledSection(BASE, pinion_radius=R, mounting=ANCHORED))
    assert m.coordinates == ("h", "alpha", "beta", "gamma", "anchor_le", "anchor_te")
    assert_allclose(m.port_velocity[:, 4:], -np.eye(2), rtol=0, atol=0)  # exact: entries 0, -1
    assert_allclose(m.port_force, m.port_velocity.T, rtol=0, atol=0)  # virtual work
    plant = linearize(ControlledSection(BASE, pinion_radius=R, mounting=ANCHORED), 30.0)
    assert plant.nstates == 16
    assert plant.state_labels[4:6] == ["anchor_le", "anchor_te"]
    assert plant.state_labels[10:12] == ["anchor_le_dot", "anchor_te_dot"]


def test_without_networks_the_anchors_are_free_oscillators():
    """Nothing connects an anchor to the deck until a network does: the open-loop spectrum
    is the anchorless plant's plus -zeta_a omega_a +/- j omega_a sqrt(1 - zeta_a^2) per anchor."""
    anchored = linearize(ControlledSection(BASE, pinion_radius=R, mounting=ANCHORED), 30.0).poles()
    bare = linearize(ControlledSection(BASE, pinion_radius=R, mounting=GROUND), 30.0).poles()
    zeta, omega = ANCHOR.damping_ratio, ANCHOR.frequency
    anchor_pole = complex(-zeta * omega, omega * math.sqrt(1.0 - zeta**2))
    expected = np.concatenate([bare, [anchor_pole, anchor_pole.conjugate()] * 2])
    # geev balances A first: Bauer-Fike on the balanced matrix, max_k eps ||A|| kappa_k, is
    # 3e-15 of the largest |eigenvalue| for both plants here; 1e-12 is 300 times that
    assert_same_spectrum(anchored, expected, rtol=1e-12)


def test_a_rigid_network_carries_its_anchor_with_the_rack():
    """Harmonic heave load at 0.3 rad/s: with a stiff spring (K = 1e9 N/m) in each network
    the anchor displacement equals the rack's to ~|k_a - m_a w^2 + j w c_a| / K ~ 1e-6; with
    a soft one (1 N/m) the anchor barely moves."""
    m = aeroelastic_model(ControlledSection(BASE, pinion_radius=R, mounting=ANCHORED))
    rack = m.port_velocity[:, :4]  # rack displacement of h, alpha, beta, gamma
    load = np.zeros(6)
    load[0] = 1.0e5  # N/m on heave

    def displacements(K):
        spring = static_network((0.0, 0.0), springs=(K, K))
        Z = closed_loop_stiffness(ControlledSection(BASE, pinion_radius=R, mounting=ANCHORED),
                                  spring, 20.0, [0.3])[0]
        q = np.linalg.solve(Z, load)
        return rack @ q[:4], q[4:]

    rack_motion, anchor_motion = displacements(1.0e9)
    # physics, not rounding: the anchor lags the rack by |k_a - m_a w^2 + j w c_a| / K = 7e-7
    # of it (the soft spring: K / |...| = 1.5e-3 of the rack's motion); eps cond(Z) is smaller
    assert np.abs(anchor_motion - rack_motion).max() < 1e-5 * np.abs(rack_motion).max()
    rack_motion, anchor_motion = displacements(1.0)
    assert np.abs(anchor_motion).max() < 1e-2 * np.abs(rack_motion).max()


@pytest.mark.parametrize("speed", [8.0, 45.0, 69.0])
def test_state_space_equals_frequency_domain_construction(speed):
    """As tests/models/test_plant.py for the anchored plant: quartic C in both forms."""
    plant = linearize(ControlledSection(BASE, pinion_radius=R, mounting=ANCHORED), speed)
    direct = frequency_response_exact(ControlledSection(BASE, pinion_radius=R, mounting=ANCHORED),
                                      speed, OMEGA, approximation="quartic")
    # both are backward-stable solves: Skeel's componentwise bound n eps |C||M^-1||M||M^-1 B|
    # (blind to the units' scaling, unlike cond(M) ~ 2e9) is below 1/300 of this tolerance
    # for both forms here
    assert_allclose(response(plant, OMEGA), direct, rtol=1e-9,
                    atol=1e-12 * np.abs(direct).max())
    # a model difference: Table 1's quartic is within 0.0022 of C, 0.15% of max |P| here
    exact = frequency_response_exact(ControlledSection(BASE, pinion_radius=R, mounting=ANCHORED),
                                     speed, OMEGA)
    assert np.abs(exact - direct).max() < 0.01 * np.abs(exact).max()  # as the bare plant
    # P(0) = 0 (velocity outputs); the zeros are structural (Skeel's bound is 0 at w = 0)
    assert np.abs(response(plant, [0.0])).max() <= 1e-12 * np.abs(direct).max()


@pytest.mark.parametrize("approximation", ["quartic", "exact"])
@pytest.mark.parametrize("K", [1.0e2, 1.0e3, 1.0e5])
def test_static_anchor_spring_is_in_series_with_the_rack_spring(approximation, K):
    """No air acts on the anchor, so statically x_a minimises the spring energy
    K (g q - x_a)^2 / 2 + k_a x_a^2 / 2 (g q the rack displacement): x_a = K g q / (K + k_a),
    leaving the energy of the rack spring K k_a / (K + k_a) on inertial ground."""
    anchored = divergence_speed(ControlledSection(BASE, pinion_radius=R, mounting=ANCHORED),
                                approximation=approximation, rack_stiffness=K)
    k_a = ANCHOR.stiffness
    series = divergence_speed(ControlledSection(BASE, pinion_radius=R, mounting=GROUND),
                              approximation=approximation,
                              rack_stiffness=K * k_a / (K + k_a))
    # two static eigenproblems whose entries agree to a few eps: each speed to eps (cond(K)
    # + kappa ||K^-1 Ks|| / mu) / 2 < 1.5e4 eps = 4e-12 here (kappa the eigenvalue's
    # condition number); 1e-9 is 250 times that
    assert anchored == pytest.approx(series, rel=1e-9)
    # and the anchor matters: the same spring on inertial ground gives another speed (4e-4 of
    # it at K = 100, 0.7 at K = 1e5), far beyond the agreement above
    direct = divergence_speed(ControlledSection(BASE, pinion_radius=R, mounting=GROUND),
                              approximation=approximation, rack_stiffness=K)
    assert abs(direct - anchored) > 1e-6 * anchored


def test_divergence_without_springs_ignores_the_anchor():
    # exact: without springs the stiffness is the structure's, the same computation
    assert (divergence_speed(ControlledSection(BASE, mounting=ANCHORED))
            == divergence_speed(ControlledSection(BASE)))


@pytest.mark.parametrize("speed", [20.0, 45.0])
def test_reversed_wind_is_the_hand_mirrored_deck_with_ports_and_anchors_swapped(speed):
    mirrored = BASE.mirrored()
    reversed_wind = linearize(ControlledSection(BASE, pinion_radius=R, mounting=ANCHORED,
                                                reverse_wind=True), speed)
    assert reversed_wind.state_labels == linearize(ControlledSection(BASE, pinion_radius=R,
                                                                      mounting=ANCHORED),
                                                    speed).state_labels
    by_hand = response(linearize(ControlledSection(mirrored, pinion_radius=R, mounting=ANCHORED),
                                 speed),
                       OMEGA)[:, ::-1, ::-1]
    # two backward-stable solves: Skeel's bound n eps |C||M^-1||M||M^-1 B| is below 1e-12 of
    # the largest entry for both; 1e-10 is a hundred times that
    assert np.abs(response(reversed_wind, OMEGA) - by_hand).max() <= 1e-10 * np.abs(by_hand).max()


def test_closed_loop_with_anchors_is_the_state_space_one():
    """closed_loop_sensitivity_peak (quartic) and closed_loop_poles against S = (I + P K)^-1
    of linearize's plant with a damper. The peak is shallow (1.001: ab13dd returns the value
    at omega = inf, 1, for it), so it is checked on the state space at the frequency returned
    and against a dense grid of it."""
    c = 2.0e4
    damper = static_network((c, c))
    plant = linearize(ControlledSection(BASE, pinion_radius=R, mounting=ANCHORED), 30.0)
    S = control.feedback(control.ss([], [], [], np.eye(2)), plant * (c * np.eye(2)))
    assert np.max(S.poles().real) < 0.0
    value, frequency = closed_loop_sensitivity_peak(ControlledSection(BASE, pinion_radius=R,
                                                                       mounting=ANCHORED), damper,
                                                     30.0, approximation="quartic")

    def sigma(omega):
        return np.linalg.svd(response(S, omega), compute_uv=False)[:, 0]

    # P by two constructions, each within Skeel's bound (< 1/300 of 1e-9, as above), through
    # S = (I + P K)^-1 with ||S|| = 1.001, which scales it by cond(I + P K) ~ 1
    assert value == pytest.approx(sigma([frequency])[0], rel=1e-9)
    # a grid stays below the peak polished to xatol 1e-10 w (second order, ~1e-20) up to
    # the same 1e-9 between the constructions
    assert value >= sigma(np.logspace(-3, 3, 4000)).max() * (1.0 - 1e-9)
    # Bauer-Fike after geev's balancing: eps ||A|| kappa_max is 2.6e-14 of the largest
    # |eigenvalue| for S's realisation; 1e-9 leaves the block form's own rounding room
    spectrum = closed_loop_poles(ControlledSection(BASE, pinion_radius=R, mounting=ANCHORED),
                                 damper, 30.0)
    assert_same_spectrum(spectrum, S.poles(), rtol=1e-9)
