"""Attitude in other common conventions, to and from this project's internal form.

Internal form: alpha = (alpha_x, alpha_y, alpha_z), the 1-2-3 Euler angles (rad) of
A_B/LVLH = A_123(alpha), which maps LVLH components to body components (core.frames).

An attitude in another convention is (frame, representation):

Frames (the reference the body attitude is given against), as A_F/LVLH:
  ``lvlh``  this project's LVLH: x radial (zenith), y along-track, z orbit normal. Also
            called Hill, RTN, RSW (radial, transverse/along-track, normal). A_F/LVLH = E.
  ``vvlh``  the CCSDS/VVLH family: z nadir (= -x_LVLH), y opposite the orbit normal
            (= -z_LVLH), x = y x z = y_LVLH (along the velocity on a circular orbit).
            A_VVLH/LVLH = [[0, 1, 0], [0, 0, -1], [-1, 0, 0]].

Representations of A_B/F (the matrix mapping frame-F components to body components):
  ``euler_123``, ``euler_321``, ``euler_313``  angles (theta1, theta2, theta3) in rotation
      order: A = R_k(theta3) R_j(theta2) R_i(theta1) for sequence i-j-k, with the passive
      elementary rotations of core.frames (R3(t) = [[c, s, 0], [-s, c, 0], [0, 0, 1]]).
      Ranges returned: 1-2-3 and 3-2-1: theta2 in [-90, 90] deg, others in (-180, 180];
      3-1-3: theta2 in [0, 180] deg. At a singularity (theta2 = +-90 deg for 1-2-3 and 3-2-1,
      theta2 = 0 or 180 deg for 3-1-3) only a sum or difference of theta1, theta3 is defined:
      theta3 = 0 is returned (as core.frames.euler_123_from_dcm does). Near it the angles are
      ill-conditioned but still reproduce the matrix to rounding (euler_from_dcm).
  ``quaternion_scalar_first``  q = [q0, q1, q2, q3] of core.frames (Hamilton, A as in
      dcm_from_quaternion); returned with q0 >= 0.
  ``quaternion_scalar_last``  the same quaternion ordered [q1, q2, q3, q0].
  ``dcm``  the 3x3 matrix A_B/F itself.

Inputs may carry leading batch dimensions: (..., 3), (..., 4) or (..., 3, 3).
"""

from dataclasses import dataclass

import numpy as np

from .errors import AttitudeError, EulerSingularityError
from .frames import EULER_SINGULARITY_TOL, a_123, dcm_from_quaternion, quaternion_from_dcm

FRAMES = ("lvlh", "vvlh")
FRAME_ALIASES = {"hill": "lvlh", "rtn": "lvlh", "rsw": "lvlh"}
REPRESENTATIONS = ("euler_123", "euler_321", "euler_313", "quaternion_scalar_first", "quaternion_scalar_last", "dcm")

FRAME_DCM_FROM_LVLH = {
    "lvlh": np.eye(3),
    "vvlh": np.array([[0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [-1.0, 0.0, 0.0]]),
}
"""A_F/LVLH per frame: rows are the frame's axes in LVLH components."""

FRAME_DESCRIPTIONS = {
    "lvlh": "LVLH (Hill, RTN): x radial (zenith), y along-track, z orbit normal",
    "vvlh": "VVLH (CCSDS family): x along-track (velocity, circular orbit), y opposite the orbit normal, z nadir",
}

QUATERNION_NORM_TOL = 1e-6
"""|q| must be 1 within this (a quaternion typed to ~7 digits passes; a wrong array fails);
the quaternion is then normalised."""

ORTHONORMAL_TOL = 1e-9
"""max |A A^T - E| accepted for a given matrix (core.frames.check_rotation_matrix's default)."""


def _axis_rotation(axis, angle):
    """Passive elementary rotation R_axis(angle), axis 1, 2, 3, stacked over angle's shape."""
    c, s = np.cos(angle), np.sin(angle)
    one, zero = np.ones_like(c), np.zeros_like(c)
    rows = {
        1: [[one, zero, zero], [zero, c, s], [zero, -s, c]],
        2: [[c, zero, -s], [zero, one, zero], [s, zero, c]],
        3: [[c, s, zero], [-s, c, zero], [zero, zero, one]],
    }[axis]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


_SEQUENCES = {"euler_123": (1, 2, 3), "euler_321": (3, 2, 1), "euler_313": (3, 1, 3)}


def dcm_from_euler(angles, sequence):
    """A = R_k(t3) R_j(t2) R_i(t1) for sequence 'euler_ijk', angles (..., 3) in rotation order (rad)."""
    a = np.asarray(angles, dtype=float)
    if sequence == "euler_123":
        return a_123(a)
    i, j, k = _SEQUENCES[sequence]
    return _axis_rotation(k, a[..., 2]) @ _axis_rotation(j, a[..., 1]) @ _axis_rotation(i, a[..., 0])


EULER_FOLD_TOL = 1e-15
"""Distance from a sequence's singularity (|cos(theta2)| for 1-2-3 and 3-2-1, |sin(theta2)| for
3-1-3) below which theta3 is folded into theta1 (theta3 = 0 returned). Folding moves the matrix
by at most ~2 x that distance, so below 1e-15 it is lost in rounding; folding from the wider
EULER_SINGULARITY_TOL band would lose up to ~2e-9 of the attitude (what happened before)."""


def _singularity_distance(d, sequence):
    """|cos(theta2)| (1-2-3, 3-2-1) or |sin(theta2)| (3-1-3) of rotation matrices d (..., 3, 3)."""
    if sequence == "euler_123":  # column 0 = (c2 c3, -c2 s3, s2)
        return np.hypot(d[..., 0, 0], d[..., 1, 0])
    if sequence == "euler_321":  # row 0 = (c2 c1, c2 s1, -s2)
        return np.hypot(d[..., 0, 0], d[..., 0, 1])
    return np.hypot(d[..., 2, 0], d[..., 2, 1])  # 3-1-3: row 2 = (s2 s1, -s2 c1, c2)


def _folded_theta1(d, sequence):
    """theta1 (rad) of d at the singularity with theta3 = 0 (then d = R_j(theta2) R_i(theta1))."""
    if sequence == "euler_123":  # row 1 = (0, c1, s1)
        return np.arctan2(d[..., 1, 2], d[..., 1, 1])
    if sequence == "euler_321":  # row 1 = (-s1, c1, 0)
        return np.arctan2(-d[..., 1, 0], d[..., 1, 1])
    return np.arctan2(d[..., 0, 1], d[..., 0, 0])  # 3-1-3: row 0 = (c1, s1, 0)


def _euler_from_quaternion(q, sequence):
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
    i, j, k = (axis - 1 for axis in reversed(_SEQUENCES[sequence]))  # extrinsic order, 0-based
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
    return np.stack([_wrap(e2), e1, _wrap(e0)], axis=-1)


def _wrap(angle):
    """Angle (rad) in (-pi, pi]."""
    return np.where(angle <= -np.pi, angle + 2 * np.pi, np.where(angle > np.pi, angle - 2 * np.pi, angle))


def euler_from_dcm(dcm, sequence, strict=False, tol=EULER_SINGULARITY_TOL):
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

    Ranges as in the module docstring. The angles reproduce ``dcm`` to rounding everywhere,
    near the singularity too (see _euler_from_quaternion); at the singularity itself (distance
    below EULER_FOLD_TOL) theta3 = 0 is returned with theta1 carrying the sum or difference.
    """
    if sequence not in _SEQUENCES:
        raise AttitudeError(f"sequence must be one of {', '.join(_SEQUENCES)}; found {sequence!r}")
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
    return angles + 0.0  # -0.0 -> 0.0


def _frame(frame):
    if not isinstance(frame, str):
        raise AttitudeError(f"frame must be one of {', '.join(FRAMES)}; found {frame!r}")
    f = FRAME_ALIASES.get(frame.lower(), frame.lower())
    if f not in FRAMES:
        names = ", ".join(FRAMES + tuple(FRAME_ALIASES))
        raise AttitudeError(f"frame must be one of {names}; found {frame!r}")
    return f


def _representation(representation):
    if representation not in REPRESENTATIONS:
        raise AttitudeError(f"representation must be one of {', '.join(REPRESENTATIONS)}; found {representation!r}")
    return representation


def frame_dcm(frame):
    """A_F/LVLH (3, 3) of a named frame."""
    return FRAME_DCM_FROM_LVLH[_frame(frame)].copy()


def _values(values, shape_tail, what):
    try:
        v = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise AttitudeError(f"{what} must be numbers, found {values!r}") from None
    if v.ndim < len(shape_tail) or v.shape[v.ndim - len(shape_tail):] != shape_tail:
        raise AttitudeError(f"{what} must have shape (..., {', '.join(map(str, shape_tail))}), found shape {v.shape}")
    if not np.all(np.isfinite(v)):
        raise AttitudeError(f"{what} must be finite, found {v.tolist()}")
    return v


def dcm_from_representation(values, representation):
    """A_B/F from values in a representation (see module docstring)."""
    rep = _representation(representation)
    if rep.startswith("euler"):
        return dcm_from_euler(_values(values, (3,), f"{rep} angles (rad)"), rep)
    if rep == "dcm":
        d = _values(values, (3, 3), "dcm")
        err = np.max(np.abs(d @ np.swapaxes(d, -1, -2) - np.eye(3)))
        if err > ORTHONORMAL_TOL:
            raise AttitudeError(
                f"dcm must be orthonormal: expected |A A^T - E| <= {ORTHONORMAL_TOL:g}, found {err:.3g}")
        det = np.linalg.det(d)
        if np.any(det < 0):
            raise AttitudeError(f"dcm must be a proper rotation: expected det = +1, found {float(np.min(det)):.6g}")
        return d
    q = _values(values, (4,), rep)
    if rep == "quaternion_scalar_last":
        q = np.concatenate([q[..., 3:], q[..., :3]], axis=-1)
    norm = np.linalg.norm(q, axis=-1)
    bad = np.abs(norm - 1.0) > QUATERNION_NORM_TOL
    if np.any(bad):
        raise AttitudeError(f"{rep} must be a unit quaternion: expected |q| = 1 within {QUATERNION_NORM_TOL:g}, "
                            f"found |q| = {float(np.atleast_1d(norm)[np.atleast_1d(bad)][0]):.9g}")
    return dcm_from_quaternion(q)


def representation_from_dcm(dcm, representation, strict=False):
    """Values of A_B/F in a representation; inverse of :func:`dcm_from_representation`."""
    rep = _representation(representation)
    d = np.asarray(dcm, dtype=float)
    if rep.startswith("euler"):
        return euler_from_dcm(d, rep, strict=strict)
    if rep == "dcm":
        return d.copy()
    q = quaternion_from_dcm(d)
    if rep == "quaternion_scalar_last":
        q = np.concatenate([q[..., 1:], q[..., :1]], axis=-1)
    return q


@dataclass(frozen=True)
class ConvertedAttitude:
    """An attitude in one convention, with what it means internally.

    values : array  in ``representation`` (rad for Euler angles).
    frame, representation : str  the convention of ``values`` (frame name canonical).
    frame_description : str
    dcm_body_from_frame : (..., 3, 3)  A_B/F.
    alpha_123_rad : (..., 3)  the internal attitude: 1-2-3 angles of A_B/LVLH.
    """

    values: np.ndarray
    frame: str
    representation: str
    frame_description: str
    dcm_body_from_frame: np.ndarray
    alpha_123_rad: np.ndarray


def to_internal(values, frame, representation, strict=False):
    """Internal 1-2-3 angles alpha (rad, relative to LVLH) of an attitude in (frame, representation).

    A_B/LVLH = A_B/F A_F/LVLH. ``strict`` raises at the 1-2-3 singularity (alpha_y = +-90 deg).

    Returns
    -------
    ConvertedAttitude (its alpha_123_rad is the answer).
    """
    f = _frame(frame)
    a_bf = dcm_from_representation(values, representation)
    a_bl = a_bf @ FRAME_DCM_FROM_LVLH[f]
    return ConvertedAttitude(np.asarray(values, dtype=float), f, representation, FRAME_DESCRIPTIONS[f], a_bf,
                             euler_from_dcm(a_bl, "euler_123", strict=strict))


def from_internal(alpha_123_rad, frame, representation, strict=False):
    """An internal attitude alpha (1-2-3 angles relative to LVLH, rad) in (frame, representation).

    A_B/F = A_B/LVLH A_F/LVLH^T.

    Returns
    -------
    ConvertedAttitude (its values are the answer).
    """
    f = _frame(frame)
    rep = _representation(representation)
    alpha = _values(alpha_123_rad, (3,), "alpha_123_rad")
    a_bf = a_123(alpha) @ FRAME_DCM_FROM_LVLH[f].T
    return ConvertedAttitude(representation_from_dcm(a_bf, rep, strict=strict), f, rep, FRAME_DESCRIPTIONS[f], a_bf,
                             alpha)


def convert(values, from_frame, from_representation, to_frame, to_representation, strict=False):
    """Values of an attitude given in one convention, expressed in another (via A_B/LVLH)."""
    f_in = _frame(from_frame)
    a_bl = dcm_from_representation(values, from_representation) @ FRAME_DCM_FROM_LVLH[f_in]
    f_out = _frame(to_frame)
    rep = _representation(to_representation)
    a_bf = a_bl @ FRAME_DCM_FROM_LVLH[f_out].T
    return ConvertedAttitude(representation_from_dcm(a_bf, rep, strict=strict), f_out, rep, FRAME_DESCRIPTIONS[f_out],
                             a_bf, euler_from_dcm(a_bl, "euler_123"))
