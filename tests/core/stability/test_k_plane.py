"""K-plane geometry (core.stability.k_plane): distances to each boundary, margins, the signed margin."""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

from core.body.inertia import k_parameters
from core.errors import InputError
from core.stability.batch import INVALID
from core.stability.classification import VERDICTS, condition_values, kz_from_kx_ky
from core.stability.k_plane import (
    CURVE_BOUND_CELLS,
    CURVE_BOUND_KX,
    CURVE_BOUND_KY,
    CURVE_BOUND_REACH,
    CURVE_KY_MAX,
    CURVE_KY_MIN,
    CURVE_TOUCH_POINT,
    _curve_bound_grid,
    boundary_distances,
    curve_distance,
    k_plane_margins,
    nearest_boundary_distance,
    signed_margin,
    stability_curve_kx,
)
from tests.strategies import k_points

# --- distances in the K plane -----------------------------------------------------------------

DENSE = 200_001
_T = np.linspace(CURVE_KY_MIN, CURVE_KY_MAX, DENSE)
_CURVE = np.column_stack([stability_curve_kx(_T), _T])
REFINED_SLACK = 1e-9
"""A dense search refined by bounded scalar minimisation is an upper bound on the true
distance, within ~1e-9 of it (the minimiser's own precision on a flat minimum)."""


def curve_reference(kx, ky):
    """Dense search over the arc, refined around the best sample; and the touching point."""
    d = np.hypot(_CURVE[:, 0] - kx, _CURVE[:, 1] - ky)
    j = int(np.argmin(d))
    r = minimize_scalar(lambda t: math.hypot(stability_curve_kx(t) - kx, t - ky),
                        bounds=(_T[max(j - 1, 0)], _T[min(j + 1, DENSE - 1)]), method="bounded",
                        options={"xatol": 1e-14})
    return min(float(d[j]), float(r.fun), math.hypot(kx - 1.0, ky - 0.25))


@settings(max_examples=150)
@given(k_points())
@example((-0.6412589591203817, -0.9859008411253098))  # far point, nearest basin between samples
@example((-0.3, -0.05))
@example((0.99, 0.26))  # near the curve's touching point (1, 1/4)
@example((0.0, 0.703125))  # on a boundary
def test_each_distance_is_attained_on_the_boundary_and_minimal(point):
    kx, ky = point
    d, foot = boundary_distances(kx, ky)
    # attained: the foot lies on its boundary and is at distance d, so d >= the true minimum
    for i in range(4):
        assert math.hypot(foot[i, 0] - kx, foot[i, 1] - ky) == pytest.approx(d[i], rel=1e-12, abs=1e-15)
    assert foot[0, 0] == 0.0 and foot[1, 1] == 0.0 and foot[2, 0] == foot[2, 1]
    fx, fy = foot[3]
    if (fx, fy) != (1.0, 0.25):
        b = 1 + 3 * fy + fx * fy
        assert b >= 0 and abs(b * b - 16 * fx * fy) < 1e-12 and CURVE_KY_MIN <= fy <= CURVE_KY_MAX
    # minimal: lines by the projection property (the offset is normal to the line)...
    assert foot[0, 1] == ky and foot[1, 0] == kx
    assert (kx - foot[2, 0]) + (ky - foot[2, 1]) == pytest.approx(0.0, abs=1e-15)
    # ... the curve against an independent search
    assert d[3] <= curve_reference(kx, ky) + REFINED_SLACK


@settings(max_examples=100)
@given(st.lists(k_points(), min_size=1, max_size=30))
def test_nearest_distance_with_pruning_equals_the_full_minimum(points):
    kx, ky = np.array(points).T
    d, _ = boundary_distances(kx, ky)
    best, idx = nearest_boundary_distance(kx, ky)
    np.testing.assert_array_equal(best, d.min(axis=1))
    np.testing.assert_array_equal(d[np.arange(kx.size), idx], best)


def test_every_point_of_the_arc_is_within_the_reach_of_a_bound_point():
    """The pruning bound of nearest_boundary_distance: distance to the curve >= distance to the nearest
    bound point - CURVE_BOUND_REACH holds if every arc point is that close to one (the 200,001-point arc)."""
    gap = np.full(DENSE, np.inf)
    for bx, by in zip(CURVE_BOUND_KX, CURVE_BOUND_KY, strict=True):
        gap = np.minimum(gap, np.hypot(_CURVE[:, 0] - bx, _CURVE[:, 1] - by))
    assert gap.max() <= CURVE_BOUND_REACH
    assert CURVE_BOUND_REACH < 0.02  # tight enough to prune: about half the arc length between bound points


def test_the_cell_bound_never_exceeds_the_bound_of_any_point_of_its_cell():
    """The grid of nearest_boundary_distance: each cell's bound is at most, at every point of the cell, the
    larger of the distance to the arc's box and the distance to the nearest bound point less the reach (both
    proved lower bounds: the test above), or the distance to the touching point. Random points, and the cell
    edges, where rounding picks a point's cell."""
    rng = np.random.default_rng(7)
    edges = np.linspace(-1.0, 1.0, CURVE_BOUND_CELLS + 1)
    on_edges = np.concatenate([edges, np.nextafter(edges, 2.0), np.nextafter(edges, -2.0)])
    on_edges = on_edges[np.abs(on_edges) <= 1.0]
    ex, ey = np.meshgrid(on_edges, rng.uniform(-1.0, 1.0, 40))
    x = np.concatenate([rng.uniform(-1.0, 1.0, 100_000), ex.ravel(), ey.ravel()])
    y = np.concatenate([rng.uniform(-1.0, 1.0, 100_000), ey.ravel(), ex.ravel()])
    box = np.hypot(np.maximum(np.maximum(-1.0 - x, x), 0.0),
                   np.maximum(np.maximum(CURVE_KY_MIN - y, y - CURVE_KY_MAX), 0.0))
    points = np.min(np.hypot(CURVE_BOUND_KX[None, :] - x[:, None], CURVE_BOUND_KY[None, :] - y[:, None]), axis=1)
    touch = np.hypot(x - CURVE_TOUCH_POINT[0], y - CURVE_TOUCH_POINT[1])
    point_bound = np.minimum(np.maximum(box, points - CURVE_BOUND_REACH), touch)
    half = CURVE_BOUND_CELLS / 2
    i = np.minimum(((x + 1.0) * half).astype(np.intp), CURVE_BOUND_CELLS - 1)
    j = np.minimum(((y + 1.0) * half).astype(np.intp), CURVE_BOUND_CELLS - 1)
    cell_bound = _curve_bound_grid()[i, j]
    assert np.all(cell_bound <= point_bound)
    assert np.mean(point_bound - cell_bound) < 0.02  # and close enough to prune: about a cell's diagonal


def test_pruning_equals_the_full_minimum_bit_for_bit_on_many_points():
    """20,000 points over the square and 20,000 physical designs: the pruned search gives the row minimum exactly."""
    rng = np.random.default_rng(12)
    s = rng.uniform(1.0, 1000.0, (20_000, 3))
    ix, iy, iz = s[:, 1] + s[:, 2], s[:, 0] + s[:, 2], s[:, 0] + s[:, 1]
    dkx, dky, _ = k_parameters(ix, iy, iz)
    kx = np.concatenate([rng.uniform(-1.0, 1.0, 20_000), dkx])
    ky = np.concatenate([rng.uniform(-1.0, 1.0, 20_000), dky])
    d, _ = boundary_distances(kx, ky)
    best, idx = nearest_boundary_distance(kx, ky)
    np.testing.assert_array_equal(best, d.min(axis=1))
    np.testing.assert_array_equal(d[np.arange(kx.size), idx], best)


def test_margins_of_a_lagrange_point_by_hand():
    m = k_plane_margins(0.3, 0.6)
    assert m.verdict == "stable" and m.nearest.key == "kz_zero"
    assert m.distance == pytest.approx(0.3 / math.sqrt(2.0), rel=1e-15) and m.signed_margin == m.distance
    assert {b.key: b.distance for b in m.boundaries}["kx_zero"] == 0.3
    assert m.conditions == tuple(float(v) for v in condition_values(0.3, 0.6, kz_from_kx_ky(0.3, 0.6)))


def test_signed_margin_is_negative_when_unstable_and_zero_on_a_boundary():
    assert k_plane_margins(0.5, -0.5).signed_margin == pytest.approx(-0.5)
    on = k_plane_margins(0.0, 0.5)
    assert on.verdict == "neutral" and on.signed_margin == 0.0 and on.distance == 0.0


@settings(max_examples=50)
@given(st.lists(k_points(), min_size=1, max_size=30))
def test_signed_margin_on_arrays_is_the_margin_of_each_design(points):
    kx, ky = np.array(points).T
    verdicts = [k_plane_margins(x, y) for x, y in points]
    codes = np.array([VERDICTS.index(m.verdict) for m in verdicts])
    distance, _ = nearest_boundary_distance(kx, ky)
    np.testing.assert_array_equal(signed_margin(distance, codes), [m.signed_margin for m in verdicts])


def test_signed_margin_signs_by_verdict_and_is_nan_for_an_invalid_row():
    codes = [VERDICTS.index("stable"), VERDICTS.index("neutral"), VERDICTS.index("unstable"), INVALID]
    got = signed_margin([0.25, 0.0, 0.5, 0.1], codes)
    np.testing.assert_array_equal(got[:3], [0.25, 0.0, -0.5])
    assert np.isnan(got[3])


def test_a_point_on_the_curve_is_at_distance_zero_from_it():
    t = -0.2
    d, fx, fy = curve_distance(stability_curve_kx(t), t)
    assert float(d) < 1e-15 and float(fy) == pytest.approx(t, abs=1e-12)


def test_margins_reject_points_outside_the_square():
    with pytest.raises(InputError, match=r"Kx must lie in the physical square \[-1, 1\], found 1.5"):
        k_plane_margins(1.5, 0.0)


def test_the_geometry_imports_without_the_simulator():
    """core.stability.k_plane and its users (batch_stability, orientations, mass_models) load no integrator."""
    code = ("import sys; import core.stability.k_plane, core.stability.batch, core.body.orientations, "
            "core.body.mass_models; "
            "print(sorted(m for m in ('core.simulation.nonlinear', 'core.simulation.linear', 'numba') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         cwd=Path(__file__).resolve().parents[3])
    assert out.stdout.strip() == "[]"


def test_nearest_line_of_nan_and_infinite_points_is_argmins_pick():
    """The elementwise pick of the nearest line equals np.argmin over the three line distances, NaN and inf too
    (batch rows that are invalid carry NaN K parameters)."""
    v = np.array([np.nan, np.inf, -np.inf, 0.0, 1.0, -1.0, 0.5, -0.2])
    kx, ky = (a.ravel() for a in np.meshgrid(v, v))
    with np.errstate(invalid="ignore"):
        lines = np.stack([np.abs(kx), np.abs(ky), np.abs(ky - kx) / math.sqrt(2.0)], axis=-1)
        best, idx = nearest_boundary_distance(kx, ky)
    far = ~(np.isfinite(kx) & np.isfinite(ky))  # the curve is not searched there
    np.testing.assert_array_equal(idx[far], np.argmin(lines[far], axis=-1))
    np.testing.assert_array_equal(best[far], lines[far].min(axis=-1))
