"""Sweeps on a dask.distributed cluster (--scheduler): the same design as the local
processes, no saved point sent again, and one-line errors for bad --jobs and schedulers."""

import json
import re
import shutil
import time
from collections import Counter

import distributed
import numpy as np
import pytest

from studies import common, first_order

#: Relative tolerance of cluster versus local numbers: the same solves of the same code on
#: the same machine, only in other processes, so they agree to rounding.
SAME_RTOL = 1e-12


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as cluster:
        yield cluster


@pytest.fixture(scope="module")
def watcher(cluster):
    """A second client of the cluster, to see which tasks the study's own client submits."""
    with distributed.Client(cluster.scheduler_address, set_as_default=False) as client:
        yield client


def _calls(stream) -> Counter:
    """Calls run on the cluster per function, from the keys of joblib's batches
    ("batch_of_<function>_<calls>_calls-<uuid>")."""
    calls = Counter()
    for record in stream.data:
        match = re.fullmatch(r"(?:mixed_)?batch_of_(\w+)_(\d+)_calls-[0-9a-f]+", record["key"])
        assert match, record["key"]
        calls[match[1]] += int(match[2])
    return calls


def _run(out, *extra):
    with pytest.MonkeyPatch.context() as patch:
        patch.delenv(common.SCHEDULER_VARIABLE, raising=False)
        assert first_order.main(["--out", str(out), "--quick", *extra]) == 0
    return json.loads((out / "result.json").read_text())


@pytest.fixture(scope="module")
def local(tmp_path_factory):
    return _run(tmp_path_factory.mktemp("local"), "--jobs", "2")


@pytest.fixture(scope="module")
def on_cluster(tmp_path_factory, cluster, watcher):
    out = tmp_path_factory.mktemp("cluster")
    with distributed.get_task_stream(watcher) as stream:
        result = _run(out, "--scheduler", cluster.scheduler_address)
    return out, result, _calls(stream)


def _design_numbers(result) -> list:
    """Per radius bound: index, chord, r and every compensator coefficient, in order."""
    numbers = []
    for entry in result["by_radius_bound"]:
        numbers += [entry["index"], entry["flap_chord"], entry["pinion_radius"]]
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
    with distributed.get_task_stream(watcher) as stream:
        again = _run(out, "--scheduler", cluster.scheduler_address)
    assert _calls(stream) == Counter({"_refine": 2})
    assert _point_files(out) == before
    assert _design_numbers(again) == _design_numbers(result)


@pytest.mark.parametrize("jobs", ["0", "x", "-2", "1.5"])
def test_bad_jobs_is_one_line(tmp_path, one_error_line, jobs):
    with pytest.raises(SystemExit) as exit_:
        first_order.main(["--out", str(tmp_path), "--quick", "--jobs", jobs])
    assert exit_.value.code == 2
    one_error_line(rf"argument --jobs: expected an integer >= 1 or -1.*got '{jobs}'")


@pytest.mark.parametrize("use_variable", [False, True])
def test_unreachable_scheduler_is_one_line_and_quick(tmp_path, one_error_line, monkeypatch,
                                                     use_variable):
    """Nothing listens on port 1 of the loopback; the address comes from --scheduler or
    from BRIDGEFLAP_SCHEDULER, and the error names it after the connection timeout."""
    address = "tcp://127.0.0.1:1"
    monkeypatch.setattr(common, "SCHEDULER_CONNECT_TIMEOUT", 1.0)
    monkeypatch.delenv(common.SCHEDULER_VARIABLE, raising=False)
    argv = ["--out", str(tmp_path), "--quick"]
    if use_variable:
        monkeypatch.setenv(common.SCHEDULER_VARIABLE, address)
    else:
        argv += ["--scheduler", address]
    start = time.perf_counter()
    assert first_order.main(argv) == 2
    assert time.perf_counter() - start < 10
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
