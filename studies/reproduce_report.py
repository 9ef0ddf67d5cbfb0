"""The main job's report: report.md in words, from the studies' results alone.

`report` writes the text of DIR/report.md from a studies.reproduce.Result and the run's
configuration (studies.reproduce.Config: deck, speeds, quick, device spacing); each
``_..._section`` writes one section of it, the ``_..._sentence``, ``_..._note`` and
``_..._row`` helpers one sentence or table row. Nothing here computes a design or touches a
file: studies.reproduce runs the studies, writes their files and calls `report`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from models.tabulated_aero import HYBRID_ASSUMPTION
from synth.loop.geometry import TOOL_FAILURE
from synth.networks.elements import KINDS

from . import buffeting, mounting, passive_design
from .designs import Conventions, base_section, is_paper_deck
from .records import (BaselineResult, DesignEntry, DesignNetwork, DesignStudyResult,
                      DivergenceRow, Feasibility, FrontierResult, NotRealised, OpenLoopResult,
                      PerChannel, RobustnessResult, VariantFailure, VariantKey)
from .tolerances import at_most


def _fmt(value, digits=4):
    if value is None:
        return "none"
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        return "yes" if value else "no"
    if not np.isfinite(value):
        return "unstable" if value > 0 else str(value)
    return f"{value:.{digits}f}"


def _critical(evaluation, *, reverse: bool = False) -> str:
    """The closed-loop critical speed of an evaluation (``reverse``: with the wind from the
    other side) [m/s], or "none up to X" with the end of its sweep
    (CriticalPoint.searched_up_to, the same for both directions), so that no blank reads
    as "stable"."""
    speed = evaluation.reverse.critical_speed if reverse else evaluation.critical.speed
    if speed is not None:
        return _fmt(speed, 2)
    return f"none up to {evaluation.critical.searched_up_to:.1f}"


def _exact_index(exact) -> str:
    """The exact-C index, or where unstable at some U_i, the index over the stable ones."""
    if exact is None:
        return "none"
    if np.isfinite(exact.index):
        return _fmt(exact.index)
    if exact.index_stable_speeds is None or exact.critical.speed is None:
        return "unstable"
    return (f"unstable ({exact.index_stable_speeds:.4f} over U_i < "
            f"{exact.critical.speed:.2f} m/s)")


def _continuous(evaluation) -> str:
    found = evaluation.index_continuous
    return "-" if found is None else f"{_fmt(found.index)} ({found.wind_speed:.2f} m/s)"


def _design_row(label, index, flap_chord, pinion_radius, evaluation, certified: bool) -> str:
    exact = evaluation.exact_theodorsen
    return (f"| {label} | {_fmt(index)} | {_continuous(evaluation)} | {_fmt(flap_chord, 4)} | "
            f"{_fmt(pinion_radius, 3)} | "
            f"{_critical(evaluation)} | {_fmt(evaluation.reverse.index)} | "
            f"{_critical(evaluation, reverse=True)} | "
            f"{_exact_index(exact)} | "
            f"{_fmt(None if exact is None else exact.critical.speed, 2)} | {_fmt(certified)} |")


def _entry_row(label: str, entry: DesignEntry) -> str:
    return _design_row(label, entry.index, entry.flap_chord, entry.pinion_radius,
                       entry.evaluation, entry.certificate.passed)


def report(results, cfg, *, wall_time: float, peak_memory_mb: float,
           points_solved: int, points_reused: int,
           robustness_run: RobustnessResult | str | None = None) -> str:
    """report.md from the results alone (and the run's configuration: deck and speeds).

    ``results`` is a studies.reproduce.Result, ``cfg`` a studies.reproduce.Config (not
    annotated here: studies.reproduce imports this module, not the other way round).

    ``robustness_run``: the result of a ``python -m studies.robustness --out DIR/robustness`` run
    found in the output folder (studies.reproduce.read_robustness), whose Monte Carlo and
    robust design the report summarises, or why it could not be read.

    The numbers are compared with the paper's only on the paper's deck
    (studies.designs.is_paper_deck); another deck gets its own numbers and its parameters.
    """
    ol, bl = results.open_loop, results.baseline
    first, second = results.first_order, results.second_order
    studies = (("first order", first), ("second order", second))
    section = base_section(cfg.deck_file)
    paper = is_paper_deck(section)
    speeds = cfg.design_speeds()
    name = "Akashi-Kaikyo (the paper's deck)" if paper else f"deck {cfg.deck_file}"
    lines = [f"# bridgeflap report: {name}", ""]
    if cfg.quick:
        lines += ["**Quick mode**: coarse grids, few wind speeds and iterations; the numbers "
                  "check the pipeline, not the paper.", ""]
    rule = ("given with --speeds" if cfg.speeds is not None else
            f"4, 9, ... below the bare deck's static divergence speed "
            f"{ol.bare_deck.divergence_speed:.2f} m/s")
    used = first.headline.evaluation.per_speed_norm
    lines += [f"Deck file: {cfg.deck_file or 'none (the built-in defaults)'}; parameters: "
              + ", ".join(f"{group} {values}" for group, values in section.to_json_dict().items()
                          if group != "aerodynamics")
              + "." + _aerodynamics_sentence(section), "",
              f"Design speeds U_i: {', '.join(f'{u:g}' for u in speeds)} m/s ({rule})"
              + (f"; the quick designs use {', '.join(f'{r.wind_speed:g}' for r in used)} m/s"
                 if cfg.quick else "") + ".", ""]
    rows = [  # (quantity, the paper's value, ours)
        ("open-loop flutter speed [m/s]", "~52 (Fig. 6)",
         f"{_fmt(ol.bare_deck.flutter_speed, 3)} (exact C: "
         f"{_fmt(ol.bare_deck.flutter_speed_exact, 3)})"),
        ("open-loop divergence speed [m/s]", "~70 (Fig. 6)",
         f"{_fmt(ol.bare_deck.divergence_speed, 3)} (exact C: "
         f"{_fmt(ol.bare_deck.divergence_speed_exact, 3)})"),
        ("with free flaps: flutter / divergence [m/s]", "-",
         f"{_fmt(ol.free_flaps.flutter_speed, 3)} / {_fmt(ol.free_flaps.divergence_speed, 3)}"),
        ("paper's design: index (11)", "1.4937", _fmt(bl.index)
         + (f" ({100 * bl.index_relative_to_paper:+.2f}%)" if paper else "")),
        ("paper's design: closed-loop critical speed [m/s]", "~70 (Fig. 8)",
         _fmt(bl.evaluation.critical.speed, 3)),
        ("paper's design: network (Fig. 7) D1, K1, D2", "-",
         f"{bl.fig7_elements.D1:.1f} N s/m, {bl.fig7_elements.K1:.1f} N/m, "
         f"{bl.fig7_elements.D2:.1f} N s/m")]
    if paper:
        lines += ["## Paper versus ours (Akashi-Kaikyo, paper conventions)", "",
                  "| quantity | paper | ours |", "|---|---|---|",
                  *[f"| {q} | {p} | {o} |" for q, p, o in rows]]
    else:   # the paper's values describe another deck: no comparison
        lines += ["## Open loop and the paper's lag design on this deck (paper conventions)",
                  "", "| quantity | this deck |", "|---|---|",
                  *[f"| {q} | {o} |" for q, _, o in rows]]
    lines += [
        "", _divergence_sentence(bl, ol), "",
        "## Designs: first versus second order, per bound on the pinion radius", "",
        "| design | index | index between the U_i (at) | chord [m] | r [m] | critical [m/s] | "
        "index, reversed wind | critical, reversed | index, exact C | critical, exact C | "
        "certificate |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
        _design_row("paper's design (baseline)", bl.index, bl.flap_chord, bl.pinion_radius,
                    bl.evaluation, True),
    ]
    for name, result in studies:
        for entry in result.by_radius_bound:
            lines.append(_entry_row(f"{name}, r <= {entry.pinion_radius_bound:g} m", entry))
    lines += ["", f"Headline designs use the bound r <= {first.headline.pinion_radius_bound:g} m "
              "(a pinion no larger than the flap chord).", ""]
    for name, result in studies:
        headline = result.headline
        lines.append(f"- {name}: Y(s) = {_poly(headline.compensator.num[0])} / "
                     f"{_poly(headline.compensator.den[0])} [N s/m per metre of span]; "
                     "network (per metre of span; see Networks): "
                     f"{_network_words(headline.network)}")
    lines += ["", "## Symmetric versus independent compensators (headline geometry)", "",
              "| design | symmetric index | independent index |", "|---|---|---|"]
    for name, result in studies:
        independent = _independent(result)
        shown = ("not run" if independent is None else _failure_note(independent)
                 if isinstance(independent, VariantFailure) else independent.index)
        lines.append(f"| {name} | {_fmt(result.headline.index)} | {_fmt(shown)} |")
    lines += ["", "## Conventions of errata E3 (flap inertia) and E4 (network coupling)", "",
              "| design | inertia | mounting | index | stable on U_i | critical [m/s] | note |",
              "|---|---|---|---|---|---|---|",
              f"| paper's design | paper | paper | {_fmt(bl.index)} | "
              f"{_fmt(bl.evaluation.stable)} | {_critical(bl.evaluation)} | |"]
    for variant in bl.variants:
        conventions, evaluation = variant.key.conventions, variant.evaluation
        lines.append(f"| paper's design | {conventions.inertia} | {conventions.mounting} | "
                     f"{_fmt(evaluation.index)} | {_fmt(evaluation.stable)} | "
                     f"{_critical(evaluation)} | |")
    for name, result in studies:
        for variant in (v.outcome for v in result.variants if v.key.kind == "conventions"):
            if isinstance(variant, VariantFailure):
                rows = variant.feasibility.divergence_by_chord if variant.feasibility else ()
                note = (_infeasibility_note(variant.feasibility, rows[0]) if rows
                        else _failure_note(variant))
                c = variant.conventions
                inertia, where = ("-", "-") if c is None else (c.inertia, c.mounting)
                lines.append(f"| {name} | {inertia} | {where} | - | no | - | {note} |")
            else:
                c = variant.conventions
                lines.append(f"| {name} | {c.inertia} | {c.mounting} | {_fmt(variant.index)} | "
                             f"{_fmt(variant.evaluation.stable)} | "
                             f"{_critical(variant.evaluation)} | |")
    lines += _networks_section(bl, studies, cfg.device_spacing)
    lines += _spring_section(studies, speeds)
    lines += _between_speeds_section(studies)
    lines += _limits_section(results.limits, robustness_run)
    lines += _frontier_section(results.frontier)
    lines += _tool_failures_section(studies, results.frontier)
    lines += [""] + buffeting.report_section(results.buffeting)
    lines += [""] + mounting.report_section(results.mounting)
    lines += ["", "## Geometry: grid and continuous refinement", "",
              "Each bound's best grid point is refined in chord and r to 1 mm (the main "
              "job's second order has no grid: its starts are the first-order designs, "
              "`passive_design.Config.search_grid`) "
              "(synth.refine_geometry); an active bound is where the optimum sits on it (the "
              "chord's lower limit is where the open-loop divergence speed reaches max U_i). "
              "The stability margin is the closed-loop critical speed minus max U_i.", "",
              "| design | grid chord [m] | grid r [m] | grid index | refined chord [m] | "
              "refined r [m] | index | active bounds | solves | stability margin [m/s] |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for name, result in studies:
        for entry in result.by_radius_bound:
            refinement = entry.refinement
            active = ", ".join(f"{k} {v}" for k, v in refinement.active_bounds.items() if v)
            lines.append(f"| {name}, r <= {entry.pinion_radius_bound:g} m | "
                         f"{refinement.grid_best.flap_chord:.4f} | "
                         f"{refinement.grid_best.pinion_radius:.3f} | "
                         f"{_fmt(refinement.grid_index)} | {entry.flap_chord:.4f} | "
                         f"{entry.pinion_radius:.3f} | {_fmt(entry.index)} | {active or 'none'} | "
                         f"{refinement.solves} | {_fmt(entry.stability_margin, 4)} |")
    lines += ["", "Open-loop divergence speed per chord (paper conventions; a network with "
              "finite Y(0) cannot move it, so chords below max U_i are infeasible): "
              + ", ".join(f"{r.flap_chord:g} m: {r.divergence_speed:.2f} m/s"
                          for r in first.feasibility.divergence_by_chord) + ".", "",
              "## Figures", ""]
    for path in ("open_loop/root_locus.png", "baseline/closed_loop_root_locus.png",
                 "baseline/sensitivity.png"):
        lines.append(f"![{path}]({path})")
    for study, result in (("first_order", first), ("second_order", second)):
        names = ["closed_loop_root_locus", "sensitivity", "gamma_history", "geometry_grid"]
        lines += [f"![{study}/{name}.png]({study}/{name}.png)" for name in names]
    lines.append("")
    lines.append("Every design's network is drawn in DIR/<study>/networks/ (linked from the "
                 "Networks table above).")
    lines += ["", "## Run", "",
              f"Wall time {wall_time:.0f} s; peak resident memory of the process tree at most "
              f"{peak_memory_mb:.0f} MB (the sum of each process's own peak). Design points: "
              f"{points_solved} solved in this run, {points_reused} reused from an earlier "
              "run's saved points (a run that reuses points is faster than a fresh one)."]
    for profile in (results.cost.profiles if results.cost is not None else ()):
        steps = profile.solver_iterations
        parts = ", ".join(f"{k} {v:.2f} s" for k, v in profile.timings.items())
        lines.append(f"- One design on the 14 plants at the paper's geometry ({profile.case}, "
                     f"cold start): {profile.total_time:.2f} s wall, index "
                     f"{profile.index:.6f}, {len(steps)} convex steps of {min(steps)}-"
                     f"{max(steps)} Clarabel iterations; {parts} "
                     "(`python -m studies.benchmark_synth --profile`).")
    if results.cost is not None:
        timed = [f"{name} {v.wall_time:.1f} s" for name, study in studies
                 if isinstance(v := _independent(study), DesignEntry)]
        lines.append("- Independent channels: the cold-start case is left to `python -m "
                     "studies.benchmark_synth --profile` (README); this run's independent "
                     "designs, warm-started from the headline, took "
                     + (", ".join(timed) or "none") + ".")
    return "\n".join(lines) + "\n"


def _independent(result: DesignStudyResult) -> DesignEntry | VariantFailure | None:
    """The independent-channel variant of a study (None: variants were not asked)."""
    try:
        return result.variant(VariantKey(kind="independent", conventions=Conventions()))
    except KeyError:
        return None


def _network_words(network: DesignNetwork) -> str:
    """A design's network in words: its description, or why it was not realised (per
    channel for independent channels)."""
    if isinstance(network, PerChannel):
        return "; ".join(f"{channel}-edge channel: {_network_words(part)}"
                         for channel, part in zip(passive_design.CHANNELS, network.channels))
    return network.reason if isinstance(network, NotRealised) else network.description


def _network_rows(label: str, study: str, stem: str, network: DesignNetwork,
                  spacing: float) -> list:
    """One row per drawing of a design's network (one per channel of independent ones)."""
    drawings = passive_design.network_drawings(stem, network)
    if not drawings:
        return [f"| {label} | none: {_network_words(network)[:200]} | - | - | - | - | - |"]
    rows = []
    for relative, channel, record in drawings:
        counts = " / ".join(str(getattr(record.elements, kind)) for kind in KINDS)
        largest = [("-" if value is None else f"{value:.4g} / {spacing * value:.4g}")
                   for value in (getattr(record.largest, kind) for kind in KINDS)]
        name = f"{label}, {channel}-edge channel" if channel else label
        rows.append(f"| {name} | {passive_design.network_form(record)} | {counts} | "
                    f"{' | '.join(largest)} | [{Path(relative).name}]({study}/{relative}) |")
    return rows


def _networks_section(bl: BaselineResult, studies, spacing: float) -> list[str]:
    """Every design's realised network: form, element counts, largest values, drawing."""
    lines = ["", "## Networks", "",
             "Each design's admittance Y realised as a spring/damper/inerter network "
             "(synth.realize_admittance: the smallest of the Foster and Cauer forms, the "
             "Bott-Duffin construction and, for biquadratics, the five-element bridges, each "
             "checked against Y at 200 frequencies to 1e-8). Y and every element value are "
             "per metre of span (the plant's inputs are forces per metre); one device every "
             f"L = {spacing:g} m of span carries L times the per-metre force, so each of its "
             "springs, dampers and inerters is L times the per-metre value "
             "(`studies.passive_design.network_per_device`). Independent designs have one "
             "network per flap (leading and trailing edge). The far terminal is the ground, "
             "the compliant anchor or the deck, as the design's conventions mount it; "
             "result.json holds each network in full (`network`).", "",
             "| design | form | springs / dampers / inerters | largest spring, per m / per "
             "device [N/m] | largest damper, per m / per device [N s/m] | largest inerter, "
             "per m / per device [kg] | drawing |",
             "|---|---|---|---|---|---|---|"]
    lines += _network_rows("paper's design (baseline)", "baseline", "baseline",
                           bl.network, spacing)
    for (name, result), study in zip(studies, ("first_order", "second_order")):
        for stem, label, entry in passive_design.network_designs(result):
            lines += _network_rows(f"{name}, {label}", study, stem, entry.network, spacing)
    return lines


def _spring_section(studies, speeds) -> list[str]:
    """Designs with springs to ground: physically consistent model, paper's, two mountings."""
    rows = [(name, v.key, v.outcome, result) for name, result in studies
            for v in result.variants if v.key.kind == "springs"]
    if not rows:
        return []
    share = next((v.springs.max_support_share for _, _, v, _ in rows
                  if isinstance(v, DesignEntry) and v.springs.max_support_share is not None), None)
    lines = ["", "## Springs to ground: the physically consistent model, and how the networks "
             "are mounted", "",
             "Each channel is Y = K/s + Y0 (K a spring to ground, Y0 positive real of one "
             "order less), designed with the quartic C at the headline bound and checked with "
             "the exact C(k). With the deck reaction (every mounting but the paper's) a rack "
             "spring also supports the deck; "
             "the support share is the stiffness it adds as a fraction of the deck's own "
             f"(pitch J_d omega_alpha^2, bounded by {_fmt(share, 2)}; heave m_d omega_h^2 "
             "beside it). Mountings: the inertial ground (\"paper\": the deck reaction left out, "
             "\"ground\": with it), a compliant anchor (\"anchor\": the "
             "deck file's [anchor] if it has one, else mass 10% of the deck's, frequency the "
             "deck's heave frequency, damping 2%: models.default_anchor) and the deck itself "
             "(\"hinge\": the network works across the flap hinge). Where no design meets "
             "every U_i the design is made at the highest top speed the critical-speed search "
             "reaches ('top U_i': the U_i below it plus it), and the static evidence and what limits it are quoted.", "",
             "| design | model | top U_i [m/s] | index | critical [m/s] | divergence / flutter "
             "[m/s] | exact C: stable, critical [m/s] | K [N/m per m] | pitch / heave share | "
             "network |", "|---|---|---|---|---|---|---|---|---|---|"]
    notes = []
    for name, key, variant, result in rows:
        model = VariantKey(kind="conventions", conventions=key.conventions).label
        if isinstance(variant, VariantFailure):
            verdict = "failure of the tool" if variant.failure == TOOL_FAILURE else "no design"
            lines.append(f"| {name} | {model} | - | {verdict} | - | - | - | - | - | - |")
            notes.append(f"- {name}, {model}: {_failure_note(variant)}")
            continue
        sp, ev = variant.springs, variant.evaluation
        exact = ev.exact_theodorsen
        exact_text = ("not evaluated" if exact is None else
                      f"{_fmt(exact.stable)}, {_fmt(exact.critical.speed, 2)}")
        lines.append(
            f"| {name} | {model} | {sp.top_speed:.4g} | {_fmt(variant.index)} | "
            f"{_critical(ev)} | {_fmt(sp.divergence_speed, 2)} / "
            f"{_fmt(sp.flutter_speed, 2)} | {exact_text} | "
            f"{', '.join(f'{k:.4g}' for k in sp.spring_stiffness)} | "
            f"{sp.support_shares.pitch:.3f} / {sp.support_shares.heave:.3f} | "
            f"{_network_words(variant.network)} |")
        if sp.evidence is not None:
            row = sp.evidence.divergence_by_chord[0]
            admissible = [x for x in row.divergence_with_rack_spring
                          if sp.max_spring_stiffness is None
                          or at_most(x.spring_stiffness, sp.max_spring_stiffness)]
            best = max(admissible, key=lambda x: x.divergence_speed)
            search = sp.top_speed_search
            notes.append(f"- {name}, {model}: no design found for every U_i up to "
                         f"{max(speeds):g} m/s. Statics: with an admissible rack spring "
                         f"(tabulated up to {best.spring_stiffness:.4g} N/m) the deck diverges "
                         f"at {best.divergence_speed:.2f} m/s at most (exact C "
                         f"{_fmt(best.divergence_speed_exact, 2)} m/s). The critical-speed "
                         f"search (phase 1, then the loop) reaches U_top = "
                         f"{sp.top_speed:.2f} m/s (the U_i below it plus it), limited by "
                         f"{search.limited_by.replace('_', ' ')}: {search.limit[:300]}"
                         + (" (evidence, not a proof, that none exists above)"
                            if search.limited_by == "phase1" else "") + ".")
        if exact is not None and not exact.stable and variant.conventions.mounting == "paper":
            table = min(result.feasibility.divergence_by_chord,
                        key=lambda r: abs(r.flap_chord - variant.flap_chord))
            trend = ", ".join(f"K0 = {x.spring_stiffness:g}: {_fmt(x.divergence_speed_exact, 2)}"
                              for x in table.divergence_with_rack_spring)
            notes.append(f"- {name}, {model}: with the exact C(k) the deck diverges at "
                         f"{_fmt(exact.critical.speed, 2)} m/s < {max(speeds):g} m/s. On the "
                         "paper's mounting (torque only) a rack spring supports nothing: exact-C "
                         f"divergence at chord {table.flap_chord:g} m against the rack spring "
                         f"K0 [N/m]: {trend} m/s. No passive network can help there; what can "
                         "is a mounting that loads the deck (\"ground\" above), or a "
                         "specification ending below the exact-C divergence speed.")
    return lines + [""] + notes


def _between_speeds_section(studies) -> list[str]:
    """Every design's index between the U_i, and the speed-refined designs."""
    lines = ["", "## Between the design speeds", "",
             "The index (11) takes the U_i only. 'Continuous' is the largest ||S||_inf over "
             "the whole design range (a 0.5 m/s sweep, its maximum refined to 1 mm/s; "
             "studies.designs.continuous_index). The speed-refined design adds the worst "
             "speed between the U_i to its plant set and is designed again (warm start) until "
             f"the two agree to {100 * passive_design.SPEED_REFINED_RTOL:g}% "
             "(passive_design.variants._speed_refined).", "",
             "| design | index | continuous (at) | speed-refined: index | continuous (at) | "
             "added speeds [m/s] | agreement | designs |", "|---|---|---|---|---|---|---|---|"]
    for name, result in studies:
        for entry in result.by_radius_bound:
            bound = entry.pinion_radius_bound
            try:
                refined = result.variant(passive_design.speed_refined_key(
                    bound, result.headline_bound))
            except KeyError:     # variants were not asked
                refined = None
            row = (f"| {name}, r <= {bound:g} m | {_fmt(entry.index)} | "
                   f"{_continuous(entry.evaluation)} | ")
            if isinstance(refined, DesignEntry) and refined.speed_refinement is not None:
                how = refined.speed_refinement
                added = ", ".join(f"{u:.2f}" for u in how.added_speeds) or "none"
                row += (f"{_fmt(refined.index)} | {_continuous(refined.evaluation)} | {added} | "
                        f"{round(100 * how.agreement, 3) + 0.0:+.3f}%"   # no "-0.000"
                        f"{'' if how.converged else ' (not met)'} | "
                        f"{how.rounds} |")
            else:
                row += ("not run | - | - | - | - |" if refined is None else
                        f"{refined.error[:120]} | - | - | - | - |")
            lines.append(row)
    return lines


def _limits_section(limits: RobustnessResult, robustness_run) -> list[str]:
    """The bracket per U_i, index versus order, margins, and a Monte Carlo if there is one
    (``robustness_run``: see `report`)."""
    geometry = limits.geometry
    names = [d.name for d in limits.design_norms]
    lines = ["", "## Limits: any controller, higher orders, margins", "",
             f"At the first-order headline geometry (chord {geometry.flap_chord:.4f} m, "
             f"r = {geometry.pinion_radius:g} m), per design speed, the unstructured "
             "optimum inf_K ||(I + P K)^-1||_inf over every stabilising LTI controller is "
             "bracketed: 'lower' is Chen's bound from the RHP poles and zeros "
             "(synth.sensitivity_lower_bound; 1 where a plant lacks either), 'upper' the norm "
             "of an H-infinity controller (synth.sensitivity_upper_estimate). Beside them each "
             "design's ||S_i||_inf. This is the reduced form of `python -m studies.robustness`, "
             "without its Monte Carlo (result in limits/).", "",
             "| U [m/s] | RHP poles | RHP zeros | lower | upper | "
             + " | ".join(names) + " |", "|---" * (5 + len(names)) + "|"]
    for i, row in enumerate(limits.lower_bound):
        lines.append(f"| {row.wind_speed:g} | {row.rhp_poles} | {row.rhp_zeros} | "
                     f"{_fmt(row.lower)} | {_fmt(row.upper)} | "
                     + " | ".join(_fmt(d.per_speed_norm[i]) for d in limits.design_norms)
                     + " |")
    lines += ["", "Index versus network order (symmetric, each order warm-started from the "
              "one below; the gap is to max_i of the lower bound and of the upper estimate at "
              "that geometry: the price of passivity):", "",
              "| r [m] | chord [m] | order | index | gap to lower | gap to upper | converged |",
              "|---|---|---|---|---|---|---|"]
    for row in limits.by_order:
        upper = "-" if row.gap_to_upper is None else f"{100 * row.gap_to_upper:+.2f}%"
        lines.append(f"| {row.pinion_radius_bound:g} | {row.flap_chord:.4f} | {row.order} | "
                     f"{_fmt(row.index)} | {100 * row.gap_to_lower:+.2f}% | {upper} | "
                     f"{_fmt(row.converged)} |")
    lines += ["", "Margins: those the index gamma guarantees at every plant at once (gain "
              "within [gamma/(gamma+1), gamma/(gamma-1)], phase 2 arcsin(1/(2 gamma))), and "
              "the worst balanced disk margin alpha = 1/||S - I/2||_inf over the plants "
              "(synth.guaranteed_margins, synth.disk_margin):", "",
              "| design | index | gain margin | phase margin [deg] | disk alpha | disk gain "
              "interval | disk phase [deg] | worst at [m/s] |", "|---|---|---|---|---|---|---|---|"]
    for row in limits.margins:
        if row.guaranteed is None:      # an unstable loop: no margins (disk alpha 0)
            lines.append(f"| {row.name} | {_fmt(row.index)} | - | - | 0 | - | - | - |")
            continue
        guaranteed, disk = row.guaranteed, row.disk
        low, high = disk.gain_interval
        lines.append(
            f"| {row.name} | {_fmt(row.index)} | [{guaranteed.lower_gain_margin:.3f}, "
            f"{guaranteed.gain_margin:.3f}] | {np.degrees(guaranteed.phase_margin):.1f} | "
            f"{disk.alpha:.4f} | [{_fmt(low, 3)}, {_fmt(high, 3)}] | "
            f"{np.degrees(disk.phase_margin):.1f} | {disk.wind_speed:g} |")
    lines += ["", "![limits/bracket.png](limits/bracket.png)", ""]
    if isinstance(robustness_run, str):
        return lines + [f"Monte Carlo: {robustness_run}"]
    monte_carlo = None if robustness_run is None else robustness_run.monte_carlo
    if monte_carlo is None:
        return lines + ["Monte Carlo: none in this folder (`python -m studies.robustness --out "
                        "DIR/robustness` runs it, about 5 min; the next main job in DIR reports "
                        "its summary here)."]
    lines += [f"Monte Carlo over the deck and flap parameters (DIR/robustness, "
              f"{monte_carlo.samples} samples, seed {monte_carlo.seed}; spread "
              f"{monte_carlo.spread.model_dump()}): per design the closed-loop critical "
              "speed and the "
              "index over the U_i below each sample's own free-flap divergence speed "
              "(quantiles 5/50/95 %).", "",
              "| design | critical speed [m/s] | index | stable at every U_i | critical by "
              "divergence |", "|---|---|---|---|---|"]
    for d in monte_carlo.designs:
        q, i = d.critical_speed_quantiles, d.index_quantiles
        critical = " / ".join(_fmt(v, 2) for v in (q.q05, q.q50, q.q95))
        index = " / ".join(_fmt(v) for v in (i.q05, i.q50, i.q95))
        lines.append(f"| {d.name} | {critical} | {index} | {d.stable_fraction:.3f} | "
                     f"{d.divergence_fraction:.3f} |")
    robust = robustness_run.robust_design
    if robust is not None:
        lines += ["", f"The robust design (first order, chord {robust.flap_chord:.4f} m, r = "
                  f"{robust.pinion_radius:g} m) was synthesised over the nominal plants and "
                  f"{len(robust.added_plants)} plants of {robust.training_samples} training "
                  "samples, drawn from a stream of their own (never the samples above); its "
                  f"nominal index is {_fmt(robust.index)} against the headline's "
                  f"{_fmt(robust.headline_index)} ({100 * robust.nominal_cost:+.2f}%), its "
                  f"worst training index {_fmt(robust.training_index)}; Y(s) = "
                  f"{_poly(robust.compensator.num[0])} / {_poly(robust.compensator.den[0])}."]
    springs = robustness_run.spring_design
    if isinstance(springs, DesignEntry) and springs.springs is not None:
        c = springs.conventions
        lines += ["", f"The design with springs to ground ({c.inertia} inertia, mounting "
                  f"{c.mounting}, the same geometry) has rack springs of "
                  f"{', '.join(f'{k:.0f}' for k in springs.springs.spring_stiffness)} N/m per "
                  f"metre (pitch support share "
                  f"{springs.springs.support_shares.pitch:.3f}) and nominal index "
                  f"{_fmt(springs.index)}; its index speeds stop at each sample's divergence "
                  "with those springs."]
    return lines


def _failure_note(variant: VariantFailure) -> str:
    """A variant without a design in words: "failure of the tool: ..." when the synthesis
    failed for numerical reasons (nothing known about a design), else its error."""
    if variant.failure == TOOL_FAILURE:
        return f"failure of the tool (not evidence of no design): {variant.error[:200]}"
    return variant.error[:200]


def _tool_failures_section(studies, frontier_result: FrontierResult) -> list[str]:
    """Where the tool failed (passive_design.tool_failures and the frontier's trials): those
    solves say nothing about whether a design exists, and the run went on without them."""
    found = [f"{name}: {where}" for name, result in studies
             for where in passive_design.tool_failures(result)]
    rows = (frontier_result.no_springs,) + tuple(frontier_result.by_share) + (
        (frontier_result.paper_coupling.no_springs,) if frontier_result.paper_coupling else ())
    found += [f"frontier, share {row.share:g}: {row.search.limit}"
              for row in rows if row.search.limited_by == "tool_failure"]
    lines = ["", "## Failures of the tool", ""]
    if not found:
        return lines + ["None: every solve without a design ended in the synthesis's verdict "
                        "that it found none (no stabilising start, an infeasible step)."]
    return lines + [f"{len(found)} solves failed for numerical reasons (a solver without a "
                    "usable answer, two norm methods that disagree): they say nothing about "
                    "whether a design exists there, and the studies went on without them.",
                    ""] + [f"- {item[:300]}" for item in found]


def _frontier_section(result: FrontierResult) -> list[str]:
    """The highest top design speed with a certified design, per support share (reduced)."""
    rows = (result.no_springs,) + tuple(result.by_share)
    lines = ["", "## Critical-speed frontier (reduced form)", "",
             f"The highest top design speed U_top with a certified passive design at the "
             f"first-order headline geometry (chord {result.flap_chord:.4f} m, r = "
             f"{result.pinion_radius:g} m), physically consistent model, design speeds "
             f"{result.search.speed_start:g} + k {result.search.speed_spacing:g} "
             f"below U_top plus U_top, U_top by the critical-speed search (phase 1, then the "
             f"loop), bisected to {result.search.resolution:g} m/s "
             "(the reduced form of `python -m studies.frontier`, which uses every U_i, "
             "0.5 m/s and four shares). 'Support alone' is the first unstable speed of the "
             "deck with the same springs and no dampers; 'divergence' the static divergence "
             "with the largest admissible springs, which no passive network can pass.", "",
             "The speed margin is U_top / max U_i - 1: the largest `--speed-margin` of the "
             "design studies that a design of the row's kind meets at this geometry, to the "
             "resolution of this search.", "",
             "| pitch share | max K [N/m per m] | U_top [m/s] | limited by | speed margin | "
             "index at U_top | critical [m/s] (kind) | support alone [m/s] | divergence [m/s] |",
             "|---|---|---|---|---|---|---|---|---|"]
    for row in rows:
        margin = "-" if row.speed_margin is None else f"{100 * row.speed_margin:+.2f}%"
        critical = ("- (-)" if row.critical is None
                    else f"{_fmt(row.critical.speed, 2)} ({row.critical.kind})")
        lines.append(f"| {row.share:g} | {_fmt(row.max_spring_stiffness, 1)} | "
                     f"{_fmt(row.top_speed, 2)} | {row.search.limited_by.replace('_', ' ')} | "
                     f"{margin} | "
                     f"{_fmt(row.index)} | {critical} | {_fmt(row.support_only.speed, 2)} | "
                     f"{_fmt(row.divergence_speed, 2)} |")
    paper = result.paper_coupling
    if paper is not None:
        springs = ", ".join(f"K0 = {x.spring_stiffness:.4g}: {x.divergence_speed:.3f}"
                            for x in paper.divergence_with_rack_spring)
        lines += ["", f"Paper's conventions (torque-only coupling): U_top without springs "
                  f"{_fmt(paper.no_springs.top_speed, 1)} m/s; open-loop divergence "
                  f"{paper.divergence_speed:.3f} m/s, with rack springs [N/m] {springs} m/s: "
                  "springs only lower it there."]
    return lines + ["", "![frontier/frontier.png](frontier/frontier.png)"]


def _aerodynamics_sentence(section) -> str:
    """On a deck with a flutter-derivative table: the table and the hybrid model's assumption
    (models.tabulated_aero), which every report on such a deck states; else empty."""
    if section.aerodynamics is None:
        return ""
    table = section.aerodynamics.flutter_derivatives
    lo, hi = table.reduced_velocity_range
    return (f" Flutter derivatives: {table.source} ({len(table.reduced_velocity)} rows, reduced "
            f"velocity {lo:g}..{hi:g}; {section.aerodynamics.lag_terms} Roger lag"
            f"{'s' if section.aerodynamics.lag_terms != 1 else ''}); "
            f"{HYBRID_ASSUMPTION}.")


def _divergence_sentence(bl: BaselineResult, ol: OpenLoopResult) -> str:
    """Say that the closed loop diverges statically only when the numbers show it."""
    critical = bl.evaluation.critical.speed
    divergence = ol.free_flaps.divergence_speed
    if (bl.evaluation.critical.kind == "divergence"
            and abs(critical / divergence - 1.0) < 1e-6):
        return ("The closed-loop critical speed of the paper's design is the static divergence "
                f"speed of the deck with its flaps ({divergence:.3f} m/s): a network with a "
                "finite Y(0) exerts no static force, so it cannot move divergence.")
    return (f"The closed-loop critical speed ({_fmt(critical, 3)} m/s) is not the open-loop "
            f"divergence speed of the deck with its flaps ({divergence:.3f} m/s).")


def _infeasibility_note(feasibility: Feasibility, row: DivergenceRow) -> str:
    """Static evidence of why no design exists (passive_design.search._feasibility)."""
    springs = row.divergence_with_rack_spring
    best = max(springs, key=lambda x: x.divergence_speed)
    return (f"no stabilising design; open-loop divergence {row.divergence_speed:.2f} m/s "
            f"< max U_i = {feasibility.max_wind_speed:g} m/s, and a passive spring to ground "
            f"K0 on the racks reaches at most {best.divergence_speed:.2f} m/s "
            f"(K0 = {best.spring_stiffness:g} N/m of {[x.spring_stiffness for x in springs]})")


def _poly(coefficients) -> str:
    n = len(coefficients) - 1
    terms = []
    for power, c in zip(range(n, -1, -1), coefficients):
        s = "" if power == 0 else ("s" if power == 1 else f"s^{power}")
        terms.append(f"{c:.6g}{(' ' + s) if s else ''}")
    return "(" + " + ".join(terms) + ")"
