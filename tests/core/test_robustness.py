"""Robustness (core.robustness): K-plane margins, tolerance on the moments, simulation limits."""

import math
from itertools import product

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq, minimize_scalar
from scipy.special import ellipk

from core.errors import InputError
from core.inertia import TRIANGLE_RTOL, k_parameters, moments_from_k
from core.linear import linear_model
from core.orbit import circular_orbit
from core.robustness import (
    CURVE_KY_MAX,
    CURVE_KY_MIN,
    EPS_TOL,
    ROLL_YAW_MODES,
    boundary_distances,
    bounded_initial_angles,
    curve_distance,
    inertia_tolerance,
    k_plane_margins,
    nearest_boundary_distance,
    pitch_frequency_nonlinear,
    pitch_linear_validity,
    robustness,
    roll_yaw_frequency_nonlinear,
    roll_yaw_linear_validity,
    roll_yaw_mode_initial_state,
    stability_curve_kx,
)
from core.nonlinear import simulate_nonlinear
from core.stability import classify, condition_values, kz_from_kx_ky, mode_codes, overall_code
from tests.strategies import k_points, stable_k_points

ORBIT = circular_orbit(altitude_m=500e3)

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


def test_a_point_on_the_curve_is_at_distance_zero_from_it():
    t = -0.2
    d, fx, fy = curve_distance(stability_curve_kx(t), t)
    assert float(d) < 1e-15 and float(fy) == pytest.approx(t, abs=1e-12)


def test_margins_reject_points_outside_the_square():
    with pytest.raises(InputError, match=r"Kx must lie in the physical square \[-1, 1\], found 1.5"):
        k_plane_margins(1.5, 0.0)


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


# --- simulation: bounded motion, pitch frequency vs amplitude -----------------------------------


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


def pendulum_amplitude_for(rel_error):
    """Pure pitch: alpha_z'' = -(3/2) n^2 Kz sin 2 alpha_z, a pendulum in 2 alpha_z, whose
    frequency is w_lin pi / (2 K(sin^2 a)) at amplitude a."""
    return brentq(lambda a: math.pi / (2 * ellipk(math.sin(a) ** 2)) - (1 - rel_error), 1e-3, 1.5)


def test_nonlinear_pitch_frequency_is_the_pendulum_frequency():
    m = [100.0, 200.0, 250.0]
    w_lin = ORBIT.mean_motion_rad_s * math.sqrt(3 * (200.0 - 100.0) / 250.0)
    for a in (0.05, 0.3, 1.0):
        w = pitch_frequency_nonlinear(m, ORBIT, a)
        assert w / w_lin == pytest.approx(math.pi / (2 * ellipk(math.sin(a) ** 2)), rel=1e-7)


def test_linear_pitch_frequency_is_off_by_one_percent_at_the_pendulum_amplitude():
    r = pitch_linear_validity([100.0, 200.0, 250.0], ORBIT, rel_error=0.01, amplitude_tol_rad=1e-4)
    assert r.amplitude_rad == pytest.approx(pendulum_amplitude_for(0.01), abs=2e-4)
    assert math.degrees(r.amplitude_rad) == pytest.approx(11.5, abs=0.1)
    amps, freqs = np.array(r.measured).T
    assert np.all(np.diff(freqs[np.argsort(amps)]) < 0)  # softening: frequency falls with amplitude


def test_pitch_validity_needs_an_oscillating_pitch():
    with pytest.raises(InputError, match="expected Kz > 0"):
        pitch_linear_validity([200.0, 100.0, 250.0], ORBIT)


def test_roll_yaw_modes_at_small_amplitude_oscillate_at_the_linear_frequencies():
    """Independent of the zero-crossing measurement: a linear-model time history started on the
    eigenvector, and the nonlinear one's frequency by a least-squares sinusoid fit."""
    m = [100.0, 200.0, 250.0]
    n = ORBIT.mean_motion_rad_s
    lm = linear_model(m, n)
    linear = {md.name: md.frequency_rad_s for md in lm.modes}
    for mode in ROLL_YAW_MODES:
        w_lin = linear[mode]
        a0, r0, axis = roll_yaw_mode_initial_state(m, ORBIT, mode, 1e-3)
        assert a0[axis] == pytest.approx(1e-3) and a0[2] == r0[2] == 0.0
        # the state lies in the mode's plane: A x = -w^2 x for the angles
        x = np.concatenate([a0, r0])
        assert np.allclose(lm.state_matrix @ (lm.state_matrix @ x), -(w_lin**2) * x, atol=1e-12 * w_lin**2)
        w = roll_yaw_frequency_nonlinear(m, ORBIT, mode, 1e-3)
        assert abs(w / w_lin - 1.0) < 1e-4
        # independent: fit cos/sin at trial frequencies to the nonlinear history; best fit at w_lin
        t = np.linspace(0.0, 3 * 2 * math.pi / w_lin, 1201)
        h = simulate_nonlinear(m, ORBIT, a0, r0, t, rtol=1e-11)
        y = h.alpha_rad[:, axis]

        def residual(wt, t=t, y=y):
            basis = np.stack([np.cos(wt * t), np.sin(wt * t)], axis=1)
            return np.linalg.lstsq(basis, y, rcond=None)[1][0]

        best = minimize_scalar(residual, bounds=(0.99 * w_lin, 1.01 * w_lin), method="bounded",
                               options={"xatol": 1e-9 * w_lin}).x
        assert abs(best / w_lin - 1.0) < 1e-4


def test_roll_yaw_validity_amplitude_is_tight():
    m, rel = [100.0, 200.0, 250.0], 0.01
    r = roll_yaw_linear_validity(m, ORBIT, rel_error=rel, amplitude_tol_rad=1e-4)
    assert [md.name for md in r.modes] == list(ROLL_YAW_MODES)
    for md in r.modes:
        assert 0.0 < md.amplitude_rad < math.radians(60.0)
        assert abs(md.frequency_rad_s / md.linear_frequency_rad_s - 1.0) == pytest.approx(rel, rel=0.02)

        def err(a, md=md):
            return abs(roll_yaw_frequency_nonlinear(m, ORBIT, md.name, a) / md.linear_frequency_rad_s - 1.0)

        assert err(0.9 * md.amplitude_rad) < rel < err(1.1 * md.amplitude_rad)


def test_roll_yaw_validity_refuses_an_unstable_roll_yaw_pair():
    m = moments_from_k(0.5, -0.5)  # Kx Ky < 0: the roll-yaw pair diverges
    with pytest.raises(InputError, match="roll-yaw modes are not two distinct stable oscillations"):
        roll_yaw_linear_validity(m, ORBIT)
    with pytest.raises(InputError, match=r"pitch is not a stable oscillation \(Kz = -0.4\)"):
        roll_yaw_linear_validity([200.0, 100.0, 250.0], ORBIT)  # roll-yaw stable, pitch diverges


def test_report_combines_the_parts_and_notes_a_missing_pitch():
    rep = robustness([200.0, 100.0, 250.0], ORBIT, orbits=1.0, angle_tol_rad=1e-2)
    assert rep.pitch is None and "Kz" in rep.pitch_note
    assert rep.roll_yaw is None and "not applicable" in rep.roll_yaw_note
    assert rep.margins.verdict == rep.inertia.verdict == "unstable"
    assert len(rep.bounded.axes) == 4
    assert robustness([100.0, 200.0, 250.0], simulate=False).bounded is None
    with pytest.raises(InputError, match="need an orbit"):
        robustness([100.0, 200.0, 250.0])
