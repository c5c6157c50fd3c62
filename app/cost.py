"""What a request will cost, estimated before any work starts (checked against the GG_ limits).

The nonlinear integrator (core.nonlinear, compiled DOP853) takes a number of step attempts that
grows with the duration, the tolerance and the fastest motion in the problem. Measured on the
Lagrange design (100, 200, 250) kg m^2 (tests/app/test_hardening_limits.py checks the formula
against the integrator's own counters):

* about 47 attempts per orbit at rtol = 3e-13 for a body near LVLH, scaling as rtol^(-1/8)
  (71 at 1e-14, 23 at 1e-10, 10 at 1e-6), and never fewer than about 4;
* times the fastest motion in units of the mean motion n: max(1 + |alpha_dot|max / n, F(e)), the
  body's own rate or F(e) = (1 + e)^2 / (1 - e^2)^(3/2), the peak rate of LVLH at perigee (1 on a
  circular orbit, 44 at e = 0.9, 1400 at e = 0.99), whichever is larger.

Step attempts cost about 1 us each, so GG_MAX_INTEGRATOR_STEPS = 1,000,000 is about a second.
"""

import math

STEPS_PER_ORBIT = 47.0
"""Step attempts per orbit at REFERENCE_RTOL for a body near LVLH on a circular orbit (count)."""
REFERENCE_RTOL = 3e-13
MIN_STEPS_PER_ORBIT = 4.0
"""Floor on attempts per orbit at loose tolerances (count)."""


def perigee_rate_factor(eccentricity: float) -> float:
    """Peak rate of LVLH (at perigee) over the mean motion: (1 + e)^2 / (1 - e^2)^(3/2)."""
    e = float(eccentricity)
    if e >= 1.0:
        return math.inf
    return (1.0 + e) ** 2 / (1.0 - e * e) ** 1.5


def integrator_steps(orbits: float, mean_motion_rad_s: float, rtol: float, max_rate_rad_s: float,
                     eccentricity: float = 0.0) -> float:
    """Estimated step attempts of a nonlinear simulation (count; may be inf)."""
    per_orbit = max(MIN_STEPS_PER_ORBIT, STEPS_PER_ORBIT * (REFERENCE_RTOL / rtol) ** 0.125)
    speed = max(1.0 + abs(max_rate_rad_s) / mean_motion_rad_s, perigee_rate_factor(eccentricity))
    return orbits * per_orbit * speed
