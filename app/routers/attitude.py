"""POST /v1/attitude/convert: an attitude from one named convention to another (core.attitude.conventions)."""

from typing import Annotated

import numpy as np
from fastapi import APIRouter, Body

from core.attitude import conventions as attitude_conventions
from core.attitude.frames import quaternion_from_dcm
from core.body.body_axes import dcm_to_given, dcm_to_principal
from core.errors import AttitudeError, EulerSingularityError

from ..errors import RequestError
from ..schemas.attitude import (
    ATTITUDE_EXAMPLES,
    AttitudeConvention,
    AttitudeConvertRequest,
    AttitudeConvertResponse,
    ConventionValuesOut,
    InternalAttitudeOut,
)
from ..schemas.errors import ERROR_RESPONSES
from ..schemas.inertia import InertiaOut, core_inertia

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
    principal = core_inertia(req.inertia_kg_m2) if req.inertia_kg_m2 is not None else None
    try:
        a_in = attitude_conventions.dcm_from_representation(src.to_si(req.values), src.representation)  # A_B/F
    except AttitudeError as exc:  # not a unit quaternion, not a rotation matrix: the field is values
        raise RequestError(str(exc), field="values") from None
    a_src = a_in  # A_P/F, of the principal axes (without a body, principal is the only body_axes)
    a_dst = a_in
    if principal is not None:  # change body axes: A_P/F = D A_G/F (docs/physics.md#structure-axes)
        d = principal.dcm_body_from_given
        a_src = dcm_to_principal(a_in, d) if src.body_axes == "given" else a_in
        a_dst = dcm_to_given(a_src, d) if dst.body_axes == "given" else a_src
    out = attitude_conventions.convert(a_dst, src.frame, "dcm", dst.frame, dst.representation)
    a_bl = a_src @ attitude_conventions.frame_dcm(src.frame)
    alpha = np.asarray(attitude_conventions.euler_from_dcm(a_bl, "euler_123"), dtype=float)
    return AttitudeConvertResponse.model_validate({
        "from": _echo(src, req.values, a_in),
        "to": _echo(dst, dst.from_si(out.values), out.dcm_body_from_frame),
        "internal": InternalAttitudeOut(
            alpha_rad=alpha.tolist(), dcm_body_from_lvlh=a_bl.tolist(),
            quaternion_scalar_first=quaternion_from_dcm(a_bl).tolist(),
            singular=_singular(a_bl, "euler_123"),
        ),
        "inertia": InertiaOut.from_core(principal, req.inertia_kg_m2) if principal is not None else None,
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
