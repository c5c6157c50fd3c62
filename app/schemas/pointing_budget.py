"""The /v1/pointing-budget request and response models (the disturbance items are app.schemas.disturbances)."""

from pydantic import Field, model_validator

from .attitude import BodyAxes, vectors_in_field
from .base import RequestModel, ResponseModel, vec3
from .disturbances import MAX_DISTURBANCES, MAX_NONLINEAR_ORBITS, Disturbance
from .gyrostat import WheelDamperIn
from .inertia import InertiaOut, InertiaRequest
from .orbit import OrbitIn, OrbitOut
from .pointing_statistics import StatisticsIn, StatisticsOut


class NonlinearCheckIn(RequestModel):
    orbits: int = Field(8, ge=1, le=MAX_NONLINEAR_ORBITS, strict=True,
                        description=f"Orbits to integrate (count), at most {MAX_NONLINEAR_ORBITS}.")


class PointingBudgetRequest(InertiaRequest, WheelDamperIn):
    """A design (with a pitch wheel and a damper if it has them), an orbit and disturbances: the steady pointing
    error of the linear model."""

    body_axes: BodyAxes = Field(
        "principal",
        description="principal (default) or given: with given, for a tensor or a mass model, every body-axis vector "
        "of the request (disturbance torques, dipoles, plates, wheel, rate damper coefficients) is in the given "
        "(structure) axes, and every torque and angle of the answer too: the angles are then the small rotation of "
        "the given axes from their nominal attitude (vectors_in; docs/physics.md#structure-axes). A rate damper must "
        "be diagonal about the principal axes too. The nonlinear check needs principal.")
    orbit: OrbitIn = Field(
        description="Orbit; circular, or eccentric (perigee_altitude_km): then eccentricity is a source.")
    disturbances: list[Disturbance] = Field(
        default_factory=list, max_length=MAX_DISTURBANCES,
        description=f"Disturbance torques (at most {MAX_DISTURBANCES}, count), each with a kind.",
    )
    rate_damping_n_m_s: vec3(1e12) | None = Field(
        None, json_schema_extra={"deprecated": True},
        description="Deprecated alias of damper {kind: rate, coefficients_n_m_s: D}, the damper shape every endpoint "
        "takes: rate damper D per body axis, torque -D omega_rel (N m s), each >= 0; give one of the two.")
    nonlinear_check: NonlinearCheckIn | None = Field(
        None, description="Also integrate the nonlinear dynamics (circular orbits) and report its steady peaks.")
    statistics: StatisticsIn | None = Field(
        None, description="Also the budget the ECSS way: error indices (APE, MPE, RPE, PDE) at a probability under a "
        "statistical interpretation, per source and in total, with requirements, a line of sight and a Monte Carlo "
        "(docs/pointing.md#statistics). Null: the answer has no statistics.")

    @model_validator(mode="after")
    def _damping_nonnegative(self):
        if self.rate_damping_n_m_s is not None and any(d < 0 for d in self.rate_damping_n_m_s):
            raise ValueError("rate_damping_n_m_s must be >= 0 on every axis")
        if self.rate_damping_n_m_s is not None and self.damper is not None:
            raise ValueError("give the damper once: expected rate_damping_n_m_s or damper, found both")
        return self


POINTING_BUDGET_EXAMPLES = {
    "smallsat_500km": {
        "summary": "Boom satellite at 500 km: aerodynamic offset, residual dipole, a constant torque",
        "value": {
            "inertia_kg_m2": [100.0, 200.0, 250.0],
            "orbit": {"altitude_km": 500.0},
            "disturbances": [
                {"kind": "aerodynamic", "name": "drag", "density_kg_m3": 1e-12,
                 "projected_areas_m2": [0.5, 1.0, 0.5], "cp_offset_m": [0.05, 0.0, 0.02]},
                {"kind": "magnetic_dipole", "name": "electronics", "dipole_a_m2": [0.0, 0.0, 0.05],
                 "inclination_deg": 97.4},
                {"kind": "magnetic_dipole", "name": "payload (IGRF)", "dipole_a_m2": [0.02, 0.0, 0.0],
                 "inclination_deg": 97.4, "field": "igrf", "epoch": "2024-03-20T06:00"},
                {"kind": "constant_body", "name": "thruster leak", "torque_n_m": [0.0, 0.0, 1e-7]},
            ],
        },
    },
    "msis_and_nonlinear_check": {
        "summary": "NRLMSIS density from solar activity, a rate damper and the nonlinear check",
        "value": {
            "inertia_kg_m2": [100.0, 200.0, 250.0],
            "orbit": {"altitude_km": 450.0},
            "disturbances": [
                {"kind": "aerodynamic", "atmosphere": {"f107_sfu": 180.0, "f107a_sfu": 160.0, "ap": 10.0},
                 "plates": [{"area_m2": 1.0, "normal": [0.0, 1.0, 0.0], "center_m": [0.1, 0.0, 0.0]}]},
                {"kind": "harmonic_lvlh", "harmonic": 2, "cos_n_m": [1e-7, 0.0, 0.0], "sin_n_m": [0.0, 0.0, 5e-8]},
            ],
            "damper": {"kind": "rate", "coefficients_n_m_s": [0.1, 0.2, 0.25]},
            "nonlinear_check": {"orbits": 4},
        },
    },
    "pitch_wheel_and_spherical_damper": {
        "summary": "A pitch wheel and a viscous spherical damper: the gyrostat's budget, then the nonlinear check",
        "value": {
            "inertia_kg_m2": [100.0, 200.0, 250.0],
            "orbit": {"altitude_km": 500.0},
            "wheel_momentum_n_m_s": [0.0, 0.0, 0.05],
            "damper": {"kind": "spherical", "inertia_kg_m2": 5.0, "coefficient_n_m_s": 0.02},
            "disturbances": [{"kind": "constant_body", "name": "leak", "torque_n_m": [5e-8, 0.0, 1e-7]},
                             {"kind": "harmonic_body", "harmonic": 1, "cos_n_m": [0.0, 5e-8, 0.0],
                              "sin_n_m": [0.0, 0.0, 0.0]}],
            "nonlinear_check": {"orbits": 4},
        },
    },
    "ecss_statistics": {
        "summary": "The ECSS budget: APE and RPE at 99.73 %, a scaled drag, a dipole and torque noise, a line of sight",
        "value": {
            "inertia_kg_m2": [4.0, 8.0, 10.0],
            "orbit": {"altitude_km": 600.0},
            "damper": {"kind": "rate", "coefficients_n_m_s": [0.002, 0.004, 0.005]},
            "disturbances": [
                {"kind": "aerodynamic", "name": "drag", "density_kg_m3": 2e-13,
                 "projected_areas_m2": [0.12, 0.24, 0.24], "cp_offset_m": [0.0, 0.0, 0.005],
                 "scale": {"kind": "uniform", "low": 0.3, "high": 3.0}},
                {"kind": "magnetic_dipole", "name": "residual dipole", "dipole_a_m2": [0.0005, 0.0, 0.001],
                 "inclination_deg": 97.8},
                {"kind": "random_body", "name": "torque noise", "psd_n2_m2_per_hz": [1e-13, 1e-13, 1e-13]},
            ],
            "statistics": {"indices": [{"index": "ape"}, {"index": "rpe", "window_s": 60.0}], "probability": 0.9973,
                           "line_of_sight": [1.0, 0.0, 0.0], "requirements_deg": {"ape": [0.5, 0.5, 0.5]}},
        },
    },
    "eccentric": {
        "summary": "Eccentricity 0.01 as its own source line (forced pitch 2e / (3 Kz - 1))",
        "value": {"inertia_kg_m2": [100.0, 200.0, 250.0],
                  "orbit": {"perigee_altitude_km": 500.0, "eccentricity": 0.01}},
    },
}


# --- response ----------------------------------------------------------------------------------


Vec = list[float | None]


class HarmonicOut(ResponseModel):
    """One orbit harmonic of a source: torque in, angles out; angle = cos_rad cos(k n t) + sin_rad sin(k n t)."""

    harmonic: int = Field(description="k (count); 0 is the constant (static) part.")
    frequency_rad_s: float = Field(description="k n (rad/s).")
    torque_cos_n_m: list[float] = Field(description="Torque multiplying cos(k n t), nominal attitude, body axes (N m).")
    torque_sin_n_m: list[float] = Field(description="Torque multiplying sin(k n t) (N m).")
    cos_rad: Vec = Field(description="Angle alpha_x, y, z multiplying cos(k n t) (rad); null if unbounded.")
    sin_rad: Vec = Field(description="Angle multiplying sin(k n t) (rad); null if unbounded.")
    amplitude_rad: Vec = Field(description="Amplitude per axis sqrt(cos^2 + sin^2) (rad).")
    amplitude_deg: Vec = Field(description="The same in degrees (deg).")



class SourceOut(ResponseModel):
    """Steady periodic response of the linear model to one source, or to all (total)."""

    name: str = Field(description="The source's name; total for the sum.")
    kind: str = Field(description="Disturbance kind, eccentricity, or total.")
    bounded: bool = Field(description="False where a mode is forced at its own frequency, a static stiffness is "
                                      "zero, or a mode diverges; the angles are then null.")
    reason: str | None = Field(description="Why the response is unbounded; null when bounded.")
    resonant_mode: str | None = Field(description="pitch, roll_yaw_fast or roll_yaw_slow when unbounded; else null.")
    static_rad: Vec = Field(description="Constant part of alpha_x, y, z (rad).")
    peak_rad: Vec = Field(description="Largest |alpha_i| over an orbit, per axis (rad).")
    peak_deg: Vec = Field(description="The same in degrees (deg).")
    rms_rad: Vec = Field(description="RMS of alpha_i over an orbit, per axis (rad).")
    rms_deg: Vec = Field(description="The same in degrees (deg).")
    max_angle_rad: float | None = Field(
        description="Largest small-angle rotation |alpha| from the nominal attitude (rad).")
    max_angle_deg: float | None = Field(description="The same in degrees (deg).")
    max_tilt_rad: float | None = Field(
        description="Largest tilt of the body x axis (nominally radial) off the local vertical, sqrt(alpha_y^2 + "
        "alpha_z^2): what a nadir- or zenith-pointing payload on that axis sees; a turn about the vertical "
        "itself (alpha_x) does not tilt it (rad).")
    max_tilt_deg: float | None = Field(description="The same in degrees (deg).")
    harmonics: list[HarmonicOut] = Field(description="Static part (k = 0) and each orbit harmonic, k ascending.")



class NonlinearCheckOut(ResponseModel):
    """The nonlinear simulation with the same disturbances beside the linear total."""

    orbits: int = Field(description="Orbits integrated (count).")
    damped: bool = Field(description="True when the damper damps every axis (a rate damper on all three, or a "
                                     "spherical damper with c > 0): the motion settles.")
    window: str = Field(description="last orbit (damped: settled) or whole run (undamped: the bounded envelope).")
    success: bool = Field(description="The integrator reached the end.")
    message: str = Field(description="The integrator's message.")
    method: str = Field(description="How it was integrated.")
    peak_rad: Vec = Field(description="Largest |alpha_i| over the window, 1-2-3 angles (rad); null if stopped.")
    peak_deg: Vec = Field(description="The same in degrees (deg).")
    rms_rad: Vec = Field(description="RMS of alpha_i over the window (rad).")
    max_angle_rad: float | None = Field(description="Largest rotation from LVLH over the window, 2 acos|q0| (rad).")
    linear_peak_rad: Vec = Field(description="The linear budget's total peak per axis (rad), for comparison.")
    linear_max_angle_rad: float | None = Field(description="The linear budget's largest angle (rad).")
    nfev: int = Field(description="Right-hand-side evaluations (count).")


class PointingBudgetResponse(ResponseModel):
    """Per-source and total steady pointing error of the linear model."""

    inertia: InertiaOut = Field(description="Principal moments and body axes used.")
    orbit: OrbitOut = Field(description="Orbit used.")
    vectors_in: BodyAxes = vectors_in_field()
    model: str = Field(
        description="The linear model the budget used (rigid body, or gyrostat with its wheel and damper)."
    )
    mean_motion_rad_s: float = Field(description="n (rad/s).")
    superposition: str = Field(description="How the sources combine.")
    notes: list[str] = Field(description="What the computation assumed.")
    sources: list[SourceOut] = Field(description="One entry per disturbance, then eccentricity if the orbit has it.")
    total: SourceOut = Field(description="All sources together (superposition).")
    nonlinear_check: NonlinearCheckOut | None = Field(description="The nonlinear check; null unless asked for.")
    statistics: StatisticsOut | None = Field(
        None, description="The ECSS indices; present only when the request has statistics.")
