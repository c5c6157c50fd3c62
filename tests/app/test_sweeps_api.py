"""/v1/sweeps: submit (202), progress and summary, the run table, cancel, limits, restarts,
reproducibility across workers and chunk sizes, and a worker process that dies."""

import csv
import functools
import io
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import httpx
import numpy as np
import pytest
from fastapi.testclient import TestClient

from app.main import create_app
from app.settings import Settings
from app.sweeps.backends import LocalProcessBackend
from app.sweeps.runner import SweepService
from app.sweeps.store import SweepStore
from app.sweeps.tasks import run_chunk_task

from .server_process import free_port

ROOT = Path(__file__).resolve().parents[2]

STRADDLE = {
    "inertia_kg_m2": [200.0, 200.0, 300.0],
    "orbit": {"altitude_km": 500.0},
    "distributions": {
        "inertia_y_kg_m2": {"kind": "uniform", "low": 150.0, "high": 250.0},
        "alpha_x_deg": {"kind": "normal", "std": 1.0},
        "alpha_z_deg": {"kind": "normal", "std": 1.0},
    },
    "duration": {"orbits": 10},
    "samples": 201,
    "runs": 120,
    "seed": 11,
}
"""Across the pitch boundary Iy = Ix: about half the runs tumble in pitch."""


def sweep_client(db, **settings) -> TestClient:
    return TestClient(create_app(Settings(warm_up=False, sweeps_db_path=str(db), **settings)))


FINAL = ("done", "failed", "cancelled", "interrupted")


def wait(c, job_id, timeout=120.0, until=()):
    """Poll until the job reaches a state in until, or a final state."""
    deadline = time.monotonic() + timeout
    while True:
        job = c.get(f"/v1/sweeps/{job_id}").json()
        if job["state"] in until + FINAL or time.monotonic() > deadline:
            return job
        time.sleep(0.05)


def run_table(c, spec, fmt="csv"):
    r = c.post("/v1/sweeps", json=spec)
    assert r.status_code == 202, r.text
    job = wait(c, r.json()["id"])
    assert job["state"] == "done", job
    return job, c.get(f"/v1/sweeps/{job['id']}/runs", params={"format": fmt}).content


@pytest.fixture(scope="module")
def inline(tmp_path_factory):
    with sweep_client(tmp_path_factory.mktemp("sweeps") / "db.sqlite3", sweep_workers=0, sweep_chunk_runs=25) as c:
        yield c


@pytest.fixture(scope="module")
def reference(inline):
    """The straddling sweep run inline: its job and CSV run table."""
    return run_table(inline, STRADDLE)


def test_submit_answers_202_at_once_and_the_job_finishes_with_a_summary(inline, reference):
    r = inline.post("/v1/sweeps", json={**STRADDLE, "runs": 2000})
    assert r.status_code == 202
    job = r.json()
    assert job["state"] in ("queued", "running") and r.headers["location"] == f"/v1/sweeps/{job['id']}"
    assert job["progress"]["runs_total"] == 2000 and job["links"]["runs"] == f"/v1/sweeps/{job['id']}/runs"
    running = wait(inline, job["id"], until=("running",))
    assert running["state"] == "done" or running["progress"]["runs_done"] < 2000
    inline.delete(f"/v1/sweeps/{job['id']}")

    done, _ = reference
    p = done["progress"]
    assert (p["runs_done"], p["runs_total"], p["chunks_done"], p["chunks_total"]) == (120, 120, 5, 5)
    assert p["fraction"] == 1.0 and p["rate_runs_s"] > 0 and p["eta_s"] == 0.0
    assert done["backend"] == "inline (in the server process)" and done["error"] is None
    s = done["summary"]
    assert s["runs"] == 120 and s["runs_with_errors"] == 0
    bounded = s["outcomes"]["bounded"]
    assert bounded["lower"] < 0.5 < bounded["upper"] and bounded["trials"] == 120
    assert set(s["percentiles"]["max_rotation_rad"]) == {"p1", "p5", "p25", "p50", "p75", "p95", "p99"}
    assert len(s["worst_runs"]) == 10
    assert done["spec"]["seed"] == 11 and done["spec"]["threshold_deg"] == 10.0


def test_the_run_table_as_csv_and_ndjson(inline, reference):
    job, body = reference
    rows = list(csv.DictReader(io.StringIO(body.decode())))
    assert len(rows) == 120 and [int(r["run"]) for r in rows] == list(range(120))
    assert list(rows[0]) == [
        "run", "inertia_x_kg_m2", "inertia_y_kg_m2", "inertia_z_kg_m2", "alpha_x_rad", "alpha_y_rad", "alpha_z_rad",
        "alpha_dot_x_rad_s", "alpha_dot_y_rad_s", "alpha_dot_z_rad_s", "integrator_success", "max_abs_alpha_x_rad",
        "max_abs_alpha_y_rad", "max_abs_alpha_z_rad", "max_rotation_rad", "bounded", "linear_verdict", "region_id",
        "jacobi_relative_drift", "error"]
    r = inline.get(f"/v1/sweeps/{job['id']}/runs", headers={"Accept": "application/x-ndjson"})
    assert r.headers["content-type"] == "application/x-ndjson"
    lines = [json.loads(line) for line in r.text.splitlines()]
    assert len(lines) == 120
    for row, line in zip(rows, lines, strict=True):
        assert float(row["max_rotation_rad"]) == line["max_rotation_rad"]
        assert (row["bounded"] == "true") == line["bounded"]
        assert row["linear_verdict"] == line["linear_verdict"]
    # bounded runs are those within 10 deg, and P(bounded) counts them
    bounded = [line["bounded"] for line in lines]
    assert sum(bounded) == job["summary"]["outcomes"]["bounded"]["successes"]
    assert all(b == (line["max_rotation_rad"] <= math.radians(10)) for b, line in zip(bounded, lines, strict=True))
    assert inline.get(f"/v1/sweeps/{job['id']}/runs", headers={"Accept": "image/png"}).status_code == 406


def test_metrics_choose_the_columns(inline):
    _, body = run_table(inline, {**STRADDLE, "runs": 10, "metrics": ["bounded"]})
    header = body.decode().splitlines()[0].split(",")
    assert header[-3:] == ["integrator_success", "bounded", "error"]


def test_a_worst_run_reruns_singly_on_simulate(inline, reference):
    worst = reference[0]["summary"]["worst_runs"][0]
    r = inline.post("/v1/simulate", json=worst["rerun"])
    assert r.status_code == 200
    series = r.json()["series"]
    for axis in "xyz":
        got = max(abs(v) for v in series[f"alpha_{axis}_rad"])
        assert got == pytest.approx(worst["metrics"][f"max_abs_alpha_{axis}_rad"], rel=1e-6, abs=1e-9)
    assert worst["metrics"]["bounded"] is False and worst["metrics"]["linear_verdict"] == "unstable"


def test_non_physical_draws_are_runs_with_an_error(inline):
    spec = {"inertia_kg_m2": [150.0, 100.0, 250.0], "orbit": {"altitude_km": 500.0}, "samples": 51,
            "duration": {"orbits": 1}, "runs": 50,
            "distributions": {"inertia_x_kg_m2": {"kind": "uniform", "low": 100.0, "high": 200.0}}}
    job, body = run_table(inline, spec)
    rows = list(csv.DictReader(io.StringIO(body.decode())))
    bad = [r for r in rows if float(r["inertia_x_kg_m2"]) < 150.0]
    assert bad and all(r["error"].startswith("inertia_kg_m2 violates the triangle inequality") for r in bad)
    assert all(r["max_rotation_rad"] == "" for r in bad)
    s = job["summary"]
    assert s["runs_with_errors"] == len(bad) and s["outcomes"]["bounded"]["trials"] == 50 - len(bad)


def test_a_tensor_sweep_reports_principal_moments(inline):
    spec = {"inertia_kg_m2": [[100.0, 0.0, 0.0], [0.0, 200.0, 0.0], [0.0, 0.0, 250.0]], "orbit": {"altitude_km": 500.0},
            "distributions": {"inertia_xy_kg_m2": {"kind": "normal", "std": 3.0}}, "runs": 8, "samples": 51,
            "duration": {"orbits": 1}, "worst_runs": 1}
    job, body = run_table(inline, spec, fmt="ndjson")
    rows = [json.loads(line) for line in body.decode().splitlines()]
    assert rows[0]["inertia_xy_kg_m2"] != 0.0 and rows[0]["inertia_x_kg_m2"] < 100.0
    rerun = job["summary"]["worst_runs"][0]["rerun"]
    assert np.shape(rerun["inertia_kg_m2"]) == (3, 3)
    assert inline.post("/v1/simulate", json=rerun).status_code == 200


def test_cancel_then_delete_and_not_found(inline):
    r = inline.post("/v1/sweeps", json={**STRADDLE, "runs": 20000})
    job_id = r.json()["id"]
    wait(inline, job_id, until=("running",))
    d = inline.delete(f"/v1/sweeps/{job_id}")
    assert d.status_code == 200
    job = wait(inline, job_id)
    assert job["state"] == "cancelled" and job["progress"]["runs_done"] < 20000
    partial = inline.get(f"/v1/sweeps/{job_id}/runs").text.splitlines()
    assert len(partial) - 1 == job["progress"]["runs_done"]
    again = inline.delete(f"/v1/sweeps/{job_id}")  # a finished (here cancelled) sweep: removed
    assert again.status_code == 204 and again.content == b""
    assert inline.get(f"/v1/sweeps/{job_id}").status_code == 404
    assert inline.delete(f"/v1/sweeps/{job_id}").status_code == 404
    missing = inline.get("/v1/sweeps/nope")
    assert missing.status_code == 404 and missing.json()["errors"][0]["field"] == "id"
    assert inline.get("/v1/sweeps/nope/runs").status_code == 404
    assert inline.delete("/v1/sweeps/nope").status_code == 404


@pytest.mark.parametrize(
    "change, field, words",
    [
        ({"runs": 600, "distributions": {"alpha_x_deg": {"kind": "grid", "values": [0, 1, 2, 3, 4]}}}, "runs",
         "5 grid points x 600 runs = 3000 runs; the limit is 2000 (GG_MAX_SWEEP_RUNS)"),
        ({"samples": 5000}, "samples", "GG_MAX_SAMPLES"),
        ({"duration": {"orbits": 200}}, "duration", "GG_MAX_ORBITS"),
        ({"initial": {"alpha_dot_rad_s": [0.5, 0, 0]}}, "initial.alpha_dot_rad_s", "GG_MAX_RATE_RAD_S"),
        ({"orbit": {"eccentricity": 0.1, "perigee_altitude_km": 500}}, "orbit.eccentricity", "eccentric"),
        ({"distributions": {"inertia_xx_kg_m2": {"kind": "normal", "std": 1}}}, None, "vary inertia_x/y/z_kg_m2"),
        ({"distributions": {"alpha_x_deg": {"kind": "uniform", "low": 2, "high": 1}}}, "distributions.alpha_x_deg",
         "low <= high"),
        ({"distributions": {"alpha_x_deg": {"kind": "normal"}}}, "distributions.alpha_x_deg", "needs std"),
        ({"distributions": {"alpha_x_deg": {"kind": "normal", "std": 1}, "alpha_x_rad": {"kind": "fixed"}}},
         "distributions", "not both"),
        ({"distributions": {"alpha_xx_deg": {"kind": "fixed"}}}, "distributions.alpha_xx_deg", "did you mean"),
        ({"metrics": ["bounded", "bounded"]}, None, "twice"),
    ],
)
def test_invalid_sweeps_get_422_naming_the_problem(tmp_path, change, field, words):
    with sweep_client(tmp_path / "db.sqlite3", sweep_workers=0, max_sweep_runs=2000, max_samples=1001,
                      max_orbits=100) as c:
        r = c.post("/v1/sweeps", json={**STRADDLE, **change})
    assert r.status_code == 422, r.text
    body = r.json()
    assert words in body["detail"]
    if field is not None:
        assert body["errors"][0]["field"] == field
    assert not (tmp_path / "db.sqlite3").exists()  # nothing stored for a refused sweep


def test_too_many_queued_sweeps_get_429_with_retry_after(tmp_path):
    with sweep_client(tmp_path / "db.sqlite3", sweep_workers=0, max_queued_sweeps=1) as c:
        first = c.post("/v1/sweeps", json={**STRADDLE, "runs": 20000}).json()
        r = c.post("/v1/sweeps", json=STRADDLE)
        assert r.status_code == 429 and "GG_MAX_QUEUED_SWEEPS" in r.json()["detail"]
        assert r.headers["retry-after"] == "10"
        c.delete(f"/v1/sweeps/{first['id']}")


def test_same_numbers_whatever_the_workers_or_chunk_size(tmp_path, reference):
    """1 and 2 local worker processes, chunks of 7 and 50: byte-identical run tables."""
    _, expected = reference
    for workers, chunk in ((1, 7), (2, 50)):
        with sweep_client(tmp_path / f"w{workers}.sqlite3", sweep_workers=workers, sweep_chunk_runs=chunk) as c:
            job, body = run_table(c, STRADDLE)
        assert job["backend"] == f"local process pool ({workers} workers)"
        assert body == expected, (workers, chunk)
        assert job["summary"] == reference[0]["summary"]


DIE_ONCE_CHUNK = 2


def die_once(marker: str, payload: dict):
    """A fault for the pool: the worker running chunk 2 exits its process, once (the marker records it)."""
    if payload["idx"] == DIE_ONCE_CHUNK:
        try:
            fd = os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            pass
        else:
            os.write(fd, f"chunk {payload['idx']} killed process {os.getpid()}\n".encode())
            os.close(fd)
            os._exit(75)
    return run_chunk_task(payload)


def test_a_worker_process_that_dies_is_replaced_and_its_chunk_rerun(tmp_path, reference):
    marker = tmp_path / "died"
    settings = Settings(warm_up=False, sweeps_db_path=str(tmp_path / "db.sqlite3"), sweep_chunk_runs=25)
    app = create_app(settings)
    backend = LocalProcessBackend(2, retries=3, task=functools.partial(die_once, str(marker)))
    app.state.sweeps = SweepService(settings, backend=backend)  # the fault is injected through the backend
    with TestClient(app) as c:
        job, body = run_table(c, STRADDLE)
        assert backend.pools_started == 2  # the broken pool was replaced
    assert marker.read_text().startswith("chunk 2 killed process")
    assert body == reference[1] and job["summary"] == reference[0]["summary"]


def test_a_restart_between_submit_and_fetch_loses_nothing(tmp_path, reference):
    db = tmp_path / "db.sqlite3"
    spec = {**STRADDLE, "runs": 3000}
    settings = dict(sweep_workers=0, sweep_chunk_runs=100)
    with sweep_client(db, **settings) as a:
        small = run_table(a, STRADDLE)[0]
        big = a.post("/v1/sweeps", json=spec).json()
        queued = a.post("/v1/sweeps", json=STRADDLE).json()
        deadline = time.monotonic() + 60
        while a.get(f"/v1/sweeps/{big['id']}").json()["progress"]["chunks_done"] < 3:
            assert time.monotonic() < deadline
            time.sleep(0.02)
    # the first server is gone, mid-sweep: the finished chunks are stored, the sweep still 'running'
    store = SweepStore(db)
    left = store.get(big["id"])
    store.close()
    assert left.state == "running" and 3 <= left.chunks_done < left.chunks_total == 30
    with sweep_client(db, **settings) as b:
        assert b.get(f"/v1/sweeps/{small['id']}").json()["summary"] == small["summary"]
        done = wait(b, big["id"])
        assert done["state"] == "done" and done["resumed"] == 1
        assert wait(b, queued["id"])["state"] == "done"
        resumed_table = b.get(f"/v1/sweeps/{big['id']}/runs").content
        fresh = run_table(b, spec)
    assert resumed_table == fresh[1] and done["summary"] == fresh[0]["summary"]


def test_without_resume_unfinished_sweeps_are_reported_interrupted(tmp_path):
    db = tmp_path / "db.sqlite3"
    with sweep_client(db, sweep_workers=0, sweep_chunk_runs=50) as a:
        job = a.post("/v1/sweeps", json={**STRADDLE, "runs": 5000}).json()
        wait(a, job["id"], until=("running",))
    with sweep_client(db, sweep_workers=0, sweeps_resume=False) as b:
        got = wait(b, job["id"])
        assert got["state"] == "interrupted" and "GG_SWEEPS_RESUME" in got["error"]
        assert b.delete(f"/v1/sweeps/{job['id']}").status_code == 204  # finished: removed


def _start_server(db, port):
    env = {k: v for k, v in os.environ.items() if not k.startswith("GG_")}
    env.update(GG_SWEEPS_DB_PATH=str(db), GG_SWEEP_WORKERS="0", GG_SWEEP_CHUNK_RUNS="100", GG_WARM_UP="false")
    proc = subprocess.Popen([sys.executable, "-m", "app.server", "--host", "127.0.0.1", "--port",
                             str(port)], cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    base = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 60
    while True:
        assert proc.poll() is None, "uvicorn exited"
        try:
            if httpx.get(base + "/healthz", timeout=1.0).status_code == 200:
                return proc, base
        except httpx.HTTPError:
            pass
        assert time.monotonic() < deadline, "uvicorn did not start"
        time.sleep(0.1)


def _stop(proc, sig):
    proc.send_signal(sig)
    try:
        proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(timeout=5)


@pytest.mark.server
@pytest.mark.slow
def test_a_real_server_killed_mid_sweep_resumes_at_restart(tmp_path, reference):
    """uvicorn killed (SIGKILL: no shutdown at all) mid-sweep, then started again on the same file.
    (A graceful stop is the two-app test above.)"""
    db, port = tmp_path / "db.sqlite3", free_port()
    spec = {**STRADDLE, "runs": 1500}
    proc, base = _start_server(db, port)
    try:
        with httpx.Client(base_url=base, timeout=30) as c:
            first = c.post("/v1/sweeps", json=STRADDLE).json()
            job = c.post("/v1/sweeps", json=spec).json()
            while c.get(f"/v1/sweeps/{job['id']}").json()["progress"]["chunks_done"] < 2:
                time.sleep(0.02)
    finally:
        _stop(proc, signal.SIGKILL)
    proc, base = _start_server(db, port)
    try:
        with httpx.Client(base_url=base, timeout=30) as c:
            done = wait(c, job["id"])
            assert done["state"] == "done" and done["resumed"] == 1
            assert wait(c, first["id"])["summary"] == reference[0]["summary"]
            assert c.get(f"/v1/sweeps/{first['id']}/runs").content == reference[1]
            table = c.get(f"/v1/sweeps/{job['id']}/runs").content
    finally:
        _stop(proc, signal.SIGTERM)
    with sweep_client(tmp_path / "fresh.sqlite3", sweep_workers=0) as c:
        assert run_table(c, spec)[1] == table
