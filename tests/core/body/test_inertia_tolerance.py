"""Tolerance on the moments (core.body.inertia_tolerance): the largest eps that keeps the verdict."""

from itertools import product

import numpy as np
import pytest
from hypothesis import example, given, settings

from core.body.inertia import TRIANGLE_RTOL, k_parameters, moments_from_k
from core.body.inertia_tolerance import EPS_TOL, inertia_tolerance
from core.stability.classification import classify, mode_codes, overall_code
from tests.strategies import stable_k_points

# --- tolerance on the moments -------------------------------------------------------------------


def verdict_of(moments):
    return classify(*(float(v) for v in k_parameters(*moments))).verdict


def physical(moments):
    ix, iy, iz = moments
    s = TRIANGLE_RTOL * (ix + iy + iz)
    return ix + iy >= iz - s and iy + iz >= ix - s and iz + ix >= iy - s


def corners(moments, eps):
    return [np.asarray(moments) * (1 + eps * np.array(s)) for s in product((-1.0, 1.0), repeat=3)]


def region_moments(region):
    """Moments (kg m^2) from (Kx, Ky) inside the Lagrange (1) or DeBra-Delp (2) region."""
    kx, ky = {1: (0.3, 0.6), 2: (-0.3, -0.05)}[region]
    return np.array([float(v) for v in moments_from_k(kx, ky, ix=100.0)])


@settings(max_examples=40)
@given(stable_k_points())
@example((0.3, 0.6))
@example((-0.3, -0.05))
@example((-0.9, -0.02))
def test_stable_designs_eps_is_tight_at_the_corners(point):
    m = np.array([float(v) for v in moments_from_k(*point, ix=100.0)])
    assert verdict_of(m) == "stable"
    r = inertia_tolerance(m)
    assert r.limited_by == "verdict" and 0.0 < r.eps < 1.0
    # just below: no corner of the box changes verdict (classified directly)
    for c in corners(m, r.eps * (1 - 1e-6)):
        assert not physical(c) or verdict_of(c) == "stable"
    above = corners(m, r.eps + 2 * EPS_TOL)
    if all(physical(c) for c in above):
        # the claim of the docstring: for stable designs the first change is at a corner
        assert r.worst_case_kind == "corner"
        assert any(verdict_of(c) != "stable" for c in above)
        # the reported body is that corner of a box just above eps
        e = (r.worst_case_moments_kg_m2 / m - 1.0) / np.array(r.worst_case_signs)
        assert np.ptp(e) < 1e-12 and r.eps < e[0] <= r.eps + EPS_TOL * (1 + 1e-6)
        assert verdict_of(r.worst_case_moments_kg_m2) == r.worst_case_verdict != "stable"
    else:
        assert verdict_of(r.worst_case_moments_kg_m2) == r.worst_case_verdict != "stable"


def test_lagrange_eps_equals_the_closed_form():
    for m in ([100.0, 200.0, 250.0], [2.0, 3.0, 4.0], [10.0, 500.0, 505.0]):
        ix, iy, iz = m
        want = min((iz - iy) / (iz + iy), (iy - ix) / (iy + ix))  # the planes Iz = Iy, Iy = Ix
        r = inertia_tolerance(m)
        assert want - EPS_TOL <= r.eps <= want
        assert r.worst_case_kind == "corner"


def test_boom_type_body_keeps_its_verdict_past_the_fully_physical_box():
    # Iz - Iy <= Ix forces non-physical corners early; only physical bodies count
    r = inertia_tolerance([10.0, 500.0, 505.0])
    assert r.eps_box_physical < r.eps


def test_a_cut_off_worst_corner_moves_the_worst_case_onto_the_flat_face():
    # DeBra-Delp next to Kx = -1 (Iy = Ix + Iz): the (+, +, -) corner is not a physical body
    m = np.array([float(v) for v in moments_from_k(-0.98, -0.03, ix=100.0)])
    r = inertia_tolerance(m)
    assert r.verdict == "stable" and r.worst_case_kind == "flat_face" and r.worst_case_signs is None
    w = r.worst_case_moments_kg_m2
    assert w[0] + w[2] - w[1] == pytest.approx(0.0, abs=1e-12 * w.sum())  # on Iy = Ix + Iz
    assert np.max(np.abs(w / m - 1)) <= r.eps + EPS_TOL * (1 + 1e-6)
    assert verdict_of(w) == r.worst_case_verdict == "unstable"
    assert not physical(m * (1 + (r.eps + 2 * EPS_TOL) * np.array([1.0, 1.0, -1.0])))
    assert r.eps > r.eps_box_physical


def test_debra_delp_worst_case_is_the_corner_the_monotonicity_argument_names():
    r = inertia_tolerance(region_moments(2))
    assert r.verdict == "stable" and r.worst_case_signs == (1.0, 1.0, -1.0)
    assert r.worst_case_verdict != "stable"


@pytest.mark.parametrize("region", [1, 2])
def test_no_body_inside_the_box_changes_verdict(region):
    m = region_moments(region)
    r = inertia_tolerance(m)
    rng = np.random.default_rng(region)
    u = rng.uniform(-1.0, 1.0, (20000, 3))
    u[:5000, 0] = np.sign(u[:5000, 0])  # on faces
    u[5000:10000, :2] = np.sign(u[5000:10000, :2])  # on edges
    pts = m * (1 + r.eps * u)
    kx, ky, kz = k_parameters(*pts.T)
    assert np.all(overall_code(*mode_codes(kx, ky, kz)) == 0)  # 0: stable
    # and just outside, bodies of the sampled box surface do change verdict
    kx, ky, kz = k_parameters(*(m * (1 + (r.eps + 1e-3) * u[:10000])).T)
    assert np.any(overall_code(*mode_codes(kx, ky, kz)) != 0)


def test_unstable_design_keeps_unstable_until_a_body_is_stable_or_neutral():
    m = [100.0, 300.0, 250.0]  # Iy > Iz > Ix: roll-yaw unstable (region 3)
    r = inertia_tolerance(m)
    assert r.verdict == "unstable" and r.limited_by == "verdict"
    assert r.worst_case_verdict in ("stable", "neutral")
    assert all(verdict_of(c) == "unstable" for c in corners(m, r.eps * (1 - 1e-6)) if physical(c))
    # Lagrange corner (Ix-, Iy-, Iz+) is reached when Iz (1 + e) = Iy (1 - e)
    assert r.eps == pytest.approx((300.0 - 250.0) / 550.0, abs=2 * EPS_TOL)


@pytest.mark.parametrize("point", [(-0.9, -0.5), (-0.2, -0.3), (-0.05, -0.2), (-0.5, -0.9)])
def test_unstable_third_quadrant_designs_against_sampled_boxes(point):
    # regions 4, 7, 8 and below the curve: the edge search of the curve condition is exercised
    m = np.array([float(v) for v in moments_from_k(*point, ix=100.0)])
    r = inertia_tolerance(m)
    assert r.verdict == "unstable" and r.limited_by == "verdict"
    u = np.random.default_rng(7).uniform(-1.0, 1.0, (40000, 3))
    u[:10000, 0] = np.sign(u[:10000, 0])
    u[10000:20000, :2] = np.sign(u[10000:20000, :2])
    pts = m * (1 + r.eps * u)
    pts = pts[[physical(p) for p in pts]]
    kx, ky, kz = k_parameters(*pts.T)
    assert np.all(overall_code(*mode_codes(kx, ky, kz)) == 2)  # 2: unstable
    w = r.worst_case_moments_kg_m2
    assert physical(w) and np.max(np.abs(w / m - 1)) <= r.eps + EPS_TOL * (1 + 1e-6)
    assert verdict_of(w) == r.worst_case_verdict != "unstable"


def test_neutral_design_has_no_tolerance():
    r = inertia_tolerance([100.0, 100.0, 150.0])
    assert r.verdict == "neutral" and r.eps == 0.0 and r.limited_by == "boundary"
