"""Attitude in other common conventions, to and from this project's internal form.

Internal form: alpha = (alpha_x, alpha_y, alpha_z), the 1-2-3 Euler angles (rad) of
A_B/LVLH = A_123(alpha), which maps LVLH components to body components (core.attitude.frames).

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
      elementary rotations of core.attitude.frames (R3(t) = [[c, s, 0], [-s, c, 0], [0, 0, 1]]).
      Ranges returned: 1-2-3 and 3-2-1: theta2 in [-90, 90] deg, others in (-180, 180];
      3-1-3: theta2 in [0, 180] deg. At a singularity (theta2 = +-90 deg for 1-2-3 and 3-2-1,
      theta2 = 0 or 180 deg for 3-1-3) only a sum or difference of theta1, theta3 is defined:
      theta3 = 0 is returned. Near it the angles are ill-conditioned but still reproduce the
      matrix to rounding (core.attitude.frames.euler_from_dcm, the one extraction for every sequence).
  ``quaternion_scalar_first``  q = [q0, q1, q2, q3] of core.attitude.frames (Hamilton, A as in
      dcm_from_quaternion); returned with q0 >= 0.
  ``quaternion_scalar_last``  the same quaternion ordered [q1, q2, q3, q0].
  ``dcm``  the 3x3 matrix A_B/F itself.

Inputs may carry leading batch dimensions: (..., 3), (..., 4) or (..., 3, 3).
"""

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from core._types import FloatArray
from core.attitude.frames import EULER_SEQUENCES as _SEQUENCES
from core.attitude.frames import a_123, dcm_from_quaternion, euler_from_dcm, quaternion_from_dcm
from core.errors import AttitudeError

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
"""max |A A^T - E| accepted for a given matrix (core.attitude.frames.check_rotation_matrix's default)."""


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


def dcm_from_euler(angles: npt.ArrayLike, sequence: str) -> FloatArray:
    """A = R_k(t3) R_j(t2) R_i(t1) for sequence 'euler_ijk', angles (..., 3) in rotation order (rad)."""
    a = np.asarray(angles, dtype=float)
    if sequence == "euler_123":
        return a_123(a)
    i, j, k = _SEQUENCES[sequence]
    return _axis_rotation(k, a[..., 2]) @ _axis_rotation(j, a[..., 1]) @ _axis_rotation(i, a[..., 0])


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


def frame_dcm(frame: str) -> FloatArray:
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


def dcm_from_representation(values: npt.ArrayLike, representation: str) -> FloatArray:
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


def representation_from_dcm(dcm: npt.ArrayLike, representation: str, strict: bool = False) -> FloatArray:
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


def to_internal(values: npt.ArrayLike, frame: str, representation: str, strict: bool = False) -> ConvertedAttitude:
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


def from_internal(alpha_123_rad: npt.ArrayLike, frame: str, representation: str,
                  strict: bool = False) -> ConvertedAttitude:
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


def convert(values: npt.ArrayLike, from_frame: str, from_representation: str, to_frame: str, to_representation: str,
            strict: bool = False) -> ConvertedAttitude:
    """Values of an attitude given in one convention, expressed in another (via A_B/LVLH)."""
    f_in = _frame(from_frame)
    a_bl = dcm_from_representation(values, from_representation) @ FRAME_DCM_FROM_LVLH[f_in]
    f_out = _frame(to_frame)
    rep = _representation(to_representation)
    a_bf = a_bl @ FRAME_DCM_FROM_LVLH[f_out].T
    return ConvertedAttitude(representation_from_dcm(a_bf, rep, strict=strict), f_out, rep, FRAME_DESCRIPTIONS[f_out],
                             a_bf, euler_from_dcm(a_bl, "euler_123"))
