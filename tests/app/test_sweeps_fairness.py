"""Sweeps that cost a lot per run: a DELETE stops their worker processes within seconds, chunks are
cut by the cost estimate so that another key's sweep starts within about a slice, and when the
estimate is wrong (a run far slower than estimated) the running chunks are stopped at the slice's
end all the same."""

import functools
import time

import psutil
import pytest
from fastapi.testclient import TestClient

from app.main import create_app
from app.settings import Settings
from app.sweeps.backends import POLL_S, LocalProcessBackend
from app.sweeps.planning import CHUNK_SLICE_FRACTION
from app.sweeps.runner import YIELD_GRACE_FRACTION, SweepService

from .sweep_hooks import slow_then_run
from .test_tenancy import wait

pytestmark = pytest.mark.slow

KEYS = "alice:secret-alice-1,bob:secret-bob-2"
ALICE = {"X-API-Key": "secret-alice-1"}
BOB = {"X-API-Key": "secret-bob-2"}
FINAL = ("done", "failed", "cancelled", "interrupted")

EXPENSIVE = {
    "inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0},
    "distributions": {"alpha_x_deg": {"kind": "normal", "std": 5.0}},
    "duration": {"orbits": 1000}, "samples": 101, "rtol": 1e-14, "runs": 2000, "seed": 3,
}
"""1000 orbits at rtol 1e-14: about 70,000 step attempts, a tenth of a second, a run; GG_SWEEP_CHUNK_RUNS
of them (256) is half a minute."""
SMALL = {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0},
         "distributions": {"alpha_x_deg": {"kind": "normal", "std": 1.0}},
         "duration": {"orbits": 1}, "samples": 11, "runs": 4}

POOL_START_S = 10.0
"""A fresh pool's start (spawn, imports, numba's cache) on a loaded 2-core machine (s): the work of
a sweep whose first chunks run on a fresh pool starts within this."""
STOP_WITHIN_S = 5.0
"""A DELETE must end the workers within this (s): the runner's poll (POLL_S), SIGTERM and the join,
with room for a loaded machine."""


def app_with(tmp_path, backend, **settings) -> TestClient:
    s = Settings(warm_up=False, sweeps_db_path=str(tmp_path / "db.sqlite3"), **settings)
    app = create_app(s)
    app.state.sweeps = SweepService(s, backend=backend)  # the backend is ours, to see its worker processes
    return TestClient(app)


def drawn(c, job_id, headers=None, timeout=60.0):
    """The job once it runs and its inputs are drawn and cut into chunks."""
    deadline = time.monotonic() + timeout
    while True:
        job = wait(c, job_id, headers, until=("running",), timeout=timeout)
        if job["progress"]["chunks_total"] > 0 or job["state"] in FINAL or time.monotonic() > deadline:
            return job
        time.sleep(0.05)


def some_runs_done(c, job_id, headers=None, timeout=60.0):
    """The job once its first chunk is stored (its workers are up and running its chunks)."""
    deadline = time.monotonic() + timeout
    while True:
        job = c.get(f"/v1/sweeps/{job_id}", headers=headers).json()
        if job["progress"]["runs_done"] > 0 or job["state"] in FINAL or time.monotonic() > deadline:
            return job
        time.sleep(0.05)


def workers_of(backend, timeout=60.0) -> list[psutil.Process]:
    """The pool's worker processes once they run."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        pool = backend._pool
        procs = list((getattr(pool, "_processes", None) or {}).values()) if pool is not None else []
        if procs and all(p.pid for p in procs):
            return [psutil.Process(p.pid) for p in procs]
        time.sleep(0.05)
    raise AssertionError("no worker process started")


IDLE_CPU_S = 0.05
"""A worker is idle when it used less than this CPU time (s) over IDLE_WINDOW_S: a running
integration uses all of it."""
IDLE_WINDOW_S = 0.25


def seconds_until_idle(procs, timeout) -> float:
    """Time until every process has ended or stopped computing (s; inf if not within timeout)."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        busy = False
        for p in procs:
            try:
                before = sum(p.cpu_times()[:2])
                time.sleep(IDLE_WINDOW_S / len(procs))
                busy |= p.status() != psutil.STATUS_ZOMBIE and sum(p.cpu_times()[:2]) - before > IDLE_CPU_S / len(procs)
            except psutil.NoSuchProcess:
                pass
        if not busy:
            return time.monotonic() - t0
    return float("inf")


def running_chunks(backend, procs):
    """Wait until the pool has loaded its kernels and its workers compute."""
    ready = getattr(backend, "ready", None)
    if ready is not None:
        assert ready.wait(60.0)
    deadline = time.monotonic() + 60.0
    while seconds_until_idle(procs, 0.5) != float("inf"):
        assert time.monotonic() < deadline, "the workers do not compute"


def kill(procs):
    for p in procs:
        try:
            p.kill()
        except psutil.NoSuchProcess:
            pass


def test_a_delete_ends_the_worker_processes_of_a_running_sweep_within_seconds(tmp_path):
    """Real runs, chunks of half a minute (a long slice leaves GG_SWEEP_CHUNK_RUNS as it is)."""
    backend = LocalProcessBackend(1)
    procs = []
    with app_with(tmp_path, backend, sweep_slice_s=3600.0) as c:
        try:
            job = c.post("/v1/sweeps", json=EXPENSIVE).json()
            assert drawn(c, job["id"])["progress"]["chunks_total"] == 8  # 2000 runs / 256
            procs = workers_of(backend)
            running_chunks(backend, procs)
            t0 = time.monotonic()
            assert c.delete(f"/v1/sweeps/{job['id']}").status_code == 200
            took = seconds_until_idle(procs, 3 * STOP_WITHIN_S)
            print(f"the worker process stopped computing {took:.2f} s after the DELETE")
            assert took < STOP_WITHIN_S
            done = wait(c, job["id"])
            assert done["state"] == "cancelled" and time.monotonic() - t0 < STOP_WITHIN_S
            time.sleep(2 * POLL_S)
            assert c.get(f"/v1/sweeps/{job['id']}").json()["progress"]["runs_done"] == 0  # nothing recorded after
        finally:
            kill(procs)


def test_expensive_runs_get_small_chunks_and_another_keys_sweep_starts_within_a_slice(tmp_path):
    slice_s = 2.0
    backend = LocalProcessBackend(1)
    procs = []
    with app_with(tmp_path, backend, api_keys=KEYS, sweep_slice_s=slice_s) as c:
        try:
            hers = c.post("/v1/sweeps", json=EXPENSIVE, headers=ALICE).json()
            running = drawn(c, hers["id"], ALICE)
            # about 0.07 s a run by the estimate: chunks of CHUNK_SLICE_FRACTION of a slice, a few runs each
            assert running["progress"]["chunks_total"] >= 2000 // int(CHUNK_SLICE_FRACTION * slice_s / 0.07)
            procs = workers_of(backend)
            assert some_runs_done(c, hers["id"], ALICE)["state"] == "running"
            t0 = time.monotonic()
            his = c.post("/v1/sweeps", json=SMALL, headers=BOB).json()
            started = wait(c, his["id"], BOB, until=("running",))
            waited = time.monotonic() - t0
            assert started["state"] in ("running", "done")
            assert waited < slice_s * (1 + YIELD_GRACE_FRACTION) + 3.0  # 3 s: a loaded machine's polling
            assert wait(c, his["id"], BOB)["state"] == "done"
            took = time.monotonic() - t0
            print(f"bob's sweep started {waited:.2f} s and was done {took:.2f} s after submission behind alice's "
                  f"(slice {slice_s:g} s)")
            assert took < slice_s * (1 + YIELD_GRACE_FRACTION) + POOL_START_S
            mine = c.get(f"/v1/sweeps/{hers['id']}", headers=ALICE).json()
            assert mine["state"] in ("queued", "running") and mine["progress"]["runs_done"] > 0  # kept its chunks
            assert c.delete(f"/v1/sweeps/{hers['id']}", headers=ALICE).status_code == 200
        finally:
            kill(procs)


def started_chunks(marker, until=1, timeout=60.0) -> int:
    """The number of chunks started, once it is at least until (or after timeout)."""
    deadline = time.monotonic() + timeout
    while True:
        started = len(marker.read_text().split()) if marker.exists() else 0
        if started >= until or time.monotonic() > deadline:
            return started
        time.sleep(0.05)


def test_a_chunk_slower_than_estimated_is_stopped_at_the_slice_and_run_again_later(tmp_path):
    """Each chunk spins for a minute (the estimate says milliseconds): bob's sweep still starts after
    alice's slice and its grace, on a fresh worker; alice's stopped chunk is pending again."""
    slice_s = 1.0
    marker = tmp_path / "started"
    backend = LocalProcessBackend(1, task=functools.partial(slow_then_run, 60.0, str(marker)))
    procs = []
    with app_with(tmp_path, backend, api_keys=KEYS, sweep_slice_s=slice_s) as c:
        try:
            hers = c.post("/v1/sweeps", json={**SMALL, "runs": 40}, headers=ALICE).json()
            wait(c, hers["id"], ALICE, until=("running",))
            procs = workers_of(backend)
            assert started_chunks(marker) == 1  # alice's first chunk spins
            t0 = time.monotonic()
            his = c.post("/v1/sweeps", json=SMALL, headers=BOB).json()
            started = wait(c, his["id"], BOB, until=("running",))
            waited = time.monotonic() - t0
            assert started["state"] in ("running", "done") and waited < slice_s * (1 + YIELD_GRACE_FRACTION) + 3.0
            assert started_chunks(marker, until=2) == 2  # bob's chunk runs (and spins) on the fresh pool
            took = time.monotonic() - t0
            print(f"bob's sweep started {waited:.2f} s and its first chunk ran {took:.2f} s after submission behind "
                  f"a 60 s chunk (slice {slice_s:g} s)")
            assert took < slice_s * (1 + YIELD_GRACE_FRACTION) + POOL_START_S
            assert not any(p.is_running() and p.status() != psutil.STATUS_ZOMBIE for p in procs)  # alice's ended
            mine = c.get(f"/v1/sweeps/{hers['id']}", headers=ALICE).json()
            assert mine["state"] in ("queued", "running") and mine["progress"]["runs_done"] == 0
            procs = workers_of(backend)  # the fresh pool, running bob's (slow) chunk
            assert c.delete(f"/v1/sweeps/{his['id']}", headers=BOB).status_code == 200
            assert c.delete(f"/v1/sweeps/{hers['id']}", headers=ALICE).status_code == 200
            assert seconds_until_idle(procs, 3 * STOP_WITHIN_S) < STOP_WITHIN_S
        finally:
            kill(procs)
