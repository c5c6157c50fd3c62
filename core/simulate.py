"""Time histories: exact solution of the linear model, and the full nonlinear dynamics.

Nonlinear model (no small-angle assumption): Euler's equations I w' + w x I w = M with the
first-order GG torque M = 3 mu / r^3 c x (I c), attitude of body relative to LVLH as a
scalar-first quaternion q (A_B/LVLH = dcm_from_quaternion(q)), kinematics
q' = 1/2 q (x) [0, w - nu' o], with o = A_B/LVLH [0, 0, 1]^T the orbit normal in body axes and
nu' the rate of LVLH (n on a circular orbit). It is integrated in tau = n t with w / n so one
tolerance means the same for attitude and rate.
"""

import numpy as np
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from ._validate import finite_array, positive_float
from .errors import DurationError, InputError
from .frames import (
    a_123,
    dcm_from_quaternion,
    euler_123_from_dcm,
    euler_123_singular,
    euler_rates_from_omega,
    omega_from_euler_rates,
    omega_linearised,
    quaternion_from_dcm,
)
from .gravity_gradient import gg_torque, gg_torque_linearised
from .inertia import principal_moments
from .linear import state_matrix
from .orbit import Orbit, radius_at, true_anomaly_at, true_anomaly_rate
from .results import TimeHistory

TORQUES = ("gravity_gradient", "none")
DEFAULT_RTOL = 3e-13
"""Default relative (and absolute, in tau units) tolerance of the nonlinear integration.

DOP853's global error grows about linearly with the tolerance. Over 100 orbits of the Lagrange
case (100, 200, 250) kg m^2, the worst regular motion tested (40 deg pitch libration) stays
within ~2e-9 rad of a 1e-13 reference at 3e-13 (8e-9 at 1e-12), a 4x margin on the 1e-8 rad
target, with Jacobi drift ~1e-11; the cost is ~15 % more steps than 1e-12 (steps ~ tol^-1/8)."""


def check_torque(torque):
    if torque not in TORQUES:
        raise InputError(f"torque must be one of {', '.join(TORQUES)}; found {torque!r}")
    return torque


def sample_times(duration_s, samples):
    """Evenly spaced sample times from 0 to duration_s inclusive (s)."""
    d = positive_float(duration_s, "duration (s)", DurationError)
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 2:
        raise DurationError(f"samples must be an integer >= 2 (t = 0 and the end), found {samples!r}")
    return np.linspace(0.0, d, int(samples))


def check_times(t_s):
    """Sample times: finite, strictly increasing, starting at 0 (s)."""
    t = finite_array(t_s, "sample times (s)", error=DurationError)
    if t.ndim != 1 or t.size < 2:
        raise DurationError(f"need at least 2 sample times, found {t.size}")
    if t[0] != 0.0:
        raise DurationError(f"sample times must start at 0 s, found {t[0]:g} s")
    if not np.all(np.diff(t) > 0):
        raise DurationError("sample times must be strictly increasing")
    return t


def _initial(alpha0, alpha_dot0):
    a0 = finite_array(alpha0, "initial alpha (rad)", shape=(3,))
    ad0 = finite_array(alpha_dot0, "initial alpha_dot (rad/s)", shape=(3,))
    return a0, ad0


ANCHOR_EVERY = 64
"""On an evenly spaced grid, an exact expm(A t) x0 is taken every ANCHOR_EVERY samples and
the samples between are stepped from it with powers of expm(A dt) (at most 63 products, so
rounding stays ~1e-15 relative); other grids take one matrix exponential per sample."""


def _propagate_exact(a, x0, t):
    """x(t_k) = expm(A t_k) x0 for every sample time, without accumulated error."""
    dt = t[1] - t[0]
    uniform = np.allclose(np.diff(t), dt, rtol=1e-9, atol=0.0)
    if not uniform or t.size <= ANCHOR_EVERY:
        return expm(a[None, :, :] * t[:, None, None]) @ x0
    anchors_t = t[::ANCHOR_EVERY]
    anchors = expm(a[None, :, :] * anchors_t[:, None, None]) @ x0  # (K, 6)
    step = expm(a * dt)
    powers = np.empty((ANCHOR_EVERY, 6, 6))
    powers[0] = np.eye(6)
    for i in range(1, ANCHOR_EVERY):
        powers[i] = step @ powers[i - 1]
    x = np.einsum("iab,kb->kia", powers, anchors).reshape(-1, 6)
    return x[: t.size]


def simulate_linear(moments, orbit: Orbit, alpha0, alpha_dot0, t_s, torque="gravity_gradient"):
    """Exact solution x(t) = expm(A t) x0 of the linear model at the sample times.

    Outputs use the linearised kinematics (omega) and linearised GG torque, consistent with
    the model. Only circular orbits have this linear model.
    """
    m = principal_moments(moments)
    check_torque(torque)
    if not orbit.is_circular:
        raise InputError(f"the linear model is for circular orbits: expected eccentricity 0, found {orbit.eccentricity:g}")
    t = check_times(t_s)
    a0, ad0 = _initial(alpha0, alpha_dot0)
    n = orbit.mean_motion_rad_s
    model = "gravity_gradient" if torque == "gravity_gradient" else "torque_free"
    a = state_matrix(m, n, model)
    x0 = np.concatenate([a0, ad0])
    x = _propagate_exact(a, x0, t)
    alpha, alpha_dot = x[:, :3], x[:, 3:]
    tq = gg_torque_linearised(m, alpha, n) if torque == "gravity_gradient" else np.zeros_like(alpha)
    return TimeHistory(
        success=True, status=0, message="exact solution of the linear model",
        model="linear", torque=torque, time_s=t, alpha_rad=alpha, alpha_dot_rad_s=alpha_dot,
        omega_rad_s=omega_linearised(alpha, alpha_dot, n), torque_n_m=tq,
        diagnostics={"method": "matrix exponential", "model": model},
    )


def jacobi_integral(moments, q, omega_rad_s, n_rad_s):
    """Jacobi integral (J) on a circular orbit, per sample (PHYSICS.md):

    J = 1/2 w_r.I w_r + 3/2 n^2 c.I c - 1/2 n^2 o.I o, w_r = omega - n o.
    """
    i = np.asarray(moments, dtype=float)
    a = dcm_from_quaternion(q)
    c, o = a[..., :, 0], a[..., :, 2]
    wr = omega_rad_s - n_rad_s * o
    return 0.5 * np.sum(i * wr * wr, -1) + 1.5 * n_rad_s**2 * np.sum(i * c * c, -1) - 0.5 * n_rad_s**2 * np.sum(i * o * o, -1)


def _rhs_plain(moments, gg_scale):
    """Right-hand side in plain Python floats (tau units): the fastest form for solve_ivp."""
    ix, iy, iz = (float(v) for v in moments)
    kx_, ky_, kz_ = (iy - iz) / ix, (iz - ix) / iy, (ix - iy) / iz
    g = 3.0 * gg_scale

    def f(_tau, y):
        q0, q1, q2, q3, w1, w2, w3 = y
        # c = A e1, o = A e3 (columns of dcm_from_quaternion)
        c1 = q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3
        c2 = 2.0 * (q1 * q2 - q0 * q3)
        c3 = 2.0 * (q1 * q3 + q0 * q2)
        o1 = 2.0 * (q1 * q3 - q0 * q2)
        o2 = 2.0 * (q2 * q3 + q0 * q1)
        o3 = q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3
        dw1 = kx_ * w2 * w3 - g * kx_ * c2 * c3
        dw2 = ky_ * w1 * w3 - g * ky_ * c1 * c3
        dw3 = kz_ * w1 * w2 - g * kz_ * c1 * c2
        r1, r2, r3 = w1 - o1, w2 - o2, w3 - o3
        return [
            0.5 * (-q1 * r1 - q2 * r2 - q3 * r3),
            0.5 * (q0 * r1 + q2 * r3 - q3 * r2),
            0.5 * (q0 * r2 + q3 * r1 - q1 * r3),
            0.5 * (q0 * r3 + q1 * r2 - q2 * r1),
            dw1, dw2, dw3,
        ]

    return f


def nonlinear_initial_state(moments, alpha0, alpha_dot0, n_rad_s):
    """[q0..q3, w/n] at t = 0 from 1-2-3 angles (rad) and their rates (rad/s)."""
    a0, ad0 = _initial(alpha0, alpha_dot0)
    q = quaternion_from_dcm(a_123(a0))
    w = omega_from_euler_rates(a0, ad0, n_rad_s) / n_rad_s
    return np.concatenate([q, w])


def history_from_states(moments, orbit: Orbit, t, y, torque, success, status, message, diagnostics):
    """Build a TimeHistory from integrated states y (N, 7) = [q, w / n], n the mean motion.

    On an eccentric orbit LVLH turns at nu'(t) (which enters alpha_dot), the GG torque uses the
    true radius r(t), and there is no Jacobi integral: jacobi_j and its drift are None.
    """
    m = np.asarray(moments, dtype=float)
    n = orbit.mean_motion_rad_s
    q_norm = np.linalg.norm(y[:, :4], axis=1)
    q = y[:, :4] / q_norm[:, None]
    omega = y[:, 4:] * n
    dcm = dcm_from_quaternion(q)
    alpha = euler_123_from_dcm(dcm)
    if orbit.is_circular:
        lvlh_rate, radius = n, orbit.semi_major_axis_m
    else:
        nu = true_anomaly_at(orbit, t)
        lvlh_rate, radius = true_anomaly_rate(orbit, nu)[:, None], radius_at(orbit, nu)
    alpha_dot = euler_rates_from_omega(alpha, omega, lvlh_rate, strict=False)
    tq = gg_torque(m, dcm[:, :, 0], orbit.mu_m3_s2, radius)
    if torque == "none":
        tq = np.zeros_like(tq)
    conserved = orbit.is_circular and torque == "gravity_gradient"
    jac = jacobi_integral(m, q, omega, n) if conserved else None
    diagnostics = dict(diagnostics)
    if conserved:
        j0 = jac[0]
        scale = max(abs(j0), float(np.max(np.abs(jac))), 1e-300)
        diagnostics["jacobi_relative_drift"] = float(np.max(np.abs(jac - j0)) / scale)
    else:
        diagnostics["jacobi_relative_drift"] = None
    diagnostics["euler_singular_samples"] = int(np.count_nonzero(euler_123_singular(dcm)))
    diagnostics["quaternion_norm_error"] = float(np.max(np.abs(q_norm - 1.0)))
    return TimeHistory(
        success=success, status=status, message=message, model="nonlinear", torque=torque,
        time_s=t, alpha_rad=alpha, alpha_dot_rad_s=alpha_dot, omega_rad_s=omega, torque_n_m=tq,
        jacobi_j=jac, quaternion=q, diagnostics=diagnostics,
    )


def simulate_nonlinear_scipy(moments, orbit: Orbit, alpha0, alpha_dot0, t_s, torque="gravity_gradient",
                             rtol=DEFAULT_RTOL, atol=None, method="DOP853"):
    """Nonlinear time history with scipy's solve_ivp (circular orbit): the reference method.

    Parameters
    ----------
    moments : (3,) Ix, Iy, Iz (kg m^2).  orbit : Orbit (circular).
    alpha0 : (3,) initial angles (rad).  alpha_dot0 : (3,) initial rates (rad/s).
    t_s : (N,) sample times from 0 (s).  rtol, atol : tolerances in tau = n t units.
    """
    m = principal_moments(moments)
    check_torque(torque)
    if not orbit.is_circular:
        raise InputError("simulate_nonlinear_scipy is for circular orbits; use simulate_nonlinear")
    t = check_times(t_s)
    rtol = positive_float(rtol, "rtol")
    atol = rtol if atol is None else positive_float(atol, "atol")
    n = orbit.mean_motion_rad_s
    y0 = nonlinear_initial_state(m, alpha0, alpha_dot0, n)
    f = _rhs_plain(m, 1.0 if torque == "gravity_gradient" else 0.0)
    tau = t * n
    sol = solve_ivp(f, (0.0, tau[-1]), y0, method=method, t_eval=tau, rtol=rtol, atol=atol)
    y = sol.y.T
    ok = bool(sol.success) and y.shape[0] == t.size
    return history_from_states(
        m, orbit, t[: y.shape[0]], y, torque, ok, 0 if ok else -1, str(sol.message),
        {"method": f"scipy solve_ivp {method}", "rtol": rtol, "atol": atol, "nfev": int(sol.nfev)},
    )


def simulate_nonlinear(moments, orbit: Orbit, alpha0, alpha_dot0, t_s, torque="gravity_gradient",
                       rtol=DEFAULT_RTOL):
    """Nonlinear time history (the service's default model), circular or eccentric orbit.

    Runs the compiled DOP853 of core.nonlinear.simulate_compiled (same parameters; rtol is also
    the absolute tolerance in tau = n t units). Integrator trouble comes back as success=False,
    status=-1 with the samples reached; counters are in diagnostics.
    """
    from .nonlinear import simulate_compiled  # deferred: core.nonlinear imports this module

    return simulate_compiled(moments, orbit, alpha0, alpha_dot0, t_s, torque=torque, rtol=rtol)
