"""The design study's networks: records, drawings and per-device values.

`network_record` realises a design's admittance (synth.realize_admittance; one record per
channel for independent channels, CHANNELS), `network_per_device` scales a record to one
device every L m of span, `network_designs` / `network_drawings` / `network_anchor` /
`network_form` name what is drawn and how, and `plot_networks` draws it
(studies.figures.plot_network).
"""

from __future__ import annotations

import json
from pathlib import Path

from pydantic import TypeAdapter

from synth import NotPositiveRealError, NotRealizableError, PassiveCompensator, realize_admittance
from synth.networks.elements import network_from_json_dict

from ..designs import Conventions
from ..records import (ELEMENT_UNITS, DesignEntry, DesignNetwork, DesignStudyResult,
                       NotRealised, PerChannel, Realised)


#: The channels of a compensator K = diag(Y_l, Y_t), in its order: the leading- and the
#: trailing-edge flap's network.
CHANNELS = ("leading", "trailing")


def network_record(comp: PassiveCompensator) -> DesignNetwork:
    """The realised network of a design (a record's ``network``), values per metre of span.

    A symmetric design: the Realised record of its admittance (synth.networks.realize.
    realize_admittance). Independent channels: PerChannel, one record per channel in
    CHANNELS order, counts summed and largest values taken over the realised channels. A
    channel that cannot be realised is NotRealised with synth's reason.
    """
    def realise(num, den) -> Realised | NotRealised:
        try:
            return Realised.of(realize_admittance(num, den, units=ELEMENT_UNITS))
        except (NotRealizableError, NotPositiveRealError) as error:
            # the realisation tests positive realness again by its own computation (at the
            # certificate's tolerance, synth.compensator.PR_RTOL) and may refuse by rounding,
            # or find Y too badly conditioned: say so instead of drawing a network
            return NotRealised(reason=str(error))

    if comp.is_symmetric():
        return realise(comp.num[0], comp.den[0])
    return PerChannel.of([realise(n, d) for n, d in zip(comp.num, comp.den)])


_NETWORK = TypeAdapter(DesignNetwork)


def network_per_device(network: DesignNetwork, spacing: float) -> DesignNetwork:
    """The network of one device every ``spacing`` m of span, from one per metre of span.

    Parameters
    ----------
    network : Realised, NotRealised or PerChannel
        A design's network record (`network_record`, independent channels
        included), values per metre of span.
    spacing : float
        The span L [m] between two devices, > 0.

    Returns
    -------
    Realised, NotRealised or PerChannel
        The same record with every element value, and ``largest``, times L; descriptions
        rewritten. Units stay N/m, N s/m, kg, now per device.

    Notes
    -----
    The plant's input u is a force per metre of span [N/m] and Y = u / y per metre. A device
    every L m takes the place of the distributed force on a strip L m long (the sectional
    model: the deck moves as one section over the strip), so it exerts F = L u = (L Y) y: its
    admittance is L Y. Multiplying every element value by L gives exactly that: a spring's
    K/s, a damper's c and an inerter's b s each become L times as large; a parallel
    connection sums admittances and a series connection gives 1 / sum 1/(L Y_k) = L Y; a
    graph's Laplacian is linear in the edge admittances, and so is its Schur complement
    (synth.networks.elements.Graph.admittance). So springs, dampers and inerters all scale
    by L, with the topology unchanged.
    """
    def scale(node: dict) -> dict:
        """A network part's JSON (synth.networks.elements forms) or a record's, scaled."""
        scaled = dict(node)
        if "kind" in node:
            scaled["value"] = spacing * float(node["value"])
        if "parts" in node:
            scaled["parts"] = [scale(part) for part in node["parts"]]
        if "graph" in node:
            scaled["graph"] = {**node["graph"], "edges": [
                {**edge, "element": scale(edge["element"])} for edge in node["graph"]["edges"]]}
        if "network" in node:
            scaled["network"] = scale(node["network"])
            scaled["description"] = network_from_json_dict(scaled["network"]).describe()
        if "channels" in node:
            scaled["channels"] = [scale(channel) for channel in node["channels"]]
        if "largest" in node:
            scaled["largest"] = {kind: None if value is None else spacing * value
                                 for kind, value in node["largest"].items()}
        if "description" in node and ("parts" in node or "graph" in node):
            scaled["description"] = network_from_json_dict(scaled).describe()
        return scaled

    return _NETWORK.validate_json(json.dumps(scale(network.model_dump(mode="json"))))


#: The far terminal of a network as drawn, per mounting (Conventions.mounting): the ground
#: (with or without the deck reaction), the deck for the hinge network, the anchor, the proof
#: mass.
NETWORK_TERMINALS = {"paper": "ground", "ground": "ground", "hinge": "deck",
                     "anchor": "anchor", "proof": "proof mass"}


def network_anchor(conventions: Conventions) -> str:
    """The far terminal of a design's network as drawn (`NETWORK_TERMINALS` of its
    mounting): "ground", "deck", "anchor" or "proof mass"."""
    return NETWORK_TERMINALS[conventions.mounting]


def network_designs(result: DesignStudyResult) -> list[tuple[str, str, DesignEntry]]:
    """(file stem, label, entry) of every design of a study: each bound on r (stem
    "r_le_<bound>m"), then each variant that has a design (VariantKey.slug and .label; a
    VariantFailure has no network, and a speed-refined design that added no speed is its
    bound's design, drawn once)."""
    designs = [(f"r_le_{e.pinion_radius_bound:g}m", f"r <= {e.pinion_radius_bound:g} m", e)
               for e in result.by_radius_bound]
    return designs + [(key.slug, key.label, entry) for key, entry in result.designs()
                      if entry.speed_refinement is None or entry.speed_refinement.added_speeds]


def network_drawings(stem: str, network: DesignNetwork) -> list[tuple[str, str | None, Realised]]:
    """(path relative to the study's folder, channel or None, realised network) of each
    drawing of one design's network (`network_record`): "networks/<stem>.png", or for
    independent channels "networks/<stem>_<channel>.png" per channel (CHANNELS); none for
    a network that was not realised."""
    if isinstance(network, PerChannel):
        return [(f"networks/{stem}_{channel}.png", channel, part)
                for channel, part in zip(CHANNELS, network.channels)
                if isinstance(part, Realised)]
    return [(f"networks/{stem}.png", None, network)] if isinstance(network, Realised) else []


def network_form(record: Realised) -> str:
    """The construction of a realised network (synth.Realization.form), in words."""
    form = record.form
    if form == "foster preamble":
        return "Bott-Duffin, no Richards step (Foster preamble)"
    if form.startswith("foster "):
        return f"Foster ({form.removeprefix('foster ')})"
    if form.startswith("cauer "):
        return f"Cauer ({form.removeprefix('cauer ')})"
    if form == "bott-duffin":
        steps = record.richards_steps
        return f"Bott-Duffin ({steps} Richards step{'s' if steps != 1 else ''})"
    return "bridge" if form == "bridge" else form


def plot_networks(designs, out: Path) -> list[Path]:
    """Draw each design's network (studies.figures.plot_network) into out/networks/.

    designs : iterable of (stem, title, network, anchor): the file stem, the figure's title,
        the `network_record` and the far terminal's label (`network_anchor`).
    """
    from ..figures import plot_network

    out = Path(out)
    paths = []
    for stem, title, network, anchor in designs:
        for relative, channel, part in network_drawings(stem, network):
            (out / relative).parent.mkdir(parents=True, exist_ok=True)
            counts = ", ".join(f"{n} {kind}{'s' if n > 1 else ''}"
                               for kind, n in part.elements.model_dump().items() if n)
            where = f", {channel}-edge channel" if channel else ""
            paths.append(plot_network(
                part.network.model_dump(mode="json"),
                f"{title}{where}: {network_form(part)} ({counts})", out / relative,
                anchor=anchor))
    return paths


def _network_summary(network: DesignNetwork, spacing: float) -> str:
    """Element counts and the largest values of one device every ``spacing`` m of span
    (L times the per-metre values: see `network_per_device`)."""
    if isinstance(network, NotRealised):
        return f"none ({network.reason})"
    counts = ", ".join(f"{n} {kind}{'s' if n > 1 else ''}"
                       for kind, n in network.elements.model_dump().items() if n)
    values = ", ".join(f"{kind} {spacing * value:.4g} {ELEMENT_UNITS[kind]}"
                       for kind, value in network.largest.model_dump().items()
                       if value is not None)
    return f"{counts}; largest per device every {spacing:g} m of span: {values}"
