"""The studies the main job runs beside its design studies (studies.reproduce._beside_designs):
in one process of their own with BLAS on one thread, or in this process with --jobs 1; their
errors reach the caller, and leaving early abandons what is still running."""

import os
import time

import pytest

from studies import reproduce


def _environment(names):
    return {name: os.environ.get(name) for name in names}


def test_beside_studies_run_in_one_other_process_with_blas_on_one_thread():
    with reproduce._beside_designs(reproduce.Config(n_jobs=2)) as submit:
        first, second = submit(os.getpid), submit(os.getpid)
        environment = submit(_environment, sorted(reproduce.ONE_THREAD)).result()
        assert first.result() == second.result() != os.getpid()
    assert environment == reproduce.ONE_THREAD


def test_with_one_job_the_beside_studies_run_here_at_once():
    with reproduce._beside_designs(reproduce.Config(n_jobs=1)) as submit:
        future = submit(os.getpid)
        assert future.done() and future.result() == os.getpid()


def test_an_error_beside_the_designs_reaches_the_caller():
    with reproduce._beside_designs(reproduce.Config(n_jobs=2)) as submit:
        future = submit(int, "not a number")
        with pytest.raises(ValueError, match="not a number"):
            future.result()


def test_leaving_early_abandons_the_work_still_running():
    """An error in the design studies must not wait for the studies beside them: the
    process is killed on leaving (a hang here is failed by pytest-timeout)."""
    with pytest.raises(RuntimeError, match="design failed"):
        with reproduce._beside_designs(reproduce.Config(n_jobs=2)) as submit:
            pending = submit(time.sleep, 3600)
            raise RuntimeError("design failed")
    with pytest.raises(Exception) as abandoned:
        pending.result(timeout=60)
    assert not isinstance(abandoned.value, TimeoutError)
