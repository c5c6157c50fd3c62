"""POST /v1/attitude/convert: an attitude from one named convention to another."""

from typing import Annotated

from fastapi import APIRouter, Body

from ..schemas.attitude import ATTITUDE_EXAMPLES, AttitudeConvertRequest, AttitudeConvertResponse, convert
from ..schemas.common import ERROR_RESPONSES

router = APIRouter(prefix="/v1/attitude", tags=["attitude"])


@router.post("/convert", operation_id="attitude-convert", response_model=AttitudeConvertResponse,
             responses=ERROR_RESPONSES)
async def attitude_convert_route(
    req: Annotated[AttitudeConvertRequest, Body(openapi_examples=ATTITUDE_EXAMPLES)],
) -> dict:
    """LVLH or VVLH; Euler 1-2-3, 3-2-1, 3-1-3, quaternion scalar first or last, dcm; both conventions echoed."""
    return convert(req)
