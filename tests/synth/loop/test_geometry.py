"""Tests of synth/loop/geometry.py (parallel search over fixed parameters)."""

from __future__ import annotations

import json
import math

import control
import numpy as np
import pytest

from synth.examples import mass_spring_chain
from synth.exceptions import InvalidInputError, SynthError
from synth.certify.design import NORM_RTOL
from synth.certify.norms import HINF_RTOL, hinf_norm_hamiltonian, sensitivity_norms
from synth.certify.positive_real import Certificate, certify_compensator, certify_positive_real
from synth.loop.geometry import (WARM_START_RTOL, GeometryPoint, GeometryRefinement,
                                 GeometrySearchResult, refine_geometry, search_geometry)


def chain_family(params: dict) -> list:
    """Module level, hence picklable: a 2-mass SISO family whose worst damping and
    coupling stiffness are the 'geometry' (damping falls to params['damping'])."""
    return [mass_spring_chain(2, damping, stiffness=[1.0, params["stiffness"]])
            for damping in np.linspace(0.02, params["damping"], 3)]


def unstabilisable(params: dict) -> list:
    import control
    return [control.ss([[1.0]], [[1.0]], [[-1.0]], [[0.0]])]


GRID = {"damping": [-0.04, -0.01], "stiffness": [0.7, 1.0]}


@pytest.fixture(scope="module")
def search() -> tuple[GeometrySearchResult, list]:
    seen = []
    out = search_geometry(chain_family, GRID, order=1, n_jobs=2,
                          progress=lambda done, total: seen.append((done, total)))
    return out, seen


@pytest.fixture(scope="module")
def result(search) -> GeometrySearchResult:
    return search[0]


def test_every_grid_point_is_in_the_table(result):
    grid_points = [p for p in result.table if p.stage == "grid"]
    assert sorted(tuple(v for _, v in p.params) for p in grid_points) == sorted(
        (d, k) for d in GRID["damping"] for k in GRID["stiffness"])
    assert all(p.design is not None for p in grid_points)


def test_best_design_passes_checks_made_here(result):
    """The best point's design re-checked without the search's own records: a fresh
    certificate, closed-loop eigenvalues of a python-control feedback loop built here, and
    each plant's norm by the Hamiltonian method; their maximum is the reported index, and no
    solved point of the table has a lower recomputed index."""
    def index_of(point):
        comp = point.design.compensator
        plants = chain_family(dict(point.params))
        norms = []
        for plant in plants:
            identity = control.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.eye(1))
            loop = control.feedback(identity, plant * comp.to_statespace())
            assert np.linalg.eigvals(loop.A).real.max() < 0
            norms.append(hinf_norm_hamiltonian(loop)[0])
        return max(norms)

    assert all(c.passed for c in certify_compensator(result.best_design.compensator))
    best = index_of(result.best)
    # two norm methods on two realisations: the agreement the design demands (NORM_RTOL),
    # each within HINF_RTOL or 2 HAMILTONIAN_RTOL of the norm
    assert best == pytest.approx(result.best.index, rel=NORM_RTOL)
    solved = [p for p in result.table if p.design is not None]
    assert all(best <= index_of(p) * (1 + NORM_RTOL) for p in solved)


def test_best_is_where_the_physics_says(result):
    # less negative damping is easier: the best point has the mildest damping
    assert result.best_params["damping"] >= -0.025


def valley_family(params: dict) -> list:
    """The worst member's damping is -0.01 - 0.05 |p - 0.3|: the best p is 0.3 exactly."""
    worst = -0.01 - 0.05 * abs(params["p"] - 0.3)
    return [mass_spring_chain(2, damping, stiffness=[1.0, 0.8])
            for damping in np.linspace(0.02, worst, 3)]


@pytest.fixture(scope="module")
def valley_start() -> GeometryPoint:
    return search_geometry(valley_family, {"p": [0.0]}, order=1, n_jobs=1).best


def test_refinement_finds_an_interior_optimum(valley_start):
    out = refine_geometry(valley_family, valley_start, {"p": (-0.5, 1.0)}, xatol={"p": 1e-3},
                          order=1)
    # found to xatol (1e-3): the index is a V in p, smooth on either side, with slopes ~5e-3
    # per unit p near 0.3, far from flat; 5e-3 leaves five xatol
    assert abs(out.best_params["p"] - 0.3) < 5e-3
    assert out.active == {"p": ""}
    assert out.best.index < valley_start.index
    assert all(-0.5 <= dict(p.params)["p"] <= 1.0 for p in out.table)
    assert all(p.stage == "refine" for p in out.table)


def two_valley_family(params: dict) -> list:
    """The worst member's damping is -0.01 - 0.05 d(p), d(p) = min(|p + 0.35|, |p - 0.4| +
    0.02): a deep valley at p = -0.35 and a shallower one at p = 0.4 (0.02 x 0.05 = 1e-3 less
    damping at its bottom), not unimodal on [-0.5, 1]."""
    p = params["p"]
    worst = -0.01 - 0.05 * min(abs(p + 0.35), abs(p - 0.4) + 0.02)
    return [mass_spring_chain(2, damping, stiffness=[1.0, 0.8])
            for damping in np.linspace(0.02, worst, 3)]


def test_refinement_does_not_trust_unimodality():
    """From p = 0 on [-0.5, 1], a golden section alone goes to the shallow valley: its first
    points, 0.073 and 0.427, are 0.347 and 0.047 from a valley bottom (d above), so it keeps
    [0.073, 1]. The coarse scan (-0.499, -0.124, 0.25, 0.624, 0.999 and the start) sees both
    basins, the golden sections find both bottoms, and the best is the deep one."""
    start = search_geometry(two_valley_family, {"p": [0.0]}, order=1, n_jobs=1).best
    out = refine_geometry(two_valley_family, start, {"p": (-0.5, 1.0)}, xatol={"p": 1e-3},
                          order=1)
    optima = out.local_optima["p"]
    assert len(optima) == 2
    # each basin's bottom to a few xatol (the index is a V in d(p) with slopes ~5e-3 per
    # unit p, as in the one-valley family)
    assert abs(optima[0][0] + 0.35) < 5e-3 and abs(optima[1][0] - 0.4) < 5e-3
    assert optima[0][1] < optima[1][1]                       # the deep one is better
    assert out.best.index == optima[0][1] and abs(out.best_params["p"] + 0.35) < 5e-3
    # the result reads back from its JSON
    assert GeometryRefinement.from_json_dict(out.to_json_dict()).local_optima == out.local_optima
    one = refine_geometry(two_valley_family, start, {"p": (-0.5, 1.0)}, xatol={"p": 1e-3},
                          order=1, scan_points=2)
    # two scan points (the bracket's ends) and the start: only the lower end is a basin
    # (0.149 from a bottom, the start 0.35), so even the coarsest scan finds the deep valley
    assert abs(one.best_params["p"] + 0.35) < 5e-3


def test_a_scan_basin_on_a_bound_is_tested_once_not_golden_sectioned():
    """Optimum 0.3 below the bounds [0.35, 1], start 0.7 inside: the scan's lowest point,
    moved xatol inside the lower bound (0.351), is its best; one solve xatol further in
    (0.352) is worse, so the optimum is on the bound to the resolution, with no golden
    section (the scan's five points, then the one test)."""
    start = search_geometry(valley_family, {"p": [0.7]}, order=1, n_jobs=1).best
    out = refine_geometry(valley_family, start, {"p": (0.35, 1.0)}, xatol={"p": 1e-3},
                          order=1)
    solved = [dict(p.params)["p"] for p in out.table]
    # the points are sums and linspace values of exact binary inputs: 1e-12 is far above
    # their rounding (a few ulps of 1)
    assert len(solved) == 6 and solved[-1] == pytest.approx(0.352, abs=1e-12)
    assert out.active == {"p": "lower"}
    assert out.best_params["p"] == pytest.approx(0.351, abs=1e-12)
    assert out.local_optima["p"] == ((out.best_params["p"], out.best.index),)


def test_refinement_stops_at_an_active_bound(valley_start):
    """With the optimum 0.3 outside the bounds [-0.5, 0] and the start on the upper bound,
    the bound is shown active with one solve, xatol inside it: the start itself, solved
    on the bound already, is not solved again."""
    out = refine_geometry(valley_family, valley_start, {"p": (-0.5, 0.0)}, xatol={"p": 1e-3},
                          order=1)
    assert out.active == {"p": "upper"}
    assert [dict(p.params)["p"] for p in out.table] == [-1e-3]
    assert out.best_params["p"] == 0.0
    assert out.local_optima == {"p": ((0.0, valley_start.index),)}


def test_refinement_of_a_start_near_a_bound_solves_on_the_bound(valley_start):
    """A start within xatol of the bound but not on it: the bound is solved (and xatol
    inside it), the bound being no worse than inside it here."""
    out = refine_geometry(valley_family, valley_start, {"p": (-0.5, 0.0005)},
                          xatol={"p": 1e-3}, order=1)
    assert [dict(p.params)["p"] for p in out.table] == [0.0005, 0.0005 - 1e-3]
    assert out.active == {"p": "upper"}


@pytest.mark.parametrize("bounds, xatol, match", [
    ({"q": (0.0, 1.0)}, {"q": 0.1}, "'q' is not a parameter"),
    ({"p": (1.0, 0.0)}, {"p": 0.1}, r"bounds\['p'\]: expected finite lower < upper"),
    ({"p": (0.0, 1.0)}, {"p": 2.0}, r"xatol\['p'\]: expected a positive number"),
    ({"p": (0.0, 1.0)}, {}, r"xatol\['p'\]"),
])
def test_refinement_rejects_bad_bounds(valley_start, bounds, xatol, match):
    with pytest.raises(InvalidInputError, match=match):
        refine_geometry(valley_family, valley_start, bounds, xatol=xatol, order=1)


def test_warm_starts_begin_at_the_best_better_neighbour_and_improve_on_it(result):
    """Each warm re-solve starts from the best neighbour (one grid step in one parameter)
    that beats the point's own cold solve (a start that does not stabilise this point's
    plants is reported as a failed point); recomputed here, that neighbour's compensator
    on this point's plants has the re-solve's starting index, and the re-solve ends no
    worse than it."""
    cold = {tuple(v for _, v in p.params): p for p in result.table if p.stage == "grid"}
    axes = [sorted(GRID["damping"]), sorted(GRID["stiffness"])]
    warm = [p for p in result.table if p.stage == "warm" and p.design is not None]
    assert warm
    for point in warm:
        key = tuple(v for _, v in point.params)
        neighbours = []
        for axis in range(2):
            i = axes[axis].index(key[axis])
            for j in (i - 1, i + 1):
                if 0 <= j < len(axes[axis]):
                    other = list(key)
                    other[axis] = axes[axis][j]
                    neighbours.append(cold[tuple(other)])
        # the library's rule for a better neighbour, so that the same source is found
        better = [n for n in neighbours if n.index < cold[key].index * (1 - WARM_START_RTOL)]
        source = min(better, key=lambda n: n.index)
        start, _ = sensitivity_norms(chain_family(dict(point.params)),
                                     source.design.compensator)
        # one compensator's norm by two hinf_norm paths (HINF_RTOL each), after the loop's
        # parametrisation round trip (rounding): within NORM_RTOL; the loop never increases
        # gamma, up to the same HINF_RTOL between its norms and verify_design's
        assert point.design.gamma_history[0] == pytest.approx(start.max(), rel=NORM_RTOL)
        assert point.index <= start.max() * (1 + HINF_RTOL)


def test_progress_reports_each_solve(search):
    result, seen = search
    assert seen[:4] == [(1, 4), (2, 4), (3, 4), (4, 4)]
    assert len(seen) == len(result.table)


def test_json_round_trip(result):
    back = GeometrySearchResult.from_json_dict(json.loads(json.dumps(result.to_json_dict())))
    # exact: JSON keeps doubles exactly
    assert back.best_params == result.best_params
    assert back.best.index == result.best.index
    assert len(back.table) == len(result.table)


def test_serial_and_parallel_agree(result):
    serial = search_geometry(chain_family, GRID, order=1, n_jobs=1)
    grid_points = {p.params: p.index for p in result.table if p.stage == "grid"}
    for p in serial.table:
        if p.stage == "grid":
            # the same computation in another process: equal unless BLAS's reduction order
            # changes with the worker's thread count, which moves the loop's Clarabel solves
            # by rounding times their conditioning, up to their 1e-8 tolerances: NORM_RTOL
            assert p.index == pytest.approx(grid_points[p.params], rel=NORM_RTOL)


def test_without_warm_starts_the_grid_is_its_cold_solves(result):
    """warm_starts=False: the table is the grid's cold solves alone, each the same solve as
    in the search with warm starts (serial here, parallel there: NORM_RTOL, as above)."""
    cold = search_geometry(chain_family, GRID, order=1, n_jobs=1, warm_starts=False)
    assert [p.stage for p in cold.table] == ["grid"] * 4
    grid_points = {p.params: p.index for p in result.table if p.stage == "grid"}
    for p in cold.table:
        assert p.index == pytest.approx(grid_points[p.params], rel=NORM_RTOL)
    assert any(p.stage == "warm" for p in result.table)   # the default re-solves some
    with pytest.raises(InvalidInputError, match="warm_starts: expected a bool"):
        search_geometry(chain_family, GRID, order=1, warm_starts="no")


def test_no_design_anywhere_raises():
    with pytest.raises(SynthError, match="no point gave a design"):
        search_geometry(unstabilisable, {"a": [1.0]}, order=1, n_jobs=1)


@pytest.mark.parametrize("grid, kwargs, match", [
    ({}, {}, "grid: expected a non-empty mapping"),
    ({"a": []}, {}, r"grid\['a'\]: expected a non-empty sequence"),
    ({"a": [1.0, np.nan]}, {}, r"grid\['a'\]: expected a non-empty sequence"),
    ({"a": [1.0]}, {"n_jobs": 0}, "n_jobs: expected a nonzero integer"),
    ({"a": [1.0]}, {"initial": None}, "initial: not accepted"),
])
def test_bad_input_rejected(grid, kwargs, match):
    with pytest.raises(InvalidInputError, match=match):
        search_geometry(chain_family, grid, order=1, **kwargs)


def test_checkpoint_resumes_without_solving_again(result):
    """Solved points go into the checkpoint; a rerun reads them instead of solving."""
    store: dict = {}
    first = search_geometry(chain_family, GRID, order=1, n_jobs=1, checkpoint=store)
    assert len(store) == len(first.table)
    # exact: the same computations as the fixture's (serial here, two processes there)
    assert [p.index for p in first.table] == [p.index for p in result.table]
    # Mark one stored grid point: a rerun that solved it again could not return the mark.
    key = next(k for k, v in store.items() if json.loads(k)["stage"] == "grid")
    marked = dict(store[key], error="from the checkpoint")
    store[key] = marked
    calls = []
    again = search_geometry(chain_family, GRID, order=1, n_jobs=1, checkpoint=store,
                            progress=lambda done, total: calls.append((done, total)))
    assert [p.to_json_dict() for p in again.table if p.error != "from the checkpoint"] == \
        [p.to_json_dict() for p in first.table if p.to_json_dict()["params"]
         != marked["params"] or p.stage != "grid"]
    assert any(p.error == "from the checkpoint" for p in again.table)
    assert again.best.index == first.best.index


def test_seed_from_a_lower_order_design_is_no_worse(result):
    """A second-order search seeded with the first-order best ends no worse than it."""
    first = result.best
    second = search_geometry(chain_family, GRID, order=2, n_jobs=2,
                             seeds=[(dict(first.params), first.design.compensator)])
    seeded = [p for p in second.table if p.stage == "seed"]
    assert len(seeded) == 1 and seeded[0].design is not None
    assert seeded[0].design.compensator.order == 2
    # the seeded loop starts at first's compensator (embedded in order 2) and never
    # increases gamma; the indices are hinf_norm values, each to HINF_RTOL
    assert seeded[0].index <= first.index * (1 + HINF_RTOL)
    assert second.best.index <= first.index * (1 + HINF_RTOL)


def test_non_finite_numbers_round_trip_through_strict_json():
    """A failed point's index inf, a certificate's uncomputed LMI margin nan: null in JSON
    (which strict json.dumps accepts) and the same values read back."""
    point = GeometryPoint((("p", 0.5),), math.inf, None, "grid", "no design")
    data = json.loads(json.dumps(point.to_json_dict(), allow_nan=False))
    assert data["index"] is None
    assert GeometryPoint.from_json_dict(data).index == math.inf
    certificate = certify_positive_real((1.0, 2.0), (1.0, 1.0), lmi=False)
    assert math.isnan(certificate.lmi_margin)
    data = json.loads(json.dumps(certificate.to_json_dict(), allow_nan=False))
    assert data["lmi_margin"] is None
    assert math.isnan(Certificate.from_json_dict(data).lmi_margin)


def test_no_grid_solves_only_the_seeds(result):
    """grid=None: the seeds are the whole search (one solve each, stage "seed")."""
    first = result.best
    seeded = search_geometry(chain_family, None, order=2, n_jobs=1,
                             seeds=[(dict(first.params), first.design.compensator)])
    assert [p.stage for p in seeded.table] == ["seed"]
    assert dict(seeded.best.params) == dict(first.params)
    assert seeded.best.design.compensator.order == 2
    assert seeded.best.index <= first.index * (1 + HINF_RTOL)  # as above


def test_no_grid_and_no_seeds_is_rejected():
    with pytest.raises(InvalidInputError, match="grid: None .* needs seeds"):
        search_geometry(chain_family, None, order=1)
