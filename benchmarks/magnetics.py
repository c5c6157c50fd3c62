"""End to end over HTTP: ten days of a 3U CubeSat with a permanent magnet and four hysteresis rods under the
IGRF (POST /v1/simulate, JSON received and parsed), against the same request without magnetics (the
rigid body under gravity-gradient torque alone) as the baseline in the same run.

Printed: the median of --repeat for each, and the ratio magnetics / baseline (target: the magnetics run under
2 s). The design is CSSWE's (Gerhardt and Palo, SSC10-VIII-4, 2010), as benchmarks/magnetics_core.py takes it: a
0.3 A m^2 magnet along the long axis, two HyMu-80 rods (95 mm x 1 mm) along each transverse axis; a circular orbit
at 600 km and 55 deg, the IGRF from CSSWE's launch date.

Run from the repository root:  .venv/bin/python benchmarks/magnetics.py [--repeat 5]
"""

import argparse
import statistics
import sys
import time
from pathlib import Path

import httpx

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.server import running_server  # noqa: E402

ROD = {"volume_m3": 7.5e-8, "coercivity_a_m": 12.0, "remanence_t": 0.004, "saturation_t": 0.027}
"""Apparent values of a 95 mm x 1 mm HyMu-80 rod."""
BASELINE = {
    "inertia_kg_m2": [0.025, 0.025, 0.005],
    "orbit": {"altitude_km": 600.0},
    "initial": {"alpha_deg": [30.0, 20.0, 10.0], "alpha_dot_rad_s": [0.017453292519943295, -0.017453292519943295,
                                                                     0.008726646259971648]},
    "duration": {"seconds": 10 * 86400.0},
    "samples": 14401,
}
"""A 3U CubeSat (3 kg, 10 x 10 x 30 cm, the long axis z) from 30/20/10 deg with 1 deg/s tip-off rates, ten days
sampled once a minute: benchmarks/magnetics_core.py's case."""
MAGNETICS = {
    **BASELINE,
    "magnetics": {
        "field": "igrf", "inclination_deg": 55.0, "raan_deg": 22.918311805232928, "epoch": "2012-09-13T00:00",
        "magnet_a_m2": [0.0, 0.0, 0.3],
        "rods": [{"axis": [1.0, 0.0, 0.0], **ROD}, {"axis": [1.0, 0.0, 0.0], **ROD},
                 {"axis": [0.0, 1.0, 0.0], **ROD}, {"axis": [0.0, 1.0, 0.0], **ROD}],
    },
    "settling": {"reference": "field", "angle_deg": 10.0},
}
TARGET_S = 2.0


def timed(url, body, repeat):
    """Median wall time of repeat requests, all bytes received and parsed (s), and the last answer. Each request
    on a connection of its own (connecting to the loopback costs ~1 ms): a kept-alive connection the server
    closes after a long answer would fail the next request."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        r = httpx.post(url + "/v1/simulate", json=body, timeout=120.0)
        out = r.json()
        times.append(time.perf_counter() - t0)
        assert r.status_code == 200, r.text
    return statistics.median(times), out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--rtol", type=float, nargs="*", default=[None, 1e-9],
                        help="integrator tolerances to measure at (the service's default first)")
    args = parser.parse_args()
    rows = []
    with running_server() as (url, _, _):
        timed(url, MAGNETICS, 1)  # the first IGRF request loads ppigrf's coefficients
        for rtol in args.rtol:
            tol = {} if rtol is None else {"rtol": rtol}
            base_s, base = timed(url, {**BASELINE, **tol}, args.repeat)
            mag_s, mag = timed(url, {**MAGNETICS, **tol}, args.repeat)
            rows.append((rtol, base_s, base, mag_s, mag))
    for rtol, base_s, base, mag_s, mag in rows:
        name = "default" if rtol is None else f"{rtol:g}"
        d, b = mag["diagnostics"], base["diagnostics"]
        settle = mag["settling"]
        print(f"rtol {name} ({d['rtol']:g}), ten days, {BASELINE['samples']} samples, median of {args.repeat}:")
        print(f"  baseline (gravity gradient only):   {base_s * 1e3:8.1f} ms, {b['steps']} steps, "
              f"{b['rejected_steps']} rejected")
        print(f"  magnet + 4 rods under IGRF:         {mag_s * 1e3:8.1f} ms, {d['steps']} steps, "
              f"{d['rejected_steps']} rejected (target < {TARGET_S:g} s)")
        days = settle["settling_time_days"]
        print(f"  settled within {settle['angle_deg']:g} deg of the field: {settle['settled']}"
              + (f", after {days:.3g} days" if days is not None else "")
              + f"; final angle {settle['final_angle_deg']:.3g} deg")
        print(f"  ratio magnetics / baseline: {mag_s / base_s:6.2f}x; success {mag['success']}")


if __name__ == "__main__":
    main()
