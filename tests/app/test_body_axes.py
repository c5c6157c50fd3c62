"""body_axes "principal" | "given" on /v1/torque, /v1/simulate and /v1/attitude/convert (issue 12)."""

import numpy as np
import pytest

from core.attitude.frames import a_123, dcm_from_quaternion
from core.attitude.gravity_gradient import gg_torque_tensor
from core.body.body_axes import alpha_to_given, alpha_to_principal, vectors_to_given
from core.body.inertia import principal_axes
from core.constants import MU_EARTH_M3_S2

# A tensor in structure axes: principal moments 100, 200, 250 kg m^2 about axes tilted by tens of degrees
ROTATION = dcm_from_quaternion(np.array([0.9, 0.25, -0.3, 0.2]))
TENSOR = (ROTATION.T @ np.diag([100.0, 200.0, 250.0]) @ ROTATION).tolist()
D = principal_axes(TENSOR).dcm_body_from_given
ORBIT = {"altitude_km": 500.0}
RADIUS_M = 6378.137e3 + 500e3

ROUNDING_RAD = 1e-14
"""Angles of one attitude reached through D and D^T (two more 3x3 products, then the extraction): each step
rounds at ~1e-16, so the two agree to a few 1e-16 rad; 1e-14 leaves a factor ~30 for other instruction sets."""

SAME_RUN = 1e-9
"""Given- and principal-axes requests of one motion integrate from initial states that differ by a round
trip through the other axes' angles (~1e-16 rad); the adaptive integrator turns that into ~1e-12 relative."""


def test_torque_given_is_the_principal_torque_rotated(client):
    alpha_g = [0.2, -0.4, 0.9]
    alpha_p = alpha_to_principal(alpha_g, D).tolist()
    g = client.post("/v1/torque", json={"inertia_kg_m2": TENSOR, "orbit": ORBIT, "alpha_rad": alpha_g,
                                        "body_axes": "given"}).json()
    p = client.post("/v1/torque", json={"inertia_kg_m2": TENSOR, "orbit": ORBIT, "alpha_rad": alpha_p}).json()
    assert (g["vectors_in"], p["vectors_in"]) == ("given", "principal")
    np.testing.assert_allclose(g["alpha_principal_rad"], alpha_p, rtol=0, atol=1e-14)
    np.testing.assert_allclose(g["first_order_n_m"], vectors_to_given(p["first_order_n_m"], D), rtol=1e-12)
    np.testing.assert_allclose(g["linearised_n_m"], vectors_to_given(p["linearised_n_m"], D), rtol=1e-12)
    # independently: the tensor formula in the given axes, c the first column of A_G/LVLH
    c_g = a_123(np.array(alpha_g))[:, 0]
    np.testing.assert_allclose(g["radial_unit_vector"], c_g, rtol=0, atol=1e-15)
    np.testing.assert_allclose(g["first_order_n_m"], gg_torque_tensor(TENSOR, c_g, MU_EARTH_M3_S2, RADIUS_M),
                               rtol=1e-12)


def test_principal_moments_given_equals_principal(client):
    body = {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": ORBIT, "alpha_deg": [3.0, -4.0, 5.0]}
    g = client.post("/v1/torque", json={**body, "body_axes": "given"}).json()
    p = client.post("/v1/torque", json=body).json()
    for key in ("alpha_rad", "radial_unit_vector", "first_order_n_m", "linearised_n_m"):
        assert g[key] == p[key], key


def test_body_axes_must_be_named(client):
    r = client.post("/v1/torque", json={"inertia_kg_m2": TENSOR, "orbit": ORBIT, "alpha_rad": [0, 0, 0],
                                        "body_axes": "structure"})
    assert r.status_code == 422
    assert "'principal' or 'given'" in r.text


SIM = {"inertia_kg_m2": TENSOR, "orbit": ORBIT, "duration": {"orbits": 0.5}, "samples": 51}


@pytest.mark.parametrize("model", ["nonlinear", "linear"])
def test_simulate_given_columns_are_the_principal_columns_in_given_axes(client, model):
    alpha_p0 = np.array([0.05, -0.03, 0.08])
    alpha_g0 = alpha_to_given(alpha_p0, D)
    p = client.post("/v1/simulate", json={**SIM, "model": model, "initial": {"alpha_rad": alpha_p0.tolist()}}).json()
    g = client.post("/v1/simulate", json={**SIM, "model": model, "body_axes": "given",
                                          "initial": {"alpha_rad": alpha_g0.tolist()}}).json()
    assert (g["vectors_in"], p["vectors_in"]) == ("given", "principal")
    np.testing.assert_allclose(g["initial"]["alpha_rad"], alpha_g0, rtol=0, atol=0)
    np.testing.assert_allclose(g["initial"]["alpha_principal_rad"], alpha_p0, rtol=0, atol=1e-15)
    ps, gs = p["series"], g["series"]

    def vec(series, name):
        return np.column_stack([series[name.format(a)] for a in "xyz"])

    for name in ("omega_{}_rad_s", "torque_{}_n_m"):
        scale = np.max(np.abs(vec(ps, name)))
        np.testing.assert_allclose(vec(gs, name), vectors_to_given(vec(ps, name), D), rtol=0, atol=SAME_RUN * scale)
    alpha_g = vec(gs, "alpha_{}_rad")
    np.testing.assert_allclose(a_123(alpha_g), np.transpose(D) @ a_123(vec(ps, "alpha_{}_rad")), rtol=0,
                               atol=SAME_RUN)
    if model == "linear":
        return  # its torque column is the linearised torque about the principal axes' nominal attitude
    # the torque column is the tensor formula in the given axes at the given attitude (independent of D)
    c_g = a_123(alpha_g)[..., :, 0]
    expected = gg_torque_tensor(TENSOR, c_g, MU_EARTH_M3_S2, RADIUS_M)
    np.testing.assert_allclose(vec(gs, "torque_{}_n_m"), expected, rtol=0, atol=1e-10 * np.max(np.abs(expected)))


def test_simulate_given_rates_and_attitude_output(client):
    alpha_g0 = [0.1, 0.2, -0.1]
    rates_g0 = [1e-4, -2e-4, 5e-5]
    g = client.post("/v1/simulate", json={
        **SIM, "body_axes": "given", "initial": {"alpha_rad": alpha_g0, "alpha_dot_rad_s": rates_g0},
        "attitude_output": {"frame": "lvlh", "representation": "euler_123"},
    }).json()
    s = g["series"]
    np.testing.assert_allclose([s[f"alpha_dot_{a}_rad_s"][0] for a in "xyz"], rates_g0, rtol=1e-9)
    np.testing.assert_allclose([s[f"alpha_{a}_rad"][0] for a in "xyz"], alpha_g0, rtol=0, atol=1e-12)
    # the extra attitude columns are of the given axes too
    np.testing.assert_allclose(s["lvlh_euler_123_theta1_rad"], s["alpha_x_rad"], rtol=0, atol=1e-12)


def test_simulate_given_refuses_the_principal_singularity(client):
    alpha_g0 = alpha_to_given(np.array([0.0, np.pi / 2, 0.0]), D).tolist()
    r = client.post("/v1/simulate", json={**SIM, "body_axes": "given",
                                          "initial": {"alpha_rad": alpha_g0, "alpha_dot_rad_s": [1e-4, 0, 0]}})
    assert r.status_code in (400, 422), r.text
    assert "principal axes' 1-2-3 angles are at their singularity" in r.text


def convert(client, values, from_axes, to_axes, **extra):
    return client.post("/v1/attitude/convert", json={
        "values": values, "inertia_kg_m2": TENSOR, **extra,
        "from": {"frame": "lvlh", "representation": "euler_123", "body_axes": from_axes},
        "to": {"frame": "lvlh", "representation": "euler_123", "body_axes": to_axes},
    })


def test_convert_given_to_principal_and_back(client):
    alpha_g = [0.3, -0.5, 1.1]
    r = convert(client, alpha_g, "given", "principal")
    assert r.status_code == 200, r.text
    body = r.json()
    assert (body["from"]["body_axes"], body["to"]["body_axes"]) == ("given", "principal")
    np.testing.assert_allclose(body["to"]["values"], alpha_to_principal(alpha_g, D), rtol=0, atol=1e-14)
    np.testing.assert_allclose(body["internal"]["alpha_rad"], body["to"]["values"], rtol=0, atol=1e-14)
    np.testing.assert_allclose(body["inertia"]["dcm_body_from_given"], D, rtol=0, atol=0)
    back = convert(client, body["to"]["values"], "principal", "given").json()
    np.testing.assert_allclose(back["to"]["values"], alpha_g, rtol=0, atol=1e-14)
    # the internal attitude is of the principal axes whichever side is given
    np.testing.assert_allclose(back["internal"]["alpha_rad"], body["internal"]["alpha_rad"], rtol=0, atol=1e-14)


def test_convert_given_to_given_in_another_frame_keeps_the_body(client):
    """VVLH quaternion of the structure axes -> LVLH 1-2-3 angles of the structure axes: D cancels."""
    q = [0.8, 0.2, -0.4, 0.4]
    q = (np.array(q) / np.linalg.norm(q)).tolist()
    with_body = client.post("/v1/attitude/convert", json={
        "values": q, "inertia_kg_m2": TENSOR,
        "from": {"frame": "vvlh", "representation": "quaternion_scalar_first", "body_axes": "given"},
        "to": {"frame": "lvlh", "representation": "euler_123", "body_axes": "given"}}).json()
    without = client.post("/v1/attitude/convert", json={
        "values": q, "from": {"frame": "vvlh", "representation": "quaternion_scalar_first"},
        "to": {"frame": "lvlh", "representation": "euler_123"}}).json()
    # not modulo 2 pi on purpose: alpha_z is at the cut (pi), and both paths must give it on the same side
    # (the given-axes path once gave -3.1415926535897927 where the plain one gave pi: canonical_angle)
    assert with_body["to"]["values"][2] == without["to"]["values"][2] == np.pi
    np.testing.assert_allclose(with_body["to"]["values"], without["to"]["values"], rtol=0, atol=ROUNDING_RAD)
    assert without["inertia"] is None


def test_convert_given_needs_a_body(client):
    r = client.post("/v1/attitude/convert", json={
        "values": [0.1, 0.2, 0.3], "from": {"representation": "euler_123", "body_axes": "given"},
        "to": {"representation": "euler_123"}})
    assert r.status_code == 422
    assert "body_axes given needs the body: give inertia_kg_m2 (a tensor) or mass_model" in r.text


def test_convert_then_torque_equals_torque_in_given_axes(client):
    """The two ways a user can go: convert to principal angles, or let /v1/torque do it."""
    alpha_g = [0.2, 0.1, -0.7]
    alpha_p = convert(client, alpha_g, "given", "principal").json()["to"]["values"]
    p = client.post("/v1/torque", json={"inertia_kg_m2": TENSOR, "orbit": ORBIT, "alpha_rad": alpha_p}).json()
    g = client.post("/v1/torque", json={"inertia_kg_m2": TENSOR, "orbit": ORBIT, "alpha_rad": alpha_g,
                                        "body_axes": "given"}).json()
    np.testing.assert_allclose(vectors_to_given(p["first_order_n_m"], D), g["first_order_n_m"], rtol=1e-12)


JEOD_PARTS = [{"kind": "point", "mass_kg": 50.0, "position_m": [1.625, 1.250, -1.750]},
              {"kind": "point", "mass_kg": 20.0, "position_m": [-2.375, -1.750, 3.250]},
              {"kind": "point", "mass_kg": 10.0, "position_m": [-3.375, -2.750, 2.250]}]
"""NASA JEOD's three-mass body (tests/app/test_jeod_gravity_torque.py) as a mass model in its structure axes."""


def test_mass_model_given_axes_are_its_structure_axes(client):
    alpha = [0.4, -0.2, 0.3]
    body = {"orbit": ORBIT, "alpha_rad": alpha, "body_axes": "given"}
    from_parts = client.post("/v1/torque", json={**body, "mass_model": {"parts": JEOD_PARTS}}).json()
    from_tensor = client.post("/v1/torque", json={
        **body, "inertia_kg_m2": [[630.0, -277.5, 372.5], [-277.5, 773.75, 285.0], [372.5, 285.0, 573.75]]}).json()
    assert from_parts["inertia"]["given_as"] == "mass_model"
    np.testing.assert_allclose(from_parts["first_order_n_m"], from_tensor["first_order_n_m"], rtol=1e-12)
    c = a_123(np.array(alpha))[:, 0]
    np.testing.assert_allclose(from_parts["radial_unit_vector"], c, rtol=0, atol=1e-15)


def test_time_history_picture_takes_body_axes(client):
    r = client.post("/v1/plots/time-history", json={**SIM, "body_axes": "given", "initial": {"alpha_deg": [5, 5, 5]}})
    assert r.status_code == 200, r.text
    assert r.headers["content-type"].startswith("image/svg")


def test_equilibria_given_axes(client):
    """The same equilibria; attitudes, body-axis vectors and the wheel of and in the given axes."""
    wheel_g = [0.02, -0.03, 0.01]
    wheel_p = (D @ np.array(wheel_g)).tolist()
    base = {"inertia_kg_m2": TENSOR, "orbit": ORBIT}
    g = client.post("/v1/equilibria", json={**base, "body_axes": "given", "wheel_momentum_n_m_s": wheel_g})
    assert g.status_code == 200, g.text
    g = g.json()
    p = client.post("/v1/equilibria", json={**base, "wheel_momentum_n_m_s": wheel_p}).json()
    assert (g["vectors_in"], p["vectors_in"], g["count"]) == ("given", "principal", p["count"])
    np.testing.assert_allclose(g["wheel_momentum_n_m_s"], wheel_g, rtol=0, atol=1e-16)
    for eg, ep in zip(g["equilibria"], p["equilibria"], strict=True):
        a_p = np.array(ep["dcm_body_from_lvlh"])
        np.testing.assert_allclose(eg["dcm_body_from_lvlh"], D.T @ a_p, rtol=0, atol=1e-12)
        np.testing.assert_allclose(eg["radial_in_body"], D.T @ a_p[:, 0], rtol=0, atol=1e-12)
        np.testing.assert_allclose(a_123(np.radians(eg["euler_123_deg"])), D.T @ a_p, rtol=0, atol=1e-12)
        np.testing.assert_allclose(eg["quaternion_body_from_lvlh"], eg["quaternion_given_from_lvlh"], rtol=0,
                                   atol=1e-12)
        assert eg["nominal"] == ep["nominal"]


def test_equilibria_given_refuses_a_rate_damper_off_the_principal_axes(client):
    r = client.post("/v1/equilibria", json={"inertia_kg_m2": TENSOR, "orbit": ORBIT, "body_axes": "given",
                                            "damper": {"kind": "rate", "coefficients_n_m_s": [1.0, 2.0, 3.0]}})
    assert r.status_code == 422, r.text
    assert ("a rate damper given in the structure axes must be diagonal about the principal axes too: expected "
            "equal coefficients or principal axes along the given ones, found D[") in r.json()["detail"]


def test_equilibria_given_takes_an_isotropic_rate_damper(client):
    damper = {"kind": "rate", "coefficients_n_m_s": [1.0, 1.0, 1.0]}
    g = client.post("/v1/equilibria", json={"inertia_kg_m2": TENSOR, "orbit": ORBIT, "body_axes": "given",
                                            "damper": damper})
    p = client.post("/v1/equilibria", json={"inertia_kg_m2": TENSOR, "orbit": ORBIT, "damper": damper})
    assert g.status_code == 200, g.text
    assert [e["verdict"] for e in g.json()["equilibria"]] == [e["verdict"] for e in p.json()["equilibria"]]


GIVEN_DISTURBANCES = [  # body-axis vectors in the given axes: a torque, a plate, a box, a dipole (+ one in LVLH)
    {"kind": "constant_body", "torque_n_m": [2e-6, -1e-6, 3e-6]},
    {"kind": "constant_lvlh", "torque_n_m": [0.0, 1e-6, 0.0]},
    {"kind": "aerodynamic", "density_kg_m3": 5e-12,
     "plates": [{"area_m2": 2.0, "normal": [0.3, -1.0, 0.2], "center_m": [0.4, 0.1, -0.3]}]},
    {"kind": "aerodynamic", "density_kg_m3": 5e-12, "projected_areas_m2": [1.0, 2.0, 0.5],
     "cp_offset_m": [0.1, -0.2, 0.3]},
    {"kind": "magnetic_dipole", "dipole_a_m2": [0.5, -1.0, 2.0], "inclination_deg": 60.0},
]


def in_principal(item):
    """The same source with its body-axis vectors written in principal components (v_P = D v_G)."""
    turn = lambda v: (D @ np.asarray(v)).tolist()  # noqa: E731
    item = dict(item)
    if item["kind"] == "constant_body":
        item["torque_n_m"] = turn(item["torque_n_m"])
    elif item["kind"] == "magnetic_dipole":
        item["dipole_a_m2"] = turn(item["dipole_a_m2"])
    elif "plates" in item:
        item["plates"] = [{**p, "normal": turn(p["normal"]), "center_m": turn(p["center_m"])} for p in item["plates"]]
    elif "projected_areas_m2" in item:  # a box along the given axes is its six faces in principal axes
        a, cp = item.pop("projected_areas_m2"), turn(item.pop("cp_offset_m"))
        item["plates"] = [{"area_m2": a[i % 3], "normal": turn(np.eye(3)[i % 3] * (1 if i < 3 else -1)),
                           "center_m": cp} for i in range(6)]
    return item


def test_simulate_given_turns_the_disturbances_vectors_too(client):
    """The given-axes run with vectors in given axes is the principal run with the same vectors in principal
    components: same attitude (A_G = D^T A_P) at every sample."""
    alpha_p0 = np.array([0.05, -0.03, 0.08])
    body = {**SIM, "samples": 21}
    p = client.post("/v1/simulate", json={**body, "initial": {"alpha_rad": alpha_p0.tolist()},
                                          "disturbances": [in_principal(d) for d in GIVEN_DISTURBANCES]})
    g = client.post("/v1/simulate", json={**body, "body_axes": "given",
                                          "initial": {"alpha_rad": alpha_to_given(alpha_p0, D).tolist()},
                                          "disturbances": GIVEN_DISTURBANCES})
    assert p.status_code == 200 and g.status_code == 200, (p.text, g.text)
    unturned = client.post("/v1/simulate", json={**body, "initial": {"alpha_rad": alpha_p0.tolist()},
                                                 "disturbances": GIVEN_DISTURBANCES}).json()

    def attitudes(r):
        return a_123(np.column_stack([r["series"][f"alpha_{a}_rad"] for a in "xyz"]))

    np.testing.assert_allclose(attitudes(g.json()), np.transpose(D) @ attitudes(p.json()), rtol=0, atol=SAME_RUN)
    # and the check can fail: the vectors left in given components move the body elsewhere
    assert np.max(np.abs(attitudes(unturned) - attitudes(p.json()))) > 100 * SAME_RUN


def test_simulate_given_refuses_a_rate_damper_off_the_principal_axes(client):
    r = client.post("/v1/simulate", json={**SIM, "body_axes": "given",
                                          "damper": {"kind": "rate", "coefficients_n_m_s": [0.1, 0.2, 0.3]}})
    assert r.status_code == 422, r.text
    assert "must be diagonal about the principal axes too" in r.json()["detail"]
