"""The convex step of the convex-concave loop, as a conic program solved by Clarabel.

At iterate z_k the loop (:func:`synth.loop.convex_concave.synthesize`) solves

    min t  over (z, t)  subject to  sigma_max(S_i(jw)) <= sqrt(t), convexified at z_k, on
    every plant's grid, and "every Y_g is positive real" (exact, for all w),

in the internal units of :class:`synth.certify.design.Scaling`. :func:`_sensitivity_data` derives
the cones of the sensitivity constraint, :func:`_positive_real_entries` the Gram LMIs of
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
loop was first written in is tested (tests/synth/loop/test_step.py, against a cvxpy model).

Parametrisation. Per channel Y_j = x_j(s) / d_j(s) with deg x_j <= n, d_j **monic** of
degree n (leading coefficient 1, which fixes the common scale of x_j and d_j and keeps
Y_j proper). K = X D^-1 with X = diag(x_j), D = diag(d_j). The decision vector holds,
per independent channel group, the n + 1 coefficients of x and the n lower coefficients
of d in internal units (s = omega0 s', P = sigma P'). With springs to ground the constant
coefficient of d is fixed at 0: Y_j = x_j / (s d0_j) = K_j / s + Y0_j (:class:`Parametrisation`).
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
from synth.certify.design import Scaling
from synth.exceptions import InfeasibleError, InvalidInputError, SolverFailedError
from synth.loop.polynomial_lmi import (gram_coefficient_maps, imaginary_axis_maps, product_matrix,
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
    """Map between the decision vector z and the channels' polynomials (internal units).

    Per group, z holds the n + 1 ascending coefficients of x and the free lower
    coefficients of the monic d. Without springs these are d_0 .. d_{n-1}. With
    ``springs`` the constant coefficient is fixed at 0, d = s d0 with d0 monic of degree
    n - 1, so Y = x / (s d0) = K / s + Y0 with the spring K = x_0 / d0(0) and Y0 proper of
    order n - 1: the free coefficients are d_1 .. d_{n-1}.
    """

    order: int
    n_channels: int
    symmetric: bool
    springs: bool = False

    @property
    def n_groups(self) -> int:
        return 1 if self.symmetric else self.n_channels

    @property
    def d_powers(self) -> np.ndarray:
        """Powers of s whose coefficients of d are free (ascending)."""
        return np.arange(int(self.springs), self.order)

    @property
    def group_size(self) -> int:
        return self.order + 1 + self.d_powers.size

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
        return slice(start, start + self.d_powers.size)

    def polynomials(self, z) -> tuple[list, list]:
        """Ascending x_g and monic d_g of every group (d_g(0) = 0 with springs)."""
        fixed = np.zeros(int(self.springs))
        return ([z[self.x_slice(g)] for g in range(self.n_groups)],
                [np.concatenate([fixed, z[self.d_slice(g)], [1.0]]) for g in range(self.n_groups)])

    def from_compensator(self, comp: PassiveCompensator, scaling: Scaling) -> np.ndarray:
        """Internal decision vector of a compensator (padding a lower order with (s'+1)).

        With springs, a channel without a pole at s = 0 is written as (s x) / (s d): a
        spring K = 0.
        """
        z = np.zeros(self.size)
        for g in range(self.n_groups):
            num = np.asarray(comp.num[g], dtype=float)[::-1]   # ascending, in s
            den = np.asarray(comp.den[g], dtype=float)[::-1]
            if self.springs and den[0] != 0.0:
                num, den = np.append(0.0, num), np.append(0.0, den)
            size = max(num.size, den.size)
            num = np.pad(num, (0, size - num.size))
            den = np.pad(den, (0, size - den.size))
            powers = scaling.omega0 ** np.arange(size)
            num = scaling.sigma * num * powers          # Y'(s') = sigma Y(omega0 s')
            den = den * powers
            lead = int(np.flatnonzero(den)[-1])         # degree of the denominator
            if lead > self.order:
                raise InvalidInputError(
                    f"initial: expected order <= {self.order}"
                    f"{' (counting the spring pole at s = 0)' if self.springs else ''}, "
                    f"got a channel of order {lead}")
            num, den = num[:lead + 1] / den[lead], den[:lead + 1] / den[lead]
            pad = np.array([1.0])
            for _ in range(self.order - lead):
                pad = np.convolve(pad, [1.0, 1.0])      # (1 + s') ascending
            num, den = np.convolve(num, pad), np.convolve(den, pad)
            z[self.x_slice(g)] = num
            z[self.d_slice(g)] = den[self.d_powers]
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

    def spring_scale(self, scaling: Scaling) -> float:
        """Internal spring per plant-unit spring: K' = sigma K / omega0 (Y' = sigma Y(omega0 s'))."""
        return scaling.sigma / scaling.omega0


def _jw_powers(omega: np.ndarray, order: int) -> np.ndarray:
    """(len(omega), order + 1) matrix of (j omega)**k, k ascending."""
    return (1j * omega)[:, None] ** np.arange(order + 1)


class _Affine:
    """A vector of polynomial coefficients affine in z: coef_z @ z + coef_0 (one group's maps)."""

    def __init__(self, coef_z: np.ndarray, coef_0: np.ndarray):
        self.z, self.c = np.atleast_2d(coef_z), np.atleast_1d(coef_0).astype(float)

    def __add__(self, other: "_Affine") -> "_Affine":
        size = max(self.c.size, other.c.size)
        a, b = self.padded(size), other.padded(size)
        return _Affine(a.z + b.z, a.c + b.c)

    def __sub__(self, other: "_Affine") -> "_Affine":
        return self + other.scaled(-1.0)

    def scaled(self, factor: float) -> "_Affine":
        return _Affine(factor * self.z, factor * self.c)

    def mapped(self, T: np.ndarray) -> "_Affine":
        """T applied to the coefficient vector (a linear map of polynomials)."""
        return _Affine(T @ self.z, T @ self.c)

    def padded(self, size: int) -> "_Affine":
        extra = size - self.c.size
        return _Affine(np.pad(self.z, ((0, extra), (0, 0))), np.pad(self.c, (0, extra)))

    def at(self, z: np.ndarray) -> np.ndarray:
        return self.z @ z + self.c


def _constant(values, nz: int) -> _Affine:
    values = np.atleast_1d(np.asarray(values, dtype=float))
    return _Affine(np.zeros((values.size, nz)), values)


def _group_polynomials(param: Parametrisation, g: int) -> tuple[_Affine, _Affine]:
    """x_g and the monic d_g of group g as affine maps of z (ascending coefficients in s)."""
    n, nz = param.order, param.size
    X = np.zeros((n + 1, nz))
    X[:, param.x_slice(g)] = np.eye(n + 1)
    Dz = np.zeros((n + 1, nz))
    sl = param.d_slice(g)
    Dz[param.d_powers, np.arange(sl.start, sl.stop)] = 1.0
    monic = np.zeros(n + 1)
    monic[n] = 1.0
    return _Affine(X, np.zeros(n + 1)), _Affine(Dz, monic)


def _axis_product(parts, parts_k, degree: int) -> _Affine:
    """sum_i p_k,i(w) p_i(w): linear in z (``parts`` affine in z, ``parts_k`` fixed),
    padded to the coefficients of degree 2 ``degree`` in w."""
    total = None
    for p, p_k in zip(parts, parts_k):
        term = p.mapped(product_matrix(p_k, p.c.size - 1))
        total = term if total is None else total + term
    return total.padded(2 * degree + 1)


def _axis_square(parts_k, nz: int, degree: int) -> _Affine:
    """sum_i p_k,i(w)^2 as a constant, padded like :func:`_axis_product`."""
    return _axis_product([_constant(p, nz) for p in parts_k], parts_k, degree)


def _tangent_square(parts, parts_k, degree: int) -> _Affine:
    """2 sum Re(p_k p) - (1 + PR_MARGIN) sum |p_k|^2: the tangent lower bound of sum p^2 at
    the iterate, less PR_MARGIN of it (coefficients in w; the p stand for real functions on
    the axis such as Re c(jw) and Im c(jw))."""
    nz = parts[0].z.shape[1]
    return (_axis_product(parts, parts_k, degree).scaled(2.0)
            - _axis_square(parts_k, nz, degree).scaled(1.0 + PR_MARGIN))


def positive_real_blocks(param: Parametrisation) -> tuple[tuple[int, ...], ...]:
    """Row degrees of the polynomial matrices, per group, whose nonnegativity on R is the
    positive-real constraint (:func:`_positive_real_entries`); the same for every group."""
    n = param.order
    if not param.springs:
        return ((n, 0, 0),)
    blocks = ((n - 1, 0, 0, 0),) if n >= 3 else ((n - 1, 0, 0),)
    return blocks + (((n - 1,),) if n >= 2 else ())


def _positive_real_entries(param: Parametrisation, z_k: np.ndarray, g: int) -> list[dict]:
    """Inner convex approximation of "Y_g is positive real", exact for all w.

    Returns, per block of :func:`positive_real_blocks`, the entries {(a, b): _Affine} (a <= b)
    of a symmetric polynomial matrix in w that must be PSD on the whole real line.

    Without springs. Y = x/d is PR iff the scattering function (d - x)/(d + x) is bounded
    real: c = x + d Hurwitz and |e(jw)|^2 <= |c(jw)|^2 for all real w, e = x - d. The right
    side is convex in the coefficients; its tangent at c_k gives the concave sufficient
    condition lin(w) := 2 Re(c_k^* c) - (1 + PR_MARGIN) |c_k|^2 >= |e|^2 for every real w,
    written by Schur complement as [[lin, Re e, Im e], [Re e, 1, 0], [Im e, 0, 1]] >= 0 on R
    and made exact by a Gram matrix with row degrees (n, 0, 0)
    (:func:`synth.loop.polynomial_lmi.psd_on_real_line`). PR_MARGIN > 0 also makes the
    w**(2n) coefficient of lin - |e|^2 positive at the current iterate, so the LMI has an
    interior. It keeps c Hurwitz: Re(c / c_k) > 0 on the whole axis and the leading
    coefficients keep their sign, so c_tau = (1 - tau) c_k + tau c never vanishes on the
    axis for tau in [0, 1] and c has the Hurwitz c_k's number of LHP roots.

    With springs (d = s d0, :class:`Parametrisation`). The scattering form fails here: at
    w = 0, |e| = |c| = |x_0| for every z (S = -1 at the pole), so the tangent bound is
    tight there only at z_k and would freeze the spring. Instead Y = K/s + Y0 is PR iff
    K = x_0 / d0(0) >= 0 and Y0 is PR; with x = x_0 + s x1,

        Re(x(jw) conj(jw d0(jw))) = w^2 h(w),   h = Re(x1 conj d0) - x_0 r,
        r(w) = Im d0(jw) / w (a polynomial),    h = Re Y0(jw) |d0(jw)|^2,

    so Y0 is PR iff d0 is Hurwitz and h >= 0 on R. Splitting r = r_c + r_v into its
    constant part (from the monic coefficient) and its part linear in z,
    4 h = |c1|^2 - |e1|^2 - 4 x_0 r_c + a^2 - b^2 with c1 = x1 + d0, e1 = x1 - d0,
    a = x_0 - r_v, b = x_0 + r_v; the convex terms |c1|^2 + a^2 are replaced by their
    tangents (less PR_MARGIN of themselves), giving the block
    [[lin, Re e1, Im e1, b], ...] >= 0 with rows (n - 1, 0, 0, 0) (r_v = 0 for n <= 2, and
    the block is 3 x 3). d0 Hurwitz (n >= 2) is kept as for c above: Re(d0 conj d0_k) -
    PR_MARGIN |d0_k|^2 >= 0 on R (linear in z), rows (n - 1). K >= 0 is a linear row of
    :class:`StepProblem`.
    """
    n, nz = param.order, param.size
    x, d = _group_polynomials(param, g)
    x_k, d_k = x.at(z_k), d.at(z_k)
    if not param.springs:
        re_map, im_map = imaginary_axis_maps(n)
        c, e, c_k = x + d, x - d, x_k + d_k
        lin = _tangent_square([c.mapped(re_map), c.mapped(im_map)],
                              [re_map @ c_k, im_map @ c_k], n)
        return [_schur_block(lin, [e.mapped(re_map), e.mapped(im_map)], nz)]
    down = np.eye(n + 1)[1:]                    # p(s) -> (p(s) - p(0)) / s
    x0, x1, d0 = x.mapped(np.eye(n + 1)[:1]), x.mapped(down), d.mapped(down)
    re_map, im_map = imaginary_axis_maps(n - 1)
    c1, e1, c1_k, d0_k = x1 + d0, x1 - d0, down @ (x_k + d_k), down @ d_k
    parts, parts_k = [c1.mapped(re_map), c1.mapped(im_map)], [re_map @ c1_k, im_map @ c1_k]
    rows = [e1.mapped(re_map), e1.mapped(im_map)]
    r = d0.mapped(im_map[1:])                   # r(w) = Im d0(jw) / w, ascending in w
    if n >= 3:                                  # r_v != 0: the bilinear x_0 r_v, split
        r_v = _Affine(r.z, np.zeros_like(r.c))
        a, b = x0 - r_v, x0 + r_v
        parts.append(a)
        parts_k.append(a.at(z_k))
        rows.append(b)
    lin = _tangent_square(parts, parts_k, n - 1)
    if n >= 2:                                  # - 4 x_0 r_c, linear
        lin = lin - _Affine(np.outer(r.c, x0.z[0]), np.zeros(r.c.size)).scaled(4.0).padded(
            2 * n - 1)
    blocks = [_schur_block(lin, rows, nz)]
    if n >= 2:
        d0_parts, d0_parts_k = [d0.mapped(re_map), d0.mapped(im_map)], [re_map @ d0_k, im_map @ d0_k]
        blocks.append({(0, 0): _axis_product(d0_parts, d0_parts_k, n - 1)
                       - _axis_square(d0_parts_k, nz, n - 1).scaled(PR_MARGIN)})
    return blocks


def _schur_block(lin: _Affine, rows: list, nz: int) -> dict:
    """Entries of [[lin, r_1, ..., r_k], [r_1, 1, 0..], ...]: PSD iff lin >= sum r_i^2."""
    k = len(rows)
    lead = lin.c.size // 2                      # row degree of the first row
    entries = {(0, 0): lin}
    for i, r in enumerate(rows, start=1):
        entries[(0, i)] = r.padded(lead + 1)
        for j in range(i, k + 1):
            entries[(i, j)] = _constant([1.0 if i == j else 0.0], nz)
    return entries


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

    Springs and w -> 0. With springs d(0) = 0, and a plant with P(0) = 0 (a velocity output)
    makes M(0) = D(0) + P(0) X(0) = 0 too, so w = 0 is never a grid point (every grid is
    positive). The constraint is still regular as w -> 0: M = s (D0 + Q X) with d = s d0 and
    P = s Q, and the congruence by M_k^-1 cancels the common factor s, so W, S_k and rho
    tend to their values for M/s, the limit S(0) = (I + Q(0) K_s)^-1 of the static springs.
    Leaving w = 0 off the grid is then like any point between grid points: the winding
    argument of the loop holds on the grid, and every candidate is checked by closed-loop
    eigenvalues and exact norms (which cover w = 0) before it is accepted.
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
        Mz[:, b, b, param.d_slice(g)] += Phi[:, param.d_powers]
        D0[:, b, b] = Phi[:, n]
        rho_z[:, g, param.d_slice(g)] = Phi[:, param.d_powers] / d_k[:, b, None]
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
    Gram matrices of its positive-real LMIs (:func:`positive_real_blocks`). Rows, in this
    order:

    1. zero cone: the Gram equalities of every group (:func:`_positive_real_entries`);
    2. nonnegative cone: the coefficient box |z| <= COEFFICIENT_BOUND; with springs, per
       group K >= 0 and K <= the spring bound (x_0 >= 0, bound d0(0) - x_0 >= 0); for m = 1
       the Hermitian rows H >= 0 of every grid point;
    3. per grid row and group the rotated cone |rho_g|^2 <= sigma_g t, as the
       second-order cone (sigma + t, 2 Re rho, 2 Im rho, sigma - t);
    4. for m >= 2, per grid row the cone of H >= 0 (:func:`_hermitian_cone_rows`);
    5. per group and block the PSD cone of its Gram matrix (s = u).

    The cones and the coefficients of t and u are the same at every step, so they are
    built once per (parametrisation, number of plants, capacity) (:func:`step_problem`);
    each step fills the columns of z, the coefficients of sigma in the Hermitian rows,
    and b. The grid rows are stacked plant by plant, ``capacity`` each.
    """

    def __init__(self, param: Parametrisation, n_plants: int, capacity: int):
        self.param, self.n_plants, self.capacity = param, int(n_plants), int(capacity)
        nz, m, G = param.size, param.n_channels, param.n_groups
        R = self.n_plants * self.capacity
        self.blocks = [gram_coefficient_maps(rows) for rows in positive_real_blocks(param)]
        self.gram_dims = [sum(r + 1 for r in rows) for rows in positive_real_blocks(param)]
        self.gram_size = sum(k * (k + 1) // 2 for k in self.gram_dims)     # per group
        self.t_col, self.sigma_col = nz, nz + 1
        self.gram_col = nz + 1 + R * G
        self.n_vars = self.gram_col + G * self.gram_size
        self.width = 1 if m == 1 else 4 if m == 2 else m * (2 * m + 1)   # rows of H >= 0
        eq_rows = G * sum(G_ab.shape[0] for maps in self.blocks for G_ab in maps.values())
        herm_rows = self.width * R
        self.spring_rows = 2 * G if param.springs else 0
        box_rows = 2 * nz + self.spring_rows + (herm_rows if m == 1 else 0)
        rot_rows = 4 * R * G
        self.box_row = eq_rows
        self.spring_row = eq_rows + 2 * nz
        self.rot_row = eq_rows + box_rows
        self.herm_row = self.spring_row + self.spring_rows if m == 1 else self.rot_row + rot_rows
        self.gram_row = self.rot_row + rot_rows + (0 if m == 1 else herm_rows)
        self.n_rows = self.gram_row + G * self.gram_size
        self.cones = ([clarabel.ZeroConeT(eq_rows), clarabel.NonnegativeConeT(box_rows)]
                      + [clarabel.SecondOrderConeT(4)] * (R * G)
                      + (_hermitian_cones(m, R) if m > 1 else [])
                      + [clarabel.PSDTriangleConeT(k) for _ in range(G) for k in self.gram_dims])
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

        # 1. Gram equalities: G_ab @ u_gb - f_ab(z) = 0
        row, col = 0, self.gram_col
        for g in range(G):
            for maps, k in zip(self.blocks, self.gram_dims):
                for G_ab in maps.values():
                    r, c = np.nonzero(G_ab)
                    put(row + r, col + c, G_ab[r, c])
                    row += G_ab.shape[0]
                col += k * (k + 1) // 2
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

    def data(self, z_k, responses, grids, spring_bound=None) -> tuple[sparse.csc_matrix, np.ndarray]:
        """F and f of the affine rows e = F x + f at iterate z_k (so A = -F, b = f).

        ``grids`` are the plants' grids filled to ``capacity`` points (:func:`filled`);
        ``spring_bound``: with springs, the largest spring K' of each group (internal
        units, :meth:`Parametrisation.spring_scale`), or None for none.
        """
        param, G, nz = self.param, self.param.n_groups, self.param.size
        R = self.n_plants * self.capacity
        Fz, f = np.zeros((self.n_rows, nz)), np.zeros(self.n_rows)
        row = 0
        for g in range(G):
            for maps, entries in zip(self.blocks, _positive_real_entries(param, z_k, g)):
                for key, G_ab in maps.items():
                    rows = slice(row, row + G_ab.shape[0])
                    Fz[rows], f[rows] = -entries[key].z, -entries[key].c
                    row += G_ab.shape[0]
        box = slice(self.box_row, self.box_row + 2 * nz)
        Fz[box] = np.vstack([-np.eye(nz), np.eye(nz)])
        f[box] = COEFFICIENT_BOUND
        for g in range(G if param.springs else 0):
            x, d = _group_polynomials(param, g)
            row = self.spring_row + 2 * g
            Fz[row] = x.z[0]                                      # x_0 >= 0
            if spring_bound is None:
                f[row + 1] = 1.0                                  # (no bound: 1 >= 0)
            else:                                                 # K' d0(0) - x_0 >= 0
                Fz[row + 1] = spring_bound[g] * d.z[1] - x.z[0]
                f[row + 1] = spring_bound[g] * d.c[1]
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

    def solve(self, z_k, responses, grids, settings: clarabel.DefaultSettings,
              spring_bound=None) -> StepSolution:
        """Solve the step at z_k (``grids`` filled to ``capacity``, :func:`filled`).

        ``settings``: from :func:`clarabel_settings`; ``spring_bound``: see :meth:`data`.

        Raises
        ------
        InfeasibleError, SolverFailedError
            See :func:`check_status`.
        """
        F, f = self.data(z_k, responses, grids, spring_bound)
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
