"""POST /v1/simulate: time histories as JSON columns or CSV."""

from typing import Annotated

import numpy as np
from fastapi import APIRouter, Body, Request
from starlette.responses import Response

from core.eccentric_linear import simulate_linear_eccentric
from core.nonlinear import simulate_compiled
from core.simulate import sample_times, simulate_linear

from ..compute import run_heavy
from ..responses import CSV, csv_response, json_response, negotiate
from ..schemas.common import CONVENTIONS, HEAVY_RESPONSES, ErrorBody, core_inertia
from ..schemas.simulate import SIMULATE_EXAMPLES, SimulateRequest, SimulateResponse, payload, series_columns

router = APIRouter(prefix="/v1", tags=["simulate"])

CSV_EXAMPLE = (
    "time_s,alpha_x_rad,alpha_y_rad,alpha_z_rad,alpha_dot_x_rad_s,alpha_dot_y_rad_s,alpha_dot_z_rad_s,"
    "omega_x_rad_s,omega_y_rad_s,omega_z_rad_s,torque_x_n_m,torque_y_n_m,torque_z_n_m,jacobi_j\n"
    "0.0,0.017453292519943295,0.017453292519943295,0.017453292519943295,0.0,0.0,0.0,...\n"
)


@router.post(
    "/simulate",
    operation_id="simulate-run",
    response_model=SimulateResponse,
    responses={
        200: {
            "description": (
                "The time history. JSON by default; with Accept: text/csv the same columns as CSV with a "
                "header row (empty field where a value is undefined)."
            ),
            "content": {"text/csv": {"schema": {"type": "string"}, "example": CSV_EXAMPLE}},
        },
        406: {"model": ErrorBody, "description": "The Accept header allows neither application/json nor text/csv."},
        **HEAVY_RESPONSES,
    },
)
async def simulate(
    req: Annotated[SimulateRequest, Body(openapi_examples=SIMULATE_EXAMPLES)], request: Request
) -> Response:
    """Linear (exact) or nonlinear time history from an initial state, sampled evenly."""
    media = negotiate(request.headers.get("accept"))
    principal = core_inertia(req.inertia_kg_m2)
    orbit = req.orbit.to_core(allow_eccentric=True)
    duration_s = req.check_limits(request.app.state.settings, orbit.period_s)
    t = sample_times(duration_s, req.samples)
    alpha0 = req.initial.alpha()
    alpha_dot0 = np.asarray(req.initial.alpha_dot_rad_s, dtype=float)
    if req.model == "linear":  # eccentric: linearised about the periodic pitch libration (issue 17)
        run, options = (simulate_linear if orbit.is_circular else simulate_linear_eccentric), {}
    else:
        # the hard guard behind the cost estimate checked above (GG_MAX_INTEGRATOR_STEPS)
        options = {"max_steps": 2 * request.app.state.settings.max_integrator_steps}
        run = simulate_compiled
        if req.rtol is not None:
            options["rtol"] = req.rtol

    def work() -> Response:
        history = run(principal.moments_kg_m2, orbit, alpha0, alpha_dot0, t, torque=req.torque, **options)
        headers = {"X-Integrator-Success": "true" if history.success else "false"}
        if media == CSV:
            return csv_response(series_columns(req, history), "simulation.csv", headers)
        return json_response(payload(req, principal, orbit, alpha0, duration_s, history, CONVENTIONS), headers)

    return await run_heavy(request, work)
