"""Request ids, structured access logs and Prometheus metrics.

:class:`Observability` is the outermost ASGI middleware, so it sees every response (401, 413,
CORS preflights and 500s included):

* Request id: an incoming ``X-Request-ID`` is kept if it is well formed (1-128 characters of
  ``A-Z a-z 0-9 . _ : -``), else a new one (32 hex digits) is made. It is echoed in the
  ``X-Request-ID`` response header and never put in a body, so bodies stay deterministic.
* Access log: one JSON line per request on the ``app.access`` logger (standard output): time,
  method, path, route, status, duration_ms, bytes, request_id, client. No headers, no query
  string and no body are logged (so no API key ever is).
* Metrics at ``GET /metrics`` (Prometheus text format) from a per-app CollectorRegistry: request
  counts, latencies and errors per route *template* (``/v1/simulate``, never a raw URL; anything
  unrouted is ``unmatched``), so label cardinality stays bounded; computation time in the worker
  pool; queue, running and abandoned computations; rejected heavy requests.
"""

import asyncio
import json
import logging
import re
import sys
import time
import uuid
from datetime import UTC, datetime

from fastapi import APIRouter, FastAPI, Request
from prometheus_client import CONTENT_TYPE_LATEST, CollectorRegistry, Counter, Gauge, Histogram, generate_latest
from starlette.requests import ClientDisconnect
from starlette.responses import Response
from starlette.routing import Match, Mount

from .errors import json_error

log = logging.getLogger("app")
access_log = logging.getLogger("app.access")

REQUEST_ID_HEADER = "X-Request-ID"
_REQUEST_ID = re.compile(rb"[A-Za-z0-9._:-]{1,128}")
METHODS = frozenset({"GET", "HEAD", "POST", "PUT", "PATCH", "DELETE", "OPTIONS"})
"""Method label values; any other method is counted as OTHER (clients choose methods)."""
CLIENT_GONE = 499
"""Status recorded (never sent) for a request whose client disconnected before any response: nginx's 499,
so a disconnect is neither logged nor counted as a 500."""
LATENCY_BUCKETS_S = (0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0, 30.0, 60.0)


class Metrics:
    """The app's metrics, in their own registry (no process-global state)."""

    def __init__(self):
        self.registry = CollectorRegistry(auto_describe=True)
        r = self.registry
        self.requests = Counter("gg_http_requests", "HTTP requests answered (count).",
                                ("method", "route", "status"), registry=r)
        self.errors = Counter("gg_http_errors", "HTTP responses with status >= 400 (count).",
                              ("method", "route", "status"), registry=r)
        self.latency = Histogram("gg_http_request_duration_seconds",
                                 "Time from request to the last byte of the response (s).",
                                 ("method", "route"), buckets=LATENCY_BUCKETS_S, registry=r)
        self.in_progress = Gauge("gg_http_requests_in_progress", "HTTP requests being handled (count).",
                                 registry=r)
        self.compute_seconds = Histogram("gg_compute_seconds", "Time of one computation in a worker thread (s).",
                                         ("route",), buckets=LATENCY_BUCKETS_S, registry=r)
        self.compute_rejected = Counter("gg_compute_rejected", "Heavy requests answered 503 (count), by reason: "
                                        "busy (queue full), timeout (GG_COMPUTE_TIMEOUT_S) or key_quota "
                                        "(GG_MAX_COMPUTE_PER_KEY).", ("reason",), registry=r)
        for reason in ("busy", "timeout", "key_quota"):
            self.compute_rejected.labels(reason)
        self.compute_running = Gauge("gg_compute_running", "Computations holding a worker (count).", registry=r)
        self.compute_waiting = Gauge("gg_compute_waiting", "Heavy requests waiting for a worker (count).",
                                     registry=r)
        self.read_timeouts = Counter("gg_http_read_timeouts", "Requests cut off with 408 because their headers "
                                     "(GG_HEADER_TIMEOUT_S) or body (GG_BODY_TIMEOUT_S) came too slowly (count).",
                                     ("phase",), registry=r)
        for phase in ("headers", "body"):
            self.read_timeouts.labels(phase)
        self.body_bytes_held = Gauge("gg_http_body_bytes_held", "Request body bytes held in memory across all "
                                     "connections (bytes; at most GG_MAX_BUFFERED_BODY_BYTES).", registry=r)
        self.body_budget_refused = Gauge("gg_http_body_budget_refused", "Requests answered 503 because their body "
                                         "did not fit GG_MAX_BUFFERED_BODY_BYTES (count).", registry=r)
        self.tenant_requests = Counter("gg_tenant_requests", "Requests per API key name, when GG_API_KEYS is set "
                                       "(count).", ("tenant", "status"), registry=r)
        self.storage_faults = Counter("gg_sweeps_storage_faults", "Sweeps databases moved aside because they could "
                                      "not be opened or failed their integrity check, or damaged run tables "
                                      "found (count).", ("kind",), registry=r)
        for kind in ("moved_aside", "damaged_table"):
            self.storage_faults.labels(kind)
        self.sweeps_degraded = Gauge("gg_sweeps_degraded", "1 while sweeps are unavailable because of their "
                                     "storage, else 0.", registry=r)
        self.compute_abandoned = Gauge("gg_compute_abandoned", "Computations still running after their request "
                                       "timed out (count).", registry=r)

    def watch_budget(self, budget) -> None:
        """Read the request body budget at scrape time."""
        self.body_bytes_held.set_function(lambda: budget.held_bytes)
        self.body_budget_refused.set_function(lambda: budget.refused)

    def watch_pool(self, pool) -> None:
        """Read the pool's gauges at scrape time."""
        self.compute_running.set_function(lambda: pool.statistics()["running"])
        self.compute_waiting.set_function(lambda: pool.statistics()["waiting"])
        self.compute_abandoned.set_function(lambda: pool.abandoned)


def route_label(app, scope) -> str:
    """The route template that served this request (bounded set), else "unmatched"."""
    route = scope.get("route")
    path = getattr(route, "path", None)
    if isinstance(path, str):
        return path
    # plain Starlette routes (/openapi.json, /docs) and mounts do not record themselves in the scope
    for candidate in getattr(getattr(app, "router", None), "routes", ()):
        try:
            match, _ = candidate.matches(scope)
        except Exception:  # pragma: no cover - defensive: a label is never worth a failure
            continue
        if match == Match.FULL:
            path = getattr(candidate, "path", None)
            if isinstance(candidate, Mount):
                return path + "/{path}"
            if isinstance(path, str):
                return path
    return "unmatched"


class _Stdout(logging.StreamHandler):
    """A handler that writes to whatever sys.stdout is at the time (survives test capture)."""

    def __init__(self):
        super().__init__(sys.stdout)

    @property
    def stream(self):
        return sys.stdout

    @stream.setter
    def stream(self, value):
        pass


def configure_access_log() -> None:
    """One JSON line per record, on standard output; set up once per process."""
    if not any(isinstance(h, _Stdout) for h in access_log.handlers):
        handler = _Stdout()
        handler.setFormatter(logging.Formatter("%(message)s"))
        access_log.addHandler(handler)
    access_log.setLevel(logging.INFO)
    access_log.propagate = False


class Observability:
    """Outermost middleware: request id, access log line, request metrics (see the module docstring)."""

    def __init__(self, app, fastapi_app, metrics: Metrics, log_requests: bool = True):
        self.app = app
        self.fastapi_app = fastapi_app
        self.metrics = metrics
        self.log_requests = log_requests

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        start = time.perf_counter()
        request_id = None
        for name, value in scope.get("headers", ()):
            if name == b"x-request-id":
                if _REQUEST_ID.fullmatch(value):
                    request_id = value.decode("ascii")
                break
        if request_id is None:
            request_id = uuid.uuid4().hex
        scope.setdefault("state", {})["request_id"] = request_id
        rid = request_id.encode("ascii")
        status, sent, started = 500, 0, False

        async def send_with_id(message):
            nonlocal status, sent, started
            if message["type"] == "http.response.start":
                started = True
                status = message["status"]
                headers = [(k, v) for k, v in message.get("headers", ()) if k.lower() != b"x-request-id"]
                headers.append((b"x-request-id", rid))
                message = {**message, "headers": headers}
            elif message["type"] == "http.response.body":
                sent += len(message.get("body", b""))
            await send(message)

        self.metrics.in_progress.inc()
        try:
            await self.app(scope, receive, send_with_id)
        except asyncio.CancelledError:  # the client went away (or the server is stopping) mid-request
            if not started:
                status = CLIENT_GONE
            raise
        except ClientDisconnect:  # the client went away while its body was read: not a server error
            if not started:
                status = CLIENT_GONE
        except OSError as exc:  # the connection broke while the response was written
            if not started:
                status = CLIENT_GONE
            log.info("connection lost on %s %s (request id %s): %s", scope.get("method"), scope.get("path"),
                     request_id, exc)
        except Exception as exc:
            status = 500
            log.error("unhandled error on %s %s (request id %s)", scope.get("method"), scope.get("path"),
                      request_id, exc_info=exc)
            if not started:
                await json_error(500, [{"field": None, "message": "internal server error"}],
                                 {REQUEST_ID_HEADER: request_id})(scope, receive, send)
        else:
            if not started:  # the app returned without answering: the client disconnected first
                status = CLIENT_GONE
        finally:
            self.metrics.in_progress.dec()
            self._record(scope, status, time.perf_counter() - start, sent, request_id)

    def _record(self, scope, status: int, seconds: float, sent: int, request_id: str) -> None:
        method = scope.get("method", "")
        method_label = method if method in METHODS else "OTHER"
        route = route_label(self.fastapi_app, scope)
        m = self.metrics
        m.requests.labels(method_label, route, str(status)).inc()
        m.latency.labels(method_label, route).observe(seconds)
        if status >= 400:
            m.errors.labels(method_label, route, str(status)).inc()
        tenant = scope.get("state", {}).get("tenant")
        if tenant is not None:
            m.tenant_requests.labels(tenant, str(status)).inc()
        if self.log_requests:
            client = scope.get("client")
            access_log.info(json.dumps({
                "time": datetime.now(UTC).isoformat(timespec="milliseconds").replace("+00:00", "Z"),
                "method": method[:16],
                "path": scope.get("path", "")[:256],
                "route": route,
                "status": status,
                "duration_ms": round(seconds * 1000.0, 3),
                "bytes": sent,
                "request_id": request_id,
                "client": client[0] if client else None,
                **({"tenant": tenant} if tenant is not None else {}),
            }, separators=(",", ":")))


router = APIRouter(include_in_schema=False)


@router.get("/metrics")
async def metrics(request: Request) -> Response:
    """Prometheus metrics of this server (text exposition format)."""
    return Response(generate_latest(request.app.state.metrics.registry), media_type=CONTENT_TYPE_LATEST)


def install_observability(app: FastAPI) -> None:
    """Add /metrics and the outermost Observability middleware (call last in create_app)."""
    settings = app.state.settings
    app.state.metrics = Metrics()
    if getattr(app.state, "body_budget", None) is not None:
        app.state.metrics.watch_budget(app.state.body_budget)
    if settings.access_log:
        configure_access_log()
    app.include_router(router)
    app.add_middleware(Observability, fastapi_app=app, metrics=app.state.metrics, log_requests=settings.access_log)
