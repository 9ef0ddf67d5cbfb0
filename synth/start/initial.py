"""A stabilising passive compensator to start the convex-concave loop from.

The loop (:func:`synth.loop.convex_concave.synthesize`) keeps closed-loop stability from
iterate to iterate, so it needs a first compensator that already stabilises every
plant. This module searches a small family of obviously passive shapes, in the
problem's internal units (:class:`synth.certify.design.Scaling`, so the search is unit-free):

* dampers Y = c, and
* lead/lag networks Y = c (s + z) / (s + p) with z, p > 0 (PR iff k, z, p >= 0),

with gains c over a log grid around the plants' own gain level; with springs to ground,
each of these plus a spring K / s (spring-damper K/s + c, spring + lag K/s + c (s+z)/(s+p)),
K sized from the static problem (:func:`static_springs`). It returns the one
with the smallest worst-case closed-loop spectral abscissa (the best decay rate over
the family) or says which plants no candidate stabilised.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence

import control
import numpy as np

from synth.compensator import PassiveCompensator
from synth.certify.design import MIN_DECAY, problem_scaling
from synth.exceptions import NoStabilizingCompensatorError
from synth.certify.family import PlantFamily
from synth.certify.norms import STABILITY_BOUNDARY, spring_absorption
from synth.validation import check_integer, check_nonnegative, check_plants

logger = logging.getLogger(__name__)

#: Gains of the candidates, in units of 1/sigma (sigma: the plants' median gain, so
#: c = 1 is a unit loop gain): six decades either side covers a damper from
#: negligible to rigid.
GAINS = np.logspace(-3.0, 3.0, 25)
#: Zero/pole ratios z/p of the lead/lag shapes (1: plain damper), with sqrt(z p) = omega0.
ZERO_POLE_RATIOS = (1.0, 0.1, 0.3, 3.0, 10.0)


#: Multiples of the static spring (:func:`static_springs`) tried with springs: just past
#: the largest static crossing, and stiffer, where the closed loop's real pole is well
#: inside the left half-plane.
SPRING_FACTORS = (1.1, 1.5, 3.0, 10.0)
#: With springs, every SPRING_GAIN_STRIDE-th of GAINS (a quarter decade apart) is tried with
#: each spring: the springs multiply the candidates, and the loop refines the damping anyway.
SPRING_GAIN_STRIDE = 2
#: Springs are kept this fraction below max_spring, in the candidates here and in the
#: loop's steps, so that rounding of the coefficients (and a step ending on the bound
#: within Clarabel's feasibility tolerance, 1e-7) still passes the exact check K <= max_spring.
SPRING_BOUND_RTOL = 1e-6


def _candidate(gain: float, ratio: float, order: int, omega0: float, sigma: float,
               n_channels: int, spring: float | None = None) -> PassiveCompensator:
    """c (s + z)/(s + p), plus K/s with a ``spring``, written at the asked order.

    Without a spring: c (s + z)/(s + p) * ((s + omega0)/(s + omega0))**(order - 1). With
    one (plant units; 0 allowed): K/s + Y0, Y0 the same shape one order lower (a damper
    c for order 1), padded likewise. The padding factor cancels.
    """
    z, p = omega0 * np.sqrt(ratio), omega0 / np.sqrt(ratio)
    num = (gain / sigma) * np.array([1.0, z])
    den = np.array([1.0, p])
    if spring is not None:
        if order == 1:
            num, den = np.array([gain / sigma]), np.array([1.0])
        num = np.polyadd(np.append(num, 0.0), spring * den)     # s Y0 num + K Y0 den
        den = np.append(den, 0.0)                                # s Y0 den
    for _ in range(order - (len(den) - 1)):
        num = np.convolve(num, [1.0, omega0])
        den = np.convolve(den, [1.0, omega0])
    return PassiveCompensator.symmetric(tuple(num), tuple(den), n_channels)


def static_springs(plants: Sequence[control.StateSpace]) -> np.ndarray:
    """The equal rack springs k at which some plant's closed loop has a pole at s = 0.

    For a plant with P(0) = 0 (a velocity output) and a spring K = k I on every channel,
    the closed loop has the characteristic polynomial det(sI - A) det(I + k Q(s)) with
    Q = C A^-1 (sI - A)^-1 B the displacement output (synth.certify.norms.loop_matrices), so a
    real pole crosses s = 0 where det(I + k Q(0)) = 0: at k = -1/lambda for each real
    negative eigenvalue lambda of the static compliance Q(0) = -C A^-2 B. A plant that is
    statically unstable (divergence) needs a spring past its largest crossing. Plants with
    P(0) != 0 or a singular A are skipped.

    Returns
    -------
    ndarray
        The crossings k > 0 (plant units: input per output integral, e.g. N/m), sorted.
    """
    crossings = []
    for plant in plants:
        A, B, C, D = (np.asarray(X, dtype=float) for X in (plant.A, plant.B, plant.C, plant.D))
        absorption = spring_absorption(A, B, C, D)
        if absorption is None or not absorption[0].all():
            continue
        compliance = -absorption[1] @ np.linalg.solve(A, B)      # -C A^-1 A^-1 B
        lam = np.linalg.eigvals(compliance)
        real = lam[np.abs(lam.imag) <= 1e-12 * np.abs(lam).max()].real if lam.size else lam.real
        crossings.extend((-1.0 / real[real < 0]).tolist())
    return np.sort(np.asarray(crossings, dtype=float))


def _spring_sizes(plants, scaling, max_spring: float | None) -> list[float]:
    """Springs of the initial search (plant units): none, multiples of the largest static
    crossing, and a log grid around the plants' own stiffness level, within max_spring."""
    crossings = static_springs(plants)
    level = scaling.omega0 / scaling.sigma                  # a unit loop gain at omega0
    sizes = [0.0] + [level * g for g in GAINS[::4]]
    if crossings.size:
        sizes += [crossings[-1] * f for f in SPRING_FACTORS]
    if max_spring is not None:
        top = max_spring * (1 - SPRING_BOUND_RTOL)
        sizes = [k for k in sizes if k <= top] + [top]
    return sorted(set(sizes))


def shape_candidates(plants: Sequence[control.StateSpace], *, order: int, springs: bool = False,
                     max_spring: float | None = None
                     ) -> tuple[list[PassiveCompensator], np.ndarray, list[float | None]]:
    """Every shape of the search (module docstring) and its closed-loop spectral abscissae.

    Arguments as in :func:`initial_compensator`, already validated. Also the starts of
    phase 1 (:func:`synth.start.stabilize.stabilize`).

    Returns
    -------
    candidates : list of PassiveCompensator
    abscissae : ndarray, shape (len(candidates), len(plants))
        Closed-loop spectral abscissae (1/s).
    spring_sizes : list
        The springs tried (plant units), [None] without springs.
    """
    m = plants[0].ninputs
    scaling = problem_scaling(plants)
    spring_sizes = _spring_sizes(plants, scaling, max_spring) if springs else [None]
    candidates = [_candidate(gain, ratio, order, scaling.omega0, scaling.sigma, m, spring)
                  for spring in spring_sizes
                  for ratio in (ZERO_POLE_RATIOS if order > 1 or spring is None else (1.0,))
                  for gain in (GAINS if spring is None else GAINS[::SPRING_GAIN_STRIDE])]
    return candidates, PlantFamily(plants).abscissae(candidates), spring_sizes


def initial_compensator(
    plants: Sequence[control.StateSpace],
    *,
    order: int,
    min_decay: float = MIN_DECAY,
    springs: bool = False,
    max_spring: float | None = None,
) -> PassiveCompensator:
    """Find a passive compensator that stabilises every plant.

    Parameters
    ----------
    plants : sequence of control.StateSpace
        m x m continuous-time plants; the loop is u = -K(s) y.
    order : int
        Order of every channel of the returned compensator (the first-order shape is
        padded by a cancelling factor (s + omega0)/(s + omega0)). Its channels are equal,
        a valid start for both symmetric and independent designs. With springs the order
        counts the pole at s = 0 (order 1: K/s + c).
    min_decay : float
        Required decay rate (1/s): every closed-loop pole at Re s < -min_decay.
    springs : bool
        Also try springs to ground K/s + Y0 (:func:`static_springs` sizes them).
    max_spring : float, optional
        Largest spring K per channel (plant units); only with ``springs``.

    Returns
    -------
    PassiveCompensator
        The candidate with the smallest max_i spectral abscissa.

    Raises
    ------
    InvalidInputError
        Bad plants, order, min_decay or max_spring.
    NoStabilizingCompensatorError
        No candidate stabilises every plant; the message names the plants that stayed
        unstable (those no candidate stabilised, or else those unstable at the best one).
    """
    plants, m = check_plants(plants)
    order = check_integer(order, "order", minimum=1)
    min_decay = check_nonnegative(min_decay, "min_decay", unit="1/s")
    if max_spring is not None:
        max_spring = check_nonnegative(max_spring, "max_spring")
    bound = STABILITY_BOUNDARY - min_decay
    candidates, abscissae, spring_sizes = shape_candidates(plants, order=order, springs=springs,
                                                           max_spring=max_spring)
    worst = abscissae.max(axis=1)
    k = int(np.argmin(worst))           # the first of equal ones, as a sequential search
    best, best_worst = candidates[k], float(worst[k])
    if not best_worst < bound:
        never = np.flatnonzero(~(abscissae.min(axis=0) < bound))
        named = never if never.size else np.flatnonzero(~(abscissae[k] < bound))
        shapes = ("spring (up to "
                  f"{max(s for s in spring_sizes):.3g}) plus damper or lead/lag network"
                  if springs else "damper or lead/lag network")
        raise NoStabilizingCompensatorError(
            f"no {shapes} (gains {GAINS[0]:.0e}..{GAINS[-1]:.0e} x "
            f"1/sigma, z/p in {ZERO_POLE_RATIOS}) gives every closed loop a decay rate > "
            f"{min_decay}; plant(s) {named.tolist()} stayed unstable")
    logger.info("initial compensator: worst spectral abscissa %.4g", best_worst)
    return best
