"""Tests of synth/networks/realize.py: realised networks reproduce the admittance they realise."""

import contextlib

import numpy as np
import pytest
from numpy.testing import assert_allclose

import synth.networks.realize
from network_cases import realise_checked
from synth.certify.positive_real import certify_positive_real
from synth.compensator import PR_RTOL
from synth.exceptions import InvalidInputError, NotPositiveRealError, NotRealizableError
from synth.networks.realize import (CANONICAL_FORMS, CHECK_CAP, Element, Graph, Network, check_grid,
                                    check_realization, network_from_json_dict, realize_admittance)
from synth.networks.bridge import BRIDGE_EDGES, bridge_admittance
from synth.networks.elements import NEUTRAL_UNITS, with_units
from synth.networks.check import SPREAD_FACTOR, rounding_floor, self_check
from synth.networks.synthesis import canonical_form

OMEGA = np.logspace(-3, 3, 61)


def polynomial_ratio(num, den, s):
    return np.polyval(num, s) / np.polyval(den, s)


def counts(spring=0, damper=0, inerter=0):
    return {"spring": spring, "damper": damper, "inerter": inerter}


@pytest.mark.parametrize("num, den, elements", [
    ([2.0, 6.0], [1.0, 0.5], counts(damper=2, spring=1)),        # lag, the paper's Fig. 7
    ([2.0, 1.0], [1.0, 3.0], counts(damper=2, inerter=1)),       # lead
    ([3.0], [1.0], counts(damper=1)),                              # plain damper
    ([3.0, 4.0], [1.0, 0.0], counts(damper=1, spring=1)),        # damper parallel spring
    ([4.0], [1.0, 0.0], counts(spring=1)),                         # spring to ground
    # (s+2)(s+4)/((s+1)(s+3)): interlaced, pole first -> two Maxwell branches
    ([1.0, 6.0, 8.0], [1.0, 4.0, 3.0], counts(damper=3, spring=2)),
    # (s+1)(s+3)/((s+2)(s+4)): interlaced, zero first -> two inerter-damper stages in series
    ([1.0, 4.0, 3.0], [1.0, 6.0, 8.0], counts(damper=3, inerter=2)),
    ([20936.0141, 20936.0141 * 1.2639], [1.0, 0.2687], counts(damper=2, spring=1)),
    # 2 s/(s^2 + 4): a spring 2 N/m in series with an inerter 0.5 kg (lossless)
    ([2.0, 0.0], [1.0, 0.0, 4.0], counts(spring=1, inerter=1)),
])
def test_network_admittance_equals_y(num, den, elements):
    realization = realize_admittance(num, den)
    s = 1j * OMEGA
    # the library's rule on this grid: the first-order rounding floor of the exact network
    # (synth.networks.check Notes), or the tolerance its check earned
    rtol = max(rounding_floor(realization.network, np.array(num), np.array(den), OMEGA),
               realization.check_tolerance)
    assert_allclose(realization.admittance(s), polynomial_ratio(num, den, s), rtol=rtol)
    assert realization.count() == elements
    assert realization.size == sum(elements.values())


def test_paper_lag_is_fig_7():
    k, z0, p0 = 20936.0141, 1.2639, 0.2687
    network = realize_admittance([k, k * z0], [1.0, p0]).network
    assert isinstance(network, Network) and network.connection == "parallel"
    damper, branch = network.parts
    # Foster values of a bilinear: a partial fraction and a root of a linear polynomial, each
    # a few roundings from the closed form, cond ~ z0 / (z0 - p0) = 1.3; 1e-12 = 4500 u ...
    assert damper.value == pytest.approx(k, rel=1e-12)                      # D1 = k
    spring, damper2 = branch.parts
    # ... and the scaling to O(1) and back (by k ~ 2e4 and omega0) adds a few more roundings
    assert spring.value == pytest.approx(k * (z0 - p0), rel=1e-12)          # K1
    assert damper2.value == pytest.approx(k * (z0 / p0 - 1.0), rel=1e-12)   # D2


# Y = (s+2)(s+4)/((s+1)(s+3)), a spring-damper admittance; Z = 1/Y an inerter-damper one.
SPRING_DAMPER = ([1.0, 6.0, 8.0], [1.0, 4.0, 3.0])
INERTER_DAMPER = ([1.0, 4.0, 3.0], [1.0, 6.0, 8.0])


@pytest.mark.parametrize("form, y, kinds", [
    ("foster Y", SPRING_DAMPER, {"spring", "damper"}),
    ("foster Z/s", SPRING_DAMPER, {"spring", "damper"}),
    ("cauer spring-damper about infinity", SPRING_DAMPER, {"spring", "damper"}),
    ("cauer spring-damper about zero", SPRING_DAMPER, {"spring", "damper"}),
    ("foster Z", INERTER_DAMPER, {"inerter", "damper"}),
    ("foster Y/s", INERTER_DAMPER, {"inerter", "damper"}),
    ("cauer inerter-damper about infinity", INERTER_DAMPER, {"inerter", "damper"}),
    ("cauer inerter-damper about zero", INERTER_DAMPER, {"inerter", "damper"}),
    ("cauer spring-inerter about infinity", ([1.0, 0.0, 1.0], [1.0, 0.0, 3.0, 0.0]),
     {"spring", "inerter"}),
    ("cauer spring-inerter about zero", ([1.0, 0.0, 1.0], [1.0, 0.0, 3.0, 0.0]),
     {"spring", "inerter"}),
])
def test_canonical_forms(form, y, kinds):
    """Each canonical form of a second-order two-kind Y: 5 elements (2 reactive) for the
    spring/inerter-damper ones, and the form's own kinds only (Smith 2002, Sec. V)."""
    realization = realize_admittance(*y, method=form)
    assert realization.form == form
    assert {k for k, n in realization.count().items() if n} == kinds
    # a Foster or Cauer form of an O(1) second-order Y loses nothing beyond rounding: its
    # error stays below the first-order rounding floor of the exact network
    assert realization.check_error <= rounding_floor(realization.network, *map(np.array, y))
    if "damper" in kinds:
        assert realization.count()["damper"] == 3 and realization.size == 5


def test_canonical_form_that_does_not_exist():
    with pytest.raises(InvalidInputError, match="no network of this form"):
        realize_admittance(*SPRING_DAMPER, method="foster Z")
    assert "foster Z" in CANONICAL_FORMS


def test_bott_duffin_of_a_minimum_biquadratic():
    """(s^2 + s + 1)/(s^2 + s + 4) is a minimum function ((sqrt(4) - sqrt(1))^2 = 1 * 1: min
    Re Y(j w) = 0 at w = sqrt(2)): Bott & Duffin's construction uses one Richards step, six
    reactive elements and two dampers (Bott & Duffin 1949; Jiang & Smith 2011, Sec. I)."""
    y = ([1.0, 1.0, 1.0], [1.0, 1.0, 4.0])
    plain = realize_admittance(*y, method="bott-duffin")
    assert plain.form == "bott-duffin" and plain.richards_steps == 1
    assert plain.count()["damper"] == 2 and plain.size == 8
    best = realize_admittance(*y)
    # with one Richards step on O(1) values, still within the exact network's rounding floor
    assert best.size <= plain.size
    for realization in (plain, best):
        assert realization.check_error <= rounding_floor(realization.network, *map(np.array, y))


def test_bicubic_with_a_spring_to_ground():
    """Y = 1/s + a PR biquadratic: the spring to ground comes out first (Foster preamble)."""
    num = np.polyadd(np.polymul([1.0, 0.0], [1.0, 1.0, 1.0]), [1.0, 1.0, 4.0])
    den = np.polymul([1.0, 0.0], [1.0, 1.0, 4.0])
    realization = realize_admittance(num, den)
    assert realization.network.connection == "parallel"
    assert Element("spring", 1.0) in realization.network.parts
    assert realization.check_error <= rounding_floor(realization.network, num, den)  # as above


def test_rescaled_problem_gives_the_same_network():
    """Y(s) -> g Y(s / w0): springs scale by g w0, dampers by g, inerters by g / w0."""
    num, den = np.array([1.0, 0.3, 2.0]), np.array([1.0, 1.0, 1.5])
    g, w0 = 1e4, 30.0
    base = realize_admittance(num, den)
    powers = w0 ** np.arange(2, -1, -1)  # n(s / w0): the coefficient of s^k over w0^k
    scaled = realize_admittance(g * num / powers, den / powers)
    assert scaled.count() == base.count()
    s = 1j * check_grid(num, den)
    # each network is within its check_tolerance of its Y on its check grid, and the two Y
    # are each other rescaled up to the rounding of the scaled coefficients (a few u times
    # the O(1) conditioning of these quadratics, covered by the floors in the tolerances)
    assert_allclose(scaled.admittance(s * w0), g * base.admittance(s),
                    rtol=base.check_tolerance + scaled.check_tolerance)


@pytest.mark.parametrize("num, den, message", [
    ([1.0, 1.0, 4.0], [1.0, 0.2, 2.0], r"Re Y\(j w\) = -?[0-9.e+-]+ < 0 at w = 1\.\d+ rad/s"),
    ([1.0], [1.0, -1.0], r"pole in the open right half-plane at s = 1"),
    ([1.0, -1.0], [1.0, 0.0], r"pole at s = 0 has a negative residue"),
    ([-1.0, 0.0], [1.0, 0.0, 1.0], r"imaginary-axis pole at s = 0\+1j has residue"),
    ([1.0, 0.0, 0.0], [1.0, 1.0], r"improper, deg num = 2 > deg den = 1"),
    ([1.0], [1.0, 0.0, 2.0, 0.0, 1.0], r"repeated pole on the imaginary axis"),
    ([1.0], [1.0, 1.0, 0.0, 0.0], r"pole of order 2 at s = 0"),
])
def test_non_positive_real_input_is_rejected(num, den, message):
    with pytest.raises(NotPositiveRealError, match=message):
        realize_admittance(num, den)


def test_barely_positive_real_input_is_accepted_and_barely_not_is_rejected():
    """(sqrt(a f) - sqrt(c d))^2 <= b e with equality at b = 1 for (s^2+bs+1)/(s^2+s+4)."""
    realize_admittance([1.0, 1.0, 1.0], [1.0, 1.0, 4.0])
    # b = 1 - 100 PR_RTOL: min cos(phase Y) = -4.7e-5, about 47 PR_RTOL below zero
    with pytest.raises(NotPositiveRealError, match="< 0 at w"):
        realize_admittance([1.0, 1.0 - 100 * PR_RTOL, 1.0], [1.0, 1.0, 4.0])


def test_a_certified_admittance_is_not_refused_as_not_positive_real():
    """One tolerance (synth.compensator.PR_RTOL) for the certificate and the realisation's
    entry test: Y = (s^2 + b s + 1)/(s^2 + s + 4) with b = 1 - 0.3 PR_RTOL dips to
    cos(phase Y) = -1.4e-7 (0.14 PR_RTOL, inside the tolerance), so the certificate passes
    and the realisation may find it too badly conditioned (it is a lossless boundary case)
    but must not call it not positive real."""
    num, den = [1.0, 1.0 - 0.3 * PR_RTOL, 1.0], [1.0, 1.0, 4.0]
    assert certify_positive_real(num, den).passed
    with contextlib.suppress(NotRealizableError):
        realize_admittance(num, den)


@pytest.mark.parametrize("num, den, method, message", [
    ([], [1.0], "smallest", "num"),
    ([0.0], [1.0], "smallest", "nonzero admittance"),
    ([1.0], [0.0, 1.0], "smallest", "leading coefficient"),
    ([1.0], [1.0, 1.0], "brune", "method"),
])
def test_malformed_input(num, den, method, message):
    with pytest.raises(InvalidInputError, match=message):
        realize_admittance(num, den, method=method)


def test_graph_admittance_is_the_bridge_formula_and_series_parallel_as_a_graph():
    rng = np.random.default_rng(0)
    powers = (-1, 0, 0, 1, 0)
    log_values = rng.normal(size=(1, 5))
    kinds = {-1: "spring", 0: "damper", 1: "inerter"}
    graph = Graph(4, (0, 1), tuple((ends, Element(kinds[p], float(np.exp(v))))
                                   for ends, p, v in zip(BRIDGE_EDGES, powers, log_values[0])))
    s = 1j * OMEGA
    # one admittance by two formulas: nodal analysis (a 2x2 solve) and the closed form,
    # each a few dozen roundings on values e^N(0, 1); 1e-12 (4500 u) allows a growth of
    # ~100 per rounding where the branch admittances (1e-3 .. 1e3 times the values) differ
    assert_allclose(graph.admittance(s), bridge_admittance([powers], log_values, s)[0],
                    rtol=1e-12)
    # a damper in series with (a spring parallel an inerter), as a 3-node graph
    network = Network("series", (Element("damper", 2.0), Network("parallel", (
        Element("spring", 3.0), Element("inerter", 0.5)))))
    path = Graph(3, (0, 2), (((0, 1), Element("damper", 2.0)), ((1, 2), Element("spring", 3.0)),
                             ((2, 1), Element("inerter", 0.5))))
    assert_allclose(path.admittance(s), network.admittance(s), rtol=1e-12)  # as above
    assert path.count() == counts(damper=1, spring=1, inerter=1)


def test_json_round_trip_and_form():
    y = ([1.0, 1.0, 1.0], [1.0, 1.0, 4.0])
    for method in ("smallest", "bott-duffin"):
        realization = realize_admittance(*y, method=method)
        data = realization.to_json_dict()
        assert {"description", "elements", "form", "check_error", "alternatives"} <= set(data)
        rebuilt = network_from_json_dict(data)
        # JSON keeps every double exactly (repr round-trips), so the error is the original's
        assert check_realization(rebuilt, np.array(y[0]), np.array(y[1])) == realization.check_error
    graph = Graph(3, (0, 2), (((0, 1), Element("damper", 2.0, "N s/m")),
                              ((1, 2), Element("spring", 3.0, "N/m"))))
    data = graph.to_json_dict()
    assert data["graph"] == {"nodes": 3, "terminals": [0, 2], "edges": [
        {"between": [0, 1], "element": {"kind": "damper", "value": 2.0, "units": "N s/m"}},
        {"between": [1, 2], "element": {"kind": "spring", "value": 3.0, "units": "N/m"}}]}
    assert network_from_json_dict(data) == graph


UNITS = {"spring": "lbf/in", "damper": "lbf s/in", "inerter": "lbf s^2/in"}


def test_the_caller_names_the_units_and_synth_knows_none():
    """realize_admittance stamps the caller's unit names on every element (values unchanged);
    without them, the neutral names of NEUTRAL_UNITS, which say how each value relates to Y.
    A JSON element without units reads back with the neutral ones."""
    y = ([1.0, 6.0, 8.0], [1.0, 4.0, 3.0])             # Foster: dampers and springs
    neutral, named = realize_admittance(*y), realize_admittance(*y, units=UNITS)
    assert neutral.describe().replace("[Y]/s", "lbf/in").replace("[Y] s", "lbf s^2/in") \
        .replace("[Y]", "lbf s/in") == named.describe()
    s = 1j * np.array([0.3, 3.0])
    assert np.array_equal(neutral.admittance(s), named.admittance(s))  # the same values
    for realization, names in ((neutral, NEUTRAL_UNITS), (named, UNITS)):
        rebuilt = network_from_json_dict(realization.to_json_dict())
        assert rebuilt == realization.network
        assert with_units(rebuilt, names) == rebuilt
    assert Element("damper", 2.0) == network_from_json_dict({"kind": "damper", "value": 2.0})
    assert Element("inerter", 2.0).describe() == "inerter 2 [Y] s"


@pytest.mark.parametrize("units", [{"spring": "N/m", "damper": "N s/m"},
                                   {**UNITS, "mass": "kg"}, {**UNITS, "damper": ""}, "N/m"])
def test_units_need_a_name_for_each_kind(units):
    with pytest.raises(InvalidInputError, match="units: expected a mapping of"):
        realize_admittance([1.0, 2.0], [1.0, 1.0], units=units)
    with pytest.raises(InvalidInputError, match="units: expected a mapping of"):
        with_units(Element("damper", 1.0), units)


@pytest.mark.parametrize("data, message", [
    ({"connection": "series", "parts": [{"kind": "damper", "value": 1.0}]}, "at least two"),
    ({"kind": "mass", "value": 1.0}, "kind"),
    ({"kind": "damper", "value": -1.0}, "positive finite"),
    ({"graph": {"nodes": 2, "terminals": [0, 0], "edges": []}}, "terminals"),
    ({"graph": {"nodes": 2, "terminals": [0, 1], "edges": [{"between": [0, 5], "element": {
        "kind": "damper", "value": 1.0}}]}}, "edge"),
    ({"parts": []}, "'kind', 'connection' or 'graph'"),
])
def test_malformed_network_json(data, message):
    with pytest.raises(InvalidInputError, match=message):
        network_from_json_dict(data)


# --- the self-check (synth.networks.check) --------------------------------------------------

#: A biquartic whose Bott-Duffin network errs by 2.5e-8 (one Richards step amplifies the
#: rounding ~1e8 times; 5e-10 to 4e-8 over copies moved by a few ulps): refused by the fixed
#: 1e-8 of before on one machine and not on another (issue 18).
ILL_CONDITIONED_BIQUARTIC = (
    [0.530691964311846, 2.825305051748827, 6.384810732701503, 3.70015131946708,
     0.4374213767576881],
    [1.0, 1.183403420886059, 7.333934974779528, 7.036600131026678, 0.7544280165246009])


def test_ill_conditioned_biquartic_is_realised_to_its_own_tolerance():
    realization = realize_admittance(*ILL_CONDITIONED_BIQUARTIC)
    assert realization.form == "bott-duffin"
    assert realization.check_error <= realization.check_tolerance <= CHECK_CAP
    num, den = (np.array(c) for c in ILL_CONDITIONED_BIQUARTIC)
    assert realization.check_error > rounding_floor(realization.network, num, den)


def test_rounding_floor_of_a_damper():
    """Y = c: k_num = k_den = 1, one element of sensitivity |c|, n = 0, size 1, so the floor
    is 4 u (1 (1 + 1) + 2 * 1) = 16 u (synth.networks.check Notes)."""
    floor = rounding_floor(Element("damper", 3.0), np.array([3.0]), np.array([1.0]))
    assert floor == pytest.approx(8 * np.finfo(float).eps, rel=1e-12)  # a sum of four terms of 4 u


def _corrupted(network, factor):
    """``network`` with its first element's value multiplied by ``factor``."""
    if isinstance(network, Element):
        return Element(network.kind, network.value * factor)
    return Network(network.connection, (_corrupted(network.parts[0], factor),) + network.parts[1:])


def test_a_corrupted_network_is_refused():
    """One value off by 1e-9 relative (below CHECK_CAP, and below the old fixed 1e-8):
    refused, because honest reruns of the construction spread by ~1e-16, not by 1e-9/30."""
    num, den = (np.array(c) for c in SPRING_DAMPER)

    def construction(n, d):
        return canonical_form(n, d, "foster Y")

    honest = construction(num, den)
    assert self_check(honest, num, den, construction).passed
    check = self_check(_corrupted(honest, 1 + 1e-9), num, den, construction)
    assert not check.passed and check.error > SPREAD_FACTOR * check.spread


def test_a_construction_wrong_on_every_copy_is_refused(monkeypatch):
    """A construction that errs by 1e-7 on every copy of Y (a bug, not rounding) is refused
    although 1e-7 < CHECK_CAP: its reruns agree with it, so the spread stays at rounding."""
    monkeypatch.setattr(synth.networks.realize, "canonical_form",
                        lambda n, d, form: _corrupted(canonical_form(n, d, form), 1 + 1e-7))
    with pytest.raises(NotRealizableError, match=r"foster Y: 1\.\d+e-07 > \d\.\d+e-1[4-6]"):
        realize_admittance(*SPRING_DAMPER, method="foster Y")


def test_an_error_beyond_the_cap_is_refused_whatever_the_spread(monkeypatch):
    """A construction with 1e-5 of noise in a value spreads as much as it errs, and is still
    refused: CHECK_CAP bounds every accepted error."""
    rng = np.random.default_rng(0)
    monkeypatch.setattr(synth.networks.realize, "canonical_form", lambda n, d, form: _corrupted(
        canonical_form(n, d, form), 1 + 1e-5 * rng.uniform(1, 2)))
    with pytest.raises(NotRealizableError, match="failed the self-check"):
        realize_admittance(*SPRING_DAMPER, method="foster Y")


#: The fourth bicubic of seed 120 with 40/20/20 draws per seed (network_cases generators),
#: found refused by tests/synth/test_seeds_slow.py with more draws than it takes by default.
SEED_120_BICUBIC = ([0.9032799937906857, 5.081077187887208, 35.28661465264221,
                     8.882285434815854],
                    [1.0, 1.3687306933083536, 37.89876860475297, 10.201581035140384])


@pytest.mark.parametrize("method", ["smallest", "bott-duffin"])
@pytest.mark.parametrize("inverse", [False, True])
def test_bicubic_whose_minimum_remainder_has_a_near_axis_zero(method, inverse):
    """Removing the interior minimum of Re Z (Z = 1/Y, at w1 = 6.1317 rad/s) leaves a
    minimum function with Im Z(j w1) = -3.5e-5 and hence a zero pair at -4.2e-9 +- 6.1318j
    (mpmath, 50 digits): off the axis by 7e-10 of its magnitude, O(X1^2) (synth.network_
    synthesis._minimum_function Notes). Found again as a root and as a minimum of Re 1/(Z - m)
    beside it, the construction refused it (a spurious parallel damper, 2.4e-4 in scaled
    units, then min Re Y < 0); with the known w1 its Richards step is built to rounding."""
    y = SEED_120_BICUBIC[::-1] if inverse else SEED_120_BICUBIC
    realise_checked(*(np.array(c) for c in y), method=method)


def _series_damper_and_resonance(sigma):
    """Y = 1/Z, Z = 1/2 + 1/Y_r, Y_r = 2 s/(s^2 + 6 sigma s + 9) + (s + 1)/(s + 2): a series
    damper before a resonance at 3 rad/s of damping ratio sigma (sigma = 0: lossless)."""
    q = np.array([1.0, 6.0 * sigma, 9.0])
    yr_num = np.polyadd(np.polymul([2.0, 0.0], [1.0, 2.0]), np.polymul([1.0, 1.0], q))
    yr_den = np.polymul(q, [1.0, 2.0])
    return yr_num, np.polyadd(0.5 * yr_num, yr_den)


@pytest.mark.parametrize("sigma", [1e-3, 1e-5, 1e-9, 1e-12, 1e-15, 0.0])
@pytest.mark.parametrize("method", ["smallest", "bott-duffin"])
@pytest.mark.parametrize("inverse", [False, True])
def test_minimum_removal_next_to_a_resonance(sigma, method, inverse):
    """Re Z is least (Re Z = 1/2 + O(sigma)) near the resonance, where Im Z = O(sigma): the
    remainder's zero is O(sigma) from j w1 along the axis and O(sigma^2) off it. Refused
    before (sigma 1e-5 to 1e-12: a pole snapped onto the axis with a complex residue, or a
    network off by 1.5 sigma); now a Richards step at the known w1, or for an exact zero
    (sigma = 0, and 1e-15 below rounding) the Foster pair at w1."""
    y = _series_damper_and_resonance(sigma)
    realise_checked(*(y[::-1] if inverse else y), method=method)


@pytest.mark.parametrize("sigma, inverse", [(s, i) for s in (1e-9, 1e-11, 1e-12)
                                             for i in (False, True)]
                         + [(1e-15, True), (0.0, True)])
def test_a_lightly_damped_resonance(sigma, inverse):
    """Y_r = 2 s/(s^2 + 6 sigma s + 9) + (s + 1)/(s + 2) itself (or 1/Y_r): its poles
    -3 sigma +- 3j are known to ~1e-14 of their magnitude (synth.networks.rational.
    root_uncertainty), so for sigma >= 1e-12 they are off the axis and realised as such, and
    for sigma = 1e-15 or 0 they are on it within rounding and removed as a Foster pair (of
    1/Y_r only: network_cases.assert_pr asks a Hurwitz denominator). Refused for sigma
    1e-10 to 1e-13 while a fixed relative 1e-10 decided the axis (their poles read as on
    it), and for 1e-9 too before the minimum removal knew its w1."""
    q = np.array([1.0, 6.0 * sigma, 9.0])
    y = (np.polyadd(np.polymul([2.0, 0.0], [1.0, 2.0]), np.polymul([1.0, 1.0], q)),
         np.polymul(q, [1.0, 2.0]))
    realise_checked(*(y[::-1] if inverse else y))
