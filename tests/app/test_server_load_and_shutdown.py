"""The real server under load and at shutdown: /healthz stays fast, SIGTERM finishes what is in flight."""

import re
import signal
import threading
import time

import httpx
import pytest

from .conftest import LAGRANGE
from .server_process import uvicorn_server

pytestmark = pytest.mark.server

BUSY = {**LAGRANGE, "duration": {"orbits": 2000}, "samples": 2001, "rtol": 1e-14,
        "initial": {"alpha_dot_rad_s": [0.01, 0.0, 0.0]}}
"""About 1.4 million integrator steps: a second or so of one worker; small response."""
SETTINGS = dict(compute_threads=2, max_queued_jobs=16, max_orbits=5000, max_integrator_steps=2_000_000)


def gauge(base: str, name: str) -> float:
    text = httpx.get(base + "/metrics", timeout=5).text
    found = re.search(rf"^{name} ([0-9.e+-]+)$", text, flags=re.M)
    return float(found.group(1)) if found else 0.0


def wait_for(predicate, timeout_s: float = 10.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.02)
    return False


def test_healthz_answers_within_100_ms_while_the_pool_is_saturated(tmp_path):
    with uvicorn_server(tmp_path, **SETTINGS) as server:
        results = []

        def simulate():
            with httpx.Client(base_url=server.base, timeout=120) as c:
                results.append(c.post("/v1/simulate", json=BUSY).status_code)

        workers = [threading.Thread(target=simulate) for _ in range(6)]
        for w in workers:
            w.start()
        assert wait_for(lambda: gauge(server.base, "gg_compute_running") == 2), "the pool never filled"
        latencies = []
        with httpx.Client(base_url=server.base, timeout=5) as c:
            c.get("/healthz")  # open the keep-alive connection
            while gauge(server.base, "gg_compute_running") == 2 and len(latencies) < 40:
                t0 = time.perf_counter()
                r = c.get("/healthz")
                latencies.append(time.perf_counter() - t0)
                assert r.status_code == 200
                small = c.post("/v1/stability", json=LAGRANGE)  # a small request answers too
                assert small.status_code == 200
                time.sleep(0.03)
        for w in workers:
            w.join(120)
    assert results == [200] * 6
    assert len(latencies) >= 10, latencies
    latencies.sort()
    median = latencies[len(latencies) // 2]
    print(f"/healthz under a saturated pool: {len(latencies)} probes, median {median * 1e3:.1f} ms, "
          f"max {latencies[-1] * 1e3:.1f} ms")
    assert latencies[-1] < 0.100, latencies


def test_sigterm_finishes_the_request_in_flight(tmp_path):
    with uvicorn_server(tmp_path, **SETTINGS) as server:
        done = {}

        def slow():
            with httpx.Client(base_url=server.base, timeout=120) as c:
                t0 = time.perf_counter()
                done["response"] = c.post("/v1/simulate", json={**BUSY, "samples": 20001})
                done["seconds"] = time.perf_counter() - t0

        worker = threading.Thread(target=slow)
        worker.start()
        assert wait_for(lambda: gauge(server.base, "gg_compute_running") == 1)
        server.proc.send_signal(signal.SIGTERM)
        time.sleep(0.2)
        with pytest.raises(httpx.HTTPError):  # no new connections once shutting down
            httpx.get(server.base + "/healthz", timeout=2)
        worker.join(120)
        code = server.proc.wait(timeout=60)
        r = done["response"]
        assert r.status_code == 200
        out = r.json()  # the whole body arrived
        assert out["success"] is True and len(out["series"]["time_s"]) == 20001
        # uvicorn re-raises the SIGTERM it caught once the graceful shutdown is complete
        assert code in (0, -signal.SIGTERM), server.log()[-3000:]
        log = server.log()
        assert log.index("Shutting down") < log.index('"path":"/v1/simulate"') < log.index(
            "Application shutdown complete"), log[-3000:]
