"""POST /v1/pointing-budget (JSON) and POST /v1/plots/pointing-budget (bar chart, SVG or PNG).

The budget is the exact steady periodic response of the linear model (core.pointing_budget);
the optional nonlinear check integrates the full dynamics. Both run in the worker pool.
"""

from typing import Annotated

from fastapi import APIRouter, Body, Request
from pydantic import Field
from starlette.responses import Response

from core.pointing_budget import nonlinear_check, pointing_budget

from ..compute import run_heavy
from ..errors import RequestError
from ..pictures.pointing_budget import pointing_budget_figure
from ..pictures.render import figure_bytes, rendering
from ..responses import json_response
from ..schemas.errors import HEAVY_RESPONSES
from ..schemas.inertia import InertiaOut, core_inertia
from ..schemas.orbit import OrbitOut
from ..schemas.disturbances import (
    POINTING_BUDGET_EXAMPLES,
    NonlinearCheckOut,
    PointingBudgetRequest,
    PointingBudgetResponse,
    SourceOut,
    core_disturbances,
)
from ..schemas.plots import FORMAT_DESCRIPTION, ImageFormat, height_field, width_field
from .plots import image_responses, picture_format, picture_response

router = APIRouter(prefix="/v1", tags=["pointing-budget"])


class PointingBudgetPlotRequest(PointingBudgetRequest):
    """A /v1/pointing-budget request, drawn: peak angle per source and axis (the nonlinear check is not drawn)."""

    format: ImageFormat | None = Field(None, description=FORMAT_DESCRIPTION)
    width_px: int = width_field(700)
    height_px: int = height_field(450)


def _prepare(req: PointingBudgetRequest):
    principal = core_inertia(req.inertia_kg_m2)
    orbit = req.orbit.to_core(allow_eccentric=True)
    if req.nonlinear_check is not None and not orbit.is_circular:
        raise RequestError("the nonlinear check is for circular orbits: expected eccentricity 0, found "
                           f"{orbit.eccentricity:g}", field="nonlinear_check")
    return principal, orbit, core_disturbances(req.disturbances, orbit)


@router.post("/pointing-budget", operation_id="pointing-budget-compute", response_model=PointingBudgetResponse,
             responses=HEAVY_RESPONSES)
async def pointing_budget_route(
    req: Annotated[PointingBudgetRequest, Body(openapi_examples=POINTING_BUDGET_EXAMPLES)], request: Request
) -> Response:
    """Steady pointing error per disturbance source and in total, exact for the linear model.

    Constant torques go through the static stiffness, orbit harmonics through the frequency
    response at k n; a mode forced at its own frequency, a zero static stiffness or a diverging
    mode makes a source `bounded: false` with the mode named. Sources add by superposition. An
    eccentric orbit adds the line `eccentricity` (forced pitch 2e / (3 Kz - 1) to first order).
    With `nonlinear_check` the full dynamics are integrated with the same disturbances.
    """
    principal, orbit, disturbances = _prepare(req)

    def work() -> Response:
        budget = pointing_budget(principal.moments_kg_m2, orbit, disturbances, rate_damping_n_m_s=req.rate_damping_n_m_s)
        check = None
        if req.nonlinear_check is not None:
            check = nonlinear_check(principal.moments_kg_m2, orbit, disturbances, req.rate_damping_n_m_s,
                                    orbits=req.nonlinear_check.orbits, budget=budget)
        out = PointingBudgetResponse(
            inertia=InertiaOut.from_core(principal, req.inertia_kg_m2), orbit=OrbitOut.from_core(orbit),
            model=budget.plant_description, mean_motion_rad_s=budget.mean_motion_rad_s,
            superposition=budget.superposition, notes=list(budget.notes),
            sources=[SourceOut.from_core(s) for s in budget.sources], total=SourceOut.from_core(budget.total),
            nonlinear_check=None if check is None else NonlinearCheckOut.from_core(check),
        )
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
    principal, orbit, disturbances = _prepare(req)

    def work() -> Response:
        budget = pointing_budget(principal.moments_kg_m2, orbit, disturbances, rate_damping_n_m_s=req.rate_damping_n_m_s)
        with rendering():
            data = figure_bytes(pointing_budget_figure(budget, req.width_px, req.height_px), fmt)
        return picture_response(data, fmt, "pointing-budget")

    return await run_heavy(request, work)
