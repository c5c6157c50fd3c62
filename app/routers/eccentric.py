"""POST /v1/eccentric/pitch-libration, /v1/eccentric/stability-chart (JSON), /v1/plots/eccentric-stability-chart
(the chart drawn) and /v1/eccentric/linear-model (core.eccentric.pitch, core.eccentric.linear)."""

import math
from typing import Annotated

import numpy as np
from fastapi import APIRouter, Body, Request
from pydantic import Field
from starlette.responses import Response

from core.body.inertia import k_parameters
from core.eccentric.chart import default_kz, stability_chart
from core.eccentric.in_time import alpha_dot_from_prime, pitch_series
from core.eccentric.librations import OddLibrations, odd_librations
from core.eccentric.pitch import (
    BRANCH,
    MULTIPLIER_TOL,
    RESONANCE_KZ,
    periodic_pitch,
)

from ..compute import run_heavy
from ..eccentric_output import eccentric_linear_model_response, multipliers_fields
from ..errors import LimitExceededError, RequestError
from ..pictures.eccentric_chart import chart_figure
from ..pictures.http import image_responses, picture_format, picture_response
from ..pictures.render import FORMATS, figure_bytes, rendering
from ..responses import JSON, json_response, negotiate
from ..schemas.eccentric import (
    CHART_EXAMPLES,
    LINEAR_MODEL_EXAMPLES,
    PITCH_EXAMPLES,
    EccentricLinearModelOut,
    EccentricPitchRequest,
    EccentricPitchResponse,
    ERange,
    StabilityChartRequest,
    StabilityChartResponse,
)
from ..schemas.errors import HEAVY_RESPONSES, ErrorBody
from ..schemas.inertia import InertiaOut, core_inertia
from ..schemas.orbit import OrbitOut
from ..schemas.picture import FORMAT_DESCRIPTION, ImageFormat
from ..schemas.results import CONVENTIONS
from ..schemas.stability import LinearModelRequest
from ..settings import Settings

router = APIRouter(prefix="/v1", tags=["eccentric"])

SERIES_UNITS = {"true_anomaly_rad": "rad", "time_s": "s", "alpha_z_rad": "rad", "alpha_z_prime": "rad/rad",
                "alpha_dot_z_rad_s": "rad/s"}


def _periodic_solutions(found: OddLibrations, orbit) -> dict:
    """periodic_solutions, periodic_search and summary of a pitch-libration answer."""
    return {
        "periodic_solutions": [{
            "alpha_z_prime0": lib.alpha_dot0, "alpha_dot_z0_rad_s": alpha_dot_from_prime(orbit, 0.0, lib.alpha_dot0),
            "amplitude_rad": lib.amplitude_rad, "periodicity_error_rad": lib.periodicity_error_rad,
            "floquet_multipliers": multipliers_fields(lib.multipliers), "stable": lib.stable,
            "pitch_neutral": lib.neutral,
            "continued_from_circular": lib.continued_from_circular,
        } for lib in found.librations],
        "periodic_search": {"alpha_z_prime0_range": list(found.slope_range), "scan_points": found.scan_points,
                            "half_orbit_integrations": found.half_orbit_integrations,
                            "rotations_count": found.rotations_count},
        "summary": found.summary(),
    }


def _none_if_nan(x):
    return None if x is None or not math.isfinite(x) else float(x)


@router.post("/eccentric/pitch-libration", operation_id="eccentric-pitch-libration",
             response_model=EccentricPitchResponse, responses=HEAVY_RESPONSES,
             summary="Find the periodic pitch libration of an eccentric orbit and its Floquet multipliers.")
async def pitch_libration(
    req: Annotated[EccentricPitchRequest, Body(openapi_examples=PITCH_EXAMPLES)], request: Request
) -> Response:
    """The 2 pi-periodic pitch libration of an eccentric orbit, its Floquet multipliers and stability.

    Solves (1 + e cos nu) alpha'' - 2 e sin nu (alpha' + 1) + 3 Kz sin alpha cos alpha = 0 (' = d/dnu)
    by shooting with Newton on the odd solution, continued in e from the circular orbit (see branch).
    """
    req.check_limits(request.app.state.settings)
    orbit = req.orbit.to_core(allow_eccentric=True)
    principal = k = None
    kx: float | None = None
    ky: float | None = None
    if req.inertia_kg_m2 is not None:
        principal = core_inertia(req.inertia_kg_m2)
        kx, ky, kz = (float(v) for v in k_parameters(*principal.moments_kg_m2))
        k = {"kx": kx, "ky": ky, "kz": kz}
    else:
        kz = float(req.kz or 0.0)  # the request validator guarantees kz here

    def work() -> Response:
        r = periodic_pitch(kz, orbit.eccentricity, three_axis=(kx, ky) if req.three_axis else None)
        series = three = None
        if r.found:
            ps = pitch_series(kz, orbit, r.alpha_dot0, req.samples)
            series = {"true_anomaly_rad": ps.true_anomaly_rad, "time_s": ps.time_s, "alpha_z_rad": ps.alpha_z_rad,
                      "alpha_z_prime": ps.alpha_z_prime, "alpha_dot_z_rad_s": ps.alpha_dot_z_rad_s}
            if req.three_axis:
                six = np.concatenate([r.multipliers_roll_yaw, r.multipliers_pitch])
                three = {"kx": kx, "ky": ky, "floquet_multipliers": multipliers_fields(six),
                         "roll_yaw_multipliers": multipliers_fields(r.multipliers_roll_yaw),
                         "stable_roll_yaw": bool(r.stable_roll_yaw), "stable": bool(r.stable),
                         "loses_stability": r.loses_stability}
        return json_response({
            "conventions": CONVENTIONS,
            "inertia": None if principal is None else InertiaOut.from_core(principal, req.inertia_kg_m2).model_dump(
                mode="json"),
            "k": k,
            "kz": kz,
            "orbit": OrbitOut.from_core(orbit).model_dump(mode="json"),
            "branch": BRANCH,
            "found": r.found,
            "alpha_z_prime0": _none_if_nan(r.alpha_dot0),
            "alpha_dot_z0_rad_s": _none_if_nan(alpha_dot_from_prime(orbit, 0.0, r.alpha_dot0)) if r.found else None,
            "amplitude_rad": _none_if_nan(r.amplitude_rad),
            "periodicity_error_rad": _none_if_nan(r.periodicity_error_rad),
            "floquet_multipliers": multipliers_fields(r.multipliers_pitch) if r.found else None,
            "multiplier_tol": MULTIPLIER_TOL,
            "stable": (bool(r.stable) if req.three_axis else bool(r.stable_pitch)) if r.found else None,
            "pitch_neutral": r.pitch_neutral,
            "three_axis": three,
            "units": SERIES_UNITS,
            "series": series,
            **_periodic_solutions(odd_librations(kz, orbit.eccentricity, continued=r), orbit),
        })

    return await run_heavy(request, work)


def _grid(a):
    """A 2-D float array as nested lists with NaN as null (orjson writes NaN as null too)."""
    return np.ascontiguousarray(a, dtype=float)


CHART_MEDIA = (JSON, FORMATS["svg"], FORMATS["png"])


STEPS_PER_POINT = 600.0
"""Integrator steps per chart point (continuation, Newton, one orbit with the monodromy): ~500 measured
on a 31 x 21 grid over Kz in [-0.5, 1], e in [0, 0.5] (count)."""
THREE_AXIS_COST = 1.5
"""A three-axis point carries 36 variational states instead of 4: ~1.5 times the time per step."""


def chart_steps(points: int, e_max: float, three_axis: bool) -> float:
    """Estimated integrator steps of a chart: STEPS_PER_POINT per point, times 1 / sqrt(1 - e_max)
    (the pitch motion is fastest in true anomaly at apogee, 3 Kz / (1 - e)), times THREE_AXIS_COST."""
    return points * STEPS_PER_POINT / math.sqrt(1.0 - e_max) * (THREE_AXIS_COST if three_axis else 1.0)


def check_chart_limits(req: StabilityChartRequest, settings: Settings) -> int:
    """The chart's point count, after refusing a chart over GG_MAX_MAP_POINTS or its estimated integrator steps
    (chart_steps) over GG_MAX_INTEGRATOR_STEPS."""
    kz, es = chart_axes(req)
    count = kz.size * es.size
    if count > settings.max_map_points:
        raise LimitExceededError(
            f"the chart has {count} points; the limit is {settings.max_map_points} (GG_MAX_MAP_POINTS)",
            field="kz.num",
        )
    steps = chart_steps(count, float(es.max()), req.three_axis is not None)
    if steps > settings.max_integrator_steps:
        raise LimitExceededError(
            f"the chart needs about {steps:.3g} integrator steps ({count} points up to e = "
            f"{float(es.max()):g}); the limit is {settings.max_integrator_steps} (GG_MAX_INTEGRATOR_STEPS): "
            "ask for fewer points",
            field="kz.num",
        )
    return count


def chart_axes(req: StabilityChartRequest) -> tuple[np.ndarray, np.ndarray]:
    """The chart's Kz columns and e rows: the request's ranges, or the defaults (default_kz, ERange())."""
    kz = default_kz() if req.kz is None else np.linspace(req.kz.min, req.kz.max, req.kz.num)
    er = req.eccentricity or ERange()
    return kz, np.linspace(er.min, er.max, er.num)


def chart_design(req: StabilityChartRequest, kz: np.ndarray, es: np.ndarray) -> dict | None:
    """The design to mark: its Kz (given, or from the inertia) and e (given, or the orbit's), inside the chart?"""
    d = req.design
    if d is None:
        return None
    if d.kz is not None:
        design_kz = float(d.kz)
    else:
        design_kz = float(k_parameters(*core_inertia(d.inertia_kg_m2).moments_kg_m2)[2])
    orbit_e = None if d.orbit is None else d.orbit.to_core(allow_eccentric=True).eccentricity
    e = float(d.eccentricity if d.eccentricity is not None else orbit_e)
    inside = bool(kz.min() <= design_kz <= kz.max() and es.min() <= e <= es.max())
    return {"kz": design_kz, "eccentricity": e, "label": d.label, "inside": inside}


class StabilityChartPlotRequest(StabilityChartRequest):
    """A /v1/eccentric/stability-chart request, drawn."""

    format: ImageFormat | None = Field(None, description=FORMAT_DESCRIPTION)


def chart_work(req: StabilityChartRequest, request: Request, fmt: str):
    """The work of one chart request (its limits checked here, run in the pool): JSON, or the chart drawn as fmt."""
    count = check_chart_limits(req, request.app.state.settings)
    kz, es = chart_axes(req)
    design = chart_design(req, kz, es)
    tongue_edges = req.kz is None if req.tongue_edges is None else req.tongue_edges
    shared = {} if req.three_axis is None else {"three_axis_kx": req.three_axis.kx, "three_axis_ky": req.three_axis.ky}

    def work() -> Response:
        c = stability_chart(kz, es, **shared)
        if fmt != "json":
            label = None
            if req.three_axis is not None:
                kx, ky = req.three_axis.kx, req.three_axis.ky
                label = f"Kx = {kx:g}" if kx is not None else f"Ky = {ky:g}"
            with rendering():
                fig, _ = chart_figure(c, req.width_px, req.height_px, label, design, tongue_edges)
                data = figure_bytes(fig, fmt)
            return picture_response(data, fmt, "eccentric-chart")
        three = c.stable_roll_yaw is not None
        return json_response({
            "branch": BRANCH,
            "multiplier_tol": MULTIPLIER_TOL,
            "points_count": count,
            "integrator_steps": c.integrator_steps,
            "resonances": dict(RESONANCE_KZ),
            "grid": {
                "kz": c.kz, "eccentricity": c.eccentricity, "found": c.found,
                "amplitude_rad": _grid(c.amplitude_rad), "alpha_z_prime0": _grid(c.alpha_dot0),
                "stable_pitch": c.stable_pitch, "max_multiplier_pitch": _grid(c.max_multiplier_pitch),
                "stable_roll_yaw": c.stable_roll_yaw if three else None,
                "max_multiplier_roll_yaw": _grid(c.max_multiplier_roll_yaw) if three else None,
                "kx": c.kx if three else None, "ky": c.ky if three else None,
            },
            **({} if design is None else {"design": design}),
        })

    return work


@router.post(
    "/eccentric/stability-chart",
    operation_id="eccentric-stability-chart",
    summary="Chart where the periodic pitch libration exists and is stable in the Kz-eccentricity plane.",
    response_model=StabilityChartResponse,
    responses={
        200: {
            "description": "The chart as JSON columns, or as a picture (SVG or PNG) when format or Accept asks "
                           "for one: kept for callers of the body format; a generated client reads the picture "
                           "from POST /v1/plots/eccentric-stability-chart.",
            "content": {FORMATS["svg"]: {"schema": {"type": "string"}},
                        FORMATS["png"]: {"schema": {"type": "string", "format": "binary"}}},
        },
        406: {"model": ErrorBody, "description": "The Accept header allows none of JSON, SVG, PNG."},
        **HEAVY_RESPONSES,
    },
)
async def stability_chart_route(
    req: Annotated[StabilityChartRequest, Body(openapi_examples=CHART_EXAMPLES)], request: Request
) -> Response:
    """Per (Kz, e) point: whether the periodic pitch libration exists on the branch from the circular orbit,
    its amplitude and its stability (planar, and three-axis with a shared Kx or Ky), with the resonances
    sqrt(3 Kz) = 1/2, 1, 3/2 marked.

    `format` svg or png (or an Accept header asking for a picture) still answers the chart drawn here;
    POST /v1/plots/eccentric-stability-chart is the operation that only draws it (one answer type per
    operation)."""
    fmt: str | None = req.format
    if fmt is None:
        media = negotiate(request.headers.get("accept"), offered=CHART_MEDIA)
        fmt = {v: k for k, v in FORMATS.items()}.get(media, "json")
    return await run_heavy(request, chart_work(req, request, fmt))


@router.post("/plots/eccentric-stability-chart", operation_id="plots-eccentric-stability-chart-post",
             tags=["plots"], summary="Eccentric-orbit stability chart in the Kz-e plane (SVG or PNG)",
             response_class=Response, responses=image_responses("The Kz-eccentricity stability chart"))
async def stability_chart_plot(
    req: Annotated[StabilityChartPlotRequest, Body(openapi_examples=CHART_EXAMPLES)], request: Request
) -> Response:
    """The /v1/eccentric/stability-chart grid drawn: where the periodic pitch libration exists and is stable,
    with the resonance lines; the same body, `format` svg or png (or Accept)."""
    fmt = picture_format(req.format, request.headers.get("accept"))
    return await run_heavy(request, chart_work(req, request, fmt))


@router.post("/eccentric/linear-model", operation_id="eccentric-linear-model", response_model=EccentricLinearModelOut,
             responses=HEAVY_RESPONSES,
             summary="Linearise the motion about the periodic pitch libration: A(nu), monodromy, Floquet multipliers.")
async def eccentric_linear_model_route(
    req: Annotated[LinearModelRequest, Body(openapi_examples=LINEAR_MODEL_EXAMPLES)], request: Request
) -> Response:
    """The periodic 6x6 A(nu) of the motion linearised about the periodic pitch libration, sampled over one
    orbit, its monodromy matrix and Floquet multipliers (model eccentric_periodic_pitch).

    The answer POST /v1/linear-model gives for an eccentric orbit, declared as its own model so a generated
    client parses it. The body is a /v1/linear-model body (model gravity_gradient, no wheel or damper); a
    circular orbit (eccentricity 0) gives the same model about alpha_z = 0.
    """
    if req.has_wheel_or_damper():
        field = "damper" if req.damper is not None else "wheel_momentum_n_m_s"
        raise RequestError(f"the linear model about the periodic pitch libration has no wheel or damper: expected "
                           f"no {field}, found one (POST /v1/linear-model analyses it on a circular orbit)",
                           field=field)
    principal = core_inertia(req.inertia_kg_m2)
    orbit = req.orbit.to_core(allow_eccentric=True)
    return await run_heavy(request, eccentric_linear_model_response, req, principal, orbit)
