"""Hostile load: the most expensive requests the server accepts, fired at once, against a normal /v1/equilibria.

Run from the repository root:  .venv/bin/python benchmarks/hostile_load.py [--concurrent 16] [--rounds 2]

Starts the service on a free loopback port with its defaults (python -m app.server; the sweeps database in a
temporary directory), then:

1. times /v1/equilibria (the "skewed_wheel" example, a normal ~0.3 s heavy request) alone, one after another;
2. fires --concurrent hostile /v1/simulate requests at once, --rounds times, each the most expensive of its
   kind that the cost estimate still accepts (the longest duration app.cost lets through, found by bisection
   in process on app.simulation.prepare): the plain body at 1000 orbits, rtol 1e-14, 100,001 samples and the
   largest rate; 2,000 plates facing every way; 20 harmonic terms with a spherical damper; a strong wheel;
3. meanwhile times /v1/equilibria again, one request after another until the hostile ones have all answered;

and prints the latencies alone and under load (median, 90th percentile, max), their ratio, and the hostile
requests' statuses and times. Bounded: at most concurrent x rounds hostile requests, each with a 90 s client
timeout, and the whole run stops after --max-s seconds; only 127.0.0.1 is contacted.
"""

import argparse
import concurrent.futures
import os
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

import httpx
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from app.errors import LimitExceededError  # noqa: E402
from app.schemas.gyrostat import EQUILIBRIA_EXAMPLES  # noqa: E402
from app.schemas.simulate import SimulateRequest  # noqa: E402
from app.settings import Settings  # noqa: E402
from app.simulation import prepare  # noqa: E402
from benchmarks.server import running_server  # noqa: E402

EQUILIBRIA = EQUILIBRIA_EXAMPLES["skewed_wheel"]["value"]
LAGRANGE = {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0}, "model": "nonlinear"}


def _plates(count, seed=1):
    rng = np.random.default_rng(seed)
    plates = [{"area_m2": 1.0, "normal": rng.normal(size=3).tolist(), "center_m": rng.normal(size=3).tolist()}
              for _ in range(count)]
    return [{"kind": "aerodynamic", "density_kg_m3": 1e-11, "plates": plates[i:i + 100]}
            for i in range(0, count, 100)]


FAMILIES = {
    "plain, 100,001 samples, rtol 1e-14": lambda rate: {
        **LAGRANGE, "rtol": 1e-14, "samples": 100_001, "duration": {"orbits": 1000},
        "initial": {"alpha_deg": [10, 10, 10], "alpha_dot_rad_s": [0.0, 0.0, rate]}},
    "2,000 plates, rtol 1e-10": lambda orbits: {
        **LAGRANGE, "rtol": 1e-10, "samples": 11, "duration": {"orbits": orbits}, "disturbances": _plates(2000)},
    "20 harmonic terms + sphere, rtol 1e-13": lambda orbits: {
        **LAGRANGE, "rtol": 1e-13, "samples": 1001, "duration": {"orbits": orbits},
        "damper": {"kind": "spherical", "inertia_kg_m2": 5.0, "coefficient_n_m_s": 0.5},
        "disturbances": [{"kind": "harmonic_body", "harmonic": k % 5 + 1, "cos_n_m": [1e-6, 0.0, 0.0],
                          "sin_n_m": [0.0, 1e-6, 0.0]} for k in range(20)]},
    "wheel 50 N m s, rtol 1e-12": lambda orbits: {
        **LAGRANGE, "rtol": 1e-12, "samples": 1001, "duration": {"orbits": orbits},
        "wheel_momentum_n_m_s": [0.0, 50.0, 0.0]},
}
"""Each family's request as a function of the one parameter bisected: the rate (rad/s) of the first, the
duration (orbits) of the others."""


def accepted(body, settings) -> bool:
    try:
        prepare(SimulateRequest.model_validate(body), settings, allow_eccentric=True)
    except LimitExceededError:
        return False
    return True


def most_expensive(family, settings):
    """The family's body at the largest parameter the estimate accepts (bisection, 40 halvings)."""
    lo, hi = 0.0, (settings.max_rate_rad_s if "rate" in family.__code__.co_varnames else settings.max_orbits)
    if accepted(family(hi), settings):
        return family(hi)
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if accepted(family(mid), settings) else (lo, mid)
    return family(lo)


def time_equilibria(client, url, stop, results):
    """POST /v1/equilibria one after another until stop is set; append (status, seconds)."""
    while not stop.is_set():
        t0 = time.perf_counter()
        try:
            status = client.post(url + "/v1/equilibria", json=EQUILIBRIA, timeout=90.0).status_code
        except httpx.HTTPError as exc:
            status = type(exc).__name__
        results.append((status, time.perf_counter() - t0))


def summary(samples):
    times = sorted(t for _, t in samples)
    p90 = times[min(len(times) - 1, int(0.9 * len(times)))]
    return statistics.median(times), p90, times[-1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--concurrent", type=int, default=16, help="hostile requests fired at once (count)")
    ap.add_argument("--rounds", type=int, default=2, help="times the concurrent volley is fired (count)")
    ap.add_argument("--alone", type=int, default=10, help="/v1/equilibria requests timed alone (count)")
    ap.add_argument("--max-s", type=float, default=300.0, help="stop waiting for the hostile requests after (s)")
    args = ap.parse_args(argv)
    settings = Settings(warm_up=False)
    bodies = {name: most_expensive(family, settings) for name, family in FAMILIES.items()}
    for name, body in bodies.items():
        if "initial" in body:
            print(f"hostile: {name}: rate {body['initial']['alpha_dot_rad_s'][2]:.4g} rad/s")
        else:
            print(f"hostile: {name}: {body['duration']['orbits']:.4g} orbits")
    names = list(bodies)
    with tempfile.TemporaryDirectory() as tmp, running_server(
            env={"GG_SWEEPS_DB_PATH": str(Path(tmp) / "sweeps.sqlite3"), "GG_ACCESS_LOG": "false"}) as (url, _, _):
        assert url.startswith("http://127.0.0.1:")
        with httpx.Client() as client:
            for _ in range(3):  # warm: connections, caches
                client.post(url + "/v1/equilibria", json=EQUILIBRIA, timeout=90.0)
            alone = []
            for _ in range(args.alone):
                t0 = time.perf_counter()
                status = client.post(url + "/v1/equilibria", json=EQUILIBRIA, timeout=90.0).status_code
                alone.append((status, time.perf_counter() - t0))
            stop = threading.Event()
            loaded = []
            prober = threading.Thread(target=time_equilibria, args=(client, url, stop, loaded), daemon=True)
            hostile = []
            start = time.perf_counter()

            def fire(i):
                name = names[i % len(names)]
                t0 = time.perf_counter()
                try:
                    with httpx.Client() as c:
                        status = c.post(url + "/v1/simulate", json=bodies[name], timeout=90.0).status_code
                except httpx.HTTPError as exc:
                    status = type(exc).__name__
                return name, status, time.perf_counter() - t0

            with concurrent.futures.ThreadPoolExecutor(args.concurrent) as pool:
                prober.start()
                for _ in range(args.rounds):
                    futures = [pool.submit(fire, i) for i in range(args.concurrent)]
                    done, _ = concurrent.futures.wait(futures, timeout=max(0.0, args.max_s - (time.perf_counter()
                                                                                               - start)))
                    hostile += [f.result() for f in done]
                    if len(done) < len(futures):
                        print("stopped waiting: --max-s reached")
                        break
            stop.set()
            prober.join(timeout=95.0)
            load_s = time.perf_counter() - start
    cpu = os.popen("lscpu | grep 'Model name'").read().split(":", 1)[-1].strip()
    a, b = summary(alone), summary(loaded)
    print(f"processor: {cpu}; {os.cpu_count()} CPUs; server on its defaults (GG_COMPUTE_THREADS 2, "
          f"GG_COMPUTE_TIMEOUT_S 30)")
    print(f"/v1/equilibria alone:        median {a[0]:.3f} s, p90 {a[1]:.3f} s, max {a[2]:.3f} s "
          f"({len(alone)} requests, statuses {sorted(set(s for s, _ in alone))})")
    print(f"/v1/equilibria hostile load: median {b[0]:.3f} s, p90 {b[1]:.3f} s, max {b[2]:.3f} s "
          f"({len(loaded)} requests, statuses {sorted(set(str(s) for s, _ in loaded))})")
    print(f"ratio under load / alone:    median {b[0] / a[0]:.1f}x, p90 {b[1] / a[1]:.1f}x, max {b[2] / a[2]:.1f}x")
    print(f"hostile: {len(hostile)} requests over {load_s:.1f} s ({args.concurrent} at once, {args.rounds} rounds)")
    for name in names:
        mine = [(s, t) for n, s, t in hostile if n == name]
        if mine:
            print(f"  {name}: statuses {sorted(set(str(s) for s, _ in mine))}, "
                  f"{min(t for _, t in mine):.1f}-{max(t for _, t in mine):.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
