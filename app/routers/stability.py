"""POST /v1/stability: linear stability of the nominal LVLH attitude."""

from typing import Annotated

from fastapi import APIRouter, Body

from core.inertia import k_parameters
from core.linear import analytic_eigenvalues, natural_modes
from core.stability import classify

from ..schemas.errors import ERROR_RESPONSES
from ..schemas.inertia import InertiaOut, core_inertia
from ..schemas.orbit import OrbitOut
from ..schemas.results import Complex, KParameters, ModeOut, conventions
from ..schemas.stability import (
    STABILITY_EXAMPLES,
    ConditionOut,
    ModeVerdicts,
    RegionOut,
    StabilityRequest,
    StabilityResponse,
)

router = APIRouter(prefix="/v1", tags=["stability"])


def stability_response(req, principal, orbit, result, modes, eigenvalues) -> StabilityResponse:
    kx, ky, kz = result.k
    return StabilityResponse(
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


@router.post(
    "/stability",
    operation_id="stability-compute",
    summary="Classify the stability of a design about the LVLH frame.",
    response_model=StabilityResponse,
    responses=ERROR_RESPONSES,
)
async def stability(
    req: Annotated[StabilityRequest, Body(openapi_examples=STABILITY_EXAMPLES)],
) -> StabilityResponse:
    """Verdicts (overall, pitch, roll-yaw), region 1-8, failed conditions, eigenvalues and modes."""
    principal = core_inertia(req.inertia_kg_m2)
    orbit = req.orbit.to_core()
    n = orbit.mean_motion_rad_s
    kx, ky, kz = (float(v) for v in k_parameters(*principal.moments_kg_m2))
    result = classify(kx, ky, kz, req.model)
    modes = natural_modes(kx, ky, kz, n, req.model)
    eigenvalues = analytic_eigenvalues(kx, ky, kz, n, req.model)
    return stability_response(req, principal, orbit, result, modes, eigenvalues)
