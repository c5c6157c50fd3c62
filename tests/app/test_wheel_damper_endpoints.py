"""Wheel and damper at the design endpoints: /v1/stability and /v1/linear-model (issue 15)."""

import math

import numpy as np
import pytest

from app.schemas.gyrostat import MAX_DAMPER_N_M_S
from app.schemas.stability import STABILITY_EXAMPLES
from core.body.inertia import k_parameters
from core.gyrostat.model import (
    DAMPER_COEFFICIENT_RANGE,
    DAMPER_INERTIA_RANGE,
    RateDamper,
    SphericalDamper,
    gyrostat_conditions,
    gyrostat_state_matrix,
)
from core.linear.rigid_body import analytic_eigenvalues, state_matrix
from core.orbit import circular_orbit
from core.stability.classification import classify

from .conftest import LAGRANGE

N = circular_orbit(altitude_m=500e3).mean_motion_rad_s
MOMENTS = np.array(LAGRANGE["inertia_kg_m2"])
RATE = {"kind": "rate", "coefficients_n_m_s": [0.05, 0.08, 0.1]}
SPHERE = {"kind": "spherical", "inertia_kg_m2": 5.0, "coefficient_n_m_s": 0.02}
OLD_STABILITY_FIELDS = ("eigenvalues", "verdict", "mode_verdicts", "region", "conditions", "failed_conditions",
                        "roll_yaw_divergence", "modes", "k", "inertia", "orbit", "mean_motion_rad_s")


def _complex(values):
    return np.array([v["re"] + 1j * v["im"] for v in values])


@pytest.mark.parametrize("endpoint", ["/v1/stability", "/v1/linear-model"])
@pytest.mark.parametrize("design", [LAGRANGE, {"inertia_kg_m2": [100.0, 190.0, 95.0], "orbit": {"period_s": 5400.0}},
                                    {"inertia_kg_m2": [250.0, 200.0, 100.0], "orbit": {"altitude_km": 500.0}}])
def test_a_zero_wheel_and_no_damper_answer_as_the_rigid_body(client, endpoint, design):
    plain = client.post(endpoint, json=design).json()
    zero = client.post(endpoint, json={**design, "wheel_momentum_n_m_s": [0.0, 0.0, 0.0], "damper": None}).json()
    assert zero == plain
    assert plain["wheel_parameter"] == 0.0 and plain["damper_kind"] is None
    assert plain["asymptotically_stable"] is False and plain["settling_time_s"] is None
    kx, ky, kz = plain["k"]["kx"], plain["k"]["ky"], plain["k"]["kz"]
    # the analytic roots, exactly as before (no numerical eigen-solver in between)
    lam = analytic_eigenvalues(kx, ky, kz, plain["mean_motion_rad_s"])
    assert _complex(plain["eigenvalues"]).tolist() == [complex(v) for v in lam]
    assert plain.get("verdict", classify(kx, ky, kz).verdict) == classify(kx, ky, kz).verdict
    if endpoint == "/v1/linear-model":
        m = np.array(plain["inertia"]["principal_moments_kg_m2"])
        assert plain["state_matrix"] == state_matrix(m, plain["mean_motion_rad_s"]).tolist()
    else:
        assert plain["region"]["id"] == classify(kx, ky, kz).region_id and plain["region_reason"] is None


DAMPERS = [(None, None), (RATE, RateDamper((0.05, 0.08, 0.1))), (SPHERE, SphericalDamper(5.0, 0.02))]


@pytest.mark.parametrize("damper,core_damper,hz", [(d, c, hz) for d, c in DAMPERS for hz in (0.0, 0.05, -0.02)
                                                   if d is not None or hz != 0.0])  # the rigid body: the test above
def test_the_state_matrix_through_the_endpoint_is_core_gyrostats(client, damper, core_damper, hz):
    body = {**LAGRANGE, "wheel_momentum_n_m_s": [0.0, 0.0, hz], "damper": damper}
    r = client.post("/v1/linear-model", json=body)
    assert r.status_code == 200, r.text
    j = r.json()
    a = gyrostat_state_matrix(MOMENTS, N, [0.0, 0.0, hz], core_damper)
    assert j["state_matrix"] == a.tolist()
    assert len(j["state_names"]) == len(j["eigenvalues"]) == len(j["eigenvectors"]) == a.shape[0]
    lam = np.sort_complex(np.linalg.eigvals(a))
    np.testing.assert_allclose(np.sort_complex(_complex(j["eigenvalues"])), lam, rtol=0, atol=1e-10 * N)
    for e in j["eigenvectors"]:  # A v = lambda v, to rounding
        v = np.array(e["re"]) + 1j * np.array(e["im"])
        lam_j = e["eigenvalue"]["re"] + 1j * e["eigenvalue"]["im"]
        assert np.max(np.abs(a @ v - lam_j * v)) <= 1e-9 * N
    # the two uncoupled blocks' polynomials multiply to the full characteristic polynomial
    p = np.polymul(j["characteristic_polynomials"]["roll_yaw"]["coefficients"],
                   j["characteristic_polynomials"]["pitch"]["coefficients"])
    scale = N ** np.arange(len(p))  # the coefficient of lambda^k is in (rad/s)^(degree - k)
    np.testing.assert_allclose(p / scale, np.real(np.poly(a)) / scale, rtol=0, atol=1e-9)  # eig rounding, units of n
    assert j["asymptotically_stable"] == (damper is not None)
    for m in j["damped_modes"]:
        assert set(m) >= {"damping_ratio", "time_constant_s", "settling_time_s"}


def test_a_wheel_replaces_the_region_by_the_gyrostat_conditions(client):
    r = client.post("/v1/stability", json={**LAGRANGE, "wheel_momentum_n_m_s": [0.0, 0.0, 0.05]})
    assert r.status_code == 200, r.text
    j = r.json()
    assert j["region"] is None and "pitch wheel" in j["region_reason"]
    c = gyrostat_conditions(MOMENTS, N, 0.05)
    assert {x["name"]: x["value"] for x in j["conditions"]} == {
        "pitch": c.pitch, "roll_yaw_product": c.roll_yaw_product, "roll_yaw_sum": c.roll_yaw_sum,
        "roll_yaw_discriminant": c.roll_yaw_discriminant}
    assert j["verdict"] == c.verdict == "stable"
    assert j["wheel_parameter"] == pytest.approx(0.05 / (N * 250.0), rel=1e-15)


def test_a_wheel_can_stabilise_a_design_the_diagram_calls_unstable(client):
    """Ix > Iz > Iy (Ky < 0: roll-yaw unstable); a pitch wheel large enough makes A, B > 0 and the quartic stable."""
    body = {"inertia_kg_m2": [250.0, 100.0, 200.0], "orbit": {"altitude_km": 500.0}}
    assert client.post("/v1/stability", json=body).json()["mode_verdicts"]["roll_yaw"] == "unstable"
    hz = 50.0 * N * 200.0  # h_hat = 50: the wheel dominates the body's own orbital momentum
    j = client.post("/v1/stability", json={**body, "wheel_momentum_n_m_s": [0.0, 0.0, hz]}).json()
    c = gyrostat_conditions([250.0, 100.0, 200.0], N, hz)
    assert min(c.roll_yaw_product, c.roll_yaw_sum, c.roll_yaw_discriminant) > 0
    assert j["mode_verdicts"]["roll_yaw"] == "stable" and j["failed_conditions"] == ["pitch"]  # Kz < 0 stays


def test_a_damper_makes_the_design_asymptotically_stable(client):
    j = client.post("/v1/stability", json={**LAGRANGE, "damper": SPHERE}).json()
    assert j["verdict"] == "stable" and j["asymptotically_stable"] is True
    assert len(j["eigenvalues"]) == 9 and j["damper_kind"] == "spherical"
    slowest = min(-v["re"] for v in j["eigenvalues"])
    assert j["slowest_decay_rate_1_s"] == slowest and j["settling_time_s"] == pytest.approx(np.log(100) / slowest)
    assert j["region"]["name"] == "Lagrange"  # no wheel: the diagram still places the design


@pytest.mark.parametrize("endpoint", ["/v1/stability", "/v1/linear-model"])
def test_a_transverse_wheel_is_refused_with_a_pointer_to_equilibria(client, endpoint):
    r = client.post(endpoint, json={**LAGRANGE, "wheel_momentum_n_m_s": [0.01, 0.0, 0.05]})
    assert r.status_code == 422
    (e,) = r.json()["errors"]
    assert e["field"] == "wheel_momentum_n_m_s"
    assert "expected wheel_momentum_n_m_s = [0, 0, hz], found [0.01, 0, 0.05] N m s" in e["message"]
    assert "POST /v1/equilibria" in e["message"]


def test_a_wheel_needs_the_gravity_gradient_model_and_a_circular_orbit(client):
    r = client.post("/v1/stability", json={**LAGRANGE, "model": "torque_free", "damper": RATE})
    assert r.status_code == 422
    assert r.json()["errors"][0]["message"] == "a wheel or a damper needs model gravity_gradient, found torque_free"
    r = client.post("/v1/linear-model", json={**LAGRANGE, "orbit": {"perigee_altitude_km": 500.0, "eccentricity": 0.01},
                                              "wheel_momentum_n_m_s": [0.0, 0.0, 0.05]})
    assert r.status_code == 422
    assert "expected eccentricity 0, found 0.01" in r.json()["errors"][0]["message"]


@pytest.mark.parametrize("name", ["pitch_wheel_and_rate_damper", "spherical_damper"])
def test_the_new_examples_are_asymptotically_stable(client, name):
    j = client.post("/v1/stability", json=STABILITY_EXAMPLES[name]["value"]).json()
    assert j["asymptotically_stable"] is True
    kx, ky, kz = (float(v) for v in k_parameters(*MOMENTS))
    assert j["k"] == {"kx": kx, "ky": ky, "kz": kz}


# --- /v1/simulate and /v1/plots/time-history ---------------------------------------------------

LINEAR_DAMPED = {**LAGRANGE, "model": "linear", "duration": {"orbits": 60}, "samples": 61,
                 "damper": {"kind": "rate", "coefficients_n_m_s": [0.05, 0.05, 0.05]},
                 "disturbances": [{"kind": "constant_body", "torque_n_m": [1e-7, 0.0, 1e-7]}]}


@pytest.mark.parametrize("model", ["linear", "nonlinear"])
def test_simulate_with_a_zero_wheel_and_no_damper_is_todays(client, model):
    body = {**LAGRANGE, "initial": {"alpha_deg": [1.0, 1.0, 1.0]}, "samples": 101, "model": model}
    plain = client.post("/v1/simulate", json=body).json()
    zero = client.post("/v1/simulate", json={**body, "wheel_momentum_n_m_s": [0.0, 0.0, 0.0], "damper": None,
                                             "disturbances": []}).json()
    assert zero == plain


def test_linear_simulate_with_a_damper_settles_to_the_pointing_budget(client):
    r = client.post("/v1/simulate", json=LINEAR_DAMPED)
    assert r.status_code == 200, r.text
    s = r.json()["series"]
    budget = client.post("/v1/pointing-budget", json={**LAGRANGE, "disturbances": LINEAR_DAMPED["disturbances"]})
    static = budget.json()["total"]["static_rad"]
    # 60 orbits are ~7 settling times (to 1 % each): the transient is < 1e-14 of the static angle
    np.testing.assert_allclose([s[f"alpha_{a}_rad"][-1] for a in "xyz"], static, rtol=1e-9, atol=1e-15)
    # the torque columns include the disturbance: at rest on the static angles GG balances it
    assert abs(s["torque_z_n_m"][-1]) <= 1e-9 * 1e-7


def test_linear_simulate_with_a_spherical_damper_and_wheel(client):
    body = {**LAGRANGE, "model": "linear", "initial": {"alpha_deg": [1.0, 1.0, 1.0]}, "samples": 11,
            "wheel_momentum_n_m_s": [0.0, 0.0, 0.05], "damper": SPHERE}
    r = client.post("/v1/simulate", json=body)
    assert r.status_code == 200, r.text
    assert r.json()["diagnostics"]["states"] == 9


def test_linear_simulate_refuses_a_transverse_wheel(client):
    r = client.post("/v1/simulate", json={**LAGRANGE, "model": "linear", "wheel_momentum_n_m_s": [0.0, 0.1, 0.0]})
    assert r.status_code == 422
    assert "POST /v1/equilibria" in r.json()["detail"]


def test_a_wheel_on_an_eccentric_orbit_is_refused(client):
    r = client.post("/v1/simulate", json={**LAGRANGE, "orbit": {"perigee_altitude_km": 500.0, "eccentricity": 0.1},
                                          "damper": RATE})
    assert r.status_code == 422
    assert r.json()["errors"][0]["field"] == "orbit"


@pytest.mark.parametrize("extra", [{"wheel_momentum_n_m_s": [0.01, -0.02, 0.05]}, {"damper": SPHERE},
                                   {"damper": RATE, "disturbances": LINEAR_DAMPED["disturbances"]}])
def test_nonlinear_simulate_takes_any_wheel_a_damper_and_disturbances(client, extra):
    body = {**LAGRANGE, "initial": {"alpha_deg": [1.0, 1.0, 1.0]}, "samples": 101, **extra}
    r = client.post("/v1/simulate", json=body)
    assert r.status_code == 200, r.text
    assert r.json()["success"] is True


def test_nonlinear_simulate_with_a_damper_settles_near_the_linear_answer(client):
    body = {**LINEAR_DAMPED, "model": "nonlinear"}
    nl = client.post("/v1/simulate", json=body)
    assert nl.status_code == 200, nl.text
    lin = client.post("/v1/simulate", json=LINEAR_DAMPED).json()["series"]
    s = nl.json()["series"]
    # angles ~1.6e-3 rad: the nonlinear terms are second order, ~1e-3 of the angle
    np.testing.assert_allclose([s[f"alpha_{a}_rad"][-1] for a in "xyz"], [lin[f"alpha_{a}_rad"][-1] for a in "xyz"],
                               rtol=0, atol=1e-5)


def test_the_time_history_picture_takes_a_damper_and_disturbances(client):
    r = client.post("/v1/plots/time-history", json={**LINEAR_DAMPED, "samples": 201, "format": "svg"})
    assert r.status_code == 200, r.text
    assert r.headers["content-type"].startswith("image/svg+xml")


# --- /v1/pointing-budget ----------------------------------------------------------------------

LEAK = [{"kind": "constant_body", "name": "leak", "torque_n_m": [5e-8, -3e-8, 1e-7]}]


def test_the_budget_of_a_rate_damper_given_either_way_is_the_same(client):
    d = [0.05, 0.08, 0.1]
    old = client.post("/v1/pointing-budget", json={**LAGRANGE, "disturbances": LEAK, "rate_damping_n_m_s": d}).json()
    new = client.post("/v1/pointing-budget", json={**LAGRANGE, "disturbances": LEAK,
                                                   "damper": {"kind": "rate", "coefficients_n_m_s": d}}).json()
    # the same A (core.gyrostat.model adds -D/I to the rate rows as gravity_gradient_plant does): to rounding
    np.testing.assert_allclose(new["total"]["static_rad"], old["total"]["static_rad"], rtol=1e-12, atol=0)
    assert "gyrostat" in new["model"] and "rate damper" in new["model"]


def test_a_wheel_and_a_sphere_in_the_budget(client):
    sphere = {"kind": "spherical", "inertia_kg_m2": 50.0, "coefficient_n_m_s": 0.05}  # settles in ~15 orbits
    body = {**LAGRANGE, "disturbances": LEAK, "wheel_momentum_n_m_s": [0.0, 0.0, 0.05], "damper": sphere}
    r = client.post("/v1/pointing-budget", json=body)
    assert r.status_code == 200, r.text
    j = r.json()
    assert j["total"]["bounded"] is True
    # pitch does not feel the wheel: Tz / (3 n^2 (Iy - Ix)), the formula
    assert j["total"]["static_rad"][2] == pytest.approx(1e-7 / (3 * N**2 * 100.0), rel=1e-12)
    # roll-yaw does: the static angles differ from the rigid body's
    rigid = client.post("/v1/pointing-budget", json={**LAGRANGE, "disturbances": LEAK}).json()
    assert j["total"]["static_rad"][0] != pytest.approx(rigid["total"]["static_rad"][0], rel=1e-3)
    # and a linear simulation of the same gyrostat settles on them (expm + exosystem vs the static solve)
    sim = client.post("/v1/simulate", json={**body, "model": "linear", "duration": {"orbits": 150}, "samples": 11})
    s = sim.json()["series"]
    # 150 orbits = 10 settling times: the transient is 1e-20 of the start, below rounding
    np.testing.assert_allclose([s[f"alpha_{a}_rad"][-1] for a in "xyz"], j["total"]["static_rad"], rtol=1e-9)


@pytest.mark.parametrize("extra,field,message", [
    ({"wheel_momentum_n_m_s": [0.0, 0.02, 0.05]}, "wheel_momentum_n_m_s", "POST /v1/equilibria"),
    ({"rate_damping_n_m_s": [1.0, 1.0, 1.0], "damper": RATE}, None,
     "give the damper once: expected rate_damping_n_m_s or damper, found both"),
])
def test_the_budget_refuses(client, extra, field, message):
    r = client.post("/v1/pointing-budget", json={**LAGRANGE, "disturbances": LEAK, **extra})
    assert r.status_code == 422
    assert message in r.json()["detail"]
    if field:
        assert r.json()["errors"][0]["field"] == field


def test_the_nonlinear_check_integrates_the_wheel_and_sphere(client):
    from app.schemas.pointing_budget import POINTING_BUDGET_EXAMPLES

    r = client.post("/v1/pointing-budget", json=POINTING_BUDGET_EXAMPLES["pitch_wheel_and_spherical_damper"]["value"])
    assert r.status_code == 200, r.text
    chk = r.json()["nonlinear_check"]
    assert chk["success"] and chk["damped"] and chk["method"].startswith("core.simulation.nonlinear.simulate_nonlinear")
    # angles ~1e-3 rad: nonlinear terms are second order, ~1e-3 of the angle; 4 orbits from the linear steady state
    np.testing.assert_allclose(chk["peak_rad"], chk["linear_peak_rad"], rtol=1e-2, atol=1e-2 * max(chk["peak_rad"]))


# --- /v1/stability-map and the diagram with a wheel ------------------------------------------------

def _eigen_verdict(kx, ky, h_hat):
    """Roll-yaw verdict of a real body with these K and a wheel hz = h_hat n Iz, from the eigenvalues of
    core.gyrostat.model's state matrix (a second method beside the conditions the map uses)."""
    from core.body.inertia import moments_from_k
    from core.gyrostat.model import gyrostat_linear_model

    m = 100.0 * np.array(moments_from_k(kx, ky), dtype=float)
    lam = gyrostat_linear_model(m, N, [0.0, 0.0, h_hat * N * m[2]]).eigenvalues
    return "unstable" if np.max(lam.real) > 1e-9 * N else "stable"


def test_the_map_with_a_wheel_moves_the_stable_set_as_the_gyrostat_conditions_say(client):
    """Along Kx = -0.8 the rigid body is roll-yaw unstable for Ky in (0, 1) (region 3); a wheel h_hat = 0.5
    stabilises the upper part. The map's boundary is found by bisection and a point on each side is checked
    against the eigenvalues of the body with that wheel."""
    def verdict(ky, h_hat=0.5):
        j = client.post("/v1/stability-map", json={"points": [[-0.8, ky]], "wheel_parameter": h_hat}).json()
        return j["points"]["verdict"][0]

    lo, hi = 0.01, 0.9
    assert verdict(lo) == 2 and verdict(hi) == 0
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if verdict(mid) == 2 else (lo, mid)
    below, above = lo - 1e-3, hi + 1e-3
    assert _eigen_verdict(-0.8, below, 0.5) == "unstable" and _eigen_verdict(-0.8, above, 0.5) == "stable"
    rigid = client.post("/v1/stability-map", json={"points": [[-0.8, below], [-0.8, above]]}).json()["points"]
    assert rigid["verdict"] == [2, 2] and rigid["region_id"] == [3, 3]  # without the wheel both are unstable


def test_the_map_with_a_wheel_has_no_regions_and_without_one_is_unchanged(client):
    plain = client.post("/v1/stability-map", json={"points": [[0.5, 0.8]]}).json()
    assert "wheel_parameter" not in plain and plain["points"]["region_id"] == [1]
    assert client.post("/v1/stability-map", json={"points": [[0.5, 0.8]], "wheel_parameter": 0.0}).json() == plain
    j = client.post("/v1/stability-map", json={"kx": {"num": 5}, "ky": {"num": 5}, "wheel_parameter": -0.5}).json()
    assert j["grid"]["region_id"] is None and "pitch wheel" in j["region_reason"] and j["wheel_parameter"] == -0.5


def test_the_diagram_with_a_wheel_draws(client):
    from app.schemas.plots import STABILITY_DIAGRAM_EXAMPLES

    r = client.post("/v1/plots/stability-diagram", json=STABILITY_DIAGRAM_EXAMPLES["pitch_wheel"]["value"])
    assert r.status_code == 200 and r.headers["content-type"] == "image/svg+xml"
    assert "h_hat = hz / (n Iz) = 0.5" in r.text


# --- /v1/batch/stability with a pitch wheel ------------------------------------------------------

def test_the_batch_takes_a_wheel_per_row_and_agrees_with_stability(client):
    from app.schemas.batch import BATCH_EXAMPLES

    body = BATCH_EXAMPLES["pitch_wheel"]["value"]
    r = client.post("/v1/batch/stability", json=body)
    assert r.status_code == 200, r.text
    cols = r.json()["columns"]
    assert cols["region_id"] == [5, 9] and cols["stability_margin"][1] is None and "9" in r.json()["region_names"]
    for i, hz in enumerate(body["wheel_hz_n_m_s"]):
        one = client.post("/v1/stability", json={"inertia_kg_m2": body["inertia_kg_m2"][i], "orbit": body["orbit"],
                                                 "wheel_momentum_n_m_s": [0.0, 0.0, hz]}).json()
        assert cols["verdict"][i] == one["verdict"]
        assert cols["roll_yaw_verdict"][i] == one["mode_verdicts"]["roll_yaw"]
    assert cols["roll_yaw_verdict"] == ["unstable", "stable"]  # the wheel stabilises roll-yaw


def test_the_batch_wheel_in_csv_and_as_one_number(client):
    csv = "Ix,Iy,Iz,wheel_hz_n_m_s\n250,100,200,0\n250,100,200,11\n"
    r = client.post("/v1/batch/stability?altitude_km=500", content=csv, headers={"content-type": "text/csv"})
    assert r.status_code == 200, r.text
    lines = r.text.strip().split("\n")
    assert lines[1].endswith(",5,unstable,kx_zero,") and lines[2].endswith(",,9,unstable,,")
    one = client.post("/v1/batch/stability", json={"inertia_kg_m2": [[250.0, 100.0, 200.0]],
                                                   "orbit": {"altitude_km": 500.0}, "wheel_hz_n_m_s": 11.0})
    assert one.json()["columns"]["region_id"] == [9]


def test_without_a_wheel_the_batch_is_unchanged(client):
    from app.schemas.batch import BATCH_EXAMPLES

    body = BATCH_EXAMPLES["three"]["value"]
    plain = client.post("/v1/batch/stability", json=body).json()
    assert client.post("/v1/batch/stability", json={**body, "wheel_hz_n_m_s": [0.0, 0.0, 0.0]}).json() == plain
    assert "9" not in plain["region_names"]
    r = client.post("/v1/batch/stability", json={**body, "wheel_hz_n_m_s": [0.0, 1e12, 0.0]})
    assert r.status_code == 422
    assert "wheel_hz_n_m_s[1]: must be a finite number of at most 1e+09 N m s in magnitude" in r.json()["detail"]


def test_the_diagram_by_query_takes_the_wheel_parameter(client):
    r = client.get("/v1/plots/stability-diagram?kx=0.5&ky=0.75&label=A&wheel_parameter=-0.5")
    assert r.status_code == 200, r.text
    assert "h_hat = hz / (n Iz) = -0.5" in r.text
    assert client.get("/v1/plots/stability-diagram?wheel_parameter=nan").status_code == 422


# --- stiff dampers and the damper input ranges --------------------------------------------------

def _finite_numbers(value):
    """Every number of a JSON document (floats and ints), for the checks that all are finite."""
    if isinstance(value, dict):
        for v in value.values():
            yield from _finite_numbers(v)
    elif isinstance(value, list):
        for v in value:
            yield from _finite_numbers(v)
    elif isinstance(value, (int, float)) and not isinstance(value, bool):
        yield value


STIFF = [{"kind": "spherical", "inertia_kg_m2": 5.0, "coefficient_n_m_s": c} for c in (1e5, 1e6, 1e9, 1e12)] + [
    {"kind": "rate", "coefficients_n_m_s": [c, c, c]} for c in (1e9, 1e12)]


@pytest.mark.parametrize("damper", STIFF, ids=lambda d: str(d.get("coefficient_n_m_s", d.get("coefficients_n_m_s"))))
def test_stiff_dampers_on_the_lagrange_design_are_asymptotically_stable(client, damper):
    """The issue's table: sphere c = 1e5 'not asymptotically stable', c >= 1e6 'unstable' (-4.2e-12 1/s), rate
    c >= 1e9 'neutral'. A damper dissipates: every mode of a Lagrange design decays, however stiff."""
    r = client.post("/v1/stability", json={**LAGRANGE, "damper": damper})
    assert r.status_code == 200, r.text
    j = r.json()
    assert j["verdict"] == "stable" and j["asymptotically_stable"] is True
    assert j["mode_verdicts"] == {"pitch": "stable", "roll_yaw": "stable"}
    assert j["slowest_decay_rate_1_s"] > 0.0
    cond = j["eigen_conditioning"]
    assert cond["slowest_decay_relative_accuracy"] < 1e-6
    assert 0.0 < cond["decay_threshold_1_s"] < j["slowest_decay_rate_1_s"]
    if damper["kind"] == "spherical":  # the locked sphere's 1 / c law: 7.06e-8 N m s / c for Jd = 5 kg m^2
        assert j["slowest_decay_rate_1_s"] * damper["coefficient_n_m_s"] == pytest.approx(7.0644152e-8, rel=1e-7)


def test_a_soft_damper_has_no_conditioning_entry(client):
    """Below the stiffness ratio numpy's eig answers as before, and the response is the one it was."""
    j = client.post("/v1/stability", json={**LAGRANGE, "damper": SPHERE}).json()
    assert "eigen_conditioning" not in j


def test_a_stiff_rate_damper_has_the_static_response_of_a_soft_one(client):
    """Static stiffness does not depend on damping: a 1e12 N m s rate damper read 'zero static stiffness'."""
    dist = [{"kind": "constant_body", "torque_n_m": [1e-6, 2e-6, 3e-6]}]
    answers = []
    for c in (1.0, 1e12):
        r = client.post("/v1/pointing-budget", json={**LAGRANGE, "disturbances": dist,
                                                     "damper": {"kind": "rate", "coefficients_n_m_s": [c, c, c]}})
        assert r.status_code == 200, r.text
        assert r.json()["total"]["bounded"] is True
        answers.append(r.json()["total"]["static_rad"])
    assert answers[1] == answers[0]
    r = client.post("/v1/pointing-budget", json={**LAGRANGE, "disturbances": dist, "damper": {
        "kind": "spherical", "inertia_kg_m2": 5.0, "coefficient_n_m_s": 1e12}})
    assert r.status_code == 200 and r.json()["total"]["bounded"] is True, r.text  # was "mode diverges"


def test_the_damper_curve_of_stiff_coefficients_is_smooth(client):
    r = client.post("/v1/design/damper", json={**LAGRANGE, "damper": {"kind": "spherical", "inertia_kg_m2": 5.0},
                                               "coefficient_range_n_m_s": [1e11, 1e12], "points": 21})
    assert r.status_code == 200, r.text
    curve = r.json()["curve"]
    c, sigma = np.array(curve["coefficient_n_m_s"]), np.array(curve["slowest_decay_rate_1_s"])
    assert np.all(np.diff(sigma) < 0.0)
    np.testing.assert_allclose(sigma * c, 7.0644152e-8, rtol=1e-7)  # the 1 / c asymptote, no rounding noise


SMALL = [0.01, 0.02, 0.025]
SMALL_BODY = {"inertia_kg_m2": SMALL, "orbit": {"altitude_km": 500.0}}
"""A cubesat-sized body: its relative coefficient ceiling, 1e15 n min(I) ~ 1.1e10 N m s, is below the schema's."""


def test_the_coefficient_ceiling_of_a_small_body_answers(client):
    (_, _), (_, c_hi) = _edges(SMALL)
    r = client.post("/v1/stability", json={**SMALL_BODY, "damper": {"kind": "spherical", "inertia_kg_m2": 1e-3,
                                                                    "coefficient_n_m_s": c_hi}})
    assert r.status_code == 200, r.text
    assert r.json()["asymptotically_stable"] is True


SUBNORMAL = {"kind": "spherical", "inertia_kg_m2": 5e-324, "coefficient_n_m_s": 1.0}
FIVE_ENDPOINTS = [("/v1/stability", {}), ("/v1/linear-model", {}),
                  ("/v1/simulate", {"model": "linear", "duration": {"orbits": 0.1}, "samples": 5}),
                  ("/v1/simulate", {"model": "nonlinear", "duration": {"orbits": 0.1}, "samples": 5}),
                  ("/v1/simulate/table", {"model": "linear", "duration": {"orbits": 0.1}, "samples": 5}),
                  ("/v1/equilibria", {})]


@pytest.mark.parametrize("path,extra", FIVE_ENDPOINTS, ids=[f"{p}{e.get('model', '')}" for p, e in FIVE_ENDPOINTS])
def test_a_subnormal_sphere_inertia_is_refused_naming_the_field(client, path, extra):
    r = client.post(path, json={**LAGRANGE, "damper": SUBNORMAL, **extra})
    assert r.status_code == 422, r.text
    err = r.json()["errors"][0]
    assert err["field"] == "damper.inertia_kg_m2"
    assert "inertia_kg_m2 must be within" in err["message"] and "found 4.94066e-324 kg m^2" in err["message"]
    assert "[1e-07, 250] kg m^2" in err["message"]  # 1e-9 min(I) .. max(I) of [100, 200, 250]


def _edges(moments=MOMENTS):
    """The accepted (Jd, c) ranges for a body at 500 km: the core's, relative to the body, within the schema's
    absolute ceiling MAX_DAMPER_N_M_S (1e12 N m s, the tighter one for a 100 kg m^2 body)."""
    i_min, i_max = float(min(moments)), float(max(moments))
    jd = (DAMPER_INERTIA_RANGE[0] * i_min, DAMPER_INERTIA_RANGE[1] * i_max)
    c = (DAMPER_COEFFICIENT_RANGE[0] * N * i_min, min(DAMPER_COEFFICIENT_RANGE[1] * N * i_min, MAX_DAMPER_N_M_S))
    return jd, c


@pytest.mark.parametrize("path,extra", [p for p in FIVE_ENDPOINTS if p[1].get("model") != "nonlinear"],
                         ids=lambda p: str(p))
def test_the_edges_of_the_damper_ranges_answer_with_finite_numbers(client, path, extra):
    (jd_lo, jd_hi), (c_lo, c_hi) = _edges()
    dampers = [{"kind": "spherical", "inertia_kg_m2": jd, "coefficient_n_m_s": c}
               for jd in (jd_lo, jd_hi) for c in (c_lo, c_hi)]
    dampers += [{"kind": "rate", "coefficients_n_m_s": [c, 0.0, c]} for c in (c_lo, c_hi)]
    if "simulate" in path:  # the linear propagator's matrix exponential: the stiffest edge is the model's own
        dampers = dampers[1:3] + dampers[4:5]
    for d in dampers:
        r = client.post(path, json={**LAGRANGE, "damper": d, **extra})
        assert r.status_code == 200, (d, r.text[:300])
        if path != "/v1/simulate/table":
            assert all(math.isfinite(v) for v in _finite_numbers(r.json())), d


@pytest.mark.parametrize("damper,field", [
    ({"kind": "spherical", "inertia_kg_m2": 250.0 * (1 + 1e-9), "coefficient_n_m_s": 1.0}, "damper.inertia_kg_m2"),
    ({"kind": "spherical", "inertia_kg_m2": 1e-7 * (1 - 1e-9), "coefficient_n_m_s": 1.0}, "damper.inertia_kg_m2"),
    ({"kind": "spherical", "inertia_kg_m2": 5.0, "coefficient_n_m_s": 1e-20}, "damper.coefficient_n_m_s"),
    ({"kind": "rate", "coefficients_n_m_s": [5e-324, 0.0, 0.0]}, "damper.coefficients_n_m_s"),
    ({"kind": "spherical", "inertia_kg_m2": 1e-3, "coefficient_n_m_s": _edges(SMALL)[1][1] * (1 + 1e-9)},
     "damper.coefficient_n_m_s"),
])
def test_just_outside_the_damper_ranges_is_refused(client, damper, field):
    body = SMALL_BODY if damper.get("inertia_kg_m2") == 1e-3 else LAGRANGE
    r = client.post("/v1/stability", json={**body, "damper": damper})
    assert r.status_code == 422, r.text
    err = r.json()["errors"][0]
    assert err["field"] == field and "expected" in err["message"] and "found" in err["message"]
    assert field.split(".")[1] in err["message"]


def test_an_undamped_sphere_and_a_zero_rate_coefficient_stay_allowed(client):
    for d in ({"kind": "spherical", "inertia_kg_m2": 5.0, "coefficient_n_m_s": 0.0},
              {"kind": "rate", "coefficients_n_m_s": [0.0, 0.0, 0.0]}):
        r = client.post("/v1/stability", json={**LAGRANGE, "damper": d})
        assert r.status_code == 200 and r.json()["asymptotically_stable"] is False, r.text


def test_a_nonlinear_run_of_the_stiffest_damper_is_refused_up_front_with_its_cost():
    """Inside the damper ranges the linear answers are exact (above); the nonlinear integration of a
    1e12 N m s sphere is a stiff ODE for the explicit integrator, and the cost estimate says so
    before any work starts (422 naming the work against the limit), never a 503 or a 500."""
    (jd_lo, _), (_, c_hi) = _edges()
    from .conftest import make_client

    with make_client() as c:
        r = c.post("/v1/simulate/table", json={**LAGRANGE, "model": "nonlinear", "duration": {"orbits": 0.1},
                                               "samples": 5,
                                               "damper": {"kind": "spherical", "inertia_kg_m2": jd_lo,
                                                          "coefficient_n_m_s": c_hi}})
    assert r.status_code == 422, r.text[:300]
    assert "integrator steps" in r.json()["detail"]
