"""Inertia: validation, principal axes of a tensor, K parameters.

Units: kg m^2. Body axes x, y, z are principal axes at the nominal attitude.
"""

import math
from collections.abc import Sequence
from itertools import permutations
from typing import cast

import numpy as np
import numpy.typing as npt

from core._records import frozen_dataclass
from core._types import FloatArray, Real, Vector
from core._validate import finite_array
from core.errors import InertiaNotPhysicalError

SYMMETRY_RTOL = 1e-9
"""A tensor counts as symmetric when max |J - J^T| <= SYMMETRY_RTOL * max |J|."""

TRIANGLE_RTOL = 1e-12
"""Triangle inequalities Ix + Iy >= Iz (and cyclic) are checked with this slack relative to
Ix + Iy + Iz, so a flat plate (equality) given to machine precision is accepted."""

_AXES = "xyz"


@frozen_dataclass
class PrincipalInertia:
    """Principal moments assigned to body axes and the rotation that found them.

    Attributes
    ----------
    moments_kg_m2 : (3,) array  Ix, Iy, Iz about body x, y, z (kg m^2).
    dcm_body_from_given : (3, 3) array  Rotation mapping components in the frame of the given
        tensor to body (principal) components: diag(moments) = A J A^T. Identity for moments.
    tensor_kg_m2 : (3, 3) array  The tensor as given (symmetrised).
    """

    moments_kg_m2: np.ndarray
    dcm_body_from_given: np.ndarray
    tensor_kg_m2: np.ndarray


def check_triangle(moments: Vector, name: str = "inertia_kg_m2") -> None:
    """Raise InertiaNotPhysicalError naming the first violated triangle inequality."""
    ix, iy, iz = (float(v) for v in moments)
    slack = TRIANGLE_RTOL * (ix + iy + iz)
    for (a, b, c), (va, vb, vc) in (
        (("Ix", "Iy", "Iz"), (ix, iy, iz)),
        (("Iy", "Iz", "Ix"), (iy, iz, ix)),
        (("Iz", "Ix", "Iy"), (iz, ix, iy)),
    ):
        if va + vb < vc - slack:
            raise InertiaNotPhysicalError(
                f"{name} violates the triangle inequality: {a} + {b} = {va + vb:.6g} < {c} = {vc:.6g}"
            )


def checked_moments(moments: npt.ArrayLike, name: str = "inertia_kg_m2") -> tuple[float, float, float]:
    """Validate principal moments [Ix, Iy, Iz] (kg m^2) and return them as three Python floats.

    Raises
    ------
    InertiaNotPhysicalError  if not three finite positive numbers obeying the triangle inequalities.
    """
    values: Sequence[float]
    if _three_finite_floats(moments):
        values = cast(Sequence[float], moments)
    else:
        values = finite_array(moments, name, shape=(3,), error=InertiaNotPhysicalError).tolist()
    for axis, v in zip(_AXES, values, strict=True):
        if not v > 0:
            raise InertiaNotPhysicalError(f"{name}: I{axis} must be positive, found {v:g}")
    check_triangle(values, name)
    ix, iy, iz = values
    return float(ix), float(iy), float(iz)


def principal_moments(moments: npt.ArrayLike, name: str = "inertia_kg_m2") -> FloatArray:
    """checked_moments as a float array (kg m^2)."""
    return np.array(checked_moments(moments, name), dtype=float)


def _three_finite_floats(value: object) -> bool:
    """True for a list or tuple of three finite Python floats: the usual input, checked without numpy."""
    return (isinstance(value, (list, tuple)) and len(value) == 3
            and all(type(v) is float and math.isfinite(v) for v in value))


def _nearest_assignment(vectors):
    """Permutation and signs of eigenvector columns closest to the identity, det +1."""
    best: tuple[int, ...] = (0, 1, 2)
    best_score = -1.0
    for perm in permutations(range(3)):
        score = sum(abs(vectors[i, perm[i]]) for i in range(3))
        if score > best_score + 1e-12:
            best, best_score = perm, score
    v = vectors[:, list(best)].copy()
    signs = np.where(np.diag(v) < 0, -1.0, 1.0)
    v *= signs
    if np.linalg.det(v) < 0:
        weakest = int(np.argmin(np.abs(np.diag(v))))
        v[:, weakest] *= -1.0
    return list(best), v


def principal_axes(tensor: npt.ArrayLike, name: str = "inertia_kg_m2") -> PrincipalInertia:
    """Principal moments and axes of a symmetric 3x3 inertia tensor (kg m^2).

    The principal axis nearest to each given axis becomes body x, y, z (the assignment that
    maximises the summed |cosines|), signed so the rotation is proper.

    Returns
    -------
    PrincipalInertia
    """
    j = finite_array(tensor, name, shape=(3, 3), error=InertiaNotPhysicalError)
    scale = float(np.max(np.abs(j)))
    asym = float(np.max(np.abs(j - j.T)))
    if scale == 0.0 or asym > SYMMETRY_RTOL * scale:
        if scale == 0.0:
            raise InertiaNotPhysicalError(f"{name} must be positive definite, found the zero tensor")
        i, k = np.unravel_index(np.argmax(np.abs(j - j.T)), j.shape)
        raise InertiaNotPhysicalError(
            f"{name} must be symmetric: expected |J - J^T| <= {SYMMETRY_RTOL:g} * max|J|, found "
            f"J[{i}][{k}] = {j[i, k]:.6g} but J[{k}][{i}] = {j[k, i]:.6g}"
        )
    j = 0.5 * (j + j.T)
    w, v = np.linalg.eigh(j)
    if not w[0] > 0:
        raise InertiaNotPhysicalError(
            f"{name} must be positive definite: expected all principal moments > 0, found {w.tolist()}"
        )
    perm, dcm_given_from_body = _nearest_assignment(v)
    moments = w[perm]
    check_triangle(moments, name + " (principal moments)")
    return PrincipalInertia(moments_kg_m2=moments, dcm_body_from_given=dcm_given_from_body.T, tensor_kg_m2=j)


_IDENTITY = np.eye(3)


def _from_moments(m: FloatArray) -> PrincipalInertia:
    # I * m is diag(m) in one ufunc call: the moments are finite and positive, so 0 * m is +0.0
    return PrincipalInertia(moments_kg_m2=m, dcm_body_from_given=_IDENTITY.copy(), tensor_kg_m2=_IDENTITY * m)


def inertia_from_input(value: npt.ArrayLike, name: str = "inertia_kg_m2") -> PrincipalInertia:
    """Accept [Ix, Iy, Iz] or a 3x3 tensor; return PrincipalInertia."""
    if _three_finite_floats(value):
        return _from_moments(principal_moments(value, name))
    a = np.asarray(value, dtype=object)
    if a.shape == (3,):
        return _from_moments(principal_moments(value, name))
    if a.shape == (3, 3):
        return principal_axes(value, name)
    raise InertiaNotPhysicalError(
        f"{name} must be [Ix, Iy, Iz] or a 3x3 tensor, found an array of shape {a.shape}"
    )


def k_parameters(ix: Real, iy: Real, iz: Real) -> tuple[Real, Real, Real]:
    """K parameters Kx = (Iz-Iy)/Ix, Ky = (Iz-Ix)/Iy, Kz = (Iy-Ix)/Iz (dimensionless).

    Works elementwise on arrays of moments (kg m^2).
    """
    if not (type(ix) is float and type(iy) is float and type(iz) is float):  # floats: plain arithmetic, same values
        ix, iy, iz = (np.asarray(v, dtype=float) for v in (ix, iy, iz))
    return (iz - iy) / ix, (iz - ix) / iy, (iy - ix) / iz


def moments_from_k(kx: npt.ArrayLike, ky: npt.ArrayLike, ix: Real = 1.0) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Principal moments (kg m^2) with the given Kx, Ky, scaled so that Ix = ix.

    From Iz - Iy = Kx Ix and Iz - Ix = Ky Iy: Iy = Ix (1 - Kx) / (1 - Ky), Iz = Iy + Kx Ix.
    Every (Kx, Ky) in the open square |Kx|, |Ky| < 1 is a physical body.
    """
    kx = np.asarray(kx, dtype=float)
    ky = np.asarray(ky, dtype=float)
    iy = ix * (1.0 - kx) / (1.0 - ky)
    return np.broadcast_to(ix, kx.shape) * 1.0, iy, iy + kx * ix
