"""/v1/stability and /v1/linear-model: requests and responses."""

from typing import Annotated, Literal

from pydantic import Field

from .base import ResponseModel
from .gyrostat import EIGEN_CONDITIONING_DESCRIPTION, DampedModeOut, EigenConditioningOut, WheelDamperIn
from .inertia import InertiaOut, InertiaRequest
from .orbit import CIRCULAR_ORBIT, OrbitIn, OrbitOut
from .results import Complex, Conventions, KParameters, ModeOut

LinearModelName = Literal["gravity_gradient", "torque_free"]
Verdict = Literal["stable", "neutral", "unstable"]


class StabilityRequest(InertiaRequest, WheelDamperIn):
    """A rigid body on a circular orbit, nominally aligned with LVLH; optionally a pitch wheel and a damper."""

    orbit: OrbitIn = Field(description=CIRCULAR_ORBIT)
    model: LinearModelName = Field(
        "gravity_gradient",
        description="Linear model: gravity_gradient (GG torque included) or torque_free (a body following LVLH). "
        "A wheel or a damper needs gravity_gradient.",
    )


LinearModelRequest = StabilityRequest

STABILITY_EXAMPLES = {
    "lagrange": {
        "summary": "Lagrange region (Iz > Iy > Ix), 500 km",
        "value": {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0}},
    },
    "debra_delp": {
        "summary": "DeBra-Delp region (Iy > Ix > Iz, Iy near Ix + Iz), orbit given by its period",
        "value": {"inertia_kg_m2": [100.0, 190.0, 95.0], "orbit": {"period_s": 5400.0}},
    },
    "tensor": {
        "summary": "Full inertia tensor, torque-free model",
        "value": {
            "inertia_kg_m2": [[100.0, 5.0, 0.0], [5.0, 200.0, 0.0], [0.0, 0.0, 250.0]],
            "orbit": {"altitude_km": 700.0},
            "model": "torque_free",
        },
    },
    "pitch_wheel_and_rate_damper": {
        "summary": "Pitch wheel 0.05 N m s and a rate damper: damped modes and settling time",
        "value": {
            "inertia_kg_m2": [100.0, 200.0, 250.0],
            "orbit": {"altitude_km": 500.0},
            "wheel_momentum_n_m_s": [0.0, 0.0, 0.05],
            "damper": {"kind": "rate", "coefficients_n_m_s": [0.05, 0.05, 0.05]},
        },
    },
    "spherical_damper": {
        "summary": "A viscous spherical damper (Jd 5 kg m^2, c 0.02 N m s): 9 states",
        "value": {
            "inertia_kg_m2": [100.0, 200.0, 250.0],
            "orbit": {"altitude_km": 500.0},
            "damper": {"kind": "spherical", "inertia_kg_m2": 5.0, "coefficient_n_m_s": 0.02},
        },
    },
}


class ConditionOut(ResponseModel):
    """One condition for (marginal) stability; it holds when its value is > 0."""

    name: str = Field(description="Identifier: pitch, roll_yaw_product, roll_yaw_sum or roll_yaw_discriminant.")
    expression: str = Field(description="The condition in K parameters.")
    value: float = Field(description="Value of the left-hand side (dimensionless).")
    satisfied: bool = Field(description="Whether the condition holds (beyond the boundary tolerance).")


class ModeVerdicts(ResponseModel):
    pitch: Verdict = Field(description="Verdict of the pitch mode (rotation about the orbit normal, z).")
    roll_yaw: Verdict = Field(description="Verdict of the coupled roll-yaw (x-y) pair.")


class RegionOut(ResponseModel):
    """Where the design lies on the gravity-gradient stability diagram (Kx horizontal, Ky vertical)."""

    id: int | None = Field(description="Region id 1-8 (code, dimensionless); null on a boundary.")
    name: str = Field(description="Region name, e.g. Lagrange, DeBra-Delp; boundary on a boundary.")
    boundaries: list[str] = Field(description="Names of the diagram boundaries the point lies on.")


# The fields of the damped analysis that /v1/stability and /v1/linear-model both report, described once.
RigidModesOut = Annotated[list[ModeOut], Field(
    description="Natural modes of the rigid body: pitch, roll_yaw_fast, roll_yaw_slow; empty with a wheel or a "
    "damper (see damped_modes).")]
WheelUsedOut = Annotated[list[float], Field(description="The wheel used, body axes (N m s); zeros without one.")]
WheelParameterOut = Annotated[float, Field(
    description="h_hat = hz / (n Iz), the wheel's momentum over the body's orbital momentum about the orbit normal "
    "(dimensionless); 0 without a wheel.")]
DamperKindOut = Annotated[Literal["rate", "spherical"] | None, Field(description="The damper used; null without one.")]
AsymptoticallyStableOut = Annotated[bool, Field(
    description="Every eigenvalue strictly in the left half-plane (Re lambda < -1e-9 n): every motion dies out. "
    "False for the undamped body, which is at best marginally stable (verdict stable).")]
SlowestDecayRateOut = Annotated[float, Field(
    description="min over the eigenvalues of -Re lambda (1/s); <= 0 unless asymptotically stable.")]
SettlingTimeOut = Annotated[float | None, Field(
    description="ln(100) / slowest decay rate: every mode down to 1 % (s); null unless asymptotically stable.")]
DampedModesOut = Annotated[list[DampedModeOut], Field(
    description="Every eigenvalue with Im >= 0 and what it means in time (damping_ratio, time_constant_s, "
    "settling_time_s), ordered by decay rate (lowest first, so a growing mode leads) then by frequency (lowest "
    "first); with a wheel or a damper as without.")]
EigenConditioningField = Annotated[EigenConditioningOut | None, Field(
    exclude_if=lambda v: v is None, description=EIGEN_CONDITIONING_DESCRIPTION)]


class StabilityResponse(ResponseModel):
    conventions: Conventions = Field(description="Conventions used.")
    model: LinearModelName = Field(description="Linear model used.")
    inertia: InertiaOut = Field(description="Principal moments and body axes used.")
    orbit: OrbitOut = Field(description="Orbit used.")
    mean_motion_rad_s: float = Field(description="Mean motion n of the orbit, the rate of LVLH (rad/s).")
    k: KParameters = Field(description="K parameters (dimensionless).")
    eigenvalues: list[Complex] = Field(
        description="The eigenvalues of the linear model (rad/s), sorted by real then imaginary part: six, nine "
        "with a spherical damper."
    )
    verdict: Verdict = Field(description="Overall: unstable if any mode is, else neutral if any is, else stable. "
                             "With a damper: from the eigenvalues (unstable if some Re lambda > 1e-9 n; with a stiff "
                             "damper, by the signs of real parts of known accuracy: eigen_conditioning).")
    mode_verdicts: ModeVerdicts = Field(description="Per-mode verdicts.")
    region: RegionOut | None = Field(
        description="Region of the GG stability diagram (a property of Kx, Ky, Kz); null with a pitch wheel, whose "
        "stability the diagram does not describe (region_reason says so; conditions has the gyrostat's)."
    )
    region_reason: str | None = Field(None, description="Why region is null; null when there is a region.")
    conditions: list[ConditionOut] = Field(
        description="The stability conditions of the undamped model and their values; with a pitch wheel the "
        "gyrostat's, in A = Kx + hz / (n Ix) and B = Ky + hz / (n Iy) (docs/physics.md#gyrostat-stability)."
    )
    failed_conditions: list[str] = Field(description="Names of the conditions that do not hold.")
    roll_yaw_divergence: Literal["real", "oscillatory"] | None = Field(
        description="How an unstable roll-yaw pair grows; null if it does not."
    )
    modes: RigidModesOut
    wheel_momentum_n_m_s: WheelUsedOut
    wheel_parameter: WheelParameterOut
    damper_kind: DamperKindOut
    asymptotically_stable: AsymptoticallyStableOut
    slowest_decay_rate_1_s: SlowestDecayRateOut
    settling_time_s: SettlingTimeOut
    damped_modes: DampedModesOut
    eigen_conditioning: EigenConditioningField = None


class EigenvectorOut(ResponseModel):
    """Eigenvector of the state matrix for one eigenvalue (unit 2-norm, phase fixed so the largest
    component is real and positive)."""

    eigenvalue: Complex = Field(description="The eigenvalue this vector belongs to (rad/s).")
    re: list[float] = Field(description="Real parts of the components in state order (dimensionless).")
    im: list[float] = Field(description="Imaginary parts of the components in state order (dimensionless).")


class PolynomialOut(ResponseModel):
    expression: str = Field(description="The polynomial in lambda (rad/s) with its coefficients named.")
    coefficients: list[float] = Field(
        description=(
            "Coefficients, highest power first (the coefficient of lambda^k has unit (rad/s)^(degree - k))."
        )
    )


class PolynomialsOut(ResponseModel):
    roll_yaw: PolynomialOut = Field(description="Quartic of the coupled roll-yaw pair (rad/s).")
    pitch: PolynomialOut = Field(description="Quadratic of pitch (rad/s).")


class LinearModelResponse(ResponseModel):
    conventions: Conventions = Field(description="Conventions used.")
    model: LinearModelName = Field(description="Linear model used.")
    inertia: InertiaOut = Field(description="Principal moments and body axes used.")
    orbit: OrbitOut = Field(description="Orbit used.")
    mean_motion_rad_s: float = Field(description="Mean motion n (rad/s).")
    k: KParameters = Field(description="K parameters (dimensionless).")
    state_names: list[str] = Field(description="State vector x = [alpha_x, alpha_y, alpha_z, alpha_dot_x, ...], "
                                   "then s_x, s_y, s_z with a spherical damper (its rate relative to the body).")
    state_units: list[str] = Field(description="Unit of each state component (rad, rad/s).")
    state_equation: str = Field(description="The equation the state matrix belongs to.")
    state_matrix: list[list[float]] = Field(
        description="6x6 matrix A of x' = A x (9x9 with a spherical damper), row-major (entries in 1/s or 1/s^2)."
    )
    eigenvalues: list[Complex] = Field(description="Eigenvalues of A (rad/s), sorted by real then imaginary part.")
    eigenvectors: list[EigenvectorOut] = Field(description="One eigenvector per eigenvalue, in the same order.")
    characteristic_polynomials: PolynomialsOut = Field(
        description="Characteristic polynomials (rad/s); with a wheel or a damper, det(lambda E - A) of the "
        "roll-yaw and pitch blocks (they stay uncoupled)."
    )
    verdict: Verdict = Field(description="As /v1/stability's verdict.")
    modes: RigidModesOut
    wheel_momentum_n_m_s: WheelUsedOut
    wheel_parameter: WheelParameterOut
    damper_kind: DamperKindOut
    asymptotically_stable: AsymptoticallyStableOut
    slowest_decay_rate_1_s: SlowestDecayRateOut
    settling_time_s: SettlingTimeOut
    damped_modes: DampedModesOut
    eigen_conditioning: EigenConditioningField = None

