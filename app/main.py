"""The ASGI app: ``app.main:app``, built by :func:`create_app`.

Run it with ``uvicorn app.main:app --host 127.0.0.1 --port 8000`` (``make serve``).
"""

import importlib
import logging
from contextlib import asynccontextmanager

import anyio.to_thread
from fastapi import FastAPI
from fastapi.middleware.cors import CORSMiddleware

from . import __version__
from .compute import install_limiter
from .errors import install_error_handlers
from .middleware import BodySizeLimit
from .routers import health, info, linear_model, simulate, stability, stability_map, torque
from .settings import Settings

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
413 (body too large), 503 (workers busy), each with {"detail": ..., "errors": [{"field", "message"}]}.
"""

ROUTERS = (health.router, info.router, stability.router, linear_model.router, torque.router,
           simulate.router, stability_map.router)


def find_warm_up():
    """core.nonlinear.warm_up if that module exists (compiled integrator), else None."""
    try:
        module = importlib.import_module("core.nonlinear")
    except ModuleNotFoundError as exc:
        if exc.name == "core.nonlinear":
            return None
        raise
    return getattr(module, "warm_up", None)


@asynccontextmanager
async def lifespan(app: FastAPI):
    install_limiter(app)
    if app.state.settings.warm_up:
        warm_up = find_warm_up()
        if warm_up is not None:
            try:
                await anyio.to_thread.run_sync(warm_up)
            except Exception:  # the service still answers; the first simulation compiles instead
                log.exception("core.nonlinear.warm_up failed")
    yield


def create_app(settings: Settings | None = None) -> FastAPI:
    """Build the app: routers, the error table, body limit, CORS; settings from GG_* by default."""
    settings = settings if settings is not None else Settings()
    app = FastAPI(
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
        ],
    )
    app.state.settings = settings
    install_error_handlers(app)
    for router in ROUTERS:
        app.include_router(router)
    app.add_middleware(BodySizeLimit, max_body_bytes=settings.max_body_bytes)
    if settings.cors_origins:  # added last, so it is outermost and error responses carry CORS headers
        app.add_middleware(
            CORSMiddleware,
            allow_origins=list(settings.cors_origins),
            allow_methods=["GET", "POST", "OPTIONS"],
            allow_headers=["Content-Type", "Accept"],
            expose_headers=["Content-Disposition", "X-Integrator-Success"],
            max_age=600,
        )
    return app


app = create_app()
