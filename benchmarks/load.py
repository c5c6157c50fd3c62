"""Load benchmark: the real server for 60 s at 64 connections on a mix of endpoints (wrk).

Run from the repository root (wrk comes from Debian: ``apt-get install wrk``):

    .venv/bin/python benchmarks/load.py                  # 60 s, 64 connections
    .venv/bin/python benchmarks/load.py --duration 10    # a quick look

The server is started exactly as the README and the Dockerfile run it
(``uvicorn app.main:app``, default GG_ settings, access logs on, written to /dev/null), on a free
loopback port. After a warm-up request to every endpoint, one wrk process per endpoint runs at the
same time against it, each with its share of the connections. Printed: requests per second, p50
and p99 latency and errors (connection errors, timeouts and non-2xx answers) per endpoint; the
server's resident memory at the start and the end; and /v1/stability throughput over /healthz
throughput (both have the same number of connections).
"""

import argparse
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parents[1]

DESIGN = {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0}}
MIX = [  # (name, method, path, body, share of the connections)
    ("healthz", "GET", "/healthz", None, 16),
    ("stability", "POST", "/v1/stability", DESIGN, 16),
    ("linear-model", "POST", "/v1/linear-model", DESIGN, 6),
    ("torque", "POST", "/v1/torque", {**DESIGN, "alpha_deg": [10.0, 20.0, 30.0]}, 6),
    ("info", "GET", "/v1/info", None, 4),
    ("simulate", "POST", "/v1/simulate",
     {**DESIGN, "initial": {"alpha_deg": [1.0, 1.0, 1.0]}, "duration": {"orbits": 10}, "samples": 2001}, 8),
    ("stability-map", "POST", "/v1/stability-map", {"kx": {"num": 51}, "ky": {"num": 51}, "curve_points": 101}, 8),
]

LUA = """
wrk.method = "{method}"
wrk.headers["Content-Type"] = "application/json"
{body}
function done(summary, latency, requests)
  local e = summary.errors
  io.write(string.format(
    '{{"requests": %d, "duration_us": %d, "p50_us": %d, "p99_us": %d, "connect": %d, "read": %d, ' ..
    '"write": %d, "timeout": %d, "status": %d}}\\n',
    summary.requests, summary.duration, latency:percentile(50), latency:percentile(99),
    e.connect, e.read, e.write, e.timeout, e.status))
end
"""


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def rss_mib(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    raise RuntimeError("no VmRSS")


def start_server(port: int) -> subprocess.Popen:
    env = {k: v for k, v in os.environ.items() if not k.startswith("GG_")}
    proc = subprocess.Popen(  # the README's command, on loopback
        [sys.executable, "-m", "uvicorn", "app.main:app", "--host", "127.0.0.1", "--port", str(port)],
        cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    base = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError("uvicorn exited during start-up")
        try:
            if httpx.get(base + "/healthz", timeout=1).status_code == 200:
                return proc
        except httpx.HTTPError:
            pass
        time.sleep(0.1)
    proc.kill()
    raise RuntimeError("the server did not start within 120 s")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=int, default=60, help="seconds of load (default 60)")
    parser.add_argument("--connections", type=int, default=64, help="total connections (default 64)")
    args = parser.parse_args(argv)
    wrk = shutil.which("wrk")
    if wrk is None:
        print("wrk is not installed: apt-get install wrk", file=sys.stderr)
        return 2
    total_share = sum(m[4] for m in MIX)
    port = free_port()
    base = f"http://127.0.0.1:{port}"
    proc = start_server(port)
    try:
        with httpx.Client(base_url=base, timeout=60) as c:  # warm-up: every endpoint once, all must be 200
            for name, method, path, body, _ in MIX:
                for _ in range(3):
                    r = c.request(method, path, json=body)
                    if r.status_code != 200:
                        raise RuntimeError(f"warm-up {name}: {r.status_code} {r.text[:300]}")
        time.sleep(1.0)
        rss_start = rss_mib(proc.pid)
        with tempfile.TemporaryDirectory() as tmp:
            runs = []
            for name, method, path, body, share in MIX:
                conns = max(1, round(args.connections * share / total_share))
                script = Path(tmp) / f"{name}.lua"
                script.write_text(LUA.format(method=method, body=(
                    f"wrk.body = {json.dumps(json.dumps(body))}" if body is not None else "")))
                cmd = [wrk, "-t1", f"-c{conns}", f"-d{args.duration}s", "--timeout", "30s", "-s", str(script),
                       base + path]
                runs.append((name, conns, subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                                           text=True)))
            results = {}
            for name, conns, p in runs:
                out, err = p.communicate(timeout=args.duration + 120)
                line = [x for x in out.splitlines() if x.startswith("{")]
                if p.returncode != 0 or not line:
                    raise RuntimeError(f"wrk {name} failed: {err}\n{out}")
                results[name] = {**json.loads(line[-1]), "connections": conns}
        time.sleep(1.0)
        rss_end = rss_mib(proc.pid)
        healthy = httpx.get(base + "/healthz", timeout=5).status_code == 200
    finally:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()

    print(f"load: {args.duration} s, {sum(r['connections'] for r in results.values())} connections, "
          f"server uvicorn app.main:app (default settings), {os.cpu_count()} CPUs shared with the load generator")
    print(f"{'endpoint':<15}{'conns':>6}{'req/s':>10}{'p50 ms':>9}{'p99 ms':>9}{'errors':>8}")
    errors_total = 0
    rps = {}
    for name, r in results.items():
        errors = r["connect"] + r["read"] + r["write"] + r["timeout"] + r["status"]
        errors_total += errors
        rps[name] = r["requests"] / (r["duration_us"] / 1e6)
        print(f"{name:<15}{r['connections']:>6}{rps[name]:>10.1f}{r['p50_us'] / 1e3:>9.1f}{r['p99_us'] / 1e3:>9.1f}"
              f"{errors:>8}")
    print(f"{'all':<15}{'':>6}{sum(rps.values()):>10.1f}{'':>18}{errors_total:>8}")
    growth = (rss_end - rss_start) / rss_start
    ratio = rps["stability"] / rps["healthz"]
    print(f"server memory (RSS): {rss_start:.1f} MiB at start, {rss_end:.1f} MiB at the end ({growth:+.1%})")
    print(f"/v1/stability throughput / /healthz throughput: {ratio:.2f} (target >= 0.7)")
    ok = errors_total == 0 and growth <= 0.10 and ratio >= 0.7 and healthy
    print("PASS" if ok else "FAIL: " + ", ".join(
        what for what, bad in (("errors", errors_total), ("memory growth > 10 %", growth > 0.10),
                               ("ratio < 0.7", ratio < 0.7), ("unhealthy", not healthy)) if bad))
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
