"""Benchmark of sweep execution: runs per second on 1 and 2 workers, local pool and Dask.

Run from the repository root:  .venv/bin/python benchmarks/sweep.py [--runs 4000] [--skip-dask] [--damped]
Problem: the tip-off sweep of the README: (100, 200, 250) kg m^2 with 5 kg m^2 scatter on each
moment, tip-off rates of 5e-5 rad/s (1 sigma) per axis, 500 km circular orbit, 10 orbits per run,
1001 samples, metrics only; --damped adds a rate damper of 0.01 N m s per axis (every run on the
gyrostat right-hand side, with the Jacobi-integral damping metrics). Inputs are drawn once (seed 1) and
every backend runs the same chunks.

For each backend and worker count: the start-up (pool or cluster plus the first chunk, which
loads the compiled integrator in each worker), then the warm time of the whole sweep through
Backend.run (best of --repeat). The pure cost of a run is core.sweep.runs.run_chunk in this process
(the best of several measurements, one before each backend). A backend's overhead is measured
apart from the integration, where contention cannot hide it: 400 one-run chunks of 1/100 orbit
(almost no work), whose worker-time per chunk is the cost of dispatching one chunk; divided by
the chunk size it is the overhead per run. On a machine shared with other work (see the load
average printed) the 2-worker rates mostly measure the contention. The scaling ratio is the
2-worker rate over the 1-worker rate (at most 2 on 2 cores).
The last line is end to end through the job runner and the SQLite store (inline backend).
"""

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from app.schemas.sweeps import SWEEP_EXAMPLES, SweepRequest  # noqa: E402
from app.settings import Settings  # noqa: E402
from app.sweeps.backends import DaskBackend, LocalProcessBackend  # noqa: E402
from app.sweeps.runner import SweepService  # noqa: E402
from core.simulation.batch import available_workers  # noqa: E402
from core.sweep.inputs import draw_inputs  # noqa: E402
from core.sweep.runs import run_chunk  # noqa: E402

DAMPER = {"kind": "rate", "coefficients_n_m_s": [0.01, 0.01, 0.01]}
"""The damper of --damped (N m s per axis)."""


def plan_and_inputs(runs, damped=False):
    spec = {**SWEEP_EXAMPLES["tip_off"]["value"], "runs": runs, **({"damper": DAMPER} if damped else {})}
    plan = SweepRequest.model_validate(spec).plan(Settings(max_sweep_runs=10**7))
    return spec, plan, draw_inputs(plan.distributions, plan.runs_per_point, plan.seed, plan.quantities)


def _design(plan):
    """The payload keys of a damped plan, as app.sweeps.runner sends them (none for a plain one)."""
    if not plan.gyrostat:
        return {}
    return {"gyrostat": plan.gyrostat, "damper": plan.damper, "disturbances": plan.disturbances}


def tasks_for(plan, x, chunk):
    common = {"orbit": plan.orbit, "duration_s": plan.duration_s, "samples": plan.samples,
              "threshold_rad": plan.threshold_rad, "layout": plan.layout, "rtol": plan.rtol,
              "max_rate_rad_s": plan.max_rate_rad_s, **_design(plan)}
    return [(i, {**common, "idx": i, "inputs": x[s:s + chunk]}) for i, s in enumerate(range(0, len(x), chunk))]


def tiny_tasks(plan, x, count):
    """count one-run chunks of a hundredth of an orbit: their time is almost all dispatch."""
    common = {"orbit": plan.orbit, "duration_s": plan.orbit.period_s / 100, "samples": 3,
              "threshold_rad": plan.threshold_rad, "layout": plan.layout, "rtol": plan.rtol,
              "max_rate_rad_s": plan.max_rate_rad_s, **_design(plan)}
    return [(i, {**common, "idx": i, "inputs": x[i:i + 1]}) for i in range(count)]


def timed_run(backend, tasks, repeat):
    best = float("inf")
    for _ in range(repeat):
        got = {}
        t0 = time.perf_counter()
        backend.run(tasks, lambda: False, got.__setitem__)  # on_result(index, result), in this thread
        best = min(best, time.perf_counter() - t0)
        assert len(got) == len(tasks)
    return best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=4000)
    ap.add_argument("--chunk-runs", type=int, default=Settings().sweep_chunk_runs)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--skip-dask", action="store_true")
    ap.add_argument("--damped", action="store_true", help="every run with a rate damper (DAMPER)")
    args = ap.parse_args(argv)

    load0 = os.getloadavg()[0]
    spec, plan, x = plan_and_inputs(args.runs, args.damped)
    design = {"layout": plan.layout, **{k: v for k, v in _design(plan).items() if k != "disturbances"}}
    n = len(x)
    print(f"{n} {'damped ' if args.damped else ''}runs of {plan.duration_s / plan.orbit.period_s:g} orbits, "
          f"{plan.samples} samples; "
          f"chunks of {args.chunk_runs}; {available_workers()} CPUs available")
    run_chunk(x[:4], plan.orbit, plan.duration_s, plan.samples, plan.threshold_rad, **design)  # compile / load
    t0 = time.perf_counter()
    run_chunk(x, plan.orbit, plan.duration_s, plan.samples, plan.threshold_rad, **design)
    pure = (time.perf_counter() - t0) / n
    print(f"pure run_chunk in this process: {pure * 1e3:.3f} ms per run ({1 / pure:.0f} runs/s)")

    tasks = tasks_for(plan, x, args.chunk_runs)
    warm = tasks_for(plan, x[:8], 4)
    rows = []
    makers = [("local", lambda w: (LocalProcessBackend(w), None))]
    if not args.skip_dask:
        from distributed import LocalCluster

        def dask_backend(w):
            cluster = LocalCluster(n_workers=w, processes=True, threads_per_worker=1, dashboard_address=None,
                                   silence_logs=40)
            return DaskBackend(cluster.scheduler_address), cluster

        makers.append(("dask", dask_backend))
    for name, make in makers:
        for workers in (1, 2):
            t0 = time.perf_counter()
            run_chunk(x[:500], plan.orbit, plan.duration_s, plan.samples, plan.threshold_rad, **design)
            pure = min(pure, (time.perf_counter() - t0) / 500)  # the least-disturbed measurement
            t0 = time.perf_counter()
            backend, cluster = make(workers)
            backend.run(warm * workers, lambda: False, lambda i, r: None)
            startup = time.perf_counter() - t0
            wall = timed_run(backend, tasks, args.repeat)
            tiny = timed_run(backend, tiny_tasks(plan, x, 400), args.repeat)
            backend.close()
            if cluster is not None:
                cluster.close()
            rows.append((name, workers, startup, wall, tiny * workers / 400))
    print(f"\npure cost (best measurement): {pure * 1e3:.3f} ms per run; load average {os.getloadavg()[0]:.1f} "
          f"(at the start {load0:.1f})")
    print("| backend | workers | start-up (s) | sweep (s) | runs/s | scaling 2/1 | per chunk (ms) | per run (ms) |")
    print("|---|---|---|---|---|---|---|---|")
    by = {(r[0], r[1]): r for r in rows}
    for name, workers, startup, wall, chunk_cost in rows:
        scaling = f"{by[(name, 1)][3] / wall:.2f}" if workers == 2 else ""
        print(f"| {name} | {workers} | {startup:.2f} | {wall:.2f} | {n / wall:.0f} | {scaling} | "
              f"{chunk_cost * 1e3:.2f} | {chunk_cost / args.chunk_runs * 1e3:.4f} |")
    print("per chunk: the worker-time of one dispatched one-run chunk of 1/100 orbit (400 of them), i.e. "
          "the backend's cost per chunk; per run: that over the chunk size, the backend's overhead per run")

    with tempfile.TemporaryDirectory() as tmp:
        service = SweepService(Settings(sweeps_db_path=os.path.join(tmp, "db.sqlite3"), sweep_workers=0,
                                        sweep_chunk_runs=args.chunk_runs, max_sweep_runs=10**7))
        try:
            t0 = time.perf_counter()
            job = service.wait(service.submit(SweepRequest.model_validate(spec)).id, timeout_s=3600)
            wall = time.perf_counter() - t0
        finally:
            service.close()
    assert job.state == "done", job.error
    print(f"\nend to end (runner + SQLite store, inline): {wall:.2f} s, {n / wall:.0f} runs/s, "
          f"{(wall / n - pure) * 1e3:+.3f} ms per run over the pure cost")


if __name__ == "__main__":
    main()
