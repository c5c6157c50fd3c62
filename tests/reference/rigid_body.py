"""The rigid body's nonlinear dynamics with scipy's solve_ivp: the reference the compiled simulator is checked with.

The service's nonlinear simulator is core.simulation.nonlinear.simulate_nonlinear (compiled DOP853); this one
(solve_ivp on a right-hand side written apart from the kernel, numpy post-processing in
:func:`history_from_states`) is the independent integrator the tests compare it with, and the baseline of
benchmarks/simulate.py.

Nonlinear model (no small-angle assumption): Euler's equations I w' + w x I w = M with the first-order GG torque
M = 3 mu / r^3 c x (I c), attitude of body relative to LVLH as a scalar-first quaternion q
(A_B/LVLH = dcm_from_quaternion(q)), kinematics q' = 1/2 q (x) [0, w - nu' o], with o = A_B/LVLH [0, 0, 1]^T the
orbit normal in body axes and nu' the rate of LVLH (n on a circular orbit). It is integrated in tau = n t with
w / n so one tolerance means the same for attitude and rate.
"""

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy.integrate import solve_ivp

from core._types import FloatArray, Real
from core._validate import positive_float
from core.attitude.frames import dcm_from_quaternion, euler_123_from_dcm, euler_123_singular, euler_rates_from_omega
from core.attitude.gravity_gradient import gg_torque
from core.body.inertia import principal_moments
from core.errors import InputError
from core.orbit import Orbit, radius_at, true_anomaly_at, true_anomaly_rate
from core.simulation.inputs import DEFAULT_RTOL, check_times, check_torque, initial_state, jacobi_relative_drift
from core.simulation.results import TimeHistory


def jacobi_integral(moments: npt.ArrayLike, q: npt.ArrayLike, omega_rad_s: FloatArray, n_rad_s: float) -> FloatArray:
    """Jacobi integral (J) on a circular orbit, per sample (docs/physics.md#jacobi-integral):

    J = 1/2 w_r.I w_r + 3/2 n^2 c.I c - 1/2 n^2 o.I o, w_r = omega - n o.
    """
    i = np.asarray(moments, dtype=float)
    a = dcm_from_quaternion(q)
    c, o = a[..., :, 0], a[..., :, 2]
    wr = omega_rad_s - n_rad_s * o
    return (0.5 * np.sum(i * wr * wr, -1) + 1.5 * n_rad_s**2 * np.sum(i * c * c, -1)
            - 0.5 * n_rad_s**2 * np.sum(i * o * o, -1))


def rhs(moments: FloatArray, gg_scale: float) -> Callable[[float, list[float]], list[float]]:
    """dy/dtau for solve_ivp, y = [q0..q3, w/n] (tau = n t), in plain Python floats.

    Written from the equations (docs/physics.md#dynamics), on purpose apart from the compiled
    kernel (core.integrators.kernels.rhs): the reference method checks the compiled simulator's
    equations as well as its integrator, and plain floats are the fastest form for solve_ivp
    (the baseline of benchmarks/simulate.py). gg_scale is 1 with gravity gradient, 0 without.
    """
    ix, iy, iz = (float(v) for v in moments)
    kx_, ky_, kz_ = (iy - iz) / ix, (iz - ix) / iy, (ix - iy) / iz
    g = 3.0 * gg_scale

    def f(_tau: float, y: list[float]) -> list[float]:
        q0, q1, q2, q3, w1, w2, w3 = y
        # c = A e1, o = A e3: the radial direction and the orbit normal in body axes
        c1 = q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3
        c2 = 2.0 * (q1 * q2 - q0 * q3)
        c3 = 2.0 * (q1 * q3 + q0 * q2)
        o1 = 2.0 * (q1 * q3 - q0 * q2)
        o2 = 2.0 * (q2 * q3 + q0 * q1)
        o3 = q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3
        # Euler's equations with M = 3 n^2 c x (I c), divided by n^2 I_i
        dw1 = kx_ * w2 * w3 - g * kx_ * c2 * c3
        dw2 = ky_ * w1 * w3 - g * ky_ * c1 * c3
        dw3 = kz_ * w1 * w2 - g * kz_ * c1 * c2
        r1, r2, r3 = w1 - o1, w2 - o2, w3 - o3  # the rate relative to LVLH drives the quaternion
        return [
            0.5 * (-q1 * r1 - q2 * r2 - q3 * r3),
            0.5 * (q0 * r1 + q2 * r3 - q3 * r2),
            0.5 * (q0 * r2 + q3 * r1 - q1 * r3),
            0.5 * (q0 * r3 + q1 * r2 - q2 * r1),
            dw1, dw2, dw3,
        ]

    return f


def history_from_states(moments: npt.ArrayLike, orbit: Orbit, t: FloatArray, y: FloatArray, torque: str, success: bool,
                        status: int, message: str, diagnostics: Mapping[str, Any]) -> TimeHistory:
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
    lvlh_rate: Real
    radius: Real
    if orbit.is_circular:
        lvlh_rate, radius = n, orbit.semi_major_axis_m
    else:
        nu = true_anomaly_at(orbit, t)
        lvlh_rate, radius = np.asarray(true_anomaly_rate(orbit, nu))[:, None], radius_at(orbit, nu)
    alpha_dot = euler_rates_from_omega(alpha, omega, lvlh_rate, strict=False)
    tq = gg_torque(m, dcm[:, :, 0], orbit.mu_m3_s2, radius)
    if torque == "none":
        tq = np.zeros_like(tq)
    conserved = orbit.is_circular and torque == "gravity_gradient"
    jac = jacobi_integral(m, q, omega, n) if conserved else None
    diagnostics = dict(diagnostics)
    diagnostics["jacobi_relative_drift"] = jacobi_relative_drift(jac) if jac is not None else None
    diagnostics["euler_singular_samples"] = int(np.count_nonzero(euler_123_singular(dcm)))
    diagnostics["quaternion_norm_error"] = float(np.max(np.abs(q_norm - 1.0)))
    return TimeHistory(
        success=success, status=status, message=message, model="nonlinear", torque=torque,
        time_s=t, alpha_rad=alpha, alpha_dot_rad_s=alpha_dot, omega_rad_s=omega, torque_n_m=tq,
        jacobi_j=jac, quaternion=q, diagnostics=diagnostics,
    )


def simulate_nonlinear_scipy(moments: npt.ArrayLike, orbit: Orbit, alpha0: npt.ArrayLike, alpha_dot0: npt.ArrayLike,
                             t_s: npt.ArrayLike, torque: str = "gravity_gradient", rtol: float = DEFAULT_RTOL,
                             atol: float | None = None, method: str = "DOP853") -> TimeHistory:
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
    y0 = initial_state(orbit, alpha0, alpha_dot0)
    f = rhs(m, 1.0 if torque == "gravity_gradient" else 0.0)
    tau = t * n
    sol = solve_ivp(f, (0.0, tau[-1]), y0, method=method, t_eval=tau, rtol=rtol, atol=atol)
    y = sol.y.T
    ok = bool(sol.success) and y.shape[0] == t.size
    return history_from_states(
        m, orbit, t[: y.shape[0]], y, torque, ok, 0 if ok else -1, str(sol.message),
        {"method": f"scipy solve_ivp {method}", "rtol": rtol, "atol": atol, "nfev": int(sol.nfev)},
    )
