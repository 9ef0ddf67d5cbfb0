"""A design's realised spring/damper/inerter network (synth.networks.realize), as a record.

Every value is per metre of span: springs in N/m, dampers in N s/m, inerters in kg, each per
metre (`ELEMENT_UNITS`, which the studies give synth.realize_admittance: synth knows no units). ``network`` of a design record means this, and only
this: the realisation synth built and checked (the paper's Fig. 7 values of the baseline are
``fig7_elements`` of studies.records.baseline).
"""

from __future__ import annotations

import json
from typing import Annotated, Any, Literal, Union

from pydantic import Discriminator, Field, Tag, TypeAdapter

from synth.networks.elements import KINDS, network_from_json_dict

from .base import Finite, Record

__all__ = ["ELEMENT_UNITS", "ElementCounts", "LargestValues", "ElementPart", "SeriesParallel", "GraphEdge",
           "GraphBody", "GraphPart", "NetworkPart", "Alternative", "Realised", "NotRealised",
           "PerChannel", "DesignNetwork", "largest_values"]


#: The units of a rack network's element values, each per metre of span: a network of the
#: rack admittance Y [N s/m per metre] (force per metre of span against a rack velocity).
ELEMENT_UNITS = {"spring": "N/m", "damper": "N s/m", "inerter": "kg"}


class ElementCounts(Record):
    """How many elements of each kind a network has."""

    spring: int = Field(ge=0)
    damper: int = Field(ge=0)
    inerter: int = Field(ge=0)


class LargestValues(Record):
    """The largest value of each kind in a network; null for a kind it lacks."""

    spring: Finite | None = Field(description="[N/m per metre of span]; null: no spring")
    damper: Finite | None = Field(description="[N s/m per metre of span]; null: no damper")
    inerter: Finite | None = Field(description="[kg per metre of span]; null: no inerter")


class ElementPart(Record):
    """One element (synth.networks.elements.Element)."""

    kind: Literal["spring", "damper", "inerter"]
    value: Finite = Field(gt=0, description="K [N/m], c [N s/m] or b [kg], per metre of span")
    units: Literal["N/m", "N s/m", "kg"] = Field(description="the units of value, per metre "
                                                            "of span")


class SeriesParallel(Record):
    """Two or more parts joined in series or in parallel (synth.networks.elements.Network)."""

    connection: Literal["series", "parallel"]
    parts: tuple[NetworkPart, ...] = Field(min_length=2)
    description: str = Field(description="the nest in words (synth's describe)")
    elements: ElementCounts


class GraphEdge(Record):
    """One edge of a two-terminal graph and what sits on it."""

    between: tuple[int, int] = Field(description="the edge's end nodes")
    element: NetworkPart


class GraphBody(Record):
    """A two-terminal graph (e.g. a bridge), evaluated by nodal analysis."""

    nodes: int = Field(ge=2, description="number of nodes, numbered 0..nodes-1")
    terminals: tuple[int, int] = Field(description="the rack node and the ground (or "
                                                   "anchor) node")
    edges: tuple[GraphEdge, ...]


class GraphPart(Record):
    """A network on a general graph (synth.networks.elements.Graph)."""

    graph: GraphBody
    description: str
    elements: ElementCounts


def _part_kind(value: Any) -> str:
    keys = value if isinstance(value, dict) else getattr(type(value), "model_fields", {})
    return "element" if "kind" in keys else "graph" if "graph" in keys else "series_parallel"


#: A network's JSON form in synth.networks.elements: an element, a series-parallel nest or a
#: graph, told apart by their keys ("kind", "connection", "graph").
NetworkPart = Annotated[Union[Annotated[ElementPart, Tag("element")],
                              Annotated[SeriesParallel, Tag("series_parallel")],
                              Annotated[GraphPart, Tag("graph")]],
                        Discriminator(_part_kind)]

SeriesParallel.model_rebuild()
GraphEdge.model_rebuild()

_PART = TypeAdapter(NetworkPart)


class Alternative(Record):
    """A candidate realisation that passed the self-check."""

    form: str = Field(description="its construction (synth.networks.realize Realization.form)")
    elements: int = Field(ge=1, description="its number of elements")


def largest_values(parts) -> LargestValues:
    """The largest value of each kind over the network parts ``parts`` (None: kind absent)."""
    largest: dict[str, float | None] = dict.fromkeys(KINDS)

    def visit(part) -> None:
        if isinstance(part, ElementPart):
            old = largest[part.kind]
            largest[part.kind] = part.value if old is None else max(old, part.value)
        elif isinstance(part, SeriesParallel):
            for child in part.parts:
                visit(child)
        else:
            for edge in part.graph.edges:
                visit(edge.element)

    for part in parts:
        visit(part)
    return LargestValues(**largest)


class Realised(Record):
    """A network that realises Y (synth.networks.realize.Realization), checked against Y."""

    status: Literal["realised"] = "realised"
    network: NetworkPart = Field(description="the network, from the rack to the ground "
                                             "(or the anchor)")
    description: str = Field(description="the network in words")
    elements: ElementCounts
    form: str = Field(description="the construction: a canonical form, \"foster "
                                  "preamble\", \"bott-duffin\" or \"bridge\"")
    richards_steps: int = Field(ge=0, description="Richards steps (0 unless bott-duffin)")
    check_error: Finite = Field(description="largest relative error of the network's "
                                            "admittance against Y on the check grid [-]")
    check_tolerance: Finite = Field(description="the error the self-check accepted for this "
                                                "network (synth.networks.check) [-]")
    alternatives: tuple[Alternative, ...] = Field(description="every candidate that passed "
                                                              "the self-check")
    largest: LargestValues

    @classmethod
    def of(cls, realization) -> Realised:
        """The record of a synth.networks.realize.Realization."""
        network = _PART.validate_json(json.dumps(realization.network.to_json_dict()))
        return cls(network=network, description=realization.describe(),
                   elements=ElementCounts(**realization.count()), form=realization.form,
                   richards_steps=int(realization.richards_steps),
                   check_error=float(realization.check_error),
                   check_tolerance=float(realization.check_tolerance),
                   alternatives=tuple(Alternative(form=f, elements=int(n))
                                      for f, n in realization.alternatives),
                   largest=largest_values([network]))

    def to_synth(self):
        """The synth.networks.elements Element, Network or Graph."""
        return network_from_json_dict(self.network.model_dump(mode="json"))


class NotRealised(Record):
    """A certified Y that synth's network construction refused (its own positive-real test,
    at the certificate's tolerance, failed by rounding, or Y is too badly conditioned to
    realise): no network is drawn."""

    status: Literal["not_realised"] = "not_realised"
    reason: str = Field(description="synth's error message")


class PerChannel(Record):
    """Independent channels: one network per channel."""

    status: Literal["per_channel"] = "per_channel"
    channels: tuple[Annotated[Union[Realised, NotRealised], Discriminator("status")], ...] = (
        Field(min_length=2, description="one per channel, in port order (leading edge, "
                                        "trailing edge)"))
    elements: ElementCounts = Field(description="summed over the realised channels")
    largest: LargestValues = Field(description="over the realised channels")

    @classmethod
    def of(cls, channels) -> PerChannel:
        realised = [c for c in channels if isinstance(c, Realised)]
        return cls(channels=tuple(channels),
                   elements=ElementCounts(**{k: sum(getattr(c.elements, k) for c in realised)
                                             for k in KINDS}),
                   largest=largest_values([c.network for c in realised]))


#: What ``network`` of a design holds, told apart by ``status``.
DesignNetwork = Annotated[Union[Realised, NotRealised, PerChannel], Discriminator("status")]
