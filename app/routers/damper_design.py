"""POST /v1/design/damper (JSON) and POST /v1/plots/damper-curve (the curve, SVG or PNG): the damper
coefficient that makes the librations die out fastest."""

from typing import Annotated

import numpy as np
from fastapi import APIRouter, Body, Request
from pydantic import Field
from starlette.responses import Response

from core.body.inertia import PrincipalInertia
from core.gyrostat.damper_tuning import DamperCurve, rate_damper_design, spherical_damper_design, tune_damper
from core.gyrostat.model import (
    DamperCoefficientRangeError,
    RateDamperCoefficientRangeError,
    WheelNotAlongPitchError,
    check_damper_for_body,
    check_pitch_wheel,
    wheel_parameter,
)
from core.orbit import Orbit

from ..compute import run_heavy
from ..errors import RequestError
from ..pictures.damper_curve import damper_curve_figure
from ..pictures.http import image_responses, picture_format, picture_response
from ..pictures.render import FORMATS, figure_bytes, rendering
from ..responses import JSON, negotiate
from ..schemas.errors import HEAVY_RESPONSES, ErrorBody
from ..schemas.gyrostat import (
    DAMPER_EXAMPLES,
    DamperCurveOut,
    DamperDesignRequest,
    DamperDesignResponse,
    DamperOptimumOut,
)
from ..schemas.inertia import InertiaOut, core_inertia
from ..schemas.orbit import OrbitOut
from ..schemas.picture import FORMAT_DESCRIPTION, ImageFormat
from ..schemas.results import conventions

router = APIRouter(prefix="/v1", tags=["design"])

SVG, PNG = FORMATS["svg"], FORMATS["png"]
RESPONSES = {
    200: {
        "description": "The optimum and the curve as JSON, or the curve as SVG or PNG (format or Accept): kept "
                       "for callers of the body format; a generated client reads the picture from "
                       "POST /v1/plots/damper-curve.",
        "content": {
            SVG: {"schema": {"type": "string", "description": "An SVG document, width and height in px."}},
            PNG: {"schema": {"type": "string", "format": "binary", "description": "A PNG image (RGBA)."}},
        },
    },
    406: {"model": ErrorBody, "description": "The Accept header allows none of JSON, SVG and PNG."},
    **HEAVY_RESPONSES,
}


def damper_design_response(req: DamperDesignRequest, principal: PrincipalInertia, orbit: Orbit, curve: DamperCurve,
                           wheel_parameter: float) -> DamperDesignResponse:
    """The JSON response from core.gyrostat.damper_tuning's curve (SI throughout; settling time also in orbits)."""
    o = curve.optimum
    optimum = None
    if o is not None:
        d = curve.design.damper(o.coefficient_n_m_s)
        optimum = DamperOptimumOut(
            coefficient_n_m_s=o.coefficient_n_m_s,
            coefficients_n_m_s=list(d.coefficients_n_m_s) if curve.design.kind == "rate" else None,
            slowest_decay_rate_1_s=o.slowest_decay_rate_1_s, settling_time_s=o.settling_time_s,
            settling_time_orbits=o.settling_time_s / orbit.period_s, at_range_edge=o.at_range_edge,
        )
    settle = [None if not np.isfinite(v) else float(v) for v in curve.settling_time_s]
    wheel = [0.0, 0.0, 0.0] if req.wheel_momentum_n_m_s is None else list(req.wheel_momentum_n_m_s)
    return DamperDesignResponse(
        conventions=conventions(), inertia=InertiaOut.from_core(principal, req.inertia_kg_m2),
        orbit=OrbitOut.from_core(orbit), mean_motion_rad_s=orbit.mean_motion_rad_s, wheel_momentum_n_m_s=wheel,
        wheel_parameter=wheel_parameter, damper_kind=curve.design.kind, range_chosen=curve.range_chosen,
        optimum=optimum, reason=curve.reason,
        curve=DamperCurveOut(coefficient_n_m_s=curve.coefficient_n_m_s.tolist(),
                             slowest_decay_rate_1_s=curve.slowest_decay_rate_1_s.tolist(), settling_time_s=settle),
    )


def answer_format(fmt: str | None, accept: str | None) -> str:
    """json, svg or png: by name, else by the Accept header (JSON when it allows it)."""
    if fmt is not None:
        return fmt
    return {JSON: "json", SVG: "svg", PNG: "png"}[negotiate(accept, offered=(JSON, SVG, PNG))]


class DamperCurvePlotRequest(DamperDesignRequest):
    """A /v1/design/damper request, drawn: the slowest decay rate against the coefficient."""

    format: ImageFormat | None = Field(None, description=FORMAT_DESCRIPTION)


def damper_work(req: DamperDesignRequest, fmt: str):
    """The work of one request (checked here, run in the pool): the JSON answer, or the curve drawn as fmt."""
    orbit = req.orbit.to_core()
    principal = core_inertia(req.inertia_kg_m2)
    m, n = principal.moments_kg_m2, orbit.mean_motion_rad_s
    d = req.damper
    try:
        design = rate_damper_design(d.ratios()) if d.kind == "rate" else spherical_damper_design(
            d.inertia_kg_m2)
    except ValueError as e:
        raise RequestError(str(e), field="damper") from None
    try:
        hz = check_pitch_wheel(req.wheel_momentum_n_m_s, m, n)
    except WheelNotAlongPitchError as e:
        raise RequestError(str(e), field="wheel_momentum_n_m_s") from None
    check_damper_for_body(design.damper(1.0), m, n)  # the sphere's inertia against the body (422 naming it)
    ends = req.coefficient_range_n_m_s
    if ends is not None and all(c > 0.0 for c in ends):  # core.gyrostat.damper_tuning.check_range says the rest
        for c in ends:
            try:
                check_damper_for_body(design.damper(c), m, n)
            except (DamperCoefficientRangeError, RateDamperCoefficientRangeError) as e:
                raise RequestError(f"coefficient_range_n_m_s: each end must be a coefficient the body accepts; {e}",
                                   field="coefficient_range_n_m_s") from None

    def work():
        curve = tune_damper(m, n, design, req.wheel_momentum_n_m_s, req.coefficient_range_n_m_s, req.points)
        if fmt == "json":
            return damper_design_response(req, principal, orbit, curve, wheel_parameter(hz, n, m[2]))
        with rendering():
            data = figure_bytes(damper_curve_figure(curve, orbit.period_s, req.width_px, req.height_px), fmt)
        return picture_response(data, fmt, "damper-curve")

    return work


@router.post("/design/damper", operation_id="design-damper", response_model=DamperDesignResponse,
             responses=RESPONSES,
             summary="Find the damper coefficient that makes the slowest libration mode decay fastest.")
async def damper_design_route(
    req: Annotated[DamperDesignRequest, Body(openapi_examples=DAMPER_EXAMPLES)], request: Request
):
    """The slowest mode's decay rate against the damper coefficient, and the coefficient that maximises it.

    `format` svg or png (or an Accept header asking for a picture) still answers the curve as a picture here;
    POST /v1/plots/damper-curve is the operation that only draws it (one answer type per operation)."""
    fmt = answer_format(req.format, request.headers.get("accept"))
    return await run_heavy(request, damper_work(req, fmt))


@router.post("/plots/damper-curve", operation_id="plots-damper-curve-post", tags=["plots"],
             summary="Damper tuning curve: slowest decay rate against the coefficient (SVG or PNG)",
             response_class=Response, responses=image_responses("The damper tuning curve"))
async def damper_curve_plot(
    req: Annotated[DamperCurvePlotRequest, Body(openapi_examples=DAMPER_EXAMPLES)], request: Request
) -> Response:
    """The /v1/design/damper curve drawn: the slowest mode's decay rate (per orbit) against the damper
    coefficient (log axis), the optimum marked with its settling time; the same body, `format` svg or png."""
    fmt = picture_format(req.format, request.headers.get("accept"))
    return await run_heavy(request, damper_work(req, fmt))
