"""The gyrostat's nonlinear right-hand sides and Jacobi integral in plain numpy: the reference model.

Model (core.gyrostat, docs/physics.md#a-gyrostat-pitch-wheel-and-dampers): a rigid body, a wheel of constant
stored momentum h (N m s, body axes) and optionally a rate or spherical damper, on a circular orbit. The
compiled kernels (core.integrators.kernels) integrate the same equations; the tests compare them with these.
"""

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from core.attitude.frames import a_123, dcm_from_quaternion, euler_rate_matrix_123, quaternion_multiply
from core.attitude.gravity_gradient import gg_torque
from core.gyrostat.inputs import RateDamper, SphericalDamper


def body_rates(alpha: npt.ArrayLike, alpha_dot: np.ndarray,
               n_rad_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(omega, omega_rel, A) at 1-2-3 angles alpha (rad) and rates alpha_dot (rad/s)."""
    a = a_123(alpha)
    w_rel = euler_rate_matrix_123(alpha) @ alpha_dot
    return w_rel + n_rad_s * a[:, 2], w_rel, a


def body_acceleration(moments: npt.ArrayLike, n_rad_s: float, wheel: npt.ArrayLike, damper: object, a: np.ndarray,
                      omega: np.ndarray, omega_rel: np.ndarray, s: Any) -> np.ndarray:
    """omega' (rad/s^2) from Euler's equations with wheel, GG torque and damper torque.

    GG torque: core.gravity_gradient.gg_torque with mu / R^3 = n^2 (mu = n^2, R = 1).
    """
    i = np.asarray(moments, dtype=float)
    torque = gg_torque(i, a[:, 0], n_rad_s**2, 1.0)
    if isinstance(damper, RateDamper):
        torque = torque - np.asarray(damper.coefficients_n_m_s) * omega_rel
    elif isinstance(damper, SphericalDamper):
        torque = torque + damper.coefficient_n_m_s * s
    return (torque - np.cross(omega, i * omega + wheel)) / i


def rhs(t: float, y: np.ndarray, moments: npt.ArrayLike, n_rad_s: float, wheel_momentum_n_m_s: npt.ArrayLike,
        damper: Any = None) -> np.ndarray:
    """Nonlinear right-hand side in the linear model's states (reference model, plain numpy).

    y = [alpha (rad), alpha' (rad/s)] (+ [s (rad/s)] for the spherical damper); circular orbit.
    omega = B(alpha) alpha' + n A(alpha) e3, so
        alpha'' = B^-1 (omega' - B' alpha' - n d(A e3)/dt),  d(A e3)/dt = -omega_rel x (A e3)
    (A_B/LVLH' = -[omega_rel x] A_B/LVLH), omega' from :func:`body_acceleration`, and for the
    sphere s' = -(c / Jd) s - omega x s - omega'. Any wheel vector; singular at alpha_y = +-90 deg.
    Inputs are not validated here (hot loop); pass validated moments, wheel (3,) and damper.
    """
    alpha, ad = y[0:3], y[3:6]
    s = y[6:9] if isinstance(damper, SphericalDamper) else None
    omega, w_rel, a = body_rates(alpha, ad, n_rad_s)
    wdot = body_acceleration(moments, n_rad_s, wheel_momentum_n_m_s, damper, a, omega, w_rel, s)
    sy, cy = math.sin(alpha[1]), math.cos(alpha[1])
    sz, cz = math.sin(alpha[2]), math.cos(alpha[2])
    ayd, azd = ad[1], ad[2]
    bdot = np.array([
        [-sy * cz * ayd - cy * sz * azd, cz * azd, 0.0],
        [sy * sz * ayd - cy * cz * azd, -sz * azd, 0.0],
        [cy * ayd, 0.0, 0.0],
    ])
    o = a[:, 2]
    add = np.linalg.solve(euler_rate_matrix_123(alpha), wdot - bdot @ ad + n_rad_s * np.cross(w_rel, o))
    if s is None:
        return np.concatenate([ad, add])
    c, jd = damper.coefficient_n_m_s, damper.inertia_kg_m2
    sdot = -(c / jd) * s - np.cross(omega, s) - wdot
    return np.concatenate([ad, add, sdot])


def rhs_quaternion(t: float, y: np.ndarray, moments: npt.ArrayLike, n_rad_s: float, wheel_momentum_n_m_s: npt.ArrayLike,
                   damper: Any = None) -> np.ndarray:
    """The same dynamics as :func:`rhs` in non-singular states (the layout of the compiled kernels).

    y = [q (4), omega (3)] (+ [s (3)] for the sphere): q the scalar-first quaternion of A_B/LVLH
    (core.frames), omega the inertial rate in body axes (rad/s). Kinematics
    q' = 1/2 q (x) [0, omega_rel] with omega_rel = omega - n A e3 (core.frames' convention);
    omega' from :func:`body_acceleration`, s' as in :func:`rhs`. Valid at any attitude.
    """
    q, omega = y[0:4], y[4:7]
    s = y[7:10] if isinstance(damper, SphericalDamper) else None
    a = dcm_from_quaternion(q)
    w_rel = omega - n_rad_s * a[:, 2]
    wdot = body_acceleration(moments, n_rad_s, wheel_momentum_n_m_s, damper, a, omega, w_rel, s)
    qdot = 0.5 * quaternion_multiply(q, np.concatenate([[0.0], w_rel]))
    if s is None:
        return np.concatenate([qdot, wdot])
    c, jd = damper.coefficient_n_m_s, damper.inertia_kg_m2
    return np.concatenate([qdot, wdot, -(c / jd) * s - np.cross(omega, s) - wdot])


def jacobi_integral(y: np.ndarray, moments: npt.ArrayLike, n_rad_s: float, wheel_momentum_n_m_s: npt.ArrayLike,
                    damper: Any = None) -> float:
    """Jacobi integral (J) of the gyrostat with its damper, at state y of :func:`rhs` (circular orbit).

        J = 1/2 w_r.I w_r + 3/2 n^2 c.I c - 1/2 n^2 o.I o - n h.o  [+ 1/2 Jd |omega_d - n o|^2]

    (w_r = omega - n o the rate relative to LVLH, c and o the radial and orbit-normal directions in
    body axes). The wheel's term -n h.o is T0's share of the stored momentum (L = T - V with
    T = 1/2 w.I w + w.h, w = w_r + n o). The sphere adds its kinetic energy relative to LVLH (its
    inertia is isotropic, so its T0 is a constant, left out). Along the motion
        dJ/dt = -w_r.D w_r (rate damper)  or  -c |omega_d - omega|^2 (sphere),
    so J is conserved without a damper and never increases with one. It is the numpy reference
    for the compiled kernel's Jacobi integral (core.integrators.kernels.jacobi_over_n2 has no wheel).
    """
    i = np.asarray(moments, dtype=float)
    h = np.asarray(wheel_momentum_n_m_s, dtype=float)
    n = float(n_rad_s)
    omega, w_rel, a = body_rates(y[0:3], y[3:6], n)
    c, o = a[:, 0], a[:, 2]
    j = 0.5 * w_rel @ (i * w_rel) + 1.5 * n * n * c @ (i * c) - 0.5 * n * n * o @ (i * o) - n * h @ o
    if isinstance(damper, SphericalDamper):
        rel = omega + y[6:9] - n * o
        j += 0.5 * damper.inertia_kg_m2 * rel @ rel
    return float(j)


def jacobi_rate(y: np.ndarray, moments: npt.ArrayLike, n_rad_s: float, damper: Any) -> float:
    """dJ/dt (W) of :func:`jacobi_integral`: -w_r.D w_r, -c |s|^2, or 0 without a damper."""
    if isinstance(damper, RateDamper):
        _, w_rel, _ = body_rates(y[0:3], y[3:6], float(n_rad_s))
        return float(-w_rel @ (np.asarray(damper.coefficients_n_m_s) * w_rel))
    if isinstance(damper, SphericalDamper):
        s = y[6:9]
        return float(-damper.coefficient_n_m_s * s @ s)
    return 0.0
