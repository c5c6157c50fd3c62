"""End to end over HTTP: a 10-source, 4-index advanced ECSS budget (POST /v1/pointing-budget with statistics)
against GET /healthz and the same budget without statistics, all in the same run on the same server.

The budget: a rate-damped (100, 200, 250) kg m^2 body at 500 km with ten sources (three scaled constant
torques, two orbit harmonics, a box's drag, two residual dipoles, white and Markov torque noise), the
indices APE, MPE over 600 s, RPE over 60 s and PDE over 600 s at 3000 s, at 99.73 % in the mixed
interpretation with a line of sight and requirements. Target: < 50 ms end to end (median). Measured twice:
over a real server, whose compute threads run at GG_COMPUTE_NICE (5 by default, so on a machine loaded by
other jobs they get a smaller share), and in process through the ASGI app with the threads not niced.

Run from the repository root:  .venv/bin/python benchmarks/pointing_statistics.py [--repeat 21]
"""

import argparse
import statistics
import sys
import time
from pathlib import Path

import httpx

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.server import running_server  # noqa: E402

UNIFORM = {"kind": "uniform", "low": 0.8, "high": 1.2}
SOURCES = [
    {"kind": "constant_body", "name": "thruster leak", "torque_n_m": [0.0, 0.0, 1e-7], "scale": UNIFORM},
    {"kind": "constant_body", "name": "solar pressure", "torque_n_m": [2e-8, 0.0, 0.0], "scale": UNIFORM},
    {"kind": "constant_lvlh", "name": "offset", "torque_n_m": [0.0, 3e-8, 0.0],
     "scale": {"kind": "normal", "mean": 1.0, "std": 0.1}},
    {"kind": "harmonic_body", "name": "thermal", "harmonic": 1, "cos_n_m": [1e-8, 0.0, 2e-8],
     "sin_n_m": [0.0, 1e-8, 0.0]},
    {"kind": "harmonic_lvlh", "name": "twice per orbit", "harmonic": 2, "cos_n_m": [0.0, 1e-8, 0.0],
     "sin_n_m": [5e-9, 0.0, 0.0]},
    {"kind": "aerodynamic", "name": "drag", "density_kg_m3": 1e-12, "projected_areas_m2": [0.5, 1.0, 0.5],
     "cp_offset_m": [0.05, 0.0, 0.02], "scale": {"kind": "uniform", "low": 0.5, "high": 2.0}},
    {"kind": "magnetic_dipole", "name": "electronics", "dipole_a_m2": [0.0, 0.0, 0.05], "inclination_deg": 97.4},
    {"kind": "magnetic_dipole", "name": "harness", "dipole_a_m2": [0.02, 0.0, 0.0], "inclination_deg": 97.4,
     "field": "tilted_dipole", "scale": UNIFORM},
    {"kind": "random_body", "name": "wheel jitter", "psd_n2_m2_per_hz": [1e-12, 1e-12, 4e-12]},
    {"kind": "random_body", "name": "sloshing", "psd_n2_m2_per_hz": [1e-11, 2e-11, 1e-11],
     "corner_frequency_hz": 0.01},
]
STATISTICS = {
    "indices": [{"index": "ape"}, {"index": "mpe", "window_s": 600.0}, {"index": "rpe", "window_s": 60.0},
                {"index": "pde", "window_s": 600.0, "separation_s": 3000.0}],
    "probability": 0.9973, "interpretation": "mixed", "method": "advanced", "line_of_sight": [1.0, 0.0, 0.0],
    "requirements_deg": {"ape": [0.5, 0.5, 0.5], "rpe": [0.1, 0.1, 0.1]},
}
DESIGN = {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0},
          "damper": {"kind": "rate", "coefficients_n_m_s": [0.05, 0.05, 0.05]}}
BODY = {**DESIGN, "disturbances": SOURCES, "statistics": STATISTICS}
TODAY = {**DESIGN, "disturbances": [s for s in SOURCES if s["kind"] != "random_body"]}
"""Today's budget of the same deterministic sources (a scale is nominal there): the baseline."""


def median_ms(client, method, path, body, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        r = client.request(method, path, json=body)
        r.content  # noqa: B018 - every byte received
        times.append(time.perf_counter() - t0)
        assert r.status_code == 200, r.text[:400]
    return statistics.median(times) * 1e3, r


def measure(client, repeat, where):
    for body in (BODY, TODAY):  # warm: first requests load what they import
        assert client.post("/v1/pointing-budget", json=body).status_code == 200
    health, _ = median_ms(client, "GET", "/healthz", None, repeat)
    today, _ = median_ms(client, "POST", "/v1/pointing-budget", TODAY, repeat)
    ecss, r = median_ms(client, "POST", "/v1/pointing-budget", BODY, repeat)
    st = r.json()["statistics"]
    assert st["bounded"] and len(st["indices"]) == 4 and len(st["indices"][0]["sources"]) == 10
    print(f"{where}, median of {repeat}:")
    print(f"  GET /healthz:                                               {health:8.1f} ms")
    print(f"  POST /v1/pointing-budget, 8 sources, no statistics (today): {today:8.1f} ms")
    print(f"  POST /v1/pointing-budget, 10 sources, 4 indices, advanced:  {ecss:8.1f} ms  (target < 50 ms)")
    print(f"  ratio ECSS budget / today's budget: {ecss / today:5.2f}x; ECSS budget / healthz: {ecss / health:5.1f}x")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=21)
    args = parser.parse_args()
    with running_server() as (url, _, _), httpx.Client(base_url=url, timeout=60.0) as client:
        measure(client, args.repeat, "uvicorn on loopback (compute threads at GG_COMPUTE_NICE, default 5)")
    import tempfile

    from fastapi.testclient import TestClient

    from app.main import create_app
    from app.settings import Settings

    with tempfile.TemporaryDirectory() as tmp, TestClient(create_app(Settings(
            sweeps_db_path=str(Path(tmp) / "sweeps.sqlite3"), access_log=False, compute_nice=0))) as client:
        measure(client, args.repeat, "in process (ASGI TestClient, compute threads not niced)")


if __name__ == "__main__":
    main()
