"""The convex step (synth/loop/step.py) against an independent cvxpy model of the LMI form.

The reference writes the convexified sensitivity constraint as the loop first did and as
Karimi & Kammer state it, [[L', D^H], [D, t I]] >= 0 with M = D + P X and
L' = M^H M_k + M_k^H M - M_k^H M_k (no normalisation, no cones), and the positive-real
constraint with cvxpy's Gram form (synth.loop.polynomial_lmi.psd_on_real_line). On random data
both must give the same optimum to solver accuracy.
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np
import pytest
from numpy.testing import assert_allclose

from synth.loop.polynomial_lmi import imaginary_axis_maps, product_matrix, psd_on_real_line
from synth.loop.step import (COEFFICIENT_BOUND, PR_MARGIN, Parametrisation, StepProblem,
                             capacity_for, clarabel_settings, filled)

#: Clarabel's tolerances for both models: the reference (cvxpy turns its complex LMIs
#: into real ones twice the size, with doubled eigenvalues) reaches "optimal" at gaps of
#: 1e-6, not at the default 1e-8. Each optimal t is then within ~1e-6 of the optimum.
SETTINGS = {"tol_gap_abs": 1e-6, "tol_gap_rel": 1e-6, "tol_feas": 1e-6}


def _random_case(rng, m, order, symmetric, n_plants=2, nw=6, springs=False):
    """Random P(jw) on a random grid, and a random strictly PR iterate (internal units).

    With springs the iterate is K/s + Y0 with K > 0 and Y0 strictly PR of order n - 1.
    """
    param = Parametrisation(order=order, n_channels=m, symmetric=symmetric, springs=springs)
    grids = [np.sort(rng.uniform(0.05, 20.0, nw)) for _ in range(n_plants)]
    responses = [0.6 * (rng.standard_normal((nw, m, m)) + 1j * rng.standard_normal((nw, m, m)))
                 for _ in range(n_plants)]
    z_k = np.zeros(param.size)
    n0 = order - springs
    for g in range(param.n_groups):
        # Y0 = c prod (s + a_i) / prod (s + b_i), 0 < interlaced real roots: strictly PR
        roots = np.sort(rng.uniform(0.2, 5.0, 2 * n0))
        den = np.atleast_1d(np.poly(-roots[0::2]))[::-1]
        num = rng.uniform(0.5, 2.0) * np.atleast_1d(np.poly(-roots[1::2]))[::-1]
        if springs:    # x = K d0 + s x0, d = s d0
            num = np.append(0.0, num) + rng.uniform(0.2, 2.0) * np.append(den, 0.0)
            den = np.append(0.0, den)
        z_k[param.x_slice(g)] = num
        z_k[param.d_slice(g)] = den[param.d_powers]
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
            d = [powers[n] + (powers[param.d_powers] @ z[param.d_slice(param.group(j))]
                              if param.d_powers.size else 0.0) for j in range(m)]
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


def _axis_parts(p, degree):
    """Re p(jw) and Im p(jw) as coefficient vectors in w (p ascending in s, cvxpy or numpy)."""
    re_map, im_map = imaginary_axis_maps(degree)
    return re_map @ p, im_map @ p


def _tangent(parts, parts_k, length):
    """2 sum p_k p - (1 + PR_MARGIN) sum p_k^2 (polynomials in w, ``length`` coefficients)."""
    total = 0
    for p, p_k in zip(parts, parts_k):
        T = product_matrix(p_k, p_k.size - 1)
        pad = np.eye(length)[:, :T.shape[0]]
        total = total + pad @ (2 * T @ p - (1 + PR_MARGIN) * np.convolve(p_k, p_k))
    return total


def _reference_positive_real(param, z, z_k):
    """The positive-real constraints written from their derivation, without synth.loop.step."""
    n = param.order
    constraints = []
    for g in range(param.n_groups):
        x = z[param.x_slice(g)]
        fixed = np.zeros(int(param.springs))
        d = cp.hstack([fixed, z[param.d_slice(g)], np.ones(1)]) if param.springs else \
            cp.hstack([z[param.d_slice(g)], np.ones(1)])
        xs_k, ds_k = param.polynomials(z_k)
        if not param.springs:                 # |x - d|^2 <= tangent of |x + d|^2
            c, e, c_k = x + d, x - d, xs_k[g] + ds_k[g]
            lin = _tangent(_axis_parts(c, n), _axis_parts(c_k, n), 2 * n + 1)
            sos, _ = psd_on_real_line([[lin, *_axis_parts(e, n)],
                                       [None, np.ones(1), np.zeros(1)],
                                       [None, None, np.ones(1)]], (n, 0, 0))
            constraints += sos
            continue
        # Y = x / (s d0): K = x_0 / d0(0) >= 0 and h = Re(x1 conj d0) - x_0 r >= 0
        x0, x1, d0 = x[0], x[1:], d[1:]
        x1_k, d0_k = xs_k[g][1:], ds_k[g][1:]
        constraints.append(x0 >= 0)
        c1, e1, c1_k = x1 + d0, x1 - d0, x1_k + d0_k
        parts, parts_k = list(_axis_parts(c1, n - 1)), list(_axis_parts(c1_k, n - 1))
        im_d0 = _axis_parts(d0, n - 1)[1]
        im_d0_k = _axis_parts(d0_k, n - 1)[1]
        r_const = np.zeros(max(n - 1, 0))
        if n >= 2 and (n - 1) % 2 == 1:       # the monic coefficient of d0 is an odd power
            r_const[n - 2] = (-1) ** ((n - 2) // 2)
        rows = list(_axis_parts(e1, n - 1))
        if n >= 3:
            r_v = im_d0[1:] - r_const
            a, b = cp.hstack([x0, np.zeros(n - 2)]) - r_v, cp.hstack([x0, np.zeros(n - 2)]) + r_v
            a_k = np.append(xs_k[g][0], np.zeros(n - 2)) - (im_d0_k[1:] - r_const)
            parts.append(a)
            parts_k.append(a_k)
            rows.append(cp.hstack([b, np.zeros(1)]))
        lin = _tangent(parts, parts_k, 2 * n - 1)
        if n >= 2:
            lin = lin - 4 * x0 * np.concatenate([r_const, np.zeros(n)])
        k = len(rows)
        table = [[lin] + rows] + [[None] * (i + 1) + [np.ones(1) if j == i else np.zeros(1)
                                                      for j in range(i, k)] for i in range(k)]
        sos, _ = psd_on_real_line(table, (n - 1,) + (0,) * k)
        constraints += sos
        if n >= 2:                            # d0 Hurwitz: Re(d0 conj d0_k) >= margin |d0_k|^2
            re0, im0 = _axis_parts(d0, n - 1)
            re0_k, im0_k = _axis_parts(d0_k, n - 1)
            T_re, T_im = product_matrix(re0_k, n - 1), product_matrix(im0_k, n - 1)
            f = T_re @ re0 + T_im @ im0 - PR_MARGIN * (np.convolve(re0_k, re0_k)
                                                       + np.convolve(im0_k, im0_k))
            sos, _ = psd_on_real_line([[f]], (n - 1,))
            constraints += sos
    return constraints


def _reference(param, grids, responses, z_k):
    """min t of the LMI form with cvxpy; returns t*."""
    nz = param.size
    z, t = cp.Variable(nz), cp.Variable()
    constraints = [cp.abs(z) <= COEFFICIENT_BOUND]
    constraints += [B >> 0 for B in _lmi_blocks(param, grids, responses, z_k, z, t)]
    constraints += _reference_positive_real(param, z, z_k)
    problem = cp.Problem(cp.Minimize(t), constraints)
    problem.solve(solver=cp.CLARABEL, **SETTINGS)
    assert problem.status == cp.OPTIMAL
    return float(t.value)


@pytest.mark.parametrize("m, order, symmetric, seed, springs", [
    (1, 1, True, 0, False), (1, 2, True, 1, False), (2, 1, True, 2, False),
    (2, 2, True, 0, False), (2, 1, False, 3, False), (2, 2, False, 1, False),
    (3, 1, True, 3, False), (3, 1, False, 1, False),
    (1, 1, True, 4, True), (1, 2, True, 5, True), (1, 3, True, 6, True), (1, 4, True, 7, True),
    (2, 2, True, 8, True), (2, 2, False, 9, True), (2, 3, False, 10, True),
])
def test_cone_form_has_the_optimum_of_the_lmi_form(m, order, symmetric, seed, springs):
    """Same optimal t; and the cone form's optimiser satisfies every LMI of the reference
    (the optimal z need not be unique, so z itself is not compared). With springs the
    positive-real part is the K/s + Y0 form (synth.loop.step._positive_real_entries), written
    again here from its derivation."""
    param, grids, responses, z_k = _random_case(np.random.default_rng(seed), m, order, symmetric,
                                                springs=springs)
    t_ref = _reference(param, grids, responses, z_k)
    step = StepProblem(param, len(grids), grids[0].size)
    solution = step.solve(z_k, responses, grids, clarabel_settings(SETTINGS))
    assert solution.status == "optimal"
    # each solve's t is within its duality gap (SETTINGS: 1e-6 relative and absolute) of the
    # one optimum, and feasible to tol_feas 1e-6: 3e-6 covers the two gaps and the residual
    assert_allclose(solution.t, t_ref, rtol=3e-6)
    for B in _lmi_blocks(param, grids, responses, z_k, solution.z, solution.t):
        # the cone form's residual, SETTINGS' tol_feas (1e-6) relative to the block's scale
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
    # t* <= worst (z_k is feasible with it); the returned t exceeds t* by at most the
    # duality gap Clarabel was asked for (SETTINGS)
    assert solution.t <= worst * (1 + SETTINGS["tol_gap_rel"]) + SETTINGS["tol_gap_abs"]


def test_filled_grid_keeps_its_points_and_fills_the_widest_gaps():
    grid = np.array([1.0, 10.0, 1e4])
    assert_allclose(filled(grid, 3), grid, rtol=0)  # exact: the points are kept
    out = filled(grid, 4)
    assert set(grid).issubset(set(out))
    # the middle of the widest gap; log10 of a power of ten: a few eps
    assert_allclose(np.log10(out), [0.0, 1.0, 2.5, 4.0], rtol=1e-14)
    assert filled(grid, 40).size == 40
    assert capacity_for([np.zeros(31), np.zeros(5)]) == 32
    assert capacity_for([np.zeros(32)]) == 64
