"""The integrator ends a step where a rod's dH/dt changes sign, so DOP853 does not reject steps over the kink.

The Flatley-Henretty slope switches branch with the sign of dH/dt: a kink of the right-hand side in time. With the
branch held over a step and the step ended at the reversal (core.integrators.loop), a tumbling CubeSat with a
magnet and four rods is integrated with few rejected steps, and the same motion at two tolerances agrees as an
integration of a smooth system does.
"""

import math

import numpy as np

from core.magnetics import hysteresis_rod, magnetic_field, magnetics
from core.orbit import circular_orbit
from core.simulation.nonlinear import simulate_nonlinear

ORBIT = circular_orbit(altitude_m=600e3)
INERTIA = np.array([0.025, 0.025, 0.005])
FIELD = magnetic_field("igrf", inclination_rad=math.radians(55.0), raan_rad=0.4, epoch="2012-09-13T00:00")
RODS = [hysteresis_rod(a, 7.5e-8, 12.0, 0.004, 0.027) for a in ([1, 0, 0], [1, 0, 0], [0, 1, 0], [0, 1, 0])]
ALPHA0 = np.radians([30.0, 20.0, 10.0])
RATES0 = np.radians([1.0, -1.0, 0.5])  # a 1 deg/s tumble: H along each rod reverses ~100 times an orbit
T = np.linspace(0.0, 3600.0, 61)  # one hour, a sample a minute

REJECTED_PER_STEP_MAX = 0.2
"""Rejected over accepted steps. Where each step over a reversal met the kink, about 0.6 (one day at rtol 3e-13:
20871 rejected, 35002 accepted, nine in ten of the rejected over a reversal); with the steps ended at the
reversals 0.1 (2122, 18450). The plain rigid body's ratio is 0.05."""
AGREEMENT = 1e-8
"""rtol 3e-13 against 1e-14 over an hour: the tumbling motion amplifies the integration error (the two differ by
~1e-10 in the states after an hour, ~1e-9 with the former treatment of the kink). A reversal switched a step late
(a rod's branch kept past its reversal for a step of ~1e-3 rad) makes them differ by ~3e-6."""


def _run(rtol):
    return simulate_nonlinear(INERTIA, ORBIT, ALPHA0, RATES0, T, rtol=rtol,
                              magnetics=magnetics(FIELD, [0.0, 0.0, 0.3], RODS))


def test_steps_over_rod_reversals_are_not_rejected():
    h = _run(3e-13)
    assert h.success
    d = h.diagnostics
    ratio = d["rejected_steps"] / d["steps"]
    assert ratio < REJECTED_PER_STEP_MAX, (f"expected fewer than {REJECTED_PER_STEP_MAX} rejected steps per accepted "
                                           f"one, found {ratio:.3f} ({d['rejected_steps']} of {d['steps']})")


def test_the_motion_through_rod_reversals_converges_with_the_tolerance():
    coarse, fine = _run(3e-13), _run(1e-14)
    b_coarse, b_fine = coarse.magnetics.rod_b_t, fine.magnetics.rod_b_t
    bs = RODS[0].saturation_t
    assert np.max(np.abs(b_coarse - b_fine)) / bs < AGREEMENT
    dq = np.minimum(np.abs(coarse.quaternion - fine.quaternion).max(axis=1),
                    np.abs(coarse.quaternion + fine.quaternion).max(axis=1))  # q up to sign
    assert np.max(dq) < AGREEMENT
