"""Benchmark core.stability.batch against a loop of core.stability.classification.classify.

Run from the repository root:

    .venv/bin/python benchmarks/batch_stability.py [--rows 100000] [--repeats 7] [--baseline 3000]

Prints points per second (wall clock and process CPU time, best of repeats) for the vectorised
batch (classification only: row validation, K, verdicts, regions; then with frequencies; then
with margins: condition values and the distance to the nearest boundary) and for
the in-run baseline, a Python loop of classify (and natural_modes) over a subsample of the
same designs, with the ratio. Target: classification above 10 million points per second.
"""

import argparse
import os
import pathlib
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from core.body.inertia import k_parameters  # noqa: E402
from core.linear.rigid_body import natural_modes  # noqa: E402
from core.stability.batch import batch_stability  # noqa: E402
from core.stability.classification import VERDICTS, classify  # noqa: E402

TARGET_POINTS_PER_S = 10e6
MEAN_MOTION_RAD_S = 1.1e-3


def designs(rows, seed):
    """Random physical bodies: moments from second moments, so every row obeys the triangle inequalities."""
    s = np.random.default_rng(seed).uniform(0.0, 1000.0, (rows, 3))
    return np.column_stack([s[:, 1] + s[:, 2], s[:, 0] + s[:, 2], s[:, 0] + s[:, 1]])


def best_time(f, repeats):
    """Best wall-clock and best CPU time (s) of repeated calls; CPU time is what the process
    itself used, so it is less disturbed when the machine's cores are shared."""
    wall, cpu = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        f()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return min(wall), min(cpu)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=100_000, help="designs per batch call (default 100000)")
    ap.add_argument("--repeats", type=int, default=7, help="timed repeats, best kept (default 7)")
    ap.add_argument("--baseline", type=int, default=3000, help="rows in the classify loop (default 3000)")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)

    inertias = designs(args.rows, args.seed)
    sub = inertias[: args.baseline]
    batch_stability(inertias[:1000], MEAN_MOTION_RAD_S, max_rows=None)  # warm up

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"rows per call: {args.rows}, best of {args.repeats}; baseline loop over {sub.shape[0]} rows; "
          f"load average {load:.2f} on {os.cpu_count()} cores")
    results = {}
    for label, kw in (
        ("classification (K, verdicts, regions)", dict(frequencies=False, margins=False)),
        ("+ frequencies and growth rates", dict(margins=False)),
        ("+ frequencies + margins (conditions, distance)", {}),
    ):
        wall, cpu = best_time(lambda kw=kw: batch_stability(inertias, MEAN_MOTION_RAD_S, max_rows=None, **kw),
                              args.repeats)
        results[label] = (args.rows / wall, args.rows / cpu)
        print(f"  batch {label:48s} {args.rows / wall / 1e6:7.2f} M points/s wall ({wall * 1e3:6.1f} ms), "
              f"{args.rows / cpu / 1e6:7.2f} M points/s cpu")

    def loop_classify():
        for m in sub:
            classify(*(float(v) for v in k_parameters(*m)))

    def loop_full():
        for m in sub:
            kx, ky, kz = (float(v) for v in k_parameters(*m))
            classify(kx, ky, kz)
            natural_modes(kx, ky, kz, MEAN_MOTION_RAD_S)

    rep = max(1, args.repeats // 3)
    (w_c, c_c), (w_f, c_f) = best_time(loop_classify, rep), best_time(loop_full, rep)
    n_sub = sub.shape[0]
    print(f"  loop  classify                                       {n_sub / w_c / 1e3:7.2f} k points/s wall, "
          f"{n_sub / c_c / 1e3:7.2f} k points/s cpu")
    print(f"  loop  classify + natural_modes                       {n_sub / w_f / 1e3:7.2f} k points/s wall, "
          f"{n_sub / c_f / 1e3:7.2f} k points/s cpu")
    cls = results["classification (K, verdicts, regions)"]
    frq = results["+ frequencies and growth rates"]
    print(f"ratio batch/loop, classification: {cls[0] / (n_sub / w_c):,.0f}x wall, {cls[1] / (n_sub / c_c):,.0f}x cpu")
    print(f"ratio batch/loop, with frequencies: {frq[0] / (n_sub / w_f):,.0f}x wall, "
          f"{frq[1] / (n_sub / c_f):,.0f}x cpu")

    # the batch answers what the loop answers
    res = batch_stability(sub, MEAN_MOTION_RAD_S)
    for i, m in enumerate(sub):
        r = classify(*(float(v) for v in k_parameters(*m)))
        assert VERDICTS[res.verdict[i]] == r.verdict and (int(res.region_id[i]) or None) == r.region_id
    print(f"check: batch verdicts and regions equal classify on all {sub.shape[0]} baseline rows")
    ok = cls[0] >= TARGET_POINTS_PER_S
    print(f"target {TARGET_POINTS_PER_S / 1e6:.0f} M points/s for classification (wall clock): "
          f"{'met' if ok else 'NOT met'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
