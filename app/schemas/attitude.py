"""Attitudes in requests and responses: the internal 1-2-3 angles, other named conventions, and
/v1/attitude/convert's models.

A named convention is converted to the internal angles when the request is validated
(core.attitude.conventions.to_internal), so a malformed quaternion or matrix is a 422 naming its field.
"""

from typing import Annotated, Any, Literal

import numpy as np
from pydantic import AfterValidator, ConfigDict, Field, PrivateAttr, WithJsonSchema, model_validator

from core.attitude import conventions as attitude_conventions
from core.attitude.frames import euler_123_singular

from ..errors import shown
from .base import MAX_ANGLE_DEG, RequestModel, ResponseModel, add_to_schema, finite_number, given
from .inertia import InertiaInput, InertiaOut, InertiaRequest, inertia_schema

# --- attitude as 1-2-3 angles ------------------------------------------------------------------


def alpha_radians(alpha_rad, alpha_deg):
    """Angles in rad from whichever of alpha_rad / alpha_deg was given (None if neither)."""
    if alpha_rad is not None:
        return np.asarray(alpha_rad, dtype=float)
    if alpha_deg is not None:
        return np.radians(np.asarray(alpha_deg, dtype=float))
    return None


def check_one_alpha(alpha_rad, alpha_deg, required: bool, where: str = "", attitude=None) -> None:
    """At most one of alpha_rad, alpha_deg (and attitude, where the request has it); one if required."""
    if alpha_rad is not None and alpha_deg is not None:
        raise ValueError(f"give {where}alpha_rad or {where}alpha_deg, not both")
    if attitude is not None and (alpha_rad is not None or alpha_deg is not None):
        given = "alpha_rad" if alpha_rad is not None else "alpha_deg"
        raise ValueError(f"give {where}attitude or {where}{given}, not both")
    if required and alpha_rad is None and alpha_deg is None and attitude is None:
        raise ValueError(f"give {where}alpha_rad or {where}alpha_deg (1-2-3 Euler angles of body relative to LVLH)"
                         f", or {where}attitude (another convention)")


# --- structure (given) axes or principal axes -----------------------------------------------------

BodyAxes = Literal["principal", "given"]
BODY_AXES_DESCRIPTION = (
    "Which body axes the attitudes and body-axis vectors of this request and its response are of and in: principal "
    "(default; the principal axes of the tensor, nearest each given axis) or given (the axes the tensor or mass "
    "model was given in, e.g. a CAD model's structure axes). For principal moments [Ix, Iy, Iz] the two are the "
    "same. The response's vectors_in says which, and inertia.dcm_body_from_given (D, v_principal = D v_given) "
    "relates them (docs/physics.md#structure-axes)."
)


def body_axes_field():
    """The body_axes request field (default principal)."""
    return Field("principal", description=BODY_AXES_DESCRIPTION)


def vectors_in_field():
    """The vectors_in response field."""
    return Field(description=(
        "The body axes every attitude and body-axis vector of this response is of and in: principal or given "
        "(the request's body_axes; inertia.dcm_body_from_given maps given to principal components)."
    ))


# --- attitude in other conventions -------------------------------------------------------------

AttitudeFrame = Literal["lvlh", "vvlh", "hill", "rtn", "rsw"]
AttitudeRepresentation = Literal[
    "euler_123", "euler_321", "euler_313", "quaternion_scalar_first", "quaternion_scalar_last", "dcm"
]
VALUE_COUNT = {"euler_123": 3, "euler_321": 3, "euler_313": 3, "quaternion_scalar_first": 4,
               "quaternion_scalar_last": 4}

FRAME_FIELD_DESCRIPTION = (
    "Reference frame the attitude is given against: lvlh (this service's LVLH: x radial/zenith, y along-track, "
    "z orbit normal; also called hill, rtn, rsw) or vvlh (the CCSDS/VVLH family: z nadir, y opposite the orbit "
    "normal, x = y cross z along the velocity)."
)
REPRESENTATION_FIELD_DESCRIPTION = (
    "How the values describe A_B/F (frame F to body components): euler_123, euler_321, euler_313 (angles "
    "theta1, theta2, theta3 in rotation order, A = R_k(theta3) R_j(theta2) R_i(theta1)), quaternion_scalar_first "
    "[q0, q1, q2, q3], quaternion_scalar_last [q1, q2, q3, q0] (Hamilton, core.attitude.frames), dcm (the 3x3 matrix)."
)


def _attitude_number(v, where):
    return finite_number(v, where, MAX_ANGLE_DEG)


def _check_attitude_values(value: Any):
    if not isinstance(value, list) or not value:
        raise ValueError(f"must be a list of numbers (3 Euler angles, 4 quaternion components) or a 3x3 matrix; "
                         f"found {shown(value)}")
    if all(isinstance(row, list) for row in value):
        return [[_attitude_number(v, f"entry [{i}][{j}]") for j, v in enumerate(row)] for i, row in enumerate(value)]
    return [_attitude_number(v, f"entry [{i}]") for i, v in enumerate(value)]


AttitudeValues = Annotated[
    Any,
    AfterValidator(_check_attitude_values),
    WithJsonSchema({
        "description": (
            "The attitude in the representation: 3 Euler angles (rad, or deg with unit deg), 4 quaternion "
            "components (dimensionless) or a 3x3 rotation matrix (dimensionless)."
        ),
        "oneOf": [
            {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 4},
            {"type": "array", "items": {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3},
             "minItems": 3, "maxItems": 3},
        ],
        "examples": [[0.0, -90.0, 0.0]],
    }),
]


# What the validators check of values, per representation, stated in the spec (so a generated client or fuzzer
# meets it): 3 Euler angles within MAX_ANGLE_DEG, 4 quaternion components (a unit quaternion's are within 1, up to
# the norm's tolerance), a 3x3 matrix (an orthonormal one's entries are within 1, up to its tolerance). That a
# quaternion has norm 1 and a matrix is orthonormal, a JSON schema cannot say.
_UNIT_ENTRY = {"type": "number", "minimum": -1 - attitude_conventions.QUATERNION_NORM_TOL,
               "maximum": 1 + attitude_conventions.QUATERNION_NORM_TOL}
_MATRIX_ENTRY = {"type": "number", "minimum": -1 - attitude_conventions.ORTHONORMAL_TOL,
                 "maximum": 1 + attitude_conventions.ORTHONORMAL_TOL}
VALUES_BY_REPRESENTATION = {
    "^euler_": {"type": "array", "items": {"type": "number", "minimum": -MAX_ANGLE_DEG, "maximum": MAX_ANGLE_DEG},
                "minItems": 3, "maxItems": 3},
    "^quaternion_": {"type": "array", "items": _UNIT_ENTRY, "minItems": 4, "maxItems": 4},
    "^dcm$": {"type": "array", "items": {"type": "array", "items": _MATRIX_ENTRY, "minItems": 3, "maxItems": 3},
              "minItems": 3, "maxItems": 3},
}
"""JSON schema of values for the representations matching each pattern."""


def values_by_representation(convention: str | None = None) -> list[dict]:
    """oneOf branches: values as the representation (of this object, or of its field `convention`) needs."""
    def representation(pattern):
        rep = {"properties": {"representation": {"pattern": pattern}}}
        return rep if convention is None else {convention: rep}

    return [{"properties": {**representation(p)["properties"], "values": v}} if convention is None
            else {"properties": {**representation(p), "values": v}} for p, v in VALUES_BY_REPRESENTATION.items()]


def _convention_schema(schema: dict, cls) -> None:
    """unit only with Euler angles (_unit_for_euler)."""
    add_to_schema(schema, oneOf=[
        {"properties": {"representation": {"pattern": "^euler_"}}},
        {"properties": {"representation": {"not": {"pattern": "^euler_"}}, "unit": {"type": "null"}}},
    ])


class AttitudeConvention(RequestModel):
    """A named attitude convention: the reference frame and the representation (and angle unit)."""

    model_config = ConfigDict(json_schema_extra=_convention_schema)

    frame: AttitudeFrame = Field("lvlh", description=FRAME_FIELD_DESCRIPTION)
    representation: AttitudeRepresentation = Field(description=REPRESENTATION_FIELD_DESCRIPTION)
    unit: Literal["rad", "deg"] | None = Field(
        None, description="Unit of Euler angles: rad (default) or deg; not used by quaternions and dcm."
    )

    @model_validator(mode="after")
    def _unit_for_euler(self):
        if self.unit is not None and not self.representation.startswith("euler"):
            raise ValueError(f"unit applies to Euler angles only; found unit {self.unit} with {self.representation}")
        return self

    @property
    def canonical_frame(self) -> str:
        return attitude_conventions.FRAME_ALIASES.get(self.frame, self.frame)

    @property
    def angle_unit(self) -> str | None:
        return (self.unit or "rad") if self.representation.startswith("euler") else None

    def to_si(self, values) -> np.ndarray:
        v = np.asarray(values, dtype=float)
        return np.radians(v) if self.angle_unit == "deg" else v

    def from_si(self, values) -> np.ndarray:
        v = np.asarray(values, dtype=float)
        return np.degrees(v) if self.angle_unit == "deg" else v

    def echo(self) -> dict:
        return {"frame": self.canonical_frame, "representation": self.representation, "unit": self.angle_unit,
                "frame_description": attitude_conventions.FRAME_DESCRIPTIONS[self.canonical_frame]}


def check_attitude_shape(rep: str, values) -> None:
    if rep == "dcm":
        if not (len(values) == 3 and all(isinstance(r, list) and len(r) == 3 for r in values)):
            raise ValueError("values of a dcm must be a 3x3 matrix (3 rows of 3 numbers)")
    else:
        want = VALUE_COUNT[rep]
        if any(isinstance(r, list) for r in values) or len(values) != want:
            raise ValueError(f"values of {rep} must be {want} numbers, found {shown(values)}")


def _attitude_in_schema(schema: dict, cls) -> None:
    _convention_schema(schema, cls)
    add_to_schema(schema, oneOf=values_by_representation())


class AttitudeIn(AttitudeConvention):
    """An attitude of body relative to a reference frame, in a named convention; converted to the internal
    1-2-3 angles of body relative to LVLH (core.attitude.conventions.to_internal) and echoed in the response."""

    model_config = ConfigDict(json_schema_extra=_attitude_in_schema)

    values: AttitudeValues

    _converted: Any = PrivateAttr(None)

    @model_validator(mode="after")
    def _convert(self):
        check_attitude_shape(self.representation, self.values)
        self._converted = attitude_conventions.to_internal(self.to_si(self.values), self.frame, self.representation)
        return self

    def alpha(self) -> np.ndarray:
        """Internal attitude: 1-2-3 angles of body relative to LVLH (rad)."""
        return np.asarray(self._converted.alpha_123_rad, dtype=float)

    def out(self) -> "AttitudeOut":
        c = self._converted
        a_bl = c.dcm_body_from_frame @ attitude_conventions.frame_dcm(c.frame)
        return AttitudeOut(
            **self.echo(), values=self.values,
            alpha_rad=[float(v) for v in c.alpha_123_rad],
            dcm_body_from_lvlh=a_bl.tolist(),
            internal_singular=bool(euler_123_singular(a_bl)),
        )


class AttitudeOut(ResponseModel):
    """An attitude given in another convention, echoed with the internal attitude it means."""

    frame: str = Field(description="Reference frame of the values (canonical name: lvlh or vvlh).")
    representation: str = Field(description="Representation of the values.")
    unit: str | None = Field(description="Unit of Euler angles (rad or deg); null for quaternions and dcm.")
    frame_description: str = Field(description="The frame's axes.")
    values: list[float] | list[list[float]] = Field(
        description="The values as given (rad or deg for Euler angles, dimensionless otherwise)."
    )
    alpha_rad: list[float] = Field(description="Internal attitude: 1-2-3 Euler angles of body relative to LVLH (rad).")
    dcm_body_from_lvlh: list[list[float]] = Field(description="A_B/LVLH, LVLH to body components (dimensionless).")
    internal_singular: bool = Field(
        description=(
            "True when the internal 1-2-3 angles are at their singularity (alpha_y = +-90 deg, e.g. a body aligned "
            "with VVLH): alpha_x and alpha_z are then not separable and alpha_z = 0 is used; the matrix is exact."
        )
    )


# --- /v1/attitude/convert ----------------------------------------------------------------------


class ConvertConvention(AttitudeConvention):
    """A named attitude convention of /v1/attitude/convert, with the body axes the attitude is of."""

    body_axes: BodyAxes = Field(
        "principal",
        description=(
            "The body axes B of A_B/F: principal (default) or given (the axes of the request's inertia_kg_m2 tensor "
            "or mass_model, which must then be given; docs/physics.md#structure-axes)."
        ),
    )

    def echo(self) -> dict:
        return {**super().echo(), "body_axes": self.body_axes}


def _convert_schema(schema: dict, cls) -> None:
    """values as from.representation needs (_shape); body_axes given only with a body."""
    inertia_schema(schema, cls)
    principal = {"properties": {"body_axes": {"const": "principal"}}}
    add_to_schema(schema, oneOf=values_by_representation("from"), allOf=[{"anyOf": [
        given("inertia_kg_m2"), given("mass_model"),
        {"properties": {"from": principal, "to": principal}}]}])


class AttitudeConvertRequest(InertiaRequest):
    """Values of A_B/F in the convention from (frame F, representation, unit, body axes) to express in the
    convention to; a body (inertia_kg_m2 or mass_model) is needed only to change body axes."""

    model_config = ConfigDict(json_schema_extra=_convert_schema)

    inertia_kg_m2: InertiaInput | None = Field(
        None, description="The body whose given and principal axes body_axes refers to (kg m^2); optional."
    )
    values: AttitudeValues
    from_: ConvertConvention = Field(alias="from", description="The convention of values.")
    to: ConvertConvention = Field(description="The convention to express the attitude in.")

    @model_validator(mode="after")
    def _shape(self):
        check_attitude_shape(self.from_.representation, self.values)
        if self.inertia_kg_m2 is None and "given" in (self.from_.body_axes, self.to.body_axes):
            raise ValueError("body_axes given needs the body: give inertia_kg_m2 (a tensor) or mass_model")
        return self


ATTITUDE_EXAMPLES = {
    "vvlh_nominal": {
        "summary": "A body aligned with VVLH, as LVLH 1-2-3 angles (deg)",
        "value": {"values": [1.0, 0.0, 0.0, 0.0],
                  "from": {"frame": "vvlh", "representation": "quaternion_scalar_first"},
                  "to": {"frame": "lvlh", "representation": "euler_123", "unit": "deg"}},
    },
    "structure_to_principal": {
        "summary": "The attitude of a tensor's given (structure) axes as the attitude of its principal axes",
        "value": {"values": [10.0, 0.0, 0.0],
                  "inertia_kg_m2": [[120.0, 10.0, 0.0], [10.0, 200.0, 0.0], [0.0, 0.0, 250.0]],
                  "from": {"frame": "lvlh", "representation": "euler_123", "unit": "deg", "body_axes": "given"},
                  "to": {"frame": "lvlh", "representation": "euler_123", "unit": "deg", "body_axes": "principal"}},
    },
    "euler_321_to_quaternion": {
        "summary": "3-2-1 angles in LVLH (deg) to a scalar-last quaternion in VVLH",
        "value": {"values": [10.0, 20.0, 30.0],
                  "from": {"frame": "lvlh", "representation": "euler_321", "unit": "deg"},
                  "to": {"frame": "vvlh", "representation": "quaternion_scalar_last"}},
    },
}


class ConventionValuesOut(ResponseModel):
    """An attitude in one convention (echoed)."""

    frame: str = Field(description="Reference frame (canonical name: lvlh or vvlh).")
    representation: str = Field(description="Representation of the values.")
    unit: str | None = Field(description="Unit of Euler angles (rad or deg); null for quaternions and dcm.")
    frame_description: str = Field(description="The frame's axes.")
    body_axes: BodyAxes = Field(description="The body axes the attitude is of: principal or given.")
    values: list[float] | list[list[float]] = Field(
        description="The values (rad or deg for Euler angles, dimensionless for quaternions and dcm)."
    )
    singular: bool = Field(
        description="Euler angles at their sequence's singularity (theta2 = +-90 deg for 1-2-3 and 3-2-1, 0 or 180 "
        "deg for 3-1-3): only a sum or difference of theta1, theta3 is defined and theta3 = 0 is returned."
    )


class InternalAttitudeOut(ResponseModel):
    """The attitude in this service's internal form: of the principal axes (the default body_axes)."""

    alpha_rad: list[float] = Field(description="1-2-3 Euler angles of the principal axes relative to LVLH (rad).")
    dcm_body_from_lvlh: list[list[float]] = Field(description="A_B/LVLH (dimensionless).")
    quaternion_scalar_first: list[float] = Field(description="Quaternion of A_B/LVLH, q0 >= 0 (dimensionless).")
    singular: bool = Field(description="alpha at the 1-2-3 singularity alpha_y = +-90 deg (alpha_z = 0 used).")


class AttitudeConvertResponse(ResponseModel):
    from_: ConventionValuesOut = Field(alias="from", description="The attitude as given.")
    to: ConventionValuesOut = Field(description="The attitude in the requested convention.")
    internal: InternalAttitudeOut = Field(
        description="The principal axes' attitude relative to LVLH, as the other endpoints use it by default."
    )
    inertia: InertiaOut | None = Field(
        None, description="The body's principal moments and dcm_body_from_given; null unless the request gave one."
    )
