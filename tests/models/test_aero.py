"""Tests of models/aero.py: eqs (5)-(9) with errata E2 against an independent quadrature.

aero_quadrature.deck_gaf computes the whole GAF from the mode shapes and the kernel alone
(no T or Y function).  It is first checked on the classical Theodorsen lift and moment,
and on Theodorsen's one-flap loads, before it is used to check the two-flap deck.
"""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from models.aero import AeroCoefficients, aero_coefficients, aero_matrix
from models.exceptions import InvalidParameterError
from models.theodorsen import theodorsen
from models.thin_aerofoil import t_functions

from aero_quadrature import a_adaptive, a_series, deck_gaf, hinge_ramp, step

FIELDS = ("mass", "damping", "stiffness", "circulation", "downwash_rate", "downwash_displacement")
B, RHO = 15.0, 1.23  # Akashi-Kaikyo half chord [m] and air density [kg/m^3] (Table 2)
AKASHI_TE = 1.0 - 1.5579 / 15.0  # optimal flap chord 1.5579 m on b = 15 m (Section 4)
# Closed forms vs quadrature: the series reaches ~1e-12 of the largest entry (its tail is
# O(1/N^2)), the nested adaptive quadrature its requested 1e-10 per piece; 1e-8 of each array's
# largest entry leaves a hundred for entries that are differences of A terms (damping).
GAF_RTOL = 1e-8
EPS = np.finfo(float).eps

# Natural size of each array's entries (rho b^4 for mass, ...), for arrays that vanish.
NATURAL_SCALE = dict(mass=RHO * B**4, damping=RHO * B**3, stiffness=RHO * B**2,
                     circulation=RHO * B**2, downwash_rate=B, downwash_displacement=1.0)

CASES = [
    (-1.0, 0.6),  # no LE flap
    (-0.5, 1.0),  # no TE flap
    (-0.3, 0.7),  # asymmetric hinges
    (-0.9, -0.2),  # both hinges ahead of mid-chord
    (-0.1, 0.05),  # long flaps
    (-AKASHI_TE, AKASHI_TE),  # the paper's design
    (-1.0, 1.0),  # no flaps at all
]


def _assert_matches(closed: AeroCoefficients, reference: dict, rtol: float, label: str):
    for name in FIELDS:
        ref = reference[name]
        # Entries are compared relative to the largest entry of each array; an all-zero
        # array (no flaps) is compared at a thousandth of its natural scale.
        scale = max(np.max(np.abs(ref)), 1e-3 * NATURAL_SCALE[name])
        assert_allclose(getattr(closed, name), ref, rtol=0, atol=rtol * scale,
                        err_msg=f"{label}: {name}")


@pytest.mark.parametrize("le_hinge, te_hinge", CASES)
def test_closed_forms_match_mode_shape_quadrature(le_hinge, te_hinge):
    closed = aero_coefficients(B, RHO, le_hinge, te_hinge)
    reference = deck_gaf(B, RHO, le_hinge, te_hinge)
    _assert_matches(closed, reference, GAF_RTOL, f"(c_l, c_t) = ({le_hinge}, {te_hinge})")


def test_closed_forms_match_quadrature_on_random_hinges():
    rng = np.random.default_rng(20261213)
    for _ in range(4):
        le_hinge, te_hinge = np.sort(rng.uniform(-1.0, 1.0, size=2))
        closed = aero_coefficients(B, RHO, float(le_hinge), float(te_hinge))
        reference = deck_gaf(B, RHO, float(le_hinge), float(te_hinge))
        _assert_matches(closed, reference, GAF_RTOL, f"random ({le_hinge}, {te_hinge})")


def test_quadrature_methods_agree():
    # The sine series and nested adaptive quadrature are independent ways to get A[f, g].
    for f, g in [(step(-0.4), step(0.7)), (hinge_ramp(-0.4), hinge_ramp(0.7)),
                 (step(0.7), hinge_ramp(-0.4)), (hinge_ramp(AKASHI_TE), hinge_ramp(AKASHI_TE))]:
        # a_adaptive requests 1e-10 on each of its <= 5 pieces per level: (5 + 5 max|f| 2)
        # 1e-10 / pi < 6e-10 for |f| <= 1.4; the series' tail ~1e-12
        assert_allclose(a_series(f, g), a_adaptive(f, g), rtol=0, atol=1e-9)


def test_adaptive_quadrature_gaf_on_akashi_deck():
    le, te = -AKASHI_TE, AKASHI_TE
    reference = deck_gaf(B, RHO, le, te, method=a_adaptive)
    _assert_matches(aero_coefficients(B, RHO, le, te), reference, GAF_RTOL, "adaptive")


def test_quadrature_formulation_reproduces_classical_theodorsen():
    # Theodorsen (Rep. 496), a = 0, rigid plate (no flaps), per unit span:
    #   L = -rho b^2 (pi hdd + pi U alphad) - 2 pi rho U b C Q,
    #   M = -rho b^2 (pi/2 U b alphad + pi/8 b^2 alphadd) + pi rho U b^2 C Q,
    #   Q = hd + U alpha + b/2 alphad.
    gaf = deck_gaf(B, RHO, -1.0, 1.0)
    # Shapes 1 and x have finite sine series (F_n = 0 beyond n = 2, to a few eps of rounding),
    # so A is exact to a few eps; the weights are quad of entire integrands, which its
    # 21-point Gauss-Kronrod rule resolves to rounding: 1e-12 is thousands of eps.
    k = RHO * B**2
    pi = math.pi
    assert_allclose(gaf["mass"][:2, :2], k * np.array([[pi, 0.0], [0.0, pi / 8 * B**2]]),
                    rtol=1e-12, atol=1e-12 * k)
    assert_allclose(gaf["damping"][:2, :2], k * np.array([[0.0, pi], [0.0, pi / 2 * B]]),
                    rtol=1e-12, atol=1e-12 * k)
    assert_allclose(gaf["stiffness"][:2, :2], 0.0, atol=1e-12 * k)
    assert_allclose(gaf["circulation"][:2], [-2 * pi * RHO * B, pi * RHO * B**2], rtol=1e-12)
    assert_allclose(gaf["downwash_rate"][:2], [1.0, B / 2], rtol=1e-12)
    assert_allclose(gaf["downwash_displacement"][:2], [0.0, 1.0], atol=1e-14)


def _theodorsen_one_flap(c: float) -> dict:
    """Theodorsen's wing-flap loads (Rep. 496, a = 0) on (h, alpha, flap), from T1..T12.

    L   = -rho b^2 [U pi alphad + pi hdd - U T4 betad - T1 b betadd] - 2 pi rho U b C Q
    M   = -rho b^2 [pi/2 U b alphad + pi/8 b^2 alphadd + (T4 + T10) U^2 beta
                    + (T1 - T8 - c T4 + T11/2) U b betad - (T7 + c T1) b^2 betadd]
          + pi rho U b^2 C Q
    M_b = -rho b^2 [(-2 T9 - T1 - T4/2) U b alphad - (T7 + c T1) b^2 alphadd
                    + (T5 - T4 T10)/pi U^2 beta - T4 T11/(2 pi) U b betad
                    - T3/pi b^2 betadd - T1 b hdd] - rho U b^2 T12 C Q
    Q   = U alpha + hd + b/2 alphad + T10/pi U beta + b T11/(2 pi) betad
    """
    t = t_functions(c)
    pi, b, k = math.pi, B, RHO * B**2
    mass = k * np.array([
        [pi, 0.0, -t.T1 * b],
        [0.0, pi / 8 * b**2, -(t.T7 + c * t.T1) * b**2],
        [-t.T1 * b, -(t.T7 + c * t.T1) * b**2, -t.T3 / pi * b**2],
    ])
    damping = k * np.array([
        [0.0, pi, -t.T4],
        [0.0, pi / 2 * b, (t.T1 - t.T8 - c * t.T4 + t.T11 / 2) * b],
        [0.0, (-2 * t.T9 - t.T1 - t.T4 / 2) * b, -t.T4 * t.T11 / (2 * pi) * b],
    ])
    stiffness = k * np.array([
        [0.0, 0.0, 0.0],
        [0.0, 0.0, t.T4 + t.T10],
        [0.0, 0.0, (t.T5 - t.T4 * t.T10) / pi],
    ])
    return {
        "mass": mass, "damping": damping, "stiffness": stiffness,
        "circulation": np.array([-2 * pi * RHO * b, pi * RHO * b**2, -t.T12 * RHO * b**2]),
        "downwash_rate": np.array([1.0, b / 2, b * t.T11 / (2 * pi)]),
        "downwash_displacement": np.array([0.0, 1.0, t.T10 / pi]),
    }


@pytest.mark.parametrize("te_hinge", [0.2, 0.6, AKASHI_TE])
def test_one_flap_deck_reproduces_theodorsen_wing_flap(te_hinge):
    # c_l = -1: no LE flap; (h, alpha, gamma) must carry Theodorsen's wing-flap loads.
    keep = [0, 1, 3]
    closed = aero_coefficients(B, RHO, -1.0, te_hinge)
    classical = _theodorsen_one_flap(te_hinge)
    for name in FIELDS:
        value = getattr(closed, name)
        value = value[np.ix_(keep, keep)] if value.ndim == 2 else value[keep]
        scale = np.max(np.abs(classical[name]))
        # two closed forms in the same T-functions, O(10) flops each: a few eps of the
        # array's largest entry; 1e-12 (4500 eps) leaves room for cancellation
        assert_allclose(value, classical[name], rtol=0, atol=1e-12 * scale, err_msg=name)


@pytest.mark.parametrize("le_hinge, te_hinge, index", [(-1.0, 0.5, 2), (-0.5, 1.0, 3)])
def test_zero_chord_flap_rows_and_columns_vanish(le_hinge, te_hinge, index):
    closed = aero_coefficients(B, RHO, le_hinge, te_hinge)
    for name in ("mass", "damping", "stiffness"):
        matrix = getattr(closed, name)
        # a zero-chord flap's T-functions (sqrt(1 - c^2) = 0, arccos c in {0, pi}) cancel to
        # a few eps of the array's scale; 1e-12 is 4500 eps
        scale = np.max(np.abs(matrix))
        assert np.max(np.abs(matrix[index, :])) <= 1e-12 * scale, name
        assert np.max(np.abs(matrix[:, index])) <= 1e-12 * scale, name
    for name in ("circulation", "downwash_rate", "downwash_displacement"):
        vector = getattr(closed, name)
        assert abs(vector[index]) <= 1e-12 * np.max(np.abs(vector)), name


@pytest.mark.parametrize("le_hinge, te_hinge", CASES[:6])
def test_added_mass_symmetric_positive_definite(le_hinge, te_hinge):
    mass = aero_coefficients(B, RHO, le_hinge, te_hinge).mass
    # (i, j) and (j, i) are different closed forms of one number, O(10) flops each: a few
    # eps of the largest entry; 1e-13 is 450 eps
    assert_allclose(mass, mass.T, rtol=0, atol=1e-13 * np.max(np.abs(mass)))
    # A zero-chord flap leaves a row that vanishes to rounding; leave it out.
    active = [i for i in range(4) if np.max(np.abs(mass[i])) > 1e-12 * np.max(np.abs(mass))]
    eig = np.linalg.eigvalsh(mass[np.ix_(active, active)])
    assert eig.min() > 0.0


@pytest.mark.parametrize("le_hinge, te_hinge", [(-0.3, 0.7), (-0.9, 0.1), (-1.0, 0.5)])
def test_added_mass_mirror_symmetry(le_hinge, te_hinge):
    # Reflecting the deck (x -> -x) maps hinges (c_l, c_t) to (-c_t, -c_l) and the
    # coordinates (h, alpha, beta, gamma) to (h, -alpha, gamma, beta); the kernel is
    # reflection invariant, so the apparent mass must transform accordingly.
    P = np.array([[1, 0, 0, 0], [0, -1, 0, 0], [0, 0, 0, 1], [0, 0, 1, 0]], dtype=float)
    mass = aero_coefficients(B, RHO, le_hinge, te_hinge).mass
    mirrored = aero_coefficients(B, RHO, -te_hinge, -le_hinge).mass
    # the closed forms at c and -c (arccos(-c) = pi - arccos c, to an ulp): a few eps of the
    # largest entry; 1e-13 is 450 eps
    assert_allclose(mirrored, P @ mass @ P, rtol=0, atol=1e-13 * np.max(np.abs(mass)))


def test_steady_flat_plate_and_flap_effectiveness():
    # Quasi-steady (omega -> 0, C = 1): lift slope 2 pi per unit chord, centre of pressure at
    # the quarter chord, and Glauert's flap effectiveness dC_L/d gamma = 2 (arccos c + sqrt(1-c^2)).
    U, c_t = 30.0, 0.5
    coeffs = aero_coefficients(B, RHO, -1.0, c_t)
    G = aero_matrix(coeffs, U, 0.0, theodorsen(0.0))
    q_dyn_chord = 0.5 * RHO * U**2 * (2 * B)
    # closed forms against closed forms, O(10) flops without cancellation: a few eps
    assert_allclose(-G[0, 1] / q_dyn_chord, 2 * math.pi, rtol=1e-12)  # lift is -L (L down)
    assert_allclose(G[1, 1] / -G[0, 1], B / 2, rtol=1e-12)  # lift at x = -b/2
    glauert = 2 * (math.acos(c_t) + math.sqrt(1 - c_t**2))
    assert_allclose(-G[0, 3] / q_dyn_chord, glauert, rtol=1e-12)


def test_aero_matrix_consistent_with_time_domain_form():
    # F = G(j omega) q for q(t) = Re(q e^{j omega t}) means G = -(s^2 M + s U D + U^2 K)
    # + U C w (s r + U d)^T; check one entry built by hand from the arrays.
    coeffs = aero_coefficients(B, RHO, -AKASHI_TE, AKASHI_TE)
    U, omega = 45.0, 1.3
    C = complex(theodorsen(omega * B / U))
    G = aero_matrix(coeffs, U, omega, C)
    s = 1j * omega
    i, j = 2, 3
    expected = (-(s**2 * coeffs.mass[i, j] + s * U * coeffs.damping[i, j]
                  + U**2 * coeffs.stiffness[i, j])
                + U * C * coeffs.circulation[i] * (s * coeffs.downwash_rate[j]
                                                    + U * coeffs.downwash_displacement[j]))
    assert G.shape == (4, 4)
    # the same terms summed in another association: a few eps of the sum of their moduli
    terms = [s**2 * coeffs.mass[i, j], s * U * coeffs.damping[i, j], U**2 * coeffs.stiffness[i, j],
             U * C * coeffs.circulation[i] * s * coeffs.downwash_rate[j],
             U**2 * C * coeffs.circulation[i] * coeffs.downwash_displacement[j]]
    assert_allclose(G[i, j], expected, rtol=0, atol=8 * EPS * sum(abs(t) for t in terms))
    # exact: negating omega and conjugating C only flip signs of imaginary parts, which
    # every IEEE operation reproduces exactly
    assert_allclose(aero_matrix(coeffs, U, -omega, np.conj(C)), np.conj(G), rtol=0, atol=0)


def test_aero_matrix_of_an_array_is_the_stack_of_its_frequencies():
    """The same elementwise operations in the same order per frequency: bitwise equal."""
    coeffs = aero_coefficients(B, RHO, -AKASHI_TE, AKASHI_TE)
    U, omega = 45.0, np.array([0.0, 0.3, 1.3, 7.0])
    C = theodorsen(omega * B / U)
    stacked = aero_matrix(coeffs, U, omega, C)
    assert stacked.shape == (4, 4, 4)
    for w, c, G in zip(omega, C, stacked):
        assert np.array_equal(G, aero_matrix(coeffs, U, w, c))


def test_coefficients_are_read_only():
    coeffs = aero_coefficients(B, RHO, -0.5, 0.5)
    with pytest.raises(ValueError):
        coeffs.mass[0, 0] = 1.0


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(half_chord=0.0), "half_chord"),
        (dict(half_chord=-1.0), "half_chord"),
        (dict(half_chord=float("nan")), "half_chord"),
        (dict(half_chord="15"), "half_chord"),
        (dict(air_density=0.0), "air_density"),
        (dict(air_density=float("inf")), "air_density"),
        (dict(le_hinge=-1.1), "le_hinge"),
        (dict(te_hinge=1.01), "te_hinge"),
        (dict(te_hinge=float("nan")), "te_hinge"),
        (dict(le_hinge=0.5, te_hinge=0.5), "le_hinge must be < te_hinge"),
        (dict(le_hinge=0.6, te_hinge=0.2), "le_hinge must be < te_hinge"),
        (dict(le_hinge=True), "le_hinge"),
    ],
)
def test_aero_coefficients_bad_arguments(kwargs, match):
    args = dict(half_chord=B, air_density=RHO, le_hinge=-0.5, te_hinge=0.5)
    args.update(kwargs)
    with pytest.raises(InvalidParameterError, match=match):
        aero_coefficients(**args)
    with pytest.raises(ValueError):
        aero_coefficients(**args)


@pytest.mark.parametrize(
    "args, match",
    [
        ((None, 30.0, 1.0, 0.5), "coeffs must be AeroCoefficients"),
        (("ok", 0.0, 1.0, 0.5), "wind_speed"),
        (("ok", 30.0, float("nan"), 0.5), "omega"),
        (("ok", 30.0, 1.0, complex(float("nan"), 0.0)), "theodorsen_value"),
        (("ok", 30.0, 1.0, "C"), "theodorsen_value"),
        (("ok", 30.0, [1.0, 2.0], 0.5), "theodorsen_value must have omega's shape"),
        (("ok", 30.0, [1.0, float("inf")], [0.5, 0.5]), "omega"),
    ],
)
def test_aero_matrix_bad_arguments(args, match):
    coeffs = aero_coefficients(B, RHO, -0.5, 0.5)
    args = tuple(coeffs if a == "ok" else a for a in args)
    with pytest.raises(InvalidParameterError, match=match):
        aero_matrix(*args)


def test_aero_coefficients_shape_checked():
    with pytest.raises(InvalidParameterError, match="mass must have shape"):
        AeroCoefficients(mass=np.zeros((3, 3)), damping=np.zeros((4, 4)),
                         stiffness=np.zeros((4, 4)), circulation=np.zeros(4),
                         downwash_rate=np.zeros(4), downwash_displacement=np.zeros(4))
    with pytest.raises(InvalidParameterError, match="downwash_rate must have shape"):
        AeroCoefficients(mass=np.zeros((2, 2)), damping=np.zeros((2, 2)),
                         stiffness=np.zeros((2, 2)), circulation=np.zeros(2),
                         downwash_rate=np.zeros(3), downwash_displacement=np.zeros(2))
