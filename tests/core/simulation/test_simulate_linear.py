"""Linear time histories, and the linear model against the nonlinear one (core.simulation.linear)."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from core.errors import DurationError, InputError
from core.linear.rigid_body import state_matrix
from core.orbit import circular_orbit, eccentric_orbit
from core.simulation.inputs import sample_times
from core.simulation.linear import simulate_linear
from core.simulation.nonlinear import simulate_nonlinear
from tests.reference.rigid_body import simulate_nonlinear_scipy

ORBIT = circular_orbit(altitude_m=500e3)
N = ORBIT.mean_motion_rad_s
LAGRANGE = [100.0, 200.0, 250.0]
PITCH_UNSTABLE = [200.0, 100.0, 250.0]  # region 6: Ix > Iy
ROLL_YAW_UNSTABLE = [100.0, 250.0, 200.0]  # Kx < 0 < Ky: region 3


def test_linear_solution_matches_a_tight_numerical_integration():
    t = sample_times(3 * ORBIT.period_s, 301)
    a0, ad0 = np.radians([1.0, -2.0, 0.5]), np.array([1e-5, -2e-5, 3e-5])
    h = simulate_linear(LAGRANGE, ORBIT, a0, ad0, t)
    a = state_matrix(LAGRANGE, N)
    ref = solve_ivp(lambda _t, x: a @ x, (0, t[-1]), np.concatenate([a0, ad0]), t_eval=t,
                    rtol=1e-13, atol=1e-16, method="DOP853")
    np.testing.assert_allclose(h.alpha_rad, ref.y[:3].T, atol=1e-11)
    np.testing.assert_allclose(h.alpha_dot_rad_s, ref.y[3:].T, atol=1e-11 * N)
    assert h.success and h.model == "linear"


def test_linear_pitch_is_a_pure_cosine_at_n_sqrt_3kz():
    t = sample_times(2 * ORBIT.period_s, 201)
    h = simulate_linear(LAGRANGE, ORBIT, [0, 0, 0.01], [0, 0, 0], t)
    wp = N * np.sqrt(3 * 0.4)
    np.testing.assert_allclose(h.alpha_rad[:, 2], 0.01 * np.cos(wp * t), atol=1e-14)
    np.testing.assert_allclose(h.alpha_rad[:, :2], 0.0, atol=1e-15)


def test_torque_free_pitch_drifts_at_its_initial_rate():
    t = sample_times(ORBIT.period_s, 11)
    h = simulate_linear(LAGRANGE, ORBIT, [0, 0, 0], [0, 0, 1e-4], t, torque="none")
    np.testing.assert_allclose(h.alpha_rad[:, 2], 1e-4 * t, rtol=1e-12)
    np.testing.assert_allclose(h.torque_n_m, 0.0)


def _max_difference(amplitude_deg, orbits=2.0):
    t = sample_times(orbits * ORBIT.period_s, 401)
    a0 = np.radians(amplitude_deg * np.array([1.0, 0.7, -0.8]))
    lin = simulate_linear(LAGRANGE, ORBIT, a0, [0, 0, 0], t)
    non = simulate_nonlinear(LAGRANGE, ORBIT, a0, [0, 0, 0], t)
    assert non.success
    return np.max(np.abs(lin.alpha_rad - non.alpha_rad))


def test_nonlinear_matches_linear_to_second_order_in_the_angles():
    d1, d2 = _max_difference(0.1), _max_difference(0.05)
    assert d1 < 0.02 * np.radians(0.1)  # a second-order effect: ~1 % of the amplitude here
    assert d1 / d2 == pytest.approx(4.0, rel=0.1)


@pytest.mark.parametrize("moments", [PITCH_UNSTABLE, ROLL_YAW_UNSTABLE])
def test_both_models_diverge_in_an_unstable_region(moments):
    t = sample_times(3 * ORBIT.period_s, 301)
    a0 = np.radians([0.1, 0.1, 0.1])
    lin = simulate_linear(moments, ORBIT, a0, [0, 0, 0], t)
    non = simulate_nonlinear(moments, ORBIT, a0, [0, 0, 0], t)
    assert np.max(np.abs(lin.alpha_rad)) > 20 * np.radians(0.1)
    assert np.max(np.abs(non.alpha_rad)) > 20 * np.radians(0.1)


def test_stable_region_stays_bounded_in_both_models():
    t = sample_times(5 * ORBIT.period_s, 501)
    a0 = np.radians([0.1, 0.1, 0.1])
    for h in (simulate_linear(LAGRANGE, ORBIT, a0, [0, 0, 0], t),
              simulate_nonlinear(LAGRANGE, ORBIT, a0, [0, 0, 0], t)):
        assert np.max(np.abs(h.alpha_rad)) < 3 * np.radians(0.1)


def test_scipy_reference_conserves_the_jacobi_integral():
    t = sample_times(10 * ORBIT.period_s, 1001)
    h = simulate_nonlinear_scipy(LAGRANGE, ORBIT, np.radians([10, 10, 10]), [0, 0, 0], t, rtol=1e-12)
    assert h.success
    assert h.diagnostics["jacobi_relative_drift"] < 1e-10


def test_torque_free_nonlinear_conserves_inertial_angular_momentum_magnitude_and_energy():
    t = sample_times(2 * ORBIT.period_s, 201)
    h = simulate_nonlinear_scipy(LAGRANGE, ORBIT, np.radians([20, -10, 30]), [1e-3, -2e-3, 5e-4], t,
                                 torque="none", rtol=1e-12)
    i = np.array(LAGRANGE)
    hmag = np.linalg.norm(i * h.omega_rad_s, axis=1)
    energy = 0.5 * np.sum(i * h.omega_rad_s**2, axis=1)
    np.testing.assert_allclose(hmag, hmag[0], rtol=1e-10)
    np.testing.assert_allclose(energy, energy[0], rtol=1e-10)
    assert h.jacobi_j is None


@pytest.mark.parametrize(
    "duration, samples, message",
    [
        (0.0, 10, "duration .* must be positive, found 0"),
        (-5.0, 10, "duration .* must be positive, found -5"),
        (100.0, 1, "samples must be an integer >= 2"),
        (100.0, 2.5, "samples must be an integer >= 2"),
    ],
)
def test_bad_durations(duration, samples, message):
    with pytest.raises(DurationError, match=message):
        sample_times(duration, samples)


def test_bad_sample_times_and_models():
    with pytest.raises(DurationError, match="must start at 0 s"):
        simulate_linear(LAGRANGE, ORBIT, [0, 0, 0], [0, 0, 0], [1.0, 2.0])
    with pytest.raises(DurationError, match="strictly increasing"):
        simulate_linear(LAGRANGE, ORBIT, [0, 0, 0], [0, 0, 0], [0.0, 2.0, 1.0])
    with pytest.raises(InputError, match="torque must be one of gravity_gradient, none"):
        simulate_linear(LAGRANGE, ORBIT, [0, 0, 0], [0, 0, 0], [0.0, 1.0], torque="drag")
    with pytest.raises(InputError, match="linear model is for circular orbits"):
        simulate_linear(LAGRANGE, eccentric_orbit(eccentricity=0.1, perigee_altitude_m=500e3), [0, 0, 0], [0, 0, 0],
                        [0.0, 1.0])
    with pytest.raises(InputError, match=r"initial alpha \(rad\) must have shape \(3,\)"):
        simulate_linear(LAGRANGE, ORBIT, [0, 0], [0, 0, 0], [0.0, 1.0])


# --- wheel, damper and disturbances (issues 15, 16) ---------------------------------------------

def _forced_reference(a, b, harmonics, x0, t):
    """x' = A x + B u(t) integrated by DOP853 at tight tolerances: a second method for the exosystem."""
    def u(tt):
        out = np.zeros(3)
        for k, (c, s) in harmonics.items():
            out += c * np.cos(k * N * tt) + s * np.sin(k * N * tt)
        return out
    sol = solve_ivp(lambda tt, x: a @ x + b @ u(tt), (0, t[-1]), x0, t_eval=t, rtol=1e-12, atol=1e-15,
                    method="DOP853")
    return sol.y.T


def test_no_wheel_damper_or_disturbance_is_the_rigid_body_bit_for_bit():
    from core.simulation.linear import _propagate_exact

    t = sample_times(2 * ORBIT.period_s, 201)
    a0, ad0 = np.radians([1.0, -2.0, 0.5]), np.array([1e-5, -2e-5, 3e-5])
    h = simulate_linear(LAGRANGE, ORBIT, a0, ad0, t, wheel_momentum_n_m_s=[0.0, 0.0, 0.0], damper=None,
                        disturbances=())
    x = _propagate_exact(state_matrix(LAGRANGE, N), np.concatenate([a0, ad0]), t)
    assert np.array_equal(h.alpha_rad, x[:, :3]) and np.array_equal(h.alpha_dot_rad_s, x[:, 3:])
    assert h.diagnostics == {"method": "matrix exponential", "model": "gravity_gradient"}


@pytest.mark.parametrize("damper", [None, "rate", "spherical"])
def test_the_forced_gyrostat_response_matches_a_numerical_integration(damper):
    from core.disturbances.models import constant_torque, harmonic_torque
    from core.gyrostat.model import RateDamper, SphericalDamper, gyrostat_state_matrix, torque_input_matrix
    from core.simulation.linear import forcing_harmonics

    d = {None: None, "rate": RateDamper((0.05, 0.08, 0.1)), "spherical": SphericalDamper(5.0, 0.02)}[damper]
    wheel = [0.0, 0.0, 0.03]
    dist = [constant_torque([1e-7, -2e-7, 5e-8]), harmonic_torque(2, [0.0, 1e-7, 0.0], [3e-8, 0.0, -1e-7]),
            harmonic_torque(1, [2e-8, 0.0, 0.0], [0.0, 0.0, 4e-8], frame="lvlh")]
    t = sample_times(3 * ORBIT.period_s, 301)
    a0, ad0 = np.radians([0.5, -0.3, 0.2]), np.array([1e-5, 0.0, -1e-5])
    h = simulate_linear(LAGRANGE, ORBIT, a0, ad0, t, wheel_momentum_n_m_s=wheel, damper=d, disturbances=dist)
    a = gyrostat_state_matrix(LAGRANGE, N, wheel, d)
    x0 = np.concatenate([a0, ad0, np.zeros(a.shape[0] - 6)])
    ref = _forced_reference(a, torque_input_matrix(np.array(LAGRANGE), d), forcing_harmonics(dist, ORBIT), x0, t)
    # expm vs DOP853 at rtol 1e-12 over 3 orbits: the integrator's error, ~1e-11 of the angles (rad)
    np.testing.assert_allclose(h.alpha_rad, ref[:, :3], rtol=0, atol=1e-11)
    np.testing.assert_allclose(h.alpha_dot_rad_s, ref[:, 3:6], rtol=0, atol=1e-11 * N)
    # the torque column includes the disturbances: GG (linearised) + the forcing
    from core.attitude.gravity_gradient import gg_torque_linearised
    forcing = h.torque_n_m - gg_torque_linearised(np.array(LAGRANGE), h.alpha_rad, N)
    np.testing.assert_allclose(forcing[0], [1e-7 + 2e-8, -2e-7 + 1e-7, 5e-8], rtol=1e-12, atol=0)


def test_a_damped_constant_torque_settles_to_the_pointing_budgets_static_angles():
    from core.disturbances.models import constant_torque
    from core.gyrostat.model import RateDamper
    from core.pointing.budget import pointing_budget

    d = RateDamper((0.05, 0.05, 0.05))
    torque = [1e-7, 0.0, 1e-7]
    t = sample_times(80 * ORBIT.period_s, 801)  # ~10 settling times (8 orbits each to 1 %)
    h = simulate_linear(LAGRANGE, ORBIT, [0, 0, 0], [0, 0, 0], t, damper=d, disturbances=[constant_torque(torque)])
    budget = pointing_budget(LAGRANGE, ORBIT, [constant_torque(torque)])
    # after ~10 settling times the transient is below 1e-20 of the start: rounding of expm (~1e-15 rad)
    np.testing.assert_allclose(h.alpha_rad[-1], budget.total.static_rad, rtol=1e-9, atol=1e-15)
    assert h.alpha_rad[-1][2] == pytest.approx(1e-7 / (3 * N**2 * (LAGRANGE[1] - LAGRANGE[0])), rel=1e-9)


def test_the_linear_model_refuses_a_transverse_wheel_and_torque_none_with_a_damper():
    from core.gyrostat.model import RateDamper, WheelNotAlongPitchError

    with pytest.raises(WheelNotAlongPitchError, match=r"expected wheel_momentum_n_m_s = \[0, 0, hz\]"):
        simulate_linear(LAGRANGE, ORBIT, [0, 0, 0], [0, 0, 0], [0.0, 1.0], wheel_momentum_n_m_s=[0.1, 0.0, 0.0])
    with pytest.raises(InputError, match="need torque gravity_gradient in the linear model, found none"):
        simulate_linear(LAGRANGE, ORBIT, [0, 0, 0], [0, 0, 0], [0.0, 1.0], torque="none",
                        damper=RateDamper((1.0, 1.0, 1.0)))
