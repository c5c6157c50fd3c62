"""POST /v1/robustness: how far a design is from losing its verdict."""

import math
from typing import Annotated

from fastapi import APIRouter, Body, Request

from core.inertia import k_parameters
from core.robustness import (
    RobustnessReport,
    bounded_initial_angles,
    inertia_tolerance,
    k_plane_margins,
    pitch_linear_validity,
    roll_yaw_or_note,
    roll_yaw_oscillates,
)
from core.stability import classify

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
    kx, ky, kz = (float(v) for v in k_parameters(*m))
    planned = 0
    if req.simulate:
        roll_yaw = roll_yaw_oscillates(m, orbit)
        req.check_limits(request.app.state.settings, pitch=kz > 0, roll_yaw=roll_yaw)
        planned = req.planned_runs(pitch=kz > 0, roll_yaw=roll_yaw)

    def work() -> RobustnessResponse:
        result = classify(kx, ky, kz)
        margins = k_plane_margins(kx, ky, kz)
        tolerance = inertia_tolerance(m)
        bounded = pitch = note = ry = ry_note = None
        if req.simulate:
            bounded = bounded_initial_angles(
                m, orbit, threshold_rad=math.radians(req.threshold_deg), orbits=req.orbits,
                angle_tol_rad=math.radians(req.angle_tol_deg), axes=tuple(req.axes),
            )
            if kz > 0:
                pitch = pitch_linear_validity(m, orbit, rel_error=req.rel_error)
            else:
                note = f"pitch does not oscillate (Kz = {kz:.6g} <= 0): no pitch frequency to compare"
            ry, ry_note = roll_yaw_or_note(m, orbit, rel_error=req.rel_error)
        report = RobustnessReport(m, margins, tolerance, bounded, pitch, note, ry, ry_note)
        return response(req, principal, orbit, report, result, planned)

    return await run_heavy(request, work)
