"""The JSON form of synth's results: strict JSON, with null for non-finite numbers.

Strict JSON has no Infinity or NaN. A non-finite number is written as null and read back as
the value its field documents (e.g. the index of a point without a design is inf; a margin
that was not computed is nan).
"""

from __future__ import annotations

import math

__all__ = ["finite_or_none", "number_or"]


def finite_or_none(value) -> float | None:
    """``float(value)`` if finite, else None (written as null)."""
    value = float(value)
    return value if math.isfinite(value) else None


def number_or(value, null: float) -> float:
    """The inverse of :func:`finite_or_none`: None reads as ``null`` (inf or nan)."""
    return null if value is None else float(value)
