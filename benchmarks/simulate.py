"""Benchmark of the nonlinear simulator: compiled DOP853 vs solve_ivp, accuracy, start-up cost.

Run from the repository root:  .venv/bin/python benchmarks/simulate.py
Problem (as shared/PERFORMANCE.md): inertia (100, 200, 250) kg m^2, 500 km circular orbit,
1 deg initial angles on each axis, 100 orbits, 200 samples per orbit (20,001 samples).
Damped section (issue 15, ``--damped`` runs it alone): the cost per orbit and per step of the
compiled run with a wheel, a rate damper, a spherical damper (3 more states) and disturbance
torques against the plain rigid body, measured in the same process: ratio, state count, the
ratio the states alone predict (n_states / 7) and a check against it; disturbance terms per term.
Reference: scipy solve_ivp DOP853 at rtol 1e-13 (cross-checked with the compiled one at 3e-14).
Baseline: tests.reference.rigid_body.simulate_nonlinear_scipy (solve_ivp DOP853 on the compiled RHS), at the
tolerance whose error matches the compiled simulator's at its default. Timings are warm (best
of several runs); the start-up cost is measured in fresh processes with a cold and a warm
numba cache.
"""

import argparse
import math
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

from core.disturbances import models as dist  # noqa: E402
from core.gyrostat.model import rate_damper, spherical_damper  # noqa: E402
from core.orbit import circular_orbit, eccentric_orbit  # noqa: E402
from core.simulation import nonlinear  # noqa: E402
from core.simulation.batch import available_workers, simulate_batch  # noqa: E402
from core.simulation.inputs import DEFAULT_RTOL, initial_state, sample_times  # noqa: E402
from core.simulation.nonlinear import simulate_nonlinear  # noqa: E402
from tests.reference.rigid_body import rhs, simulate_nonlinear_scipy  # noqa: E402

MOMENTS = np.array([100.0, 200.0, 250.0])
ORBIT = circular_orbit(altitude_m=500e3)
ALPHA0 = np.radians([1.0, 1.0, 1.0])
ORBITS = 100
SAMPLES_PER_ORBIT = 200
REFERENCE_RTOL = 1e-13
STARTUP_SNIPPET = (
    "import time; t0 = time.perf_counter(); import core.simulation.nonlinear as nl; t1 = time.perf_counter(); "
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


DISTURBANCES = [dist.constant_torque([1e-6, 0.0, 2e-6]), dist.harmonic_torque(2, [1e-6, 0, 0], [0, 1e-6, 0]),
                dist.aerodynamic_torque(density_kg_m3=1e-12, projected_areas_m2=[1.0, 2.0, 1.0],
                                        cp_offset_m=[0.05, 0.0, 0.02]),
                dist.magnetic_dipole_torque([0.1, 0.0, 0.0], inclination_rad=1.0)]
DAMPED_CASES = {
    "plain rigid body (today's)": {},
    "pitch wheel 0.02 N m s": {"wheel_momentum_n_m_s": [0.0, 0.0, 0.02]},
    "rate damper 0.003 N m s": {"damper": rate_damper([0.003, 0.003, 0.003])},
    "wheel + rate damper 0.003 N m s": {"wheel_momentum_n_m_s": [0.0, 0.0, 0.02],
                                        "damper": rate_damper([0.003, 0.003, 0.003])},
    "wheel + spherical damper (+3 states)": {"wheel_momentum_n_m_s": [0.0, 0.0, 0.02],
                                             "damper": spherical_damper(20.0, 0.5)},
    "1 disturbance (constant torque)": {"disturbances": DISTURBANCES[:1]},
    "rate damper + 4 disturbances": {"damper": rate_damper([0.003, 0.003, 0.003]), "disturbances": DISTURBANCES},
}
"""The rate dampers are weak (0.003 N m s) so that their runs take thousands of steps, like the
others: a 0.3 N m s damper stills the librations within a few orbits and its 300-step run's
per-step figure is then mostly the call's fixed cost."""
PER_TERM = {"1 disturbance (constant torque)": ("plain rigid body (today's)", 1),
            "rate damper + 4 disturbances": ("1 disturbance (constant torque)", 3)}
"""Disturbance cases, the case their extra terms are counted against and how many they add: the
first term over the plain run (it also pays for the disturbed copy's generic right-hand side),
then three more over the one-term run (the generic right-hand side computes the rate damper's
terms whether or not they are zero, so only the table rows differ)."""
PLAIN_STATES = 7
STATE_SLACK = 1.15
"""A case passes when its per-step cost is at most STATE_SLACK times what its state count
alone predicts (n_states / 7 of the plain step: the stage combinations, error norm and
dense output all scale with the state count, the extension terms add ~15 flops per
evaluation). Disturbance terms are extra torque evaluations the states do not predict: their
cases are reported per term, not judged."""


def damped_cost(repeat):
    """Cost of each DAMPED_CASES run against the plain one, in one process: per orbit with the
    benchmark's 200 samples per orbit (simulate_nonlinear: a history, what a user pays), and per
    step attempt of the compiled integrator alone (nonlinear.run_kernel on prepared inputs, two
    samples, so neither the validation nor the samples count). The cases are timed in turn, round
    after round, and each keeps its best: a shared machine's load then falls on all of them alike."""
    t = sample_times(ORBITS * ORBIT.period_s, ORBITS * SAMPLES_PER_ORBIT + 1)
    ends = np.array([0.0, t[-1]])
    tau_ends = ends * ORBIT.mean_motion_rad_s
    nonlinear.warm_up()
    print(f"damped vs undamped: {ORBITS} orbits, default rtol, best of {repeat} interleaved rounds; per orbit "
          f"with {t.size} samples stored; per step attempt of the integrator alone (2 samples)")
    preps = {name: nonlinear.prepare_run(MOMENTS, ORBIT, ALPHA0, [0, 0, 0], ends, "gravity_gradient", DEFAULT_RTOL,
                                         nonlinear.MAX_STEPS, **kw) for name, kw in DAMPED_CASES.items()}
    best = {name: [math.inf, math.inf] for name in DAMPED_CASES}
    steps = {}
    for _ in range(repeat):
        for name, kw in DAMPED_CASES.items():
            prep = preps[name]
            start = time.perf_counter()
            simulate_nonlinear(MOMENTS, ORBIT, ALPHA0, [0, 0, 0], t, **kw)
            mid = time.perf_counter()
            run = nonlinear.run_kernel(prep.params, prep.y0, tau_ends, prep.rtol, prep.max_steps, False, prep.ext)
            end = time.perf_counter()
            best[name] = [min(best[name][0], mid - start), min(best[name][1], end - mid)]
            steps[name] = run.steps + run.rejected
    per_step = {name: bare / steps[name] * 1e6 for name, (_, bare) in best.items()}
    base_orbit, base_step = best["plain rigid body (today's)"][0] / ORBITS * 1e6, per_step["plain rigid body (today's)"]
    print(f"  {'case':38s} {'us/orbit':>8s} {'ratio':>6s} {'us/step':>8s} {'ratio':>6s} {'states':>6s} "
          f"{'expected from states':>20s}  {'check':7s} steps")
    for name in DAMPED_CASES:
        n_states = preps[name].y0.size
        expected = n_states / PLAIN_STATES
        ratio = per_step[name] / base_step
        check = ("per term" if name in PER_TERM else
                 "ok" if ratio <= STATE_SLACK * expected else f"OVER {STATE_SLACK:g}x")
        print(f"  {name:38s} {best[name][0] / ORBITS * 1e6:8.0f} {best[name][0] / ORBITS * 1e6 / base_orbit:6.2f} "
              f"{per_step[name]:8.3f} {ratio:6.2f} {n_states:6d} {expected:20.2f}  {check:7s} {steps[name]}")
    for name, (without, terms) in PER_TERM.items():
        extra = (per_step[name] - per_step[without]) / terms
        print(f"  disturbance terms: {name}: {extra:.3f} us per step per term over '{without}' "
              f"({extra / base_step:.2f} plain steps)")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=20, help="warm runs of the compiled simulator")
    parser.add_argument("--no-startup", action="store_true", help="skip the fresh-process start-up measurement")
    parser.add_argument("--damped", action="store_true", help="only the damped-vs-undamped cost section")
    args = parser.parse_args()
    if args.damped:
        damped_cost(args.repeat)
        return

    print(f"problem: inertia {MOMENTS.tolist()} kg m^2, 500 km circular, 1 deg initial angles, {ORBITS} orbits, "
          f"{ORBITS * SAMPLES_PER_ORBIT + 1} samples; default rtol {DEFAULT_RTOL:g}; "
          f"{available_workers()} CPUs available")
    if not args.no_startup:
        (imp_cold, warm_cold), (imp_warm, warm_warm) = startup_cost()
        print(f"first-call cost (fresh process): import core.simulation.nonlinear {imp_cold:.2f} s + warm_up() compile "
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
    f = rhs(MOMENTS, 1.0)  # the reference's plain-float right-hand side (gravity gradient on)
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
    damped_cost(args.repeat)


if __name__ == "__main__":
    main()
