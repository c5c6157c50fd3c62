"""POST /v1/orientations: which way to fly a body, every proper axis assignment classified."""

from typing import Annotated

import numpy as np
from fastapi import APIRouter, Body

from core.attitude.frames import euler_123_from_dcm, quaternion_from_dcm
from core.body.orientations import orientations

from ..schemas.errors import ERROR_RESPONSES
from ..schemas.inertia import InertiaOut
from ..schemas.orbit import OrbitOut
from ..schemas.orientations import (
    ORIENTATIONS_EXAMPLES,
    ROLES,
    AxisAssignmentOut,
    OrientationOptionOut,
    OrientationsRequest,
    OrientationsResponse,
)
from ..schemas.results import KParameters, ModeOut, conventions
from ..schemas.robustness import KPlaneMarginsOut
from ..schemas.stability import ModeVerdicts, RegionOut

router = APIRouter(prefix="/v1", tags=["orientations"])


def _describe(perm, moments_p) -> str:
    return ", ".join(f"principal axis {p + 1} ({moments_p[p]:.6g} kg m^2) {role}"
                     for p, role in zip(perm, ROLES, strict=True))


def _assignment(a) -> AxisAssignmentOut:
    given_from_lvlh = np.asarray(a.dcm_body_from_given, dtype=float).T
    return AxisAssignmentOut(
        label=a.label,
        signs=[float(s) for s in a.signs],
        dcm_body_from_principal=np.asarray(a.dcm_body_from_principal, dtype=float).tolist(),
        dcm_body_from_given=np.asarray(a.dcm_body_from_given, dtype=float).tolist(),
        quaternion_given_from_lvlh=quaternion_from_dcm(given_from_lvlh).tolist(),
        euler_123_given_from_lvlh_deg=np.degrees(euler_123_from_dcm(given_from_lvlh)).tolist(),
    )


def response(req, orbit, result) -> OrientationsResponse:
    moments_p = result.principal.moments_kg_m2
    options = []
    for o in result.options:
        s = o.stability
        kx, ky, kz = o.k
        options.append(OrientationOptionOut(
            rank=o.rank,
            principal_axes_on_lvlh=[p + 1 for p in o.permutation],
            description=_describe(o.permutation, moments_p),
            moments_kg_m2=[float(v) for v in o.moments_kg_m2],
            k=KParameters(kx=kx, ky=ky, kz=kz),
            verdict=s.verdict,
            mode_verdicts=ModeVerdicts(pitch=s.pitch, roll_yaw=s.roll_yaw),
            region=RegionOut(id=s.region_id, name=s.region_name, boundaries=list(s.boundaries)),
            modes=[ModeOut.from_core(m) for m in o.modes],
            margins=KPlaneMarginsOut.from_core(o.margins),
            assignments=[_assignment(a) for a in o.assignments],
        ))
    best = options[0]
    return OrientationsResponse(
        conventions=conventions(),
        inertia=InertiaOut.from_core(result.principal, req.inertia_kg_m2),
        orbit=OrbitOut.from_core(orbit),
        mean_motion_rad_s=result.mean_motion_rad_s,
        assignments_count=sum(len(o.assignments) for o in options),
        ranking=(
            "stable before neutral before unstable; stable options by decreasing distance to the nearest boundary "
            "in the Kx-Ky plane, unstable ones by increasing fastest growth rate"
        ),
        best=f"{best.verdict} ({best.region.name}): {best.description}",
        options=options,
    )


@router.post(
    "/orientations",
    operation_id="orientations-compute",
    summary="Rank the 24 ways of aligning a body's principal axes with LVLH.",
    response_model=OrientationsResponse,
    responses=ERROR_RESPONSES,
)
async def orientations_route(
    req: Annotated[OrientationsRequest, Body(openapi_examples=ORIENTATIONS_EXAMPLES)],
) -> OrientationsResponse:
    """The 24 proper assignments of principal axes to LVLH axes in 6 groups of 4 sign variants, best first."""
    orbit = req.orbit.to_core()
    result = orientations(req.inertia_kg_m2, orbit.mean_motion_rad_s)
    return response(req, orbit, result)
