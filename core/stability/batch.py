"""Stability of many designs at once: K parameters, verdicts, regions, frequencies, margins.

One call answers up to MAX_ROWS designs given as an (N, 3) array of principal moments
[Ix, Iy, Iz] (kg m^2), with one mean motion for all rows or one per row (rad/s). Rows that
cannot be a physical body are reported one by one (message as core.body.inertia.principal_moments
would raise it) and the other rows are answered as usual.

Row by row the results are those of core.stability.classification.classify and core.linear.rigid_body.natural_modes
(gravity-gradient model): the verdicts come from the same vectorised functions (mode_codes,
condition_values, and region_ids_from_codes, region_ids' table form) and the frequencies from
the same root formulas.
Work is done in chunks of CHUNK_ROWS rows so the temporaries stay in cache.
"""

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from core._validate import positive_float
from core.body.inertia import TRIANGLE_RTOL, k_parameters, principal_moments
from core.errors import InertiaNotPhysicalError, InputError, OrbitNotPhysicalError
from core.gyrostat.model import gyrostat_condition_values, gyrostat_mode_codes
from core.stability.classification import (
    BOUNDARY_TOL,
    VERDICTS,
    condition_values,
    mode_codes,
    overall_code,
    region_ids_from_codes,
)
from core.stability.k_plane import BOUNDARY_KEYS, nearest_boundary_distance, signed_margin

MAX_ROWS = 100_000
"""Default limit on rows per call (the service's request limit)."""

CHUNK_ROWS = 8192
"""Rows per chunk: 8192 float64 values are 64 KiB per temporary, so the ~20 temporaries of a
chunk stay in L2 cache; measured 2-3x faster than whole-array passes at 100,000 rows."""

INVALID = -1
"""Code in verdict, pitch, roll_yaw, region_id and nearest_boundary for a row with an error."""

MODE_NAMES = ("pitch", "roll_yaw_fast", "roll_yaw_slow")
CONDITION_NAMES = ("pitch", "roll_yaw_product", "roll_yaw_sum", "roll_yaw_discriminant")
"""Column names of frequencies/growth rates and of conditions (as in core.stability.classification.classify)."""


@dataclass(frozen=True)
class RowError:
    """A row that is not a physical design: its index and the reason."""

    row: int
    message: str


@dataclass(frozen=True)
class BatchStability:
    """Stability of N designs, one entry per row (row order as given).

    Attributes
    ----------
    valid : (N,) bool  False for rows listed in ``errors``; their numbers are NaN and codes INVALID.
    errors : tuple of RowError
    mean_motion_rad_s : (N,) float  (rad/s)
    k : (N, 3) float  Kx, Ky, Kz (dimensionless).
    verdict, pitch, roll_yaw : (N,) int8  0 stable, 1 neutral, 2 unstable (VERDICTS), -1 error.
    region_id : (N,) int8  1-8 of the diagram, 0 on a boundary, -1 error.
    frequencies_rad_s : (N, 3) float  |Im lambda| per mode (MODE_NAMES), NaN where the mode
        does not oscillate (a real or zero root).
    growth_rates_1_s : (N, 3) float  |Re lambda| per mode (1/s); > 0 diverges.
    conditions : (N, 4) float  margins: the condition values (CONDITION_NAMES): Kz, KxKy,
        1 + 3Ky + KxKy, (1 + 3Ky + KxKy)^2 - 16 KxKy; each > 0 for stability.
    boundary_distance : (N,) float  margins: Euclidean distance in the Kx-Ky plane to the
        nearest boundary (core.stability.k_plane).
    nearest_boundary : (N,) int8  index into BOUNDARY_KEYS, -1 for an error row.
    stability_margin : (N,) float  margins: boundary_distance signed by the verdict (dimensionless):
        + for a stable design, - for an unstable one, 0 for a neutral one (on a boundary), as
        core.stability.k_plane.signed_margin; NaN on an error row.

    Parts not requested (frequencies=False, margins=False) are read-only arrays of NaN
    (nearest_boundary: -1).
    tol : float  boundary half-width used (core.stability.classification.BOUNDARY_TOL).
    """

    valid: np.ndarray
    errors: tuple
    mean_motion_rad_s: np.ndarray
    k: np.ndarray
    verdict: np.ndarray
    pitch: np.ndarray
    roll_yaw: np.ndarray
    region_id: np.ndarray
    frequencies_rad_s: np.ndarray
    growth_rates_1_s: np.ndarray
    conditions: np.ndarray
    boundary_distance: np.ndarray
    nearest_boundary: np.ndarray
    tol: float
    stability_margin: np.ndarray

    def __len__(self):
        return self.valid.size

    def row(self, i: int) -> dict[str, Any]:
        """Plain Python values of row i (names as in the service), or its error."""
        i = int(i)
        if not self.valid[i]:
            return {"row": i, "error": next(e.message for e in self.errors if e.row == i)}

        def num(x: float) -> float | None:
            x = float(x)
            return None if np.isnan(x) else x

        nb = int(self.nearest_boundary[i])
        return {
            "row": i,
            "k": [float(v) for v in self.k[i]],
            "verdict": VERDICTS[self.verdict[i]],
            "pitch": VERDICTS[self.pitch[i]],
            "roll_yaw": VERDICTS[self.roll_yaw[i]],
            "region_id": int(self.region_id[i]) or None,
            "frequencies_rad_s": {m: num(v) for m, v in zip(MODE_NAMES, self.frequencies_rad_s[i], strict=True)},
            "growth_rates_1_s": {m: num(v) for m, v in zip(MODE_NAMES, self.growth_rates_1_s[i], strict=True)},
            "conditions": {c: num(v) for c, v in zip(CONDITION_NAMES, self.conditions[i], strict=True)},
            "boundary_distance": num(self.boundary_distance[i]),
            "nearest_boundary": BOUNDARY_KEYS[nb] if nb >= 0 else None,
        }


def _inertia_array(inertias, max_rows):
    try:
        a = np.asarray(inertias, dtype=float)
    except (TypeError, ValueError):
        raise InertiaNotPhysicalError(
            "inertia_kg_m2 must be an array of numbers, one [Ix, Iy, Iz] row per design") from None
    if a.ndim != 2 or a.shape[1] != 3 or a.shape[0] == 0:
        raise InertiaNotPhysicalError(f"inertia_kg_m2 must have shape (N, 3) with N >= 1, found shape {a.shape}")
    if max_rows is not None and a.shape[0] > max_rows:
        raise InputError(f"inertia_kg_m2 has too many rows: expected at most {max_rows}, found {a.shape[0]}")
    return a


def _mean_motion_array(mean_motion_rad_s, n_rows):
    try:
        n = np.asarray(mean_motion_rad_s, dtype=float)
    except (TypeError, ValueError):
        raise OrbitNotPhysicalError(
            f"mean_motion_rad_s must be a number or one per row, found {mean_motion_rad_s!r}") from None
    if n.ndim == 0:
        return np.full(n_rows, positive_float(n, "mean_motion_rad_s", OrbitNotPhysicalError))
    if n.shape != (n_rows,):
        raise OrbitNotPhysicalError(f"mean_motion_rad_s must be one number or one per row: expected shape "
                                    f"({n_rows},), found shape {n.shape}")
    return n.copy()


def _row_message(i, moments, n):
    """The messages core.body.inertia and core._validate give for a rejected row."""
    parts = []
    try:
        principal_moments(moments, name=f"inertia_kg_m2[{i}]")
    except InertiaNotPhysicalError as e:
        parts.append(str(e))
    try:
        positive_float(n, f"mean_motion_rad_s[{i}]", OrbitNotPhysicalError)
    except OrbitNotPhysicalError as e:
        parts.append(str(e))
    return "; ".join(parts) or f"row {i} rejected"  # the last only if the two checks disagree


def _valid_rows(ix, iy, iz, n):
    """Vectorised form of principal_moments' checks (finite, positive, triangle with slack) and n > 0."""
    with np.errstate(invalid="ignore", over="ignore"):
        finite = np.isfinite(ix) & np.isfinite(iy) & np.isfinite(iz)
        slack = TRIANGLE_RTOL * (ix + iy + iz)
        ok = finite & (ix > 0) & (iy > 0) & (iz > 0)
        ok &= ~(ix + iy < iz - slack) & ~(iy + iz < ix - slack) & ~(iz + ix < iy - slack)
        ok &= np.isfinite(n) & (n > 0)
    return ok


def _quadratic_roots(b, c):
    """Roots of x^2 + b x + c = 0 as core.linear.rigid_body._quadratic_roots computes them, vectorised, as complex
    (3, N) rows 1 and 2 of an array whose row 0 is left for the caller; row 1 is x1, row 2 x2.

    Real roots are x1r, x2r (the cancellation-free formulas); a complex pair is (-b + i s) / 2 and
    (-b - i s) / 2, s = sqrt(4c - b^2), computed as complex numbers on those rows only (the same
    operations, row by row, as on every row)."""
    disc = b * b - 4.0 * c
    real = disc >= 0.0
    s = np.sqrt(np.where(real, disc, -disc))
    with np.errstate(divide="ignore", invalid="ignore"):
        x1r = np.where(b != 0.0, -0.5 * (b + np.copysign(s, b)), -s / 2.0)
        x2r = np.where(x1r != 0.0, c / np.where(x1r != 0.0, x1r, 1.0), -b - x1r)
    x = np.empty((3, b.size), dtype=complex)
    x[1], x[2] = x1r, x2r  # x + 0j
    pair = np.flatnonzero(~real)
    if pair.size:
        x[1, pair] = (-b[pair] + 1j * s[pair]) / 2.0
        x[2, pair] = (-b[pair] - 1j * s[pair]) / 2.0
    return x


def _modes(kx, ky, kz, n, b=None, c=None):
    """Frequencies and growth rates of (pitch, fast, slow) as core.linear.rigid_body.natural_modes gives them.

    The roll-yaw roots x = lambda^2 / n^2 solve x^2 + b x + c = 0: b = 1 + 3Ky + KxKy, c = 4 KxKy for
    the rigid body, or the gyrostat's b and d (core.gyrostat.model.GyrostatConditions) with a pitch wheel.
    Returns (N, 3) views of (3, N) arrays.
    """
    if b is None:
        b, c = 1.0 + 3.0 * ky + kx * ky, 4.0 * kx * ky
    x = _quadratic_roots(b, c)
    swap = np.abs(x[2]) > np.abs(x[1])  # sorted by |x|, stable for ties: fast = x1 unless |x2| > |x1|
    x[1], x[2] = np.where(swap, x[2], x[1]), np.where(swap, x[1], x[2])
    x[0] = -3.0 * kz  # + 0j
    np.sqrt(x, out=x)
    x *= n  # lambda = n sqrt(x) (n + 0j times each: the same products as n * sqrt(x))
    freq = np.abs(x.imag)
    return np.where(freq > 0.0, freq, np.nan).T, np.abs(x.real).T


WHEEL_REGION = 9
"""region_id of a row with a pitch wheel: the rigid body's eight regions do not apply to it."""


def _with_wheel(sl, h_hat, kx, ky, kz, n, tol, codes, freq, growth, cond, dist, nearest, frequencies, margins):
    """Overwrite the rows of chunk sl that have a wheel (h_hat != 0) with the gyrostat's answers."""
    w = h_hat != 0.0
    p, r = gyrostat_mode_codes(kx, ky, kz, h_hat, tol)
    codes[0, sl] = np.where(w, overall_code(p, r), codes[0, sl])
    codes[2, sl] = np.where(w, r, codes[2, sl])
    codes[3, sl] = np.where(w, WHEEL_REGION, codes[3, sl])
    kz_v, d, b, disc = gyrostat_condition_values(kx, ky, kz, h_hat)
    if frequencies:
        f, g = _modes(kx, ky, kz, n, b, d)
        freq[sl] = np.where(w[:, None], f, freq[sl])
        growth[sl] = np.where(w[:, None], g, growth[sl])
    if margins:
        for j, v in enumerate((kz_v, d, b, disc)):
            cond[j, sl] = np.where(w, v, cond[j, sl])
        dist[sl] = np.where(w, np.nan, dist[sl])
        nearest[sl] = np.where(w, INVALID, nearest[sl])


def batch_stability(inertias: npt.ArrayLike, mean_motion_rad_s: npt.ArrayLike, *, frequencies: bool = True,
                    margins: bool = True, tol: float = BOUNDARY_TOL, max_rows: int | None = MAX_ROWS,
                    wheel_hz_n_m_s: npt.ArrayLike | None = None) -> BatchStability:
    """Classify many designs (gravity-gradient model, circular orbit), vectorised.

    Parameters
    ----------
    inertias : (N, 3) array  principal moments [Ix, Iy, Iz] per row (kg m^2).
    mean_motion_rad_s : float or (N,) array  mean motion n for all rows or per row (rad/s).
    frequencies : bool  compute frequencies and growth rates (else NaN).
    margins : bool  compute condition values and the distance to the nearest boundary (else NaN / -1).
    tol : float  boundary half-width (dimensionless), as in core.stability.classification.
    max_rows : int or None  reject larger inputs (None: no limit).
    wheel_hz_n_m_s : float or (N,) array or None  a pitch wheel hz per row (N m s), about the body z axis.
        A row with hz != 0 gets the gyrostat's verdicts and roll-yaw frequencies (core.gyrostat.model, with
        h_hat = hz / (n Iz)) and its conditions (Kz, A (B + 3Ky), 1 + 3Ky + AB, discriminant); its
        region_id is WHEEL_REGION and its distance to the (rigid body's) boundaries NaN.

    Returns
    -------
    BatchStability

    Raises
    ------
    InertiaNotPhysicalError  if inertias is not an (N, 3) array of numbers.
    OrbitNotPhysicalError  if a single mean motion is not a positive number, or per-row mean
        motions have the wrong shape (a bad per-row value is a row error instead).
    InputError  if N > max_rows.
    """
    a = _inertia_array(inertias, max_rows)
    n_rows = a.shape[0]
    nn = _mean_motion_array(mean_motion_rad_s, n_rows)
    hz = None
    if wheel_hz_n_m_s is not None:
        hz = np.broadcast_to(np.asarray(wheel_hz_n_m_s, dtype=float), (n_rows,))
        if not np.all(np.isfinite(hz)):
            raise InputError("wheel_hz_n_m_s must be finite numbers (N m s), one per row or one for all")
        if not np.any(hz):
            hz = None  # no wheel anywhere: the rigid body, bit for bit
    valid = np.empty(n_rows, dtype=bool)
    k = np.empty((3, n_rows))
    codes = np.empty((4, n_rows), dtype=np.int8)  # verdict, pitch, roll_yaw, region
    # parts not asked for are read-only NaN / INVALID views: no memory to touch
    # (N, 3) views of (3, N) blocks, as k and conditions: each mode's column is contiguous (a table column as it is)
    freq = np.empty((3, n_rows)).T if frequencies else np.broadcast_to(np.nan, (n_rows, 3))
    growth = np.empty((3, n_rows)).T if frequencies else np.broadcast_to(np.nan, (n_rows, 3))
    cond = np.empty((4, n_rows)) if margins else np.broadcast_to(np.nan, (4, n_rows))
    dist = np.empty(n_rows) if margins else np.broadcast_to(np.nan, (n_rows,))
    nearest = np.empty(n_rows, dtype=np.int8) if margins else np.broadcast_to(np.int8(INVALID), (n_rows,))
    for start in range(0, n_rows, CHUNK_ROWS):
        sl = slice(start, min(start + CHUNK_ROWS, n_rows))
        ix, iy, iz = np.ascontiguousarray(a[sl].T)  # a small buffer, reused between chunks
        ok = _valid_rows(ix, iy, iz, nn[sl])
        valid[sl] = ok
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            kx, ky, kz = k_parameters(ix, iy, iz)
            p, r = mode_codes(kx, ky, kz, "gravity_gradient", tol)
            codes[0, sl] = overall_code(p, r)
            codes[1, sl] = p
            codes[2, sl] = r
            codes[3, sl] = region_ids_from_codes(kx, ky, kz, p, r, tol)
            k[0, sl], k[1, sl], k[2, sl] = kx, ky, kz
            if frequencies:
                freq[sl], growth[sl] = _modes(kx, ky, kz, nn[sl])
            if margins:
                cond[0, sl], cond[1, sl], cond[2, sl], cond[3, sl] = condition_values(kx, ky, kz)
                dist[sl], nearest[sl] = nearest_boundary_distance(kx, ky)  # inf rows: overwritten below
            if hz is not None and np.any(hz[sl]):
                _with_wheel(sl, hz[sl] / (nn[sl] * iz), kx, ky, kz, nn[sl], tol, codes, freq, growth, cond, dist,
                            nearest, frequencies, margins)
    bad = ~valid
    if np.any(bad):
        k[:, bad] = np.nan
        codes[:, bad] = INVALID
        if frequencies:
            freq[bad] = growth[bad] = np.nan
        if margins:
            cond[:, bad] = np.nan
            dist[bad] = np.nan
            nearest[bad] = INVALID
    k, cond = k.T, cond.T
    errors = tuple(RowError(int(i), _row_message(int(i), a[i], nn[i])) for i in np.flatnonzero(~valid))
    return BatchStability(
        valid=valid, errors=errors, mean_motion_rad_s=nn, k=k, verdict=codes[0], pitch=codes[1],
        roll_yaw=codes[2], region_id=codes[3], frequencies_rad_s=freq, growth_rates_1_s=growth,
        conditions=cond, boundary_distance=dist, nearest_boundary=nearest, tol=float(tol),
        stability_margin=signed_margin(dist, codes[0]) if margins else np.broadcast_to(np.nan, (n_rows,)),
    )
