"""POST /v1/magnetics/hysteresis-loop (JSON) and POST /v1/plots/hysteresis-loop (SVG or PNG): a hysteresis
rod's B-H loop traced by the simulator's own rod model."""

from typing import Annotated

from fastapi import APIRouter, Body, Request
from starlette.responses import Response

from ..compute import run_heavy
from ..magnetics import traced_loop
from ..pictures.http import image_responses, picture_format, picture_response
from ..pictures.hysteresis_loop import hysteresis_loop_figure
from ..pictures.render import figure_bytes, rendering
from ..responses import json_response
from ..schemas.errors import HEAVY_RESPONSES
from ..schemas.magnetics import (
    HYSTERESIS_LOOP_EXAMPLES,
    HysteresisLoopPlotRequest,
    HysteresisLoopRequest,
    HysteresisLoopResponse,
)

router = APIRouter(prefix="/v1", tags=["magnetics"])


@router.post("/magnetics/hysteresis-loop", operation_id="magnetics-hysteresis-loop",
             response_model=HysteresisLoopResponse, responses=HEAVY_RESPONSES,
             summary="Trace a hysteresis rod's B-H loop with the simulator's rod model.")
async def hysteresis_loop(
    req: Annotated[HysteresisLoopRequest, Body(openapi_examples=HYSTERESIS_LOOP_EXAMPLES)], request: Request
) -> Response:
    """H from 0 to +h_max, down to -h_max and up to +h_max again through the rod model the simulator integrates
    (Flatley-Henretty, its differential form); the last cycle's descending and ascending branches on one H grid,
    and the loop's area: the energy the rod takes from the motion per cycle and unit volume."""

    def work() -> Response:
        return json_response(traced_loop(req))

    return await run_heavy(request, work)


@router.post("/plots/hysteresis-loop", operation_id="plots-hysteresis-loop-post", tags=["plots"],
             summary="Hysteresis rod's B-H loop (SVG or PNG)", response_class=Response,
             responses=image_responses("The rod's B-H loop"))
async def hysteresis_loop_plot(
    req: Annotated[HysteresisLoopPlotRequest, Body(openapi_examples=HYSTERESIS_LOOP_EXAMPLES)], request: Request
) -> Response:
    """The /v1/magnetics/hysteresis-loop loop drawn: B against H, both branches, +-Hc, +-Br and the saturation
    asymptotes marked, the loop's area written; the same body, `format` svg or png."""
    fmt = picture_format(req.format, request.headers.get("accept"))

    def work() -> Response:
        loop = traced_loop(req)
        with rendering():
            fig = hysteresis_loop_figure(
                loop["h_a_m"], loop["b_descending_t"], loop["b_ascending_t"], coercivity_a_m=loop["coercivity_a_m"],
                remanence_t=loop["remanence_t"], saturation_t=loop["saturation_t"],
                loop_area_j_m3=loop["loop_area_j_m3"], width_px=req.width_px, height_px=req.height_px)
            data = figure_bytes(fig, fmt)
        return picture_response(data, fmt, "hysteresis-loop")

    return await run_heavy(request, work)
