"""Geometry of the Kx-Ky stability diagram: the boundaries, distances to them, margins.

Cheap (numpy only, no simulation), so core.stability.classification's callers, core.stability.batch and
core.body.orientations use it freely.

* :func:`boundary_distances` / :func:`nearest_boundary_distance`: Euclidean distance in the
  (Kx, Ky) plane to each boundary of the diagram (projection for the three lines,
  minimisation along the stability curve :func:`curve_distance`), vectorised.
* :func:`signed_margin`: that distance signed by the verdict (+ stable, 0 neutral, - unstable),
  vectorised; :func:`k_plane_margins` all of it for one design.

K parameters are dimensionless.
"""

import functools
import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from core._types import FloatArray, IntArray
from core._validate import finite_float
from core.errors import InputError
from core.stability.classification import BOUNDARY_TOL, NEUTRAL, STABLE, VERDICTS, classify, condition_values

BOUNDARY_KEYS = ("kx_zero", "ky_zero", "kz_zero", "stability_curve")
BOUNDARY_NAMES = ("Kx = 0", "Ky = 0", "Kz = 0 (Ky = Kx)", "(1 + 3Ky + KxKy)^2 = 16 KxKy")
"""The four boundaries of the diagram; names as in core.stability.classification.boundaries_at."""

CURVE_KY_MIN = -1.0 / 3.0
CURVE_KY_MAX = math.sqrt(6.0) - 2.5
"""The stability curve inside the physical square, parametrised by Ky (see
:func:`stability_curve_kx`), runs from (0, -1/3) to (-1, sqrt(6) - 2.5 = -0.0505)."""

CURVE_TOUCH_POINT = (1.0, 0.25)
"""The curve's other branch (Ky > 0) lies at Kx >= 1 and touches the physical square only at
(Kx, Ky) = (1, 1/4), on its edge Kx = 1 (reached in the limit Iy -> 0)."""

CURVE_SAMPLES = 33
CURVE_NEWTON_STEPS = 6
"""The distance to the curve is minimised over Ky: local minima among CURVE_SAMPLES evenly
spaced samples bracket each basin within one sample spacing (0.0088 in Ky) on each side;
Newton steps on d/dKy of the squared distance, kept inside that bracket, then converge
quadratically. Six steps take the start's error of <= 0.009 to rounding (checked against a
200,001-point search and bounded scalar minimisation); the result is never worse than the
best sample."""


CURVE_BOUND_POINTS = 48


def _curve_bound_points() -> tuple[FloatArray, FloatArray, float]:
    """Points (Kx, Ky) evenly spaced along the arc, and how far the arc strays from them (dimensionless).

    Every point of the arc between two neighbouring points is within half the arc length between
    them of one of the two (Euclidean distance <= arc length), so the distance to the curve is at
    least the distance to the nearest of these points minus the reach returned. Arc lengths are sums
    of 200,000 chords (each no longer than its arc: a slight underestimate), the reach enlarged by 1 %.
    """
    fine = np.linspace(CURVE_KY_MIN, CURVE_KY_MAX, 200_001)
    gx = stability_curve_kx(fine)
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(gx), np.diff(fine)))])
    at = np.searchsorted(arc, np.linspace(0.0, arc[-1], CURVE_BOUND_POINTS))
    at = np.unique(np.clip(at, 0, fine.size - 1))
    reach = 0.5 * float(np.max(np.diff(arc[at]))) * 1.01
    return gx[at], fine[at], reach


def stability_curve_kx(ky: npt.ArrayLike) -> FloatArray:
    """Kx on the stability curve (1 + 3Ky + KxKy)^2 = 16 KxKy, as a function of Ky.

    Solved for Kx the curve is Ky^2 Kx^2 + Ky (6Ky - 14) Kx + (1 + 3Ky)^2 = 0; the root
    that meets the physical square is Kx = (14 - 6Ky - sqrt(192 (1 - Ky))) / (2 Ky), written
    without cancellation as 2 (1 + 3Ky)^2 / (Ky (14 - 6Ky + sqrt(192 (1 - Ky)))). For Ky in
    [-1/3, sqrt(6) - 2.5] it is the DeBra-Delp boundary b = +4 sqrt(KxKy) (b = 1 + 3Ky + KxKy
    >= 0); for Ky < -1/3 it continues as the branch b = -4 sqrt(KxKy), which separates two
    kinds of instability and is not a boundary of any region (core.stability.classification.region_ids).
    """
    t = np.asarray(ky, dtype=float)
    return 2.0 * (1.0 + 3.0 * t) ** 2 / (t * (14.0 - 6.0 * t + np.sqrt(192.0 * (1.0 - t))))


def _curve_kx_derivatives(t):
    """g, g', g'' of Kx = g(Ky) = N / D, N = 2 (1 + 3t)^2, D = t (14 - 6t + S), S = sqrt(192 (1 - t))."""
    s = np.sqrt(192.0 * (1.0 - t))
    s1 = -96.0 / s
    s2 = -9216.0 / s**3
    e = 14.0 - 6.0 * t + s
    e1 = -6.0 + s1
    d0, d1, d2 = t * e, e + t * e1, 2.0 * e1 + t * s2
    u = 1.0 + 3.0 * t
    n0, n1, n2 = 2.0 * u**2, 12.0 * u, 36.0
    g = n0 / d0
    d0_sq = d0**2
    q = (n1 * d0 - n0 * d1) / d0_sq  # g'
    g2 = (n2 * d0 - n0 * d2) / d0_sq - 2.0 * d1 * q / d0
    return g, q, g2


CURVE_BOUND_KX, CURVE_BOUND_KY, CURVE_BOUND_REACH = _curve_bound_points()


_CURVE_SAMPLE_KY = np.linspace(CURVE_KY_MIN, CURVE_KY_MAX, CURVE_SAMPLES)
_CURVE_SAMPLE_KX = stability_curve_kx(_CURVE_SAMPLE_KY)
"""The CURVE_SAMPLES coarse samples of the arc (Ky, Kx) that start :func:`_curve_search`."""


def _curve_search(x: FloatArray, y: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Ky of the nearest arc point and its squared distance, for flat arrays x, y (the arc only)."""
    ts, gs = _CURVE_SAMPLE_KY, _CURVE_SAMPLE_KX
    d2s = gs[None, :] - x[:, None]  # (g - Kx)^2 + (t - Ky)^2, in place
    np.square(d2s, out=d2s)
    d2s += np.square(ts[None, :] - y[:, None])
    # the squared distance along the arc has at most two local minima (the arc bends once):
    # refine the best two sampled local minima, so a far point whose nearest basin falls
    # between samples is not lost; a sample is a local minimum if no neighbour is lower (an end has one)
    local = np.ones(d2s.shape, dtype=bool)
    np.less_equal(d2s[:, 1:], d2s[:, :-1], out=local[:, 1:])
    local[:, :-1] &= d2s[:, :-1] <= d2s[:, 1:]
    masked = np.where(local, d2s, np.inf)
    rows = np.arange(x.size)
    first = np.argmin(masked, axis=1)  # the two smallest by two argmin passes: cheaper than a sort of the row
    masked[rows, first] = np.inf
    second = np.argmin(masked, axis=1)
    # both starts refined in one pass over arrays of 2m points (elementwise: the same numbers as one by one)
    k = np.concatenate([first, second])
    xx, yy = np.concatenate([x, x]), np.concatenate([y, y])
    t = ts[k]
    lo = ts[np.maximum(k - 1, 0)]
    hi = ts[np.minimum(k + 1, CURVE_SAMPLES - 1)]
    for _ in range(CURVE_NEWTON_STEPS):
        g, g1, g2 = _curve_kx_derivatives(t)
        gx = g - xx
        g1_sq = g1 * g1
        h = gx * g1 + (t - yy)
        dh = g1_sq + gx * g2 + 1.0
        dh = np.where(dh > 0.0, dh, g1_sq + 1.0)  # Gauss-Newton where the curve bends away
        t = np.clip(t - h / dh, lo, hi)
    d2 = (stability_curve_kx(t) - xx) ** 2 + (t - yy) ** 2
    d2_sample = np.concatenate([d2s[rows, first], d2s[rows, second]])
    t = np.where(d2 <= d2_sample, t, ts[k])  # never worse than the sample
    d2 = np.minimum(d2, d2_sample)
    m = x.size
    t1, t2, d2_1, d2_2 = t[:m], t[m:], d2[:m], d2[m:]
    better = d2_1 < np.inf  # the first start against none yet, then the second against the first
    best_t, best_d2 = np.where(better, t1, np.nan), np.where(better, d2_1, np.inf)
    better = d2_2 < best_d2
    return np.where(better, t2, best_t), np.where(better, d2_2, best_d2)


def curve_distance(kx: npt.ArrayLike, ky: npt.ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Distance (dimensionless) from (Kx, Ky) to the stability curve inside the physical square.

    The curve is the DeBra-Delp boundary arc (Ky in [-1/3, sqrt(6) - 2.5]) plus the point
    CURVE_TOUCH_POINT. Minimisation in Ky: coarse samples, then safeguarded Newton steps on
    h(t) = (g(t) - Kx) g'(t) + (t - Ky), half the derivative of the squared distance.

    Returns
    -------
    distance, foot_kx, foot_ky : arrays of the broadcast shape of kx, ky.
    """
    x, y = np.broadcast_arrays(np.asarray(kx, dtype=float), np.asarray(ky, dtype=float))
    shape = x.shape
    x, y = x.ravel(), y.ravel()
    t, d2 = _curve_search(x, y)
    fx = stability_curve_kx(t)
    tx, ty = CURVE_TOUCH_POINT  # the isolated touching point of the other branch
    d2_touch = (x - tx) ** 2 + (y - ty) ** 2
    touch = d2_touch < d2
    fx = np.where(touch, tx, fx)
    t = np.where(touch, ty, t)
    d2 = np.minimum(d2, d2_touch)
    return np.sqrt(d2).reshape(shape), fx.reshape(shape), t.reshape(shape)


def boundary_distances(kx: npt.ArrayLike, ky: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Distances (dimensionless) from (Kx, Ky) to each boundary, and the nearest points on them.

    Lines by orthogonal projection: Kx = 0 -> |Kx|, Ky = 0 -> |Ky|, Ky = Kx -> |Ky - Kx| / sqrt 2
    (each foot point lies in the physical square when the design does); the curve by
    :func:`curve_distance`.

    Returns
    -------
    distance : (..., 4) array, columns in BOUNDARY_KEYS order.
    foot : (..., 4, 2) array of (Kx, Ky) nearest points.
    """
    x, y = np.broadcast_arrays(np.asarray(kx, dtype=float), np.asarray(ky, dtype=float))
    dc, fcx, fcy = curve_distance(x, y)
    mid = 0.5 * (x + y)
    dist = np.stack([np.abs(x), np.abs(y), np.abs(y - x) / math.sqrt(2.0), dc], axis=-1)
    foot = np.stack(
        [
            np.stack([np.zeros_like(x), y], axis=-1),
            np.stack([x, np.zeros_like(y)], axis=-1),
            np.stack([mid, mid], axis=-1),
            np.stack([fcx, fcy], axis=-1),
        ],
        axis=-2,
    )
    return dist, foot


CURVE_BOUND_CELLS = 128
"""Cells per side of the grid over the physical square [-1, 1]^2 that bounds the distance to the curve
from below (:func:`_curve_bound_grid`)."""


def _rect_gap(lo: FloatArray, hi: FloatArray, at: FloatArray) -> FloatArray:
    """Gap along one axis between the intervals [lo, hi] (rows) and the points at (columns); 0 inside."""
    return np.maximum(np.maximum(lo[:, None] - at[None, :], at[None, :] - hi[:, None]), 0.0)


@functools.cache
def _curve_bound_grid() -> FloatArray:
    """(CURVE_BOUND_CELLS, CURVE_BOUND_CELLS) lower bounds on the distance to the curve from any point of each
    cell (x index, y index) of the physical square, cells enlarged by 1e-9 (a point's cell is found by
    rounding) and bounds lowered by 1e-12 (the rounding of a computed distance).

    A point's distance to the arc is at least its distance to the arc's bounding box and at least its distance
    to the nearest of CURVE_BOUND_POINTS less CURVE_BOUND_REACH (:func:`_curve_bound_points`); the curve is the
    arc and CURVE_TOUCH_POINT. Each bound is taken at the cell's nearest point to the box, the points, the
    touching point. Measured on the 100,000 random designs of benchmarks/batch_http.py: 14,500 points left to
    search (12,500 with the bound points taken per point, at three times the cost of the look-up).
    """
    edges = np.linspace(-1.0, 1.0, CURVE_BOUND_CELLS + 1)
    lo, hi = edges[:-1] - 1e-9, edges[1:] + 1e-9
    gx = _rect_gap(lo, hi, np.concatenate([CURVE_BOUND_KX, [CURVE_TOUCH_POINT[0]]]))
    gy = _rect_gap(lo, hi, np.concatenate([CURVE_BOUND_KY, [CURVE_TOUCH_POINT[1]]]))
    to_points = np.hypot(gx[:, None, :], gy[None, :, :])  # (x cell, y cell, point)
    arc = np.min(to_points[:, :, :-1], axis=-1) - CURVE_BOUND_REACH
    box_x = np.maximum(np.maximum(lo - 0.0, -1.0 - hi), 0.0)  # the box [-1, 0] x [CURVE_KY_MIN, CURVE_KY_MAX]
    box_y = np.maximum(np.maximum(lo - CURVE_KY_MAX, CURVE_KY_MIN - hi), 0.0)
    box = np.hypot(box_x[:, None], box_y[None, :])
    return np.minimum(np.maximum(box, arc), to_points[:, :, -1]) - 1e-12


def nearest_boundary_distance(kx: npt.ArrayLike, ky: npt.ArrayLike) -> tuple[FloatArray, IntArray]:
    """Distance to the nearest boundary and its index in BOUNDARY_KEYS, for many points.

    Same values as the row minimum of :func:`boundary_distances`, but the curve is only
    searched where it can be nearer than the nearest line: inside the physical square, where the lower
    bound of the point's cell (:func:`_curve_bound_grid`) does not exceed the nearest line's distance;
    outside it, at every finite point. For 100,000 random designs 14,500 points are searched.
    """
    x = np.asarray(kx, dtype=float)
    y = np.asarray(ky, dtype=float)
    ax, ay, ad = np.abs(x), np.abs(y), np.abs(y - x) / math.sqrt(2.0)
    # the argmin over the three lines, elementwise (no (N, 3) stack): the first of the equal minima
    best = np.minimum(np.minimum(ax, ay), ad)  # NaN if any is NaN, as argmin's pick
    idx = np.where(ax == best, np.int8(0), np.where(ay == best, np.int8(1), np.int8(2))).astype(np.int8)
    undecided = np.isnan(best)
    if np.any(undecided):  # argmin takes the first NaN
        idx[undecided] = np.argmin(np.stack([ax, ay, ad], axis=-1)[undecided], axis=-1)
    near = np.isfinite(best)  # best is NaN where x or y is
    inside = np.flatnonzero(near & (ax <= 1.0) & (ay <= 1.0))
    if inside.size:
        half = CURVE_BOUND_CELLS / 2
        i = np.minimum(((x[inside] + 1.0) * half).astype(np.intp), CURVE_BOUND_CELLS - 1)
        j = np.minimum(((y[inside] + 1.0) * half).astype(np.intp), CURVE_BOUND_CELLS - 1)
        near[inside] = _curve_bound_grid()[i, j] <= best[inside]  # <=: on a tie the curve may still be nearer
    at = np.flatnonzero(near)
    if at.size:
        xs, ys = x[at], y[at]
        t, d2 = _curve_search(xs, ys)
        dc = np.sqrt(np.minimum(d2, (xs - CURVE_TOUCH_POINT[0]) ** 2 + (ys - CURVE_TOUCH_POINT[1]) ** 2))
        closer = at[dc < best[at]]
        best[closer] = dc[dc < best[at]]
        idx[closer] = 3
    return best, idx


@dataclass(frozen=True)
class BoundaryDistance:
    """Distance (dimensionless, in the Kx-Ky plane) to one boundary and the nearest point on it."""

    key: str
    name: str
    distance: float
    foot_kx: float
    foot_ky: float


@dataclass(frozen=True)
class KPlaneMargins:
    """Margins of one design in the Kx-Ky plane.

    Attributes
    ----------
    k : (Kx, Ky, Kz)
    verdict : str  of core.stability.classification.classify.
    boundaries : tuple of BoundaryDistance, in BOUNDARY_KEYS order.
    nearest : BoundaryDistance  the closest boundary.
    distance : float  distance to the nearest boundary (>= 0).
    signed_margin : float  +distance for a stable design, -distance otherwise (0 on a boundary):
        the quantity a design wants large and positive.
    conditions : (4,) the values of core.stability.classification.condition_values (Kz, KxKy, b, b^2 - 16KxKy).
    """

    k: tuple
    verdict: str
    boundaries: tuple
    nearest: BoundaryDistance
    distance: float
    signed_margin: float
    conditions: tuple


def k_plane_margins(kx: float, ky: float, kz: float | None = None, tol: float = BOUNDARY_TOL) -> KPlaneMargins:
    """Distances from one design point to each stability boundary in the Kx-Ky plane.

    Parameters
    ----------
    kx, ky : float  K parameters (dimensionless), inside the physical square |Kx|, |Ky| <= 1.
    kz : float, optional  defaults to (Ky - Kx) / (1 - KxKy).
    tol : float  boundary half-width passed to core.stability.classification.classify.

    Returns
    -------
    KPlaneMargins
    """
    kx = finite_float(kx, "Kx")
    ky = finite_float(ky, "Ky")
    for name, v in (("Kx", kx), ("Ky", ky)):
        if abs(v) > 1.0 + 1e-12:
            raise InputError(f"{name} must lie in the physical square [-1, 1], found {v:g}")
    if kz is None:
        kz = (ky - kx) / (1.0 - kx * ky) if kx * ky != 1.0 else math.nan
    kz = float(kz)
    dist, foot = boundary_distances(kx, ky)
    items = tuple(
        BoundaryDistance(key, name, float(dist[i]), float(foot[i, 0]), float(foot[i, 1]))
        for i, (key, name) in enumerate(zip(BOUNDARY_KEYS, BOUNDARY_NAMES, strict=True))
    )
    nearest = min(items, key=lambda b: b.distance)
    verdict = classify(kx, ky, kz, tol=tol).verdict
    signed = float(signed_margin(nearest.distance, VERDICTS.index(verdict)))
    return KPlaneMargins(
        k=(kx, ky, kz), verdict=verdict, boundaries=items, nearest=nearest, distance=nearest.distance,
        signed_margin=signed, conditions=tuple(float(v) for v in condition_values(kx, ky, kz)),
    )



def signed_margin(distance: npt.ArrayLike, verdict_code: npt.ArrayLike) -> FloatArray:
    """Signed stability margin: +distance where stable, 0 where neutral, -distance where unstable.

    Parameters
    ----------
    distance : array  Distance to the nearest boundary in the Kx-Ky plane (dimensionless, >= 0),
        e.g. of :func:`nearest_boundary_distance`.
    verdict_code : int array  Index into core.stability.classification.VERDICTS; a negative code (a row with
        an error, core.stability.batch.INVALID) gives NaN.

    Returns
    -------
    array of the broadcast shape: the quantity a design wants large and positive.
    """
    d = np.asarray(distance, dtype=float)
    v = np.asarray(verdict_code)
    return np.where(v == STABLE, d, np.where(v == NEUTRAL, 0.0, np.where(v >= 0, -d, np.nan)))
