"""magnetics and settling on /v1/simulate, /v1/simulate/table and /v1/plots/time-history: the columns, their units,
the rods on their loops, the field against the field model, the refusals, and no magnetics = today's answer."""

import io
import math

import numpy as np
import pyarrow as pa
import pyarrow.ipc as ipc
import pytest

from core.magnetics.field import field_lvlh, magnetic_field
from core.magnetics.rods import hysteresis_rod, limiting_loop
from core.orbit import circular_orbit

ROD = {"volume_m3": 7.5e-8, "coercivity_a_m": 12.0, "remanence_t": 0.004, "saturation_t": 0.027}
CUBESAT = {
    "inertia_kg_m2": [0.0419, 0.0419, 0.0067],
    "orbit": {"altitude_km": 600.0},
    "initial": {"alpha_deg": [20.0, 30.0, 10.0], "alpha_dot_rad_s": [0.01, -0.01, 0.005]},
    "duration": {"orbits": 3},
    "samples": 301,
}
"""A 3U CubeSat (4 kg, long axis z) with a few tenths of a degree per second of tip-off."""
FIELD = {"field": "aligned_dipole", "inclination_deg": 60.0}
MAGNETICS = {**FIELD, "magnet_a_m2": [0.0, 0.0, 0.3],
             "rods": [{"axis": [1.0, 0.0, 0.0], **ROD}, {"axis": [0.0, 1.0, 0.0], **ROD}]}
INACTIVE = [
    {**FIELD},
    {**FIELD, "magnet_a_m2": [0.0, 0.0, 0.0]},
    {**FIELD, "rods": [{"axis": [1.0, 0.0, 0.0], **ROD, "volume_m3": 0.0}]},
    {"field": "igrf", "inclination_deg": 97.0, "rods": [{"axis": [0.0, 1.0, 1.0], **ROD, "volume_m3": 0.0}] * 3},
]
"""magnetics blocks that exert no torque: no magnet (or a zero one), rods of zero volume."""
LOOP_ATOL_T = 1e-9
"""A rod's B lies between its limiting branches at its H: the integrator keeps the rod's state to its tolerance
(rtol ~1e-10 of Bs = 0.027 T: ~3e-12 T); 1e-9 T leaves room and is far below the loop's width (~0.008 T at H = 0)."""
FIELD_RTOL = 1e-12
"""|B| in body axes against the field model's |B| in LVLH: a rotation keeps the length to rounding."""


def simulate(client, body, path="/v1/simulate", **kw):
    r = client.post(path, json=body, **kw)
    assert r.status_code == 200, r.text
    return r


@pytest.mark.parametrize("block", INACTIVE, ids=["field only", "zero magnet", "zero-volume rod", "igrf probes"])
@pytest.mark.parametrize(("path", "extra", "accept"), [
    ("/v1/simulate", {}, "application/json"),
    ("/v1/simulate", {}, "text/csv"),
    ("/v1/simulate/table?format=arrow", {}, None),
    ("/v1/plots/time-history", {"format": "svg"}, None),
])
def test_no_torque_is_the_answer_without_magnetics_byte_for_byte(client, block, path, extra, accept):
    headers = {} if accept is None else {"Accept": accept}
    body = {**CUBESAT, **extra}
    without = simulate(client, body, path, headers=headers)
    with_block = simulate(client, {**body, "magnetics": block}, path, headers=headers)
    assert with_block.content == without.content
    assert with_block.headers["content-type"] == without.headers["content-type"]


def test_the_series_gain_the_field_and_each_rods_b_and_h(client):
    out = simulate(client, {**CUBESAT, "magnetics": MAGNETICS}).json()
    s, units = out["series"], out["units"]
    added = ["field_body_x_t", "field_body_y_t", "field_body_z_t", "rod_1_b_t", "rod_1_h_a_m", "rod_2_b_t",
             "rod_2_h_a_m"]
    assert list(s)[-len(added):] == added and out["magnetics"]["columns"] == added
    assert [units[c] for c in added] == ["T", "T", "T", "T", "A/m", "T", "A/m"]
    assert all(len(s[c]) == out["samples"] == 301 for c in added)
    assert out["magnetics"]["field"] == "aligned_dipole" and out["magnetics"]["magnet_a_m2"] == [0.0, 0.0, 0.3]
    assert out["magnetics"]["rods"][1] == {"axis": [0.0, 1.0, 0.0], **ROD}
    assert out["success"] and "jacobi_j" not in s  # a magnetic torque leaves no Jacobi integral


def test_the_field_in_body_axes_has_the_field_models_length(client):
    out = simulate(client, {**CUBESAT, "magnetics": MAGNETICS}).json()
    s = out["series"]
    b = np.column_stack([s[f"field_body_{a}_t"] for a in "xyz"])
    orbit = circular_orbit(altitude_m=600e3)
    reference = field_lvlh(magnetic_field("aligned_dipole", inclination_rad=math.radians(60.0)), orbit,
                           np.array(s["time_s"]))
    assert np.linalg.norm(b, axis=1) == pytest.approx(np.linalg.norm(reference, axis=1), rel=FIELD_RTOL)
    # H along each rod is the field's component along its axis over mu0
    assert np.array(s["rod_1_h_a_m"]) == pytest.approx(b[:, 0] / (4e-7 * math.pi), rel=1e-12)
    assert np.array(s["rod_2_h_a_m"]) == pytest.approx(b[:, 1] / (4e-7 * math.pi), rel=1e-12)


def test_each_rod_stays_inside_the_limiting_loop_of_its_h_and_moves_with_it(client):
    s = simulate(client, {**CUBESAT, "duration": {"orbits": 6}, "samples": 1201, "magnetics": MAGNETICS}).json()[
        "series"]
    rod = hysteresis_rod([1.0, 0.0, 0.0], ROD["volume_m3"], ROD["coercivity_a_m"], ROD["remanence_t"],
                         ROD["saturation_t"])
    moved = 0
    for k in (1, 2):
        h, b = np.array(s[f"rod_{k}_h_a_m"]), np.array(s[f"rod_{k}_b_t"])
        down, up = limiting_loop(rod, h)
        inside = (b <= down + LOOP_ATOL_T) & (b >= up - LOOP_ATOL_T)
        # a rod starts demagnetised (B = 0), outside the loop where |H| > Hc; once inside it never leaves
        first = int(np.argmax(inside))
        assert inside[first] and first < 50 and np.all(inside[first:]), (k, first, np.flatnonzero(~inside)[:5])
        assert np.all(np.abs(b) < ROD["saturation_t"])
        # B moves with H (the model's slope dB/dH is never negative): between samples H may turn back, so the
        # signs agree on most intervals, not all (93 % here; a B that ignored H would agree on about half)
        db, dh = np.diff(b), np.diff(h)
        assert np.mean(np.sign(db) == np.sign(dh)) > 0.85 and np.corrcoef(db, dh)[0, 1] > 0.5
        moved += int(np.sum(np.abs(db) > 1e-6))
    assert moved > 100  # the rods do follow the field, not just sit there


def test_the_table_and_csv_carry_the_magnetic_columns(client):
    body = {**CUBESAT, "samples": 11, "magnetics": MAGNETICS}
    csv = simulate(client, body, headers={"Accept": "text/csv"}).text
    header = csv.splitlines()[0].split(",")
    assert header[-7:] == ["field_body_x_t", "field_body_y_t", "field_body_z_t", "rod_1_b_t", "rod_1_h_a_m",
                           "rod_2_b_t", "rod_2_h_a_m"]
    arrow = simulate(client, body, "/v1/simulate/table?format=arrow").content
    table = ipc.open_stream(pa.BufferReader(arrow)).read_all()
    assert table.schema.field("rod_1_h_a_m").metadata[b"unit"] == b"A/m"
    assert table.schema.field("field_body_z_t").metadata[b"unit"] == b"T"


def test_the_time_history_picture_draws_the_magnetic_run(client):
    body = {**CUBESAT, "format": "svg", "width_px": 400, "height_px": 300}
    plain = simulate(client, body, "/v1/plots/time-history").content
    magnetic = simulate(client, {**body, "magnetics": MAGNETICS}, "/v1/plots/time-history").content
    assert magnetic.startswith(b"<?xml") and magnetic != plain


def test_given_axes_turn_the_magnet_the_rods_and_the_field():
    """A tensor whose principal axes are its given axes turned 30 deg about z: the given-axes request with the
    magnet and rods in given axes is the principal-axes request with them turned, and its field columns are the
    principal ones turned back."""
    from .conftest import make_client

    c30, s30 = math.cos(math.radians(30)), math.sin(math.radians(30))
    d = np.array([[c30, -s30, 0.0], [s30, c30, 0.0], [0.0, 0.0, 1.0]])  # given axes -> principal, columns
    moments = np.diag([0.036, 0.042, 0.0067])
    tensor = (d @ moments @ d.T).tolist()
    magnet_p, rod_p = np.array([0.0, 0.0, 0.3]), np.array([1.0, 0.0, 0.0])
    # a short run: the tumbling body's motion is chaotic, and the two runs' rounding differs (the turned inputs)
    short = {**CUBESAT, "duration": {"orbits": 0.3}, "samples": 61}
    given = {**short, "inertia_kg_m2": tensor, "body_axes": "given", "initial": {"alpha_deg": [0.0, 0.0, 0.0]},
             "magnetics": {**FIELD, "magnet_a_m2": (d @ magnet_p).tolist(),
                           "rods": [{"axis": (d @ rod_p).tolist(), **ROD}]}}
    principal = {**short, "inertia_kg_m2": [0.036, 0.042, 0.0067], "initial": {"alpha_deg": [0.0, 0.0, 0.0]},
                 "magnetics": {**FIELD, "magnet_a_m2": magnet_p.tolist(), "rods": [{"axis": rod_p.tolist(), **ROD}]}}
    with make_client() as client:
        g_out = simulate(client, given).json()
        g = g_out["series"]
        # the same motion: the principal axes start where the given axes' start puts them
        principal["initial"] = {"alpha_rad": g_out["initial"]["alpha_principal_rad"],
                                "alpha_dot_rad_s": g_out["initial"]["alpha_dot_principal_rad_s"]}
        p = simulate(client, principal).json()["series"]
    bg = np.column_stack([g[f"field_body_{a}_t"] for a in "xyz"])
    bp = np.column_stack([p[f"field_body_{a}_t"] for a in "xyz"])
    # b_given = D b_principal, row by row; 1e-11 T is 3e-7 of the 3e-5 T field: over 0.3 orbits the two runs
    # stay within the integrator's tolerance of each other, far below the 1e-5 T a field left unturned would show
    assert bg == pytest.approx(bp @ d.T, rel=0, abs=1e-11)
    assert g["rod_1_b_t"] == pytest.approx(p["rod_1_b_t"], rel=0, abs=1e-9)


@pytest.mark.parametrize(("change", "field", "message"), [
    ({"model": "linear"}, "model",
     "magnetics (a magnet and hysteresis rods) is simulated by the nonlinear model only: expected model nonlinear, "
     "found linear"),
    ({"orbit": {"perigee_altitude_km": 600.0, "eccentricity": 0.01}}, "orbit",
     "magnetics is simulated on circular orbits (the field models take one): expected eccentricity 0, found 0.01"),
    ({"magnetics": {**MAGNETICS, "rods": [{"axis": [0.0, 0.0, 0.0], **ROD}]}}, "magnetics.rods[0].axis",
     "a rod's axis must not be zero: expected a direction in body axes, found [0, 0, 0]"),
    ({"magnetics": {**MAGNETICS, "rods": [{"axis": [1.0, 0.0, 0.0], "coercivity_a_m": 12.0, "remanence_t": 0.004,
                                           "saturation_t": 0.027}]}}, "magnetics.rods[0]",
     "a rod with apparent values needs volume_m3 (m^3); found none"),
    ({"magnetics": {**MAGNETICS, "rods": [{"axis": [1.0, 0.0, 0.0], **ROD}] * 9}}, "magnetics.rods",
     "at most 8"),
    ({"magnetics": {**MAGNETICS, "field": "igrf", "epoch": "2040-01-01"}}, "magnetics",
     "epoch must lie within the IGRF coefficients, 1900-01-01 to 2030-01-01; found 2040-01-01T00:00:00"),
    ({"magnetics": {"field": "igrf", "magnet_a_m2": [0.0, 0.0, 0.3]}}, "magnetics.inclination_deg", "required"),
    ({"magnetics": None, "settling": {"reference": "field"}}, "settling",
     "settling with reference field measures the angle to the field along a run with magnetics: expected a "
     "magnetics block with a magnet or a rod of nonzero volume, found none"),
    ({"magnetics": FIELD, "settling": {"reference": "field", "axis": [0.0, 0.0, 1.0]}}, "settling",
     "settling with reference field measures the angle to the field along a run with magnetics"),
    ({"magnetics": {**FIELD, "rods": MAGNETICS["rods"]}, "settling": {"reference": "field"}}, "settling",
     "settling with reference field needs a body axis: expected settling.axis or a magnet (magnetics.magnet_a_m2 "
     "not zero); found neither"),
    ({"settling": {"reference": "lvlh", "axis": [0.0, 0.0, 1.0]}}, "settling",
     "settling.axis goes with reference field (lvlh measures the whole rotation); found reference lvlh with an axis"),
    ({"settling": {"angle_deg": 0.0}}, "settling.angle_deg", "must be >= 1e-06"),
    ({"magnetics": None, "model": "linear", "settling": {"reference": "lvlh"}}, "settling",
     "settling is measured on the nonlinear model's attitude: expected model nonlinear, found linear"),
])
def test_refusals_name_the_field_and_say_why(client, change, field, message):
    r = client.post("/v1/simulate", json={**CUBESAT, "magnetics": MAGNETICS, **change})
    assert r.status_code == 422, r.text
    errors = r.json()["errors"]
    assert any(e["field"] == field and message in e["message"] for e in errors), errors


def test_the_picture_refuses_the_linear_model_beside_magnetics(client):
    r = client.post("/v1/plots/time-history", json={**CUBESAT, "magnetics": MAGNETICS,
                                                    "models": ["nonlinear", "linear"]})
    assert r.status_code == 422 and r.json()["errors"][0]["field"] == "models"


def _settling_index(angle: np.ndarray, threshold: float) -> int | None:
    """First sample from which angle stays <= threshold to the end (None if the last one is above it)."""
    if angle[-1] > threshold:
        return None
    above = np.flatnonzero(angle > threshold)
    return 0 if above.size == 0 else int(above[-1]) + 1


def test_settling_within_the_field_is_read_off_the_series(client):
    body = {**CUBESAT, "duration": {"orbits": 6}, "samples": 601, "magnetics": MAGNETICS,
            "settling": {"reference": "field", "angle_deg": 40.0}}
    out = simulate(client, body).json()
    s, st = out["series"], out["settling"]
    b = np.column_stack([s[f"field_body_{a}_t"] for a in "xyz"])
    angle = np.degrees(np.arccos(np.clip(b[:, 2] / np.linalg.norm(b, axis=1), -1.0, 1.0)))  # the magnet is on z
    i = _settling_index(angle, 40.0)
    assert st["reference"] == "field" and st["axis"] == [0.0, 0.0, 1.0] and st["angle_deg"] == 40.0
    assert st["final_angle_deg"] == pytest.approx(angle[-1], abs=1e-9)
    assert st["settled"] == (i is not None)
    if i is not None:
        assert st["settling_time_s"] == s["time_s"][i]
        assert st["settling_time_days"] == pytest.approx(s["time_s"][i] / 86400.0, rel=1e-15)
        assert st["settling_time_orbits"] == pytest.approx(s["time_s"][i] / out["orbit"]["period_s"], rel=1e-15)
    else:
        assert st["settling_time_s"] is None


def test_settling_from_lvlh_without_magnetics_is_read_off_the_quaternion(client):
    body = {**CUBESAT, "inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0},
            "initial": {"alpha_deg": [5.0, 5.0, 5.0]}, "duration": {"orbits": 4}, "samples": 401,
            "damper": {"kind": "rate", "coefficients_n_m_s": [0.5, 0.5, 0.5]},
            "attitude_output": {"frame": "lvlh", "representation": "quaternion_scalar_first"},
            "settling": {"reference": "lvlh", "angle_deg": 2.0}}
    out = simulate(client, body).json()
    s, st = out["series"], out["settling"]
    rotation = np.degrees(2.0 * np.arccos(np.clip(np.abs(np.array(s["lvlh_quaternion_scalar_first_q0"])), 0, 1)))
    i = _settling_index(rotation, 2.0)
    assert i is not None and 0 < i, "the damped body (8.8 deg at first) should come within 2 deg in 4 orbits"
    assert st["settled"] and st["settling_time_s"] == s["time_s"][i] and st["axis"] is None
    assert "magnetics" not in out


def test_settling_alone_adds_only_the_settling_key(client):
    body = {**CUBESAT, "samples": 11}
    plain = simulate(client, body).json()
    settled = simulate(client, {**body, "settling": {"reference": "lvlh"}}).json()
    assert list(settled) == [*plain, "settling"]
    assert {k: v for k, v in settled.items() if k != "settling"} == plain


def test_an_arrow_table_of_the_series_is_readable(client):
    """The table's schema metadata holds the rest of the JSON answer, magnetics and settling included."""
    body = {**CUBESAT, "samples": 11, "magnetics": MAGNETICS, "settling": {"angle_deg": 30.0}}
    table = ipc.open_stream(io.BytesIO(simulate(client, body, "/v1/simulate/table?format=arrow").content)).read_all()
    import json

    meta = json.loads(table.schema.metadata[b"gg_attitude"])
    assert meta["magnetics"]["columns"][0] == "field_body_x_t" and meta["settling"]["reference"] == "field"
