"""Nonlinear attitude on eccentric (Keplerian) orbits, about the LVLH of the true position.

Linearised pitch on an eccentric orbit (derived here, first order in e and in the angles).
With the body's x axis at inertial angle nu + az in the orbit plane (pure pitch, ax = ay = 0),
c = [cos az, -sin az, 0] and Euler's equation about z reads

    Iz (nu'' + az'') = M3 = 3 mu / r^3 (Iy - Ix) c1 c2 = -3 mu / r^3 (Iy - Ix) sin az cos az.

To first order, mu / r^3 = n^2 (1 + 3 e cos M) and nu = M + 2 e sin M, so nu'' = -2 e n^2 sin M;
az is itself O(e), so e az terms drop and

    az'' + 3 n^2 Kz az = 2 e n^2 sin M,          M = M0 + n t,  Kz = (Iy - Ix) / Iz,

forced libration at orbit rate with the particular solution az_p = 2 e sin M / (3 Kz - 1).
Started on it (az(0) = az_p(0), az'(0) = az_p'(0)), the nonlinear pitch differs from az_p by
O(e^2) only: the test checks the size and the e^2 scaling (a wrong sign or factor would leave
an O(e) error).
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from core.attitude.frames import a_123, dcm_from_quaternion, omega_from_euler_rates, quaternion_from_dcm
from core.orbit import (
    circular_orbit,
    eccentric_from_true,
    eccentric_orbit,
    radius_at,
    true_anomaly_at,
    true_anomaly_rate,
)
from core.simulation import nonlinear
from core.simulation.inputs import sample_times
from core.simulation.nonlinear import simulate_nonlinear
from tests.reference.rigid_body import history_from_states

LAGRANGE = np.array([100.0, 200.0, 250.0])  # Kz = 0.4: 3 Kz - 1 = 0.2, near the pitch resonance
LAGRANGE_DETUNED = np.array([100.0, 300.0, 350.0])  # Kz = 4/7: 3 Kz - 1 = 5/7
PERIGEE_ALTITUDE_M = 500e3

REFERENCE_RTOL = 1e-12
AGREE_RAD = 1e-9
"""Compiled DOP853 (eccentric anomaly integrated as a state) and a scipy DOP853 reference with
the exact Kepler solution of core.orbit agree to ~3e-11 rad over 10 orbits at rtol 1e-12."""


@pytest.fixture(scope="module", autouse=True)
def _compiled():
    nonlinear.warm_up()


def _scipy_reference(moments, orbit, alpha0, alpha_dot0, t, rtol=REFERENCE_RTOL):
    """solve_ivp DOP853 with nu(t) from Kepler's equation (core.orbit) and vector Euler equations.

    State [q, omega / n] in tau = n t; I w' = (I w) x w + 3 (a / r)^3 c x (I c) in n^2 units.
    """
    n = orbit.mean_motion_rad_s

    def f(tau, y):
        nu = true_anomaly_at(orbit, tau / n)
        rho = true_anomaly_rate(orbit, nu) / n
        g = 3.0 * (orbit.semi_major_axis_m / radius_at(orbit, nu)) ** 3
        a = dcm_from_quaternion(y[:4])
        c, o, w = a[:, 0], a[:, 2], y[4:]
        dw = (np.cross(moments * w, w) + g * np.cross(c, moments * c)) / moments
        r = w - rho * o
        dq = 0.5 * np.concatenate([[-y[1:4] @ r], y[0] * r + np.cross(y[1:4], r)])
        return np.concatenate([dq, dw])

    rate0 = true_anomaly_rate(orbit, orbit.true_anomaly0_rad)
    y0 = np.concatenate([quaternion_from_dcm(a_123(alpha0)), omega_from_euler_rates(alpha0, alpha_dot0, rate0) / n])
    sol = solve_ivp(f, (0.0, t[-1] * n), y0, method="DOP853", t_eval=t * n, rtol=rtol, atol=rtol)
    assert sol.success
    return history_from_states(moments, orbit, t, sol.y.T, "gravity_gradient", True, 0, "", {})


def test_zero_eccentricity_is_exactly_the_circular_model():
    t = sample_times(5 * 5677.0, 501)
    circ = circular_orbit(altitude_m=PERIGEE_ALTITUDE_M)
    ecc0 = eccentric_orbit(eccentricity=0.0, perigee_altitude_m=PERIGEE_ALTITUDE_M, true_anomaly0_rad=1.0)
    a0, ad0 = np.radians([10.0, -5.0, 20.0]), [1e-5, 0.0, -2e-5]
    h_circ, h_ecc = (simulate_nonlinear(LAGRANGE, o, a0, ad0, t) for o in (circ, ecc0))
    for name in ("alpha_rad", "alpha_dot_rad_s", "omega_rad_s", "torque_n_m", "jacobi_j", "quaternion"):
        np.testing.assert_array_equal(getattr(h_ecc, name), getattr(h_circ, name), err_msg=name)


def test_tiny_eccentricity_is_close_to_the_circular_model():
    e = 1e-9
    circ = circular_orbit(altitude_m=PERIGEE_ALTITUDE_M)
    orbit = eccentric_orbit(eccentricity=e, semi_major_axis_m=circ.semi_major_axis_m)
    t = sample_times(5 * circ.period_s, 501)
    a0 = np.radians([1.0, 1.0, 1.0])
    h_circ, h_ecc = (simulate_nonlinear(LAGRANGE, o, a0, [0, 0, 0], t) for o in (circ, orbit))
    difference = np.max(np.abs(h_ecc.alpha_rad - h_circ.alpha_rad))
    assert 0.0 < difference < 20 * e  # forced pitch ~ 2 e / (3 Kz - 1) = 10 e, plus ~1e-11 of integration
    assert h_ecc.jacobi_j is None and h_ecc.diagnostics["jacobi_relative_drift"] is None


# Regular motions (two references at 1e-12 and 1e-13 agree to 2e-11 rad). At e = 0.3 the pitch
# tumbles and becomes sensitive, so only two orbits are compared there.
@pytest.mark.parametrize("e, nu0, orbits", [(0.05, 1.0, 10), (0.02, -2.0, 10), (0.3, 2.0, 2)])
def test_matches_an_independent_kepler_reference(e, nu0, orbits):
    orbit = eccentric_orbit(eccentricity=e, perigee_altitude_m=PERIGEE_ALTITUDE_M, true_anomaly0_rad=nu0)
    t = sample_times(orbits * orbit.period_s, 100 * orbits + 1)
    a0, ad0 = np.radians([2.0, 1.0, 3.0]), [1e-5, 0.0, -1e-5]
    ref = _scipy_reference(LAGRANGE_DETUNED, orbit, a0, ad0, t)
    h = simulate_nonlinear(LAGRANGE_DETUNED, orbit, a0, ad0, t, rtol=REFERENCE_RTOL)
    assert h.success
    n = orbit.mean_motion_rad_s
    np.testing.assert_allclose(h.alpha_rad, ref.alpha_rad, atol=AGREE_RAD)
    np.testing.assert_allclose(h.alpha_dot_rad_s, ref.alpha_dot_rad_s, atol=AGREE_RAD * n)
    # torque with the true distance r(t), from the integrated eccentric anomaly vs Kepler's equation
    np.testing.assert_allclose(h.torque_n_m, ref.torque_n_m, rtol=1e-8, atol=1e-8 * np.max(np.abs(ref.torque_n_m)))


def _pitch_error(moments, e, nu0, orbits=20):
    """Max |az - az_p| and the amplitude of az_p = 2 e sin M / (3 Kz - 1) (see module docstring)."""
    kz = (moments[1] - moments[0]) / moments[2]
    orbit = eccentric_orbit(eccentricity=e, perigee_altitude_m=PERIGEE_ALTITUDE_M, true_anomaly0_rad=nu0)
    n = orbit.mean_motion_rad_s
    e0 = float(eccentric_from_true(nu0, e))
    m0 = e0 - e * np.sin(e0)
    amplitude = 2.0 * e / (3.0 * kz - 1.0)
    t = sample_times(orbits * orbit.period_s, 40 * orbits + 1)
    h = simulate_nonlinear(moments, orbit, [0, 0, amplitude * np.sin(m0)], [0, 0, amplitude * n * np.cos(m0)], t)
    assert h.success
    np.testing.assert_array_equal(h.alpha_rad[:, :2], 0.0)  # planar motion stays planar
    return np.max(np.abs(h.alpha_rad[:, 2] - amplitude * np.sin(m0 + n * t))), amplitude


@pytest.mark.parametrize("nu0", [0.0, 1.0])
def test_small_eccentricity_drives_the_forced_pitch_libration(nu0):
    e = 1e-3
    err, amplitude = _pitch_error(LAGRANGE_DETUNED, e, nu0)
    assert err < 2 * e * amplitude  # the O(e^2) remainder: ~0.9 e amplitude here
    err2, _ = _pitch_error(LAGRANGE_DETUNED, 2 * e, nu0)
    assert err2 / err == pytest.approx(4.0, rel=0.1)


def test_forced_pitch_libration_near_resonance():
    e = 1e-4
    err, amplitude = _pitch_error(LAGRANGE, e, 0.0)
    assert amplitude == pytest.approx(10 * e)
    assert err < 3 * e * amplitude  # ~1.4 e amplitude: the 1 / (3 Kz - 1) = 5 amplification


def test_history_columns_follow_the_true_lvlh_and_radius():
    orbit = eccentric_orbit(eccentricity=0.3, perigee_altitude_m=PERIGEE_ALTITUDE_M, true_anomaly0_rad=0.5)
    t = sample_times(2 * orbit.period_s, 201)
    h = simulate_nonlinear(LAGRANGE_DETUNED, orbit, np.radians([5.0, -3.0, 10.0]), [0, 0, 0], t)
    nu = true_anomaly_at(orbit, t)
    rate = true_anomaly_rate(orbit, nu)[:, None]
    # numpy post-processing (exact Kepler) of the compiled run's quaternions and rates
    y = np.column_stack([h.quaternion, h.omega_rad_s / orbit.mean_motion_rad_s])
    ref = history_from_states(LAGRANGE_DETUNED, orbit, t, y, "gravity_gradient", True, 0, "", {})
    np.testing.assert_allclose(h.alpha_dot_rad_s, ref.alpha_dot_rad_s, atol=1e-10 * orbit.mean_motion_rad_s)
    np.testing.assert_allclose(h.torque_n_m, ref.torque_n_m, rtol=1e-9, atol=1e-9 * np.max(np.abs(ref.torque_n_m)))
    # alpha_dot is relative to LVLH turning at nu'(t): omega = B alpha_dot + A [0, 0, nu']
    np.testing.assert_allclose(omega_from_euler_rates(h.alpha_rad, h.alpha_dot_rad_s, rate), h.omega_rad_s,
                               atol=1e-12 * orbit.mean_motion_rad_s)
