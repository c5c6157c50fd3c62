"""Work is bounded before it starts, and a computation that runs too long gets 503 without losing a worker.

* Every limit refuses its request quickly with 422 (413 for the body) naming the GG_ setting, and
  no computation is handed to a worker (the pool's counter and the compute metric stay put).
* The integrator-step estimate (app.cost) agrees with what the compiled integrator really does.
* GG_COMPUTE_TIMEOUT_S: 503 with a message and Retry-After; the abandoned computation keeps its
  worker token until it finishes (no over-commit), then the worker serves the next requests.
"""

import re
import time

import pytest

from app.cost import integrator_steps, perigee_rate_factor

from .conftest import LAGRANGE, make_client

TIGHT = dict(max_samples=1001, max_orbits=20, max_rate_rad_s=0.01, max_map_points=400, max_point_masses=3,
             max_body_bytes=20_000, max_integrator_steps=1_000)

OVER = [
    ("GG_MAX_SAMPLES", "/v1/simulate", {**LAGRANGE, "samples": 1002}, "samples",
     r"samples = 1002 exceeds the limit of 1001 \(GG_MAX_SAMPLES\)"),
    ("GG_MAX_ORBITS", "/v1/simulate", {**LAGRANGE, "duration": {"orbits": 21}}, "duration",
     r"the duration is 21 orbits .* the limit is 20 orbits \(GG_MAX_ORBITS\)"),
    ("GG_MAX_ORBITS in seconds", "/v1/simulate", {**LAGRANGE, "duration": {"seconds": 1e9}}, "duration",
     r"orbits \(1e\+09 s\); the limit is 20 orbits \(GG_MAX_ORBITS\)"),
    ("GG_MAX_RATE_RAD_S", "/v1/simulate", {**LAGRANGE, "initial": {"alpha_dot_rad_s": [0, 0, -0.02]}},
     "initial.alpha_dot_rad_s", r"\|alpha_dot\| = 0.02 rad/s exceeds the limit of 0.01 rad/s \(GG_MAX_RATE_RAD_S\)"),
    ("GG_MAX_INTEGRATOR_STEPS (rtol)", "/v1/simulate", {**LAGRANGE, "duration": {"orbits": 20}, "rtol": 1e-14},
     "duration", r"needs about 1.4\de\+03 integrator steps .*; the limit is 1000 \(GG_MAX_INTEGRATOR_STEPS\)"),
    ("GG_MAX_INTEGRATOR_STEPS (rate)", "/v1/simulate",
     {**LAGRANGE, "duration": {"orbits": 10}, "initial": {"alpha_dot_rad_s": [0.01, 0, 0]}}, "duration",
     r"integrator steps \(10 orbits at rtol 3e-13, \|alpha_dot\| 0.01 rad/s, eccentricity 0\); the limit is 1000"),
    ("GG_MAX_INTEGRATOR_STEPS (eccentricity)", "/v1/simulate",
     {**LAGRANGE, "orbit": {"perigee_altitude_km": 500, "eccentricity": 0.95}, "duration": {"orbits": 1}},
     "duration", r"eccentricity 0.95\); the limit is 1000 \(GG_MAX_INTEGRATOR_STEPS\)"),
    ("GG_MAX_MAP_POINTS grid", "/v1/stability-map", {"kx": {"num": 21}, "ky": {"num": 20}}, "kx.num",
     r"the map has 420 points; the limit is 400 \(GG_MAX_MAP_POINTS\)"),
    ("GG_MAX_MAP_POINTS points", "/v1/stability-map", {"points": [[0.1, 0.2]] * 401}, "points",
     r"the map has 401 points; the limit is 400 \(GG_MAX_MAP_POINTS\)"),
    ("GG_MAX_POINT_MASSES", "/v1/torque",
     {**LAGRANGE, "alpha_rad": [0, 0, 0], "masses": [{"mass_kg": 1, "position_m": [i, 1, 0]} for i in range(4)]},
     "masses", r"4 point masses exceed the limit of 3 \(GG_MAX_POINT_MASSES\)"),
]


@pytest.fixture(scope="module")
def tight():
    with make_client(**TIGHT) as c:
        yield c


def computations(c) -> tuple[int, float]:
    """(computations handed to a worker, gg_compute_seconds samples) of the app behind client c."""
    pool = c.app.state.compute
    count = sum(s.value for m in c.app.state.metrics.compute_seconds.collect() for s in m.samples
                if s.name.endswith("_count"))
    return pool.submitted, count


@pytest.mark.parametrize("limit, path, body, field, message", OVER, ids=[o[0] for o in OVER])
def test_a_request_over_a_limit_is_refused_before_any_work(tight, limit, path, body, field, message):
    before = computations(tight)
    t0 = time.perf_counter()
    r = tight.post(path, json=body)
    elapsed = time.perf_counter() - t0
    assert r.status_code == 422, r.text
    assert r.json()["errors"][0]["field"] == field
    assert re.search(message, r.json()["detail"]), r.json()["detail"]
    assert computations(tight) == before, "no computation may start for a refused request"
    assert elapsed < 1.0


def test_the_body_limit_refuses_before_parsing(tight):
    before = computations(tight)
    r = tight.post("/v1/stability-map", json={"points": [[0.123456789, 0.987654321]] * 2000})
    assert r.status_code == 413 and "(GG_MAX_BODY_BYTES)" in r.json()["detail"]
    assert computations(tight) == before


def test_a_request_within_the_limits_does_start_work(tight):
    """The counters above can move: a request just inside every limit is computed."""
    before = computations(tight)
    r = tight.post("/v1/simulate", json={**LAGRANGE, "samples": 1001, "duration": {"orbits": 20}})
    assert r.status_code == 200 and r.json()["success"] is True
    r = tight.post("/v1/stability-map", json={"kx": {"num": 20}, "ky": {"num": 20}})
    assert r.status_code == 200
    after = computations(tight)
    assert after[0] == before[0] + 2 and after[1] == before[1] + 2


# --- the integrator-step estimate against the integrator ------------------------------------------

CASES = [  # (orbit, initial, orbits, rtol)
    ({"altitude_km": 500}, {"alpha_deg": [5, 5, 5]}, 20, None),
    ({"altitude_km": 500}, {"alpha_deg": [5, 5, 5]}, 20, 1e-14),
    ({"altitude_km": 500}, {"alpha_deg": [5, 5, 5]}, 20, 1e-8),
    ({"altitude_km": 500}, {"alpha_deg": [5, 5, 5]}, 20, 1e-3),
    ({"altitude_km": 500}, {"alpha_dot_rad_s": [0.011, 0.011, 0.011]}, 2, None),
    ({"altitude_km": 500}, {"alpha_dot_rad_s": [0.1, 0.0, 0.0]}, 1, None),
    ({"perigee_altitude_km": 500, "eccentricity": 0.5}, {"alpha_deg": [5, 5, 5]}, 5, None),
    ({"perigee_altitude_km": 500, "eccentricity": 0.9}, {"alpha_deg": [5, 5, 5]}, 2, None),
    ({"perigee_altitude_km": 500, "eccentricity": 0.9}, {"alpha_dot_rad_s": [0.01, 0.01, 0.01]}, 1, None),
]


@pytest.mark.parametrize("orbit, initial, orbits, rtol", CASES)
def test_the_step_estimate_matches_the_integrator(client, orbit, initial, orbits, rtol):
    body = {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": orbit, "initial": initial,
            "duration": {"orbits": orbits}, "samples": 11}
    if rtol is not None:
        body["rtol"] = rtol
    r = client.post("/v1/simulate", json=body)
    assert r.status_code == 200, r.text
    out = r.json()
    d = out["diagnostics"]
    attempts = d["steps"] + d["rejected_steps"]
    n = out["orbit"]["mean_motion_rad_s"]
    rate = max(abs(v) for v in initial.get("alpha_dot_rad_s", [0.0]))
    estimate = integrator_steps(orbits, n, d["rtol"], rate, orbit.get("eccentricity", 0.0))
    # within a factor 0.6 .. 3.5: conservative where it errs (eccentric orbits), never far below
    assert 0.6 * attempts <= estimate <= 3.5 * attempts, (estimate, attempts)


def test_perigee_rate_factor():
    assert perigee_rate_factor(0.0) == 1.0
    assert perigee_rate_factor(0.9) == pytest.approx(43.6, rel=1e-2)
    assert perigee_rate_factor(1.0) == float("inf")


# --- the wall-clock limit -----------------------------------------------------------------------

LONG = {**LAGRANGE, "duration": {"orbits": 3000}, "samples": 11, "rtol": 1e-14,
        "initial": {"alpha_dot_rad_s": [0.01, 0.0, 0.0]}}
"""About 2 million step attempts: one to two seconds of the compiled integrator."""


def test_a_computation_over_the_time_limit_gets_503_and_the_worker_comes_back():
    with make_client(compute_timeout_s=0.25, compute_threads=1, max_orbits=5000,
                     max_integrator_steps=5_000_000) as c:
        pool = c.app.state.compute
        t0 = time.perf_counter()
        r = c.post("/v1/simulate", json=LONG)
        elapsed = time.perf_counter() - t0
        assert r.status_code == 503, r.text
        assert re.search(r"did not finish within GG_COMPUTE_TIMEOUT_S = 0.25 s", r.json()["detail"])
        assert r.headers["retry-after"] == "5"
        assert elapsed < 1.0, "answered at the deadline, not when the computation ends"
        # until the integrator reads its clock (every 256 attempts) the abandoned computation holds its worker:
        # the pool is not over-committed
        stats = pool.statistics()
        assert stats["running"] <= 1 and stats["waiting"] == 0 and stats["abandoned"] <= stats["running"]
        t1 = time.perf_counter()
        assert c.get("/healthz").status_code == 200
        assert time.perf_counter() - t1 < 0.5
        deadline = time.monotonic() + 30
        while (pool.statistics()["abandoned"] or pool.statistics()["running"]) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert pool.statistics() == {"running": 0, "waiting": 0, "abandoned": 0}
        # the worker serves the next requests
        for _ in range(3):
            ok = c.post("/v1/simulate", json={**LAGRANGE, "samples": 11})
            assert ok.status_code == 200 and ok.json()["success"] is True
        metrics = c.get("/metrics").text
        assert 'gg_compute_rejected_total{reason="timeout"} 1.0' in metrics
        assert "gg_compute_abandoned 0.0" in metrics


def test_waiting_too_long_for_a_worker_is_503_too():
    with make_client(compute_timeout_s=0.3, compute_threads=1, max_orbits=5000,
                     max_integrator_steps=5_000_000) as c:
        # the one worker is busy for longer than the limit (a simulation would now stop at its own deadline)
        pool = c.app.state.compute
        token = object()
        c.portal.call(pool.limiter.acquire_on_behalf_of, token)
        try:
            r = c.post("/v1/simulate", json={**LAGRANGE, "samples": 11})
        finally:
            c.portal.call(pool.limiter.release_on_behalf_of, token)
        assert r.status_code == 503
        assert re.search(r"no worker became free within GG_COMPUTE_TIMEOUT_S = 0.3 s", r.json()["detail"])
