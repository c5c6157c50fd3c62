"""Per-step cost of each model of the nonlinear simulator against the plain rigid body, over HTTP and in process.

Run from the repository root:  .venv/bin/python benchmarks/per_step.py [--rounds 5] [--no-http] [--cpu]

Each case is POST /v1/simulate with inertia (100, 200, 250) kg m^2, 500 km circular, 5 deg initial angles,
1000 orbits, 11 samples, rtol 1e-10, so integration dominates the answer. A request runs alone (the
client waits for its answer before the next), the cases alternate (plain, wheel, sphere, ...; then
again), and each case keeps its best of --rounds: a shared machine's load then falls on every case
alike. Per step = the request's wall time / the answer's diagnostics.steps (accepted steps).
"In process": the same request prepared once by app.simulation.prepare, then only app.simulation.run
(the core simulate_nonlinear call) timed, the same way. Printed: each case's us/step, its ratio to the
plain rigid body of the same run, the goal and whether it is met; then the ratio per step attempt (accepted or
rejected), which takes out the rejections a model's problem causes (the aerodynamic box's |n.v| has a kink
where a face turns edge-on to the flow, and the step-size control rejects steps across it).
"""

import argparse
import math
import os
import sys
import time
from pathlib import Path

import httpx

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.server import running_server  # noqa: E402

BASE = {
    "inertia_kg_m2": [100.0, 200.0, 250.0],
    "orbit": {"altitude_km": 500.0},
    "initial": {"alpha_deg": [5.0, 5.0, 5.0]},
    "duration": {"orbits": 1000},
    "samples": 11,
    "rtol": 1e-10,
}
PLAIN = "plain rigid body"
CASES = {
    PLAIN: {},
    "pitch wheel 0.02 N m s": {"wheel_momentum_n_m_s": [0.0, 0.0, 0.02]},
    "spherical damper (+3 states)": {"damper": {"kind": "spherical", "inertia_kg_m2": 0.5,
                                                "coefficient_n_m_s": 0.002}},
    "rate damper + aero box + dipole": {
        "damper": {"kind": "rate", "coefficients_n_m_s": [0.003, 0.003, 0.003]},
        "disturbances": [
            {"kind": "aerodynamic", "density_kg_m3": 1e-12, "projected_areas_m2": [1.0, 2.0, 1.0],
             "cp_offset_m": [0.05, 0.0, 0.02]},
            {"kind": "magnetic_dipole", "dipole_a_m2": [0.1, 0.0, 0.0], "inclination_deg": 57.3},
        ]},
}
"""The models of the per-step goals. The dampers are weak, so the librations last the 1000 orbits and
every run takes thousands of steps (a strong damper stills them and the run's few steps then measure
the call's fixed cost, not the step)."""
GOALS = {"pitch wheel 0.02 N m s": 1.2, "spherical damper (+3 states)": 1.6, "rate damper + aero box + dipole": 2.0}
"""Largest per-step cost over the plain rigid body's (ratio)."""


def body(name: str) -> dict:
    return {**BASE, **CASES[name]}


def http_costs(rounds: int) -> dict[str, tuple[float, int, int]]:
    """Best wall time per accepted step (us), the steps and the rejected steps, per case, over HTTP (a fresh
    server)."""
    best = {name: math.inf for name in CASES}
    steps = {}
    with running_server() as (url, _, _), httpx.Client(base_url=url, timeout=600.0) as client:
        for name in CASES:  # warm: each right-hand side's copy loaded once
            assert client.post("/v1/simulate", json=body(name)).status_code == 200
        for _ in range(rounds):
            for name in CASES:
                start = time.perf_counter()
                r = client.post("/v1/simulate", json=body(name))
                wall = time.perf_counter() - start
                assert r.status_code == 200, r.text[:400]
                d = r.json()["diagnostics"]
                steps[name] = (d["steps"], d["rejected_steps"])
                best[name] = min(best[name], wall)
    return {name: (best[name] / steps[name][0] * 1e6, *steps[name]) for name in CASES}


def in_process_costs(rounds: int, clock=time.perf_counter) -> dict[str, tuple[float, int, int]]:
    """The same per step, the core call alone (app.simulation.run on inputs prepared once), timed by clock
    (time.thread_time: the CPU time of this thread, which a loaded machine's preemption does not inflate)."""
    from app.schemas.simulate import SimulateRequest
    from app.settings import Settings
    from app.simulation import prepare, run

    settings = Settings()
    inputs = {name: prepare(SimulateRequest.model_validate(body(name)), settings, allow_eccentric=True)
              for name in CASES}
    best = {name: math.inf for name in CASES}
    steps = {}
    for name in CASES:
        run(inputs[name], "nonlinear")
    for _ in range(rounds):
        for name in CASES:
            start = clock()
            h = run(inputs[name], "nonlinear")
            best[name] = min(best[name], clock() - start)
            steps[name] = (h.diagnostics["steps"], h.diagnostics["rejected_steps"])
    return {name: (best[name] / steps[name][0] * 1e6, *steps[name]) for name in CASES}


def report(title: str, costs: dict[str, tuple[float, int, int]]) -> bool:
    """Print each case's cost per accepted step against the goals, and per step attempt (accepted or
    rejected: the same per-step cost with the problem's rejections taken out)."""
    base, base_steps, base_rejected = costs[PLAIN]
    base_attempt = base * base_steps / (base_steps + base_rejected)
    print(title)
    print(f"  {'case':34s} {'us/step':>8s} {'ratio':>6s} {'goal':>6s}  {'':7s} {'steps':>6s} {'rejected':>8s} "
          f"{'per attempt':>11s}")
    ok = True
    for name, (us, n, rejected) in costs.items():
        ratio = us / base
        goal = GOALS.get(name)
        verdict = "" if goal is None else ("met" if ratio <= goal else "NOT MET")
        ok &= goal is None or ratio <= goal
        attempt = us * n / (n + rejected) / base_attempt
        print(f"  {name:34s} {us:8.3f} {ratio:6.2f} {'' if goal is None else f'<= {goal:g}':>6s}  {verdict:7s} "
              f"{n:6d} {rejected:8d} {attempt:10.2f}x")
    return ok


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=5, help="alternated rounds; each case keeps its best")
    ap.add_argument("--no-http", action="store_true", help="in process only")
    ap.add_argument("--no-process", action="store_true", help="over HTTP only")
    ap.add_argument("--cpu", action="store_true", help="in process, also by the thread's CPU time")
    args = ap.parse_args(argv)
    print(f"1000 orbits, 11 samples, rtol 1e-10, best of {args.rounds} alternated rounds; "
          f"load average {os.getloadavg()[0]:.2f} at the start")
    ok = True
    if not args.no_http:
        ok &= report("over HTTP (POST /v1/simulate, wall time at the client / diagnostics.steps):",
                     http_costs(args.rounds))
    if not args.no_process:
        ok &= report("in process (app.simulation.run, the core call alone):", in_process_costs(args.rounds))
        if args.cpu:
            ok &= report("in process, CPU time of the thread (time.thread_time):",
                         in_process_costs(args.rounds, time.thread_time))
    print(f"load average {os.getloadavg()[0]:.2f} at the end")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
