"""Spring, damper and inerter networks that realise a positive-real admittance.

Force-velocity analogy (Smith 2002): the admittance Y(s) = F / v of a spring K is K/s, of a
damper c is c, of an inerter b is b s; parallel connections add admittances, series
connections add impedances 1/Y. A network closes the loop as u = -Y(s) y on the velocity y
across it (the convention of synth). Values are in the units of Y (a damper's those of Y, a
spring's those of Y per second, an inerter's those of Y times seconds), whose names the
caller gives (``units``; `synth.networks.elements.NEUTRAL_UNITS` by default).

`realize_admittance` realises every proper positive-real Y. It builds each candidate that
exists for Y and keeps the one with the fewest elements (then the fewest springs and
inerters):

- the four Foster and six Cauer forms (two-kind networks: spring-damper, inerter-damper,
  spring-inerter; `synth.networks.synthesis`);
- the Bott-Duffin construction (Bott & Duffin 1949), which exists for every PR Y, with its
  Foster preamble searched over both orders of the minimum-real-part removals and over the
  canonical forms of every remainder. For a biquadratic this search contains the
  series-parallel networks with at most two reactive elements of Jiang & Smith (2011),
  which realise exactly the regular biquadratics: when the minimum of
  Re Y(j w) (or of Re 1/Y(j w)) is at w = 0 or infinity its removal leaves a zero there,
  whose removal as a series (parallel) element leaves a first-order remainder;
- for biquadratics, the five-element bridges with two reactive elements and three dampers
  (`synth.networks.bridge`), the smallest networks for some non-regular ones.

Every candidate is checked against Y on `synth.networks.check.check_grid` before it can be returned,
to a tolerance derived from its own rounding (`synth.networks.check`: a rounding floor, or the
spread of the construction rerun on perturbed coefficients, never above CHECK_CAP).

References
----------
R. Bott and R. J. Duffin, "Impedance synthesis without use of transformers", J. Applied
Physics 20, 816, 1949.
J. Z. Jiang and M. C. Smith, "Regular positive-real functions and five-element network
synthesis for electrical and mechanical networks", IEEE Trans. Automatic Control 56(6),
1275-1290, 2011.
M. C. Smith, "Synthesis of mechanical networks: the inerter", IEEE Trans. Automatic Control
47(10), 1648-1662, 2002.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from synth.compensator import normalize_coefficients
from synth.exceptions import InvalidInputError, NotPositiveRealError, NotRealizableError
from synth.networks.bridge import bridge
from synth.networks.check import CHECK_CAP, check_grid, check_realization, self_check
from synth.networks.elements import (NEUTRAL_UNITS, Element, Graph, Network, check_units,
                                     network_from_json_dict, with_units)
from synth.networks.rational import check_positive_real, scale_frequency
from synth.networks.synthesis import CANONICAL_FORMS, bott_duffin, canonical_form, rescale

__all__ = ["Element", "Graph", "Network", "Realization", "METHODS", "CHECK_CAP",
           "network_from_json_dict", "realize_admittance", "check_grid", "check_realization"]

logger = logging.getLogger(__name__)

#: What `realize_admittance` can be asked for: the smallest candidate, the plain Bott-Duffin
#: construction, one canonical form, or the five-element bridge of a biquadratic.
METHODS = ("smallest", "bott-duffin", "bridge") + CANONICAL_FORMS


@dataclass(frozen=True)
class Realization:
    """A network that realises Y, with the record of how it was found and checked.

    Attributes
    ----------
    network : Element, Network or Graph
        Values in the units of Y, each element naming its units (``units`` of
        :func:`realize_admittance`).
    form : str
        The construction: a name in CANONICAL_FORMS, "foster preamble" (the Bott-Duffin
        preamble alone reduced Y), "bott-duffin" (with Richards steps) or "bridge".
    richards_steps : int
        Richards steps in the network (0 unless form is "bott-duffin").
    check_error : float
        Largest relative error of the network's admittance against Y on the check grid.
    check_tolerance : float
        The error the self-check accepted for this network (`synth.networks.check`).
    alternatives : tuple of (str, int)
        Every candidate that passed the self-check: its form and number of elements.
    """

    network: Element | Network | Graph
    form: str
    richards_steps: int
    check_error: float
    alternatives: tuple
    check_tolerance: float

    def admittance(self, s):
        """The network's Y(s) at complex frequencies ``s`` [rad/s], in the units of Y."""
        return self.network.admittance(s)

    def count(self) -> dict:
        """Elements by kind: {"spring": n, "damper": n, "inerter": n}."""
        return self.network.count()

    @property
    def size(self) -> int:
        """Total number of elements."""
        return self.network.size

    def describe(self) -> str:
        return self.network.describe()

    def to_json_dict(self) -> dict:
        """The network's JSON form (synth.networks.elements) with the record added."""
        return {**self.network.to_json_dict(), "description": self.describe(),
                "elements": self.count(), "form": self.form,
                "richards_steps": self.richards_steps, "check_error": self.check_error,
                "check_tolerance": self.check_tolerance,
                "alternatives": [{"form": form, "elements": n} for form, n in self.alternatives]}


def _coefficients(num, den) -> tuple[np.ndarray, np.ndarray]:
    """Validated, leading-zero-free coefficients; improper Y is a positive-real failure."""
    try:
        n_raw = np.trim_zeros(np.atleast_1d(np.asarray(num, dtype=float)), "f")
        d_raw = np.trim_zeros(np.atleast_1d(np.asarray(den, dtype=float)), "f")
        improper = (n_raw.ndim == d_raw.ndim == 1 and 0 < d_raw.size < n_raw.size
                    and np.all(np.isfinite(n_raw)) and np.all(np.isfinite(d_raw)))
    except (TypeError, ValueError):
        improper = False  # malformed: normalize_coefficients names the problem
    if improper:
        raise NotPositiveRealError(
            f"Y is not a proper positive-real function: improper, deg num = {n_raw.size - 1} "
            f"> deg den = {d_raw.size - 1} (a pole at s = infinity)")
    n, d = (np.asarray(c) for c in normalize_coefficients(num, den, "Y"))
    n = np.trim_zeros(n, "f")
    if n.size == 0:
        raise InvalidInputError("Y: expected a nonzero admittance, found Y = 0 (an open "
                                "connection needs no network)")
    return n, d


def _candidates(num_n, den_n, method: str):
    """(form, scaled network, Richards steps, construction) of the constructions ``method``
    asks for, the bridge aside (`_checked` tries it only where it can be smaller); the
    construction maps scaled coefficients to a scaled network or None (the self-check's
    reruns)."""
    found = []
    if method in ("bott-duffin", "smallest"):
        search = method == "smallest"

        def construction(n, d, search=search):
            return bott_duffin(n, d, search=search)[0]

        node, steps = bott_duffin(num_n, den_n, search=search)
        found.append(("bott-duffin" if steps else "foster preamble", node, steps, construction))
    if method in ("bott-duffin", "bridge"):
        return found
    forms = CANONICAL_FORMS if method == "smallest" else (method,)
    canonical = [(form, canonical_form(num_n, den_n, form), 0,
                  lambda n, d, form=form: canonical_form(n, d, form)) for form in forms]
    return [c for c in canonical + found if c[1] is not None]


#: Elements of a bridge of `synth.networks.bridge`: tried only if nothing smaller was found.
BRIDGE_SIZE = 5


def _in_units(construction):
    """The construction of scaled coefficients as one of coefficients in the units of Y."""
    def rebuild(num, den):
        gain, omega0, num_n, den_n = scale_frequency(num, den)
        node = construction(num_n, den_n)
        return None if node is None else rescale(node, gain, omega0)
    return rebuild


def _checked(num, den, method: str):
    """Every candidate of ``method`` that passes the self-check, and the errors of the others."""
    gain, omega0, num_n, den_n = scale_frequency(num, den)
    candidates = _candidates(num_n, den_n, method)
    passed, failed = [], []

    def check(form, node, steps, construction):
        network = rescale(node, gain, omega0)
        record = self_check(network, num, den, _in_units(construction))
        if record.passed:
            passed.append((form, network, steps, record))
        else:
            logger.debug("candidate %s of Y = %s/%s misses Y by %.2e > %.2e", form, num.tolist(),
                         den.tolist(), record.error, record.tolerance)
            failed.append(f"{form}: {record.error:.2e} > {record.tolerance:.2e}")

    for candidate in candidates:
        check(*candidate)
    if method == "bridge" or (method == "smallest"
                              and min((c[1].size for c in passed), default=np.inf) > BRIDGE_SIZE):
        node = bridge(num_n, den_n)
        if node is not None:  # reruns polish the bridge found from its values (network_bridge)
            check("bridge", node, 0, lambda n, d, start=node: bridge(n, d, start=start))
    return passed, failed


def realize_admittance(num, den, *, method: str = "smallest",
                       units: Mapping[str, str] = NEUTRAL_UNITS) -> Realization:
    """A spring/damper/inerter network whose admittance is Y(s) = num(s)/den(s).

    Parameters
    ----------
    num, den : sequence of float
        Coefficients of Y in descending powers of s [rad/s]; Y proper and positive real
        (common pole-zero pairs are cancelled first).
    method : str, keyword-only
        "smallest" (default): the candidate with the fewest elements (module docstring);
        "bott-duffin": the plain Bott-Duffin construction (Foster preamble on Y, then on
        1/Y, and a Richards step for every minimum function; no search); "bridge": the
        five-element bridge of a biquadratic; or one name of CANONICAL_FORMS.
    units : mapping kind -> str, keyword-only
        The names of the units of each kind's value, for every element of the network
        (e.g. {"spring": "N/m", "damper": "N s/m", "inerter": "kg"} for a Y in N s/m);
        default `NEUTRAL_UNITS` ("[Y]/s", "[Y]", "[Y] s"). They name the values' units and
        do not change them.

    Returns
    -------
    Realization
        The network (``.network``, values in the units of Y) and its record; its admittance
        matches Y to ``.check_tolerance`` (at most CHECK_CAP) on `check_grid`.

    Raises
    ------
    InvalidInputError
        Malformed coefficients, Y = 0, an unknown ``method``, a ``method`` whose form
        does not exist for this Y, or ``units`` without a name for each kind.
    NotPositiveRealError
        Y is not positive real; the message names the failing condition (improper, a pole
        in the open right half-plane, a repeated or negative-residue imaginary-axis pole,
        Re Y(j w) < 0 at a named frequency).
    NotRealizableError
        Only when every candidate failed the self-check (lost precision on a badly
        conditioned Y), or a pole of Y is too badly conditioned to be placed on or off
        the imaginary axis: every positive-real Y has a Bott-Duffin network.
    """
    if method not in METHODS:
        raise InvalidInputError(f"method: expected one of {METHODS}, found {method!r}")
    units = check_units(units)
    num, den = check_positive_real(*_coefficients(num, den))
    passed, failed = _checked(num, den, method)
    if not passed:
        if not failed:
            raise InvalidInputError(f"method {method!r}: Y = {num.tolist()}/{den.tolist()} has "
                                    "no network of this form")
        raise NotRealizableError(f"every realisation of Y = {num.tolist()}/{den.tolist()} "
                                 f"failed the self-check (relative errors > tolerances: "
                                 f"{', '.join(failed)}; at most {CHECK_CAP:g}): Y is too badly "
                                 "conditioned")
    order = {form: k for k, (form, *_rest) in enumerate(passed)}
    form, network, steps, record = min(passed, key=lambda c: (
        c[1].size, c[1].size - c[1].count()["damper"], order[c[0]]))
    return Realization(with_units(network, units), form, steps, record.error,
                       tuple((f, n.size) for f, n, _, _ in passed), record.tolerance)
