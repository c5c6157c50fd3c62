"""Base request and response models, unit factors and the one number validator every schema uses.

Unit conversion to SI (km -> m, deg -> rad, km^3/s^2 -> m^3/s^2) happens in the request models, once;
the core only ever sees SI values.
"""

import math
from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

KM = 1e3
"""m per km."""
KM3 = 1e9
"""m^3 per km^3."""

MAX_INERTIA_KG_M2 = 1e15
MAX_ANGLE_RAD = 1e4
MAX_ANGLE_DEG = 1e6
MAX_RATE_RAD_S = 10.0


class RequestModel(BaseModel):
    """Base of every request part: unknown fields, NaN and Infinity are rejected."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


class ResponseModel(BaseModel):
    model_config = ConfigDict(extra="forbid")


def bounded(limit: float, **kw):
    """A strict float (no strings, no booleans) within [-limit, limit]."""
    return Annotated[float, Field(strict=True, ge=-limit, le=limit, allow_inf_nan=False, **kw)]


def vec3(limit: float):
    """Three strict floats within [-limit, limit]; the field gives the description."""
    return Annotated[list[bounded(limit)], Field(min_length=3, max_length=3)]


def given(*names: str) -> dict:
    """A JSON schema saying the fields are given: present and not null (null means not given)."""
    return {"required": list(names), "properties": {n: {"not": {"type": "null"}} for n in names}}


def exactly_one(*names: str) -> list[dict]:
    """JSON-schema oneOf branches saying exactly one of the fields is given (the validators' rule, stated in the
    spec so a generated client or fuzzer meets it)."""
    return [given(n) for n in names]


def at_most_one(*names: str) -> dict:
    """A JSON schema saying no two of the fields are given together (put under "not")."""
    return {"anyOf": [given(a, b) for i, a in enumerate(names) for b in names[i + 1:]]}


def add_to_schema(schema: dict, *, oneOf: list[dict] | None = None, allOf: list[dict] | None = None) -> None:  # noqa: N803
    """Add constraints to a model's schema, every one inside its allOf: a generated client builds the model from
    its properties (a oneOf beside them would make it a union of partial models) while a validator or fuzzer
    applies them all."""
    if oneOf is not None:
        schema.setdefault("allOf", []).append({"oneOf": oneOf})
    if allOf is not None:
        schema.setdefault("allOf", []).extend(allOf)


def finite_number(value, where: str, limit: float, unit: str = "") -> float:
    """value as a float: a JSON number (not a boolean) that is finite and at most limit in magnitude.

    The one number check of hand-validated request parts (inertia entries, attitude values); unit
    names the unit of limit in the message (empty for mixed units).
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{where} must be a number, found {value!r}")
    if isinstance(value, int) and abs(value) > 1e308:
        raise ValueError(f"{where} is too large: a number with {len(str(abs(value)))} digits")
    x = float(value)
    if not math.isfinite(x):
        shown = "NaN" if math.isnan(x) else ("Infinity" if x > 0 else "-Infinity")
        raise ValueError(f"{where} must be a finite number, found {shown}")
    if abs(x) > limit:
        raise ValueError(f"{where} must be at most {limit:g}{' ' + unit if unit else ''} in magnitude, found {x:g}")
    return x
