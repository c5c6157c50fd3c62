"""The real thing: uvicorn in its own process on a free loopback port, called over HTTP."""

import csv
import io
import json
import threading
import time

import httpx
import pytest

from .conftest import LAGRANGE
from .server_process import uvicorn_server

pytestmark = pytest.mark.server


@pytest.fixture(scope="module")
def running_server(tmp_path_factory):
    with uvicorn_server(tmp_path_factory.mktemp("server"), max_samples=20001, compute_threads=1,
                        max_orbits=100000) as running:
        yield running


@pytest.fixture(scope="module")
def server(running_server):
    return running_server.base


def test_kernels_are_compiled_before_the_port_opens(running_server):
    """The lifespan's warm-up finishes before uvicorn binds its port (its "Uvicorn running on" line), so no
    request, the first included, compiles inside its compute deadline; /metrics says how long it took."""
    log = running_server.log()
    assert "compiled kernels ready in" in log, log
    ready = log.index("compiled kernels ready in")
    assert log.index("Waiting for application startup") < ready < log.index("Uvicorn running on"), log
    with httpx.Client(base_url=running_server.base, timeout=30) as c:
        metrics = c.get("/metrics").text
    for module in ("core.simulation.nonlinear", "core.eccentric.chart"):
        assert f'gg_warm_up_seconds{{module="{module}"}}' in metrics, metrics


def test_warm_up_is_recorded_per_app_and_absent_when_off(tmp_path):
    from fastapi.testclient import TestClient

    from app.main import create_app
    from app.settings import Settings
    from core.integrators import kernels

    app = create_app(Settings(warm_up=True, access_log=False, sweeps_db_path=str(tmp_path / "on.sqlite3")))
    for _ in range(2):  # a second start-up of the same app reuses its gauge
        with TestClient(app) as c:
            assert set(app.state.warm_up_s) == {"core.simulation.nonlinear", "core.eccentric.chart"}
            assert all(s > 0 for s in app.state.warm_up_s.values())
            assert kernels.integrate.signatures and kernels.history_columns.signatures
            assert 'gg_warm_up_seconds{module="core.simulation.nonlinear"}' in c.get("/metrics").text
    off = create_app(Settings(warm_up=False, access_log=False, sweeps_db_path=str(tmp_path / "off.sqlite3")))
    with TestClient(off) as c:
        assert off.state.warm_up_s == {} and "gg_warm_up_seconds{" not in c.get("/metrics").text


def test_health_and_info_over_http(server):
    with httpx.Client(base_url=server, timeout=30) as c:
        assert c.get("/healthz").json() == {"status": "ok"}
        info = c.get("/v1/info").json()
        assert info["limits"]["max_samples"] == 20001  # settings come from GG_* in the server's environment
        assert info["limits"]["compute_threads"] == 1


def test_each_request_writes_one_access_line_and_it_is_json(running_server):
    with httpx.Client(base_url=running_server.base, timeout=30) as c:
        rid = c.get("/healthz", headers={"X-Request-ID": "one-line-check"}).headers["x-request-id"]
    time.sleep(0.2)  # the line is written after the response
    lines = [line for line in running_server.log().splitlines() if "/healthz" in line]
    ours = [json.loads(line) for line in lines if line.startswith("{")]
    assert [x["request_id"] for x in ours if x["request_id"] == rid] == [rid]
    assert len(ours) == len(lines), f"access lines that are not JSON: {[x for x in lines if not x.startswith('{')]}"


def test_stability_and_errors_over_http(server):
    with httpx.Client(base_url=server, timeout=30) as c:
        r = c.post("/v1/stability", json=LAGRANGE)
        assert r.status_code == 200 and r.json()["region"]["name"] == "Lagrange"
        bad = c.post("/v1/stability", json={"inertia_kg_m2": [50, 100, 200], "orbit": {"altitude_km": 500}})
        assert bad.status_code == 422
        assert bad.json()["detail"] == "inertia_kg_m2 violates the triangle inequality: Ix + Iy = 150 < Iz = 200"
        big = c.post("/v1/simulate", json={**LAGRANGE, "samples": 20002})
        assert big.status_code == 422 and "GG_MAX_SAMPLES" in big.json()["detail"]


def test_csv_download_matches_json(server):
    req = {**LAGRANGE, "initial": {"alpha_deg": [1, 1, 1]}, "duration": {"orbits": 10}, "samples": 20001}
    with httpx.Client(base_url=server, timeout=60) as c:
        j = c.post("/v1/simulate", json=req)
        r = c.post("/v1/simulate", json=req, headers={"Accept": "text/csv"})
    assert j.status_code == 200 and r.status_code == 200
    assert r.headers["content-type"].startswith("text/csv")
    assert r.headers["content-disposition"] == 'attachment; filename="simulation.csv"'
    rows = list(csv.reader(io.StringIO(r.text)))
    series = j.json()["series"]
    assert rows[0] == list(series)
    assert len(rows) == 20002
    for k, name in enumerate(rows[0]):
        assert [float(row[k]) for row in rows[1:]] == series[name], name


def test_a_long_simulation_does_not_block_other_requests(server):
    # about a second with the compiled integrator (half a minute with scipy's)
    long_req = {**LAGRANGE, "initial": {"alpha_deg": [5, 5, 5]}, "duration": {"orbits": 10000}, "samples": 2001}
    done = {}

    def run():
        with httpx.Client(base_url=server, timeout=120) as c:
            t0 = time.monotonic()
            done["status"] = c.post("/v1/simulate", json=long_req).status_code
            done["seconds"] = time.monotonic() - t0

    worker = threading.Thread(target=run)
    worker.start()
    latencies = []
    with httpx.Client(base_url=server, timeout=30) as c:
        time.sleep(0.05)
        while worker.is_alive() and len(latencies) < 50:
            t0 = time.monotonic()
            assert c.get("/healthz").status_code == 200
            assert c.post("/v1/stability", json=LAGRANGE).status_code == 200
            latencies.append(time.monotonic() - t0)
            time.sleep(0.02)
    worker.join(timeout=120)
    assert done.get("status") == 200
    print(f"long simulation {done['seconds']:.2f} s; {len(latencies)} short requests, slowest "
          f"{max(latencies, default=0):.3f} s")
    if latencies:  # with a fast enough integrator the long request may finish first
        assert max(latencies) < 0.5, (latencies, done)
