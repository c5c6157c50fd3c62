"""POST /v1/design/optimize: NSGA-II as a job on the sweep backends, checked against answers found otherwise.

* a problem with a known answer (the least boom + tip mass that holds the pitch offset under a bound
  against a constant pitch torque), found here by a direct search on the static pitch stiffness;
* every front point re-evaluated through /v1/stability, /v1/pointing-budget and /v1/robustness gives its
  objectives and certificate, and no front point dominates another;
* the front's hypervolume beats a random search with as many evaluations;
* the same request and seed give the same front and evaluations, byte for byte (Dask: test_optimize_dask.py);
* DELETE cancels; 422 for what no evaluation could answer; ids of one kind are 404 for the other.
"""

import io
import math
import time

import numpy as np
import pyarrow.ipc as ipc
import pytest
from scipy.optimize import brentq, minimize_scalar

from core.body.mass_models import boom_model, mass_properties
from core.design import COL, dominates, evaluate, hypervolume, non_dominated
from core.orbit import circular_orbit

from .test_sweeps_api import STRADDLE, sweep_client

FINAL = ("done", "failed", "cancelled", "interrupted")
TORQUE_N_M = 1e-6
BOUND_RAD = 0.005
RHO_KG_M = 0.5
BOOM = {
    "bus": {"mass_kg": 100.0, "size_m": [0.5, 1.5, 1.0]},
    "boom": {"axis": "x", "mass_per_length_kg_m": RHO_KG_M},
    "orbit": {"altitude_km": 500.0},
    "disturbances": [{"kind": "constant_body", "name": "leak", "torque_n_m": [0.0, 0.0, TORQUE_N_M]}],
    "variables": {"boom_length_m": {"low": 0.0, "high": 10.0}, "tip_mass_kg": {"low": 0.0, "high": 5.0}},
    "objectives": ["added_mass_kg"],
    "constraints": {"pointing_rad": {"max": BOUND_RAD}},
    "algorithm": {"population": 24, "generations": 30, "seed": 7},
}
FRONT = {**BOOM, "objectives": ["added_mass_kg", "pointing_rad"], "constraints": {"pointing_rad": {"max": 0.02}},
         "algorithm": {"population": 20, "generations": 15, "seed": 3}}
DAMPED = {
    **BOOM,
    "disturbances": [{"kind": "constant_body", "name": "leak", "torque_n_m": [2e-7, 0.0, TORQUE_N_M]},
                     {"kind": "harmonic_lvlh", "harmonic": 1, "cos_n_m": [1e-7, 0.0, 0.0],
                      "sin_n_m": [0.0, 0.0, 2e-7]}],
    "damper": {"kind": "rate", "relative_coefficients": [1.0, 0.5, 1.0], "mass_per_coefficient_kg_per_n_m_s": 20.0},
    "variables": {"boom_length_m": {"low": 2.0, "high": 10.0}, "tip_mass_kg": {"low": 0.0, "high": 5.0},
                  "damper_coefficient_n_m_s": {"low": 0.0, "high": 0.2}},
    "objectives": ["added_mass_kg", "pointing_rad", "settling_time_s"],
    "constraints": {"pointing_rad": {"max": 0.05}, "stability_margin": {"min": 0.0}},
    "algorithm": {"population": 12, "generations": 6, "seed": 11},
}


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    with sweep_client(tmp_path_factory.mktemp("optimize") / "db.sqlite3", sweep_workers=0) as c:
        yield c


def wait(c, job_id, timeout=120.0, headers=None):
    deadline = time.monotonic() + timeout
    while True:
        job = c.get(f"/v1/design/optimize/{job_id}", headers=headers).json()
        if job["state"] in FINAL or time.monotonic() > deadline:
            return job
        time.sleep(0.05)


def run(c, spec):
    r = c.post("/v1/design/optimize", json=spec)
    assert r.status_code == 202, r.text
    assert r.headers["location"] == f"/v1/design/optimize/{r.json()['id']}"
    job = wait(c, r.json()["id"])
    assert job["state"] == "done", job
    return job


@pytest.fixture(scope="module")
def best_job(client):
    return run(client, BOOM)


@pytest.fixture(scope="module")
def front_job(client):
    return run(client, FRONT)


@pytest.fixture(scope="module")
def damped_job(client):
    return run(client, DAMPED)


def direct_search():
    """The least rho L + m_tip with az = T / (3 n^2 (Iy - Ix)) <= bound: for each tip mass the shortest boom (the
    pitch stiffness grows with the length), then the best tip mass, on a grid refined by a bounded search."""
    n = circular_orbit(altitude_m=500e3).mean_motion_rad_s

    def offset(length, tip):
        j = mass_properties(boom_model(100.0, (0.5, 1.5, 1.0), length, RHO_KG_M, tip, "x")).inertia_tensor_kg_m2
        stiffness = 3 * n * n * (j[1, 1] - j[0, 0])
        return TORQUE_N_M / stiffness if stiffness > 0 else math.inf

    def mass(tip):
        if offset(10.0, tip) > BOUND_RAD:
            return math.inf
        lo = 1.0 if offset(1.0, tip) > BOUND_RAD else 0.0
        length = brentq(lambda x: offset(x, tip) - BOUND_RAD, lo, 10.0, xtol=1e-12) if lo else 0.0
        return RHO_KG_M * length + tip

    grid = np.linspace(0.0, 5.0, 101)
    masses = [mass(t) for t in grid]
    i = int(np.argmin(masses))
    res = minimize_scalar(mass, bounds=(grid[max(i - 1, 0)], grid[min(i + 1, 100)]), method="bounded",
                          options={"xatol": 1e-9})
    return min(res.fun, masses[i])


KNOWN_RTOL = 0.01
"""NSGA-II with 24 x 30 evaluations comes within 1 % of the direct search's least mass; the optimum is flat in
the tip mass (the boom's mass and its tip's trade almost evenly near it), so the mass is what is compared."""


@pytest.mark.slow
def test_the_least_mass_holding_the_pitch_offset_is_the_direct_searchs(best_job):
    best = best_job["result"]["best"]
    expected = direct_search()
    assert 1.0 < expected < 6.0  # an interior optimum: neither the bus alone nor the longest boom
    assert best["objectives"]["added_mass_kg"] == pytest.approx(expected, rel=KNOWN_RTOL)
    assert best["objectives"]["added_mass_kg"] >= expected * (1 - 1e-9)  # nothing feasible is lighter
    assert best["constraints"]["pointing_rad"] <= BOUND_RAD
    assert best_job["result"]["front"][0] == best
    assert best_job["result"]["evaluations"] == 24 * 30
    assert best_job["result"]["algorithm"].startswith("NSGA-II (pymoo ")


def test_no_front_point_dominates_another(front_job, damped_job):
    for job in (front_job, damped_job):
        result = job["result"]
        f = np.array([[(-1 if result["senses"][q] == "max" else 1) * p["objectives"][q] for q in result["objectives"]]
                      for p in result["front"]])
        assert len(f) >= 3
        assert not any(dominates(a, b) for a in f for b in f)


def _post(c, path, body):
    r = c.post(path, json=body)
    assert r.status_code == 200, r.text
    return r.json()


REEVALUATION_RTOL = 1e-12
"""The endpoints compute the same numbers from the same mass model by the same functions; the mass model goes
through JSON (floats round-trip exactly), so only rounding in a different order of sums may differ."""


@pytest.mark.slow
@pytest.mark.parametrize("which", ["front_job", "damped_job"])
def test_every_front_point_reevaluated_by_the_analysis_endpoints_gives_its_objectives(client, which, request):
    job = request.getfixturevalue(which)
    spec = job["spec"]
    for p in job["result"]["front"]:
        cert = p["certificate"]
        design = {"mass_model": cert["mass_model"], "orbit": spec["orbit"]}
        extra = {}
        if cert["damper"] is not None:
            extra["damper"] = cert["damper"]
        if any(cert["wheel_momentum_n_m_s"]):
            extra["wheel_momentum_n_m_s"] = cert["wheel_momentum_n_m_s"]
        s = _post(client, "/v1/stability", {**design, **extra})
        assert s["verdict"] == cert["verdict"] == "stable"
        assert s["inertia"]["principal_moments_kg_m2"] == pytest.approx(cert["principal_moments_kg_m2"],
                                                                         rel=REEVALUATION_RTOL)
        assert s["region"]["id"] == cert["region"]["id"] and s["region"]["name"] == cert["region"]["name"]
        if "settling_time_s" in p["objectives"]:
            assert s["settling_time_s"] == pytest.approx(p["objectives"]["settling_time_s"], rel=1e-9)
        assert s["settling_time_s"] == (None if cert["settling_time_s"] is None else pytest.approx(
            cert["settling_time_s"], rel=1e-9))
        b = _post(client, "/v1/pointing-budget", {**design, **extra, "disturbances": spec["disturbances"]})
        assert max(b["total"]["peak_rad"]) == pytest.approx(p["objectives"]["pointing_rad"], rel=REEVALUATION_RTOL)
        r = _post(client, "/v1/robustness", {"inertia_kg_m2": cert["principal_moments_kg_m2"], "orbit": spec["orbit"]})
        assert r["k_plane_margins"]["signed_margin"] == pytest.approx(cert["stability_margin"], abs=1e-12)
        parts = cert["mass_model"]["parts"]
        added = sum(q["mass_kg"] for q in parts if q["name"] in ("boom", "tip"))
        damper = spec.get("damper", {}).get("mass_per_coefficient_kg_per_n_m_s", 0.0) * p["variables"].get(
            "damper_coefficient_n_m_s", 0.0)
        assert p["objectives"]["added_mass_kg"] == pytest.approx(added + damper, rel=1e-12)


RANDOM_SEED = 2026


def test_the_fronts_hypervolume_beats_a_random_search_with_as_many_evaluations(client, front_job):
    from app.design_problem import design_problem
    from app.schemas.optimize import OptimizeRequest

    problem = design_problem(OptimizeRequest.model_validate(FRONT))
    n = front_job["result"]["evaluations"]
    xs = np.random.default_rng(RANDOM_SEED).uniform(problem.low, problem.high, (n, len(problem.variables)))
    rows = np.array([evaluate(problem, x).row for x in xs])
    ok = rows[:, COL["feasible"]] == 1.0
    random_f = np.array([problem.minimised(r) for r in rows[ok]])
    random_f = random_f[non_dominated(random_f)]
    nsga_f = np.array([[p["objectives"][q] for q in FRONT["objectives"]] for p in front_job["result"]["front"]])
    reference = [10.0, 0.02]  # the heaviest added mass (5 kg boom + 5 kg tip) and the pointing bound
    hv_nsga, hv_random = hypervolume(nsga_f, reference), hypervolume(random_f, reference)
    assert hv_nsga > hv_random > 0


@pytest.mark.slow
def test_the_same_request_and_seed_give_the_same_front_and_evaluations(client, front_job):
    again = run(client, FRONT)
    assert again["result"] == front_job["result"]
    a = client.get(f"/v1/design/optimize/{front_job['id']}/evaluations").content
    b = client.get(f"/v1/design/optimize/{again['id']}/evaluations").content
    assert a == b and a.count(b"\n") == front_job["result"]["evaluations"] + 1
    other = run(client, {**FRONT, "algorithm": {**FRONT["algorithm"], "seed": 4}})
    assert other["result"]["front"] != front_job["result"]["front"]


def test_the_evaluations_as_csv_and_arrow(client, front_job):
    base = f"/v1/design/optimize/{front_job['id']}/evaluations"
    r = client.get(base, params={"format": "csv"})
    assert r.headers["content-type"].startswith("text/csv") and r.headers["x-sweep-state"] == "done"
    header, first = r.text.splitlines()[:2]
    assert header.split(",")[:5] == ["evaluation", "generation", "boom_length_m", "tip_mass_kg", "added_mass_kg"]
    assert first.startswith("0,0,")
    a = client.get(base, headers={"Accept": "application/vnd.apache.arrow.stream"})
    table = ipc.open_stream(io.BytesIO(a.content)).read_all()
    assert table.num_rows == front_job["result"]["evaluations"]
    assert table.column("verdict").type.value_type == "string"
    front = front_job["result"]["front"][0]
    row = table.slice(front["evaluation"], 1).to_pylist()[0]
    assert row["feasible"] is True and row["added_mass_kg"] == front["objectives"]["added_mass_kg"]
    assert row["generation"] == front["generation"]


def test_the_front_is_drawn(client, front_job):
    r = client.post("/v1/plots/pareto-front", json={"front": front_job["result"]["front"]})
    assert r.status_code == 200 and r.headers["content-type"].startswith("image/svg+xml")
    assert b"added mass (kg)" in r.content or b"added" in r.content
    png = client.post("/v1/plots/pareto-front", json={"front": front_job["result"]["front"], "format": "png"})
    assert png.content[:8] == b"\x89PNG\r\n\x1a\n"
    bad = client.post("/v1/plots/pareto-front", json={"front": front_job["result"]["front"], "y": "settling_time_s"})
    assert bad.status_code == 422 and "expected an objective every front point has" in bad.text


def test_delete_cancels_a_running_optimisation_then_removes_it(client):
    spec = {**FRONT, "algorithm": {"population": 40, "generations": 2000, "seed": 1}}
    job_id = client.post("/v1/design/optimize", json=spec).json()["id"]
    deadline = time.monotonic() + 60
    while client.get(f"/v1/design/optimize/{job_id}").json()["progress"]["evaluations_done"] < 80:
        assert time.monotonic() < deadline
        time.sleep(0.05)
    r = client.delete(f"/v1/design/optimize/{job_id}")
    assert r.status_code == 200 and r.json()["state"] in ("running", "cancelled")
    job = wait(client, job_id, timeout=30)
    assert job["state"] == "cancelled" and job["result"] is None
    assert job["progress"]["evaluations_done"] < 40 * 2000
    rows = client.get(f"/v1/design/optimize/{job_id}/evaluations").text.count("\n") - 1
    assert rows == job["progress"]["evaluations_done"]  # the finished evaluations stay readable
    assert client.delete(f"/v1/design/optimize/{job_id}").status_code == 204
    assert client.get(f"/v1/design/optimize/{job_id}").status_code == 404


def test_sweeps_and_optimisations_do_not_see_each_other(client, front_job):
    assert client.get(f"/v1/sweeps/{front_job['id']}").status_code == 404
    assert front_job["id"] not in [s["id"] for s in client.get("/v1/sweeps").json()["sweeps"]]
    sweep = client.post("/v1/sweeps", json={**STRADDLE, "runs": 4}).json()["id"]
    r = client.get(f"/v1/design/optimize/{sweep}")
    assert r.status_code == 404 and "no optimisation with id" in r.text


@pytest.mark.parametrize(("change", "field", "message"), [
    ({"pointing": {"index": "rpe"}}, "pointing.index", "rpe needs a probability"),
    ({"pointing": {"window_s": 60.0}}, "pointing.window_s", "expected a probability with it"),
    ({"pointing": {"index": "mpe", "probability": 0.9}}, "pointing", "mpe needs window_s"),
    ({"objectives": ["settling_time_s"]}, None, "settling_time_s needs a damper"),
    ({"variables": {"tip_mass_kg": {"low": 2.0, "high": 1.0}}}, "variables.tip_mass_kg", "expected finite low <= high"),
    ({"variables": {}}, "variables", "expected at least one of"),
    ({"algorithm": {"population": 1000, "generations": 10_000}}, "algorithm", "at most 1000000 evaluations"),
    ({"mass_model": {"parts": [{"kind": "point", "mass_kg": 1.0, "position_m": [0.0, 0.0, 0.0]}]}}, None,
     "give exactly one of bus and mass_model"),
    ({"variables": {"rod_volume_m3": {"low": 0.0, "high": 1e-5}}}, "variables.rod_volume_m3",
     "variables.rod_volume_m3 needs hysteresis rods: give magnetics with at least one rod, found no magnetics"),
    ({"variables": {"rod_volume_m3": {"low": 0.0, "high": 1e-5}}, "magnetics": {"inclination_deg": 90.0}},
     "variables.rod_volume_m3", "needs hysteresis rods: give magnetics with at least one rod, found none"),
    ({"variables": {"rod_volume_m3": {"low": 0.0, "high": 0.01}}, "magnetics": {"inclination_deg": 90.0}}, None,
     "variables.rod_volume_m3.high must be at most 0.001 m^3 (a rod's largest volume, as magnetics.rods takes it), "
     "found 0.01"),
    ({"settling": {"angle_deg": 5.0}}, None, "settling goes with magnetics (the nonlinear run that sees the rods)"),
    ({"magnetics": {"rods": []}}, "magnetics.inclination_deg", "magnetics.inclination_deg: is required"),
    ({"magnetics": {"inclination_deg": 90.0, "rods": [{"axis": [1.0, 0.0, 0.0], "coercivity_a_m": 12.0,
                                                       "remanence_t": 0.004, "saturation_t": 0.027}]}},
     "magnetics.rods[0]", "a rod with apparent values needs volume_m3 (m^3); found none"),
    ({"magnetics": {"inclination_deg": 90.0, "rod_density_kg_m3": -1.0}}, "magnetics.rod_density_kg_m3",
     "magnetics.rod_density_kg_m3: must be >= 0, found -1"),
    ({"magnetics": {"inclination_deg": 90.0}, "settling": {"horizon_orbits": 1.0}}, "settling.horizon_orbits",
     "settling.horizon_orbits: must be > 1, found 1"),
    ({"magnetics": {"inclination_deg": 90.0}, "objectives": ["settling_time_s"],
      "settling": {"horizon_orbits": 2000.0}}, "settling.horizon_orbits",
     "settling.horizon_orbits is 2000 orbits; the limit is 1000 orbits (GG_MAX_ORBITS)"),
    ({"magnetics": {"inclination_deg": 90.0}, "objectives": ["settling_time_s"],
      "settling": {"horizon_orbits": 1000.0, "samples_per_orbit": 1000}}, "settling.samples_per_orbit",
     "the settling run has 1000001 samples (horizon_orbits x samples_per_orbit + 1); the limit is 100001 "
     "(GG_MAX_SAMPLES)"),
    ({"magnetics": {"inclination_deg": 90.0, "magnet_a_m2": [0.0, 0.0, 1000.0]}, "objectives": ["settling_time_s"],
      "settling": {"horizon_orbits": 1000.0}}, "settling", "each evaluation's settling run needs up to about"),
    ({"magnetics": {"inclination_deg": 90.0, "rods": [{"axis": [1.0, 0.0, 0.0], "volume_m3": 1e-5,
                                                       "coercivity_a_m": 12.0, "remanence_t": 0.004,
                                                       "saturation_t": 0.027}]},
      "objectives": ["settling_time_s"], "settling": {"horizon_orbits": 1000.0},
      "algorithm": {"population": 1000, "generations": 1000}}, "algorithm",
     "the limit is 500000000 (GG_MAX_OPTIMIZE_WORK): ask for at most about"),
])
def test_a_problem_no_evaluation_could_answer_is_a_422(client, change, field, message):
    r = client.post("/v1/design/optimize", json={**BOOM, **change})
    assert r.status_code == 422, r.text
    assert message in r.text
    if field is not None:
        assert field in r.text


@pytest.mark.slow
def test_a_mass_model_with_a_boom_root(client):
    box = {"kind": "box", "mass_kg": 100.0, "size_m": [0.5, 1.5, 1.0]}
    spec = {**FRONT, "bus": None, "mass_model": {"parts": [box]}, "boom": {**FRONT["boom"], "root_m": 0.25}}
    job, bus = run(client, spec)["result"], run(client, FRONT)["result"]
    for a, b in zip(job["front"], bus["front"], strict=True):  # the same geometry as the bus's face
        assert (a["variables"], a["objectives"]) == (b["variables"], b["objectives"])
        assert [p for p in a["certificate"]["mass_model"]["parts"] if p["kind"] != "box"] == [
            p for p in b["certificate"]["mass_model"]["parts"] if p["kind"] != "box"]
    assert len(job["front"]) == len(bus["front"]) > 0


def test_an_optimisation_belongs_to_its_key(tmp_path):
    alice, bob = {"X-API-Key": "secret-alice-1"}, {"X-API-Key": "secret-bob-2"}
    with sweep_client(tmp_path / "db.sqlite3", api_keys="alice:secret-alice-1,bob:secret-bob-2",
                      sweep_workers=0) as c:
        r = c.post("/v1/design/optimize", json={**FRONT, "algorithm": {"population": 8, "generations": 2}},
                   headers=alice)
        assert r.status_code == 202
        job_id = r.json()["id"]
        assert wait(c, job_id, headers=alice)["state"] == "done"
        for method, path in (("GET", f"/v1/design/optimize/{job_id}"),
                             ("GET", f"/v1/design/optimize/{job_id}/evaluations"),
                             ("DELETE", f"/v1/design/optimize/{job_id}")):
            assert c.request(method, path, headers=bob).status_code == 404
        assert c.get(f"/v1/design/optimize/{job_id}", headers=alice).status_code == 200


@pytest.mark.slow
def test_a_job_a_stopped_server_left_resumes_to_the_same_front(tmp_path, front_job):
    db = tmp_path / "db.sqlite3"
    with sweep_client(db, sweep_workers=0) as c:
        job_id = c.post("/v1/design/optimize", json=FRONT).json()["id"]
        deadline = time.monotonic() + 120
        while c.get(f"/v1/design/optimize/{job_id}").json()["progress"]["evaluations_done"] < 60:
            assert time.monotonic() < deadline
            time.sleep(0.02)
    with sweep_client(db, sweep_workers=0) as c:  # the runner resumes it: replayed from the seed over the store
        job = wait(c, job_id)
        evaluations = c.get(f"/v1/design/optimize/{job_id}/evaluations").content
    assert job["state"] == "done" and job["resumed"] == 1
    assert job["result"] == front_job["result"]
    assert evaluations.count(b"\n") == front_job["result"]["evaluations"] + 1


def test_with_a_probability_the_front_holds_the_statistics_engines_bound(client):
    from core.disturbances.models import harmonic_torque
    from core.orbit import circular_orbit as orbit_of
    from core.pointing.statistics import ecss_budget, statistics_spec

    harmonic = {"kind": "harmonic_lvlh", "harmonic": 1, "cos_n_m": [1e-7, 0.0, 0.0], "sin_n_m": [0.0, 0.0, 3e-7]}
    spec = {**FRONT, "disturbances": [harmonic], "pointing": {"index": "ape", "probability": 0.95},
            "algorithm": {"population": 8, "generations": 3, "seed": 5}}
    job = run(client, spec)
    point = job["result"]["front"][0]
    source = harmonic_torque(1, harmonic["cos_n_m"], harmonic["sin_n_m"], frame="lvlh", name="harmonic_lvlh 0")
    _, stats = ecss_budget(point["certificate"]["principal_moments_kg_m2"], orbit_of(altitude_m=500e3), [source],
                           statistics_spec([("ape", None, None)], 0.95))
    assert point["objectives"]["pointing_rad"] == pytest.approx(max(stats.indices[0].total_rad), rel=1e-9)


# --- hysteresis rods: the settling time of the nonlinear run --------------------------------------------------

ROD = {"coercivity_a_m": 12.0, "remanence_t": 0.004, "saturation_t": 0.027}
HYMU80_KG_M3 = 8700.0
MAGNETIC = {
    # a pitch libration in a polar orbit of the aligned dipole, rods in the orbit plane: the motion stays planar
    # and the rods damp it (tests/core/design/test_magnetic.py)
    "bus": {"mass_kg": 10.0, "size_m": [0.2, 0.6, 0.2]},
    "boom": {"axis": "x", "mass_per_length_kg_m": 0.05, "length_m": 2.0, "tip_mass_kg": 1.0},
    "orbit": {"altitude_km": 500.0},
    "magnetics": {"field": "aligned_dipole", "inclination_deg": 90.0, "magnet_mass_kg": 0.01,
                  "rods": [{"axis": [1.0, 0.0, 0.0], "volume_m3": 0.0, **ROD},
                           {"axis": [0.0, 1.0, 0.0], "volume_m3": 0.0, **ROD}]},
    "settling": {"initial_alpha_deg": [0.0, 0.0, 20.0], "angle_deg": 10.0, "horizon_orbits": 60.0,
                 "samples_per_orbit": 10, "rtol": 1e-10},
    "variables": {"rod_volume_m3": {"low": 0.0, "high": 3e-5}},
    "objectives": ["added_mass_kg", "settling_time_s"],
    "constraints": {"settling_time_s": {"max": 300_000.0}},  # about 53 orbits: a design that never settles fails
    "algorithm": {"population": 8, "generations": 3, "seed": 5},
}


@pytest.fixture(scope="module")
def magnetic_job(client):
    return run(client, MAGNETIC)


def test_a_magnetic_optimisation_trades_rod_mass_against_settling(magnetic_job):
    result = magnetic_job["result"]
    assert result["evaluations"] == 8 * 3 and len(result["front"]) >= 2
    assert result["feasible_evaluations"] < result["evaluations"]  # small rods never settle: infeasible
    for p in result["front"]:
        volume = p["variables"]["rod_volume_m3"]
        assert p["objectives"]["added_mass_kg"] == pytest.approx(0.05 * 2.0 + 1.0 + 0.01 + HYMU80_KG_M3 * 2 * volume,
                                                                 rel=1e-12)
        assert p["objectives"]["settling_time_s"] <= 300_000.0  # settled: the constraint holds
        assert p["certificate"]["settling_time_s"] == p["objectives"]["settling_time_s"]
        rods = p["certificate"]["magnetics"]["rods"]
        assert [r["volume_m3"] for r in rods] == [volume, volume]
        assert "rod_density_kg_m3" not in p["certificate"]["magnetics"]


def test_every_magnetic_front_point_simulated_again_by_v1_simulate_settles_at_its_objective(client, magnetic_job):
    spec, front = magnetic_job["spec"], magnetic_job["result"]["front"]
    s = spec["settling"]
    for p in front:
        cert = p["certificate"]
        r = _post(client, "/v1/simulate", {
            "inertia_kg_m2": cert["principal_moments_kg_m2"], "orbit": spec["orbit"], "model": "nonlinear",
            "duration": {"orbits": s["horizon_orbits"]},
            "samples": int(s["horizon_orbits"] * s["samples_per_orbit"]) + 1,
            "initial": {"alpha_deg": s["initial_alpha_deg"]}, "rtol": s["rtol"], "magnetics": cert["magnetics"],
            "settling": {"reference": "lvlh", "angle_deg": s["angle_deg"]}})
        assert r["settling"]["settled"]
        assert r["settling"]["settling_time_s"] == p["objectives"]["settling_time_s"]  # the same run, bit for bit
    rows = client.get(f"/v1/design/optimize/{magnetic_job['id']}/evaluations").text.splitlines()
    assert len(rows) == 1 + 8 * 3 and "rod_volume_m3" in rows[0]


def test_a_generation_of_long_settling_runs_is_cut_into_short_chunks():
    from app.design_problem import design_problem
    from app.schemas.optimize import OptimizeRequest
    from app.settings import Settings
    from app.sweeps.optimize import chunks_per_generation

    settings = Settings(warm_up=False, sweep_slice_s=1.0)
    long = {**MAGNETIC, "settling": {**MAGNETIC["settling"], "horizon_orbits": 1000.0}}
    # ~0.2 s a run against a tenth of the 1 s slice: a chunk a design
    assert chunks_per_generation(design_problem(OptimizeRequest.model_validate(long)), 40, 2, settings) == 40
    assert chunks_per_generation(design_problem(OptimizeRequest.model_validate(BOOM)), 40, 2, settings) == 4
