"""Stability conditions of the undamped gyrostat (a pitch wheel, no damper) and its stability map."""

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from core.body.inertia import k_parameters, moments_from_k
from core.gyrostat.inputs import wheel_parameter
from core.stability.classification import (
    BOUNDARY_TOL,
    NEUTRAL,
    STABLE,
    UNSTABLE,
    kz_from_kx_ky,
    mode_codes,
    overall_code,
)


@dataclass(frozen=True)
class GyrostatConditions:
    """Stability conditions of the undamped gyrostat (pitch wheel), each must be > 0.

    Derivation (PHYSICS.md's wheel equations; Hughes, "Spacecraft Attitude Dynamics", ch. 9 treats
    the gyrostat in orbit the same way): with x = lambda^2 / n^2 and
        A = Kx + hz / (n Ix),   B = Ky + hz / (n Iy)
    the roll-yaw pair [ax, ay] ~ e^(lambda t) gives
        (x + A) ax + (A - 1) (lambda/n) ay = 0
        (1 - B) (lambda/n) ax + (x + B + 3 Ky) ay = 0
    whose determinant is the quartic
        x^2 + (1 + 3 Ky + A B) x + A (B + 3 Ky) = 0.
    Both roots x must be real and negative: b = 1 + 3Ky + AB > 0, d = A (B + 3Ky) > 0,
    b^2 - 4 d > 0. Pitch (Iz az'' = 3 n^2 (Ix - Iy) az) is untouched by hz: Kz > 0. With hz = 0:
    A = Kx, B = Ky, d = 4 KxKy and the classic four conditions.

    Attributes
    ----------
    wheel_parameter : float  h_hat = hz / (n Iz) (dimensionless).
    a_coefficient, b_coefficient : float  A and B above (dimensionless).
    pitch, roll_yaw_product, roll_yaw_sum, roll_yaw_discriminant : float  Kz, d, b, b^2 - 4d
        (dimensionless); each must be > 0 (CONDITION_EXPRESSIONS).
    verdict : str  'unstable' if one is < -tol, 'stable' if all are > tol, else 'neutral'.
    """

    wheel_parameter: float
    a_coefficient: float
    b_coefficient: float
    pitch: float
    roll_yaw_product: float
    roll_yaw_sum: float
    roll_yaw_discriminant: float
    verdict: str


CONDITION_EXPRESSIONS = {
    "pitch": "Kz > 0",
    "roll_yaw_product": "A (B + 3 Ky) > 0",
    "roll_yaw_sum": "1 + 3 Ky + A B > 0",
    "roll_yaw_discriminant": "(1 + 3 Ky + A B)^2 - 4 A (B + 3 Ky) > 0",
}
"""GyrostatConditions field -> the condition it holds, A = Kx + hz / (n Ix), B = Ky + hz / (n Iy)."""


def gyrostat_condition_values(kx: npt.ArrayLike, ky: npt.ArrayLike, kz: npt.ArrayLike,
                              h_hat: npt.ArrayLike) -> tuple[Any, Any, Any, Any]:
    """(Kz, d, b, b^2 - 4d) of GyrostatConditions from K and h_hat = hz / (n Iz), elementwise.

    hz / (n Ix) = h_hat Iz / Ix and hz / (n Iy) = h_hat Iz / Iy, the ratios from K
    (core.body.inertia.moments_from_k).
    """
    kx, ky, kz, h_hat = (np.asarray(v, dtype=float) for v in (kx, ky, kz, h_hat))
    ix, iy, iz = moments_from_k(kx, ky)
    a = kx + h_hat * iz / ix
    b = ky + h_hat * iz / iy
    d = a * (b + 3.0 * ky)
    s = 1.0 + 3.0 * ky + a * b
    return kz, d, s, s * s - 4.0 * d


def gyrostat_mode_codes(kx: npt.ArrayLike, ky: npt.ArrayLike, kz: npt.ArrayLike, h_hat: npt.ArrayLike,
                        tol: float = BOUNDARY_TOL) -> tuple[np.ndarray, np.ndarray]:
    """Per-mode verdict codes (pitch, roll_yaw) with a pitch wheel h_hat = hz / (n Iz), elementwise.

    Codes as core.stability.classification.mode_codes (0 stable, 1 neutral, 2 unstable), for the stability map
    with a wheel. Pitch is core.stability.classification's (hz does not enter it). Roll-yaw, from the quartic of
    GyrostatConditions: stable when d, b and b^2 - 4d all exceed tol; neutral on d = 0 (a zero root)
    with b >= -tol, or on b^2 = 4d inside (a repeated pair); unstable otherwise. With h_hat = 0
    this is core.stability.classification.mode_codes away from the boundaries.
    """
    pitch, _ = mode_codes(kx, ky, kz, tol=tol)
    _, d, b, disc = gyrostat_condition_values(kx, ky, kz, h_hat)
    ry = np.full(np.shape(d), UNSTABLE, dtype=np.int8)
    ry = np.where((np.abs(d) <= tol) & (b > -tol), NEUTRAL, ry)
    interior = (d > tol) & (b > tol)
    ry = np.where(interior & (disc > tol), STABLE, ry)
    ry = np.where(interior & (np.abs(disc) <= tol), NEUTRAL, ry)
    return pitch, ry.astype(np.int8)


def gyrostat_stability_map(kx: np.ndarray, ky: np.ndarray, h_hat: float, tol: float = BOUNDARY_TOL) -> dict:
    """Verdict codes of (Kx, Ky) points with a pitch wheel h_hat = hz / (n Iz): the map with a wheel.

    As core.stability.classification.stability_map without region_id (the diagram's regions are those of the
    rigid body; a wheel moves the roll-yaw boundaries, docs/physics.md#gyrostat-stability): dict of
    kz, pitch, roll_yaw (:func:`gyrostat_mode_codes`) and verdict (core.stability.classification.overall_code).
    With h_hat = 0 the codes are core.stability.classification.stability_map's away from the boundaries.
    """
    kx = np.asarray(kx, dtype=float)
    ky = np.asarray(ky, dtype=float)
    kz = kz_from_kx_ky(kx, ky)
    with np.errstate(divide="ignore", invalid="ignore"):  # moments_from_k is singular at KxKy = 1
        pitch, ry = gyrostat_mode_codes(kx, ky, kz, h_hat, tol)
    return {"kz": kz, "verdict": overall_code(pitch, ry), "pitch": pitch, "roll_yaw": ry}


def gyrostat_conditions(moments: Sequence[float] | np.ndarray, n_rad_s: float, hz_n_m_s: float,
                        tol: float = BOUNDARY_TOL) -> "GyrostatConditions":
    """GyrostatConditions of a body with a pitch wheel hz (N m s); verdict as core.stability.classification."""
    ix, iy, iz = (float(v) for v in moments)
    n = float(n_rad_s)
    kx, ky, kz = (float(v) for v in k_parameters(ix, iy, iz))
    a = kx + hz_n_m_s / (n * ix)
    b = ky + hz_n_m_s / (n * iy)
    d = a * (b + 3.0 * ky)
    s = 1.0 + 3.0 * ky + a * b
    disc = s * s - 4.0 * d
    values = (kz, d, s, disc)
    if min(values) < -tol:
        verdict = "unstable"
    elif min(values) > tol:
        verdict = "stable"
    else:
        verdict = "neutral"
    return GyrostatConditions(wheel_parameter(hz_n_m_s, n, iz), a, b, kz, d, s, disc, verdict)
