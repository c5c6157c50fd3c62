"""/v1/stability and /v1/linear-model: requests and responses."""

from typing import Literal

from pydantic import Field

from .base import ResponseModel
from .inertia import InertiaOut, InertiaRequest
from .orbit import OrbitIn, OrbitOut
from .results import Complex, Conventions, KParameters, ModeOut

LinearModelName = Literal["gravity_gradient", "torque_free"]
Verdict = Literal["stable", "neutral", "unstable"]


class StabilityRequest(InertiaRequest):
    """A rigid body on a circular orbit, nominally aligned with LVLH."""

    orbit: OrbitIn = Field(description="Circular orbit; exactly one of altitude_km, radius_km, period_s, mean_motion_rad_s.")
    model: LinearModelName = Field(
        "gravity_gradient",
        description="Linear model: gravity_gradient (GG torque included) or torque_free (a body following LVLH).",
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


class StabilityResponse(ResponseModel):
    conventions: Conventions = Field(description="Conventions used.")
    model: LinearModelName = Field(description="Linear model used.")
    inertia: InertiaOut = Field(description="Principal moments and body axes used.")
    orbit: OrbitOut = Field(description="Orbit used.")
    mean_motion_rad_s: float = Field(description="Mean motion n of the orbit, the rate of LVLH (rad/s).")
    k: KParameters = Field(description="K parameters (dimensionless).")
    eigenvalues: list[Complex] = Field(
        description="The six eigenvalues of the linear model (rad/s), sorted by real then imaginary part."
    )
    verdict: Verdict = Field(description="Overall: unstable if any mode is, else neutral if any is, else stable.")
    mode_verdicts: ModeVerdicts = Field(description="Per-mode verdicts.")
    region: RegionOut = Field(description="Region of the GG stability diagram (a property of Kx, Ky, Kz).")
    conditions: list[ConditionOut] = Field(description="The stability conditions of the model and their values.")
    failed_conditions: list[str] = Field(description="Names of the conditions that do not hold.")
    roll_yaw_divergence: Literal["real", "oscillatory"] | None = Field(
        description="How an unstable roll-yaw pair grows; null if it does not."
    )
    modes: list[ModeOut] = Field(description="Natural modes: pitch, roll_yaw_fast, roll_yaw_slow.")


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
    state_names: list[str] = Field(description="State vector x = [alpha_x, alpha_y, alpha_z, alpha_dot_x, ...].")
    state_units: list[str] = Field(description="Unit of each state component (rad, rad/s).")
    state_equation: str = Field(description="The equation the state matrix belongs to.")
    state_matrix: list[list[float]] = Field(
        description="6x6 matrix A of x' = A x, row-major (entries in 1/s or 1/s^2)."
    )
    eigenvalues: list[Complex] = Field(description="Eigenvalues of A (rad/s), sorted by real then imaginary part.")
    eigenvectors: list[EigenvectorOut] = Field(description="One eigenvector per eigenvalue, in the same order.")
    characteristic_polynomials: PolynomialsOut = Field(description="Characteristic polynomials (rad/s).")
    modes: list[ModeOut] = Field(description="Natural modes: pitch, roll_yaw_fast, roll_yaw_slow.")
