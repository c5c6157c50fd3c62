"""NASA JEOD's gravity-torque validation table, reproduced through /v1/torque with body_axes "given".

Source: NASA JSC Engineering Orbital Dynamics (github.com/nasa/jeod),
models/interactions/gravity_torque/docs/tex/gravity_torqueChapters.tex at commit
e448d08050575fcf45b5c6e505fd8df6d3fcee8c, chapter "Verification and Validation", test "Gravity Torque
Test": Table "Point masses and locations of the spacecraft model" (three masses), the equivalent inertia
tensor, the pitch-yaw-roll (2-3-1) attitude 20, 30, 40 deg, Table "Test point locations" (ten latitudes and
longitudes, r = 6,800,000 m) and Table "Results comparing torque vectors ..." (columns "Sph. Harm. Torque"
and "Pt. Mass Torque", N m). The setup is in
models/interactions/gravity_torque/verif/SIM_grav_torque_verif/SET_test/RUN_01/input.py and
Modified_data/mass.py (commit 6550cf4edbfc556c5765508b238a226eebab4a78); the attitude matrix (planet-fixed to
body, 2-3-1, Schaub p.680) is the one built in
models/environment/gravity/verif/gravity_verification/src/gravity_verif.cc.

JEOD's planet is twelve point masses within 4 km of the centre whose total GM is 3.986004415e14 m^3/s^2;
this service's Earth (mu = 3.986004418e14) is a point mass. The difference between the two planets, the
published difference between the two columns (at most 5.2e-10 N m) and the first-order error of the GG
formula for a 3 m body at 6,800 km (relative ~ 4e-7, ~ 5e-10 N m) are all below the issue's tolerance.
The torque depends only on the radial direction in body axes, so the along-track axis of the LVLH frame
built at each test point (not given by JEOD: no velocity) is any axis normal to the radius.
"""

import numpy as np
import pytest

TOLERANCE_N_M = 2e-9
"""Issue 12: each published torque vector within 2e-9 N m (the published columns differ by <= 5.2e-10 N m)."""

JEOD_INERTIA_KG_M2 = [[630.00, -277.50, 372.50], [-277.50, 773.75, 285.00], [372.50, 285.00, 573.75]]
JEOD_MASSES = [(50.0, [1.625, 1.250, -1.750]), (20.0, [-2.375, -1.750, 3.250]), (10.0, [-3.375, -2.750, 2.250])]
JEOD_PYR_DEG = (20.0, 30.0, 40.0)
JEOD_RADIUS_KM = 6800.0

# (latitude deg, longitude deg, "Sph. Harm. Torque" N m, "Pt. Mass Torque" N m), Table "Results comparing ..."
JEOD_TEST_POINTS = [
    (90.00, 120.00, [-6.576995906413200e-04, 1.269164209592045e-04, -4.723482089916854e-04],
     [-6.576998403033940e-04, 1.269165028503494e-04, -4.723484289002045e-04]),
    (89.99, 353.00, [-6.577475179730652e-04, 1.270487433086179e-04, -4.722975646974573e-04],
     [-6.577477676614763e-04, 1.270488252202995e-04, -4.722977844267007e-04]),
    (73.00, 9.00, [-4.667054619988188e-04, 2.230918182780193e-04, -2.308991703765578e-04],
     [-4.667057505685079e-04, 2.230919879480098e-04, -2.308993437338813e-04]),
    (13.00, 100.00, [9.643230821702463e-04, 3.894826293977236e-04, 1.192559213912787e-03],
     [9.643234462686223e-04, 3.894828155921459e-04, 1.192559729815912e-03]),
    (0.00, 0.00, [5.947635780445906e-05, -1.824208387207120e-04, -1.311220703920095e-04],
     [5.947628430647001e-05, -1.824204566105436e-04, -1.311218693729188e-04]),
    (0.00, 180.00, [5.947635779717441e-05, -1.824208387253428e-04, -1.311220704109403e-04],
     [5.947643117565349e-05, -1.824212203018760e-04, -1.311222710853599e-04]),
    (-26.00, 210.00, [7.585422706336786e-04, -1.035277845536193e-03, -5.060880799457042e-05],
     [7.585422953582111e-04, -1.035277890196085e-03, -5.060879752250003e-05]),
    (-52.00, 310.00, [5.494210701133441e-04, 1.890337404179465e-04, 6.827228269632132e-04],
     [5.494212856262948e-04, 1.890338145713599e-04, 6.827230673707163e-04]),
    (-89.99, 10.00, [-6.577823003575999e-04, 1.268171069274990e-04, -4.724987427239774e-04],
     [-6.577820505526688e-04, 1.268170250483536e-04, -4.724985225834644e-04]),
    (-90.00, 160.00, [-6.576995906610781e-04, 1.269164210444634e-04, -4.723482089531574e-04],
     [-6.576993405928988e-04, 1.269163389849837e-04, -4.723479888752991e-04]),
]


def jeod_planet_to_body(pitch_deg: float, yaw_deg: float, roll_deg: float) -> np.ndarray:
    """JEOD's 2-3-1 (pitch-yaw-roll) matrix, planet-fixed to body components (gravity_verif.cc)."""
    s1, c1 = np.sin(np.radians(pitch_deg)), np.cos(np.radians(pitch_deg))
    s2, c2 = np.sin(np.radians(yaw_deg)), np.cos(np.radians(yaw_deg))
    s3, c3 = np.sin(np.radians(roll_deg)), np.cos(np.radians(roll_deg))
    return np.array([
        [c2 * c1, s2, -c2 * s1],
        [-c3 * s2 * c1 + s3 * s1, c3 * c2, c3 * s2 * s1 + s3 * c1],
        [s3 * s2 * c1 + c3 * s1, -s3 * c2, -s3 * s2 * s1 + c3 * c1],
    ])


def lvlh_axes_in_planet(lat_deg: float, lon_deg: float, along_track_hint) -> np.ndarray:
    """Columns: this service's LVLH x (radial), y (along-track), z (normal) in planet-fixed components."""
    lat, lon = np.radians(lat_deg), np.radians(lon_deg)
    x = np.array([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)])
    y = np.asarray(along_track_hint, dtype=float) - np.dot(along_track_hint, x) * x
    y /= np.linalg.norm(y)
    return np.column_stack([x, y, np.cross(x, y)])


def structure_attitude(lat_deg: float, lon_deg: float, along_track_hint) -> list[list[float]]:
    """A_G/LVLH = A_G/planet A_planet/LVLH: the structure axes' attitude relative to LVLH at the test point."""
    return (jeod_planet_to_body(*JEOD_PYR_DEG) @ lvlh_axes_in_planet(lat_deg, lon_deg, along_track_hint)).tolist()


def jeod_request(lat_deg: float, lon_deg: float, along_track_hint=(0.3, -0.8, 0.5)) -> dict:
    return {
        "inertia_kg_m2": JEOD_INERTIA_KG_M2,
        "body_axes": "given",
        "orbit": {"radius_km": JEOD_RADIUS_KM},
        "attitude": {"frame": "lvlh", "representation": "dcm",
                     "values": structure_attitude(lat_deg, lon_deg, along_track_hint)},
        "masses": [{"mass_kg": m, "position_m": p} for m, p in JEOD_MASSES],
    }


@pytest.mark.parametrize("lat_deg, lon_deg, sph_harm_n_m, pt_mass_n_m", JEOD_TEST_POINTS,
                         ids=[f"point{i + 1}" for i in range(len(JEOD_TEST_POINTS))])
def test_jeod_gravity_torque_validation_table(client, lat_deg, lon_deg, sph_harm_n_m, pt_mass_n_m):
    r = client.post("/v1/torque", json=jeod_request(lat_deg, lon_deg))
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["vectors_in"] == "given"
    # the first-order formula against JEOD's gravity-gradient torque model, and against its direct sum
    np.testing.assert_allclose(body["first_order_n_m"], sph_harm_n_m, rtol=0, atol=TOLERANCE_N_M)
    np.testing.assert_allclose(body["first_order_n_m"], pt_mass_n_m, rtol=0, atol=TOLERANCE_N_M)
    # the exact integral over JEOD's three masses (given in the structure axes) against the direct sum
    pm = body["point_masses"]
    np.testing.assert_allclose(pm["exact_n_m"], pt_mass_n_m, rtol=0, atol=TOLERANCE_N_M)
    np.testing.assert_allclose(pm["inertia_tensor_kg_m2"], JEOD_INERTIA_KG_M2, rtol=0, atol=1e-10)
    np.testing.assert_allclose(pm["center_of_mass_m"], [0.0, 0.0, 0.0], atol=1e-15)


def test_jeod_table_is_missed_in_principal_axes(client):
    """The check can fail: the same request about the principal axes gives a torque in other axes."""
    body = client.post("/v1/torque", json={**jeod_request(13.0, 100.0), "body_axes": "principal"}).json()
    assert body["vectors_in"] == "principal"
    miss = np.max(np.abs(np.array(body["first_order_n_m"]) - JEOD_TEST_POINTS[3][2]))
    assert miss > 1e3 * TOLERANCE_N_M


def test_jeod_torque_does_not_depend_on_the_along_track_axis(client):
    """JEOD gives no velocity: any LVLH frame with x along the radius gives the same torque."""
    a = client.post("/v1/torque", json=jeod_request(-26.0, 210.0, (0.3, -0.8, 0.5))).json()
    b = client.post("/v1/torque", json=jeod_request(-26.0, 210.0, (-0.9, 0.1, 0.2))).json()
    assert a["alpha_rad"] != b["alpha_rad"]
    np.testing.assert_allclose(a["first_order_n_m"], b["first_order_n_m"], rtol=0, atol=1e-18)
