"""Time histories: exact solution of the linear model, and a scipy reference of the nonlinear dynamics.

The service's nonlinear simulator is core.nonlinear.simulate_nonlinear (compiled DOP853); the
scipy version here (solve_ivp on the same right-hand side, numpy post-processing in
:func:`history_from_states`) is the independent integrator the tests compare it with.

Nonlinear model (no small-angle assumption): Euler's equations I w' + w x I w = M with the
first-order GG torque M = 3 mu / r^3 c x (I c), attitude of body relative to LVLH as a
scalar-first quaternion q (A_B/LVLH = dcm_from_quaternion(q)), kinematics
q' = 1/2 q (x) [0, w - nu' o], with o = A_B/LVLH [0, 0, 1]^T the orbit normal in body axes and
nu' the rate of LVLH (n on a circular orbit). It is integrated in tau = n t with w / n so one
tolerance means the same for attitude and rate.
"""

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from ._types import FloatArray, Real
from ._validate import positive_float
from .errors import InputError
from .frames import (
    dcm_from_quaternion,
    euler_123_from_dcm,
    euler_123_singular,
    euler_rates_from_omega,
    omega_linearised,
)
from .gravity_gradient import gg_torque, gg_torque_linearised
from .inertia import principal_moments
from .integrators.kernels import rhs as compiled_rhs
from .linear import state_matrix
from .orbit import Orbit, radius_at, true_anomaly_at, true_anomaly_rate
from .results import TimeHistory
from .simulation_inputs import (
    DEFAULT_RTOL,
    check_initial,
    check_times,
    check_torque,
    initial_state,
    integration_params,
    jacobi_relative_drift,
)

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


def simulate_linear(moments: npt.ArrayLike, orbit: Orbit, alpha0: npt.ArrayLike, alpha_dot0: npt.ArrayLike,
                    t_s: npt.ArrayLike, torque: str = "gravity_gradient") -> TimeHistory:
    """Exact solution x(t) = expm(A t) x0 of the linear model at the sample times.

    Outputs use the linearised kinematics (omega) and linearised GG torque, consistent with
    the model. Only circular orbits have this linear model.
    """
    m = principal_moments(moments)
    check_torque(torque)
    if not orbit.is_circular:
        raise InputError(
            f"the linear model is for circular orbits: expected eccentricity 0, found {orbit.eccentricity:g}")
    t = check_times(t_s)
    a0, ad0 = check_initial(alpha0, alpha_dot0)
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


def _rhs(params: FloatArray) -> Callable[[float, FloatArray], FloatArray]:
    """dy/dtau for solve_ivp: the compiled right-hand side of core.integrators.kernels (one formula)."""

    def f(tau: float, y: FloatArray) -> FloatArray:
        dy = np.empty(y.shape[0])
        compiled_rhs(tau, y, params, dy)
        return dy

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
        raise InputError("simulate_nonlinear_scipy is for circular orbits; use core.nonlinear.simulate_nonlinear")
    t = check_times(t_s)
    rtol = positive_float(rtol, "rtol")
    atol = rtol if atol is None else positive_float(atol, "atol")
    n = orbit.mean_motion_rad_s
    y0 = initial_state(orbit, alpha0, alpha_dot0)
    f = _rhs(integration_params(m, orbit, torque))
    tau = t * n
    sol = solve_ivp(f, (0.0, tau[-1]), y0, method=method, t_eval=tau, rtol=rtol, atol=atol)
    y = sol.y.T
    ok = bool(sol.success) and y.shape[0] == t.size
    return history_from_states(
        m, orbit, t[: y.shape[0]], y, torque, ok, 0 if ok else -1, str(sol.message),
        {"method": f"scipy solve_ivp {method}", "rtol": rtol, "atol": atol, "nfev": int(sol.nfev)},
    )
