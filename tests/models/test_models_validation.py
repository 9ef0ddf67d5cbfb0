"""Tests of models/validation.py: each shared rule accepts what it should and names the argument.

Not test_validation.py: tests/ has no __init__.py files (an __init__.py would make the test
folders shadow the packages models and synth), so pytest needs unique basenames and
tests/synth/test_validation.py has that one.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from models.exceptions import InvalidParameterError
from models.validation import (check_frequencies, check_interval, check_nonnegative,
                               check_per_port, check_positive, check_real)

NUMBERS = [2, 2.5, np.float64(0.5), np.float32(4.0), np.int64(3), np.uint16(7)]


@pytest.mark.parametrize("check", [check_real, check_positive, check_nonnegative])
@pytest.mark.parametrize("value", NUMBERS)
def test_real_numbers_of_every_numeric_type_are_accepted_as_float(check, value):
    out = check(value, "x")
    assert out == float(value) and type(out) is float


@pytest.mark.parametrize("check", [check_real, check_positive, check_nonnegative])
@pytest.mark.parametrize("value, found", [
    (True, "bool True"),
    (np.bool_(False), r"bool \S*False\S*"),  # numpy 2 writes np.False_
    ("40", "str '40'"),
    (None, "NoneType None"),
    ([1.0], r"list \[1\.0\]"),
    (1 + 2j, r"complex \(1\+2j\)"),
])
def test_bool_and_wrong_types_are_rejected_with_the_unit(check, value, found):
    with pytest.raises(InvalidParameterError,
                       match=rf"^wind_speed must be a real number in m/s, got {found}$"):
        check(value, "wind_speed", unit="m/s")


def test_real_number_must_be_finite_but_may_have_any_sign():
    assert check_real(-3.0, "omega") == -3.0
    assert check_real(0, "omega") == 0.0
    for bad in (math.inf, -math.inf, math.nan, np.float32("nan")):
        with pytest.raises(InvalidParameterError,
                           match=r"^omega must be a finite real number in rad/s, got (-?inf|nan)$"):
            check_real(bad, "omega", unit="rad/s")


@pytest.mark.parametrize("value, found", [
    (0.0, "0.0"), (0, "0.0"), (-5, "-5.0"), (math.inf, "inf"), (math.nan, "nan"),
    (np.float64(-1e-300), "-1e-300"),
])
def test_positive_rejects_non_finite_zero_and_negative(value, found):
    with pytest.raises(InvalidParameterError,
                       match=rf"^pinion_radius must be finite and > 0 m, got {found}$"):
        check_positive(value, "pinion_radius", unit="m")
    with pytest.raises(InvalidParameterError, match=rf"^deck\.mass must be finite and > 0, got "):
        check_positive(value, "deck.mass")


def test_nonnegative_accepts_zero_and_rejects_non_finite_and_negative():
    assert check_nonnegative(0, "flaps.leading_edge_chord") == 0.0
    assert check_nonnegative(-0.0, "flaps.leading_edge_chord") == 0.0
    for bad, found in ((-0.01, "-0.01"), (math.inf, "inf"), (math.nan, "nan")):
        with pytest.raises(InvalidParameterError,
                           match=rf"^deck\.pitch_damping_ratio must be finite and >= 0, got {found}$"):
            check_nonnegative(bad, "deck.pitch_damping_ratio")


def test_interval_includes_its_bounds():
    assert check_interval(-1, "le_hinge", -1.0, 1.0) == -1.0
    assert check_interval(np.float32(1.0), "le_hinge", -1.0, 1.0) == 1.0
    for bad, found in ((-1.01, "-1.01"), (1.5, "1.5"), (math.nan, "nan")):
        with pytest.raises(InvalidParameterError,
                           match=rf"^te_hinge must be finite and in \[-1, 1\] half chords, "
                                 rf"got {found}$"):
            check_interval(bad, "te_hinge", -1.0, 1.0, unit="half chords")
    with pytest.raises(InvalidParameterError, match=r"te_hinge must be a real number"):
        check_interval(True, "te_hinge", -1.0, 1.0)


def test_frequencies_accept_lists_arrays_and_scalars():
    w = check_frequencies([1, 2.5])
    assert w.dtype == float and w.tolist() == [1.0, 2.5]
    assert check_frequencies(np.float32(3.0)).tolist() == [3.0]   # one frequency
    assert check_frequencies([0.0, -2.0], positive=False).tolist() == [0.0, -2.0]


@pytest.mark.parametrize("omega, positive, found", [
    ([], True, r"shape \(0,\)"),
    ([[1.0, 2.0]], True, r"shape \(1, 2\)"),
    ([1.0, math.nan], False, "nan at index 1"),
    ([1.0, 0.0], True, "0.0 at index 1"),
    ([3.0, -1.0], True, "-1.0 at index 1"),
    ({"a": 1}, True, r"dict \{'a': 1\}"),
])
def test_frequencies_reject_bad_grids(omega, positive, found):
    rule = "> 0 rad/s" if positive else "in rad/s"
    with pytest.raises(InvalidParameterError,
                       match=rf"^omega must be a non-empty 1-D array of finite frequencies "
                             rf"{rule}, got {found}$"):
        check_frequencies(omega, positive=positive)


def test_per_port_values_are_one_finite_number_per_port_of_any_sign():
    out = check_per_port([1, -2.5], "springs", ports=2, unit="N/m")
    assert out.dtype == float and out.tolist() == [1.0, -2.5]
    rule = r"^springs must be 2 finite real numbers in N/m, one per port, got "
    for value, found in (([1.0], r"\[1\.0\]$"), ([1.0, math.inf], r"\[1\.0, inf\]$"),
                         ([[1.0, 2.0]], r"\[\[1\.0, 2\.0\]\]$"), (["a", 1.0], r"\['a', 1\.0\]$")):
        with pytest.raises(InvalidParameterError, match=rule + found):
            check_per_port(value, "springs", ports=2, unit="N/m")


def test_invalid_parameter_error_is_a_value_error():
    with pytest.raises(ValueError):
        check_positive(-1.0, "x")


def test_interval_open_at_the_top_excludes_its_upper_bound():
    assert check_interval(0.0, "zeta", 0.0, 1.0, upper_open=True) == 0.0
    assert check_interval(0.999, "zeta", 0.0, 1.0, upper_open=True) == 0.999
    with pytest.raises(InvalidParameterError, match=r"^zeta must be finite and in \[0, 1\), got 1\.0$"):
        check_interval(1.0, "zeta", 0.0, 1.0, upper_open=True)
    assert check_interval(1.0, "zeta", 0.0, 1.0) == 1.0  # closed by default
