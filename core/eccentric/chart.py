"""The Kz x e chart of the odd periodic pitch libration continued from the circular orbit.

Per column Kz the compiled continuation of core.eccentric.pitch (_chart_kernel) follows the branch up the
sorted eccentricities; per found point one orbit with the variational equation gives the monodromy and its
Floquet multipliers (core.eccentric.pitch's module docstring has the equations). The kernels stay in
core.eccentric.pitch (numba's cache tracks one file); this module is the Python side of the chart.
"""

from dataclasses import dataclass

import numpy as np

from core._types import FloatArray, Real, Vector
from core.eccentric.pitch import (
    MULTIPLIER_TOL,
    PITCH_INDEX,
    ROLL_YAW_INDEX,
    RTOL,
    _chart_kernel,
    check_eccentricity,
    check_kz,
    pitch_solution,
)
from core.errors import InputError


def ky_from_kz_kx(kz: Real, kx: Real) -> FloatArray:
    """Ky of a body with the given Kz and Kx: Kz = (Ky - Kx) / (1 - Kx Ky) solved for Ky."""
    return (np.asarray(kz, dtype=float) + kx) / (1.0 + kx * np.asarray(kz, dtype=float))


def kx_from_kz_ky(kz: Real, ky: Real) -> FloatArray:
    """Kx of a body with the given Kz and Ky."""
    return (np.asarray(ky, dtype=float) - kz) / (1.0 - ky * np.asarray(kz, dtype=float))


@dataclass(frozen=True)
class EccentricChart:
    """Periodic pitch solution and its stability on a grid; arrays indexed [e index][kz index].

    Attributes
    ----------
    kz : (M,) array  Kz values, the columns (dimensionless).
    eccentricity : (N,) array  e values, the rows (dimensionless), increasing.
    found : (N, M) bool  Whether the branch continued from the circular orbit reaches the point.
    amplitude_rad : (N, M)  Largest |alpha| (rad); NaN where not found.
    alpha_dot0 : (N, M)  alpha'(0) (rad/rad); NaN where not found.
    stable_pitch : (N, M) bool  Pitch multipliers on the unit circle (False where not found).
    max_multiplier_pitch : (N, M)  Largest |multiplier| of pitch (dimensionless); NaN where not found.
    stable_roll_yaw : (N, M) bool or None  Roll-yaw multipliers on the unit circle (three-axis only).
    max_multiplier_roll_yaw : (N, M) or None
    kx, ky : (M,) arrays or None  Inertia ratios of the three-axis analysis per column.
    periodicity_error_rad : (N, M)  One-orbit return error (rad).
    integrator_steps : int  DOP853 steps taken (count).
    trace_pitch : (N, M)  tr M of the pitch monodromy (dimensionless); NaN where not found. det M = 1, so the pitch
        is stable for |tr M| < 2 and |tr M| - 2 changes sign linearly across a tongue's edge (tr M = -2, a
        period doubling) or a fold (tr M = +2): its zero contour draws the edges between grid points.
    """

    kz: np.ndarray
    eccentricity: np.ndarray
    found: np.ndarray
    amplitude_rad: np.ndarray
    alpha_dot0: np.ndarray
    stable_pitch: np.ndarray
    max_multiplier_pitch: np.ndarray
    stable_roll_yaw: np.ndarray | None
    max_multiplier_roll_yaw: np.ndarray | None
    kx: np.ndarray | None
    ky: np.ndarray | None
    periodicity_error_rad: np.ndarray
    integrator_steps: int
    trace_pitch: np.ndarray | None = None


def _max_modulus(mono):
    """Largest |eigenvalue| of each matrix of a stack (..., r, r); NaN rows stay NaN."""
    out = np.full(mono.shape[:-2], np.nan)
    ok = np.all(np.isfinite(mono), axis=(-2, -1))
    if np.any(ok):
        out[ok] = np.max(np.abs(np.linalg.eigvals(mono[ok])), axis=-1)
    return out


def stability_chart(kz: Vector | float, eccentricity: Vector | float, three_axis_kx: float | None = None,
                    three_axis_ky: float | None = None, rtol: float = RTOL) -> EccentricChart:
    """The Kz x e chart: periodic solution, amplitude, planar (and three-axis) stability per point.

    Parameters
    ----------
    kz : (M,) array  Kz values (dimensionless), each in [-1, 1].
    eccentricity : (N,) array  e values in [0, 1) (dimensionless), any order (sorted inside).
    three_axis_kx, three_axis_ky : float or None  For the three-axis analysis, give one: the Kx (or Ky)
        every column shares; the other follows from Kz. Columns whose other ratio leaves [-1, 1] are
        not physical: their roll-yaw entries are False / NaN.
    rtol : float  Integrator tolerance (rad).
    """
    kzs = np.array([check_kz(v, "kz") for v in np.atleast_1d(kz)], dtype=float)
    es = np.array([check_eccentricity(v) for v in np.atleast_1d(eccentricity)], dtype=float)
    if three_axis_kx is not None and three_axis_ky is not None:
        raise InputError("give three_axis_kx or three_axis_ky, not both")
    order = np.argsort(es, kind="stable")
    e_sorted = np.ascontiguousarray(es[order])
    three = three_axis_kx is not None or three_axis_ky is not None
    if three_axis_kx is not None:
        kxs = np.full(kzs.shape, check_kz(three_axis_kx, "three_axis_kx"))
        kys = ky_from_kz_kx(kzs, kxs)
    elif three_axis_ky is not None:
        kys = np.full(kzs.shape, check_kz(three_axis_ky, "three_axis_ky"))
        kxs = kx_from_kz_ky(kzs, kys)
    else:
        kxs = kys = np.zeros_like(kzs)
    physical = np.isfinite(kxs) & np.isfinite(kys) & (np.abs(kxs) <= 1.0) & (np.abs(kys) <= 1.0)
    rows = 6 if three else 2
    n, m = es.size, kzs.size
    found = np.zeros((n, m), dtype=bool)
    s = np.full((n, m), np.nan)
    amp = np.full((n, m), np.nan)
    mono = np.full((n, m, rows, rows), np.nan)
    per = np.full((n, m), np.nan)
    steps = np.zeros(m, dtype=np.int64)
    _chart_kernel(kzs, e_sorted, np.where(physical, kxs, 0.0), np.where(physical, kys, 0.0), rows, rtol,
                  found, s, amp, mono, per, steps)
    inverse = np.empty_like(order)
    inverse[order] = np.arange(order.size)
    found, s, amp, mono, per = (x[inverse] for x in (found, s, amp, mono, per))
    if three:
        mp = mono[..., PITCH_INDEX, :][..., PITCH_INDEX]
        mr = mono[..., ROLL_YAW_INDEX, :][..., ROLL_YAW_INDEX]
        mr = np.where(physical[None, :, None, None], mr, np.nan)
    else:
        mp, mr = mono, None
    max_p = _max_modulus(mp)
    stable_p = found & (np.abs(max_p - 1.0) <= MULTIPLIER_TOL)
    max_r = stable_r = None
    if three:
        max_r = _max_modulus(mr)
        stable_r = found & physical[None, :] & (np.abs(max_r - 1.0) <= MULTIPLIER_TOL)
    return EccentricChart(
        kz=kzs, eccentricity=es, found=found, amplitude_rad=amp, alpha_dot0=s, stable_pitch=stable_p,
        max_multiplier_pitch=max_p, stable_roll_yaw=stable_r, max_multiplier_roll_yaw=max_r,
        kx=kxs if three else None, ky=kys if three else None, periodicity_error_rad=per,
        integrator_steps=int(steps.sum()), trace_pitch=np.trace(mp, axis1=-2, axis2=-1),
    )


def warm_up() -> None:
    """Compile (or load from numba's cache) the kernels of core.eccentric.pitch; returns nothing."""
    stability_chart([0.5], [0.0, 0.01])
    stability_chart([0.5], [0.01], three_axis_kx=0.5)
    pitch_solution(0.5, 0.01, 0.0, np.array([0.0, 1.0]))


DEFAULT_KZ_CELLS = ((0.0, 0.2, 14), (0.2, 0.45, 10), (0.45, 0.7, 5), (0.7, 0.9, 8), (0.9, 1.0, 4))
"""(from, to, cells) of the default Kz columns: 41 cells tiling (0, 1], the pitch-stable part, finer where the
chart changes: the first tongue Kz = 1/12 +- e/8 (to 0.15 at e = 0.5), the resonance 3 Kz = 1 and the fold of the
branch just above it, the tongue from sqrt(3 Kz) = 3/2 bending from 0.75 to about 0.85 (dimensionless)."""


def default_kz() -> FloatArray:
    """The default Kz columns (dimensionless): the centres of the DEFAULT_KZ_CELLS cells, increasing."""
    edges = np.unique(np.concatenate([np.linspace(a, b, n + 1) for a, b, n in DEFAULT_KZ_CELLS]))
    return 0.5 * (edges[1:] + edges[:-1])

