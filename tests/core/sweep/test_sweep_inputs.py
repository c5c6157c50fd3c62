"""Sweep inputs and statistics (core.sweep.inputs, core.sweep.statistics)."""

import numpy as np
import pytest

from core.errors import InputError
from core.sweep.inputs import QUANTITIES, Distribution, draw_inputs, fixed, grid_size, physical_rows
from core.sweep.statistics import clopper_pearson, percentiles

NOMINAL = {"inertia_x": fixed(100.0), "inertia_y": fixed(200.0), "inertia_z": fixed(250.0)}


def test_same_seed_same_draws_and_another_seed_differs():
    d = dict(NOMINAL, inertia_x=Distribution("normal", mean=100.0, std=5.0),
             alpha_z=Distribution("uniform", low=-0.1, high=0.1))
    a, b, c = draw_inputs(d, 1000, 42), draw_inputs(d, 1000, 42), draw_inputs(d, 1000, 43)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    assert a.shape == (1000, len(QUANTITIES))
    assert abs(a[:, 0].mean() - 100.0) < 5 * 5.0 / np.sqrt(1000)
    assert np.all(np.abs(a[:, QUANTITIES.index("alpha_z")]) <= 0.1)
    np.testing.assert_array_equal(a[:, 1], 200.0)
    np.testing.assert_array_equal(a[:, QUANTITIES.index("alpha_dot_x")], 0.0)


def test_grid_is_a_cartesian_product_with_draws_per_point():
    d = dict(NOMINAL, alpha_x=Distribution("grid", values=(0.0, 0.1, 0.2)),
             alpha_y=Distribution("grid", values=(-0.1, 0.1)), alpha_z=Distribution("normal", std=0.01))
    assert grid_size(d) == 6
    x = draw_inputs(d, 4, 0)
    assert x.shape == (24, 9)
    pairs = {(r[3], r[4]) for r in x}
    assert pairs == {(a, b) for a in (0.0, 0.1, 0.2) for b in (-0.1, 0.1)}


@pytest.mark.parametrize(
    "dists, runs, message",
    [
        ({"inertia_x": fixed(1.0), "inertia_y": fixed(1.0)}, 10, "inertia_z needs a value"),
        (dict(NOMINAL, alpha_q=fixed(0.0)), 10, "unknown sweep quantities"),
        (dict(NOMINAL, alpha_x=Distribution("normal", std=-1.0)), 10, "std must be >= 0"),
        (dict(NOMINAL, alpha_x=Distribution("uniform", low=1.0, high=0.0)), 10, "low <= high"),
        (dict(NOMINAL, alpha_x=Distribution("poisson")), 10, "kind must be one of"),
        (NOMINAL, 0, "runs must be an integer >= 1"),
    ],
)
def test_bad_sweep_inputs(dists, runs, message):
    with pytest.raises(InputError, match=message):
        draw_inputs(dists, runs, 1)


def test_physical_rows_flags_triangle_violations():
    m = np.array([[100, 200, 250], [50, 100, 200], [100, -1, 100], [np.nan, 1, 1]], dtype=float)
    assert physical_rows(m).tolist() == [True, False, False, False]


def test_clopper_pearson_matches_published_values():
    # Textbook values: k = 5 of n = 10 at 95 % is [0.187, 0.813]; k = 0 gives 1 - 0.025^(1/n).
    p = clopper_pearson(5, 10)
    assert (round(p.lower, 3), round(p.upper, 3)) == (0.187, 0.813)
    z = clopper_pearson(0, 10)
    assert z.lower == 0.0 and z.upper == pytest.approx(1 - 0.025 ** (1 / 10), rel=1e-9)
    f = clopper_pearson(10, 10)
    assert f.upper == 1.0 and f.lower == pytest.approx(0.025 ** (1 / 10), rel=1e-9)


def test_percentiles_ignore_nan():
    p = percentiles([1.0, 2.0, 3.0, np.nan, 4.0, 5.0], qs=(50,))
    assert p == {"p50": 3.0}
    assert percentiles([np.nan])["p50"] is None
