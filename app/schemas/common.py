"""Request parts shared by several endpoints, and the objects every response echoes.

Unit conversion to SI (km -> m, deg -> rad, km^3/s^2 -> m^3/s^2) happens here, once; the
core only ever sees SI values.
"""

import math
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, WithJsonSchema, model_validator

from core.constants import MU_EARTH_M3_S2, R_EARTH_M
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


def _check_inertia(value: Any):
    shape_msg = "must be [Ix, Iy, Iz] (principal moments, kg m^2) or a symmetric 3x3 tensor (kg m^2)"
    if not isinstance(value, list) or len(value) != 3:
        raise ValueError(f"{shape_msg}; found {str(value)[:60]}")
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
                "inequalities Ix + Iy >= Iz (and cyclic)."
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


class InertiaOut(ResponseModel):
    """The inertia the computation used."""

    given_as: Literal["principal_moments", "tensor"] = Field(
        description="Whether the request gave principal moments or a full tensor."
    )
    principal_moments_kg_m2: list[float] = Field(
        description="Principal moments Ix, Iy, Iz about body x, y, z (kg m^2)."
    )
    dcm_body_from_given: list[list[float]] = Field(
        description=(
            "Rotation matrix (dimensionless) mapping components in the axes of the given tensor to "
            "body (principal) axes: diag(Ix, Iy, Iz) = A J A^T. Identity for principal moments."
        )
    )
    note: str = Field(description="How body axes relate to the input.")

    @classmethod
    def from_core(cls, principal: PrincipalInertia, given) -> "InertiaOut":
        tensor = is_tensor(given)
        return cls(
            given_as="tensor" if tensor else "principal_moments",
            principal_moments_kg_m2=[float(v) for v in principal.moments_kg_m2],
            dcm_body_from_given=np.asarray(principal.dcm_body_from_given, dtype=float).tolist(),
            note=(
                "Body axes x, y, z are the principal axes of the given tensor (the principal axis nearest "
                "each given axis); all angles, rates and torques are in body axes."
                if tensor
                else "Body axes x, y, z are the principal axes with the given moments."
            ),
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
        if self.perigee_altitude_km is not None:
            return eccentric_orbit(
                eccentricity=self.eccentricity,
                perigee_altitude_m=self.perigee_altitude_km * KM,
                true_anomaly0_rad=math.radians(self.true_anomaly_deg),
                mu_m3_s2=mu,
                body_radius_m=rb,
            )
        return circular_orbit(
            altitude_m=None if self.altitude_km is None else self.altitude_km * KM,
            radius_m=None if self.radius_km is None else self.radius_km * KM,
            period_s=self.period_s,
            mean_motion_rad_s=self.mean_motion_rad_s,
            mu_m3_s2=mu,
            body_radius_m=rb,
        )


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


def check_one_alpha(alpha_rad, alpha_deg, required: bool, where: str = "") -> None:
    if alpha_rad is not None and alpha_deg is not None:
        raise ValueError(f"give {where}alpha_rad or {where}alpha_deg, not both")
    if required and alpha_rad is None and alpha_deg is None:
        raise ValueError(f"give {where}alpha_rad or {where}alpha_deg (1-2-3 Euler angles of body relative to LVLH)")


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


ERROR_RESPONSES = {
    422: {"model": ErrorBody, "description": "Invalid input: the body names the field and says what is wrong."},
    413: {"model": ErrorBody, "description": "Request body larger than GG_MAX_BODY_BYTES."},
}
HEAVY_RESPONSES = {
    **ERROR_RESPONSES,
    503: {"model": ErrorBody, "description": "All workers busy and the queue full (GG_MAX_QUEUED_JOBS); retry later."},
}
