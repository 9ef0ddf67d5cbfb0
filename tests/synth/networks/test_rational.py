"""Tests of synth/networks/rational.py: the classification of computed roots by their
conditioning (root_uncertainty) and the verdicts it decides."""

import numpy as np
import pytest

from network_cases import random_quadratic
from synth.exceptions import NotPositiveRealError, NotRealizableError
from synth.networks.realize import realize_admittance
from synth.networks.rational import ROOT_CAP, ROOT_FACTOR, remove_axis_poles, root_uncertainty

U = np.finfo(float).eps / 2


def test_root_uncertainty_of_a_linear_polynomial():
    """p = s - 2: kappa(2) = max|a| (|r| + 1) / (|r| |p'|) = 2 * 3 / 2, so the bound is
    ROOT_FACTOR u kappa |r| = 64 * 6 u = 384 u (network_rational.root_uncertainty Notes)."""
    p = np.array([1.0, -2.0])
    # small integers times a power of two: every operation is exact
    assert root_uncertainty(p, np.roots(p))[0] == ROOT_FACTOR * 6 * U == 384 * U


def test_root_uncertainty_bounds_the_error():
    """1000 draws (seed 1): products of one to four random Hurwitz quadratics (network_cases,
    magnitudes 0.1-10) and of one to four lossless pairs +-j w (times s every other draw),
    degrees 2 to 9. The roots np.roots finds for the polynomial built from known roots are
    within the bound of them; the largest error is 3.9 times u kappa |r| (10500 roots), so
    the bound, 64 times that, is not a tuned number."""
    rng = np.random.default_rng(1)
    ratios = []
    for k in range(1000):
        hurwitz = np.concatenate([np.roots(random_quadratic(rng)) for _ in range(1 + k % 4)])
        lossless = np.concatenate([[1j * w, -1j * w] for w in 10 ** rng.uniform(-1, 1, 1 + k % 4)]
                                  + ([[0.0]] if k % 2 else []))
        for known in (hurwitz, lossless):
            p = np.real(np.poly(known))
            found = np.roots(p)
            error = np.min(np.abs(found[:, None] - known[None, :]), axis=1)
            ratios.extend(error / root_uncertainty(p, found))
    # the error includes the rounding of building p from the known roots (np.poly), which
    # the bound covers as well (a perturbation of the coefficients of the same size)
    assert max(ratios) <= 1.0
    # and not vacuous: the largest error reaches u kappa |r| (3.9 times it here; a quarter
    # of it would leave the first-order bound tight within a factor 4 after all)
    assert max(ratios) * ROOT_FACTOR > 0.25


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_a_pole_1e_12_off_the_axis_is_resolved(sign):
    """Y = s/(s^2 + 2 zeta s + 1) with zeta = +-1e-12: the poles -zeta +- j are known to
    ~1e-14 (kappa ~ 1), so their side of the axis is not rounding. zeta > 0: Z = s + 2 zeta +
    1/s, a spring 1 N/m, a damper 1/(2 zeta) and an inerter 1 kg in series; zeta < 0: not
    positive real (before: read as on the axis and refused only by the self-check)."""
    zeta = sign * 1e-12
    y = ([1.0, 0.0], [1.0, 2 * zeta, 1.0])
    if zeta < 0:
        with pytest.raises(NotPositiveRealError, match="pole in the open right half-plane"):
            realize_admittance(*y)
        return
    values = {e.kind: e.value for e in realize_admittance(*y).network.parts}
    # the Foster Z of a quadratic: one division and the scaling to unit norm and back, a few
    # roundings on values of condition ~1 each (the 2 zeta is an exact double's coefficient)
    assert values == pytest.approx({"spring": 1.0, "damper": 0.5e12, "inerter": 1.0}, rel=1e-13)


def test_a_pole_too_badly_conditioned_to_place_is_refused():
    """A triple cluster j, -d + j, -d + j (1 + d), d = 5e-5: kappa ~ 1/d^2, so the root at j
    is known only to ~5e-6 > ROOT_CAP, while its partners lie 5e-5 off the axis, beyond their
    own bounds: the root at j can be read neither on nor off the axis."""
    d = 5e-5
    roots = [1j, -d + 1j, -d + 1j * (1 + d)]
    den = np.real(np.poly(roots + [np.conj(r) for r in roots]))
    radius = root_uncertainty(den, np.array(roots))
    assert radius[0] > ROOT_CAP and np.all(radius[1:] < d)  # the case the test is about
    with pytest.raises(NotRealizableError, match="known only to .* on or off the imaginary"):
        remove_axis_poles(np.polyder(den), den)
