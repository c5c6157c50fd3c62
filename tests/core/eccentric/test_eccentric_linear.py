"""Linearised motion about the periodic pitch libration (core.eccentric.linear).

The linear model is checked against the two things it approximates: the exact linear model of the
circular orbit (core.simulation.linear.simulate_linear, matrix exponential) at e = 0, and the full nonlinear
simulator (core.simulation.nonlinear) on an eccentric orbit, which it must match to second order in the
deviation from the periodic solution.
"""

import math

import numpy as np
import pytest

from core.body.inertia import moments_from_k
from core.eccentric import chart as ec
from core.eccentric import pitch as ep
from core.eccentric.linear import (
    linear_model_eccentric,
    simulate_linear_eccentric,
    state_matrix,
)
from core.errors import InputError
from core.orbit import eccentric_orbit, true_anomaly_at, true_anomaly_rate
from core.simulation.linear import simulate_linear
from core.simulation.nonlinear import simulate_nonlinear

DETUNED = np.array([100.0, 300.0, 350.0])
"""Lagrange region, Kz = 4/7 (3 Kz - 1 = 5/7), Kx = 0.5, Ky = 5/6: stable on the e = 0.05 orbit."""
E = 0.05


@pytest.fixture(scope="module", autouse=True)
def _compiled():
    ec.warm_up()


def _orbit(e=E):
    return eccentric_orbit(eccentricity=e, perigee_altitude_m=500e3)


def test_state_matrix_is_periodic_and_has_the_liouville_trace():
    r = ep.periodic_pitch_for_moments(DETUNED, E, three_axis=True)
    nu = np.linspace(0.0, 2 * math.pi, 7)
    al, ap = ep.pitch_solution(r.kz, E, r.alpha_dot0, nu)
    a = state_matrix(r.kx, r.ky, r.kz, E, nu, al, ap)
    np.testing.assert_allclose(a[-1], a[0], atol=1e-10)
    np.testing.assert_allclose(np.trace(a, axis1=1, axis2=2), 6 * E * np.sin(nu) / (1 + E * np.cos(nu)), atol=1e-14)


def test_circular_orbit_matches_the_exact_linear_model():
    """e = 0: the reference is alpha = 0 and the model is core.linear.rigid_body's; the histories agree to
    1e-10 rad (DOP853 at 1e-13 against the matrix exponential)."""
    from core.orbit import circular_orbit

    orbit = circular_orbit(altitude_m=500e3)
    t = np.linspace(0.0, 3 * orbit.period_s, 301)
    a0, ad0 = np.radians([1.0, -2.0, 3.0]), np.array([1e-5, -2e-5, 3e-6])
    mine = simulate_linear_eccentric(DETUNED, orbit, a0, ad0, t)
    exact = simulate_linear(DETUNED, orbit, a0, ad0, t)
    np.testing.assert_allclose(mine.alpha_rad, exact.alpha_rad, atol=1e-10)
    n = orbit.mean_motion_rad_s
    np.testing.assert_allclose(mine.alpha_dot_rad_s / n, exact.alpha_dot_rad_s / n, atol=1e-10)
    np.testing.assert_allclose(mine.omega_rad_s / n, exact.omega_rad_s / n, atol=1e-10)
    scale = np.max(np.abs(exact.torque_n_m))
    np.testing.assert_allclose(mine.torque_n_m / scale, exact.torque_n_m / scale, atol=1e-9)


def test_linear_history_matches_the_nonlinear_simulation_to_second_order():
    """Deviation eps from the periodic solution (all three angles, 10 orbits): the linear-nonlinear
    difference shrinks 100-fold when eps shrinks 10-fold (second order), and is ~eps^2 in size."""
    orbit = _orbit()
    r = ep.periodic_pitch_for_moments(DETUNED, E, three_axis=True)
    assert r.stable
    rate0 = float(true_anomaly_rate(orbit, 0.0))
    t = np.linspace(0.0, 10 * orbit.period_s, 1001)
    errors = []
    for eps in (1e-4, 1e-5):
        a0 = np.array([eps, -eps, eps])
        ad0 = np.array([eps * rate0, 0.0, (r.alpha_dot0 - eps) * rate0])
        hn = simulate_nonlinear(DETUNED, orbit, a0, ad0, t)
        hl = simulate_linear_eccentric(DETUNED, orbit, a0, ad0, t)
        assert hn.success and hl.success
        errors.append(max(np.max(np.abs(hn.alpha_rad - hl.alpha_rad)),
                          np.max(np.abs(hn.omega_rad_s - hl.omega_rad_s)) / rate0))
        assert np.max(np.abs(hn.alpha_rad[:, 0])) > 0.5 * eps  # the deviation is really there
    assert errors[0] <= 100 * 1e-4**2
    assert errors[1] <= errors[0] / 50.0


def test_zero_deviation_is_the_periodic_solution():
    orbit = _orbit()
    r = ep.periodic_pitch_for_moments(DETUNED, E)
    t = np.linspace(0.0, 3 * orbit.period_s, 301)
    rate0 = r.alpha_dot0 * true_anomaly_rate(orbit, 0.0)
    h = simulate_linear_eccentric(DETUNED, orbit, [0.0, 0.0, 0.0], [0.0, 0.0, rate0], t)
    nu = true_anomaly_at(orbit, t)
    al, _ = ep.pitch_solution(r.kz, E, r.alpha_dot0, nu)  # 3 orbits: the stable solution repeats
    assert np.max(np.abs(h.alpha_rad[:, 2] - al)) <= 1e-10
    assert np.all(h.alpha_rad[:, :2] == 0.0)


def test_roll_yaw_growth_in_a_nonlinear_simulation_matches_its_largest_multiplier():
    """Kz = 0.6, Kx = 0.3, e = 0.05: pitch stable, roll-yaw unstable (a resonance of the eccentric
    orbit; stable at e = 0). A 1e-8 roll offset on the periodic solution grows in the nonlinear
    simulator like the largest roll-yaw multiplier: over 30 orbits log-growth per orbit within 2 %."""
    kz, kx = 0.6, 0.3
    ky = float(ec.ky_from_kz_kx(kz, kx))
    moments = np.array([float(np.asarray(x)) for x in moments_from_k(kx, ky)]) * 100.0
    r = ep.periodic_pitch(kz, E, three_axis=(kx, ky))
    assert r.stable_pitch and not r.stable_roll_yaw
    lam = float(np.max(np.abs(r.multipliers_roll_yaw)))
    orbit = _orbit()
    rate0 = float(true_anomaly_rate(orbit, 0.0))
    t = orbit.period_s * np.arange(31.0)
    h = simulate_nonlinear(moments, orbit, [1e-8, 0.0, 0.0], [0.0, 0.0, r.alpha_dot0 * rate0], t)
    size = np.linalg.norm(h.alpha_rad[:, :2], axis=1) + np.linalg.norm(h.alpha_dot_rad_s[:, :2], axis=1) / rate0
    per_orbit = math.exp((math.log(size[30]) - math.log(size[10])) / 20.0)
    assert per_orbit == pytest.approx(lam, rel=0.02)
    assert size[30] < 1e-3  # still linear


def test_linear_model_samples_and_monodromy():
    lm = linear_model_eccentric(DETUNED, E, samples=9)
    assert lm.state_matrices.shape == (9, 6, 6)
    assert lm.monodromy.shape == (6, 6)
    assert abs(np.prod(lm.multipliers) - 1.0) <= 1e-9
    assert np.all(np.abs(np.abs(lm.multipliers) - 1.0) <= ep.MULTIPLIER_TOL)


def test_refusals_say_what_was_expected():
    orbit = _orbit()
    t = np.linspace(0.0, orbit.period_s, 11)
    with pytest.raises(InputError, match="expected torque gravity_gradient, found 'none'"):
        simulate_linear_eccentric(DETUNED, orbit, [0, 0, 0], [0, 0, 0], t, torque="none")
    resonant = np.array([200.0, 300.0, 300.0])  # Kz = 1/3
    with pytest.raises(InputError, match="no periodic pitch solution on the branch continued from the circular orbit"):
        simulate_linear_eccentric(resonant, orbit, [0, 0, 0], [0, 0, 0], t)


def test_nominal_reference_is_the_forced_libration_with_an_e_cubed_error():
    """About alpha = 0 with the eccentric forcing (small e): started on the periodic solution's initial
    state, the planar motion matches the nonlinear one up to the dropped O(alpha^3) terms (alpha ~ 2 e /
    (3 Kz - 1)): the error over 3 orbits shrinks ~8-fold (at least 6-fold) when e halves, and is within
    5 amplitude^3 (2.2 observed: the cubic's frequency shift accumulates over the orbits); roll and yaw
    stay 0."""
    errors = []
    for e in (0.02, 0.01):
        orbit = _orbit(e)
        r = ep.periodic_pitch_for_moments(DETUNED, e)
        t = np.linspace(0.0, 3 * orbit.period_s, 601)
        ad0 = [0.0, 0.0, r.alpha_dot0 * float(true_anomaly_rate(orbit, 0.0))]
        hl = simulate_linear_eccentric(DETUNED, orbit, [0.0, 0.0, 0.0], ad0, t, reference="nominal")
        hn = simulate_nonlinear(DETUNED, orbit, [0.0, 0.0, 0.0], ad0, t)
        assert np.all(hl.alpha_rad[:, :2] == 0.0)
        errors.append(float(np.max(np.abs(hl.alpha_rad[:, 2] - hn.alpha_rad[:, 2]))))
        assert errors[-1] <= 5.0 * r.amplitude_rad**3
    assert errors[1] <= errors[0] / 6.0


def test_nominal_state_matrix_and_forcing():
    """A(nu; 0, 0) carries the pitch coefficients -3 Kz / k and 2 e sin nu / k; b only forces d''."""
    from core.eccentric.linear import forcing

    kx, ky, kz, e, nu = 0.5, 5.0 / 6.0, 4.0 / 7.0, 0.1, 1.0
    a = state_matrix(kx, ky, kz, e, nu, 0.0, 0.0)
    k = 1 + e * math.cos(nu)
    assert a[5, 2] == pytest.approx(-3 * kz / k, rel=1e-15) and a[5, 5] == pytest.approx(2 * e * math.sin(nu) / k)
    np.testing.assert_array_equal(forcing(e, nu)[:5], 0.0)
    assert forcing(e, nu)[5] == pytest.approx(2 * e * math.sin(nu) / k, rel=1e-15)
