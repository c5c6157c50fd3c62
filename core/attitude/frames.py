"""Rotation matrices, 1-2-3 Euler angles, quaternions and attitude kinematics.

All matrices are direction-cosine matrices that map components: ``v_B = A_BL @ v_L``.
Quaternions are scalar first, ``q = [q0, q1, q2, q3]``, and represent the same A_BL
(Hamilton product, ``q' = 1/2 q (x) [0, omega_rel]``). Functions accept stacked inputs
(leading batch dimensions) where the docstring says so.

Every Euler angle read off a rotation (here, in core.attitude.conventions, the nonlinear histories, the
equilibria) lies in one interval, (-pi, pi] ((-180, 180] in degrees), with angles within a few ulp
of the cut at pi on every code path: :func:`canonical_angle`. The linear model's angles are
small-angle state variables, not read off a rotation, and are returned as integrated.
"""

import numpy as np
import numpy.typing as npt

from core._types import BoolArray, FloatArray, Real
from core.errors import AttitudeError, EulerSingularityError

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


ANGLE_CUT_TOL = 8 * float(np.spacing(np.pi))
"""Half-width (rad, ~3.6e-15) of the band about the cut +-pi that :func:`canonical_angle` maps to pi.

An angle read off a rotation (arctan2 of quaternion components, a sum of two half angles) carries a
few ulp of pi of rounding, and two code paths to the same attitude (one more matrix product, a
different SIMD loop) may differ by a few more: an angle at the cut then lands on either side of it
(-3.1415926535897927 on one path, 3.141592653589793 on the other). 8 ulp of pi covers that, and
moving an angle by it moves its rotation matrix by ~4e-15, rounding-sized next to the 1e-13 of the
round trips."""

_PI_CUT = np.pi - ANGLE_CUT_TOL


def canonical_angle(angle: npt.ArrayLike) -> FloatArray:
    """The angle (rad) in the canonical interval (-pi, pi], the one every angle result is given in.

    Parameters
    ----------
    angle : float or array (rad), any shape.

    Returns
    -------
    Array of angle's shape (rad): angle minus the whole turns (multiples of float 2 pi) that bring it
    into (-pi, pi]; within ANGLE_CUT_TOL of the cut (+-pi) it is pi exactly, whichever side it came
    from, so every code path gives one answer there; -0.0 becomes 0.0; NaN and +-inf give NaN.
    Angles already inside (-pi + ANGLE_CUT_TOL, pi - ANGLE_CUT_TOL) come back unchanged, bit for bit.
    In degrees the interval is (-180, 180]: np.degrees maps pi to 180 exactly and the smallest
    angle returned, -pi + ANGLE_CUT_TOL, to above -180.
    """
    a = np.asarray(angle, dtype=float)
    inside = (a > -_PI_CUT) & (a < _PI_CUT)  # False for NaN
    if np.all(inside):
        return a + 0.0  # a copy, -0.0 -> 0.0
    with np.errstate(invalid="ignore"):  # +-inf -> NaN
        turned = np.remainder(a, 2 * np.pi)  # [0, 2 pi]: fmod is exact, then one rounded + 2 pi if negative
    turned = np.where(turned > np.pi, turned - 2 * np.pi, turned)
    turned = np.where((turned >= _PI_CUT) | (turned <= -_PI_CUT), np.pi, turned)
    return np.where(inside, a, turned) + 0.0


EULER_SEQUENCES = {"euler_123": (1, 2, 3), "euler_321": (3, 2, 1), "euler_313": (3, 1, 3)}
"""Axes (i, j, k) of each Euler sequence: A = R_k(t3) R_j(t2) R_i(t1) (passive rotations as :func:`a_123`)."""

EULER_FOLD_TOL = 1e-15
"""Distance from a sequence's singularity (|cos(theta2)| for 1-2-3 and 3-2-1, |sin(theta2)| for
3-1-3) below which theta3 is folded into theta1 (theta3 = 0 returned). Folding moves the matrix
by at most ~2 x that distance, so below 1e-15 it is lost in rounding; folding from the wider
EULER_SINGULARITY_TOL band would lose up to ~2e-9 of the attitude (what happened before)."""


def _singularity_distance(d: FloatArray, sequence: str) -> FloatArray:
    """|cos(theta2)| (1-2-3, 3-2-1) or |sin(theta2)| (3-1-3) of rotation matrices d (..., 3, 3)."""
    if sequence == "euler_123":  # column 0 = (c2 c3, -c2 s3, s2)
        return np.hypot(d[..., 0, 0], d[..., 1, 0])
    if sequence == "euler_321":  # row 0 = (c2 c1, c2 s1, -s2)
        return np.hypot(d[..., 0, 0], d[..., 0, 1])
    return np.hypot(d[..., 2, 0], d[..., 2, 1])  # 3-1-3: row 2 = (s2 s1, -s2 c1, c2)


def _folded_theta1(d: FloatArray, sequence: str) -> FloatArray:
    """theta1 (rad) of d at the singularity with theta3 = 0 (then d = R_j(theta2) R_i(theta1))."""
    if sequence == "euler_123":  # row 1 = (0, c1, s1)
        return np.arctan2(d[..., 1, 2], d[..., 1, 1])
    if sequence == "euler_321":  # row 1 = (-s1, c1, 0)
        return np.arctan2(-d[..., 1, 0], d[..., 1, 1])
    return np.arctan2(d[..., 0, 1], d[..., 0, 0])  # 3-1-3: row 0 = (c1, s1, 0)


def _euler_from_quaternion(q: FloatArray, sequence: str) -> FloatArray:
    """Angles (t1, t2, t3) (rad) of A = R_k(t3) R_j(t2) R_i(t1) from its quaternion q (..., 4).

    Bernardes and Viollet (2022), "Quaternion to Euler angles conversion: a direct, general and
    computationally efficient method", PLoS ONE 17(11): e0276302. Each angle comes from an
    arctan2 of two quaternion components (half sum and half difference of t1 and t3), so
    near a singularity the ill-defined difference is carried by components of the size of
    the distance to it and the matrix the angles give stays exact to rounding; a reading of
    theta1 and theta3 off the matrix entries there does not.

    A (passive) is the transpose of the active rotation Rot_i(t1) Rot_j(t2) Rot_k(t3), whose
    quaternion is q: the extrinsic sequence k, j, i with angles (t3, t2, t1).
    """
    i, j, k = (axis - 1 for axis in reversed(EULER_SEQUENCES[sequence]))  # extrinsic order, 0-based
    w, v = q[..., 0], q[..., 1:]
    symmetric = i == k
    if symmetric:
        k = 3 - i - j
    sign = (i - j) * (j - k) * (k - i) // 2  # +1 for an even permutation of (0, 1, 2)
    if symmetric:
        a, b, c, d = w, v[..., i], v[..., j], v[..., k] * sign
    else:
        a, b = w - v[..., j], v[..., i] + v[..., k] * sign
        c, d = v[..., j] + w, v[..., k] * sign - v[..., i]
    e1 = 2.0 * np.arctan2(np.hypot(c, d), np.hypot(a, b))
    half_sum, half_diff = np.arctan2(b, a), np.arctan2(d, c)
    e0, e2 = half_sum - half_diff, half_sum + half_diff
    if not symmetric:
        e2 = e2 * sign
        e1 = e1 - np.pi / 2
    return np.stack([e2, e1, e0], axis=-1)  # e0, e2 in [-2 pi, 2 pi]: euler_from_dcm wraps them


def euler_from_dcm(dcm: npt.ArrayLike, sequence: str, strict: bool = False,
                   tol: float = EULER_SINGULARITY_TOL) -> FloatArray:
    """Euler angles (..., 3) (rad) of a rotation matrix for 'euler_123', 'euler_321' or 'euler_313'.

    Parameters
    ----------
    dcm : (..., 3, 3) array
        Rotation matrix A = R_k(t3) R_j(t2) R_i(t1) (dimensionless).
    sequence : str
    strict : bool
        Raise EulerSingularityError where the distance to the singularity (|cos(theta2)| for
        1-2-3 and 3-2-1, |sin(theta2)| for 3-1-3) is below ``tol``: there theta1 and theta3 are
        ill-conditioned (error ~ rounding / distance), although the matrix they give is exact.
    tol : float
        Dimensionless.

    Ranges (core.attitude.conventions' docstring): theta2 in [-pi/2, pi/2] (1-2-3, 3-2-1) or [0, pi] (3-1-3),
    theta1 and theta3 in (-pi, pi], every angle through :func:`canonical_angle` (so an angle at the
    cut is pi on every code path). The angles reproduce ``dcm`` to rounding everywhere,
    near the singularity too (see _euler_from_quaternion); at the singularity itself (distance
    below EULER_FOLD_TOL) theta3 = 0 is returned with theta1 carrying the sum or difference.
    """
    if sequence not in EULER_SEQUENCES:
        raise AttitudeError(f"sequence must be one of {', '.join(EULER_SEQUENCES)}; found {sequence!r}")
    d = np.asarray(dcm, dtype=float)
    distance = _singularity_distance(d, sequence)
    if strict and np.any(distance < tol):
        t2 = {"euler_123": "alpha_y = +-90 deg", "euler_321": "theta2 = +-90 deg",
              "euler_313": "theta2 = 0 or 180 deg"}[sequence]
        what = "|sin(theta2)|" if sequence == "euler_313" else (
            "|cos(alpha_y)|" if sequence == "euler_123" else "|cos(theta2)|")
        raise EulerSingularityError(f"{'-'.join(sequence[-3:])} Euler angles are undefined at {t2}: expected "
                                    f"{what} >= {tol:g}, found {float(np.min(distance)):.3g}")
    angles = _euler_from_quaternion(quaternion_from_dcm(d), sequence)
    fold = distance < EULER_FOLD_TOL
    if np.any(fold):
        angles[..., 0] = np.where(fold, _folded_theta1(d, sequence), angles[..., 0])
        angles[..., 2] = np.where(fold, 0.0, angles[..., 2])
    return canonical_angle(angles)


def euler_123_from_dcm(dcm: npt.ArrayLike, strict: bool = False, tol: float = EULER_SINGULARITY_TOL) -> FloatArray:
    """1-2-3 Euler angles (rad) of a rotation matrix, the inverse of :func:`a_123`.

    alpha_y is in [-pi/2, pi/2], alpha_x and alpha_z in (-pi, pi]. :func:`euler_from_dcm` for
    'euler_123': the angles reproduce the matrix to rounding, near the singularity too; at it
    (|cos(alpha_y)| < EULER_FOLD_TOL) only alpha_x +- alpha_z is defined and alpha_z = 0 is returned.

    Parameters
    ----------
    dcm : (..., 3, 3) array
    strict : bool
        Raise EulerSingularityError where |cos(alpha_y)| < tol instead of returning the angles.
    tol : float
        Dimensionless.
    """
    return euler_from_dcm(dcm, "euler_123", strict, tol)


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
