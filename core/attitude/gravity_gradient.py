"""Gravity-gradient torque: first-order formula, linearised form, exact point-mass integral.

Units: N m, body components. c is the unit radial vector (from the central body to the
spacecraft) in body axes, c = A_B/LVLH [1, 0, 0]^T, the first column of A_123(alpha).
"""

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from core._types import FloatArray, Real, Vector
from core._validate import finite_array
from core.attitude.frames import a_123
from core.errors import MassModelError


def gg_torque(moments: Vector, c: npt.ArrayLike, mu_m3_s2: float, radius_m: Real) -> FloatArray:
    """First-order GG torque for principal moments (N m), elementwise over c.

    M = 3 mu / R^3 [(Iz - Iy) c2 c3, (Ix - Iz) c1 c3, (Iy - Ix) c1 c2]  (docs/physics.md#gravity-gradient-torque).

    Parameters
    ----------
    moments : (3,) array  Ix, Iy, Iz (kg m^2).
    c : (..., 3) array  Unit radial vector in body axes.
    mu_m3_s2 : float  Gravitational parameter (m^3/s^2).
    radius_m : float or array  Distance from the body's centre (m).
    """
    ix, iy, iz = (float(v) for v in moments)
    c = np.asarray(c, dtype=float)
    k = 3.0 * mu_m3_s2 / np.asarray(radius_m, dtype=float) ** 3
    k = np.asarray(k)[..., None] if np.ndim(k) else k
    return k * np.stack(
        [(iz - iy) * c[..., 1] * c[..., 2], (ix - iz) * c[..., 0] * c[..., 2], (iy - ix) * c[..., 0] * c[..., 1]],
        axis=-1,
    )


def gg_torque_tensor(tensor: npt.ArrayLike, c: npt.ArrayLike, mu_m3_s2: float, radius_m: Real) -> FloatArray:
    """First-order GG torque for a full inertia tensor: M = 3 mu / R^3 c x (J c) (N m)."""
    j = np.asarray(tensor, dtype=float)
    c = np.asarray(c, dtype=float)
    jc = np.einsum("ij,...j->...i", j, c)
    return 3.0 * mu_m3_s2 / radius_m**3 * np.cross(c, jc)


def radial_unit_vector(alpha: npt.ArrayLike) -> FloatArray:
    """c = A_123(alpha) [1, 0, 0]^T, the radial direction in body axes (..., 3)."""
    return a_123(alpha)[..., :, 0]


def gg_torque_at_attitude(moments: Vector, alpha: npt.ArrayLike, mu_m3_s2: float,
                          radius_m: Real) -> FloatArray:
    """First-order GG torque (N m) at 1-2-3 attitude alpha (rad) relative to LVLH."""
    return gg_torque(moments, radial_unit_vector(alpha), mu_m3_s2, radius_m)


def gg_torque_linearised(moments: Vector, alpha: npt.ArrayLike, n_rad_s: float) -> FloatArray:
    """Linearised GG torque M = 3 n^2 [0, (Ix - Iz) ay, (Ix - Iy) az] (N m).

    Valid for small angles on a circular orbit, n^2 = mu / R^3 (docs/physics.md#gravity-gradient-torque).
    """
    ix, iy, iz = (float(v) for v in moments)
    a = np.asarray(alpha, dtype=float)
    k = 3.0 * n_rad_s**2
    return np.stack([np.zeros_like(a[..., 0]), k * (ix - iz) * a[..., 1], k * (ix - iy) * a[..., 2]], axis=-1)


@dataclass(frozen=True)
class PointMassProperties:
    """Mass properties of a point-mass model.

    total_mass_kg : float; center_of_mass_m : (3,) in the given axes (m);
    inertia_tensor_kg_m2 : (3, 3) about the centre of mass, same axes;
    positions_from_com_m : (N, 3) positions relative to the centre of mass (m).
    """

    total_mass_kg: float
    center_of_mass_m: np.ndarray
    inertia_tensor_kg_m2: np.ndarray
    positions_from_com_m: np.ndarray


def point_mass_properties(masses_kg: npt.ArrayLike, positions_m: npt.ArrayLike) -> PointMassProperties:
    """Total mass, centre of mass and inertia tensor about it: J = sum m (|r|^2 E - r r^T)."""
    m = finite_array(masses_kg, "masses mass_kg", error=MassModelError)
    p = finite_array(positions_m, "masses position_m", error=MassModelError)
    if m.ndim != 1 or m.size == 0:
        raise MassModelError(f"masses must be a non-empty list, found {m.size} entries")
    if p.shape != (m.size, 3):
        raise MassModelError(f"each mass needs a position [x, y, z] in m, found positions of shape {p.shape}")
    if np.any(m <= 0):
        raise MassModelError(f"every mass_kg must be positive, found {m[m <= 0].tolist()}")
    total = float(m.sum())
    com = (m[:, None] * p).sum(axis=0) / total
    r = p - com
    r2 = np.sum(r * r, axis=1)
    j = np.sum(m[:, None, None] * (r2[:, None, None] * np.eye(3) - r[:, :, None] * r[:, None, :]), axis=0)
    return PointMassProperties(total, com, j, r)


def gg_torque_point_masses(masses_kg: npt.ArrayLike, positions_m: npt.ArrayLike, c: npt.ArrayLike, mu_m3_s2: float,
                           radius_m: float) -> FloatArray:
    """Exact GG torque (N m) on point masses about their centre of mass.

    M = -sum_i r_i x mu m_i (R + r_i) / |R + r_i|^3 with R = radius_m * c (body axes) and r_i
    measured from the centre of mass (docs/physics.md#two-mass-example). Since
    sum m_i r_i = 0 and r_i x r_i = 0, M = -mu sum m_i (r_i x R) (|R + r_i|^-3 - R^-3); the
    bracket is evaluated as expm1(-3/2 log1p(x)) / R^3, x = (2 R.r + r^2) / R^2, so no
    cancellation spoils the result for a small body.
    """
    props = point_mass_properties(masses_kg, positions_m)
    m = np.asarray(masses_kg, dtype=float)
    r = props.positions_from_com_m
    c = np.asarray(c, dtype=float)
    big_r = radius_m * c
    x = (2.0 * (r @ big_r) + np.sum(r * r, axis=1)) / radius_m**2
    at_centre = ~(x > -1.0)  # |R + r_i|^2 = R^2 (1 + x): the mass sits at the attracting centre
    if np.any(at_centre):
        i = int(np.argmax(at_centre))
        raise MassModelError(
            f"mass {i} lies at the centre of the central body (|R + r| = 0): expected every mass away from "
            f"it, found position {np.asarray(positions_m, dtype=float)[i].tolist()} m at orbit radius {radius_m:.6g} m"
        )
    bracket = np.expm1(-1.5 * np.log1p(x)) / radius_m**3
    return -mu_m3_s2 * np.sum((m * bracket)[:, None] * np.cross(r, big_r), axis=0)
