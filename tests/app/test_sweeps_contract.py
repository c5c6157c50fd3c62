"""What a sweep answers is what the served spec says (rigid, wheel and damper sweeps, all-error and
stopped runs), a run stopped by the integrator's guard is recorded with its reason while its sweep
goes on, and plans whose every run would be refused are refused at submission."""

import csv
import io

import pytest
from jsonschema import Draft202012Validator
from referencing import Registry, Resource
from referencing.jsonschema import DRAFT202012

from .test_sweeps_api import sweep_client, wait

BASE = {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0}, "duration": {"orbits": 1},
        "samples": 11, "runs": 3, "distributions": {"alpha_x_deg": {"kind": "grid", "values": [0.0, 5.0]}}}
SPHERE = {"kind": "spherical", "inertia_kg_m2": 5.0, "coefficient_n_m_s": 1.0}
CASES = {
    "rigid": BASE,
    "wheel": {**BASE, "wheel_momentum_n_m_s": [0.0, 0.1, 0.0]},
    "damper": {**BASE, "damper": SPHERE},
    "rate damper varied": {**BASE, "damper": {"kind": "rate", "coefficients_n_m_s": [1.0, 2.0, 1.0]},
                           "distributions": {"damper_coefficient_n_m_s": {"kind": "uniform", "low": 0.5, "high": 2}}},
    "every run an error": {**BASE, "inertia_kg_m2": [150.0, 100.0, 250.0],
                           "distributions": {"inertia_x_kg_m2": {"kind": "fixed", "value": 10.0}}},
    "stopped runs": {**BASE, "distributions": {"alpha_dot_x_rad_s": {"kind": "grid", "values": [0.0, 0.01]}}},
}
"""Each kind of summary: the damped keys, null percentiles (no finite value), runs stopped early."""
STEP_LIMIT = 100
"""GG_MAX_INTEGRATOR_STEPS of these tests: runs stop at twice this, 200 attempts. One orbit at the
default rtol takes about 47 (the run at rest finishes); at 0.01 rad/s, about 10 n, ten times more."""


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    with sweep_client(tmp_path_factory.mktemp("contract") / "db.sqlite3", sweep_workers=0,
                      max_integrator_steps=STEP_LIMIT) as c:
        spec = c.get("/openapi.json").json()
        jobs = {}
        for name, body in CASES.items():
            r = c.post("/v1/sweeps", json=body)
            assert r.status_code == 202, (name, r.text)
            jobs[name] = r.json()
        done = {name: wait(c, job["id"]) for name, job in jobs.items()}
        yield c, spec, jobs, done


def validator(spec, path, method, status):
    """The served spec's schema of one answer, its $refs resolved within the spec."""
    registry = Registry().with_resource("urn:served", Resource.from_contents(spec, default_specification=DRAFT202012))
    schema = spec["paths"][path][method]["responses"][status]["content"]["application/json"]["schema"]
    return Draft202012Validator({"$ref": "urn:served#" + schema["$ref"].removeprefix("#")}, registry=registry)


def problems(v, body) -> list[str]:
    return sorted({f"{'/'.join(map(str, e.absolute_path))}: {e.message[:160]}" for e in v.iter_errors(body)})


def test_every_kind_of_sweep_answers_what_the_served_schema_says(served):
    c, spec, jobs, done = served
    accepted = validator(spec, "/v1/sweeps", "post", "202")
    one = validator(spec, "/v1/sweeps/{job_id}", "get", "200")
    summary = Draft202012Validator({"$ref": "urn:served#/components/schemas/SweepSummary"},
                                   registry=Registry().with_resource(
                                       "urn:served", Resource.from_contents(spec, default_specification=DRAFT202012)))
    for name, job in done.items():
        assert job["state"] == "done", (name, job["error"])
        assert problems(accepted, jobs[name]) == [], name
        assert problems(summary, job["summary"]) == [], name  # the details an anyOf with null would hide
        assert problems(one, job) == [], name
    damped = done["damper"]["summary"]
    assert "settled" in damped["outcomes"] and "settling_time_s" in damped["percentiles"]
    assert "jacobi_monotone" in damped["worst_runs"][0]["metrics"]
    assert "settled" not in done["rigid"]["summary"]["outcomes"]  # a rigid sweep's summary is as it was
    assert all(v is None for v in done["every run an error"]["summary"]["percentiles"]["max_rotation_rad"].values())
    listing = validator(spec, "/v1/sweeps", "get", "200")
    assert problems(listing, c.get("/v1/sweeps").json()) == []


def test_delete_answers_only_what_its_operation_documents(served, tmp_path):
    c, spec, _, done = served
    documented = set(spec["paths"]["/v1/sweeps/{job_id}"]["delete"]["responses"])
    with sweep_client(tmp_path / "db.sqlite3", sweep_workers=0) as own:
        job = own.post("/v1/sweeps", json={**BASE, "runs": 20000}).json()
        wait(own, job["id"], until=("running",))
        cancelled = own.delete(f"/v1/sweeps/{job['id']}")
        assert cancelled.status_code == 200
        assert problems(validator(spec, "/v1/sweeps/{job_id}", "delete", "200"), cancelled.json()) == []
        assert wait(own, job["id"])["state"] == "cancelled"
        # the sweep finished while its cancel was served: returned as it is, not a 409
        service = own.app.state.sweeps
        assert service.cancel(job["id"]).state == "cancelled"
        path = f"/v1/sweeps/{job['id']}"
        statuses = {own.delete(path).status_code, own.delete(path).status_code}
    assert statuses == {204, 404} and {"200", "204", "404"} <= documented
    assert "409" not in documented


def test_a_run_stopped_by_the_step_guard_is_recorded_with_its_reason_and_its_sweep_goes_on(served):
    c, _, _, done = served
    job = done["stopped runs"]
    assert job["state"] == "done"
    rows = list(csv.DictReader(io.StringIO(c.get(f"/v1/sweeps/{job['id']}/runs").text)))
    fast = [r for r in rows if float(r["alpha_dot_x_rad_s"]) == 0.01]
    rest = [r for r in rows if float(r["alpha_dot_x_rad_s"]) == 0.0]
    assert len(fast) == len(rest) == 3
    for r in fast:
        assert r["integrator_success"] == "false" and r["bounded"] == "false"
        assert r["error"].startswith(f"stopped: max_steps = {2 * STEP_LIMIT} step attempts reached at t = ")
        assert r["max_rotation_rad"] != ""  # its metrics over the samples reached are kept
    assert all(r["integrator_success"] == "true" and r["error"] == "" for r in rest)
    s = job["summary"]
    assert (s["runs_with_metrics"], s["runs_with_errors"], s["integrator_failures"]) == (6, 0, 3)
    assert s["first_errors"] == []  # runs without metrics only
    assert s["outcomes"]["integrator_failure"]["successes"] == 3


IGRF = {"kind": "magnetic_dipole", "name": "payload", "dipole_a_m2": [0.02, 0.0, 0.0], "inclination_deg": 97.4,
        "field": "igrf", "epoch": "2024-03-20T06:00"}


def test_a_sweep_with_the_igrf_field_is_refused_at_submission_as_simulate_refuses_it(tmp_path):
    constant = {"kind": "constant_body", "name": "leak", "torque_n_m": [1e-7, 0.0, 0.0]}
    with sweep_client(tmp_path / "db.sqlite3", sweep_workers=0) as c:
        r = c.post("/v1/sweeps", json={**BASE, "disturbances": [constant, IGRF]})
        assert r.status_code == 422, r.text
        assert r.json()["errors"][0]["field"] == "disturbances.1"
        assert r.json()["detail"].startswith("disturbances[1]: the compiled simulator takes constant, harmonic, "
                                             "aerodynamic and dipole-field magnetic torques; found IgrfMagneticTorque")
        assert c.get("/v1/sweeps").json()["sweeps"] == []  # no job was made
        assert c.post("/v1/sweeps", json={**BASE, "disturbances": [constant]}).status_code == 202


@pytest.mark.parametrize("dist, words", [
    ({"kind": "uniform", "low": -1.0, "high": 1.0}, "is uniform from -1 to 1 N m s, so 0.5 of its draws are negative"),
    ({"kind": "normal", "mean": 1.0, "std": 1.0}, "is normal with mean 1 and std 1 N m s, so 0.159 of its draws"),
    ({"kind": "normal", "std": 2.0}, "is normal with mean 1 and std 2 N m s, so 0.309 of its draws are negative"),
    ({"kind": "fixed", "value": -0.5}, "is fixed at -0.5 N m s"),
    ({"kind": "grid", "values": [1.0, -2.0]}, "has the grid value -2 N m s"),
])
def test_a_damper_coefficient_distribution_that_draws_negative_values_is_refused(tmp_path, dist, words):
    body = {**BASE, "damper": SPHERE, "distributions": {"damper_coefficient_n_m_s": dist}}
    with sweep_client(tmp_path / "db.sqlite3", sweep_workers=0) as c:
        r = c.post("/v1/sweeps", json=body)
        assert r.status_code == 422, r.text
        assert r.json()["errors"][0]["field"] == "distributions.damper_coefficient_n_m_s"
        assert r.json()["detail"].startswith("distributions.damper_coefficient_n_m_s: the damper's coefficient must "
                                             "be >= 0 N m s")
        assert words in r.json()["detail"]
        assert c.get("/v1/sweeps").json()["sweeps"] == []
        fine = {**dist, "mean": 10.0} if dist["kind"] == "normal" else {"kind": "uniform", "low": 0.0, "high": 1.0}
        ok = c.post("/v1/sweeps", json={**body, "distributions": {"damper_coefficient_n_m_s": fine}})
        assert ok.status_code == 202, ok.text
