"""Errors reach HTTP here, and only here.

``ERROR_TABLE`` is the one table mapping error classes (the core's InputError family and the
web layer's own ServiceError family) to an HTTP status. Every error body has the same shape::

    {"detail": "<plain sentence naming the field>", "errors": [{"field": ..., "message": ...}]}

Request validation errors (pydantic) are rewritten into plain words by :func:`plain_message`.
Anything not in the table is a bug: 500 with a generic detail, logged with its traceback.
"""

import difflib
import json
import logging
import math
import typing

import orjson
from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from pydantic import BaseModel
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.responses import Response

from core.errors import (
    AttitudeError,
    DurationError,
    EulerSingularityError,
    InertiaNotPhysicalError,
    InputError,
    MassModelError,
    MassModelPartsError,
    NotTriaxialError,
    OrbitNotPhysicalError,
    OrbitOutOfRangeError,
    UnboundedScaleError,
)
from core.gyrostat.inputs import DamperCoefficientRangeError, DamperInertiaRangeError, RateDamperCoefficientRangeError
from core.gyrostat.stiff import StiffDamperError

log = logging.getLogger("app")


class ServiceError(Exception):
    """An error raised by the web layer; ``field`` names the request field it concerns."""

    def __init__(self, message: str, field: str | None = None, headers: dict | None = None):
        super().__init__(message)
        self.field = field
        self.headers = headers or {}


class RequestError(ServiceError):
    """Well-formed input that this endpoint does not support (e.g. an eccentric orbit)."""


class LimitExceededError(ServiceError):
    """A request exceeds a limit from the settings; the message states the limit."""


class NotAcceptableError(ServiceError):
    """No offered media type satisfies the Accept header."""


class BodyTooLargeError(ServiceError):
    """The request body is larger than GG_MAX_BODY_BYTES."""


class ServerBusyError(ServiceError):
    """Every worker is busy and the queue of heavy requests is full."""


class QueueFullError(ServiceError):
    """A queue the caller may fill (sweeps: GG_MAX_QUEUED_SWEEPS, or a key's quota) is full: 429, retry later."""


class ComputeTimeoutError(ServiceError):
    """A heavy request did not finish within GG_COMPUTE_TIMEOUT_S."""


class AuthenticationError(ServiceError):
    """GG_API_KEYS is set and the request carries no valid key."""


class NotFoundError(ServiceError):
    """The resource (e.g. a sweep id) does not exist."""


class ConflictError(ServiceError):
    """The request does not fit the resource's state (e.g. cancelling a finished sweep)."""


class UnsupportedMediaTypeError(ServiceError):
    """The request body's Content-Type is not one the endpoint reads (e.g. /v1/batch/stability: JSON or CSV)."""


ERROR_TABLE: dict[type[Exception], tuple[int, str | None]] = {
    # core errors (all ValueError): class -> (HTTP status, request field they concern)
    InertiaNotPhysicalError: (422, "inertia_kg_m2"),
    OrbitNotPhysicalError: (422, "orbit"),
    OrbitOutOfRangeError: (422, "orbit"),
    EulerSingularityError: (422, None),
    AttitudeError: (422, None),
    DurationError: (422, None),
    MassModelError: (422, "masses"),
    MassModelPartsError: (422, "mass_model"),
    NotTriaxialError: (422, "inertia_kg_m2"),
    DamperInertiaRangeError: (422, "damper.inertia_kg_m2"),
    DamperCoefficientRangeError: (422, "damper.coefficient_n_m_s"),
    RateDamperCoefficientRangeError: (422, "damper.coefficients_n_m_s"),
    StiffDamperError: (422, "damper"),
    UnboundedScaleError: (422, "statistics.interpretation"),
    InputError: (422, None),
    # the web layer's own errors
    RequestError: (422, None),
    LimitExceededError: (422, None),
    NotAcceptableError: (406, None),
    BodyTooLargeError: (413, None),
    ServerBusyError: (503, None),
    QueueFullError: (429, None),
    ComputeTimeoutError: (503, None),
    AuthenticationError: (401, None),
    NotFoundError: (404, None),
    ConflictError: (409, None),
    UnsupportedMediaTypeError: (415, None),
}
"""Error class -> (HTTP status, default field). Looked up along the class's MRO, so a core
subclass added later maps like its parent."""


def lookup(exc: BaseException) -> tuple[int, str | None] | None:
    """(status, field) for an exception from the table, or None if it is not a known error."""
    for cls in type(exc).__mro__:
        if cls in ERROR_TABLE:
            return ERROR_TABLE[cls]
    return None


def error_body(errors: list[dict]) -> dict:
    """The common body: detail joins the messages, each prefixed with its field."""
    parts = []
    for e in errors:
        field, message = e.get("field"), e["message"]
        # core messages already start with the quantity's name; do not repeat it
        parts.append(f"{field}: {message}" if field and not message.startswith(field.split(".")[0]) else message)
    return {"detail": "; ".join(parts), "errors": errors}


def json_error(status: int, errors: list[dict], headers: dict | None = None) -> Response:
    return Response(orjson.dumps(error_body(errors)), status_code=status, media_type="application/json",
                    headers=headers)


def error_response(exc: Exception) -> Response:
    """Response for an exception listed in ERROR_TABLE (used by handlers and middleware)."""
    found = lookup(exc)
    if found is None:  # pragma: no cover - callers check
        raise exc
    status, default_field = found
    field = getattr(exc, "field", None) or default_field
    message = str(exc)
    return json_error(status, [{"field": field, "message": message}], getattr(exc, "headers", None))


# --- pydantic validation errors in plain words -------------------------------------------------


SHOWN_CHARS = 60
"""A value quoted in a message is shortened to this many characters."""


def clip(text: str | None, limit: int = SHOWN_CHARS) -> str | None:
    """text shortened to at most limit characters, ending in "..." when cut: the one shortening of a
    client's input (value, field name, CSV cell) for a message."""
    return text if text is None or len(text) <= limit else text[: limit - 3] + "..."


def shown(value) -> str:
    """The value as the client wrote it (JSON notation), shortened (clip) for a message.

    The one helper every message that quotes an input value uses (request models, the bulk batch
    reader, pydantic errors in plain words).
    """
    if isinstance(value, float):
        if math.isnan(value):
            return "NaN"
        if math.isinf(value):
            return "Infinity" if value > 0 else "-Infinity"
        return f"{value:g}"
    if isinstance(value, (bytes, bytearray)):
        value = value.decode("utf-8", "replace")
    try:
        text = json.dumps(value, allow_nan=True)
    except (TypeError, ValueError, RecursionError):
        text = type(value).__name__
    return clip(text)


def _field_path(loc) -> str | None:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out or None


def _find_model(annotation):
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in typing.get_args(annotation):
        found = _find_model(arg)
        if found is not None:
            return found
    return None


def _model_at(model, path):
    for part in path:
        if isinstance(part, int):
            continue
        if model is None or part not in model.model_fields:
            return None
        model = _find_model(model.model_fields[part].annotation)
    return model


def _body_model(request: Request):
    endpoint = getattr(request.scope.get("route"), "endpoint", None)
    if endpoint is None:
        return None
    try:
        hints = typing.get_type_hints(endpoint)
    except Exception:  # pragma: no cover - annotations always resolve for our routes
        return None
    for name, hint in hints.items():
        if name != "return" and _find_model(hint) is not None:
            return _find_model(hint)
    return None


_COMPARE = {"greater_than": ">", "greater_than_equal": ">=", "less_than": "<", "less_than_equal": "<="}


def plain_message(err: dict, model=None) -> str:
    """One pydantic error -> a plain sentence (without the field name)."""
    kind = err.get("type", "")
    ctx = err.get("ctx") or {}
    value = err.get("input")
    loc = tuple(err.get("loc", ()))
    if kind == "missing":
        return "is required" if loc else "the request needs a JSON body (Content-Type: application/json)"
    if kind == "extra_forbidden":
        parent = _model_at(model, loc[:-1]) if model is not None else None
        if parent is None:
            return "is not a known field"
        allowed = [f.alias or name for name, f in parent.model_fields.items()]  # as clients spell them (from)
        close = difflib.get_close_matches(str(loc[-1])[:MAX_FIELD_CHARS], allowed, n=1)
        hint = f" (did you mean {close[0]}?)" if close else ""
        return f"is not a known field{hint}; allowed fields are {', '.join(allowed)}"
    if kind == "finite_number":
        return f"must be a finite number, found {shown(value)}"
    if kind in ("float_type", "float_parsing", "int_type", "int_parsing"):
        if isinstance(value, int) and not isinstance(value, bool) and abs(value) > 1e308:
            return f"is too large: a number with {len(str(abs(value)))} digits"
        what = "an integer" if kind.startswith("int") else "a number"
        return f"must be {what}, found {shown(value)}"
    if kind == "int_from_float":
        return f"must be a whole number, found {shown(value)}"
    if kind in _COMPARE:
        limit = next(iter(ctx.values()), None)
        bound = f"{limit:g}" if isinstance(limit, (int, float)) else str(limit)
        return f"must be {_COMPARE[kind]} {bound}, found {shown(value)}"
    if kind == "literal_error":
        return f"must be one of {ctx.get('expected', '')}; found {shown(value)}"
    if kind == "too_short":
        return f"must have at least {ctx.get('min_length')} entries, found {ctx.get('actual_length')}"
    if kind == "too_long":
        return f"must have at most {ctx.get('max_length')} entries, found {ctx.get('actual_length')}"
    if kind == "list_type":
        return f"must be a list (JSON array), found {shown(value)}"
    if kind in ("model_type", "model_attributes_type", "dict_type"):
        if not loc and isinstance(value, (bytes, bytearray, str)):
            return "the request body must be a JSON object sent with Content-Type: application/json"
        return f"must be an object (JSON object), found {shown(value)}"
    if kind == "string_type":
        return f"must be a string, found {shown(value)}"
    if kind == "bool_type":
        return f"must be true or false, found {shown(value)}"
    if kind == "json_invalid":
        return f"the request body is not valid JSON: {ctx.get('error', 'decode error')}"
    if kind == "value_error" and "error" in ctx:
        return str(ctx["error"])
    msg = str(err.get("msg", "is not valid"))
    return msg[:1].lower() + msg[1:]


MAX_REPORTED_ERRORS = 20
"""At most this many problems are listed (then a count of the rest), so a body with 50,000 bad
entries gets a short answer, not a response larger than the request."""
MAX_FIELD_CHARS = 120
"""Longer field names (a client may send any key) are shortened in errors."""


def validation_errors(exc: RequestValidationError, model=None) -> list[dict]:
    errors = exc.errors()
    out = []
    for err in errors[:MAX_REPORTED_ERRORS]:
        loc = tuple(err.get("loc", ()))
        if loc and loc[0] == "body":
            loc = loc[1:]
        field = None if err.get("type") == "json_invalid" else clip(_field_path(loc), MAX_FIELD_CHARS)
        out.append({"field": field, "message": plain_message({**err, "loc": loc}, model)})
    if len(errors) > MAX_REPORTED_ERRORS:
        rest = len(errors) - MAX_REPORTED_ERRORS
        out.append({"field": None, "message": f"and {rest} more problem{'s' if rest > 1 else ''} of the same kinds"})
    return out


# --- handlers -------------------------------------------------------------------------------


async def _table_handler(request: Request, exc: Exception) -> Response:
    if lookup(exc) is None:  # a plain ValueError etc. that happens to subclass nothing we know
        return await _internal_error(request, exc)
    return error_response(exc)


async def _validation_handler(request: Request, exc: RequestValidationError) -> Response:
    return json_error(422, validation_errors(exc, _body_model(request)))


def _unparsable_body(cause: BaseException) -> str:
    """Why FastAPI could not parse a JSON body (it reports only "There was an error parsing the body")."""
    if isinstance(cause, RecursionError):
        return "the request body is not valid JSON: arrays or objects are nested too deeply"
    if isinstance(cause, UnicodeDecodeError):
        return f"the request body is not valid JSON: it is not UTF-8 text ({cause.reason} at byte {cause.start})"
    return f"the request body is not valid JSON ({type(cause).__name__})"


async def _http_handler(request: Request, exc: StarletteHTTPException) -> Response:
    headers = getattr(exc, "headers", None)
    if exc.status_code == 400 and exc.__cause__ is not None and exc.detail == "There was an error parsing the body":
        # a body that json.loads cannot even decode: invalid input like any other malformed JSON (422)
        return json_error(422, [{"field": None, "message": _unparsable_body(exc.__cause__)}])
    message = str(exc.detail)
    if exc.status_code == 405:
        # Starlette's Allow names only the methods of the first route on this path; list them all
        allowed = _allowed_methods(request)
        if allowed:
            headers = {**(headers or {}), "Allow": ", ".join(allowed)}
            message = f"{request.method} is not allowed on {request.url.path}; allowed: {', '.join(allowed)}"
    return json_error(exc.status_code, [{"field": None, "message": message}], headers)


def _allowed_methods(request: Request) -> list[str]:
    from starlette.routing import Match

    routes = getattr(request.app, "routes", ())
    try:  # FastAPI >= 0.16x nests included routers; this yields their effective routes (full paths)
        from fastapi.routing import _iter_included_route_candidates

        routes = list(_iter_included_route_candidates(routes))
    except ImportError:  # pragma: no cover - older FastAPI: app.routes is already flat
        pass
    methods = set()
    for route in routes:
        route_methods = getattr(route, "methods", None)
        if not route_methods:
            continue
        try:
            match, _ = route.matches(request.scope)
        except Exception:  # pragma: no cover - defensive
            continue
        if match in (Match.PARTIAL, Match.FULL):
            methods |= set(route_methods)
    order = ["GET", "HEAD", "POST", "PUT", "PATCH", "DELETE", "OPTIONS"]
    return sorted(methods, key=lambda m: (order.index(m) if m in order else len(order), m))


async def _internal_error(request: Request, exc: Exception) -> Response:
    log.exception("unhandled error on %s %s", request.method, request.url.path, exc_info=exc)
    return json_error(500, [{"field": None, "message": "internal server error"}])


def install_error_handlers(app: FastAPI) -> None:
    """Register the table's handlers (subclasses are found along the MRO by Starlette)."""
    app.add_exception_handler(InputError, _table_handler)
    app.add_exception_handler(ServiceError, _table_handler)
    app.add_exception_handler(RequestValidationError, _validation_handler)
    app.add_exception_handler(StarletteHTTPException, _http_handler)
    app.add_exception_handler(Exception, _internal_error)
