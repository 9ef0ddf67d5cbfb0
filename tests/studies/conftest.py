"""Shared checks of the studies' tests, and the quick runs that several test files read.

Each session fixture runs its quick study once for the whole test session (the main job in
quick mode takes about 25 s, the first-order study about 8 s), so the tests that read it
must not change its folder: a test that changes files copies them into its own tmp_path.
"""

import json
import os
import re
import subprocess
import sys

import pytest

from studies import common, first_order, reproduce
from studies.records import RESULT_TYPES, read_result


@pytest.fixture
def one_error_line(capsys):
    """check(match): what a CLI printed on stderr is one line ``error: ...`` (no traceback)
    matching the regular expression ``match``."""
    def check(match):
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("error: "), err
        assert "Traceback" not in err[0]
        assert re.search(match, err[0]), err[0]
    return check


@pytest.fixture(scope="session")
def first_order_quick(tmp_path_factory):
    """(DIR, result.json as a dict) of ``python -m studies.first_order --out DIR --quick``
    (local processes: a BRIDGEFLAP_SCHEDULER of the environment is ignored)."""
    out = tmp_path_factory.mktemp("first_order_quick")
    with pytest.MonkeyPatch.context() as patch:
        patch.delenv(common.SCHEDULER_VARIABLE, raising=False)
        assert first_order.main(["--out", str(out), "--quick"]) == 0
    return out, json.loads((out / "result.json").read_text())


@pytest.fixture(scope="session")
def main_job_quick(tmp_path_factory):
    """(DIR, the finished process) of the README's first command in quick mode, ``python -m
    studies.reproduce --out DIR --quick``, run as a user runs it: its own process, stdout
    and stderr captured as text, local processes (BRIDGEFLAP_SCHEDULER removed)."""
    out = tmp_path_factory.mktemp("main_job_quick")
    env = {k: v for k, v in os.environ.items() if k != common.SCHEDULER_VARIABLE}
    done = subprocess.run([sys.executable, "-m", "studies.reproduce", "--out", str(out),
                           "--quick"], capture_output=True, text=True, env=env)
    assert done.returncode == 0, done.stderr
    return out, done


@pytest.fixture(scope="session")
def main_job_quick_result(main_job_quick) -> reproduce.Result:
    """The results of `main_job_quick`, read back from its folder through their records
    (studies.records.read_result; no cost benchmark in quick mode)."""
    out, _ = main_job_quick
    studies = ("open_loop", "baseline", "first_order", "second_order", "frontier",
               "buffeting", "limits", "mounting")
    return reproduce.Result(cost=None, **{
        study: read_result(RESULT_TYPES[study], out / study / "result.json")
        for study in studies})
