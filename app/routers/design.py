"""POST /v1/design/boom-length: the classic bus + boom + tip mass design question."""

from typing import Annotated

from fastapi import APIRouter, Body, Request

from core.errors import MassModelError
from core.mass_models import boom_length_for_target

from ..compute import run_heavy
from ..errors import RequestError
from ..schemas.errors import HEAVY_RESPONSES
from ..schemas.mass_properties import BOOM_EXAMPLES, BoomLengthRequest, BoomLengthResponse, boom_out

router = APIRouter(prefix="/v1/design", tags=["design"])


@router.post(
    "/boom-length",
    operation_id="design-boom-length",
    summary="Find the shortest boom that meets a target pitch period or stability margin.",
    response_model=BoomLengthResponse,
    responses=HEAVY_RESPONSES,
)
async def boom_length_route(
    req: Annotated[BoomLengthRequest, Body(openapi_examples=BOOM_EXAMPLES)], request: Request
) -> BoomLengthResponse:
    """The shortest boom that gives a target pitch period or stability margin, and the design it gives."""
    orbit = req.orbit.to_core()

    def work() -> BoomLengthResponse:
        try:
            design = boom_length_for_target(
                req.bus_mass_kg, req.bus_size_m, req.boom_mass_per_length_kg_m, req.tip_mass_kg,
                orbit.mean_motion_rad_s, target_pitch_period_s=req.target_pitch_period_s,
                target_margin=req.target_stability_margin, boom_axis=req.boom_axis, max_length_m=req.max_length_m,
                xtol_m=req.xtol_m,
            )
        except MassModelError as e:  # an unreachable target: name the target, not the parts
            target = "target_pitch_period_s" if req.target_pitch_period_s is not None else "target_stability_margin"
            raise RequestError(str(e), field=target) from None
        return boom_out(design, orbit)

    return await run_heavy(request, work)
