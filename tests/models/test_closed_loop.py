"""Tests of models/closed_loop.py: the loop u = -K y closed by networks given as LTI objects.

Expected values come from elsewhere: python-control on the state space of models.linearize
with a realisation of the network written here, the open-loop exact-C flutter point, the
divergence speed, and Z_cl assembled here from the plant's matrices.
"""

import math

import control
import numpy as np
import pytest
from numpy.testing import assert_allclose

from models import (BridgeSection, ControlledSection, FlutterPoint, InvalidParameterError,
                    NetworkAdmittance, closed_loop_critical_speed_exact,
                    closed_loop_sensitivity_peak, closed_loop_stiffness, divergence_speed,
                    first_unstable_speed, flutter_point, flutter_point_exact, linearize,
                    theodorsen)
from models.plant import aeroelastic_model, dynamic_stiffness
from networks import diagonal_network, static_network
from models import PAPER_MOUNTING, Mounting

GROUND = Mounting("ground")

SECTION = BridgeSection()  # Akashi-Kaikyo deck, both flap chords 1.5579 m (the paper's)
R = 0.4868  # the paper's pinion radius [m] (Section 4)
# The paper's lag Y = k (s + z0)/(s + p0), eq. (12), on both flaps.
K_LAG, Z0, P0 = 20936.0141, 1.2639, 0.2687
LAG = diagonal_network(((K_LAG, K_LAG * Z0),) * 2, ((1.0, P0),) * 2)
# A different lag on the TE flap, so that P K and K P differ.
LAGS = ((K_LAG, Z0, P0), (1.0e4, 2.0, 0.5))
ASYMMETRIC = diagonal_network(tuple((k, k * z0) for k, z0, _ in LAGS),
                              tuple((1.0, p0) for _, _, p0 in LAGS))


def lag_statespace(lags=((K_LAG, Z0, P0),) * 2):
    """diag(Y_l, Y_t) realised by hand: Y = k + k (z0 - p0)/(s + p0) per channel."""
    return control.append(*[control.ss([[-p0]], [[1.0]], [[k * (z0 - p0)]], [[k]])
                            for k, z0, p0 in lags])


def damper(c):
    return static_network((c, c))


def scaled_conditioning(model, Z):
    """sigma_min / sigma_max of diag(K)^-1/2 Z diag(K)^-1/2: 0 for a singular Z."""
    scale = 1.0 / np.sqrt(np.diag(model.stiffness))
    s = np.linalg.svd(scale[:, None] * Z * scale[None, :], compute_uv=False)
    return s[-1] / s[0]


# --- (a) the sensitivity peak against the state-space H-infinity norm --------------------

@pytest.mark.parametrize("network, lags", [(LAG, ((K_LAG, Z0, P0),) * 2), (ASYMMETRIC, LAGS)],
                         ids=["paper-lag", "two-lags"])
@pytest.mark.parametrize("mounting", [PAPER_MOUNTING, GROUND], ids=lambda m: m.name)
@pytest.mark.parametrize("speed", [9.0, 44.0, 64.0])
def test_quartic_sensitivity_peak_is_the_state_space_hinf_norm(network, lags, mounting, speed):
    plant = linearize(ControlledSection(SECTION, pinion_radius=R, mounting=mounting), speed)
    S = control.feedback(control.ss([], [], [], np.eye(2)), plant * lag_statespace(lags))
    assert np.max(S.poles().real) < 0.0  # a stable loop, so the peak is the H-inf norm
    # slycot ab13dd with relative accuracy 1e-10 (1e-12 is too tight: at 9 m/s "grounded" it
    # returns the value at omega = inf, 1.0, instead of the peak 1.0598).
    norm, _ = control.linfnorm(S, tol=1e-10)
    value, frequency = closed_loop_sensitivity_peak(ControlledSection(SECTION, pinion_radius=R,
                                                                       mounting=mounting), network,
                                                     speed, approximation="quartic")
    # The polish locates omega to ~sqrt(eps) = 1.5e-8 relative (scipy's bounded Brent), so the
    # value is off by ~(Q * 1.5e-8)^2 < 1e-12 for peaks of quality Q < 100; with ab13dd's 1e-10
    # that is well inside 1e-9.
    assert value == pytest.approx(norm, rel=1e-9)
    # The frequency is where python-control's own S(j omega) reaches the norm: ab13dd's 1e-10,
    # the polish's < 1e-12 above, and the evaluation's rounding (Skeel's componentwise bound
    # for the 14-state solve, < 1e-12 of |S| at these frequencies).
    at_peak = np.linalg.svd(S(1j * frequency), compute_uv=False)[0]
    assert at_peak == pytest.approx(norm, rel=1e-9)


def test_exact_sensitivity_peak_is_close_to_the_quartic_one():
    # The quartic is within 0.5% of C(k) (Table 1), so the peaks differ by far less than 1%.
    quartic, _ = closed_loop_sensitivity_peak(ControlledSection(SECTION, pinion_radius=R,
                                                                 mounting=PAPER_MOUNTING), LAG,
                                               44.0, approximation="quartic")
    exact, _ = closed_loop_sensitivity_peak(ControlledSection(SECTION, pinion_radius=R,
                                                              mounting=PAPER_MOUNTING), LAG, 44.0)
    assert exact != quartic
    assert exact == pytest.approx(quartic, rel=1e-2)


# --- (b) a vanishing network leaves the open-loop flutter point --------------------------

@pytest.fixture(scope="module")
def open_loop_flutter():
    quartic = flutter_point(SECTION)
    return quartic, flutter_point_exact(SECTION, initial=quartic)


@pytest.mark.parametrize("mounting", [PAPER_MOUNTING, GROUND], ids=lambda m: m.name)
def test_vanishing_network_gives_the_open_loop_exact_flutter_point(open_loop_flutter,
                                                                   mounting):
    quartic, reference = open_loop_flutter
    point = closed_loop_critical_speed_exact(ControlledSection(SECTION, pinion_radius=R,
                                                                mounting=mounting), damper(1e-12),
                                              start_speed=quartic.speed,
                                              start_frequency=quartic.frequency)
    # A 1e-12 N s/m damper changes the scaled determinant by ~1e-18; both iterations stop at
    # a relative step of 1e-12.
    assert point.speed == pytest.approx(reference.speed, rel=1e-10)
    assert point.frequency == pytest.approx(reference.frequency, rel=1e-10)
    # Independently of any root-finder: the open-loop Z(j omega) with the exact C(k) is
    # singular there, and clearly not 0.1% away.
    model = aeroelastic_model(ControlledSection(SECTION))

    def conditioning(speed, omega):
        c_value = theodorsen(np.array([omega * model.half_chord / speed]))[0]
        return scaled_conditioning(model, dynamic_stiffness(model, speed, omega, c_value))
    # at the root (to a relative step 1e-12, slope O(1) in the scaled Z) sigma_min / sigma_max
    # is ~1e-12 plus the SVD's eps; 0.1% off, the slope makes it ~1e-3
    assert conditioning(point.speed, point.frequency) < 1e-10
    assert conditioning(1.001 * point.speed, point.frequency) > 1e-6


def test_a_far_neutral_point_or_a_lost_iteration_gives_nan():
    # From 80 m/s the iteration converges to the 51.3 m/s flutter point: another crossing,
    # more than 5% away, so rejected; from (30 m/s, 2 rad/s) it runs to U < 0.
    for start_speed, start_frequency in ((80.0, 0.7), (30.0, 2.0)):
        point = closed_loop_critical_speed_exact(ControlledSection(SECTION, pinion_radius=R,
                                                                    mounting=PAPER_MOUNTING),
                                                  damper(1e-12), start_speed=start_speed,
                                                  start_frequency=start_frequency)
        assert isinstance(point, FlutterPoint)
        assert math.isnan(point.speed) and math.isnan(point.frequency)


def test_damped_closed_loop_flutter_is_a_root_of_the_hand_built_stiffness():
    """A 2000 N s/m damper, grounded: an oscillatory closed-loop crossing (about 67 m/s)."""
    c = 2000.0
    K = control.ss([], [], [], c * np.eye(2))

    def spectrum(speed):
        return control.feedback(linearize(ControlledSection(SECTION, pinion_radius=R,
                                                            mounting=GROUND), speed), K).poles()
    quartic = first_unstable_speed(spectrum, lower=4.0, upper=120.0, step=0.5)
    assert quartic.frequency > 0.1
    point = closed_loop_critical_speed_exact(ControlledSection(SECTION, pinion_radius=R,
                                                                mounting=GROUND), damper(c),
                                              start_speed=quartic.speed,
                                              start_frequency=quartic.frequency)
    # The quartic's C is within 0.5% of C(k) (Table 1): the crossing moves by less.
    assert point.speed == pytest.approx(quartic.speed, rel=5e-3)
    assert point.frequency == pytest.approx(quartic.frequency, rel=5e-3)
    model = aeroelastic_model(ControlledSection(SECTION, pinion_radius=R, mounting=GROUND))

    def conditioning(speed, omega):
        c_value = theodorsen(np.array([omega * model.half_chord / speed]))[0]
        Z = (dynamic_stiffness(model, speed, omega, c_value)
             + 1j * omega * c * model.port_force @ model.port_velocity)
        return scaled_conditioning(model, Z)
    # as in the open loop above: ~1e-12 at a root found to 1e-12, ~1e-3 0.1% off it
    assert conditioning(point.speed, point.frequency) < 1e-10
    assert conditioning(1.001 * point.speed, point.frequency) > 1e-6
    assert conditioning(point.speed, 1.001 * point.frequency) > 1e-6


# --- (c) springs to ground: static divergence ---------------------------------------------

@pytest.mark.parametrize("spring", [5.0e4, 2.0e5])
def test_spring_network_diverges_at_the_divergence_speed_with_those_springs(spring):
    network = static_network((0.0, 0.0), springs=(spring, spring))
    reference = divergence_speed(ControlledSection(SECTION, pinion_radius=R, mounting=GROUND),
                                 approximation="exact", rack_stiffness=spring)
    # The springs stiffen the deck: divergence moves up from the free-flap 68.87 m/s.
    assert reference > divergence_speed(ControlledSection(SECTION), approximation="exact") + 10.0
    point = closed_loop_critical_speed_exact(ControlledSection(SECTION, pinion_radius=R,
                                                                mounting=GROUND), network,
                                              start_speed=60.0, start_frequency=0.0)
    assert point.frequency == 0.0
    assert point.speed == reference  # exact: the static case is divergence_speed itself
    # The closed-loop stiffness agrees: near omega = 0 (C -> 1, damping terms O(omega)) it is
    # singular at that speed to ~1e-7 and ~1e-3 from singular 1% away.
    model = aeroelastic_model(ControlledSection(SECTION, pinion_radius=R, mounting=GROUND))

    def conditioning(speed):
        Z = closed_loop_stiffness(ControlledSection(SECTION, pinion_radius=R, mounting=GROUND),
                                  network, speed, [1e-6])[0]
        return scaled_conditioning(model, Z)
    assert conditioning(point.speed) < 1e-5
    assert conditioning(0.99 * point.speed) > 1e-4
    assert conditioning(1.01 * point.speed) > 1e-4


# --- (d) the closed-loop stiffness ----------------------------------------------------------

@pytest.mark.parametrize("mounting", [PAPER_MOUNTING, GROUND], ids=lambda m: m.name)
def test_zero_network_leaves_the_open_loop_dynamic_stiffness(mounting):
    omega = np.array([0.05, 0.7, 3.0, 30.0])
    speed = 40.0
    Z_cl = closed_loop_stiffness(ControlledSection(SECTION, pinion_radius=R, mounting=mounting),
                                 damper(0.0), speed, omega)
    model = aeroelastic_model(ControlledSection(SECTION, pinion_radius=R, mounting=mounting))
    assert Z_cl.shape == (4, len(model.dofs), len(model.dofs))
    for w, Z in zip(omega, Z_cl):
        c_value = theodorsen(np.array([w * model.half_chord / speed]))[0]
        # exact: a zero network adds exact zeros to the same Z
        assert_allclose(Z, dynamic_stiffness(model, speed, w, c_value), rtol=0, atol=0)


@pytest.mark.parametrize("mounting", [PAPER_MOUNTING, GROUND], ids=lambda m: m.name)
def test_quartic_closed_loop_stiffness_gives_the_state_space_closed_loop(mounting):
    """j omega G Z_cl^-1 B_u = P (I + K P)^-1, python-control's feedback(P, K)."""
    speed, omega = 44.0, np.array([0.05, 0.7, 3.0, 30.0])
    reference = control.feedback(linearize(ControlledSection(SECTION, pinion_radius=R,
                                                             mounting=mounting), speed),
                                 lag_statespace(LAGS))
    Z_cl = closed_loop_stiffness(ControlledSection(SECTION, pinion_radius=R, mounting=mounting),
                                 ASYMMETRIC, speed, omega, approximation="quartic")
    model = aeroelastic_model(ControlledSection(SECTION, pinion_radius=R, mounting=mounting))
    for w, Z in zip(omega, Z_cl):
        ours = 1j * w * model.port_velocity @ np.linalg.solve(Z, model.port_force)
        expected = reference(1j * w)
        # two backward-stable evaluations of one transfer matrix: Skeel's componentwise bound
        # is < 1e-12 of |P (I + K P)^-1| for the 14-state solve and < 1e-11 for Z_cl's (as in
        # test_plant), times cond(I + K P) < 6 here: 1e-8 is a thousand times that
        assert np.linalg.norm(ours - expected) <= 1e-8 * np.linalg.norm(expected)


def test_network_frequency_response_is_k_of_j_omega():
    """K(j omega) = diag(K_j) / (j omega) + K0(j omega), K0 the paper's lag on each rack."""
    omega = np.array([0.1, 1.0, 10.0])
    springs = (3.0e3, 0.0)
    network = NetworkAdmittance(LAG.admittance, springs=springs)
    lag = K_LAG * (1j * omega + Z0) / (1j * omega + P0)
    response = network.frequency_response(omega)
    assert response.shape == (3, 2, 2)
    # off the diagonal: exact zeros (python-control's block-diagonal append, D and C zero there)
    assert np.all(response[:, 0, 1] == 0.0) and np.all(response[:, 1, 0] == 0.0)
    # the lag as k (jw + z0)/(jw + p0) against a one-state solve of the realisation
    # C (jw - A)^-1 B + D: a few eps of |Y| each, the realisation's coefficients rounded once;
    # 1e-13 is 450 eps
    assert_allclose(response[:, 0, 0], lag + springs[0] / (1j * omega), rtol=1e-13)
    assert_allclose(response[:, 1, 1], lag, rtol=1e-13)
    with pytest.raises(InvalidParameterError, match=r"omega must be .* > 0 rad/s, got 0\.0 at "
                                                    r"index 1"):
        network.frequency_response([1.0, 0.0])  # K(0) is infinite with springs


def test_a_coupled_network_enters_the_stiffness_as_a_full_matrix():
    """K0 need not be diagonal: Z_cl = Z + j omega B_u K0 G with the whole 2 x 2 gain."""
    gain = np.array([[1.0e4, 2.0e3], [-5.0e2, 3.0e4]])  # N s/m
    coupled = NetworkAdmittance(control.ss(np.zeros((0, 0)), np.zeros((0, 2)),
                                           np.zeros((2, 0)), gain))
    speed, omega = 40.0, np.array([0.3, 2.0])
    Z_cl = closed_loop_stiffness(ControlledSection(SECTION, pinion_radius=R, mounting=GROUND),
                                 coupled, speed, omega)
    open_loop = closed_loop_stiffness(ControlledSection(SECTION, pinion_radius=R, mounting=GROUND),
                                      damper(0.0), speed, omega)
    model = aeroelastic_model(ControlledSection(SECTION, pinion_radius=R, mounting=GROUND))
    for w, Z, Z0_ in zip(omega, Z_cl, open_loop):
        expected = Z0_ + 1j * w * model.port_force @ gain @ model.port_velocity
        # the same products in the same order on both sides, but K0(j w) = D comes back
        # from the batched evaluation as a complex copy: rounding of one addition, ~eps
        assert_allclose(Z, expected, rtol=1e-14, atol=1e-14 * np.abs(expected).max())


# --- (e) bad inputs ----------------------------------------------------------------------------

@pytest.mark.parametrize("admittance, springs, match", [
    (np.eye(2), (), r"network admittance: expected a python-control StateSpace or "
                    r"TransferFunction, found ndarray"),
    (control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]], 0.1), (),
     r"network admittance: expected a continuous-time system, found dt = 0\.1"),
    (control.ss(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)), np.zeros((1, 2))), (),
     r"network admittance: expected as many outputs as inputs .* found 1 outputs and 2"),
    (control.tf([1.0], [1.0, 1.0]), (1.0, 2.0),
     r"network springs must be 1 finite real numbers in N/m, one per port, got \[1\.0, 2\.0\]"),
    (control.tf([1.0], [1.0, 1.0]), (math.nan,), r"network springs must be 1 finite .*\[nan\]"),
    (control.tf([1.0], [1.0, 1.0]), ("stiff",), r"network springs must be 1 finite .*'stiff'"),
])
def test_bad_networks_are_rejected(admittance, springs, match):
    with pytest.raises(InvalidParameterError, match=match):
        NetworkAdmittance(admittance, springs=springs)


def test_a_transfer_function_is_kept_as_its_state_space():
    network = NetworkAdmittance(control.tf([2.0, 3.0], [1.0, 0.5]), springs=[7])
    assert isinstance(network.admittance, control.StateSpace)
    assert network.springs == (7.0,) and network.n_channels == 1
    # (2 s + 3) / (s + 0.5) + 7 / s at s = j: one-state realisation, a few eps
    assert_allclose(network.frequency_response([1.0])[0, 0, 0],
                    (2j + 3.0) / (1j + 0.5) + 7.0 / 1j, rtol=1e-14)


def test_wrong_channel_count_or_type_is_rejected_at_every_entry():
    three = static_network((1.0, 1.0, 1.0))
    controlled = ControlledSection(SECTION, pinion_radius=R, mounting=PAPER_MOUNTING)
    calls = [lambda net: closed_loop_stiffness(controlled, net, 40.0, [1.0]),
             lambda net: closed_loop_sensitivity_peak(controlled, net, 40.0),
             lambda net: closed_loop_critical_speed_exact(controlled, net, start_speed=50.0,
                                                          start_frequency=0.7)]
    for call in calls:
        with pytest.raises(InvalidParameterError,
                           match=r"network: expected one channel per port \(2: le, te\), "
                                 r"found 3"):
            call(three)
        with pytest.raises(InvalidParameterError,
                           match=r"network: expected a models.NetworkAdmittance, found tuple"):
            call(((1.0,), (1.0,)))


def test_other_bad_arguments_are_rejected():
    with pytest.raises(InvalidParameterError, match=r"omega: expected a 1-D array of finite"):
        closed_loop_stiffness(ControlledSection(SECTION, pinion_radius=R, mounting=PAPER_MOUNTING),
                              LAG, 40.0, [0.0])
    with pytest.raises(InvalidParameterError, match=r"approximation: expected 'exact' or"):
        closed_loop_stiffness(ControlledSection(SECTION, pinion_radius=R, mounting=PAPER_MOUNTING),
                              LAG, 40.0, [1.0],
                              approximation="pade")
    with pytest.raises(InvalidParameterError, match=r"wind_speed must be finite and > 0"):
        closed_loop_sensitivity_peak(ControlledSection(SECTION, pinion_radius=R,
                                                       mounting=PAPER_MOUNTING), LAG, -1.0)
    for start_speed, start_frequency, match in (
            (50.0, math.nan, r"start_frequency: expected a finite frequency >= 0 rad/s, "
                             r"found nan"),
            (50.0, -0.1, r"start_frequency: expected a finite frequency >= 0"),
            (0.0, 0.7, r"start_speed: expected a finite speed > 0 m/s, found 0.0"),
            (True, 0.7, r"start_speed: expected a finite speed > 0 m/s, found True")):
        with pytest.raises(InvalidParameterError, match=match):
            closed_loop_critical_speed_exact(ControlledSection(SECTION, pinion_radius=R,
                                                               mounting=PAPER_MOUNTING), LAG,
                                             start_speed=start_speed,
                                             start_frequency=start_frequency)
    with pytest.raises(InvalidParameterError, match=r"speed_rtol: expected a finite number"):
        closed_loop_critical_speed_exact(ControlledSection(SECTION, pinion_radius=R,
                                                           mounting=PAPER_MOUNTING), LAG,
                                         start_speed=50.0, start_frequency=0.7,
                                         speed_rtol=0.0)
    with pytest.raises(InvalidParameterError, match=r"section: expected at least one flap"):
        closed_loop_stiffness(ControlledSection(SECTION.without_flaps(), pinion_radius=R,
                                                mounting=PAPER_MOUNTING), LAG, 40.0, [1.0])
    with pytest.raises(InvalidParameterError, match=r"omega must be a non-empty 1-D array of "
                                                    r"finite frequencies > 0 rad/s, got nan"):
        LAG.frequency_response([math.nan])
