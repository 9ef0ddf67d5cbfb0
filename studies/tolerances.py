"""Comparisons of computed values with the bounds a user gives, with one named slack.

The bounds of the studies (a bound on the pinion radius, a grid value, the stiffest spring
a support share allows) are decimals the user wrote, or numbers computed once from them;
the values compared with them went through arithmetic on the way (a grid read back from
JSON, a refined radius, a spring from a quotient of stiffnesses). A value that is meant to
equal its bound can then differ from it by a few units in the last place, and an exact
``<=`` would drop it. BOUND_RTOL is that slack.
"""

from __future__ import annotations

__all__ = ["BOUND_RTOL", "is_close", "at_most"]

#: Relative slack [-] of a value against a bound: about 4500 units in the last place of
#: a double (machine epsilon 2.2e-16), so a few roundings of arithmetic on either side are
#: inside it, and still 1e9 times below the coarsest resolution any study resolves (the
#: 1 mm of the geometry refinement on radii and chords of order 1 m).
BOUND_RTOL = 1e-12


def is_close(value: float, other: float) -> bool:
    """Whether ``value`` and ``other`` are the same number up to BOUND_RTOL (relative to
    the larger magnitude; exact equality for two zeros)."""
    return abs(value - other) <= BOUND_RTOL * max(abs(value), abs(other))


def at_most(value: float, bound: float) -> bool:
    """``value <= bound`` up to BOUND_RTOL: a value that equals the bound but for rounding
    counts as within it."""
    return value <= bound or is_close(value, bound)
