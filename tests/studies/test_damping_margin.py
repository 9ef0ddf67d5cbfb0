"""The margin critical speed (studies.damping_margin): closed forms where modes cross, where
another mode dips first, at a divergence and with a flap mode left out; the flap-mode criterion
on the shipped deck; and a brute-force check on real loops (every non-flap mode's damping ratio
on a fine speed grid)."""

import math

import numpy as np
import pytest

from models import (AnchorParameters, ControlledSection, FlutterPoint, Mounting, linearize,
                    open_loop_model, tmd_model, tmd_state_matrix_coefficients)
from studies.damping_margin import (FLAP_SHARE, FlapModes, damping_ratio, loop_flap_modes,
                                    margin_critical_speed)
from studies.designs import (SEARCH_LOWER, base_section, design_section, first_instability,
                             loop_coefficients, sweep_end)
from studies.mounting import PHYSICAL
from studies.tmd_tuning import tmd_point
from synth import PassiveCompensator

HINGE = Mounting("hinge")

ZETA_M = 0.005
MASS, OMEGA = 2.0, 0.7          # each synthetic oscillator's mass [kg] and frequency [rad/s]


def _oscillators(zetas, stiffness_factors=None):
    """A(U) of uncoupled oscillators m q'' + 2 m w zeta_i(U) q' + k_i(U) q = 0, state (q, q'),
    with zeta_i and the stiffness factor k_i / (m w^2) polynomials in U (ascending
    coefficients): each complex pair has damping ratio zeta_i(U) exactly (|zeta_i| < 1)."""
    n = len(zetas)
    factors = stiffness_factors or [(1.0,)] * n
    degree = max(max(len(z) for z in zetas), max(len(f) for f in factors))
    out = []
    for k in range(degree):
        A = np.zeros((2 * n, 2 * n))
        if k == 0:
            A[:n, n:] = np.eye(n)
        for i in range(n):
            f = factors[i][k] if k < len(factors[i]) else 0.0
            z = zetas[i][k] if k < len(zetas[i]) else 0.0
            A[n + i, i] = -f * OMEGA**2
            A[n + i, n + i] = -2.0 * OMEGA * z
        out.append(A)
    return tuple(out)


def test_damping_ratio_of_one_oscillator_is_its_zeta():
    A = _oscillators([(0.03,)])[0]
    values = np.linalg.eigvals(A)
    # a 2 x 2 eigenproblem: eigenvalues to ~1e-16 relative, so zeta to ~1e-15
    assert [damping_ratio(v) for v in values] == pytest.approx([0.03, 0.03], abs=1e-13)


def test_two_modes_that_cross_do_not_change_the_margin_speed():
    """Both modes at w: zeta_1 = 0.05 (1 - U / 50) to 0 at U_c = 50, zeta_2 = 0.01 + 4e-4 U;
    at U = 40 / 1.4 the two eigenvalues coincide (a true crossing), and the margin speed is
    where zeta_1 = zeta_m: U = 50 (1 - zeta_m / 0.05) = 45."""
    coefficients = _oscillators([(0.05, -0.001), (0.01, 4e-4)])
    critical = FlutterPoint(speed=50.0, frequency=OMEGA)
    found = margin_critical_speed(coefficients, critical, ZETA_M, lower=4.0)
    # the bisection stops at SPEED_XTOL = 1e-6 m/s; zeta is exact to ~1e-15 (2 x 2 blocks)
    assert found == pytest.approx(45.0, abs=2e-6)


def test_another_mode_low_in_the_last_stretch_sets_the_margin_speed():
    """zeta_2 = 0.002 + 1e-4 (U - 44)^2 is below zeta_m for |U - 44| < sqrt(30), from 38.52
    m/s into the critical mode's own last stretch (45-50 m/s): U_m = 44 - sqrt(30), whichever
    mode it is (the definition is over the spectrum, not the mode that goes unstable)."""
    zeta_2 = (0.002 + 1e-4 * 44.0**2, -2e-4 * 44.0, 1e-4)
    coefficients = _oscillators([(0.05, -0.001), zeta_2])
    critical = FlutterPoint(speed=50.0, frequency=OMEGA)
    found = margin_critical_speed(coefficients, critical, ZETA_M, lower=4.0)
    assert found == pytest.approx(44.0 - math.sqrt(30.0), abs=2e-6)    # SPEED_XTOL


def test_a_dip_that_recovers_before_the_last_stretch_does_not_count():
    """zeta_2 = 0.002 + 1e-4 (U - 20)^2 is below zeta_m only for |U - 20| < sqrt(30), and
    above it from 25.5 m/s on: U_m is the critical mode's 45 m/s."""
    zeta_2 = (0.002 + 1e-4 * 20.0**2, -2e-4 * 20.0, 1e-4)
    coefficients = _oscillators([(0.05, -0.001), zeta_2])
    critical = FlutterPoint(speed=50.0, frequency=OMEGA)
    found = margin_critical_speed(coefficients, critical, ZETA_M, lower=4.0)
    assert found == pytest.approx(45.0, abs=2e-6)                         # SPEED_XTOL


def test_a_divergence_alone_gives_its_own_speed_and_a_low_mode_before_it_wins():
    """k(U) = k_0 (1 - U / 30) at zeta 0.1: a real eigenvalue through 0 at U = 30, whose
    damping ratio only rises (to 1, overdamped) on the way: U_m = U_c exactly. With a mode
    zeta_2 = 0.002 + 1e-4 (U - 30)^2, below zeta_m from 30 - sqrt(30) on, U_m is that."""
    divergence = FlutterPoint(speed=30.0, frequency=0.0)
    alone = _oscillators([(0.1,)], [(1.0, -1.0 / 30.0)])
    assert margin_critical_speed(alone, divergence, ZETA_M, lower=4.0) == 30.0
    zeta_2 = (0.002 + 1e-4 * 30.0**2, -2e-4 * 30.0, 1e-4)
    both = _oscillators([(0.1,), zeta_2], [(1.0, -1.0 / 30.0), (1.0,)])
    found = margin_critical_speed(both, divergence, ZETA_M, lower=4.0)
    assert found == pytest.approx(30.0 - math.sqrt(30.0), abs=2e-6)    # SPEED_XTOL


def test_a_flap_mode_is_left_out_and_only_a_flap_mode():
    """A third oscillator at zeta 1e-5 on a coordinate named "beta" (a flap rotation): with
    FlapModes it is left out (U_m = 45 as without it); without, U_m is the search's start; and
    the same oscillator on "h" is not a flap mode."""
    coefficients = _oscillators([(0.05, -0.001), (0.01, 4e-4), (1e-5,)])
    critical = FlutterPoint(speed=50.0, frequency=OMEGA)
    mass = MASS * np.eye(3)
    flaps = FlapModes(("h", "alpha", "beta"), mass)
    found = margin_critical_speed(coefficients, critical, ZETA_M, lower=4.0, modes=flaps)
    assert found == pytest.approx(45.0, abs=2e-6)                         # SPEED_XTOL
    assert margin_critical_speed(coefficients, critical, ZETA_M, lower=4.0) == 4.0
    deck = FlapModes(("alpha", "beta", "h"), mass)
    assert margin_critical_speed(coefficients, critical, ZETA_M, lower=4.0, modes=deck) == 4.0


def test_no_instability_no_margin_speed_and_unstable_at_the_start_gives_the_start():
    quiet = _oscillators([(0.05,)])
    assert margin_critical_speed(quiet, None, ZETA_M, lower=4.0) is None
    unstable = FlutterPoint(speed=4.0, frequency=math.nan)
    assert margin_critical_speed(quiet, unstable, ZETA_M, lower=4.0) == 4.0


# -- the shipped deck ---------------------------------------------------------------------
@pytest.fixture(scope="module")
def section():
    return design_section(base_section(None), 1.5579, PHYSICAL)


def _tuned(section, far_side="proof", ratio=0.01):
    return Mounting(far_side, anchor=AnchorParameters(
        mass=ratio * section.deck.mass, frequency=0.6405, damping_ratio=0.1))


def test_loop_flap_modes_follow_the_plant_layout(section):
    for mounting in (HINGE, _tuned(section, "anchor"), _tuned(section)):
        modes = loop_flap_modes(section, mounting)
        labels = linearize(ControlledSection(section, pinion_radius=1.0, mounting=mounting),
                           30.0).state_labels
        assert list(modes.coordinates) == labels[:len(modes.coordinates)]
        assert labels[len(modes.coordinates)] == f"{modes.coordinates[0]}_dot"
    # the same assembly: equal to the last bit
    np.testing.assert_array_equal(loop_flap_modes(section, _tuned(section)).mass,
                                  open_loop_model(ControlledSection(section,
                                                                    mounting=_tuned(section))).mass)


@pytest.mark.parametrize("flaps", ["free", "locked"])
def test_the_flap_modes_are_the_hinge_modes(section, flaps):
    """Free flaps: exactly two pairs are flap modes, the two hinge modes near 30 rad/s, far
    above every deck and mass mode (< 1.5 rad/s), with energy shares on the right side of
    FLAP_SHARE by a wide gap; locked flaps have none."""
    tuned = _tuned(section)
    model = tmd_model(ControlledSection(section, mounting=tuned), flaps=flaps)
    modes = FlapModes(tuple(model.coordinates), model.mass)
    coefficients = tmd_state_matrix_coefficients(ControlledSection(section, mounting=tuned),
                                                 flaps=flaps)
    for speed in (5.0, 20.0, 40.0, 55.0):
        A = sum(speed**k * Ak for k, Ak in enumerate(coefficients))
        values, vectors = np.linalg.eig(A)
        flap = modes.is_flap(vectors)
        if flaps == "locked":
            assert not flap.any()
            continue
        assert flap.sum() == 4
        assert np.all(np.abs(values[flap].imag) > 20.0)
        assert np.all(np.abs(values[~flap].imag) < 1.5)
        # the shares themselves, away from the threshold
        n = len(modes.coordinates)
        q = vectors[:n]
        parts = np.real(np.conj(q) * (model.mass @ q))
        share = parts[2:4].sum(axis=0) / parts.sum(axis=0)
        assert np.all(share[flap] > 0.98) and np.all(np.abs(share[~flap]) < 0.02)
        assert 0.02 < FLAP_SHARE < 0.98


def _brute_force(coefficients, modes, critical, lower, step):
    """The highest speed of the grid U_c - step, U_c - 2 step, ... at which every eigenvalue
    that is not a flap mode has zeta >= zeta_m (eigenvectors from a full eig at every point),
    else `lower`."""
    for speed in np.arange(critical.speed - step, lower, -step):
        A = sum(speed**k * Ak for k, Ak in enumerate(coefficients))
        values, vectors = np.linalg.eig(A)
        keep = ~modes.is_flap(vectors)
        zeta = -values[keep].real / np.maximum(np.abs(values[keep]), 1e-300)
        if np.all(zeta >= ZETA_M):
            return float(speed)
    return float(lower)


def _loops(section):
    """(name, coefficients, FlapModes, search end) of three real loops: the free-flap TMD at
    1 %, that proof mass with a damper of 0.2 c_a on each rack, and a damper of 5e3 N s/m
    across each hinge."""
    tuned = _tuned(section)
    model = tmd_model(ControlledSection(section, mounting=tuned), flaps="free")
    tmd = tmd_state_matrix_coefficients(ControlledSection(section, mounting=tuned), flaps="free")
    yield "tmd", tmd, FlapModes(tuple(model.coordinates), model.mass), 80.0
    damper = PassiveCompensator.symmetric((0.2 * tuned.anchor.damping,), (1.0,), 2)
    yield ("proof", loop_coefficients(section, damper, 1.0, tuned),
           loop_flap_modes(section, tuned), sweep_end(section, damper.springs, 1.0, tuned))
    hinge = PassiveCompensator.symmetric((5e3,), (1.0,), 2)
    yield ("hinge", loop_coefficients(section, hinge, 1.0, HINGE),
           loop_flap_modes(section, HINGE), sweep_end(section, hinge.springs, 1.0, HINGE))


@pytest.mark.parametrize("name", ["tmd", "proof", "hinge"])
def test_margin_speed_agrees_with_a_brute_force_grid(section, name):
    """U_m against the highest speed of a 0.02 m/s grid below U_c (5 times finer than the
    scan) at which every non-flap mode has zeta_m or more, eigenvectors from a full eig (the
    function uses one step of inverse iteration): U_m lies in the grid cell above it."""
    _, coefficients, modes, end = next(loop for loop in _loops(section) if loop[0] == name)
    critical = first_instability(coefficients, upper=end)
    assert critical is not None and critical.frequency > 0.0     # flutter on these loops
    found = margin_critical_speed(coefficients, critical, ZETA_M, lower=SEARCH_LOWER,
                                  modes=modes)
    step = 0.02
    brute = _brute_force(coefficients, modes, critical, SEARCH_LOWER, step)
    # U_m (bisected to SPEED_XTOL = 1e-6 m/s) is at or above the grid's point, and below the
    # next grid point up, which has a mode below zeta_m
    assert brute - 2e-6 <= found <= brute + step + 2e-6
    assert SEARCH_LOWER < found < critical.speed


def test_the_tmd_point_uses_the_flap_modes(section):
    """The free-flap TMD's margin speed lies above the search's start (its hinge modes, at
    zeta ~ 1e-5, are left out) and below its exact critical speed."""
    point = tmd_point(section, 0.01 * section.deck.mass, 0.6405, 0.1, "free", ZETA_M)
    assert SEARCH_LOWER < point.margin_speed < point.critical.speed
