"""POST /v1/equilibria: every attitude a gyrostat can hold fixed in LVLH, each with its linear verdict."""

from typing import Annotated

import numpy as np
from fastapi import APIRouter, Body, Request

from core.body_axes import vectors_to_principal
from core.equilibria import equilibria

from ..compute import run_heavy
from ..errors import RequestError
from ..schemas.errors import HEAVY_RESPONSES
from ..schemas.gyrostat import EQUILIBRIA_EXAMPLES, EquilibriaRequest, EquilibriaResponse, equilibria_response
from ..schemas.inertia import core_inertia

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
    wheel = req.wheel_momentum_n_m_s
    if req.body_axes == "given":  # the wheel in principal axes (docs/physics.md#structure-axes)
        if req.damper is not None and req.damper.kind == "rate" and not np.allclose(
                principal.dcm_body_from_given, np.eye(3), rtol=0, atol=0):
            raise RequestError("a rate damper's coefficients are about the principal axes: expected body_axes "
                               "principal with a rate damper, found body_axes given", field="body_axes")
        wheel = None if wheel is None else vectors_to_principal(wheel, principal.dcm_body_from_given).tolist()

    def work() -> EquilibriaResponse:
        result = equilibria(principal.moments_kg_m2, orbit.mean_motion_rad_s, wheel, damper)
        return equilibria_response(req, principal, orbit, result)

    return await run_heavy(request, work)
