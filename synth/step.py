"""The convex step of the convex-concave loop, as a conic program solved by Clarabel.

At iterate z_k the loop (:func:`synth.convex_concave.synthesize`) solves

    min t  over (z, t)  subject to  sigma_max(S_i(jw)) <= sqrt(t), convexified at z_k, on
    every plant's grid, and "every Y_g is positive real" (exact, for all w),

in the internal units of :class:`synth.design.Scaling`. :func:`_sensitivity_data` derives
the cones of the sensitivity constraint, :func:`_positive_real_data` the Gram LMI of
positive realness, and :class:`StepProblem` stacks them into Clarabel's standard form
A x + s = b, s in K (zero, nonnegative, second-order and PSD-triangle cones).

Why not cvxpy here. The first version was a cvxpy problem with Parameters (DPP), built
once and re-solved. With the cone form below (a few small cones per grid point plus one
variable sigma per point), cvxpy's canonicalisation became quadratic in the grid: 1.7 s
and 0.6 GB for 14 plants x 64 points (order 1, symmetric), 34 s and 10 GB for order 2
with independent channels, while Clarabel solves the problem in about 0.05 s. The
program has a fixed structure, so it is written here directly: the constant part of A
(the coefficients of t, sigma and the Gram matrix) is built once per shape, and each
step only fills the columns of z and the vector b. The equivalence with the LMI form the
loop was first written in is tested (tests/synth/test_step.py, against a cvxpy model).

Parametrisation. Per channel Y_j = x_j(s) / d_j(s) with deg x_j <= n, d_j **monic** of
degree n (leading coefficient 1, which fixes the common scale of x_j and d_j and keeps
Y_j proper). K = X D^-1 with X = diag(x_j), D = diag(d_j). The decision vector holds,
per independent channel group, the n + 1 coefficients of x and the n lower coefficients
of d in internal units (s = omega0 s', P = sigma P').
"""

from __future__ import annotations

import functools
import logging
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import clarabel
import numpy as np
import scipy.sparse as sparse

from synth.compensator import PassiveCompensator
from synth.design import Scaling
from synth.exceptions import InfeasibleError, InvalidInputError, SolverFailedError
from synth.polynomial_lmi import (gram_coefficient_maps, imaginary_axis_maps, product_matrix,
                                  svec_rows)

logger = logging.getLogger(__name__)

#: Strictness of the positive-real constraint: |x - d|^2 <= (1 - PR_MARGIN)|x_k + d_k|^2
#: -(tangent terms); keeps the scattering function strictly inside the unit disc so
#: that the independent certificate is not decided by rounding at a touching point.
PR_MARGIN = 1e-6
#: Box on the internal (scaled) coefficients: the problem is well scaled, so a bound
#: this far out is never active at a sensible design; it only keeps every subproblem
#: bounded.
COEFFICIENT_BOUND = 1e4
#: Clarabel settings of the inner solve. Its answer is only a proposal that is verified
#: exactly (slycot norms, eigenvalues, certificate) before acceptance, and a duality gap
#: of 1e-6 on t = gamma^2 moves gamma by < 1e-6, far below the loop's GAMMA_RTOL. On the
#: MIMO families the interior-point method stalls at gaps of ~3e-7 (a degenerate optimal
#: face: many sensitivity constraints of the symmetric design are active at once), which
#: Clarabel's default 1e-8 would report as "AlmostSolved" on every step; likewise the dual
#: residual stalls near 3e-8 (the primal residual, which is what the candidate needs,
#: reaches 1e-12).
CLARABEL_SETTINGS = {"tol_gap_abs": 1e-6, "tol_gap_rel": 1e-6, "tol_feas": 1e-7}
#: Grid points per plant of the step problem come in multiples of this: the adaptive
#: grid grows by a few points per iteration, and a new problem structure is needed only
#: when a plant's grid outgrows the multiple; the slots not yet taken by the grid hold
#: extra frequencies (:func:`filled`).
CAPACITY_STEP = 32
#: Problem structures kept for re-use (one per shape: order, channels, symmetry, number
#: of plants, capacity); a study uses a handful.
STEP_CACHE_SIZE = 16
#: Clarabel's statuses in the words cvxpy uses for them (and the loop's diagnostics).
STATUS_NAMES = {"Solved": "optimal", "AlmostSolved": "optimal_inaccurate",
                "PrimalInfeasible": "infeasible", "AlmostPrimalInfeasible": "infeasible_inaccurate",
                "DualInfeasible": "unbounded", "AlmostDualInfeasible": "unbounded_inaccurate",
                "MaxIterations": "user_limit", "MaxTime": "user_limit",
                "NumericalError": "solver_error", "InsufficientProgress": "solver_error"}


@dataclass(frozen=True)
class Parametrisation:
    """Map between the decision vector z and the channels' polynomials (internal units)."""

    order: int
    n_channels: int
    symmetric: bool

    @property
    def n_groups(self) -> int:
        return 1 if self.symmetric else self.n_channels

    @property
    def group_size(self) -> int:
        return 2 * self.order + 1

    @property
    def size(self) -> int:
        return self.n_groups * self.group_size

    def group(self, channel: int) -> int:
        return 0 if self.symmetric else channel

    def x_slice(self, g: int) -> slice:
        start = g * self.group_size
        return slice(start, start + self.order + 1)

    def d_slice(self, g: int) -> slice:
        start = g * self.group_size + self.order + 1
        return slice(start, start + self.order)

    def polynomials(self, z) -> tuple[list, list]:
        """Ascending x_g and monic d_g of every group."""
        return ([z[self.x_slice(g)] for g in range(self.n_groups)],
                [np.append(z[self.d_slice(g)], 1.0) for g in range(self.n_groups)])

    def from_compensator(self, comp: PassiveCompensator, scaling: Scaling) -> np.ndarray:
        """Internal decision vector of a compensator (padding a lower order with (s'+1))."""
        z = np.zeros(self.size)
        for g in range(self.n_groups):
            num = np.asarray(comp.num[g], dtype=float)[::-1]   # ascending, in s
            den = np.asarray(comp.den[g], dtype=float)[::-1]
            size = max(num.size, den.size)
            num = np.pad(num, (0, size - num.size))
            den = np.pad(den, (0, size - den.size))
            powers = scaling.omega0 ** np.arange(size)
            num = scaling.sigma * num * powers          # Y'(s') = sigma Y(omega0 s')
            den = den * powers
            lead = int(np.flatnonzero(den)[-1])         # degree of the denominator
            if lead > self.order:
                raise InvalidInputError(
                    f"initial: expected order <= {self.order}, got a channel of order {lead}")
            num, den = num[:lead + 1] / den[lead], den[:lead + 1] / den[lead]
            pad = np.array([1.0])
            for _ in range(self.order - lead):
                pad = np.convolve(pad, [1.0, 1.0])      # (1 + s') ascending
            num, den = np.convolve(num, pad), np.convolve(den, pad)
            z[self.x_slice(g)] = num
            z[self.d_slice(g)] = den[:-1]
        return z

    def to_compensator(self, z: np.ndarray, scaling: Scaling) -> PassiveCompensator:
        """Compensator in the plants' units: Y(s) = Y'(s / omega0) / sigma, den monic."""
        xs, ds = self.polynomials(z)
        powers = scaling.omega0 ** (self.order - np.arange(self.order + 1))
        nums, dens = [], []
        for j in range(self.n_channels):
            g = self.group(j)
            nums.append(tuple(float(v) for v in (xs[g] * powers / scaling.sigma)[::-1]))
            dens.append(tuple(float(v) for v in (ds[g] * powers)[::-1]))
        return PassiveCompensator(num=tuple(nums), den=tuple(dens))


def _jw_powers(omega: np.ndarray, order: int) -> np.ndarray:
    """(len(omega), order + 1) matrix of (j omega)**k, k ascending."""
    return (1j * omega)[:, None] ** np.arange(order + 1)


def _characteristic_maps(param: Parametrisation, response: np.ndarray, omega: np.ndarray):
    """Affine maps z -> M(jw) = D + P X and z -> D(jw) on a grid (internal units).

    Returns (M0, Mz, D0, Dz) with M(jw) = M0 + Mz @ z, shapes (nw, m, m) and
    (nw, m, m, nz).
    """
    n, m = param.order, param.n_channels
    Phi = _jw_powers(omega, n)
    nw = omega.size
    Mz = np.zeros((nw, m, m, param.size), dtype=complex)
    Dz = np.zeros_like(Mz)
    D0 = np.zeros((nw, m, m), dtype=complex)
    for b in range(m):
        g = param.group(b)
        Mz[:, :, b, param.x_slice(g)] += response[:, :, b, None] * Phi[:, None, :]
        Dz[:, b, b, param.d_slice(g)] += Phi[:, :n]
        D0[:, b, b] = Phi[:, n]
    Mz += Dz
    return D0.copy(), Mz, D0, Dz


def _positive_real_data(param: Parametrisation, z_k: np.ndarray) -> list[tuple]:
    """Inner convex approximation of "Y_g = x_g / d_g is positive real", exact for all w.

    Y = x/d is PR iff the scattering function (d - x)/(d + x) is bounded real: c = x + d
    Hurwitz and |e(jw)|^2 <= |c(jw)|^2 for all real w, e = x - d. The right side is
    convex in the coefficients; its tangent at c_k gives the concave sufficient condition
        lin(w) := 2 Re(c_k^* c) - (1 + PR_MARGIN) |c_k|^2 >= |e|^2   for every real w,
    a polynomial inequality of degree 2n in w, written by Schur complement as the 3 x 3
    real polynomial matrix [[lin, Re e, Im e], [Re e, 1, 0], [Im e, 0, 1]] >= 0 on R and
    made exact by a Gram matrix with row degrees (n, 0, 0)
    (:func:`synth.polynomial_lmi.psd_on_real_line`). PR_MARGIN > 0 also makes the
    w**(2n) coefficient of lin - |e|^2 positive at the current iterate, so the LMI has
    an interior (a zero top coefficient would force a singular Gram matrix).
    It also keeps c Hurwitz: Re(c / c_k) > 0 on the whole axis and the leading
    coefficients keep their sign, so c_tau = (1 - tau) c_k + tau c never vanishes on the
    axis for tau in [0, 1] and c has the Hurwitz c_k's number of LHP roots.

    Returns, per channel group, (T_re, T_im, q) with
    lin = T_re @ Re c + T_im @ Im c - q (ascending coefficients in w).
    """
    n = param.order
    re_map, im_map = imaginary_axis_maps(n)
    xs_k, ds_k = param.polynomials(z_k)
    data = []
    for g in range(param.n_groups):
        c_k = xs_k[g] + ds_k[g]
        cr_k, ci_k = re_map @ c_k, im_map @ c_k
        data.append((2 * product_matrix(cr_k, n), 2 * product_matrix(ci_k, n),
                     (1 + PR_MARGIN) * (np.convolve(cr_k, cr_k) + np.convolve(ci_k, ci_k))))
    return data


def capacity_for(grids: Sequence[np.ndarray]) -> int:
    """Grid points per plant of the step problem: the next multiple of CAPACITY_STEP."""
    return CAPACITY_STEP * (max(g.size for g in grids) // CAPACITY_STEP + 1)


def filled(grid: np.ndarray, capacity: int) -> np.ndarray:
    """``grid`` with capacity - grid.size points added at the midpoints of its widest log gaps.

    Every slot of the step problem is a real constraint then: no slot holds a constant
    cone that costs solver time and constrains nothing (a duplicated point instead would
    make the dual non-unique and the interior-point method inaccurate).
    """
    logs = np.log(grid)
    new = []
    while logs.size + len(new) < capacity:
        points = np.sort(np.concatenate([logs, new]))
        gaps = np.diff(points)
        k = int(np.argmax(gaps))
        new.append(points[k] + gaps[k] / 2)
    return np.sort(np.concatenate([grid, np.exp(new)]))


def _jw_powers(omega: np.ndarray, order: int) -> np.ndarray:
    """(len(omega), order + 1) matrix of (j omega)**k, k ascending."""
    return (1j * omega)[:, None] ** np.arange(order + 1)


def _sensitivity_data(param: Parametrisation, response: np.ndarray, omega: np.ndarray,
                      z_k: np.ndarray) -> dict[str, np.ndarray]:
    """Exact cone form of the convexified sensitivity constraint on one plant's grid.

    Parameters
    ----------
    param : Parametrisation
    response : ndarray, shape (nw, m, m)
        P(jw) in internal units on the grid ``omega`` (internal units).
    z_k : ndarray
        The current iterate.

    Returns
    -------
    dict of ndarray, per grid point (nw points, nz coefficients, G groups):
        "rho_z" (nw, G, 2, nz), "rho_0" (nw, G, 2): Re and Im of rho_g = rho_z z + rho_0;
        "H_z" (nw, m, m, nz), "H_s" (nw, m, m, G), "H_0" (nw, m, m), complex:
        H = H_z z + H_s sigma + H_0.

    Notes
    -----
    With M = D + P X, S = (I + P K)^-1 = D M^-1, and (M - M_k)^H (M - M_k) >= 0 gives the
    tangent bound M^H M >= M^H M_k + M_k^H M - M_k^H M_k, exact at z_k. The convexified
    constraint sigma_max(S) <= sqrt(t) is the LMI [[M^H M_k + M_k^H M - M_k^H M_k, D^H],
    [D, t I]] >= 0 (Karimi & Kammer 2017). A congruence by blockdiag(M_k^-1, I) keeps every
    entry of order one at the iterate (|M_k| grows like w**n and is ill-conditioned across
    directions near lightly damped plant poles): with W = M M_k^-1, L = W + W^H - I and the
    current sensitivity S_k = D_k M_k^-1 it reads

        [[L, (R S_k)^H], [R S_k, t I]] >= 0,   R = D D_k^-1 = diag(rho_j),

    rho_j = d_g(jw) / d_g,k(jw) for channel j of group g (one group when symmetric); at
    the iterate L = I and R = I, and the condition is t >= ||S_k(jw)||^2.

    Cheaper exact form. For t > 0 the Schur complement is
    L - S_k^H diag(|rho_j|^2) S_k / t >= 0. With one sigma_g >= 0 per group the pair

        |rho_g|^2 <= sigma_g t              (a rotated second-order cone per group)
        H := L - S_k^H diag(sigma_g(j)) S_k >= 0    (m x m Hermitian, affine in z, sigma)

    is equivalent: sigma_g = |rho_g|^2 / t turns the LMI into H >= 0, and conversely
    S_k^H diag(sigma - |rho|^2 / t) S_k >= 0, so H >= 0 gives the Schur complement. (At
    t = 0 both forms need R = 0.) For m = 2, H = [[a, b], [b*, c]] >= 0 iff
    ||(a - c, 2 Re b, 2 Im b)|| <= a + c, a second-order cone; for m = 1 it is a
    nonnegativity; for m >= 3 it stays a 2m x 2m real LMI. R is diagonal for independent
    channels too: the same form with one rotated cone per channel, and no relaxation.
    """
    m, n, G = param.n_channels, param.order, param.n_groups
    nw, nz = omega.size, param.size
    Phi = _jw_powers(omega, n)
    xs_k, ds_k = param.polynomials(z_k)
    Mz = np.zeros((nw, m, m, nz), dtype=complex)
    D0 = np.zeros((nw, m, m), dtype=complex)
    rho_z = np.zeros((nw, G, nz), dtype=complex)
    rho_0 = np.zeros((nw, G), dtype=complex)
    d_k = np.zeros((nw, m), dtype=complex)
    for b in range(m):
        g = param.group(b)
        d_k[:, b] = Phi @ ds_k[g]
        Mz[:, :, b, param.x_slice(g)] += response[:, :, b, None] * Phi[:, None, :]
        Mz[:, b, b, param.d_slice(g)] += Phi[:, :n]
        D0[:, b, b] = Phi[:, n]
        rho_z[:, g, param.d_slice(g)] = Phi[:, :n] / d_k[:, b, None]
        rho_0[:, g] = Phi[:, n] / d_k[:, b]
    Mk_inv = np.linalg.inv(D0 + Mz @ z_k)
    Wz = np.einsum("wabl,wbc->wacl", Mz, Mk_inv)
    W0 = D0 @ Mk_inv
    S_k = d_k[:, :, None] * Mk_inv                                  # D_k M_k^-1
    H_s = np.zeros((nw, m, m, G), dtype=complex)
    for g in range(G):
        rows = [j for j in range(m) if param.group(j) == g]
        H_s[..., g] = -np.einsum("wra,wrb->wab", S_k[:, rows, :].conj(), S_k[:, rows, :])
    return {"rho_z": np.stack([rho_z.real, rho_z.imag], axis=2),
            "rho_0": np.stack([rho_0.real, rho_0.imag], axis=2),
            "H_z": Wz + Wz.conj().transpose(0, 2, 1, 3),
            "H_s": H_s,
            "H_0": W0 + W0.conj().transpose(0, 2, 1) - np.eye(m)}


def _hermitian_cone_rows(H: np.ndarray) -> np.ndarray:
    """Real rows whose cone says H >= 0, for H of shape (nw, m, m, ...) Hermitian.

    m = 1: (nw, 1, ...), a nonnegativity; m = 2: (nw, 4, ...), the second-order cone
    (a + c, a - c, 2 Re b, 2 Im b); m >= 3: (nw, m (2m + 1), ...), svec of the real form
    [[Re H, -Im H], [Im H, Re H]] of a 2m x 2m LMI (Clarabel's PSD triangle).
    """
    m = H.shape[1]
    if m == 1:
        return H[:, 0:1, 0].real
    if m == 2:
        a, c, b = H[:, 0, 0].real, H[:, 1, 1].real, H[:, 0, 1]
        return np.stack([a + c, a - c, 2 * b.real, 2 * b.imag], axis=1)
    R = np.concatenate([np.concatenate([H.real, -H.imag], axis=2),
                        np.concatenate([H.imag, H.real], axis=2)], axis=1)
    lead = np.moveaxis(R, (1, 2), (-2, -1))
    return np.moveaxis(svec_rows(lead), -1, 1)


def _hermitian_cones(m: int, count: int) -> list:
    if m == 1:
        return [clarabel.NonnegativeConeT(count)]
    if m == 2:
        return [clarabel.SecondOrderConeT(4)] * count
    return [clarabel.PSDTriangleConeT(2 * m)] * count


class StepProblem:
    """The convex step for a family of a given shape, in Clarabel's form A x + s = b, s in K.

    Variables x = (z, t, sigma, u): the nz compensator coefficients, t = gamma^2, one
    sigma per grid row and channel group (row-major), and per group the svec u of the
    Gram matrix of its positive-real LMI. Rows, in this order:

    1. zero cone: the Gram equalities of every group (:func:`_positive_real_data`);
    2. nonnegative cone: the coefficient box |z| <= COEFFICIENT_BOUND, and for m = 1 the
       Hermitian rows H >= 0 of every grid point;
    3. per grid row and group the rotated cone |rho_g|^2 <= sigma_g t, as the
       second-order cone (sigma + t, 2 Re rho, 2 Im rho, sigma - t);
    4. for m >= 2, per grid row the cone of H >= 0 (:func:`_hermitian_cone_rows`);
    5. per group the PSD cone of its Gram matrix (s = u).

    The cones and the coefficients of t and u are the same at every step, so they are
    built once per (parametrisation, number of plants, capacity) (:func:`step_problem`);
    each step fills the columns of z, the coefficients of sigma in the Hermitian rows,
    and b. The grid rows are stacked plant by plant, ``capacity`` each.
    """

    def __init__(self, param: Parametrisation, n_plants: int, capacity: int):
        self.param, self.n_plants, self.capacity = param, int(n_plants), int(capacity)
        nz, m, n, G = param.size, param.n_channels, param.order, param.n_groups
        R = self.n_plants * self.capacity
        k = n + 3                                   # Gram matrix of rows (n, 0, 0)
        self.gram_size = k * (k + 1) // 2
        self.maps = gram_coefficient_maps((n, 0, 0))
        self.t_col, self.sigma_col = nz, nz + 1
        self.gram_col = nz + 1 + R * G
        self.n_vars = self.gram_col + G * self.gram_size
        self.width = 1 if m == 1 else 4 if m == 2 else m * (2 * m + 1)   # rows of H >= 0
        eq_rows = G * sum(G_ab.shape[0] for G_ab in self.maps.values())
        herm_rows = self.width * R
        box_rows = 2 * nz + (herm_rows if m == 1 else 0)
        rot_rows = 4 * R * G
        self.box_row = eq_rows
        self.rot_row = eq_rows + box_rows
        self.herm_row = eq_rows + 2 * nz if m == 1 else self.rot_row + rot_rows
        self.gram_row = self.rot_row + rot_rows + (0 if m == 1 else herm_rows)
        self.n_rows = self.gram_row + G * self.gram_size
        self.cones = ([clarabel.ZeroConeT(eq_rows), clarabel.NonnegativeConeT(box_rows)]
                      + [clarabel.SecondOrderConeT(4)] * (R * G)
                      + (_hermitian_cones(m, R) if m > 1 else [])
                      + [clarabel.PSDTriangleConeT(k)] * G)
        sigma = self.sigma_col + np.arange(R * G).reshape(R, G)
        rows = self.herm_row + self.width * np.arange(R)[:, None, None] + np.arange(self.width)[:, None]
        self.sigma_entries = (np.broadcast_to(rows, (R, self.width, G)).ravel(),
                              np.broadcast_to(sigma[:, None, :], (R, self.width, G)).ravel() - nz)
        self.constant = self._constant_part(sigma)

    def _constant_part(self, sigma: np.ndarray) -> sparse.csc_matrix:
        """F of the affine rows e = F x + f in the columns of t, sigma and u, where constant."""
        G, R, nz = self.param.n_groups, self.n_plants * self.capacity, self.param.size
        rows, cols, vals = [], [], []

        def put(r, c, v):
            rows.append(np.asarray(r).ravel()), cols.append(np.asarray(c).ravel())
            vals.append(np.broadcast_to(v, np.asarray(r).shape).ravel())

        # 1. Gram equalities: G_ab @ u_g - f_ab(z) = 0
        row = 0
        for g in range(G):
            for G_ab in self.maps.values():
                r, c = np.nonzero(G_ab)
                put(row + r, self.gram_col + g * self.gram_size + c, G_ab[r, c])
                row += G_ab.shape[0]
        # 3. rotated cones (sigma + t, ., ., sigma - t)
        base = self.rot_row + 4 * np.arange(R * G).reshape(R, G)
        put(base, sigma, 1.0)
        put(base, np.full((R, G), self.t_col), 1.0)
        put(base + 3, sigma, 1.0)
        put(base + 3, np.full((R, G), self.t_col), -1.0)
        # 5. s = u in each Gram PSD cone
        put(self.gram_row + np.arange(G * self.gram_size),
            self.gram_col + np.arange(G * self.gram_size), 1.0)
        return sparse.csc_matrix((np.concatenate(vals),
                                  (np.concatenate(rows), np.concatenate(cols) - nz)),
                                 shape=(self.n_rows, self.n_vars - nz))

    def data(self, z_k, responses, grids) -> tuple[sparse.csc_matrix, np.ndarray]:
        """F and f of the affine rows e = F x + f at iterate z_k (so A = -F, b = f).

        ``grids`` are the plants' grids filled to ``capacity`` points (:func:`filled`).
        """
        param, G, nz = self.param, self.param.n_groups, self.param.size
        R = self.n_plants * self.capacity
        Fz, f = np.zeros((self.n_rows, nz)), np.zeros(self.n_rows)
        row = 0
        for (T_re, T_im, q), g in zip(_positive_real_data(param, z_k), range(G)):
            for (a, b), G_ab in self.maps.items():
                coef_z, coef_0 = _gram_entry(param, g, a, b, T_re, T_im, q)
                rows = slice(row, row + G_ab.shape[0])
                Fz[rows], f[rows] = -coef_z, -coef_0
                row += G_ab.shape[0]
        box = slice(self.box_row, self.box_row + 2 * nz)
        Fz[box] = np.vstack([-np.eye(nz), np.eye(nz)])
        f[box] = COEFFICIENT_BOUND
        sens = [_sensitivity_data(param, r, w, z_k) for r, w in zip(responses, grids)]
        rho_z = np.concatenate([d["rho_z"] for d in sens])          # (R, G, 2, nz)
        rho_0 = np.concatenate([d["rho_0"] for d in sens])
        rot = slice(self.rot_row, self.rot_row + 4 * R * G)
        rot_z, rot_0 = np.zeros((R, G, 4, nz)), np.zeros((R, G, 4))
        rot_z[:, :, 1:3], rot_0[:, :, 1:3] = 2 * rho_z, 2 * rho_0
        Fz[rot], f[rot] = rot_z.reshape(-1, nz), rot_0.ravel()
        herm = slice(self.herm_row, self.herm_row + self.width * R)
        Fz[herm] = _hermitian_cone_rows(np.concatenate([d["H_z"] for d in sens])).reshape(-1, nz)
        f[herm] = _hermitian_cone_rows(np.concatenate([d["H_0"] for d in sens])).ravel()
        H_s = _hermitian_cone_rows(np.concatenate([d["H_s"] for d in sens]))   # (R, width, G)
        sigma_part = sparse.csc_matrix((H_s.ravel(), self.sigma_entries), shape=self.constant.shape)
        return sparse.hstack([sparse.csc_matrix(Fz), self.constant + sigma_part], format="csc"), f

    def solve(self, z_k, responses, grids, settings: clarabel.DefaultSettings) -> StepSolution:
        """Solve the step at z_k (``grids`` filled to ``capacity``, :func:`filled`).

        ``settings``: from :func:`clarabel_settings`.

        Raises
        ------
        InfeasibleError, SolverFailedError
            See :func:`check_status`.
        """
        F, f = self.data(z_k, responses, grids)
        A = -F
        c = np.zeros(self.n_vars)
        c[self.t_col] = 1.0
        start = time.perf_counter()
        solver = clarabel.DefaultSolver(sparse.csc_matrix((self.n_vars, self.n_vars)), c, A, f,
                                        self.cones, settings)
        solution = solver.solve()
        status = check_status(str(solution.status), "convex-concave step")
        x = np.asarray(solution.x, dtype=float)
        return StepSolution(z=x[:self.param.size], t=float(x[self.t_col]), status=status,
                            iterations=int(solution.iterations),
                            solve_time=time.perf_counter() - start)


@dataclass(frozen=True)
class StepSolution:
    """The answer of one convex step and what it cost.

    Attributes
    ----------
    z : ndarray
        Optimal coefficients (internal units).
    t : float
        Optimal t = gamma^2 of the convexified problem.
    status : str
        "optimal" or "optimal_inaccurate" (see :func:`check_status`).
    iterations : int
        Clarabel's interior-point iterations.
    solve_time : float
        Wall time (s) of Clarabel's set-up and solve.
    """

    z: np.ndarray
    t: float
    status: str
    iterations: int
    solve_time: float


def _gram_entry(param: Parametrisation, g: int, a: int, b: int, T_re, T_im, q):
    """Entry (a, b) of the 3 x 3 polynomial matrix of :func:`_positive_real_data`, as
    coef_z @ z + coef_0 (ascending coefficients in w)."""
    n, nz = param.order, param.size
    re_map, im_map = imaginary_axis_maps(n)
    X, Dl = np.zeros((n + 1, nz)), np.zeros((n + 1, nz))
    X[:, param.x_slice(g)] = np.eye(n + 1)
    Dl[:n, param.d_slice(g)] = np.eye(n)
    monic = np.zeros(n + 1)
    monic[n] = 1.0
    if (a, b) == (0, 0):                       # lin = T_re Re c + T_im Im c - q, c = x + d
        lift = T_re @ re_map + T_im @ im_map
        return lift @ (X + Dl), lift @ monic - q
    if a == 0:                                 # Re e, Im e, e = x - d
        part = re_map if b == 1 else im_map
        return part @ (X - Dl), -part @ monic
    return np.zeros((1, nz)), np.array([1.0 if a == b else 0.0])


def clarabel_settings(options: Mapping) -> clarabel.DefaultSettings:
    """Clarabel settings: CLARABEL_SETTINGS updated by ``options`` (names as in Clarabel).

    Raises
    ------
    InvalidInputError
        An option that Clarabel does not have.
    """
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    for name, value in {**CLARABEL_SETTINGS, **dict(options)}.items():
        if not hasattr(settings, name):
            raise InvalidInputError(f"solver_options: Clarabel has no setting {name!r}")
        setattr(settings, name, value)
    return settings


def check_status(status: str, what: str) -> str:
    """Map a Clarabel status to the loop's words, or raise.

    Returns "optimal" or "optimal_inaccurate" (logged at DEBUG: the caller verifies every
    candidate independently anyway).

    Raises
    ------
    InfeasibleError
        (Almost) primal infeasible.
    SolverFailedError
        Anything else (``.status`` holds the name).
    """
    name = STATUS_NAMES.get(status, status)
    if name == "optimal":
        return name
    if name == "optimal_inaccurate":
        logger.debug("%s: Clarabel returned %s; the candidate is verified independently "
                     "before it is accepted", what, status)
        return name
    if name in ("infeasible", "infeasible_inaccurate"):
        raise InfeasibleError(f"{what}: the convex subproblem is {name}")
    raise SolverFailedError(f"{what}: Clarabel returned status {name!r}", status=name)


@functools.lru_cache(maxsize=STEP_CACHE_SIZE)
def step_problem(param: Parametrisation, n_plants: int, capacity: int) -> StepProblem:
    """The step problem of this shape, its constant structure built on first use."""
    logger.debug("building the step problem: order %d, %d channels, symmetric %s, %d plants, "
                 "%d grid points each", param.order, param.n_channels, param.symmetric,
                 n_plants, capacity)
    return StepProblem(param, n_plants, capacity)
