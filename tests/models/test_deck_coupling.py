"""The "deck" coupling of models.plant: a network between the deck and its flap (a hinge impedance).

The network's far side is on the deck at the hinge, so it senses the flap's rotation relative
to the deck, y_l = -r beta', and exerts only the torque -r u on the flap. Checks derived here:
collocation, P(0) = 0, the damping a hinge damper gives a flap, the hinge-spring frequency
sqrt((K_beta + r^2 K) / I_beta), and divergence tending to that of the flap-locked plate.
"""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from models import (BridgeSection, ControlledSection, InvalidParameterError,
                    closed_loop_critical_speed_exact, closed_loop_poles, closed_loop_stiffness,
                    divergence_speed, first_unstable_speed, linearize, stiffness_with_rack_springs)
from models.plant import aeroelastic_model
from networks import static_network
from models import Mounting

HINGE = Mounting("hinge")

SECTION = BridgeSection()  # Akashi-Kaikyo deck with the paper's 1.5579 m flaps
R = 0.4868  # the paper's pinion radius [m]


def model(section=SECTION):
    return aeroelastic_model(ControlledSection(section, pinion_radius=R, mounting=HINGE))


def test_ports_sense_only_the_flap_and_are_collocated():
    m = model()
    assert m.dofs == ("h", "alpha", "beta", "gamma") and m.ports == ("le", "te")
    # exact: the entries are 0 and -r, copied
    assert_allclose(m.port_velocity, [[0.0, 0.0, -R, 0.0], [0.0, 0.0, 0.0, -R]], rtol=0, atol=0)
    assert_allclose(m.port_force, m.port_velocity.T, rtol=0, atol=0)


def test_velocity_outputs_give_zero_static_gain():
    """P(0) = C (-A)^-1 B = 0: the outputs are rates, and a constant force moves nothing."""
    plant = linearize(ControlledSection(SECTION, pinion_radius=R, mounting=HINGE), 20.0)
    A, B, C = (np.asarray(x) for x in (plant.A, plant.B, plant.C))
    static = C @ np.linalg.solve(-A, B)
    scale = np.abs(C @ np.linalg.solve(1j * 30.0 * np.eye(A.shape[0]) - A, B)).max()
    # structural zeros: Skeel's componentwise bound n eps |C||A^-1||A||A^-1 B| is 0 here
    assert np.abs(static).max() <= 1e-12 * scale


def damper(c):
    return static_network((c, c))


def test_a_hinge_damper_damps_the_flap_modes():
    """At 10 m/s the least damped mode is the TE flap's (30 rad/s, aerodynamic damping only):
    a damper c on each rack removes it from the top of the spectrum (measured: the spectral
    abscissa goes from -0.00138 to -0.00366 1/s, the pitch mode's). On a flap of inertia
    I_beta, a torque -r c (r beta') is a rotational damper r^2 c, decay rate r^2 c / (2 I_beta)."""
    speed, c = 10.0, 2.0e4
    open_loop = linearize(ControlledSection(SECTION, pinion_radius=R, mounting=HINGE),
                          speed).poles()
    closed = closed_loop_poles(ControlledSection(SECTION, pinion_radius=R, mounting=HINGE),
                               damper(c), speed)
    # physics (the docstring's 2.3e-3 1/s); the eigenvalues' rounding is ~1e-14 1/s
    assert closed.real.max() < open_loop.real.max() - 2e-3
    flap_modes = closed[np.abs(closed.imag) > 10.0]
    # within 2%: the flap's coupling to the deck and its aerodynamic damping
    assert_allclose(flap_modes.real, -R**2 * c / (2.0 * SECTION.inertia_beta), rtol=0.02)
    negative = closed_loop_poles(ControlledSection(SECTION, pinion_radius=R, mounting=HINGE),
                                 damper(-c), speed)
    assert negative.real.max() > 0.0  # an active "negative damper" destabilises


def test_a_rack_spring_is_a_hinge_spring_r2_k():
    K = 5.0e4  # N/m
    m = model()
    with_springs = stiffness_with_rack_springs(m, [K, 2 * K])
    added = np.diag([0.0, 0.0, R**2 * K, 2 * R**2 * K])
    # r^2 K in two roundings either side (associated differently), and one rounding of the
    # sum: within 2 eps r^2 K + eps (K_beta + r^2 K) <= 3 eps of the sum
    assert_allclose(with_springs, m.stiffness + added, rtol=3 * np.finfo(float).eps, atol=0)


def test_a_rack_spring_raises_the_flap_frequency_as_sqrt_k_beta_plus_r2_k():
    """With the deck locked the flap is a single oscillator, omega^2 = (K_beta + r^2 K) / I_beta.
    The deck is locked by making heave and pitch 1e4 times stiffer (omega 1e4 rad/s) and the
    air is removed; the flap frequency then differs from the locked one by ~(30/1e4)^2 times
    the inertial coupling, well below the 1e-6 asked."""
    K = 5.0e4  # N/m: r^2 K = 11.8 kN m vs K_beta = I_beta (30 rad/s)^2 = 156 kN m
    locked = SECTION.with_deck(heave_frequency=1.0e4, pitch_frequency=1.0e4, air_density=1e-12)
    spring = static_network((0.0, 0.0), springs=(K, K))
    poles = closed_loop_poles(ControlledSection(locked, pinion_radius=R, mounting=HINGE), spring,
                              10.0)
    flap = np.sort(np.abs(poles[(np.abs(poles.imag) > 10.0) & (np.abs(poles.imag) < 100.0)]))
    k_beta = SECTION.inertia_beta * SECTION.flaps.frequency**2
    expected = math.sqrt((k_beta + R**2 * K) / SECTION.inertia_beta)
    # the docstring's (30/1e4)^2 of inertial coupling and the air left (1e-12 of Table 2's)
    assert_allclose(flap, [expected] * 4, rtol=1e-6)  # both flaps, +/- j omega
    assert expected > SECTION.flaps.frequency * 1.03  # a rise the test resolves


def test_rack_springs_drive_divergence_to_the_flap_locked_plate():
    """K -> inf locks each flap to the deck: a flat plate, whose aerodynamic moment about
    mid-chord is pi rho U^2 b^2 C(0) alpha (exact C(0) = 1), so
    U_div -> sqrt(K_alpha / (pi rho b^2)) with K_alpha = I_alpha omega_alpha^2 of the whole
    assembly. The remaining error is O(1/K) (the hinge's aerodynamic stiffness over r^2 K)."""
    deck = SECTION.deck
    k_alpha = SECTION.inertia_alpha * deck.pitch_frequency**2
    plate = math.sqrt(k_alpha / (math.pi * deck.air_density * deck.half_chord**2))
    free = divergence_speed(ControlledSection(SECTION), approximation="exact")

    def speed(K):
        return divergence_speed(ControlledSection(SECTION, pinion_radius=R, mounting=HINGE),
                                approximation="exact", rack_stiffness=K)

    speeds = [speed(K) for K in (1e3, 1e6, 1e9, 1e12)]
    assert free < speeds[0] < speeds[1] < speeds[2] < speeds[3] < plate
    errors = [1.0 - u / plate for u in speeds[2:]]
    # the O(1/K) limit error, not rounding: eigvals on these matrices agrees with mpmath's
    # to the last digit, and 1 - u / plate rounds to eps / 7e-9 = 3e-8 of errors[1]; 1%
    # allows the ratio's O(1/K^2) remainder
    assert errors[1] < 1e-8
    assert errors[0] / errors[1] == pytest.approx(1e3, rel=0.01)  # O(1/K)


def test_rack_springs_must_be_one_per_port():
    with pytest.raises(InvalidParameterError,
                       match=r"springs must be 2 finite real numbers in N/m, one per port, "
                             r"got \[1\.0, 2\.0, 3\.0\]"):
        stiffness_with_rack_springs(model(), [1.0, 2.0, 3.0])


def test_closed_loop_critical_speed_with_a_hinge_damper():
    """The quartic-C crossing of closed_loop_poles, continued to the exact C(k): a neutral
    point of Z_cl near it (the quartic is within 0.5% of C(k)). A hinge damper leaves the
    deck's flutter (measured 51.30 m/s, 0.706 rad/s; open loop 51.29 m/s) about where it is:
    the flutter mode hardly moves the flaps relative to the deck."""
    network = damper(2.0e4)

    def spectrum(speed):
        return closed_loop_poles(ControlledSection(SECTION, pinion_radius=R, mounting=HINGE),
                                 network, speed)

    quartic = first_unstable_speed(spectrum, lower=5.0, upper=90.0, step=1.0)
    exact = closed_loop_critical_speed_exact(
        ControlledSection(SECTION, pinion_radius=R,
                          mounting=HINGE), network, start_speed=quartic.speed,
        start_frequency=quartic.frequency)
    assert quartic.frequency > 0.1  # flutter, not divergence
    # a model difference: the quartic is within 0.5% of C(k), so the crossing moves by less
    assert exact.speed == pytest.approx(quartic.speed, rel=0.005)
    Z = closed_loop_stiffness(ControlledSection(SECTION, pinion_radius=R, mounting=HINGE), network,
                              exact.speed, [exact.frequency])[0]
    scale = 1.0 / np.sqrt(np.diag(model().stiffness))
    singular = np.linalg.svd(scale[:, None] * Z * scale[None, :], compute_uv=False)
    # a root found to a relative step 1e-12, slope O(1) in the scaled Z: ~1e-12, plus the SVD's eps
    assert singular[-1] < 1e-9 * singular[0]
