"""What every result record is built from: the base class, the numbers and the objects of
synth and models that a record holds.

JSON policy (strict JSON, as before): a non-finite number is written as null. A record
holds no nan: a value that is not defined is None, and the field's description says what
None means. A field that may be +inf (the index of an unstable loop, a divergence speed that
does not exist) is `FloatOrInf`: +inf is written as null and null is read back as +inf.
Where a null would carry two meanings, the record has an explicit status field instead.
"""

from __future__ import annotations

import math
from typing import Annotated, Any

from pydantic import (AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field,
                      PlainSerializer, PlainValidator, TypeAdapter, ValidationInfo,
                      WithJsonSchema)

from models.parameters import BridgeSection, DeckParameters, FlapParameters
from synth import PassiveCompensator

__all__ = ["Record", "Finite", "FloatOrInf", "Compensator", "Section"]


class Record(BaseModel):
    """Base of every result record: immutable, strictly typed, no unknown keys.

    ``strict``: a number is never read from a string, a tuple field takes a tuple (a JSON
    array when read from JSON), and a bool is not a number. ``ser_json_inf_nan="null"``:
    +inf is written as null (see the module docstring).
    """

    model_config = ConfigDict(frozen=True, strict=True, extra="forbid",
                              ser_json_inf_nan="null", validate_default=True)


#: A finite float.
Finite = Annotated[float, Field(allow_inf_nan=False)]


def _null_is_inf(value: Any, info: ValidationInfo) -> Any:
    """null in JSON is +inf (strict JSON has no Infinity); in Python, None stays an error."""
    return math.inf if value is None and info.mode == "json" else value


def _no_nan(value: float) -> float:
    if math.isnan(value) or value == -math.inf:
        raise ValueError(f"expected a finite number or +inf, found {value!r} (an undefined "
                         "value is None, in a field that allows it)")
    return value


#: A float that may be +inf (what inf means is said by each field); written as null.
FloatOrInf = Annotated[float, BeforeValidator(_null_is_inf, json_schema_input_type=float | None),
                       AfterValidator(_no_nan)]


class _Tables(Record):
    """The JSON form of synth.PassiveCompensator (its ``to_json_dict``)."""

    num: list[list[Finite]] = Field(
        description="numerator coefficients of each channel's admittance Y_j(s), highest "
                    "power first [N s/m per metre of span at s = 1 rad/s]")
    den: list[list[Finite]] = Field(
        description="denominator coefficients of each channel's Y_j(s), highest power first")


def _compensator(value: Any, info: ValidationInfo) -> PassiveCompensator:
    if isinstance(value, PassiveCompensator):
        return value
    if info.mode != "json":
        raise ValueError(f"expected a synth.PassiveCompensator, found {type(value).__name__}")
    tables = _Tables.model_validate(value)
    return PassiveCompensator(num=tuple(map(tuple, tables.num)),
                              den=tuple(map(tuple, tables.den)))


#: A synth.PassiveCompensator, in JSON ``{"num": [[...], ...], "den": [[...], ...]}``
#: (validated by the compensator's own constructor).
Compensator = Annotated[
    PassiveCompensator, PlainValidator(_compensator),
    PlainSerializer(lambda c: c.to_json_dict(), return_type=dict),
    WithJsonSchema({**_Tables.model_json_schema(),
                    "description": "synth.PassiveCompensator: K = diag(Y_1, ..., Y_m), each "
                                   "Y_j(s) = num_j(s) / den_j(s) [N s/m per metre of span]"})]


def _section_schema() -> dict:
    def table(kind) -> dict:
        return TypeAdapter(kind).json_schema()
    return {"type": "object", "additionalProperties": False, "required": ["deck", "flaps"],
            "description": "models.BridgeSection.to_json_dict: the deck and its flaps "
                           "(units in each table's description)",
            "properties": {"deck": table(DeckParameters), "flaps": table(FlapParameters),
                           "aerodynamics": {
                               "type": "object",
                               "description": "models.AerodynamicParameters.to_json_dict: "
                                              "the flutter-derivative table inline, the "
                                              "number of Roger lags and the hybrid model's "
                                              "assumption"}}}


def _section(value: Any, info: ValidationInfo) -> BridgeSection:
    if isinstance(value, BridgeSection):
        return value
    if info.mode != "json":
        raise ValueError(f"expected a models.BridgeSection, found {type(value).__name__}")
    return BridgeSection.from_json_dict(value)


#: A models.BridgeSection, in JSON its ``to_json_dict`` form (read by ``from_json_dict``).
Section = Annotated[BridgeSection, PlainValidator(_section),
                    PlainSerializer(lambda s: s.to_json_dict(), return_type=dict),
                    WithJsonSchema(_section_schema())]
