"""/v1/sweeps over the magnet and the rods' parameters: the run table's columns, the same bytes whatever the
chunking, the worst runs' rerun bodies against /v1/simulate, per-run errors for impossible draws, and the
refusals."""

import csv
import io
import time

import pytest
from fastapi.testclient import TestClient

from app.main import create_app
from app.settings import Settings

ROD = {"volume_m3": 7.5e-6, "coercivity_a_m": 12.0, "remanence_t": 0.004, "saturation_t": 0.027}
"""A rod a hundred times a CSSWE rod's volume: its torque matters within an orbit."""
SWEEP = {
    "inertia_kg_m2": [0.0419, 0.0419, 0.0067],
    "orbit": {"altitude_km": 600.0},
    "initial": {"alpha_deg": [20.0, 30.0, 10.0]},
    "distributions": {
        "alpha_dot_x_rad_s": {"kind": "normal", "std": 0.005},
        "magnet_moment_a_m2": {"kind": "uniform", "low": 0.1, "high": 0.5},
        "rods": [{"volume_m3": {"kind": "normal", "std": 1e-6}},
                 {"saturation_t": {"kind": "grid", "values": [0.027, 0.003]}, "coercivity_a_m": {
                     "kind": "uniform", "low": 8.0, "high": 16.0}}],
    },
    "duration": {"orbits": 0.5},
    "samples": 51,
    "runs": 3,
    "seed": 3,
    "threshold_deg": 30.0,
    "magnetics": {"field": "aligned_dipole", "inclination_deg": 60.0, "magnet_a_m2": [0.0, 0.0, 0.3],
                  "rods": [{"axis": [1.0, 0.0, 0.0], **ROD}, {"axis": [0.0, 1.0, 0.0], **ROD}]},
    "settling": {"reference": "field", "within_s": 2000.0},
}
"""Six runs: the second rod's Bs on a grid of 0.027 T and 0.003 T (below its Br = 0.004 T: those three runs are
errors), the magnet's magnitude, the first rod's volume and the second's coercivity drawn."""
COLUMNS = ["magnet_moment_a_m2", "rod_1_volume_m3", "rod_2_coercivity_a_m", "rod_2_saturation_t"]
FINAL = ("done", "failed", "cancelled", "interrupted")


def client(tmp_path, chunk_runs):
    return TestClient(create_app(Settings(warm_up=False, sweeps_db_path=str(tmp_path / f"db{chunk_runs}.sqlite3"),
                                          sweep_workers=0, sweep_chunk_runs=chunk_runs)))


def finished(c, spec):
    r = c.post("/v1/sweeps", json=spec)
    assert r.status_code == 202, r.text
    job_id, deadline = r.json()["id"], time.monotonic() + 300
    while (job := c.get(f"/v1/sweeps/{job_id}").json())["state"] not in FINAL and time.monotonic() < deadline:
        time.sleep(0.05)
    assert job["state"] == "done", job
    return job, c.get(f"/v1/sweeps/{job_id}/runs", params={"format": "csv"}).text


@pytest.fixture(scope="module")
def answers(tmp_path_factory):
    """The sweep run in chunks of 5 runs and of 1 run, and a /v1/simulate client."""
    tmp = tmp_path_factory.mktemp("sweeps")
    with client(tmp, 5) as c5, client(tmp, 1) as c1:
        yield finished(c5, SWEEP), finished(c1, SWEEP), c5


def test_the_run_table_has_the_drawn_parameters_with_units(answers):
    (job, text), _, _ = answers
    rows = list(csv.DictReader(io.StringIO(text)))
    header = next(csv.reader(io.StringIO(text)))
    assert header[header.index("alpha_dot_z_rad_s") + 1:][:4] == COLUMNS
    assert [float(r["rod_2_saturation_t"]) for r in rows] == [0.027] * 3 + [0.003] * 3
    assert all(0.1 <= float(r["magnet_moment_a_m2"]) <= 0.5 for r in rows)
    assert len({r["rod_1_volume_m3"] for r in rows}) == 6, "the volume is drawn per run"
    # Bs = 0.003 T under Br = 0.004 T: those runs are errors that name the rod and say why
    assert [bool(r["error"]) for r in rows] == [False] * 3 + [True] * 3
    assert "rod 2: remanence_t must be below saturation_t" in rows[3]["error"]
    assert job["summary"]["runs_with_errors"] == 3


def test_the_same_bytes_whatever_the_chunking(answers):
    (job5, text5), (job1, text1), _ = answers
    assert text5 == text1
    assert job5["summary"]["worst_runs"] == job1["summary"]["worst_runs"]


def test_a_worst_run_reruns_with_its_drawn_magnet_and_rods(answers):
    (job, text), _, c = answers
    rows = list(csv.DictReader(io.StringIO(text)))
    worst = job["summary"]["worst_runs"][0]
    row = rows[worst["run"]]
    assert {k: worst["inputs"][k] for k in COLUMNS} == {k: float(row[k]) for k in COLUMNS}
    mag = worst["rerun"]["magnetics"]
    assert mag["magnet_a_m2"] == pytest.approx([0.0, 0.0, float(row["magnet_moment_a_m2"])], rel=1e-15)
    assert mag["rods"][0]["volume_m3"] == float(row["rod_1_volume_m3"])
    assert mag["rods"][1]["coercivity_a_m"] == float(row["rod_2_coercivity_a_m"])
    assert mag["rods"][1]["saturation_t"] == float(row["rod_2_saturation_t"]) == 0.027
    out = c.post("/v1/simulate", json=worst["rerun"]).json()
    expected = float(row["settling_time_s"]) if row["settling_time_s"] else None
    assert out["settling"]["settling_time_s"] == expected


@pytest.mark.parametrize(("change", "message"), [
    ({"magnetics": {**SWEEP["magnetics"], "magnet_a_m2": [0.0, 0.0, 0.0]}, "settling": None},
     "distributions vary magnet_moment_a_m2, the magnet's magnitude along its direction: expected magnetics with "
     "a magnet"),
    ({"magnetics": {**SWEEP["magnetics"], "rods": SWEEP["magnetics"]["rods"][:1]}},
     "distributions.rods lists 2 rods: expected at most the 1 of magnetics.rods"),
    ({"magnetics": {**SWEEP["magnetics"], "rods": [SWEEP["magnetics"]["rods"][0], {
        "axis": [0, 1, 0], "parameters": "material", "coercivity_a_m": 1.59, "remanence_t": 0.35,
        "saturation_t": 0.73, "length_m": 0.095, "diameter_m": 0.001}]}},
     "distributions.rods[1] varies coercivity_a_m, saturation_t of rod 2, given by material values"),
    # a distribution that draws negative values, refused as a damper coefficient's is (3 sigma)
    ({"distributions": {**SWEEP["distributions"], "rods": [{"volume_m3": {"kind": "normal", "std": 5e-6}}]}},
     "rod_1_volume_m3 must be >= 0 (a negative one is no rod, or no magnet: the run is refused), but the "
     "distribution is normal with mean 7.5e-06 and std 5e-06 m^3, so 0.0668 of its draws are negative"),
    ({"distributions": {**SWEEP["distributions"], "magnet_moment_a_m2": {"kind": "uniform", "low": -1, "high": 1}}},
     "magnet_moment_a_m2 must be >= 0 (a negative one is no rod, or no magnet: the run is refused), but the "
     "distribution is uniform from -1 to 1 A m^2, so 0.5 of its draws are negative; use low >= 0"),
])
def test_refusals_say_why(answers, change, message):
    _, _, c = answers
    spec = {k: v for k, v in {**SWEEP, **change}.items() if v is not None}
    r = c.post("/v1/sweeps", json=spec)
    assert r.status_code == 422, r.text
    assert any(message in e["message"] for e in r.json()["errors"]), r.json()


def test_a_negative_draw_names_its_field(answers):
    _, _, c = answers
    spec = {**SWEEP, "distributions": {**SWEEP["distributions"], "rods": [
        {}, {"coercivity_a_m": {"kind": "grid", "values": [12, -1]}}]}}
    r = c.post("/v1/sweeps", json=spec)
    assert r.status_code == 422, r.text
    assert [e["field"] for e in r.json()["errors"]] == ["distributions.rods.1.coercivity_a_m"], r.json()
