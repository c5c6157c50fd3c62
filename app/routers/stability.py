"""POST /v1/stability: linear stability of the nominal LVLH attitude, with an optional pitch wheel and damper."""

from typing import Annotated

import orjson
from fastapi import APIRouter, Body
from starlette.responses import Response

from core.stability.analysis import DesignAnalysis

from ..design_analysis import analyse_request
from ..json_body_route import JsonBodyRoute
from ..responses import JSON
from ..schemas.errors import ERROR_RESPONSES
from ..schemas.gyrostat import damping_fields
from ..schemas.inertia import InertiaOut, core_inertia, given_moments, inertia_fields, moments_fields
from ..schemas.orbit import OrbitOut, orbit_fields
from ..schemas.results import CONVENTIONS, Complex, KParameters, ModeOut, complex_fields, conventions, mode_fields
from ..schemas.stability import (
    STABILITY_EXAMPLES,
    ConditionOut,
    ModeVerdicts,
    RegionOut,
    StabilityRequest,
    StabilityResponse,
)

router = APIRouter(prefix="/v1", tags=["stability"], route_class=JsonBodyRoute)

REGION_REASON = (
    "a pitch wheel (hz != 0) moves the stable regions: the classic diagram's region does not apply; conditions "
    "holds the gyrostat's (POST /v1/stability-map with wheel_parameter draws the moved regions)"
)


def model_bytes(model: StabilityResponse) -> Response:
    """The response's JSON, serialised once by its own model: FastAPI's response_model then only documents it
    (returning a Response skips FastAPI validating the model again and serialising it a second way); the bytes
    are those FastAPI writes for the model."""
    return Response(model.__pydantic_serializer__.to_json(model), media_type=JSON)


def stability_response(orbit, a: DesignAnalysis, inertia: dict) -> dict:
    """The StabilityResponse of a rigid body as plain data, in the model's field order.

    inertia : inertia_fields (or moments_fields) of the request's inertia. Serialised as it is (orjson): the bytes
    are those of StabilityResponse(**it).model_dump_json(), without building its 29 models on every request
    (tests/app/test_stability_response.py checks both, for every example and for random designs).
    """
    result = a.classification
    kx, ky, kz = a.k
    return {
        "conventions": CONVENTIONS,
        "model": a.model,
        "inertia": inertia,
        "orbit": orbit_fields(orbit),
        "mean_motion_rad_s": orbit.mean_motion_rad_s,
        "k": {"kx": kx, "ky": ky, "kz": kz},
        "eigenvalues": [complex_fields(z) for z in a.eigenvalues],
        "verdict": a.verdict,
        "mode_verdicts": {"pitch": a.pitch, "roll_yaw": a.roll_yaw},
        "region": {"id": result.region_id, "name": result.region_name, "boundaries": list(result.boundaries)},
        "region_reason": None,
        "conditions": [
            {"name": c.name, "expression": c.expression, "value": c.value, "satisfied": c.satisfied}
            for c in a.conditions
        ],
        "failed_conditions": list(result.failed),
        "roll_yaw_divergence": a.roll_yaw_divergence,
        "modes": [mode_fields(m) for m in a.modes],
        **damping_fields(a.damping),
    }


def stability_model(orbit, a: DesignAnalysis, inertia) -> StabilityResponse:
    """The StabilityResponse model of any design (core.stability.analysis decides the verdicts and their source):
    the answer with a wheel or a damper, and the rigid body's stability_response built as a model (its twin,
    tests/app/test_stability_response.py compares the two). The region of the classic diagram only applies with
    hz = 0. inertia : InertiaOut, or its fields."""
    result = a.classification
    kx, ky, kz = a.k
    conditions = [ConditionOut(name=x.name, expression=x.expression, value=x.value, satisfied=x.satisfied)
                  for x in a.conditions]
    if a.region_applies:
        region = RegionOut(id=result.region_id, name=result.region_name, boundaries=list(result.boundaries))
        reason = None
    else:
        region, reason = None, REGION_REASON
    return StabilityResponse(
        conventions=conventions(), model=a.model, inertia=inertia, orbit=OrbitOut.from_core(orbit),
        mean_motion_rad_s=orbit.mean_motion_rad_s, k=KParameters(kx=kx, ky=ky, kz=kz),
        eigenvalues=[Complex.of(z) for z in a.eigenvalues], verdict=a.verdict,
        mode_verdicts=ModeVerdicts(pitch=a.pitch, roll_yaw=a.roll_yaw), region=region, region_reason=reason,
        conditions=conditions, failed_conditions=[x.name for x in conditions if not x.satisfied],
        roll_yaw_divergence=a.roll_yaw_divergence, modes=[ModeOut.from_core(m) for m in a.modes],
        **damping_fields(a.damping),
    )


@router.post(
    "/stability",
    operation_id="stability-compute",
    summary="Classify the stability of a design about the LVLH frame.",
    response_model=StabilityResponse,
    responses=ERROR_RESPONSES,
)
async def stability(
    req: Annotated[StabilityRequest, Body(openapi_examples=STABILITY_EXAMPLES)],
) -> Response:
    """Verdicts (overall, pitch, roll-yaw), region 1-8, failed conditions, eigenvalues and modes.

    With a pitch wheel (`wheel_momentum_n_m_s` = [0, 0, hz]) the gyrostat's conditions replace the diagram's
    (region null with a reason); with a `damper` the state matrix grows by the damper's states and the verdicts
    come from its eigenvalues. Every design gets `asymptotically_stable`, `settling_time_s` and `damped_modes`.
    """
    wheel_or_damper = req.has_wheel_or_damper()
    # principal moments given as such: validated floats, no arrays (the rigid answer needs none)
    moments = None if wheel_or_damper else given_moments(req.inertia_kg_m2)
    principal = core_inertia(req.inertia_kg_m2) if moments is None else None
    if principal is not None:
        moments = tuple(principal.moments_kg_m2.tolist())
    orbit = req.orbit.to_core()
    a = analyse_request(req, moments, orbit.mean_motion_rad_s)
    if wheel_or_damper:
        return model_bytes(stability_model(orbit, a, InertiaOut.from_core(principal, req.inertia_kg_m2)))
    inertia = moments_fields(moments) if principal is None else inertia_fields(principal, req.inertia_kg_m2)
    return Response(orjson.dumps(stability_response(orbit, a, inertia)), media_type=JSON)
