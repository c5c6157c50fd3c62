"""POST /v1/attitude/convert: an attitude from one named convention to another (core.conventions)."""

from typing import Annotated

import numpy as np
from fastapi import APIRouter, Body

from core import conventions as attitude_conventions
from core.errors import EulerSingularityError
from core.frames import quaternion_from_dcm

from ..schemas.attitude import (
    ATTITUDE_EXAMPLES,
    AttitudeConvention,
    AttitudeConvertRequest,
    AttitudeConvertResponse,
    ConventionValuesOut,
    InternalAttitudeOut,
)
from ..schemas.errors import ERROR_RESPONSES

router = APIRouter(prefix="/v1/attitude", tags=["attitude"])


def _singular(dcm, rep) -> bool:
    if not rep.startswith("euler"):
        return False
    try:
        attitude_conventions.euler_from_dcm(dcm, rep, strict=True)
    except EulerSingularityError:
        return True
    return False


def _echo(conv: AttitudeConvention, values, dcm) -> ConventionValuesOut:
    return ConventionValuesOut(**conv.echo(), values=np.asarray(values, dtype=float).tolist(),
                               singular=_singular(dcm, conv.representation))


def convert(req: AttitudeConvertRequest) -> dict:
    """The response as a dict (keys 'from', 'to', 'internal')."""
    src, dst = req.from_, req.to
    out = attitude_conventions.convert(src.to_si(req.values), src.frame, src.representation, dst.frame,
                                       dst.representation)
    a_bl = out.dcm_body_from_frame @ attitude_conventions.frame_dcm(out.frame)
    a_bf_in = a_bl @ attitude_conventions.frame_dcm(src.frame).T
    alpha = np.asarray(out.alpha_123_rad, dtype=float)
    return AttitudeConvertResponse.model_validate({
        "from": _echo(src, req.values, a_bf_in),
        "to": _echo(dst, dst.from_si(out.values), out.dcm_body_from_frame),
        "internal": InternalAttitudeOut(
            alpha_rad=alpha.tolist(), dcm_body_from_lvlh=a_bl.tolist(),
            quaternion_scalar_first=quaternion_from_dcm(a_bl).tolist(),
            singular=_singular(a_bl, "euler_123"),
        ),
    }).model_dump(by_alias=True, mode="json")


@router.post(
    "/convert",
    operation_id="attitude-convert",
    summary="Convert an attitude between reference frames and representations.",
    response_model=AttitudeConvertResponse,
    responses=ERROR_RESPONSES,
)
async def attitude_convert_route(
    req: Annotated[AttitudeConvertRequest, Body(openapi_examples=ATTITUDE_EXAMPLES)],
) -> dict:
    """LVLH or VVLH; Euler 1-2-3, 3-2-1, 3-1-3, quaternion scalar first or last, dcm; both conventions echoed."""
    return convert(req)
