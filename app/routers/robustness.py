"""POST /v1/robustness: how far a design is from losing its verdict."""

import math
from typing import Annotated

from fastapi import APIRouter, Body, Request

from core.body.inertia import k_parameters
from core.stability.linear_validity import roll_yaw_oscillates
from core.stability.robustness import robustness

from ..compute import run_heavy
from ..schemas.errors import HEAVY_RESPONSES
from ..schemas.inertia import core_inertia
from ..schemas.robustness import ROBUSTNESS_EXAMPLES, RobustnessRequest, RobustnessResponse, response

router = APIRouter(prefix="/v1", tags=["robustness"])


@router.post("/robustness", operation_id="robustness-compute", response_model=RobustnessResponse,
             responses=HEAVY_RESPONSES)
async def robustness_route(
    req: Annotated[RobustnessRequest, Body(openapi_examples=ROBUSTNESS_EXAMPLES)], request: Request
) -> RobustnessResponse:
    """K-plane distances to each boundary, the tolerance eps on the moments, and (simulate) bounded-motion angles."""
    principal = core_inertia(req.inertia_kg_m2)
    orbit = req.orbit.to_core()
    m = principal.moments_kg_m2
    kz = float(k_parameters(*m)[2])
    planned = 0
    if req.simulate:
        roll_yaw = roll_yaw_oscillates(m, orbit)
        req.check_limits(request.app.state.settings, pitch=kz > 0, roll_yaw=roll_yaw)
        planned = req.planned_runs(pitch=kz > 0, roll_yaw=roll_yaw)

    def work() -> RobustnessResponse:
        report = robustness(
            m, orbit, simulate=req.simulate, threshold_rad=math.radians(req.threshold_deg), orbits=req.orbits,
            angle_tol_rad=math.radians(req.angle_tol_deg), axes=req.axes, rel_error=req.rel_error,
        )
        return response(req, principal, orbit, report, planned)

    return await run_heavy(request, work)
