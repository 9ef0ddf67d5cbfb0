"""Search over parameters the loop treats as fixed (e.g. a flap chord and a pinion radius).

:func:`search_geometry` runs :func:`synth.loop.convex_concave.synthesize` on every point of a
Cartesian grid of such parameters, in parallel processes (joblib), then re-solves each
point from its best grid neighbour's design when that neighbour is better and its
compensator is positive real and stabilises this point's plants (the loop is local: a
good neighbour is often a better start than the generic initial compensator), keeping
whichever design is better.

:func:`refine_geometry` then refines the best point by a bounded search in each
parameter in turn (golden section to a given resolution, every solve warm-started from
the best design so far), or shows that the optimum sits on a bound.

synth/ knows nothing of bridges: ``make_plants`` maps a parameter dict to a plant family.
"""

from __future__ import annotations

import itertools
import json
import logging
import math
from collections.abc import Callable, Mapping, MutableMapping, Sequence
from dataclasses import dataclass

import numpy as np
from joblib import Parallel, delayed

from synth.compensator import PassiveCompensator
from synth.loop.convex_concave import check_initial, synthesize
from synth.certify.design import MIN_DECAY, PassiveDesign
from synth.exceptions import InvalidInputError, NoDesignError, SynthError
from synth.serialization import finite_or_none, number_or
from synth.validation import check_bool, check_integer, check_positive

logger = logging.getLogger(__name__)

#: A neighbour's design is used as a warm start only if it beats the point's own index
#: by more than this fraction (smaller differences are within the loop's tolerance).
WARM_START_RTOL = 1e-4

#: Why a point has no design (GeometryPoint.failure): the synthesis's verdict that it found
#: none (a NoDesignError), a warm start that does not fit the point (not solved), or a
#: failure of the tool (any other SynthError: a solver without a usable answer, a norm
#: mismatch), which says nothing about whether a design exists there.
NO_DESIGN, START_REJECTED, TOOL_FAILURE = "no_design", "start_rejected", "tool_failure"


@dataclass(frozen=True)
class GeometryPoint:
    """One solved (or failed) grid point.

    Attributes
    ----------
    params : tuple of (name, value)
        The fixed parameters, in the grid's order.
    index : float
        max_i ||S_i||_inf of the design, inf if no design was found.
    design : PassiveDesign or None
    stage : str
        "grid" (cold start), "seed" (started from a given compensator), "warm" (re-solved
        from a neighbour) or "refine" (a solve of :func:`refine_geometry`).
    error : str
        Why no design was found: the error's type and message ("" otherwise).
    failure : str
        "" with a design, else NO_DESIGN (the synthesis's verdict), START_REJECTED (a warm
        start that does not fit the point) or TOOL_FAILURE (the tool failed: not evidence
        that no design exists).
    """

    params: tuple[tuple[str, float], ...]
    index: float
    design: PassiveDesign | None
    stage: str
    error: str = ""
    failure: str = ""

    def to_json_dict(self) -> dict:
        return {
            "params": dict(self.params),
            "index": finite_or_none(self.index),     # null: no design (index inf)
            "design": None if self.design is None else self.design.to_json_dict(),
            "stage": self.stage,
            "error": self.error,
            "failure": self.failure,
        }

    @classmethod
    def from_json_dict(cls, d: dict) -> GeometryPoint:
        return cls(params=tuple((k, float(v)) for k, v in d["params"].items()),
                   index=number_or(d["index"], math.inf),
                   design=None if d["design"] is None else PassiveDesign.from_json_dict(d["design"]),
                   stage=str(d["stage"]), error=str(d["error"]), failure=str(d["failure"]))


@dataclass(frozen=True)
class GeometrySearchResult:
    """The best point of a geometry search and the whole table.

    Attributes
    ----------
    best : GeometryPoint
        The point with the smallest index (its design is verified).
    table : tuple of GeometryPoint
        Every solve, in the order: grid, seeds, warm re-solves.
    """

    best: GeometryPoint
    table: tuple[GeometryPoint, ...]

    @property
    def best_params(self) -> dict:
        return dict(self.best.params)

    @property
    def best_design(self) -> PassiveDesign:
        return self.best.design

    def to_json_dict(self) -> dict:
        return {"best": self.best.to_json_dict(),
                "table": [p.to_json_dict() for p in self.table]}

    @classmethod
    def from_json_dict(cls, d: dict) -> GeometrySearchResult:
        return cls(best=GeometryPoint.from_json_dict(d["best"]),
                   table=tuple(GeometryPoint.from_json_dict(p) for p in d["table"]))


def _solve_point(make_plants, params, stage, initial, options) -> GeometryPoint:
    """Worker: build the plants and run the loop; a SynthError becomes a failed point.

    A warm start that is not PR-certified, has a spring the point does not allow or does
    not stabilise these plants (an InvalidInputError of check_initial) is dropped: at the
    "refine" stage the point is then solved from a cold start, at the "warm" stage (whose
    cold solve exists already) it is reported as START_REJECTED. The loop's verdict that
    it found no design (NoDesignError) is NO_DESIGN; any other SynthError, from the plants'
    construction to the design's verification, is TOOL_FAILURE (logged at DEBUG; the
    point's ``error`` says what failed).
    """
    key = tuple(params.items())
    try:
        plants = list(make_plants(dict(params)))
        if initial is not None:
            try:
                initial = check_initial(plants, initial, symmetric=options["symmetric"],
                                        min_decay=options.get("min_decay", MIN_DECAY),
                                        springs=options.get("springs", False),
                                        max_spring=options.get("max_spring"))
            except InvalidInputError as exc:
                if stage != "refine":
                    return GeometryPoint(key, math.inf, None, stage,
                                         f"warm start rejected: {exc}", START_REJECTED)
                initial = None
        design = synthesize(plants, initial=initial, **options)
    except NoDesignError as exc:
        return GeometryPoint(key, math.inf, None, stage, f"{type(exc).__name__}: {exc}",
                             NO_DESIGN)
    except SynthError as exc:
        logger.debug("search point %s (%s): the tool failed: %s: %s", dict(key), stage,
                     type(exc).__name__, exc)
        return GeometryPoint(key, math.inf, None, stage, f"{type(exc).__name__}: {exc}",
                             TOOL_FAILURE)
    return GeometryPoint(key, design.index, design, stage)


#: Version of the checkpoint keys (:func:`_task_key`), part of every key: a point saved under
#: another version's key is never found, so it is solved again instead of misread. 2: the
#: options as canonical JSON values (version 1 used repr(), which numpy abbreviates for
#: arrays of more than 1000 entries and prints differently in numpy 1 and 2).
TASK_KEY_VERSION = 2


def _canonical(value):
    """``value`` as plain JSON values that identify it exactly: numbers as Python floats
    (ints and bools kept), numpy scalars and arrays as Python numbers and nested lists of
    every entry, mappings with string keys, sequences as lists. A float's JSON text is its
    shortest round-trip repr, so two values get the same text iff they are the same double.

    Raises
    ------
    InvalidInputError
        A value with no such form (the message names its type).
    """
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        number = float(value)
        return number if math.isfinite(number) else {"float": repr(number)}  # no inf in JSON
    if isinstance(value, np.ndarray):
        return _canonical(value.tolist())
    if isinstance(value, Mapping):
        return {str(k): _canonical(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_canonical(v) for v in value]
    raise InvalidInputError(f"options: expected numbers, arrays, strings or mappings of "
                            f"them for a checkpoint key, found {type(value).__name__}")


def _task_key(params: dict, stage: str, initial: PassiveCompensator | None,
              options: dict) -> str:
    """A text key that identifies one solve of the search (for the checkpoint): canonical
    JSON (:func:`_canonical`) of the stage, the point, the warm start and the options."""
    start = None if initial is None else [initial.num, initial.den]
    return json.dumps(_canonical({"version": TASK_KEY_VERSION, "stage": stage,
                                  "params": params, "initial": start, "options": options}),
                      sort_keys=True)


class _TaskRunner:
    """Solves lists of (params, stage, initial) tasks through joblib, with the checkpoint.

    A task found in the checkpoint (key: :func:`_task_key`) is not solved again; every
    finished task is written to it at once, so an interrupted search resumes.
    """

    def __init__(self, make_plants, options: dict, checkpoint, parallel: Parallel,
                 point_options=None):
        self.make_plants, self.options = make_plants, options
        self.checkpoint, self.parallel = checkpoint, parallel
        self.point_options = point_options

    def options_at(self, params: dict) -> dict:
        """The loop's options at one point: the common ones and the point's own."""
        if self.point_options is None:
            return self.options
        return {**self.options, **dict(self.point_options(dict(params)))}

    def __call__(self, tasks, progress=None) -> list[GeometryPoint]:
        keys = [_task_key(p, s, init, self.options_at(p)) for p, s, init in tasks]
        saved = {}
        if self.checkpoint is not None:
            saved = {k: GeometryPoint.from_json_dict(self.checkpoint[k]) for k in keys
                     if k in self.checkpoint}
        todo = [(k, task) for k, task in zip(keys, tasks) if k not in saved]
        jobs = (delayed(_solve_point)(self.make_plants, p, s, init, self.options_at(p))
                for _, (p, s, init) in todo)
        done = len(saved)
        if progress is not None and done:
            progress(done, len(tasks))
        results = self.parallel(jobs) if todo else iter(())
        for position, point in enumerate(results):
            key = todo[position][0]
            saved[key] = point
            if self.checkpoint is not None:
                self.checkpoint[key] = point.to_json_dict()
            done += 1
            if progress is not None:
                progress(done, len(tasks))
        return [saved[k] for k in keys]


def _check_grid(grid) -> dict[str, np.ndarray]:
    if not isinstance(grid, Mapping) or not grid:
        raise InvalidInputError(f"grid: expected a non-empty mapping name -> values, got {grid!r}")
    out = {}
    for name, values in grid.items():
        arr = np.unique(np.asarray(values, dtype=float).ravel())
        if arr.size == 0 or not np.all(np.isfinite(arr)):
            raise InvalidInputError(
                f"grid[{name!r}]: expected a non-empty sequence of finite numbers, got {values!r}")
        out[str(name)] = arr
    return out


def best_point(points, where: str) -> GeometryPoint:
    """The solved point of least index among `points` (a search's table, or part of it).

    Parameters
    ----------
    points : sequence of GeometryPoint
        At least one.
    where : str
        What the points are, for the error messages (e.g. ``"search_geometry"``).

    Raises
    ------
    NoDesignError
        No point has a design, each by the synthesis's verdict (NO_DESIGN).
    SynthError
        No point has a design and some failed for numerical reasons (TOOL_FAILURE): a failure
        of the tool, not evidence that no design exists.
    """
    points = tuple(points)
    solved = [p for p in points if p.design is not None]
    if solved:
        return min(solved, key=lambda p: p.index)
    failed = [p for p in points if p.failure == TOOL_FAILURE]
    if failed:
        raise SynthError(f"{where}: no point gave a design, and {len(failed)} of "
                         f"{len(points)} failed for numerical reasons (a failure of the "
                         f"tool, not evidence that no design exists); first: "
                         f"{dict(failed[0].params)}: {failed[0].error}")
    first = next((p for p in points if p.failure == NO_DESIGN), points[0])
    raise NoDesignError(f"{where}: no point gave a design; first verdict: "
                        f"{dict(first.params)}: {first.error}")


def search_geometry(
    make_plants: Callable[[dict], Sequence],
    grid: Mapping[str, Sequence[float]] | None,
    *,
    order: int,
    symmetric: bool = True,
    n_jobs: int = 1,
    progress: Callable[[int, int], None] | None = None,
    checkpoint: MutableMapping[str, dict] | None = None,
    seeds: Sequence[tuple[Mapping[str, float], PassiveCompensator]] = (),
    point_options: Callable[[dict], Mapping] | None = None,
    warm_starts: bool = True,
    **synthesize_options,
) -> GeometrySearchResult:
    """Run the convex-concave loop over a grid of fixed parameters and find the best point.

    Parameters
    ----------
    make_plants : callable(dict) -> sequence of control.StateSpace
        Maps one grid point ({name: value}) to its plant family. It is sent to joblib
        worker processes, so it must be picklable: a module-level function (or a
        functools.partial of one), not a lambda or a closure.
    grid : mapping name -> sequence of float, or None
        The Cartesian grid (values are sorted and de-duplicated). None: no grid, only the
        ``seeds`` are solved (which then must be given).
    order, symmetric : as in :func:`synth.loop.convex_concave.synthesize`.
    n_jobs : int
        joblib processes, nonzero (negative: counted back from the number of cores, as in
        joblib, so -1 is all of them). Default 1: no processes beyond the caller's, on any
        machine; a caller that knows its machine passes more (the studies' ``--jobs``).
    progress : callable(done, total), optional
        Called in the calling process after each solve of a stage.
    seeds : sequence of (params, compensator)
        Extra solves (stage "seed") started from given compensators at given points, for
        example a lower-order design embedded in a higher order: the loop never increases
        the index, so the search then ends no worse than each seed's own index there.
    checkpoint : mutable mapping str -> dict, optional
        Where finished points are kept (``GeometryPoint.to_json_dict``), keyed by the task
        (stage, parameters, warm start, options). A task found there is not solved again, so
        a search interrupted and restarted with the same checkpoint resumes and ends with the
        same result. Use one checkpoint per plant family (``make_plants``): the key does not
        identify the plants. A persistent mapping (e.g. one file per key) makes it survive
        the process.
    point_options : callable(dict) -> mapping, optional
        Options of :func:`synth.loop.convex_concave.synthesize` that depend on the point (for
        example a ``max_spring`` that follows from the geometry), merged over the common
        ones; picklable like ``make_plants``. They are part of each task's checkpoint key.
    warm_starts : bool
        Re-solve each grid point from its best better neighbour's design (default). False
        leaves the grid's cold-start solves as they are: a caller that only needs the
        basin (a refinement warm-starts from the best point anyway) saves those solves.
    **synthesize_options
        Passed to :func:`synth.loop.convex_concave.synthesize` (gamma_rtol, max_iter,
        min_decay, omega, solver_options, springs, max_spring).

    Returns
    -------
    GeometrySearchResult
        The best point (verified design) and the table of every solve.

    Raises
    ------
    InvalidInputError
        Bad grid, order, n_jobs or warm_starts; no grid and no seeds; ``initial`` in the
        options (each point finds its own).
    NoDesignError
        No point gave a design, each by the loop's verdict (the message quotes the first).
    SynthError
        No point gave a design and at least one for a failure of the tool (the message
        quotes the first such failure). With a design somewhere, failed points are only
        recorded in the table (GeometryPoint.failure).
    """
    if grid is None and not seeds:
        raise InvalidInputError("grid: None (no grid) needs seeds to solve, got none")
    values = {} if grid is None else _check_grid(grid)
    order = check_integer(order, "order", minimum=1)
    n_jobs = check_integer(n_jobs, "n_jobs", nonzero=True)
    check_bool(warm_starts, "warm_starts")
    if "initial" in synthesize_options:
        raise InvalidInputError("initial: not accepted by search_geometry (points are started "
                                "from the initial search or from their neighbours)")
    options = {"order": order, "symmetric": symmetric, **synthesize_options}
    names = list(values)
    solver = _TaskRunner(make_plants, options, checkpoint,
                         Parallel(n_jobs=n_jobs, return_as="generator"), point_options)
    shape = tuple(values[n].size for n in names)
    cells = list(itertools.product(*(range(s) for s in shape))) if names else []
    params_of = {c: {n: float(values[n][i]) for n, i in zip(names, c)} for c in cells}
    table = solver([(params_of[c], "grid", None) for c in cells], progress)
    by_cell = dict(zip(cells, table))
    table += solver([({n: float(p[n]) for n in (names or p)}, "seed", comp)
                     for p, comp in seeds], progress)

    # warm start from the best better neighbour (grid distance 1 in one parameter)
    warm_tasks = []
    for c in cells if warm_starts else ():
        own = by_cell[c].index
        neighbours = [by_cell[n] for n in _neighbours(c, shape)]
        better = [p for p in neighbours
                  if p.design is not None and p.index < own * (1 - WARM_START_RTOL)]
        if better:
            source = min(better, key=lambda p: p.index)
            warm_tasks.append((c, source.design.compensator))
    warm = solver([(params_of[c], "warm", init) for c, init in warm_tasks], progress)
    table += warm

    best = best_point(table, "search_geometry")
    logger.info("search_geometry: best %s with index %.6g over %d solves",
                dict(best.params), best.index, len(table))
    return GeometrySearchResult(best=best, table=tuple(table))


def _neighbours(cell: tuple[int, ...], shape: tuple[int, ...]):
    for axis in range(len(cell)):
        for step in (-1, 1):
            j = cell[axis] + step
            if 0 <= j < shape[axis]:
                yield cell[:axis] + (j,) + cell[axis + 1:]


#: The golden ratio's conjugate: each golden-section step keeps this fraction of the bracket.
_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0

#: Points of the coarse scan of each bracket in :func:`refine_geometry`, ends included: a
#: quarter of the bracket apart, half a grid cell when the bracket is the start's two grid
#: neighbours. The loop's index is not unimodal in a geometric parameter (each solve is a
#: local optimum of the loop, and which one depends on its warm start: at r <= 5 m a golden
#: section over the whole chord bracket ended at 1.533 m, index 1.2469, where 1.515 m gives
#: 1.2436), so the golden section runs only inside the basins the scan shows. Five points
#: cost about the solves a golden section saves by starting from a bracket a quarter as wide.
SCAN_POINTS = 5


@dataclass(frozen=True)
class GeometryRefinement:
    """The refined point of :func:`refine_geometry` and how it was found.

    Attributes
    ----------
    best : GeometryPoint
        The best solve (the start point if nothing beat it).
    table : tuple of GeometryPoint
        Every solve of the refinement, in order (stage "refine").
    active : dict name -> str
        For each parameter: "lower" or "upper" if the optimum sits on that bound to the
        resolution (within ``xatol`` of it, or at the scan's end next to it and no worse
        than ``xatol`` further in), "" if it lies inside.
    local_optima : dict name -> tuple of (float, float)
        For each parameter, the local optima its search saw, as (value, index) by
        increasing value: the best solve of each basin of the coarse scan (one for a
        parameter decided on a bound). The index is +inf where no design was found.
    """

    best: GeometryPoint
    table: tuple[GeometryPoint, ...]
    active: dict
    local_optima: dict

    @property
    def best_params(self) -> dict:
        return dict(self.best.params)

    def to_json_dict(self) -> dict:
        return {"best": self.best.to_json_dict(), "table": [p.to_json_dict() for p in self.table],
                "active": dict(self.active),
                "local_optima": {name: [[value, finite_or_none(index)] for value, index in seen]
                                 for name, seen in self.local_optima.items()}}

    @classmethod
    def from_json_dict(cls, d: dict) -> GeometryRefinement:
        return cls(best=GeometryPoint.from_json_dict(d["best"]),
                   table=tuple(GeometryPoint.from_json_dict(p) for p in d["table"]),
                   active={str(k): str(v) for k, v in d["active"].items()},
                   local_optima={str(name): tuple((float(value), number_or(index, math.inf))
                                                  for value, index in seen)
                                 for name, seen in d["local_optima"].items()})


def refine_geometry(
    make_plants: Callable[[dict], Sequence],
    start: GeometryPoint,
    bounds: Mapping[str, tuple[float, float]],
    *,
    xatol: Mapping[str, float],
    order: int,
    symmetric: bool = True,
    brackets: Mapping[str, tuple[float, float]] | None = None,
    checkpoint: MutableMapping[str, dict] | None = None,
    point_options: Callable[[dict], Mapping] | None = None,
    scan_points: int = SCAN_POINTS,
    **synthesize_options,
) -> GeometryRefinement:
    """Refine a solved point by a bounded search in each parameter, warm-started.

    Parameters
    ----------
    make_plants : callable(dict) -> sequence of control.StateSpace
        As in :func:`search_geometry`.
    start : GeometryPoint
        A solved point (with its design), e.g. the best of a grid search.
    bounds : mapping name -> (lower, upper)
        The admissible interval of each parameter that is refined, in the order they are
        refined; parameters of ``start`` not named here stay fixed.
    xatol : mapping name -> float
        Resolution of each parameter (same units).
    brackets : mapping name -> (a, b), optional
        Where to search (inside the bounds; default: the bounds), e.g. the grid
        neighbours of the start.
    order, symmetric : as in :func:`synth.loop.convex_concave.synthesize`.
    checkpoint : mutable mapping, optional
        As in :func:`search_geometry`: every solve is kept and not repeated on a rerun.
    point_options : callable(dict) -> mapping, optional
        As in :func:`search_geometry`.
    scan_points : int
        Points of the coarse scan of each bracket, ends included, >= 2 (``SCAN_POINTS``).
    **synthesize_options
        Passed to :func:`synth.loop.convex_concave.synthesize` (gamma_rtol, max_iter, ...).

    Returns
    -------
    GeometryRefinement
        With the local optima each parameter's search saw.

    Raises
    ------
    InvalidInputError
        A start without a design, a bound or tolerance that does not fit, a parameter
        the start does not have, ``scan_points`` below 2.

    Notes
    -----
    One pass over the parameters, each with the others at the best point so far:

    1. if the best point lies within xatol of a bound, solve at the bound (unless the best
       point is on it: a solve there again, warm-started from its own design, only repeats
       it) and at xatol inside it; if the better of the bound and the best point is no
       worse than inside, the optimum is on the bound to the resolution ("active"), and
       this parameter is done;
    2. otherwise a coarse scan: ``scan_points`` evenly spaced points of the bracket (an end
       on a bound moved xatol inside it, where the bound itself may admit no design), each
       warm-started from the design this parameter's search began with, so that the scan
       compares points on the same footing. The index is not assumed unimodal: every
       local minimum of the scan and the best point so far (a point no worse than its
       neighbours on the scan, an end no worse than its one neighbour) is a basin;
    3. a golden-section search on each basin, between the scan's neighbours of its minimum
       (the bracket's end beyond an end point), to xatol, the best basin first. A basin at
       a scan end next to a bound (the end moved xatol inside it) is first tested xatol
       further in, as in 1.: if that is no better, the basin's optimum is on the bound to
       the resolution ("active") and needs no golden section (on a bridge deck the best
       chord sits just above the chord at which divergence reaches the top design speed,
       where a golden section spent about ten solves closing in on the bound). Each of
       these solves starts from the best design found so far (a cold start if that design
       does not stabilise the new plants).

    The returned point is the best of all solves, so its index is never above the start's,
    and ``local_optima`` lists the best solve of each basin.
    """
    names = list(bounds)
    if start.design is None:
        raise InvalidInputError("start: expected a solved point with a design, got one "
                                f"without ({start.error})")
    params = dict(start.params)
    for name in names:
        lo, hi = (float(v) for v in bounds[name])
        tol = xatol.get(name) if isinstance(xatol, Mapping) else None
        if name not in params:
            raise InvalidInputError(f"bounds: {name!r} is not a parameter of start "
                                    f"({sorted(params)})")
        if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
            raise InvalidInputError(f"bounds[{name!r}]: expected finite lower < upper, "
                                    f"got {bounds[name]!r}")
        if not check_positive(tol, f"xatol[{name!r}]") < hi - lo:
            raise InvalidInputError(f"xatol[{name!r}]: expected a positive number below the "
                                    f"bound width {hi - lo:g}, found {tol!r}")
    scan_points = check_integer(scan_points, "scan_points", minimum=2)
    options = {"order": check_integer(order, "order", minimum=1), "symmetric": symmetric,
               **synthesize_options}
    solver = _TaskRunner(make_plants, options, checkpoint, Parallel(n_jobs=1), point_options)
    best, table, active, local_optima = start, [], {}, {}

    def solve(name: str, value: float, initial: PassiveCompensator | None = None) -> float:
        """The index at ``value`` of ``name`` (the others at the best point), warm-started
        from ``initial`` or else the best design so far."""
        nonlocal best
        task = ({**dict(best.params), name: float(value)}, "refine",
                initial if initial is not None else best.design.compensator)
        point = solver([task])[0]
        table.append(point)
        if point.design is not None and point.index < best.index:
            best = point
        return point.index

    def golden(name: str, a: float, b: float, tol: float) -> list[tuple[float, float]]:
        """The (value, index) solves of a golden-section search of [a, b] to ``tol``."""
        c, d = b - _GOLDEN * (b - a), a + _GOLDEN * (b - a)
        fc, fd = solve(name, c), solve(name, d)
        seen = [(c, fc), (d, fd)]
        while b - a > tol:
            if fc <= fd:
                b, d, fd = d, c, fc
                c = b - _GOLDEN * (b - a)
                fc = solve(name, c)
                seen.append((c, fc))
            else:
                a, c, fc = c, d, fd
                d = a + _GOLDEN * (b - a)
                fd = solve(name, d)
                seen.append((d, fd))
        return seen

    for name in names:
        lo, hi = (float(v) for v in bounds[name])
        tol = float(xatol[name])
        a, b = (float(v) for v in (brackets or {}).get(name, (lo, hi)))
        a, b = max(a, lo), min(b, hi)
        # within xatol, allowing for the rounding of sums such as a bound minus xatol
        # (relative 1e-9: far above a few ulps of the values, far below any resolution)
        def near(u: float, v: float) -> bool:
            return abs(u - v) <= tol * (1 + 1e-9)

        x = dict(best.params)[name]
        edge = lo if near(x, lo) else hi if near(x, hi) else None
        if edge is not None:
            inside = edge + tol if edge == lo else edge - tol
            # a best point on the bound itself is solved there already: its index stands
            at_edge = best.index if x == edge else min(best.index, solve(name, edge))
            if at_edge <= solve(name, inside):
                active[name] = "lower" if edge == lo else "upper"
                local_optima[name] = ((edge, at_edge),)
                continue
        # 2. the coarse scan, every point from the same warm start
        first, x = best.design.compensator, dict(best.params)[name]   # 1. may have moved it
        scan = {x: best.index} if a <= x <= b else {}
        moved = (near(a, lo), near(b, hi))           # an end on a bound goes xatol inside
        ends = (a + tol if moved[0] else a, b - tol if moved[1] else b)
        for value in np.linspace(*ends, scan_points):
            if not any(near(value, v) for v in scan):
                scan[float(value)] = solve(name, value, first)
        values = sorted(scan)
        indices = [scan[v] for v in values]
        last = len(values) - 1
        basins = sorted((i for i in range(len(values)) if math.isfinite(indices[i])
                         and indices[i] <= min(indices[max(i - 1, 0)], indices[min(i + 1, last)])),
                        key=lambda i: indices[i])
        # 3. a golden section in each basin, the best first
        optima, on_bound = [], {}
        for i in basins:
            side = "lower" if i == 0 and moved[0] else "upper" if i == last and moved[1] else ""
            if side and indices[i] <= solve(name, values[i] + (tol if i == 0 else -tol)):
                optima.append((values[i], indices[i]))         # on the bound (Notes, 3.)
                on_bound[values[i]] = side
                continue
            left, right = values[i - 1] if i > 0 else a, values[i + 1] if i < last else b
            seen = [(values[i], indices[i])] + golden(name, left, right, tol)
            optima.append(min(seen, key=lambda p: p[1]))
        local_optima[name] = tuple(sorted(optima))
        x = dict(best.params)[name]
        active[name] = on_bound.get(x) or (
            "lower" if near(x, lo) else "upper" if near(x, hi) else "")
    logger.info("refine_geometry: %s -> %s, index %.6g -> %.6g over %d solves",
                dict(start.params), dict(best.params), start.index, best.index, len(table))
    return GeometryRefinement(best=best, table=tuple(table), active=active,
                              local_optima=local_optima)
