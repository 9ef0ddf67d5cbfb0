"""Every shipped deck (models.shipped_decks, so a deck added later is included) through every study
CLI that takes ``--deck`` (found from the CLIs' own --help, so a study added later is
included too), in its quick form where it has one (issue 18 item 7: the README's anchored
deck ended in an error).

The open loop on each deck is in the default suite: the five default tests took 5.6 s in all
on a quiet 2-core machine (0.5-0.8 s per deck), 35 s under heavy load. The design studies,
the frontier, buffeting, robustness and the main job on each deck are ``slow``: the 24 took
7 min 20 s (6-51 s each; the main job on the tabulated deck the longest) on the same machine
shared with other work (``python -m pytest -m slow tests/studies/test_shipped_decks.py
--durations=30``).
"""

from __future__ import annotations

import importlib
import json
import pkgutil
from pathlib import Path

import pytest

import studies
from models import shipped_decks

DECKS = shipped_decks()

#: The studies whose CLI takes --deck, with the options of their quick smoke run, and
#: whether that run is cheap enough for the default suite.
SMOKE = {
    "open_loop": ((), False),
    "frontier": (("--jobs", "2"), True),
    "buffeting": ((), True),
    "robustness": (("--jobs", "2"), True),
    "first_order": (("--jobs", "2"), True),
    "second_order": (("--jobs", "2"), True),
    "reproduce": (("--jobs", "2"), True),
    "mounting": ((), True),
}


def _cli_modules() -> dict:
    """Every module of the studies package that is a CLI (``python -m studies.<name>``)."""
    found = {}
    for info in pkgutil.iter_modules(studies.__path__):
        module = importlib.import_module(f"studies.{info.name}")
        source = Path(module.__file__).read_text()
        if hasattr(module, "main") and 'if __name__ == "__main__"' in source:
            found[info.name] = module
    return found


def test_the_smoke_runs_cover_every_cli_that_takes_a_deck(capsys):
    takes_deck = set()
    for name, module in _cli_modules().items():
        with pytest.raises(SystemExit) as done:
            module.main(["--help"])
        assert done.value.code == 0
        if "--deck" in capsys.readouterr().out:
            takes_deck.add(name)
    assert takes_deck == set(SMOKE)
    assert set(DECKS) >= {"akashi", "akashi_anchored", "greatbelt", "greatbelt_tabulated"}


def _cases():
    for name, (options, slow) in SMOKE.items():
        for deck in DECKS:
            # a slow run took up to 170 s on a loaded 2-core machine: its own timeout
            marks = [pytest.mark.slow, pytest.mark.timeout(900)] if slow else []
            yield pytest.param(name, options, deck, marks=marks, id=f"{name}-{deck}")


@pytest.mark.parametrize("name, options, deck", list(_cases()))
def test_every_shipped_deck_runs_through_every_study(tmp_path, name, options, deck):
    out = tmp_path / "out"
    module = importlib.import_module(f"studies.{name}")
    assert module.main(["--quick", "--deck", deck, "--out", str(out), *options]) == 0
    results = [out / "result.json"] if name != "reproduce" else [
        out / study / "result.json" for study in ("open_loop", "baseline", "first_order",
                                                  "second_order", "frontier", "buffeting",
                                                  "limits")]
    for path in results:
        assert isinstance(json.loads(path.read_text()), dict), path
        assert (path.parent / "meta.json").exists(), path
    if name == "reproduce":
        assert "## Failures of the tool" in (out / "report.md").read_text()
