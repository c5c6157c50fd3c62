"""core.sweep.runs: run_chunk (per-run metrics, errors, chunk independence) and summarise (statistics)."""

import math

import numpy as np
import pytest

from core.body.inertia import principal_axes
from core.errors import InputError
from core.orbit import circular_orbit
from core.simulation.inputs import sample_times
from core.simulation.nonlinear import simulate_metrics
from core.stability.classification import VERDICTS
from core.sweep.inputs import TENSOR_QUANTITIES, Distribution, draw_inputs, fixed
from core.sweep.runs import COL, PLAIN_COLUMNS, VALUE_COLUMNS, run_chunk, summarise, tensor_from_terms

ORBIT = circular_orbit(altitude_m=500e3)
TEN_ORBITS = 10 * ORBIT.period_s
THRESHOLD = math.radians(10)
DEG = math.pi / 180


def lagrange_small_angles(runs, seed=1):
    """Iz > Iy > Ix with 5 % scatter, angles ~1 deg, small rates: deep in the Lagrange region."""
    d = {"inertia_x": Distribution("normal", mean=100, std=5), "inertia_y": Distribution("normal", mean=200, std=5),
         "inertia_z": Distribution("normal", mean=250, std=5),
         **{f"alpha_{a}": Distribution("normal", std=1 * DEG) for a in "xyz"},
         **{f"alpha_dot_{a}": Distribution("normal", std=1e-5) for a in "xyz"}}
    return draw_inputs(d, runs, seed)


def pitch_straddle(runs, seed=2):
    """Ix = 200, Iz = 300, Iy uniform in [150, 250]: Kz = (Iy - Ix)/Iz changes sign in the middle,
    while roll-yaw stays stable on both sides (regions 1 and 6 of the diagram)."""
    d = {"inertia_x": fixed(200.0), "inertia_y": Distribution("uniform", low=150, high=250), "inertia_z": fixed(300.0),
         **{f"alpha_{a}": Distribution("normal", std=1 * DEG) for a in "xyz"}}
    return draw_inputs(d, runs, seed)


def test_run_chunk_matches_simulate_metrics_row_by_row():
    x = lagrange_small_angles(5)
    r = run_chunk(x, ORBIT, TEN_ORBITS, 401, THRESHOLD)
    assert r.values.shape == (5, len(VALUE_COLUMNS)) and r.errors == ()
    t = sample_times(TEN_ORBITS, 401)
    for i, row in enumerate(x):
        m = simulate_metrics(row[:3], ORBIT, row[3:6], row[6:9], t, bound_rad=THRESHOLD)
        v = r.values[i]
        np.testing.assert_array_equal(v[0:3], row[:3])
        np.testing.assert_array_equal(v[COL["max_abs_alpha_x_rad"]:COL["max_abs_alpha_z_rad"] + 1], m.max_abs_alpha_rad)
        assert v[COL["max_rotation_rad"]] == m.max_rotation_rad
        assert v[COL["bounded"]] == 1.0 and m.bounded
        assert v[COL["jacobi_relative_drift"]] == m.jacobi_relative_drift
        assert VERDICTS[int(v[COL["linear_verdict"]])] == "stable" and v[COL["region_id"]] == 1


def test_chunking_cannot_change_a_number():
    x = pitch_straddle(60)
    whole = run_chunk(x, ORBIT, TEN_ORBITS, 201, THRESHOLD).values
    for size in (1, 7, 25):
        parts = np.concatenate([run_chunk(x[s:s + size], ORBIT, TEN_ORBITS, 201, THRESHOLD).values
                                for s in range(0, 60, size)])
        assert parts.tobytes() == whole.tobytes()


def test_rows_that_cannot_run_are_errors_without_metrics():
    x = np.array([
        [100, 200, 250, 0, 0, 0, 0, 0, 0],
        [50, 100, 200, 0, 0, 0, 0, 0, 0],  # Ix + Iy < Iz
        [100, 200, 250, 0, 0, 0, 0.5, 0, 0],  # rate above the limit
        [-1, 200, 250, 0, 0, 0, 0, 0, 0],
    ], dtype=float)
    r = run_chunk(x, ORBIT, ORBIT.period_s, 51, THRESHOLD, max_rate_rad_s=0.1)
    rows = dict(r.errors)
    assert sorted(rows) == [1, 2, 3]
    assert "triangle inequality" in rows[1]
    assert "exceeds the limit of 0.1 rad/s" in rows[2]
    assert "must be positive" in rows[3]
    assert np.all(np.isnan(r.values[[1, 2, 3]])) and not np.any(np.isnan(r.values[0, :len(PLAIN_COLUMNS) - 1]))


def test_tensor_layout_uses_the_principal_moments():
    # a diagonal tensor runs exactly as its moments; a rotated one gets its principal moments
    moments = np.array([[100, 200, 250, 0.01, 0.0, 0.02, 0, 0, 0]], dtype=float)
    tensor = np.array([[100, 200, 250, 0, 0, 0, 0.01, 0.0, 0.02, 0, 0, 0],
                       [110, 200, 250, 5, 3, -2, 0.01, 0.0, 0.02, 0, 0, 0]], dtype=float)
    a = run_chunk(moments, ORBIT, ORBIT.period_s, 101, THRESHOLD).values
    b = run_chunk(tensor, ORBIT, ORBIT.period_s, 101, THRESHOLD, layout="tensor").values
    assert a[0].tobytes() == b[0].tobytes()
    np.testing.assert_array_equal(b[1, 0:3], principal_axes(tensor_from_terms(tensor[1, :6])).moments_kg_m2)
    assert len(TENSOR_QUANTITIES) == 12
    with pytest.raises(InputError, match=r"shape \(M, 12\)"):
        run_chunk(moments, ORBIT, ORBIT.period_s, 101, THRESHOLD, layout="tensor")


def test_inside_the_lagrange_region_bounded_motion_has_probability_one():
    x = lagrange_small_angles(300)
    r = run_chunk(x, ORBIT, TEN_ORBITS, 201, THRESHOLD)
    s = summarise(x, r.values, r.errors)
    b = s["outcomes"]["bounded"]
    assert (b["successes"], b["trials"], b["estimate"], b["upper"]) == (300, 300, 1.0, 1.0)
    assert b["lower"] == pytest.approx(0.025 ** (1 / 300))  # Clopper-Pearson at k = n
    assert s["outcomes"]["linear_stable"]["estimate"] == 1.0
    assert s["runs_with_errors"] == 0 and s["integrator_failures"] == 0
    assert s["percentiles"]["max_rotation_rad"]["p99"] < THRESHOLD


def test_across_the_pitch_boundary_bounded_fraction_matches_kz_positive():
    x = pitch_straddle(400)
    r = run_chunk(x, ORBIT, TEN_ORBITS, 201, THRESHOLD)
    s = summarise(x, r.values, r.errors)
    kz_positive = x[:, 1] > x[:, 0]  # Kz = (Iy - Ix) / Iz
    fraction = kz_positive.mean()
    b = s["outcomes"]["bounded"]
    assert b["lower"] <= fraction <= b["upper"]
    assert b["lower"] <= 0.5 <= b["upper"]  # and the true probability, P(Iy > 200) = 1/2
    # the linear verdict is exact: stable iff Kz > 0 here
    assert s["outcomes"]["linear_stable"]["successes"] == kz_positive.sum()
    assert s["outcomes"]["linear_unstable"]["successes"] == (~kz_positive).sum()
    # run by run, bounded agrees with Kz > 0 except within a sliver of the boundary where 10
    # orbits are too short for the slow divergence to reach 10 deg
    bounded = r.values[:, COL["bounded"]] == 1.0
    disagree = bounded != kz_positive
    assert disagree.sum() <= 8
    assert np.all(np.abs(x[disagree, 1] - 200.0) < 2.0)


def test_errors_are_counted_but_left_out_of_the_denominators():
    d = {"inertia_x": Distribution("uniform", low=100, high=200), "inertia_y": fixed(100.0),
         "inertia_z": fixed(250.0)}  # Ix < 150 violates Ix + Iy >= Iz
    x = draw_inputs(d, 100, 3)
    r = run_chunk(x, ORBIT, ORBIT.period_s, 51, THRESHOLD)
    s = summarise(x, r.values, r.errors)
    bad = int((x[:, 0] < 150).sum())
    assert s["runs_with_errors"] == bad and s["runs_with_metrics"] == 100 - bad
    assert all(o["trials"] == 100 - bad for o in s["outcomes"].values())
    assert s["first_errors"][0]["message"].startswith("inertia_kg_m2 violates the triangle inequality")


def test_worst_runs_and_grid_points():
    d = {"inertia_x": fixed(100.0), "inertia_y": fixed(200.0), "inertia_z": fixed(250.0),
         "alpha_z": Distribution("grid", values=(0.0, 10 * DEG, 60 * DEG)),
         "alpha_x": Distribution("normal", std=0.5 * DEG)}
    x = draw_inputs(d, 20, 4)
    r = run_chunk(x, ORBIT, 2 * ORBIT.period_s, 201, math.radians(30))
    s = summarise(x, r.values, r.errors, runs_per_point=20, worst=3)
    rot = r.values[:, COL["max_rotation_rad"]]
    assert [w["run"] for w in s["worst_runs"]] == list(np.argsort(-rot, kind="stable")[:3])
    assert all(w["run"] >= 40 for w in s["worst_runs"])  # the 60 deg pitch point
    assert s["worst_runs"][0]["inputs"]["alpha_z"] == pytest.approx(60 * DEG)
    points = s["grid_points"]
    assert [p["first_run"] for p in points] == [0, 20, 40]
    assert [p["outcomes"]["bounded"]["estimate"] for p in points] == [1.0, 1.0, 0.0]


def test_bad_chunk_inputs():
    x = lagrange_small_angles(2)
    with pytest.raises(InputError, match="circular"):
        run_chunk(x, circular_orbit(altitude_m=500e3).__class__(7e6, eccentricity=0.1), 100.0, 11, THRESHOLD)
    with pytest.raises(InputError, match="threshold"):
        run_chunk(x, ORBIT, 100.0, 11, 0.0)
    with pytest.raises(InputError, match="layout"):
        run_chunk(x, ORBIT, 100.0, 11, THRESHOLD, layout="euler")
    with pytest.raises(InputError, match="confidence"):
        summarise(x, run_chunk(x, ORBIT, 100.0, 11, THRESHOLD).values, (), confidence=1.5)
