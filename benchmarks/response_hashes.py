"""SHA-256 of the response bodies of the bulk benchmarks' requests (and variants), in process.

Run from the repository root, before and after a speed change; the two outputs must be identical:

    .venv/bin/python benchmarks/response_hashes.py [--rows 100000] > hashes.txt

Covers POST /v1/batch/stability with the 100,000 designs of benchmarks/batch_http.py in every body
format (JSON, CSV, Arrow, Parquet) answered in JSON, CSV and Arrow (Parquet answers carry a writer
version and are compared by their table instead), with every column group and with error rows and
per-row orbits; and POST /v1/simulate with benchmarks/simulate_http.py's body in JSON, CSV and Arrow.
No server, no sockets: the ASGI app through starlette's TestClient, settings in a temporary directory.
"""

import argparse
import hashlib
import io
import sys
import tempfile
from pathlib import Path

import numpy as np
import orjson
import pyarrow as pa
import pyarrow.ipc as ipc
import pyarrow.parquet as pq

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.batch_http import designs  # noqa: E402
from benchmarks.simulate_http import BODY as SIMULATE_BODY  # noqa: E402

ARROW = "application/vnd.apache.arrow.stream"
PARQUET = "application/vnd.apache.parquet"
CSV = "text/csv"
JSON = "application/json"
INCLUDE = "mode_verdicts,growth_rates,conditions,mean_motion,inertia"


def arrow_body(columns: dict) -> bytes:
    table = pa.table(columns)
    sink = pa.BufferOutputStream()
    with ipc.new_stream(sink, table.schema) as writer:
        writer.write_table(table)
    return sink.getvalue().to_pybytes()


def parquet_body(columns: dict) -> bytes:
    buf = io.BytesIO()
    pq.write_table(pa.table(columns), buf)
    return buf.getvalue()


def csv_text(columns: dict) -> bytes:
    a = np.column_stack(list(columns.values()))
    return (",".join(columns) + "\n").encode() + orjson.dumps(a, option=orjson.OPT_SERIALIZE_NUMPY)[2:-2].replace(
        b"],[", b"\n")


def digest(content: bytes, media: str) -> str:
    if media == PARQUET:  # the file names its writer; compare the table it holds
        t = pq.read_table(pa.BufferReader(content))
        content = arrow_body({n: t.column(n) for n in t.column_names}) + str(t.schema.metadata).encode()
    return f"{hashlib.sha256(content).hexdigest()} {len(content):>9}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=100_000)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        from fastapi.testclient import TestClient

        from app.main import create_app
        from app.settings import Settings

        settings = Settings(sweeps_db_path=str(Path(tmp) / "sweeps.sqlite3"), max_batch_rows=max(args.rows, 100_000),
                            access_log=False)
        with TestClient(create_app(settings)) as client:
            inertias = designs(args.rows, 1)
            plain = {"Ix": inertias[:, 0], "Iy": inertias[:, 1], "Iz": inertias[:, 2]}
            bad = inertias.copy()
            bad[::97] = [1.0, 1.0, 5.0]  # not a physical body: error rows
            bad[5::101, 0] = 2e9  # beyond the single-design limit: error rows
            alt = np.linspace(300.0, 900.0, args.rows)
            alt[7::89] = -1.0  # out of range: per-row orbit errors
            rowwise = {"Ix": bad[:, 0], "Iy": bad[:, 1], "Iz": bad[:, 2], "altitude_km": alt}
            cases = []
            for name, query, cols, json_body in (
                ("plain", {"altitude_km": 500.0}, plain,
                 {"inertia_kg_m2": inertias, "orbit": {"altitude_km": 500.0}}),
                ("all columns, error rows, per-row orbits", {"include": INCLUDE}, rowwise,
                 {"inertia_kg_m2": bad, "orbits": {"altitude_km": alt}, "include": INCLUDE.split(",")}),
            ):
                bodies = {JSON: orjson.dumps(json_body, option=orjson.OPT_SERIALIZE_NUMPY), CSV: csv_text(cols),
                          ARROW: arrow_body(cols), PARQUET: parquet_body(cols)}
                for media_in, body in bodies.items():
                    for media_out in (JSON, CSV, ARROW, PARQUET):
                        r = client.post("/v1/batch/stability", content=body,
                                        params=None if media_in == JSON else query,
                                        headers={"Content-Type": media_in, "Accept": media_out})
                        assert r.status_code == 200, (name, media_in, media_out, r.text[:400])
                        cases.append((f"batch {name}: {media_in} -> {media_out}", digest(r.content, media_out)))
            for media in (JSON, CSV, ARROW):
                r = client.post("/v1/simulate", json=SIMULATE_BODY, headers={"Accept": media})
                assert r.status_code == 200, r.text[:400]
                cases.append((f"simulate 100 orbits: {media}", digest(r.content, media)))
    for name, h in cases:
        print(f"{h}  {name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
