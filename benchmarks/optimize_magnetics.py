"""Benchmark of design optimisation with hysteresis rods: evaluations per second, each a nonlinear settling run.

Run from the repository root:  .venv/bin/python benchmarks/optimize_magnetics.py [--repeat 3] [--rtol 1e-10]
Problem: docs/optimisation.md's rods example (a 10 kg bus with a 2 m boom and a 1 kg tip, 500 km polar orbit,
aligned dipole, two rods in the orbit plane whose common volume is the variable, 0 to 3e-5 m^3; settling from a
20 deg pitch libration within 10 deg, 60-orbit horizon, 10 samples per orbit).

1. In process (one core): EVALUATIONS design vectors drawn once (seed 1), core.design.evaluate_rows; best of
   --repeat. The work the server estimates for one evaluation (app.cost.optimize_evaluation_work, the dearest
   design within the bounds, in plain-body step attempts) is printed beside the measured time per evaluation.
2. The local pool of 2 workers: the same vectors in chunks of CHUNK through Backend.run with the job's chunk
   task (the pool's start-up paid before); best of --repeat.
"""

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from app.cost import optimize_evaluation_work  # noqa: E402
from app.design_problem import design_problem  # noqa: E402
from app.schemas.optimize import OptimizeRequest  # noqa: E402
from app.settings import Settings  # noqa: E402
from app.sweeps.backends import LocalProcessBackend  # noqa: E402
from core.design import evaluate_rows  # noqa: E402

ROD = {"coercivity_a_m": 12.0, "remanence_t": 0.004, "saturation_t": 0.027}
SPEC = {
    "bus": {"mass_kg": 10.0, "size_m": [0.2, 0.6, 0.2]},
    "boom": {"axis": "x", "mass_per_length_kg_m": 0.05, "length_m": 2.0, "tip_mass_kg": 1.0},
    "orbit": {"altitude_km": 500.0},
    "magnetics": {"field": "aligned_dipole", "inclination_deg": 90.0,
                  "rods": [{"axis": [1.0, 0.0, 0.0], "volume_m3": 0.0, **ROD},
                           {"axis": [0.0, 1.0, 0.0], "volume_m3": 0.0, **ROD}]},
    "settling": {"initial_alpha_deg": [0.0, 0.0, 20.0], "angle_deg": 10.0, "horizon_orbits": 60.0, "rtol": 1e-10},
    "variables": {"rod_volume_m3": {"low": 0.0, "high": 3e-5}},
    "objectives": ["added_mass_kg", "settling_time_s"],
    "constraints": {"settling_time_s": {"max": 300000.0}},
}
EVALUATIONS = 96
CHUNK = 12


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--rtol", type=float, default=1e-10)
    args = ap.parse_args()
    spec = {**SPEC, "settling": {**SPEC["settling"], "rtol": args.rtol}}
    problem = design_problem(OptimizeRequest.model_validate(spec))
    x = np.random.default_rng(1).uniform(problem.low, problem.high, (EVALUATIONS, 1))
    print(f"load average {os.getloadavg()[0]:.2f}, {os.cpu_count()} CPUs; rtol {args.rtol:g}")
    evaluate_rows(problem, x[:2])  # numba's compiled kernels loaded
    best = np.inf
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        evaluate_rows(problem, x)
        best = min(best, time.perf_counter() - t0)
    work = optimize_evaluation_work(problem, Settings(warm_up=False))
    each = best / EVALUATIONS
    print(f"in process (1 core)          {EVALUATIONS / best:7.1f} evaluations/s ({each * 1e3:.1f} ms each); the "
          f"estimate {work:.3g} plain attempts' work: {each / work * 1e6:.2f} us per unit")
    xin = np.hstack([np.zeros((EVALUATIONS, 1)), x])
    tasks = [(i, {"task": "design", "idx": i, "problem": problem, "inputs": xin[s:s + CHUNK]})
             for i, s in enumerate(range(0, EVALUATIONS, CHUNK))]
    local = LocalProcessBackend(2)
    try:
        local.run(tasks[:2], lambda: None, lambda i, r: None)  # start-up: the pool, the workers' imports, numba
        best = np.inf
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            local.run(tasks, lambda: None, lambda i, r: None)
            best = min(best, time.perf_counter() - t0)
        print(f"local pool, 2 workers        {EVALUATIONS / best:7.1f} evaluations/s")
    finally:
        local.close()


if __name__ == "__main__":
    main()
