"""Sweeps on a dask.distributed cluster (--scheduler): the same design as the local
processes, no saved point sent again, and one-line errors for bad --jobs and schedulers."""

import json
import os
import re
import shutil
from collections import Counter

import distributed
import numpy as np
import pytest

from studies import common, first_order, reproduce

#: Relative tolerance of cluster versus local numbers: the same solves of the same code on
#: the same machine, only in other processes, so they agree to rounding.
SAME_RTOL = 1e-12


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as cluster:
        yield cluster


#: The functions whose calls on the cluster's workers are counted: one design point's
#: solve (grid points, and the refinements' points inside `_refine`) and one bound's
#: refinement driver.
COUNTED = ("synth.loop.geometry._solve_point", "studies.passive_design.search._refine")


@pytest.fixture(scope="module")
def watcher(cluster):
    """A second client of the cluster that counts the calls of each COUNTED function in its
    workers: through Client.run each worker replaces the function in its module by a
    wrapper that counts into ``dask_worker.counted_calls`` (the sweeps send the function by
    module and name, so the worker calls the wrapper); `_worker_calls` reads the counts."""
    def install(names, dask_worker):
        import collections
        import functools
        import importlib

        dask_worker.counted_calls = collections.Counter()
        for name in names:
            module_name, function_name = name.rsplit(".", 1)
            module = importlib.import_module(module_name)
            original = getattr(module, function_name)

            @functools.wraps(original)
            def counted(*args, _original=original, _name=function_name, **kwargs):
                dask_worker.counted_calls[_name] += 1
                return _original(*args, **kwargs)
            setattr(module, function_name, counted)

    with distributed.Client(cluster.scheduler_address, set_as_default=False) as client:
        client.run(install, COUNTED)
        yield client


def _worker_calls(client) -> Counter:
    """Calls so far of each COUNTED function (by its own name), summed over the workers."""
    total = Counter()
    for counts in client.run(lambda dask_worker: dict(dask_worker.counted_calls)).values():
        total.update(counts)
    return total


def _run_counting(client, out, *extra) -> tuple[dict, Counter]:
    """(result, calls on the cluster per COUNTED function) of a quick run with ``extra``."""
    before = _worker_calls(client)
    result = _run(out, *extra)
    calls = _worker_calls(client)
    calls.subtract(before)
    return result, +calls


def _run(out, *extra):
    with pytest.MonkeyPatch.context() as patch:
        patch.delenv(common.SCHEDULER_VARIABLE, raising=False)
        assert first_order.main(["--out", str(out), "--quick", *extra]) == 0
    return json.loads((out / "result.json").read_text())


@pytest.fixture
def local(first_order_quick):
    """The quick study in local processes (the session's: its default --jobs 2)."""
    return first_order_quick[1]


@pytest.fixture(scope="module")
def on_cluster(tmp_path_factory, cluster, watcher):
    out = tmp_path_factory.mktemp("cluster")
    result, calls = _run_counting(watcher, out, "--scheduler", cluster.scheduler_address)
    return out, result, calls


def _design_numbers(result) -> list:
    """Per radius bound: index, chord, r and every compensator coefficient, in order."""
    numbers = []
    for entry in result["by_radius_bound"]:
        numbers += [entry["evaluation"]["index"], entry["flap_chord"], entry["pinion_radius"]]
        for name in ("num", "den"):
            numbers += np.ravel(entry["compensator"][name]).tolist()
    return numbers


def _point_files(out) -> set:
    return {p.relative_to(out) for p in (out / "points").rglob("*.json")}


def test_cluster_run_gives_the_local_design(local, on_cluster):
    _, result, calls = on_cluster
    assert calls["_solve_point"] > 0 and calls["_refine"] == 2   # the sweeps ran there
    assert [e["pinion_radius_bound"] for e in result["by_radius_bound"]] == [
        e["pinion_radius_bound"] for e in local["by_radius_bound"]]
    np.testing.assert_allclose(_design_numbers(result), _design_numbers(local),
                               rtol=SAME_RTOL, atol=0)


def test_rerun_on_the_cluster_submits_no_saved_point(tmp_path, cluster, watcher, on_cluster):
    """With every point saved, no solve reaches the cluster: only the two refinement drivers
    (one per radius bound) run there, and they find all their points saved."""
    first, result, _ = on_cluster
    out = tmp_path / "again"
    shutil.copytree(first / "points", out / "points")
    before = _point_files(out)
    again, calls = _run_counting(watcher, out, "--scheduler", cluster.scheduler_address)
    assert calls == Counter({"_refine": 2})
    assert _point_files(out) == before
    assert _design_numbers(again) == _design_numbers(result)


@pytest.mark.parametrize("jobs", ["0", "x", "-2", "1.5"])
def test_bad_jobs_is_one_line(tmp_path, one_error_line, jobs):
    with pytest.raises(SystemExit) as exit_:
        first_order.main(["--out", str(tmp_path), "--quick", "--jobs", jobs])
    assert exit_.value.code == 2
    one_error_line(rf"argument --jobs: expected an integer >= 1 or -1.*got '{jobs}'")


@pytest.mark.parametrize("use_variable", [False, True])
def test_unreachable_scheduler_is_one_line(tmp_path, one_error_line, monkeypatch,
                                           use_variable):
    """Nothing listens on port 1 of the loopback; the address comes from --scheduler or
    from BRIDGEFLAP_SCHEDULER, and the error names it after the connection timeout (a
    wait that ignored the timeout would hang until the suite's per-test timeout)."""
    address = "tcp://127.0.0.1:1"
    monkeypatch.setattr(common, "SCHEDULER_CONNECT_TIMEOUT", 1.0)
    monkeypatch.delenv(common.SCHEDULER_VARIABLE, raising=False)
    argv = ["--out", str(tmp_path), "--quick"]
    if use_variable:
        monkeypatch.setenv(common.SCHEDULER_VARIABLE, address)
    else:
        argv += ["--scheduler", address]
    assert first_order.main(argv) == 2
    one_error_line(rf"cannot connect to the dask scheduler '{re.escape(address)}' "
                   r"within 1 s")
    assert not (tmp_path / "result.json").exists()


def test_malformed_scheduler_address_is_one_line(tmp_path, one_error_line):
    assert first_order.main(["--out", str(tmp_path), "--quick", "--scheduler", "nonsense"]) == 2
    one_error_line(r"dask scheduler 'nonsense'.*missing port")


def test_scheduler_without_workers_is_one_line(tmp_path, one_error_line, monkeypatch):
    """A scheduler whose wait for a first worker times out: one line naming the address.
    The client is a stand-in whose wait times out: real clients created and closed in
    quick succession in one test process (after the malformed-address test) trip a race
    in distributed's loop runner (an AssertionError, or a hang on close, in fresh CI runs)."""
    class WorkerlessClient:
        def __init__(self, address, **kwargs):
            self.address = address

        def wait_for_workers(self, n_workers, timeout=None):
            raise TimeoutError(f"only 0/{n_workers} workers arrived after {timeout}")

        def close(self):
            pass

    monkeypatch.setattr(distributed, "Client", WorkerlessClient)
    monkeypatch.setattr(common, "SCHEDULER_WORKER_TIMEOUT", 1.0)
    address = "tcp://127.0.0.1:8786"
    assert first_order.main(["--out", str(tmp_path), "--quick", "--scheduler", address]) == 2
    one_error_line(rf"dask scheduler '{re.escape(address)}' has no worker after 1 s")


def test_without_a_scheduler_nothing_changes():
    import joblib

    before = joblib.parallel.get_active_backend()[0]
    with common.sweep_backend(None) as client:
        assert client is None
        assert type(joblib.parallel.get_active_backend()[0]) is type(before)


def test_main_job_runs_its_studies_beside_the_designs_on_the_cluster(watcher):
    """studies.reproduce's studies beside the designs go to the cluster's workers (not to a
    local process) when a scheduler is given. (The module's client: a second one in this
    process once failed to start its IO loop within distributed's 10 s on a loaded machine.)"""
    workers = set(watcher.run(os.getpid).values())
    with reproduce._beside_designs(reproduce.Config(), watcher) as submit:
        assert submit(os.getpid).result() in workers
