"""The self-check of a realised network: its error against Y and the error it may have.

Every construction of `synth.networks.realize` is exact in exact arithmetic. In double precision its
element values carry rounding amplified by the conditioning of the construction at this Y,
which varies by orders of magnitude (over the random biquartics of the tests, from ~1e-16 to
~4e-8 relative): no fixed tolerance tells that rounding from a wrong network on every
machine. So `self_check` derives the accepted error of each candidate from Y and the
candidate itself:

    tolerance = min(CHECK_CAP, max(floor, SPREAD_FACTOR * spread))

- ``floor`` (`rounding_floor`): a first-order bound on the error of the exact network's
  admittance when its values are rounded to double and both it and Y are evaluated in double.
  An error below it is as small as double precision allows, and no estimate is needed.
- ``spread`` (taken only when the error is above the floor): the construction is run again on
  RERUNS copies of Y's coefficients, each moved by 1 to PERTURB_ULPS units in the last place,
  and each rerun's error is taken against its own Y on the same grid; ``spread`` is the
  largest distance (sup over the grid) between two reruns' error curves.
- ``CHECK_CAP``: beyond it Y is too badly conditioned for a double-precision network,
  whatever the spread says.

Notes
-----
Floor. With relative errors u (unit roundoff) in every element value, the admittance N of a
series-parallel network moves by at most u S(s) to first order, where S = sum over elements
of |dN/d log v| is computed exactly by the chain rule (parallel: dN/dY_i = 1; series:
N = 1/sum 1/Y_i, dN/dY_i = (N/Y_i)^2). Each series or parallel node evaluated in complex
arithmetic adds at most ~4u relative to its result (Higham 2002, Lemma 3.5 for a complex
product or quotient, plus the sums), and the sensitivity of N to a node is at most the sum of
its elements' sensitivities, so a path of depth <= size adds at most 4 u size S / |N|. Horner
evaluation of a polynomial p of degree n at complex s errs by at most ~4 n u sum|p_k||s|^k
(Higham 2002, Sec. 5.1, with the complex products). Hence

    floor = 4 u max over the grid of [(n + 1) (k_num + k_den) + (size + 1) S / |N|],

k_p = sum|p_k||s|^k / |p(s)|, n = deg den. A network on a general graph (a bridge) is
evaluated by a linear solve for which this bound does not hold; its floor is 0 and its check
always takes the reruns.

Spread. Rounding errors behave as random across data perturbed at the level of the unit
roundoff (Monte Carlo arithmetic, Parker, Pierce & Eggert 2000; the perturbed-data
experiments of Chaitin-Chatelin & Fraysse 1996), scattered about zero, whereas a wrong
network is off by the same amount whatever the rounding. The distances between the reruns'
error curves measure the scatter and cancel anything the reruns share, so the rule asks the
network's own error (its distance from zero) to be comparable with that scatter. It refuses
both a construction that is wrong on every copy (the reruns agree with each other, not with
zero) and a network that is wrong alone (honest reruns scatter by rounding only). If the sup
errors X_0 (the network) and X_1..X_k (the reruns) are independent zero-mean normal
variables, a correct network is refused with probability
P(|X_0| > K range(X_1..X_k)) ~ k E|X|^(k-1) int phi^k / K^(k-1), for k = 4 0.20 / K^3
(the real case; a circular complex error is less likely to be refused): 8e-6 at
K = SPREAD_FACTOR = 30. Over the 1300 random admittances of the tests (2575 candidates) the
floor accepted 2122 without reruns, and the largest ratio |X_0| / range of the others was 3.5
(bridges, 435 checks; the model expects about two above 3.5) and 1.6 (Bott-Duffin, 17
checks), a margin of 8 below K. A wrong construction is accepted only if its error is
below 30 times the scatter of its own rounding, and never beyond CHECK_CAP. A rerun that
builds no network (the form ceases to exist, or the construction reports lost precision)
gives no sample; with fewer than two the spread is 0 and the tolerance the floor.

References
----------
F. Chaitin-Chatelin and V. Fraysse, "Lectures on Finite Precision Computations", SIAM, 1996.
N. J. Higham, "Accuracy and Stability of Numerical Algorithms", 2nd ed., SIAM, 2002.
D. S. Parker, B. Pierce and P. R. Eggert, "Monte Carlo arithmetic: how to gamble with
floating point and win", Computing in Science & Engineering 2(4), 58-68, 2000.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from synth.exceptions import NotRealizableError
from synth.networks.elements import Element, Network
from synth.networks.rational import evaluate

__all__ = ["CHECK_CAP", "CHECK_POINTS", "CHECK_WIDEN", "RERUNS", "SPREAD_FACTOR", "SelfCheck",
           "check_grid", "check_realization", "relative_errors", "rounding_floor", "self_check"]

logger = logging.getLogger(__name__)

#: Number of self-check frequencies, log-spaced over the span of Y's pole and zero
#: magnitudes widened by CHECK_WIDEN on each side.
CHECK_POINTS = 200
CHECK_WIDEN = 100.0

#: Largest relative error a network may have, however badly conditioned Y: the finest
#: relative accuracy the designs are computed to (gamma_rtol and synth.certify.design.NORM_RTOL,
#: 1e-6), so a network within it is the designed compensator to the design's own digits.
CHECK_CAP = 1e-6

#: Reruns on perturbed coefficients, and how far each coefficient is moved: a random whole
#: number of units in the last place, 1 to PERTURB_ULPS, either sign (always a different
#: double, and still at the level of rounding).
RERUNS = 4
PERTURB_ULPS = 4

#: The factor on the spread (module Notes: a correct network is refused with probability
#: ~8e-6 at RERUNS = 4).
SPREAD_FACTOR = 30.0

#: Seed of the perturbations: fixed, so that a realisation is reproducible.
_SEED = 19940101

#: Unit roundoff of IEEE-754 double precision.
_U = np.finfo(float).eps / 2


@dataclass(frozen=True)
class SelfCheck:
    """The record of one candidate's self-check (relative errors, sup over `check_grid`).

    Attributes
    ----------
    error : float
        The network's error against Y.
    tolerance : float
        min(CHECK_CAP, max(floor, SPREAD_FACTOR * spread)).
    floor : float
        `rounding_floor` (0 for a graph).
    spread : float
        The reruns' spread; 0 where it was not needed (error <= floor) or fewer than two
        reruns built a network.
    """

    error: float
    tolerance: float
    floor: float
    spread: float

    @property
    def passed(self) -> bool:
        return self.error <= self.tolerance


def check_grid(num, den) -> np.ndarray:
    """The self-check frequencies [rad/s] of Y = num/den (CHECK_POINTS, log-spaced)."""
    roots = np.abs(np.concatenate([np.roots(num), np.roots(den)]))
    roots = roots[roots > 0]
    low, high = (roots.min(), roots.max()) if roots.size else (1.0, 1.0)
    return np.logspace(np.log10(low / CHECK_WIDEN), np.log10(high * CHECK_WIDEN), CHECK_POINTS)


def relative_errors(network, num, den, s) -> np.ndarray:
    """(N(s) - Y(s)) / Y(s) at complex frequencies ``s`` (nan where it is undefined)."""
    target = evaluate(num, den, s)
    with np.errstate(divide="ignore", invalid="ignore"):
        return (network.admittance(s) - target) / target


def _sup(errors) -> float:
    magnitude = np.abs(errors)
    return float(np.max(np.where(np.isnan(magnitude), np.inf, magnitude)))


def check_realization(network, num, den, omega=None) -> float:
    """Largest relative error of ``network``'s admittance against num/den on ``omega``
    [rad/s] (default `check_grid`)."""
    omega = check_grid(num, den) if omega is None else np.asarray(omega, dtype=float)
    return _sup(relative_errors(network, num, den, 1j * omega))


def _sensitivity(node, s):
    """(N(s), sum over elements of |dN/d log value|) of a series-parallel node, or None."""
    if isinstance(node, Element):
        y = node.admittance(s)
        return y, np.abs(y)
    if not isinstance(node, Network):
        return None  # a graph: no first-order bound here (module Notes)
    parts = [_sensitivity(part, s) for part in node.parts]
    if any(part is None for part in parts):
        return None
    if node.connection == "parallel":
        return sum(y for y, _ in parts), sum(sens for _, sens in parts)
    with np.errstate(divide="ignore", invalid="ignore"):
        y = 1.0 / sum(1.0 / y_i for y_i, _ in parts)
        return y, sum(np.abs(y / y_i) ** 2 * sens for y_i, sens in parts)


def _polynomial_condition(p, s) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.polyval(np.abs(p), np.abs(s)) / np.abs(np.polyval(p, s))


def rounding_floor(network, num, den, omega=None) -> float:
    """First-order bound on the error of the exact ``network`` evaluated in double (module
    Notes), sup over ``omega`` [rad/s] (default `check_grid`); 0 for a network with a graph
    in it."""
    s = 1j * (check_grid(num, den) if omega is None else np.asarray(omega, dtype=float))
    found = _sensitivity(network, s)
    if found is None:
        return 0.0
    y, sensitivity = found
    n = max(len(num), len(den)) - 1
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = 4.0 * _U * ((n + 1) * (_polynomial_condition(num, s) + _polynomial_condition(den, s))
                            + (network.size + 1) * sensitivity / np.abs(y))
    floor = _sup(bound)
    return floor if np.isfinite(floor) else 0.0  # a pole or zero on the grid: no bound there


def _perturbed(coefficients: np.ndarray, rng) -> np.ndarray:
    ulps = rng.integers(1, PERTURB_ULPS + 1, coefficients.size) * rng.choice((-1, 1),
                                                                             coefficients.size)
    return coefficients * (1.0 + ulps * np.finfo(float).eps)


def self_check(network, num, den, rebuild) -> SelfCheck:
    """Check ``network`` against Y = num/den with the tolerance its construction earns.

    Parameters
    ----------
    network : Element, Network or Graph
        The candidate, in the units of Y.
    num, den : ndarray
        Y in descending powers of s [rad/s].
    rebuild : callable
        ``rebuild(num, den)``: the same construction run on other coefficients, returning a
        network in their units, or None if the construction builds none there (it may also
        raise NotRealizableError).

    Returns
    -------
    SelfCheck
        ``passed`` says whether the candidate may be returned (module docstring and Notes).
    """
    s = 1j * check_grid(num, den)
    error = _sup(relative_errors(network, num, den, s))
    floor = rounding_floor(network, num, den)
    if error <= floor:
        return SelfCheck(error, min(CHECK_CAP, floor), floor, 0.0)
    rng = np.random.default_rng(_SEED)
    curves = []
    for _ in range(RERUNS):
        num_i, den_i = _perturbed(num, rng), _perturbed(den, rng)
        try:
            other = rebuild(num_i, den_i)
        except NotRealizableError as lost:
            logger.debug("a rerun of the construction lost precision: %s", lost)
            continue
        if other is not None:
            curve = relative_errors(other, num_i, den_i, s)
            if np.all(np.isfinite(curve)):  # else no sample: it must not widen the tolerance
                curves.append(curve)
    spread = max((_sup(a - b) for k, a in enumerate(curves) for b in curves[k + 1:]), default=0.0)
    tolerance = min(CHECK_CAP, max(floor, SPREAD_FACTOR * spread))
    logger.debug("self-check: error %.3g, floor %.3g, spread %.3g over %d reruns, tolerance %.3g",
                 error, floor, spread, len(curves), tolerance)
    return SelfCheck(error, tolerance, floor, spread)
