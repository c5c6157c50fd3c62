"""POST /v1/pointing-budget and /v1/plots/pointing-budget: the web layer over core.pointing.budget."""

import math

import numpy as np
import pytest

from app.schemas.pointing_budget import POINTING_BUDGET_EXAMPLES
from core.disturbances import models as dist
from core.orbit import circular_orbit
from core.pointing.budget import pointing_budget

from .conftest import LAGRANGE

ROUNDING = 1e-12
"""JSON floats round-trip exactly (orjson shortest repr); the same core call gives the same numbers."""


@pytest.mark.parametrize("name", [
    k for k, v in sorted(POINTING_BUDGET_EXAMPLES.items())])
def test_every_example_runs(client, name):
    r = client.post("/v1/pointing-budget", json=POINTING_BUDGET_EXAMPLES[name]["value"])
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["total"]["bounded"] is True
    assert "superposition" in body["superposition"]
    r = client.post("/v1/plots/pointing-budget", json=POINTING_BUDGET_EXAMPLES[name]["value"])
    assert r.status_code == 200 and r.headers["content-type"] == "image/svg+xml"


def test_constant_pitch_torque_gives_the_static_angle(client):
    tz = 1e-7
    r = client.post("/v1/pointing-budget", json={**LAGRANGE, "disturbances": [
        {"kind": "constant_body", "name": "leak", "torque_n_m": [0.0, 0.0, tz]}]})
    assert r.status_code == 200, r.text
    src = r.json()["sources"][0]
    n = r.json()["mean_motion_rad_s"]
    assert src["name"] == "leak" and src["kind"] == "constant_body"
    assert src["peak_rad"][2] == pytest.approx(tz / (3 * n**2 * (200.0 - 100.0)), rel=1e-10)
    assert src["peak_deg"][2] == pytest.approx(math.degrees(src["peak_rad"][2]), rel=ROUNDING)
    assert src["harmonics"][0]["harmonic"] == 0


def test_response_matches_core(client):
    body = POINTING_BUDGET_EXAMPLES["smallsat_500km"]["value"]
    r = client.post("/v1/pointing-budget", json=body).json()
    orbit = circular_orbit(altitude_m=500e3)
    core = pointing_budget([100.0, 200.0, 250.0], orbit, [
        dist.aerodynamic_torque(density_kg_m3=1e-12, projected_areas_m2=[0.5, 1.0, 0.5], cp_offset_m=[0.05, 0.0, 0.02]),
        dist.magnetic_dipole_torque([0.0, 0.0, 0.05], inclination_rad=math.radians(97.4)),
        dist.igrf_magnetic_torque([0.02, 0.0, 0.0], inclination_rad=math.radians(97.4), epoch="2024-03-20T06:00"),
        dist.constant_torque([0.0, 0.0, 1e-7]),
    ])
    assert [s["name"] for s in r["sources"]] == ["drag", "electronics", "payload (IGRF)", "thruster leak"]
    for got, want in zip(r["sources"] + [r["total"]], core.sources + (core.total,), strict=True):
        np.testing.assert_allclose(got["peak_rad"], want.peak_rad, rtol=ROUNDING, atol=1e-300)
        np.testing.assert_allclose(got["rms_rad"], want.rms_rad, rtol=ROUNDING, atol=1e-300)


def test_resonance_is_reported_with_nulls(client):
    r = client.post("/v1/pointing-budget", json={
        "inertia_kg_m2": [150.0, 250.0, 300.0], "orbit": {"altitude_km": 500.0},
        "disturbances": [{"kind": "harmonic_body", "harmonic": 1, "cos_n_m": [0, 0, 1e-7], "sin_n_m": [0, 0, 0]}]})
    assert r.status_code == 200, r.text
    src = r.json()["sources"][0]
    assert src["bounded"] is False and src["resonant_mode"] == "pitch"
    assert src["peak_rad"] == [None, None, None] and src["max_angle_deg"] is None
    assert r.json()["total"]["bounded"] is False
    pic = client.post("/v1/plots/pointing-budget", json={
        "inertia_kg_m2": [150.0, 250.0, 300.0], "orbit": {"altitude_km": 500.0}, "format": "png",
        "disturbances": [{"kind": "harmonic_body", "harmonic": 1, "cos_n_m": [0, 0, 1e-7], "sin_n_m": [0, 0, 0]}]})
    assert pic.status_code == 200 and pic.content[:8] == b"\x89PNG\r\n\x1a\n"


def test_eccentric_orbit_adds_its_line(client):
    e = 1e-3
    r = client.post("/v1/pointing-budget", json={"inertia_kg_m2": [100.0, 200.0, 250.0],
                                                  "orbit": {"perigee_altitude_km": 500.0, "eccentricity": e}})
    (src,) = r.json()["sources"]
    assert src["name"] == "eccentricity"
    assert src["peak_rad"][2] == pytest.approx(2 * e / (3 * 0.4 - 1), rel=1e-10)


def test_nonlinear_check_beside_linear(client):
    torque = {"kind": "constant_lvlh", "torque_n_m": [5e-8, 0, 1e-7]}
    r = client.post("/v1/pointing-budget", json={**LAGRANGE, "rate_damping_n_m_s": [0.1, 0.2, 0.25],
                                                  "disturbances": [torque], "nonlinear_check": {"orbits": 2}})
    assert r.status_code == 200, r.text
    chk = r.json()["nonlinear_check"]
    assert chk["success"] and chk["damped"] and chk["window"] == "last orbit"
    np.testing.assert_allclose(chk["peak_rad"], chk["linear_peak_rad"], rtol=2e-3, atol=2e-3 * max(chk["peak_rad"]))


def test_msis_density_is_used(client):
    body = {**LAGRANGE, "disturbances": [{"kind": "aerodynamic", "atmosphere": {"f107_sfu": 150.0, "f107a_sfu": 150.0,
                                                                                 "ap": 3.0},
                                          "plates": [{"area_m2": 1.0, "normal": [0, 1, 0], "center_m": [0, 0, 0.1]}]}]}
    r = client.post("/v1/pointing-budget", json=body)
    assert r.status_code == 200, r.text
    tq = r.json()["sources"][0]["harmonics"][0]["torque_cos_n_m"]
    from core.disturbances.atmosphere import msis_density

    orbit = circular_orbit(altitude_m=500e3)
    rho = msis_density(500e3, f107_sfu=150.0, f107a_sfu=150.0, ap=3.0)
    v = orbit.mean_motion_rad_s * orbit.semi_major_axis_m
    # plate at z = 0.1 m, force -q Cd A y: torque (0.1 z) x (-F y) = (+0.1 F, 0, 0)
    assert tq[0] == pytest.approx(0.1 * 0.5 * rho * v * v * 2.2, rel=ROUNDING)


@pytest.mark.parametrize(("body", "field", "message"), [
    ({"disturbances": [{"kind": "aerodynamic", "projected_areas_m2": [1, 1, 1]}]}, "disturbances[0].aerodynamic",
     "give exactly one of density_kg_m3 and atmosphere"),
    ({"disturbances": [{"kind": "wind", "torque_n_m": [0, 0, 0]}]}, "disturbances[0]", "kind"),
    ({"disturbances": [{"kind": "harmonic_body", "harmonic": 40, "cos_n_m": [0, 0, 0], "sin_n_m": [0, 0, 0]}]},
     "disturbances[0].harmonic_body.harmonic", "31"),
    ({"rate_damping_n_m_s": [-1.0, 0.0, 0.0]}, "", "rate_damping_n_m_s must be >= 0 on every axis"),
])
def test_invalid_requests_are_422(client, body, field, message):
    r = client.post("/v1/pointing-budget", json={**LAGRANGE, **body})
    assert r.status_code == 422, r.text
    assert message in r.json()["detail"]
    if field:
        assert any((e["field"] or "").startswith(field) for e in r.json()["errors"]), r.json()["errors"]


def test_nonlinear_check_refuses_eccentric_orbit(client):
    r = client.post("/v1/pointing-budget", json={"inertia_kg_m2": [100.0, 200.0, 250.0],
                                                  "orbit": {"perigee_altitude_km": 500.0, "eccentricity": 0.01},
                                                  "nonlinear_check": {"orbits": 1}})
    assert r.status_code == 422
    assert "the nonlinear check is for circular orbits: expected eccentricity 0, found 0.01" in r.json()["detail"]


# --- the bar chart ------------------------------------------------------------------------------


def _budget():
    orbit = circular_orbit(altitude_m=500e3)
    return pointing_budget([100.0, 200.0, 250.0], orbit, [
        dist.constant_torque([1e-7, 0.0, 2e-7], name="offset"),
        dist.harmonic_torque(2, [0.0, 1e-7, 0.0], [0.0, 0.0, 1e-7], name="twice per orbit")])


def test_bar_heights_are_the_peak_angles():
    from matplotlib.patches import Rectangle

    from app.pictures.pointing_budget import AXIS_COLORS, pointing_budget_figure

    budget = _budget()
    fig = pointing_budget_figure(budget)
    bars = [p for p in fig.axes[0].patches if isinstance(p, Rectangle)]
    rows = list(budget.sources) + [budget.total]
    assert len(bars) == 3 * len(rows)
    for i in range(3):  # bars are drawn axis by axis, each over all rows
        heights = [bars[i * len(rows) + j].get_height() for j in range(len(rows))]
        np.testing.assert_allclose(heights, [r.peak_deg[i] for r in rows], rtol=ROUNDING)
        assert bars[i * len(rows)].get_facecolor()[:3] == pytest.approx(
            tuple(int(AXIS_COLORS[i][k:k + 2], 16) / 255 for k in (1, 3, 5)))
    labels = [t.get_text() for t in fig.axes[0].get_xticklabels()]
    assert labels == ["offset", "twice per orbit", "total"]


@pytest.mark.parametrize(("fmt", "width", "height"), [("png", 500, 300), ("svg", 700, 450)])
def test_chart_has_the_requested_size(client, fmt, width, height):
    import io
    import xml.etree.ElementTree as ET

    from matplotlib.image import imread

    r = client.post("/v1/plots/pointing-budget", json={**POINTING_BUDGET_EXAMPLES["smallsat_500km"]["value"],
                                                       "format": fmt, "width_px": width, "height_px": height})
    assert r.status_code == 200, r.text
    if fmt == "png":
        assert r.headers["content-type"] == "image/png"
        assert imread(io.BytesIO(r.content), format="png").shape[:2] == (height, width)
    else:
        root = ET.fromstring(r.content)
        assert (root.attrib["width"], root.attrib["height"]) == (f"{width}px", f"{height}px")


def test_nonlinear_check_that_stops_comes_back_as_data(client):
    torque = {"kind": "constant_body", "torque_n_m": [1.0, 1.0, 1.0]}
    r = client.post("/v1/pointing-budget", json={**LAGRANGE, "nonlinear_check": {"orbits": 1},
                                                  "disturbances": [torque]})
    assert r.status_code == 200, r.text
    chk = r.json()["nonlinear_check"]
    assert chk["success"] is False and chk["peak_rad"] == [None, None, None]
    assert chk["message"].startswith("stopped: ") and "(at most 2000 steps per orbit)" in chk["message"]


# --- body_axes given ----------------------------------------------------------------------------

from core.attitude.frames import dcm_from_quaternion  # noqa: E402
from core.body.inertia import principal_axes  # noqa: E402

TURN = dcm_from_quaternion(np.array([0.9, 0.25, -0.3, 0.2]))
TENSOR = (TURN.T @ np.diag([100.0, 200.0, 250.0]) @ TURN).tolist()
D = principal_axes(TENSOR).dcm_body_from_given
GIVEN = [{"kind": "constant_body", "torque_n_m": [2e-7, -1e-7, 3e-7]},
         {"kind": "harmonic_body", "harmonic": 2, "cos_n_m": [1e-7, 0.0, 0.0], "sin_n_m": [0.0, 2e-7, 1e-7]},
         {"kind": "magnetic_dipole", "dipole_a_m2": [0.1, -0.2, 0.3], "inclination_deg": 50.0}]
BUDGET_ROUNDING = 1e-9
"""Relative agreement of a budget computed from turned inputs and one turned after: the same linear solves
on vectors turned before or after (~1e-15), then a bounded peak search to xatol 1e-12 of the period."""


def turned(item):
    turn = lambda v: (D @ np.asarray(v)).tolist()  # noqa: E731
    out = dict(item)
    for key in ("torque_n_m", "cos_n_m", "sin_n_m", "dipole_a_m2"):
        if key in out:
            out[key] = turn(out[key])
    return out


def test_pointing_budget_given_is_the_principal_budget_in_given_axes(client):
    orbit = {"altitude_km": 600.0}
    g = client.post("/v1/pointing-budget", json={"inertia_kg_m2": TENSOR, "orbit": orbit, "body_axes": "given",
                                                 "disturbances": GIVEN, "rate_damping_n_m_s": [0.01, 0.01, 0.01]})
    p = client.post("/v1/pointing-budget", json={"inertia_kg_m2": TENSOR, "orbit": orbit, "disturbances":
                                                 [turned(x) for x in GIVEN], "rate_damping_n_m_s": [0.01, 0.01, 0.01]})
    assert g.status_code == 200 and p.status_code == 200, (g.text, p.text)
    g, p = g.json(), p.json()
    assert (g["vectors_in"], p["vectors_in"]) == ("given", "principal")
    for sg, sp in zip(g["sources"] + [g["total"]], p["sources"] + [p["total"]], strict=True):
        for hg, hp in zip(sg["harmonics"], sp["harmonics"], strict=True):
            for key in ("torque_cos_n_m", "torque_sin_n_m", "cos_rad", "sin_rad"):
                scale = max(np.max(np.abs(hp[key])), 1e-300)
                np.testing.assert_allclose(hg[key], np.asarray(hp[key]) @ D, rtol=0, atol=BUDGET_ROUNDING * scale)
        assert sg["max_angle_rad"] == pytest.approx(sp["max_angle_rad"], rel=BUDGET_ROUNDING)
    # the check can fail: the given vectors read as principal ones give another budget
    wrong = client.post("/v1/pointing-budget", json={"inertia_kg_m2": TENSOR, "orbit": orbit, "disturbances": GIVEN,
                                                     "rate_damping_n_m_s": [0.01, 0.01, 0.01]}).json()
    assert abs(wrong["total"]["max_angle_rad"] - p["total"]["max_angle_rad"]) > 1e-3 * p["total"]["max_angle_rad"]


def test_pointing_budget_given_peaks_are_of_the_turned_angles(client):
    """The per-axis peak of the given axes' angles is the max over an orbit of |D^T alpha_P(t)|_i."""
    body = {"inertia_kg_m2": TENSOR, "orbit": {"altitude_km": 600.0}, "disturbances": GIVEN[1:2]}
    g = client.post("/v1/pointing-budget", json={**body, "body_axes": "given"}).json()
    p = client.post("/v1/pointing-budget", json={**body, "disturbances": [turned(GIVEN[1])]}).json()
    h = p["total"]["harmonics"]
    t = np.linspace(0.0, 2.0 * np.pi, 20001)
    alpha_p = sum(np.outer(np.cos(x["harmonic"] * t), x["cos_rad"]) + np.outer(np.sin(x["harmonic"] * t), x["sin_rad"])
                  for x in h)
    np.testing.assert_allclose(g["total"]["peak_rad"], np.max(np.abs(alpha_p @ D), axis=0), rtol=1e-6)


def test_pointing_budget_given_refuses_the_nonlinear_check(client):
    r = client.post("/v1/pointing-budget", json={"inertia_kg_m2": TENSOR, "orbit": {"altitude_km": 600.0},
                                                 "body_axes": "given", "disturbances": GIVEN[:1],
                                                 "nonlinear_check": {"orbits": 2}})
    assert r.status_code == 422, r.text
    assert "expected body_axes principal with nonlinear_check, found body_axes given" in r.json()["detail"]


# --- the atmosphere's and the IGRF's inputs -----------------------------------------------------------

PLATE = [{"area_m2": 1.0, "normal": [0, 1, 0], "center_m": [0, 0, 0.1]}]


def _with_atmosphere(**atmosphere):
    return {**LAGRANGE, "disturbances": [{"kind": "aerodynamic", "atmosphere": atmosphere, "plates": PLATE}]}


@pytest.mark.parametrize("date", ["", "NaT", "100", "now", "today", "2010"])
def test_an_nrlmsis_date_that_names_no_fixed_time_is_422(client, date):
    r = client.post("/v1/pointing-budget", json=_with_atmosphere(date=date))
    assert r.status_code == 422, r.text
    [error] = r.json()["errors"]
    assert error["field"] == "disturbances[0].aerodynamic.atmosphere.date"
    assert error["message"].startswith("expected an ISO 8601 date-time such as '2010-01-01T12:00'"), error


def test_the_spec_states_the_bounds_nrlmsis_is_valid_for(client):
    from core.disturbances.atmosphere import AP_RANGE, F107_RANGE_SFU, F107A_RANGE_SFU

    spec = client.get("/openapi.json").json()["components"]["schemas"]["AtmosphereIn"]["properties"]
    for name, (lo, hi) in {"f107_sfu": F107_RANGE_SFU, "f107a_sfu": F107A_RANGE_SFU, "ap": AP_RANGE}.items():
        assert (spec[name]["minimum"], spec[name]["maximum"]) == (lo, hi), name


@pytest.mark.parametrize("altitude_km", [150.0, 500.0, 1000.0])
def test_the_bounds_of_the_atmosphere_answer_200_with_finite_numbers(client, altitude_km):
    """Every corner of the (F10.7, F10.7a, Ap) box the spec states: 200, all finite
    (the old maximum F10.7 = 1000 answered 422 'found nan')."""
    from core.disturbances.atmosphere import AP_RANGE, F107_RANGE_SFU, F107A_RANGE_SFU

    for f107 in F107_RANGE_SFU:
        for f107a in F107A_RANGE_SFU:
            for ap in AP_RANGE:
                body = {**_with_atmosphere(f107_sfu=f107, f107a_sfu=f107a, ap=ap, date="2010-07-01T00:00Z"),
                        "orbit": {"altitude_km": altitude_km}}
                r = client.post("/v1/pointing-budget", json=body)
                assert r.status_code == 200, (f107, f107a, ap, r.text)
                torque = r.json()["sources"][0]["harmonics"][0]["torque_cos_n_m"]
                assert all(math.isfinite(v) for v in torque) and torque[0] > 0, torque
    over = client.post("/v1/pointing-budget", json=_with_atmosphere(f107_sfu=F107_RANGE_SFU[1] + 1))
    assert over.status_code == 422 and over.json()["errors"][0]["field"].endswith("atmosphere.f107_sfu")


@pytest.mark.parametrize("epoch", ["now", "today", ""])
def test_an_igrf_epoch_that_is_not_a_fixed_time_is_422(client, epoch):
    body = {**LAGRANGE, "disturbances": [{"kind": "magnetic_dipole", "dipole_a_m2": [0.0, 0.0, 0.05],
                                          "inclination_deg": 97.4, "field": "igrf", "epoch": epoch}]}
    r = client.post("/v1/pointing-budget", json=body)
    assert r.status_code == 422, r.text
    [error] = r.json()["errors"]
    assert error["field"] == "disturbances[0].magnetic_dipole.epoch"
    assert error["message"].startswith("expected an ISO 8601 date-time such as '2020-01-01T00:00'"), error
