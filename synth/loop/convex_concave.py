"""The multi-plant convex-concave loop: minimise max_i ||(I + P_i K)^-1||_inf over passive K.

Conventions (shared by all of synth/): plants are m x m continuous-time
``control.StateSpace``; the loop is u = -K(s) y; S_i = (I + P_i K)^-1; the index is
max_i ||S_i||_inf; K = diag(Y_1..Y_m) with every Y_j a proper positive-real scalar of
the given order, all equal when ``symmetric``.

Each iteration solves one convex step (:mod:`synth.loop.step`, which also holds the
parametrisation Y_j = x_j / d_j, d_j monic) and accepts its answer only after exact
checks on numpy arrays (:class:`synth.certify.family.PlantFamily`): positive realness,
closed-loop eigenvalues and slycot norms. The returned design is re-verified from scratch
(:func:`synth.certify.design.verify_design`).

References
----------
A. Karimi, C. Kammer, "A data-driven approach to robust control of multivariable
systems by convex optimization", Automatica 85 (2017) 227-233: the tangent (convex-
concave) inner approximation of the sensitivity constraint and the winding argument.
"""

from __future__ import annotations

import logging
import time
import warnings
from collections.abc import Callable, Mapping, Sequence

import control
import numpy as np

from synth.compensator import PassiveCompensator
from synth.certify.design import (
    BASE_GRID,
    MIN_DECAY,
    PassiveDesign,
    require_passive_stabilizing,
    Scaling,
    problem_scaling,
    verify_design,
)
from synth.exceptions import (InvalidInputError, NoStabilizingCompensatorError,
                              NotStabilizingError, SynthError)
from synth.certify.family import PlantFamily
from synth.start.initial import SPRING_BOUND_RTOL, initial_compensator
from synth.certify.norms import STABILITY_BOUNDARY
from synth.certify.positive_real import certify_compensator
from synth.start.stabilize import stabilize
from synth.loop.step import Parametrisation, capacity_for, clarabel_settings, filled, step_problem
from synth.validation import (check_bool, check_frequencies, check_integer, check_nonnegative,
                              check_plants, check_positive)

logger = logging.getLogger(__name__)

#: Stop when an accepted step lowers the index by less than this fraction.
GAMMA_RTOL = 1e-4
#: Iteration cap; the families in the tests converge in 10-30 iterations.
MAX_ITER = 50
#: Step halvings tried when the full convex step does not lower the exact index.
MAX_HALVINGS = 4
#: Iterations in a row without an accepted step after which the loop stops as stalled even
#: though each of them added the rejected candidates' peaks to the grid: the step's sampled
#: model then keeps missing a peak the grid cannot hold (a pole within ~1e-4 of the
#: imaginary axis near a design's limit). In the main job's 154 syntheses a run of
#: rejections that ended in an accepted step was at most 4 long (`python -m
#: studies.main_job_cost -vv` logs every iteration); one design near its limit had gone 39
#: iterations without one, to max_iter, before this rule.
MAX_REJECTIONS = 10
#: Step doublings tried after an accepted full step (see :func:`_extrapolate`).
MAX_EXTRAPOLATIONS = 10
#: Adaptive grid points (peaks, pole frequencies) kept per plant, the latest ones: with
#: the 41-point base grid and a few resonances a family's grids then fit the first
#: capacity of the step problem (synth.loop.step.CAPACITY_STEP).
MAX_ADAPTIVE = 16
#: Where a sensitivity peak at w = 0 joins the grid (internal units; the base grid starts
#: at 1e-2). w = 0 itself is not used: with springs on a velocity output M(0) = 0
#: (synth.loop.step._sensitivity_data), while S(jw) tends to S(0) as w -> 0 with a relative
#: error O(w / slowest pole), about 1e-6 here. Such peaks are static: a spring holding a
#: statically unstable plant (S(0) = (I + Q(0) K_s)^-1 > 1 in norm).
LOW_FREQUENCY = 1e-6
#: Two grid frequencies closer than this relative distance count as one.
_GRID_RTOL = 1e-9


class _Grid:
    """One plant's frequency grid (internal units): fixed points and a window of adaptive ones.

    The fixed points are the base grid and the plant's resonances (:func:`_base_grid`);
    the adaptive ones are the peaks and pole frequencies that candidates add. Only the
    latest MAX_ADAPTIVE of those are kept: old iterates' peaks say little about the current
    one's, while every kept point costs a cone in every later step. (Every candidate is
    checked exactly, so the window affects the speed of the loop, not what it accepts.)
    """

    def __init__(self, fixed: np.ndarray):
        self.fixed = np.unique(fixed)
        self.adaptive: list[float] = []
        self.points = self.fixed

    def add(self, new) -> bool:
        """Add the finite positive frequencies of ``new`` (a peak at w = 0 as
        LOW_FREQUENCY); True if the grid changed."""
        new = np.atleast_1d(np.asarray(new, dtype=float))
        new = np.where(new == 0.0, LOW_FREQUENCY, new)
        changed = False
        for w in new[np.isfinite(new) & (new > 0)]:
            if not np.any(np.abs(self.points - w) <= _GRID_RTOL * w):
                self.adaptive.append(float(w))
                self.points = np.sort(np.append(self.points, w))
                changed = True
        if len(self.adaptive) > MAX_ADAPTIVE:
            self.adaptive = self.adaptive[-MAX_ADAPTIVE:]
            self.points = np.sort(np.concatenate([self.fixed, self.adaptive]))
        return changed


def _base_grid(poles: np.ndarray, scaling: Scaling, omega) -> np.ndarray:
    """Internal-unit fixed grid: BASE_GRID, the plant's resonances, and the user's points.

    Resonances are the |Im p| of the open-loop poles with damping ratio below 1/sqrt(2)
    (|Re p| < |Im p|): only those make sharp features in P(jw) that a log grid can miss.
    """
    poles = poles / scaling.omega0
    resonant = poles[np.abs(poles.real) < np.abs(poles.imag)]
    extra = [np.abs(resonant.imag)]
    if omega is not None:
        extra.append(np.asarray(omega, dtype=float) / scaling.omega0)
    points = np.concatenate([BASE_GRID, *extra])
    return points[np.isfinite(points) & (points > 0)]


def _within_spring_bound(comp: PassiveCompensator, max_spring) -> bool:
    """Every channel's spring (:attr:`PassiveCompensator.springs`) is at most max_spring."""
    return max_spring is None or bool(np.all(np.asarray(comp.springs) <= max_spring))


def _candidate_index(family: PlantFamily, comp, min_decay, timings: dict, max_spring=None):
    """Exact norms and peaks of a candidate, or (None, extra) if it must be rejected.

    A candidate is rejected when a channel fails the solver-free positive-real test (the
    scattering norm; the returned design gets the full certificate) or its spring exceeds
    ``max_spring`` (possible only for extrapolated steps), or a closed loop has
    a pole at Re s >= -min_decay; ``extra`` then holds, per plant, the |Im| of those
    poles: the winding argument failed between grid points near there, so they join the
    grid. Norms are slycot ab13dd values on the family's arrays (the Hamiltonian
    re-check is :func:`synth.certify.design.verify_design`'s, on the returned design). The time
    of each check is added to ``timings`` ("pr_screen", "eigenvalues", "norms").
    """
    bound = STABILITY_BOUNDARY - min_decay
    start = time.perf_counter()
    passive = (_within_spring_bound(comp, max_spring)
               and all(c.passed for c in certify_compensator(comp, lmi=False)))
    timings["pr_screen"] += time.perf_counter() - start
    if not passive:
        return None, [np.zeros(0) for _ in range(len(family))]
    start = time.perf_counter()
    loops = family.loops(comp)
    timings["eigenvalues"] += time.perf_counter() - start
    if not all(loop.abscissa < bound for loop in loops):
        return None, [np.abs(loop.poles[loop.poles.real >= bound].imag) for loop in loops]
    start = time.perf_counter()
    norms, peaks = np.array([loop.norm() for loop in loops]).T
    timings["norms"] += time.perf_counter() - start
    return norms, peaks


def _rejection_points(norms, frequencies, threshold) -> list[np.ndarray]:
    """Frequencies a rejected candidate adds to the grids (per plant, in rad/s).

    Rejected by the positive-real test or by eigenvalues (``norms`` is None): the |Im|
    of the offending poles (:func:`_candidate_index`). Rejected because its index is not
    below ``threshold``: the peak of each plant whose norm is not below it, where the
    convexified constraint held on the grid but not in between. (The peaks of the other
    plants say nothing about the rejection; an accepted candidate adds all its peaks.)
    """
    if norms is None:
        return list(frequencies)
    return [np.array([w]) if v >= threshold else np.zeros(0) for v, w in zip(norms, frequencies)]


def _extrapolate(family, param, scaling, z_k, z_star, accepted, grids, min_decay, timings,
                 max_spring=None):
    """Try z_k + alpha (z* - z_k) for alpha = 2, 4, ... while the exact index keeps falling.

    The tangent constraints act like a trust region, so full steps can be short;
    doubling along the same direction is a cheap way to move faster. Every trial is
    verified exactly like a convex step (positive realness, eigenvalues, exact norms), so
    monotonicity and stability are kept. ``accepted`` = (z, comp, norms, peaks) of the
    full step; returns the last improving one (the rejected trial's points join ``grids``).
    """
    alpha = 1.0
    for _ in range(MAX_EXTRAPOLATIONS):
        alpha *= 2
        trial = z_k + alpha * (z_star - z_k)
        try:
            trial_comp = param.to_compensator(trial, scaling)
        except SynthError:
            break
        trial_norms, frequencies = _candidate_index(family, trial_comp, min_decay, timings,
                                                    max_spring)
        best = accepted[2].max()
        if trial_norms is None or not trial_norms.max() < best:
            for grid, w in zip(grids, _rejection_points(trial_norms, frequencies, best)):
                grid.add(w / scaling.omega0)
            break
        accepted = (trial, trial_comp, trial_norms, frequencies)
    return accepted


def check_initial(plants, initial, *, symmetric: bool, min_decay: float,
                  springs: bool = False, max_spring: float | None = None) -> PassiveCompensator:
    """Validate a user's initial compensator (size, symmetry, springs, positive realness,
    stability).

    Raises
    ------
    InvalidInputError
        Not a PassiveCompensator, wrong number of channels, not symmetric when a
        symmetric design is asked for, a spring when none is allowed (``springs`` False)
        or one above ``max_spring``.
    NotPositiveRealError
        A channel fails its certificate (the reason is quoted).
    NotStabilizingError
        Some closed loops are unstable (or decay slower than min_decay); names them.
    """
    m = plants[0].ninputs
    if not isinstance(initial, PassiveCompensator):
        raise InvalidInputError(
            f"initial: expected a PassiveCompensator, got {type(initial).__name__}")
    if initial.n_channels != m:
        raise InvalidInputError(
            f"initial: expected {m} channels to match the {m} x {m} plants, "
            f"got {initial.n_channels}")
    if symmetric and not initial.is_symmetric():
        raise InvalidInputError("initial: expected equal channels for a symmetric design, "
                                "got different ones")
    found = np.asarray(initial.springs)
    if not springs and np.any(found):
        raise InvalidInputError(f"initial: expected no spring to ground (a pole at s = 0) "
                                f"without springs=True, found springs {found.tolist()}")
    if not _within_spring_bound(initial, max_spring):
        raise InvalidInputError(f"initial: expected springs <= max_spring = {max_spring}, "
                                f"found {found.tolist()}")
    require_passive_stabilizing(plants, initial, min_decay=min_decay, name="initial")
    return initial


def synthesize(
    plants: Sequence[control.StateSpace],
    *,
    order: int,
    symmetric: bool = True,
    initial: PassiveCompensator | None = None,
    gamma_rtol: float = GAMMA_RTOL,
    max_iter: int = MAX_ITER,
    min_decay: float = MIN_DECAY,
    omega: np.ndarray | None = None,
    progress: Callable[[int, float], None] | None = None,
    solver_options: Mapping | None = None,
    springs: bool = False,
    max_spring: float | None = None,
    phase1: str | None = None,
    seed: int = 0,
) -> PassiveDesign:
    """Minimise max_i ||(I + P_i K)^-1||_inf over passive diagonal K of a given order.

    Parameters
    ----------
    plants : sequence of control.StateSpace
        m x m continuous-time plants; the loop is u = -K(s) y.
    order : int
        Order n >= 1 of every channel Y_j = x_j / d_j (d_j monic of degree n).
    symmetric : bool
        All channels equal (one Y) if True, independent otherwise.
    initial : PassiveCompensator, optional
        A positive-real compensator that stabilises every plant. Default: found by
        :func:`synth.start.initial.initial_compensator` (the shapes) or by phase 1
        (:func:`synth.start.stabilize.stabilize`), as ``phase1`` says.
    gamma_rtol : float
        Stop when an accepted step lowers the index by less than this fraction, or when
        the convex step itself predicts less than that.
    max_iter : int
        Iteration cap; reaching it warns and returns ``converged=False``.
    min_decay : float
        Required decay rate (1/s): every accepted iterate has all closed-loop poles at
        Re s < -min_decay (checked by eigenvalues; the initial must satisfy it too).
    omega : array_like, optional
        Extra grid frequencies (rad/s) for every plant.
    progress : callable(iteration, index), optional
        Called after every iteration with the current index.
    solver_options : mapping, optional
        Clarabel settings (names as in Clarabel) over the loop's defaults.
    springs : bool
        Let every channel carry a spring to ground: Y_j = K_j / s + Y0_j with K_j >= 0 and
        Y0_j proper positive real of order n - 1 (``order`` counts the pole at s = 0:
        order 1 is K/s + c, order 2 is K/s plus a lag or lead). On plants with P(0) = 0
        the spring acts on the integral of y (a displacement) without an integrator
        state (:func:`synth.certify.norms.loop_matrices`).
    max_spring : float, optional
        Largest K_j (plant units, e.g. N/m for a force-from-velocity network); only with
        ``springs``. A linear constraint of every step (K' d0(0) >= x_0).
    phase1 : {"off", "fallback", "both"}, optional
        Where the loop starts when no ``initial`` is given. "off": from the shapes only;
        "fallback": from the shapes, and from phase 1's compensator only if no shape
        stabilises every plant (so the shapes' results are unchanged wherever they succeed);
        "both": from each start that exists (the shapes' and phase 1's), returning the design
        with the lower index (the shapes' on a tie). Default: :data:`PHASE1_DEFAULT`
        ("fallback"). Phase 1 returns at once, without optimising, on a family with a
        plant that no compensator of the class can stabilise
        (:func:`synth.start.stabilize.static_obstructions`); "off" saves its search where a
        caller runs phase 1 itself next (e.g. a critical-speed search).
    seed : int
        Seed of phase 1 (:func:`synth.start.stabilize.stabilize`); unused if it does not run.

    Returns
    -------
    PassiveDesign
        Verified by :func:`synth.certify.design.verify_design` (certificates, eigenvalues, two
        exact norm methods).

    Raises
    ------
    InvalidInputError
        Bad plants (non-square, mismatched), order < 1, bad tolerances or grid.
    NotPositiveRealError, NotStabilizingError
        The given initial compensator is not PR / leaves the named plants unstable.
    NoStabilizingCompensatorError
        No initial given and none found: by the shapes, nor by phase 1 if it ran (then the
        message quotes its best margin and the plants it left unstable, or the static
        obstruction for which it did not search).
    InfeasibleError, SolverFailedError
        The convex subproblem is infeasible / Clarabel failed (``.status``).

    Notes
    -----
    Iteration k, in internal units (s = omega0 s', P = sigma P'):

    1. *Sensitivity* (Karimi & Kammer 2017, adapted to s = jw): with M_i = D + P_i X,
       S_i = D M_i^-1 and sigma_max(S_i) <= gamma iff M_i^H M_i >= gamma^-2 D^H D.
       Replacing M_i^H M_i by its tangent lower bound L_i at (X_k, D_k) gives the LMI
       [[L_i, D^H], [D, t I]] >= 0 (t = gamma^2 a decision variable, so each step is a
       single SDP, no bisection), imposed at each plant's grid points. It is an inner
       approximation: the optimum satisfies the true constraint at the grid points, and
       the current iterate is feasible with t = (grid max)^2 <= gamma_k^2.
    2. *Stability*: L_i > 0 implies M_i^H M_ik + M_ik^H M_i > 0, i.e. the Hermitian part of
       M_i M_ik^-1 is positive definite, so det((1 - tau) M_ik + tau M_i) != 0 for tau in
       [0, 1]: the winding number of det M_i(jw) = phi_cl,i(jw) / det(jw I - A_i) is the
       same for both iterates at every frequency where the LMI holds. At w -> infinity
       both have the same degree (d monic, det(I + P_i(inf) X_lead) != 0 checked through
       the eigenvalues below) and the controller's own poles (roots of d) stay in the
       closed LHP because Y is positive real (step 3). The LMI is imposed on a grid, not
       at every w, so this argument is not a proof between grid points: every candidate
       is re-checked by closed-loop eigenvalues (spectral abscissa < -min_decay) and
       rejected otherwise.
    3. *Positive realness* at every frequency: see
       :func:`synth.loop.step._positive_real_entries` (exact SOS/Gram LMIs, no sampling), and the
       candidate is certified independently (:func:`synth.certify_compensator`).
    4. *Acceptance*: the step z* is accepted only if the exact index (slycot) decreases;
       otherwise each plant's exact peak frequency joins its grid and the step is halved
       (up to MAX_HALVINGS times; the convexified feasible set is convex and contains
       z_k, so the segment stays feasible for it). After each accepted step the exact
       peak frequencies join the grids too. An accepted full step is then extended by
       doubling (:func:`_extrapolate`) while the exact index keeps falling; such points
       lie outside the convexified set, so only the exact checks vouch for them.
    5. *Stopping*: when the step predicts (or an accepted step gains) less than
       ``gamma_rtol``, or when the index is within ``gamma_rtol`` of 1 on strictly proper
       plants: S_i(j inf) = I, so no compensator goes below 1 (the grid has no point at
       w = inf to tell the step so).

    Scaling: omega0 and sigma (:func:`synth.certify.design.problem_scaling`) make the internal
    problem independent of the plants' units; the answer is unscaled, Y(s) =
    Y'(s / omega0) / sigma.
    """
    plants, m = check_plants(plants)
    order = check_integer(order, "order", minimum=1)
    gamma_rtol = check_positive(gamma_rtol, "gamma_rtol")
    max_iter = check_integer(max_iter, "max_iter", minimum=1)
    min_decay = check_nonnegative(min_decay, "min_decay", unit="1/s")
    if omega is not None:
        omega = check_frequencies(omega, positive=True)
    check_bool(springs, "springs")
    if max_spring is not None:
        if not springs:
            raise InvalidInputError("max_spring: only meaningful with springs=True, found "
                                    f"max_spring={max_spring!r} and springs=False")
        max_spring = check_nonnegative(max_spring, "max_spring")
    phase1 = PHASE1_DEFAULT if phase1 is None else phase1
    if phase1 not in PHASE1_OPTIONS:
        raise InvalidInputError(f"phase1: expected one of {PHASE1_OPTIONS}, found {phase1!r}")
    seed = check_integer(seed, "seed", minimum=0)
    settings = clarabel_settings(solver_options or {})
    options = dict(order=order, symmetric=symmetric, gamma_rtol=gamma_rtol, max_iter=max_iter,
                   min_decay=min_decay, omega=omega, progress=progress, settings=settings,
                   springs=springs, max_spring=max_spring)
    if initial is not None:
        start = time.perf_counter()
        initial = check_initial(plants, initial, symmetric=symmetric, min_decay=min_decay,
                                springs=springs, max_spring=max_spring)
        return _loop(plants, initial, search_time=time.perf_counter() - start,
                     start_name="given", **options)
    designs, failures = [], []
    start = time.perf_counter()
    try:
        shapes = initial_compensator(plants, order=order, min_decay=min_decay, springs=springs,
                                     max_spring=max_spring)
    except NoStabilizingCompensatorError as error:
        if phase1 == "off":
            raise
        failures.append(str(error))
    else:
        designs.append(_loop(plants, shapes, search_time=time.perf_counter() - start,
                             start_name="shapes", **options))
    if phase1 == "both" or (phase1 == "fallback" and not designs):
        start = time.perf_counter()
        result = stabilize(plants, order=order, symmetric=symmetric, springs=springs,
                           max_spring=max_spring, min_decay=min_decay, seed=seed)
        if result.stabilizes:
            designs.append(_loop(plants, result.compensator,
                                 search_time=time.perf_counter() - start,
                                 start_name="phase1", **options))
        else:
            failures.append(result.summary())
    if not designs:
        raise NoStabilizingCompensatorError("; ".join(failures))
    return min(designs, key=lambda d: d.index)      # the first (the shapes') on a tie


#: The values of synthesize's ``phase1`` option.
PHASE1_OPTIONS = ("off", "fallback", "both")
#: synthesize's ``phase1`` when none is given: the loop starts wherever a start exists
#: (issue 20 item 2), and where the shapes find one, the design is the shapes' as with
#: "off". Phase 1 costs only where the shapes fail: at a statically obstructed family it
#: returns at once (synth.start.stabilize.static_obstructions), elsewhere it searches.
PHASE1_DEFAULT = "fallback"


def _loop(plants, initial: PassiveCompensator, *, order: int, symmetric: bool,
          gamma_rtol: float, max_iter: int, min_decay: float, omega, progress, settings,
          springs: bool, max_spring, search_time: float, start_name: str) -> PassiveDesign:
    """The loop of :func:`synthesize` from a checked stabilising ``initial`` (arguments
    validated); ``search_time`` (s) is the time its start took to find."""
    timings = dict.fromkeys(("initial", "step_data", "step_solve", "candidates", "pr_screen",
                             "eigenvalues", "norms"), 0.0)
    start = time.perf_counter() - search_time
    m = plants[0].ninputs
    scaling = problem_scaling(plants)
    param = Parametrisation(order=order, n_channels=m, symmetric=symmetric, springs=springs)
    spring_bound = (None if max_spring is None else np.full(
        param.n_groups, max_spring * param.spring_scale(scaling) * (1 - SPRING_BOUND_RTOL)))
    z_k = param.from_compensator(initial, scaling)
    comp_k = param.to_compensator(z_k, scaling)
    family = PlantFamily(plants)
    norms, peaks = _candidate_index(family, comp_k, min_decay, timings, max_spring)
    if norms is None:
        raise NotStabilizingError(
            f"initial: its order-{order} realisation lost positive realness or stability "
            f"(this should not happen; plants {list(range(len(plants)))})")
    gamma_k = float(norms.max())
    if not np.isfinite(gamma_k):
        raise NotStabilizingError(
            f"initial: plant(s) {np.flatnonzero(~np.isfinite(norms)).tolist()} have an infinite "
            "sensitivity norm (a closed-loop pole within rounding of the imaginary axis)")
    floor = family.index_floor
    grids = [_Grid(_base_grid(poles, scaling, omega)) for poles in family.open_loop_poles]
    for grid, w in zip(grids, peaks):
        grid.add(w / scaling.omega0)
    logger.info("synthesize: %d plants, order %d, omega0 %.4g rad/s, sigma %.4g, "
                "initial index %.6g", len(plants), order, scaling.omega0, scaling.sigma, gamma_k)

    timings["initial"] = time.perf_counter() - start
    history, statuses, times, solver_iterations = [gamma_k], [], [], []
    converged = False
    iterations = rejections = 0
    for iterations in range(1, max_iter + 1):
        start = time.perf_counter()
        capacity = capacity_for([g.points for g in grids])
        step = step_problem(param, len(plants), capacity)
        step_grids = [filled(g.points, capacity) for g in grids]
        responses = [family.response(i, scaling.omega0 * w) / scaling.sigma
                     for i, w in enumerate(step_grids)]
        solution = step.solve(z_k, responses, step_grids, settings, spring_bound)
        z_star = solution.z
        statuses.append(solution.status)
        solver_iterations.append(solution.iterations)
        timings["step_data"] += time.perf_counter() - start - solution.solve_time
        timings["step_solve"] += solution.solve_time
        checks = time.perf_counter()
        predicted = float(np.sqrt(max(solution.t, 0.0)))
        accepted = refined = False
        if predicted < gamma_k * (1 - gamma_rtol):
            alpha = 1.0
            for _ in range(MAX_HALVINGS + 1):
                z = z_k + alpha * (z_star - z_k)
                try:
                    comp = param.to_compensator(z, scaling)
                except SynthError:
                    comp = None
                if comp is None:
                    alpha /= 2
                    continue
                norms, frequencies = _candidate_index(family, comp, min_decay, timings,
                                                      max_spring)
                if norms is not None and norms.max() < gamma_k:
                    accepted = True
                    break
                for grid, w in zip(grids, _rejection_points(norms, frequencies, gamma_k)):
                    refined = grid.add(w / scaling.omega0) or refined
                alpha /= 2
            if accepted:
                if alpha == 1.0:
                    z, comp, norms, frequencies = _extrapolate(
                        family, param, scaling, z_k, z_star, (z, comp, norms, frequencies),
                        grids, min_decay, timings, max_spring)
                for grid, w in zip(grids, frequencies):
                    grid.add(w / scaling.omega0)
        timings["candidates"] += time.perf_counter() - checks
        times.append(time.perf_counter() - start)
        stop = predicted >= gamma_k * (1 - gamma_rtol)
        if accepted:
            decrease = (gamma_k - float(norms.max())) / gamma_k
            z_k, comp_k, gamma_k = z, comp, float(norms.max())
            history.append(gamma_k)
        logger.debug("iteration %d: predicted %.6g, index %.6g, accepted %s, %.3f s",
                     iterations, predicted, gamma_k, accepted, times[-1])
        if progress is not None:
            progress(iterations, gamma_k)
        if stop or (accepted and decrease < gamma_rtol) or gamma_k <= floor * (1 + gamma_rtol):
            converged = True
            break
        rejections = 0 if accepted else rejections + 1
        if not accepted and (not refined or rejections >= MAX_REJECTIONS):
            why = ("the grid did not change" if not refined else
                   f"{rejections} iterations in a row had none (MAX_REJECTIONS)")
            warnings.warn(f"synthesize: stalled at iteration {iterations} with index "
                          f"{gamma_k:.6g}: the convex step predicts {predicted:.6g} but no "
                          f"step along it lowers the exact index and {why}; "
                          "returning converged=False", RuntimeWarning, stacklevel=3)
            break
    else:
        warnings.warn(f"synthesize: max_iter = {max_iter} reached with index {gamma_k:.6g} "
                      f"still decreasing; returning converged=False", RuntimeWarning,
                      stacklevel=3)
    return verify_design(plants, comp_k, gamma_history=history, solver_statuses=statuses,
                         iteration_times=times, iterations=iterations, converged=converged,
                         method="convex_concave", min_decay=min_decay,
                         solver_iterations=solver_iterations, timings=timings,
                         start=start_name)
