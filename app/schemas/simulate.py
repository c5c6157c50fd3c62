"""/v1/simulate: time histories of the attitude motion."""

from typing import Literal

import numpy as np
from pydantic import ConfigDict, Field, model_validator

from core.constants import RTOL_MAX, RTOL_MIN

from .attitude import (
    AttitudeConvention,
    AttitudeIn,
    AttitudeOut,
    BodyAxes,
    alpha_radians,
    body_axes_field,
    check_one_alpha,
    vectors_in_field,
)
from .base import (
    MAX_ANGLE_DEG,
    MAX_ANGLE_RAD,
    MAX_RATE_RAD_S,
    RequestModel,
    ResponseModel,
    add_to_schema,
    at_most_one,
    exactly_one,
    vec3,
)
from .disturbances import MAX_DISTURBANCES, Disturbance
from .gyrostat import DAMPER_DESCRIPTION, MAX_WHEEL_N_M_S, WHEEL_DESCRIPTION, DamperIn
from .inertia import InertiaOut, InertiaRequest
from .magnetics import MAGNETICS_EXAMPLE, MagneticsIn, MagneticsOut, SettlingIn, SettlingOut
from .orbit import OrbitIn, OrbitOut
from .results import Conventions


class DurationIn(RequestModel):
    """How long to simulate: exactly one of orbits or seconds."""

    model_config = ConfigDict(json_schema_extra=lambda schema, cls: add_to_schema(
        schema, oneOf=exactly_one("orbits", "seconds")))
    orbits: float | None = Field(None, gt=0, le=1e6, strict=True, description="Duration in orbital periods (orbits).")
    seconds: float | None = Field(None, gt=0, le=1e12, strict=True, description="Duration (s).")

    @model_validator(mode="after")
    def _exactly_one(self):
        if (self.orbits is None) == (self.seconds is None):
            found = "both" if self.orbits is not None else "neither"
            raise ValueError(f"give exactly one of orbits or seconds; found {found}")
        return self

    def seconds_for(self, period_s: float) -> float:
        return self.seconds if self.seconds is not None else self.orbits * period_s


class InitialIn(RequestModel):
    """State at t = 0 relative to LVLH (zeros by default)."""

    model_config = ConfigDict(json_schema_extra=lambda schema, cls: add_to_schema(
        schema, allOf=[{"not": at_most_one("alpha_rad", "alpha_deg", "attitude")}]))
    alpha_rad: vec3(MAX_ANGLE_RAD) | None = Field(
        None, description="1-2-3 Euler angles of body relative to LVLH at t = 0 (rad); zeros if neither is given."
    )
    alpha_deg: vec3(MAX_ANGLE_DEG) | None = Field(
        None, description="The same angles in degrees (deg); give alpha_rad or alpha_deg, not both."
    )
    attitude: AttitudeIn | None = Field(
        None,
        description=(
            "Instead of alpha_rad / alpha_deg: the initial attitude in another convention (frame lvlh or vvlh; "
            "Euler 1-2-3, 3-2-1, 3-1-3, quaternion scalar first or last, or dcm), converted to the internal "
            "1-2-3 angles and echoed in the response. alpha_dot_rad_s stays the rates of the internal angles."
        ),
    )
    alpha_dot_rad_s: vec3(MAX_RATE_RAD_S) = Field(
        default_factory=lambda: [0.0, 0.0, 0.0],
        description="Rates of the 1-2-3 angles at t = 0 (rad/s); at most GG_MAX_RATE_RAD_S in magnitude.",
    )

    @model_validator(mode="after")
    def _one_alpha(self):
        check_one_alpha(self.alpha_rad, self.alpha_deg, required=False, attitude=self.attitude)
        return self

    def alpha(self) -> np.ndarray:
        if self.attitude is not None:
            return self.attitude.alpha()
        a = alpha_radians(self.alpha_rad, self.alpha_deg)
        return np.zeros(3) if a is None else a


Model = Literal["nonlinear", "linear"]
Torque = Literal["gravity_gradient", "none"]


class SimulateRequest(InertiaRequest):
    """Simulate the attitude motion from an initial state for a duration, sampled evenly."""

    body_axes: BodyAxes = body_axes_field()
    orbit: OrbitIn = Field(
        description="Orbit; circular, or eccentric (perigee_altitude_km + eccentricity) for the nonlinear model."
    )
    initial: InitialIn = Field(default_factory=InitialIn, description="Initial angles and rates (zeros by default).")
    duration: DurationIn = Field(
        default_factory=lambda: DurationIn(orbits=1.0),
        description="Duration, in orbits or seconds (1 orbit by default).",
    )
    samples: int = Field(
        1001, ge=2, le=10**9, strict=True,
        description="Number of evenly spaced samples, t = 0 and the end included (count); at most GG_MAX_SAMPLES.",
    )
    model: Model = Field(
        "nonlinear",
        description="nonlinear (full rigid-body dynamics, first-order GG torque) or linear "
                    "(exact solution of the linear model).",
    )
    torque: Torque = Field("gravity_gradient", description="gravity_gradient, or none (torque-free).")
    rtol: float | None = Field(
        None, ge=RTOL_MIN, le=RTOL_MAX, strict=True,
        description="Integrator tolerance of the nonlinear model in tau = n t units (dimensionless); "
                    "core default if null.",
    )
    wheel_momentum_n_m_s: vec3(MAX_WHEEL_N_M_S) | None = Field(
        None,
        description=WHEEL_DESCRIPTION + " The nonlinear model takes any vector; the linear model needs hx = hy = 0.",
    )
    damper: DamperIn | None = Field(None, description=DAMPER_DESCRIPTION)
    disturbances: list[Disturbance] = Field(
        default_factory=list, max_length=MAX_DISTURBANCES,
        description=(
            f"Disturbance torques (at most {MAX_DISTURBANCES}, count), as /v1/pointing-budget takes them. The "
            "nonlinear model evaluates them at the actual attitude; the linear model at the nominal attitude (their "
            "orbit harmonics, propagated exactly). Circular orbits."
        ),
    )
    attitude_output: AttitudeConvention | None = Field(
        None,
        description=(
            "Also give the attitude in this convention: extra series columns named `<frame>_<representation>_"
            "<component>` (e.g. vvlh_quaternion_scalar_first_q0, lvlh_euler_321_theta1_deg), after the usual ones. "
            "Built from the integrator's quaternion for the nonlinear model, so quaternion output has no "
            "singularity."
        ),
    )
    magnetics: MagneticsIn | None = Field(
        None,
        description="Passive magnetic stabilisation: a permanent magnet and hysteresis rods in the Earth's field "
                    "(docs/magnetics.md); the nonlinear model on circular orbits. No magnet and no rod volume is "
                    "the answer without it.",
    )
    settling: SettlingIn | None = Field(
        None, description="Also report when the motion settles within an angle of the field or of LVLH (settling).")


SIMULATE_EXAMPLES = {
    "libration": {
        "summary": "Lagrange design, 1 deg initial angles, 10 orbits, 2001 samples",
        "value": {
            "inertia_kg_m2": [100.0, 200.0, 250.0],
            "orbit": {"altitude_km": 500.0},
            "initial": {"alpha_deg": [1.0, 1.0, 1.0]},
            "duration": {"orbits": 10},
            "samples": 2001,
        },
    },
    "linear": {
        "summary": "Linear model, pitch offset 5 deg, 1 hour",
        "value": {
            "inertia_kg_m2": [100.0, 200.0, 250.0],
            "orbit": {"period_s": 5677.0},
            "initial": {"alpha_deg": [0.0, 0.0, 5.0], "alpha_dot_rad_s": [0.0, 0.0, 0.0]},
            "duration": {"seconds": 3600},
            "samples": 361,
            "model": "linear",
        },
    },
    "damped_with_disturbance": {
        "summary": "Linear model, rate damper and a constant body torque: settles to the pointing budget's angles",
        "value": {
            "inertia_kg_m2": [100.0, 200.0, 250.0],
            "orbit": {"altitude_km": 500.0},
            "duration": {"orbits": 20},
            "samples": 201,
            "model": "linear",
            "damper": {"kind": "rate", "coefficients_n_m_s": [0.05, 0.05, 0.05]},
            "disturbances": [{"kind": "constant_body", "name": "leak", "torque_n_m": [1e-7, 0.0, 1e-7]}],
        },
    },
    "magnet_and_rods": {
        "summary": "A 3U CubeSat with a magnet and two hysteresis rods under IGRF, 2 orbits, when it settles",
        "value": {
            "inertia_kg_m2": [0.0419, 0.0419, 0.0067],
            "orbit": {"altitude_km": 600.0},
            "initial": {"alpha_deg": [20.0, 30.0, 10.0], "alpha_dot_rad_s": [0.01, -0.01, 0.005]},
            "duration": {"orbits": 2},
            "samples": 201,
            "magnetics": MAGNETICS_EXAMPLE,
            "settling": {"reference": "field", "angle_deg": 10.0},
        },
    },
}

Column = list[float | None]


class SimulateSeries(ResponseModel):
    """Equal-length columns, one entry per sample. null marks a value that is undefined there
    (alpha_dot at the 1-2-3 singularity alpha_y = +-90 deg). With attitude_output, further columns
    `<frame>_<representation>_<component>` follow; with magnetics the field in body axes (`field_body_x_t`, ..)
    and each rod's `rod_<k>_b_t` and `rod_<k>_h_a_m` (units in the response's units)."""

    model_config = ConfigDict(extra="allow")

    time_s: Column = Field(description="Sample times (s).")
    alpha_x_rad: Column = Field(description="1-2-3 Euler angle alpha_x of body relative to LVLH (rad).")
    alpha_y_rad: Column = Field(description="Euler angle alpha_y (rad).")
    alpha_z_rad: Column = Field(description="Euler angle alpha_z (rad).")
    alpha_dot_x_rad_s: Column = Field(description="Rate of alpha_x (rad/s).")
    alpha_dot_y_rad_s: Column = Field(description="Rate of alpha_y (rad/s).")
    alpha_dot_z_rad_s: Column = Field(description="Rate of alpha_z (rad/s).")
    omega_x_rad_s: Column = Field(description="Inertial angular velocity, body x component (rad/s).")
    omega_y_rad_s: Column = Field(description="Inertial angular velocity, body y component (rad/s).")
    omega_z_rad_s: Column = Field(description="Inertial angular velocity, body z component (rad/s).")
    torque_x_n_m: Column = Field(
        description="External torque, body x component (N m): GG plus the disturbances (not the damper's torque); "
        "zeros for torque none without disturbances."
    )
    torque_y_n_m: Column = Field(description="External torque (GG plus disturbances), body y component (N m).")
    torque_z_n_m: Column = Field(description="External torque (GG plus disturbances), body z component (N m).")
    jacobi_j: Column | None = Field(
        None,
        description=(
            "Jacobi integral 1/2 w_r.I w_r + 3/2 n^2 c.I c - 1/2 n^2 o.I o (J); nonlinear model with GG torque "
            "only (absent otherwise). Its drift measures integration error."
        ),
    )


class InitialOut(ResponseModel):
    alpha_rad: list[float] = Field(description="Initial 1-2-3 Euler angles of the vectors_in axes (rad).")
    alpha_dot_rad_s: list[float] = Field(description="Initial Euler angle rates (rad/s).")
    alpha_principal_rad: list[float] | None = Field(
        None, description="With body_axes given: the initial 1-2-3 angles of the principal axes (rad)."
    )
    alpha_dot_principal_rad_s: list[float] | None = Field(
        None, description="With body_axes given: their rates (rad/s)."
    )
    attitude: AttitudeOut | None = Field(
        None, description="The initial attitude as given in another convention; null unless initial.attitude was given."
    )


class AttitudeOutputOut(ResponseModel):
    """The convention of the extra attitude columns."""

    frame: str = Field(description="Reference frame (lvlh or vvlh).")
    representation: str = Field(description="Representation of the columns.")
    unit: str | None = Field(description="Unit of Euler angle columns (rad or deg); null for quaternions and dcm.")
    frame_description: str = Field(description="The frame's axes.")
    columns: list[str] = Field(description="Names of the extra series columns, in order.")


class SimulateDiagnostics(ResponseModel):
    """Integrator counters and accuracy measures. The linear models give method and model (and, about
    the eccentric pitch libration, the reference_* fields); the nonlinear integrator gives the
    counters. A field a model does not give is absent, not null."""

    method: str = Field(description="How the history was computed (the integrator or the matrix exponential).")
    model: str | None = Field(None, description="The linear model solved (linear models only).")
    rtol: float | None = Field(None, description="Relative tolerance (dimensionless).")
    atol: float | None = Field(None, description="Absolute tolerance on the scaled state (dimensionless).")
    nfev: int | None = Field(None, description="Right-hand-side evaluations (count).")
    steps: int | None = Field(None, description="Accepted steps (count).")
    rejected_steps: int | None = Field(None, description="Rejected steps (count).")
    samples_reached: int | None = Field(None, description="Samples computed before the integrator stopped (count).")
    quaternion_projection_max: float | None = Field(
        None, description="Largest quaternion norm defect removed by projection (dimensionless).")
    eccentricity: float | None = Field(None, description="Orbit eccentricity (dimensionless).")
    integrator_status: int | None = Field(None, description="0 finished, -1 failure (code).")
    jacobi_relative_drift: float | None = Field(
        None, description="max |J - J0| / max |J| (dimensionless); null where J is not conserved.")
    euler_singular_samples: int | None = Field(
        None, description="Samples near the Euler 1-2-3 singularity (count).")
    quaternion_norm_error: float | None = Field(None, description="max | |q| - 1 | over the samples (dimensionless).")
    reference_alpha_dot0: float | None = Field(
        None, description="Eccentric linear model about the periodic pitch libration: its d alpha / d nu at "
                          "perigee (rad/rad, dimensionless).")
    reference_amplitude_rad: float | None = Field(
        None, description="Eccentric linear model: amplitude of the periodic pitch libration (rad).")
    reference_max_multiplier_pitch: float | None = Field(
        None, description="Eccentric linear model: largest |Floquet multiplier| of pitch about it (dimensionless).")
    states: int | None = Field(
        None, description="Linear model with a wheel, damper or disturbances: states of the state matrix (count).")
    disturbance_harmonics: list[int] | None = Field(
        None, description="Linear model: the orbit harmonics k of the disturbance forcing, 0 for constants (count).")
    disturbances: str | None = Field(None, description="Linear model: how the disturbance torques were evaluated.")
    jacobi_decrease: float | None = Field(
        None, description="Nonlinear, with a damper: J(0) - J(end), the energy the damper took (J).")
    jacobi_relative_decrease: float | None = Field(
        None, description="Nonlinear, with a damper: (J(0) - J(end)) / max |J| (dimensionless).")
    jacobi_max_rise: float | None = Field(
        None, description="Nonlinear, with a damper: the largest rise of J between samples (J); integration error.")
    jacobi_monotone: bool | None = Field(
        None, description="Nonlinear, with a damper: J never rose by more than the integration error allows.")


class SimulateResponse(ResponseModel):
    conventions: Conventions = Field(description="Conventions used.")
    vectors_in: BodyAxes = vectors_in_field()
    model: Model = Field(description="Model used.")
    torque: Torque = Field(description="External torque used.")
    inertia: InertiaOut = Field(description="Principal moments and body axes used.")
    orbit: OrbitOut = Field(description="Orbit used.")
    initial: InitialOut = Field(description="Initial state used, in rad and rad/s.")
    duration_s: float = Field(description="Requested duration (s).")
    duration_orbits: float = Field(description="Requested duration in orbital periods (orbits).")
    samples: int = Field(
        description="Number of samples returned (count); fewer than requested if the integrator stopped.")
    success: bool = Field(description="False when the integrator stopped early; series then holds the samples reached.")
    status: int = Field(description="0 finished, -1 integrator failure (code).")
    message: str = Field(description="The integrator's message.")
    diagnostics: SimulateDiagnostics = Field(description="Integrator counters and accuracy measures.")
    units: dict[str, str] = Field(description="Unit of each series column (s, rad, rad/s, N m, J).")
    series: SimulateSeries = Field(description="The time history as equal-length columns.")
    attitude_output: AttitudeOutputOut | None = Field(
        None, description="The convention of the extra attitude columns; null unless attitude_output was given."
    )
    magnetics: MagneticsOut | None = Field(
        None, description="With an active magnetics block: the field, the magnet and each rod's apparent loop "
                          "used, and the columns added; absent otherwise.")
    settling: SettlingOut | None = Field(None, description="With settling given: when the motion settled; absent "
                                                           "otherwise.")
