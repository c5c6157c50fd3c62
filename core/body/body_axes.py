"""Structure (given) axes and principal axes: attitudes, rates and body-axis vectors in either.

A tensor (or a mass model) is given in some structure axes G; the service computes in its
principal axes P (core.body.inertia.principal_axes). D = dcm_body_from_given maps G components to P
components (v_P = D v_G, diag(Ix, Iy, Iz) = D J D^T), so for an attitude relative to LVLH
A_P/LVLH = D A_G/LVLH (docs/physics.md#structure-axes).

Every function here is exact (no small-angle step) and vectorised over leading axes. The
given-axes results do not depend on which principal axes were chosen, so a tensor with equal
(or nearly equal) moments, whose principal axes are not unique, gives well-defined given-axes
attitudes, rates and torques; only the principal-axes values carry that arbitrary choice.
"""

import dataclasses
from typing import Literal

import numpy as np
import numpy.typing as npt

from core._types import FloatArray
from core.attitude.frames import (
    a_123,
    check_rotation_matrix,
    dcm_from_quaternion,
    euler_123_from_dcm,
    euler_rates_from_omega,
    omega_from_euler_rates,
    quaternion_from_dcm,
    quaternion_multiply,
)
from core.errors import AttitudeError
from core.simulation.results import TimeHistory

BodyAxes = Literal["principal", "given"]
BODY_AXES: tuple[str, ...] = ("principal", "given")


def check_body_axes(body_axes: str) -> str:
    """Return body_axes if it is "principal" or "given", else raise AttitudeError."""
    if body_axes not in BODY_AXES:
        raise AttitudeError(f"body_axes must be 'principal' or 'given', found {body_axes!r}")
    return body_axes


def _dcm(dcm_body_from_given: npt.ArrayLike) -> FloatArray:
    return check_rotation_matrix(dcm_body_from_given, name="dcm_body_from_given")


def _same_axes(d: FloatArray) -> bool:
    """The given axes are the principal axes (D = I exactly, e.g. principal moments given): nothing to turn,
    so angles and rates pass unchanged instead of through a matrix and back (which costs an ulp)."""
    return bool(np.array_equal(d, np.eye(3)))


def vectors_to_given(v_principal: npt.ArrayLike, dcm_body_from_given: npt.ArrayLike) -> FloatArray:
    """Body-axis vectors (..., 3) from principal to given components: v_G = D^T v_P (units of v)."""
    return np.asarray(v_principal, dtype=float) @ _dcm(dcm_body_from_given)


def vectors_to_principal(v_given: npt.ArrayLike, dcm_body_from_given: npt.ArrayLike) -> FloatArray:
    """Body-axis vectors (..., 3) from given to principal components: v_P = D v_G (units of v)."""
    return np.asarray(v_given, dtype=float) @ _dcm(dcm_body_from_given).T


def dcm_to_given(a_principal_lvlh: npt.ArrayLike, dcm_body_from_given: npt.ArrayLike) -> FloatArray:
    """A_G/LVLH = D^T A_P/LVLH for attitude matrices (..., 3, 3) (dimensionless)."""
    return _dcm(dcm_body_from_given).T @ np.asarray(a_principal_lvlh, dtype=float)


def dcm_to_principal(a_given_lvlh: npt.ArrayLike, dcm_body_from_given: npt.ArrayLike) -> FloatArray:
    """A_P/LVLH = D A_G/LVLH for attitude matrices (..., 3, 3) (dimensionless)."""
    return _dcm(dcm_body_from_given) @ np.asarray(a_given_lvlh, dtype=float)


def alpha_to_principal(alpha_given_rad: npt.ArrayLike, dcm_body_from_given: npt.ArrayLike) -> FloatArray:
    """1-2-3 angles of the principal axes relative to LVLH (rad) from those of the given axes (rad).

    Parameters
    ----------
    alpha_given_rad : (..., 3) array  1-2-3 Euler angles of the given (structure) axes relative to LVLH (rad).
    dcm_body_from_given : (3, 3) array  D, given to principal components (dimensionless).
    """
    d = _dcm(dcm_body_from_given)
    if _same_axes(d):
        return np.array(alpha_given_rad, dtype=float)
    return euler_123_from_dcm(dcm_to_principal(a_123(alpha_given_rad), d))


def alpha_to_given(alpha_principal_rad: npt.ArrayLike, dcm_body_from_given: npt.ArrayLike) -> FloatArray:
    """1-2-3 angles of the given axes relative to LVLH (rad) from those of the principal axes (rad).

    At the 1-2-3 singularity of the given axes (alpha_y = +-90 deg) alpha_z = 0 is used, as
    core.attitude.frames.euler_123_from_dcm does.
    """
    d = _dcm(dcm_body_from_given)
    if _same_axes(d):
        return np.array(alpha_principal_rad, dtype=float)
    return euler_123_from_dcm(dcm_to_given(a_123(alpha_principal_rad), d))


def _rates(alpha_from: npt.ArrayLike, alpha_dot_from: npt.ArrayLike, alpha_to: npt.ArrayLike,
           dcm: npt.ArrayLike) -> FloatArray:
    """1-2-3 rates in the other axes: the rate relative to LVLH is one vector, rotated by dcm (to <- from)."""
    omega_rel = omega_from_euler_rates(alpha_from, alpha_dot_from, 0.0)
    return euler_rates_from_omega(alpha_to, omega_rel @ np.asarray(dcm, dtype=float).T, 0.0, strict=False)


def rates_to_principal(alpha_given_rad: npt.ArrayLike, alpha_dot_given_rad_s: npt.ArrayLike,
                       dcm_body_from_given: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Principal-axes 1-2-3 angles (rad) and their rates (rad/s) from the given axes' angles (rad) and rates (rad/s).

    The rate relative to LVLH, w_rel = B(alpha) alpha_dot, is one physical vector: w_P = D w_G.
    Rates are NaN where the principal angles are at their singularity (alpha_y = +-90 deg).
    """
    d = _dcm(dcm_body_from_given)
    alpha_p = alpha_to_principal(alpha_given_rad, d)
    if _same_axes(d):
        return alpha_p, np.array(alpha_dot_given_rad_s, dtype=float)
    return alpha_p, _rates(alpha_given_rad, alpha_dot_given_rad_s, alpha_p, d)


def rates_to_given(alpha_principal_rad: npt.ArrayLike, alpha_dot_principal_rad_s: npt.ArrayLike,
                   dcm_body_from_given: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Given-axes 1-2-3 angles (rad) and rates (rad/s) from the principal axes' angles (rad) and rates (rad/s).

    Rates are NaN where the given angles are at their singularity (alpha_y = +-90 deg).
    """
    d = _dcm(dcm_body_from_given)
    alpha_g = alpha_to_given(alpha_principal_rad, d)
    if _same_axes(d):
        return alpha_g, np.array(alpha_dot_principal_rad_s, dtype=float)
    return alpha_g, _rates(alpha_principal_rad, alpha_dot_principal_rad_s, alpha_g, d.T)


def history_to_given(history: TimeHistory, dcm_body_from_given: npt.ArrayLike) -> TimeHistory:
    """The same time history with its attitude, rates and body-axis vectors of and in the given axes.

    alpha_rad: 1-2-3 angles of the given axes relative to LVLH (rad), from the quaternion when the
    history has one (the nonlinear model); alpha_dot_rad_s: their rates (rad/s; NaN where the given
    or the principal angles are at alpha_y = +-90 deg); omega_rad_s (rad/s) and torque_n_m (N m):
    D^T times the principal components; quaternion: of A_G/LVLH. The Jacobi integral, a scalar, and
    the diagnostics are unchanged.
    """
    d = _dcm(dcm_body_from_given)
    if _same_axes(d):
        return history
    quaternion = None
    if history.quaternion is not None:
        # A_G/LVLH = D^T A_P/LVLH: the Hamilton product q_P (x) q(D^T), since A(p (x) q) = A(q) A(p)
        quaternion = quaternion_multiply(np.asarray(history.quaternion, dtype=float), quaternion_from_dcm(d.T))
        quaternion *= np.where(quaternion[..., :1] < 0, -1.0, 1.0)
        alpha = euler_123_from_dcm(dcm_from_quaternion(quaternion))
    else:
        alpha = alpha_to_given(history.alpha_rad, d)
    return dataclasses.replace(
        history,
        alpha_rad=alpha,
        alpha_dot_rad_s=_rates(history.alpha_rad, history.alpha_dot_rad_s, alpha, d.T),
        omega_rad_s=vectors_to_given(history.omega_rad_s, d),
        torque_n_m=vectors_to_given(history.torque_n_m, d),
        quaternion=quaternion,
    )
