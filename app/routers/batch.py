"""POST /v1/batch/stability: stability of many designs per request, JSON or CSV in and out."""

from fastapi import APIRouter, Request
from starlette.responses import Response

from ..arrow_io import ARROW, PARQUET, SUFFIX, TABLE_TYPES, table_bytes
from ..batch_output import arrow_table, compute, csv_body, json_payload
from ..batch_table import parse_csv, parse_json, parse_table
from ..compute import run_heavy
from ..errors import UnsupportedMediaTypeError
from ..openapi_responses import TABLE_MEDIA, alternatives
from ..responses import CSV, JSON, dumps, negotiate
from ..schemas.batch import (
    BATCH_EXAMPLES,
    CSV_REQUEST_EXAMPLE,
    CSV_RESPONSE_EXAMPLE,
    ORBIT_QUERY,
    BatchStabilityResponse,
)
from ..schemas.errors import HEAVY_RESPONSES, ErrorBody

router = APIRouter(prefix="/v1/batch", tags=["batch"])

CSV_TYPES = ("text/csv", "application/csv")
JSON_TYPES = ("application/json",)


QUERY_PARAMETERS = [
    {"name": name, "in": "query", "required": False, "schema": {"type": "number"},
     "description": f"CSV, Arrow and Parquet bodies only: {text}"}
    for name, text in (
        ("altitude_km", "altitude of the one circular orbit of every row (km)."),
        ("radius_km", "orbit radius (km)."),
        ("period_s", "orbital period (s)."),
        ("mean_motion_rad_s", "mean motion (rad/s)."),
        ("mu_km3_s2", "gravitational parameter of the central body (km^3/s^2); Earth by default."),
        ("body_radius_km", "radius of the central body (km); Earth by default."),
    )
] + [{"name": "include", "in": "query", "required": False, "schema": {"type": "string"},
      "description": "CSV, Arrow and Parquet bodies only: optional column groups, comma-separated "
                     "(see the JSON field include)."}]
assert [p["name"] for p in QUERY_PARAMETERS] == list(ORBIT_QUERY) + ["include"]


@router.post(
    "/stability",
    operation_id="batch-stability",
    summary="Classify many designs at once, JSON or CSV in and out.",
    response_model=BatchStabilityResponse,
    openapi_extra={
        "parameters": QUERY_PARAMETERS,
        "requestBody": {
            "required": True,
            "content": {
                "application/json": {
                    "schema": {"$ref": "#/components/schemas/BatchStabilityRequest"},  # app.openapi adds it
                    "examples": BATCH_EXAMPLES,
                },
                "text/csv": {
                    "schema": {  # binary: a generated client sends a file's bytes as they are
                        "type": "string",
                        "format": "binary",
                        "description": (
                            "Header Ix,Iy,Iz[,altitude_km|radius_km|period_s|mean_motion_rad_s], then one design "
                            "per line (kg m^2; the fourth column gives each row's orbit, else use the query)."
                        ),
                    },
                    "example": CSV_REQUEST_EXAMPLE,
                },
                ARROW: {"schema": {"type": "string", "format": "binary", "description": (
                    "An Arrow IPC stream (or file) with the CSV body's columns Ix, Iy, Iz[, orbit size], numeric, "
                    "no nulls; the CSV body's query parameters apply.")}},
                PARQUET: {"schema": {"type": "string", "format": "binary", "description": (
                    "A Parquet file with the CSV body's columns; the CSV body's query parameters apply.")}},
            },
        },
    },
    responses={
        **alternatives(
            "Equal-length columns, one entry per row. JSON by default (CSV by default for a CSV body); by Accept "
            "CSV with a header row (an empty field for null), Arrow or Parquet (null on error rows, labels "
            "dictionary-encoded, units in the field metadata, the rest of the JSON response as JSON text under the "
            "schema metadata key gg_attitude); an Arrow or Parquet body is answered in its own format by default. "
            "POST /v1/batch/stability/table takes the representation as format instead.",
            TABLE_MEDIA, {CSV: CSV_RESPONSE_EXAMPLE},
        ),
        415: {"model": ErrorBody, "description": "The body is none of JSON, CSV, Arrow and Parquet."},
        **HEAVY_RESPONSES,
        413: {"model": ErrorBody, "description": "Request body larger than GG_MAX_BATCH_BODY_BYTES."},
    },
)
async def batch_stability_route(request: Request) -> Response:
    """K parameters, verdicts, regions, frequencies and margins of up to GG_MAX_BATCH_ROWS designs at once."""
    media_in = request.headers.get("content-type", "").split(";")[0].strip().lower()
    if media_in in CSV_TYPES:
        parse, offered = parse_csv, (CSV, JSON, ARROW, PARQUET)
    elif media_in in JSON_TYPES or media_in.endswith("+json"):
        parse, offered = parse_json, (JSON, CSV, ARROW, PARQUET)
    elif media_in in TABLE_TYPES:
        def parse(body, query, settings):
            return parse_table(body, query, settings, media_in)
        offered = (PARQUET, ARROW, JSON, CSV) if media_in == PARQUET else (ARROW, PARQUET, JSON, CSV)
    else:
        raise UnsupportedMediaTypeError(
            f"send the designs as JSON (Content-Type: application/json), CSV (Content-Type: text/csv), an Arrow "
            f"IPC stream ({ARROW}) or Parquet ({PARQUET}); found Content-Type {media_in or 'none'!r}",
            field="Content-Type")
    media_out = negotiate(request.headers.get("accept"), offered)
    body = await request.body()
    query = dict(request.query_params)
    settings = request.app.state.settings

    def work() -> Response:
        result = compute(parse(body, query, settings))
        headers = {"X-Batch-Rows": str(result.rows), "X-Batch-Error-Rows": str(len(result.errors))}
        if media_out == CSV:
            headers["Content-Disposition"] = 'attachment; filename="stability.csv"'
            return Response(csv_body(result), media_type="text/csv; charset=utf-8", headers=headers)
        if media_out in (ARROW, PARQUET):
            headers["Content-Disposition"] = f'attachment; filename="stability.{SUFFIX[media_out]}"'
            return Response(table_bytes(arrow_table(result), media_out), media_type=media_out, headers=headers)
        return Response(dumps(json_payload(result)), media_type=JSON, headers=headers)

    return await run_heavy(request, work)
