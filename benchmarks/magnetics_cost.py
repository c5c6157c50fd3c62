"""What magnetics cost the integrator: step attempts per orbit and time per attempt of a magnet and rods against
the plain body (the figures behind app.cost's FIELD_COST, ROD_COST and ROD_ATTEMPTS and the magnet's speed).

    PYTHONPATH=$PWD python benchmarks/magnetics_cost.py [rtol]

The slope between a run of 10 orbits and one of 50 (best of 3 each), so fixed costs cancel; 3U CubeSat
(0.0419, 0.0419, 0.0067) kg m^2, 600 km, aligned dipole at 60 deg, rods of 7.5e-8 m^3, 0.3 A m^2 magnet on z.
"""

import math
import sys
import time

import numpy as np

from core.magnetics import hysteresis_rod, magnetic_field, magnetics
from core.orbit import circular_orbit
from core.simulation.nonlinear import simulate_metrics

ORBIT = circular_orbit(altitude_m=600e3)
MOMENTS = np.array([0.0419, 0.0419, 0.0067])
RODS = [hysteresis_rod(a, 7.5e-8, 12.0, 0.004, 0.027) for a in ([1, 0, 0], [1, 0, 0], [0, 1, 0], [0, 1, 0])]
FIELD = magnetic_field("aligned_dipole", inclination_rad=math.radians(60.0))


def run(mag, orbits: float, rtol: float) -> tuple[int, float]:
    t = np.linspace(0.0, orbits * ORBIT.period_s, 1001)
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        m = simulate_metrics(MOMENTS, ORBIT, [0.3, 0.5, 0.2], [0.0, 0.0, 0.0], t, rtol=rtol, max_steps=10**8,
                             magnetics=mag)
        best = min(best, time.perf_counter() - t0)
    return m.diagnostics["steps"], best


def main(rtol: float = 3e-13) -> None:
    cases = (("plain", None), ("magnet 0.3 only", magnetics(FIELD, [0, 0, 0.3], [])),
             ("magnet 0.3 + 1 rod", magnetics(FIELD, [0, 0, 0.3], RODS[:1])),
             ("magnet 0.3 + 4 rods", magnetics(FIELD, [0, 0, 0.3], RODS)),
             ("1 rod only", magnetics(FIELD, [0, 0, 0], RODS[:1])),
             ("4 rods only", magnetics(FIELD, [0, 0, 0], RODS)),
             ("magnet 3 + 4 rods", magnetics(FIELD, [0, 0, 3.0], RODS)))
    for name, mag in cases:
        run(mag, 1, rtol)  # compile and warm
        (s1, w1), (s2, w2) = run(mag, 10, rtol), run(mag, 50, rtol)
        print(f"{name:22s} attempts/orbit {(s2 - s1) / 40:8.1f}  us/attempt {(w2 - w1) / (s2 - s1) * 1e6:6.2f}  "
              f"ms/orbit {(w2 - w1) / 40 * 1e3:7.3f}")


if __name__ == "__main__":
    main(*(float(a) for a in sys.argv[1:2]))
