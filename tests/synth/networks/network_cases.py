"""Random positive-real admittances and the check of their networks, for the network tests.

Biquadratics are drawn by rejection: numerator and denominator are random Hurwitz
quadratics (a complex pair with damping ratio 0.03-1 half of the time, two real roots
otherwise, magnitudes 0.1-10 rad/s) times a gain 0.1-10, kept when the closed-form PR test
of a biquadratic holds: all coefficients positive and (sqrt(a f) - sqrt(c d))^2 <= b e for
(a s^2 + b s + c) / (d s^2 + e s + f) (the classical biquadratic PR test). Bicubics and
biquartics are built constructively, as the parallel (sum of admittances) or series (sum of
impedances) connection of a PR biquadratic and a PR bilinear, or of two PR biquadratics.
`realise_checked` realises one and checks the network independently on a grid of its own.
Used by test_network_random.py (fixed seeds) and test_seeds_slow.py (further seeds).
"""

import numpy as np

from synth.networks.realize import CHECK_CAP, check_grid, realize_admittance
from synth.networks.check import SPREAD_FACTOR, rounding_floor

POLYMUL, POLYADD = np.polymul, np.polyadd


def random_quadratic(rng):
    if rng.random() < 0.5:
        omega, zeta = 10 ** rng.uniform(-1, 1), 10 ** rng.uniform(-1.5, 0)
        return np.array([1.0, 2 * zeta * omega, omega ** 2])
    return np.poly(-(10 ** rng.uniform(-1, 1, 2)))


def is_pr_biquadratic(num, den) -> bool:
    (a, b, c), (d, e, f) = num, den
    return min(num.min(), den.min()) > 0 and (np.sqrt(a * f) - np.sqrt(c * d)) ** 2 <= b * e


def random_biquadratic(rng):
    while True:
        num, den = 10 ** rng.uniform(-1, 1) * random_quadratic(rng), random_quadratic(rng)
        if is_pr_biquadratic(num, den):
            return num, den


def random_bilinear(rng):
    zero, pole = 10 ** rng.uniform(-1, 1, 2)
    return 10 ** rng.uniform(-1, 1) * np.array([1.0, zero]), np.array([1.0, pole])


def connect(rng, f, g):
    """f and g in parallel or (half the time) in series."""
    (n1, d1), (n2, d2) = f, g
    cross = POLYADD(POLYMUL(n1, d2), POLYMUL(n2, d1))
    if rng.random() < 0.5:
        return cross, POLYMUL(d1, d2)
    return POLYMUL(n1, n2), cross


def random_bicubic(rng):
    return connect(rng, random_biquadratic(rng), random_bilinear(rng))


def random_biquartic(rng):
    return connect(rng, random_biquadratic(rng), random_biquadratic(rng))


def own_grid(num, den):
    """797 frequencies [rad/s] over the span of the library's check grid, none of them on it
    but the ends."""
    grid = check_grid(num, den)
    return np.logspace(np.log10(grid[0]), np.log10(grid[-1]), 797)


def error_curve(network, num, den, omega):
    """(N(j w) - Y(j w)) / Y(j w) by our own evaluation."""
    target = np.polyval(num, 1j * omega) / np.polyval(den, 1j * omega)
    return (network.admittance(1j * omega) - target) / target


def independent_error(realization, num, den):
    """(relative error, rounding floor) on `own_grid`."""
    omega = own_grid(num, den)
    error = np.max(np.abs(error_curve(realization, num, den, omega)))
    return error, rounding_floor(realization.network, num, den, omega)


def rerun_spread(num, den, reruns=4, method="smallest"):
    """The rule's spread on `own_grid`, from draws of our own: the largest distance between
    the error curves of realize_admittance(method=``method``) run on copies of Y moved by
    1-4 ulps."""
    rng = np.random.default_rng(0)
    omega, curves = own_grid(num, den), []
    for _ in range(reruns):
        moved = [p * (1 + rng.integers(1, 5, p.size) * rng.choice((-1, 1), p.size)
                      * np.finfo(float).eps) for p in (num, den)]
        curves.append(error_curve(realize_admittance(*moved, method=method), *moved, omega))
    return max(np.max(np.abs(a - b)) for k, a in enumerate(curves) for b in curves[k + 1:])


#: Unit roundoff of IEEE-754 double precision.
U = np.finfo(float).eps / 2


def assert_pr(num, den):
    """The generator's output is PR by an independent test: Hurwitz den, Re Y >= 0 on a grid."""
    assert np.all(np.roots(den).real < 0)
    s = 1j * np.logspace(-5, 5, 4001)
    y = np.polyval(num, s) / np.polyval(den, s)
    # Re Y >= 0 holds exactly for the generators' Y; Horner evaluation of num and den of
    # degree n errs by at most 4 n u sum|p_k||s|^k each (Higham 2002, Sec. 5.1, complex s),
    # the quotient by 4 u more
    condition = sum(np.polyval(np.abs(p), np.abs(s)) / np.abs(np.polyval(p, s)) for p in (num, den))
    assert np.all(y.real >= -4 * len(den) * U * condition * np.abs(y))


def realise_checked(num, den, method="smallest"):
    """realize_admittance(method=``method``), and its network checked by the library's rule on
    our own grid."""
    assert_pr(num, den)
    realization = realize_admittance(num, den, method=method)
    assert realization.check_error <= realization.check_tolerance <= CHECK_CAP
    # the library's rule (synth.networks.check) on our grid: the rounding floor there or the
    # tolerance the library's check earned, else 30 times the scatter of our own reruns
    error, floor = independent_error(realization, num, den)
    if error > max(floor, realization.check_tolerance):
        assert error <= min(CHECK_CAP, SPREAD_FACTOR * rerun_spread(num, den, method=method))
    assert sum(realization.count().values()) == realization.size
    return realization
