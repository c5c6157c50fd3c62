"""POST /v1/simulate: time histories as JSON columns or CSV."""

from typing import Annotated

from fastapi import APIRouter, Body, Request
from starlette.responses import Response

from ..arrow_io import ARROW, PARQUET
from ..compute import run_heavy
from ..openapi_responses import CSV, TABLE_MEDIA, alternatives
from ..responses import JSON, negotiate
from ..schemas.errors import HEAVY_RESPONSES
from ..schemas.simulate import SIMULATE_EXAMPLES, SimulateRequest, SimulateResponse
from ..simulate_output import response
from ..simulation import prepare, run

router = APIRouter(prefix="/v1", tags=["simulate"])

OFFERED = (JSON, CSV, ARROW, PARQUET)

CSV_EXAMPLE = (
    "time_s,alpha_x_rad,alpha_y_rad,alpha_z_rad,alpha_dot_x_rad_s,alpha_dot_y_rad_s,alpha_dot_z_rad_s,"
    "omega_x_rad_s,omega_y_rad_s,omega_z_rad_s,torque_x_n_m,torque_y_n_m,torque_z_n_m,jacobi_j\n"
    "0.0,0.017453292519943295,0.017453292519943295,0.017453292519943295,0.0,0.0,0.0,...\n"
)


@router.post(
    "/simulate",
    operation_id="simulate-run",
    summary="Simulate the attitude motion from an initial state.",
    response_model=SimulateResponse,
    responses={
        **alternatives(
            "The time history. JSON by default; by Accept the same columns as CSV (text/csv, a header row, an "
            "empty field where a value is undefined), Arrow or Parquet (null where undefined, the unit in each "
            "field's metadata, the rest of the JSON response as JSON text under the schema metadata key "
            "gg_attitude). POST /v1/simulate/table takes the representation as format instead.",
            TABLE_MEDIA, {CSV: CSV_EXAMPLE},
        ),
        **HEAVY_RESPONSES,
    },
)
async def simulate(
    req: Annotated[SimulateRequest, Body(openapi_examples=SIMULATE_EXAMPLES)], request: Request
) -> Response:
    """Linear (exact) or nonlinear time history from an initial state, sampled evenly."""
    media = negotiate(request.headers.get("accept"), OFFERED)
    inputs = prepare(req, request.app.state.settings, allow_eccentric=True)

    def work() -> Response:
        return response(req, inputs, run(inputs, req.model), media)

    return await run_heavy(request, work)
