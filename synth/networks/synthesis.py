"""Series-parallel syntheses of a positive-real admittance: Foster, Cauer and Bott-Duffin.

Every construction takes a positive-real Y = num/den (descending coefficients; tested by
`synth.networks.rational.check_positive_real` first) and returns the network or, for the
canonical forms that exist only for some Y, None. Values are in the units of Y.

- Foster forms (Foster 1924; Smith 2002, Sec. V): partial fractions of Y, Z = 1/Y, Y/s or
  Z/s with real nonpositive poles and positive residues: spring-damper or inerter-damper
  networks, four forms.
- Cauer forms: continued fractions about s = infinity or s = 0, removing alternately from
  Y and Z a constant (damper) and a pole (spring or inerter): two-kind ladders, six forms.
- Bott-Duffin (Bott & Duffin 1949), for any positive-real Y: the Foster preamble removes
  the imaginary-axis poles of Y (parallel elements) and of Z (series elements) and the
  minimum of Re Y(j w) (a parallel damper) or of Re Z(j w) (a series damper); what is left
  is a minimum function, which Richards' theorem splits into two functions of lower
  degree (`_richards_step`). Every call works on a frequency- and magnitude-scaled copy of
  its function (roots and coefficients of order one) and scales the element values back.

References
----------
R. Bott and R. J. Duffin, "Impedance synthesis without use of transformers", J. Applied
Physics 20, 816, 1949.
P. I. Richards, "A special class of functions with positive real part in a half-plane",
Duke Math. J. 14, 777-786, 1947.
M. C. Smith, "Synthesis of mechanical networks: the inerter", IEEE Trans. Automatic Control
47(10), 1648-1662, 2002.
"""

from __future__ import annotations

import numpy as np

from synth.exceptions import NotPositiveRealError, NotRealizableError
from synth.networks.elements import Element, Graph, Network
from synth.networks.rational import (AxisTerm, evaluate, minimum_real_part, remove_axis_poles,
                                     remove_pair, root_uncertainty, scale_frequency,
                                     trim_rounding)

__all__ = ["CANONICAL_FORMS", "bott_duffin", "canonical_form", "join", "rescale"]

#: In scaled units (|Y| of order one), an element value below this is a rounding residue and
#: is dropped; it changes Y by 1e-12 of its scale, a millionth of the self-check's CHECK_CAP.
ELEMENT_TOL = 1e-12

#: A remainder's value at its known minimum point j w1 below this many times its rounding
#: bound is an exact zero (_minimum_function Notes): the bound counts each operation once, and
#: the computed m and w1 add a few roundings more (m is Re f at the computed w1, a simple
#: stationary point polished to rounding; w1 errs by ~u, moving rest(j w1) by |rest'| u).
ZERO_FACTOR = 16.0

#: Unit roundoff of IEEE-754 double precision.
_U = np.finfo(float).eps / 2

#: In scaled units, a real pole closer than this to s = 0 is the pole at s = 0.
ZERO_POLE = 1e-9

#: Cauer ladders: the step taken on Y and on Z = 1/Y in turn, "constant" (a damper) or
#: "pole" (a spring or an inerter), at s = infinity or s = 0.
_LADDERS = {
    "cauer spring-damper about infinity": (("constant", "infinity"), ("pole", "infinity")),
    "cauer spring-damper about zero": (("pole", "zero"), ("constant", "zero")),
    "cauer inerter-damper about infinity": (("pole", "infinity"), ("constant", "infinity")),
    "cauer inerter-damper about zero": (("constant", "zero"), ("pole", "zero")),
    "cauer spring-inerter about infinity": (("pole", "infinity"), ("pole", "infinity")),
    "cauer spring-inerter about zero": (("pole", "zero"), ("pole", "zero")),
}

#: Foster forms: which function is expanded in partial fractions (Smith 2002, Sec. V).
_FOSTERS = {"foster Y": ("Y", False), "foster Z": ("Z", False),
            "foster Y/s": ("Y", True), "foster Z/s": ("Z", True)}

#: Every canonical form `canonical_form` builds, in the order they are preferred on a tie.
CANONICAL_FORMS = tuple(_FOSTERS) + tuple(_LADDERS)

#: The element of a removed term, by the side it is removed from (Y: in parallel, its
#: admittance is the term; Z: in series, its impedance is the term) and by where its pole is.
_POLE_KIND = {("Y", "zero"): "spring", ("Y", "infinity"): "inerter",
              ("Z", "zero"): "inerter", ("Z", "infinity"): "spring"}


def _precision_error(what: str) -> NotRealizableError:
    return NotRealizableError(f"the synthesis lost precision: {what}; Y is too badly "
                              "conditioned for double precision")


def join(connection: str, parts):
    """``parts`` in series or parallel, nested parts of the same connection flattened."""
    flat = []
    for part in parts:
        if isinstance(part, Network) and part.connection == connection:
            flat.extend(part.parts)
        else:
            flat.append(part)
    return flat[0] if len(flat) == 1 else Network(connection, tuple(flat))


def rescale(node, gain: float, omega0: float):
    """The network of gain * Y(s / omega0) from the network of Y(s).

    A spring's K/s becomes gain omega0 K / s, an inerter's b s becomes gain b s / omega0 and
    a damper's c becomes gain c.
    """
    if isinstance(node, Element):
        factor = {"spring": gain * omega0, "damper": gain, "inerter": gain / omega0}[node.kind]
        return Element(node.kind, node.value * factor)
    if isinstance(node, Graph):
        return Graph(node.nodes, node.terminals,
                     tuple((ends, rescale(part, gain, omega0)) for ends, part in node.edges))
    return Network(node.connection, tuple(rescale(p, gain, omega0) for p in node.parts))


def _value(side: str, kind: str, term_value: float) -> Element:
    """The element whose admittance (side Y) or impedance (side Z) is the removed term."""
    return Element(kind, term_value if side == "Y" else 1.0 / term_value)


def _axis_element(side: str, term: AxisTerm):
    """The element(s) of one removed imaginary-axis term (Smith 2002, Fig. 2 symbols).

    A pair value*s/(s^2 + w^2) is, as an admittance, a spring K = value in series with an
    inerter b = value/w^2; as an impedance, an inerter b = 1/value in parallel with a spring
    K = w^2/value.
    """
    if term.where != "pair":
        return _value(side, _POLE_KIND[side, term.where], term.value)
    if side == "Y":
        return Network("series", (Element("spring", term.value),
                                  Element("inerter", term.value / term.omega ** 2)))
    return Network("parallel", (Element("inerter", 1.0 / term.value),
                                Element("spring", term.omega ** 2 / term.value)))


# --- Foster forms -------------------------------------------------------------------------

def _foster(num, den, side: str, weighted: bool):
    """Partial fractions of f = Y or Z (times 1/s if ``weighted``), or None.

    f = a0 + r0/s + sum_i r_i/(s + p_i) (plus a1 s when f has a pole at infinity) with every
    coefficient >= 0 and p_i > 0 real: each term is an element or a two-element branch.
    """
    f_num, f_den = (num, den) if side == "Y" else (den, num)
    if weighted:
        f_den = np.append(f_den, 0.0)
    if f_num.size > f_den.size + 1:
        return None
    direct, remainder = np.polydiv(f_num, f_den)
    poles = np.roots(f_den)
    radius = root_uncertainty(f_den, poles)  # each pole's rounding: real, simple, RHP within it
    if np.any(np.abs(poles.imag) > radius):
        return None  # a complex pair
    order = np.argsort(poles.real)
    poles, radius = poles.real[order], radius[order]
    if poles.size and (poles[-1] > radius[-1]
                       or np.any(np.diff(poles) <= radius[1:] + radius[:-1])):
        return None  # a right half-plane or repeated pole: not a Foster form
    residues = np.polyval(remainder, poles) / np.polyval(np.polyder(f_den), poles)
    direct = np.concatenate([np.zeros(2 - direct.size), direct])  # [a1, a0]
    if min(direct.min(), residues.min(initial=0.0)) < -ELEMENT_TOL:
        return None
    # the kind of each term before the 1/s weight is undone: a1 s, a0, r0/s, r/(s + p)
    pole_at_infinity, constant, pole_at_zero = (("inerter", "damper", "spring") if side == "Y"
                                                else ("spring", "damper", "inerter"))
    if weighted:  # f/s: a1 s of f/s would be an s^2 in f, a0 is f's pole at infinity, ...
        if direct[0] > ELEMENT_TOL:
            return None
        pole_at_infinity, constant, pole_at_zero = None, pole_at_infinity, constant
    parts = []
    for kind, value in ((pole_at_infinity, direct[0]), (constant, direct[1])):
        if value > ELEMENT_TOL:
            parts.append(_value(side, kind, value))
    for pole, residue in zip(poles, residues):
        if residue <= ELEMENT_TOL:
            continue
        p = -pole
        if p <= ZERO_POLE:
            parts.append(_value(side, pole_at_zero, residue))
            continue
        parts.append(_foster_branch(side, weighted, residue, p))
    if not parts:
        return None
    return join("parallel" if side == "Y" else "series", parts)


def _foster_branch(side: str, weighted: bool, r: float, p: float) -> Network:
    """The two-element branch of the Foster term r/(s + p) (or r s/(s + p) if weighted).

    Y = r/(s + p): spring r in series with damper r/p (a Maxwell element);
    Y = r s/(s + p): damper r in series with inerter r/p;
    Z = r/(s + p): inerter 1/r in parallel with damper p/r;
    Z = r s/(s + p): damper 1/r in parallel with spring p/r.
    """
    if side == "Y":
        first = Element("damper", r) if weighted else Element("spring", r)
        second = Element("inerter" if weighted else "damper", r / p)
        return Network("series", (first, second))
    first = Element("damper", 1.0 / r) if weighted else Element("inerter", 1.0 / r)
    second = Element("spring" if weighted else "damper", p / r)
    return Network("parallel", (first, second))


# --- Cauer forms --------------------------------------------------------------------------

def _extract(num, den, step):
    """Remove one ladder step from f = num/den: (value, num, den), value None if impossible.

    The coefficient that the removal makes zero in exact arithmetic is dropped (at s =
    infinity) or set to zero (at s = 0), so the next step sees the exact pole or zero.
    """
    what, where = step
    if where == "infinity":
        offset = num.size - den.size  # 1: pole at infinity, 0: finite, -1: zero there
        wanted = 1 if what == "pole" else 0
        if offset != wanted:  # nothing to take here, or a pole where a constant is due
            return (0.0, num, den) if offset < wanted else (None, num, den)
        value = num[0] / den[0]
        shifted = np.append(den, 0.0) if what == "pole" else den
        return value, trim_rounding(np.polysub(num, value * shifted)[1:], np.max(np.abs(num))), den
    if what == "pole":
        if den[-1] != 0.0:
            return 0.0, num, den
        if den.size < 2 or den[-2] == 0.0:
            return None, num, den  # a double pole at s = 0: not positive real, no ladder
        value = num[-1] / den[-2]
        rest = np.polysub(num, value * den[:-1])
        return value, trim_rounding(rest[:-1], np.max(np.abs(num))), den[:-1]
    if den[-1] == 0.0:
        return None, num, den
    value = num[-1] / den[-1]
    rest = trim_rounding(np.polysub(num, value * den), np.max(np.abs(num)))
    rest[-1] = 0.0
    return value, rest, den


def _snap_zero(p: np.ndarray) -> np.ndarray:
    """p with a constant term that is a rounding residue set to 0: a root of magnitude
    ~|p[-1] / p[-2]| < ZERO_POLE (scaled units) is the root at s = 0."""
    if p.size > 1 and p[-1] != 0.0 and abs(p[-1]) < ZERO_POLE * abs(p[-2]):
        p = p.copy()
        p[-1] = 0.0
    return p


def _cauer(num, den, steps):
    """The Cauer ladder of ``steps`` (see _LADDERS), or None if a value is negative."""
    scale = float(np.max(np.abs(num)))
    recorded, side, idle = [], 0, 0
    f_num, f_den = _snap_zero(num), _snap_zero(den)
    for _ in range(2 * (num.size + den.size) + 2):
        value, f_num, f_den = _extract(f_num, f_den, steps[side])
        if value is None or value < -ELEMENT_TOL:
            return None
        if value > ELEMENT_TOL:
            what, where = steps[side]
            recorded.append((side, "damper" if what == "constant"
                             else _POLE_KIND["YZ"[side], where], value))
            idle = 0
        else:
            idle += 1
        if not np.max(np.abs(f_num), initial=0.0) > ELEMENT_TOL * scale:
            break
        if idle > 2:
            return None  # neither side can take a step: f is not of this ladder's kind
        f_num, f_den, side = _snap_zero(f_den), _snap_zero(f_num), 1 - side
    else:
        return None
    node = None
    for side, kind, value in reversed(recorded):
        element = _value("YZ"[side], kind, value)
        node = element if node is None else join(("parallel", "series")[side], [element, node])
    return node


def canonical_form(num, den, form: str):
    """The Foster or Cauer network ``form`` (one of CANONICAL_FORMS) of Y, or None.

    ``num, den`` are scaled (O(1) roots); the network is in the same scaled units.
    """
    if form in _FOSTERS:
        return _foster(num, den, *_FOSTERS[form])
    return _cauer(num, den, _LADDERS[form])


# --- Bott-Duffin --------------------------------------------------------------------------

def bott_duffin(num, den, *, search: bool = True):
    """A Bott-Duffin network of the positive-real Y = num/den and its Richards step count.

    Parameters
    ----------
    num, den : ndarray
        Y, coprime and positive real, in any units (each call rescales).
    search : bool
        False: the plain construction (Bott & Duffin 1949): the preamble on Y first, then on
        Z, and a Richards step whenever a minimum function is left. True: at every stage
        also try the other order of the minimum-real-part removals and every canonical form
        (CANONICAL_FORMS) of what is left, and keep the network with the fewest elements.

    Returns
    -------
    network : Element or Network
        Values in the units of Y.
    steps : int
        Number of Richards steps in it.
    """
    gain, omega0, num_n, den_n = scale_frequency(num, den)
    node, steps = _bott_duffin_scaled(num_n, den_n, search)
    return rescale(node, gain, omega0), steps


def _smallest(candidates):
    return min(candidates, key=lambda c: (c[0].size, c[0].size - c[0].count()["damper"]))


def _bott_duffin_scaled(num, den, search: bool):
    if num.size == 1 and den.size == 1:
        return Element("damper", num[0] / den[0]), 0
    for side, f_num, f_den in (("Y", num, den), ("Z", den, num)):
        try:
            terms, rest_num, rest_den = remove_axis_poles(f_num, f_den, side)
        except NotPositiveRealError as error:  # Y was tested positive real at the entry
            raise _precision_error(str(error)) from error
        if terms:  # the Foster preamble: axis poles of Y in parallel, of Z in series
            parts = [_axis_element(side, term) for term in terms]
            steps = 0
            if np.max(np.abs(rest_num)) > ELEMENT_TOL:
                rest_y = (rest_num, rest_den) if side == "Y" else (rest_den, rest_num)
                node, steps = bott_duffin(*rest_y, search=search)
                parts.append(node)
            return join("parallel" if side == "Y" else "series", parts), steps
    candidates = []
    if search:
        candidates += [(node, 0) for node in (canonical_form(num, den, form)
                                              for form in CANONICAL_FORMS) if node is not None]
    removed = False
    for side, f_num, f_den in (("Y", num, den), ("Z", den, num)):
        if removed and not search:
            break
        m, x = minimum_real_part(f_num, f_den)
        if not (m > ELEMENT_TOL or (abs(m) <= ELEMENT_TOL and x in (0.0, np.inf))):
            continue
        removed = True  # the minimum of Re f: a damper, or a zero at s = 0 or infinity
        rest = np.polysub(f_num, m * f_den)
        if x == 0.0:
            rest[-1] = 0.0
        elif x == np.inf:
            rest = rest[1:]  # f is biproper here: a strictly proper one has an axis pole of Z
        rest = trim_rounding(rest, np.max(np.abs(f_num)))
        if np.isfinite(x) and x > 0.0:  # a minimum function, its minimum known: no search
            node, steps = _minimum_function(f_num, f_den, rest, m, side, np.sqrt(x), search)
        else:
            node, steps = bott_duffin(*((rest, f_den) if side == "Y" else (f_den, rest)),
                                      search=search)
        if m > ELEMENT_TOL:
            node = join("parallel" if side == "Y" else "series", [_value(side, "damper", m), node])
        candidates.append((node, steps))
    if not removed:  # Y itself is a minimum function (Notes of _minimum_function)
        m, x = minimum_real_part(num, den)
        if not (np.isfinite(x) and x > 0.0) or abs(m) > 1e-6:
            raise _precision_error(f"the minimum function has min Re Y = {m:.3g} at w^2 = "
                                   f"{x:.3g}")
        candidates.append(_richards_step(num, den, float(np.sqrt(x)), search))
    return _smallest(candidates)


def _minimum_function(f_num, f_den, rest, m: float, side: str, w1: float, search: bool):
    """The network of f - m, f = f_num/f_den (side Y: the admittance; Z: the impedance) with
    its minimum Re f(j w1) = m > 0 at 0 < w1 < infinity; ``rest`` = f_num - m f_den.

    Notes
    -----
    f - m is a minimum function: Re (f - m)(j w) >= 0 with a double zero at w1. Its value
    there is j X1, X1 = Im f(j w1). Since d/dw Re f(j w) = 0 at w1, f'(j w1) is real, so f - m
    has a zero near j w1 at s = j w1 - j X1 / f'(j w1) + O(X1^2): off the axis by only
    O(X1^2). The remainder's own preamble would have to find that zero again as a root of
    ``rest`` and w1 again as the minimum of Re 1/(f - m) beside it, and both are
    ill-conditioned for small X1: a root O(X1^2) off the axis passes for an axis root long
    before X1 reaches rounding (X1 = 1e-5 puts it 1e-10 off), and snapping it onto the axis
    moves f by O(X1), not O(X1^2); Re 1/(f - m) = Re (f - m) / |f - m|^2 with |f - m| ~ |X1|
    near w1 carries the rounding of Re (f - m) amplified by 1/X1^2. Both are avoided by
    deciding on X1, the first-order quantity, at the known w1:

    - ``rest(j w1) = 0`` in exact arithmetic (X1 = 0: f - m has the zero pair +-j w1):
      |rest(j w1)| <= ZERO_FACTOR (n + 1) u sum_k (|f_num_k| + m |f_den_k|) w1^k, the
      rounding of forming ``rest`` (one product and one difference per coefficient) and of
      its Horner evaluation (Higham 2002, Sec. 5.1) with ZERO_FACTOR for the rounding of m
      and w1 themselves. Then 1/(f - m) has the pole pair +-j w1, removed with the known w1
      by exact division (`_known_pair`): a Foster pair of two elements, degree n - 2 left;
    - otherwise a Richards step (`_richards_step`) at the known w1, on whichever of f - m
      and 1/(f - m) is the admittance.
    """
    pair = np.array([1.0, 0.0, w1 ** 2])
    size = (np.polyval(np.abs(f_num), w1) + m * np.polyval(np.abs(f_den), w1))
    if abs(np.polyval(rest, 1j * w1)) <= ZERO_FACTOR * rest.size * _U * size:
        return _known_pair(f_den, np.polydiv(rest, pair)[0], w1, "Z" if side == "Y" else "Y",
                           search)
    gain, omega0, num, den = scale_frequency(*((rest, f_den) if side == "Y" else (f_den, rest)))
    node, steps = _richards_step(num, den, w1 / omega0, search)
    return rescale(node, gain, omega0), steps


def _richards_step(num, den, w1: float, search: bool):
    """Bott & Duffin's split of a minimum function Y (scaled) into two lower-degree networks.

    Notes
    -----
    Y has Re Y(j w1) = 0 and Y(j w1) = j X1 != 0 at the given w1 > 0: its minimum point,
    known from the removal that made Y (`_minimum_function`), or found on a Y that is a
    minimum function itself. Richards' function R(s) = (k Y(s) - s Y(k)) / (k Y(k) - s Y(s))
    is positive real for every k > 0 (Richards 1947) and Y = Y(k) (k R + s) / (k + s R), that
    is (Bott & Duffin 1949)

        Y = series( parallel(spring k Y(k), Y(k)/R), parallel(inerter Y(k)/k, Y(k) R) ).

    k is chosen so that R vanishes at +-j w1 (if X1 > 0: Y(k)/k = X1/w1) or has poles there
    (if X1 < 0: k Y(k) = -w1 X1); either way both Y(k)/R and Y(k) R carry an axis pole or
    zero pair that the preamble removes, leaving degree n - 2 each. R's numerator and
    denominator share the factor (s - k); it and the known s^2 + w1^2 are divided out
    exactly, not found again as roots.
    """
    X1 = float(evaluate(num, den, 1j * w1).imag)
    s_den = np.append(den, 0.0)  # s den(s)
    s_num = np.append(num, 0.0)
    # the equation for k: Y(k)/k = X1/w1, or k Y(k) = -w1 X1, times den(k)
    equation = np.polysub(num, (X1 / w1) * s_den) if X1 > 0 else np.polyadd(s_num, w1 * X1 * den)
    candidates = np.roots(equation)
    roots = [r.real for r, radius in zip(candidates, root_uncertainty(equation, candidates))
             if abs(r.imag) <= radius and r.real > 0.0]
    if not roots:
        raise _precision_error(f"no k > 0 solves the Richards condition at w1 = {w1:.3g}")
    k = min(roots, key=lambda r: abs(np.log(r)))
    slope = np.polyder(equation)
    for _ in range(2):  # Newton polish of a simple root
        k = k - np.polyval(equation, k) / np.polyval(slope, k)
    Yk = float(evaluate(num, den, k).real)
    factor = np.array([1.0, -k])
    R_num, _ = np.polydiv(np.polysub(k * num, Yk * s_den), factor)
    R_den, _ = np.polydiv(np.polysub(Yk * k * den, s_num), factor)
    R_num = trim_rounding(R_num, np.max(np.abs(R_num)))
    R_den = trim_rounding(R_den, np.max(np.abs(R_den)))
    pair = np.array([1.0, 0.0, w1 ** 2])
    # Y(k)/R = Yk R_den/R_num and Y(k) R = Yk R_num/R_den; the factor s^2 + w1^2 of R_num
    # (X1 > 0) or R_den (X1 < 0) is divided out here and its pole pair removed with the
    # known w1: as a parallel branch of the function it is a pole of, a series one of the other
    reduced = np.polydiv(R_num if X1 > 0 else R_den, pair)[0]
    other = R_den if X1 > 0 else R_num
    poles_side = _known_pair(Yk * other, reduced, w1, "Y", search)
    zeros_side = _known_pair(other, Yk * reduced, w1, "Z", search)
    first, second = (poles_side, zeros_side) if X1 > 0 else (zeros_side, poles_side)
    node = Network("series", (join("parallel", [Element("spring", k * Yk), first[0]]),
                              join("parallel", [Element("inerter", Yk / k), second[0]])))
    return node, 1 + first[1] + second[1]


def _known_pair(num, d1, omega: float, side: str, search: bool):
    """The network of f = num / ((s^2 + omega^2) d1) (side Y: f is the admittance; side Z:
    f is the impedance), its pole pair removed with the known omega."""
    term, rest = remove_pair(num, d1, omega)
    if not term.value > 0.0:
        raise _precision_error(f"the Richards pair at w1 = {omega:.4g} has residue "
                               f"{term.value / 2:.3g}")
    parts = [_axis_element(side, term)]
    steps = 0
    if np.max(np.abs(rest)) > ELEMENT_TOL * np.max(np.abs(num)):
        node, steps = bott_duffin(*((rest, d1) if side == "Y" else (d1, rest)), search=search)
        parts.append(node)
    return join("parallel" if side == "Y" else "series", parts), steps
