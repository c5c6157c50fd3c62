"""Settling from the field line or LVLH (core.magnetics.settling) and its use in sweeps (core.sweep.runs).

References: hand-made angle series; the compiled metrics (core.simulation.nonlinear.simulate_metrics) for the
quantities a stored magnetic history recomputes; the exact binomial interval of core.sweep.statistics.
"""

import math

import numpy as np
import pytest

from core.errors import InputError
from core.magnetics import hysteresis_rod, magnetic_field, magnetics, metrics_from_history, pointing_angle, settling
from core.magnetics.settling import settling_probability, settling_time_s
from core.orbit import circular_orbit
from core.simulation.nonlinear import simulate_metrics, simulate_nonlinear
from core.sweep.runs import COL, run_chunk

ORBIT = circular_orbit(altitude_m=600e3)
CUBESAT = np.array([0.025, 0.025, 0.005])
FIELD = magnetic_field("aligned_dipole", inclination_rad=math.radians(55.0))
MAG = magnetics(FIELD, [0.0, 0.0, 0.3], [hysteresis_rod([1, 0, 0], 7.5e-8, 12.0, 0.004, 0.027)])
METRICS_RAD = 1e-12
"""The same samples through the compiled update_metrics and numpy: atan2 and acos of the same quaternions."""


def test_settling_time_is_the_first_sample_after_the_last_excursion():
    t = np.arange(8.0)
    assert settling_time_s(t, [0.5, 0.2, 0.05, 0.3, 0.05, 0.01, 0.02, 0.0], 0.1) == 4.0
    assert settling_time_s(t, np.full(8, 0.01), 0.1) == 0.0
    assert math.isnan(settling_time_s(t, [0.0] * 7 + [0.2], 0.1))
    assert math.isnan(settling_time_s(t, [0.0] * 6 + [np.nan, 0.0], 0.1)) is False  # NaN is outside, 7 is after it
    assert settling_time_s(t, [0.0] * 6 + [np.nan, 0.0], 0.1) == 7.0


def test_pointing_angle_from_the_field_and_from_lvlh():
    t = np.linspace(0.0, ORBIT.period_s, 101)
    h = simulate_nonlinear(CUBESAT, ORBIT, np.radians([10.0, 5.0, -5.0]), [0.001, 0.0, 0.0], t, magnetics=MAG)
    f = h.magnetics.field_body_t
    expected = np.arccos(f[:, 2] / np.linalg.norm(f, axis=1))  # the magnet is along z
    assert np.allclose(pointing_angle(h, "field"), expected, atol=1e-7)  # arccos loses ~sqrt(eps) near 0
    q = h.quaternion
    assert np.allclose(pointing_angle(h, "lvlh"), 2 * np.arccos(np.minimum(1, np.abs(q[:, 0]))), atol=1e-7)
    assert np.allclose(pointing_angle(h, "field", axis=[0, 0, -2]), np.pi - expected, atol=1e-7)
    s = settling(h, math.radians(179.0))
    assert s.settled and s.settling_time_s == 0.0 and s.target == "field"
    with pytest.raises(InputError, match="target must be one of field, lvlh; found 'sun'"):
        settling(h, 0.1, "sun")
    plain = simulate_nonlinear(CUBESAT, ORBIT, np.zeros(3), np.zeros(3), t)
    with pytest.raises(InputError, match="the field settling target needs a history simulated with magnetics"):
        settling(plain, 0.1)


def test_settling_probability_counts_runs_settled_in_time():
    p = settling_probability([10.0, 20.0, np.nan, 40.0], 25.0)
    assert (p.successes, p.trials) == (2, 4) and p.estimate == 0.5 and 0.0 < p.lower < 0.5 < p.upper < 1.0
    assert settling_probability([], 1.0).trials == 0
    with pytest.raises(InputError, match="within_s"):
        settling_probability([1.0], -1.0)


def test_metrics_from_a_stored_history_are_the_compiled_metrics():
    t = np.linspace(0.0, 2 * ORBIT.period_s, 401)
    args = (CUBESAT, ORBIT, np.radians([10.0, 5.0, -5.0]), [0.001, 0.0, 0.0], t)
    compiled = simulate_metrics(*args, magnetics=MAG, threshold_rad=0.3, bound_rad=2.0)
    stored = metrics_from_history(simulate_nonlinear(*args, magnetics=MAG), 0.3, ORBIT.period_s, 2.0, target="lvlh")
    assert np.allclose(stored.max_abs_alpha_rad, compiled.max_abs_alpha_rad, rtol=0, atol=METRICS_RAD)
    assert stored.max_rotation_rad == pytest.approx(compiled.max_rotation_rad, abs=METRICS_RAD)
    assert stored.max_rotation_last_rad == pytest.approx(compiled.max_rotation_last_rad, abs=METRICS_RAD)
    assert (stored.settled, stored.bounded) == (compiled.settled, compiled.bounded)
    assert stored.settling_time_s == compiled.settling_time_s


def test_a_sweep_settles_from_the_field_line():
    rows = np.array([[0.025, 0.025, 0.005, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0],
                     [0.025, 0.025, 0.005, 0.1, 0.0, 0.0, 0.02, 0.0, 0.0]])
    duration = 2 * ORBIT.period_s
    by_field = run_chunk(rows, ORBIT, duration, 201, math.radians(60.0), magnetics=MAG, settle_target="field")
    by_lvlh = run_chunk(rows, ORBIT, duration, 201, math.radians(60.0), magnetics=MAG)
    assert by_field.errors == () and by_lvlh.errors == ()
    for i, row in enumerate(rows):
        h = simulate_nonlinear(row[:3], ORBIT, row[3:6], row[6:9], np.linspace(0.0, duration, 201), magnetics=MAG)
        s = settling(h, math.radians(60.0))
        expected = np.nan if s.settling_time_s is None else s.settling_time_s
        np.testing.assert_equal(by_field.values[i, COL["settling_time_s"]], expected)
    # the two targets measure different things: the check can fail
    assert not np.array_equal(by_field.values[:, COL["settled"]:COL["settling_time_s"] + 1],
                              by_lvlh.values[:, COL["settled"]:COL["settling_time_s"] + 1], equal_nan=True)
    with pytest.raises(InputError, match="settle_target field needs magnetics"):
        run_chunk(rows, ORBIT, duration, 21, 0.1, settle_target="field")
