"""Rotation matrices, 1-2-3 Euler angles, quaternions and attitude kinematics.

All matrices are direction-cosine matrices that map components: ``v_B = A_BL @ v_L``.
Quaternions are scalar first, ``q = [q0, q1, q2, q3]``, and represent the same A_BL
(Hamilton product, ``q' = 1/2 q (x) [0, omega_rel]``). Functions accept stacked inputs
(leading batch dimensions) where the docstring says so.
"""

import numpy as np
import numpy.typing as npt

from ._types import BoolArray, FloatArray, Real
from .errors import AttitudeError, EulerSingularityError

EULER_SINGULARITY_TOL = 1e-9
"""|cos(alpha_y)| below this is treated as the 1-2-3 singularity (alpha_y = +-90 deg):
the first and third rotations are then about the same axis and cannot be separated."""


def a_lvlh(theta: npt.ArrayLike) -> FloatArray:
    """Matrix from inertial to LVLH components after the frame has turned by theta.

    Parameters
    ----------
    theta : float or array
        Angle of LVLH about the orbit normal (rad), theta = n t on a circular orbit.

    Returns
    -------
    (..., 3, 3) array, A_LVLH(theta) of docs/physics.md#frames.
    """
    th = np.asarray(theta, dtype=float)
    c, s = np.cos(th), np.sin(th)
    out = np.zeros(th.shape + (3, 3))
    out[..., 0, 0] = c
    out[..., 0, 1] = s
    out[..., 1, 0] = -s
    out[..., 1, 1] = c
    out[..., 2, 2] = 1.0
    return out


def a_123(alpha: npt.ArrayLike) -> FloatArray:
    """1-2-3 Euler rotation A_123(ax, ay, az) = R3(az) R2(ay) R1(ax).

    Parameters
    ----------
    alpha : (..., 3) array
        Euler angles alpha_x, alpha_y, alpha_z (rad).

    Returns
    -------
    (..., 3, 3) array mapping LVLH components to body components (A_B/LVLH, docs/physics.md#euler-angles).
    """
    a = np.asarray(alpha, dtype=float)
    sx, sy, sz = np.sin(a[..., 0]), np.sin(a[..., 1]), np.sin(a[..., 2])
    cx, cy, cz = np.cos(a[..., 0]), np.cos(a[..., 1]), np.cos(a[..., 2])
    out = np.empty(a.shape[:-1] + (3, 3))
    out[..., 0, 0] = cz * cy
    out[..., 0, 1] = cz * sy * sx + sz * cx
    out[..., 0, 2] = -cz * sy * cx + sz * sx
    out[..., 1, 0] = -sz * cy
    out[..., 1, 1] = -sz * sy * sx + cz * cx
    out[..., 1, 2] = sz * sy * cx + cz * sx
    out[..., 2, 0] = sy
    out[..., 2, 1] = -cy * sx
    out[..., 2, 2] = cy * cx
    return out


def a_123_small(alpha: npt.ArrayLike) -> FloatArray:
    """Small-angle form of A_123: [[1, az, -ay], [-az, 1, ax], [ay, -ax, 1]]."""
    a = np.asarray(alpha, dtype=float)
    ax, ay, az = a[..., 0], a[..., 1], a[..., 2]
    one = np.ones_like(ax)
    return np.stack(
        [
            np.stack([one, az, -ay], axis=-1),
            np.stack([-az, one, ax], axis=-1),
            np.stack([ay, -ax, one], axis=-1),
        ],
        axis=-2,
    )


def euler_123_singular(dcm: npt.ArrayLike, tol: float = EULER_SINGULARITY_TOL) -> BoolArray:
    """True where the 1-2-3 angles of ``dcm`` are at the singularity |cos(alpha_y)| < tol."""
    d = np.asarray(dcm, dtype=float)
    return np.hypot(d[..., 0, 0], d[..., 1, 0]) < tol


def euler_123_from_dcm(dcm: npt.ArrayLike, strict: bool = False, tol: float = EULER_SINGULARITY_TOL) -> FloatArray:
    """1-2-3 Euler angles (rad) of a rotation matrix, the inverse of :func:`a_123`.

    alpha_y is in [-pi/2, pi/2], alpha_x and alpha_z in (-pi, pi]. At the singularity
    (alpha_y = +-90 deg) only alpha_x +- alpha_z is defined; there alpha_z is set to 0.

    Parameters
    ----------
    dcm : (..., 3, 3) array
    strict : bool
        Raise EulerSingularityError instead of returning the alpha_z = 0 convention.
    """
    d = np.asarray(dcm, dtype=float)
    cy = np.hypot(d[..., 0, 0], d[..., 1, 0])
    ay = np.arctan2(d[..., 2, 0], cy)
    ax = np.arctan2(-d[..., 2, 1], d[..., 2, 2])
    az = np.arctan2(-d[..., 1, 0], d[..., 0, 0])
    singular = cy < tol
    if np.any(singular):
        if strict:
            raise EulerSingularityError(
                "1-2-3 Euler angles are undefined at alpha_y = +-90 deg: expected "
                f"|cos(alpha_y)| >= {tol:g}, found {float(np.min(cy)):.3g}"
            )
        # Rotation about a single axis: A = R3(0) R2(+-pi/2) R1(ax'); read ax' from row 1.
        ax = np.where(singular, np.arctan2(d[..., 1, 2], d[..., 1, 1]), ax)
        az = np.where(singular, 0.0, az)
    return np.stack([ax, ay, az], axis=-1)


def check_rotation_matrix(dcm: npt.ArrayLike, tol: float = 1e-9, name: str = "rotation matrix") -> FloatArray:
    """Raise AttitudeError unless dcm is orthonormal with determinant +1 (within tol)."""
    d = np.asarray(dcm, dtype=float)
    if d.shape != (3, 3) or not np.all(np.isfinite(d)):
        raise AttitudeError(f"{name} must be a finite 3x3 matrix, found shape {d.shape}")
    err = float(np.max(np.abs(d @ d.T - np.eye(3))))
    if err > tol:
        raise AttitudeError(f"{name} must be orthonormal: expected |A A^T - I| <= {tol:g}, found {err:.3g}")
    det = float(np.linalg.det(d))
    if det < 0:
        raise AttitudeError(f"{name} must be a proper rotation: expected det = +1, found {det:.6g}")
    return d


def dcm_from_quaternion(q: npt.ArrayLike) -> FloatArray:
    """Rotation matrix A (maps reference to body components) of a scalar-first quaternion.

    A = (q0^2 - qv.qv) E + 2 qv qv^T - 2 q0 [qv x]; q is normalised first.
    """
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    q0, q1, q2, q3 = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    out = np.empty(q.shape[:-1] + (3, 3))
    out[..., 0, 0] = q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3
    out[..., 0, 1] = 2 * (q1 * q2 + q0 * q3)
    out[..., 0, 2] = 2 * (q1 * q3 - q0 * q2)
    out[..., 1, 0] = 2 * (q1 * q2 - q0 * q3)
    out[..., 1, 1] = q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3
    out[..., 1, 2] = 2 * (q2 * q3 + q0 * q1)
    out[..., 2, 0] = 2 * (q1 * q3 + q0 * q2)
    out[..., 2, 1] = 2 * (q2 * q3 - q0 * q1)
    out[..., 2, 2] = q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3
    return out


def quaternion_from_dcm(dcm: npt.ArrayLike) -> FloatArray:
    """Scalar-first unit quaternion (q0 >= 0) of a rotation matrix (Shepperd's method)."""
    d = np.asarray(dcm, dtype=float)
    batch = d.shape[:-2]
    d = d.reshape(-1, 3, 3)
    tr = np.trace(d, axis1=1, axis2=2)
    cand = np.stack([tr, d[:, 0, 0], d[:, 1, 1], d[:, 2, 2]], axis=1)
    k = np.argmax(cand, axis=1)
    q = np.empty((d.shape[0], 4))
    for i in range(d.shape[0]):
        m = d[i]
        if k[i] == 0:
            s = 2.0 * np.sqrt(1.0 + tr[i])
            q[i] = [0.25 * s, (m[1, 2] - m[2, 1]) / s, (m[2, 0] - m[0, 2]) / s, (m[0, 1] - m[1, 0]) / s]
        elif k[i] == 1:
            s = 2.0 * np.sqrt(1.0 + 2 * m[0, 0] - tr[i])
            q[i] = [(m[1, 2] - m[2, 1]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
        elif k[i] == 2:
            s = 2.0 * np.sqrt(1.0 + 2 * m[1, 1] - tr[i])
            q[i] = [(m[2, 0] - m[0, 2]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s]
        else:
            s = 2.0 * np.sqrt(1.0 + 2 * m[2, 2] - tr[i])
            q[i] = [(m[0, 1] - m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s]
    q *= np.where(q[:, :1] < 0, -1.0, 1.0)
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return q.reshape(batch + (4,))


def quaternion_multiply(p: npt.ArrayLike, q: npt.ArrayLike) -> FloatArray:
    """Hamilton product p (x) q of scalar-first quaternions."""
    p = np.asarray(p, dtype=float)
    q = np.asarray(q, dtype=float)
    p0, pv = p[..., :1], p[..., 1:]
    q0, qv = q[..., :1], q[..., 1:]
    scalar = p0 * q0 - np.sum(pv * qv, axis=-1, keepdims=True)
    vector = p0 * qv + q0 * pv + np.cross(pv, qv)
    return np.concatenate([scalar, vector], axis=-1)


def euler_rate_matrix_123(alpha: npt.ArrayLike) -> FloatArray:
    """B(alpha) with omega_rel = B @ alpha_dot for the 1-2-3 sequence (body components).

    omega_rel = R3 R2 [ax', 0, 0] + R3 [0, ay', 0] + [0, 0, az']
              = [[cy cz, sz, 0], [-cy sz, cz, 0], [sy, 0, 1]] @ alpha_dot.
    """
    a = np.asarray(alpha, dtype=float)
    sy, sz = np.sin(a[..., 1]), np.sin(a[..., 2])
    cy, cz = np.cos(a[..., 1]), np.cos(a[..., 2])
    out = np.zeros(a.shape[:-1] + (3, 3))
    out[..., 0, 0] = cy * cz
    out[..., 0, 1] = sz
    out[..., 1, 0] = -cy * sz
    out[..., 1, 1] = cz
    out[..., 2, 0] = sy
    out[..., 2, 2] = 1.0
    return out


def omega_from_euler_rates(alpha: npt.ArrayLike, alpha_dot: npt.ArrayLike, n: Real) -> FloatArray:
    """Exact inertial angular velocity in body axes (rad/s).

    omega = B(alpha) alpha_dot + A_123(alpha) [0, 0, n]  (docs/physics.md#angular-velocity).

    Parameters
    ----------
    alpha : (..., 3) array  Euler angles (rad).
    alpha_dot : (..., 3) array  Euler angle rates (rad/s).
    n : float  Rate of LVLH about the orbit normal (rad/s); the mean motion on a circular orbit.
    """
    alpha = np.asarray(alpha, dtype=float)
    alpha_dot = np.asarray(alpha_dot, dtype=float)
    b = euler_rate_matrix_123(alpha)
    a = a_123(alpha)
    return np.einsum("...ij,...j->...i", b, alpha_dot) + n * a[..., :, 2]


def euler_rates_from_omega(alpha: npt.ArrayLike, omega: npt.ArrayLike, n: Real, strict: bool = True,
                           tol: float = EULER_SINGULARITY_TOL) -> FloatArray:
    """Inverse of :func:`omega_from_euler_rates`: 1-2-3 Euler rates (rad/s).

    alpha_x' = (cz w1 - sz w2) / cy,  alpha_y' = sz w1 + cz w2,
    alpha_z' = w3 - sy alpha_x',  with w = omega - A_123(alpha) [0, 0, n].
    Near alpha_y = +-90 deg the rates are unbounded: raise (strict) or return NaN there.
    """
    alpha = np.asarray(alpha, dtype=float)
    omega = np.asarray(omega, dtype=float)
    w = omega - n * a_123(alpha)[..., :, 2]
    sy, sz = np.sin(alpha[..., 1]), np.sin(alpha[..., 2])
    cy, cz = np.cos(alpha[..., 1]), np.cos(alpha[..., 2])
    singular = np.abs(cy) < tol
    if strict and np.any(singular):
        raise EulerSingularityError(
            "1-2-3 Euler rates are undefined at alpha_y = +-90 deg: expected "
            f"|cos(alpha_y)| >= {tol:g}, found {float(np.min(np.abs(cy))):.3g}"
        )
    with np.errstate(divide="ignore", invalid="ignore"):
        axd = np.where(singular, np.nan, (cz * w[..., 0] - sz * w[..., 1]) / cy)
    ayd = sz * w[..., 0] + cz * w[..., 1]
    azd = w[..., 2] - sy * axd
    return np.stack([axd, ayd, azd], axis=-1)


def omega_linearised(alpha: npt.ArrayLike, alpha_dot: npt.ArrayLike, n: Real) -> FloatArray:
    """Linearised kinematics: wx = ax' - n ay, wy = ay' + n ax, wz = az' + n (rad/s)."""
    a = np.asarray(alpha, dtype=float)
    ad = np.asarray(alpha_dot, dtype=float)
    return np.stack([ad[..., 0] - n * a[..., 1], ad[..., 1] + n * a[..., 0], ad[..., 2] + n], axis=-1)
