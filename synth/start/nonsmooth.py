"""Unconstrained minimisation of a nonsmooth, locally Lipschitz function: BFGS, then gradient
sampling (the HANSO scheme).

Phase 1 of the synthesis (:mod:`synth.start.stabilize`) minimises the worst spectral abscissa of a
family of closed loops over a fixed-order compensator, a function that is smooth almost
everywhere but not at its minimisers (several eigenvalues or plants tie there). Two methods
proven on exactly that problem are combined, as in HIFOO:

1. BFGS with an inexact weak Wolfe line search (Lewis & Overton 2013). On nonsmooth functions
   it converges to nonsmooth minimisers in practice, with the inverse Hessian approximation
   becoming ill conditioned along the nonsmooth directions; it stops when the line search
   fails or the step vanishes.
2. Gradient sampling (Burke, Lewis & Overton 2005): at the BFGS answer, gradients sampled in
   a ball of radius epsilon span an approximate Clarke epsilon-subdifferential; the negative
   of its minimum-norm element is a descent direction for the nonsmooth function (or, if it
   is short, the point is epsilon-stationary and epsilon shrinks). This is what certifies, up
   to the radius, that BFGS did not stop short, and moves on if it did.

The minimum-norm element of the convex hull of the sampled gradients is a small quadratic
programme, solved exactly by its least-distance form and NNLS (Lawson & Hanson, Solving Least
Squares Problems, 1974, ch. 23).

References
----------
A. S. Lewis, M. L. Overton, "Nonsmooth optimization via quasi-Newton methods", Math. Program.
141 (2013) 135-163 (BFGS with the weak Wolfe bisection line search, Algorithms 2.1 and 4.1).
J. V. Burke, A. S. Lewis, M. L. Overton, "A robust gradient sampling algorithm for nonsmooth,
nonconvex optimization", SIAM J. Optim. 15 (2005) 751-779.
J. V. Burke, D. Henrion, A. S. Lewis, M. L. Overton, "HIFOO - a MATLAB package for fixed-order
controller design and H-infinity optimization", IFAC Symposium on Robust Control Design (2006).
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.optimize

__all__ = ["NonsmoothResult", "minimize_nonsmooth", "min_norm_in_hull"]

logger = logging.getLogger(__name__)

#: Armijo and weak Wolfe constants of the line search (Lewis & Overton 2013, Sec. 4: any
#: 0 < c1 < c2 < 1; these are their values).
ARMIJO = 1e-4
WOLFE = 0.9
#: Bisections/doublings of one line search before it is declared failed: 2^-30 of the first
#: trial step is below any resolution the objective has.
LINE_SEARCH_STEPS = 30
#: Relative step length below which BFGS stops (the iterate no longer moves in float).
STEP_RTOL = 1e-12
#: BFGS stops when the last STALL_WINDOW iterations together lowered f by less than
#: STALL_RTOL (1 + |f|): on a nonsmooth minimiser BFGS keeps taking tiny steps along the
#: kink, each gaining less than the last; the gradient sampling phase then decides.
STALL_WINDOW = 10
STALL_RTOL = 1e-5
#: Gradient sampling radii, relative to 1 + ||x|| (Burke, Lewis & Overton 2005 reduce the
#: radius by 10 at each epsilon-stationary point; three radii as in HANSO's default).
SAMPLING_RADII = (1e-3, 1e-4, 1e-5)
#: Gradient sampling iterations per radius.
SAMPLING_ITERATIONS = 10
#: A sampled direction shorter than this (relative to the largest sampled gradient) means
#: epsilon-stationary: the hull contains a point that small, within the QP's rounding.
STATIONARY_RTOL = 1e-6
#: Sufficient decrease of the gradient sampling step: f(x + t d) < f - SAMPLING_ARMIJO t |d|^2.
SAMPLING_ARMIJO = 1e-6
#: Halvings of the gradient sampling step before the radius is reduced.
SAMPLING_HALVINGS = 20


@dataclass(frozen=True)
class NonsmoothResult:
    """The best point found and how the search ended.

    Attributes
    ----------
    x : ndarray
        The best point.
    f : float
        The objective there.
    iterations : int
        BFGS iterations plus gradient sampling iterations.
    evaluations : int
        Calls of the objective.
    reason : str
        Why it stopped ("target reached", "line search failed", "step below resolution",
        "iteration cap", "epsilon-stationary at every radius", ...).
    """

    x: np.ndarray
    f: float
    iterations: int
    evaluations: int
    reason: str


def min_norm_in_hull(gradients: np.ndarray) -> np.ndarray:
    """The minimum-norm point of the convex hull of the rows of ``gradients``.

    Parameters
    ----------
    gradients : ndarray, shape (k, n)

    Returns
    -------
    ndarray, shape (n,)
        Zero if the hull contains the origin.

    Notes
    -----
    The least-distance problem min ||d|| s.t. g_i^T d >= 1 (all i) has the solution
    d* = p / ||p||^2 with p the minimum-norm point of the hull (if p != 0; infeasible iff
    p = 0). It is solved by NNLS (Lawson & Hanson 1974, ch. 23): with E = [G^T; 1^T] and
    e = (0, ..., 0, 1), u = argmin_{u >= 0} ||E u - e||, r = E u - e; then d* = -r[:n] / r[n],
    and r = 0 means infeasible.
    """
    G = np.asarray(gradients, dtype=float)
    k, n = G.shape
    scale = np.max(np.abs(G))
    if scale == 0.0:
        return np.zeros(n)
    Gs = G / scale                                   # the hull scales with G
    E = np.vstack([Gs.T, np.ones((1, k))])
    e = np.zeros(n + 1)
    e[-1] = 1.0
    u, _ = scipy.optimize.nnls(E, e)
    r = E @ u - e
    if abs(r[-1]) <= np.finfo(float).eps * k:       # r[n] = 0: the origin is in the hull
        return np.zeros(n)
    d = -r[:n] / r[-1]
    return scale * d / (d @ d)


def _weak_wolfe(fun, x, f, g, d, counter):
    """Lewis & Overton's bisection line search (Algorithm 4.1, weak Wolfe conditions).

    Returns (t, f_t, g_t, wolfe): the accepted step with its value and gradient, and whether
    the curvature condition holds too (else only Armijo: BFGS then skips its update), or
    (0, f, g, False) if no step satisfying Armijo was found.
    """
    slope = float(g @ d)
    lo, hi, t = 0.0, np.inf, 1.0
    best = (0.0, f, g)
    for _ in range(LINE_SEARCH_STEPS):
        f_t, g_t = fun(x + t * d)
        counter[0] += 1
        if not f_t <= f + ARMIJO * t * slope:        # nan and inf fail it too
            hi = t
        else:
            if f_t < best[1]:
                best = (t, f_t, g_t)
            if not float(g_t @ d) >= WOLFE * slope:
                lo = t
            else:
                return t, f_t, g_t, True
        t = (lo + hi) / 2 if np.isfinite(hi) else 2 * lo
    return best[0], best[1], best[2], False


def _bfgs(fun, x, f, g, max_iter, target, counter):
    """BFGS with the inverse-Hessian update skipped when the curvature condition fails."""
    n = x.size
    H = np.eye(n)
    scaled = False
    history = [f]
    for it in range(1, max_iter + 1):
        if f <= target:
            return x, f, g, it - 1, "target reached"
        if (len(history) > STALL_WINDOW
                and history[-1 - STALL_WINDOW] - f < STALL_RTOL * (1 + abs(f))):
            return x, f, g, it - 1, "stalled"
        d = -H @ g
        if not float(g @ d) < 0:                     # H lost positive definiteness: restart
            H, d = np.eye(n), -g
        if not np.any(d):
            return x, f, g, it - 1, "zero gradient"
        t, f_new, g_new, wolfe = _weak_wolfe(fun, x, f, g, d, counter)
        if t == 0.0:
            return x, f, g, it, "line search failed"
        s = t * d
        x_new = x + s
        if np.linalg.norm(s) <= STEP_RTOL * (1 + np.linalg.norm(x)):
            return x_new, f_new, g_new, it, "step below resolution"
        if wolfe:
            y = g_new - g
            sy = float(s @ y)
            if sy > 0:
                if not scaled:                       # Nocedal & Wright (6.20): H0 = sy/yy I
                    H = (sy / float(y @ y)) * np.eye(n)
                    scaled = True
                rho = 1.0 / sy
                V = np.eye(n) - rho * np.outer(s, y)
                H = V @ H @ V.T + rho * np.outer(s, s)
        x, f, g = x_new, f_new, g_new
        history.append(f)
    return x, f, g, max_iter, "iteration cap"


def _gradient_sampling(fun, x, f, g, rng, target, counter, radii, iterations):
    """Burke, Lewis & Overton (2005) from x: sampled-hull descent steps, shrinking the radius
    at each epsilon-stationary point."""
    n = x.size
    done = 0
    reason = "epsilon-stationary at every radius"
    for radius in radii:
        for _ in range(iterations):
            if f <= target:
                return x, f, g, done, "target reached"
            eps = radius * (1 + np.linalg.norm(x))
            u = rng.normal(size=(n + 1, n))
            # uniform in the ball: direction uniform, radius eps * U^(1/n)
            u *= (eps * rng.uniform(size=(n + 1, 1)) ** (1.0 / n)
                  / np.linalg.norm(u, axis=1, keepdims=True))
            grads = [g]
            for du in u:
                f_s, g_s = fun(x + du)
                counter[0] += 1
                if np.isfinite(f_s) and np.all(np.isfinite(g_s)):
                    grads.append(g_s)
            done += 1
            G = np.array(grads)
            p = min_norm_in_hull(G)
            if np.linalg.norm(p) <= STATIONARY_RTOL * np.max(np.linalg.norm(G, axis=1)):
                break                                # epsilon-stationary: smaller radius
            d = -p
            t, moved = 1.0, False
            for _ in range(SAMPLING_HALVINGS):
                f_t, g_t = fun(x + t * d)
                counter[0] += 1
                if f_t < f - SAMPLING_ARMIJO * t * float(d @ d):
                    x, f, g, moved = x + t * d, f_t, g_t, True
                    break
                t /= 2
            if not moved:
                reason = "no sampled direction descends"
                break
    return x, f, g, done, reason


def minimize_nonsmooth(
    fun: Callable[[np.ndarray], tuple[float, np.ndarray]],
    x0: np.ndarray,
    *,
    rng: np.random.Generator,
    max_iter: int,
    target: float = -np.inf,
    sampling_radii: tuple[float, ...] = SAMPLING_RADII,
    sampling_iterations: int = SAMPLING_ITERATIONS,
) -> NonsmoothResult:
    """Minimise a locally Lipschitz ``fun`` by BFGS, then gradient sampling from its answer.

    Parameters
    ----------
    fun : callable x -> (f, g)
        The objective and its gradient where it is differentiable (almost everywhere); may
        return f = inf (a point outside the domain; the line searches back off from it).
    x0 : ndarray
        Start; ``fun(x0)`` must be finite.
    rng : numpy.random.Generator
        Draws the gradient samples (the only randomness: the result is a function of the
        generator's state).
    max_iter : int
        BFGS iteration cap.
    target : float
        Stop as soon as f <= target.
    sampling_radii, sampling_iterations
        Radii (relative to 1 + ||x||) and iterations per radius of the gradient sampling
        phase; ``()`` skips it.

    Returns
    -------
    NonsmoothResult
    """
    counter = [1]
    x = np.asarray(x0, dtype=float).copy()
    f, g = fun(x)
    x, f, g, it_bfgs, reason = _bfgs(fun, x, f, g, max_iter, target, counter)
    it_gs = 0
    if f > target and sampling_radii and np.isfinite(f):
        x_gs, f_gs, g_gs, it_gs, reason_gs = _gradient_sampling(
            fun, x, f, g, rng, target, counter, sampling_radii, sampling_iterations)
        if f_gs < f:
            # gradient sampling moved: BFGS may make fast progress again from there
            x, f, g = x_gs, f_gs, g_gs
            x, f, g, more, reason = _bfgs(fun, x, f, g, max_iter, target, counter)
            it_bfgs += more
        reason = f"BFGS: {reason}; gradient sampling: {reason_gs}"
    logger.debug("minimize_nonsmooth: f = %.6g after %d BFGS + %d sampling iterations, "
                 "%d evaluations (%s)", f, it_bfgs, it_gs, counter[0], reason)
    return NonsmoothResult(x=x, f=float(f), iterations=it_bfgs + it_gs,
                           evaluations=counter[0], reason=reason)
