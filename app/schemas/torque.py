"""/v1/torque: gravity-gradient torque at one attitude."""

import numpy as np
from pydantic import Field, model_validator

from .attitude import (
    AttitudeIn,
    AttitudeOut,
    BodyAxes,
    alpha_radians,
    body_axes_field,
    check_one_alpha,
    vectors_in_field,
)
from .base import MAX_ANGLE_DEG, MAX_ANGLE_RAD, RequestModel, ResponseModel, vec3
from .inertia import InertiaOut, InertiaRequest
from .orbit import CIRCULAR_ORBIT, OrbitIn, OrbitOut
from .results import Conventions


class PointMassIn(RequestModel):
    """One point mass of an independent point-mass body."""

    mass_kg: float = Field(gt=0, le=1e12, strict=True, description="Mass (kg).")
    position_m: vec3(1e7) = Field(
        description="Position [x, y, z] in body axes (m; the request's body_axes); any origin (the centre of mass "
        "is found)."
    )


class TorqueRequest(InertiaRequest):
    """A body at attitude alpha relative to LVLH on a circular orbit."""

    body_axes: BodyAxes = body_axes_field()
    orbit: OrbitIn = Field(description=CIRCULAR_ORBIT)
    alpha_rad: vec3(MAX_ANGLE_RAD) | None = Field(
        None,
        description="1-2-3 Euler angles [alpha_x, alpha_y, alpha_z] of body (the body_axes) relative to LVLH (rad).",
    )
    alpha_deg: vec3(MAX_ANGLE_DEG) | None = Field(
        None, description="The same angles in degrees (deg); give alpha_rad or alpha_deg, not both."
    )
    attitude: AttitudeIn | None = Field(
        None,
        description=(
            "Instead of alpha_rad / alpha_deg: the attitude in another convention (frame lvlh or vvlh; Euler "
            "1-2-3, 3-2-1, 3-1-3, quaternion scalar first or last, or dcm), converted to the internal 1-2-3 "
            "angles and echoed in the response."
        ),
    )
    masses: list[PointMassIn] | None = Field(
        None,
        min_length=1,
        description=(
            "Optional point-mass body (positions in body axes, m) evaluated at the same attitude and orbit: "
            "the exact GG integral beside the first-order formula for its own inertia tensor."
        ),
    )

    @model_validator(mode="after")
    def _one_alpha(self):
        check_one_alpha(self.alpha_rad, self.alpha_deg, required=True, attitude=self.attitude)
        return self

    def alpha(self) -> np.ndarray:
        if self.attitude is not None:
            return self.attitude.alpha()
        return alpha_radians(self.alpha_rad, self.alpha_deg)


TORQUE_EXAMPLES = {
    "small_angles": {
        "summary": "1 deg about every axis, 500 km",
        "value": {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0},
                  "alpha_deg": [1.0, 1.0, 1.0]},
    },
    "structure_axes": {
        "summary": "NASA JEOD's three-mass body, attitude and torque in its structure axes (body_axes given)",
        "value": {
            "inertia_kg_m2": [[630.0, -277.5, 372.5], [-277.5, 773.75, 285.0], [372.5, 285.0, 573.75]],
            "body_axes": "given",
            "orbit": {"radius_km": 6800.0},
            "alpha_deg": [0.0, 0.0, 0.0],
        },
    },
    "dumbbell": {
        "summary": "Two 10 kg masses 5 m either side of the centre (docs/physics.md#two-mass-example), pitched 30 deg",
        "value": {
            "inertia_kg_m2": [1.0, 500.0, 500.0],
            "orbit": {"altitude_km": 500.0},
            "alpha_deg": [0.0, 0.0, 30.0],
            "masses": [
                {"mass_kg": 10.0, "position_m": [5.0, 0.0, 0.0]},
                {"mass_kg": 10.0, "position_m": [-5.0, 0.0, 0.0]},
            ],
        },
    },
}


Vec3Out = list[float]


class PointMassTorqueOut(ResponseModel):
    """Torque on the point-mass body, exact and first-order."""

    count: int = Field(description="Number of point masses (count).")
    total_mass_kg: float = Field(description="Total mass (kg).")
    center_of_mass_m: Vec3Out = Field(description="Centre of mass in the vectors_in axes (m).")
    inertia_tensor_kg_m2: list[list[float]] = Field(
        description="Inertia tensor about the centre of mass, the vectors_in axes (kg m^2)."
    )
    exact_n_m: Vec3Out = Field(
        description="Exact GG torque -sum r_i x mu m_i (R + r_i) / |R + r_i|^3 about the centre of mass, the "
        "vectors_in axes (N m)."
    )
    first_order_n_m: Vec3Out = Field(
        description="First-order formula 3 mu / R^3 c x (J c) with this body's tensor J (N m).")
    approximation_error_n_m: Vec3Out = Field(description="first_order_n_m - exact_n_m (N m).")


class TorqueResponse(ResponseModel):
    conventions: Conventions = Field(description="Conventions used.")
    vectors_in: BodyAxes = vectors_in_field()
    inertia: InertiaOut = Field(description="Principal moments and body axes used.")
    orbit: OrbitOut = Field(description="Orbit used.")
    alpha_rad: Vec3Out = Field(description="Attitude used, 1-2-3 Euler angles of the vectors_in axes (rad).")
    alpha_principal_rad: Vec3Out = Field(
        description="The same attitude as 1-2-3 Euler angles of the principal axes relative to LVLH (rad); equals "
        "alpha_rad when vectors_in is principal."
    )
    radial_unit_vector: Vec3Out = Field(
        description="c = A_B/LVLH [1, 0, 0]: the radial direction in the vectors_in axes (dimensionless)."
    )
    first_order_n_m: Vec3Out = Field(
        description="First-order GG torque 3 mu / R^3 c x (J c) (in principal axes [(Iz-Iy) c2 c3, (Ix-Iz) c1 c3, "
        "(Iy-Ix) c1 c2]), in the vectors_in axes (N m)."
    )
    linearised_n_m: Vec3Out = Field(
        description="Linearised GG torque 3 n^2 [0, (Ix-Iz) alpha_y, (Ix-Iy) alpha_z] (principal angles, about the "
        "principal axes' nominal attitude), in the vectors_in axes (N m)."
    )
    linearisation_error_n_m: Vec3Out = Field(description="linearised_n_m - first_order_n_m (N m).")
    point_masses: PointMassTorqueOut | None = Field(description="Point-mass body results; null without masses.")
    attitude: AttitudeOut | None = Field(
        None, description="The attitude as given in another convention and what it means internally; null unless "
        "the request gave attitude."
    )

