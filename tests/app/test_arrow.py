"""Arrow IPC and Parquet: /v1/simulate, /v1/batch/stability and a sweep's runs read back with pyarrow
equal the JSON (or NDJSON) columns exactly, float for float (repr: shortest round trip, sign of zero
kept); Arrow and Parquet batch bodies give the CSV body's answer; malformed table bodies are 422."""

import json

import pyarrow as pa
import pyarrow.ipc as ipc
import pyarrow.parquet as pq
import pytest

from app.arrow_io import ARROW, PARQUET

from .conftest import LAGRANGE, make_client

TABLE_READERS = {
    ARROW: lambda body: ipc.open_stream(pa.BufferReader(body)).read_all(),
    PARQUET: lambda body: pq.read_table(pa.BufferReader(body)),
}
INCLUDE_ALL = ["mode_verdicts", "growth_rates", "conditions", "mean_motion", "inertia"]


@pytest.fixture(scope="module")
def client():
    with make_client() as c:
        yield c


def exact(values) -> list:
    """Values in a form where equality is bit for bit for floats (repr is the shortest round trip)."""
    return [repr(v) if isinstance(v, float) else v for v in values]


def assert_table_equals_columns(table: pa.Table, columns: dict) -> None:
    assert table.column_names == list(columns)
    for name, values in columns.items():
        assert exact(table.column(name).to_pylist()) == exact(values), name


def arrow_body(columns: dict) -> bytes:
    table = pa.table(columns)
    sink = pa.BufferOutputStream()
    with ipc.new_stream(sink, table.schema) as w:
        w.write_table(table)
    return sink.getvalue().to_pybytes()


def parquet_body(columns: dict) -> bytes:
    sink = pa.BufferOutputStream()
    pq.write_table(pa.table(columns), sink)
    return sink.getvalue().to_pybytes()


# --- /v1/simulate -------------------------------------------------------------------------------

SIMULATIONS = {
    "nonlinear": {**LAGRANGE, "initial": {"alpha_deg": [5.0, 3.0, 10.0]}, "duration": {"orbits": 2}, "samples": 401,
                  "attitude_output": {"frame": "lvlh", "representation": "quaternion_scalar_first"}},
    "linear": {**LAGRANGE, "initial": {"alpha_deg": [0.0, 0.0, 5.0]}, "duration": {"seconds": 3600}, "samples": 361,
               "model": "linear"},
}


@pytest.mark.parametrize("media", [ARROW, PARQUET])
@pytest.mark.parametrize("case", SIMULATIONS)
def test_simulate_table_equals_the_json_columns(client, case, media):
    body = SIMULATIONS[case]
    want = client.post("/v1/simulate", json=body)
    assert want.status_code == 200, want.text
    want = want.json()
    r = client.post("/v1/simulate", json=body, headers={"Accept": media})
    assert r.status_code == 200, r.text
    assert r.headers["content-type"] == media
    assert r.headers["x-integrator-success"] == "true"
    table = TABLE_READERS[media](r.content)
    assert_table_equals_columns(table, want["series"])
    assert {f.name: f.metadata[b"unit"].decode() for f in table.schema if f.metadata} == {
        k: v for k, v in want["units"].items() if v}
    rest = json.loads(table.schema.metadata[b"gg_attitude"])
    assert rest == {k: v for k, v in want.items() if k != "series"}


def test_simulate_json_stays_the_default_and_406_names_the_offers(client):
    body = SIMULATIONS["linear"]
    assert client.post("/v1/simulate", json=body, headers={"Accept": "*/*"}).headers["content-type"] == (
        "application/json")
    r = client.post("/v1/simulate", json=body, headers={"Accept": "image/png"})
    assert r.status_code == 406
    assert r.json()["errors"][0]["message"] == (
        "the Accept header 'image/png' allows none of application/json, text/csv, "
        "application/vnd.apache.arrow.stream, application/vnd.apache.parquet")


# --- /v1/batch/stability ------------------------------------------------------------------------

ROWS = [[100.0, 200.0, 250.0], [200.0, 250.0, 100.0], [1.0, 1.0, 5.0], [300.0, 200.0, 100.0], [100.0, 200.0, 250.0]]
"""A Lagrange design, a DeBra-Delp one, a non-physical body (an error row), an unstable one, a repeat."""
ALTITUDES = [500.0, 36000.0, 700.0, -1.0, 800.0]
"""Per-row orbits; -1 km is an error row."""


@pytest.mark.parametrize("media", [ARROW, PARQUET])
def test_batch_table_out_equals_the_json_columns_with_error_rows(client, media):
    body = {"inertia_kg_m2": ROWS, "orbits": {"altitude_km": ALTITUDES}, "include": INCLUDE_ALL}
    want = client.post("/v1/batch/stability", json=body).json()
    assert want["error_rows"] == 2
    r = client.post("/v1/batch/stability", json=body, headers={"Accept": media})
    assert r.status_code == 200, r.text
    assert r.headers["content-type"] == media and r.headers["x-batch-error-rows"] == "2"
    table = TABLE_READERS[media](r.content)
    assert_table_equals_columns(table, want["columns"])
    assert pa.types.is_dictionary(table.schema.field("verdict").type)  # labels: pandas reads categoricals
    assert table.schema.field("kx").metadata == {b"unit": b"dimensionless"}
    rest = json.loads(table.schema.metadata[b"gg_attitude"])
    assert rest == {k: v for k, v in want.items() if k != "columns"}


@pytest.mark.parametrize(("media", "encode"), [(ARROW, arrow_body), (PARQUET, parquet_body)])
def test_batch_table_body_answers_as_the_csv_body(client, media, encode):
    csv_in = "Ix,Iy,Iz,altitude_km\n" + "\n".join(
        ",".join(repr(v) for v in row + [alt]) for row, alt in zip(ROWS, ALTITUDES, strict=True)) + "\n"
    params = {"include": ",".join(INCLUDE_ALL)}
    want = client.post("/v1/batch/stability", params=params, content=csv_in,
                       headers={"Content-Type": "text/csv", "Accept": "application/json"}).json()
    columns = {"Ix": [r[0] for r in ROWS], "Iy": [r[1] for r in ROWS], "Iz": [r[2] for r in ROWS],
               "altitude_km": ALTITUDES}
    r = client.post("/v1/batch/stability", params=params, content=encode(columns),
                    headers={"Content-Type": media, "Accept": "application/json"})
    assert r.status_code == 200, r.text
    assert r.json() == want
    # by default a table body is answered in its own format
    r = client.post("/v1/batch/stability", params=params, content=encode(columns), headers={"Content-Type": media})
    assert r.headers["content-type"] == media
    assert_table_equals_columns(TABLE_READERS[media](r.content), want["columns"])


def test_batch_table_body_takes_the_orbit_from_the_query_and_integer_columns(client):
    columns = {"ix_kg_m2": pa.array([100, 200], pa.int32()), "iy_kg_m2": [200.0, 250.0], "iz_kg_m2": [250.0, 100.0]}
    r = client.post("/v1/batch/stability", params={"altitude_km": 500}, content=arrow_body(columns),
                    headers={"Content-Type": ARROW, "Accept": "application/json"})
    assert r.status_code == 200, r.text
    want = client.post("/v1/batch/stability", json={"inertia_kg_m2": [[100, 200, 250], [200, 250, 100]],
                                                     "orbit": {"altitude_km": 500}}).json()
    assert r.json() == want


GOOD = {"Ix": [100.0], "Iy": [200.0], "Iz": [250.0]}
MALFORMED = {  # name -> (Content-Type, body, query, status, message)
    "not-arrow": (ARROW, b"Ix,Iy,Iz\n1,2,3\n", {"altitude_km": 500}, 422,
                  "the request body is not an Arrow IPC stream or file that can be read"),
    "not-parquet": (PARQUET, arrow_body(GOOD), {"altitude_km": 500}, 422,
                    "the request body is not a Parquet file that can be read"),
    "truncated-arrow": (ARROW, arrow_body(GOOD)[:-40], {"altitude_km": 500}, 422,
                        "the request body is not an Arrow IPC stream or file that can be read"),
    "truncated-parquet": (PARQUET, parquet_body(GOOD)[:-20], {"altitude_km": 500}, 422,
                          "the request body is not a Parquet file that can be read"),
    "empty": (ARROW, b"", {"altitude_km": 500}, 422, "the request body is empty; send an Arrow table"),
    "columns": (ARROW, arrow_body({"a": [1.0], "b": [2.0], "c": [3.0]}), {"altitude_km": 500}, 422,
                "the table's columns must be Ix,Iy,Iz or Ix,Iy,Iz,<orbit size> with the size one of altitude_km, "
                "radius_km, period_s, mean_motion_rad_s, optionally followed by wheel_hz_n_m_s; found 'a,b,c'"),
    "text-column": (PARQUET, parquet_body({**GOOD, "Iz": ["250"]}), {"altitude_km": 500}, 422,
                    "column Iz must hold numbers (an integer or floating-point type), found string"),
    "nulls": (ARROW, arrow_body({**GOOD, "Iy": pa.array([None], pa.float64())}), {"altitude_km": 500}, 422,
              "column Iy has 1 null values (the first in row 0); every row needs a number"),
    "no-rows": (ARROW, arrow_body({k: pa.array([], pa.float64()) for k in GOOD}), {"altitude_km": 500}, 422,
                "the table has the columns but no rows"),
    "infinite": (ARROW, arrow_body({**GOOD, "Ix": [float("inf")]}), {"altitude_km": 500}, 422,
                 "row 0, column Ix: must be a finite number, found inf"),
    "no-orbit": (ARROW, arrow_body(GOOD), {}, 422, "give the orbit: a fourth CSV column"),
    "unknown-query": (ARROW, arrow_body(GOOD), {"altitude_km": 500, "alt": 1}, 422, "is not a known query parameter"),
}


@pytest.mark.parametrize("case", MALFORMED)
def test_malformed_table_bodies_get_4xx_with_a_message(client, case):
    media, body, query, status, words = MALFORMED[case]
    r = client.post("/v1/batch/stability", params=query, content=body, headers={"Content-Type": media})
    assert r.status_code == status, r.text
    messages = " | ".join(e["message"] for e in r.json()["errors"])
    assert words in messages


def test_an_unknown_body_type_names_the_four_accepted(client):
    r = client.post("/v1/batch/stability", content=b"x", headers={"Content-Type": "application/octet-stream"})
    assert r.status_code == 415
    assert r.json()["errors"][0]["message"] == (
        "send the designs as JSON (Content-Type: application/json), CSV (Content-Type: text/csv), an Arrow IPC "
        "stream (application/vnd.apache.arrow.stream) or Parquet (application/vnd.apache.parquet); found "
        "Content-Type 'application/octet-stream'")


# --- a sweep's runs -----------------------------------------------------------------------------

SWEEP = {
    "inertia_kg_m2": [200.0, 200.0, 300.0],
    "orbit": {"altitude_km": 500.0},
    "distributions": {"inertia_y_kg_m2": {"kind": "uniform", "low": 150.0, "high": 250.0},
                      "inertia_x_kg_m2": {"kind": "uniform", "low": 50.0, "high": 600.0},
                      "alpha_z_deg": {"kind": "normal", "std": 1.0}},
    "duration": {"orbits": 3},
    "samples": 101,
    "runs": 40,
    "seed": 3,
}
"""Some runs tumble, some are not a physical body (Ix > Iy + Iz): error rows with null metrics."""


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    import time

    with make_client(sweeps_db_path=str(tmp_path_factory.mktemp("arrow") / "db.sqlite3"), sweep_workers=0,
                     sweep_chunk_runs=15) as c:
        job = c.post("/v1/sweeps", json=SWEEP).json()
        deadline = time.monotonic() + 120
        while (c.get(f"/v1/sweeps/{job['id']}").json()["state"] not in ("done", "failed")
               and time.monotonic() < deadline):
            time.sleep(0.05)
        yield c, job["id"]


@pytest.mark.parametrize(("media", "fmt"), [(ARROW, "arrow"), (PARQUET, "parquet")])
def test_sweep_runs_table_equals_the_ndjson_rows(sweep, media, fmt):
    c, job_id = sweep
    text = c.get(f"/v1/sweeps/{job_id}/runs", params={"format": "ndjson"}).text
    lines = [json.loads(line) for line in text.splitlines()]
    assert len(lines) == 40 and any(line["error"] for line in lines) and not all(line["error"] for line in lines)
    want = {name: [line[name] for line in lines] for name in lines[0]}
    for r in (c.get(f"/v1/sweeps/{job_id}/runs", headers={"Accept": media}),
              c.get(f"/v1/sweeps/{job_id}/runs", params={"format": fmt})):
        assert r.status_code == 200, r.text
        assert r.headers["content-type"] == media
        assert r.headers["content-disposition"] == f'attachment; filename="sweep-{job_id}.{fmt}"'
        table = TABLE_READERS[media](r.content)
        assert table.num_rows == 40
        assert_table_equals_columns(table, want)
        assert table.schema.field("bounded").type == pa.bool_()


# --- the bulk JSON reader -----------------------------------------------------------------------

BULK_BODIES = {  # body -> the rows the bulk reader reads, or None: the general reader reads it (and names problems)
    b'{"inertia_kg_m2": [[1, 2, 3], [4.5, 5e2, -6]], "orbit": {"altitude_km": 500}}': [[1, 2, 3], [4.5, 500, -6]],
    b'{"s":"\\"inertia_kg_m2\\": [[1,2,3]]","inertia_kg_m2":[[4,5,6]]}': [[4, 5, 6]],  # the key in a string
    b'{"inertia_kg_m2":[[1,2,3],[4,5]],"orbit":{}}': None,
    b'{"inertia_kg_m2":[[1,2,3,4],[4,5]],"orbit":{}}': None,
    b'{"inertia_kg_m2":[[1,2,3]],"inertia_kg_m2":[[1,2,4]],"orbit":{}}': None,
    b'{"x":{"inertia_kg_m2":[[1,2,3]]}}': None,
    b'{"s":"inertia_kg_m2","t":"\\"inertia_kg_m2\\":[[1,2,3]]"}': None,
    b'{"inertia_kg_m2":[[1,2,3]] ]}': None,
    b'{"inertia_kg_m2":[[1,,3]]}': None,
    b'{"inertia_kg_m2":[[true,2,3]]}': None,
    b'{"inertia_kg_m2":[[]]}': None,
    b'["inertia_kg_m2", [[1,2,3]]]': None,
    b'{"inertia_kg_m2":[[1,2,3],4,[5,6]],"orbit":{}}': None,  # the brackets and commas of two rows, misplaced
    b'{"inertia_kg_m2":[[1,2,3],[4,5,6],"orbit":{}}': None,  # no "]]" after the rows
    b'{"inertia_kg_m2":[[1,2,3]],"x":[[1]]}': [[1, 2, 3]],
    b'{"inertia_kg_m2":[[1,2,3]],"x":true}': [[1, 2, 3]],
    b'{"inertia_kg_m2":[[1 ,2,3],[4,5 ,6]]}': [[1, 2, 3], [4, 5, 6]],
    b'{"inertia_kg_m2":[[1,2,3],[4,5,6]x]}': None,
    b'{"inertia_kg_m2":[[1,2,3]],"orbit":{}': None,  # not JSON
    b'{"inertia_kg_m2":[[1e3,2E-1,+3]]}': None,  # orjson refuses a leading +
    b'{"inertia_kg_m2":[[1e3,2E-1,-3.5]]}': [[1000.0, 0.2, -3.5]],
}


@pytest.mark.parametrize("body", BULK_BODIES)
def test_the_bulk_json_reader_takes_only_plain_rows(body):
    from app.batch_table import _bulk_rows

    got = _bulk_rows(body)
    assert (got[1].tolist() if got is not None else None) == BULK_BODIES[body]


@pytest.mark.parametrize(("case", "message"), [
    ("[1e999, 2, 3]", "the request body is not valid JSON"),
    ("[1, 2]", "must be [Ix, Iy, Iz], three numbers (kg m^2); found [1, 2]"),
    ("[1, 2, 3, 4]", "must be [Ix, Iy, Iz], three numbers (kg m^2); found [1, 2, 3, 4]"),
    ('["x", 2, 3]', 'must be a number, found "x"'),
    ("[true, 2, 3]", "must be a number, found true"),
    ("[1, 2, null]", "must be a number, found null"),
])
def test_json_bodies_the_bulk_reader_leaves_get_the_general_readers_messages(client, case, message):
    body = ('{"inertia_kg_m2": [[100, 200, 250], ' + case + '], "orbit": {"altitude_km": 500}}').encode()
    r = client.post("/v1/batch/stability", content=body, headers={"Content-Type": "application/json"})
    assert r.status_code == 422, r.text
    assert r.json()["errors"][0]["message"].startswith(message)


def test_bulk_and_general_json_readers_read_the_same_bits(client):
    from hypothesis import given, settings
    from hypothesis import strategies as st

    import app.batch_table as bt
    from app.settings import Settings

    number = st.one_of(st.floats(allow_nan=False, allow_infinity=False), st.integers(-(2**70), 2**70))

    @settings(max_examples=60, deadline=None)
    @given(st.lists(st.lists(number, min_size=3, max_size=3), min_size=1, max_size=20), st.booleans())
    def check(rows, spaced):
        text = json.dumps({"inertia_kg_m2": rows, "orbit": {"altitude_km": 500}},
                          separators=(", ", ": ") if spaced else (",", ":")).encode()
        bulk = bt._bulk_rows(text)
        if spaced:
            return
        assert bulk is not None
        general = bt.np.array(json.loads(text)["inertia_kg_m2"], dtype=float)
        assert bulk[1].tobytes() == general.tobytes()
        parsed = bt.parse_json(text, {}, Settings(warm_up=False))
        assert parsed.inertias.tobytes() == general.tobytes()

    check()
