"""Pointing budget: static and harmonic steady responses, resonance flags, eccentricity, superposition,
and the nonlinear check."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from core.disturbances import models as dist
from core.errors import InputError
from core.linear.rigid_body import state_matrix
from core.orbit import circular_orbit, eccentric_orbit
from core.pointing.budget import (
    SUPERPOSITION,
    angles_at,
    gravity_gradient_plant,
    nonlinear_check,
    pointing_budget,
)
from tests.core.tolerances import ROUNDING

ORBIT = circular_orbit(altitude_m=500e3)
N = ORBIT.mean_motion_rad_s
LAGRANGE = np.array([100.0, 200.0, 250.0])
"""Iz > Iy > Ix (region 1), pitch frequency n sqrt(3 Kz) = n sqrt(1.2)."""

SOLVE = 1e-10
"""Relative accuracy of a 6x6 linear solve with condition number ~1e2-1e4 (stiffnesses 3 n^2 .. 4 n^2
against the gyroscopic terms), compared with closed forms."""
SETTLED = 1e-6
"""Damped linear integration (rtol 1e-11) over 12 orbits vs the frequency response: the transient
decays as exp(-0.5 n t) ~ 1e-16 after 12 orbits; what is left is integration error, ~1e-9 relative."""
SECOND_ORDER = 2e-3
"""Nonlinear vs linear steady angles at ~1e-3 rad: they differ at second order, ~angle relative."""


def test_constant_pitch_torque_static_solution():
    """Tz / (3 n^2 (Iy - Ix)), and the full static solution of the linear model -A^-1 B u."""
    tz = 1e-6
    b = pointing_budget(LAGRANGE, ORBIT, [dist.constant_torque([0.0, 0.0, tz])])
    src = b.sources[0]
    assert src.bounded
    assert src.static_rad[2] == pytest.approx(tz / (3 * N**2 * (LAGRANGE[1] - LAGRANGE[0])), rel=SOLVE)
    assert src.peak_rad[2] == pytest.approx(src.static_rad[2], rel=ROUNDING)
    assert src.rms_rad[2] == pytest.approx(src.static_rad[2], rel=ROUNDING)
    assert src.peak_deg[2] == pytest.approx(math.degrees(src.static_rad[2]), rel=ROUNDING)


def test_constant_body_torque_matches_static_solution_all_axes():
    u = np.array([2e-6, -1e-6, 5e-7])
    src = pointing_budget(LAGRANGE, ORBIT, [dist.constant_torque(u)]).sources[0]
    a = state_matrix(LAGRANGE, N)
    bmat = np.vstack([np.zeros((3, 3)), np.diag(1 / LAGRANGE)])
    x = np.linalg.lstsq(a, -bmat @ u, rcond=None)[0]
    np.testing.assert_allclose(src.static_rad, x[:3], rtol=SOLVE)
    ix, iy, iz = LAGRANGE  # the decoupled closed forms of the static equations
    np.testing.assert_allclose(src.static_rad, [u[0] / (N**2 * (iz - iy)), u[1] / (4 * N**2 * (iz - ix)),
                                                u[2] / (3 * N**2 * (iy - ix))], rtol=SOLVE)
    assert src.max_angle_rad == pytest.approx(np.linalg.norm(x[:3]), rel=ROUNDING)


def _damped_linear_history(plant, torque_h, orbits):
    """Integrate x' = A x + B u(t) from rest until the transient is gone (the second computation)."""
    a, b = plant.state_matrix, plant.input_matrix

    def u(t):
        return sum(np.cos(k * N * t) * c + np.sin(k * N * t) * s for k, (c, s) in torque_h.items())

    t_end = orbits * ORBIT.period_s
    t_eval = np.linspace(t_end - ORBIT.period_s, t_end, 41)
    sol = solve_ivp(lambda t, x: a @ x + b @ u(t), (0, t_end), np.zeros(6), method="DOP853", rtol=1e-11,
                    atol=1e-16, t_eval=t_eval)
    return t_eval, sol.y[:3].T


def test_harmonic_amplitudes_match_damped_integration():
    damping = 1.0 * N * LAGRANGE  # decay ~0.5 n
    plant = gravity_gradient_plant(LAGRANGE, N, damping)
    h = dist.harmonic_torque(2, [1e-6, 0.0, 3e-7], [0.0, -5e-7, 2e-7])
    src = pointing_budget(LAGRANGE, ORBIT, [h], plant=plant).sources[0]
    t, alpha = _damped_linear_history(plant, h.harmonics(ORBIT), 12)
    scale = np.max(np.abs(alpha))
    np.testing.assert_allclose(angles_at(src, t, N), alpha, atol=SETTLED * scale)
    np.testing.assert_allclose(src.peak_rad, np.max(np.abs(alpha), axis=0), rtol=5e-3)  # 41 samples per orbit


def test_undamped_harmonic_response_solves_the_equations():
    """The undamped steady response satisfies x' = A x + B u exactly (derivative from the phasors)."""
    plant = gravity_gradient_plant(LAGRANGE, N)
    h = dist.harmonic_torque(3, [1e-6, 2e-7, 3e-7], [4e-7, -5e-7, 2e-7])
    src = pointing_budget(LAGRANGE, ORBIT, [h], plant=plant).sources[0]
    (hr,) = src.harmonics
    w = 3 * N
    t = np.linspace(0, ORBIT.period_s, 9)
    ang = angles_at(src, t, N)
    rate = (-np.sin(w * t)[:, None] * hr.cos_rad + np.cos(w * t)[:, None] * hr.sin_rad) * w
    acc = -(w**2) * ang
    x = np.hstack([ang, rate])
    u = h.torque_body(t, np.eye(3), ORBIT)
    resid = np.hstack([rate, acc]) - (x @ plant.state_matrix.T + u @ plant.input_matrix.T)
    assert np.max(np.abs(resid)) < 1e-12 * np.max(np.abs(acc))


def test_resonance_flag_exactly_at_pitch_frequency():
    """Kz = 1/3 puts the pitch frequency n sqrt(3 Kz) exactly at n: a k = 1 pitch torque resonates.

    (150, 250, 300): Kz = 1/3, Kx = 1/3, Ky = 0.6, roll-yaw roots lambda^2 / n^2 = -0.296, -2.704 (off k n)."""
    m = np.array([150.0, 250.0, 300.0])
    forcing = [dist.harmonic_torque(1, [0, 0, 1e-7], [0, 0, 0])]
    src = pointing_budget(m, ORBIT, forcing).sources[0]
    assert not src.bounded
    assert src.resonant_mode == "pitch"
    assert "resonance: the undamped pitch mode is forced at its own frequency" in src.reason
    assert np.all(np.isnan(src.peak_rad))
    near = pointing_budget(m * [1.0, 1.0 + 1e-6, 1.0], ORBIT, forcing).sources[0]
    assert near.bounded and near.peak_rad[2] > 1.0  # huge but finite just off resonance
    roll = pointing_budget(m, ORBIT, [dist.harmonic_torque(1, [1e-7, 0, 0], [0, 0, 0])]).sources[0]
    assert roll.bounded  # the pitch resonance is not forced by a roll torque
    damped = pointing_budget(m, ORBIT, forcing, rate_damping_n_m_s=0.01 * N * m).sources[0]
    assert damped.bounded


def test_resonance_flag_roll_yaw_mode():
    """A roll-yaw frequency equal to k n: choose Kx, Ky so lambda^2 = -n^2 is a root of the quartic."""
    # x^2 + b x + d = 0 with x = -1: 1 - b + d = 0, b = 1 + 3Ky + KxKy, d = 4KxKy -> 3 KxKy = 3 Ky, Kx = 1.
    # Kx = 1 needs Iz - Iy = Ix, e.g. (100, 150, 250): Ky = 150/150 = 1, Kz = 50/250.
    m = np.array([100.0, 150.0, 250.0])
    src = pointing_budget(m, ORBIT, [dist.harmonic_torque(1, [1e-7, 0, 0], [0, 0, 0])]).sources[0]
    assert not src.bounded
    assert src.resonant_mode.startswith("roll_yaw")


def test_zero_static_stiffness_flag():
    """Kz = 0 (Ix = Iy): no pitch stiffness, a constant Tz has no steady angle."""
    m = np.array([150.0, 150.0, 250.0])
    src = pointing_budget(m, ORBIT, [dist.constant_torque([0, 0, 1e-7])]).sources[0]
    assert not src.bounded and src.resonant_mode == "pitch"
    assert src.reason.startswith("zero static stiffness: the pitch mode has a zero root")
    b = pointing_budget(m, ORBIT, [dist.constant_torque([0, 0, 1e-7]), dist.constant_torque([1e-7, 0, 0])])
    assert not b.total.bounded and b.sources[1].bounded


def test_unstable_design_is_flagged():
    m = np.array([200.0, 100.0, 250.0])  # Kz < 0: pitch diverges
    src = pointing_budget(m, ORBIT, [dist.constant_torque([1e-7, 0, 0])]).sources[0]
    assert not src.bounded and src.resonant_mode == "pitch" and "diverges" in src.reason


@pytest.mark.parametrize("e", [1e-4, 1e-3, 1e-2])
def test_eccentric_line_matches_first_order_formula(e):
    orbit = eccentric_orbit(eccentricity=e, perigee_altitude_m=500e3)
    b = pointing_budget(LAGRANGE, orbit, [])
    (src,) = b.sources
    assert src.name == "eccentricity" and src.bounded
    kz = (LAGRANGE[1] - LAGRANGE[0]) / LAGRANGE[2]
    assert src.peak_rad[2] == pytest.approx(abs(2 * e / (3 * kz - 1)), rel=SOLVE)
    assert src.peak_rad[:2].tolist() == [0.0, 0.0]
    # phase: alpha = 2 e sin(nu) / (3 Kz - 1) with nu = n t at nu0 = 0
    t = np.array([0.1, 0.37]) * orbit.period_s
    expected = 2 * e * np.sin(orbit.mean_motion_rad_s * t) / (3 * kz - 1)
    np.testing.assert_allclose(angles_at(src, t, orbit.mean_motion_rad_s)[:, 2], expected, rtol=SOLVE)


def test_eccentric_line_resonates_at_kz_one_third():
    orbit = eccentric_orbit(eccentricity=1e-3, perigee_altitude_m=500e3)
    src = pointing_budget([150.0, 250.0, 300.0], orbit, []).sources[0]
    assert not src.bounded and src.resonant_mode == "pitch"


def _mixed():
    return [dist.constant_torque([1e-6, -2e-6, 5e-7], name="offset"),
            dist.harmonic_torque(2, [0, 1e-6, 0], [1e-6, 0, 3e-7], name="twice"),
            dist.aerodynamic_torque(density_kg_m3=1e-12, projected_areas_m2=[1, 2, 1], cp_offset_m=[0.05, 0, 0.02]),
            dist.magnetic_dipole_torque([0.05, 0.02, 0.1], inclination_rad=1.0, tilt_rad=0.16)]


def test_superposition_total_is_sum_of_parts():
    b = pointing_budget(LAGRANGE, ORBIT, _mixed())
    assert b.superposition == SUPERPOSITION
    assert [s.name for s in b.sources] == ["offset", "twice", "aerodynamic 2", "magnetic_dipole 3"]
    t = np.linspace(0, ORBIT.period_s, 50)
    parts = sum(angles_at(s, t, N) for s in b.sources)
    total = angles_at(b.total, t, N)
    np.testing.assert_allclose(total, parts, rtol=0, atol=ROUNDING * np.max(np.abs(total)))
    assert np.all(b.total.peak_rad <= sum(s.peak_rad for s in b.sources) * (1 + ROUNDING))
    assert b.total.max_angle_rad >= np.max(b.total.peak_rad) * (1 - ROUNDING)


@settings(max_examples=20)
@given(st.lists(st.floats(-1e-6, 1e-6), min_size=6, max_size=6), st.integers(0, 5))
def test_superposition_property(c, k):
    a = dist.constant_torque(c[:3]) if k == 0 else dist.harmonic_torque(k, c[:3], [0, 0, 0])
    b = dist.harmonic_torque(k + 1, c[3:], c[:3])
    t = np.linspace(0, ORBIT.period_s, 17)
    both = pointing_budget(LAGRANGE, ORBIT, [a, b])
    sep = [pointing_budget(LAGRANGE, ORBIT, [x]).total for x in (a, b)]
    ref = angles_at(sep[0], t, N) + angles_at(sep[1], t, N)
    scale = max(float(np.max(np.abs(ref))), 1e-300)
    np.testing.assert_allclose(angles_at(both.total, t, N), ref, rtol=0, atol=ROUNDING * scale)


def test_peaks_rms_of_a_pure_harmonic():
    src = pointing_budget(LAGRANGE, ORBIT, [dist.harmonic_torque(2, [0, 0, 1e-7], [0, 0, 0])]).sources[0]
    (h,) = src.harmonics
    assert src.peak_rad[2] == pytest.approx(h.amplitude_rad[2], rel=ROUNDING)
    assert src.rms_rad[2] == pytest.approx(h.amplitude_rad[2] / math.sqrt(2), rel=ROUNDING)
    # pitch: az'' + 3 Kz n^2 az = Tz / Iz  ->  amplitude Tz / (Iz n^2 (3 Kz - 4))
    kz = (LAGRANGE[1] - LAGRANGE[0]) / LAGRANGE[2]
    assert h.cos_rad[2] == pytest.approx(1e-7 / (LAGRANGE[2] * N**2 * (3 * kz - 4)), rel=SOLVE)


def test_damping_input_checked():
    with pytest.raises(InputError, match=r"rate_damping_n_m_s must be >= 0 on every axis, found \[-1.0, 0.0, 0.0\]"):
        gravity_gradient_plant(LAGRANGE, N, [-1.0, 0.0, 0.0])


def test_damped_nonlinear_converges_to_static_solution():
    """From the nominal attitude the damped motion (decay ~0.5 n, e^-25 after 8 orbits) settles on the
    static solution."""
    tz, tx = 1e-7, 5e-8  # ~3e-4 rad, 1e-3 rad
    torques = [dist.constant_torque([tx, 0.0, tz])]
    check = nonlinear_check(LAGRANGE, ORBIT, torques, rate_damping_n_m_s=N * LAGRANGE, orbits=8, from_nominal=True)
    assert check.success and check.damped and check.window == "last orbit"
    static = pointing_budget(LAGRANGE, ORBIT, torques).sources[0].static_rad
    np.testing.assert_allclose(check.peak_rad, np.abs(static), rtol=SECOND_ORDER,
                               atol=SECOND_ORDER * np.max(np.abs(static)))
    np.testing.assert_allclose(check.linear_peak_rad, np.abs(static), rtol=ROUNDING)


def test_damped_nonlinear_settles_to_budget_with_all_sources():
    """Every kind of source at ~5 deg: linear and nonlinear differ at second order, ~10 % at 0.08 rad."""
    check = nonlinear_check(LAGRANGE, ORBIT, _mixed(), rate_damping_n_m_s=N * LAGRANGE, orbits=4)
    assert check.success
    largest = float(np.max(check.linear_peak_rad))
    np.testing.assert_allclose(check.peak_rad, check.linear_peak_rad, rtol=1.5 * largest)


def test_undamped_check_reports_envelope():
    check = nonlinear_check(LAGRANGE, ORBIT, [dist.constant_torque([0, 0, 1e-8])], orbits=1)
    assert not check.damped and check.window == "whole run"
    assert check.peak_rad[2] == pytest.approx(check.linear_peak_rad[2], rel=1e-3)  # starts on the steady state


def test_nonlinear_check_refuses_eccentric_orbits():
    orbit = eccentric_orbit(eccentricity=0.01, perigee_altitude_m=500e3)
    with pytest.raises(InputError, match="the nonlinear check is for circular orbits"):
        nonlinear_check(LAGRANGE, orbit, [])


def test_the_nonlinear_check_refuses_the_igrf_field_in_plain_words():
    """The compiled simulator takes periodic disturbances only (core.disturbances.tables); the IGRF field turns
    with the Earth, so the check says so instead of failing inside the kernel. The budget still has its line."""
    mag = dist.igrf_magnetic_torque([0.01, 0.0, 0.02], inclination_rad=math.radians(97.4))
    with pytest.raises(InputError, match="The IGRF field is not periodic in the orbit"):
        nonlinear_check(LAGRANGE, ORBIT, [mag], rate_damping_n_m_s=N * LAGRANGE, orbits=2)
    assert any("IGRF field" in note for note in pointing_budget(LAGRANGE, ORBIT, [mag]).notes)


def test_tumbling_check_stops_at_its_step_budget():
    """1 N m on a 100 kg m^2 body is ~1e5 times the GG stiffness: the body spins up and the run is stopped."""
    check = nonlinear_check(LAGRANGE, ORBIT, [dist.constant_torque([1.0, 1.0, 1.0])], orbits=1)
    assert not check.success
    assert check.message.startswith("stopped: ") and "(at most 2000 steps per orbit)" in check.message
    assert np.all(np.isnan(check.peak_rad))
    notes = pointing_budget(LAGRANGE, ORBIT, [dist.constant_torque([1.0, 1.0, 1.0])]).notes
    assert any("the linear model is only a rough guide" in note for note in notes)


def test_a_larger_plant_plugs_in():
    """A plant with more states (here a decoupled, damped extra state, as a damper or wheel would add) is
    used through its A, B, C alone: the angles are those of the 6-state model."""
    from core.linear.state_space import state_space
    from core.pointing.budget import LinearPlant

    base = gravity_gradient_plant(LAGRANGE, N)
    a = np.zeros((7, 7))
    a[:6, :6] = base.state_matrix
    a[6, 6] = -N
    b = np.vstack([base.input_matrix, [[1.0, 0.0, 0.0]]])
    c = np.hstack([base.output_matrix, np.zeros((3, 1))])
    plant = LinearPlant(state_space(a, b, c), N, base.modes + (("extra", np.array([-N + 0j]), (0,)),),
                        "with an extra state")
    forcing = _mixed()
    big = pointing_budget(LAGRANGE, ORBIT, forcing, plant=plant)
    ref = pointing_budget(LAGRANGE, ORBIT, forcing)
    assert big.plant_description == "with an extra state"
    np.testing.assert_allclose(big.total.peak_rad, ref.total.peak_rad, rtol=SOLVE)
    damped_zero = pointing_budget([150.0, 150.0, 250.0], ORBIT, [dist.constant_torque([0, 0, 1e-7])],
                                  rate_damping_n_m_s=[1.0, 1.0, 1.0]).sources[0]
    assert not damped_zero.bounded and damped_zero.resonant_mode == "pitch"  # a damper adds no stiffness


def test_tilt_of_the_radial_axis_against_its_definition_and_the_yaw_limit():
    """The tilt is that of the body x axis (first column of A_B/LVLH^T = (1, alpha_z, -alpha_y) to
    first order): a pure turn about x (yaw about the vertical) leaves it at zero; a pitch torque
    tilts it by the whole angle; a mixed, harmonic case against a dense sampling of angles_at."""
    yaw = pointing_budget(LAGRANGE, ORBIT, [dist.constant_torque([1e-6, 0.0, 0.0])]).sources[0]
    assert yaw.max_angle_rad > 0 and yaw.max_tilt_rad == 0.0
    pitch = pointing_budget(LAGRANGE, ORBIT, [dist.constant_torque([0.0, 0.0, 1e-6])]).sources[0]
    assert pitch.max_tilt_rad == pytest.approx(pitch.max_angle_rad, rel=ROUNDING)
    mixed = pointing_budget(LAGRANGE, ORBIT, [dist.constant_torque([1e-6, 3e-7, -2e-7]),
                                              dist.harmonic_torque(2, [0, 4e-7, 1e-7], [2e-7, 0, -3e-7])]).total
    t = np.linspace(0.0, ORBIT.period_s, 200_001)
    sampled = np.max(np.hypot(*angles_at(mixed, t, N)[:, 1:].T))
    # the budget refines the maximum between samples: at least the sampled one, and within the
    # curvature error of a 2e5-point sampling of a 2-harmonic curve (~1e-9 relative)
    assert sampled * (1 - ROUNDING) <= mixed.max_tilt_rad <= sampled * (1 + 1e-8)
    assert mixed.max_tilt_rad < mixed.max_angle_rad
