"""Heavy work off the event loop, in a bounded pool of worker threads.

One anyio CapacityLimiter per app (size GG_COMPUTE_THREADS) bounds how many simulations and
large maps run at once; at most GG_MAX_QUEUED_JOBS more wait for a worker, and further heavy
requests get 503 at once. Cheap endpoints and /healthz stay on the event loop and keep
answering while the workers are busy.
"""

import functools

import anyio
import anyio.to_thread
from fastapi import FastAPI, Request

from .errors import ServerBusyError


def install_limiter(app: FastAPI) -> anyio.CapacityLimiter:
    """Create the app's limiter; called in the lifespan, inside the serving event loop."""
    limiter = anyio.CapacityLimiter(app.state.settings.compute_threads)
    app.state.compute_limiter = limiter
    return limiter


def _limiter(app: FastAPI) -> anyio.CapacityLimiter:
    limiter = getattr(app.state, "compute_limiter", None)
    return limiter if limiter is not None else install_limiter(app)


async def run_heavy(request: Request, fn, /, *args, **kwargs):
    """Run fn(*args, **kwargs) in a worker thread of the bounded pool and return its result."""
    limiter = _limiter(request.app)
    settings = request.app.state.settings
    stats = limiter.statistics()
    if stats.borrowed_tokens >= stats.total_tokens and stats.tasks_waiting >= settings.max_queued_jobs:
        raise ServerBusyError(
            f"all {settings.compute_threads} workers are busy and {stats.tasks_waiting} requests are waiting "
            f"(GG_MAX_QUEUED_JOBS = {settings.max_queued_jobs}); retry later",
            headers={"Retry-After": "1"},
        )
    return await anyio.to_thread.run_sync(functools.partial(fn, *args, **kwargs), limiter=limiter)
