"""Tests of synth/validation.py: each shared rule accepts what it should and names the argument."""

from __future__ import annotations

import control
import numpy as np
import pytest

from synth.exceptions import InvalidInputError
from synth.examples import family_mimo, family_siso
from synth.validation import (check_bool, check_frequencies, check_integer, check_nonnegative,
                              check_plants, check_positive, check_statespace)


# ---- integers --------------------------------------------------------------------

@pytest.mark.parametrize("value", [1, 7, np.int64(3), np.int32(1), np.uint8(2)])
def test_integer_accepts_python_and_numpy_integers(value):
    out = check_integer(value, "order", minimum=1)
    assert out == int(value) and type(out) is int


@pytest.mark.parametrize("value, found", [
    (True, "found True"),
    (False, "found False"),
    (1.0, "found 1.0"),
    (np.float64(2.0), "found 2.0"),
    ("3", "found str '3'"),
    (None, "found NoneType None"),
    (0, "found 0"),
    (-2, "found -2"),
])
def test_integer_rejects_bool_floats_other_types_and_small_values(value, found):
    with pytest.raises(InvalidInputError, match=f"n_starts: expected an integer >= 1, {found}"):
        check_integer(value, "n_starts", minimum=1)


@pytest.mark.parametrize("value", [True, False, np.bool_(True)])
def test_bool_accepts_python_and_numpy_bools(value):
    assert check_bool(value, "flag") is bool(value)


@pytest.mark.parametrize("value", [0, 1, 1.0, "yes", None])
def test_bool_rejects_numbers_and_other_types(value):
    with pytest.raises(InvalidInputError, match="flag: expected a bool"):
        check_bool(value, "flag")


def test_integer_minimum_and_nonzero():
    assert check_integer(-1, "n_jobs", nonzero=True) == -1
    assert check_integer(np.int64(-3), "k") == -3  # no range asked for
    with pytest.raises(InvalidInputError, match="n_jobs: expected a nonzero integer, found 0"):
        check_integer(0, "n_jobs", nonzero=True)
    with pytest.raises(InvalidInputError, match="n_plants: expected an integer >= 2, found 1"):
        check_integer(1, "n_plants", minimum=2)
    assert issubclass(InvalidInputError, ValueError)


# ---- positive and nonnegative numbers ---------------------------------------------

@pytest.mark.parametrize("value", [1e-12, 3, np.float64(0.5), np.float32(2.0), np.int64(4)])
def test_positive_accepts_real_numbers_of_any_numeric_type(value):
    out = check_positive(value, "gamma_rtol")
    assert out == float(value) and type(out) is float


@pytest.mark.parametrize("value, found", [
    (0.0, "found 0.0"),
    (-1.0, "found -1.0"),
    (np.inf, "found inf"),
    (np.nan, "found nan"),
    (True, "found True"),
    ("1e-3", "found str '1e-3'"),
    (None, "found NoneType None"),
])
def test_positive_rejects_bool_wrong_type_non_finite_and_nonpositive(value, found):
    with pytest.raises(InvalidInputError,
                       match=rf"time_budget: expected a positive number \(finite, s\), {found}"):
        check_positive(value, "time_budget", unit="s")


def test_nonnegative_accepts_zero_and_numpy_numbers():
    assert check_nonnegative(0, "min_decay") == 0.0
    assert check_nonnegative(np.float32(0.25), "min_decay") == 0.25
    assert type(check_nonnegative(np.int64(2), "pr_tol")) is float


@pytest.mark.parametrize("value, found", [
    (-1e-300, "found -1e-300"),
    (-np.inf, "found -inf"),
    (np.nan, "found nan"),
    (False, "found False"),
    ([0.0], r"found list \[0\.0\]"),
])
def test_nonnegative_rejects_bool_wrong_type_non_finite_and_negative(value, found):
    with pytest.raises(InvalidInputError,
                       match=rf"min_decay: expected a finite number >= 0 \(1/s\), {found}"):
        check_nonnegative(value, "min_decay", unit="1/s")


# ---- frequency grids ---------------------------------------------------------------

def test_frequencies_accept_lists_arrays_and_scalars():
    w = check_frequencies([0.0, 1, 2.5])
    assert w.dtype == float and w.tolist() == [0.0, 1.0, 2.5]
    assert check_frequencies(np.float32(3.0)).tolist() == [3.0]   # one frequency
    assert check_frequencies(np.arange(1, 4), positive=True).tolist() == [1.0, 2.0, 3.0]
    assert check_frequencies([-1.0]).tolist() == [-1.0]           # any sign unless asked


@pytest.mark.parametrize("omega, positive, found", [
    ([], False, r"found shape \(0,\)"),
    ([[1.0, 2.0]], False, r"found shape \(1, 2\)"),
    ([1.0, np.nan], False, "found nan at index 1"),
    ([np.inf], False, "found inf at index 0"),
    ([1.0, 0.0], True, "found 0.0 at index 1"),
    ([2.0, -1.0], True, "found -1.0 at index 1"),
    (["a"], False, r"found list \['a'\]"),
])
def test_frequencies_reject_bad_grids(omega, positive, found):
    rule = "positive frequencies" if positive else "frequencies"
    with pytest.raises(InvalidInputError,
                       match=rf"grid: expected a non-empty finite 1-D array of {rule} "
                             rf"\(rad/s\), {found}"):
        check_frequencies(omega, "grid", positive=positive)


# ---- state-space systems and plant families ----------------------------------------

def test_statespace_rules():
    plant = family_siso(2)[0]
    assert check_statespace(plant, "plant") is plant
    tall = control.ss(-np.eye(2), np.ones((2, 1)), np.eye(2), np.zeros((2, 1)))
    assert check_statespace(tall, "sys", square=False) is tall
    with pytest.raises(InvalidInputError, match="sys: expected a square plant, found 2 outputs "
                                                "x 1 inputs"):
        check_statespace(tall, "sys")
    with pytest.raises(InvalidInputError, match="p: expected a control.StateSpace, found "
                                                "TransferFunction"):
        check_statespace(control.tf([1.0], [1.0, 1.0]), "p")
    with pytest.raises(InvalidInputError, match=r"p: expected a continuous-time system \(dt = 0\), "
                                                r"found dt = 0\.1"):
        check_statespace(control.ss(plant.A, plant.B, plant.C, plant.D, 0.1), "p")
    with pytest.raises(InvalidInputError, match="p: expected finite matrices, found non-finite "
                                                "entries in C"):
        check_statespace(control.ss(plant.A, plant.B, np.full_like(plant.C, np.inf), plant.D), "p")


def test_plants_accept_any_iterable_of_equal_square_plants():
    family = family_mimo(3)
    plants, m = check_plants(iter(family))
    assert plants == family and m == 2 and type(m) is int
    assert check_plants(tuple(family))[0] == family


@pytest.mark.parametrize("make, match", [
    (lambda: [], "plants: expected a non-empty sequence of control.StateSpace, found an empty one"),
    (lambda: family_siso(2)[0], "plants: expected a non-empty sequence of control.StateSpace, "
                                "found StateSpace"),
    (lambda: 3.0, "plants: expected a non-empty sequence of control.StateSpace, found float"),
    (lambda: [family_siso(2)[0], np.eye(2)], r"plants\[1\]: expected a control.StateSpace, "
                                             r"found ndarray"),
    (lambda: [family_siso(2)[0], family_mimo(2)[0]], r"plants\[1\]: expected 1 x 1 like "
                                                     r"plants\[0\], found 2 x 2"),
])
def test_plants_reject_bad_families(make, match):
    with pytest.raises(InvalidInputError, match=match):
        check_plants(make())
