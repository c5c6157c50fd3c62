"""/v1/eccentric/*, /v1/plots/eccentric-stability-chart and /v1/linear-model on eccentric orbits over HTTP
(in-process)."""

import math

import numpy as np
import pytest

from app.schemas.eccentric import CHART_EXAMPLES, LINEAR_MODEL_EXAMPLES, PITCH_EXAMPLES, EccentricLinearModelOut
from core.eccentric import chart as ec
from core.eccentric import librations as el
from core.eccentric import pitch as ep

from .conftest import make_client

ORBIT = {"eccentricity": 0.05, "perigee_altitude_km": 500.0}
DETUNED = [100.0, 300.0, 350.0]
"""Lagrange region, Kz = 4/7: stable periodic libration on the e = 0.05 orbit (three-axis too)."""


@pytest.fixture(scope="module")
def client():
    ec.warm_up()
    with make_client() as c:
        yield c


def _pitch(client, **body):
    return client.post("/v1/eccentric/pitch-libration", json=body)


@pytest.mark.parametrize("name", sorted(PITCH_EXAMPLES))
def test_pitch_examples_run(client, name):
    r = client.post("/v1/eccentric/pitch-libration", json=PITCH_EXAMPLES[name]["value"])
    assert r.status_code == 200, r.text
    assert r.json()["found"] is True


@pytest.mark.parametrize("name", sorted(CHART_EXAMPLES))
def test_chart_examples_run(client, name):
    r = client.post("/v1/eccentric/stability-chart", json=CHART_EXAMPLES[name]["value"])
    assert r.status_code == 200, r.text
    want = CHART_EXAMPLES[name]["value"].get("format", "json")
    assert r.headers["content-type"].startswith({"json": "application/json", "svg": "image/svg+xml"}[want])


def test_pitch_libration_of_a_design_three_axis(client):
    r = _pitch(client, inertia_kg_m2=DETUNED, orbit=ORBIT, three_axis=True, samples=721)
    assert r.status_code == 200, r.text
    body = r.json()
    core = ep.periodic_pitch_for_moments(DETUNED, 0.05, three_axis=True)
    assert body["found"] and body["stable"] is True
    assert body["amplitude_rad"] == pytest.approx(core.amplitude_rad, rel=1e-12)
    assert body["kz"] == pytest.approx(4.0 / 7.0, rel=1e-15)
    assert len(body["floquet_multipliers"]) == 2 and len(body["three_axis"]["floquet_multipliers"]) == 6
    assert all(abs(math.hypot(z["re"], z["im"]) - 1.0) <= body["multiplier_tol"]
               for z in body["three_axis"]["floquet_multipliers"])
    assert body["three_axis"]["loses_stability"] is None
    s = body["series"]
    assert len(s["time_s"]) == 721 and s["alpha_z_rad"][0] == 0.0
    assert abs(s["alpha_z_rad"][-1]) <= 1e-10  # one orbit later: back at the start
    assert s["time_s"][-1] == pytest.approx(body["orbit"]["period_s"], rel=1e-12)
    assert s["time_s"][360] == pytest.approx(body["orbit"]["period_s"] / 2, rel=1e-12)  # apogee at half a period
    assert max(abs(a) for a in s["alpha_z_rad"]) == pytest.approx(body["amplitude_rad"], rel=1e-4)
    assert body["units"]["alpha_dot_z_rad_s"] == "rad/s"


def test_kz_alone_and_the_resonance(client):
    body = _pitch(client, kz=0.5, orbit={"eccentricity": 0.001, "perigee_altitude_km": 500.0}).json()
    assert body["found"] and body["inertia"] is None and body["three_axis"] is None
    assert body["amplitude_rad"] == pytest.approx(2 * 0.001 / 0.5, rel=1e-3)  # 2 e / (3 Kz - 1)
    body = _pitch(client, kz=1.0 / 3.0, orbit=ORBIT).json()
    assert body["found"] is False and body["series"] is None and body["stable"] is None
    assert "resonance 3 Kz = 1" in body["branch"]


def test_circular_orbit_gives_the_nominal_attitude(client):
    body = _pitch(client, kz=0.5, orbit={"altitude_km": 500.0}).json()
    assert body["found"] and body["amplitude_rad"] == 0.0 and body["pitch_neutral"] is False
    exact = np.exp(2j * math.pi * math.sqrt(1.5))
    assert body["floquet_multipliers"][1]["re"] == pytest.approx(exact.real, abs=1e-11)


LAGRANGE = [100.0, 200.0, 250.0]
"""Kz = 0.4, just above the resonance 3 Kz = 1: the branch from the circular orbit folds before e = 0.05."""


def test_past_the_fold_the_answer_lists_the_other_librations_in_words(client):
    body = _pitch(client, inertia_kg_m2=LAGRANGE, orbit=ORBIT, samples=3).json()
    assert body["found"] is False and body["series"] is None  # the continued branch's fields as before
    sols = body["periodic_solutions"]
    core = el.odd_librations(0.4, 0.05)
    assert len(sols) == len(core.librations) >= 1
    assert not any(x["continued_from_circular"] for x in sols)
    assert body["alpha_dot_z0_rad_s"] is None
    for x, lib in zip(sols, core.librations, strict=True):
        assert x["alpha_z_prime0"] == lib.alpha_dot0 and x["amplitude_rad"] == lib.amplitude_rad
        assert x["stable"] is lib.stable and len(x["floquet_multipliers"]) == 2
        assert x["periodicity_error_rad"] <= 1e-10
    assert body["summary"] == core.summary()
    assert body["summary"].startswith("1 odd periodic libration at Kz = 0.4, e = 0.05: stable of amplitude 44.3 deg.")
    assert "does not reach e = 0.05 (past its fold): the libration above is another branch." in body["summary"]
    search = body["periodic_search"]
    assert search["scan_points"] == el.SCAN_POINTS and search["half_orbit_integrations"] <= 300
    assert search["alpha_z_prime0_range"][0] < sols[0]["alpha_z_prime0"] < search["alpha_z_prime0_range"][1]


def test_the_continued_branch_is_among_the_periodic_solutions_and_flagged(client):
    body = _pitch(client, inertia_kg_m2=DETUNED, orbit=ORBIT, three_axis=True, samples=3).json()
    flagged = [x for x in body["periodic_solutions"] if x["continued_from_circular"]]
    assert body["found"] and len(flagged) == 1
    (x,) = flagged
    assert x["alpha_z_prime0"] == pytest.approx(body["alpha_z_prime0"], abs=1e-12)
    assert x["alpha_dot_z0_rad_s"] == pytest.approx(body["alpha_dot_z0_rad_s"], rel=1e-12)
    assert x["amplitude_rad"] == pytest.approx(body["amplitude_rad"], rel=1e-12)
    assert x["stable"] is True and "the branch continued from the circular orbit" in body["summary"]


def test_no_libration_in_range_is_said(client):
    body = _pitch(client, kz=0.5, orbit={"eccentricity": 0.6, "perigee_altitude_km": 500.0}).json()
    assert body["found"] is False and body["periodic_solutions"] == []
    assert body["summary"].startswith("No odd periodic librations at Kz = 0.5, e = 0.6 with alpha_z'(0) in [")


@pytest.mark.parametrize("body, message", [
    ({"orbit": ORBIT}, "give inertia_kg_m2 or kz, exactly one of them"),
    ({"kz": 0.5, "inertia_kg_m2": DETUNED, "orbit": ORBIT}, "give inertia_kg_m2 or kz, exactly one of them"),
    ({"kz": 0.5, "orbit": ORBIT, "three_axis": True}, "three_axis needs inertia_kg_m2"),
    ({"kz": 1.5, "orbit": ORBIT}, "kz: must be <= 1, found 1.5"),
])
def test_pitch_refusals(client, body, message):
    r = _pitch(client, **body)
    assert r.status_code == 422
    assert message in r.json()["detail"]


def test_simulate_started_on_the_periodic_solution_stays_on_it(client):
    """/v1/simulate (nonlinear, eccentric), 10 orbits, sampled every half orbit: perigee and apogee
    are where the odd solution crosses alpha_z = 0, so every sample has |alpha_z| <= 1e-9 rad; denser
    samples never exceed the amplitude."""
    body = _pitch(client, inertia_kg_m2=DETUNED, orbit=ORBIT).json()
    sim = {"inertia_kg_m2": DETUNED, "orbit": ORBIT, "duration": {"orbits": 10},
           "initial": {"alpha_rad": [0.0, 0.0, 0.0], "alpha_dot_rad_s": [0.0, 0.0, body["alpha_dot_z0_rad_s"]]}}
    r = client.post("/v1/simulate", json={**sim, "samples": 21})
    assert r.status_code == 200, r.text
    assert max(abs(a) for a in r.json()["series"]["alpha_z_rad"]) <= 1e-9
    dense = client.post("/v1/simulate", json={**sim, "samples": 4001}).json()["series"]["alpha_z_rad"]
    assert max(abs(a) for a in dense) <= body["amplitude_rad"] * (1 + 1e-8)
    assert max(abs(a) for a in dense) >= body["amplitude_rad"] * (1 - 1e-3)


def test_chart_json_columns_and_structure(client):
    """One point of each kind: below the resonance (stable), in the Kz = 1/12 tongue (unstable),
    past the fold above 3 Kz = 1 (not found)."""
    req = {"kz": {"min": 1.0 / 12.0, "max": 0.5, "num": 3}, "eccentricity": {"min": 0.0, "max": 0.2, "num": 3}}
    r = client.post("/v1/eccentric/stability-chart", json=req)
    assert r.status_code == 200, r.text
    g = r.json()["grid"]
    assert len(g["kz"]) == 3 and len(g["found"]) == 3 and len(g["found"][0]) == 3
    # rows e = 0, 0.1, 0.2; columns Kz = 1/12, 7/24, 1/2
    assert g["found"] == [[True, True, True], [True, True, False], [True, True, False]]
    assert g["stable_pitch"][1][0] is False and g["stable_pitch"][1][1] is True
    assert g["amplitude_rad"][1][2] is None and g["stable_roll_yaw"] is None
    assert r.json()["resonances"]["three_kz_one"] == pytest.approx(1.0 / 3.0)


def test_chart_one_eccentricity_cut_is_the_row_of_the_full_grid(client):
    """A cut at one eccentricity (num = 1, min = max) answers the same row as a grid holding it."""
    kz = {"min": 1.0 / 12.0, "max": 0.5, "num": 3}
    cut = client.post("/v1/eccentric/stability-chart", json={"kz": kz,
                                                             "eccentricity": {"min": 0.1, "max": 0.1, "num": 1}})
    full = client.post("/v1/eccentric/stability-chart", json={"kz": kz,
                                                              "eccentricity": {"min": 0.0, "max": 0.2, "num": 3}})
    assert cut.status_code == 200, cut.text
    g, f = cut.json()["grid"], full.json()["grid"]
    assert g["eccentricity"] == [0.1]
    assert g["found"] == [f["found"][1]] and g["stable_pitch"] == [f["stable_pitch"][1]]
    row, full_row = g["amplitude_rad"][0], f["amplitude_rad"][1]
    assert [a is None for a in row] == [a is None for a in full_row]
    # the same continuation to the same point: equal but for the rounding of a different path of steps
    assert [a for a in row if a is not None] == pytest.approx([a for a in full_row if a is not None], rel=1e-9)
    picture = client.post("/v1/eccentric/stability-chart", json={"kz": kz, "format": "svg",
                                                                 "eccentricity": {"min": 0.1, "max": 0.1, "num": 1}})
    assert picture.status_code == 200 and picture.headers["content-type"].startswith("image/svg+xml")
    r = client.post("/v1/eccentric/stability-chart", json={"kz": kz, "eccentricity": {"min": 0.1, "num": 1}})
    assert r.status_code == 422 and "with num = 1 the one value is min, so max must equal it" in r.json()["detail"]


def test_chart_three_axis_needs_exactly_one_ratio(client):
    req = {"kz": {"min": 0.1, "max": 0.9, "num": 3}, "eccentricity": {"min": 0.0, "max": 0.1, "num": 2}}
    r = client.post("/v1/eccentric/stability-chart", json={**req, "three_axis": {"kx": 0.1, "ky": 0.2}})
    assert r.status_code == 422 and "give kx or ky, exactly one of them" in r.json()["detail"]
    g = client.post("/v1/eccentric/stability-chart", json={**req, "three_axis": {"ky": 0.95}}).json()["grid"]
    assert len(g["kx"]) == 3 and g["ky"] == [0.95] * 3 and len(g["stable_roll_yaw"]) == 2


def test_chart_pictures_are_deterministic_and_negotiated(client):
    req = {"kz": {"min": 0.0, "max": 1.0, "num": 11}, "eccentricity": {"min": 0.0, "max": 0.3, "num": 4}}
    a = client.post("/v1/eccentric/stability-chart", json={**req, "format": "svg"})
    b = client.post("/v1/eccentric/stability-chart", json={**req, "format": "svg"})
    assert a.status_code == 200 and a.content == b.content and b"<svg" in a.content
    png = client.post("/v1/eccentric/stability-chart", json=req, headers={"Accept": "image/png"})
    assert png.headers["content-type"] == "image/png" and png.content[:8] == b"\x89PNG\r\n\x1a\n"


def test_chart_plot_draws_what_the_body_format_draws(client):
    """POST /v1/plots/eccentric-stability-chart: the same body, the same picture; format json is refused there."""
    req = {"kz": {"min": 0.0, "max": 1.0, "num": 11}, "eccentricity": {"min": 0.0, "max": 0.3, "num": 4}}
    svg = client.post("/v1/plots/eccentric-stability-chart", json=req)  # SVG by default
    assert svg.status_code == 200 and svg.headers["content-type"].startswith("image/svg+xml")
    assert svg.content == client.post("/v1/eccentric/stability-chart", json={**req, "format": "svg"}).content
    png = client.post("/v1/plots/eccentric-stability-chart", json={**req, "format": "png"})
    assert png.headers["content-type"] == "image/png" and png.content[:8] == b"\x89PNG\r\n\x1a\n"
    r = client.post("/v1/plots/eccentric-stability-chart", json={**req, "format": "json"})
    assert r.status_code == 422 and r.json()["errors"][0]["field"] == "format"
    with make_client(max_map_points=10) as c:
        r = c.post("/v1/plots/eccentric-stability-chart", json=req)
        assert r.status_code == 422 and "the chart has 44 points; the limit is 10" in r.json()["detail"]


def test_chart_cost_limits():
    with make_client(max_map_points=10) as c:
        r = c.post("/v1/eccentric/stability-chart",
                   json={"kz": {"min": 0.0, "max": 1.0, "num": 4}, "eccentricity": {"min": 0.0, "max": 0.3, "num": 3}})
        assert r.status_code == 422
        assert "the chart has 12 points; the limit is 10 (GG_MAX_MAP_POINTS)" in r.json()["detail"]
    with make_client(max_integrator_steps=5_000) as c:
        r = c.post("/v1/eccentric/stability-chart",
                   json={"kz": {"min": 0.0, "max": 1.0, "num": 4}, "eccentricity": {"min": 0.0, "max": 0.3, "num": 3}})
        assert r.status_code == 422 and "(GG_MAX_INTEGRATOR_STEPS)" in r.json()["detail"]


def test_simulate_linear_on_an_eccentric_orbit_follows_the_nonlinear_model(client):
    """model linear on an eccentric orbit: linearised about the periodic libration. Started 1e-4 rad
    off it, the nonlinear and linear histories agree to ~eps^2 (here within 1e-6 rad over 3 orbits)."""
    pitch = _pitch(client, inertia_kg_m2=DETUNED, orbit=ORBIT).json()
    body = {"inertia_kg_m2": DETUNED, "orbit": ORBIT, "duration": {"orbits": 3}, "samples": 301,
            "initial": {"alpha_rad": [1e-4, -1e-4, 1e-4], "alpha_dot_rad_s": [0.0, 0.0, pitch["alpha_dot_z0_rad_s"]]}}
    lin = client.post("/v1/simulate", json={**body, "model": "linear"})
    assert lin.status_code == 200, lin.text
    non = client.post("/v1/simulate", json=body).json()["series"]
    lin = lin.json()["series"]
    for name in ("alpha_x_rad", "alpha_y_rad", "alpha_z_rad"):
        assert np.max(np.abs(np.subtract(lin[name], non[name]))) <= 1e-6, name


def test_linear_model_on_an_eccentric_orbit(client):
    r = client.post("/v1/linear-model", json={"inertia_kg_m2": DETUNED, "orbit": ORBIT})
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["model"] == "eccentric_periodic_pitch" and body["stable"] is True
    a = np.array(body["state_matrices"])
    assert a.shape == (13, 6, 6) and len(body["floquet_multipliers"]) == 6
    np.testing.assert_allclose(a[0], a[-1], atol=1e-10)  # periodic over one orbit
    r = client.post("/v1/linear-model", json={"inertia_kg_m2": DETUNED, "orbit": ORBIT, "model": "torque_free"})
    assert r.status_code == 422 and "expected model gravity_gradient, found 'torque_free'" in r.json()["detail"]


def test_eccentric_linear_model_is_the_linear_model_answer_declared():
    """POST /v1/eccentric/linear-model answers what /v1/linear-model answers on an eccentric orbit, and that
    answer validates as the declared EccentricLinearModelOut."""
    with make_client() as client:
        body = LINEAR_MODEL_EXAMPLES["lagrange_e005"]["value"]
        r = client.post("/v1/eccentric/linear-model", json=body)
        assert r.status_code == 200, r.text
        assert r.json() == client.post("/v1/linear-model", json=body).json()
        assert EccentricLinearModelOut.model_validate(r.json()).model_dump(mode="json") == r.json()
        circular = client.post("/v1/eccentric/linear-model", json={**body, "orbit": {"altitude_km": 500.0}})
        assert circular.status_code == 200 and circular.json()["orbit"]["eccentricity"] == 0.0
        np.testing.assert_allclose(circular.json()["reference_alpha_z_rad"], 0.0, atol=1e-12)  # alpha_z = 0
        r = client.post("/v1/eccentric/linear-model", json={**body, "wheel_momentum_n_m_s": [0.0, 0.0, 0.05]})
        assert r.status_code == 422
        err = r.json()["errors"][0]
        assert err["field"] == "wheel_momentum_n_m_s"
        assert "has no wheel or damper: expected no wheel_momentum_n_m_s, found one" in err["message"]


def test_chart_default_grid_covers_the_pitch_stable_part_finer_at_the_tongues(client):
    """kz absent: 41 columns tiling (0, 1] (Kz > 0, where pitch can be stable), cells at most half as wide about
    the tongue at Kz = 1/12 and the resonance as elsewhere; e absent: 26 rows from 0 to 0.5."""
    r = client.post("/v1/eccentric/stability-chart", json={"eccentricity": {"min": 0.0, "max": 0.1, "num": 2}})
    assert r.status_code == 200, r.text
    kz = np.array(r.json()["grid"]["kz"])
    assert kz.size == 41 and np.all(kz > 0.0) and kz[-1] < 1.0 and np.all(np.diff(kz) > 0.0)
    assert kz[0] < 0.01 and kz[-1] > 0.98  # the whole of (0, 1]
    width = np.diff(kz)
    near = (np.abs(kz[1:] - 1.0 / 12.0) < 0.05) | (np.abs(kz[1:] - 0.35) < 0.05)
    assert width[near].max() <= 0.5 * (1 + 1e-9) * width[(kz[:-1] > 0.45) & (kz[1:] < 0.7)].min()
    assert "design" not in r.json()
    r = client.post("/v1/eccentric/stability-chart", json={"kz": {"min": 0.2, "max": 0.3, "num": 2}})
    assert r.json()["grid"]["eccentricity"] == pytest.approx(np.linspace(0.0, 0.5, 26).tolist(), abs=1e-15)


@pytest.mark.parametrize("design", [
    {"kz": 0.4, "eccentricity": 0.05, "label": "Lagrange design"},
    {"inertia_kg_m2": LAGRANGE, "orbit": ORBIT, "label": "Lagrange design"},
])
def test_chart_marks_the_design(client, design):
    grid = {"kz": {"min": 0.2, "max": 0.6, "num": 5}, "eccentricity": {"min": 0.0, "max": 0.1, "num": 3}}
    plain = client.post("/v1/plots/eccentric-stability-chart", json=grid)
    marked = client.post("/v1/plots/eccentric-stability-chart", json={**grid, "design": design})
    assert marked.status_code == 200, marked.text
    label = "Lagrange design: Kz = 0.4, e = 0.05"
    assert label in marked.text and label not in plain.text  # matplotlib keeps each text as an SVG comment
    assert marked.text.count('clip-path="url(#') > plain.text.count('clip-path="url(#')  # the star, in the axes
    body = client.post("/v1/eccentric/stability-chart", json={**grid, "design": design}).json()
    assert body["design"]["kz"] == pytest.approx(0.4, abs=1e-15) and body["design"]["inside"] is True
    away = {"kz": 0.9} if "kz" in design else {"inertia_kg_m2": [100.0, 120.0, 200.0]}  # Kz = 0.9, 0.1
    outside = client.post("/v1/plots/eccentric-stability-chart", json={**grid, "design": {**design, **away}})
    assert "(outside the chart)" in outside.text


def test_chart_design_refusals(client):
    grid = {"kz": {"min": 0.2, "max": 0.6, "num": 5}, "eccentricity": {"min": 0.0, "max": 0.1, "num": 3}}
    r = client.post("/v1/eccentric/stability-chart", json={**grid, "design": {"kz": 0.4}})
    assert r.status_code == 422 and "give eccentricity or orbit, exactly one of them" in r.json()["detail"]
    r = client.post("/v1/eccentric/stability-chart",
                    json={**grid, "design": {"kz": 0.4, "inertia_kg_m2": LAGRANGE, "eccentricity": 0.05}})
    assert r.status_code == 422 and "give kz or inertia_kg_m2, exactly one of them" in r.json()["detail"]


def test_chart_tongue_edges_drawn_on_the_default_grid_or_when_asked(client):
    grid = {"kz": {"min": 0.05, "max": 0.12, "num": 8}, "eccentricity": {"min": 0.0, "max": 0.1, "num": 5}}
    plain = client.post("/v1/plots/eccentric-stability-chart", json=grid).text
    edges = client.post("/v1/plots/eccentric-stability-chart", json={**grid, "tongue_edges": True}).text
    label = "stability edge |tr M| = 2 (interpolated)"
    assert label not in plain and label in edges
    default = client.post("/v1/plots/eccentric-stability-chart",
                          json={"eccentricity": {"min": 0.0, "max": 0.1, "num": 3}}).text
    assert label in default
