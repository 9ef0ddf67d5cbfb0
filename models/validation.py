"""The argument rules shared by models/, one function per rule.

Every function raises :class:`models.exceptions.InvalidParameterError` (also a
``ValueError``) with a message of one form, ``"<name> must be <the rule>[ <unit>], got
<what was passed>"``, and returns the value as the physics uses it (``float``, or a float
array). A real number is an int, a float or a numpy integer/floating scalar, never a bool
(``True`` is an int to Python but never a length or a speed). The one type check,
:func:`check_bool`, says ``"<name>: expected a bool, found <type> <value>"``, as the
value objects' own type checks do.
"""

from __future__ import annotations

import math

import numpy as np

from models.exceptions import InvalidParameterError

__all__ = ["check_bool", "check_frequencies", "check_interval", "check_nonnegative",
           "check_per_port", "check_positive", "check_real"]


def _real(value, name: str, unit: str | None) -> float:
    """``value`` as a float if it is a real number (not yet checked for finiteness)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InvalidParameterError(
            f"{name} must be a real number{f' in {unit}' if unit else ''}, got "
            f"{type(value).__name__} {value!r}"
        )
    return float(value)


def _require(ok: bool, value: float, name: str, rule: str, unit: str | None) -> float:
    if not ok:
        raise InvalidParameterError(f"{name} must be {rule}{f' {unit}' if unit else ''}, "
                                    f"got {value!r}")
    return value


def check_real(value, name: str, *, unit: str | None = None) -> float:
    """A finite real number of any sign (e.g. a frequency at which to evaluate a matrix).

    Parameters
    ----------
    value : object
        The argument.
    name : str
        Its name in the message (e.g. "deck.mass").
    unit : str, optional
        Its unit, quoted in the message.

    Returns
    -------
    float

    Raises
    ------
    InvalidParameterError
        Not a real number, or not finite.
    """
    value = _real(value, name, unit)
    if not math.isfinite(value):
        raise InvalidParameterError(
            f"{name} must be a finite real number{f' in {unit}' if unit else ''}, got {value!r}"
        )
    return value


def check_positive(value, name: str, *, unit: str | None = None) -> float:
    """A finite real number > 0 (a length, a mass, a density, a wind speed).

    Parameters and Returns as in :func:`check_real`.

    Raises
    ------
    InvalidParameterError
        Not a real number, not finite, or <= 0 (one message states the whole rule).
    """
    value = _real(value, name, unit)
    return _require(math.isfinite(value) and value > 0.0, value, name, "finite and > 0", unit)


def check_nonnegative(value, name: str, *, unit: str | None = None) -> float:
    """A finite real number >= 0 (a damping ratio; a flap chord, where 0 means no flap).

    Parameters and Returns as in :func:`check_real`.

    Raises
    ------
    InvalidParameterError
        Not a real number, not finite, or < 0.
    """
    value = _real(value, name, unit)
    return _require(math.isfinite(value) and value >= 0.0, value, name, "finite and >= 0", unit)


def check_interval(value, name: str, lower: float, upper: float, *,
                   unit: str | None = None, upper_open: bool = False) -> float:
    """A finite real number in [lower, upper] (e.g. a hinge position), or in [lower, upper).

    Parameters
    ----------
    lower, upper : float
        The bounds; `lower` is included, `upper` too unless `upper_open`.
    upper_open : bool
        Exclude `upper` (a damping ratio of a mode that must still oscillate: [0, 1)).
    Other parameters and Returns as in :func:`check_real`.

    Raises
    ------
    InvalidParameterError
        Not a real number, not finite, or outside the interval.
    """
    value = _real(value, name, unit)
    below_upper = value < upper if upper_open else value <= upper
    closing = ")" if upper_open else "]"
    return _require(math.isfinite(value) and lower <= value and below_upper, value, name,
                    f"finite and in [{lower:g}, {upper:g}{closing}", unit)


def check_per_port(values, name: str, *, ports: int, unit: str | None = None) -> np.ndarray:
    """One finite real number per port (e.g. a spring on each rack), of any sign.

    Returns
    -------
    ndarray of float, shape (ports,)

    Raises
    ------
    InvalidParameterError
        Not numbers, not `ports` of them, or not finite.
    """
    rule = (f"{name} must be {ports} finite real numbers{f' in {unit}' if unit else ''}, "
            f"one per port")
    try:
        array = np.asarray(values, dtype=float)
    except (TypeError, ValueError) as error:
        raise InvalidParameterError(f"{rule}, got {values!r}") from error
    if array.shape != (ports,) or not np.all(np.isfinite(array)):
        raise InvalidParameterError(f"{rule}, got {array.tolist()}")
    return array


def check_frequencies(omega, name: str = "omega", *, positive: bool = True) -> np.ndarray:
    """A grid of angular frequencies [rad/s]: finite, 1-D, non-empty; > 0 if `positive`.

    The same rule as ``synth.validation.check_frequencies`` (models does not import synth):
    a scalar counts as one frequency; a 2-D array is rejected rather than flattened; an
    empty grid is rejected because every maximum over it is undefined.

    Parameters
    ----------
    omega : array_like, shape (k,) or scalar
        The frequencies [rad/s].
    name : str
        Its name in the message.
    positive : bool
        Also require every entry > 0 (default: the plant's responses are used on
        logarithmic grids and the reduced frequency omega b / U must be > 0).

    Returns
    -------
    ndarray of float, shape (k,)

    Raises
    ------
    InvalidParameterError
        Not numeric, not 1-D, empty, non-finite or (if asked) not positive; the message
        gives the shape or the first offending entry.
    """
    rule = (f"{name} must be a non-empty 1-D array of finite frequencies "
            f"{'> 0 ' if positive else 'in '}rad/s")
    try:
        w = np.atleast_1d(np.asarray(omega, dtype=float))
    except (TypeError, ValueError) as error:
        raise InvalidParameterError(f"{rule}, got {type(omega).__name__} {omega!r}") from error
    if w.ndim != 1 or w.size == 0:
        raise InvalidParameterError(f"{rule}, got shape {w.shape}")
    bad = ~np.isfinite(w) | ((w <= 0.0) if positive else False)
    if np.any(bad):
        k = int(np.flatnonzero(bad)[0])
        raise InvalidParameterError(f"{rule}, got {float(w[k])!r} at index {k}")
    return w


def check_bool(value, name: str) -> bool:
    """``value`` as a bool: a bool or a numpy bool (a flag of a value object, e.g.
    `models.Mounting.deck_reaction`); an int 0 or 1 is not one."""
    if not isinstance(value, (bool, np.bool_)):
        raise InvalidParameterError(f"{name}: expected a bool, found {type(value).__name__} "
                                    f"{value!r}")
    return bool(value)
