"""Bounded motion (core.stability.bounded_motion): initial angles checked by direct simulation."""

import math

import numpy as np
import pytest

from core.orbit import circular_orbit
from core.simulation.nonlinear import simulate_nonlinear
from core.stability.bounded_motion import bounded_initial_angles

ORBIT = circular_orbit(altitude_m=500e3)


# --- bounded motion ------------------------------------------------------------------------------


def max_abs_alpha(moments, alpha0, orbits):
    t = np.linspace(0.0, orbits * ORBIT.period_s, int(orbits * 360) + 1)
    h = simulate_nonlinear(moments, ORBIT, alpha0, np.zeros(3), t, rtol=1e-9)
    assert h.success
    return float(np.max(np.abs(h.alpha_rad)))


def test_bounded_angles_hold_on_either_side_by_direct_simulation():
    m = [100.0, 200.0, 250.0]
    thr, orbits = math.radians(30.0), 2.0
    r = bounded_initial_angles(m, ORBIT, threshold_rad=thr, orbits=orbits, angle_tol_rad=1e-3)
    assert [a.axis for a in r.axes] == ["x", "y", "z", "combined"]
    limited = [a for a in r.axes if a.first_unbounded_rad is not None]
    assert limited  # this body's roll-yaw coupling lifts some excursions above the start angle
    for a in r.axes:
        e = np.ones(3) if a.axis == "combined" else np.eye(3)["xyz".index(a.axis)]
        assert max_abs_alpha(m, a.angle_rad * e, orbits) <= thr
        if a.first_unbounded_rad is not None:
            assert a.first_unbounded_rad - a.angle_rad <= 1e-3
            assert max_abs_alpha(m, a.first_unbounded_rad * e, orbits) > thr


def test_pure_pitch_stays_at_its_amplitude_so_it_is_bounded_up_to_the_threshold():
    r = bounded_initial_angles([100.0, 200.0, 250.0], ORBIT, orbits=1.0, axes=("z",))
    (z,) = r.axes
    assert r.threshold_rad - z.angle_rad <= r.angle_tol_rad
    assert z.max_excursion_rad == pytest.approx(z.angle_rad, rel=1e-6)
