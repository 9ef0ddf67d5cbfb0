"""The layout of synth/ and models/: import direction, no import cycles, the public names.

* synth never imports models and models never imports synth (every import statement of every
  module, read from its source, lazy imports inside functions included);
* the module import graph of each package is acyclic, and so is the graph of synth's
  subpackages (root modules, networks, certify, start, loop, parametric): a reader can read
  synth/ from the bottom up;
* each module, imported first into an interpreter where no module of synth or models is
  loaded yet, imports (a cycle would fail for some module imported first: Python runs a
  module up to the import that closes the cycle, and the name the other module wants from it
  is not defined yet). A normal ``import synth.x`` runs ``synth/__init__.py`` first, which
  fixes one order for all; here the packages' ``__init__`` files are bypassed (empty
  package objects with the right ``__path__``), so each module really comes first. The
  packages' own ``__init__`` files are imported the normal way last;
* every name of ``synth.__all__`` and ``models.__all__`` is importable from the package root.
"""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("synth", "models")


def _modules(package: str) -> dict[str, Path]:
    """Every module of a package (subpackages' __init__ included) -> its source file."""
    base = ROOT / package
    out = {}
    for path in sorted(base.rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


def _imports(name: str, path: Path) -> set[str]:
    """The absolute names of the modules a module's import statements name (any depth)."""
    is_package = path.name == "__init__.py"
    package = name if is_package else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module
            found.add(module)
            # `from pkg import mod` names a module when pkg.mod is one
            found.update(f"{module}.{alias.name}" for alias in node.names)
    return found


def _graph(package: str) -> dict[str, set[str]]:
    """Module -> the modules of the same package it imports (the edges of the import graph)."""
    modules = _modules(package)
    return {name: {m for m in _imports(name, path) if m in modules and m != name}
            for name, path in modules.items()}


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """A cycle of a directed graph as a list of nodes, or None (depth-first search)."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node):
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state:
                found = visit(nxt)
                if found:
                    return found
        state[node] = 2
        stack.pop()
        return None

    for node in sorted(graph):
        if node not in state:
            found = visit(node)
            if found:
                return found
    return None


def _room(module: str) -> str:
    """The part of synth a module belongs to: its subpackage, or "root"."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and (ROOT / "synth" / parts[1]).is_dir() else "root"


def test_cycle_finder_finds_a_cycle():
    # the helpers the tests below rely on must be able to fail
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None


@pytest.mark.parametrize("package, other", [("synth", "models"), ("models", "synth")])
def test_packages_do_not_import_each_other(package, other):
    offenders = {name: sorted(m for m in _imports(name, path) if m.split(".")[0] == other)
                 for name, path in _modules(package).items()}
    assert {k: v for k, v in offenders.items() if v} == {}


@pytest.mark.parametrize("package", PACKAGES)
def test_module_import_graph_is_acyclic(package):
    graph = _graph(package)
    # the package's own __init__ imports its modules; the modules never import their package
    # root (checked here), so the __init__ files cannot close a cycle
    for name in graph:
        assert package not in graph[name] or name == package, (name, "imports", package)
    assert _cycle({k: v - {package} for k, v in graph.items()}) is None


def test_synth_subpackages_form_layers():
    graph = _graph("synth")
    rooms: dict[str, set[str]] = {}
    for name, deps in graph.items():
        if name == "synth":
            continue                    # the package root re-exports from every room
        rooms.setdefault(_room(name), set()).update(_room(d) for d in deps if d != "synth")
    assert set(rooms) == {"root", "networks", "certify", "start", "loop", "parametric"}
    assert _cycle({k: v - {k} for k, v in rooms.items()}) is None, rooms
    # the shared root modules depend on no subpackage
    assert rooms["root"] <= {"root"}


_FIRST_IMPORT = r"""
import importlib, json, sys, types
from pathlib import Path
root, names, packages = Path(sys.argv[1]), json.loads(sys.argv[2]), json.loads(sys.argv[3])
failures = {}
for name in names:
    for key in [k for k in sys.modules if k.split(".")[0] in ("synth", "models")]:
        del sys.modules[key]
    for package in packages:  # empty packages: their __init__ files must not fix the order
        stub = types.ModuleType(package)
        stub.__path__ = [str(root.joinpath(*package.split(".")))]
        sys.modules[package] = stub
    try:
        importlib.import_module(name)
    except Exception as exc:  # reported with the module's name
        failures[name] = f"{type(exc).__name__}: {exc}"
for key in [k for k in sys.modules if k.split(".")[0] in ("synth", "models")]:
    del sys.modules[key]
missing = {}
for top in ("synth", "models"):
    package = importlib.import_module(top)
    missing[top] = [n for n in package.__all__ if not hasattr(package, n)]
    exec(f"from {top} import *", {})
print(json.dumps({"failures": failures, "missing": missing}))
"""


def test_every_module_imports_first_and_public_names_resolve():
    names, packages = [], []
    for package in PACKAGES:
        for name, path in _modules(package).items():
            (packages if path.name == "__init__.py" else names).append(name)
    run = subprocess.run(
        [sys.executable, "-c", _FIRST_IMPORT, str(ROOT), json.dumps(names), json.dumps(packages)],
        capture_output=True, text=True, cwd=ROOT, timeout=240)
    assert run.returncode == 0, run.stderr
    report = json.loads(run.stdout.strip().splitlines()[-1])
    assert report["failures"] == {}
    assert report["missing"] == {"synth": [], "models": []}
    assert len(names) > 40          # the scan saw the modules (synth and models hold ~50)
