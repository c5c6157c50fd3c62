"""A 3U CubeSat with a magnet and hysteresis rods settling on the field line in days (the CSSWE design).

Reference: Gerhardt and Palo, "Passive magnetic attitude control for CubeSat spacecraft", 24th AIAA/USU
Conference on Small Satellites, SSC10-VIII-4 (2010): the Colorado Student Space Weather Experiment (CSSWE), a 3U
CubeSat with a 0.3 A m^2 bar magnet along its long axis and HyMu-80 rods 1 mm x 95 mm across it, simulated to
settle within 10 deg of the field lines after 6.5 days.

What differs here: a circular 600 km orbit at 55 deg (CSSWE flew 480 x 790 km at 65 deg); the inertia of a
uniform 3 kg 10 x 10 x 30 cm box; four rods (two per transverse axis) with apparent values from HyMu-80's
material values by the prolate-spheroid demagnetising factor (Hc 1.59 A/m, Br 4.2 mT, Bs 0.73 T; the paper
derives its own); a small tip-off (0.3 deg/s per axis). The motion settles within 10 deg in under a day; with
the magnet alone (no damping) it never does, so the check can fail.
"""

import math

import numpy as np
import pytest

from core.magnetics import HYMU80, magnetic_field, magnetics, rod_from_material, settling
from core.orbit import circular_orbit
from core.simulation.nonlinear import simulate_nonlinear

ORBIT = circular_orbit(altitude_m=600e3)
INERTIA = np.array([0.025, 0.025, 0.005])  # kg m^2: 3 kg, 10 x 10 x 30 cm, z the long axis
FIELD = magnetic_field("igrf", inclination_rad=math.radians(55.0), raan_rad=0.4, epoch="2012-09-13T00:00")
RODS = [rod_from_material(axis, HYMU80, 0.095, 0.001) for axis in ([1, 0, 0], [1, 0, 0], [0, 1, 0], [0, 1, 0])]
MAGNET = [0.0, 0.0, 0.3]
THRESHOLD = math.radians(10.0)
RTOL = 1e-9
"""Settling is a matter of hours; the attitude at 1e-9 is far better than the 10 deg it is measured against."""


@pytest.mark.slow
def test_csswe_like_cubesat_settles_on_the_field_line_in_days():
    t = np.linspace(0.0, 3 * 86400.0, 3 * 1440 + 1)  # three days, a sample a minute
    alpha0 = np.radians([30.0, 20.0, 10.0])
    rates0 = np.radians([0.3, -0.3, 0.15])
    damped = simulate_nonlinear(INERTIA, ORBIT, alpha0, rates0, t, rtol=RTOL, magnetics=magnetics(FIELD, MAGNET, RODS))
    assert damped.success
    s = settling(damped, THRESHOLD)
    assert s.settled and 0.25 * 86400 < s.settling_time_s < 2 * 86400
    assert s.final_angle_rad <= THRESHOLD and np.max(s.angle_rad[t > 2 * 86400.0]) < math.radians(5.0)  # last day
    undamped = simulate_nonlinear(INERTIA, ORBIT, alpha0, rates0, t, rtol=RTOL, magnetics=magnetics(FIELD, MAGNET))
    assert not settling(undamped, THRESHOLD).settled
