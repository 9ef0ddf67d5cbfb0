"""A local SLSQP search in the spirit of fmincon: multi-start SLSQP on the same index.

The reference paper tunes a first-order lag with MATLAB's fmincon. This module does the
same with scipy's SLSQP so that every study can compare it with the convex-concave loop
(:func:`synth.loop.convex_concave.synthesize`) on one problem, with the same conventions
(loop u = -K(s) y, S_i = (I + P_i K)^-1, index max_i ||S_i||_inf) and the same verified
result type (:class:`synth.certify.design.PassiveDesign`).

Epigraph form, in the internal units of :class:`synth.certify.design.Scaling`::

    minimise t  over (theta, t)
    subject to  t - ||S_i(theta)||_inf >= 0          (exact norms, slycot ab13dd)
                -alpha_i(theta) / omega0 - min_decay / omega0 >= 0   (closed-loop abscissa)
                positive-real coefficient conditions on theta

with, per independent channel,

* order 1: Y = k (s + z) / (s + p), PR iff k, z, p >= 0 (p > 0 kept for a stable pole);
* order 2: Y = (a2 s^2 + a1 s + a0) / (s^2 + d1 s + d0) with nonnegative coefficients,
  PR iff a1 d1 >= (sqrt(a0) - sqrt(a2 d0))^2 (the biquadratic condition with d2 = 1).

Orders above 2 have no such closed-form coefficient condition and are not offered.
SLSQP estimates gradients by finite differences; the norms are only piecewise smooth
(the peak can jump between plants and frequencies), which is the weakness the
comparison is meant to show.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Sequence

import control
import numpy as np
import scipy.optimize

from synth.compensator import PassiveCompensator
from synth.certify.design import MIN_DECAY, PassiveDesign, Scaling, problem_scaling, verify_design
from synth.exceptions import InvalidInputError, NoStabilizingCompensatorError
from synth.certify.family import PlantFamily
from synth.start.initial import initial_compensator
from synth.certify.norms import STABILITY_BOUNDARY
from synth.validation import check_integer, check_nonnegative, check_plants, check_positive

logger = logging.getLogger(__name__)

#: Lower bound on every coefficient (internal units): keeps the poles strictly in the LHP
#: and Re Y off zero at w = 0 and infinity, as the certificate requires, without
#: excluding any useful design.
POLE_FLOOR = 1e-6
#: Relative strictness of the biquadratic condition: the optimum tends to sit on the PR
#: boundary (Re Y touching 0), where the independent certificate would be decided by
#: rounding; 1e-6 keeps it strictly inside at no visible cost in the index.
BIQUAD_MARGIN = 1e-6
#: Stand-in for an infinite norm in the constraint functions (an unstable closed loop):
#: SLSQP needs finite values; the stability constraint is violated there anyway.
UNSTABLE_NORM = 1e3
#: SLSQP iteration cap per start.
SLSQP_MAX_ITER = 200
#: Range of the random starts (internal units): gains and corner frequencies within two
#: decades of the scaled plants' unit gain and frequency.
START_DECADES = 2.0


class _Timeout(Exception):
    """Raised inside the objective when the time budget is spent."""


def _parameter_count(order: int) -> int:
    return 3 if order == 1 else 5


def _channel(theta: np.ndarray, order: int) -> tuple[np.ndarray, np.ndarray]:
    """Descending num, den of one channel in internal units."""
    if order == 1:
        k, z, p = theta
        return np.array([k, k * z]), np.array([1.0, p])
    a2, a1, a0, d1, d0 = theta
    return np.array([a2, a1, a0]), np.array([1.0, d1, d0])


def _pr_margin(theta: np.ndarray) -> float:
    """Biquadratic PR condition a1 d1 (1 - BIQUAD_MARGIN) - (sqrt(a0) - sqrt(a2 d0))^2."""
    a2, a1, a0, d1, d0 = np.maximum(theta, 0.0)
    return float(a1 * d1 * (1 - BIQUAD_MARGIN) - (np.sqrt(a0) - np.sqrt(a2 * d0)) ** 2)


def _to_compensator(theta_all, order, m, symmetric, scaling: Scaling) -> PassiveCompensator:
    """Compensator in the plants' units: Y(s) = Y'(s / omega0) / sigma, den monic."""
    size = _parameter_count(order)
    powers = scaling.omega0 ** np.arange(order + 1)  # descending coefficient k * omega0^k
    nums, dens = [], []
    for j in range(m):
        g = 0 if symmetric else j
        num, den = _channel(theta_all[g * size:(g + 1) * size], order)
        nums.append(tuple(float(v) for v in num * powers / scaling.sigma))
        dens.append(tuple(float(v) for v in den * powers))
    return PassiveCompensator(num=tuple(nums), den=tuple(dens))


def _from_compensator(comp: PassiveCompensator, order: int, scaling: Scaling) -> np.ndarray:
    """Internal parameters of channel 0 of a first-order-shaped compensator (the initial)."""
    num = np.asarray(comp.num[0], dtype=float)
    den = np.asarray(comp.den[0], dtype=float)
    n = den.size - 1
    powers = scaling.omega0 ** -np.arange(n + 1)
    num, den = scaling.sigma * num * powers / den[0], den * powers / den[0]
    if order == 1 and n == 1:
        k = num[0]
        return np.array([k, num[1] / k if k else 0.0, den[1]])
    if order == 2 and n == 2:
        return np.concatenate([num, den[1:]])
    raise InvalidInputError(f"initial: expected order {order}, got order {n}")


def local_search(
    plants: Sequence[control.StateSpace],
    *,
    order: int,
    symmetric: bool = True,
    n_starts: int = 8,
    seed: int = 0,
    time_budget: float | None = None,
    min_decay: float = MIN_DECAY,
    progress: Callable[[int, float], None] | None = None,
) -> PassiveDesign:
    """Multi-start SLSQP on max_i ||(I + P_i K)^-1||_inf over PR coefficients.

    Parameters
    ----------
    plants : sequence of control.StateSpace
        m x m continuous-time plants; the loop is u = -K(s) y.
    order : int
        1 or 2 (see the module docstring).
    symmetric : bool
        One Y for all channels, or one per channel.
    n_starts : int
        Number of starts: the first from :func:`synth.start.initial.initial_compensator`, the
        others log-uniform random (``np.random.default_rng(seed)``).
    seed : int
        Seed of the random starts.
    time_budget : float, optional
        Wall-time budget (s); when spent (and a stable, PR point has been evaluated), the
        current start is stopped and no further start is made (``converged=False``). The
        best stable, PR point evaluated so far is returned.
    min_decay : float
        Required decay rate (1/s) of every closed loop.
    progress : callable(evaluations, index), optional
        Called whenever the best stable, PR point improves, with the number of distinct
        points evaluated so far and its index (exact ab13dd norms on the same numpy
        arrays as the convex-concave loop's checks, :class:`synth.certify.family.PlantFamily`).

    Returns
    -------
    PassiveDesign
        ``method="slsqp"``; ``gamma_history`` is the best index after each start,
        ``solver_statuses`` the SLSQP messages, ``iteration_times`` the time per start.

    Raises
    ------
    InvalidInputError
        Bad plants, order not 1 or 2, bad n_starts, time_budget or min_decay.
    NoStabilizingCompensatorError
        No evaluated point was stable and PR.
    """
    plants, m = check_plants(plants)
    order = check_integer(order, "order", minimum=1)
    if order > 2:
        raise InvalidInputError(
            f"order: the local SLSQP search needs a closed-form PR condition, available for "
            f"orders 1 and 2; got {order}")
    n_starts = check_integer(n_starts, "n_starts", minimum=1)
    if time_budget is not None:
        time_budget = check_positive(time_budget, "time_budget", unit="s")
    min_decay = check_nonnegative(min_decay, "min_decay", unit="1/s")
    start_time = time.perf_counter()
    scaling = problem_scaling(plants)
    # every closed-loop pole at Re s' < decay_bound, s' = s / omega0 (internal units)
    decay_bound = (STABILITY_BOUNDARY - min_decay) / scaling.omega0
    n_groups = 1 if symmetric else m
    size = _parameter_count(order)
    rng = np.random.default_rng(seed)
    family = PlantFamily(plants)
    best = {"index": np.inf, "theta": None}
    cache: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}

    def evaluate(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(norms, abscissae/omega0) of theta = x[:-1]; remembers the best feasible point."""
        key = x[:-1].tobytes()
        if key in cache:
            return cache[key]
        # the budget is checked once a feasible point exists, so that a stabilising start
        # always yields a design
        if (time_budget is not None and best["theta"] is not None
                and time.perf_counter() - start_time > time_budget):
            raise _Timeout
        theta = np.maximum(x[:-1], POLE_FLOOR)
        comp = _to_compensator(theta, order, m, symmetric, scaling)
        loops = family.loops(comp)
        abscissae = np.array([loop.abscissa for loop in loops]) / scaling.omega0
        if np.all(abscissae < decay_bound):
            norms = np.array([loop.norm()[0] for loop in loops])
            pr_ok = order == 1 or all(
                _pr_margin(theta[g * size:(g + 1) * size]) >= 0 for g in range(n_groups))
            if pr_ok and norms.max() < best["index"]:
                best["index"], best["theta"] = float(norms.max()), theta.copy()
                if progress is not None:
                    progress(len(cache) + 1, best["index"])
        else:
            norms = np.full(len(plants), UNSTABLE_NORM)
        norms = np.where(np.isfinite(norms), norms, UNSTABLE_NORM)
        cache[key] = (norms, abscissae)
        return cache[key]

    constraints = [
        {"type": "ineq", "fun": lambda x: x[-1] - evaluate(x)[0]},
        {"type": "ineq", "fun": lambda x: decay_bound - evaluate(x)[1]},
    ]
    if order == 2:
        constraints.append({"type": "ineq", "fun": lambda x: np.array(
            [_pr_margin(x[g * size:(g + 1) * size]) for g in range(n_groups)])})
    bounds = [(POLE_FLOOR, None)] * (size * n_groups) + [(0.0, None)]

    starts = [np.tile(_from_compensator(
        initial_compensator(plants, order=order, min_decay=min_decay),
        order, scaling), n_groups)]
    for _ in range(n_starts - 1):
        starts.append(10.0 ** rng.uniform(-START_DECADES, START_DECADES, size * n_groups))

    history, statuses, times = [], [], []
    converged = True
    for theta0 in starts:
        t_start = time.perf_counter()
        try:
            norms0, _ = evaluate(np.append(theta0, 0.0))
            x0 = np.append(theta0, norms0.max())
            result = scipy.optimize.minimize(
                lambda x: x[-1], x0, jac=lambda x: np.eye(x.size)[-1], method="SLSQP",
                bounds=bounds, constraints=constraints,
                options={"maxiter": SLSQP_MAX_ITER, "ftol": 1e-9})
            statuses.append(str(result.message))
        except _Timeout:
            statuses.append("time budget spent")
            converged = False
        times.append(time.perf_counter() - t_start)
        history.append(best["index"])
        logger.debug("start %d: %s, best index %.6g", len(history), statuses[-1], best["index"])
        if not converged:
            break
    if best["theta"] is None:
        raise NoStabilizingCompensatorError(
            f"local_search: no evaluated point in {len(history)} start(s) was stable and "
            f"positive real for plants {list(range(len(plants)))}")
    compensator = _to_compensator(best["theta"], order, m, symmetric, scaling)
    finite = [h for h in history if np.isfinite(h)]
    return verify_design(plants, compensator, gamma_history=finite, solver_statuses=statuses,
                         iteration_times=times, iterations=len(history), converged=converged,
                         method="slsqp", min_decay=min_decay)
