"""Shared checks of the studies' tests."""

import re

import pytest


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
