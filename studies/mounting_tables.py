"""The README's tables of the mounting study (``python -m studies.mounting --out DIR``).

`markdown_tables` writes them from a studies.records.MountingResult alone, so that
``python -m studies.readme_tables --from DIR`` puts the full run's numbers into the README
(and the study's DIR/table.md holds the same text); `check_full_run` refuses any other
run's result (fewer masses, orders or mountings).

Every speed is a critical speed [m/s] given as "margin / exact": with the study's damping
margin zeta_m, then the exact first crossing (studies.mounting's docstring); "(divergence)"
marks a static divergence, "stable to X" a loop with no crossing up to the search's end X.
"""

from __future__ import annotations

from .exceptions import InvalidResultError
from .records import MountingResult

__all__ = ["README_COMMAND", "markdown_tables", "check_full_run"]

#: The command whose full run the README quotes.
README_COMMAND = "python -m studies.mounting --out DIR"
#: The flap mountings without a mass, as the tables name them.
_WITHOUT_MASS = {"ground": "inertial ground", "hinge": "across the hinge"}


def _pair(margin, exact, kind, searched_up_to=None) -> str:
    """"margin / exact" [m/s], with the kind of a divergence, or "stable to X"."""
    if exact is None:
        return "-" if searched_up_to is None else f"stable to {searched_up_to:.2f}"
    text = f"{margin:.2f} / {exact:.2f}" if margin is not None else f"- / {exact:.2f}"
    return text + (" (divergence)" if kind == "divergence" else "")


def _signed(value) -> str:
    return "-" if value is None else f"{value:+.2f}"


def _percent(ratio: float) -> str:
    return f"{100 * ratio:g}"


def _rows(result: MountingResult) -> dict:
    """{(mounting, mass ratio, order): row}."""
    return {(row.mounting, row.mass_ratio, row.order): row for row in result.mountings}


def _tmd(result: MountingResult) -> dict:
    """{(mass ratio, flaps): TMD row}."""
    return {(row.mass_ratio, row.flaps): row for row in result.tmd}


def _ratios(result: MountingResult) -> list[float]:
    return sorted({row.mass_ratio for row in result.tmd})


def _orders(result: MountingResult) -> list[int]:
    return sorted({row.order for row in result.mountings})


def _row_pair(row) -> str:
    if row is None:
        return "no design"
    return _pair(row.critical_speed_margin, row.critical_speed, row.kind, row.searched_up_to)


def _tuning(row) -> str:
    if row is None or row.anchor is None:
        return "-"
    return f"{row.anchor.frequency:.4f}, {row.anchor.damping_ratio:.3g}"


def _proof_table(result: MountingResult) -> list[str]:
    rows, tmd, orders = _rows(result), _tmd(result), _orders(result)
    listed = " / ".join(str(k) for k in orders)
    lines = [f"| mass [% of m_d, each] | TMD, flaps free: margin / exact [m/s] | TMD, flaps "
             f"locked | TMD tuning omega_a [rad/s], zeta_a (free; locked) | flaps on a "
             f"proof mass, orders {listed}: margin / exact [m/s] | over the better TMD, "
             f"orders {listed} [m/s] | proof mass's tuning omega_a [rad/s], zeta_a, orders "
             f"{listed} |", "|---|---|---|---|---|---|---|"]
    for ratio in _ratios(result):
        free, locked = tmd.get((ratio, "free")), tmd.get((ratio, "locked"))
        designs = [rows.get(("proof", ratio, order)) for order in orders]
        tmd_cells = [_pair(t.critical_speed_margin, t.critical_speed, t.kind)
                     if t is not None else "-" for t in (free, locked)]
        tunings = "; ".join(f"{t.frequency:.4f}, {t.damping_ratio:.3g}"
                            for t in (free, locked) if t is not None)
        lines.append(
            f"| {_percent(ratio)} | {tmd_cells[0]} | {tmd_cells[1]} | {tunings} | "
            + "; ".join(_row_pair(d) for d in designs) + " | "
            + " / ".join(_signed(None if d is None else d.tmd_benefit) for d in designs)
            + " | " + "; ".join(_tuning(d) for d in designs) + " |")
    return lines


def _other_table(result: MountingResult) -> list[str]:
    rows, orders = _rows(result), _orders(result)
    lines = ["| mounting | " + " | ".join(f"order {k}: margin / exact [m/s], index"
                                           for k in orders) + " |",
             "|---|" + "---|" * len(orders)]

    def cell(row) -> str:
        if row is None:
            return "no design"
        text = f"{_row_pair(row)}, {row.index:.4g}"
        if row.tmd_benefit is not None:
            text += f" ({_signed(row.tmd_benefit)} over the better TMD)"
        return text

    for name, words in _WITHOUT_MASS.items():
        if any(key[0] == name for key in rows):
            lines.append(f"| {words} | "
                         + " | ".join(cell(rows.get((name, None, k))) for k in orders) + " |")
    for ratio in _ratios(result):
        if any(key[:2] == ("anchor", ratio) for key in rows):
            tunings = "; ".join(_tuning(rows.get(("anchor", ratio, k))) for k in orders)
            lines.append(f"| a ground anchor of {_percent(ratio)} % (omega_a [rad/s], zeta_a "
                         f"per order: {tunings}) | "
                         + " | ".join(cell(rows.get(("anchor", ratio, k))) for k in orders)
                         + " |")
    return lines


def _rounded_table(result: MountingResult) -> list[str]:
    orders = _orders(result)
    lines = ["| mounting | mass [% of m_d] | " + " | ".join(
        f"order {k}: as designed -> rounded, margin / exact [m/s]" for k in orders) + " |",
        "|---|---|" + "---|" * len(orders)]
    rows = _rows(result)
    keys = sorted({(m, r) for m, r, _ in rows},
                  key=lambda key: (key[0], -1.0 if key[1] is None else key[1]))
    for name, ratio in keys:
        cells = []
        for order in orders:
            row = rows.get((name, ratio, order))
            if row is None:
                cells.append("no design")
                continue
            r = row.rounded
            cells.append(f"{_row_pair(row)} -> "
                         f"{_pair(r.critical_speed_margin, r.critical_speed, r.kind)}")
        lines.append(f"| {name} | {'-' if ratio is None else _percent(ratio)} | "
                     + " | ".join(cells) + " |")
    return lines


def _motion_cell(entries, what: str) -> str:
    parts = []
    for entry in entries:
        values = getattr(entry, what)
        parts.append("unstable" if values is None
                     else " / ".join(f"{v:.2f}" if what == "stroke" else f"{v:.0f}"
                                     for v in values))
    return ", ".join(parts)


def _motion_table(result: MountingResult) -> list[str]:
    rows, tmd = _rows(result), _tmd(result)
    order = min(_orders(result), default=1)
    lines = [f"| mass [% of m_d] | U [m/s] | flaps on a proof mass (order {order}): stroke "
             "le / te [m RMS] | force le / te [N/m RMS] | TMD, flaps free: stroke le / te "
             "[m RMS] | force le / te [N/m RMS] |", "|---|---|---|---|---|---|"]
    for ratio in _ratios(result):
        design, free = rows.get(("proof", ratio, order)), tmd.get((ratio, "free"))
        motion = () if design is None else design.motion
        reference = () if free is None else free.motion
        speeds = " / ".join(f"{m.speed:g}" for m in (motion or reference))
        lines.append(f"| {_percent(ratio)} | {speeds} | {_motion_cell(motion, 'stroke')} | "
                     f"{_motion_cell(motion, 'force')} | {_motion_cell(reference, 'stroke')} | "
                     f"{_motion_cell(reference, 'force')} |")
    return lines


def markdown_tables(result: MountingResult) -> str:
    """The study's four README tables, one after another: the proof mass against the TMD of
    the same mass per mass; the other mountings per order; every design as designed and with
    its element values rounded to three digits; the proof masses' motion under turbulence
    beside the TMD's (at the lowest order)."""
    head = (f"Damping margin zeta_m = {100 * result.damping_margin:g} %; ceiling (static "
            f"divergence with free flaps) {result.ceiling:.2f} m/s.")
    blocks = [[head], _proof_table(result), _other_table(result), _rounded_table(result),
              _motion_table(result)]
    return "\n\n".join("\n".join(block) for block in blocks)


def check_full_run(result: MountingResult, source: str, *, mass_ratios, orders,
                   mountings) -> None:
    """Refuse a result that is not the full run the README quotes: the run with
    ``mass_ratios``, ``orders`` and ``mountings`` (studies.mounting.Config's defaults).

    Raises
    ------
    InvalidResultError
        Its TMD masses, the orders of its designs or its mountings differ from those
        (``source`` names the file).
    """
    for name, found, wanted in (
            ("mass ratios", {row.mass_ratio for row in result.tmd}, mass_ratios),
            ("orders", {row.order for row in result.mountings}, orders),
            ("mountings", {row.mounting for row in result.mountings}, mountings)):
        found, wanted = tuple(sorted(found)), tuple(sorted(wanted))
        if found != wanted:
            raise InvalidResultError(f"{source}: {name}: expected {wanted}, the full run of "
                                     f"`{README_COMMAND}` that the README quotes, found "
                                     f"{found}")
