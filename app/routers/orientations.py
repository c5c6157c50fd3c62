"""POST /v1/orientations: which way to fly a body, every proper axis assignment classified."""

from typing import Annotated

from fastapi import APIRouter, Body

from core.orientations import orientations

from ..schemas.errors import ERROR_RESPONSES
from ..schemas.orientations import ORIENTATIONS_EXAMPLES, OrientationsRequest, OrientationsResponse, response

router = APIRouter(prefix="/v1", tags=["orientations"])


@router.post(
    "/orientations",
    operation_id="orientations-compute",
    summary="Rank the 24 ways of aligning a body's principal axes with LVLH.",
    response_model=OrientationsResponse,
    responses=ERROR_RESPONSES,
)
async def orientations_route(
    req: Annotated[OrientationsRequest, Body(openapi_examples=ORIENTATIONS_EXAMPLES)],
) -> OrientationsResponse:
    """The 24 proper assignments of principal axes to LVLH axes in 6 groups of 4 sign variants, best first."""
    orbit = req.orbit.to_core()
    result = orientations(req.inertia_kg_m2, orbit.mean_motion_rad_s)
    return response(req, orbit, result)
