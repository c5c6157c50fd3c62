"""Heavy work off the event loop: a bounded pool of worker threads, admission control, a deadline.

Each app owns one :class:`ComputePool`: ``GG_COMPUTE_THREADS`` worker threads (a
``ThreadPoolExecutor``) and as many admission tokens (an anyio ``CapacityLimiter``). A heavy
request (simulation, stability map, picture) takes a token, then runs in a worker thread; at most
``GG_MAX_QUEUED_JOBS`` more wait for a token, and further heavy requests get 503 at once. Cheap
endpoints and ``/healthz`` stay on the event loop and keep answering while the workers are busy.

Wall-clock limit (``GG_COMPUTE_TIMEOUT_S``): a heavy request that has not finished that long
after it arrived (waiting for a worker plus computing) gets 503 with a message and Retry-After.
The work learns its deadline through :func:`compute_budget` (a context variable set for the
worker thread): the nonlinear simulations hand what remains of it to the compiled integrator
(``max_wall_s``), which reads a clock every 256 step attempts and stops once it has passed, so
an abandoned simulation frees its worker within a fraction of a second of the 503.

Two lanes. A simulation (any heavy route that runs the integrator) can take seconds to tens of
seconds; the analysis requests (:data:`ANALYSIS_ROUTES`: equilibria, maps, batches, designs) are
bounded by their estimates to about a second. So that a queue of long simulations cannot hold them
hostage, they may also run on ``GG_COMPUTE_ANALYSIS_THREADS`` threads of their own (the analysis
lane), taken when every main worker is busy; a simulation never runs there. The lane
oversubscribes the cores by at most that many short computations, and the main workers' threads
run at a nice value raised by ``GG_COMPUTE_NICE`` (Linux: per thread), so the short work and the
event loop win the CPU while simulations wait their turn for it.

Why threads and not a process pool whose workers can be killed:

* The work is bounded before it starts. Each request's cost is estimated and refused with 422
  over a limit (samples, orbits, rates, integrator steps weighed by what each step costs, map
  points), and the compiled integrator has its own step guard (``max_steps``) and the deadline
  above. There is nothing runaway to kill.
* The numerics release the GIL (numba ``nogil`` kernels, numpy), so threads run in parallel on
  the cores and the event loop keeps answering. Threads share the compiled kernels and return
  results without pickling (a 100,001-sample history is ~30 MB of JSON); a process pool would
  pay start-up, compilation and copying per worker.

The honest consequence: a Python thread cannot be killed. When the deadline passes, the request
is answered (503); a simulation stops at its next clock reading, other computations (each
bounded by its estimate) go on in the background until they finish. Either keeps holding its
token meanwhile, so the pool is never over-committed (at most ``GG_COMPUTE_THREADS``
computations run at any time). When it ends, the token returns and the worker serves the next
request: no worker is lost. ``gg_compute_abandoned`` (at /metrics) counts such computations
still running.
"""

import asyncio
import contextvars
import functools
import os
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import anyio
import anyio.to_thread
from fastapi import FastAPI, Request

from .errors import ComputeTimeoutError, ServerBusyError


@dataclass(frozen=True)
class ComputeBudget:
    """The deadline of the heavy request a worker thread is computing (see :func:`compute_budget`)."""

    deadline_s: float
    """time.monotonic() reading at which the request gets 503 (s)."""
    timeout_s: float
    """GG_COMPUTE_TIMEOUT_S (s), for the messages."""

    def remaining_s(self) -> float:
        """Seconds left before the deadline, 0 once it has passed (s)."""
        return max(0.0, self.deadline_s - time.monotonic())

    def exceeded(self, detail: str) -> ComputeTimeoutError:
        """The 503 of a computation that stopped itself at the deadline; detail says where it stopped."""
        return ComputeTimeoutError(
            f"the computation did not finish within GG_COMPUTE_TIMEOUT_S = {self.timeout_s:g} s and was stopped "
            f"({detail}): ask for less (fewer samples, a shorter duration, a looser rtol, simpler disturbances) "
            "or retry later",
            headers={"Retry-After": "5"},
        )


ANALYSIS_ROUTES = frozenset({
    "/v1/equilibria", "/v1/stability-map", "/v1/batch/stability", "/v1/batch/stability/table",
    "/v1/design/boom-length", "/v1/design/damper", "/v1/plots/damper-curve", "/v1/plots/stability-diagram",
    "/v1/magnetics/hysteresis-loop", "/v1/plots/hysteresis-loop",
})
"""Heavy routes whose work never runs the integrator and is bounded by its estimate to about a
second: the analysis lane may serve them. Any other heavy route (a simulation, shooting, a nonlinear
check, robustness' bisection) runs on the main workers only."""

_BUDGET: contextvars.ContextVar[ComputeBudget | None] = contextvars.ContextVar("gg_compute_budget", default=None)


def compute_budget() -> ComputeBudget | None:
    """The deadline of the heavy request running in this worker thread; None outside the compute pool."""
    return _BUDGET.get()


def _lower_priority(nice: int) -> None:
    """Raise the calling worker thread's nice value by `nice` (Linux keeps one per thread), so that the
    event loop and the analysis lane get the CPU first when long simulations hold the main workers.
    Where the platform does not allow it, the thread keeps its priority."""
    if nice <= 0 or not hasattr(os, "setpriority"):
        return
    try:
        tid = threading.get_native_id()
        os.setpriority(os.PRIO_PROCESS, tid, os.getpriority(os.PRIO_PROCESS, tid) + nice)
    except OSError:
        pass


class ComputePool:
    """Worker threads plus admission tokens for one app (see the module docstring)."""

    def __init__(self, settings, metrics=None):
        self.threads = settings.compute_threads
        self.max_queued_jobs = settings.max_queued_jobs
        self.timeout_s = settings.compute_timeout_s
        self.max_per_key = settings.max_compute_per_key
        self.per_key: dict[str, int] = {}
        """Heavy requests of each API key name running or waiting (GG_MAX_COMPUTE_PER_KEY)."""
        self.metrics = metrics
        self.executor = ThreadPoolExecutor(max_workers=self.threads, thread_name_prefix="gg-compute",
                                           initializer=_lower_priority, initargs=(settings.compute_nice,))
        self.limiter = anyio.CapacityLimiter(self.threads)
        self.analysis_threads = settings.compute_analysis_threads
        self.analysis_executor = (ThreadPoolExecutor(max_workers=self.analysis_threads,
                                                     thread_name_prefix="gg-analysis")
                                  if self.analysis_threads else None)
        self.analysis_limiter = anyio.CapacityLimiter(self.analysis_threads) if self.analysis_threads else None
        self.submitted = 0
        """Computations handed to a worker since start (count)."""
        self.abandoned = 0
        """Computations still running after their request was answered with 503 (count)."""
        if metrics is not None:
            metrics.watch_pool(self)

    def statistics(self) -> dict:
        stats = self.limiter.statistics()
        running, waiting = stats.borrowed_tokens, stats.tasks_waiting
        if self.analysis_limiter is not None:
            lane = self.analysis_limiter.statistics()
            running, waiting = running + lane.borrowed_tokens, waiting + lane.tasks_waiting
        return {"running": running, "waiting": waiting, "abandoned": self.abandoned}

    def _lane(self, route: str):
        """(limiter, executor) for a request: the main workers, or the analysis lane for a request
        that does not integrate when every main worker is busy (see the module docstring)."""
        main = self.limiter.statistics()
        if (self.analysis_limiter is None or route not in ANALYSIS_ROUTES
                or main.borrowed_tokens < main.total_tokens):
            return self.limiter, self.executor
        return self.analysis_limiter, self.analysis_executor

    def _busy_error(self, waiting: int) -> ServerBusyError:
        return ServerBusyError(
            f"all {self.threads} workers are busy and {waiting} requests are waiting "
            f"(GG_MAX_QUEUED_JOBS = {self.max_queued_jobs}); retry later",
            headers={"Retry-After": "1"},
        )

    @staticmethod
    def _release(limiter, token) -> None:
        limiter.release_on_behalf_of(token)

    def _timed(self, route: str, fn):
        start = time.perf_counter()
        try:
            return fn()
        finally:
            if self.metrics is not None:
                self.metrics.compute_seconds.labels(route).observe(time.perf_counter() - start)

    async def run(self, fn, route: str = "unknown", tenant: str | None = None):
        """fn() in a worker thread; 503 when the queue is full, when this API key (tenant) already has
        GG_MAX_COMPUTE_PER_KEY heavy requests running or waiting, or when the deadline passes."""
        if tenant is None:
            return await self._run(fn, route)
        held = self.per_key.get(tenant, 0)
        if held >= self.max_per_key:
            self._reject("key_quota")
            raise ServerBusyError(
                f"the key {tenant!r} already has {held} heavy requests running or waiting "
                f"(GG_MAX_COMPUTE_PER_KEY = {self.max_per_key}); retry when one has finished",
                headers={"Retry-After": "1"})
        self.per_key[tenant] = held + 1
        try:
            return await self._run(fn, route)
        finally:
            left = self.per_key[tenant] - 1
            if left:
                self.per_key[tenant] = left
            else:
                del self.per_key[tenant]

    async def _run(self, fn, route: str):
        limiter, executor = self._lane(route)
        stats = limiter.statistics()
        if stats.borrowed_tokens >= stats.total_tokens and stats.tasks_waiting >= self.max_queued_jobs:
            self._reject("busy")
            raise self._busy_error(stats.tasks_waiting)
        loop = asyncio.get_running_loop()
        deadline = loop.time() + self.timeout_s
        token = object()
        try:
            async with asyncio.timeout_at(deadline):
                await limiter.acquire_on_behalf_of(token)
        except TimeoutError:
            self._reject("timeout")
            raise ComputeTimeoutError(
                f"no worker became free within GG_COMPUTE_TIMEOUT_S = {self.timeout_s:g} s (all {self.threads} "
                "workers busy); retry later",
                headers={"Retry-After": "1"},
            ) from None
        context = contextvars.copy_context()
        context.run(_BUDGET.set, ComputeBudget(time.monotonic() + (deadline - loop.time()), self.timeout_s))
        try:
            future = executor.submit(context.run, self._timed, route, fn)
        except BaseException:
            self._release(limiter, token)
            raise
        self.submitted += 1

        def finished(_future):  # in the worker thread: give the token back on the event loop
            try:
                loop.call_soon_threadsafe(self._release, limiter, token)
            except RuntimeError:  # the loop is closed (the app has shut down)
                pass

        future.add_done_callback(finished)
        waiter = asyncio.wrap_future(future)
        try:
            async with asyncio.timeout_at(deadline):
                return await asyncio.shield(waiter)
        except TimeoutError:
            self._abandon(waiter)
            self._reject("timeout")
            raise ComputeTimeoutError(
                f"the computation did not finish within GG_COMPUTE_TIMEOUT_S = {self.timeout_s:g} s; it was "
                "abandoned (a simulation stops within a second, other work finishes in the background, then its "
                "worker serves other requests): ask for less (fewer samples, a shorter duration, a looser rtol, "
                "fewer points) or retry later",
                headers={"Retry-After": "5"},
            ) from None
        except asyncio.CancelledError:  # the request itself was cancelled (client gone, shutdown)
            self._abandon(waiter)
            raise

    def _abandon(self, waiter: asyncio.Future) -> None:
        self.abandoned += 1

        def done(f: asyncio.Future):
            self.abandoned -= 1
            if not f.cancelled():
                f.exception()  # retrieved, so asyncio does not log "exception was never retrieved"

        waiter.add_done_callback(done)

    def _reject(self, reason: str) -> None:
        if self.metrics is not None:
            self.metrics.compute_rejected.labels(reason).inc()

    async def shutdown(self) -> None:
        """Wait for running computations (each bounded), then stop the threads."""
        await anyio.to_thread.run_sync(functools.partial(self.executor.shutdown, wait=True))
        if self.analysis_executor is not None:
            await anyio.to_thread.run_sync(functools.partial(self.analysis_executor.shutdown, wait=True))


def install_limiter(app: FastAPI) -> anyio.CapacityLimiter:
    """Create the app's compute pool (called in the lifespan, inside the serving event loop)."""
    pool = ComputePool(app.state.settings, getattr(app.state, "metrics", None))
    app.state.compute = pool
    app.state.compute_limiter = pool.limiter
    return pool.limiter


def compute_pool(app: FastAPI) -> ComputePool:
    pool = getattr(app.state, "compute", None)
    if pool is None:
        install_limiter(app)
        pool = app.state.compute
    return pool


def _route(request) -> str:
    route = getattr(request, "scope", {}).get("route")
    return getattr(route, "path", "unknown")


async def run_heavy(request: Request, fn, /, *args, **kwargs):
    """Run fn(*args, **kwargs) in a worker thread of the app's bounded pool and return its result."""
    tenant = getattr(request, "scope", {}).get("state", {}).get("tenant")  # the API key's name (app.middleware)
    return await compute_pool(request.app).run(functools.partial(fn, *args, **kwargs), _route(request), tenant)
