"""The ASGI app: ``app.main:app``, built by :func:`create_app`.

Serve it with ``python -m app.server --host 127.0.0.1 --port 8000`` (``make serve``): uvicorn plus the
header deadline and shutdown grace period of app.server.
"""

import logging
import time
from contextlib import asynccontextmanager

import anyio.to_thread
from fastapi import FastAPI
from fastapi.middleware.cors import CORSMiddleware
from fastapi.openapi.docs import get_redoc_html
from fastapi_offline import FastAPIOffline
from prometheus_client import Gauge
from starlette.requests import Request
from starlette.responses import HTMLResponse

from core.eccentric import chart as eccentric_chart
from core.simulation import nonlinear

from . import __version__, openapi
from .compute import install_limiter
from .errors import install_error_handlers
from .middleware import ApiKeyAuth, BodyBudget, BodySizeLimit, SecurityHeaders
from .observability import REQUEST_ID_HEADER, install_observability
from .openapi_responses import add_table_twins
from .routers import (  # mission design: attitude, batch, design, mass_properties, orientations, robustness
    attitude,
    batch,
    damper_design,
    dashboard,
    design,
    eccentric,
    equilibria,
    health,
    info,
    linear_model,
    magnetics,
    mass_properties,
    optimize,
    orientations,
    plots,
    pointing_budget,
    robustness,
    simulate,
    stability,
    stability_map,
    sweeps,
    torque,
)
from .settings import Settings
from .sweeps.runner import service_for

log = logging.getLogger("app")

DESCRIPTION = """\
Attitude of a rigid spacecraft about the LVLH frame of a circular orbit under gravity-gradient
torque: linear stability (the eight regions of the Kx-Ky diagram), the linear model, the torque,
and linear or nonlinear time histories.

| symbol | meaning |
|---|---|
| LVLH x, y, z | radial (outward), along-track, orbit normal |
| alpha_x, alpha_y, alpha_z (rad) | 1-2-3 Euler angles: A_B/LVLH = R3(alpha_z) R2(alpha_y) R1(alpha_x) |
| omega (rad/s) | inertial angular velocity in body (principal) axes |
| Ix, Iy, Iz (kg m^2) | principal moments about body x, y, z |
| Kx, Ky, Kz | (Iz-Iy)/Ix, (Iz-Ix)/Iy, (Iy-Ix)/Iz |
| n (rad/s) | mean motion, the rate of LVLH |

SI units throughout; a field ending in _km or _deg says so. Errors: 422 (invalid input or a limit),
413 (body too large), 408 (headers or body slower than GG_HEADER_TIMEOUT_S / GG_BODY_TIMEOUT_S), 503 (workers
busy, a key's quota reached, GG_COMPUTE_TIMEOUT_S reached, request bodies over GG_MAX_BUFFERED_BODY_BYTES, or the
sweeps database unavailable), 401 (no valid API key, only when GG_API_KEYS is set: send exactly one of
`Authorization: Bearer <key>` or `X-API-Key: <key>`), each with
{"detail": ..., "errors": [{"field", "message"}]}. Every response carries an X-Request-ID header.
"""

DOCS_ASSETS_URL = "/docs-assets"
"""Where /docs (Swagger UI) and /redoc load their scripts, style sheet and icon: this app, from the
fastapi-offline package, so the pages work on a machine without internet (no CDN)."""

REDOC_CSP = ("default-src 'self'; img-src 'self' data:; style-src 'self' 'unsafe-inline'; "
             "script-src 'self' 'unsafe-inline'; worker-src 'self' blob:; connect-src 'self'")
"""/redoc may load nothing from elsewhere: ReDoc's own footer asks a CDN for a logo, refused here."""

REDOC_HIDE_REFUSED_LOGO = "<style>a[href*='redocly.com'] img { display: none; }</style>"


def install_redoc(app: FastAPI) -> None:
    """GET /redoc: ReDoc from the local assets, under REDOC_CSP (fastapi-offline's page lacks it)."""

    @app.get("/redoc", include_in_schema=False)
    async def redoc_html(request: Request) -> HTMLResponse:
        root = request.scope.get("root_path", "")
        page = get_redoc_html(openapi_url=f"{root}{app.openapi_url}", title=app.title + " - ReDoc",
                              redoc_js_url=f"{root}{DOCS_ASSETS_URL}/redoc.standalone.js",
                              redoc_favicon_url=f"{root}{DOCS_ASSETS_URL}/favicon.png", with_google_fonts=False)
        html = page.body.decode().replace("</head>", REDOC_HIDE_REFUSED_LOGO + "</head>", 1)
        return HTMLResponse(html, headers={"Content-Security-Policy": REDOC_CSP})


ROUTERS = (health.router, info.router, stability.router, linear_model.router, torque.router,
           simulate.router, stability_map.router, plots.router, dashboard.router, sweeps.router)
ROUTERS += (batch.router, orientations.router, robustness.router, mass_properties.router, design.router,
            attitude.router)
ROUTERS += (eccentric.router,)
ROUTERS += (equilibria.router, damper_design.router)
ROUTERS += (pointing_budget.router,)
ROUTERS += (magnetics.router,)
ROUTERS += (optimize.router,)


WARM_UP_MODULES = (nonlinear, eccentric_chart)
"""The modules with compiled (numba) kernels; each one's warm_up() calls every kernel once on a tiny problem."""


async def warm_up_kernels(app: FastAPI) -> dict[str, float]:
    """Load (warm cache) or compile (cold: ~15 to 60 s) every compiled kernel before the server answers.

    uvicorn opens its port only after the lifespan's start-up has returned, so no request ever waits
    for a compilation inside its GG_COMPUTE_TIMEOUT_S. Seconds per module are kept in
    app.state.warm_up_s, logged, and published as gg_warm_up_seconds{module} on /metrics.
    """
    seconds: dict[str, float] = {}
    for module in WARM_UP_MODULES:
        start = time.perf_counter()
        try:
            await anyio.to_thread.run_sync(module.warm_up)
        except Exception:  # the service still answers; the first simulation compiles instead
            log.exception("%s.warm_up failed", module.__name__)
            continue
        seconds[module.__name__] = time.perf_counter() - start
    metrics = getattr(app.state, "metrics", None)
    if metrics is not None:
        gauge = getattr(app.state, "warm_up_gauge", None)
        if gauge is None:  # one gauge per app (its lifespan may run more than once, e.g. TestClient)
            gauge = app.state.warm_up_gauge = Gauge(
                "gg_warm_up_seconds", "Time the start-up took to load or compile a module's kernels, before "
                "the port opened (s); absent with GG_WARM_UP=false.", ["module"], registry=metrics.registry)
        for name, s in seconds.items():
            gauge.labels(name).set(s)
    # uvicorn's own logger: the line lands between its "Waiting for application startup." and the port opening
    logging.getLogger("uvicorn.error").info(
        "compiled kernels ready in %.2f s (%s)", sum(seconds.values()),
        ", ".join(f"{name} {s:.2f} s" for name, s in seconds.items()))
    return seconds


@asynccontextmanager
async def lifespan(app: FastAPI):
    install_limiter(app)
    app.state.warm_up_s = await warm_up_kernels(app) if app.state.settings.warm_up else {}
    sweep_service = service_for(app)
    sweep_service.start()  # resumes sweeps a stopped server left unfinished
    yield
    await anyio.to_thread.run_sync(sweep_service.close)
    await app.state.compute.shutdown()  # after uvicorn has finished the requests in flight


def create_app(settings: Settings | None = None) -> FastAPI:
    """Build the app: routers, the error table, body limit, CORS; settings from GG_* by default."""
    settings = settings if settings is not None else Settings()
    app = FastAPIOffline(  # a FastAPI app whose /docs uses local assets; /redoc: install_redoc
        static_url=DOCS_ASSETS_URL,
        redoc_url=None,
        title="gg-attitude",
        version=__version__,
        description=DESCRIPTION,
        lifespan=lifespan,
        openapi_tags=[
            {"name": "health", "description": "Liveness."},
            {"name": "info", "description": "Version, constants, conventions, limits."},
            {"name": "stability", "description": "Linear stability of the nominal attitude."},
            {"name": "linear-model", "description": "State matrix, eigenvalues, characteristic polynomials."},
            {"name": "torque", "description": "Gravity-gradient torque at one attitude."},
            {"name": "simulate", "description": "Time histories, linear or nonlinear; JSON or CSV."},
            {"name": "stability-map", "description": "Regions of the Kx-Ky stability diagram."},
            {"name": "plots", "description": "Pictures (SVG or PNG): the stability diagram, time histories."},
            {"name": "sweeps", "description": "Monte Carlo and grid sweeps as jobs: submit, poll, fetch runs, cancel."},
            {"name": "batch", "description": "Stability of up to GG_MAX_BATCH_ROWS designs per request; JSON or CSV."},
            {"name": "orientations", "description": "Every proper assignment of principal axes to LVLH, best first."},
            {"name": "robustness", "description": "K-plane margins, tolerance on the moments, bounded-motion angles."},
            {"name": "mass-properties", "description": "Bodies built from parts: mass, centre of mass, tensor."},
            {"name": "design", "description": "Design helpers: the boom length for a target pitch period or margin; "
             "multi-objective design optimisation (Pareto fronts) as jobs."},
            {"name": "attitude",
             "description": "Attitude conventions: LVLH, VVLH; Euler 1-2-3, 3-2-1, 3-1-3; quaternions."},
            {"name": "eccentric",
             "description": "Eccentric orbits: periodic pitch libration, Floquet stability, Kz-e chart."},
            {"name": "gyrostat",
             "description": "A body with a constant-momentum wheel: its relative equilibria in LVLH."},
            {"name": "pointing-budget", "description": "Steady pointing error under disturbance torques, per source."},
        ],
    )
    app.state.settings = settings
    install_redoc(app)
    install_error_handlers(app)
    for router in ROUTERS:
        app.include_router(router)
    add_table_twins(app, ROUTERS)  # POST .../table: the table representations as their own operations
    app.state.body_budget = BodyBudget(settings.max_buffered_body_bytes)
    app.add_middleware(BodySizeLimit, max_body_bytes=settings.max_body_bytes,
                       path_limits=[("/v1/batch/", settings.max_batch_body_bytes, "GG_MAX_BATCH_BODY_BYTES")],
                       body_timeout_s=settings.body_timeout_s, budget=app.state.body_budget,
                       on_timeout=lambda phase: app.state.metrics.read_timeouts.labels(phase).inc())
    if settings.api_keys:  # outside the body limit: a request without a key is refused unread
        app.add_middleware(ApiKeyAuth, keys=settings.api_keys)
    if settings.cors_origins:  # outside auth, so error responses (401 too) carry CORS headers
        app.add_middleware(
            CORSMiddleware,
            allow_origins=list(settings.cors_origins),
            allow_methods=["GET", "POST", "DELETE", "OPTIONS"],
            allow_headers=["Content-Type", "Accept", "Authorization", "X-API-Key", REQUEST_ID_HEADER],
            expose_headers=["Content-Disposition", "X-Integrator-Success", REQUEST_ID_HEADER],
            max_age=600,
        )
    app.add_middleware(SecurityHeaders)  # nosniff and a CSP on every response, relative redirects
    install_observability(app)  # outermost: request id, access log and metrics of every response
    openapi.install(app)  # every 422 documented as the ErrorBody it is
    return app


app = create_app()
