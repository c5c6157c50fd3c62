"""core.gyrostat.model's nonlinear reference model: Jacobi integral with wheel and dampers, damped decay."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from core.attitude.frames import dcm_from_quaternion, quaternion_from_dcm
from core.gyrostat.model import gyrostat_state_matrix, rate_damper, spherical_damper
from tests.reference.gyrostat import body_rates, jacobi_integral, jacobi_rate, rhs, rhs_quaternion

from .test_gyrostat import LAGRANGE, N

WHEEL = np.array([0.02, -0.03, 0.05])  # any vector: the nonlinear model takes it
DAMPERS = [None, rate_damper([0.1, 0.2, 0.3]), spherical_damper(5.0, 0.3)]
IDS = ["no damper", "rate", "spherical"]
POWER_SCALE = N**3 * float(np.max(LAGRANGE))
"""Power (W) of the motion at rates of order n: the unit dJ/dt is compared in."""


def _state(rng, damper):
    k = 9 if damper is not None and damper.kind == "spherical" else 6
    return np.concatenate([rng.normal(size=3) * 0.3, rng.normal(size=k - 3) * 0.3 * N])


@pytest.mark.parametrize("damper", DAMPERS, ids=IDS)
def test_jacobi_rate_is_the_derivative_of_the_jacobi_integral_along_the_rhs(damper):
    """dJ/dt along the flow (a central difference of J along rhs) = -w_r.D w_r, -c |s|^2 or 0: a check of
    the whole nonlinear RHS (wheel, GG, damper, kinematics) against the energy balance, at random states
    up to 0.3 rad from LVLH. Tolerance 1e-9 of n^3 max I: the Richardson-extrapolated difference
    (step 1e-3 of the fastest time scale, 1/n or Jd/c) has truncation error ~1e-12 of it."""
    rng = np.random.default_rng(7)
    fastest = N if damper is None or damper.kind == "rate" else max(N, damper.coefficient_n_m_s / damper.inertia_kg_m2)

    def along(y, f, dt):
        return (jacobi_integral(y + dt * f, LAGRANGE, N, WHEEL, damper)
                - jacobi_integral(y - dt * f, LAGRANGE, N, WHEEL, damper)) / (2 * dt)

    for _ in range(20):
        y = _state(rng, damper)
        f = rhs(0.0, y, LAGRANGE, N, WHEEL, damper)
        dt = 1e-3 / fastest
        dj = (4.0 * along(y, f, dt) - along(y, f, 2.0 * dt)) / 3.0
        assert abs(dj - jacobi_rate(y, LAGRANGE, N, damper)) <= 1e-9 * POWER_SCALE
        assert jacobi_rate(y, LAGRANGE, N, damper) <= 0.0


def test_check_can_fail_a_wrong_wheel_term_breaks_the_energy_balance():
    rng = np.random.default_rng(3)
    y = _state(rng, None)
    f = rhs(0.0, y, LAGRANGE, N, -WHEEL)  # the flow of another wheel
    dt = 1e-4 / N
    dj = (jacobi_integral(y + dt * f, LAGRANGE, N, WHEEL) - jacobi_integral(y - dt * f, LAGRANGE, N, WHEEL)) / (2 * dt)
    assert abs(dj) > 1e-4 * POWER_SCALE


@pytest.mark.slow
@pytest.mark.parametrize("damper", DAMPERS, ids=IDS)
def test_jacobi_integral_is_conserved_or_decreases_monotonically(damper):
    """10 orbits from a 10 deg tip-off with a skewed wheel (scipy DOP853, rtol 1e-11): without a damper
    |J - J0| <= 1e-8 of |J0| (integration error); with one, J never rises by more than that."""
    y0 = np.zeros(9 if damper is not None and damper.kind == "spherical" else 6)
    y0[:3] = np.radians([10.0, -5.0, 8.0])
    t = np.linspace(0.0, 10 * 2 * np.pi / N, 2001)
    sol = solve_ivp(rhs, (t[0], t[-1]), y0, t_eval=t, args=(LAGRANGE, N, WHEEL, damper), method="DOP853",
                    rtol=1e-11, atol=1e-14)
    assert sol.success
    j = np.array([jacobi_integral(y, LAGRANGE, N, WHEEL, damper) for y in sol.y.T])
    scale = abs(j[0])
    if damper is None:
        assert np.max(np.abs(j - j[0])) <= 1e-8 * scale
    else:
        assert np.max(np.diff(j)) <= 1e-8 * scale
        assert j[-1] < j[0] - 1e-3 * scale  # and it really decreases


@pytest.mark.slow
@pytest.mark.parametrize("damper", [rate_damper([0.002, 0.004, 0.003]), spherical_damper(5.0, 0.002)],
                         ids=["rate", "spherical"])
def test_weakly_damped_mode_decays_at_its_eigenvalue_real_part(damper):
    """Start on the slowest mode (real part of its eigenvector, 1e-3 rad), integrate the nonlinear
    model, project the state on the mode's left eigenvector: its log-modulus falls at Re lambda.
    Amplitude 1e-3 rad: nonlinear corrections to the rate ~1e-3 relative; we allow 1 %."""
    wheel = np.array([0.0, 0.0, 0.05])
    a = gyrostat_state_matrix(LAGRANGE, N, wheel, damper)
    w, vr = np.linalg.eig(a)
    j = int(np.argmax(w.real + np.where(w.imag >= 0, 0.0, -np.inf)))  # slowest, Im >= 0
    lam = w[j]
    wl = np.linalg.inv(vr)[j]  # left eigenvector row: wl @ x picks mode j
    scale = np.ones(a.shape[0])
    scale[3:] = N
    v = vr[:, j].real
    y0 = 1e-3 * v / np.max(np.abs(v / scale))
    t_end = 2.0 / -lam.real  # two time constants
    t = np.linspace(0.0, t_end, 401)
    sol = solve_ivp(rhs, (0.0, t_end), y0, t_eval=t, args=(LAGRANGE, N, wheel, damper), method="DOP853",
                    rtol=1e-11, atol=1e-16)
    z = wl @ sol.y
    slope = np.polyfit(t, np.log(np.abs(z)), 1)[0]
    assert slope == pytest.approx(lam.real, rel=0.01)


@pytest.mark.parametrize("damper", DAMPERS, ids=IDS)
def test_quaternion_form_follows_the_euler_angle_form(damper):
    """Both reference RHS integrated for one orbit from the same 20 deg tip-off: the attitude matrices
    and body rates agree to 1e-8 (each integrated at rtol 1e-11; the difference is integration error)."""
    alpha0 = np.radians([20.0, -10.0, 15.0])
    ad0 = np.array([0.2, -0.1, 0.3]) * N
    extra = np.array([0.1, 0.0, -0.2]) * N if damper is not None and damper.kind == "spherical" else np.zeros(0)
    omega0, _, a0 = body_rates(alpha0, ad0, N)
    t_end = 2 * np.pi / N
    kw = {"method": "DOP853", "rtol": 1e-11, "atol": 1e-14}
    e = solve_ivp(rhs, (0, t_end), np.concatenate([alpha0, ad0, extra]), args=(LAGRANGE, N, WHEEL, damper), **kw)
    q = solve_ivp(rhs_quaternion, (0, t_end), np.concatenate([quaternion_from_dcm(a0), omega0, extra]),
                  args=(LAGRANGE, N, WHEEL, damper), **kw)
    omega_e, _, a_e = body_rates(e.y[0:3, -1], e.y[3:6, -1], N)
    np.testing.assert_allclose(dcm_from_quaternion(q.y[0:4, -1]), a_e, rtol=0, atol=1e-8)
    np.testing.assert_allclose(q.y[4:7, -1], omega_e, rtol=0, atol=1e-8 * N)
    if extra.size:
        np.testing.assert_allclose(q.y[7:10, -1], e.y[6:9, -1], rtol=0, atol=1e-8 * N)
