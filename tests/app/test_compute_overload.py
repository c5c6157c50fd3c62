"""The compute pool's overload, as a client sees it: 503 with Retry-After, at once; an abandoned simulation
stops at its deadline and gives its worker back."""

import time

import numpy as np

from .conftest import LAGRANGE, make_client
from .test_plots_endpoints import SHORT


def test_a_full_compute_pool_answers_503_with_retry_after_over_http():
    with make_client(compute_threads=1, max_queued_jobs=0) as c:
        pool = c.app.state.compute
        token = object()
        c.portal.call(pool.limiter.acquire_on_behalf_of, token)  # the one worker is busy
        try:
            t0 = time.perf_counter()
            r = c.post("/v1/simulate", json=SHORT)
            took = time.perf_counter() - t0
        finally:
            c.portal.call(pool.limiter.release_on_behalf_of, token)
        assert r.status_code == 503 and r.headers["retry-after"] == "1"
        assert r.json()["detail"] == ("all 1 workers are busy and 0 requests are waiting (GG_MAX_QUEUED_JOBS = 0); "
                                      "retry later")
        assert took < 2.0  # refused at once, not after waiting (generous for a loaded machine)
        assert c.post("/v1/simulate", json=SHORT).status_code == 200  # served once the worker is free


def hostile_simulation(orbits: float) -> dict:
    """The hostile client's request: nonlinear, rtol 1e-10, 20 aerodynamic items of 100 one-sided plates facing
    every way (their kinks make the integrator reject step after step), ~230 KB of JSON."""
    rng = np.random.default_rng(1)
    def plate():
        return {"area_m2": 1.0, "normal": rng.normal(size=3).tolist(), "center_m": rng.normal(size=3).tolist()}

    items = [{"kind": "aerodynamic", "density_kg_m3": 1e-11, "plates": [plate() for _ in range(100)]}
             for _ in range(20)]
    return {**LAGRANGE, "model": "nonlinear", "rtol": 1e-10, "duration": {"orbits": orbits}, "samples": 11,
            "disturbances": items}


FREED_S = 1.5
"""How soon after its 503 an abandoned simulation must have given its worker back (s): the integrator
reads the clock every 256 step attempts (~40 ms for these 2,000 plates), plus the scheduling of a loaded
2-core machine. Without the budget in the integration the worker stayed busy for minutes."""


def test_an_abandoned_simulation_frees_its_worker_within_a_second_of_its_503():
    timeout_s = 2.0
    with make_client(compute_threads=1, compute_timeout_s=timeout_s) as c:
        pool = c.app.state.compute
        t0 = time.monotonic()
        r = c.post("/v1/simulate", json=hostile_simulation(20))  # accepted by the estimate, hours of work
        answered = time.monotonic()
        assert r.status_code == 503, r.text
        assert r.headers["retry-after"] == "5"
        assert r.json()["detail"].startswith(f"the computation did not finish within GG_COMPUTE_TIMEOUT_S = "
                                             f"{timeout_s:g} s")
        assert answered - t0 >= timeout_s
        while pool.statistics()["running"] and time.monotonic() - answered < 30.0:
            time.sleep(0.02)
        freed = time.monotonic() - answered
        assert freed <= FREED_S, f"the worker was busy {freed:.1f} s after the 503"
        assert pool.statistics() == {"running": 0, "waiting": 0, "abandoned": 0}
        t1 = time.monotonic()
        assert c.post("/v1/simulate", json=SHORT).status_code == 200  # the freed worker serves the next request
        assert time.monotonic() - t1 < timeout_s
