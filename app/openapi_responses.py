"""What each operation declares it sends, in one place: media types, binary bodies, format names.

A generated client (docs/clients.md) reads one representation per status code, so an operation that
answers in several representations is declared so a generator can still receive each:

- all non-JSON bodies are binary schemas (``type: string, format: binary``): the client hands back a
  file object whatever the media type, and the bytes are exactly what the server sent;
- pictures (SVG or PNG) and sweep run tables (CSV, NDJSON, Arrow, Parquet) are one operation each,
  the representation chosen by its ``format`` parameter (or the Accept header);
- an operation whose main answer is JSON (``/v1/simulate``, ``/v1/batch/stability``) keeps JSON and
  negotiates the tables by Accept; its table twin (the same path + ``/table``, operationId + ``-table``)
  takes ``format`` (csv by default) and sends only tables, so a generated client has one call per kind of
  answer (a typed model, or a file).
"""

from enum import StrEnum
from typing import Annotated

from fastapi import Depends, FastAPI, Query, Request
from fastapi.routing import APIRoute
from starlette.responses import Response

from .arrow_io import ARROW, PARQUET
from .pictures.render import FORMATS
from .responses import CSV, NDJSON

SVG, PNG = FORMATS["svg"], FORMATS["png"]

MEDIA = {"csv": CSV, "ndjson": NDJSON, "arrow": ARROW, "parquet": PARQUET, "svg": SVG, "png": PNG}
"""Media type of each format name a ``format`` parameter takes."""

BODY_TEXT = {
    CSV: "CSV (UTF-8) with a header row; an empty field where a value is undefined.",
    NDJSON: "NDJSON: one JSON object per line.",
    ARROW: "An Apache Arrow IPC stream: one record batch per chunk, column names as in the CSV.",
    PARQUET: "An Apache Parquet file, column names as in the CSV.",
    SVG: "An SVG document (UTF-8), width and height in px.",
    PNG: "A PNG image (RGBA).",
}


class TableFormat(StrEnum):
    """A table representation of a JSON answer."""

    csv = "csv"
    arrow = "arrow"
    parquet = "parquet"


def binary(media: str) -> dict:
    """The schema of a non-JSON body: bytes (a generated client returns a file object)."""
    return {"type": "string", "format": "binary", "description": BODY_TEXT[media]}


def content(media_types, examples: dict | None = None) -> dict:
    """An OpenAPI content map: a binary schema per media type, with optional examples by media type."""
    out = {}
    for media in media_types:
        out[media] = {"schema": binary(media)}
        if examples and media in examples:
            out[media]["example"] = examples[media]
    return out


def error(description: str) -> dict:
    from .schemas.errors import ErrorBody

    return {"model": ErrorBody, "description": description}


def picture_responses(what: str) -> dict:
    """200 as SVG or PNG (both binary: the client returns a file), 406 as the ErrorBody."""
    return {
        200: {
            "description": f"{what}: SVG (image/svg+xml, the default) or PNG (image/png) of the requested size, "
                           "by the format field or the Accept header.",
            "content": content((SVG, PNG)),
        },
        406: error("The Accept header allows neither image/svg+xml nor image/png."),
    }


def alternatives(description: str, media_types, examples: dict | None = None) -> dict:
    """A 200 that is JSON (the response_model) or, by Accept, one of media_types; 406 when none fits."""
    names = ", ".join(media_types)
    return {
        200: {"description": description, "content": content(media_types, examples)},
        406: error(f"The Accept header allows neither application/json nor any of {names}."),
    }


def tables(description: str, media_types, examples: dict | None = None) -> dict:
    """A 200 that is only tables (no JSON), chosen by format or Accept; 406 when none fits."""
    return {
        200: {"description": description, "content": content(media_types, examples)},
        406: error(f"The Accept header allows none of {', '.join(media_types)}."),
    }


def format_as_accept(request: Request, format: TableFormat) -> None:
    """Let ``?format=NAME`` stand for ``Accept: its media type``: the route then negotiates as usual and
    does not see format among its query parameters (POST /v1/batch/stability refuses unknown ones)."""
    from urllib.parse import urlencode

    headers = [(k, v) for k, v in request.scope["headers"] if k != b"accept"]
    request.scope["headers"] = headers + [(b"accept", MEDIA[format.value].encode())]
    query = [(k, v) for k, v in request.query_params.multi_items() if k != "format"]
    request.scope["query_string"] = urlencode(query).encode()
    for cached in ("_headers", "_query_params"):  # Request caches both; read them again from the scope
        request.__dict__.pop(cached, None)


def table_format(
    request: Request,
    format: Annotated[TableFormat, Query(description="csv (the default), arrow or parquet: the table sent.")]
    = TableFormat.csv,
) -> None:
    format_as_accept(request, format)


TABLE_TWINS = {
    "simulate-run": "The time history as a table (CSV, Arrow or Parquet) chosen by format.",
    "batch-stability": "Classify many designs at once, answered as a table (CSV, Arrow or Parquet).",
}
"""Operations with a JSON answer whose tables get their own operation: path + /table, id + -table."""

TABLE_MEDIA = (CSV, ARROW, PARQUET)


def add_table_twins(app: FastAPI, routers) -> None:
    """Register, for each TABLE_TWINS operation of routers, its endpoint at path + /table taking a format."""
    for route in [r for router in routers for r in router.routes]:
        if not isinstance(route, APIRoute) or route.operation_id not in TABLE_TWINS:
            continue
        kept = {code: r for code, r in route.responses.items() if str(code) not in ("200", "406")}
        ok = route.responses.get(200, {}).get("content", {})
        examples = {media: c["example"] for media, c in ok.items() if "example" in c}
        app.router.add_api_route(
            route.path + "/table",
            route.endpoint,
            methods=sorted(route.methods),
            operation_id=route.operation_id + "-table",
            summary=TABLE_TWINS[route.operation_id],
            description=(route.description or "") + "\n\nThe same computation as " + route.path
                        + "; the answer is the table named by format, never JSON.",
            tags=route.tags,
            response_class=Response,
            responses={**tables("The table, in the representation named by format.", TABLE_MEDIA, examples), **kept},
            dependencies=[Depends(table_format)],
            openapi_extra=route.openapi_extra,
        )
