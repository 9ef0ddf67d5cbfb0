"""Two-terminal spring/damper/inerter networks: elements, series-parallel nests and graphs.

Force-velocity analogy (Smith 2002): the admittance Y(s) = F / v of a spring K is K/s, of a
damper c is c, of an inerter b is b s. Parallel connections add admittances, series
connections add impedances 1/Y. A general two-terminal graph (e.g. a bridge) is evaluated by
nodal analysis. Values are in the units of the admittance Y that the network realises: a
damper's in those of Y, a spring's in those of Y per second, an inerter's in those of Y times
seconds. Each element carries the name of its units, for its description and its JSON: the
caller's (e.g. N/m, N s/m and kg per metre of span for a force per unit span against a
velocity), or `NEUTRAL_UNITS`, which name them by Y alone.

JSON forms (``to_json_dict`` / `network_from_json_dict`):

- element: ``{"kind": "spring" | "damper" | "inerter", "value": float, "units": str}``
  (read without "units": the kind's `NEUTRAL_UNITS`)
- series-parallel: ``{"connection": "series" | "parallel", "parts": [...]}``
- graph: ``{"graph": {"nodes": N, "terminals": [a, b],
  "edges": [{"between": [i, j], "element": {...}}, ...]}}``, nodes numbered 0..N-1, the
  rack at terminal a and the ground (or the anchor) at terminal b; an edge's "element" is
  any of these three forms.

Every non-element form also carries ``"description"`` (`describe`) and ``"elements"``
(`count`).

References
----------
M. C. Smith, "Synthesis of mechanical networks: the inerter", IEEE Trans. Automatic Control
47(10), 1648-1662, 2002.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from synth.exceptions import InvalidInputError

__all__ = ["Element", "Graph", "Network", "KINDS", "NEUTRAL_UNITS", "check_units",
           "network_from_json_dict", "with_units"]

#: Element kinds, in the order `count` reports them.
KINDS = ("spring", "damper", "inerter")

#: The units of each kind's value where the caller names none, by those of the admittance Y
#: (written [Y]): Y = c for a damper, K/s for a spring (s in 1/s), b s for an inerter.
NEUTRAL_UNITS = {"spring": "[Y]/s", "damper": "[Y]", "inerter": "[Y] s"}


def check_units(units, name: str = "units") -> dict:
    """A units mapping, validated: a name (non-empty str) for each of `KINDS`, no other key.

    Raises
    ------
    InvalidInputError
        Naming ``name``, the keys expected and what was found.
    """
    if not (isinstance(units, Mapping) and set(units) == set(KINDS)
            and all(isinstance(v, str) and v.strip() for v in units.values())):
        found = dict(units) if isinstance(units, Mapping) else type(units).__name__
        raise InvalidInputError(f"{name}: expected a mapping of {list(KINDS)} to non-empty unit "
                                f"names, found {found!r}")
    return {kind: units[kind] for kind in KINDS}


@dataclass(frozen=True)
class Element:
    """One mechanical element.

    Parameters
    ----------
    kind : {"spring", "damper", "inerter"}
        Spring of stiffness K, admittance K/s; damper of rate c, admittance c; inerter of
        inertance b, admittance b s.
    value : float
        K, c or b, > 0 and finite, in ``units``.
    units : str, optional
        The name of the value's units; default: the kind's `NEUTRAL_UNITS`.
    """

    kind: str
    value: float
    units: str = ""

    def __post_init__(self):
        if self.kind not in KINDS:
            raise InvalidInputError(f"Element kind: expected one of {KINDS}, found {self.kind!r}")
        if not (np.isfinite(self.value) and self.value > 0.0):
            raise InvalidInputError(f"Element value: expected a positive finite {self.kind} "
                                    f"value, found {self.value!r}")
        if not isinstance(self.units, str):
            raise InvalidInputError(f"Element units: expected a str, found {self.units!r}")
        if not self.units.strip():
            object.__setattr__(self, "units", NEUTRAL_UNITS[self.kind])

    def admittance(self, s):
        """Y(s) at complex frequencies ``s`` [rad/s] (any shape), in the units of Y."""
        s = np.asarray(s, dtype=complex)
        if self.kind == "spring":
            with np.errstate(divide="ignore", invalid="ignore"):
                return self.value / s
        return self.value * s if self.kind == "inerter" else np.full(s.shape, self.value + 0j)

    def describe(self) -> str:
        return f"{self.kind} {self.value:.6g} {self.units}"

    def count(self) -> dict:
        """Number of elements of each kind, {"spring": n, "damper": n, "inerter": n}."""
        return {kind: int(kind == self.kind) for kind in KINDS}

    @property
    def size(self) -> int:
        """Total number of elements."""
        return 1

    def to_json_dict(self) -> dict:
        return {"kind": self.kind, "value": float(self.value), "units": self.units}


def _sum_counts(parts) -> dict:
    counts = [part.count() for part in parts]
    return {kind: sum(c[kind] for c in counts) for kind in KINDS}


@dataclass(frozen=True)
class Network:
    """Two or more elements or sub-networks joined in "series" or "parallel"."""

    connection: str
    parts: tuple

    def __post_init__(self):
        if self.connection not in ("series", "parallel"):
            raise InvalidInputError("Network connection: expected 'series' or 'parallel', "
                                    f"found {self.connection!r}")
        if len(self.parts) < 2:
            raise InvalidInputError(f"Network parts: expected at least two, found {len(self.parts)}")

    def admittance(self, s):
        """Y(s) at complex frequencies ``s`` [rad/s] (any shape), in the units of Y."""
        values = [part.admittance(s) for part in self.parts]
        if self.connection == "parallel":
            return sum(values)
        with np.errstate(divide="ignore", invalid="ignore"):
            return 1.0 / sum(1.0 / v for v in values)

    def describe(self) -> str:
        return f"{self.connection}(" + ", ".join(p.describe() for p in self.parts) + ")"

    def count(self) -> dict:
        """Number of elements of each kind, {"spring": n, "damper": n, "inerter": n}."""
        return _sum_counts(self.parts)

    @property
    def size(self) -> int:
        """Total number of elements."""
        return sum(self.count().values())

    def to_json_dict(self) -> dict:
        return {"connection": self.connection,
                "parts": [part.to_json_dict() for part in self.parts],
                "description": self.describe(), "elements": self.count()}


@dataclass(frozen=True)
class Graph:
    """A two-terminal network on a general graph (e.g. a bridge), evaluated by nodal analysis.

    Parameters
    ----------
    nodes : int
        Number of nodes, numbered 0..nodes-1.
    terminals : (int, int)
        The rack node a and the ground (anchor) node b.
    edges : tuple of ((int, int), Element | Network | Graph)
        Each edge's end nodes and what sits on it.
    """

    nodes: int
    terminals: tuple
    edges: tuple

    def __post_init__(self):
        a, b = self.terminals
        if not (self.nodes >= 2 and a != b and 0 <= min(a, b) and max(a, b) < self.nodes):
            raise InvalidInputError(f"Graph terminals: expected two distinct nodes in "
                                    f"0..{self.nodes - 1}, found {self.terminals!r}")
        for (i, j), _ in self.edges:
            if i == j or not (0 <= min(i, j) and max(i, j) < self.nodes):
                raise InvalidInputError(f"Graph edge: expected two distinct nodes in "
                                        f"0..{self.nodes - 1}, found {(i, j)!r}")

    def admittance(self, s):
        """Y(s) between the terminals at complex frequencies ``s`` [rad/s], in the units of Y.

        Notes
        -----
        With the Laplacian L(s) = sum_e y_e(s) (e_i - e_j)(e_i - e_j)^T, the ground terminal b
        removed and the interior nodes I eliminated, Y = L_aa - L_aI L_II^-1 L_Ia (the Schur
        complement: the current into a for a unit velocity at a and zero net force at I).
        """
        s = np.asarray(s, dtype=complex)
        flat = s.reshape(-1)
        laplacian = np.zeros((flat.size, self.nodes, self.nodes), dtype=complex)
        for (i, j), part in self.edges:
            y = np.broadcast_to(part.admittance(flat), flat.shape)
            laplacian[:, i, i] += y
            laplacian[:, j, j] += y
            laplacian[:, i, j] -= y
            laplacian[:, j, i] -= y
        a, b = self.terminals
        interior = [k for k in range(self.nodes) if k not in (a, b)]
        y_aa = laplacian[:, a, a]
        if interior:
            l_ii = laplacian[:, interior][:, :, interior]
            l_ia = laplacian[:, interior, a]
            y_aa = y_aa - np.einsum("ni,ni->n", laplacian[:, a, interior],
                                    np.linalg.solve(l_ii, l_ia[..., None])[..., 0])
        return y_aa.reshape(s.shape)

    def describe(self) -> str:
        edges = ", ".join(f"{i}-{j}: {part.describe()}" for (i, j), part in self.edges)
        a, b = self.terminals
        return f"graph(rack {a}, ground {b}; {edges})"

    def count(self) -> dict:
        """Number of elements of each kind, {"spring": n, "damper": n, "inerter": n}."""
        return _sum_counts(part for _, part in self.edges)

    @property
    def size(self) -> int:
        """Total number of elements."""
        return sum(self.count().values())

    def to_json_dict(self) -> dict:
        return {"graph": {"nodes": self.nodes, "terminals": list(self.terminals),
                          "edges": [{"between": [i, j], "element": part.to_json_dict()}
                                    for (i, j), part in self.edges]},
                "description": self.describe(), "elements": self.count()}


def network_from_json_dict(data: dict):
    """The Element, Network or Graph of a ``to_json_dict`` form (module docstring).

    Raises
    ------
    InvalidInputError
        ``data`` is none of the three forms, or a value is out of range.
    """
    if not isinstance(data, dict):
        raise InvalidInputError(f"network JSON: expected an object, found {data!r}")
    try:
        if "kind" in data:
            return Element(data["kind"], float(data["value"]), str(data.get("units", "")))
        if "connection" in data:
            return Network(data["connection"],
                           tuple(network_from_json_dict(p) for p in data["parts"]))
        if "graph" in data:
            graph = data["graph"]
            return Graph(int(graph["nodes"]), tuple(int(t) for t in graph["terminals"]),
                         tuple(((int(e["between"][0]), int(e["between"][1])),
                                network_from_json_dict(e["element"])) for e in graph["edges"]))
    except (KeyError, TypeError, IndexError, ValueError) as error:
        if isinstance(error, InvalidInputError):
            raise
        raise InvalidInputError(f"network JSON: malformed {data!r} ({error!r})") from error
    raise InvalidInputError("network JSON: expected a 'kind', 'connection' or 'graph' key, "
                            f"found keys {sorted(data)}")


def with_units(network, units: Mapping[str, str]):
    """The same network (an Element, Network or Graph) with every element's units named by
    ``units`` (kind -> name, validated by `check_units`); the values are not changed."""
    units = check_units(units)
    if isinstance(network, Element):
        return Element(network.kind, network.value, units[network.kind])
    if isinstance(network, Network):
        return Network(network.connection, tuple(with_units(p, units) for p in network.parts))
    if isinstance(network, Graph):
        return Graph(network.nodes, network.terminals,
                     tuple((ends, with_units(part, units)) for ends, part in network.edges))
    raise InvalidInputError(f"network: expected an Element, Network or Graph, found "
                            f"{type(network).__name__}")
