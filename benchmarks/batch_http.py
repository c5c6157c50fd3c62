"""End to end over HTTP: POST /v1/batch/stability with 100,000 random designs, JSON, CSV and Arrow.

Run from the repository root:  .venv/bin/python benchmarks/batch_http.py [--rows 100000] [--repeat 5]

Starts the real server (uvicorn in a subprocess on a free loopback port, benchmarks/server.py)
and sends the same designs as JSON (Content-Type: application/json, JSON back) and as CSV
(Content-Type: text/csv, Accept: text/csv) and as an Arrow IPC stream (Content-Type and Accept
application/vnd.apache.arrow.stream) with httpx, each format measured apart. A request's time runs from sending the
encoded body until the last response byte is received (median of --repeat); the time to encode
the body and to parse the answer on the client is printed beside it. Compared in the same run
with two baselines: the core alone (core.stability.batch over the same array, in this process)
and single-design calls, POST /v1/stability 200 times, extrapolated to --rows.
Targets: 100,000 designs end to end in under 0.3 s in JSON and under 0.1 s with Arrow.
"""

import argparse
import io
import os
import statistics
import sys
import time
from pathlib import Path

import httpx
import numpy as np
import orjson
import pyarrow as pa
import pyarrow.ipc as ipc

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.server import running_server  # noqa: E402
from core.orbit import circular_orbit  # noqa: E402
from core.stability.batch import batch_stability  # noqa: E402

TARGET_JSON_S = 0.3
TARGET_ARROW_S = 0.1
ARROW = "application/vnd.apache.arrow.stream"
ORBIT = {"altitude_km": 500.0}
SINGLE_CALLS = 200


def designs(rows, seed):
    """Random physical bodies (moments from second moments, so the triangle inequalities hold)."""
    s = np.random.default_rng(seed).uniform(1.0, 1000.0, (rows, 3))
    return np.column_stack([s[:, 1] + s[:, 2], s[:, 0] + s[:, 2], s[:, 0] + s[:, 1]])


def timed(f, repeat):
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        out.append(time.perf_counter() - t0)
    return statistics.median(out), min(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=100_000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)

    inertias = designs(args.rows, args.seed)
    t0 = time.perf_counter()
    json_body = orjson.dumps({"inertia_kg_m2": inertias, "orbit": ORBIT}, option=orjson.OPT_SERIALIZE_NUMPY)
    json_encode_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    csv_body = b"Ix,Iy,Iz\n" + orjson.dumps(inertias, option=orjson.OPT_SERIALIZE_NUMPY)[2:-2].replace(b"],[", b"\n")
    csv_encode_s = time.perf_counter() - t0
    def arrow_encode():
        table = pa.table({"Ix": inertias[:, 0], "Iy": inertias[:, 1], "Iz": inertias[:, 2]})
        sink = pa.BufferOutputStream()
        with ipc.new_stream(sink, table.schema) as writer:
            writer.write_table(table)
        return sink.getvalue().to_pybytes()

    arrow_encode()  # the first call pays pyarrow's lazy initialisation
    t0 = time.perf_counter()
    arrow_body = arrow_encode()
    arrow_encode_s = time.perf_counter() - t0
    n = circular_orbit(altitude_m=ORBIT["altitude_km"] * 1e3).mean_motion_rad_s
    core_med, core_min = timed(lambda: batch_stability(inertias, n, max_rows=None), args.repeat)

    env = {"GG_MAX_BATCH_ROWS": str(max(args.rows, 100_000)), "GG_ACCESS_LOG": "false"}
    with running_server(env=env) as (url, _, _):
        with httpx.Client(base_url=url, timeout=120.0) as client:
            def post_json():
                r = client.post("/v1/batch/stability", content=json_body,
                                headers={"Content-Type": "application/json"})
                assert r.status_code == 200, r.text[:500]
                return r

            def post_csv():
                r = client.post("/v1/batch/stability", params=ORBIT, content=csv_body,
                                headers={"Content-Type": "text/csv", "Accept": "text/csv"})
                assert r.status_code == 200, r.text[:500]
                return r

            def post_arrow():
                r = client.post("/v1/batch/stability", params=ORBIT, content=arrow_body,
                                headers={"Content-Type": ARROW, "Accept": ARROW})
                assert r.status_code == 200, r.text[:500]
                return r

            warm = post_json()  # warm-up (first request pays imports and allocations)
            post_csv()
            post_arrow()
            json_med, json_min = timed(post_json, args.repeat)
            csv_med, csv_min = timed(post_csv, args.repeat)
            arrow_med, arrow_min = timed(post_arrow, args.repeat)
            r_json, r_csv, r_arrow = post_json(), post_csv(), post_arrow()
            t0 = time.perf_counter()
            got = ipc.open_stream(pa.BufferReader(r_arrow.content)).read_all()
            arrow_parse_s = time.perf_counter() - t0
            t0 = time.perf_counter()
            parsed = orjson.loads(r_json.content)
            json_parse_s = time.perf_counter() - t0
            t0 = time.perf_counter()
            table = np.loadtxt(io.BytesIO(r_csv.content), delimiter=",", skiprows=1, usecols=range(7))
            csv_parse_s = time.perf_counter() - t0
            assert parsed["rows"] == args.rows == table.shape[0] and parsed["error_rows"] == 0
            assert np.array_equal(np.asarray(parsed["columns"]["kx"]), table[:, 0])
            assert np.array_equal(got.column("kx").to_numpy(), table[:, 0])

            single = {"inertia_kg_m2": None, "orbit": ORBIT}
            t0 = time.perf_counter()
            for row in inertias[:SINGLE_CALLS]:
                r = client.post("/v1/stability", json={**single, "inertia_kg_m2": row.tolist()})
                assert r.status_code == 200
            single_s = (time.perf_counter() - t0) / SINGLE_CALLS * args.rows
            for i in (0, SINGLE_CALLS - 1):  # spot check: the batch answers as the single endpoint does
                one = client.post("/v1/stability", json={**single, "inertia_kg_m2": inertias[i].tolist()}).json()
                assert (one["k"]["kx"] == parsed["columns"]["kx"][i]
                        and one["verdict"] == parsed["columns"]["verdict"][i])

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    mb = 1e6
    print(f"{args.rows} designs, one 500 km orbit; median (best) of {args.repeat}; load average {load:.2f} on "
          f"{os.cpu_count()} cores")
    print(f"  request bodies: JSON {len(json_body) / mb:.1f} MB, CSV {len(csv_body) / mb:.1f} MB; responses: JSON "
          f"{len(warm.content) / mb:.1f} MB, CSV {len(r_csv.content) / mb:.1f} MB")
    print(f"  HTTP JSON in, JSON out        {json_med:6.3f} s ({json_min:.3f})   "
          f"client: encode {json_encode_s:.3f} s, orjson parse {json_parse_s:.3f} s")
    print(f"  HTTP CSV in, CSV out          {csv_med:6.3f} s ({csv_min:.3f})   "
          f"client: encode {csv_encode_s:.3f} s, numpy loadtxt of the 7 numeric columns {csv_parse_s:.3f} s")
    print(f"  HTTP Arrow in, Arrow out      {arrow_med:6.3f} s ({arrow_min:.3f})   "
          f"client: encode {arrow_encode_s:.3f} s, read into a pyarrow Table {arrow_parse_s:.3f} s "
          f"(body {len(arrow_body) / mb:.1f} MB, response {len(r_arrow.content) / mb:.1f} MB)")
    print(f"  baseline: core alone          {core_med:6.3f} s ({core_min:.3f})   "
          f"HTTP JSON / core = {json_med / core_med:.1f}x, CSV / core = {csv_med / core_med:.1f}x")
    print(f"  baseline: /v1/stability x {args.rows} (from {SINGLE_CALLS} calls) {single_s:7.1f} s   "
          f"batch is {single_s / json_med:,.0f}x faster (JSON), {single_s / csv_med:,.0f}x (CSV)")
    print(f"  HTTP Arrow / core = {arrow_med / core_med:.1f}x; JSON / Arrow = {json_med / arrow_med:.1f}x")
    for name, med, target in (("JSON", json_med, TARGET_JSON_S), ("Arrow", arrow_med, TARGET_ARROW_S)):
        print(f"target {name}: {target:g} s end to end for {args.rows} designs: {'met' if med < target else 'NOT met'} "
              f"({med:.3f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
