"""Where chunks run: one interface, three backends.

Backend.run(tasks, stop, on_result) runs every (index, payload) task with
app.sweeps.tasks.run_chunk_task (or the ``task`` given, e.g. a test's fault), calls
on_result(index, (values, errors)) in the calling thread as each finishes (in any order), and
returns True when all are done, False when stop() asked it to stop first. A chunk whose worker
died is run again, up to ``retries`` times per chunk; the numbers cannot change, since a chunk's
result depends on its inputs alone.

stop() is polled every POLL_S seconds. It answers None (go on) or a grace in seconds: no new chunk
starts, the chunks running may finish (and are reported) for that long, and then the work still
running is stopped where it stands (0: at once; a cancelled sweep). It is still polled during the
grace, and a shorter answer (a cancel) shortens it. A chunk stopped so is simply
not reported: it stays pending in the store and runs again at the sweep's next turn.

* InlineBackend: in the calling thread (GG_SWEEP_WORKERS=0; tests and tiny machines).
* LocalProcessBackend: a concurrent.futures process pool (spawn context) of
  GG_SWEEP_WORKERS processes, kept between sweeps. When a worker process dies the pool is
  broken (BrokenProcessPool): the chunks that were in flight go to a fresh pool. Work is stopped
  by terminating the pool's processes (a compiled integration cannot be interrupted otherwise);
  the next chunk starts a fresh pool. Workers die
  with the server however it dies (SIGKILL included): each asks the kernel for SIGKILL when
  the thread that started it ends (prctl PR_SET_PDEATHSIG, Linux; the runner thread starts them
  and lives as long as the service) and watches its parent's pid (everywhere).
* DaskBackend: distributed.Client(GG_DASK_SCHEDULER), client.submit per chunk with
  retries=; a chunk lost with its worker is rescheduled by Dask, and one that Dask gives up
  on (KilledWorker) is resubmitted here. Dask cannot interrupt a task that runs in a worker
  thread: a stopped chunk's future is cancelled and its result dropped, but its worker finishes it.
* InlineBackend stops between chunks only (a chunk runs in the calling thread).
"""

import ctypes
import logging
import math
import multiprocessing
import os
import signal
import threading
import time
import uuid
from collections import Counter, deque
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Protocol

from core.simulation.batch import available_workers

from .tasks import run_chunk_task, warm_worker

log = logging.getLogger("app.sweeps")

POLL_S = 0.25
"""How often a backend checks stop() while chunks are running (s)."""


def stop_grace(answer) -> float | None:
    """A stop() answer as a grace (s), or None to go on (True, from older callers, means at once)."""
    if answer is None or answer is False:
        return None
    if answer is True:
        return 0.0
    return max(0.0, float(answer))


class ChunkFailedError(RuntimeError):
    """A chunk could not be run (its workers kept dying, or the task raised)."""


class Backend(Protocol):
    name: str

    def describe(self) -> str: ...

    def run(self, tasks: Iterable[tuple[int, dict]], stop: Callable[[], float | bool | None],
            on_result: Callable[[int, tuple], None]) -> bool: ...

    def close(self) -> None: ...


PR_SET_PDEATHSIG = 1
WATCH_PARENT_S = 1.0
"""How often a pool worker checks that the server that started it is still alive (s)."""


def _watch_parent(parent_pid: int):
    while True:
        time.sleep(WATCH_PARENT_S)
        if os.getppid() != parent_pid:  # re-parented: the server is gone
            os._exit(1)


def die_with_parent(parent_pid: int) -> None:
    """Pool worker initializer: end this process when the server (parent_pid) ends, however it ends."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):  # not Linux: the watchdog alone
        pass
    if os.getppid() != parent_pid:  # the parent died before prctl took effect
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent_pid,), name="gg-parent-watchdog", daemon=True).start()


class InlineBackend:
    """Chunks one after another in the calling thread."""

    name = "inline"

    def __init__(self, task=run_chunk_task):
        self.task = task

    def describe(self) -> str:
        return "inline (in the server process)"

    def run(self, tasks, stop, on_result) -> bool:
        for idx, payload in tasks:
            if stop_grace(stop()) is not None:
                return False
            on_result(idx, self.task(payload))
        return True

    def close(self):
        pass


class LocalProcessBackend:
    """A process pool on this machine; a pool broken by a dying worker is replaced."""

    name = "local"

    def __init__(self, workers: int | None = None, retries: int = 3, task=run_chunk_task):
        self.workers = int(workers) if workers else available_workers()
        self.retries = int(retries)
        self.task = task
        """The function run on each payload in a worker (picklable: module level, or a partial of one)."""
        self._pool = None
        self._lock = threading.Lock()
        self.pools_started = 0
        self.ready = threading.Event()
        """Set while the pool's workers have loaded the kernels (cleared when they are ended)."""

    def describe(self) -> str:
        return f"local process pool ({self.workers} workers)"

    WARM_TIMEOUT_S = 120.0
    """Longest wait for a fresh pool's workers to load the compiled kernels (s)."""

    def _get_pool(self) -> ProcessPoolExecutor:
        with self._lock:
            if self._pool is None:
                self._pool = ProcessPoolExecutor(max_workers=self.workers,
                                                 mp_context=multiprocessing.get_context("spawn"),
                                                 initializer=die_with_parent, initargs=(os.getpid(),))
                self.pools_started += 1
                fresh = True
            else:
                fresh = False
            pool = self._pool
        if fresh:
            # before run() first asks stop(): a job's slice counts from when its chunks can run, so a
            # fresh pool's start (spawn, imports, numba's cache) is no job's time
            t0 = time.monotonic()
            wait([pool.submit(warm_worker) for _ in range(self.workers)], timeout=self.WARM_TIMEOUT_S)
            self.ready.set()
            log.info("sweep pool of %d workers ready in %.1f s", self.workers, time.monotonic() - t0)
        return pool

    def _discard_pool(self):
        with self._lock:
            pool, self._pool = self._pool, None
        if pool is not None:
            pool.shutdown(wait=False, cancel_futures=True)

    def run(self, tasks, stop, on_result) -> bool:
        pending = deque(tasks)
        in_flight = {}
        attempts = Counter()
        # one chunk per worker and one waiting: a stop then has at most that to wait for or end
        window = self.workers + 1
        stop_at = None  # monotonic time when the work still running is ended
        if pending:
            self._get_pool()  # a fresh pool loads the kernels before stop() is first asked
        try:
            while pending or in_flight:
                grace = stop_grace(stop())  # asked again while the running chunks finish: a cancel ends them at once
                if grace is not None:
                    stop_at = min(stop_at or math.inf, time.monotonic() + grace)
                if stop_at is not None:
                    if not in_flight:
                        return False
                    if time.monotonic() >= stop_at:
                        self.stop_running()
                        in_flight.clear()
                        return False
                pool = self._get_pool()
                while stop_at is None and pending and len(in_flight) < window:
                    idx, payload = pending.popleft()
                    in_flight[pool.submit(self.task, payload)] = (idx, payload)
                timeout = POLL_S if stop_at is None else max(0.0, min(POLL_S, stop_at - time.monotonic()))
                done, _ = wait(list(in_flight), timeout=timeout, return_when=FIRST_COMPLETED)
                if not done:
                    continue
                if any(isinstance(f.exception(), BrokenProcessPool) for f in done):
                    # a worker died: every chunk in flight fails with the pool; collect them all
                    done, _ = wait(list(in_flight))
                    self._discard_pool()
                retry = []
                for f in sorted(done, key=lambda f: in_flight[f][0]):
                    idx, payload = in_flight.pop(f)
                    exc = f.exception()
                    if exc is None:
                        on_result(idx, f.result())
                    elif isinstance(exc, BrokenProcessPool):
                        attempts[idx] += 1
                        if attempts[idx] > self.retries:
                            raise ChunkFailedError(
                                f"chunk {idx}: its worker process died {attempts[idx]} times "
                                f"(GG_SWEEP_CHUNK_RETRIES = {self.retries})")
                        log.warning("sweep chunk %d: worker process died; resubmitting on a fresh pool", idx)
                        retry.append((idx, payload))
                    else:
                        raise ChunkFailedError(f"chunk {idx}: {type(exc).__name__}: {exc}") from exc
                pending.extendleft(reversed(retry))
            return True
        finally:
            for f in in_flight:
                f.cancel()

    def stop_running(self) -> int:
        """End the chunks running now: terminate the pool's processes (SIGTERM, then SIGKILL after
        a second); the next chunk starts a fresh pool. Returns the number of processes ended."""
        with self._lock:
            pool, self._pool = self._pool, None
        self.ready.clear()
        if pool is None:
            return 0
        processes = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for p in processes:
            if p.is_alive():
                p.terminate()
        deadline = time.monotonic() + 1.0
        for p in processes:
            p.join(max(0.0, deadline - time.monotonic()))
            if p.is_alive():
                p.kill()
                p.join(1.0)
        log.info("sweep work stopped: %d worker processes ended", len(processes))
        return len(processes)

    CLOSE_GRACE_S = 2.0
    """On close, how long workers may take to finish before they are terminated (s): a chunk cut
    short is run again at the next start, so a stopping server never waits for a whole chunk."""

    def close(self):
        with self._lock:
            pool, self._pool = self._pool, None
        if pool is None:
            return
        processes = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        deadline = time.monotonic() + self.CLOSE_GRACE_S
        for p in processes:
            p.join(max(0.0, deadline - time.monotonic()))
            if p.is_alive():
                p.terminate()
        for p in processes:
            p.join(1.0)


class DaskBackend:
    """Chunks as tasks on a Dask distributed cluster."""

    name = "dask"

    def __init__(self, address: str, retries: int = 3, timeout_s: float = 30.0):
        from distributed import Client  # optional dependency: pip install 'gg-attitude[dask]'

        self.address = address
        self.retries = int(retries)
        self.client = Client(address, timeout=timeout_s, set_as_default=False)

    def _threads(self) -> int:
        workers = self.client.scheduler_info().get("workers", {})
        return max(1, sum(int(w.get("nthreads", 1)) for w in workers.values()))

    def describe(self) -> str:
        workers = self.client.scheduler_info().get("workers", {})
        return f"dask {self.address} ({len(workers)} workers, {self._threads()} threads)"

    def run(self, tasks, stop, on_result) -> bool:
        pending = deque(tasks)
        in_flight = {}
        attempts = Counter()
        token = uuid.uuid4().hex[:8]
        wake = threading.Event()
        stop_at = None
        try:
            while pending or in_flight:
                grace = stop_grace(stop())  # asked again while the running chunks finish: a cancel ends them at once
                if grace is not None:
                    stop_at = min(stop_at or math.inf, time.monotonic() + grace)
                if stop_at is not None and (not in_flight or time.monotonic() >= stop_at):
                    return False  # the finally cancels what is still in flight
                window = 2 * self._threads() + 2
                while stop_at is None and pending and len(in_flight) < window:
                    idx, payload = pending.popleft()
                    fut = self.client.submit(run_chunk_task, payload, key=f"gg-sweep-{token}-{idx}-{attempts[idx]}",
                                             pure=False, retries=self.retries)
                    fut.add_done_callback(lambda _f: wake.set())
                    in_flight[fut] = (idx, payload)
                wake.wait(POLL_S)
                wake.clear()
                done = [f for f in in_flight if f.done()]
                for f in sorted(done, key=lambda f: in_flight[f][0]):
                    idx, payload = in_flight.pop(f)
                    if f.status == "finished":
                        on_result(idx, f.result())
                    else:
                        exc = f.exception() if f.status == "error" else None
                        attempts[idx] += 1
                        lost = exc is None or type(exc).__name__ == "KilledWorker"
                        if not lost or attempts[idx] > self.retries:
                            raise ChunkFailedError(f"chunk {idx}: {f.status}: {exc!r}") from exc
                        log.warning("sweep chunk %d lost with its Dask worker (%r); resubmitting", idx, exc)
                        pending.appendleft((idx, payload))
                    f.release()
            return True
        finally:
            if in_flight:
                self.client.cancel(list(in_flight))

    def close(self):
        self.client.close()


def make_backend(settings) -> Backend:
    """The backend the settings ask for: Dask if GG_DASK_SCHEDULER is set, else local."""
    if settings.dask_scheduler:
        return DaskBackend(settings.dask_scheduler, retries=settings.sweep_chunk_retries)
    if settings.sweep_workers == 0:
        return InlineBackend()
    return LocalProcessBackend(settings.sweep_workers, retries=settings.sweep_chunk_retries)
