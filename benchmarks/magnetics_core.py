"""Benchmark of the magnetics in the compiled simulator, in core (no HTTP): a 3U CubeSat, ten days, IGRF.

Run from the repository root:  .venv/bin/python benchmarks/magnetics_core.py [--days 10] [--rtol 1e-10]

Case (after Gerhardt and Palo, "Passive magnetic attitude control for CubeSat spacecraft", SSC10-VIII-4, 2010,
the CSSWE design): inertia (0.025, 0.025, 0.005) kg m^2, a 0.3 A m^2 magnet along the long axis z, four
rods (two along x, two along y, 7.5e-8 m^3, Hc 12 A/m, Br 0.004 T, Bs 0.027 T), 600 km at 55 deg, IGRF from
2012-09-13, one sample a minute, from 30/20/10 deg and 1 deg/s tip-off rates.

Reports the end-to-end core time (the IGRF table included; warm: best of --repeats, the table cache
cleared each time) and the cost per step attempt and per right-hand-side evaluation of the plain rigid
body, the magnet in a dipole field, the magnet in the IGRF table, and magnet and rods, over one day.
"""

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from core.magnetics import field as field_module  # noqa: E402
from core.magnetics import hysteresis_rod, magnetic_field, magnetics  # noqa: E402
from core.orbit import circular_orbit  # noqa: E402
from core.simulation import nonlinear  # noqa: E402

ORBIT = circular_orbit(altitude_m=600e3)
INERTIA = np.array([0.025, 0.025, 0.005])
ALPHA0 = np.radians([30.0, 20.0, 10.0])
RATES0 = np.radians([1.0, -1.0, 0.5])
IGRF = magnetic_field("igrf", inclination_rad=np.radians(55.0), raan_rad=0.4, epoch="2012-09-13T00:00")
DIPOLE = magnetic_field("aligned_dipole", inclination_rad=np.radians(55.0), raan_rad=0.4)
RODS = [hysteresis_rod(a, 7.5e-8, 12.0, 0.004, 0.027) for a in ([1, 0, 0], [1, 0, 0], [0, 1, 0], [0, 1, 0])]


def _run(mag, days, rtol):
    """(total s, prepare s (IGRF table included), integrate s, history) of one run, the caches cleared."""
    t = np.linspace(0.0, days * 86400.0, int(days * 1440) + 1)
    field_module._cached_table.cache_clear()  # the table and the ppigrf samples count: end to end
    field_module._cached_coefficients.cache_clear()
    start = time.perf_counter()
    prep = nonlinear.prepare_run(INERTIA, ORBIT, ALPHA0, RATES0, t, "gravity_gradient", rtol, nonlinear.MAX_STEPS,
                                 magnetics=mag)
    prepared = time.perf_counter()
    run = nonlinear.run_kernel(prep.params, prep.y0, prep.t * ORBIT.mean_motion_rad_s, prep.rtol, prep.max_steps,
                               True, prep.ext)
    integrated = time.perf_counter()
    h = nonlinear.finish_history(prep, run)
    end = time.perf_counter()
    return end - start, prepared - start, integrated - prepared, h


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--days", type=float, default=10.0)
    parser.add_argument("--rtol", type=float, default=1e-10)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    _run(magnetics(IGRF, [0, 0, 0.3], RODS), 0.01, args.rtol)  # compile / load the cache, read the coefficients

    best, prep, integ, h = min((_run(magnetics(IGRF, [0, 0, 0.3], RODS), args.days, args.rtol)
                                for _ in range(args.repeats)), key=lambda r: r[0])
    d = h.diagnostics
    print(f"{args.days:g} days, magnet + 4 rods, IGRF, rtol {args.rtol:g}: {best:.2f} s in core (inputs and IGRF "
          f"table {prep:.2f} s, integration {integ:.2f} s; {d['steps']} steps, {d['rejected_steps']} rejected, "
          f"{d['nfev']} evaluations, success {h.success})")

    print("\nintegration alone, one day, same rtol (best of the repeats):")
    cases = {"plain rigid body": None, "magnet, aligned dipole": magnetics(DIPOLE, [0, 0, 0.3]),
             "magnet, IGRF table": magnetics(IGRF, [0, 0, 0.3]),
             "magnet + 4 rods, IGRF": magnetics(IGRF, [0, 0, 0.3], RODS)}
    for name, mag in cases.items():
        _, _, best, h = min((_run(mag, 1.0, args.rtol) for _ in range(args.repeats)), key=lambda r: r[2])
        d = h.diagnostics
        attempts = d["steps"] + d["rejected_steps"]
        print(f"  {name:24s} {best * 1e3:8.1f} ms  {d['steps']:7d} steps {d['rejected_steps']:7d} rejected  "
              f"{best / attempts * 1e6:6.2f} us/attempt  {best / d['nfev'] * 1e9:6.0f} ns/evaluation")


if __name__ == "__main__":
    main()
