"""POST /v1/mass-properties: total mass, centre of mass and inertia tensor of a body built from parts."""

from typing import Annotated

from fastapi import APIRouter, Body

from ..schemas.errors import ERROR_RESPONSES
from ..schemas.mass_properties import (
    MASS_PROPERTIES_EXAMPLES,
    MassPropertiesRequest,
    MassPropertiesResponse,
    mass_properties_out,
)

router = APIRouter(prefix="/v1", tags=["mass-properties"])


@router.post(
    "/mass-properties",
    operation_id="mass-properties-compute",
    summary="Compute the mass, centre of mass and inertia of a body made of parts.",
    response_model=MassPropertiesResponse,
    responses=ERROR_RESPONSES,
)
async def mass_properties_route(
    req: Annotated[MassPropertiesRequest, Body(openapi_examples=MASS_PROPERTIES_EXAMPLES)],
) -> MassPropertiesResponse:
    """Parts (point, box, cylinder, rod) -> mass, centre of mass, tensor about it (parallel-axis theorem), principal axes."""
    return mass_properties_out(req.properties)
