"""Tests of synth/start/nonsmooth.py (BFGS, weak Wolfe line search, then gradient sampling)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from synth.start.nonsmooth import SAMPLING_RADII, min_norm_in_hull, minimize_nonsmooth


@pytest.mark.parametrize("rows, expected", [
    ([[1.0, 0.0], [0.0, 1.0]], [0.5, 0.5]),            # the midpoint of the segment
    ([[1.0, 1.0], [-1.0, 1.0]], [0.0, 1.0]),           # the foot of the perpendicular
    ([[2.0, 3.0]], [2.0, 3.0]),                        # one point: itself
    ([[1.0, 0.0], [-1.0, 0.0], [0.0, 5.0]], [0.0, 0.0]),   # the origin inside the hull
])
def test_min_norm_in_hull_reference_points(rows, expected):
    # elementary geometry; the NNLS solution is exact up to rounding of a 3 x 3 problem
    assert_allclose(min_norm_in_hull(np.array(rows)), expected, atol=1e-12)


def test_min_norm_in_hull_against_the_segments():
    rng = np.random.default_rng(3)
    G = rng.normal(size=(5, 2)) + [2.0, 1.0]          # a hull away from the origin
    # in the plane the nearest point of a hull that misses the origin is the nearest point
    # of one of the segments between two of its points (an edge): the closed-form
    # projection onto every segment, a method independent of NNLS
    best = np.inf
    for i in range(5):
        for j in range(i + 1, 5):
            a, b = G[i], G[j]
            t = np.clip(-(a @ (b - a)) / ((b - a) @ (b - a)), 0.0, 1.0)
            best = min(best, np.linalg.norm(a + t * (b - a)))
    # both are exact up to rounding of 2 x 5 data of order 1
    assert np.linalg.norm(min_norm_in_hull(G)) == pytest.approx(best, rel=1e-12)


def _kinked(x):
    """f = |x0 - 1| + 2 |x1 + 0.5| + (x2 - 3)^2: minimum 0 at (1, -0.5, 3), nonsmooth there."""
    f = abs(x[0] - 1) + 2 * abs(x[1] + 0.5) + (x[2] - 3) ** 2
    g = np.array([np.sign(x[0] - 1), 2 * np.sign(x[1] + 0.5), 2 * (x[2] - 3)])
    return f, g


def test_finds_a_nonsmooth_minimiser():
    res = minimize_nonsmooth(_kinked, np.array([4.0, 2.0, -1.0]), rng=np.random.default_rng(0),
                             max_iter=200)
    # gradient sampling ends epsilon-stationary with epsilon the smallest radius relative to
    # 1 + |x|; at this sharp minimiser (f >= |x - x*|_1) that bounds f by a few epsilon
    eps = SAMPLING_RADII[-1] * (1 + np.linalg.norm([1.0, -0.5, 3.0]))
    assert res.f <= 10 * eps
    assert_allclose(res.x, [1.0, -0.5, 3.0], atol=10 * eps)


def test_smooth_quadratic_converges_to_rounding():
    Q = np.diag([1.0, 10.0, 100.0])

    def quadratic(x):
        return 0.5 * x @ Q @ x, Q @ x

    res = minimize_nonsmooth(quadratic, np.ones(3), rng=np.random.default_rng(0), max_iter=100,
                             sampling_radii=())
    # BFGS on a strictly convex quadratic (condition 100) converges superlinearly; the
    # stall test stops it once f gains less than 1e-5 (1 + f) in ten iterations
    assert res.f <= 1e-5
    assert "gradient sampling" not in res.reason


def test_target_stops_early_and_result_is_reproducible():
    args = dict(rng=None, max_iter=200, target=0.5)
    runs = [minimize_nonsmooth(_kinked, np.array([4.0, 2.0, -1.0]),
                               **{**args, "rng": np.random.default_rng(7)}) for _ in range(2)]
    assert runs[0].f <= 0.5 and runs[0].reason == "target reached"
    assert np.array_equal(runs[0].x, runs[1].x) and runs[0].f == runs[1].f
