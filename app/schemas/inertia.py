"""A body's inertia in a request (principal moments, a tensor, or a mass model) and in a response."""

from typing import Annotated, Any, Literal

import numpy as np
from pydantic import AfterValidator, ConfigDict, Field, WithJsonSchema, model_validator

from core.body.inertia import PrincipalInertia, checked_moments, inertia_from_input

from ..errors import shown
from .base import MAX_INERTIA_KG_M2, RequestModel, ResponseModel, add_to_schema, exactly_one, finite_number, given
from .mass_model import MassModelIn, MassModelOut, MassModelTensor, mass_model_fields


class _FromMassModel:
    """Placeholder for inertia_kg_m2 while a mass_model is validated (replaced by a MassModelTensor)."""


FROM_MASS_MODEL = _FromMassModel()

def _number(value, where: str) -> float:
    return finite_number(value, where, MAX_INERTIA_KG_M2, "kg m^2")


def check_inertia(value: Any):
    if isinstance(value, _FromMassModel):  # InertiaRequest: a mass_model gives the tensor
        return value
    if (type(value) is list and len(value) == 3
            and all(type(v) is float and -MAX_INERTIA_KG_M2 <= v <= MAX_INERTIA_KG_M2 for v in value)):
        return value  # three finite floats within the limit: what _number makes of them (NaN fails the test)
    shape_msg = "must be [Ix, Iy, Iz] (principal moments, kg m^2) or a symmetric 3x3 tensor (kg m^2)"
    if not isinstance(value, list) or len(value) != 3:
        raise ValueError(f"{shape_msg}; found {shown(value)}")
    if all(isinstance(row, list) for row in value):
        if any(len(row) != 3 for row in value):
            raise ValueError(f"{shape_msg}; found rows of lengths {[len(r) for r in value]}")
        return [[_number(v, f"entry [{i}][{j}]") for j, v in enumerate(row)] for i, row in enumerate(value)]
    if any(isinstance(row, list) for row in value):
        raise ValueError(f"{shape_msg}; found a mix of numbers and lists")
    return [_number(v, f"entry [{i}]") for i, v in enumerate(value)]


InertiaInput = Annotated[
    Any,
    AfterValidator(check_inertia),
    WithJsonSchema(
        {
            "description": (
                "Inertia (kg m^2): [Ix, Iy, Iz], the principal moments about body x, y, z, or a "
                "symmetric 3x3 tensor in some given axes, whose principal axes then become body axes "
                "(the response reports the moments and dcm_body_from_given). Must obey the triangle "
                "inequalities Ix + Iy >= Iz (and cyclic). Where a request also takes mass_model, give "
                "exactly one of inertia_kg_m2 and mass_model."
            ),
            "oneOf": [
                # principal moments are positive (core.body.inertia.checked_moments); a tensor's entries any sign
                {"type": "array", "items": {"type": "number", "exclusiveMinimum": 0, "maximum": MAX_INERTIA_KG_M2},
                 "minItems": 3, "maxItems": 3},
                {
                    "type": "array",
                    "items": {"type": "array", "items": {"type": "number", "minimum": -MAX_INERTIA_KG_M2,
                                                         "maximum": MAX_INERTIA_KG_M2},
                              "minItems": 3, "maxItems": 3},
                    "minItems": 3,
                    "maxItems": 3,
                },
            ],
            "examples": [[100.0, 200.0, 250.0]],
        }
    ),
]


def core_inertia(value) -> PrincipalInertia:
    """Principal moments and axes from the validated request value (core.body.inertia)."""
    return inertia_from_input(value, "inertia_kg_m2")


def is_tensor(value) -> bool:
    return isinstance(value, list) and len(value) == 3 and isinstance(value[0], list)


def inertia_schema(schema: dict, cls) -> None:
    """inertia_kg_m2 is required unless mass_model is given: exactly one of the two (at most one where the
    request's inertia is optional)."""
    needed = "inertia_kg_m2" in schema.get("required", [])
    required = [n for n in schema.get("required", []) if n != "inertia_kg_m2"]
    if required:
        schema["required"] = required
    else:
        schema.pop("required", None)
    if "mass_model" not in schema.get("properties", {}):
        return
    if needed:
        add_to_schema(schema, oneOf=exactly_one("inertia_kg_m2", "mass_model"))
    else:
        add_to_schema(schema, allOf=[{"not": given("inertia_kg_m2", "mass_model")}])


class InertiaRequest(RequestModel):
    """Base of every request that takes a body's inertia: inertia_kg_m2 or mass_model, exactly one.

    A mass_model is resolved here, once: inertia_kg_m2 becomes its tensor about the centre of mass (a
    MassModelTensor), so core_inertia(req.inertia_kg_m2) and InertiaOut.from_core work unchanged.
    """

    model_config = ConfigDict(json_schema_extra=inertia_schema)

    inertia_kg_m2: InertiaInput
    mass_model: MassModelIn | None = Field(
        None,
        description=(
            "Instead of inertia_kg_m2: the body as parts (point masses, boxes, cylinders, rods; kg, m). Its "
            "inertia tensor about the centre of mass, in structure axes, is used as a tensor: body axes are its "
            "principal axes. Give exactly one of inertia_kg_m2 and mass_model."
        ),
    )

    @model_validator(mode="before")
    @classmethod
    def _mass_model_fills_inertia(cls, data):
        if isinstance(data, dict) and data.get("mass_model") is not None and data.get("inertia_kg_m2") is None:
            data = {**data, "inertia_kg_m2": FROM_MASS_MODEL}
        return data

    @model_validator(mode="after")
    def _one_inertia(self):
        if self.mass_model is not None:
            if self.inertia_kg_m2 is not FROM_MASS_MODEL:
                raise ValueError("give inertia_kg_m2 or mass_model, not both")
            self.inertia_kg_m2 = MassModelTensor(self.mass_model.properties)
        return self


class InertiaOut(ResponseModel):
    """The inertia the computation used."""

    given_as: Literal["principal_moments", "tensor", "mass_model"] = Field(
        description="Whether the request gave principal moments, a full tensor, or a mass model (parts)."
    )
    principal_moments_kg_m2: list[float] = Field(
        description="Principal moments Ix, Iy, Iz about body x, y, z (kg m^2)."
    )
    dcm_body_from_given: list[list[float]] = Field(
        description=(
            "Rotation matrix (dimensionless) mapping components in the axes of the given tensor to "
            "body (principal) axes: diag(Ix, Iy, Iz) = A J A^T. Identity for principal moments. For a mass "
            "model the given axes are its structure axes."
        )
    )
    note: str = Field(description="How body axes relate to the input.")
    mass_model: MassModelOut | None = Field(
        None, description="Total mass, centre of mass and tensor of the mass model; null unless mass_model was given."
    )

    @classmethod
    def from_core(cls, principal: PrincipalInertia, given) -> "InertiaOut":
        return cls(**inertia_fields(principal, given))


MOMENTS_NOTE = "Body axes x, y, z are the principal axes with the given moments."


def inertia_fields(principal: PrincipalInertia, given) -> dict:
    """The fields of InertiaOut for the principal inertia of the request's inertia input, in the model's order."""
    tensor = is_tensor(given)
    from_parts = isinstance(given, MassModelTensor)
    if from_parts:
        note = ("Body axes x, y, z are the principal axes of the mass model's tensor about its centre of mass "
                "(the principal axis nearest each structure axis); all angles, rates and torques are in body "
                "axes, about the centre of mass.")
    elif tensor:
        note = ("Body axes x, y, z are the principal axes of the given tensor (the principal axis nearest "
                "each given axis); all angles, rates and torques are in body axes.")
    else:
        note = MOMENTS_NOTE
    return _fields("mass_model" if from_parts else ("tensor" if tensor else "principal_moments"),
                   np.asarray(principal.moments_kg_m2, dtype=float).tolist(),
                   np.asarray(principal.dcm_body_from_given, dtype=float).tolist(), note,
                   mass_model_fields(given.mass_properties) if from_parts else None)


def _fields(given_as: str, moments: list, dcm: list, note: str, mass_model: dict | None) -> dict:
    """InertiaOut's fields in the model's order (inertia_fields and moments_fields both write them here)."""
    return {"given_as": given_as, "principal_moments_kg_m2": moments, "dcm_body_from_given": dcm, "note": note,
            "mass_model": mass_model}


def given_moments(value) -> tuple[float, float, float] | None:
    """The request's principal moments [Ix, Iy, Iz] (kg m^2), validated (core.body.inertia.checked_moments), or None
    for a tensor or a mass model, whose principal axes core_inertia finds.

    For a single design's answer: the moments as floats, without core_inertia's arrays."""
    if isinstance(value, MassModelTensor) or is_tensor(value):
        return None
    return checked_moments(value, "inertia_kg_m2")


def moments_fields(moments: tuple[float, float, float]) -> dict:
    """inertia_fields of principal moments given as such (given_moments): the body axes are the given axes."""
    return _fields("principal_moments", list(moments), [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
                   MOMENTS_NOTE, None)
