"""Tests of synth.networks.realize on random positive-real admittances and random bridges.

The random admittances and the independent check of each network are those of
network_cases.py (its docstring says how they are drawn).
"""

import itertools

import numpy as np
import pytest

from network_cases import random_biquadratic, random_bicubic, random_biquartic, realise_checked
from synth.networks.realize import Graph, realize_admittance
from synth.networks.rational import check_positive_real

POLYMUL, POLYADD = np.polymul, np.polyadd


# --- bridges ------------------------------------------------------------------------------

#: Edge permutations of the Wheatstone bridge (edges 0-2, 0-3, 2-1, 3-1, 2-3) that keep the
#: terminals 0 and 1: identity, swap of the internal nodes, of the terminals, both.
SYMMETRIES = ((0, 1, 2, 3, 4), (1, 0, 3, 2, 4), (2, 3, 0, 1, 4), (3, 2, 1, 0, 4))


def two_reactive_bridges():
    """Powers of s per edge (-1 spring, 0 damper, 1 inerter), two reactive, up to symmetry."""
    kept = set()
    for pair in itertools.combinations(range(5), 2):
        for powers in itertools.product((-1, 1), repeat=2):
            p = [0] * 5
            for edge, power in zip(pair, powers):
                p[edge] = power
            kept.add(min(tuple(p[k] for k in perm) for perm in SYMMETRIES))
    return sorted(kept)


def _edge(power, value):
    return {-1: (np.array([value]), np.array([1.0, 0.0])), 0: (np.array([value]), np.array([1.0])),
            1: (np.array([value, 0.0]), np.array([1.0]))}[power]


def _add(f, g):
    return POLYADD(POLYMUL(f[0], g[1]), POLYMUL(g[0], f[1])), POLYMUL(f[1], g[1])


def _mul(f, g):
    return POLYMUL(f[0], g[0]), POLYMUL(f[1], g[1])


def bridge_polynomials(powers, values):
    """num, den of the bridge admittance, by the bridge formula in polynomial arithmetic."""
    y1, y2, y3, y4, y5 = (_edge(p, v) for p, v in zip(powers, values))
    num = _add(_add(_mul(_mul(y1, y3), _add(y2, y4)), _mul(_mul(y2, y4), _add(y1, y3))),
               _mul(y5, _mul(_add(y1, y2), _add(y3, y4))))
    den = _add(_mul(_add(y1, y3), _add(y2, y4)), _mul(y5, _add(_add(y1, y2), _add(y3, y4))))
    return POLYMUL(num[0], den[1]), POLYMUL(num[1], den[0])


def is_regular(num, den, omega=np.logspace(-5, 5, 8001)) -> bool:
    """Jiang & Smith (2011) regularity on a dense grid: min Re Y or min Re 1/Y at an end."""
    y = np.polyval(num, 1j * omega) / np.polyval(den, 1j * omega)
    # an end is the minimum up to 1e-9 max|Y|: a million times the rounding of Re Y (~1e-15
    # |Y| for these O(1) coefficients), so rounding never decides
    return any(part.min() >= min(part[0], part[-1]) - 1e-9 * np.abs(y).max()
               for part in (y.real, (1.0 / y).real))


# --- tests --------------------------------------------------------------------------------

#: Random biquadratics of the default suite (0.04 s each).
BIQUADRATICS = 300


@pytest.fixture(scope="module")
def biquadratics():
    """BIQUADRATICS random PR biquadratics (seed 1) with their realisations, each checked
    (test_seeds_slow.py draws more over further seeds)."""
    rng = np.random.default_rng(1)
    cases = [random_biquadratic(rng) for _ in range(BIQUADRATICS)]
    return [(num, den, realise_checked(num, den)) for num, den in cases]


def test_random_biquadratics_are_realised(biquadratics):
    complex_poles = sum(np.any(np.roots(den).imag != 0) for _, den, _ in biquadratics)
    complex_zeros = sum(np.any(np.roots(num).imag != 0) for num, _, _ in biquadratics)
    # seed 1: 85 with complex poles, 94 with complex zeros (a quarter is a loose floor)
    assert len(biquadratics) == BIQUADRATICS and min(complex_poles, complex_zeros) > 70


@pytest.mark.parametrize("generate, count, seed", [(random_bicubic, 200, 2),
                                                    (random_biquartic, 100, 3)])
def test_random_bicubics_and_biquartics_are_realised(generate, count, seed):
    rng = np.random.default_rng(seed)
    forms = {realise_checked(*generate(rng)).form for _ in range(count)}
    assert "bott-duffin" in forms  # the Richards step is exercised, not only Foster forms


def test_regular_biquadratics_beat_plain_bott_duffin(biquadratics):
    """Jiang & Smith (2011): a regular biquadratic has a series-parallel network
    with at most two reactive elements; a non-regular one has none (so ours has a bridge or
    more reactive elements). Against the plain Bott-Duffin construction (preamble on Y
    first, Richards steps, no search) ours is never larger, and strictly smaller wherever
    the plain one needs a Richards step."""
    regular = fewer = plain_richards = 0
    for num, den, ours in biquadratics:
        reactive = ours.size - ours.count()["damper"]
        if not is_regular(num, den):
            assert ours.form == "bridge" or reactive > 2
            continue
        regular += 1
        plain = realize_admittance(num, den, method="bott-duffin")
        assert reactive <= 2 and not isinstance(ours.network, Graph)
        assert ours.size <= plain.size
        fewer += ours.size < plain.size
        if plain.richards_steps:
            plain_richards += 1
            assert ours.size < plain.size
    # seed 1: 215 regular; 74 smaller than plain (all 74 where plain takes a Richards step)
    assert regular > 180 and fewer >= plain_richards > 50


def test_only_two_bridges_realise_non_regular_biquadratics():
    """Random bridges of all 13 two-reactive kinds: the non-regular admittances come from the
    two that synth.networks.bridge searches (Jiang & Smith 2011), and it finds them all."""
    from synth.networks.bridge import _CONFIGURATIONS
    configurations = two_reactive_bridges()
    assert len(configurations) == 13 and set(_CONFIGURATIONS) <= set(configurations)
    rng = np.random.default_rng(4)
    found = {c: 0 for c in configurations}
    for trial in range(26 * 13):
        powers = configurations[trial % 13]
        num, den = bridge_polynomials(powers, 10 ** rng.uniform(-1.5, 1.5, 5))
        try:
            realization = realize_admittance(num, den)
        except ValueError:
            continue  # improper (two inerters side by side): not an admittance we realise
        num, den = check_positive_real(num, den)  # cancels the bridge formula's common factors
        if num.size == 3 == den.size and not is_regular(num, den):
            found[powers] += 1
            assert realization.size <= 5 and realization.form == "bridge"
    assert {c for c, n in found.items() if n} == set(_CONFIGURATIONS)
