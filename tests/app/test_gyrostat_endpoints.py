"""POST /v1/equilibria and POST /v1/design/damper (issue 15)."""

import numpy as np
import pytest

from app.schemas.gyrostat import DAMPER_EXAMPLES, EQUILIBRIA_EXAMPLES
from core.attitude.frames import dcm_from_quaternion
from core.gyrostat.damper_tuning import rate_damper_design, tune_damper
from core.orbit import circular_orbit

from .conftest import LAGRANGE


def _dcm(q):
    return tuple((np.round(dcm_from_quaternion(np.asarray(q)), 9) + 0.0).ravel())  # + 0.0: -0.0 == 0.0


@pytest.mark.parametrize("inertia", [[100.0, 200.0, 250.0],
                                     [[200.0, 20.0, 0.0], [20.0, 120.0, 0.0], [0.0, 0.0, 250.0]]])
def test_equilibria_without_wheel_agree_with_orientations(client, inertia):
    body = {"inertia_kg_m2": inertia, "orbit": {"altitude_km": 500.0}}
    r = client.post("/v1/equilibria", json=body)
    assert r.status_code == 200, r.text
    eq = r.json()
    assert eq["count"] == 24 and eq["paths_tracked"] == 64 and eq["complete"]
    o = client.post("/v1/orientations", json=body).json()
    expected = {_dcm(a["quaternion_given_from_lvlh"]): opt["verdict"]
                for opt in o["options"] for a in opt["assignments"]}
    found = {_dcm(e["quaternion_given_from_lvlh"]): e["verdict"] for e in eq["equilibria"]}
    assert found == expected
    assert sum(e["nominal"] for e in eq["equilibria"]) == 1


ISSUE_WHEELS = [(0.22135668561783722 * (1 + 1e-9), 16), (0.664070061440547 * (1 + 1e-9), 12)]
"""Wheels within ~1e-8 (relative) of the pitchforks at hz = 4 n (Iz - Iy) and 4 n (Iz - Ix) of [100, 200, 250]:
the answer once had 15 and 11, complete, none singular."""


@pytest.mark.parametrize("hz, count", ISSUE_WHEELS)
def test_equilibria_beside_a_bifurcation_are_all_there_and_flagged(client, hz, count):
    body = {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0},
            "wheel_momentum_n_m_s": [0.0, 0.0, hz]}
    r = client.post("/v1/equilibria", json=body)
    assert r.status_code == 200, r.text
    eq = r.json()
    assert eq["count"] == count and eq["complete"] and len(eq["equilibria"]) == count
    assert eq["count"] + eq["complex_solutions"] == eq["paths_converged"] == 24
    singular = [e for e in eq["equilibria"] if e["singular"]]
    assert len(singular) == 6 and all(e["jacobian_smallest_singular_value"] < 1e-6 for e in singular)
    assert all(e["jacobian_smallest_singular_value"] > 1e-3 for e in eq["equilibria"] if not e["singular"])
    # the tilted quadruple [180, +-a, +-90] (a = 0.0101 deg) or [180, +-a, 0 | 180] (a = 0.0075 deg), all four
    tilted = sorted((round(e["euler_123_deg"][1], 4), round(e["euler_123_deg"][2] % 360.0, 4))
                    for e in singular if abs(e["euler_123_deg"][1]) > 1e-6)
    a, yaws = (0.0101, (90.0, 270.0)) if count == 16 else (0.0075, (0.0, 180.0))
    assert tilted == sorted((s * a, y) for s in (1, -1) for y in yaws)


def test_equilibria_say_which_are_lyapunov_stable(client):
    """No wheel, [100, 200, 250]: 4 linearly stable, all potential minima (the Lagrange attitudes); a
    DeBra-Delp body adds 4 that are only gyroscopically stable."""
    eq = client.post("/v1/equilibria", json=EQUILIBRIA_EXAMPLES["no_wheel"]["value"]).json()
    kinds = [e["stability_kind"] for e in eq["equilibria"]]
    assert kinds.count("potential_minimum") == 4 and kinds.count("unstable") == 20
    assert all((e["verdict"] == "stable") == (e["stability_kind"] == "potential_minimum") for e in eq["equilibria"])
    eq = client.post("/v1/equilibria", json={"inertia_kg_m2": [90.95, 100.0, 180.95],
                                             "orbit": {"altitude_km": 500.0}}).json()
    kinds = [e["stability_kind"] for e in eq["equilibria"]]
    assert kinds.count("potential_minimum") == 4 and kinds.count("gyroscopic") == 4
    assert all(e["verdict"] == "stable" for e in eq["equilibria"] if e["stability_kind"] == "gyroscopic")


def test_equilibria_with_a_skewed_wheel(client):
    r = client.post("/v1/equilibria", json=EQUILIBRIA_EXAMPLES["skewed_wheel"]["value"])
    assert r.status_code == 200, r.text
    eq = r.json()
    assert 8 <= eq["count"] <= 24 and eq["count"] % 2 == 0
    assert eq["wheel_momentum_n_m_s"] == [0.02, -0.03, 0.01]
    for e in eq["equilibria"]:
        assert e["residual"] <= 1e-12
        assert len(e["eigenvalues"]) == 6
        q = np.asarray(e["quaternion_body_from_lvlh"])
        assert abs(np.linalg.norm(q) - 1.0) <= 1e-12
    assert not any(e["nominal"] for e in eq["equilibria"])  # a transverse wheel moves every equilibrium


def test_equilibria_with_a_spherical_damper_have_nine_eigenvalues(client):
    body = {**LAGRANGE, "damper": {"kind": "spherical", "inertia_kg_m2": 5.0, "coefficient_n_m_s": 0.01}}
    eq = client.post("/v1/equilibria", json=body).json()
    assert all(len(e["eigenvalues"]) == 9 for e in eq["equilibria"])


def test_equilibria_refuse_an_eccentric_orbit_and_bad_dampers(client):
    r = client.post("/v1/equilibria", json={**LAGRANGE, "orbit": {"perigee_altitude_km": 500.0, "eccentricity": 0.1}})
    assert r.status_code == 422 and "eccentric orbits are supported by /v1/simulate" in r.json()["detail"]
    r = client.post("/v1/equilibria", json={**LAGRANGE, "damper": {"kind": "rate", "coefficients_n_m_s": [1, -1, 0]}})
    assert r.status_code == 422


@pytest.mark.parametrize("name", list(DAMPER_EXAMPLES))
def test_damper_design_examples_give_the_core_optimum(client, name):
    body = DAMPER_EXAMPLES[name]["value"]
    r = client.post("/v1/design/damper", json=body)
    assert r.status_code == 200, r.text
    out = r.json()
    opt = out["optimum"]
    assert not opt["at_range_edge"]
    curve = out["curve"]
    assert len(curve["coefficient_n_m_s"]) == len(curve["slowest_decay_rate_1_s"]) == 121
    assert opt["slowest_decay_rate_1_s"] >= max(curve["slowest_decay_rate_1_s"])
    assert opt["settling_time_s"] == pytest.approx(np.log(100.0) / opt["slowest_decay_rate_1_s"])
    assert opt["settling_time_orbits"] == pytest.approx(opt["settling_time_s"] / out["orbit"]["period_s"])
    if body["damper"]["kind"] == "rate":
        n = circular_orbit(altitude_m=500e3).mean_motion_rad_s
        core = tune_damper(body["inertia_kg_m2"], n, rate_damper_design([1.0, 1.0, 1.0])).optimum
        assert opt["coefficient_n_m_s"] == pytest.approx(core.coefficient_n_m_s, rel=1e-12)
        assert opt["coefficients_n_m_s"] == pytest.approx([core.coefficient_n_m_s] * 3, rel=1e-12)


@pytest.mark.parametrize("fmt, media, magic", [("svg", "image/svg+xml", b"<?xml"), ("png", "image/png", b"\x89PNG")])
def test_damper_design_curve_as_a_picture(client, fmt, media, magic):
    body = {**DAMPER_EXAMPLES["rate"]["value"], "points": 31}
    r = client.post("/v1/design/damper", json={**body, "format": fmt, "width_px": 400, "height_px": 300})
    assert r.status_code == 200 and r.headers["content-type"].startswith(media)
    assert r.content.startswith(magic)
    r2 = client.post("/v1/design/damper", json=body, headers={"Accept": media})
    assert r2.status_code == 200 and r2.headers["content-type"].startswith(media)


@pytest.mark.parametrize("fmt, media, magic", [("svg", "image/svg+xml", b"<?xml"), ("png", "image/png", b"\x89PNG")])
def test_damper_curve_plot_draws_what_the_body_format_draws(client, fmt, media, magic):
    """POST /v1/plots/damper-curve: the same body, the same picture as /v1/design/damper with format."""
    body = {**DAMPER_EXAMPLES["rate"]["value"], "points": 31, "width_px": 400, "height_px": 300}
    r = client.post("/v1/plots/damper-curve", json={**body, "format": fmt})
    assert r.status_code == 200 and r.headers["content-type"].startswith(media) and r.content.startswith(magic)
    assert r.headers["content-disposition"] == f'inline; filename="damper-curve.{fmt}"'
    if fmt == "svg":  # SVG is deterministic (the PNG carries no timestamp either, but compare the text)
        assert r.content == client.post("/v1/design/damper", json={**body, "format": fmt}).content
    by_accept = client.post("/v1/plots/damper-curve", json=body, headers={"Accept": media})
    assert by_accept.headers["content-type"].startswith(media)
    assert client.post("/v1/plots/damper-curve", json=body).content.startswith(b"<?xml")  # SVG by default


def test_damper_curve_plot_refuses_json_and_a_transverse_wheel(client):
    body = {**DAMPER_EXAMPLES["rate"]["value"], "points": 31}
    r = client.post("/v1/plots/damper-curve", json={**body, "format": "json"})
    assert r.status_code == 422 and r.json()["errors"][0]["field"] == "format"
    r = client.post("/v1/plots/damper-curve", json={**body, "wheel_momentum_n_m_s": [0.01, 0.0, 0.05]})
    assert r.status_code == 422 and "POST /v1/equilibria" in r.json()["errors"][0]["message"]


def test_damper_design_refuses_a_transverse_wheel_and_says_where_to_go(client):
    body = {**DAMPER_EXAMPLES["rate"]["value"], "wheel_momentum_n_m_s": [0.01, 0.0, 0.05]}
    r = client.post("/v1/design/damper", json=body)
    assert r.status_code == 422
    err = r.json()["errors"][0]
    assert err["field"] == "wheel_momentum_n_m_s"
    assert "POST /v1/equilibria" in err["message"]


def test_damper_design_without_an_optimum_says_why(client):
    body = {**LAGRANGE, "damper": {"kind": "rate", "relative_coefficients": [1.0, 1.0, 0.0]}, "points": 21}
    out = client.post("/v1/design/damper", json=body).json()
    assert out["optimum"] is None and "a mode is left undamped" in out["reason"]
    none = {"kind": "rate", "relative_coefficients": [0, 0, 0]}
    bad = client.post("/v1/design/damper", json={**body, "damper": none})
    assert bad.status_code == 422 and bad.json()["errors"][0]["field"] == "damper"


def test_equilibria_of_an_axisymmetric_body_are_refused(client):
    r = client.post("/v1/equilibria", json={"inertia_kg_m2": [100.0, 100.0, 150.0], "orbit": {"altitude_km": 500.0}})
    assert r.status_code == 422
    assert "the equilibria can be listed only for a triaxial body" in r.json()["detail"]
    assert r.json()["errors"][0]["field"] == "inertia_kg_m2"


@pytest.mark.parametrize("name", list(EQUILIBRIA_EXAMPLES))
def test_equilibria_examples_run(client, name):
    r = client.post("/v1/equilibria", json=EQUILIBRIA_EXAMPLES[name]["value"])
    assert r.status_code == 200, r.text
    assert r.json()["complete"]


def test_a_damper_range_outside_what_the_body_accepts_is_refused_naming_it(client):
    body = {**LAGRANGE, "damper": {"kind": "spherical", "inertia_kg_m2": 5.0}, "coefficient_range_n_m_s": [1e-20, 1.0]}
    r = client.post("/v1/design/damper", json=body)
    assert r.status_code == 422, r.text
    err = r.json()["errors"][0]
    assert err["field"] == "coefficient_range_n_m_s" and "found 1e-20 N m s" in err["message"]
    r = client.post("/v1/design/damper", json={**body, "damper": {"kind": "spherical", "inertia_kg_m2": 5e-324},
                                               "coefficient_range_n_m_s": None})
    assert r.status_code == 422 and r.json()["errors"][0]["field"] == "damper.inertia_kg_m2", r.text


def test_the_default_range_of_the_smallest_sphere_is_accepted(client):
    """Jd at its lower edge, 1e-9 min(I): the default range (1e-3 n Jd ...) starts at the coefficients' edge."""
    r = client.post("/v1/design/damper", json={**LAGRANGE, "damper": {"kind": "spherical", "inertia_kg_m2": 1e-7},
                                               "points": 11})
    assert r.status_code == 200, r.text


def test_the_damper_design_takes_the_rate_damper_as_every_endpoint_does(client):
    """coefficients_n_m_s (the shape /v1/stability takes) and the older relative_coefficients give one
    answer; both at once is refused, naming the damper."""
    body = {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0}, "points": 21}
    new = client.post("/v1/design/damper", json={**body, "damper": {"kind": "rate", "coefficients_n_m_s": [1, 2, 2]}})
    old = client.post("/v1/design/damper",
                      json={**body, "damper": {"kind": "rate", "relative_coefficients": [1, 2, 2]}})
    assert new.status_code == old.status_code == 200
    assert new.json() == old.json()
    both = client.post("/v1/design/damper", json={**body, "damper": {"kind": "rate", "coefficients_n_m_s": [1, 1, 1],
                                                                     "relative_coefficients": [1, 1, 1]}})
    assert both.status_code == 422 and "give the damper's shape once" in both.json()["detail"]
    assert both.json()["errors"][0]["field"].startswith("damper")
