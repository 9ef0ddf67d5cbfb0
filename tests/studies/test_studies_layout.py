"""The layout of studies/ (README, Architecture): no import cycle, and the modules of
studies.passive_design import only those before them in the README's order.

The import graph is read from the source by the helpers of tests/synth/test_layout.py
(every import statement, lazy ones inside functions included), loaded from that file.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

_LAYOUT = Path(__file__).resolve().parents[1] / "synth" / "test_layout.py"
_spec = importlib.util.spec_from_file_location("synth_layout_helpers", _LAYOUT)
layout = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(layout)

#: studies.passive_design's modules in the README's order: each imports only earlier ones.
PASSIVE_DESIGN = ("config", "search", "networks", "entry", "springs", "variants", "study")


def test_studies_import_graph_is_acyclic():
    graph = layout._graph("studies")
    assert layout._cycle({k: v - {"studies"} for k, v in graph.items()}) is None


def test_passive_design_modules_import_only_those_before_them():
    graph = layout._graph("studies")
    package = "studies.passive_design"
    modules = {name.removeprefix(package + ".") for name in graph
               if name.startswith(package + ".")}
    assert modules == set(PASSIVE_DESIGN)
    for i, name in enumerate(PASSIVE_DESIGN):
        inside = {d.removeprefix(package + ".") for d in graph[f"{package}.{name}"]
                  if d.startswith(package + ".")}
        assert inside <= set(PASSIVE_DESIGN[:i]), (name, "imports", inside)
        assert package not in graph[f"{package}.{name}"], (name, "imports its package root")


@pytest.mark.parametrize("name", ["passive_design", "reproduce_report"])
def test_the_parts_do_not_import_the_main_job(name):
    """The report's text and the design engine never import studies.reproduce."""
    graph = layout._graph("studies")
    assert all("studies.reproduce" not in deps
               for module, deps in graph.items() if module.startswith(f"studies.{name}"))
