"""The argument rules shared by the public entry points of synth/, one function per rule.

Every function raises :class:`synth.exceptions.InvalidInputError` (also a ``ValueError``)
with a message of one form, ``"<name>: expected <the rule>, found <what was passed>"``,
and returns the value in the form the algorithms use (``int``, ``float``, a float array,
a list of plants). The public functions validate their arguments once, here, and the
algorithms behind them trust what they are given.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import control
import numpy as np

from synth.exceptions import InvalidInputError

__all__ = [
    "check_bool",
    "check_frequencies",
    "check_integer",
    "check_interval",
    "check_nonnegative",
    "check_plants",
    "check_positive",
    "check_statespace",
]


def _found(value) -> str:
    """What was passed: a number by its repr (numpy scalars as plain numbers), anything
    else by its type and repr."""
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, (int, float)):  # bool too: its repr says what it is
        return repr(value)
    return f"{type(value).__name__} {value!r}"


def _is_real(value) -> bool:
    # bool is an int subclass but never a count or a tolerance; np.bool_ is neither.
    return not isinstance(value, bool) and isinstance(value, (int, float, np.integer,
                                                               np.floating))


def _unit(unit: str | None) -> str:
    return f" ({unit})" if unit else ""


def check_bool(value, name: str) -> bool:
    """A flag: a Python or numpy bool (not 0 or 1, which would pass a truth test silently).

    Raises
    ------
    InvalidInputError
        Anything else.
    """
    if not isinstance(value, (bool, np.bool_)):
        raise InvalidInputError(f"{name}: expected a bool, found {value!r}")
    return bool(value)


def check_integer(value, name: str, *, minimum: int | None = None,
                  nonzero: bool = False) -> int:
    """An integer (Python or numpy, not bool), optionally >= `minimum` and/or nonzero.

    Parameters
    ----------
    value : object
        The argument.
    name : str
        Its name in the message.
    minimum : int, optional
        Smallest accepted value (e.g. 1 for an order or a count).
    nonzero : bool
        Reject 0 (joblib's ``n_jobs``: negative counts from the number of cores).

    Returns
    -------
    int

    Raises
    ------
    InvalidInputError
        A bool, a non-integer (1.0 too: a count given as a float is a caller's slip), or a
        value out of range.
    """
    rule = "a nonzero integer" if nonzero else "an integer"
    if minimum is not None:
        rule += f" >= {minimum}"
    if (isinstance(value, bool) or not isinstance(value, (int, np.integer))
            or (minimum is not None and value < minimum) or (nonzero and value == 0)):
        raise InvalidInputError(f"{name}: expected {rule}, found {_found(value)}")
    return int(value)


def check_positive(value, name: str, *, unit: str | None = None) -> float:
    """A finite real number > 0 (a tolerance, a time budget, a step).

    Parameters
    ----------
    value : object
        The argument: int, float or a numpy integer/floating scalar, not bool.
    name : str
        Its name in the message.
    unit : str, optional
        Its unit, quoted in the message (e.g. "s").

    Returns
    -------
    float

    Raises
    ------
    InvalidInputError
        Not a real number, non-finite, or <= 0.
    """
    if not (_is_real(value) and math.isfinite(value) and value > 0):
        raise InvalidInputError(f"{name}: expected a positive number (finite"
                                f"{', ' + unit if unit else ''}), found {_found(value)}")
    return float(value)


def check_nonnegative(value, name: str, *, unit: str | None = None) -> float:
    """A finite real number >= 0 (a decay rate, a tolerance that may be zero).

    Parameters and Returns as in :func:`check_positive`.

    Raises
    ------
    InvalidInputError
        Not a real number, non-finite, or < 0.
    """
    if not (_is_real(value) and math.isfinite(value) and value >= 0):
        raise InvalidInputError(f"{name}: expected a finite number >= 0{_unit(unit)}, "
                                f"found {_found(value)}")
    return float(value)


def check_interval(interval, name: str = "interval") -> tuple[float, float]:
    """A finite interval (lower, upper) with lower < upper, as two floats.

    Raises
    ------
    InvalidInputError
        Not a pair of reals, non-finite, or lower >= upper.
    """
    try:
        lo, hi = (float(v) for v in interval)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name}: expected (lower, upper), found {interval!r}") from exc
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InvalidInputError(f"{name}: expected finite lower < upper, found ({lo}, {hi})")
    return lo, hi


def check_frequencies(omega, name: str = "omega", *, positive: bool = False) -> np.ndarray:
    """A grid of angular frequencies (rad/s): finite, 1-D, non-empty; > 0 if `positive`.

    One rule for every grid argument of synth/. The copies it replaces differed: the norms
    demanded a non-empty 1-D array, the compensator's frequency response took any finite
    1-D array (empty too) or a scalar, the loop's extra grid points flattened any shape.
    Kept: finite (every consumer evaluates a rational function there), 1-D (a 2-D array
    is a caller's mistake that flattening would hide; a scalar is one frequency),
    non-empty (an empty grid makes every maximum over it undefined). Positive only where
    the caller needs it: the loop's grids are logarithmic, while a frequency response is
    defined at w = 0 too.

    Parameters
    ----------
    omega : array_like, shape (k,) or scalar
        The frequencies (rad/s).
    name : str
        Its name in the message.
    positive : bool
        Also require every entry > 0.

    Returns
    -------
    ndarray of float, shape (k,)

    Raises
    ------
    InvalidInputError
        Not numeric, not 1-D, empty, non-finite or (if asked) not positive; the message
        gives the shape or the first offending entry.
    """
    rule = (f"{name}: expected a non-empty finite 1-D array of "
            f"{'positive ' if positive else ''}frequencies (rad/s)")
    try:
        w = np.atleast_1d(np.asarray(omega, dtype=float))
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{rule}, found {_found(omega)}") from exc
    if w.ndim != 1 or w.size == 0:
        raise InvalidInputError(f"{rule}, found shape {w.shape}")
    bad = ~np.isfinite(w) | ((w <= 0) if positive else False)
    if np.any(bad):
        k = int(np.flatnonzero(bad)[0])
        raise InvalidInputError(f"{rule}, found {_found(w[k])} at index {k}")
    return w


def check_statespace(sys, name: str, *, square: bool = True) -> control.StateSpace:
    """A continuous-time ``control.StateSpace`` with finite matrices, square if asked.

    Parameters
    ----------
    sys : object
        The argument.
    name : str
        Its name in the message (e.g. "plants[2]").
    square : bool
        Require as many outputs as inputs (a plant of the loop u = -K y).

    Returns
    -------
    control.StateSpace
        `sys` itself.

    Raises
    ------
    InvalidInputError
        Not a StateSpace, discrete time, not square, or non-finite entries (names the
        matrix).
    """
    if not isinstance(sys, control.StateSpace):
        raise InvalidInputError(f"{name}: expected a control.StateSpace, found {type(sys).__name__}")
    if sys.dt not in (0, None):  # None: a static gain, valid in either time domain
        raise InvalidInputError(f"{name}: expected a continuous-time system (dt = 0), "
                                f"found dt = {sys.dt}")
    if square and sys.noutputs != sys.ninputs:
        raise InvalidInputError(f"{name}: expected a square plant, found {sys.noutputs} outputs "
                                f"x {sys.ninputs} inputs")
    for label, X in zip("ABCD", (sys.A, sys.B, sys.C, sys.D)):
        if not np.all(np.isfinite(X)):
            raise InvalidInputError(f"{name}: expected finite matrices, found non-finite "
                                    f"entries in {label}")
    return sys


def check_plants(plants) -> tuple[list[control.StateSpace], int]:
    """A family of plants: a non-empty sequence of m x m :func:`check_statespace` systems.

    The two copies it replaces differed on a lone StateSpace: the design entry points
    wrapped it as a family of one, the norms rejected it. It is rejected: a family is a
    sequence, and treating one plant as a family would hide a caller who mixed the two up.
    Any iterable other than a StateSpace is accepted (and listed).

    Parameters
    ----------
    plants : iterable of control.StateSpace
        m x m continuous-time plants, all of the same size m.

    Returns
    -------
    plants : list of control.StateSpace
    m : int

    Raises
    ------
    InvalidInputError
        Not an iterable, empty, a member that fails :func:`check_statespace` (named by its
        index), or members of different sizes.
    """
    if isinstance(plants, (control.StateSpace, str, bytes)) or not isinstance(plants, Iterable):
        raise InvalidInputError(f"plants: expected a non-empty sequence of control.StateSpace, "
                                f"found {type(plants).__name__}")
    plants = list(plants)
    if not plants:
        raise InvalidInputError("plants: expected a non-empty sequence of control.StateSpace, "
                                "found an empty one")
    for i, p in enumerate(plants):
        check_statespace(p, f"plants[{i}]")
    m = plants[0].ninputs
    for i, p in enumerate(plants):
        if p.ninputs != m:
            raise InvalidInputError(f"plants[{i}]: expected {m} x {m} like plants[0], found "
                                    f"{p.ninputs} x {p.ninputs}")
    return plants, int(m)
