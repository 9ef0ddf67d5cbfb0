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


def plot_sensitivity(curves, per_speed_index, title: str, path: Path) -> Path:
    """sigma_max(S(j w)) against frequency, one curve per wind speed U_i.

    ``curves``: a studies.results.Curves (``omega``, one ``sigma`` row per U_i);
    ``per_speed_index``: the SpeedNorm rows of the same U_i (for the legend).
    """
    omega, curves, rows = curves.omega, curves.sigma, per_speed_index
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


_SYMBOLS = {"spring": "spring\n{:.4g} N/m", "damper": "damper\n{:.4g} N s/m",
            "inerter": "inerter\n{:.4g} kg"}


def _network_size(node) -> tuple[float, float]:
    """(width, height) of a network drawing: series side by side, parallel stacked."""
    if "kind" in node:
        return 1.6, 0.9
    sizes = [_network_size(part) for part in node["parts"]]
    if node["connection"] == "series":
        return sum(w for w, _ in sizes) + 0.4 * (len(sizes) - 1), max(h for _, h in sizes)
    return max(w for w, _ in sizes) + 0.6, sum(h for _, h in sizes) + 0.2 * (len(sizes) - 1)


def _draw_network(axis, node, x: float, y: float) -> float:
    """Draw `node` with its left terminal at (x, y); returns the right terminal's x."""
    width, _ = _network_size(node)
    if "kind" in node:
        axis.add_patch(plt.Rectangle((x + 0.15, y - 0.35), 1.3, 0.7, fill=False, lw=1.0))
        axis.text(x + 0.8, y, _SYMBOLS[node["kind"]].format(node["value"]), ha="center",
                  va="center", fontsize=7)
        axis.plot([x, x + 0.15], [y, y], "k-", lw=1.0)
        axis.plot([x + 1.45, x + 1.6], [y, y], "k-", lw=1.0)
        return x + width
    if node["connection"] == "series":
        for k, part in enumerate(node["parts"]):
            if k:
                axis.plot([x, x + 0.4], [y, y], "k-", lw=1.0)
                x += 0.4
            x = _draw_network(axis, part, x, y)
        return x
    sizes = [_network_size(part) for part in node["parts"]]
    total = sum(h for _, h in sizes) + 0.2 * (len(sizes) - 1)
    top = y + total / 2
    rows = []
    for part, (w, h) in zip(node["parts"], sizes):
        centre = top - h / 2
        rows.append(centre)
        axis.plot([x, x + 0.3], [centre, centre], "k-", lw=1.0)
        end = _draw_network(axis, part, x + 0.3, centre)
        axis.plot([end, x + width], [centre, centre], "k-", lw=1.0)
        top -= h + 0.2
    axis.plot([x, x], [min(rows), max(rows)], "k-", lw=1.0)
    axis.plot([x + width, x + width], [min(rows), max(rows)], "k-", lw=1.0)
    return x + width


def plot_network(network: dict, title: str, path: Path) -> Path:
    """A schematic of a realised network (synth.network JSON): rack on the left, ground right."""
    width, height = _network_size(network)
    figure, axis = plt.subplots(figsize=(1.2 + 1.3 * width, 1.0 + 1.1 * height))
    axis.plot([-0.5, 0.0], [0.0, 0.0], "k-", lw=1.0)
    end = _draw_network(axis, network, 0.0, 0.0)
    axis.plot([end, end + 0.5], [0.0, 0.0], "k-", lw=1.0)
    axis.text(-0.55, 0.0, "rack", ha="right", va="center", fontsize=8)
    axis.text(end + 0.55, 0.0, "ground", ha="left", va="center", fontsize=8)
    axis.set_xlim(-1.4, end + 1.4)
    axis.set_ylim(-height / 2 - 0.4, height / 2 + 0.4)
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
