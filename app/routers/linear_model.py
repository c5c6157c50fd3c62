"""POST /v1/linear-model: state matrix, eigen-decomposition and characteristic polynomials."""

from typing import Annotated

from fastapi import APIRouter, Body

from core.linear import STATE_NAMES, STATE_UNITS, linear_model

from ..schemas.common import ERROR_RESPONSES, core_inertia
from ..schemas.stability import STABILITY_EXAMPLES, LinearModelRequest, LinearModelResponse
from . import eccentric

router = APIRouter(prefix="/v1", tags=["linear-model"])


@router.post("/linear-model", operation_id="linear-model-compute", response_model=LinearModelResponse,
             responses=ERROR_RESPONSES)
async def linear_model_route(
    req: Annotated[LinearModelRequest, Body(openapi_examples=STABILITY_EXAMPLES)],
) -> LinearModelResponse:
    """The 6x6 state matrix of the linearised motion about LVLH, its eigenvalues and eigenvectors.

    On an eccentric orbit (eccentricity with perigee_altitude_km): the periodic 6x6 A(nu) of the motion
    linearised about the periodic pitch libration, sampled over one orbit, its monodromy matrix and Floquet
    multipliers (model eccentric_periodic_pitch; fields as /v1/eccentric documents them).
    """
    principal = core_inertia(req.inertia_kg_m2)
    orbit = req.orbit.to_core(allow_eccentric=True)
    if not orbit.is_circular:  # linearised about the periodic pitch libration (issue 17)
        return eccentric.linear_model_response(req, principal, orbit)
    lm = linear_model(principal.moments_kg_m2, orbit.mean_motion_rad_s, req.model)
    return LinearModelResponse.build(req, principal, orbit, lm, STATE_NAMES, STATE_UNITS)
