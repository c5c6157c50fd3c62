"""Load benchmark: the real server under wrk, each endpoint alone then a mix of endpoints for 60 s
at 64 connections, and hostile slow clients.

Run from the repository root (wrk comes from Debian: ``apt-get install wrk``):

    .venv/bin/python benchmarks/load.py                  # each endpoint alone 10 s, then the mix 60 s
    .venv/bin/python benchmarks/load.py --duration 10    # a quick look at the mix
    .venv/bin/python benchmarks/load.py --only alone --alone-connections 32   # the per-request cost only
    .venv/bin/python benchmarks/load.py --only alone \\
        --endpoints healthz,stability,stability-new,stability-lua,healthz-again
    .venv/bin/python benchmarks/load.py --scenario slow-clients            # no wrk needed
    .venv/bin/python benchmarks/load.py --scenario slow-clients --deadline 5 --slow 40

slow-clients: against the server with its default limits (or GG_HEADER_TIMEOUT_S and
GG_BODY_TIMEOUT_S set to --deadline), --slow clients of each kind at once: silent connections,
request headers at 1 byte/s, bodies at 1 byte/s, near-limit batch uploads (16 MiB - 1) that stall
one byte short, and near-limit uploads that complete. Printed: what each kind got (408, 503, 200)
and when, the server's resident memory before, at its peak and after, and why what stays stays.

The server is started exactly as the README and the Dockerfile run it
(``python -m app.server``, default GG_ settings, access logs on, written to /dev/null), on a free
loopback port. After a warm-up request to every endpoint:

1. Alone: each endpoint in turn, by itself, with all the connections (--alone-duration s each),
   so its requests per second say what one request costs. The figure that matters:
   /v1/stability throughput over /healthz throughput, both alone (target >= 0.7); /healthz runs
   first and again last (its mean is the baseline, the two runs show the machine's drift), and
   /v1/stability runs again with a new design in every request (stability-new) and with its one
   design sent by the same Lua request callback (stability-lua): the two are equal if nothing is
   remembered between requests (the callback itself costs the load generator a few per cent on
   these shared cores, so stability-new is compared with stability-lua, not with stability).
2. The mix: one wrk process per endpoint at the same time, each with its share of the
   connections (--duration s). Its /v1/stability over /healthz ratio is ~1 whatever each costs:
   one event loop serves every connection in turn, so each connection gets about one request
   answered per round of the loop and both endpoints (16 connections each) complete about the
   same number of requests; the mix measures fairness and the total, not the cost of an endpoint.

Printed for each: requests per second, p50 and p99 latency and errors (connection errors,
timeouts and non-2xx answers) per endpoint; the server's resident memory at the start and the
end of the mix.
"""

import argparse
import functools
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import httpx

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from benchmarks.server import free_port, rss_mib  # noqa: E402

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

DESIGNS_LUA = """
-- stability-new: a new design on every request (Ix 100-200, Iy = Ix + 10-100, Iz = Iy + 10-90 % of Ix: all
-- in region 1), so an answer cannot come from anything remembered; stability-lua: DESIGN every time, by the
-- same callback. The requests are written before the run (more than a run sends at these rates).
local designs = {{}}
init = function(args)
  for i = 1, {count} do
    local ix = 100 + 100 * math.random()
    local iy = ix + 10 + 90 * math.random()
    local iz = iy + ix * (0.1 + 0.8 * math.random())
    local new = string.format('{{"inertia_kg_m2": [%.17g, %.17g, %.17g], "orbit": {{"altitude_km": %.17g}}}}',
                              ix, iy, iz, 300 + 1000 * math.random())
    designs[i] = wrk.format(nil, nil, nil, {body})
  end
end
local next_design = 0
request = function()
  next_design = next_design % #designs + 1
  return designs[next_design]
end
"""
NEW_DESIGN = "a new design per request"
ONE_DESIGN_BY_LUA = "the design, by the Lua request callback"
ALONE_ONLY = [  # measured alone, not part of the mix
    ("stability-new", "POST", "/v1/stability", NEW_DESIGN, 0),
    ("stability-lua", "POST", "/v1/stability", ONE_DESIGN_BY_LUA, 0),
    ("healthz-again", "GET", "/healthz", None, 0),  # the baseline again, after the others: its drift shows
]

LUA = """
wrk.method = "{method}"
wrk.headers["Content-Type"] = "application/json"
{body}
{tally}
function done(summary, latency, requests)
  local e = summary.errors
  io.write(string.format(
    '{{"requests": %d, "duration_us": %d, "p50_us": %d, "p99_us": %d, "connect": %d, "read": %d, ' ..
    '"write": %d, "timeout": %d, "status": %d, "statuses": "%s"}}\\n',
    summary.requests, summary.duration, latency:percentile(50), latency:percentile(99),
    e.connect, e.read, e.write, e.timeout, e.status, statuses()))
end
"""
TALLY_LUA = """
counts = {}
threads = {}
function setup(thread) table.insert(threads, thread) end
function response(status, headers, body) counts[status] = (counts[status] or 0) + 1 end
function statuses()
  local out = ""
  for _, t in ipairs(threads) do
    for k, v in pairs(t:get("counts")) do if k >= 300 then out = out .. k .. " x" .. v .. " " end end
  end
  return out
end
"""
NO_TALLY_LUA = 'function statuses() return "" end'
"""The ratio's own runs do not count statuses (a Lua call per response would slow wrk): any error fails them."""


def start_server(port: int, **settings) -> subprocess.Popen:
    env = {k: v for k, v in os.environ.items() if not k.startswith("GG_")}
    env.update({f"GG_{k.upper()}": str(v) for k, v in settings.items()})
    proc = subprocess.Popen(  # the README's command, on loopback
        [sys.executable, "-m", "app.server", "--host", "127.0.0.1", "--port", str(port)],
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


class PeakRss:
    """The peak resident memory of a process, sampled every 20 ms in a thread (MiB)."""

    def __init__(self, pid: int):
        self.pid, self.peak, self._stop = pid, rss_mib(pid), threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self):
        while not self._stop.wait(0.02):
            try:
                self.peak = max(self.peak, rss_mib(self.pid))
            except (OSError, RuntimeError):
                return

    def stop(self) -> float:
        self._stop.set()
        self._thread.join()
        return self.peak


NEAR_LIMIT = (16 << 20) - 1
"""A body one byte under the default GG_MAX_BATCH_BODY_BYTES (bytes)."""


def _socket(port: int) -> socket.socket:
    s = socket.create_connection(("127.0.0.1", port), timeout=600)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 1 << 20)
    return s


def _answer(s: socket.socket) -> str:
    data = b""
    try:
        while b"\r\n" not in data:
            part = s.recv(4096)
            if not part:
                break
            data += part
    except OSError:
        pass
    return data[9:12].decode() or "closed"


@functools.lru_cache(maxsize=1)
def _batch_body() -> bytes:
    rows = ",".join(["[100.0,200.0,250.0]"] * 100_000)
    body = ('{"inertia_kg_m2": [' + rows + '], "orbit": {"altitude_km": 500.0}').encode()
    return body + b" " * (NEAR_LIMIT - len(body) - 1) + b"}"


def slow_client(kind: str, port: int, results: list):
    """One hostile client; appends (kind, answer, seconds)."""
    head = (b"POST /v1/%s HTTP/1.1\r\nHost: bench\r\nContent-Type: application/json\r\n"
            b"Content-Length: %d\r\n\r\n")
    small = json.dumps(DESIGN).encode()
    s = _socket(port)
    t0 = time.monotonic()
    try:
        if kind == "slow-headers":
            for byte in (head % (b"stability", len(small))):
                s.send(bytes([byte]))
                if select_readable(s, 1.0):
                    break
        elif kind == "slow-body":
            s.sendall(head % (b"stability", len(small)))
            for byte in small:
                s.send(bytes([byte]))
                if select_readable(s, 1.0):
                    break
        elif kind in ("stalled-upload", "complete-upload"):
            body = _batch_body()
            s.sendall(head % (b"batch/stability", len(body)))
            s.sendall(body if kind == "complete-upload" else body[:-1])
        answer = _answer(s)
    except OSError:
        answer = _answer(s) if kind != "silent" else "closed"
    results.append((kind, answer, time.monotonic() - t0))
    s.close()


def select_readable(s: socket.socket, timeout_s: float) -> bool:
    import select

    return bool(select.select([s], [], [], timeout_s)[0])


def slow_clients(args) -> int:
    """The slow-client scenario (see the module docstring)."""
    port = free_port()
    settings = {}
    if args.deadline:
        settings = {"header_timeout_s": args.deadline, "body_timeout_s": args.deadline}
    tmp = tempfile.TemporaryDirectory(prefix="gg-load-")  # never the user's sweeps database
    proc = start_server(port, warm_up="false", sweeps_db_path=f"{tmp.name}/sweeps.sqlite3", **settings)
    phases = (("silent", "slow-headers", "slow-body", "stalled-upload"), ("complete-upload",))
    report = []
    try:
        httpx.post(f"http://127.0.0.1:{port}/v1/batch/stability", json={"inertia_kg_m2": [[100, 200, 250]],
                                                                        "orbit": {"altitude_km": 500}}, timeout=30)
        time.sleep(1.0)
        for kinds in phases:  # the stalled clients first, then uploads that complete
            before = rss_mib(proc.pid)
            peak = PeakRss(proc.pid)
            results = []
            t0 = time.monotonic()
            threads = [threading.Thread(target=slow_client, args=(kind, port, results)) for kind in kinds
                       for _ in range(args.slow)]
            for t in threads:
                t.start()
            for t in threads:
                t.join(900)
            took = time.monotonic() - t0
            time.sleep(2.0)
            after = rss_mib(proc.pid)
            report.append((kinds, results, took, before, peak.stop(), after))
        metrics = httpx.get(f"http://127.0.0.1:{port}/metrics", timeout=10).text
        healthy = httpx.get(f"http://127.0.0.1:{port}/healthz", timeout=5).status_code == 200
    finally:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(timeout=60)
        except subprocess.TimeoutExpired:
            proc.kill()
        tmp.cleanup()
    print(f"slow clients: {args.slow} of each kind at once, deadlines "
          f"{'server defaults' if not args.deadline else f'{args.deadline:g} s'}")
    for kinds, results, took, before, top, after in report:
        print(f"{'client':<17}{'answers':<32}{'longest s':>10}   (phase done in {took:.1f} s)")
        for kind in kinds:
            got = [(a, sec) for k, a, sec in results if k == kind]
            counts = {a: sum(1 for x, _ in got if x == a) for a in sorted({a for a, _ in got})}
            print(f"{kind:<17}{json.dumps(counts):<32}{max(sec for _, sec in got):>10.1f}")
        print(f"server memory (RSS): {before:.1f} MiB before, {top:.1f} MiB at peak, {after:.1f} MiB after "
              f"({after - before:+.1f} MiB)")
    for line in metrics.splitlines():
        if line.startswith(("gg_http_read_timeouts_total", "gg_http_body_budget_refused")):
            print(line)
    print("what stays: Python's own allocator keeps its arenas for reuse (objects of the parsed bodies), "
          "and imported code and caches of the batch route; buffers of 1 MiB and more are returned to the "
          "system (app.server.tune_malloc, malloc_trim after large bodies)")
    return 0 if healthy else 1


def run_wrk(wrk: str, base: str, entries, connections: dict, duration: int) -> dict:
    """One wrk process per entry, all at the same time; each entry's wrk summary (JSON) and connections."""
    with tempfile.TemporaryDirectory() as tmp:
        runs = []
        for name, method, path, body, _ in entries:
            conns = connections[name]
            script = Path(tmp) / f"{name}.lua"
            if body == NEW_DESIGN:
                lua_body = DESIGNS_LUA.format(count=60000, body="new")
            elif body == ONE_DESIGN_BY_LUA:
                lua_body = DESIGNS_LUA.format(count=1, body=json.dumps(json.dumps(DESIGN)))
            else:
                lua_body = f"wrk.body = {json.dumps(json.dumps(body))}" if body is not None else ""
            tally = NO_TALLY_LUA if name in RATIO_ENDPOINTS else TALLY_LUA
            script.write_text(LUA.format(method=method, body=lua_body, tally=tally))
            cmd = [wrk, "-t1", f"-c{conns}", f"-d{duration}s", "--timeout", "30s", "-s", str(script), base + path]
            runs.append((name, conns, subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)))
        results = {}
        for name, conns, p in runs:
            out, err = p.communicate(timeout=duration + 120)
            line = [x for x in out.splitlines() if x.startswith("{")]
            if p.returncode != 0 or not line:
                raise RuntimeError(f"wrk {name} failed: {err}\n{out}")
            results[name] = {**json.loads(line[-1]), "connections": conns}
    return results


def errors_of(r: dict) -> int:
    """Connection errors, timeouts and non-2xx answers of one wrk run."""
    return r["connect"] + r["read"] + r["write"] + r["timeout"] + r["status"]


def print_table(results: dict) -> tuple[dict, int]:
    """Requests per second, latencies and errors per endpoint; returns (req/s per endpoint, errors)."""
    print(f"{'endpoint':<15}{'conns':>6}{'req/s':>10}{'p50 ms':>9}{'p99 ms':>9}{'errors':>8}")
    errors_total = 0
    rps = {}
    for name, r in results.items():
        errors = errors_of(r)
        errors_total += errors
        rps[name] = r["requests"] / (r["duration_us"] / 1e6)
        print(f"{name:<15}{r['connections']:>6}{rps[name]:>10.1f}{r['p50_us'] / 1e3:>9.1f}{r['p99_us'] / 1e3:>9.1f}"
              f"{errors:>8}")
    return rps, errors_total


RATIO_ENDPOINTS = ("healthz", "stability", "stability-new", "stability-lua", "healthz-again")
"""The runs the per-request target is about: any error in them fails the check."""


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=int, default=60, help="seconds of the mix (default 60)")
    parser.add_argument("--alone-duration", type=int, default=10, help="seconds per endpoint alone (default 10)")
    parser.add_argument("--alone-connections", type=int, default=32,
                        help="connections of an endpoint alone (default 32)")
    parser.add_argument("--only", choices=("all", "alone", "mix"), default="all",
                        help="alone: each endpoint by itself; mix: all at once; all: both (default)")
    parser.add_argument("--connections", type=int, default=64, help="total connections (default 64)")
    parser.add_argument("--endpoints", type=lambda v: set(v.split(",")), default=None,
                        help="alone: only these, comma-separated "
                             "(e.g. healthz,stability,stability-new,stability-lua,healthz-again)")
    parser.add_argument("--scenario", choices=("mix", "slow-clients"), default="mix",
                        help="mix: wrk on the endpoint mix (default); slow-clients: hostile slow clients")
    parser.add_argument("--slow", type=int, default=40, help="slow-clients: clients of each kind (default 40)")
    parser.add_argument("--deadline", type=float, default=None,
                        help="slow-clients: GG_HEADER_TIMEOUT_S and GG_BODY_TIMEOUT_S (s; default the server's)")
    args = parser.parse_args(argv)
    if args.scenario == "slow-clients":
        return slow_clients(args)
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
        alone = {}
        if args.only in ("all", "alone"):
            chosen = [e for e in MIX + ALONE_ONLY if args.endpoints is None or e[0] in args.endpoints]
            for entry in chosen:
                alone.update(run_wrk(wrk, base, [entry], {entry[0]: args.alone_connections}, args.alone_duration))
        rss_start = rss_mib(proc.pid)  # memory of the mix: from here
        peak = PeakRss(proc.pid)
        results = {}
        if args.only in ("all", "mix"):
            conns = {m[0]: max(1, round(args.connections * m[4] / total_share)) for m in MIX}
            results = run_wrk(wrk, base, MIX, conns, args.duration)
        time.sleep(1.0)
        rss_end = rss_mib(proc.pid)
        rss_peak = peak.stop()
        healthy = httpx.get(base + "/healthz", timeout=5).status_code == 200
    finally:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()

    load = os.getloadavg()[0]
    print(f"server python -m app.server (default settings), {os.cpu_count()} CPUs shared with the load generator; "
          f"load average {load:.2f}")
    ok = healthy
    if alone:
        print(f"alone: each endpoint by itself, {args.alone_connections} connections, {args.alone_duration} s")
        rps_alone, _ = print_table(alone)
        base_rps = [rps_alone[k] for k in ("healthz", "healthz-again") if k in rps_alone]
        ok = ok and sum(errors_of(alone[k]) for k in RATIO_ENDPOINTS if k in alone) == 0
        for k in alone:
            if k not in RATIO_ENDPOINTS and errors_of(alone[k]):
                print(f"errors of {k} alone ({args.alone_connections} connections), by status: "
                      f"{alone[k]['statuses'].strip() or 'none (connection errors)'}; 503 is the compute pool's "
                      "overload answer (GG_COMPUTE_THREADS, with Retry-After); not part of the ratio's check")
        if base_rps and "stability" in rps_alone:
            healthz = sum(base_rps) / len(base_rps)
            ratio_alone = rps_alone["stability"] / healthz
            print(f"/v1/stability / /healthz throughput, each alone: {ratio_alone:.2f} (target >= 0.7; /healthz "
                  f"the mean of {len(base_rps)} runs: " + ", ".join(f"{v:.0f}" for v in base_rps) + " req/s)")
            ok = ok and ratio_alone >= 0.7
            if "stability-new" in rps_alone:
                print("/v1/stability with a new design per request / /healthz: "
                      f"{rps_alone['stability-new'] / healthz:.2f}")
            if "stability-new" in rps_alone and "stability-lua" in rps_alone:
                print(f"a new design per request / one design, both by the Lua callback: "
                      f"{rps_alone['stability-new'] / rps_alone['stability-lua']:.2f} (nothing cached: ~1)")
    if results:
        print(f"mix: every endpoint at once, {args.duration} s, {sum(r['connections'] for r in results.values())} "
              "connections")
        rps, errors_total = print_table(results)
        print(f"{'all':<15}{'':>6}{sum(rps.values()):>10.1f}{'':>18}{errors_total:>8}")
        growth = (rss_end - rss_start) / rss_start
        ratio = rps["stability"] / rps["healthz"]
        print(f"server memory (RSS): {rss_start:.1f} MiB at start, {rss_peak:.1f} MiB at peak, {rss_end:.1f} MiB at "
              f"the end ({growth:+.1%})")
        print(f"/v1/stability / /healthz throughput in the mix: {ratio:.2f} (~1 by construction: the event loop "
              "serves each connection in turn, so equal connection counts complete about equal requests)")
        ok = ok and errors_total == 0 and growth <= 0.10
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
