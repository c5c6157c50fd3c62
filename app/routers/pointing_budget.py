"""POST /v1/pointing-budget (JSON) and POST /v1/plots/pointing-budget (bar chart, SVG or PNG).

The budget is the exact steady periodic response of the linear model (core.pointing.budget);
the optional nonlinear check integrates the full dynamics. Both run in the worker pool.
"""

import math
from dataclasses import dataclass
from typing import Annotated

import numpy as np
from fastapi import APIRouter, Body, Request
from pydantic import Field
from starlette.responses import Response

from core.body.design_axes import design_in_principal_axes, results_in_given_axes
from core.body.inertia import PrincipalInertia
from core.gyrostat.model import WheelNotAlongPitchError
from core.orbit import Orbit
from core.pointing.budget import (
    NonlinearCheck,
    PointingBudget,
    SourceResponse,
    nonlinear_check,
    pointing_budget,
)

from ..compute import run_heavy
from ..errors import RequestError
from ..pictures.http import image_responses, picture_format, picture_response
from ..pictures.pointing_budget import pointing_budget_figure
from ..pictures.render import figure_bytes, rendering
from ..responses import json_response
from ..schemas.disturbances import (
    POINTING_BUDGET_EXAMPLES,
    HarmonicOut,
    NonlinearCheckOut,
    PointingBudgetRequest,
    PointingBudgetResponse,
    SourceOut,
    core_disturbances,
)
from ..schemas.errors import HEAVY_RESPONSES
from ..schemas.inertia import InertiaOut, core_inertia
from ..schemas.orbit import OrbitOut
from ..schemas.picture import FORMAT_DESCRIPTION, ImageFormat, height_field, width_field

router = APIRouter(prefix="/v1", tags=["pointing-budget"])


class PointingBudgetPlotRequest(PointingBudgetRequest):
    """A /v1/pointing-budget request, drawn: peak angle per source and axis (the nonlinear check is not drawn)."""

    format: ImageFormat | None = Field(None, description=FORMAT_DESCRIPTION)
    width_px: int = width_field(700)
    height_px: int = height_field(450)


def _list(v) -> list[float | None]:
    """Floats for JSON, None where the value is NaN (an unbounded response)."""
    return [None if not math.isfinite(x) else float(x) for x in np.asarray(v, dtype=float)]


def _num(x: float) -> float | None:
    return None if not math.isfinite(x) else float(x)


def source_out(s: SourceResponse) -> SourceOut:
    harmonics = [
        HarmonicOut(harmonic=h.harmonic, frequency_rad_s=h.frequency_rad_s, torque_cos_n_m=_list(h.torque_cos_n_m),
                    torque_sin_n_m=_list(h.torque_sin_n_m), cos_rad=_list(h.cos_rad), sin_rad=_list(h.sin_rad),
                    amplitude_rad=_list(h.amplitude_rad), amplitude_deg=_list(h.amplitude_deg))
        for h in s.harmonics
    ]
    return SourceOut(name=s.name, kind=s.kind, bounded=s.bounded, reason=s.reason, resonant_mode=s.resonant_mode,
                     static_rad=_list(s.static_rad), peak_rad=_list(s.peak_rad), peak_deg=_list(s.peak_deg),
                     rms_rad=_list(s.rms_rad), rms_deg=_list(s.rms_deg), max_angle_rad=_num(s.max_angle_rad),
                     max_angle_deg=_num(s.max_angle_deg), max_tilt_rad=_num(s.max_tilt_rad),
                     max_tilt_deg=_num(s.max_tilt_deg), harmonics=harmonics)


def check_out(c: NonlinearCheck) -> NonlinearCheckOut:
    return NonlinearCheckOut(orbits=c.orbits, damped=c.damped, window=c.window, success=c.success, message=c.message,
                             method=c.method, peak_rad=_list(c.peak_rad), peak_deg=_list(c.peak_deg),
                             rms_rad=_list(c.rms_rad), max_angle_rad=_num(c.max_angle_rad),
                             linear_peak_rad=_list(c.linear_peak_rad),
                             linear_max_angle_rad=_num(c.linear_max_angle_rad), nfev=c.nfev)


def budget_response(req, principal, orbit, budget: PointingBudget,
                    check: NonlinearCheck | None) -> PointingBudgetResponse:
    return PointingBudgetResponse(
        inertia=InertiaOut.from_core(principal, req.inertia_kg_m2), orbit=OrbitOut.from_core(orbit),
        vectors_in=req.body_axes, model=budget.plant_description, mean_motion_rad_s=budget.mean_motion_rad_s,
        superposition=budget.superposition, notes=list(budget.notes),
        sources=[source_out(s) for s in budget.sources], total=source_out(budget.total),
        nonlinear_check=None if check is None else check_out(check),
    )


@dataclass(frozen=True)
class BudgetInputs:
    """The request in SI units and principal axes (the given axes' vectors turned, body_axes given)."""

    principal: PrincipalInertia
    orbit: Orbit
    disturbances: tuple
    wheel_momentum_n_m_s: np.ndarray | list[float] | None
    damper: object
    rate_damping_n_m_s: list[float] | None
    given: bool


def _prepare(req: PointingBudgetRequest) -> BudgetInputs:
    principal = core_inertia(req.inertia_kg_m2)
    orbit = req.orbit.to_core(allow_eccentric=True)
    if req.nonlinear_check is not None and not orbit.is_circular:
        raise RequestError("the nonlinear check is for circular orbits: expected eccentricity 0, found "
                           f"{orbit.eccentricity:g}", field="nonlinear_check")
    if req.has_wheel_or_damper() and not orbit.is_circular:
        raise RequestError("a wheel or a damper is analysed on circular orbits: expected eccentricity 0, found "
                           f"{orbit.eccentricity:g}", field="orbit")
    disturbances = tuple(core_disturbances(req.disturbances, orbit))
    wheel, damper, rate = req.wheel_momentum_n_m_s, req.core_damper(), req.rate_damping_n_m_s
    given = req.body_axes == "given"
    if given:  # every body-axis vector of the request in principal axes (docs/physics.md#structure-axes)
        if req.nonlinear_check is not None:
            raise RequestError("the nonlinear check reports the principal axes' angles: expected body_axes principal "
                               "with nonlinear_check, found body_axes given", field="nonlinear_check")
        turned = design_in_principal_axes(principal.dcm_body_from_given, wheel_momentum_n_m_s=wheel, damper=damper,
                                          rate_damping_n_m_s=rate, disturbances=disturbances)
        wheel, damper, rate = turned.wheel_momentum_n_m_s, turned.damper, turned.rate_damping_n_m_s
        disturbances = turned.disturbances
    return BudgetInputs(principal, orbit, disturbances, wheel, damper, rate, given)


def _budget(inputs: BudgetInputs) -> PointingBudget:
    """core.pointing.budget.pointing_budget of the request's design, wheel and damper, in the request's axes."""
    try:
        budget = pointing_budget(inputs.principal.moments_kg_m2, inputs.orbit, inputs.disturbances,
                                 rate_damping_n_m_s=inputs.rate_damping_n_m_s,
                                 wheel_momentum_n_m_s=inputs.wheel_momentum_n_m_s, damper=inputs.damper)
    except WheelNotAlongPitchError as exc:
        raise RequestError(str(exc), field="wheel_momentum_n_m_s") from None
    return results_in_given_axes(budget, inputs.principal.dcm_body_from_given) if inputs.given else budget


@router.post("/pointing-budget", operation_id="pointing-budget-compute", response_model=PointingBudgetResponse,
             summary="Steady pointing error per disturbance source and in total.", responses=HEAVY_RESPONSES)
async def pointing_budget_route(
    req: Annotated[PointingBudgetRequest, Body(openapi_examples=POINTING_BUDGET_EXAMPLES)], request: Request
) -> Response:
    """Steady pointing error per disturbance source and in total, exact for the linear model.

    Constant torques go through the static stiffness, orbit harmonics through the frequency
    response at k n; a mode forced at its own frequency, a zero static stiffness or a diverging
    mode makes a source `bounded: false` with the mode named. Sources add by superposition. An
    eccentric orbit adds the line `eccentricity` (forced pitch 2e / (3 Kz - 1) to first order).
    With `nonlinear_check` the full dynamics are integrated with the same disturbances (core.simulation.nonlinear).
    A pitch wheel (`wheel_momentum_n_m_s` = [0, 0, hz]) and a `damper` (rate or spherical) make the plant the
    linear gyrostat of core.gyrostat.model; the nonlinear check integrates them too.
    """
    inputs = _prepare(req)

    def work() -> Response:
        budget = _budget(inputs)
        check = None
        if req.nonlinear_check is not None:
            check = nonlinear_check(inputs.principal.moments_kg_m2, inputs.orbit, inputs.disturbances,
                                    inputs.rate_damping_n_m_s, orbits=req.nonlinear_check.orbits, budget=budget,
                                    wheel_momentum_n_m_s=inputs.wheel_momentum_n_m_s, damper=inputs.damper)
        out = budget_response(req, inputs.principal, inputs.orbit, budget, check)
        return json_response(out.model_dump(mode="json"))

    return await run_heavy(request, work)


@router.post("/plots/pointing-budget", operation_id="plots-pointing-budget-post",
             summary="Pointing budget bar chart (SVG or PNG)", response_class=Response, tags=["plots"],
             responses=image_responses("Peak angle per source and axis"))
async def pointing_budget_plot(
    req: Annotated[PointingBudgetPlotRequest, Body(openapi_examples=POINTING_BUDGET_EXAMPLES)], request: Request
) -> Response:
    """Bar chart of the budget: the steady peak angle (deg) about x, y, z for each source and the total."""
    fmt = picture_format(req.format, request.headers.get("accept"))
    inputs = _prepare(req)

    def work() -> Response:
        budget = _budget(inputs)
        with rendering():
            data = figure_bytes(pointing_budget_figure(budget, req.width_px, req.height_px), fmt)
        return picture_response(data, fmt, "pointing-budget")

    return await run_heavy(request, work)
