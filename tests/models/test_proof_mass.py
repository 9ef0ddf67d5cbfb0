"""Proof masses (Mounting("proof")) and the TMD baseline (models.tmd).

Each rack network's far side is a mass m_a hung from the deck at the network's pivot (the hinge
line) by k_a = m_a omega_a^2 and c_a = 2 zeta_a m_a omega_a; with no network the same masses are
tuned mass dampers. Checks derived here: the energy balance of the Lagrangian in models.plant's
docstring; the soft-suspension limit (a heavy, softly held mass is an inertial reference:
mounting "ground") and the rigid one (the mass locked to the pivot: mounting "hinge" on a deck
carrying the masses) with their convergence rates; the TMD as the proof-mass loop with Y = 0,
locked flaps as the limit of stiff hinges; Den Hartog's fixed points; the open-loop buffeting
of the TMD; typed errors.
"""

import functools
import math

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.optimize import linear_sum_assignment
from networks import static_network
from spectra import assert_same_spectrum

from models import (TMD_FLAPS, AnchorParameters, BridgeSection, ControlledSection,
                    CriticalSpeedNotFoundError, FlutterPoint, InvalidParameterError, Mounting,
                    aero_coefficients, closed_loop_poles, closed_loop_stiffness, divergence_speed,
                    flutter_point, frequency_response_exact, linearize, mass_matrix,
                    stiffness_matrix, theodorsen, tmd_critical_speed, tmd_divergence_speed,
                    tmd_flutter_point_exact, tmd_model, tmd_state_matrix)
from models.buffeting import (buffeting_rms_exact, buffeting_rms_rational,
                              buffeting_state_space)
from models.plant import (_state_space_matrices, aeroelastic_model, dynamic_stiffness,
                          open_loop_model)
from models.structure import damping_matrix

BASE = BridgeSection().with_flaps(leading_edge_chord=1.2, trailing_edge_chord=1.9)
PROOF = AnchorParameters(mass=2500.0, frequency=0.6, damping_ratio=0.05)
PROOF_MASSED = Mounting("proof", anchor=PROOF)
GROUND, HINGE = Mounting("ground"), Mounting("hinge")
R = 0.6  # pinion radius [m]
SPEED = 30.0  # m/s


def proof_mass(mass, frequency, damping_ratio):
    """The mounting on proof masses of mass [kg/m], frequency [rad/s] and damping ratio."""
    return Mounting("proof", anchor=AnchorParameters(mass, frequency, damping_ratio))


def network(c, K=0.0):
    """Y = c + K / s on each rack: a damper c [N s/m] and a spring K [N/m] in parallel."""
    return static_network((c, c), springs=(K, K))


def pivots(section):
    """z_p = h + c_p b alpha of each port, written here: (c_l b, c_t b) [m]."""
    b = section.deck.half_chord
    return {"le": section.le_hinge * b, "te": section.te_hinge * b}


# --- parameters ----------------------------------------------------------------------------

# --- the proof-mass plant ------------------------------------------------------------------

def test_the_suspension_couples_the_mass_to_its_pivot():
    """K gains k_a s s^T with s = e_xa - e_h - c_p b e_alpha per port (models.plant): the
    stiffness is written here from the structure's and the suspension's energies; the ports
    are those of the ground anchor (y - x_a')."""
    m = aeroelastic_model(ControlledSection(BASE, pinion_radius=R, mounting=PROOF_MASSED))
    assert m.coordinates == ("h", "alpha", "beta", "gamma", "anchor_le", "anchor_te")
    expected = np.zeros((6, 6))
    expected[:4, :4] = stiffness_matrix(BASE)
    for k, z in enumerate(pivots(BASE).values()):
        s = np.zeros(6)
        s[[0, 1, 4 + k]] = (-1.0, -z, 1.0)
        expected += PROOF.stiffness * np.outer(s, s)
    # the same products in another order: a few roundings of each entry's largest term, far
    # below 1e-15 of max |K| = 4.5e6 (measured 7.5e-20 of it)
    np.testing.assert_allclose(m.stiffness, expected, rtol=0,
                               atol=1e-15 * np.abs(expected).max())
    grounded = aeroelastic_model(ControlledSection(BASE, pinion_radius=R,
                                                   mounting=Mounting("anchor", anchor=PROOF)))
    # exact: the ports do not depend on what carries the mass
    np.testing.assert_array_equal(m.port_velocity, grounded.port_velocity)
    np.testing.assert_array_equal(m.port_force, m.port_velocity.T)


ENERGY_SECTION = BASE.with_deck(heave_damping_ratio=0.01,
                                pitch_damping_ratio=0.02).with_flaps(damping_ratio=0.03)
ENERGY_MOUNTING = proof_mass(2500.0, 0.6, 0.05)


@functools.lru_cache(maxsize=4)
def structure(section):
    """The flapped deck's M_s, K_s, C_s (eqs (1)-(4)) and the air's added mass M_air."""
    air = aero_coefficients(section.deck.half_chord, section.deck.air_density,
                            section.le_hinge, section.te_hinge).mass
    return mass_matrix(section), stiffness_matrix(section), damping_matrix(section), air


def energy_and_power(section, c, x):
    """E and the dampers' power P at state x = (q, q') with no air flow (U = 0), written here
    from models.plant's Lagrangian: E = q'^T (M_s + M_air) q' / 2 + m_a x_a'^2 / 2
    + q^T K_s q / 2 + k_a e_p^2 / 2 with e_p = x_a - h - c_p b alpha, and
    P = q'^T C_s q' + c_a e_p'^2 + c (y_p - x_a')^2 (c the network's damper)."""
    q, v = x[:6], x[6:]
    h, alpha, beta, gamma, x_le, x_te = q
    dh, dalpha, dbeta, dgamma, dx_le, dx_te = v
    z = pivots(section)
    structure_mass, structure_stiffness, structure_damping, air = structure(section)
    stretch = np.array([x_le - h - z["le"] * alpha, x_te - h - z["te"] * alpha])
    rate = np.array([dx_le - dh - z["le"] * dalpha, dx_te - dh - z["te"] * dalpha])
    relative = np.array([dh + z["le"] * dalpha - R * dbeta - dx_le,
                         dh + z["te"] * dalpha - R * dgamma - dx_te])
    anchor = ENERGY_MOUNTING.anchor
    energy = 0.5 * (v[:4] @ (structure_mass + air) @ v[:4]
                    + anchor.mass * (dx_le**2 + dx_te**2)
                    + q[:4] @ structure_stiffness @ q[:4]
                    + anchor.stiffness * stretch @ stretch)
    power = (v[:4] @ structure_damping @ v[:4] + anchor.damping * rate @ rate
             + c * relative @ relative)
    return energy, power


def mechanical_state_matrix(section, c):
    """A of x' = A x at U = 0 from the model's M (with the air's added mass), C, K, G and
    B_u, the network a damper c: M q'' + C q' + K q = B_u u, u = -c G q'."""
    m = aeroelastic_model(ControlledSection(section, pinion_radius=R, mounting=ENERGY_MOUNTING))
    n = len(m.coordinates)
    mass = m.mass + m.aero.mass
    damping = m.damping + c * m.port_force @ m.port_velocity
    return np.block([[np.zeros((n, n)), np.eye(n)],
                     [-np.linalg.solve(mass, m.stiffness), -np.linalg.solve(mass, damping)]])


def quadratic_form(function):
    """The symmetric S with function(x) = x^T S x / 2, by polarisation on the unit vectors."""
    eye = np.eye(12)
    values = np.array([function(e) for e in eye])
    return np.array([[function(eye[i] + eye[j]) - values[i] - values[j] for j in range(12)]
                     for i in range(12)])


@pytest.mark.parametrize("c", [0.0, 2.0e4])
def test_energy_rate_is_minus_the_dampers_power(c):
    """dE/dt = x^T P_E A x = -P(x) for every x, i.e. sym(P_E A) = -P_D (P_E, P_D the forms of
    E and of P / 2, from the expressions written here; A from the model): the model's M, C, K,
    G and B_u are those of the Lagrangian, with the suspension acting at the pivot."""
    A = mechanical_state_matrix(ENERGY_SECTION, c)
    P_E = quadratic_form(lambda x: energy_and_power(ENERGY_SECTION, c, x)[0])
    P_D = quadratic_form(lambda x: energy_and_power(ENERGY_SECTION, c, x)[1] / 2.0)
    # in coordinates scaled to one order of energy (by diag(P_E)^-1/2) the identity's entries
    # are O(1..100), and the left side carries the rounding of M^-1 K and M^-1 C: a few eps
    # times cond(M) = 1.2 in those coordinates, times n; measured 6e-14 of the largest entry.
    # A suspension on ground instead of the pivot misses it by 1e-3 (c = 2e4) to 6e-2 (c = 0)
    scale = 1.0 / np.sqrt(np.diag(P_E))
    lhs = scale[:, None] * (P_E @ A + A.T @ P_E) / 2.0 * scale[None, :]
    rhs = -scale[:, None] * P_D * scale[None, :]
    np.testing.assert_allclose(lhs, rhs, rtol=0, atol=1e-11 * np.abs(rhs).max())


@pytest.mark.parametrize("c", [0.0, 2.0e4])
def test_energy_balance_along_a_trajectory(c):
    """E(0) - E(T) = the energy the dampers took, the integral of P over [0, T], on the exact
    trajectory x(t) = expm(A t) x0. The integral is composite Gauss-Legendre, 10 nodes on each
    of 80 panels of 0.05 s (x at node j of panel i is expm(A h)^i expm(A tau_j) x0): the
    power is a sum of exponentials e^{(s_i + s_j) t} with |s| < 40 1/s, and the 10-node rule's
    error on one panel is below (80 1/s * 0.05 s / 2)^20 / 20! = 4e-13 of its integral."""
    A = mechanical_state_matrix(ENERGY_SECTION, c)
    rng = np.random.default_rng(21)
    scale = np.array([0.1, 0.01, 0.05, 0.05, 0.1, 0.1])  # m and rad: of one order in energy
    x0 = np.concatenate([scale, scale]) * rng.standard_normal(12)
    panels, width = 80, 0.05
    nodes, weights = np.polynomial.legendre.leggauss(10)
    offsets = [expm(A * (0.5 * width * (node + 1.0))) for node in nodes]
    step = expm(A * width)
    dissipated, x = 0.0, x0
    for _ in range(panels):
        power = [energy_and_power(ENERGY_SECTION, c, offset @ x)[1] for offset in offsets]
        dissipated += 0.5 * width * weights @ power
        x = step @ x
    start = energy_and_power(ENERGY_SECTION, c, x0)[0]
    end = energy_and_power(ENERGY_SECTION, c, x)[0]
    assert dissipated > 0.01 * start  # the dampers do take a share (the test resolves it)
    # expm's relative accuracy (scaling and squaring: ~1e-14 here, A diagonalisable with
    # well-separated modes), 80 steps of it and the sum of 800 positive terms: measured
    # 5e-14 of E(0); a suspension on ground instead of the pivot misses it by 3% to 6%
    assert start - end == pytest.approx(dissipated, abs=1e-11 * start)


# --- the limits ----------------------------------------------------------------------------

def _without_extremes(spectrum, count, largest):
    """`spectrum` without its `count` eigenvalues of largest (or smallest) modulus."""
    order = np.argsort(np.abs(spectrum))
    return spectrum[order[:-count]] if largest else spectrum[order[count:]]


def _mismatch(actual, expected):
    """max |actual_i - expected_i| / |expected_i| over the least-distance pairing."""
    rows, cols = linear_sum_assignment(np.abs(actual[:, None] - expected[None, :]))
    return float(np.max(np.abs(actual[rows] - expected[cols]) / np.abs(expected[cols])))


SPRING_DAMPER = network(2.0e4, 1.0e4)


def test_a_heavy_mass_on_a_soft_suspension_is_inertial_ground():
    """m_a = m0 / eps, k_a = k0 eps, c_a = c0 eps (omega_a and zeta_a proportional to eps): the
    mass's dynamic compliance 1 / (m_a s^2) and the suspension's forces are O(eps) at the
    section's modes, so its closed-loop eigenvalues tend to the mounting "ground"'s at rate
    eps, and the mass's own four (held by the network's spring: |s| ~ sqrt(K eps / m0)) to 0."""
    grounded = closed_loop_poles(ControlledSection(BASE, pinion_radius=R, mounting=GROUND),
                                 SPRING_DAMPER, SPEED)
    m0, k0, c0 = 2500.0, 2500.0 * 0.6**2, 2.0 * 0.05 * 2500.0 * 0.6

    def spectrum(eps):
        mass, stiffness, damping = m0 / eps, k0 * eps, c0 * eps
        mounting = proof_mass(mass, math.sqrt(stiffness / mass),
                              damping / (2.0 * math.sqrt(stiffness * mass)))
        return closed_loop_poles(ControlledSection(BASE, pinion_radius=R, mounting=mounting),
                                 SPRING_DAMPER, SPEED)

    errors = []
    for eps in (1e-6, 1e-7):
        poles = spectrum(eps)
        own = np.sort(np.abs(poles))[:4]
        # the mass's own modes, below the section's slowest (the quartic lag at 0.043 1/s)
        assert own.max() < 0.1 * np.abs(grounded).min()
        errors.append(_mismatch(_without_extremes(poles, 4, largest=False), grounded))
    # rate eps (measured ratio 9.993 over these two, 9.9993 one decade further: the next
    # term is of higher order), and the eigenvalues' rounding (Bauer-Fike after balancing,
    # ~1e-14 relative) is far below errors[1] ~ 6e-7
    assert errors[0] < 1e-4
    assert errors[0] / errors[1] == pytest.approx(10.0, rel=0.02)


def hinge_mounted(section, mass):
    """The rigid limit's section, built here: the deck carries a mass `mass` at each hinge line
    (c_l b and c_t b), i.e. 2 m_a more at the deck's centre b (c_l + c_t) / 2 and the inertia
    m_a b^2 (c_t - c_l)^2 / 2 about it, with omega_h, omega_alpha rescaled to keep K_h and
    K_alpha (the suspension adds no stiffness once rigid)."""
    b, c_l, c_t = section.deck.half_chord, section.le_hinge, section.te_hinge
    heavier = section.with_deck(mass=section.deck.mass + 2.0 * mass,
                                inertia=section.deck.inertia + mass * b**2 * (c_t - c_l)**2 / 2)
    deck = section.deck
    return heavier.with_deck(
        heave_frequency=deck.heave_frequency * math.sqrt(section.total_mass / heavier.total_mass),
        pitch_frequency=deck.pitch_frequency * math.sqrt(section.inertia_alpha
                                                         / heavier.inertia_alpha))


def test_the_hinge_mounted_reference_has_the_masses_at_the_hinges():
    b, m_a = BASE.deck.half_chord, 2500.0
    heavier = hinge_mounted(BASE, m_a)
    c_l, c_t = BASE.le_hinge * b, BASE.te_hinge * b
    # a few roundings of sums of positive terms: < 1e-14 relative
    assert heavier.total_mass == pytest.approx(BASE.total_mass + 2 * m_a, rel=1e-14)
    assert heavier.static_moment_alpha - BASE.static_moment_alpha == pytest.approx(
        m_a * (c_l + c_t), rel=1e-9)  # a difference of two 1.1e4 kg m values: eps of them
    assert heavier.inertia_alpha == pytest.approx(
        BASE.inertia_alpha + m_a * (c_l**2 + c_t**2), rel=1e-14)
    # K_h = m' (omega_h sqrt(m / m'))^2 and K_alpha alike: four roundings, < 1e-15
    np.testing.assert_allclose(stiffness_matrix(heavier), stiffness_matrix(BASE), rtol=1e-15)


def test_a_rigid_suspension_is_the_hinge_mounting():
    """omega_a -> inf at fixed m_a: the suspension's stretch e_p = O(1 / omega_a^2) of the
    pivot's motion, so the eigenvalues tend to those of the mounting "hinge" on the deck carrying
    the masses at the hinge lines at rate omega_a^-2 (the damper's c_a ~ omega_a gives the
    next term, O(zeta_a omega / omega_a) relative), and the mass's own modes go to
    |s| ~ omega_a."""
    m_a, zeta = 2500.0, 0.05
    hinge = closed_loop_poles(ControlledSection(hinge_mounted(BASE, m_a), pinion_radius=R,
                                                mounting=HINGE), SPRING_DAMPER, SPEED)
    errors = []
    for omega in (1e3, 1e4):
        poles = closed_loop_poles(ControlledSection(BASE, pinion_radius=R,
                                                     mounting=proof_mass(m_a, omega, zeta)),
                                   SPRING_DAMPER, SPEED)
        assert np.sort(np.abs(poles))[-4] > 0.5 * omega  # the mass's own four modes
        errors.append(_mismatch(_without_extremes(poles, 4, largest=True), hinge))
    # rate 2 (measured 9.4e-4 and 9.4e-6, ratio 100.3): the next term is O(zeta_a omega /
    # omega_a) relative, below 1% at 1e3 for the 30 rad/s flap modes; the eigenvalues'
    # rounding, eps ||A|| ~ 2e-8 1/s at omega_a = 1e4 (||A|| ~ omega_a^2), is below 1e-6 of
    # the slowest mode (0.04 1/s), well below errors[1]
    assert errors[0] < 2e-3
    assert errors[0] / errors[1] == pytest.approx(100.0, rel=0.05)


@pytest.mark.parametrize("speed", [20.0, 45.0])
def test_reversed_wind_is_the_mirrored_deck_with_its_proof_masses(speed):
    mirrored = BASE.mirrored()
    omega = np.array([0.1, 0.6, 2.0, 30.0])
    plant = linearize(ControlledSection(BASE, pinion_radius=R, mounting=PROOF_MASSED,
                                        reverse_wind=True), speed)
    by_hand = linearize(ControlledSection(mirrored, pinion_radius=R, mounting=PROOF_MASSED), speed)

    def response(p):
        A, B, C = (np.asarray(x) for x in (p.A, p.B, p.C))
        return np.array([C @ np.linalg.solve(1j * w * np.eye(A.shape[0]) - A, B) for w in omega])

    expected = response(by_hand)[:, ::-1, ::-1]
    # two backward-stable solves as in test_anchor (Skeel's bound < 1e-12 of the largest
    # entry); 1e-10 is a hundred times that
    assert np.abs(response(plant) - expected).max() <= 1e-10 * np.abs(expected).max()


# --- the TMD baseline ----------------------------------------------------------------------

def test_the_tmd_is_the_proof_mass_loop_with_no_network():
    """Y = 0: the proof-mass plant's A, the open loop's (open_loop_model on the proof masses)
    and the free-flap TMD's are one matrix; the closed loop with Y = 0 has its eigenvalues;
    and the exact-C dynamic stiffness of the loop with Y = 0 is the TMD model's."""
    A = tmd_state_matrix(ControlledSection(BASE, mounting=PROOF_MASSED), SPEED, flaps="free")
    plant = linearize(ControlledSection(BASE, pinion_radius=R, mounting=PROOF_MASSED), SPEED)
    # exact: the same matrices through the same assembly
    np.testing.assert_array_equal(A, plant.A)
    np.testing.assert_array_equal(A, _state_space_matrices(
        open_loop_model(ControlledSection(BASE, mounting=PROOF_MASSED)), SPEED)[0])
    zero = network(0.0)
    poles = closed_loop_poles(ControlledSection(BASE, pinion_radius=R, mounting=PROOF_MASSED), zero,
                              SPEED)
    # Bauer-Fike after balancing, eps ||A|| kappa ~ 1e-14 of the largest |eigenvalue|, for
    # two eigenvalue computations of matrices that agree to a few eps
    assert_same_spectrum(poles, np.linalg.eigvals(A), rtol=1e-10)
    model = tmd_model(ControlledSection(BASE, mounting=PROOF_MASSED), flaps="free")
    assert model.ports == () and model.coordinates == tuple(plant.state_labels[:6])
    for omega in (0.3, 0.6, 2.0):
        loop = closed_loop_stiffness(ControlledSection(BASE, pinion_radius=R,
                                                        mounting=PROOF_MASSED), zero, SPEED,
                                      [omega])[0]
        c_value = theodorsen(np.array([omega * model.half_chord / SPEED]))[0]
        # exact: Y = 0 adds j omega B_u 0 G = 0 to the same Z
        np.testing.assert_array_equal(loop, dynamic_stiffness(model, SPEED, omega, c_value))


def test_a_tmd_changes_the_flutter_speed():
    """The masses matter: the free-flap TMD's flutter (the open loop of the proof-mass
    section) is not the bare section's. Measured: 52.8 -> 57.9 m/s with these masses (7% of
    the deck's mass each, omega_a 0.6 rad/s near the flutter frequency 0.7 rad/s)."""
    bare = flutter_point(BASE)
    tmd = tmd_critical_speed(ControlledSection(BASE, mounting=PROOF_MASSED), flaps="free")
    assert tmd.frequency > 0.1  # flutter, not divergence
    assert abs(tmd.speed - bare.speed) > 0.01 * bare.speed  # physics, far above 1e-8


def test_locked_flaps_are_the_limit_of_stiff_hinges():
    """beta = gamma = 0 is the limit of flap springs omega_beta -> inf: the free-flap TMD's
    eigenvalues without the flaps' own modes (|s| ~ omega_beta) tend to the locked TMD's at
    rate omega_beta^-2 (the flaps' inertial and aerodynamic coupling over their stiffness)."""
    locked = np.linalg.eigvals(tmd_state_matrix(ControlledSection(BASE, mounting=PROOF_MASSED),
                                                SPEED,
                                                flaps="locked"))
    assert tmd_model(ControlledSection(BASE, mounting=PROOF_MASSED),
                     flaps="locked").coordinates == (
        "h", "alpha", "anchor_le", "anchor_te")
    errors = []
    for omega in (1e3, 1e4):
        stiff = BASE.with_flaps(frequency=omega)
        free = np.linalg.eigvals(tmd_state_matrix(ControlledSection(stiff, mounting=PROOF_MASSED),
                                                  SPEED,
                                                  flaps="free"))
        errors.append(_mismatch(_without_extremes(free, 4, largest=True), locked))
    # rate 2: measured 2.7e-7 and 2.7e-9, ratios 100.04, 100.01, 99.91 per decade from
    # 3e2 to 3e4 rad/s, so neither the next term nor the eigenvalues' rounding (geev balances
    # the stiff flap rows away) reaches 1% of the ratio
    assert errors[0] < 1e-5
    assert errors[0] / errors[1] == pytest.approx(100.0, rel=0.01)


def test_tmd_exact_flutter_continues_the_quartic_crossing():
    """tmd_flutter_point_exact: with either flaps, a neutral point of the TMD's exact-C dynamic
    stiffness near the quartic crossing (measured 57.944 vs 57.948 m/s free, 58.358 vs
    58.363 m/s locked)."""
    for flaps in TMD_FLAPS:
        quartic = tmd_critical_speed(ControlledSection(BASE, mounting=PROOF_MASSED), flaps=flaps)
        exact = tmd_flutter_point_exact(ControlledSection(BASE, mounting=PROOF_MASSED), flaps=flaps)
        # a model difference: the quartic is within 0.5% of C(k), and so is the crossing
        assert exact.speed == pytest.approx(quartic.speed, rel=0.005)
        model = tmd_model(ControlledSection(BASE, mounting=PROOF_MASSED), flaps=flaps)
        c_value = theodorsen(np.array([exact.frequency * model.half_chord / exact.speed]))[0]
        Z = dynamic_stiffness(model, exact.speed, exact.frequency, c_value)
        scale = 1.0 / np.sqrt(np.diag(model.stiffness))
        singular = np.linalg.svd(scale[:, None] * Z * scale[None, :], compute_uv=False)
        # a root to a relative step 1e-12 of a determinant of slope O(1): ~1e-12, plus eps
        # (measured 5e-17 and 4e-17)
        assert singular[-1] < 1e-9 * singular[0]


@pytest.mark.parametrize("speed", [8.0, 45.0])
def test_proof_mass_state_space_equals_frequency_domain_construction(speed):
    """As tests/models/test_anchor.py for the proof-mass plant: quartic C in both forms."""
    omega = np.array([0.05, 0.3, 0.6, 0.9, 2.0, 7.0, 30.0, 120.0])
    plant = linearize(ControlledSection(BASE, pinion_radius=R, mounting=PROOF_MASSED), speed)
    A, B, C = (np.asarray(x) for x in (plant.A, plant.B, plant.C))
    state_space = np.array([C @ np.linalg.solve(1j * w * np.eye(A.shape[0]) - A, B)
                            for w in omega])
    direct = frequency_response_exact(ControlledSection(BASE, pinion_radius=R,
                                                         mounting=PROOF_MASSED), speed, omega,
                                       approximation="quartic")
    # both backward-stable solves, as in test_anchor: Skeel's componentwise bound is below
    # 1/300 of this tolerance
    np.testing.assert_allclose(state_space, direct, rtol=1e-9,
                               atol=1e-12 * np.abs(direct).max())


def test_tmd_divergence_is_the_section_s_or_the_locked_plate_s():
    """A TMD stores no energy statically (x_a = z_p): with free flaps the divergence is the
    bare section's, with locked flaps the flat plate's sqrt(K_alpha / (pi rho b^2 C(0)))
    (moment about mid-chord pi rho U^2 b^2 C(0) alpha, K_alpha = I_alpha omega_alpha^2)."""
    # both solve eigenproblems whose matrices agree to a few eps (eps cond(K) ~ 1e-12)
    assert tmd_divergence_speed(ControlledSection(BASE, mounting=PROOF_MASSED),
                                flaps="free") == pytest.approx(
        divergence_speed(ControlledSection(BASE)), rel=1e-9)
    deck = BASE.deck
    plate = math.sqrt(BASE.inertia_alpha * deck.pitch_frequency**2
                      / (math.pi * deck.air_density * deck.half_chord**2))
    assert tmd_divergence_speed(ControlledSection(BASE, mounting=PROOF_MASSED), flaps="locked",
                                approximation="exact") == \
        pytest.approx(plate, rel=1e-9)


@pytest.mark.parametrize("K", [1.0e2, 1.0e4, 1.0e6])
def test_static_rack_spring_on_a_proof_mass_is_a_hinge_spring_in_series(K):
    """No air acts on the mass, so statically x_a minimises K (y - x_a)^2 / 2 + k_a (x_a -
    z_p)^2 / 2 (y the rack's displacement): the two springs in series between rack and pivot,
    y - z_p = -r beta, i.e. the "deck" coupling's hinge spring with K k_a / (K + k_a)."""
    k_a = PROOF.stiffness
    proof = divergence_speed(ControlledSection(BASE, pinion_radius=R, mounting=PROOF_MASSED),
                             approximation="exact", rack_stiffness=K)
    hinge = divergence_speed(ControlledSection(BASE, pinion_radius=R, mounting=HINGE),
                             approximation="exact", rack_stiffness=K * k_a / (K + k_a))
    # two static eigenproblems whose entries agree to a few eps, each speed to
    # eps (cond(K) + kappa ||K^-1 Ks|| / mu) / 2 (test_anchor: < 4e-12); 1e-9 is 250 times that
    assert proof == pytest.approx(hinge, rel=1e-9)
    # and the carrier matters: the same spring on a ground anchor gives another speed (0.4%
    # at K = 100 to 3.6% at 1e6, measured), far beyond the agreement above
    other = divergence_speed(ControlledSection(BASE, pinion_radius=R,
                                                mounting=Mounting("anchor", anchor=PROOF)),
                              approximation="exact", rack_stiffness=K)
    assert abs(other - proof) > 1e-6 * proof


def test_den_hartog_fixed_points_of_the_heave_tmd():
    """The symmetric deck (equal flaps: S_alpha = 0 and c_l = -c_t, so heave and the masses'
    common motion decouple from pitch) with locked flaps at U = 0: heave of mass
    M_p = m + pi rho b^2 (the flat plate's added mass), K_h, and a TMD of mass 2 m_a on 2 k_a.
    Den Hartog (Mechanical Vibrations, 4th ed., 1956, Sec. 3.3): every damping ratio's
    receptance |h| K_h / F passes through two fixed points, g^2 the roots of
    g^4 - 2 g^2 (1 + f^2 + mu f^2) / (2 + mu) + 2 f^2 / (2 + mu) = 0 (g = omega / omega_p,
    f = omega_a / omega_p, mu = 2 m_a / M_p), and with f = 1 / (1 + mu) both lie at
    sqrt(1 + 2 / mu). An exact identity of the 2-DOF system."""
    section = BridgeSection()
    b, rho = section.deck.half_chord, section.deck.air_density
    primary = section.total_mass + math.pi * rho * b**2
    stiffness = section.total_mass * section.deck.heave_frequency**2
    omega_p = math.sqrt(stiffness / primary)
    mu = 0.05
    m_a = mu * primary / 2.0

    def fixed_point_heights(f, zeta):
        model = tmd_model(ControlledSection(section, mounting=proof_mass(m_a, f * omega_p, zeta)),
                          flaps="locked")
        # the plate's added mass in heave, pi rho b^2 (Theodorsen); rounding only
        assert model.aero.mass[0, 0] == pytest.approx(math.pi * rho * b**2, rel=1e-14)
        g2 = np.roots([1.0, -2.0 * (1.0 + f**2 + mu * f**2) / (2.0 + mu),
                       2.0 * f**2 / (2.0 + mu)])
        heights = []
        for w in omega_p * np.sqrt(g2.real):
            Z = model.stiffness - w**2 * (model.mass + model.aero.mass) + 1j * w * model.damping
            heights.append(abs(np.linalg.solve(Z, np.eye(len(Z))[0])[0]) * stiffness)
        return np.array(heights)

    for zeta in (0.02, 0.1, 0.5):
        # eps cond(Z) with cond(Z) < 4e5 at the fixed points: < 1e-10
        np.testing.assert_allclose(fixed_point_heights(1.0 / (1.0 + mu), zeta),
                                   math.sqrt(1.0 + 2.0 / mu), rtol=1e-10)
    # tightness: tuned to omega_p instead, the fixed points still do not move with zeta but
    # their heights differ (0.73 and 1.37 times sqrt(1 + 2 / mu)), far beyond the rounding
    mistuned = [fixed_point_heights(1.0, zeta) for zeta in (0.05, 0.3)]
    np.testing.assert_allclose(mistuned[0], mistuned[1], rtol=1e-10)
    assert abs(mistuned[0][0] - mistuned[0][1]) > 0.1 * mistuned[0].max()


@pytest.mark.parametrize("section, mounting, flaps, match", [
    (BASE, GROUND, "free", r"^controlled\.mounting: expected a models\.Mounting of far side "
                           r"'proof' .*found Mounting\(far_side='ground'"),
    (BASE, Mounting("anchor", anchor=PROOF), "free",
     r"^controlled\.mounting: expected a models\.Mounting of far side 'proof' .*"
     r"far_side='anchor'"),
    (BASE, PROOF, "free", r"^controlled\.mounting: expected a models\.Mounting, "
                          r"found AnchorParameters"),
    (BASE, PROOF_MASSED, "clamped", r"^flaps must be one of \('free', 'locked'\), got 'clamped'$"),
    (BASE, PROOF_MASSED, None, r"^flaps must be one of \('free', 'locked'\), got None$"),
    (BASE.without_flaps(), PROOF_MASSED, "locked", r"^section has no flap"),
    ("deck", PROOF_MASSED, "free",
     r"^controlled\.section: expected a models\.BridgeSection, found str$"),
])
def test_bad_tmd_arguments_are_named(section, mounting, flaps, match):
    assert TMD_FLAPS == ("free", "locked")
    with pytest.raises(InvalidParameterError, match=match):
        tmd_model(ControlledSection(section, mounting=mounting), flaps=flaps)
    with pytest.raises(InvalidParameterError, match=match):
        tmd_state_matrix(ControlledSection(section, mounting=mounting), SPEED, flaps=flaps)


def test_bad_tmd_wind_speed_is_named():
    with pytest.raises(InvalidParameterError, match=r"^wind_speed must be finite and > 0"):
        tmd_state_matrix(ControlledSection(BASE, mounting=PROOF_MASSED), -1.0, flaps="free")


def test_open_loop_buffeting_keeps_the_tmds():
    """With no network the buffeting models keep the proof masses (as open_loop_model does), and
    the TMDs change the response (the paper's deck at 45 m/s, rational model: pitch RMS
    0.0433 -> 0.0248 rad, heave 1.31 -> 1.19 m). The paper's deck shares its gust-load fit
    with tests/models/test_buffeting.py."""
    section = BridgeSection()
    tmd = buffeting_rms_rational(ControlledSection(section, mounting=PROOF_MASSED), 45.0)
    bare = buffeting_rms_rational(ControlledSection(BridgeSection()), 45.0)
    assert tmd.pitch < 0.8 * bare.pitch  # physics: 43% less, far beyond any rounding
    A, _, outputs, _ = buffeting_state_space(ControlledSection(section, mounting=PROOF_MASSED),
                                             45.0)
    assert outputs["coordinates"].shape[0] == 6  # h, alpha, beta, gamma and the two masses


@pytest.mark.slow
def test_open_loop_buffeting_of_the_tmd_exact_and_rational_agree():
    """As on the bare deck (tests/models/test_buffeting.py), with the TMDs on it."""
    section = BridgeSection()
    exact = buffeting_rms_exact(ControlledSection(section, mounting=PROOF_MASSED), 45.0)
    rational = buffeting_rms_rational(ControlledSection(section, mounting=PROOF_MASSED), 45.0)
    # a model difference (the quartic's rational forms against the exact C and gust
    # admittance), not rounding: 0.25% and 0.07% here
    np.testing.assert_allclose([rational.heave, rational.pitch], [exact.heave, exact.pitch],
                               rtol=0.02)


def test_tmd_exact_flutter_from_a_divergence_is_a_typed_error():
    with pytest.raises(CriticalSpeedNotFoundError, match=r"static divergence, not flutter"):
        tmd_flutter_point_exact(ControlledSection(BASE, mounting=PROOF_MASSED), flaps="locked",
                                initial=FlutterPoint(speed=60.0, frequency=0.0))


@pytest.mark.parametrize("flaps", TMD_FLAPS)
def test_tmd_state_matrix_coefficients_are_the_state_matrix_in_u(flaps):
    """A_0 + U A_1 + U^2 A_2 against tmd_state_matrix at three speeds: the same assembly
    summed in another order: equal up to rounding, eps x a few terms x the U^2 scale, ~1e-13
    relative; 1e-10 leaves a wide margin on any IEEE-754 machine."""
    from models import tmd_state_matrix_coefficients

    A0, A1, A2 = tmd_state_matrix_coefficients(ControlledSection(BASE, mounting=PROOF_MASSED),
                                               flaps=flaps)
    for speed in (4.0, SPEED, 61.5):
        expected = tmd_state_matrix(ControlledSection(BASE, mounting=PROOF_MASSED), speed,
                                    flaps=flaps)
        np.testing.assert_allclose(A0 + speed * A1 + speed**2 * A2, expected, rtol=1e-10,
                                   atol=1e-10 * np.abs(expected).max())
    with pytest.raises(InvalidParameterError, match="flaps must be one of"):
        tmd_state_matrix_coefficients(ControlledSection(BASE, mounting=PROOF_MASSED),
                                      flaps="welded")
