"""Wall time of one nonlinear Monte Carlo of POST /v1/pointing-budget on each sweep backend: inline, the local
process pool and a Dask LocalCluster (the pool's and the cluster's start excluded: one warm-up request first).

    PYTHONPATH=$PWD python benchmarks/monte_carlo_backends.py --runs 200 --workers 2

The answers are compared byte for byte (app.sweeps.members: the same request and seed give the same bytes).
"""

import argparse
import copy
import tempfile
import time
from pathlib import Path

from fastapi.testclient import TestClient

from app.main import create_app
from app.settings import Settings

BODY = {
    "inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0},
    "damper": {"kind": "rate", "coefficients_n_m_s": [0.05, 0.05, 0.05]},
    "disturbances": [
        {"kind": "constant_body", "name": "leak", "torque_n_m": [0.0, 0.0, 1e-7],
         "scale": {"kind": "uniform", "low": 0.5, "high": 1.5}},
        {"kind": "harmonic_body", "name": "orbit rate", "harmonic": 1, "cos_n_m": [1e-7, 0.0, 0.0],
         "sin_n_m": [0.0, 0.0, 0.0]},
        {"kind": "random_body", "name": "noise", "psd_n2_m2_per_hz": [1e-10, 1e-10, 1e-10]},
    ],
    "statistics": {"indices": [{"index": "ape"}, {"index": "rpe", "window_s": 600.0}], "probability": 0.9,
                   "interpretation": "mixed", "monte_carlo": {"runs": 200, "seed": 5, "model": "nonlinear"}},
}


def timed(settings: dict, runs: int) -> tuple[float, bytes]:
    body = copy.deepcopy(BODY)
    db = Path(tempfile.mkdtemp()) / "sweeps.sqlite3"
    with TestClient(create_app(Settings(warm_up=True, sweeps_db_path=str(db), compute_timeout_s=3600.0,
                                        max_monte_carlo_work=10**12, **settings))) as c:
        body["statistics"]["monte_carlo"]["runs"] = 2
        assert c.post("/v1/pointing-budget", json=body).status_code == 200  # starts the pool, loads the kernels
        body["statistics"]["monte_carlo"]["runs"] = runs
        t0 = time.perf_counter()
        r = c.post("/v1/pointing-budget", json=body)
        elapsed = time.perf_counter() - t0
        assert r.status_code == 200, r.text
        return elapsed, r.content


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    results = {"inline": timed({"sweep_workers": 0}, args.runs),
               f"local pool ({args.workers} processes)": timed({"sweep_workers": args.workers}, args.runs)}
    from distributed import LocalCluster

    with LocalCluster(n_workers=args.workers, processes=True, threads_per_worker=1, dashboard_address=None,
                      silence_logs=40) as cluster:
        results[f"dask ({args.workers} workers)"] = timed({"dask_scheduler": cluster.scheduler_address}, args.runs)
    for name, (s, _) in results.items():
        print(f"{name:28s} {s:8.2f} s  ({args.runs} members)")
    answers = {content for _, content in results.values()}
    print("answers byte for byte equal:", len(answers) == 1)


if __name__ == "__main__":
    main()
