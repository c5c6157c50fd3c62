"""Request parts shared by several endpoints, and the objects every response echoes.

Unit conversion to SI (km -> m, deg -> rad, km^3/s^2 -> m^3/s^2) happens here, once; the
core only ever sees SI values.
"""

import json
import math
from typing import Annotated, Any, ClassVar, Literal

import numpy as np
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, PrivateAttr, WithJsonSchema, model_validator

from core import conventions as attitude_conventions
from core import mass_models
from core.constants import MU_EARTH_M3_S2, R_EARTH_M
from core.errors import OrbitOutOfRangeError
from core.frames import a_123, dcm_from_quaternion, euler_123_singular
from core.inertia import PrincipalInertia, inertia_from_input
from core.orbit import Orbit, circular_orbit, eccentric_orbit

from ..errors import RequestError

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




# --- inertia -----------------------------------------------------------------------------------


def _number(value, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{where} must be a number, found {value!r}")
    if isinstance(value, int) and abs(value) > 1e308:
        raise ValueError(f"{where} is too large: a number with {len(str(abs(value)))} digits")
    x = float(value)
    if not math.isfinite(x):
        shown = "NaN" if math.isnan(x) else ("Infinity" if x > 0 else "-Infinity")
        raise ValueError(f"{where} must be a finite number, found {shown}")
    if abs(x) > MAX_INERTIA_KG_M2:
        raise ValueError(f"{where} must be at most {MAX_INERTIA_KG_M2:g} kg m^2 in magnitude, found {x:g}")
    return x


def _shown(value) -> str:
    """The value as JSON, shortened (what the client sent, in its own notation)."""
    try:
        text = json.dumps(value, allow_nan=True)
    except (TypeError, ValueError, RecursionError):
        text = type(value).__name__
    return text if len(text) <= 60 else text[:57] + "..."


def _check_inertia(value: Any):
    if isinstance(value, _FromMassModel):  # InertiaRequest: a mass_model gives the tensor
        return value
    shape_msg = "must be [Ix, Iy, Iz] (principal moments, kg m^2) or a symmetric 3x3 tensor (kg m^2)"
    if not isinstance(value, list) or len(value) != 3:
        raise ValueError(f"{shape_msg}; found {_shown(value)}")
    if all(isinstance(row, list) for row in value):
        if any(len(row) != 3 for row in value):
            raise ValueError(f"{shape_msg}; found rows of lengths {[len(r) for r in value]}")
        return [[_number(v, f"entry [{i}][{j}]") for j, v in enumerate(row)] for i, row in enumerate(value)]
    if any(isinstance(row, list) for row in value):
        raise ValueError(f"{shape_msg}; found a mix of numbers and lists")
    return [_number(v, f"entry [{i}]") for i, v in enumerate(value)]


InertiaInput = Annotated[
    Any,
    AfterValidator(_check_inertia),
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
                {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3},
                {
                    "type": "array",
                    "items": {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3},
                    "minItems": 3,
                    "maxItems": 3,
                },
            ],
            "examples": [[100.0, 200.0, 250.0]],
        }
    ),
]


def core_inertia(value) -> PrincipalInertia:
    """Principal moments and axes from the validated request value (core.inertia)."""
    return inertia_from_input(value, "inertia_kg_m2")


def is_tensor(value) -> bool:
    return isinstance(value, list) and len(value) == 3 and isinstance(value[0], list)


# --- mass models: a body given as parts --------------------------------------------------------

MAX_PARTS = 10_000
"""Most parts in one mass model (count)."""

NonNegativeLength = Annotated[float, Field(strict=True, ge=0, le=1e7, allow_inf_nan=False)]


class _PartBase(RequestModel):
    name: str = Field("", max_length=200, description="Optional label, echoed in messages and responses (text).")
    mass_kg: float = Field(gt=0, le=1e12, strict=True, description="Mass of the part (kg).")

    _part: Any = PrivateAttr(None)

    def core_part(self):
        """The core.mass_models.Part (built and checked when the request was validated)."""
        return self._part


class PointPartIn(_PartBase):
    """A point mass."""

    kind: Literal["point"] = Field(description="point: a point mass.")
    position_m: vec3(1e7) = Field(description="Position in structure axes (m).")

    @model_validator(mode="after")
    def _build(self):
        self._part = mass_models.point_mass(self.mass_kg, self.position_m, name=self.name)
        return self


class _SolidBase(_PartBase):
    position_m: vec3(1e7) = Field(
        default_factory=lambda: [0.0, 0.0, 0.0], description="Position of the part's centre in structure axes (m)."
    )
    angles_123_deg: vec3(MAX_ANGLE_DEG) | None = Field(
        None,
        description="Orientation as 1-2-3 angles (deg): A_P/S = R3 R2 R1 maps structure to part components. "
        "Give at most one of angles_123_deg, angles_123_rad, dcm_part_from_structure; aligned by default.",
    )
    angles_123_rad: vec3(MAX_ANGLE_RAD) | None = Field(None, description="The same angles in radians (rad).")
    dcm_part_from_structure: Annotated[list[vec3(2.0)], Field(min_length=3, max_length=3)] | None = Field(
        None, description="Orientation as the rotation matrix A_P/S, rows = part axes in structure components "
        "(dimensionless)."
    )

    def _orientation(self) -> dict:
        given = [n for n in ("angles_123_deg", "angles_123_rad", "dcm_part_from_structure") if getattr(self, n) is not None]
        if len(given) > 1:
            raise ValueError(f"give at most one orientation; found {', '.join(given)}")
        if self.angles_123_deg is not None:
            return {"angles_123_rad": np.radians(self.angles_123_deg)}
        if self.angles_123_rad is not None:
            return {"angles_123_rad": self.angles_123_rad}
        if self.dcm_part_from_structure is not None:
            return {"dcm_part_from_structure": self.dcm_part_from_structure}
        return {}


class BoxPartIn(_SolidBase):
    """A uniform box; its own tensor is m/12 diag(b^2 + c^2, a^2 + c^2, a^2 + b^2)."""

    kind: Literal["box"] = Field(description="box: a uniform rectangular box.")
    size_m: Annotated[list[NonNegativeLength], Field(min_length=3, max_length=3)] = Field(
        description="Edges [a, b, c] along part x, y, z (m)."
    )

    @model_validator(mode="after")
    def _build(self):
        self._part = mass_models.box(self.mass_kg, self.size_m, self.position_m, name=self.name, **self._orientation())
        return self


class CylinderPartIn(_SolidBase):
    """A uniform solid cylinder along part z; own tensor diag(m(3r^2 + h^2)/12, same, m r^2/2)."""

    kind: Literal["cylinder"] = Field(description="cylinder: a uniform solid cylinder, axis along part z.")
    radius_m: float = Field(gt=0, le=1e7, strict=True, description="Radius (m).")
    length_m: NonNegativeLength = Field(description="Length along part z (m).")

    @model_validator(mode="after")
    def _build(self):
        self._part = mass_models.cylinder(self.mass_kg, self.radius_m, self.length_m, self.position_m,
                                          name=self.name, **self._orientation())
        return self


class RodPartIn(_SolidBase):
    """A uniform thin rod along part z; own tensor diag(m L^2/12, m L^2/12, 0)."""

    kind: Literal["rod"] = Field(description="rod: a uniform thin rod along part z.")
    length_m: NonNegativeLength = Field(description="Length along part z (m).")

    @model_validator(mode="after")
    def _build(self):
        self._part = mass_models.rod(self.mass_kg, self.length_m, self.position_m, name=self.name,
                                     **self._orientation())
        return self


PartIn = Annotated[PointPartIn | BoxPartIn | CylinderPartIn | RodPartIn, Field(discriminator="kind")]


class MassModelIn(RequestModel):
    """A rigid body given as parts; its inertia tensor about the centre of mass (parallel-axis theorem) is
    used as a tensor given in structure axes (LVLH-aligned at the nominal attitude)."""

    parts: list[PartIn] = Field(
        min_length=1, max_length=MAX_PARTS,
        description=f"The parts (point, box, cylinder, rod), all in one set of structure axes (count <= {MAX_PARTS}).",
    )

    _properties: Any = PrivateAttr(None)
    rigid_body_required: ClassVar[bool] = True
    """Used as an inertia: the tensor must have three positive moments (not, e.g., a two-mass dumbbell)."""

    @model_validator(mode="after")
    def _resolve(self):
        props = mass_models.mass_properties([p.core_part() for p in self.parts])
        if self.rigid_body_required and props.principal is None:
            raise ValueError(props.principal_note)
        self._properties = props
        return self

    @property
    def properties(self):
        """core.mass_models.MassProperties of the parts."""
        return self._properties


class MassModelTensor(list):
    """The inertia tensor (kg m^2) resolved from a request's mass_model: rows of a 3x3 list, as if given
    as inertia_kg_m2, carrying the core.mass_models.MassProperties it came from."""

    def __init__(self, properties):
        super().__init__(np.asarray(properties.inertia_tensor_kg_m2, dtype=float).tolist())
        self.mass_properties = properties


class _FromMassModel:
    """Placeholder for inertia_kg_m2 while a mass_model is validated (replaced by a MassModelTensor)."""


FROM_MASS_MODEL = _FromMassModel()


def _inertia_schema(schema: dict, cls) -> None:
    """inertia_kg_m2 is required unless mass_model is given: exactly one of the two."""
    required = [n for n in schema.get("required", []) if n != "inertia_kg_m2"]
    if required:
        schema["required"] = required
    else:
        schema.pop("required", None)


class InertiaRequest(RequestModel):
    """Base of every request that takes a body's inertia: inertia_kg_m2 or mass_model, exactly one.

    A mass_model is resolved here, once: inertia_kg_m2 becomes its tensor about the centre of mass (a
    MassModelTensor), so core_inertia(req.inertia_kg_m2) and InertiaOut.from_core work unchanged.
    """

    model_config = ConfigDict(json_schema_extra=_inertia_schema)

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


class MassModelOut(ResponseModel):
    """Mass properties of the mass model the inertia came from."""

    parts: int = Field(description="Number of parts (count).")
    total_mass_kg: float = Field(description="Total mass (kg).")
    center_of_mass_m: list[float] = Field(description="Centre of mass in structure axes (m).")
    inertia_tensor_kg_m2: list[list[float]] = Field(
        description="Inertia tensor about the centre of mass in structure axes (kg m^2): the tensor that was used."
    )

    @classmethod
    def from_core(cls, props) -> "MassModelOut":
        return cls(
            parts=len(props.parts),
            total_mass_kg=float(props.total_mass_kg),
            center_of_mass_m=np.asarray(props.center_of_mass_m, dtype=float).tolist(),
            inertia_tensor_kg_m2=np.asarray(props.inertia_tensor_kg_m2, dtype=float).tolist(),
        )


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
            note = "Body axes x, y, z are the principal axes with the given moments."
        return cls(
            given_as="mass_model" if from_parts else ("tensor" if tensor else "principal_moments"),
            principal_moments_kg_m2=[float(v) for v in principal.moments_kg_m2],
            dcm_body_from_given=np.asarray(principal.dcm_body_from_given, dtype=float).tolist(),
            note=note,
            mass_model=MassModelOut.from_core(given.mass_properties) if from_parts else None,
        )


# --- orbit -------------------------------------------------------------------------------------

CIRCULAR_SIZES = ("altitude_km", "radius_km", "period_s", "mean_motion_rad_s")


class OrbitIn(RequestModel):
    """Orbit about a point-mass central body (Earth by default). Give exactly one size."""

    altitude_km: float | None = Field(
        None, gt=0, le=1e9, strict=True, description="Circular orbit altitude above the body's surface (km).",
        examples=[500.0],
    )
    radius_km: float | None = Field(
        None, gt=0, le=1e9, strict=True, description="Circular orbit radius from the body's centre (km)."
    )
    period_s: float | None = Field(None, gt=0, le=1e12, strict=True, description="Orbital period (s).")
    mean_motion_rad_s: float | None = Field(
        None, gt=0, le=10.0, strict=True, description="Mean motion n = sqrt(mu / R^3) (rad/s)."
    )
    mu_km3_s2: float = Field(
        MU_EARTH_M3_S2 / KM3, gt=0, le=1e12, strict=True,
        description="Gravitational parameter of the central body (km^3/s^2); Earth by default.",
    )
    body_radius_km: float = Field(
        R_EARTH_M / KM, ge=0, le=1e7, strict=True, description="Radius of the central body (km); Earth by default."
    )
    eccentricity: float = Field(
        0.0, ge=0, lt=1, strict=True,
        description=(
            "Orbit eccentricity (dimensionless). Nonzero only for /v1/simulate with model nonlinear; "
            "an eccentric orbit is sized by perigee_altitude_km."
        ),
    )
    perigee_altitude_km: float | None = Field(
        None, gt=0, le=1e9, strict=True, description="Perigee altitude above the body's surface (km)."
    )
    true_anomaly_deg: float = Field(
        0.0, ge=-1e6, le=1e6, strict=True,
        description="True anomaly at t = 0 (deg); no effect on a circular orbit.",
    )

    @model_validator(mode="after")
    def _one_size(self):
        sizes = [name for name in CIRCULAR_SIZES + ("perigee_altitude_km",) if getattr(self, name) is not None]
        if self.eccentricity > 0:
            if sizes != ["perigee_altitude_km"]:
                raise ValueError(
                    f"an eccentric orbit (eccentricity {self.eccentricity:g}) is sized by perigee_altitude_km "
                    f"alone; found {', '.join(sizes) or 'none'}"
                )
        elif len(sizes) != 1:
            raise ValueError(
                "give exactly one of altitude_km, radius_km, period_s, mean_motion_rad_s; found "
                + (", ".join(sizes) if sizes else "none")
            )
        if self.radius_km is not None and not self.radius_km > self.body_radius_km:
            raise ValueError(
                f"radius_km = {self.radius_km:.10g} must exceed body_radius_km = {self.body_radius_km:.10g}"
            )
        return self

    def to_core(self, allow_eccentric: bool = False) -> Orbit:
        """core.orbit.Orbit in SI units. Eccentric orbits only where the endpoint supports them."""
        mu = self.mu_km3_s2 * KM3
        rb = self.body_radius_km * KM
        if self.eccentricity > 0 and not allow_eccentric:
            raise RequestError(
                "eccentric orbits are supported only by /v1/simulate with model nonlinear; expected "
                f"eccentricity 0, found {self.eccentricity:g}",
                field="orbit.eccentricity",
            )
        try:
            if self.perigee_altitude_km is not None:
                orbit = eccentric_orbit(
                    eccentricity=self.eccentricity,
                    perigee_altitude_m=self.perigee_altitude_km * KM,
                    true_anomaly0_rad=math.radians(self.true_anomaly_deg),
                    mu_m3_s2=mu,
                    body_radius_m=rb,
                )
            else:
                orbit = circular_orbit(
                    altitude_m=None if self.altitude_km is None else self.altitude_km * KM,
                    radius_m=None if self.radius_km is None else self.radius_km * KM,
                    period_s=self.period_s,
                    mean_motion_rad_s=self.mean_motion_rad_s,
                    mu_m3_s2=mu,
                    body_radius_m=rb,
                )
        except OrbitOutOfRangeError:  # say it in the request's own units
            size = next(name for name in CIRCULAR_SIZES + ("perigee_altitude_km",) if getattr(self, name) is not None)
            raise RequestError(
                f"mu_km3_s2 = {self.mu_km3_s2:g} with {size} = {getattr(self, size):g} and body_radius_km = "
                f"{self.body_radius_km:g} gives no finite mean motion and period (floating-point range exceeded); "
                "check the units",
                field="orbit",
            ) from None
        return orbit


class OrbitOut(ResponseModel):
    """The orbit the computation used."""

    eccentricity: float = Field(description="Eccentricity (dimensionless); 0 for a circular orbit.")
    semi_major_axis_km: float = Field(description="Semi-major axis; the radius of a circular orbit (km).")
    altitude_km: float = Field(description="Altitude of a circular orbit, or of perigee (km).")
    period_s: float = Field(description="Orbital period (s).")
    mean_motion_rad_s: float = Field(description="Mean motion n = sqrt(mu / a^3) (rad/s).")
    mu_km3_s2: float = Field(description="Gravitational parameter of the central body (km^3/s^2).")
    body_radius_km: float = Field(description="Radius of the central body (km).")

    @classmethod
    def from_core(cls, orbit: Orbit) -> "OrbitOut":
        return cls(
            eccentricity=orbit.eccentricity,
            semi_major_axis_km=orbit.semi_major_axis_m / KM,
            altitude_km=orbit.altitude_m / KM,
            period_s=orbit.period_s,
            mean_motion_rad_s=orbit.mean_motion_rad_s,
            mu_km3_s2=orbit.mu_m3_s2 / KM3,
            body_radius_km=orbit.body_radius_m / KM,
        )


# --- attitude ----------------------------------------------------------------------------------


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
    "[q0, q1, q2, q3], quaternion_scalar_last [q1, q2, q3, q0] (Hamilton, as core.frames), or dcm (the 3x3 matrix)."
)


def _attitude_number(v, where):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ValueError(f"{where} must be a number, found {v!r}")
    x = float(v)
    if not math.isfinite(x):
        raise ValueError(f"{where} must be a finite number, found {x}")
    if abs(x) > MAX_ANGLE_DEG:
        raise ValueError(f"{where} must be at most {MAX_ANGLE_DEG:g} in magnitude, found {x:g}")
    return x


def _check_attitude_values(value: Any):
    if not isinstance(value, list) or not value:
        raise ValueError(f"must be a list of numbers (3 Euler angles, 4 quaternion components) or a 3x3 matrix; "
                         f"found {str(value)[:60]}")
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


class AttitudeConvention(RequestModel):
    """A named attitude convention: the reference frame and the representation (and angle unit)."""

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
            raise ValueError(f"values of {rep} must be {want} numbers, found {str(values)[:60]}")


class AttitudeIn(AttitudeConvention):
    """An attitude of body relative to a reference frame, in a named convention; converted to the internal
    1-2-3 angles of body relative to LVLH (core.conventions.to_internal) and echoed in the response."""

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


def attitude_columns(convention: AttitudeConvention, alpha_rad, quaternion=None) -> dict:
    """Columns of a time history's attitude in a convention: names state frame, representation and unit.

    Built from the scalar-first quaternion of A_B/LVLH when given (the nonlinear model: exact, no
    Euler singularity on the way), else from the 1-2-3 angles.
    """
    f, rep = convention.canonical_frame, convention.representation
    a_bl = dcm_from_quaternion(quaternion) if quaternion is not None else a_123(alpha_rad)
    values = attitude_conventions.representation_from_dcm(a_bl @ attitude_conventions.frame_dcm(f).T, rep)
    prefix = f"{f}_{rep}"
    if rep.startswith("euler"):
        values = convention.from_si(values)
        names = [f"{prefix}_theta{k}_{convention.angle_unit}" for k in (1, 2, 3)]
    elif rep == "dcm":
        values = values.reshape(values.shape[0], 9)
        names = [f"{prefix}_a{i}{j}" for i in (1, 2, 3) for j in (1, 2, 3)]
    else:
        order = (0, 1, 2, 3) if rep == "quaternion_scalar_first" else (1, 2, 3, 0)
        names = [f"{prefix}_q{k}" for k in order]
    return {name: np.ascontiguousarray(values[:, i], dtype=float) for i, name in enumerate(names)}


def attitude_units(columns: dict) -> dict:
    return {name: ("deg" if name.endswith("_deg") else "rad" if name.endswith("_rad") else "dimensionless")
            for name in columns}


# --- shared response parts ---------------------------------------------------------------------

CONVENTIONS = {
    "frame": (
        "LVLH: x radial (outward from the central body's centre), y along-track (along the velocity "
        "on a circular orbit), z orbit normal (along the orbital angular momentum); LVLH turns at n about z"
    ),
    "euler_sequence": "1-2-3",
    "attitude": (
        "A_B/LVLH = A_123(alpha_x, alpha_y, alpha_z) = R3(alpha_z) R2(alpha_y) R1(alpha_x); it maps LVLH "
        "components to body components"
    ),
    "body_axes": "principal axes x, y, z with moments Ix, Iy, Iz; they coincide with LVLH at alpha = 0",
    "angular_velocity": (
        "omega is the inertial angular velocity in body components; alpha_dot are the rates of the "
        "1-2-3 angles"
    ),
    "torque": "gravity-gradient torque in body components (N m)",
    "k_parameters": "Kx = (Iz - Iy)/Ix, Ky = (Iz - Ix)/Iy, Kz = (Iy - Ix)/Iz",
    "units": (
        "SI: s, m, kg, rad, rad/s, N m, J; km only where a field name ends in _km, degrees only where "
        "it ends in _deg"
    ),
}


class Conventions(ResponseModel):
    """Frames, attitude parameterisation and units used by the response."""

    frame: str = Field(description="Reference frame (LVLH) and its axes.")
    euler_sequence: str = Field(description="Euler angle sequence of the attitude angles alpha.")
    attitude: str = Field(description="Meaning of the attitude angles alpha.")
    body_axes: str = Field(description="What the body axes are.")
    angular_velocity: str = Field(description="Meaning of omega and alpha_dot.")
    torque: str = Field(description="Frame and unit of torques.")
    k_parameters: str = Field(description="Definition of the inertia ratios Kx, Ky, Kz.")
    units: str = Field(description="Unit system of every field.")


def conventions() -> Conventions:
    return Conventions(**CONVENTIONS)


class Complex(ResponseModel):
    """A complex number with its unit in the field description."""

    re: float = Field(description="Real part (rad/s).")
    im: float = Field(description="Imaginary part (rad/s).")

    @classmethod
    def of(cls, z) -> "Complex":
        z = complex(z)
        return cls(re=z.real + 0.0, im=z.imag + 0.0)


class KParameters(ResponseModel):
    """Inertia ratios of the linearised dynamics."""

    kx: float = Field(description="Kx = (Iz - Iy) / Ix (dimensionless).")
    ky: float = Field(description="Ky = (Iz - Ix) / Iy (dimensionless).")
    kz: float = Field(description="Kz = (Iy - Ix) / Iz (dimensionless).")


class ModeOut(ResponseModel):
    """A natural mode of the linear model (a +-lambda pair of eigenvalues)."""

    name: str = Field(description="pitch, roll_yaw_fast or roll_yaw_slow (by |lambda|).")
    frequency_rad_s: float = Field(description="Oscillation frequency |Im lambda| (rad/s); 0 if it does not oscillate.")
    period_s: float | None = Field(description="Oscillation period 2 pi / frequency (s); null if it does not oscillate.")
    growth_rate_1_s: float = Field(description="Divergence rate |Re lambda| (1/s); > 0 means the mode diverges.")
    eigenvalue: Complex = Field(description="The root with Re >= 0 and Im >= 0 (rad/s).")

    @classmethod
    def from_core(cls, mode) -> "ModeOut":
        return cls(
            name=mode.name,
            frequency_rad_s=mode.frequency_rad_s,
            period_s=mode.period_s,
            growth_rate_1_s=mode.growth_rate_1_s,
            eigenvalue=Complex.of(mode.eigenvalue),
        )


class ErrorItem(ResponseModel):
    field: str | None = Field(description="Dotted path of the request field, e.g. orbit.altitude_km; null if none.")
    message: str = Field(description="What is wrong, in plain words.")


class ErrorBody(ResponseModel):
    """Body of every 4xx/5xx response."""

    detail: str = Field(description="All problems in one sentence, each prefixed with its field.")
    errors: list[ErrorItem] = Field(description="The problems one by one.")


AUTH_RESPONSES = {
    401: {"model": ErrorBody, "description": "Missing or invalid API key; only when the server sets GG_API_KEYS."},
}
ERROR_RESPONSES = {
    422: {"model": ErrorBody, "description": "Invalid input: the body names the field and says what is wrong."},
    413: {"model": ErrorBody, "description": "Request body larger than GG_MAX_BODY_BYTES."},
    **AUTH_RESPONSES,
}
HEAVY_RESPONSES = {
    **ERROR_RESPONSES,
    503: {
        "model": ErrorBody,
        "description": (
            "All workers busy and the queue full (GG_MAX_QUEUED_JOBS), or the request ran longer than "
            "GG_COMPUTE_TIMEOUT_S; retry later (Retry-After)."
        ),
    },
}
