"""The convex step (synth/step.py) against an independent cvxpy model of the LMI form.

The reference writes the convexified sensitivity constraint as the loop first did and as
Karimi & Kammer state it, [[L', D^H], [D, t I]] >= 0 with M = D + P X and
L' = M^H M_k + M_k^H M - M_k^H M_k (no normalisation, no cones), and the positive-real
constraint with cvxpy's Gram form (synth.polynomial_lmi.psd_on_real_line). On random data
both must give the same optimum to solver accuracy.
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np
import pytest
from numpy.testing import assert_allclose

from synth.polynomial_lmi import imaginary_axis_maps, psd_on_real_line
from synth.step import (COEFFICIENT_BOUND, Parametrisation, StepProblem, _positive_real_data,
                        capacity_for, clarabel_settings, filled)

#: Clarabel's tolerances for both models: the reference (cvxpy turns its complex LMIs
#: into real ones twice the size, with doubled eigenvalues) reaches "optimal" at gaps of
#: 1e-6, not at the default 1e-8. Each optimal t is then within ~1e-6 of the optimum.
SETTINGS = {"tol_gap_abs": 1e-6, "tol_gap_rel": 1e-6, "tol_feas": 1e-6}


def _random_case(rng, m, order, symmetric, n_plants=2, nw=6):
    """Random P(jw) on a random grid, and a random strictly PR iterate (internal units)."""
    param = Parametrisation(order=order, n_channels=m, symmetric=symmetric)
    grids = [np.sort(rng.uniform(0.05, 20.0, nw)) for _ in range(n_plants)]
    responses = [0.6 * (rng.standard_normal((nw, m, m)) + 1j * rng.standard_normal((nw, m, m)))
                 for _ in range(n_plants)]
    z_k = np.zeros(param.size)
    for g in range(param.n_groups):
        # Y = c prod (s + a_i) / prod (s + b_i), 0 < interlaced real roots: strictly PR
        roots = np.sort(rng.uniform(0.2, 5.0, 2 * order))
        den, num = np.poly(-roots[0::2])[::-1], rng.uniform(0.5, 2.0) * np.poly(-roots[1::2])[::-1]
        z_k[param.x_slice(g)] = num
        z_k[param.d_slice(g)] = den[:-1]
    return param, grids, responses, z_k


def _lmi_blocks(param, grids, responses, z_k, z, t):
    """The LMI [[W + W^H - I, (D M_k^-1)^H], [D M_k^-1, t I]] at every grid point.

    W = M M_k^-1 with M = D + P X: the tangent bound M^H M >= M^H M_k + M_k^H M - M_k^H M_k
    after a congruence by M_k^-1 (the well-scaled form). ``z``, ``t`` are cvxpy
    expressions or numbers.
    """
    m, n = param.n_channels, param.order
    xs_k, ds_k = param.polynomials(z_k)
    blocks = []
    for omega, P in zip(grids, responses):
        for w, Pw in zip(omega, P):
            powers = (1j * w) ** np.arange(n + 1)
            x = [powers @ z[param.x_slice(param.group(j))] for j in range(m)]
            d = [powers[:n] @ z[param.d_slice(param.group(j))] + powers[n] for j in range(m)]
            x_k = [powers @ xs_k[param.group(j)] for j in range(m)]
            d_k = [powers @ ds_k[param.group(j)] for j in range(m)]
            Mk_inv = np.linalg.inv(np.diag(d_k) + Pw @ np.diag(x_k))
            if isinstance(t, cp.Expression):
                D = cp.diag(cp.hstack(d))
                W = (D + Pw @ cp.diag(cp.hstack(x))) @ Mk_inv
                blocks.append(cp.bmat([[W + W.H - np.eye(m), (D @ Mk_inv).H],
                                       [D @ Mk_inv, t * np.eye(m)]]))
            else:
                D = np.diag(d)
                W = (D + Pw @ np.diag(x)) @ Mk_inv
                blocks.append(np.block([[W + W.conj().T - np.eye(m), (D @ Mk_inv).conj().T],
                                        [D @ Mk_inv, t * np.eye(m)]]))
    return blocks


def _reference(param, grids, responses, z_k):
    """min t of the LMI form with cvxpy; returns t*."""
    n, nz = param.order, param.size
    z, t = cp.Variable(nz), cp.Variable()
    constraints = [cp.abs(z) <= COEFFICIENT_BOUND]
    constraints += [B >> 0 for B in _lmi_blocks(param, grids, responses, z_k, z, t)]
    re_map, im_map = imaginary_axis_maps(n)
    for g, (T_re, T_im, q) in enumerate(_positive_real_data(param, z_k)):
        x = z[param.x_slice(g)]
        d = cp.hstack([z[param.d_slice(g)], np.ones(1)])
        c, e = x + d, x - d
        lin = T_re @ (re_map @ c) + T_im @ (im_map @ c) - q
        sos, _ = psd_on_real_line([[lin, re_map @ e, im_map @ e],
                                   [None, np.ones(1), np.zeros(1)],
                                   [None, None, np.ones(1)]], (n, 0, 0))
        constraints += sos
    problem = cp.Problem(cp.Minimize(t), constraints)
    problem.solve(solver=cp.CLARABEL, **SETTINGS)
    assert problem.status == cp.OPTIMAL
    return float(t.value)


@pytest.mark.parametrize("m, order, symmetric, seed", [
    (1, 1, True, 0), (1, 2, True, 1), (2, 1, True, 2), (2, 2, True, 0),
    (2, 1, False, 3), (2, 2, False, 1), (3, 1, True, 3), (3, 1, False, 1),
])
def test_cone_form_has_the_optimum_of_the_lmi_form(m, order, symmetric, seed):
    """Same optimal t; and the cone form's optimiser satisfies every LMI of the reference
    (the optimal z need not be unique, so z itself is not compared)."""
    param, grids, responses, z_k = _random_case(np.random.default_rng(seed), m, order, symmetric)
    t_ref = _reference(param, grids, responses, z_k)
    step = StepProblem(param, len(grids), grids[0].size)
    solution = step.solve(z_k, responses, grids, clarabel_settings(SETTINGS))
    assert solution.status == "optimal"
    assert_allclose(solution.t, t_ref, rtol=3e-6)
    for B in _lmi_blocks(param, grids, responses, z_k, solution.z, solution.t):
        assert np.linalg.eigvalsh(B).min() >= -1e-6 * np.abs(B).max()


def test_the_iterate_is_feasible_with_its_own_index():
    """At z = z_k the cones read t >= max ||S_k(jw)||^2 over the grid (computed here from
    S = (I + P K)^-1 directly), so the optimum is no larger."""
    rng = np.random.default_rng(11)
    param, grids, responses, z_k = _random_case(rng, 2, 1, True)
    xs, ds = param.polynomials(z_k)
    worst = 0.0
    for omega, P in zip(grids, responses):
        for w, Pw in zip(omega, P):
            powers = (1j * w) ** np.arange(param.order + 1)
            K = (powers @ xs[0]) / (powers @ ds[0])
            S = np.linalg.inv(np.eye(2) + Pw * K)
            worst = max(worst, np.linalg.norm(S, 2) ** 2)
    solution = StepProblem(param, len(grids), grids[0].size).solve(
        z_k, responses, grids, clarabel_settings(SETTINGS))
    assert solution.t <= worst * (1 + 1e-7)


def test_filled_grid_keeps_its_points_and_fills_the_widest_gaps():
    grid = np.array([1.0, 10.0, 1e4])
    assert_allclose(filled(grid, 3), grid, rtol=0)
    out = filled(grid, 4)
    assert set(grid).issubset(set(out))
    assert_allclose(np.log10(out), [0.0, 1.0, 2.5, 4.0])     # the middle of the widest gap
    assert filled(grid, 40).size == 40
    assert capacity_for([np.zeros(31), np.zeros(5)]) == 32
    assert capacity_for([np.zeros(32)]) == 64
