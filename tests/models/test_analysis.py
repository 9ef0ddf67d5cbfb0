"""Tests of models/analysis.py: flutter and divergence against the paper and classical results."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.optimize import root

from models.analysis import (CriticalSpeedNotFoundError, divergence_speed, first_unstable_speed,
                             flutter_point,
                             flutter_point_exact, track_eigenvalues)
from models.exceptions import InvalidParameterError
from models.parameters import BridgeSection
from models.plant import state_matrix
from models.theodorsen import theodorsen
from models import PAPER_MOUNTING, ControlledSection, Mounting

GROUND = Mounting("ground")

BARE = BridgeSection().without_flaps()


@pytest.fixture(scope="module")
def bare_flutter():
    return flutter_point(BARE)


def test_bare_deck_flutter_is_the_papers_52(bare_flutter):
    # Paper Fig. 6: "approximately 52 m/s", read off a root locus -> within 1 m/s.
    assert abs(bare_flutter.speed - 52.0) < 1.0


def test_bare_deck_divergence_is_the_papers_70():
    # Paper Fig. 6: "approximately 70 m/s" -> within 2 m/s.
    assert abs(divergence_speed(ControlledSection(BARE)) - 70.0) < 2.0


def test_exact_divergence_is_the_classical_closed_form():
    """Elastic axis at mid-chord: steady moment pi rho U^2 b^2 alpha, so U_D^2 = K_a/(pi rho b^2)."""
    deck = BARE.deck
    closed_form = math.sqrt(deck.inertia * deck.pitch_frequency**2
                            / (math.pi * deck.air_density * deck.half_chord**2))
    # heave carries no static load, so -K^-1 Ks is triangular and its eigenvalue one entry:
    # both sides are O(10) flops, a few eps; 1e-12 is 4500 eps
    assert divergence_speed(ControlledSection(BARE),
                            approximation="exact") == pytest.approx(closed_form, rel=1e-12)
    # The quartic's C(0) = 0.99592 (Table 1) scales it by 1/sqrt(0.99592); that constant is
    # the quartic's exactly (QUARTIC_NUMERATOR[0]), so the same few eps.
    assert divergence_speed(ControlledSection(BARE)) == pytest.approx(
        closed_form / math.sqrt(0.99592), rel=1e-12)


def test_divergence_is_a_real_eigenvalue_through_zero():
    u_d = divergence_speed(ControlledSection(BARE))
    smallest = [np.min(np.abs(np.linalg.eigvals(state_matrix(BARE, u)))) for u in (u_d,)]
    # Bauer-Fike for that simple eigenvalue: eps ||A|| kappa = 2.2e-16 * 324 * 1.05e5 = 8e-9
    # (kappa its eigenvalue condition number), u_d's own few eps moving it by ~1e-15
    assert smallest[0] < 1e-7
    # 1e-4 of u_d moves the real eigenvalue to -+8e-5 1/s, four orders above that rounding;
    # |Im| < 1e-9 picks the real ones (the complex pairs here have |Im| > 0.39)
    below = np.linalg.eigvals(state_matrix(BARE, u_d * (1 - 1e-4)))
    above = np.linalg.eigvals(state_matrix(BARE, u_d * (1 + 1e-4)))
    real_below = below[np.abs(below.imag) < 1e-9].real
    real_above = above[np.abs(above.imag) < 1e-9].real
    assert np.max(real_below) < 0.0 < np.max(real_above)


def test_flutter_point_is_neutral(bare_flutter):
    spectrum = np.linalg.eigvals(state_matrix(BARE, bare_flutter.speed))
    nearest = spectrum[np.argmin(np.abs(spectrum - 1j * bare_flutter.frequency))]
    # bisected to Re = STABILITY_TOL (1e-10) within SPEED_RTOL of U (slope 0.0045 1/s per m/s:
    # 2e-10), plus the eigenvalue's rounding eps ||A|| kappa = 2.2e-16 * 177 * 4250 = 2e-10;
    # the frequency: the same eigenvalue, averaged over the final bracket, relative 5e-10
    assert abs(nearest.real) < 1e-6
    assert nearest.imag == pytest.approx(bare_flutter.frequency, rel=1e-6)
    # Just below the flutter speed every mode is stable, just above one is not.
    assert np.max(np.linalg.eigvals(state_matrix(BARE, bare_flutter.speed - 0.01)).real) < 0
    assert np.max(np.linalg.eigvals(state_matrix(BARE, bare_flutter.speed + 0.01)).real) > 0


def textbook_flutter(section: BridgeSection, start):
    """Theodorsen's typical section written out from the textbook (a = 0), solved for (U, w).

    L = -rho b^2 (pi h'' + U pi alpha') - 2 pi rho U b C Q,
    M = -rho b^2 (pi/2 U b alpha' + pi/8 b^2 alpha'') + pi rho U b^2 C Q,
    Q = h' + U alpha + b/2 alpha'  (Theodorsen NACA Rep. 496 / Bisplinghoff, a = 0).
    Independent of models.thin_aerofoil and models.aero.
    """
    d = section.deck
    rho, b, m, J = d.air_density, d.half_chord, d.mass, d.inertia
    K = np.diag([m * d.heave_frequency**2, J * d.pitch_frequency**2])

    def determinant(x):
        U, w = x
        s, C = 1j * w, theodorsen(w * b / U)
        q_vec = np.array([s, U + b / 2 * s])  # Q per unit (h, alpha)
        lift = -rho * b**2 * np.array([math.pi * s**2, U * math.pi * s]) \
            - 2 * math.pi * rho * U * b * C * q_vec
        moment = -rho * b**2 * np.array([0.0, math.pi / 2 * U * b * s + math.pi / 8 * b**2 * s**2]) \
            + math.pi * rho * U * b**2 * C * q_vec
        Z = s**2 * np.diag([m, J]) + K - np.array([lift, moment])
        value = np.linalg.det(Z / np.sqrt(np.outer(np.diag(K), np.diag(K))))
        return [value.real, value.imag]

    return root(determinant, start, method="hybr", options={"xtol": 1e-13}).x


def test_exact_flutter_equals_textbook_theodorsen(bare_flutter):
    exact = flutter_point_exact(BARE, initial=bare_flutter)
    U, w = textbook_flutter(BARE, [bare_flutter.speed, bare_flutter.frequency])
    # two roots of one scaled determinant, each to its hybr xtol (1e-12, 1e-13 relative); its
    # rounding (~1e-15, entries O(1)) over its slope (~1.5 per relative step) moves them ~1e-15
    assert_allclose([exact.speed, exact.frequency], [U, w], rtol=1e-8)


def test_quartic_and_exact_flutter_speeds_agree_within_a_tenth(bare_flutter):
    exact = flutter_point_exact(BARE, initial=bare_flutter)
    # a model difference: Table 1's quartic is 6e-5 off C at the flutter k = 0.21, which moves
    # U_F by 4e-3 m/s; 0.1 m/s is the resolution the studies compare speeds at (SPEED_RTOL)
    assert abs(exact.speed - bare_flutter.speed) < 0.1


def test_flaps_do_not_lower_the_critical_speeds(bare_flutter):
    """Section 4: the 30 rad/s flap springs are chosen so as not to lower either speed much."""
    flaps = BridgeSection()
    assert flutter_point(flaps).speed > bare_flutter.speed - 1.0
    assert (divergence_speed(ControlledSection(flaps))
            > divergence_speed(ControlledSection(BARE)) - 1.0)


def test_track_eigenvalues_follows_crossing_branches():
    t = np.linspace(-1, 1, 41)
    a, b = t + 0.5j, -t + 0.5j  # two branches crossing at t = 0
    spectra = [np.array([x, y]) if k % 2 else np.array([y, x]) for k, (x, y) in enumerate(zip(a, b))]
    tracked = track_eigenvalues(spectra)
    column = 0 if tracked[0, 0] == a[0] else 1
    assert_allclose(tracked[:, column], a, rtol=0, atol=0)  # exact: tracking only reorders


def test_no_flutter_in_range_raises():
    with pytest.raises(CriticalSpeedNotFoundError, match=r"between 1\.0 and 20\.0 m/s"):
        flutter_point(BARE, upper=20.0)


@pytest.mark.parametrize("kwargs, match", [
    ({"lower": 0.0}, r"wind_speed must be finite and > 0"),
    ({"lower": 30.0, "upper": 20.0}, r"upper must exceed lower"),
    ({"step": 0.0}, r"step must be in \(0, upper - lower\]"),
])
def test_bad_sweep_arguments(kwargs, match):
    with pytest.raises(InvalidParameterError, match=match):
        flutter_point(BARE, **kwargs)


def test_bad_approximation_name():
    with pytest.raises(InvalidParameterError, match=r"approximation must be 'quartic' or 'exact'"):
        divergence_speed(ControlledSection(BARE), approximation="pade")


def test_first_unstable_speed_finds_flutter_and_divergence(bare_flutter):
    spectrum = lambda u: np.linalg.eigvals(state_matrix(BARE, u))  # noqa: E731
    point = first_unstable_speed(spectrum, lower=5.0, upper=100.0, step=1.0)
    # both bisect the same crossing to SPEED_RTOL (1e-9) of U; the eigenvalue's rounding
    # (2e-10, above) over its slope (0.23 per relative U) adds 1e-9: within 1e-8. The
    # frequency: Im of that eigenvalue at either end of the brackets, relative 5e-10.
    # The real crossings below: bisected to SPEED_RTOL, so within 1e-8.
    assert point.speed == pytest.approx(bare_flutter.speed, rel=1e-8)
    assert point.frequency == pytest.approx(bare_flutter.frequency, rel=1e-6)
    # A real crossing (divergence-like): the eigenvalue u - 30 crosses zero at 30 m/s.
    real = first_unstable_speed(lambda u: np.array([u - 30.0, -1.0 + 2j]), lower=1.0,
                                upper=50.0, step=3.0)
    assert real.speed == pytest.approx(30.0, rel=1e-8) and real.frequency == 0.0
    with pytest.raises(CriticalSpeedNotFoundError, match=r"already unstable"):
        first_unstable_speed(spectrum, lower=60.0, upper=100.0, step=1.0)
    with pytest.raises(CriticalSpeedNotFoundError, match=r"stable on"):
        first_unstable_speed(spectrum, lower=5.0, upper=40.0, step=1.0)


@pytest.mark.parametrize("mounting", [PAPER_MOUNTING, GROUND], ids=lambda m: m.name)
def test_rack_springs_move_divergence_as_the_closed_loop_says(mounting):
    """Static divergence with springs to ground on the racks equals the closed loop's.

    The networks Y = (c s + K)/s (damper parallel spring) close u = -Y y; their closed loop
    has a real eigenvalue through zero exactly at divergence_speed(rack_stiffness=K).
    """
    import control

    section = BridgeSection().with_flaps(leading_edge_chord=2.0, trailing_edge_chord=2.0)
    spring, damper = 5.0e3, 2.0e3
    u_d = divergence_speed(ControlledSection(section, pinion_radius=1.0, mounting=mounting),
                           rack_stiffness=spring)
    # the springs move it by 6e-3 (paper) and 0.16 (grounded) of itself, not by rounding
    assert u_d != pytest.approx(divergence_speed(ControlledSection(section)), rel=1e-3)
    network = control.ss(control.tf([damper, spring], [1.0, 0.0]))
    from models.plant import linearize

    def unstable_real_eigenvalues(u):
        # The spring's integrator adds a conserved mode (its state minus the rack
        # displacement) with eigenvalue 0: count only clearly positive real eigenvalues.
        plant = linearize(ControlledSection(section, pinion_radius=1.0, mounting=mounting), u)
        poles = control.feedback(plant, control.append(network, network), sign=-1).poles()
        return int(np.sum((np.abs(poles.imag) < 1e-9) & (poles.real > 1e-9)))

    # 1e-4 of u_d moves the crossing eigenvalue to -+1.2e-4 1/s; the conserved mode's
    # rounding (eps ||A|| kappa, below 4e-12 here) stays under the 1e-9 threshold
    assert unstable_real_eigenvalues(u_d * (1 - 1e-4)) == 0
    assert unstable_real_eigenvalues(u_d * (1 + 1e-4)) == 1


def test_passive_rack_springs_lower_divergence_with_the_paper_coupling():
    """With the torque-only coupling a spring to ground can only lower divergence."""
    section = BridgeSection().with_flaps(leading_edge_chord=2.0, trailing_edge_chord=2.0)
    speeds = [divergence_speed(ControlledSection(section, pinion_radius=1.0), rack_stiffness=k)
              for k in (0.0, 1e2, 1e3, 1e4, 1e5, 1e6)]
    assert all(b < a for a, b in zip(speeds, speeds[1:]))


def test_unstable_at_the_lower_speed_is_its_own_error():
    from models.analysis import UnstableAtLowerSpeedError

    with pytest.raises(UnstableAtLowerSpeedError, match=r"already unstable"):
        first_unstable_speed(lambda u: np.array([0.1 + 1j, -1.0]), lower=1.0, upper=5.0,
                             step=1.0)
    with pytest.raises(UnstableAtLowerSpeedError, match=r"already unstable"):
        flutter_point(BARE, lower=60.0, upper=80.0)
    # An exactly-zero eigenvalue (a conserved mode) is not an instability.
    point = first_unstable_speed(lambda u: np.array([1e-17, u - 3.0 + 0.5j]), lower=1.0,
                                 upper=5.0, step=1.0)
    # bisected to SPEED_RTOL (1e-9) of U
    assert point.speed == pytest.approx(3.0, rel=1e-8)


@pytest.mark.parametrize("value, match", [
    (-1.0, r"rack_stiffness must be one finite value >= 0 N/m or one per port \(2\)"),
    ([1.0, 2.0, 3.0], r"one per port \(2\), got \[1\.0, 2\.0, 3\.0\]"),
    (math.inf, r"rack_stiffness must be one finite value"),
])
def test_bad_rack_stiffness(value, match):
    with pytest.raises(InvalidParameterError, match=match):
        divergence_speed(ControlledSection(BridgeSection()), rack_stiffness=value)
