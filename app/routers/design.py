"""POST /v1/design/boom-length: the classic bus + boom + tip mass design question."""

from typing import Annotated

import numpy as np
from fastapi import APIRouter, Body, Request

from core.body.mass_models import boom_length_for_target
from core.errors import InertiaNotPhysicalError, MassModelError

from ..compute import run_heavy
from ..errors import RequestError
from ..schemas.errors import HEAVY_RESPONSES
from ..schemas.mass_model import part_spec
from ..schemas.mass_properties import BOOM_EXAMPLES, BoomLengthRequest, BoomLengthResponse, MassModelSummaryOut
from ..schemas.orbit import OrbitOut
from ..schemas.results import KParameters, conventions

router = APIRouter(prefix="/v1/design", tags=["design"])


def boom_out(design, orbit) -> BoomLengthResponse:
    mp = design.mass_properties
    kx, ky, kz = design.k
    return BoomLengthResponse(
        conventions=conventions(),
        orbit=OrbitOut.from_core(orbit),
        boom_length_m=design.boom_length_m, target=design.target, target_value=design.target_value,
        achieved_value=design.achieved_value, xtol_m=design.xtol_m,
        moments_kg_m2=[float(v) for v in design.moments_kg_m2],
        k=KParameters(kx=kx, ky=ky, kz=kz), verdict=design.verdict, pitch_period_s=design.pitch_period_s,
        stability_margin=design.stability_margin,
        mass_properties=MassModelSummaryOut(
            total_mass_kg=mp.total_mass_kg, center_of_mass_m=np.asarray(mp.center_of_mass_m, dtype=float).tolist(),
            inertia_tensor_kg_m2=np.asarray(mp.inertia_tensor_kg_m2, dtype=float).tolist(),
        ),
        mass_model={"parts": [part_spec(p) for p in mp.parts]},
    )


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
        except InertiaNotPhysicalError as e:  # the bus and boom make no rigid body (e.g. all on a line)
            raise RequestError(str(e), field="bus_size_m") from None
        except MassModelError as e:  # an unreachable target: name the target, not the parts
            target = "target_pitch_period_s" if req.target_pitch_period_s is not None else "target_stability_margin"
            raise RequestError(str(e), field=target) from None
        return boom_out(design, orbit)

    return await run_heavy(request, work)
