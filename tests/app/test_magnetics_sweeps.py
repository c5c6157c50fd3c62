"""magnetics and settling on /v1/sweeps: the probability of settling within a time over tip-off rates, each run's
settling time against the same run on /v1/simulate, and the refusals."""

import csv
import io
import time

import pytest
from fastapi.testclient import TestClient

from app.main import create_app
from app.settings import Settings

ROD = {"volume_m3": 7.5e-6, "coercivity_a_m": 12.0, "remanence_t": 0.004, "saturation_t": 0.027}
"""A rod a hundred times a CSSWE rod's volume: the capture then takes orbits, not days."""
SWEEP = {
    "inertia_kg_m2": [0.0419, 0.0419, 0.0067],
    "orbit": {"altitude_km": 600.0},
    "initial": {"alpha_deg": [20.0, 30.0, 10.0]},
    "distributions": {f"alpha_dot_{a}_rad_s": {"kind": "normal", "std": 0.005} for a in "xyz"},
    "duration": {"orbits": 4},
    "samples": 401,
    "runs": 12,
    "seed": 3,
    "threshold_deg": 30.0,
    "magnetics": {"field": "aligned_dipole", "inclination_deg": 60.0, "magnet_a_m2": [0.0, 0.0, 0.3],
                  "rods": [{"axis": [1.0, 0.0, 0.0], **ROD}, {"axis": [0.0, 1.0, 0.0], **ROD}]},
    "settling": {"reference": "field", "within_s": 2.0 * 5801.2},
}
"""A 3U CubeSat with a magnet and two strong rods, tip-off rates of 0.3 deg/s (1 sigma) about each axis: within
30 deg of the field, some runs settle within two orbits, some later and most not within the four."""
FINAL = ("done", "failed", "cancelled", "interrupted")


@pytest.fixture(scope="module")
def sweeps(tmp_path_factory):
    db = tmp_path_factory.mktemp("sweeps") / "db.sqlite3"
    with TestClient(create_app(Settings(warm_up=False, sweeps_db_path=str(db), sweep_workers=0,
                                        sweep_chunk_runs=5))) as c:
        yield c


def finished(c, spec):
    r = c.post("/v1/sweeps", json=spec)
    assert r.status_code == 202, r.text
    job_id, deadline = r.json()["id"], time.monotonic() + 300
    while (job := c.get(f"/v1/sweeps/{job_id}").json())["state"] not in FINAL and time.monotonic() < deadline:
        time.sleep(0.05)
    assert job["state"] == "done", job
    rows = list(csv.DictReader(io.StringIO(c.get(f"/v1/sweeps/{job_id}/runs", params={"format": "csv"}).text)))
    return job, rows


def test_the_summary_gives_the_probability_of_settling_within_the_time(sweeps):
    job, rows = finished(sweeps, SWEEP)
    outcomes = job["summary"]["outcomes"]
    times = [float(r["settling_time_s"]) if r["settling_time_s"] else None for r in rows]
    within = sum(t is not None and t <= SWEEP["settling"]["within_s"] for t in times)
    settled = sum(t is not None for t in times)
    assert outcomes["settled_within"]["successes"] == within and outcomes["settled_within"]["trials"] == len(rows)
    assert outcomes["settled"]["successes"] == settled == sum(r["settled"] == "true" for r in rows)
    assert outcomes["settled_within"]["lower"] <= outcomes["settled_within"]["estimate"] <= \
        outcomes["settled_within"]["upper"]
    assert 0 < within < len(rows), "the case should have runs on both sides of within_s"


def test_a_runs_settling_time_is_that_of_the_same_run_on_simulate(sweeps):
    """The worst run's rerun body gives /v1/simulate the same run: the same settling time, to the sample."""
    job, rows = finished(sweeps, SWEEP)
    worst = job["summary"]["worst_runs"][0]
    body = worst["rerun"]
    assert {k: body["magnetics"][k] for k in SWEEP["magnetics"] if k != "rods"} == {
        k: v for k, v in SWEEP["magnetics"].items() if k != "rods"}
    assert [{k: r[k] for k in ROD} for r in body["magnetics"]["rods"]] == [ROD, ROD]
    assert body["settling"] == {"reference": "field", "angle_deg": 30.0}
    out = sweeps.post("/v1/simulate", json=body).json()
    row = rows[worst["run"]]
    expected = float(row["settling_time_s"]) if row["settling_time_s"] else None
    assert out["settling"]["settling_time_s"] == expected


def test_settling_from_lvlh_under_magnetics(sweeps):
    spec = {**SWEEP, "runs": 4, "threshold_deg": 90.0, "settling": {"reference": "lvlh", "within_s": 3600.0}}
    job, rows = finished(sweeps, spec)
    assert set(job["summary"]["outcomes"]) >= {"settled", "settled_within", "bounded"}
    assert "settled" in rows[0] and "settling_time_s" in rows[0]


def test_a_sweep_without_magnetics_has_no_settling_outcomes(sweeps):
    plain = {k: v for k, v in SWEEP.items() if k not in ("magnetics", "settling")}
    job, rows = finished(sweeps, {**plain, "runs": 2, "duration": {"orbits": 0.5}})
    assert "settled_within" not in job["summary"]["outcomes"] and "settled" not in rows[0]


@pytest.mark.parametrize(("change", "field", "message"), [
    ({"magnetics": {**SWEEP["magnetics"], "magnet_a_m2": [0.0, 0.0, 0.0]}}, None,
     "settling with reference field measures the magnet's angle to the field: expected magnetics with a magnet "
     "(magnet_a_m2 not zero), found none"),
    ({"settling": {"reference": "field"}}, "settling.within_s", "required"),
    ({"settling": {"reference": "field", "within_s": 0.0}}, "settling.within_s", "must be > 0"),
])
def test_refusals_name_the_field_and_say_why(sweeps, change, field, message):
    r = sweeps.post("/v1/sweeps", json={**SWEEP, **change})
    assert r.status_code == 422, r.text
    errors = r.json()["errors"]
    assert any((field is None or e["field"] == field) and message in e["message"] for e in errors), errors
