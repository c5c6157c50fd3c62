"""/v1/attitude/convert: an attitude from one named convention to another (core.conventions)."""

import numpy as np
from pydantic import Field, model_validator

from core import conventions as attitude_conventions
from core.errors import EulerSingularityError
from core.frames import quaternion_from_dcm

from .common import AttitudeConvention, AttitudeValues, RequestModel, ResponseModel, check_attitude_shape


class AttitudeConvertRequest(RequestModel):
    """Values of A_B/F in the convention from (frame F, representation, unit) to express in the convention to."""

    values: AttitudeValues
    from_: AttitudeConvention = Field(alias="from", description="The convention of values.")
    to: AttitudeConvention = Field(description="The convention to express the attitude in.")

    @model_validator(mode="after")
    def _shape(self):
        check_attitude_shape(self.from_.representation, self.values)
        return self


ATTITUDE_EXAMPLES = {
    "vvlh_nominal": {
        "summary": "A body aligned with VVLH, as LVLH 1-2-3 angles (deg)",
        "value": {"values": [1.0, 0.0, 0.0, 0.0],
                  "from": {"frame": "vvlh", "representation": "quaternion_scalar_first"},
                  "to": {"frame": "lvlh", "representation": "euler_123", "unit": "deg"}},
    },
    "euler_321_to_quaternion": {
        "summary": "3-2-1 angles in LVLH (deg) to a scalar-last quaternion in VVLH",
        "value": {"values": [10.0, 20.0, 30.0],
                  "from": {"frame": "lvlh", "representation": "euler_321", "unit": "deg"},
                  "to": {"frame": "vvlh", "representation": "quaternion_scalar_last"}},
    },
}


class ConventionValuesOut(ResponseModel):
    """An attitude in one convention (echoed)."""

    frame: str = Field(description="Reference frame (canonical name: lvlh or vvlh).")
    representation: str = Field(description="Representation of the values.")
    unit: str | None = Field(description="Unit of Euler angles (rad or deg); null for quaternions and dcm.")
    frame_description: str = Field(description="The frame's axes.")
    values: list[float] | list[list[float]] = Field(
        description="The values (rad or deg for Euler angles, dimensionless for quaternions and dcm)."
    )
    singular: bool = Field(
        description="Euler angles at their sequence's singularity (theta2 = +-90 deg for 1-2-3 and 3-2-1, 0 or 180 "
        "deg for 3-1-3): only a sum or difference of theta1, theta3 is defined and theta3 = 0 is returned."
    )


class InternalAttitudeOut(ResponseModel):
    """The attitude in this service's internal form."""

    alpha_rad: list[float] = Field(description="1-2-3 Euler angles of body relative to LVLH (rad).")
    dcm_body_from_lvlh: list[list[float]] = Field(description="A_B/LVLH (dimensionless).")
    quaternion_scalar_first: list[float] = Field(description="Quaternion of A_B/LVLH, q0 >= 0 (dimensionless).")
    singular: bool = Field(description="alpha at the 1-2-3 singularity alpha_y = +-90 deg (alpha_z = 0 used).")


class AttitudeConvertResponse(ResponseModel):
    from_: ConventionValuesOut = Field(alias="from", description="The attitude as given.")
    to: ConventionValuesOut = Field(description="The attitude in the requested convention.")
    internal: InternalAttitudeOut = Field(description="The attitude relative to LVLH, as the other endpoints use it.")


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
