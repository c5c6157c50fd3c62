"""POST /v1/stability: linear stability of the nominal LVLH attitude."""

from typing import Annotated

from fastapi import APIRouter, Body

from core.inertia import k_parameters
from core.linear import analytic_eigenvalues, natural_modes
from core.stability import classify

from ..schemas.errors import ERROR_RESPONSES
from ..schemas.inertia import core_inertia
from ..schemas.stability import STABILITY_EXAMPLES, StabilityRequest, StabilityResponse

router = APIRouter(prefix="/v1", tags=["stability"])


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
    return StabilityResponse.build(req, principal, orbit, result, modes, eigenvalues)
