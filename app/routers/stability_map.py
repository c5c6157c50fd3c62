"""POST /v1/stability-map: region id per (Kx, Ky) point and the diagram's boundary curves."""

from typing import Annotated

import numpy as np
from fastapi import APIRouter, Body, Request
from starlette.responses import Response

from core.gyrostat.model import gyrostat_stability_map
from core.stability.classification import REGION_NAMES, REGION_STABLE, VERDICTS, boundary_curves, stability_map

from ..compute import run_heavy
from ..cost import check_map_limits
from ..responses import json_response
from ..schemas.errors import HEAVY_RESPONSES
from ..schemas.results import CONVENTIONS
from ..schemas.stability_map import STABILITY_MAP_EXAMPLES, StabilityMapRequest, StabilityMapResponse

router = APIRouter(prefix="/v1", tags=["stability-map"])


WHEEL_REGION_REASON = (
    "a pitch wheel moves the roll-yaw boundaries: the rigid body's regions no longer apply; verdict holds the "
    "gyrostat's (core.gyrostat.model.gyrostat_mode_codes)"
)


def _contiguous(a):
    return np.ascontiguousarray(a)


@router.post(
    "/stability-map",
    operation_id="stability-map-compute",
    summary="Classify Kx-Ky points into the regions of the stability diagram.",
    response_model=StabilityMapResponse,
    responses=HEAVY_RESPONSES,
)
async def stability_map_route(
    req: Annotated[StabilityMapRequest, Body(openapi_examples=STABILITY_MAP_EXAMPLES)], request: Request
) -> Response:
    """Classify a grid or a list of (Kx, Ky) points into the eight regions of the GG diagram.

    With `wheel_parameter` h_hat = hz / (n Iz) != 0 the verdicts are the gyrostat's (core.gyrostat.model), so the
    stable set moves with the wheel; region_id is then null.
    """
    count = check_map_limits(req, request.app.state.settings)
    h_hat = req.wheel_parameter

    def classify(kx, ky):
        if h_hat == 0.0:
            return stability_map(kx, ky, tol=req.boundary_tol)
        return {**gyrostat_stability_map(kx, ky, h_hat, tol=req.boundary_tol), "region_id": None}

    def work() -> Response:
        grid = points = None
        if req.points is not None:
            pts = np.asarray(req.points, dtype=float)
            kx, ky = _contiguous(pts[:, 0]), _contiguous(pts[:, 1])
            m = classify(kx, ky)
            points = {"kx": kx, "ky": ky, "region_id": m["region_id"], "verdict": m["verdict"]}
        else:
            kx = np.linspace(req.kx.min, req.kx.max, req.kx.num)
            ky = np.linspace(req.ky.min, req.ky.max, req.ky.num)
            kxg, kyg = np.meshgrid(kx, ky)  # rows of constant Ky
            m = classify(kxg, kyg)
            ids = None if m["region_id"] is None else _contiguous(m["region_id"])
            grid = {"kx": kx, "ky": ky, "region_id": ids, "verdict": _contiguous(m["verdict"])}
        curves = {
            name: {"kx": _contiguous(xy[:, 0]), "ky": _contiguous(xy[:, 1])}
            for name, xy in boundary_curves(req.curve_points).items()
        }
        wheel = {} if h_hat == 0.0 else {"wheel_parameter": h_hat, "region_reason": WHEEL_REGION_REASON}
        return json_response({
            "conventions": CONVENTIONS,
            "model": "gravity_gradient",
            "region_names": {str(k): v for k, v in REGION_NAMES.items()},
            "region_stable": {str(k): v for k, v in REGION_STABLE.items()},
            "verdict_codes": {str(i): v for i, v in enumerate(VERDICTS)},
            "boundary_tol": req.boundary_tol,
            "points_count": count,
            "grid": grid,
            "points": points,
            "boundary_curves": curves,
            **wheel,
        })

    return await run_heavy(request, work)
