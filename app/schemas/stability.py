"""/v1/stability and /v1/linear-model: requests and responses."""

from typing import Literal

import numpy as np
from pydantic import Field

from .common import (
    Complex,
    Conventions,
    InertiaOut,
    InertiaRequest,
    KParameters,
    ModeOut,
    OrbitIn,
    OrbitOut,
    ResponseModel,
    conventions,
)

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

    @classmethod
    def build(cls, req, principal, orbit, result, modes, eigenvalues) -> "StabilityResponse":
        kx, ky, kz = result.k
        return cls(
            conventions=conventions(),
            model=result.model,
            inertia=InertiaOut.from_core(principal, req.inertia_kg_m2),
            orbit=OrbitOut.from_core(orbit),
            mean_motion_rad_s=orbit.mean_motion_rad_s,
            k=KParameters(kx=kx, ky=ky, kz=kz),
            eigenvalues=[Complex.of(z) for z in eigenvalues],
            verdict=result.verdict,
            mode_verdicts=ModeVerdicts(pitch=result.pitch, roll_yaw=result.roll_yaw),
            region=RegionOut(id=result.region_id, name=result.region_name, boundaries=list(result.boundaries)),
            conditions=[
                ConditionOut(name=c.name, expression=c.expression, value=c.value, satisfied=c.satisfied)
                for c in result.conditions
            ],
            failed_conditions=list(result.failed),
            roll_yaw_divergence=result.roll_yaw_divergence,
            modes=[ModeOut.from_core(m) for m in modes],
        )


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

    @classmethod
    def build(cls, req, principal, orbit, lm, state_names, state_units) -> "LinearModelResponse":
        kx, ky, kz = lm.k
        gg = lm.model == "gravity_gradient"
        vec = np.asarray(lm.eigenvectors)
        return cls(
            conventions=conventions(),
            model=lm.model,
            inertia=InertiaOut.from_core(principal, req.inertia_kg_m2),
            orbit=OrbitOut.from_core(orbit),
            mean_motion_rad_s=lm.mean_motion_rad_s,
            k=KParameters(kx=kx, ky=ky, kz=kz),
            state_names=list(state_names),
            state_units=list(state_units),
            state_equation="x' = A x, x = [alpha_x, alpha_y, alpha_z, alpha_dot_x, alpha_dot_y, alpha_dot_z]",
            state_matrix=np.asarray(lm.state_matrix, dtype=float).tolist(),
            eigenvalues=[Complex.of(z) for z in lm.eigenvalues],
            eigenvectors=[
                EigenvectorOut(
                    eigenvalue=Complex.of(lm.eigenvalues[j]),
                    re=(vec[:, j].real + 0.0).tolist(),
                    im=(vec[:, j].imag + 0.0).tolist(),
                )
                for j in range(vec.shape[1])
            ],
            characteristic_polynomials=PolynomialsOut(
                roll_yaw=PolynomialOut(
                    expression=(
                        "lambda^4 + n^2 (1 + 3Ky + KxKy) lambda^2 + 4 n^4 KxKy" if gg
                        else "lambda^4 + n^2 (1 + KxKy) lambda^2 + n^4 KxKy"
                    ),
                    coefficients=[float(c) for c in lm.polynomials.roll_yaw],
                ),
                pitch=PolynomialOut(
                    expression="lambda^2 + 3 n^2 Kz" if gg else "lambda^2",
                    coefficients=[float(c) for c in lm.polynomials.pitch],
                ),
            ),
            modes=[ModeOut.from_core(m) for m in lm.modes],
        )
