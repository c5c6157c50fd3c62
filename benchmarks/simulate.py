"""Benchmark of the nonlinear simulator: compiled DOP853 vs solve_ivp, accuracy, start-up cost.

Run from the repository root:  .venv/bin/python benchmarks/simulate.py
Problem (as shared/PERFORMANCE.md): inertia (100, 200, 250) kg m^2, 500 km circular orbit,
1 deg initial angles on each axis, 100 orbits, 200 samples per orbit (20,001 samples).
Reference: scipy solve_ivp DOP853 at rtol 1e-13 (cross-checked with the compiled one at 3e-14).
Baseline: core.simulate.simulate_nonlinear_scipy (solve_ivp DOP853 on the compiled RHS), at the
tolerance whose error matches the compiled simulator's at its default. Timings are warm (best
of several runs); the start-up cost is measured in fresh processes with a cold and a warm
numba cache.
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from scipy.integrate import solve_ivp  # noqa: E402

from core import nonlinear  # noqa: E402
from core.batch import available_workers, simulate_batch  # noqa: E402
from core.orbit import circular_orbit, eccentric_orbit  # noqa: E402
from core.nonlinear import simulate_nonlinear  # noqa: E402
from core.simulate import _rhs, simulate_nonlinear_scipy  # noqa: E402
from core.simulation_inputs import DEFAULT_RTOL, initial_state, integration_params, sample_times  # noqa: E402

MOMENTS = np.array([100.0, 200.0, 250.0])
ORBIT = circular_orbit(altitude_m=500e3)
ALPHA0 = np.radians([1.0, 1.0, 1.0])
ORBITS = 100
SAMPLES_PER_ORBIT = 200
REFERENCE_RTOL = 1e-13
STARTUP_SNIPPET = (
    "import time; t0 = time.perf_counter(); import core.nonlinear as nl; t1 = time.perf_counter(); "
    "nl.warm_up(); t2 = time.perf_counter(); print(t1 - t0, t2 - t1)"
)


def timed(fn, repeat):
    """(best, median) wall time of fn() over repeat calls (s), and the last result."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return min(times), statistics.median(times), result


def startup_cost():
    """(import s, warm_up s) in a fresh process with a cold, then a warm, numba cache."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONPATH=str(ROOT))
        out = []
        for _ in ("cold", "warm"):
            run = subprocess.run([sys.executable, "-c", STARTUP_SNIPPET], env=env, cwd=ROOT,
                                 capture_output=True, text=True, check=True)
            out.append(tuple(float(v) for v in run.stdout.split()))
        return out


def max_angle_error(history, reference):
    return float(np.max(np.abs(history.alpha_rad - reference.alpha_rad)))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=20, help="warm runs of the compiled simulator")
    parser.add_argument("--no-startup", action="store_true", help="skip the fresh-process start-up measurement")
    args = parser.parse_args()

    print(f"problem: inertia {MOMENTS.tolist()} kg m^2, 500 km circular, 1 deg initial angles, {ORBITS} orbits, "
          f"{ORBITS * SAMPLES_PER_ORBIT + 1} samples; default rtol {DEFAULT_RTOL:g}; "
          f"{available_workers()} CPUs available")
    if not args.no_startup:
        (imp_cold, warm_cold), (imp_warm, warm_warm) = startup_cost()
        print(f"first-call cost (fresh process): import core.nonlinear {imp_cold:.2f} s + warm_up() compile "
              f"{warm_cold:.2f} s with a cold numba cache; import {imp_warm:.2f} s + warm_up() {warm_warm:.2f} s "
              "with the cache warm")
    t_warm = nonlinear.warm_up()
    print(f"warm_up() in this process: {t_warm:.2f} s")

    t = sample_times(ORBITS * ORBIT.period_s, ORBITS * SAMPLES_PER_ORBIT + 1)
    reference = simulate_nonlinear_scipy(MOMENTS, ORBIT, ALPHA0, [0, 0, 0], t, rtol=REFERENCE_RTOL)
    cross = simulate_nonlinear(MOMENTS, ORBIT, ALPHA0, [0, 0, 0], t, rtol=3e-14)
    print(f"reference: scipy DOP853 rtol {REFERENCE_RTOL:g}; compiled at 3e-14 differs from it by "
          f"{max_angle_error(cross, reference):.1e} rad")

    best, median, h = timed(lambda: simulate_nonlinear(MOMENTS, ORBIT, ALPHA0, [0, 0, 0], t), args.repeat)
    err = max_angle_error(h, reference)
    d = h.diagnostics
    print(f"compiled simulate_nonlinear: {best * 1e3:.1f} ms best, {median * 1e3:.1f} ms median; max angle error "
          f"{err:.1e} rad; Jacobi drift {d['jacobi_relative_drift']:.1e}; steps {d['steps']} "
          f"(+{d['rejected_steps']} rejected), nfev {d['nfev']}")
    prep = nonlinear.prepare_run(MOMENTS, ORBIT, ALPHA0, [0, 0, 0], t, "gravity_gradient", DEFAULT_RTOL,
                                 nonlinear.MAX_STEPS)
    tau = t * ORBIT.mean_motion_rad_s
    k_best, _, _ = timed(lambda: nonlinear.run_kernel(prep.params, prep.y0, tau, DEFAULT_RTOL, prep.max_steps, True),
                         args.repeat)
    m_best, _, _ = timed(lambda: nonlinear.simulate_metrics(MOMENTS, ORBIT, ALPHA0, [0, 0, 0], t), args.repeat)
    print(f"  of which integration (compiled kernel) {k_best * 1e3:.1f} ms; metrics-only run {m_best * 1e3:.1f} ms")

    # the baseline at equal accuracy: loosen scipy's rtol while it stays at least as accurate
    rtol_b = DEFAULT_RTOL
    base = simulate_nonlinear_scipy(MOMENTS, ORBIT, ALPHA0, [0, 0, 0], t, rtol=rtol_b)
    for _ in range(4):
        trial = simulate_nonlinear_scipy(MOMENTS, ORBIT, ALPHA0, [0, 0, 0], t, rtol=2 * rtol_b)
        if max_angle_error(trial, reference) > err:
            break
        rtol_b, base = 2 * rtol_b, trial
    b_best, b_median, base = timed(lambda: simulate_nonlinear_scipy(MOMENTS, ORBIT, ALPHA0, [0, 0, 0], t, rtol=rtol_b),
                                   3)
    err_b = max_angle_error(base, reference)
    y0 = initial_state(ORBIT, ALPHA0, [0, 0, 0])
    f = _rhs(integration_params(MOMENTS, ORBIT, "gravity_gradient"))
    s_best, _, _ = timed(lambda: solve_ivp(f, (0.0, tau[-1]), y0, method="DOP853", t_eval=tau, rtol=rtol_b,
                                           atol=rtol_b), 3)
    print(f"solve_ivp baseline simulate_nonlinear_scipy (rtol {rtol_b:g}): {b_best * 1e3:.0f} ms best, "
          f"{b_median * 1e3:.0f} ms median; max angle error {err_b:.1e} rad; Jacobi drift "
          f"{base.diagnostics['jacobi_relative_drift']:.1e}; nfev {base.diagnostics['nfev']}")
    print(f"  of which integration (solve_ivp call) {s_best * 1e3:.0f} ms")
    print(f"ratio at equal accuracy: {b_best / best:.0f}x end to end, {s_best / k_best:.0f}x integration only")

    ecc = eccentric_orbit(eccentricity=0.01, perigee_altitude_m=500e3)
    te = sample_times(ORBITS * ecc.period_s, ORBITS * SAMPLES_PER_ORBIT + 1)
    e_best, _, he = timed(lambda: simulate_nonlinear(MOMENTS, ecc, ALPHA0, [0, 0, 0], te), args.repeat)
    print(f"eccentric e = 0.01, same problem: {e_best * 1e3:.1f} ms best; steps {he.diagnostics['steps']}")

    runs = 16
    rng = np.random.default_rng(0)
    a0s = np.radians(rng.uniform(-5.0, 5.0, (runs, 3)))
    serial, _, _ = timed(lambda: simulate_batch(MOMENTS, ORBIT, a0s, [0, 0, 0], t, metrics_only=True, workers=1), 2)
    parallel, _, _ = timed(lambda: simulate_batch(MOMENTS, ORBIT, a0s, [0, 0, 0], t, metrics_only=True), 2)
    print(f"batch of {runs} metrics-only runs: {serial * 1e3:.0f} ms on 1 worker, {parallel * 1e3:.0f} ms on "
          f"{available_workers()} ({serial / parallel:.2f}x)")


if __name__ == "__main__":
    main()
