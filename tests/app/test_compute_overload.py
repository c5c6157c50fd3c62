"""The compute pool's overload, as a client sees it: 503 with Retry-After, at once; an abandoned simulation
stops at its deadline and gives its worker back."""

import time

import numpy as np
import pytest

from app.schemas.simulate import SIMULATE_EXAMPLES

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


def test_the_estimate_refuses_the_hostile_request_saying_expected_and_found():
    with make_client() as c:
        r = c.post("/v1/simulate", json=hostile_simulation(1000))
    assert r.status_code == 422, r.text
    detail = r.json()["detail"]
    assert detail.startswith("duration: the simulation needs about ")
    assert "each 61 times the plain body's for 0 disturbance terms and 2000 plates" in detail
    assert "the limit is 1000000 (GG_MAX_INTEGRATOR_STEPS)" in detail


DAMPED = {**LAGRANGE, "model": "nonlinear", "initial": {"alpha_deg": [5, 5, 5]}, "samples": 101}


@pytest.mark.parametrize("extra", [
    {"wheel_momentum_n_m_s": [0.0, 1.0, 0.0], "duration": {"orbits": 100}},
    {"damper": {"kind": "rate", "coefficients_n_m_s": [0.05, 0.05, 0.05]}, "duration": {"orbits": 100}},
    {"damper": {"kind": "spherical", "inertia_kg_m2": 5.0, "coefficient_n_m_s": 0.01}, "duration": {"orbits": 100}},
    {"disturbances": [{"kind": "aerodynamic", "density_kg_m3": 1e-11, "projected_areas_m2": [1.0, 2.0, 1.0],
                       "cp_offset_m": [0.05, 0.0, 0.02]}], "duration": {"orbits": 100}},
    {"disturbances": [{"kind": "constant_body", "torque_n_m": [1e-6, 0.0, 1e-6]}], "duration": {"orbits": 1000}},
])
def test_the_estimate_accepts_what_designers_ask_for(client, extra):
    # no false refusals: each of these runs in well under a second
    r = client.post("/v1/simulate", json={**DAMPED, **extra})
    assert r.status_code == 200, r.text


@pytest.mark.parametrize("name", SIMULATE_EXAMPLES)
def test_the_estimate_accepts_the_documented_examples(client, name):
    r = client.post("/v1/simulate", json=SIMULATE_EXAMPLES[name]["value"])
    assert r.status_code == 200, r.text


def test_an_abandoned_simulation_frees_its_worker_within_a_second_of_its_503():
    timeout_s = 2.0
    # the estimate refuses this request on the defaults (above); with its limit lifted, as for a request the
    # estimate underrates, one orbit takes ~100,000 step attempts (10-20 s) and only the deadline inside the
    # integration stops it at 2 s (without it the worker stayed busy to the end, and this test waited for it)
    with make_client(compute_threads=1, compute_timeout_s=timeout_s, max_integrator_steps=10**9) as c:
        pool = c.app.state.compute
        t0 = time.monotonic()
        r = c.post("/v1/simulate", json=hostile_simulation(1))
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


EQUILIBRIA = {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0}}


def test_a_request_that_does_not_integrate_runs_on_the_analysis_lane_while_simulations_hold_the_workers():
    """Every main worker held (as by long simulations): /v1/equilibria is still answered at once on the
    analysis lane, a simulation waits for a main worker, and with no analysis lane equilibria waits too."""
    with make_client(compute_threads=1, max_queued_jobs=0) as c:
        pool = c.app.state.compute
        token = object()
        c.portal.call(pool.limiter.acquire_on_behalf_of, token)
        try:
            assert c.post("/v1/equilibria", json=EQUILIBRIA).status_code == 200
            assert c.post("/v1/simulate", json=SHORT).status_code == 503  # no main worker, no queue
        finally:
            c.portal.call(pool.limiter.release_on_behalf_of, token)
    with make_client(compute_threads=1, max_queued_jobs=0, compute_analysis_threads=0) as c:
        pool = c.app.state.compute
        c.portal.call(pool.limiter.acquire_on_behalf_of, token)
        try:
            assert c.post("/v1/equilibria", json=EQUILIBRIA).status_code == 503
        finally:
            c.portal.call(pool.limiter.release_on_behalf_of, token)


def test_every_analysis_route_is_a_heavy_route_of_the_app_that_does_not_integrate():
    from app.compute import ANALYSIS_ROUTES
    from app.main import create_app

    assert ANALYSIS_ROUTES <= set(create_app().openapi()["paths"])
    assert not ANALYSIS_ROUTES & {"/v1/simulate", "/v1/simulate/table", "/v1/plots/time-history", "/v1/robustness",
                                  "/v1/pointing-budget", "/v1/eccentric/pitch-libration"}


def _my_nice() -> int:
    import os
    import threading

    return os.getpriority(os.PRIO_PROCESS, threading.get_native_id())


def test_main_workers_yield_the_cpu_to_the_analysis_lane_and_the_event_loop():
    """GG_COMPUTE_NICE raises the main workers' nice value (per thread on Linux); the analysis lane's
    threads and the event loop keep theirs, so short work wins the CPU while simulations run."""
    import os

    if not hasattr(os, "setpriority"):
        pytest.skip("no per-thread priorities on this platform")
    base = _my_nice()
    with make_client(compute_threads=1, compute_nice=7) as c:
        pool = c.app.state.compute
        main_nice = pool.executor.submit(_my_nice).result()
        lane_nice = pool.analysis_executor.submit(_my_nice).result()
    assert main_nice == min(base + 7, 19) and lane_nice == base
    with make_client(compute_threads=1, compute_nice=0) as c:
        assert c.app.state.compute.executor.submit(_my_nice).result() == base
