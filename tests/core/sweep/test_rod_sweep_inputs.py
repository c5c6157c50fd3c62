"""Sweeps over the magnet and the rods' parameters (core.sweep.inputs, core.sweep.runs).

References: the draws of the same sweep without the magnetic columns (they come after, so the others stay
the same); runs given each row's Magnetics explicitly (one per row, built by hand).
"""

import math

import numpy as np
import pytest

from core.errors import InputError
from core.magnetics import hysteresis_rod, magnetic_field, magnetics
from core.orbit import circular_orbit
from core.sweep.inputs import (
    MAGNET_MOMENT,
    QUANTITIES,
    Distribution,
    draw_inputs,
    fixed,
    magnetics_with_values,
    rod_quantity,
)
from core.sweep.runs import run_chunk, summarise

ORBIT = circular_orbit(altitude_m=600e3)
CUBESAT = (0.025, 0.025, 0.005)
FIELD = magnetic_field("aligned_dipole", inclination_rad=math.radians(55.0))
ROD = hysteresis_rod([1, 0, 0], 7.5e-8, 12.0, 0.004, 0.027)
MAG = magnetics(FIELD, [0.0, 0.0, 0.3], [ROD, hysteresis_rod([0, 1, 0], 7.5e-8, 12.0, 0.004, 0.027)])
ROD_COLUMNS = (MAGNET_MOMENT, rod_quantity(1, "volume"), rod_quantity(2, "saturation"))


def _dists():
    d = {f"inertia_{a}": fixed(v) for a, v in zip("xyz", CUBESAT, strict=True)}
    d["alpha_dot_x"] = Distribution("normal", std=0.01)
    d[MAGNET_MOMENT] = Distribution("uniform", low=0.1, high=0.5)
    d[rod_quantity(1, "volume")] = Distribution("normal", mean=7.5e-8, std=1e-8)
    d[rod_quantity(2, "saturation")] = Distribution("grid", values=(0.027, 0.003))
    return d


def test_magnetic_columns_come_after_and_leave_the_other_draws_alone():
    plain = draw_inputs({k: v for k, v in _dists().items() if k in QUANTITIES}, 6, 3)
    # without the grid column, the plain columns of a 6-run sweep are drawn as they were
    no_grid = {k: v for k, v in _dists().items() if k != rod_quantity(2, "saturation")}
    x = draw_inputs(no_grid, 6, 3, QUANTITIES + ROD_COLUMNS[:2])
    np.testing.assert_array_equal(x[:, :9], plain)
    assert x.shape == (6, 11) and np.all((x[:, 9] >= 0.1) & (x[:, 9] <= 0.5))
    again = draw_inputs(_dists(), 3, 3, QUANTITIES + ROD_COLUMNS)
    np.testing.assert_array_equal(again, draw_inputs(_dists(), 3, 3, QUANTITIES + ROD_COLUMNS))
    np.testing.assert_array_equal(again[:, 11], [0.027] * 3 + [0.003] * 3)
    with pytest.raises(InputError, match="needs a value or a distribution"):
        draw_inputs({k: v for k, v in _dists().items() if k != MAGNET_MOMENT}, 3, 3, QUANTITIES + ROD_COLUMNS)
    with pytest.raises(InputError, match="distinct magnet and rod columns"):
        draw_inputs(_dists(), 3, 3, QUANTITIES + (MAGNET_MOMENT, MAGNET_MOMENT))


def test_a_row_sets_the_magnet_magnitude_and_the_rods_parameters():
    m = magnetics_with_values(MAG, ROD_COLUMNS, [0.6, 1e-7, 0.03])
    np.testing.assert_array_equal(m.magnet_a_m2, [0.0, 0.0, 0.6])
    assert (m.rods[0].volume_m3, m.rods[0].saturation_t) == (1e-7, 0.027)
    assert (m.rods[1].volume_m3, m.rods[1].saturation_t) == (7.5e-8, 0.03)
    np.testing.assert_array_equal(m.rods[1].axis, MAG.rods[1].axis)
    with pytest.raises(InputError, match="rod 2: remanence_t must be below saturation_t"):
        magnetics_with_values(MAG, ROD_COLUMNS, [0.6, 1e-7, 0.003])
    with pytest.raises(InputError, match="rod 1: volume_m3 must be >= 0, found -1e-08"):
        magnetics_with_values(MAG, ROD_COLUMNS, [0.6, -1e-8, 0.03])
    with pytest.raises(InputError, match="the magnetics has 2 rods, found rod 3"):
        magnetics_with_values(MAG, (rod_quantity(3, "volume"),), [1e-7])


def test_runs_use_their_drawn_rods_and_invalid_draws_are_run_errors():
    x = draw_inputs(_dists(), 2, 5, QUANTITIES + ROD_COLUMNS)
    duration = 0.5 * ORBIT.period_s
    whole = run_chunk(x, ORBIT, duration, 51, math.radians(60.0), magnetics=MAG, magnetic_quantities=ROD_COLUMNS)
    # the grid's second value (Bs = 0.003 T < Br = 0.004 T) makes runs 2 and 3 errors, named
    assert [i for i, _ in whole.errors] == [2, 3]
    assert all("rod 2: remanence_t must be below saturation_t" in m for _, m in whole.errors)
    by_hand = [magnetics_with_values(MAG, ROD_COLUMNS, row[9:]) for row in x[:2]]
    explicit = run_chunk(x[:2, :9], ORBIT, duration, 51, math.radians(60.0), magnetics=by_hand)
    np.testing.assert_array_equal(whole.values[:2], explicit.values)
    # one chunk or two: the same bytes
    halves = [run_chunk(x[s], ORBIT, duration, 51, math.radians(60.0), magnetics=MAG,
                        magnetic_quantities=ROD_COLUMNS).values for s in (slice(0, 1), slice(1, 4))]
    np.testing.assert_array_equal(np.concatenate(halves), whole.values)
    # the drawn rods change the motion: the check can fail
    nominal = run_chunk(x[:2, :9], ORBIT, duration, 51, math.radians(60.0), magnetics=MAG)
    assert not np.array_equal(nominal.values, explicit.values, equal_nan=True)
    s = summarise(x, whole.values, whole.errors, worst=1, magnetic_quantities=ROD_COLUMNS)
    assert set(s["worst_runs"][0]["inputs"]) >= set(ROD_COLUMNS)
    with pytest.raises(InputError, match="need magnetics to vary"):
        run_chunk(x, ORBIT, duration, 51, 0.1, magnetic_quantities=ROD_COLUMNS)
