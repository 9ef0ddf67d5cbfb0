"""Figures shared by the design studies; each draws from result data only (Agg backend)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["draw_root_locus", "plot_root_locus", "plot_network", "plot_sensitivity", "plot_gamma_history"]


def draw_root_locus(axis, speeds, locus, title: str, *, xlim=None, ylim=None) -> None:
    """Branches of tracked eigenvalues; low-speed ends diamonds, high-speed ends hexagons."""
    locus = np.asarray(locus)
    for branch in locus.T:
        axis.plot(branch.real, branch.imag, "-", lw=1.0, color="0.3")
    axis.plot(locus[0].real, locus[0].imag, "D", color="tab:blue", ms=4,
              label=f"U = {speeds[0]:g} m/s")
    axis.plot(locus[-1].real, locus[-1].imag, "h", color="tab:red", ms=5,
              label=f"U = {speeds[-1]:g} m/s")
    axis.axvline(0.0, color="k", lw=0.6)
    axis.set(xlabel="real part [1/s]", ylabel="imaginary part [rad/s]", title=title)
    if xlim:
        axis.set_xlim(*xlim)
    if ylim:
        axis.set_ylim(*ylim)
    axis.legend(loc="lower left", fontsize=8)


def plot_root_locus(speeds, locus, title: str, path: Path, *, xlim=(-0.8, 0.2),
                    ylim=(-0.2, 1.6)) -> Path:
    """One root-locus figure (see `draw_root_locus`) saved to `path`."""
    figure, axis = plt.subplots(figsize=(6.5, 5))
    draw_root_locus(axis, speeds, locus, title, xlim=xlim, ylim=ylim)
    figure.tight_layout()
    figure.savefig(path, dpi=130)
    plt.close(figure)
    return Path(path)


def plot_sensitivity(curves, per_speed_norm, title: str, path: Path) -> Path:
    """sigma_max(S(j w)) against frequency, one curve per wind speed U_i.

    ``curves``: a studies.records.Curves (``omega``, one ``sigma`` row per U_i);
    ``per_speed_norm``: the SpeedNorm rows of the same U_i (for the legend).
    """
    omega, curves, rows = curves.omega, curves.sigma, per_speed_norm
    figure, axis = plt.subplots(figsize=(7, 4.5))
    colours = plt.cm.viridis(np.linspace(0, 1, max(len(curves), 1)))
    for colour, row, sigma in zip(colours, rows, curves):
        axis.semilogx(omega, sigma, color=colour, lw=1.0, label=f"{row.wind_speed:g} m/s")
    axis.set(xlabel="frequency [rad/s]", ylabel="sigma_max of (I + P K)^-1", title=title)
    axis.grid(True, which="both", lw=0.3)
    axis.legend(fontsize=6, ncol=2)
    figure.tight_layout()
    figure.savefig(path, dpi=130)
    plt.close(figure)
    return Path(path)


#: Symbols of the network figure (Smith 2002, Fig. 2): each drawn along a local axis u in
#: [0, _ELEMENT_LENGTH] with v across it; the label letter and units of each kind's value
#: (every value per metre of span).
_ELEMENT_LENGTH = 1.6
_LABELS = {"spring": ("k", "N/m"), "damper": ("c", "N s/m"), "inerter": ("b", "kg")}
_ROW_GAP, _SERIES_GAP, _RAIL = 0.3, 0.3, 0.3


def _symbol_paths(kind: str) -> list:
    """Polylines (arrays of (u, v)) of one element symbol: zig-zag spring, dashpot damper,
    inerter as two plates around a small flywheel with its rotation arrow."""
    length = _ELEMENT_LENGTH
    if kind == "spring":
        u = np.linspace(0.35, 1.25, 10)
        v = np.where(np.arange(10) % 2, 0.16, -0.16)
        v[0] = v[-1] = 0.0
        return [np.array([[0.0, 0.0], *zip(u, v), [length, 0.0]])]
    if kind == "damper":
        return [np.array([[0.0, 0.0], [0.65, 0.0]]), np.array([[0.65, -0.15], [0.65, 0.15]]),
                np.array([[0.45, 0.22], [1.05, 0.22], [1.05, -0.22], [0.45, -0.22]]),
                np.array([[1.05, 0.0], [length, 0.0]])]
    theta = np.linspace(0.0, 2.0 * np.pi, 40)
    arc = np.linspace(0.3 * np.pi, 1.6 * np.pi, 20)
    return [np.array([[0.0, 0.0], [0.45, 0.0]]), np.array([[0.45, -0.25], [0.45, 0.25]]),
            np.array([[0.45, 0.0], [0.7, 0.0]]),
            np.column_stack([0.8 + 0.1 * np.cos(theta), 0.17 * np.sin(theta)]),
            np.column_stack([0.8 + 0.17 * np.cos(arc), 0.26 * np.sin(arc)]),
            np.array([[0.9, 0.0], [1.15, 0.0]]), np.array([[1.15, -0.25], [1.15, 0.25]]),
            np.array([[1.15, 0.0], [length, 0.0]])]


def _element_label(node: dict) -> str:
    letter, units = _LABELS[node["kind"]]
    return f"{letter} = {node['value']:.4g} {units}"


def _draw_element(axis, node: dict, start, end) -> None:
    """One element symbol centred on the segment start-end, wired to both ends, labelled."""
    start, end = np.asarray(start, float), np.asarray(end, float)
    span = float(np.hypot(*(end - start)))
    along = (end - start) / span
    across = np.array([-along[1], along[0]])
    offset = (span - _ELEMENT_LENGTH) / 2.0
    for path in [np.array([[-offset, 0.0], [0.0, 0.0]]),
                 np.array([[_ELEMENT_LENGTH, 0.0], [_ELEMENT_LENGTH + offset, 0.0]]),
                 *_symbol_paths(node["kind"])]:
        points = start + np.outer(path[:, 0] + offset, along) + np.outer(path[:, 1], across)
        axis.plot(points[:, 0], points[:, 1], "k-", lw=1.0, solid_capstyle="round")
    below = -across if across[1] >= 0 else across  # the label goes under (or beside) it
    steep = abs(along[0]) < 0.5
    label = start + (offset + _ELEMENT_LENGTH / 2) * along + (0.35 if steep else 0.42) * below
    axis.text(*label, _element_label(node), va="center", fontsize=6.5,
              ha=("right" if below[0] < 0 else "left") if steep else "center")


def _graph_layout(graph: dict) -> tuple[dict, float, float]:
    """Node positions of a two-terminal graph: the rack at the left, the anchor at the right,
    interior nodes in columns by their distance (in edges) from the rack."""
    rack, anchor = graph["terminals"]
    neighbours = {k: set() for k in range(graph["nodes"])}
    for edge in graph["edges"]:
        i, j = edge["between"]
        neighbours[i].add(j)
        neighbours[j].add(i)
    depth, frontier = {rack: 0}, [rack]
    while frontier:
        reached = []
        for i in frontier:
            for j in sorted(neighbours[i] - set(depth) - {anchor}):
                depth[j] = depth[i] + 1
                reached.append(j)
        frontier = reached
    interior = [k for k in range(graph["nodes"]) if k not in (rack, anchor)]
    columns = max([depth.get(k, 1) for k in interior], default=0) + 1
    spacing = 2.6
    position = {rack: (0.0, 0.0), anchor: (columns * spacing, 0.0)}
    tallest = 1
    for column in range(1, columns):
        members = [k for k in interior if depth.get(k, 1) == column]
        tallest = max(tallest, len(members))
        for row, k in enumerate(members):
            position[k] = (column * spacing, 1.3 * (len(members) - 1 - 2 * row))
    return position, columns * spacing, 2.6 * (tallest - 1) + 1.8


def _network_size(node) -> tuple[float, float]:
    """(width, height) of a network drawing: series side by side, parallel stacked, a graph
    by its layout."""
    if "kind" in node:
        return _ELEMENT_LENGTH, 1.1
    if "graph" in node:
        _, width, height = _graph_layout(node["graph"])
        return width, height
    sizes = [_network_size(part) for part in node["parts"]]
    if node["connection"] == "series":
        return (sum(w for w, _ in sizes) + _SERIES_GAP * (len(sizes) - 1),
                max(h for _, h in sizes))
    return (max(w for w, _ in sizes) + 2 * _RAIL,
            sum(h for _, h in sizes) + _ROW_GAP * (len(sizes) - 1))


def _draw_network(axis, node, x: float, y: float) -> float:
    """Draw `node` with its left terminal at (x, y); returns the right terminal's x."""
    width, _ = _network_size(node)
    if "kind" in node:
        _draw_element(axis, node, (x, y), (x + width, y))
        return x + width
    if "graph" in node:
        position, _, _ = _graph_layout(node["graph"])
        for edge in node["graph"]["edges"]:
            i, j = edge["between"]
            start = np.add(position[i], (x, y))
            end = np.add(position[j], (x, y))
            if "kind" in edge["element"]:
                _draw_element(axis, edge["element"], start, end)
            else:  # a sub-network on an edge: a box with its description
                axis.plot(*np.array([start, end]).T, "k-", lw=1.0)
                axis.text(*(start + end) / 2, edge["element"].get("description", "network"),
                          ha="center", va="center", fontsize=6, wrap=True,
                          bbox={"boxstyle": "square", "fc": "white", "ec": "k", "lw": 1.0})
        for k, (u, v) in position.items():
            axis.plot(x + u, y + v, "ko", ms=3)
        return x + width
    if node["connection"] == "series":
        for k, part in enumerate(node["parts"]):
            if k:
                axis.plot([x, x + _SERIES_GAP], [y, y], "k-", lw=1.0)
                x += _SERIES_GAP
            x = _draw_network(axis, part, x, y)
        return x
    sizes = [_network_size(part) for part in node["parts"]]
    top = y + (sum(h for _, h in sizes) + _ROW_GAP * (len(sizes) - 1)) / 2
    rows = []
    for part, (w, h) in zip(node["parts"], sizes):
        centre = top - h / 2
        rows.append(centre)
        axis.plot([x, x + _RAIL], [centre, centre], "k-", lw=1.0)
        end = _draw_network(axis, part, x + _RAIL, centre)
        axis.plot([end, x + width], [centre, centre], "k-", lw=1.0)
        top -= h + _ROW_GAP
    axis.plot([x, x], [min(rows), max(rows)], "k-", lw=1.0)
    axis.plot([x + width, x + width], [min(rows), max(rows)], "k-", lw=1.0)
    return x + width


def plot_network(network: dict, title: str, path: Path, *, anchor: str = "ground") -> Path:
    """A schematic of a realised network (synth.networks JSON): the rack terminal on the left,
    ``anchor`` ("ground" unless named) on the right; symbols after Smith (2002): zig-zag
    spring, dashpot damper, inerter as two plates round a flywheel; values per metre of span.
    """
    width, height = _network_size(network)
    scale = min(1.0, 40.0 / max(width, 1.0))  # very wide networks shrink instead of growing on
    figure, axis = plt.subplots(figsize=(1.5 + 1.2 * width * scale,
                                         1.2 + 1.2 * height * scale))
    axis.plot([-0.5, 0.0], [0.0, 0.0], "k-", lw=1.0)
    end = _draw_network(axis, network, 0.0, 0.0)
    axis.plot([end, end + 0.5], [0.0, 0.0], "k-", lw=1.0)
    for side, where, text, align in ((-0.55, -0.5, "rack", "right"),
                                     (end + 0.55, end + 0.5, anchor, "left")):
        axis.plot(where, 0.0, "ko", ms=4)
        axis.text(side, 0.0, text, ha=align, va="center", fontsize=8)
    axis.text(end / 2, -height / 2 - 0.45, "values per metre of span", ha="center",
              va="top", fontsize=7, style="italic")
    axis.set_xlim(-1.8, end + 1.8)
    axis.set_ylim(-height / 2 - 0.8, height / 2 + 0.4)
    axis.set_aspect("equal")
    axis.axis("off")
    axis.set_title(title, fontsize=9)
    figure.tight_layout()
    figure.savefig(path, dpi=130)
    plt.close(figure)
    return Path(path)


def plot_gamma_history(histories: dict, title: str, path: Path) -> Path:
    """Index against iteration for each named design run."""
    figure, axis = plt.subplots(figsize=(6, 4))
    for name, history in histories.items():
        axis.plot(range(len(history)), history, "o-", ms=3, label=name)
    axis.set(xlabel="iteration", ylabel="max_i ||(I + P_i K)^-1||_inf", title=title)
    axis.grid(True, lw=0.3)
    axis.legend(fontsize=7)
    figure.tight_layout()
    figure.savefig(path, dpi=130)
    plt.close(figure)
    return Path(path)
