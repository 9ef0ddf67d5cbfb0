"""Phase 1 of the synthesis: a positive-real compensator that stabilises a family of plants.

The convex-concave loop (:func:`synth.loop.convex_concave.synthesize`) keeps closed-loop stability
from iterate to iterate, so it needs a stabilising start. :func:`stabilize` finds one where
the fixed shapes of :mod:`synth.start.initial` do not: it maximises the worst closed-loop decay
rate, -max_i alpha(A_cl,i(theta)) (alpha the spectral abscissa), over compensators of a fixed
order that are positive real for every theta
(:class:`~synth.start.port_hamiltonian.PortHamiltonian`), so that the search needs no
constraint.

Method, as HIFOO's stabilisation phase (Burke, Henrion, Lewis & Overton 2006):

* the objective max_i alpha_i is nonsmooth where eigenvalues or plants tie; it is minimised
  by BFGS with a weak Wolfe line search and then gradient sampling
  (:func:`synth.start.nonsmooth.minimize_nonsmooth`), from several starts: compensators given by
  the caller (warm starts), the best of the shapes of :func:`synth.start.initial.shape_candidates`,
  and random parameters (``np.random.default_rng(seed)``);
* the gradient of the active eigenvalue lambda of the active plant is exact:
  d lambda = u^H dA v / (u^H v) with its left and right eigenvectors u, v (Kato, Perturbation
  Theory for Linear Operators, 1966, II.2; as in Burke, Lewis & Overton 2005), and dA/dtheta by
  complex steps, dA/dtheta_k = Im A(theta + j h e_k) / h (Squire & Trapp, SIAM Rev. 40 (1998)
  110-112), exact to rounding because the closed-loop matrix is analytic in theta;
* if no start stabilises every plant, continuation over the plant set: from the best answer,
  the plants it stabilises are kept, and the others are added one at a time (least unstable
  first), each stage warm-started from the last and stopped once the stage's plants are
  stable; a plant that cannot be added is left out and named.

A family that :func:`static_obstructions` proves unstabilisable by the class (a static
divergence without springs) is not optimised: the answer is then the best of the warm and
random starts as they are (the shapes only if there are no others).

The answer is the best compensator found, ranked by the number of plants it leaves unstable
and then by the worst abscissa; it is certified positive real
(:func:`synth.certify_compensator`) and its closed loops are recomputed from its
transfer function by :class:`synth.certify.family.PlantFamily` (the loop's own evaluation), whether
or not it stabilises every plant. Everything is in the internal units of
:class:`synth.certify.design.Scaling`.

References
----------
J. V. Burke, A. S. Lewis, M. L. Overton, "Stabilization via nonsmooth, nonconvex
optimization", IEEE Trans. Automat. Control 51 (2006) 1760-1769 (fixed-order stabilisation by
minimising the spectral abscissa). J. V. Burke, A. S. Lewis, M. L. Overton, SIAM J. Optim. 15
(2005) 751-779 (gradient sampling). A. S. Lewis, M. L. Overton, Math. Program. 141 (2013)
135-163 (BFGS on nonsmooth functions). J. V. Burke, D. Henrion, A. S. Lewis, M. L. Overton,
"HIFOO - a MATLAB package for fixed-order controller design and H-infinity optimization",
IFAC Symposium on Robust Control Design, Toulouse (2006).
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg

from synth.compensator import PassiveCompensator, balance_realization
from synth.certify.design import MIN_DECAY, Scaling, problem_scaling
from synth.exceptions import InvalidInputError, NotPositiveRealError
from synth.certify.family import PlantFamily
from synth.start.initial import SPRING_BOUND_RTOL, shape_candidates
from synth.start.nonsmooth import SAMPLING_RADII, minimize_nonsmooth
from synth.certify.norms import STABILITY_BOUNDARY, spring_absorption
from synth.start.port_hamiltonian import PortHamiltonian
from synth.certify.positive_real import Certificate, certify_compensator
from synth.serialization import finite_or_none, number_or
from synth.validation import check_bool, check_integer, check_nonnegative, check_plants

__all__ = ["StabilizationResult", "stabilize", "static_obstructions"]

logger = logging.getLogger(__name__)

#: BFGS iterations per start: the families of the tests and the bridge converge in 50-200.
MAX_ITER = 300
#: Starts from the shapes of synth.start.initial (the best ones by worst abscissa).
SHAPE_STARTS = 3
#: Starts from random parameters (standard normal in internal units, where the plants' gain
#: and frequency are 1).
RANDOM_STARTS = 3
#: Perturbation of every non-random start (internal units): a start padded with decoupled
#: states (synth.start.port_hamiltonian.PAD_DISSIPATION) sits on a saddle where their couplings
#: have zero gradient; 1e-3 moves it off without changing its abscissae visibly.
START_JITTER = 1e-3
#: Parameters beyond this (internal units) count as outside the domain (f = inf): gains and
#: rates up to 1e6 times the plants' own, far beyond any sensible network; it keeps BFGS from
#: running off along directions in which the abscissa flattens out.
THETA_BOUND = 1e3
#: Complex step of the derivatives: the error is O(h^2 |A'''|), nil at 1e-20, and no
#: difference is taken, so there is no cancellation.
COMPLEX_STEP = 1e-20
#: BFGS iterations of one continuation stage (warm-started, stopped once stable).
STAGE_ITER = 100
#: The one entry of StabilizationResult.reasons when :func:`stabilize` did not optimise
#: because :func:`static_obstructions` named a plant (no compensator of the class can
#: stabilise it, so every start's answer would fail it).
OBSTRUCTED_REASON = "static obstruction: not optimised"


@dataclass(frozen=True)
class StabilizationResult:
    """The best positive-real compensator phase 1 found, stabilising or not.

    Attributes
    ----------
    compensator : PassiveCompensator
        K = diag(Y_1..Y_m), loop u = -K(s) y; certified positive real.
    margin : float
        -max_i alpha_i (1/s): the worst closed-loop decay rate; it stabilises every plant
        with the asked decay iff ``margin > min_decay``.
    abscissae : tuple of float
        Closed-loop spectral abscissa of every plant (1/s).
    failing : tuple of int
        Plants whose abscissa is not below STABILITY_BOUNDARY - min_decay.
    obstructed : tuple of int
        Plants that no compensator of the class can stabilise, by
        :func:`static_obstructions` (without springs only; a subset of ``failing``).
    min_decay : float
        The decay rate asked (1/s).
    certificates : tuple of Certificate
        One passed positive-real certificate per channel.
    source : str
        The start the answer came from: "warm[k]", "shape[k]", "random[k]", or
        "continuation" (the plants then added in ``continuation_order``).
    start_margins : tuple of float
        The margin (1/s) each start reached, in the order warm, shape, random (each start's
        own margin when nothing was optimised: ``reasons`` is (OBSTRUCTED_REASON,)).
    continuation_order : tuple of int
        Plants in the order the continuation added them (empty if it did not run).
    iterations, evaluations : int
        Optimiser iterations and objective evaluations over all starts and stages (0 when
        nothing was optimised).
    reasons : tuple of str
        How each run of the optimiser stopped; (OBSTRUCTED_REASON,) when a static
        obstruction made :func:`stabilize` return its best start without optimising.
    time : float
        Wall time (s).
    """

    compensator: PassiveCompensator
    margin: float
    abscissae: tuple[float, ...]
    failing: tuple[int, ...]
    obstructed: tuple[int, ...]
    min_decay: float
    certificates: tuple[Certificate, ...]
    source: str
    start_margins: tuple[float, ...]
    continuation_order: tuple[int, ...]
    iterations: int
    evaluations: int
    reasons: tuple[str, ...]
    time: float

    @property
    def stabilizes(self) -> bool:
        """Every plant stable with decay rate above ``min_decay``."""
        return not self.failing

    @property
    def optimised(self) -> bool:
        """False when a static obstruction made :func:`stabilize` return its best start
        without optimising (``reasons`` is (OBSTRUCTED_REASON,))."""
        return OBSTRUCTED_REASON not in self.reasons

    @property
    def margin_name(self) -> str:
        """What ``margin`` is, for a report: "best margin" (optimised) or "best start's
        margin" (not optimised)."""
        return "best margin" if self.optimised else "best start's margin"

    def to_json_dict(self) -> dict:
        """Strict-JSON form; a non-finite margin or abscissa (a loop without states) is null
        (synth.serialization)."""
        return {
            "compensator": self.compensator.to_json_dict(),
            "margin": finite_or_none(self.margin),
            "abscissae": [finite_or_none(a) for a in self.abscissae],
            "failing": list(self.failing), "obstructed": list(self.obstructed),
            "min_decay": self.min_decay,
            "certificates": [c.to_json_dict() for c in self.certificates],
            "source": self.source,
            "start_margins": [finite_or_none(m) for m in self.start_margins],
            "continuation_order": list(self.continuation_order),
            "iterations": self.iterations, "evaluations": self.evaluations,
            "reasons": list(self.reasons), "time": self.time,
        }

    @classmethod
    def from_json_dict(cls, d: dict) -> StabilizationResult:
        """Inverse of :meth:`to_json_dict` (no re-verification: the data are the record);
        a null margin or abscissa reads as inf (margin) or -inf (abscissa, no states)."""
        return cls(
            compensator=PassiveCompensator.from_json_dict(d["compensator"]),
            margin=number_or(d["margin"], math.inf),
            abscissae=tuple(number_or(a, -math.inf) for a in d["abscissae"]),
            failing=tuple(int(i) for i in d["failing"]),
            obstructed=tuple(int(i) for i in d["obstructed"]),
            min_decay=float(d["min_decay"]),
            certificates=tuple(Certificate.from_json_dict(c) for c in d["certificates"]),
            source=str(d["source"]),
            start_margins=tuple(number_or(m, math.inf) for m in d["start_margins"]),
            continuation_order=tuple(int(i) for i in d["continuation_order"]),
            iterations=int(d["iterations"]), evaluations=int(d["evaluations"]),
            reasons=tuple(str(r) for r in d["reasons"]), time=float(d["time"]))

    def summary(self) -> str:
        """One line: how far it got (for a report or an error message)."""
        if self.stabilizes:
            return (f"phase 1 stabilised every plant (margin {self.margin:.4g} 1/s, from "
                    f"{self.source})")
        proof = (f"none without springs can stabilise plant(s) {list(self.obstructed)}: "
                 "P(0) = 0 and det(-A) < 0 (static_obstructions)")
        if not self.optimised:      # the margin is an unoptimised start's: it says nothing
            return f"phase 1 did not search, as {proof}"
        text = (f"phase 1 found no compensator stabilising plant(s) {list(self.failing)} "
                f"(best margin {self.margin:.4g} 1/s, from {self.source})")
        return text + (f"; {proof}" if self.obstructed else "")


class _Loops:
    """The plants in internal units, stacked by shape, and the closed loops of a parameter
    vector with them (numpy only: one realisation of the compensator per evaluation, one
    batched eigenvalue call per stack)."""

    def __init__(self, plants: Sequence[control.StateSpace], scaling: Scaling,
                 param: PortHamiltonian):
        self.param = param
        stacks: dict = {}
        self.where = []                    # plant -> (stack key, position in the stack)
        for i, p in enumerate(plants):
            A = np.asarray(p.A, dtype=float) / scaling.omega0
            B = np.asarray(p.B, dtype=float) / scaling.omega0
            C = np.asarray(p.C, dtype=float) / scaling.sigma
            D = np.asarray(p.D, dtype=float) / scaling.sigma
            A, B, C = balance_realization(A, B, C)
            m = D.shape[0]
            absorbed, F = np.zeros(m, dtype=bool), np.zeros((m, A.shape[0]))
            if param.springs:
                absorption = spring_absorption(A, B, C, D)
                if absorption is not None:
                    absorbed, F = absorption[0], absorption[1]
            key = (A.shape[0], tuple(absorbed.tolist()))
            stack = stacks.setdefault(key, [])
            self.where.append((key, len(stack)))
            stack.append((A, B, C, D, F))
        self.stacks = {key: tuple(np.stack(parts) for parts in zip(*members))
                       for key, members in stacks.items()}

    def __len__(self) -> int:
        return len(self.where)

    def _closed(self, key, plant, realization) -> np.ndarray:
        """Closed-loop A of the plant(s) ``plant`` = (A, B, C, D, F) (leading axes allowed)
        of stack ``key``, with the compensator ``realization`` (leading axes allowed).

        States [x_P; x_K; integrators]. On absorbed springs u = -Ks F x - Ck x_K - Dk y with
        F = C A^-1, the displacement whose rate is y (as :func:`synth.certify.norms.loop_matrices`),
        and y = E ((C - D Ks F) x - D Ck x_K), E = (I + D Dk)^-1. A spring on a channel whose
        DC gain is not zero is an integrator of y_j instead.
        """
        A, B, C, D, F = plant
        absorbed = np.array(key[1], dtype=bool)
        Ak, Bk, Ck, Dk, k = realization
        m = Dk.shape[-1]
        integrate = np.flatnonzero(~absorbed) if self.param.springs else np.zeros(0, int)
        if integrate.size:
            batch, N, q = Ak.shape[:-2], Ak.shape[-1], integrate.size
            Ak = np.concatenate([np.concatenate([Ak, np.zeros(batch + (N, q))], -1),
                                 np.zeros(batch + (q, N + q))], -2)
            Bk = np.concatenate([Bk, np.broadcast_to(np.eye(m)[integrate], batch + (q, m))], -2)
            Ck = np.concatenate([Ck, np.eye(m)[:, integrate] * k[..., None, integrate]], -1)
        KsF = (k * absorbed)[..., :, None] * F          # zero without springs (k = 0)
        if np.any(D):
            E = np.linalg.inv(np.eye(m) + D @ Dk)
            Cy_p, Cy_k = E @ (C - D @ KsF), -E @ D @ Ck
        else:
            Cy_p = C + 0.0 * KsF
            Cy_k = np.zeros(np.broadcast_shapes(D.shape[:-2], Ck.shape[:-2]) + Ck.shape[-2:],
                            dtype=Ck.dtype)
        Cu_p = -KsF - Dk @ Cy_p
        Cu_k = -Ck - Dk @ Cy_k
        batch = np.broadcast_shapes(Cu_p.shape[:-2], Cu_k.shape[:-2], Ak.shape[:-2])
        n, N = A.shape[-1], Ak.shape[-1]
        out = np.empty(batch + (n + N, n + N), dtype=np.result_type(Cu_p, Cu_k, Ak))
        out[..., :n, :n] = A + B @ Cu_p
        out[..., :n, n:] = B @ Cu_k
        out[..., n:, :n] = Bk @ Cy_p
        out[..., n:, n:] = Ak + Bk @ Cy_k
        return out

    def _stacked(self, theta: np.ndarray, subset):
        """Spectral abscissa (internal units) of every plant of ``subset`` (in its order) and
        the closed-loop matrices of each stack ({key: (plants, M)}); inf for a loop that is
        not finite, -inf for one without states."""
        realization = self.param.realization(theta)
        out = np.full(len(self), np.nan)
        wanted = set(subset)
        loops = {}
        for key, plant in self.stacks.items():
            index = [i for i, (k, _) in enumerate(self.where) if k == key and i in wanted]
            if not index:
                continue
            M = self._closed(key, tuple(X[[self.where[i][1] for i in index]] for X in plant),
                             realization)
            loops[key] = (index, M)
            if M.shape[-1] == 0:
                out[index] = -np.inf
            elif np.all(np.isfinite(M)):
                out[index] = np.linalg.eigvals(M).real.max(axis=-1)
            else:
                out[index] = np.inf
        return out[list(subset)], loops

    def abscissae(self, theta: np.ndarray, subset) -> np.ndarray:
        """Spectral abscissa (internal units) of every plant of ``subset``, in its order."""
        return self._stacked(theta, subset)[0]

    def objective(self, theta: np.ndarray, subset) -> tuple[float, np.ndarray]:
        """max over ``subset`` of the spectral abscissa, and its gradient in theta.

        The gradient is that of the rightmost eigenvalue lambda of the active plant:
        d lambda = u^H dA v with u^H the row of V^-1 that goes with v (so u^H v = 1), and
        dA / dtheta_k by a complex step (module docstring).
        """
        nan = np.full(theta.size, np.nan)
        if not np.all(np.abs(theta) <= THETA_BOUND):
            return np.inf, nan
        try:
            alphas, loops = self._stacked(theta, subset)
        except np.linalg.LinAlgError:       # I + D Dk singular: an ill-posed loop
            return np.inf, nan
        k = int(np.argmax(alphas))
        f = float(alphas[k])
        if not np.isfinite(f):
            return np.inf, nan
        i = subset[k]
        key, pos = self.where[i]
        index, M = loops[key]
        w, V = np.linalg.eig(M[index.index(i)])
        j = int(np.argmax(w.real))
        v = V[:, j]
        try:
            u = np.linalg.solve(V.T, np.eye(w.size)[j])         # row j of V^-1
        except np.linalg.LinAlgError:       # no eigenvector basis: the left vector itself
            w, vl, vr = scipy.linalg.eig(M[index.index(i)], left=True, right=True)
            j = int(np.argmax(w.real))
            v, u = vr[:, j], vl[:, j].conj() / (vl[:, j].conj() @ vr[:, j])
        plant = tuple(X[pos] for X in self.stacks[key])
        steps = theta[None, :] + 1j * COMPLEX_STEP * np.eye(theta.size)
        dM = self._closed(key, plant, self.param.realization(steps)).imag / COMPLEX_STEP
        return f, np.real(np.einsum("i,kij,j->k", u, dM, v))


def static_obstructions(plants: Sequence[control.StateSpace], *, springs: bool) -> tuple[int, ...]:
    """Plants that no compensator without a pole at s = 0 can stabilise: P(0) = 0 and
    det(-A) < 0.

    Why: the closed loop's characteristic polynomial at s = 0 is
    det(-A_cl) = det(-A) det(-A_K) det(I + P(0) K(0)) = det(-A) det(-A_K) when P(0) = 0; a
    positive-real K without a pole at 0 has det(-A_K) > 0 (its poles are in the closed left
    half-plane and not at 0), and a Hurwitz A_cl has det(-A_cl) > 0. So det(-A) < 0 (an odd
    number of real poles in the right half-plane: a static divergence) rules every such K
    out. With ``springs`` (a pole at 0) the argument does not apply and none is named.
    Plants with a singular A or P(0) != 0 (synth.certify.norms.spring_absorption) are not named.
    """
    if springs:
        return ()
    named = []
    for i, p in enumerate(plants):
        A, B, C, D = (np.asarray(X, dtype=float) for X in (p.A, p.B, p.C, p.D))
        absorption = spring_absorption(A, B, C, D)
        if absorption is not None and absorption[0].all() and np.linalg.slogdet(-A)[0] < 0:
            named.append(i)
    return tuple(named)


def _rank(abscissae: np.ndarray, bound: float) -> tuple[int, float]:
    """Sort key of an answer: the plants it leaves unstable, then its worst abscissa."""
    return int(np.sum(~(abscissae < bound))), float(np.max(abscissae))


def stabilize(
    plants: Sequence[control.StateSpace],
    *,
    order: int,
    symmetric: bool = True,
    springs: bool = False,
    max_spring: float | None = None,
    min_decay: float = MIN_DECAY,
    initial: Sequence[PassiveCompensator] = (),
    seed: int = 0,
    shape_starts: int = SHAPE_STARTS,
    random_starts: int = RANDOM_STARTS,
    max_iter: int = MAX_ITER,
    continuation: bool = True,
    stop_margin: float | None = None,
) -> StabilizationResult:
    """Maximise the worst closed-loop decay rate over positive-real compensators of an order.

    Parameters
    ----------
    plants : sequence of control.StateSpace
        m x m continuous-time plants; the loop is u = -K(s) y.
    order : int
        Order of every channel (with ``springs``, counting the spring's pole at s = 0).
    symmetric : bool
        All channels equal (one parameter group) if True, independent otherwise.
    springs : bool
        Every channel Y = K/s + Y0 (K >= 0, Y0 of order ``order`` - 1).
    max_spring : float, optional
        Every K below this (plant units, e.g. N/m); only with ``springs``.
    min_decay : float
        Decay rate (1/s) a stabilising answer must exceed: every pole at Re s < -min_decay.
    initial : sequence of PassiveCompensator
        Warm starts (positive real; of this order or lower), tried first.
    seed : int
        Seed of ``np.random.default_rng``: the random starts, the start perturbations and the
        gradient samples. The result is a function of the arguments and the seed.
    shape_starts, random_starts : int
        Starts from the best shapes of :func:`synth.start.initial.shape_candidates` and random ones.
    max_iter : int
        BFGS iteration cap per start.
    continuation : bool
        Run the continuation over the plant set when no start stabilises every plant.
    stop_margin : float, optional
        Stop a start as soon as its margin reaches this (1/s); default: maximise fully.

    Returns
    -------
    StabilizationResult
        The best compensator found (certified positive real), stabilising or not. When
        :func:`static_obstructions` names a plant (without springs: P(0) = 0 and
        det(-A) < 0), no compensator of the class stabilises the family, so nothing is
        optimised: the answer is the best start as it is (``optimised`` False; of the warm
        and random starts, the shapes only if there are none), with those plants in
        ``obstructed``.

    Raises
    ------
    InvalidInputError
        Bad plants, order, flags, bounds, counts or starts (named).
    NotPositiveRealError
        A warm start is not positive real.

    Notes
    -----
    See the module docstring for the method and its references. Every candidate is positive
    real by construction; the answer is certified independently all the same.
    """
    start_time = time.perf_counter()
    plants, _ = check_plants(plants)
    order = check_integer(order, "order", minimum=1)
    for name, flag in (("symmetric", symmetric), ("springs", springs),
                       ("continuation", continuation)):
        check_bool(flag, name)
    min_decay = check_nonnegative(min_decay, "min_decay", unit="1/s")
    if max_spring is not None:
        if not springs:
            raise InvalidInputError("max_spring: only meaningful with springs=True, found "
                                    f"max_spring={max_spring!r} and springs=False")
        max_spring = check_nonnegative(max_spring, "max_spring")
    seed = check_integer(seed, "seed", minimum=0)
    shape_starts = check_integer(shape_starts, "shape_starts", minimum=0)
    random_starts = check_integer(random_starts, "random_starts", minimum=0)
    max_iter = check_integer(max_iter, "max_iter", minimum=1)
    if stop_margin is not None:
        stop_margin = float(check_nonnegative(stop_margin, "stop_margin", unit="1/s"))
    if isinstance(initial, PassiveCompensator) or not isinstance(initial, Sequence):
        raise InvalidInputError(f"initial: expected a sequence of PassiveCompensator, found "
                                f"{type(initial).__name__}")
    for k, comp in enumerate(initial):
        if not isinstance(comp, PassiveCompensator):
            raise InvalidInputError(f"initial[{k}]: expected a PassiveCompensator, found "
                                    f"{type(comp).__name__}")
        if max_spring is not None and not np.all(np.asarray(comp.springs) <= max_spring):
            raise InvalidInputError(f"initial[{k}]: expected springs <= max_spring = "
                                    f"{max_spring}, found {list(comp.springs)}")
    scaling = problem_scaling(plants)
    obstructed = bool(static_obstructions(plants, springs=springs))
    if obstructed and (initial or random_starts):
        # no compensator of the class stabilises those plants, so nothing is optimised, and
        # the shapes, whose closed loops are most of the cost of an unoptimised answer (and
        # which the caller has often just tried: synthesize's fallback), are left out
        shape_starts = 0
    starts = _starts(plants, scaling, order=order, symmetric=symmetric, springs=springs,
                     max_spring=max_spring, initial=initial, shape_starts=shape_starts,
                     random_starts=random_starts, rng=np.random.default_rng(seed))
    if obstructed:
        return _unoptimised(plants, scaling, starts, order=order, symmetric=symmetric,
                            springs=springs, max_spring=max_spring, min_decay=min_decay,
                            start_time=start_time)
    # a second stream for the optimiser's gradient samples, independent of the starts
    return _run(plants, scaling, starts, order=order, symmetric=symmetric, springs=springs,
                max_spring=max_spring, min_decay=min_decay,
                rng=np.random.default_rng([seed, 1]), max_iter=max_iter,
                continuation=continuation, stop_margin=stop_margin, start_time=start_time)


def _parametrisation(order: int, m: int, *, symmetric: bool, springs: bool,
                     max_spring: float | None, scaling: Scaling) -> PortHamiltonian:
    """The port-Hamiltonian form of these options in these internal units (the spring bound
    kept SPRING_BOUND_RTOL below max_spring, as the loop keeps it)."""
    bound = (None if max_spring is None
             else max_spring * (1 - SPRING_BOUND_RTOL) * scaling.sigma / scaling.omega0)
    return PortHamiltonian(order=order, n_channels=m, symmetric=symmetric, springs=springs,
                           max_spring=bound)


def _starts(plants, scaling, *, order, symmetric, springs, max_spring, initial, shape_starts,
            random_starts, rng) -> list[tuple[str, np.ndarray]]:
    """(name, theta) of every start: warm, best shapes, random (module docstring)."""
    param = _parametrisation(order, plants[0].ninputs, symmetric=symmetric, springs=springs,
                             max_spring=max_spring, scaling=scaling)
    starts = [(f"warm[{k}]", param.from_compensator(comp, scaling))
              for k, comp in enumerate(initial)]
    if shape_starts:
        # the shapes at their own orders (a damper or lead/lag; with springs K/s plus a damper
        # or a lead/lag), padded to this order by the conversion
        shapes, abscissae, _ = shape_candidates(plants, order=1 if not springs else min(order, 2),
                                                springs=springs, max_spring=max_spring)
        ranked = sorted(range(len(shapes)), key=lambda c: _rank(abscissae[c], STABILITY_BOUNDARY))
        starts += [(f"shape[{k}]", param.from_compensator(shapes[c], scaling))
                   for k, c in enumerate(ranked[:shape_starts])]
    starts = [(name, theta + START_JITTER * rng.normal(size=theta.size)) for name, theta in starts]
    starts += [(f"random[{k}]", rng.normal(size=param.size)) for k in range(random_starts)]
    if not starts:
        raise InvalidInputError("shape_starts, random_starts and initial: expected at least one "
                                "start, found none")
    return starts


def _run(plants, scaling: Scaling, starts, *, order: int, symmetric: bool, springs: bool,
         max_spring: float | None, min_decay: float, rng: np.random.Generator, max_iter: int,
         continuation: bool, stop_margin: float | None, start_time: float
         ) -> StabilizationResult:
    """Phase 1 from given starts (name, theta) in these internal units (arguments
    validated)."""
    param = _parametrisation(order, plants[0].ninputs, symmetric=symmetric, springs=springs,
                             max_spring=max_spring, scaling=scaling)
    loops = _Loops(plants, scaling, param)
    everything = list(range(len(plants)))
    bound = (STABILITY_BOUNDARY - min_decay) / scaling.omega0
    target = -np.inf if stop_margin is None else -max(stop_margin, min_decay) / scaling.omega0
    iterations, evaluations, reasons = 0, 0, []

    def optimise(theta, subset, cap, goal, sampling=False):
        nonlocal iterations, evaluations
        res = minimize_nonsmooth(lambda t: loops.objective(t, subset), theta, rng=rng,
                                 max_iter=cap, target=goal,
                                 sampling_radii=SAMPLING_RADII if sampling else ())
        iterations += res.iterations
        evaluations += res.evaluations
        reasons.append(res.reason)
        return res.x

    # every start and every optimised point is a candidate answer: minimising the worst
    # abscissa can give up plants a start stabilised (when one plant cannot be stabilised,
    # its abscissa is the objective), and the ranking counts those first
    pool = []
    for name, theta in starts:
        theta = np.clip(theta, -THETA_BOUND, THETA_BOUND)
        pool.append((name, theta, loops.abscissae(theta, everything)))
        x = optimise(theta, everything, max_iter, target)
        pool.append((name, x, loops.abscissae(x, everything)))
        logger.debug("phase 1 start %s: worst abscissa %.6g (internal units)", name,
                     pool[-1][2].max())
    start_margins = tuple(-float(a.max()) * scaling.omega0 for _, _, a in pool[1::2])
    # gradient sampling (costly: n + 1 gradients per step) polishes the best answer only
    name, x, _ = min(pool[1::2], key=lambda r: _rank(r[2], bound))
    x = optimise(x, everything, max_iter, target, sampling=True)
    pool.append((name, x, loops.abscissae(x, everything)))
    best = min(pool, key=lambda r: _rank(r[2], bound))
    order_added: tuple[int, ...] = ()
    if continuation and _rank(best[2], bound)[0] > 0 and len(plants) > 1:
        x, order_added = _continue(loops, best[1], best[2], bound, optimise)
        candidate = ("continuation", x, loops.abscissae(x, everything))
        if _rank(candidate[2], bound) < _rank(best[2], bound):
            best = candidate
    return _result(plants, param, scaling, best, min_decay, start_margins, order_added,
                   iterations, evaluations, reasons, start_time)


def _unoptimised(plants, scaling: Scaling, starts, *, order: int, symmetric: bool,
                 springs: bool, max_spring: float | None, min_decay: float,
                 start_time: float) -> StabilizationResult:
    """The best of the starts (name, theta) as they are, ranked as :func:`_run` ranks its
    answers: the answer of a family that :func:`static_obstructions` rules out."""
    param = _parametrisation(order, plants[0].ninputs, symmetric=symmetric, springs=springs,
                             max_spring=max_spring, scaling=scaling)
    loops = _Loops(plants, scaling, param)
    everything = list(range(len(plants)))
    bound = (STABILITY_BOUNDARY - min_decay) / scaling.omega0
    pool = []
    for name, theta in starts:
        theta = np.clip(theta, -THETA_BOUND, THETA_BOUND)
        pool.append((name, theta, loops.abscissae(theta, everything)))
    start_margins = tuple(-float(a.max()) * scaling.omega0 for _, _, a in pool)
    best = min(pool, key=lambda r: _rank(r[2], bound))
    return _result(plants, param, scaling, best, min_decay, start_margins, (), 0, 0,
                   [OBSTRUCTED_REASON], start_time)


def _continue(loops: _Loops, theta, abscissae, bound, optimise):
    """Add the unstable plants one at a time, least unstable first (module docstring)."""
    kept = [i for i in range(len(loops)) if abscissae[i] < bound]
    pending = sorted((i for i in range(len(loops)) if i not in kept), key=lambda i: abscissae[i])
    if not kept:
        kept, pending = [pending[0]], pending[1:]
        theta = optimise(theta, kept, STAGE_ITER, bound)
    added = list(kept)
    for i in pending:
        trial = optimise(theta, kept + [i], STAGE_ITER, bound)
        if np.max(loops.abscissae(trial, kept + [i])) < bound:
            theta, kept = trial, kept + [i]
            added.append(i)
    # polish: the largest decay over the plants it could keep
    theta = optimise(theta, kept, STAGE_ITER, -np.inf)
    return theta, tuple(added)


def _result(plants, param, scaling, best, min_decay, start_margins, order_added, iterations,
            evaluations, reasons, start_time) -> StabilizationResult:
    """Certify the answer and recompute its closed loops from its transfer function."""
    name, theta, _ = best
    comp = param.to_compensator(theta, scaling)
    certificates = certify_compensator(comp)
    failed = [j for j, c in enumerate(certificates) if not c.passed]
    if failed:
        reasons_text = "; ".join(f"channel {j}: {certificates[j].reason}" for j in failed)
        raise NotPositiveRealError(f"phase 1: its answer failed the positive-real certificate "
                                   f"({reasons_text}); every candidate is positive real by "
                                   "construction, so this is a loss of precision")
    abscissae = PlantFamily(plants).abscissae([comp])[0]
    bound = STABILITY_BOUNDARY - min_decay
    failing = tuple(int(i) for i in np.flatnonzero(~(abscissae < bound)))
    obstructed = static_obstructions([plants[i] for i in failing], springs=param.springs)
    result = StabilizationResult(
        compensator=comp, margin=-float(abscissae.max()),
        abscissae=tuple(float(a) for a in abscissae), failing=failing,
        obstructed=tuple(failing[i] for i in obstructed), min_decay=min_decay,
        certificates=certificates, source=name, start_margins=start_margins,
        continuation_order=order_added, iterations=iterations, evaluations=evaluations,
        reasons=tuple(reasons), time=time.perf_counter() - start_time)
    logger.debug("%s", result.summary())
    return result
