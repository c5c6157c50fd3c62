"""End to end over HTTP: POST /v1/simulate (100 orbits, 20,001 samples, all columns as JSON, CSV and
an Arrow IPC stream) against the solve_ivp baseline computed in the same run; plus the server's
start-up time and the cost of the first request after start-up.

Each format is measured apart (its own requests, one after the other, median of --repeat): JSON
received, JSON received and parsed (json.loads), CSV received, Arrow received, Arrow received and
read into a pyarrow Table. Printed: the ratios baseline / format (targets: 10x JSON, 30x Arrow).

Run from the repository root:  .venv/bin/python benchmarks/simulate_http.py
The baseline is tests.reference.rigid_body.simulate_nonlinear_scipy (solve_ivp DOP853 on the compiled right-hand side)
at rtol 3e-13, the tolerance at which its error equals the compiled simulator's at its default
(benchmarks/simulate.py measures both errors).
"""

import argparse
import statistics
import sys
import time
from pathlib import Path

import httpx
import numpy as np
import pyarrow as pa
import pyarrow.ipc as ipc

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.server import running_server  # noqa: E402
from core.orbit import circular_orbit  # noqa: E402
from core.simulation.inputs import sample_times  # noqa: E402
from tests.reference.rigid_body import simulate_nonlinear_scipy  # noqa: E402

BODY = {
    "inertia_kg_m2": [100.0, 200.0, 250.0],
    "orbit": {"altitude_km": 500.0},
    "initial": {"alpha_deg": [1.0, 1.0, 1.0]},
    "duration": {"orbits": 100},
    "samples": 20001,
}
BASELINE_RTOL = 3e-13
ARROW = "application/vnd.apache.arrow.stream"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()

    with running_server() as (url, startup_s, _):
        with httpx.Client(base_url=url, timeout=120.0) as client:
            t0 = time.perf_counter()
            first = client.post("/v1/simulate", json=BODY)
            first_s = time.perf_counter() - t0
            assert first.status_code == 200, first.text
            times, parsed_times, csv_times, arrow_times, arrow_read_times = [], [], [], [], []
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                r = client.post("/v1/simulate", json=BODY)
                times.append(time.perf_counter() - t0)  # all bytes received
                r.json()
                parsed_times.append(time.perf_counter() - t0)  # and parsed by the stdlib json
                t0 = time.perf_counter()
                c = client.post("/v1/simulate", json=BODY, headers={"Accept": "text/csv"})
                _ = c.text  # decoded, as a CSV reader would
                csv_times.append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                a = client.post("/v1/simulate", json=BODY, headers={"Accept": ARROW})
                arrow_times.append(time.perf_counter() - t0)
                table = ipc.open_stream(pa.BufferReader(a.content)).read_all()
                arrow_read_times.append(time.perf_counter() - t0)
            assert r.status_code == 200 and c.status_code == 200 and a.status_code == 200
            assert table.column("time_s").to_pylist() == r.json()["series"]["time_s"]
            size_mb, arrow_mb = len(r.content) / 1e6, len(a.content) / 1e6

    orbit = circular_orbit(altitude_m=500e3)
    t = sample_times(100 * orbit.period_s, 20001)
    base = []
    for _ in range(3):
        t0 = time.perf_counter()
        h = simulate_nonlinear_scipy([100, 200, 250], orbit, np.radians([1, 1, 1]), [0, 0, 0], t, rtol=BASELINE_RTOL)
        base.append(time.perf_counter() - t0)
    assert h.success
    http = statistics.median(times)
    baseline = statistics.median(base)
    print(f"server start-up (spawn to first /healthz 200, warm-up included): {startup_s * 1e3:8.0f} ms")
    print(f"first /v1/simulate after start-up:                              {first_s * 1e3:8.1f} ms")
    print(f"POST /v1/simulate JSON ({size_mb:.1f} MB) received, median of {args.repeat}:     {http * 1e3:8.1f} ms")
    parsed, csv_ms = statistics.median(parsed_times) * 1e3, statistics.median(csv_times) * 1e3
    print(f"  ... and parsed by the client (json.loads), median:             {parsed:8.1f} ms")
    print(f"POST /v1/simulate CSV, median of {args.repeat}:                         {csv_ms:8.1f} ms")
    print(f"baseline solve_ivp DOP853 rtol {BASELINE_RTOL:g}, compute only, median:  {baseline * 1e3:8.1f} ms")
    arrow = statistics.median(arrow_times)
    arrow_read = statistics.median(arrow_read_times)
    print(f"POST /v1/simulate Arrow ({arrow_mb:.1f} MB) received, median of {args.repeat}:    {arrow * 1e3:8.1f} ms")
    print(f"  ... and read into a pyarrow Table, median:                     {arrow_read * 1e3:8.1f} ms")
    print(f"ratio baseline / HTTP JSON received:  {baseline / http:6.1f}x  (target >= 10x)")
    print(f"ratio baseline / HTTP Arrow received: {baseline / arrow:6.1f}x  (target >= 30x); "
          f"read into a Table: {baseline / arrow_read:.1f}x; Arrow is {http / arrow:.1f}x faster than JSON")


if __name__ == "__main__":
    main()
