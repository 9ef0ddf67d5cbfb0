"""The wheel: built from the source, installed into a fresh virtual environment, it runs a study
on a shipped deck from any directory, with nothing read from the source tree.

How the fresh environment gets its dependencies without a download of each (numpy, scipy,
cvxpy, ...): a .pth file in its site-packages names the site-packages of the interpreter that
runs this test. A .pth line only appends its directory to sys.path; the .pth files inside
that directory are not processed (site.addpackage), so the editable install of bridgeflap
there (a .pth that installs a finder onto the source tree) is not loaded, and its
``models``, ``synth``, ``studies`` are not importable from it. The wheel's own packages lie in
the new environment's site-packages, ahead on sys.path. The subprocess runs without
PYTHONPATH in an empty temporary directory, and reports where ``studies`` and the shipped
deck were found: the test fails if either lies outside the new environment.

The wheel is built with pip's build isolation, as ``pip install .`` builds it: the build
requirements of pyproject.toml (setuptools) come from the package index, so this test needs
the index, as the README's install commands do.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import venv
import zipfile
from pathlib import Path

import jsonschema
import pytest

from models import load_deck
from studies.records import OpenLoopResult, read_result

# 27-58 s on a 2-core machine shared with other work (the build 9-21 s of it; `python -m
# pytest -m slow tests/test_wheel.py --durations=5`), and it needs the package index: slow.
pytestmark = pytest.mark.slow

SOURCE = Path(__file__).resolve().parents[1]
#: What the wheel is built from: the build configuration, the README it names, the packages.
BUILD_INPUTS = ("pyproject.toml", "README.md", "models", "synth", "studies")
#: What a built wheel may hold at its top level: the three packages and its metadata.
PACKAGES = {"models", "synth", "studies"}

#: Where the new environment finds the wheel's packages and the shipped deck, and the deck
#: it reads, printed as JSON by the new environment's interpreter.
PROBE = """
import json, studies, models, synth, studies.records
print(json.dumps({"studies": studies.__file__, "models": models.__file__,
                  "synth": synth.__file__, "records": studies.records.__file__,
                  "deck": str(models.deck_path("greatbelt")),
                  "tabulated": models.load_deck("greatbelt_tabulated").to_json_dict()}))
"""


def _run(argv, **kwargs) -> subprocess.CompletedProcess:
    done = subprocess.run([str(a) for a in argv], capture_output=True, text=True, **kwargs)
    assert done.returncode == 0, f"{argv}\n{done.stdout}\n{done.stderr}"
    return done


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(python of a fresh venv with only the wheel installed, its site-packages, the wheel)."""
    root = tmp_path_factory.mktemp("wheel")
    # A copy of what the build reads: setuptools writes build/ and *.egg-info beside the
    # sources, and a stale build/ of the source tree would leak into the wheel.
    source = root / "source"
    source.mkdir()
    for name in BUILD_INPUTS:
        if (SOURCE / name).is_dir():
            shutil.copytree(SOURCE / name, source / name,
                            ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        else:
            shutil.copy2(SOURCE / name, source / name)
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet", "--wheel-dir",
          root / "dist", source])
    (wheel,) = (root / "dist").glob("bridgeflap-*.whl")
    environment = root / "venv"
    venv.create(environment, with_pip=False)
    python = environment / ("Scripts/python.exe" if os.name == "nt" else "bin/python")
    _run([sys.executable, "-m", "pip", "--python", python, "install", "--no-deps", "--quiet",
          wheel])
    site = Path(_run([python, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"])
                .stdout.strip())
    dependencies = {sysconfig.get_path("purelib"), sysconfig.get_path("platlib")}
    (site / "bridgeflap_test_dependencies.pth").write_text("\n".join(sorted(dependencies)) + "\n")
    return python, site, wheel


def _environment() -> dict:
    """This process's environment without PYTHONPATH (which may name the source tree)."""
    return {key: value for key, value in os.environ.items() if key != "PYTHONPATH"}


def test_the_wheel_holds_the_packages_and_the_decks_only(installed):
    _, _, wheel = installed
    names = zipfile.ZipFile(wheel).namelist()
    top = {name.split("/")[0] for name in names}
    assert top - PACKAGES == {next(t for t in top if t.endswith(".dist-info"))}
    assert {"studies/records/__init__.py", "models/decks/greatbelt_tabulated.csv"} <= set(names)
    shipped = sorted(p.relative_to(SOURCE).as_posix() for p in (SOURCE / "models" / "decks")
                     .iterdir() if p.suffix in (".toml", ".csv"))
    assert sorted(n for n in names if n.startswith("models/decks/")) == shipped


def test_the_installed_packages_and_decks_come_from_the_new_environment(installed, tmp_path):
    python, site, _ = installed
    found = json.loads(_run([python, "-c", PROBE], cwd=tmp_path, env=_environment()).stdout)
    for key in ("studies", "models", "synth", "records", "deck"):
        assert Path(found[key]).resolve().is_relative_to(site.resolve()), (key, found[key])
        assert not Path(found[key]).resolve().is_relative_to(SOURCE), (key, found[key])
    # the tabulated deck's CSV, named relative to its deck file, is read where it is installed
    tabulated, here = found["tabulated"], load_deck("greatbelt_tabulated").to_json_dict()
    table = Path(tabulated["aerodynamics"]["flutter_derivatives"].pop("source"))
    assert table.resolve() == Path(found["deck"]).resolve().parent / "greatbelt_tabulated.csv"
    here["aerodynamics"]["flutter_derivatives"].pop("source")
    assert tabulated == here


def test_the_installed_open_loop_study_runs_on_a_shipped_deck(installed, tmp_path):
    """``python -m studies.open_loop --deck greatbelt --out D`` from an empty directory."""
    python, _, _ = installed
    _run([python, "-m", "studies.open_loop", "--deck", "greatbelt", "--out", "D"],
         cwd=tmp_path, env=_environment())
    out = tmp_path / "D"
    result = read_result(OpenLoopResult, out / "result.json")
    assert result.section == load_deck("greatbelt")
    # the schema the installed study wrote, checked by a validator other than pydantic
    jsonschema.validate(json.loads((out / "result.json").read_text()),
                        json.loads((out / "schema.json").read_text()))
    meta = json.loads((out / "meta.json").read_text())
    assert meta["config"]["deck_file"] == "greatbelt" and meta["packages"]["bridgeflap"]
