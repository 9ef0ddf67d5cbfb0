"""A stabilising passive compensator to start the convex-concave loop from.

The loop (:func:`synth.convex_concave.synthesize`) keeps closed-loop stability from
iterate to iterate, so it needs a first compensator that already stabilises every
plant. This module searches a small family of obviously passive shapes, in the
problem's internal units (:class:`synth.design.Scaling`, so the search is unit-free):

* dampers Y = c, and
* lead/lag networks Y = c (s + z) / (s + p) with z, p > 0 (PR iff k, z, p >= 0),

with gains c over a log grid around the plants' own gain level. It returns the one
with the smallest worst-case closed-loop spectral abscissa (the best decay rate over
the family) or says which plants no candidate stabilised.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence

import control
import numpy as np

from synth.compensator import PassiveCompensator
from synth.design import MIN_DECAY, problem_scaling
from synth.exceptions import NoStabilizingCompensatorError
from synth.family import PlantFamily
from synth.norms import STABILITY_BOUNDARY
from synth.validation import check_integer, check_nonnegative, check_plants

logger = logging.getLogger(__name__)

#: Gains of the candidates, in units of 1/sigma (sigma: the plants' median gain, so
#: c = 1 is a unit loop gain): six decades either side covers a damper from
#: negligible to rigid.
GAINS = np.logspace(-3.0, 3.0, 25)
#: Zero/pole ratios z/p of the lead/lag shapes (1: plain damper), with sqrt(z p) = omega0.
ZERO_POLE_RATIOS = (1.0, 0.1, 0.3, 3.0, 10.0)


def _candidate(gain: float, ratio: float, order: int, omega0: float, sigma: float,
               n_channels: int) -> PassiveCompensator:
    """c (s + z)/(s + p) * ((s + omega0)/(s + omega0))**(order - 1), descending powers.

    The padding factor cancels: Y is the first-order network, written at the asked order.
    """
    z, p = omega0 * np.sqrt(ratio), omega0 / np.sqrt(ratio)
    num = (gain / sigma) * np.array([1.0, z])
    den = np.array([1.0, p])
    for _ in range(order - 1):
        num = np.convolve(num, [1.0, omega0])
        den = np.convolve(den, [1.0, omega0])
    return PassiveCompensator.symmetric(tuple(num), tuple(den), n_channels)


def initial_compensator(
    plants: Sequence[control.StateSpace],
    *,
    order: int,
    min_decay: float = MIN_DECAY,
) -> PassiveCompensator:
    """Find a passive compensator that stabilises every plant.

    Parameters
    ----------
    plants : sequence of control.StateSpace
        m x m continuous-time plants; the loop is u = -K(s) y.
    order : int
        Order of every channel of the returned compensator (the first-order shape is
        padded by a cancelling factor (s + omega0)/(s + omega0)). Its channels are equal,
        a valid start for both symmetric and independent designs.
    min_decay : float
        Required decay rate (1/s): every closed-loop pole at Re s < -min_decay.

    Returns
    -------
    PassiveCompensator
        The candidate with the smallest max_i spectral abscissa.

    Raises
    ------
    InvalidInputError
        Bad plants, order or min_decay.
    NoStabilizingCompensatorError
        No candidate stabilises every plant; the message names the plants that stayed
        unstable (those no candidate stabilised, or else those unstable at the best one).
    """
    plants, m = check_plants(plants)
    order = check_integer(order, "order", minimum=1)
    min_decay = check_nonnegative(min_decay, "min_decay", unit="1/s")
    bound = STABILITY_BOUNDARY - min_decay
    scaling = problem_scaling(plants)
    candidates = [_candidate(gain, ratio, order, scaling.omega0, scaling.sigma, m)
                  for ratio in ZERO_POLE_RATIOS for gain in GAINS]
    abscissae = PlantFamily(plants).abscissae(candidates)     # (candidates, plants)
    worst = abscissae.max(axis=1)
    k = int(np.argmin(worst))           # the first of equal ones, as a sequential search
    best, best_worst = candidates[k], float(worst[k])
    if not best_worst < bound:
        never = np.flatnonzero(~(abscissae.min(axis=0) < bound))
        named = never if never.size else np.flatnonzero(~(abscissae[k] < bound))
        raise NoStabilizingCompensatorError(
            f"no damper or lead/lag network (gains {GAINS[0]:.0e}..{GAINS[-1]:.0e} x "
            f"1/sigma, z/p in {ZERO_POLE_RATIOS}) gives every closed loop a decay rate > "
            f"{min_decay}; plant(s) {named.tolist()} stayed unstable")
    logger.info("initial compensator: worst spectral abscissa %.4g", best_worst)
    return best
