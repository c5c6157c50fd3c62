"""Mission-design tools over HTTP: batch stability, orientations, robustness, mass models, attitude conventions.

Each endpoint is checked against the single-design endpoints it must agree with (/v1/stability,
/v1/simulate, /v1/torque), against textbook formulas, and with tables of bad requests.
"""

import io
import math
import re
from itertools import product

import numpy as np
import orjson
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from core.attitude import conventions as cv
from core.attitude.frames import a_123, dcm_from_quaternion
from core.attitude.gravity_gradient import gg_torque_point_masses
from core.constants import MU_EARTH_M3_S2
from core.orbit import circular_orbit
from tests.strategies import distinct_moments, euler_angles, nonphysical_rows, physical_moments, unit_quaternions

from .conftest import LAGRANGE, make_client

LEO = {"altitude_km": 500.0}  # a circular orbit 500 km up
ORBIT = circular_orbit(altitude_m=500e3)
N = ORBIT.mean_motion_rad_s
FREQ_RTOL = 1e-13
"""Batch and single endpoint evaluate the same root formulas; a few ulp for numpy's vectorised sqrt."""


def post(client, path, body, status=200, **kw):
    r = client.post(path, json=body, **kw)
    assert r.status_code == status, r.text
    return r.json()


# --- batch stability ------------------------------------------------------------------------------

JSON_BAD_KINDS = ("zero", "negative", "triangle")
"""Non-physical rows JSON can carry (it has no NaN or Infinity)."""


@st.composite
def json_design_batches(draw, max_rows=10):
    n = draw(st.integers(1, max_rows))
    rows, bad = [], []
    for r in range(n):
        if draw(st.integers(0, 3)) == 0:
            rows.append(draw(nonphysical_rows().filter(lambda mk: mk[1] in JSON_BAD_KINDS))[0])
            bad.append(r)
        else:
            rows.append(draw(physical_moments()))
    return np.array(rows), bad


def single(client, moments, orbit=LEO):
    """/v1/stability of one design: (status, body)."""
    r = client.post("/v1/stability", json={"inertia_kg_m2": [float(v) for v in moments], "orbit": orbit})
    return r.status_code, r.json()


def assert_row_is_the_single_answer(cols, i, one, freq_rtol=FREQ_RTOL):
    assert cols["error"][i] is None
    assert [cols["kx"][i], cols["ky"][i], cols["kz"][i]] == [one["k"]["kx"], one["k"]["ky"], one["k"]["kz"]]
    assert cols["verdict"][i] == one["verdict"]
    assert (cols["region_id"][i] or None) == one["region"]["id"]
    assert cols["pitch_verdict"][i] == one["mode_verdicts"]["pitch"]
    assert cols["roll_yaw_verdict"][i] == one["mode_verdicts"]["roll_yaw"]
    want = {m["name"]: m["frequency_rad_s"] for m in one["modes"]}
    for name in ("pitch", "roll_yaw_fast", "roll_yaw_slow"):
        assert cols[f"{name}_frequency_rad_s"][i] == pytest.approx(want[name], rel=freq_rtol, abs=0)
    cond = {c["name"]: c["value"] for c in one["conditions"]}
    for name in ("pitch", "roll_yaw_product", "roll_yaw_sum", "roll_yaw_discriminant"):
        assert cols[f"condition_{name}"][i] == cond[name]


INCLUDE_ALL = ["mode_verdicts", "growth_rates", "conditions", "mean_motion", "inertia"]


@settings(max_examples=30)
@given(json_design_batches())
def test_batch_rows_equal_the_single_endpoint_and_bad_rows_leave_the_rest_alone(client, batch):
    rows, bad = batch
    body = {"inertia_kg_m2": rows.tolist(), "orbit": LEO, "include": INCLUDE_ALL}
    out = post(client, "/v1/batch/stability", body)
    cols = out["columns"]
    assert out["rows"] == len(rows) and out["error_rows"] == len(bad)
    assert [e["row"] for e in out["errors"]] == bad
    assert all(len(v) == len(rows) for v in cols.values())
    for i, m in enumerate(rows):
        status, one = single(client, m)
        if i in bad:
            assert status == 422
            # the same message, the field named with the row
            assert cols["error"][i] == one["errors"][0]["message"].replace("inertia_kg_m2", f"inertia_kg_m2[{i}]", 1)
            assert cols["kx"][i] is None and cols["verdict"][i] is None and cols["region_id"][i] is None
        else:
            assert status == 200
            assert_row_is_the_single_answer(cols, i, one)
    good = [i for i in range(len(rows)) if i not in bad]
    if good:  # the other rows are unaffected: the good rows alone give the same answers
        alone = post(client, "/v1/batch/stability", {**body, "inertia_kg_m2": rows[good].tolist()})["columns"]
        for name, values in alone.items():
            assert [cols[name][i] for i in good] == values, name
    # CSV in and out says the same
    csv_in = "Ix,Iy,Iz\n" + "\n".join(",".join(repr(float(v)) for v in r) for r in rows) + "\n"
    r = client.post("/v1/batch/stability", params={**LEO, "include": ",".join(INCLUDE_ALL)}, content=csv_in,
                    headers={"Content-Type": "text/csv"})
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/csv")
    assert_csv_equals_columns(r.text, cols)


def assert_csv_equals_columns(text, cols):
    lines = text.splitlines()
    header = lines[0].split(",")
    assert header == list(cols)
    import csv

    for i, row in enumerate(csv.reader(io.StringIO("\n".join(lines[1:])))):
        for name, cell in zip(header, row, strict=True):
            want = cols[name][i]
            if want is None:
                assert cell == ""
            elif isinstance(want, str):
                assert cell == want
            else:
                assert float(cell) == want, (name, i)


def test_batch_per_row_orbits_equal_the_single_endpoint(client):
    rows = [[100.0, 200.0, 250.0], [200.0, 250.0, 100.0], [100.0, 200.0, 250.0], [100.0, 200.0, 250.0]]
    alts = [500.0, 36000.0, -1.0, 800.0]
    out = post(client, "/v1/batch/stability", {"inertia_kg_m2": rows, "orbits": {"altitude_km": alts},
                                                "include": INCLUDE_ALL})
    cols = out["columns"]
    assert out["orbit"] is None
    assert cols["error"][2] == "orbits.altitude_km[2] must be > 0 and <= 1e+09, found -1"
    for i in (0, 1, 3):
        status, one = single(client, rows[i], {"altitude_km": alts[i]})
        assert cols["mean_motion_rad_s"][i] == pytest.approx(one["mean_motion_rad_s"], rel=1e-15)
        assert_row_is_the_single_answer(cols, i, one, freq_rtol=1e-14)
    # a fourth CSV column does the same
    csv_in = "Ix,Iy,Iz,altitude_km\n" + "\n".join(",".join(map(str, r + [a])) for r, a in zip(rows, alts, strict=True))
    r = client.post("/v1/batch/stability", content=csv_in, params={"include": ",".join(INCLUDE_ALL)},
                    headers={"Content-Type": "text/csv", "Accept": "application/json"})
    assert r.status_code == 200
    assert r.json()["columns"]["error"][2] == "altitude_km[2] must be > 0 and <= 1e+09, found -1"
    for name in cols:
        if name != "error":
            assert r.json()["columns"][name] == cols[name], name


def test_batch_other_orbit_sizes_and_central_body(client):
    rows = [[100.0, 200.0, 250.0]]
    for orbit in ({"period_s": 5400.0}, {"radius_km": 7000.0}, {"mean_motion_rad_s": 0.001},
                  {"altitude_km": 100.0, "mu_km3_s2": 4902.8, "body_radius_km": 1737.4}):
        cols = post(client, "/v1/batch/stability", {"inertia_kg_m2": rows, "orbit": orbit,
                                                    "include": INCLUDE_ALL})["columns"]
        _, one = single(client, rows[0], orbit)
        assert cols["mean_motion_rad_s"][0] == one["mean_motion_rad_s"]
        assert_row_is_the_single_answer(cols, 0, one)
        size = next(k for k in orbit if k in ("period_s", "radius_km", "mean_motion_rad_s", "altitude_km"))
        per_row = {**orbit, size: [orbit[size]]}
        cols2 = post(client, "/v1/batch/stability", {"inertia_kg_m2": rows, "orbits": per_row,
                                                     "include": INCLUDE_ALL})["columns"]
        assert cols2["mean_motion_rad_s"][0] == pytest.approx(one["mean_motion_rad_s"], rel=1e-15)
    out = post(client, "/v1/batch/stability", {"inertia_kg_m2": rows * 2, "orbits": {"period_s": [3000.0, 5400.0]}})
    assert "inside the central body" in out["columns"]["error"][0] and out["columns"]["error"][1] is None


def test_batch_response_shape_defaults_and_csv(client):
    body = {"inertia_kg_m2": [[100, 200, 250], [50, 100, 200], [100, 200, 200]], "orbit": LEO}
    r = client.post("/v1/batch/stability", json=body)
    assert r.status_code == 200 and r.headers["x-batch-rows"] == "3" and r.headers["x-batch-error-rows"] == "1"
    out = r.json()
    assert list(out["columns"]) == ["kx", "ky", "kz", "pitch_frequency_rad_s", "roll_yaw_fast_frequency_rad_s",
                                    "roll_yaw_slow_frequency_rad_s", "stability_margin", "region_id", "verdict",
                                    "nearest_boundary", "error"]
    assert set(out["units"]) == set(out["columns"])
    cols = out["columns"]
    assert cols["region_id"] == [1, None, 0] and cols["verdict"] == ["stable", None, "neutral"]
    assert cols["stability_margin"][0] == pytest.approx(0.25 / math.sqrt(2))  # Ky = Kx line, Kx 0.5, Ky 0.75
    assert cols["nearest_boundary"] == ["kz_zero", None, "kx_zero"] and cols["stability_margin"][2] == 0.0
    assert out["orbit"]["altitude_km"] == 500.0 and out["region_names"]["1"] == "Lagrange"
    csv = client.post("/v1/batch/stability", json=body, headers={"Accept": "text/csv"})
    assert csv.headers["content-disposition"] == 'attachment; filename="stability.csv"'
    assert_csv_equals_columns(csv.text, cols)
    assert csv.text.splitlines()[2].endswith(',"inertia_kg_m2[1] violates the triangle inequality: Ix + Iy = 150 < Iz '
                                             '= 200"')
    # a CSV body answers in CSV by default; curl's Accept */* too
    r = client.post("/v1/batch/stability?altitude_km=500", content=b"Ix,Iy,Iz\r\n100,200,250\r\n",
                    headers={"Content-Type": "text/csv", "Accept": "*/*"})
    assert r.headers["content-type"].startswith("text/csv") and r.text.splitlines()[1].startswith("0.5,0.75,0.4,")


def test_batch_of_100000_designs_fits_the_default_limits(client):
    s = np.random.default_rng(3).uniform(1.0, 1000.0, (100_000, 3))
    rows = np.column_stack([s[:, 1] + s[:, 2], s[:, 0] + s[:, 2], s[:, 0] + s[:, 1]])
    rows[7] = [1.0, 1.0, 3.0]
    body = orjson.dumps({"inertia_kg_m2": rows, "orbit": LEO}, option=orjson.OPT_SERIALIZE_NUMPY)
    assert len(body) > 1_048_576  # more than GG_MAX_BODY_BYTES: the batch route has its own limit
    r = client.post("/v1/batch/stability", content=body, headers={"Content-Type": "application/json"})
    assert r.status_code == 200, r.text[:300]
    out = orjson.loads(r.content)
    assert out["rows"] == 100_000 and out["error_rows"] == 1 and out["errors"][0]["row"] == 7
    assert len(out["columns"]["verdict"]) == 100_000


BATCH_BAD_JSON = [
    ({"inertia_kg_m2": [[1, 2]], "orbit": LEO}, "inertia_kg_m2[0]", r"must be \[Ix, Iy, Iz\], three numbers"),
    ({"inertia_kg_m2": [[1, 2, True]], "orbit": LEO}, "inertia_kg_m2[0][2]", r"must be a number, found true"),
    ({"inertia_kg_m2": [[1, 2, "3"]], "orbit": LEO}, "inertia_kg_m2[0][2]", r'must be a number, found "3"'),
    ({"inertia_kg_m2": [[1, 2, 3], 4], "orbit": LEO}, "inertia_kg_m2[1]", r"must be \[Ix, Iy, Iz\]"),
    ({"inertia_kg_m2": [], "orbit": LEO}, "inertia_kg_m2", r"must have at least 1 row"),
    ({"inertia_kg_m2": [1, 2, 3], "orbit": LEO}, "inertia_kg_m2[0]", r"must be \[Ix, Iy, Iz\]"),
    ({"inertia_kg_m2": "x", "orbit": LEO}, "inertia_kg_m2", r"must be a list of \[Ix, Iy, Iz\] rows"),
    ({"orbit": LEO}, "inertia_kg_m2", r"is required"),
    ({"inertia_kg_m2": [[1, 2, 2]]}, None,
     r"give orbit \(one for every row\) or orbits \(one per row\); found neither"),
    ({"inertia_kg_m2": [[1, 2, 2]], "orbit": LEO, "orbits": {"altitude_km": [500]}}, None, r"found both"),
    ({"inertia_kg_m2": [[1, 2, 2]], "orbt": LEO}, "orbt", r"is not a known field \(did you mean orbit\?\)"),
    ({"inertia_kg_m2": [[1, 2, 2]], "orbit": {"altitude_kms": 500}}, "orbit.altitude_kms",
     r"did you mean altitude_km\?"),
    ({"inertia_kg_m2": [[1, 2, 2]], "orbit": {"altitude_km": -5}}, "orbit.altitude_km", r"must be > 0, found -5"),
    ({"inertia_kg_m2": [[1, 2, 2]], "orbit": {"period_s": 3000}}, "orbit", r"orbit radius must exceed the body"),
    ({"inertia_kg_m2": [[1, 2, 2]], "orbit": {"perigee_altitude_km": 500, "eccentricity": 0.1}},
     "orbit.eccentricity", r"eccentric orbits are supported by /v1/simulate"),
    ({"inertia_kg_m2": [[1, 2, 2]], "orbits": {"altitude_km": [1, 2]}}, "orbits.altitude_km",
     r"one value per row of inertia_kg_m2: expected 1, found 2"),
    ({"inertia_kg_m2": [[1, 2, 2]], "orbits": {"altitude_km": [1], "period_s": [1]}}, "orbits",
     r"give exactly one of altitude_km, radius_km, period_s, mean_motion_rad_s .*; found altitude_km, period_s"),
    ({"inertia_kg_m2": [[1, 2, 2]], "orbits": {"altitude_km": [False]}}, "orbits.altitude_km[0]",
     r"must be a number, found false"),
    ({"inertia_kg_m2": [[1, 2, 2]], "orbits": {"altitude_km": [1], "mu_km3_s2": -1}}, "orbits.mu_km3_s2",
     r"must be > 0"),
    ({"inertia_kg_m2": [[1, 2, 2]], "orbits": {"altitudes_km": [1]}}, "orbits.altitudes_km",
     r"is not a known field \(did you mean altitude_km\?\)"),
    ({"inertia_kg_m2": [[1, 2, 2]], "orbit": LEO, "include": ["foo"]}, "include",
     r"must name column groups from mode_verdicts, growth_rates, conditions, mean_motion, inertia; found foo"),
]


@pytest.mark.parametrize("body, field, message", BATCH_BAD_JSON, ids=[m[:40] for _, _, m in BATCH_BAD_JSON])
def test_batch_malformed_json_gets_422_naming_row_and_field(client, body, field, message):
    r = client.post("/v1/batch/stability", json=body)
    assert r.status_code == 422, r.text
    out = r.json()
    assert set(out) == {"detail", "errors"}
    assert any(re.search(message, e["message"]) for e in out["errors"]), out
    if field is not None:
        assert field in [e["field"] for e in out["errors"]], out


BATCH_BAD_CSV = [
    ("Ix,Iy,Iz\n100,200\n", {"altitude_km": "500"}, r"^row 0 \(line 2\) has 2 fields, expected 3 \(Ix, Iy, Iz\)$"),
    ("Ix,Iy,Iz\n100,200,250\n1,2,x\n", {"altitude_km": "500"},
     r"^row 1 \(line 3\), column Iz: cannot read 'x' as a number$"),
    ("Ix,Iy,Iz\n100,200,250\n\n1,2,2\n", {"altitude_km": "500"}, r"row 1 \(line 3\) has 1 fields, expected 3"),
    ("Ix,Iy,Iz\n1,2,nan\n", {"altitude_km": "500"}, r"row 0 \(line 2\), column Iz: must be a finite number, found nan"),
    ("Ix,Iy,Iz\n1,inf,2\n", {"altitude_km": "500"}, r"column Iy: must be a finite number, found inf"),
    ("Ix,Iy,Iq\n1,2,2\n", {"altitude_km": "500"}, r"the first line must be the header Ix,Iy,Iz"),
    ("100,200,250\n", {"altitude_km": "500"}, r"the first line must be the header"),
    ("Ix,Iy,Iz\n", {"altitude_km": "500"}, r"has a header but no data rows"),
    ("Ix,Iy,Iz\n1,2,2\n", {}, r"give the orbit: a fourth CSV column .* found none"),
    ("Ix,Iy,Iz\n1,2,2\n", {"altitude_km": "500", "period_s": "5400"}, r"found altitude_km, period_s"),
    ("Ix,Iy,Iz\n1,2,2\n", {"altitude_km": "five"}, r"must be a number, found 'five'"),
    ("Ix,Iy,Iz\n1,2,2\n", {"altitude_km": "-5"}, r"must be > 0, found -5"),
    ("Ix,Iy,Iz\n1,2,2\n", {"altitude": "500"}, r"is not a known query parameter"),
    ("Ix,Iy,Iz,altitude_km\n1,2,2,500\n", {"altitude_km": "500"}, r"gives each row's orbit; do not also give"),
    ("Ix,Iy,Iz,altitude_km\n1,2,2\n", {}, r"row 0 \(line 2\) has 3 fields, expected 4"),
]


@pytest.mark.parametrize("text, query, message", BATCH_BAD_CSV, ids=[m[:40] for _, _, m in BATCH_BAD_CSV])
def test_batch_malformed_csv_gets_422_naming_row_and_column(client, text, query, message):
    r = client.post("/v1/batch/stability", params=query, content=text.encode(), headers={"Content-Type": "text/csv"})
    assert r.status_code == 422, r.text
    assert any(re.search(message, e["message"]) for e in r.json()["errors"]), r.json()


def test_batch_csv_accepts_what_json_cannot_spell(client):
    r = client.post("/v1/batch/stability?altitude_km=500", content=b"ix_kg_m2, iy_kg_m2, IZ\n100., 2e2 ,+250\n",
                    headers={"Content-Type": "text/csv", "Accept": "application/json"})
    assert r.status_code == 200, r.text
    assert r.json()["columns"]["kx"] == [0.5]


def test_batch_media_types_limits_and_body_size():
    with make_client(max_batch_rows=3, max_batch_body_bytes=3000, max_body_bytes=200) as c:
        limits = c.get("/v1/info").json()["limits"]
        assert (limits["max_batch_rows"], limits["max_batch_body_bytes"]) == (3, 3000)
        rows = [[100.0, 200.0, 250.0]] * 4
        r = c.post("/v1/batch/stability", json={"inertia_kg_m2": rows, "orbit": LEO})
        assert r.status_code == 422
        assert r.json()["errors"][0] == {"field": "inertia_kg_m2", "message":
                                         "inertia_kg_m2 has 4 rows; the limit is 3 (GG_MAX_BATCH_ROWS)"}
        r = c.post("/v1/batch/stability?altitude_km=500", content=b"Ix,Iy,Iz\n" + b"1,2,2\n" * 4,
                   headers={"Content-Type": "text/csv"})
        assert r.status_code == 422 and "the limit is 3 (GG_MAX_BATCH_ROWS)" in r.json()["detail"]
        # the batch route has its own body limit; other routes keep GG_MAX_BODY_BYTES
        assert c.post("/v1/batch/stability", json={"inertia_kg_m2": rows[:3], "orbit": LEO}).status_code == 200
        r = c.post("/v1/stability", json={**LAGRANGE, "model": "gravity_gradient", "pad": "x" * 300})
        assert r.status_code == 413 and "(GG_MAX_BODY_BYTES)" in r.json()["detail"]
        r = c.post("/v1/batch/stability", content=b"Ix,Iy,Iz\n" + b"1,2,2\n" * 600,
                   headers={"Content-Type": "text/csv"})
        assert r.status_code == 413
        assert r.json()["detail"] == ("body: the request body is 3609 bytes; the limit is 3000 bytes "
                                      "(GG_MAX_BATCH_BODY_BYTES)")
        r = c.post("/v1/batch/stability", content=b"x", headers={"Content-Type": "text/plain"})
        assert r.status_code == 415 and "Content-Type: text/csv" in r.json()["detail"]
        r = c.post("/v1/batch/stability", json={"inertia_kg_m2": rows[:1], "orbit": LEO},
                   headers={"Accept": "application/xml"})
        assert r.status_code == 406
        r = c.post("/v1/batch/stability?altitude_km=500", json={"inertia_kg_m2": rows[:1], "orbit": LEO})
        assert r.status_code == 422 and "apply to CSV bodies" in r.json()["detail"]
        r = c.post("/v1/batch/stability", content=b'{"inertia_kg_m2": [[1e999, 1, 1]], "orbit": {"altitude_km": 5}}',
                   headers={"Content-Type": "application/json"})
        assert r.status_code == 422 and "not valid JSON" in r.json()["detail"]
        r = c.post("/v1/batch/stability", json={"inertia_kg_m2": [[1e20, 1e20, 1e20]], "orbit": LEO})
        assert r.json()["columns"]["error"] == ["inertia_kg_m2[0][0] must be at most 1e+15 kg m^2 in magnitude, "
                                                "found 1e+20"]


# --- orientations -----------------------------------------------------------------------------------


@settings(max_examples=8)
@given(distinct_moments(), st.booleans())
def test_orientations_lagrange_exactly_where_smallest_is_radial_and_largest_orbit_normal(client, m, as_tensor):
    if as_tensor:  # a tensor in axes turned away from the principal ones
        rot = a_123([0.3, -0.2, 0.5])
        given_inertia = (rot.T @ np.diag(m) @ rot).tolist()
    else:
        given_inertia = m.tolist()
    out = post(client, "/v1/orientations", {"inertia_kg_m2": given_inertia, "orbit": LEO})
    moments_p = np.array(out["inertia"]["principal_moments_kg_m2"])
    tensor = np.array(given_inertia) if as_tensor else np.diag(m)
    assert out["assignments_count"] == 24 and [o["rank"] for o in out["options"]] == [1, 2, 3, 4, 5, 6]
    labels, lagrange = set(), 0
    for o in out["options"]:
        assert len(o["assignments"]) == 4
        smallest_radial = o["moments_kg_m2"][0] == moments_p.min()
        largest_normal = o["moments_kg_m2"][2] == moments_p.max()
        assert (o["region"]["id"] == 1) == (smallest_radial and largest_normal)
        lagrange += o["region"]["id"] == 1
        for a in o["assignments"]:
            labels.add(a["label"])
            d = np.array(a["dcm_body_from_given"])
            body = d @ tensor @ d.T  # the tensor in the flown body axes: diagonal, this option's moments
            np.testing.assert_allclose(body, np.diag(o["moments_kg_m2"]), atol=1e-9 * moments_p.max())
            one = post(client, "/v1/stability", {"inertia_kg_m2": body.tolist(), "orbit": LEO})  # as a tensor
            assert one["verdict"] == o["verdict"] and one["region"] == o["region"]
            np.testing.assert_allclose([md["frequency_rad_s"] for md in one["modes"]],
                                       [md["frequency_rad_s"] for md in o["modes"]], rtol=1e-9)
            q = np.array(a["quaternion_given_from_lvlh"])
            np.testing.assert_allclose(dcm_from_quaternion(q), d.T, atol=1e-12)
    assert lagrange == 1 and len(labels) == 24
    assert out["options"][0]["verdict"] == "stable"
    assert out["best"].startswith("stable (")


def test_orientations_of_a_mass_model_and_the_sign_variants(client):
    parts = [{"kind": "box", "mass_kg": 120.0, "size_m": [1.0, 2.0, 3.0]}]  # Ix 130, Iy 100, Iz 50
    out = post(client, "/v1/orientations", {"mass_model": {"parts": parts}, "orbit": LEO})
    assert out["inertia"]["given_as"] == "mass_model" and out["inertia"]["mass_model"]["total_mass_kg"] == 120.0
    best = out["options"][0]
    assert best["region"]["name"] == "Lagrange" and best["principal_axes_on_lvlh"] == [3, 2, 1]
    assert best["moments_kg_m2"] == pytest.approx([50.0, 100.0, 130.0])
    assert sorted(a["label"] for a in best["assignments"]) == sorted(
        ["x=+3 y=+2 z=-1", "x=+3 y=-2 z=+1", "x=-3 y=+2 z=+1", "x=-3 y=-2 z=-1"])
    assert "principal axis 3 (50 kg m^2) radial" in out["best"]


# --- robustness -----------------------------------------------------------------------------------


def corners(moments, eps):
    return [list(np.asarray(moments) * (1.0 + eps * np.array(s))) for s in product((-1.0, 1.0), repeat=3)]


@pytest.mark.parametrize("moments", [[100.0, 200.0, 250.0], [100.0, 190.0 / 1.05, 190.0 / 1.05 - 90.0]])
def test_robustness_eps_is_tight_at_the_endpoint(client, moments):
    out = post(client, "/v1/robustness", {"inertia_kg_m2": moments, "orbit": LEO})
    tol = out["inertia_tolerance"]
    verdict = out["verdict"]
    assert verdict == "stable" and tol["limited_by"] == "verdict"
    eps = tol["eps"]
    # every physical body of the box at eps keeps the verdict (corners and a random fill), checked by the batch
    rng = np.random.default_rng(5)
    fill = np.asarray(moments) * (1.0 + eps * rng.uniform(-1.0, 1.0, (3000, 3)))
    rows = corners(moments, eps) + fill.tolist()
    cols = post(client, "/v1/batch/stability", {"inertia_kg_m2": rows, "orbit": LEO})["columns"]
    assert {v for v, e in zip(cols["verdict"], cols["error"], strict=True) if e is None} == {verdict}
    # ... and just beyond eps a body does not: the reported worst case, by the single endpoint
    worst = tol["worst_case"]
    _, one = single(client, worst["moments_kg_m2"])
    assert one["verdict"] == worst["verdict"] != verdict
    ratio = np.asarray(worst["moments_kg_m2"]) / np.asarray(moments) - 1.0
    assert eps < np.max(np.abs(ratio)) <= eps + tol["eps_tol"] + 1e-12  # the bisection's upper end
    # Lagrange: Kz = 0 or Kx = 0 is reached first at a corner, closed form min over the two
    if moments == [100.0, 200.0, 250.0]:
        ix, iy, iz = moments
        assert eps == pytest.approx(min((iy - ix) / (iy + ix), (iz - iy) / (iz + iy)), abs=2e-9)
    margins = out["k_plane_margins"]
    assert margins["signed_margin"] == margins["distance"] > 0
    assert len(margins["boundaries"]) == 4


def max_abs_alpha(client, moments, alpha0, orbits, rtol):
    body = {"inertia_kg_m2": moments, "orbit": LEO, "initial": {"alpha_rad": list(alpha0)},
            "duration": {"orbits": orbits}, "samples": int(math.ceil(orbits * 360)) + 1, "rtol": rtol}
    s = post(client, "/v1/simulate", body)["series"]
    return max(max(abs(v) for v in s[f"alpha_{a}_rad"]) for a in "xyz")


def test_robustness_bounded_angles_hold_on_either_side_by_direct_simulation(client):
    m = [100.0, 200.0, 250.0]
    out = post(client, "/v1/robustness", {"inertia_kg_m2": m, "orbit": LEO, "simulate": True, "orbits": 2.0,
                                          "threshold_deg": 30.0, "angle_tol_deg": 0.1})
    sim = out["simulation"]
    thr = sim["threshold_rad"]
    assert thr == pytest.approx(math.radians(30.0)) and sim["orbits"] == 2.0
    assert [a["axis"] for a in sim["bounded_initial_angles"]] == ["x", "y", "z", "combined"]
    limited = [a for a in sim["bounded_initial_angles"] if a["first_unbounded_rad"] is not None]
    assert limited  # roll-yaw coupling limits some axes below the threshold
    for a in sim["bounded_initial_angles"]:
        e = np.array(a["initial_alpha_rad"]) / a["angle_rad"]
        assert max_abs_alpha(client, m, a["angle_rad"] * e, 2.0, sim["rtol"]) <= thr
        if a["first_unbounded_rad"] is not None:
            assert a["first_unbounded_rad"] - a["angle_rad"] <= math.radians(0.1)
            assert max_abs_alpha(client, m, a["first_unbounded_rad"] * e, 2.0, sim["rtol"]) > thr
    pitch = sim["pitch_linear_validity"]
    assert pitch["rel_error"] == 0.01 and pitch["amplitude_deg"] == pytest.approx(11.5, abs=0.1)
    assert sim["pitch_note"] is None
    ry = sim["roll_yaw_linear_validity"]
    assert sim["roll_yaw_note"] is None and ry["rel_error"] == 0.01
    assert [md["name"] for md in ry["modes"]] == ["roll_yaw_fast", "roll_yaw_slow"]
    for md in ry["modes"]:
        assert 0 < md["amplitude_deg"] < 60 and md["amplitude_rad"] == pytest.approx(math.radians(md["amplitude_deg"]))
        assert abs(md["frequency_rad_s"] / md["linear_frequency_rad_s"] - 1) == pytest.approx(0.01, rel=0.02)


def test_robustness_of_a_pitch_unstable_design_and_the_limits(client):
    out = post(client, "/v1/robustness", {"inertia_kg_m2": [200.0, 100.0, 250.0], "orbit": LEO, "simulate": True,
                                          "orbits": 1.0, "angle_tol_deg": 0.5, "axes": ["z"]})
    assert out["verdict"] == "unstable" and out["k_plane_margins"]["signed_margin"] < 0
    sim = out["simulation"]
    assert sim["pitch_linear_validity"] is None and "Kz" in sim["pitch_note"]
    assert sim["roll_yaw_linear_validity"] is None and "not applicable" in sim["roll_yaw_note"]
    assert sim["bounded_initial_angles"][0]["angle_rad"] < math.radians(1.0)
    assert post(client, "/v1/robustness", {"inertia_kg_m2": [100, 200, 200], "orbit": LEO})["inertia_tolerance"][
        "limited_by"] == "boundary"
    with make_client(max_robustness_orbits=2.0, min_robustness_angle_tol_rad=1e-3, max_robustness_runs=20) as c:
        for body, field, message in [
            ({"orbits": 3.0}, "orbits", r"orbits = 3 exceeds the limit of 2 orbits \(GG_MAX_ROBUSTNESS_ORBITS\)"),
            ({"orbits": 1.0, "angle_tol_deg": 0.01}, "angle_tol_deg",
             r"finer than the limit of 0.001 rad \(GG_MIN_ROBUSTNESS_ANGLE"),
            ({"orbits": 1.0}, "angle_tol_deg",
             r"the request plans \d+ nonlinear runs .*the limit is 20 \(GG_MAX_ROBUSTNESS_RUNS\)"),
        ]:
            r = c.post("/v1/robustness", json={**LAGRANGE, "simulate": True, **body})
            assert r.status_code == 422 and r.json()["errors"][0]["field"] == field
            assert re.search(message, r.json()["detail"]), r.json()
        # without simulate the limits do not apply
        assert c.post("/v1/robustness", json={**LAGRANGE, "orbits": 3.0}).status_code == 200


# --- mass models ----------------------------------------------------------------------------------


def mass_props(client, parts, status=200):
    return post(client, "/v1/mass-properties", {"parts": parts}, status)


def test_mass_properties_of_solids_against_textbook_formulas(client):
    m = 12.0
    out = mass_props(client, [{"kind": "box", "mass_kg": m, "size_m": [1.0, 2.0, 3.0]}])
    np.testing.assert_allclose(out["inertia_tensor_kg_m2"], np.diag([13.0, 10.0, 5.0]), rtol=1e-15)
    out = mass_props(client, [{"kind": "cylinder", "mass_kg": m, "radius_m": 1.0, "length_m": 2.0}])
    np.testing.assert_allclose(out["inertia_tensor_kg_m2"], np.diag([7.0, 7.0, 6.0]), rtol=1e-15)
    out = mass_props(client, [{"kind": "rod", "mass_kg": m, "length_m": 3.0}])
    np.testing.assert_allclose(out["inertia_tensor_kg_m2"], np.diag([9.0, 9.0, 0.0]), rtol=1e-15)
    assert out["principal_moments_kg_m2"] is None and "positive definite" in out["principal_note"]
    # turned: a rod along x (1-2-3 angle 90 deg about y puts part z on structure x), a cylinder along y
    out = mass_props(client, [{"kind": "rod", "mass_kg": m, "length_m": 3.0, "angles_123_deg": [0, 90, 0]}])
    np.testing.assert_allclose(out["inertia_tensor_kg_m2"], np.diag([0.0, 9.0, 9.0]), atol=1e-14)
    out = mass_props(client, [{"kind": "cylinder", "mass_kg": m, "radius_m": 1.0, "length_m": 2.0,
                               "dcm_part_from_structure": [[1, 0, 0], [0, 0, -1], [0, 1, 0]]}])
    np.testing.assert_allclose(out["inertia_tensor_kg_m2"], np.diag([7.0, 6.0, 7.0]), atol=1e-14)
    # two boxes side by side: parallel-axis theorem about the common centre of mass
    out = mass_props(client, [{"kind": "box", "mass_kg": m, "size_m": [1.0, 2.0, 3.0], "position_m": [2.0, 0, 0]},
                              {"kind": "box", "mass_kg": 3 * m, "size_m": [1.0, 2.0, 3.0], "position_m": [-2.0, 0, 0]}])
    assert out["total_mass_kg"] == 4 * m and out["center_of_mass_m"] == [-1.0, 0.0, 0.0]
    shift = m * 3.0**2 + 3 * m * 1.0**2  # m d^2 about the centre of mass, for y and z
    np.testing.assert_allclose(out["inertia_tensor_kg_m2"], np.diag([4 * 13.0, 4 * 10.0 + shift, 4 * 5.0 + shift]),
                               rtol=1e-14)
    np.testing.assert_allclose(sum(np.array(p["inertia_about_com_kg_m2"]) for p in out["parts"]),
                               out["inertia_tensor_kg_m2"], rtol=1e-14)
    assert out["principal_moments_kg_m2"] == pytest.approx([52.0, 40.0 + shift, 20.0 + shift])
    assert out["k"]["kx"] == pytest.approx((20.0 - 40.0) / 52.0)


def test_mass_properties_of_the_dumbbell(client):
    m1, m2, length = 10.0, 30.0, 10.0
    e = np.array([1.0, 2.0, 2.0]) / 3.0
    out = mass_props(client, [{"kind": "point", "mass_kg": m1, "position_m": list(1.0 * e)},
                              {"kind": "point", "mass_kg": m2, "position_m": list((1.0 + length) * e)}])
    mu_red = m1 * m2 / (m1 + m2)
    np.testing.assert_allclose(out["inertia_tensor_kg_m2"], mu_red * length**2 * (np.eye(3) - np.outer(e, e)),
                               atol=1e-12 * mu_red * length**2)
    np.testing.assert_allclose(out["center_of_mass_m"], (m1 * 1.0 + m2 * 11.0) / (m1 + m2) * e, rtol=1e-15)
    assert out["principal_moments_kg_m2"] is None and "the masses lie on a line" in out["principal_note"]
    # the README's /v1/torque dumbbell: its point-mass tensor is this endpoint's
    pts = [{"mass_kg": 10.0, "position_m": [5.0, 0.0, 0.0]}, {"mass_kg": 10.0, "position_m": [-5.0, 0.0, 0.0]}]
    tq = post(client, "/v1/torque", {"inertia_kg_m2": [1, 500, 500], "orbit": LEO, "alpha_deg": [0, 0, 30],
                                     "masses": pts})
    mp = mass_props(client, [{"kind": "point", **p} for p in pts])
    assert tq["point_masses"]["inertia_tensor_kg_m2"] == mp["inertia_tensor_kg_m2"]
    # as an inertia a dumbbell is refused, naming mass_model
    r = client.post("/v1/stability", json={"mass_model": {"parts": [{"kind": "point", **p} for p in pts]},
                                           "orbit": LEO})
    assert r.status_code == 422 and r.json()["errors"][0]["field"] == "mass_model"
    assert "the masses lie on a line" in r.json()["detail"]


EIGH_ROUNDING = 1e-15
"""Entries of unit eigenvectors from numpy's eigh: a few ulp of 1 on any LAPACK kernel."""


def test_mass_model_in_torque_gives_the_exact_point_mass_torque_to_first_order(client):
    # six point masses, symmetric: a diagonal tensor with distinct moments, centre of mass at the origin
    pts = [(20.0, [3.0, 0, 0]), (20.0, [-3.0, 0, 0]), (15.0, [0, 2.0, 0]), (15.0, [0, -2.0, 0]),
           (5.0, [0, 0, 1.0]), (5.0, [0, 0, -1.0])]
    parts = [{"kind": "point", "mass_kg": m, "position_m": p} for m, p in pts]
    masses = [{"mass_kg": m, "position_m": p} for m, p in pts]
    alpha = [10.0, -20.0, 30.0]
    out = post(client, "/v1/torque", {"mass_model": {"parts": parts}, "orbit": LEO, "alpha_deg": alpha,
                                      "masses": masses})
    inertia = out["inertia"]
    assert inertia["given_as"] == "mass_model" and inertia["mass_model"]["total_mass_kg"] == 80.0
    assert inertia["mass_model"]["center_of_mass_m"] == [0.0, 0.0, 0.0]
    np.testing.assert_allclose(inertia["principal_moments_kg_m2"],
                               np.diag(inertia["mass_model"]["inertia_tensor_kg_m2"]))
    # LAPACK's eigh of a diagonal tensor: the identity, exact with today's OpenBLAS but not promised by it
    np.testing.assert_allclose(inertia["dcm_body_from_given"], np.eye(3), rtol=0, atol=EIGH_ROUNDING)
    pm = out["point_masses"]
    np.testing.assert_allclose(out["first_order_n_m"], pm["first_order_n_m"], rtol=1e-13, atol=1e-22)
    c = a_123(np.radians(alpha))[:, 0]
    exact = gg_torque_point_masses([m for m, _ in pts], [p for _, p in pts], c, MU_EARTH_M3_S2,
                                   ORBIT.semi_major_axis_m)
    np.testing.assert_allclose(pm["exact_n_m"], exact, rtol=1e-14)
    size = 3.0
    error = np.linalg.norm(np.array(out["first_order_n_m"]) - exact)
    assert error <= 5 * size / ORBIT.semi_major_axis_m * np.linalg.norm(exact)


def test_mass_model_is_the_same_as_its_tensor_in_stability_and_simulate(client):
    parts = [{"kind": "box", "name": "bus", "mass_kg": 100.0, "size_m": [0.5, 1.5, 1.0]},
             {"kind": "rod", "name": "boom", "mass_kg": 2.0, "length_m": 8.0, "position_m": [4.25, 0.1, 0],
              "angles_123_deg": [0, 90, 0]},
             {"kind": "cylinder", "mass_kg": 3.0, "radius_m": 0.2, "length_m": 0.5, "position_m": [8.25, 0, 0.3]}]
    tensor = mass_props(client, parts)["inertia_tensor_kg_m2"]
    via_parts = post(client, "/v1/stability", {"mass_model": {"parts": parts}, "orbit": LEO})
    via_tensor = post(client, "/v1/stability", {"inertia_kg_m2": tensor, "orbit": LEO})
    assert via_parts["inertia"]["given_as"] == "mass_model" and via_tensor["inertia"]["given_as"] == "tensor"
    assert via_parts["inertia"]["mass_model"]["inertia_tensor_kg_m2"] == tensor
    for key in via_tensor:
        if key != "inertia":
            assert via_parts[key] == via_tensor[key], key
    sim = {"orbit": LEO, "initial": {"alpha_deg": [2, 1, 3]}, "duration": {"orbits": 1}, "samples": 51}
    a = post(client, "/v1/simulate", {**sim, "mass_model": {"parts": parts}})
    b = post(client, "/v1/simulate", {**sim, "inertia_kg_m2": tensor})
    assert a["series"] == b["series"]
    assert a["inertia"]["principal_moments_kg_m2"] == b["inertia"]["principal_moments_kg_m2"]
    # and the linear model too
    lm = post(client, "/v1/linear-model", {"mass_model": {"parts": parts}, "orbit": LEO})
    via_tensor = post(client, "/v1/linear-model", {"inertia_kg_m2": tensor, "orbit": LEO})
    assert lm["state_matrix"] == via_tensor["state_matrix"]


def test_boom_length_reaches_its_target_as_the_other_endpoints_see_it(client):
    base = {"bus_mass_kg": 100.0, "bus_size_m": [0.5, 1.5, 1.0], "boom_mass_per_length_kg_m": 0.2,
            "tip_mass_kg": 2.0, "orbit": LEO}
    out = post(client, "/v1/design/boom-length", {**base, "target_pitch_period_s": 3600.0})
    assert out["target"] == "pitch_period_s" and out["boom_length_m"] > 0
    assert out["achieved_value"] == pytest.approx(3600.0, rel=1e-7)
    one = post(client, "/v1/stability", {"mass_model": out["mass_model"], "orbit": LEO})
    assert one["modes"][0]["name"] == "pitch" and one["modes"][0]["period_s"] == pytest.approx(3600.0, rel=1e-7)
    assert one["verdict"] == out["verdict"] == "stable"
    np.testing.assert_allclose(one["inertia"]["principal_moments_kg_m2"], out["moments_kg_m2"], rtol=1e-12)
    out = post(client, "/v1/design/boom-length", {**base, "target_stability_margin": 0.2})
    rb = post(client, "/v1/robustness", {"mass_model": out["mass_model"], "orbit": LEO})
    assert rb["k_plane_margins"]["signed_margin"] == pytest.approx(0.2, abs=1e-8)
    shorter = post(client, "/v1/design/boom-length", {**base, "target_stability_margin": 0.1})
    assert shorter["boom_length_m"] < out["boom_length_m"]
    r = client.post("/v1/design/boom-length", json={**base, "target_stability_margin": 0.9})
    assert r.status_code == 422 and r.json()["errors"][0]["field"] == "target_stability_margin"
    assert "is not reachable with boom lengths 0 to 100 m" in r.json()["detail"]


MASS_BAD = [
    ("/v1/stability", {"mass_model": {"parts": [{"kind": "box", "mass_kg": 1, "size_m": [1, 1, 1]}]},
                       "inertia_kg_m2": [1, 1, 1], "orbit": LEO}, None, r"give inertia_kg_m2 or mass_model, not both"),
    ("/v1/stability", {"orbit": LEO}, "inertia_kg_m2", r"is required"),
    ("/v1/stability", {"mass_model": {"parts": []}, "orbit": LEO}, "mass_model.parts", r"must have at least 1 entries"),
    ("/v1/stability", {"mass_model": {}, "orbit": LEO}, "mass_model.parts", r"is required"),
    ("/v1/stability", {"mass_model": {"parts": [{"kind": "sphere", "mass_kg": 1}]}, "orbit": LEO},
     "mass_model.parts[0]", r"does not match any of the expected tags: 'point', 'box', 'cylinder', 'rod'"),
    ("/v1/mass-properties", {"parts": [{"kind": "box", "mass_kg": -1, "size_m": [1, 1, 1]}]}, "parts[0].box.mass_kg",
     r"must be > 0"),
    ("/v1/mass-properties", {"parts": [{"kind": "box", "mass_kg": 1, "size_m": [1, -1, 1]}]}, "parts[0].box.size_m[1]",
     r"must be >= 0"),
    ("/v1/mass-properties", {"parts": [{"kind": "box", "mass_kg": 1, "size_m": [1, 1, 1], "angles_123_deg": [0, 0, 0],
                                        "angles_123_rad": [0, 0, 0]}]}, "parts[0].box",
     r"give at most one orientation; found angles_123_deg, angles_123_rad"),
    ("/v1/mass-properties", {"parts": [{"kind": "rod", "mass_kg": 1, "length_m": 1,
                                        "dcm_part_from_structure": [[1, 0, 0], [0, 1, 0], [0, 0, 2]]}]}, "parts[0].rod",
     r"must be orthonormal"),
    ("/v1/mass-properties", {"parts": [{"kind": "point", "mass_kg": 1}]}, "parts[0].point.position_m", r"is required"),
    ("/v1/mass-properties", {"parts": [{"kind": "cylinder", "mass_kg": 1, "radius_m": 0, "length_m": 1}]},
     "parts[0].cylinder.radius_m", r"must be > 0"),
    ("/v1/mass-properties", {"parts": [{"kind": "box", "mass_kg": 1, "size_mm": [1, 1, 1]}]}, "parts[0].box.size_mm",
     r"is not a known field"),
    ("/v1/design/boom-length", {"bus_mass_kg": 1, "bus_size_m": [1, 1, 1], "boom_mass_per_length_kg_m": 0.1,
                                "tip_mass_kg": 1, "orbit": LEO}, None,
     r"give exactly one of target_pitch_period_s, target_stability_margin; found none"),
    ("/v1/design/boom-length", {"bus_mass_kg": 1, "bus_size_m": [1, 1, 1], "boom_mass_per_length_kg_m": 0.1,
                                "tip_mass_kg": 1, "orbit": LEO, "target_pitch_period_s": 100.0},
     "target_pitch_period_s", r"target pitch period 100 s is not reachable"),
    ("/v1/design/boom-length", {"bus_mass_kg": 1, "bus_size_m": [1, 1, 1], "boom_mass_per_length_kg_m": 0.1,
                                "tip_mass_kg": 1, "orbit": LEO, "target_pitch_period_s": 1, "boom_axis": "w"},
     "boom_axis", r"must be one of 'x', 'y' or 'z'"),
]


@pytest.mark.parametrize("path, body, field, message", MASS_BAD, ids=[f"{p}:{m[:30]}" for p, _, _, m in MASS_BAD])
def test_bad_mass_models_get_422(client, path, body, field, message):
    r = client.post(path, json=body)
    assert r.status_code == 422, r.text
    out = r.json()
    assert any(re.search(message, e["message"]) for e in out["errors"]), out
    if field is not None:
        assert field in [e["field"] for e in out["errors"]], out


# --- attitude conventions ---------------------------------------------------------------------------

FRAMES = ("lvlh", "vvlh")
EULERS = ("euler_123", "euler_321", "euler_313")
QUATS = ("quaternion_scalar_first", "quaternion_scalar_last")


NEAR_SINGULAR_ANGLE_NOISE = 1e-15
"""Rounding of the matrix entries (a few 1.1e-16, from the degree conversion and the frame product) that
becomes rad of alpha_x, alpha_z divided by the distance |cos(alpha_y)| to the singularity (x 3 margin)."""


def convert(client, values, src, dst, status=200):
    return post(client, "/v1/attitude/convert", {"values": values, "from": src, "to": dst}, status)


@settings(max_examples=40)
@given(st.sampled_from(EULERS).flatmap(lambda r: st.tuples(st.just(r), euler_angles(r))), st.sampled_from(FRAMES),
       st.sampled_from(FRAMES), st.sampled_from(EULERS + QUATS + ("dcm",)), st.sampled_from(("rad", "deg")))
@example(("euler_123", np.array([0.0, 9.69e-13, 0.0])), "lvlh", "lvlh", "euler_313", "rad")  # issue 11
@example(("euler_123", np.array([np.pi, -1.2, np.pi])), "lvlh", "lvlh", "euler_321", "rad")  # back as -pi + 4e-16
def test_conversions_round_trip_through_the_endpoint(client, rep_angles, f_in, f_out, rep_out, unit):
    rep_in, angles = rep_angles
    src = {"frame": f_in, "representation": rep_in, "unit": unit}
    values = (np.degrees(angles) if unit == "deg" else angles).tolist()
    dst = {"frame": f_out, "representation": rep_out, **({"unit": unit} if rep_out.startswith("euler") else {})}
    there = convert(client, values, src, dst)
    assert there["from"]["values"] == values and there["from"]["frame"] == f_in and there["to"]["frame"] == f_out
    assert there["from"]["representation"] == rep_in and there["to"]["representation"] == rep_out
    back = convert(client, there["to"]["values"], dst, src)
    if not there["to"]["singular"]:
        # equal modulo 2 pi: an angle given as -pi (or beyond +-pi) comes back in (-pi, pi], the cut at pi
        turn = 360.0 if unit == "deg" else 2.0 * np.pi
        diff = np.asarray(back["to"]["values"]) - np.asarray(values)
        np.testing.assert_allclose(diff - turn * np.round(diff / turn), 0.0, rtol=0,
                                   atol=1e-9 if unit == "deg" else 1e-11)
    np.testing.assert_allclose(back["internal"]["dcm_body_from_lvlh"], there["internal"]["dcm_body_from_lvlh"],
                               atol=1e-13)
    # the internal attitude is what core.attitude.conventions says
    want = cv.to_internal(angles, f_in, rep_in)
    got = np.asarray(there["internal"]["alpha_rad"])
    np.testing.assert_allclose(a_123(got), a_123(want.alpha_123_rad), rtol=0, atol=1e-13)
    # the angles themselves modulo 2 pi, as above; alpha_x and alpha_z are ill-conditioned near the 1-2-3
    # singularity (the VVLH nominal is on it), so a unit conversion's rounding grows there by 1 / |cos(alpha_y)|
    diff = got - want.alpha_123_rad
    distance = max(abs(float(np.cos(want.alpha_123_rad[1]))), 1e-300)
    np.testing.assert_allclose(diff - 2.0 * np.pi * np.round(diff / (2.0 * np.pi)), 0.0, rtol=0,
                               atol=1e-13 + NEAR_SINGULAR_ANGLE_NOISE / distance)


@settings(max_examples=30)
@given(unit_quaternions(), st.sampled_from(FRAMES), st.sampled_from(FRAMES), st.sampled_from(QUATS))
def test_quaternions_round_trip_exactly_enough(client, q, f_in, f_out, rep):
    values = q.tolist() if rep == "quaternion_scalar_first" else q[[1, 2, 3, 0]].tolist()
    src, dst = {"frame": f_in, "representation": rep}, {"frame": f_out, "representation": rep}
    back = convert(client, convert(client, values, src, dst)["to"]["values"], dst, src)
    got = np.array(back["to"]["values"])
    sign = 1.0 if got @ np.array(values) >= 0 else -1.0  # q and -q are one rotation (q0 ~ 0: either is canonical)
    np.testing.assert_allclose(sign * got, values, atol=2e-15)


def test_vvlh_nominal_is_the_internal_singularity_and_stays_exact(client):
    out = convert(client, [1, 0, 0, 0], {"frame": "vvlh", "representation": "quaternion_scalar_first"},
                  {"frame": "lvlh", "representation": "euler_123", "unit": "deg"})
    # exact on purpose: the matrix's entries are 0 and +-1, so every product is exact and the angles are
    # arctan2 of exact values (+-pi/2 on any correctly rounded libm): nothing here depends on rounding
    assert out["to"]["values"] == [-90.0, -90.0, 0.0] and out["to"]["singular"] and out["internal"]["singular"]
    np.testing.assert_array_equal(out["internal"]["dcm_body_from_lvlh"], cv.frame_dcm("vvlh"))
    # body z (nadir) is -x LVLH: the radial direction in body axes is -z
    tq = post(client, "/v1/torque", {**LAGRANGE, "attitude": {"frame": "vvlh", "representation": "euler_321",
                                                              "values": [0, 0, 0]}})
    np.testing.assert_allclose(tq["radial_unit_vector"], [0, 0, -1], atol=1e-15)
    assert tq["attitude"]["internal_singular"] and tq["attitude"]["frame"] == "vvlh"
    np.testing.assert_allclose(tq["first_order_n_m"], [0, 0, 0], atol=1e-18)  # a principal axis radial: no torque
    # the aliases name the same frame
    hill = convert(client, [0.1, 0.2, 0.3], {"frame": "hill", "representation": "euler_123"},
                   {"frame": "rtn", "representation": "euler_123"})
    assert hill["to"]["frame"] == "lvlh" and hill["to"]["values"] == pytest.approx([0.1, 0.2, 0.3], abs=1e-15)


def test_torque_with_an_attitude_equals_torque_with_its_internal_angles(client):
    att = {"frame": "vvlh", "representation": "euler_313", "unit": "deg", "values": [20.0, 70.0, -40.0]}
    a = post(client, "/v1/torque", {**LAGRANGE, "attitude": att})
    b = post(client, "/v1/torque", {**LAGRANGE, "alpha_rad": a["attitude"]["alpha_rad"]})
    for key in ("alpha_rad", "radial_unit_vector", "first_order_n_m", "linearised_n_m"):
        assert a[key] == b[key], key
    assert a["attitude"]["values"] == [20.0, 70.0, -40.0] and a["attitude"]["unit"] == "deg"
    assert b["attitude"] is None
    internal = convert(client, att["values"], {k: att[k] for k in ("frame", "representation", "unit")},
                       {"representation": "euler_123"})["to"]["values"]
    np.testing.assert_allclose(internal, a["alpha_rad"], atol=1e-15)


def test_simulate_with_initial_attitude_and_attitude_output(client):
    att = {"frame": "vvlh", "representation": "quaternion_scalar_last", "values": [0.0, 0.0, 0.0, 1.0]}
    base = {**LAGRANGE, "duration": {"orbits": 0.5}, "samples": 41}
    output = {"frame": "vvlh", "representation": "quaternion_scalar_first"}
    a = post(client, "/v1/simulate", {**base, "initial": {"attitude": att}, "attitude_output": output})
    assert a["initial"]["attitude"]["internal_singular"] and a["initial"]["alpha_rad"] == a["initial"]["attitude"][
        "alpha_rad"]
    b = post(client, "/v1/simulate", {**base, "initial": {"alpha_rad": a["initial"]["alpha_rad"]}})
    for name, column in b["series"].items():  # the usual columns are unchanged
        assert a["series"][name] == column, name
    names = [f"vvlh_quaternion_scalar_first_q{k}" for k in range(4)]
    assert a["attitude_output"]["columns"] == names and list(a["series"])[-4:] == names
    assert all(a["units"][n] == "dimensionless" for n in names)
    q = np.array([a["series"][n] for n in names]).T
    # started aligned with VVLH (a 90 deg tumble about LVLH axes internally), no rates relative to LVLH:
    np.testing.assert_allclose(q[0], [1, 0, 0, 0], atol=1e-15)
    # and each sample is the internal attitude seen from VVLH
    for i in (0, 20, 40):
        a_bl = a_123([a["series"][f"alpha_{x}_rad"][i] for x in "xyz"])
        np.testing.assert_allclose(dcm_from_quaternion(q[i]), a_bl @ cv.frame_dcm("vvlh").T, atol=1e-12)
    # Euler output in degrees, linear model (from the angles), and CSV carries the columns too
    lin = {**base, "model": "linear", "initial": {"alpha_deg": [1, 2, 3]},
           "attitude_output": {"frame": "lvlh", "representation": "euler_321", "unit": "deg"}}
    c = post(client, "/v1/simulate", lin)
    names = [f"lvlh_euler_321_theta{k}_deg" for k in (1, 2, 3)]
    assert a["attitude_output"]["frame"] == "vvlh" and c["attitude_output"]["columns"] == names
    for i in (0, 40):
        alpha = [c["series"][f"alpha_{x}_rad"][i] for x in "xyz"]
        want = np.degrees(cv.from_internal(alpha, "lvlh", "euler_321").values)
        np.testing.assert_allclose([c["series"][n][i] for n in names], want, atol=1e-12)
    csv = client.post("/v1/simulate", json=lin, headers={"Accept": "text/csv"}).text
    header = csv.splitlines()[0].split(",")
    assert header[-3:] == names and header[:-3] == list(c["series"])[:-3]


ATTITUDE_BAD = [
    ("/v1/torque", {**LAGRANGE, "alpha_deg": [0, 0, 0],
                    "attitude": {"representation": "euler_123", "values": [0, 0, 0]}},
     None, r"give attitude or alpha_deg, not both"),
    ("/v1/torque", {**LAGRANGE}, None, r"give alpha_rad or alpha_deg \(1-2-3 Euler angles .*\), or attitude"),
    ("/v1/torque", {**LAGRANGE, "attitude": {"representation": "quaternion_scalar_first", "values": [1, 0, 0]}},
     "attitude", r"values of quaternion_scalar_first must be 4 numbers"),
    ("/v1/torque", {**LAGRANGE, "attitude": {"representation": "quaternion_scalar_first", "values": [1, 1, 0, 0]}},
     "attitude", r"must be a unit quaternion: expected \|q\| = 1 within 1e-06, found \|q\| = 1.41421356"),
    ("/v1/torque", {**LAGRANGE, "attitude": {"representation": "quaternion_scalar_last", "unit": "deg",
                                             "values": [0, 0, 0, 1]}},
     "attitude", r"unit applies to Euler angles only"),
    ("/v1/torque", {**LAGRANGE, "attitude": {"frame": "eci", "representation": "euler_123", "values": [0, 0, 0]}},
     "attitude.frame", r"must be one of 'lvlh', 'vvlh', 'hill', 'rtn' or 'rsw'"),
    ("/v1/torque", {**LAGRANGE, "attitude": {"representation": "euler_213", "values": [0, 0, 0]}},
     "attitude.representation", r"must be one of 'euler_123'"),
    ("/v1/torque", {**LAGRANGE, "attitude": {"representation": "dcm", "values": [[1, 0, 0], [0, 1, 0], [0, 0, -1]]}},
     "attitude", r"dcm must be a proper rotation"),
    ("/v1/torque", {**LAGRANGE, "attitude": {"representation": "euler_123", "values": [0, "x", 0]}},
     "attitude.values", r"entry \[1\] must be a number"),
    ("/v1/simulate", {**LAGRANGE, "initial": {"alpha_rad": [0, 0, 0], "attitude": {"representation": "euler_123",
                                                                                   "values": [0, 0, 0]}}},
     "initial", r"give initial.attitude or initial.alpha_rad, not both|give attitude or alpha_rad, not both"),
    ("/v1/simulate", {**LAGRANGE, "attitude_output": {"frame": "vvlh"}}, "attitude_output.representation",
     r"is required"),
    ("/v1/attitude/convert", {"values": [0, 0, 0], "from": {"representation": "euler_123"}}, "to", r"is required"),
    ("/v1/attitude/convert", {"values": [0, 0, 0, 1], "from": {"representation": "euler_123"},
                              "to": {"representation": "dcm"}}, None, r"values of euler_123 must be 3 numbers"),
]


@pytest.mark.parametrize("path, body, field, message", ATTITUDE_BAD,
                         ids=[f"{p}:{m[:30]}" for p, _, _, m in ATTITUDE_BAD])
def test_bad_attitudes_get_422(client, path, body, field, message):
    r = client.post(path, json=body)
    assert r.status_code == 422, r.text
    out = r.json()
    assert any(re.search(message, e["message"]) for e in out["errors"]), out
    if field is not None:
        assert field in [e["field"] for e in out["errors"]], out


@pytest.mark.parametrize("text, message", [
    ("Ix,Iy,Iz\n1,2,true\n", r"column Iz: cannot read 'true' as a number"),
    ("Ix,Iy,Iz\n1,2,null\n", r"column Iz: cannot read 'null' as a number"),
    ("Ix,Iy,Iz\n1,2,3],[4,5,6\n", r"row 0 \(line 2\) has 6 fields, expected 3"),
    ('Ix,Iy,Iz\n1,2,"3"\n', r"column Iz: cannot read '\"3\"' as a number"),
])
def test_batch_csv_cells_are_numbers_only(client, text, message):
    r = client.post("/v1/batch/stability?altitude_km=500", content=text.encode(), headers={"Content-Type": "text/csv"})
    assert r.status_code == 422, r.text
    assert re.search(message, r.json()["detail"]), r.json()


@pytest.mark.parametrize("rep", EULERS)
def test_an_angle_at_the_cut_is_180_deg_from_either_side(client, rep):
    """(-180, 180] in degrees: a first angle an ulp either side of the cut comes back as 180 exactly."""
    got = []
    for first in (179.99999999999997, -179.99999999999997, 180.0, -180.0):
        src = {"frame": "lvlh", "representation": rep, "unit": "deg"}
        out = convert(client, [first, 50.0, 20.0], src, {"frame": "lvlh", "representation": rep, "unit": "deg"})
        got.append(out["to"]["values"][0])
    assert got == [180.0] * 4  # exact on purpose: the cut has one side on every path


def test_boom_length_of_a_bus_that_leaves_no_rigid_body_is_a_422_naming_the_bus(client):
    body = {"bus_mass_kg": 1e-300, "bus_size_m": [0.5, 1.5, 5e-324], "boom_mass_per_length_kg_m": 0.2,
            "tip_mass_kg": 2.0, "orbit": {"altitude_km": 500.0}, "target_pitch_period_s": 3600.0}
    r = client.post("/v1/design/boom-length", json=body)
    assert r.status_code == 422 and r.json()["errors"][0]["field"] == "bus_size_m"
    assert "no rigid body" in r.json()["detail"]
