"""Sweeps over wheels and dampers (issue 15): the extra input columns, the damped metrics, the summary."""

import math

import numpy as np
import pytest

from core.gyrostat.model import rate_damper, spherical_damper
from core.orbit import circular_orbit
from core.simulation.inputs import sample_times
from core.simulation.nonlinear import simulate_metrics
from core.sweep.inputs import (
    GYROSTAT_QUANTITIES,
    QUANTITIES,
    Distribution,
    damper_with_coefficient,
    draw_inputs,
    fixed,
    nominal_coefficient,
)
from core.sweep.runs import (
    COL,
    DAMPED_PERCENTILE_COLUMNS,
    PLAIN_COLUMNS,
    quantities_of,
    run_chunk,
    summarise,
)

ORBIT = circular_orbit(altitude_m=500e3)
MOMENTS = (100.0, 200.0, 250.0)
THRESHOLD = math.radians(1.0)
ORBITS = 12
SAMPLES = 241
SPHERE = spherical_damper(5.0, 1.0)
RATE = rate_damper([1.0, 1.0, 1.0])


def _inputs(runs, coefficient, wheel=(0.0, 0.0, 0.0), seed=3):
    dists = {f"inertia_{a}": fixed(m) for a, m in zip("xyz", MOMENTS, strict=True)}
    dists.update({"alpha_x": Distribution("normal", mean=0.1, std=0.02),
                  "alpha_z": Distribution("normal", mean=0.0, std=0.05)})
    dists.update({f"wheel_{a}": fixed(h) for a, h in zip("xyz", wheel, strict=True)})
    dists["damper_coefficient"] = coefficient
    return draw_inputs(dists, runs, seed, QUANTITIES + GYROSTAT_QUANTITIES)


def test_damper_coefficient_distribution_rows_match_simulate_metrics():
    x = _inputs(6, Distribution("uniform", low=0.0, high=3.0), wheel=(0.0, 0.0, 0.02))
    duration = ORBITS * ORBIT.period_s
    r = run_chunk(x, ORBIT, duration, SAMPLES, THRESHOLD, gyrostat=True, damper=SPHERE)
    assert not r.errors
    t = sample_times(duration, SAMPLES)
    for row, v in zip(x, r.values, strict=True):
        damper = spherical_damper(5.0, row[-1])
        m = simulate_metrics(row[:3], ORBIT, row[3:6], row[6:9], t, wheel_momentum_n_m_s=row[9:12], damper=damper,
                             threshold_rad=THRESHOLD)
        assert v[COL["max_rotation_rad"]] == m.max_rotation_rad
        assert v[COL["max_rotation_last_orbit_rad"]] == m.max_rotation_last_rad
        assert v[COL["settled"]] == float(m.settled)
        assert (np.isnan(v[COL["settling_time_s"]]) if m.settling_time_s is None
                else v[COL["settling_time_s"]] == m.settling_time_s)
        assert v[COL["jacobi_relative_decrease"]] == m.jacobi_relative_decrease
        assert v[COL["jacobi_monotone"]] == 1.0
        assert np.isnan(v[COL["region_id"]]) and v[COL["linear_verdict"]] == 0.0  # stable: damped, pitch wheel


def test_more_damping_settles_and_the_summary_reports_it():
    """Rate-damper coefficients on a grid: 0 never settles below 1 deg (the librations stay); 0.3
    and 0.5 N m s do within 12 orbits (the linear model's settling time to 1 % is 3.7 orbits at
    0.3), and the summary's settled outcome and damped percentiles say so."""
    x = _inputs(4, Distribution("grid", values=(0.0, 0.3, 0.5)))
    r = run_chunk(x, ORBIT, ORBITS * ORBIT.period_s, SAMPLES, THRESHOLD, gyrostat=True, damper=RATE)
    settled = r.values[:, COL["settled"]].reshape(3, 4)
    assert np.all(settled[0] == 0.0) and np.all(settled[1:] == 1.0)
    last = r.values[:, COL["max_rotation_last_orbit_rad"]].reshape(3, 4)
    assert np.all(last[1:] < THRESHOLD) and np.all(last[0] > THRESHOLD)
    s = summarise(x, r.values, r.errors, runs_per_point=4, gyrostat=True)
    assert s["outcomes"]["settled"]["successes"] == 8 and s["outcomes"]["settled"]["trials"] == 12
    assert set(DAMPED_PERCENTILE_COLUMNS) <= set(s["percentiles"])
    assert [p["outcomes"]["settled"]["estimate"] for p in s["grid_points"]] == [0.0, 1.0, 1.0]
    assert "settling_time_s" in s["worst_runs"][0]["metrics"]
    assert list(s["worst_runs"][0]["inputs"])[-4:] == list(GYROSTAT_QUANTITIES)


def test_a_sweep_without_wheel_or_damper_reports_only_the_plain_columns():
    x = _inputs(3, fixed(0.0))[:, :len(QUANTITIES)]
    r = run_chunk(x, ORBIT, ORBIT.period_s, 21, THRESHOLD)
    s = summarise(x, r.values, r.errors)
    assert "settled" not in s["outcomes"]
    assert not set(DAMPED_PERCENTILE_COLUMNS) & set(s["percentiles"]) - {"max_rotation_rad"}
    assert list(s["worst_runs"][0]["metrics"]) == list(PLAIN_COLUMNS)


def test_gyrostat_columns_with_nothing_in_them_run_the_plain_body_bit_for_bit():
    x = _inputs(3, fixed(0.0))
    plain = run_chunk(x[:, :len(QUANTITIES)], ORBIT, ORBIT.period_s, 21, THRESHOLD)
    gyro = run_chunk(x, ORBIT, ORBIT.period_s, 21, THRESHOLD, gyrostat=True)
    same = [COL[c] for c in PLAIN_COLUMNS if c != "region_id"]
    assert plain.values[:, same].tobytes() == gyro.values[:, same].tobytes()


def test_rate_damper_coefficient_scales_all_axes_alike():
    d = rate_damper([0.5, 2.0, 1.0])
    assert nominal_coefficient(d) == 2.0 and nominal_coefficient(None) == 0.0
    assert damper_with_coefficient(d, 4.0).coefficients_n_m_s == (1.0, 4.0, 2.0)
    assert damper_with_coefficient(SPHERE, 0.3) == spherical_damper(5.0, 0.3)
    assert quantities_of("moments", True)[-4:] == GYROSTAT_QUANTITIES


def test_a_transverse_wheel_has_no_linear_verdict_and_a_negative_coefficient_is_an_error():
    x = _inputs(2, fixed(-1.0), wheel=(0.01, 0.0, 0.0))
    r = run_chunk(x, ORBIT, ORBIT.period_s, 21, THRESHOLD, gyrostat=True, damper=SPHERE)
    assert [i for i, _ in r.errors] == [0, 1]
    assert "damper coefficient_n_m_s must be >= 0 (N m s), found -1" in r.errors[0][1]
    x = _inputs(2, fixed(1.0), wheel=(0.01, 0.0, 0.0))
    r = run_chunk(x, ORBIT, ORBIT.period_s, 21, THRESHOLD, gyrostat=True, damper=SPHERE)
    assert not r.errors and np.all(np.isnan(r.values[:, COL["linear_verdict"]]))


def test_draw_inputs_refuses_gyrostat_columns_in_the_wrong_place():
    with pytest.raises(Exception, match="optionally followed by GYROSTAT_QUANTITIES"):
        draw_inputs({}, 1, 0, GYROSTAT_QUANTITIES + QUANTITIES)


def test_settling_time_percentiles_leave_out_the_runs_that_never_left_the_threshold():
    """Runs that start inside the threshold and stay there settle 'at t = 0': that is no settling
    time, and the percentiles must not read 0 for them. Half the runs start at 0.2 deg (inside a
    1 deg threshold, never leaving it), half at 5 deg (leaving and damped back in)."""
    inside = _inputs(4, fixed(0.5))
    inside[:, 3:6] = [math.radians(0.2), 0.0, 0.0]
    outside = inside.copy()
    outside[:, 3:6] = [math.radians(5.0), 0.0, 0.0]
    x = np.vstack([inside, outside])
    r = run_chunk(x, ORBIT, ORBITS * ORBIT.period_s, SAMPLES, THRESHOLD, gyrostat=True, damper=RATE)
    t = r.values[:, COL["settling_time_s"]]
    assert np.all(t[:4] == 0.0) and np.all(t[4:] > 0.0)
    s = summarise(x, r.values, r.errors, gyrostat=True)
    assert s["outcomes"]["bounded"]["successes"] == 4  # the four that never left
    assert s["percentiles"]["settling_time_s"]["p1"] == pytest.approx(float(np.min(t[4:])), rel=0.05)
    only_inside = summarise(inside, r.values[:4], [], gyrostat=True)
    assert set(only_inside["percentiles"]["settling_time_s"].values()) == {None}
