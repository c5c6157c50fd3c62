"""POST /v1/linear-model: state matrix, eigen-decomposition and characteristic polynomials."""

from typing import Annotated

from fastapi import APIRouter, Body

from core.linear import STATE_NAMES, STATE_UNITS, linear_model

from ..schemas.errors import ERROR_RESPONSES
from ..schemas.inertia import core_inertia
from ..schemas.stability import STABILITY_EXAMPLES, LinearModelRequest, LinearModelResponse

router = APIRouter(prefix="/v1", tags=["linear-model"])


@router.post(
    "/linear-model",
    operation_id="linear-model-compute",
    summary="Build the linearised state matrix with its eigenvalues and eigenvectors.",
    response_model=LinearModelResponse,
    responses=ERROR_RESPONSES,
)
async def linear_model_route(
    req: Annotated[LinearModelRequest, Body(openapi_examples=STABILITY_EXAMPLES)],
) -> LinearModelResponse:
    """The 6x6 state matrix of the linearised motion about LVLH, its eigenvalues and eigenvectors."""
    principal = core_inertia(req.inertia_kg_m2)
    orbit = req.orbit.to_core()
    lm = linear_model(principal.moments_kg_m2, orbit.mean_motion_rad_s, req.model)
    return LinearModelResponse.build(req, principal, orbit, lm, STATE_NAMES, STATE_UNITS)
