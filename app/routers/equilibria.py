"""POST /v1/equilibria: every attitude a gyrostat can hold fixed in LVLH, each with its linear verdict."""

from typing import Annotated

from fastapi import APIRouter, Body, Request

from core.equilibria import equilibria

from ..compute import run_heavy
from ..schemas.errors import HEAVY_RESPONSES
from ..schemas.inertia import core_inertia
from ..schemas.gyrostat import EQUILIBRIA_EXAMPLES, EquilibriaRequest, EquilibriaResponse, equilibria_response

router = APIRouter(prefix="/v1", tags=["gyrostat"])


@router.post("/equilibria", operation_id="equilibria-compute", response_model=EquilibriaResponse,
             responses=HEAVY_RESPONSES)
async def equilibria_route(
    req: Annotated[EquilibriaRequest, Body(openapi_examples=EQUILIBRIA_EXAMPLES)], request: Request
) -> EquilibriaResponse:
    """Every relative equilibrium (quaternion, 1-2-3 angles), found by homotopy continuation over all 64 paths."""
    orbit = req.orbit.to_core()
    principal = core_inertia(req.inertia_kg_m2)
    damper = None if req.damper is None else req.damper.to_core()

    def work() -> EquilibriaResponse:
        result = equilibria(principal.moments_kg_m2, orbit.mean_motion_rad_s, req.wheel_momentum_n_m_s, damper)
        return equilibria_response(req, principal, orbit, result)

    return await run_heavy(request, work)
