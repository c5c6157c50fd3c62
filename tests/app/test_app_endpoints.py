"""Every endpoint with a good request, checked against the core's own values."""

import csv
import io
import math

import numpy as np
import pytest
from fastapi.testclient import TestClient

from app.main import create_app
from app.schemas.results import CONVENTIONS
from app.schemas.simulate import SimulateResponse
from app.schemas.stability_map import StabilityMapResponse
from app.settings import Settings
from core.attitude.gravity_gradient import gg_torque_at_attitude, gg_torque_linearised, gg_torque_point_masses
from core.body.inertia import k_parameters
from core.constants import BODIES, MU_EARTH_M3_S2, R_EARTH_M
from core.linear.rigid_body import analytic_eigenvalues, linear_model, state_matrix
from core.orbit import circular_orbit
from core.simulation.inputs import sample_times
from core.simulation.linear import simulate_linear
from core.simulation.nonlinear import simulate_nonlinear
from core.stability.classification import boundary_curves, classify, stability_map

from .conftest import LAGRANGE

ORBIT = circular_orbit(altitude_m=500e3)
N = ORBIT.mean_motion_rad_s
MOMENTS = np.array([100.0, 200.0, 250.0])
DEG = math.pi / 180


def complexes(items):
    return np.array([complex(z["re"], z["im"]) for z in items])


def test_healthz(client):
    r = client.get("/healthz")
    assert r.status_code == 200
    assert r.json() == {"status": "ok"}


def test_info_reports_version_constants_conventions_and_limits():
    with TestClient(create_app(Settings(warm_up=False, max_samples=1234))) as c:
        body = c.get("/v1/info").json()
    assert body["version"] == "0.1.0"
    assert body["conventions"] == CONVENTIONS
    assert body["bodies"]["earth"] == {"mu_km3_s2": MU_EARTH_M3_S2 / 1e9, "radius_km": R_EARTH_M / 1e3}
    assert set(body["bodies"]) == set(BODIES)
    assert body["limits"]["max_samples"] == 1234
    assert body["region_names"]["1"] == "Lagrange"


def test_stability_matches_core(client):
    r = client.post("/v1/stability", json=LAGRANGE)
    assert r.status_code == 200, r.text
    body = r.json()
    kx, ky, kz = k_parameters(*MOMENTS)
    assert body["k"] == pytest.approx({"kx": kx, "ky": ky, "kz": kz}, rel=1e-15)
    assert body["mean_motion_rad_s"] == pytest.approx(N, rel=1e-15)
    expected = classify(kx, ky, kz)
    assert body["verdict"] == expected.verdict == "stable"
    assert body["mode_verdicts"] == {"pitch": "stable", "roll_yaw": "stable"}
    assert body["region"] == {"id": 1, "name": "Lagrange", "boundaries": []}
    assert body["failed_conditions"] == []
    assert [c["name"] for c in body["conditions"]] == [c.name for c in expected.conditions]
    np.testing.assert_allclose(complexes(body["eigenvalues"]), analytic_eigenvalues(kx, ky, kz, N), rtol=1e-14)
    # the analytic roots are the eigenvalues of the state matrix built from the Euler equations
    numeric = np.linalg.eigvals(state_matrix(MOMENTS, N))
    np.testing.assert_allclose(np.sort(np.abs(numeric.imag)), np.sort(np.abs(complexes(body["eigenvalues"]).imag)),
                               rtol=1e-9)
    pitch = body["modes"][0]
    assert pitch["name"] == "pitch"
    assert pitch["frequency_rad_s"] == pytest.approx(N * math.sqrt(3 * kz), rel=1e-14)
    assert pitch["period_s"] == pytest.approx(2 * math.pi / pitch["frequency_rad_s"], rel=1e-14)
    assert body["conventions"] == CONVENTIONS
    assert body["orbit"]["altitude_km"] == pytest.approx(500.0)
    assert body["orbit"]["semi_major_axis_km"] == pytest.approx(6878.137)


@pytest.mark.parametrize(
    "moments, region_id, verdict, failed",
    [
        ([100.0, 190.0 / 1.05, 190.0 / 1.05 - 90.0], 2, "stable", []),  # DeBra-Delp: Kx = -0.9, Ky = -0.05
        ([200.0, 250.0, 100.0], 4, "unstable", ["roll_yaw_discriminant"]),  # Iy > Ix > Iz, curve failed
        ([200.0, 100.0, 250.0], 6, "unstable", ["pitch"]),  # Iz > Ix > Iy: Kx > Ky > 0, pitch unstable
        ([100.0, 250.0, 200.0], 3, "unstable", ["roll_yaw_product"]),  # Kx < 0 < Ky
        ([100.0, 200.0, 200.0], None, "neutral", []),  # Iy = Iz: on Kx = 0
    ],
)
def test_stability_regions(client, moments, region_id, verdict, failed):
    body = client.post("/v1/stability", json={"inertia_kg_m2": moments, "orbit": {"altitude_km": 500}}).json()
    assert body["region"]["id"] == region_id
    assert body["verdict"] == verdict
    assert set(failed) <= set(body["failed_conditions"])
    expected = classify(*k_parameters(*moments))
    assert body["failed_conditions"] == expected.failed
    assert body["roll_yaw_divergence"] == expected.roll_yaw_divergence


def test_stability_torque_free_model(client):
    body = client.post("/v1/stability", json={**LAGRANGE, "model": "torque_free"}).json()
    assert body["model"] == "torque_free"
    assert body["mode_verdicts"]["pitch"] == "neutral"
    kx, ky, kz = k_parameters(*MOMENTS)
    np.testing.assert_allclose(
        complexes(body["eigenvalues"]), analytic_eigenvalues(kx, ky, kz, N, "torque_free"), rtol=1e-14, atol=1e-18
    )


@pytest.mark.parametrize(
    "orbit",
    [
        {"altitude_km": 500.0},
        {"radius_km": 6878.137},
        {"period_s": 2 * math.pi * math.sqrt(6878.137e3**3 / MU_EARTH_M3_S2)},
        {"mean_motion_rad_s": math.sqrt(MU_EARTH_M3_S2 / 6878.137e3**3)},
    ],
)
def test_every_orbit_size_gives_the_same_orbit(client, orbit):
    body = client.post("/v1/stability", json={"inertia_kg_m2": [100, 200, 250], "orbit": orbit}).json()
    assert body["mean_motion_rad_s"] == pytest.approx(N, rel=1e-12)
    assert body["orbit"]["semi_major_axis_km"] == pytest.approx(6878.137, rel=1e-12)


def test_other_central_body(client):
    mu, r = BODIES["moon"]
    orbit = {"altitude_km": 100.0, "mu_km3_s2": mu / 1e9, "body_radius_km": r / 1e3}
    body = client.post("/v1/stability", json={"inertia_kg_m2": [100, 200, 250], "orbit": orbit}).json()
    expected = circular_orbit(altitude_m=100e3, mu_m3_s2=mu, body_radius_m=r)
    assert body["mean_motion_rad_s"] == pytest.approx(expected.mean_motion_rad_s, rel=1e-14)


def test_full_tensor_reports_principal_moments_and_rotation(client):
    angle = 0.3
    rot = np.array([[math.cos(angle), math.sin(angle), 0], [-math.sin(angle), math.cos(angle), 0], [0, 0, 1]])
    tensor = rot.T @ np.diag(MOMENTS) @ rot  # principal axes turned by 0.3 rad about z
    body = client.post("/v1/stability", json={"inertia_kg_m2": tensor.tolist(), "orbit": {"altitude_km": 500}}).json()
    inertia = body["inertia"]
    assert inertia["given_as"] == "tensor"
    np.testing.assert_allclose(inertia["principal_moments_kg_m2"], MOMENTS, rtol=1e-12)
    a = np.array(inertia["dcm_body_from_given"])
    np.testing.assert_allclose(a @ tensor @ a.T, np.diag(MOMENTS), atol=1e-10)
    assert "principal axes" in inertia["note"]
    assert body["region"]["id"] == 1


def test_linear_model_matches_core(client):
    r = client.post("/v1/linear-model", json=LAGRANGE)
    assert r.status_code == 200, r.text
    body = r.json()
    lm = linear_model(MOMENTS, N)
    a = np.array(body["state_matrix"])
    # exact on purpose here and below: the endpoint calls the same core function in this process, and JSON
    # carries every float bit for bit (repr round-trips), so any difference is the service changing a value
    np.testing.assert_array_equal(a, lm.state_matrix)
    assert body["state_names"] == ["alpha_x", "alpha_y", "alpha_z", "alpha_dot_x", "alpha_dot_y", "alpha_dot_z"]
    assert body["state_units"] == ["rad", "rad", "rad", "rad/s", "rad/s", "rad/s"]
    lam = complexes(body["eigenvalues"])
    np.testing.assert_allclose(lam, lm.eigenvalues, rtol=1e-15)
    for vec, value in zip(body["eigenvectors"], lam, strict=True):
        v = np.array(vec["re"]) + 1j * np.array(vec["im"])
        assert complex(vec["eigenvalue"]["re"], vec["eigenvalue"]["im"]) == value
        assert np.linalg.norm(v) == pytest.approx(1.0)
        np.testing.assert_allclose(a @ v, value * v, atol=1e-12)
    poly = body["characteristic_polynomials"]
    np.testing.assert_allclose(poly["roll_yaw"]["coefficients"], lm.polynomials.roll_yaw, rtol=1e-15)
    np.testing.assert_allclose(poly["pitch"]["coefficients"], lm.polynomials.pitch, rtol=1e-15)
    roots = np.roots(poly["roll_yaw"]["coefficients"])
    roll_yaw = [m["frequency_rad_s"] for m in body["modes"] if m["name"].startswith("roll_yaw")]
    np.testing.assert_allclose(np.sort(roots.imag), np.sort(roll_yaw + [-f for f in roll_yaw]), rtol=1e-6)


def test_torque_matches_core_and_deg_equals_rad(client):
    alpha = np.array([1.0, 2.0, 3.0]) * DEG
    r_deg = client.post("/v1/torque", json={**LAGRANGE, "alpha_deg": [1.0, 2.0, 3.0]})
    r_rad = client.post("/v1/torque", json={**LAGRANGE, "alpha_rad": alpha.tolist()})
    assert r_deg.status_code == 200, r_deg.text
    deg, rad = r_deg.json(), r_rad.json()
    expected = gg_torque_at_attitude(MOMENTS, alpha, MU_EARTH_M3_S2, ORBIT.semi_major_axis_m)
    np.testing.assert_allclose(deg["first_order_n_m"], expected, rtol=1e-14)
    np.testing.assert_allclose(rad["first_order_n_m"], expected, rtol=1e-15)
    np.testing.assert_allclose(deg["linearised_n_m"], gg_torque_linearised(MOMENTS, alpha, N), rtol=1e-14)
    np.testing.assert_allclose(
        deg["linearisation_error_n_m"], np.array(deg["linearised_n_m"]) - np.array(deg["first_order_n_m"]), rtol=1e-15
    )
    c = np.array(deg["radial_unit_vector"])
    assert np.dot(c, deg["first_order_n_m"]) == pytest.approx(0.0, abs=1e-20)  # torque is orthogonal to c
    assert deg["point_masses"] is None


def test_torque_is_zero_at_the_nominal_attitude(client):
    body = client.post("/v1/torque", json={**LAGRANGE, "alpha_rad": [0, 0, 0]}).json()
    assert body["first_order_n_m"] == [0.0, 0.0, 0.0]
    assert body["linearised_n_m"] == [0.0, 0.0, 0.0]


def test_torque_point_masses_exact_integral(client):
    masses = [{"mass_kg": 10.0, "position_m": [5.0, 0.0, 0.0]}, {"mass_kg": 10.0, "position_m": [-5.0, 0.0, 0.0]}]
    r = client.post("/v1/torque", json={**LAGRANGE, "alpha_deg": [0, 0, 30], "masses": masses})
    assert r.status_code == 200, r.text
    pm = r.json()["point_masses"]
    c = np.array(r.json()["radial_unit_vector"])
    exact = gg_torque_point_masses([10.0, 10.0], [[5, 0, 0], [-5, 0, 0]], c, MU_EARTH_M3_S2, ORBIT.semi_major_axis_m)
    np.testing.assert_allclose(pm["exact_n_m"], exact, rtol=1e-14)
    np.testing.assert_allclose(pm["inertia_tensor_kg_m2"], np.diag([0.0, 500.0, 500.0]), atol=1e-12)
    # dumbbell: M_z = 3 n^2 (Iy - Ix) c1 c2 to first order; the exact integral differs by O(l / R)^2
    assert pm["first_order_n_m"][2] == pytest.approx(pm["exact_n_m"][2], rel=1e-10)
    assert pm["total_mass_kg"] == 20.0
    assert pm["count"] == 2


SIM = {**LAGRANGE, "initial": {"alpha_deg": [1.0, 1.0, 1.0]}, "duration": {"orbits": 2}, "samples": 201}


def test_simulate_nonlinear_matches_core(client):
    r = client.post("/v1/simulate", json=SIM)
    assert r.status_code == 200, r.text
    assert r.headers["content-type"] == "application/json"
    assert r.headers["x-integrator-success"] == "true"
    body = r.json()
    SimulateResponse.model_validate(body)  # the payload matches the schema the spec documents
    t = sample_times(2 * ORBIT.period_s, 201)
    expected = simulate_nonlinear(MOMENTS, ORBIT, np.full(3, DEG), np.zeros(3), t).columns()
    series = body["series"]
    assert list(series) == list(expected)
    for name, column in expected.items():  # exact: one code path (core.simulation.nonlinear) run twice in one process
        np.testing.assert_array_equal(np.array(series[name], dtype=float), column, err_msg=name)
    assert series["time_s"][0] == 0.0 and series["time_s"][-1] == pytest.approx(2 * ORBIT.period_s, rel=1e-15)
    assert len({len(v) for v in series.values()}) == 1
    assert body["success"] is True and body["samples"] == 201
    assert body["duration_orbits"] == pytest.approx(2.0)
    assert body["units"]["torque_x_n_m"] == "N m" and body["units"]["jacobi_j"] == "J"
    assert body["conventions"] == CONVENTIONS
    assert body["diagnostics"]["jacobi_relative_drift"] < 1e-8


def test_simulate_linear_in_seconds_matches_core(client):
    req = {**LAGRANGE, "initial": {"alpha_rad": [0.0, 0.0, 0.05], "alpha_dot_rad_s": [1e-5, 0.0, 0.0]},
           "duration": {"seconds": 3600.0}, "samples": 37, "model": "linear"}
    body = client.post("/v1/simulate", json=req).json()
    expected = simulate_linear(MOMENTS, ORBIT, [0, 0, 0.05], [1e-5, 0, 0], sample_times(3600.0, 37)).columns()
    assert "jacobi_j" not in body["series"]
    for name, column in expected.items():
        np.testing.assert_array_equal(body["series"][name], column, err_msg=name)
    assert body["series"]["time_s"][1] == 100.0
    assert body["model"] == "linear"


def test_simulate_torque_free_has_no_torque_and_no_jacobi(client):
    body = client.post("/v1/simulate", json={**SIM, "torque": "none", "samples": 11}).json()
    assert body["torque"] == "none"
    assert set(body["series"]["torque_x_n_m"]) == {0.0}
    assert "jacobi_j" not in body["series"]


def test_simulate_defaults(client):
    body = client.post("/v1/simulate", json=LAGRANGE).json()
    assert body["samples"] == 1001
    assert body["duration_orbits"] == pytest.approx(1.0)
    assert body["initial"] == {"alpha_rad": [0.0, 0.0, 0.0], "alpha_dot_rad_s": [0.0, 0.0, 0.0]}
    assert max(abs(v) for v in body["series"]["alpha_z_rad"]) < 1e-12  # the nominal attitude is an equilibrium


def test_simulate_csv_has_the_same_columns(client):
    json_body = client.post("/v1/simulate", json=SIM).json()
    r = client.post("/v1/simulate", json=SIM, headers={"Accept": "text/csv"})
    assert r.status_code == 200
    assert r.headers["content-type"].startswith("text/csv")
    assert "attachment" in r.headers["content-disposition"]
    rows = list(csv.reader(io.StringIO(r.text)))
    assert rows[0] == list(json_body["series"])
    assert len(rows) == 1 + 201
    for j, name in enumerate(rows[0]):  # exact: one history, written as CSV and as JSON (both repr round-trip)
        np.testing.assert_array_equal([float(row[j]) for row in rows[1:]], json_body["series"][name], err_msg=name)


@pytest.mark.parametrize(
    "accept, media",
    [
        (None, "application/json"),
        ("*/*", "application/json"),
        ("text/csv", "text/csv"),
        ("text/*", "text/csv"),
        ("application/json;q=0.5, text/csv", "text/csv"),
        ("text/csv;q=0.2, application/json", "application/json"),
        ("text/html, */*;q=0.1", "application/json"),
    ],
)
def test_simulate_accept_negotiation(client, accept, media):
    headers = {"Accept": accept} if accept else {}
    r = client.post("/v1/simulate", json={**LAGRANGE, "samples": 3}, headers=headers)
    assert r.status_code == 200
    assert r.headers["content-type"].startswith(media)


def test_simulate_is_deterministic(client):
    a = client.post("/v1/simulate", json=SIM).content
    b = client.post("/v1/simulate", json=SIM).content
    assert a == b


def test_simulate_tensor_input_uses_principal_moments(client):
    tensor = [[100.0, 0.0, 0.0], [0.0, 250.0, 0.0], [0.0, 0.0, 200.0]]  # y and z swapped: still body = given axes
    body = client.post("/v1/simulate", json={**SIM, "inertia_kg_m2": tensor, "samples": 5}).json()
    assert body["inertia"]["given_as"] == "tensor"
    assert body["inertia"]["principal_moments_kg_m2"] == [100.0, 250.0, 200.0]


def test_stability_map_grid_matches_core(client):
    req = {"kx": {"min": -1, "max": 1, "num": 21}, "ky": {"min": -0.9, "max": 0.9, "num": 11}, "curve_points": 51}
    r = client.post("/v1/stability-map", json=req)
    assert r.status_code == 200, r.text
    body = r.json()
    StabilityMapResponse.model_validate(body)
    kx, ky = np.linspace(-1, 1, 21), np.linspace(-0.9, 0.9, 11)
    expected = stability_map(*np.meshgrid(kx, ky))
    grid = body["grid"]
    np.testing.assert_array_equal(grid["kx"], kx)
    np.testing.assert_array_equal(grid["ky"], ky)
    assert np.array(grid["region_id"]).shape == (11, 21)  # [ky index][kx index]
    np.testing.assert_array_equal(grid["region_id"], expected["region_id"])
    np.testing.assert_array_equal(grid["verdict"], expected["verdict"])
    assert body["points"] is None and body["points_count"] == 231
    curves = boundary_curves(51)
    assert set(body["boundary_curves"]) == set(curves)
    np.testing.assert_array_equal(body["boundary_curves"]["stability_curve_upper"]["ky"],
                                  curves["stability_curve_upper"][:, 1])


def test_stability_map_points(client):
    points = [[0.5, 0.8], [0.0, 0.5], [0.2, -0.5], [-0.3, -0.1]]
    body = client.post("/v1/stability-map", json={"points": points}).json()
    pts = np.array(points)
    expected = stability_map(pts[:, 0], pts[:, 1])
    assert body["points"]["region_id"] == expected["region_id"].tolist()
    assert body["points"]["region_id"][:3] == [1, 0, 5]
    assert body["grid"] is None
    assert body["region_names"]["0"] == "boundary"
    assert body["verdict_codes"] == {"0": "stable", "1": "neutral", "2": "unstable"}


def test_stability_map_agrees_with_stability(client):
    design = client.post("/v1/stability", json=LAGRANGE).json()
    k = design["k"]
    body = client.post("/v1/stability-map", json={"points": [[k["kx"], k["ky"]]]}).json()
    assert body["points"]["region_id"] == [design["region"]["id"]]
