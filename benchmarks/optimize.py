"""Benchmark of design optimisation: evaluations per second on 2 workers (local pool and Dask), and the
48 x 60 (population x generations) NSGA-II front of the boom problem end to end.

Run from the repository root:  .venv/bin/python benchmarks/optimize.py [--skip-dask]
Problem: the "boom_pitch_torque" example of POST /v1/design/optimize (100 kg bus, 0.2 kg/m boom along x,
a tip mass, a constant 1e-6 N m pitch torque; added mass against the pitch offset, offset <= 0.01 rad).

1. Evaluations per second: 2880 design vectors drawn once (seed 1), cut as the job cuts a generation of
   48 (4 chunks of 12 on 2 workers), through Backend.run with the job's chunk task; the baseline is the
   same vectors evaluated in this process (core.design.evaluate_rows, one core). Best of --repeat.
2. End to end: POST /v1/design/optimize with population 48 and generations 60 on a server with the
   local pool of 2 workers, then on Dask (a LocalCluster of 2 worker processes), polled until done:
   the wall time from the POST to the done job (the pool's or cluster's start is paid before, by a
   small job), and whether the fronts are byte for byte the same.
"""

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from fastapi.testclient import TestClient  # noqa: E402

from app.design_problem import design_problem  # noqa: E402
from app.main import create_app  # noqa: E402
from app.responses import dumps  # noqa: E402
from app.schemas.optimize import OPTIMIZE_EXAMPLES, OptimizeRequest  # noqa: E402
from app.settings import Settings  # noqa: E402
from app.sweeps.backends import DaskBackend, LocalProcessBackend  # noqa: E402
from core.design import evaluate_rows  # noqa: E402

SPEC = {**OPTIMIZE_EXAMPLES["boom_pitch_torque"]["value"], "algorithm": {"population": 48, "generations": 60,
                                                                          "seed": 1}}
EVALUATIONS = 48 * 60
CHUNK = 12


def vectors():
    problem = design_problem(OptimizeRequest.model_validate(SPEC))
    x = np.random.default_rng(1).uniform(problem.low, problem.high, (EVALUATIONS, len(problem.variables)))
    return problem, np.hstack([np.zeros((EVALUATIONS, 1)), x])


def backend_rate(backend, problem, xin, repeat):
    tasks = [(i, {"task": "design", "idx": i, "problem": problem, "inputs": xin[s:s + CHUNK]})
             for i, s in enumerate(range(0, len(xin), CHUNK))]
    backend.run(tasks[:4], lambda: None, lambda i, r: None)  # start-up: the pool, the workers' imports
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        backend.run(tasks, lambda: None, lambda i, r: None)
        best = min(best, time.perf_counter() - t0)
    return len(xin) / best


def end_to_end(settings, label):
    with TestClient(create_app(settings)) as c:
        small = {**SPEC, "algorithm": {"population": 8, "generations": 1, "seed": 1}}
        wait(c, c.post("/v1/design/optimize", json=small).json()["id"])  # the backend's start-up
        t0 = time.perf_counter()
        job_id = c.post("/v1/design/optimize", json=SPEC).json()["id"]
        job = wait(c, job_id)
        elapsed = time.perf_counter() - t0
    assert job["state"] == "done", job
    r = job["result"]
    print(f"{label:28s} {elapsed:7.2f} s  {r['evaluations']} evaluations ({r['evaluations'] / elapsed:.0f}/s), "
          f"front of {len(r['front'])}, backend {job['backend']}")
    return elapsed, dumps(r)


def wait(c, job_id):
    while (job := c.get(f"/v1/design/optimize/{job_id}").json())["state"] in ("queued", "running"):
        time.sleep(0.05)
    return job


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--skip-dask", action="store_true")
    args = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}, {os.cpu_count()} CPUs")
    problem, xin = vectors()
    best = np.inf
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        evaluate_rows(problem, xin[:480, 1:])
        best = min(best, time.perf_counter() - t0)
    print(f"in process (1 core)          {480 / best:7.0f} evaluations/s ({best / 480 * 1e3:.2f} ms each)")
    local = LocalProcessBackend(2)
    try:
        print(f"local pool, 2 workers        {backend_rate(local, problem, xin, args.repeat):7.0f} evaluations/s")
    finally:
        local.close()
    cluster = None
    if not args.skip_dask:
        import distributed

        cluster = distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                           dashboard_address=None, silence_logs=40)
        dask = DaskBackend(cluster.scheduler_address)
        try:
            print(f"Dask LocalCluster, 2 workers {backend_rate(dask, problem, xin, args.repeat):7.0f} evaluations/s")
        finally:
            dask.close()
    with tempfile.TemporaryDirectory() as tmp:
        t_local, front_local = end_to_end(Settings(warm_up=False, sweeps_db_path=f"{tmp}/local.sqlite3",
                                                   sweep_workers=2), "48 x 60, local pool (2)")
        if cluster is not None:
            t_dask, front_dask = end_to_end(Settings(warm_up=False, sweeps_db_path=f"{tmp}/dask.sqlite3",
                                                     dask_scheduler=cluster.scheduler_address), "48 x 60, Dask (2)")
            print(f"fronts byte for byte equal: {front_local == front_dask}")
            cluster.close()


if __name__ == "__main__":
    main()
