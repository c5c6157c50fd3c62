"""Robustness of a design: margins in the Kx-Ky plane, tolerance on the moments of inertia,
and, by nonlinear simulation, the initial angles and amplitudes the linear verdict survives.

Three questions, three functions (and :func:`robustness` for all of them):

* :func:`k_plane_margins`: Euclidean distance in the (Kx, Ky) plane from the design point to
  each boundary of the stability diagram (projection for the three lines, minimisation along
  the stability curve).
* :func:`inertia_tolerance`: the largest relative error eps of the moments (each within
  +-eps independently) for which every physical body in the box keeps the design's
  verdict, by bisection, with the worst-case corner.
* :func:`bounded_initial_angles`, :func:`pitch_linear_validity` and
  :func:`roll_yaw_linear_validity`: simulations with
  :func:`core.nonlinear.simulate_nonlinear`.

Units: kg m^2, rad, rad/s, s. K parameters are dimensionless.
"""

import math
from dataclasses import dataclass
from itertools import product

import numpy as np
from scipy.optimize import brentq, minimize_scalar
from scipy.special import ellipk

from ._validate import finite_float, positive_float
from .errors import DurationError, InputError
from .inertia import k_parameters, principal_moments
from .nonlinear import simulate_nonlinear
from .orbit import Orbit
from .stability import BOUNDARY_TOL, VERDICTS, classify, condition_values, mode_codes, overall_code

# --------------------------------------------------------------------------------------------
# Margins in the Kx-Ky plane
# --------------------------------------------------------------------------------------------

BOUNDARY_KEYS = ("kx_zero", "ky_zero", "kz_zero", "stability_curve")
BOUNDARY_NAMES = ("Kx = 0", "Ky = 0", "Kz = 0 (Ky = Kx)", "(1 + 3Ky + KxKy)^2 = 16 KxKy")
"""The four boundaries of the diagram; names as in core.stability.boundaries_at."""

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


def stability_curve_kx(ky):
    """Kx on the stability curve (1 + 3Ky + KxKy)^2 = 16 KxKy, as a function of Ky.

    Solved for Kx the curve is Ky^2 Kx^2 + Ky (6Ky - 14) Kx + (1 + 3Ky)^2 = 0; the root
    that meets the physical square is Kx = (14 - 6Ky - sqrt(192 (1 - Ky))) / (2 Ky), written
    without cancellation as 2 (1 + 3Ky)^2 / (Ky (14 - 6Ky + sqrt(192 (1 - Ky)))). For Ky in
    [-1/3, sqrt(6) - 2.5] it is the DeBra-Delp boundary b = +4 sqrt(KxKy) (b = 1 + 3Ky + KxKy
    >= 0); for Ky < -1/3 it continues as the branch b = -4 sqrt(KxKy), which separates two
    kinds of instability and is not a boundary of any region (core.stability.region_ids).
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
    n0, n1, n2 = 2.0 * (1.0 + 3.0 * t) ** 2, 12.0 * (1.0 + 3.0 * t), 36.0
    g = n0 / d0
    q = (n1 * d0 - n0 * d1) / d0**2  # g'
    g2 = (n2 * d0 - n0 * d2) / d0**2 - 2.0 * d1 * q / d0
    return g, q, g2


def curve_distance(kx, ky):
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
    ts = np.linspace(CURVE_KY_MIN, CURVE_KY_MAX, CURVE_SAMPLES)
    gs = stability_curve_kx(ts)
    d2s = (gs[None, :] - x[:, None]) ** 2 + (ts[None, :] - y[:, None]) ** 2
    # the squared distance along the arc has at most two local minima (the arc bends once):
    # refine the best two sampled local minima, so a far point whose nearest basin falls
    # between samples is not lost
    pad = np.pad(d2s, ((0, 0), (1, 1)), constant_values=np.inf)
    local = (d2s <= pad[:, :-2]) & (d2s <= pad[:, 2:])
    ranked = np.argsort(np.where(local, d2s, np.inf), axis=1)[:, :2]
    best_t = np.full(x.size, np.nan)
    best_d2 = np.full(x.size, np.inf)
    for k in ranked.T:
        t = ts[k]
        lo = ts[np.maximum(k - 1, 0)]
        hi = ts[np.minimum(k + 1, CURVE_SAMPLES - 1)]
        for _ in range(CURVE_NEWTON_STEPS):
            g, g1, g2 = _curve_kx_derivatives(t)
            h = (g - x) * g1 + (t - y)
            dh = g1 * g1 + (g - x) * g2 + 1.0
            dh = np.where(dh > 0.0, dh, g1 * g1 + 1.0)  # Gauss-Newton where the curve bends away
            t = np.clip(t - h / dh, lo, hi)
        d2 = (stability_curve_kx(t) - x) ** 2 + (t - y) ** 2
        d2_sample = d2s[np.arange(x.size), k]
        t = np.where(d2 <= d2_sample, t, ts[k])  # never worse than the sample
        d2 = np.minimum(d2, d2_sample)
        better = d2 < best_d2
        best_t = np.where(better, t, best_t)
        best_d2 = np.where(better, d2, best_d2)
    t, d2 = best_t, best_d2
    fx = stability_curve_kx(t)
    tx, ty = CURVE_TOUCH_POINT  # the isolated touching point of the other branch
    d2_touch = (x - tx) ** 2 + (y - ty) ** 2
    touch = d2_touch < d2
    fx = np.where(touch, tx, fx)
    t = np.where(touch, ty, t)
    d2 = np.minimum(d2, d2_touch)
    return np.sqrt(d2).reshape(shape), fx.reshape(shape), t.reshape(shape)


def boundary_distances(kx, ky):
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


def nearest_boundary_distance(kx, ky):
    """Distance to the nearest boundary and its index in BOUNDARY_KEYS, for many points.

    Same values as the row minimum of :func:`boundary_distances`, but the curve is only
    searched where it can be nearer than the nearest line: its distance is at least the
    distance to its bounding box [-1, 0] x [-1/3, sqrt(6) - 2.5] (or to CURVE_TOUCH_POINT).
    """
    x = np.asarray(kx, dtype=float)
    y = np.asarray(ky, dtype=float)
    lines = np.stack([np.abs(x), np.abs(y), np.abs(y - x) / math.sqrt(2.0)], axis=-1)
    idx = np.argmin(lines, axis=-1).astype(np.int8)
    best = np.take_along_axis(lines, idx[..., None].astype(np.intp), axis=-1)[..., 0]
    bx = np.maximum(np.maximum(-1.0 - x, x), 0.0)
    by = np.maximum(np.maximum(CURVE_KY_MIN - y, y - CURVE_KY_MAX), 0.0)
    lower = np.minimum(np.hypot(bx, by), np.hypot(x - CURVE_TOUCH_POINT[0], y - CURVE_TOUCH_POINT[1]))
    near = np.isfinite(best) & (lower <= best)  # <=: on a tie the curve may still be nearer
    if np.any(near):
        dc = curve_distance(x[near], y[near])[0]
        closer = dc < best[near]
        sub_best, sub_idx = best[near], idx[near]
        sub_best[closer] = dc[closer]
        sub_idx[closer] = 3
        best[near], idx[near] = sub_best, sub_idx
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
    verdict : str  of core.stability.classify.
    boundaries : tuple of BoundaryDistance, in BOUNDARY_KEYS order.
    nearest : BoundaryDistance  the closest boundary.
    distance : float  distance to the nearest boundary (>= 0).
    signed_margin : float  +distance for a stable design, -distance otherwise (0 on a boundary):
        the quantity a design wants large and positive.
    conditions : (4,) the condition values of core.stability.condition_values (Kz, KxKy, b, b^2 - 16KxKy).
    """

    k: tuple
    verdict: str
    boundaries: tuple
    nearest: BoundaryDistance
    distance: float
    signed_margin: float
    conditions: tuple


def k_plane_margins(kx, ky, kz=None, tol=BOUNDARY_TOL):
    """Distances from one design point to each stability boundary in the Kx-Ky plane.

    Parameters
    ----------
    kx, ky : float  K parameters (dimensionless), inside the physical square |Kx|, |Ky| <= 1.
    kz : float, optional  defaults to (Ky - Kx) / (1 - KxKy).
    tol : float  boundary half-width passed to core.stability.classify.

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
        for i, (key, name) in enumerate(zip(BOUNDARY_KEYS, BOUNDARY_NAMES))
    )
    nearest = min(items, key=lambda b: b.distance)
    verdict = classify(kx, ky, kz, tol=tol).verdict
    signed = nearest.distance if verdict == "stable" else (0.0 if verdict == "neutral" else -nearest.distance)
    return KPlaneMargins(
        k=(kx, ky, kz), verdict=verdict, boundaries=items, nearest=nearest, distance=nearest.distance,
        signed_margin=signed, conditions=tuple(float(v) for v in condition_values(kx, ky, kz)),
    )


# --------------------------------------------------------------------------------------------
# Tolerance on the moments of inertia
# --------------------------------------------------------------------------------------------

EPS_TOL = 1e-9
"""Default bisection tolerance on eps (relative error of the moments): the reported eps is
within EPS_TOL below the largest verdict-keeping value. 1e-9 is far below any real
knowledge of a moment of inertia and costs ~30 bisection steps."""

EPS_MAX = 0.999
"""Upper end of the eps search (moments stay positive for eps < 1)."""

SEGMENT_SAMPLES = 33
"""Samples per polytope edge for the search along the stability curve (see
:func:`inertia_tolerance`); sign changes and extrema found between samples are refined."""

_CORNER_SIGNS = np.array(list(product((-1.0, 1.0), repeat=3)))
_TRIANGLE_NORMALS = np.array([[1.0, 1.0, -1.0], [-1.0, 1.0, 1.0], [1.0, -1.0, 1.0]])
"""a.I >= 0: Iz <= Ix + Iy (<=> Kx <= 1 <=> Ky <= 1), Ix <= Iy + Iz (Ky >= -1),
Iy <= Ix + Iz (Kx >= -1)."""
_K_PLANE_NORMALS = np.array([[0.0, -1.0, 1.0], [-1.0, 0.0, 1.0], [-1.0, 1.0, 0.0]])
"""Kx = 0 <=> Iz = Iy, Ky = 0 <=> Iz = Ix, Kz = 0 <=> Iy = Ix: planes a.I = 0 in moment space."""
_PHYSICAL_SLACK = 1e-12
"""Relative slack on a.I >= 0 for points computed on a triangle plane (rounding)."""

CORNER, EDGE, FLAT = "corner", "edge", "flat_face"
"""Where a candidate point lies: a box corner, on a box edge, or on the part of the box cut off
by a triangle plane (flat bodies, Kx = -1 or Ky = -1)."""


def plane_contact_eps(moments, normal):
    """Smallest eps at which the box [I(1-eps), I(1+eps)]^3 touches the plane normal.I = 0.

    Over the box, min/max of a.I are a.I0 -+ eps sum |a_i| I0_i (attained at a corner), so
    the box reaches the plane at eps = |a.I0| / sum |a_i| I0_i.
    """
    i0 = np.asarray(moments, dtype=float)
    a = np.asarray(normal, dtype=float)
    return float(abs(a @ i0) / (np.abs(a) @ i0))


def _verdicts(points, tol):
    kx, ky, kz = k_parameters(points[:, 0], points[:, 1], points[:, 2])
    p, r = mode_codes(kx, ky, kz, "gravity_gradient", tol)
    return overall_code(p, r)


def _upper_curve_function(points):
    """u = b - 4 sqrt(KxKy) in the closed third quadrant (NaN elsewhere): zero exactly on the
    stability curve, which inside the open square lies only there (CURVE_KY_MIN..MAX)."""
    kx, ky, _ = k_parameters(points[..., 0], points[..., 1], points[..., 2])
    c = kx * ky
    with np.errstate(invalid="ignore"):
        return np.where((kx <= 0.0) & (ky <= 0.0), 1.0 + 3.0 * ky + c - 4.0 * np.sqrt(np.abs(c)), np.nan)


def _box_edges(i0, eps):
    """The 12 box edges as (start, end) points, each clipped to the physical half-spaces."""
    out = []
    for j in range(3):
        fixed = [k for k in range(3) if k != j]
        for s in product((-1.0, 1.0), repeat=2):
            p0 = np.array(i0, dtype=float)
            p0[fixed[0]] *= 1.0 + eps * s[0]
            p0[fixed[1]] *= 1.0 + eps * s[1]
            p0[j] *= 1.0 - eps
            d = np.zeros(3)
            d[j] = 2.0 * eps * i0[j]  # p(t) = p0 + t d, t in [0, 1]
            lo, hi = 0.0, 1.0
            for a in _TRIANGLE_NORMALS:
                ap, ad = a @ p0, a @ d
                if ad > 0:
                    lo = max(lo, -ap / ad)
                elif ad < 0:
                    hi = min(hi, -ap / ad)
                elif ap < 0:
                    lo, hi = 1.0, 0.0
            if lo <= hi:
                out.append((p0 + lo * d, p0 + hi * d, EDGE))
    return out


def _flat_faces(i0, eps):
    """Segments where a triangle plane a.I = 0 cuts a box face: the edges of the polytope
    box n {triangle inequalities} that are not parts of box edges."""
    out = []
    for a in _TRIANGLE_NORMALS:
        for k in range(3):
            for sk in (-1.0, 1.0):
                pts = []
                others = [m for m in range(3) if m != k]
                for j in others:  # the 4 edges of face I_k = I0_k (1 + sk eps): free coordinate j
                    m = [o for o in others if o != j][0]
                    for sm in (-1.0, 1.0):
                        p = np.array(i0, dtype=float)
                        p[k] *= 1.0 + sk * eps
                        p[m] *= 1.0 + sm * eps
                        if a[j] == 0.0:
                            continue
                        rest = a @ p - a[j] * p[j]
                        x = -rest / a[j]
                        if i0[j] * (1.0 - eps) <= x <= i0[j] * (1.0 + eps):
                            p[j] = x
                            pts.append(p)
                if len(pts) >= 2:  # a plane through a corner gives that point twice: take the farthest pair
                    pts = np.array(pts)
                    gap = np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=-1)
                    i, j = np.unravel_index(np.argmax(gap), gap.shape)
                    out.append((pts[i], pts[j], FLAT))
    return out


def _refine_curve(p0, d, ts, u):
    """Roots and interior extrema of u along p0 + t d from samples u(ts), refined."""
    pts = []

    def f(t):
        return float(_upper_curve_function(p0 + t * d))

    for k in range(ts.size - 1):
        if np.isfinite(u[k]) and np.isfinite(u[k + 1]) and u[k] * u[k + 1] < 0.0:
            pts.append(p0 + brentq(f, ts[k], ts[k + 1], xtol=1e-15) * d)
    for k in range(1, ts.size - 1):
        w = u[k - 1:k + 2]
        if not np.all(np.isfinite(w)):
            continue
        for sign in (1.0, -1.0):  # an interior minimum, an interior maximum
            if sign * w[1] < sign * w[0] and sign * w[1] < sign * w[2]:
                r = minimize_scalar(lambda t, sign=sign: sign * f(t), bounds=(ts[k - 1], ts[k + 1]),
                                    method="bounded", options={"xatol": 1e-13})
                pts.append(p0 + float(r.x) * d)
    return pts


def box_candidates(moments, eps):
    """Candidate bodies of the physical part of the box [I(1-eps), I(1+eps)]^3.

    For each edge of the polytope (see :func:`inertia_tolerance`): its ends, its crossings of
    the planes Kx = 0, Ky = 0, Kz = 0, and the roots and interior extrema of the curve
    function u along it; plus the physical corners, tagged.

    Returns
    -------
    points : (M, 3) moments (kg m^2); kinds : (M,) CORNER, EDGE or FLAT; corner : (M,) index
    into the 8 sign patterns (product((-1, 1), repeat=3)) or -1.
    """
    i0 = np.asarray(moments, dtype=float)
    corners = i0 * (1.0 + eps * _CORNER_SIGNS)
    physical = np.all(corners @ _TRIANGLE_NORMALS.T >= -_PHYSICAL_SLACK * corners.sum(axis=1)[:, None], axis=1)
    segments = _box_edges(i0, eps) + _flat_faces(i0, eps)
    p0 = np.array([sg[0] for sg in segments])
    d = np.array([sg[1] for sg in segments]) - p0
    seg_kind = np.array([sg[2] for sg in segments], dtype=object)
    # ends and plane crossings, all segments at once
    ad = d @ _K_PLANE_NORMALS.T  # (S, 3)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -(p0 @ _K_PLANE_NORMALS.T) / ad
    hit = (ad != 0.0) & (t > 0.0) & (t < 1.0)
    s_idx, a_idx = np.nonzero(hit)
    cross = p0[s_idx] + t[s_idx, a_idx][:, None] * d[s_idx]
    pts = [corners[physical], p0, p0 + d, cross]
    kinds = [np.full(int(physical.sum()), CORNER, dtype=object), seg_kind, seg_kind, seg_kind[s_idx]]
    corner = [np.flatnonzero(physical), np.full(2 * len(segments) + s_idx.size, -1)]
    # the stability curve: sample every segment, refine where u changes sign or turns
    ts = np.linspace(0.0, 1.0, SEGMENT_SAMPLES)
    u = _upper_curve_function(p0[:, None, :] + ts[None, :, None] * d[:, None, :])
    for i in np.flatnonzero(np.any(np.isfinite(u), axis=1)):
        extra = _refine_curve(p0[i], d[i], ts, u[i])
        if extra:
            pts.append(np.array(extra))
            kinds.append(np.full(len(extra), seg_kind[i], dtype=object))
            corner.append(np.full(len(extra), -1))
    return np.concatenate(pts), np.concatenate(kinds), np.concatenate(corner)


def _box_keeps(i0, eps, code0, tol):
    pts, kinds, corner = box_candidates(i0, eps)
    v = _verdicts(pts, tol)
    bad = np.flatnonzero(v != code0)
    return bad.size == 0, pts, kinds, corner, v, bad


@dataclass(frozen=True)
class InertiaTolerance:
    """Largest relative error of the moments of inertia that keeps the verdict.

    Attributes
    ----------
    moments_kg_m2 : (3,) the design's Ix, Iy, Iz (kg m^2).
    verdict : str  the design's verdict (core.stability.classify).
    eps : float  every physical body with each moment within I (1 +- eps) has the same
        verdict; the true limit lies in [eps, eps + eps_tol] (dimensionless, 0.01 = 1 %).
        'neutral' counts as a different verdict: an unstable design's box that reaches a
        boundary body (e.g. Ky = 0 between two unstable regions) stops there.
    eps_tol : float  bisection tolerance.
    limited_by : str  'verdict' (a body of a larger box changes verdict), 'boundary' (the
        design itself is neutral: eps = 0) or 'range' (kept up to EPS_MAX).
    eps_box_physical : float  largest eps for which every body of the box is physical
        (closed form); beyond it the box also holds impossible bodies, which are ignored.
    worst_case_moments_kg_m2 : (3,) or None  a body of the box at eps + eps_tol whose verdict
        differs (None unless limited_by == 'verdict'); a corner whenever one changes.
    worst_case_kind : str or None  'corner', 'edge' (inside a box edge) or 'flat_face' (on a
        triangle plane Iy = Ix + Iz or Ix = Iy + Iz that cuts the box).
    worst_case_signs : tuple or None  (+-1, +-1, +-1) for a corner: I_i (1 + sign_i eps).
    worst_case_verdict : str or None  its verdict.
    """

    moments_kg_m2: np.ndarray
    verdict: str
    eps: float
    eps_tol: float
    limited_by: str
    eps_box_physical: float
    worst_case_moments_kg_m2: np.ndarray | None
    worst_case_kind: str | None
    worst_case_signs: tuple | None
    worst_case_verdict: str | None


def inertia_tolerance(moments, eps_tol=EPS_TOL, tol=BOUNDARY_TOL):
    """Largest eps such that every physical body in [I (1 - eps), I (1 + eps)]^3 keeps the verdict.

    Parameters
    ----------
    moments : (3,) Ix, Iy, Iz (kg m^2), physical.
    eps_tol : float  bisection tolerance on eps (dimensionless).
    tol : float  boundary half-width of core.stability.

    Returns
    -------
    InertiaTolerance

    Notes
    -----
    Bisection on eps in [0, EPS_MAX] with the test "every candidate body of the box has the
    design's verdict". Bodies that violate a triangle inequality do not exist and are left
    out: the set tested is the polytope P = box n {triangle inequalities}.

    Why the candidates suffice. The verdict depends on (Kx, Ky) only, and I -> (Kx, Ky) is
    one-to-one from rays of physical moments onto the open square, so P maps onto a region R
    of the K plane whose boundary is the image of edges of P (box edges clipped to the
    physical half-spaces, and the segments where a triangle plane cuts a box face). As eps
    grows, R grows continuously and first meets a body of another verdict on its boundary:
    on an edge of P. Along each edge the candidates are its ends, its crossings with the
    planes Kx = 0, Ky = 0, Kz = 0 (Iz = Iy, Iz = Ix, Iy = Ix: closed form), and the roots and
    interior extrema of u = b - 4 sqrt(KxKy), zero on the stability curve (sampled, refined).

    Corners. K is monotone in each moment (dKx/dIz = 1/Ix > 0, dKx/dIy = -1/Ix < 0,
    dKx/dIx = -Kx/Ix, sign fixed while Kx keeps its sign; likewise Ky, Kz), and for a stable
    design the worst case is a corner of the box whenever that corner is physical:
    Lagrange (Iz > Iy > Ix) is an intersection of half-spaces, so the box is inside iff its
    corners are. DeBra-Delp: Iy > Ix > Iz is a cone too; the curve condition u > 0 increases
    with Kx and with Ky in the third quadrant (du/d(-Kx) = sqrt(Ky/Kx) (sqrt(KxKy) - 2) < 0,
    du/d(-Ky) = -3 - Kx - 2 sqrt(Kx/Ky) < 0), hence increases with Iz and decreases with Ix
    (both K push the same way), and du/dIy = (Ix - Iz)/Iy^2 (3 + (1 - 2/sqrt(KxKy)) Iz/Ix) is
    negative over the DeBra-Delp region (at most -4.1 on a 2000 x 2000 grid). So u is
    monotone in each moment and its minimum over the box is the corner (+, +, -). The edge
    search is kept for unstable designs (which may first meet the neutral part of a boundary
    inside an edge) and for cut-off corners.
    """
    i0 = principal_moments(moments)
    eps_tol = positive_float(eps_tol, "eps_tol")
    kx, ky, kz = (float(v) for v in k_parameters(*i0))
    verdict = classify(kx, ky, kz, tol=tol).verdict
    # the triangle inequalities are half-spaces, so the whole box is physical iff its corners are
    eps_box = min(plane_contact_eps(i0, a) for a in _TRIANGLE_NORMALS)
    common = dict(moments_kg_m2=i0, verdict=verdict, eps_tol=eps_tol, eps_box_physical=eps_box)
    none = dict(worst_case_moments_kg_m2=None, worst_case_kind=None, worst_case_signs=None, worst_case_verdict=None)
    if verdict == "neutral":
        return InertiaTolerance(eps=0.0, limited_by="boundary", **none, **common)
    code0 = VERDICTS.index(verdict)
    if _box_keeps(i0, EPS_MAX, code0, tol)[0]:
        return InertiaTolerance(eps=EPS_MAX, limited_by="range", **none, **common)
    lo, hi = 0.0, EPS_MAX
    while hi - lo > eps_tol:
        mid = 0.5 * (lo + hi)
        if _box_keeps(i0, mid, code0, tol)[0]:
            lo = mid
        else:
            hi = mid
    _, pts, kinds, corner, v, bad = _box_keeps(i0, hi, code0, tol)
    at_corner = [b for b in bad if corner[b] >= 0]
    pick = at_corner[0] if at_corner else bad[0]
    signs = tuple(float(x) for x in _CORNER_SIGNS[corner[pick]]) if corner[pick] >= 0 else None
    return InertiaTolerance(eps=lo, limited_by="verdict", worst_case_moments_kg_m2=pts[pick],
                            worst_case_kind=str(kinds[pick]), worst_case_signs=signs,
                            worst_case_verdict=VERDICTS[int(v[pick])], **common)


# --------------------------------------------------------------------------------------------
# Nonlinear simulation: bounded motion and the validity of the linear pitch frequency
# --------------------------------------------------------------------------------------------

BOUNDED_THRESHOLD_RAD = math.radians(30.0)
"""Default bound on max |alpha_i| (all three 1-2-3 angles) for 'the motion stays bounded'."""

BOUNDED_ORBITS = 3.0
"""Default simulated time (orbits): long enough for the roll-yaw and pitch modes (periods
<= ~1 orbit in the stable regions away from the boundaries) to show growth, short enough
for an interactive request."""

ANGLE_TOL_RAD = 1e-3
"""Default bisection tolerance on initial angles (rad), ~0.06 deg."""

SIM_RTOL = 1e-9
"""Integration tolerance for the bisection simulations (tau = n t units). The bound test
compares angles of order 0.1-1 rad with a threshold; 1e-9 is far below what matters and
keeps each simulation short."""

SAMPLES_PER_ORBIT = 360
"""Output samples per orbit: max |alpha| is taken over samples; at 1 deg of orbit phase the
sampled maximum of a mode of frequency <= 2 n is within 1 - cos(2 deg) = 6e-4 of the true one."""

AXES = ("x", "y", "z", "combined")


def _circular(orbit):
    if not isinstance(orbit, Orbit):
        raise InputError(f"orbit must be a core.orbit.Orbit, found {type(orbit).__name__}")
    if not orbit.is_circular:
        raise InputError(f"robustness simulations are for circular orbits: expected eccentricity 0, "
                         f"found {orbit.eccentricity:g}")
    return orbit


def _axis_vector(axis):
    if axis == "combined":
        return np.ones(3)
    if axis not in ("x", "y", "z"):
        raise InputError(f"axis must be one of {', '.join(AXES)}; found {axis!r}")
    e = np.zeros(3)
    e["xyz".index(axis)] = 1.0
    return e


def max_excursion(moments, orbit, alpha0, orbits=BOUNDED_ORBITS, samples_per_orbit=SAMPLES_PER_ORBIT,
                  rtol=SIM_RTOL):
    """max over samples and axes of |alpha_i(t)| (rad), nonlinear model, zero initial rates.

    Returns inf if the integrator stops early (treated as unbounded).
    """
    n_samples = max(int(math.ceil(orbits * samples_per_orbit)) + 1, 2)
    t = np.linspace(0.0, orbits * orbit.period_s, n_samples)
    h = simulate_nonlinear(moments, orbit, np.asarray(alpha0, dtype=float), np.zeros(3), t, rtol=rtol)
    if not h.success or h.alpha_rad.shape[0] != t.size:
        return math.inf
    return float(np.max(np.abs(h.alpha_rad)))


@dataclass(frozen=True)
class BoundedAngle:
    """Largest initial angle (rad) about one axis from which the motion stays bounded.

    axis : 'x', 'y', 'z' or 'combined' (alpha0 = angle * (1, 1, 1)).
    angle_rad : float  bounded from here (checked); the limit lies in [angle_rad, first_unbounded_rad].
    first_unbounded_rad : float or None  smallest tested angle that exceeded the threshold
        (None when even the threshold angle itself stayed within it).
    max_excursion_rad : float  max |alpha| over the run started at angle_rad.
    """

    axis: str
    angle_rad: float
    first_unbounded_rad: float | None
    max_excursion_rad: float


@dataclass(frozen=True)
class BoundedAngles:
    """Bounded-motion angles per axis; the settings they hold for."""

    threshold_rad: float
    orbits: float
    angle_tol_rad: float
    rtol: float
    samples_per_orbit: int
    axes: tuple


def bounded_initial_angles(moments, orbit: Orbit, *, threshold_rad=BOUNDED_THRESHOLD_RAD, orbits=BOUNDED_ORBITS,
                           angle_tol_rad=ANGLE_TOL_RAD, axes=AXES, rtol=SIM_RTOL,
                           samples_per_orbit=SAMPLES_PER_ORBIT):
    """Largest initial angle per axis from which max |alpha| stays within threshold_rad.

    Started at rest relative to LVLH (alpha_dot0 = 0) with alpha0 = angle * e_axis (or
    angle * (1, 1, 1) for 'combined'), simulated with the nonlinear model for ``orbits``
    orbits; 'bounded' means max over samples and axes of |alpha_i| <= threshold_rad.
    Bisection on [0, threshold_rad] to angle_tol_rad (the initial state alpha = 0 is an
    equilibrium, so 0 is always bounded).

    Parameters
    ----------
    moments : (3,) Ix, Iy, Iz (kg m^2).  orbit : Orbit (circular).
    threshold_rad : float  bound on |alpha| (rad), at most 60 deg (1-2-3 angles stay far
        from their singularity at alpha_y = 90 deg).
    orbits : float  simulated time (orbits).  angle_tol_rad : float  bisection tolerance (rad).

    Returns
    -------
    BoundedAngles
    """
    m = principal_moments(moments)
    orbit = _circular(orbit)
    thr = positive_float(threshold_rad, "threshold_rad")
    if thr > math.radians(60.0):
        raise InputError(f"threshold_rad must be at most 60 deg (1.047 rad), found {thr:.4g} rad")
    orbits = positive_float(orbits, "orbits", DurationError)
    tol = positive_float(angle_tol_rad, "angle_tol_rad")
    out = []
    for axis in axes:
        e = _axis_vector(axis)
        top = max_excursion(m, orbit, thr * e, orbits, samples_per_orbit, rtol)
        if top <= thr:
            out.append(BoundedAngle(axis, thr, None, top))
            continue
        lo, hi, lo_top = 0.0, thr, 0.0
        while hi - lo > tol:
            mid = 0.5 * (lo + hi)
            ex = max_excursion(m, orbit, mid * e, orbits, samples_per_orbit, rtol)
            if ex <= thr:
                lo, lo_top = mid, ex
            else:
                hi = mid
        out.append(BoundedAngle(axis, lo, hi, lo_top))
    return BoundedAngles(thr, orbits, tol, float(rtol), int(samples_per_orbit), tuple(out))


PITCH_REL_ERROR = 0.01
"""Default: the linear pitch frequency n sqrt(3 Kz) is 'off' when the nonlinear one differs by
more than 1 %."""

PITCH_PERIODS = 2
PITCH_SAMPLES_PER_PERIOD = 400
PITCH_RTOL = 1e-11
"""The nonlinear pitch period is measured from zero crossings of alpha_z over PITCH_PERIODS
periods. Near a crossing alpha_z'' = -(3/2) n^2 Kz sin(2 alpha_z) ~ 0, so linear
interpolation between samples errs by O(dt^3): with 400 samples per period and rtol 1e-11 the
frequency is good to ~1e-9 relative, far below the 1e-2 being resolved."""

PITCH_AMPLITUDE_TOL_RAD = 1e-4
PITCH_MAX_AMPLITUDE_RAD = math.radians(80.0)
"""Pure pitch motion is a pendulum in 2 alpha_z with its separatrix at alpha_z = 90 deg; the
search stays below 80 deg."""


def pitch_frequency_nonlinear(moments, orbit: Orbit, amplitude_rad, periods=PITCH_PERIODS,
                              samples_per_period=PITCH_SAMPLES_PER_PERIOD, rtol=PITCH_RTOL):
    """Nonlinear pitch frequency (rad/s) of the motion started at alpha = (0, 0, amplitude), at rest.

    With roll = yaw = 0 the nonlinear motion stays in pure pitch (an invariant set of the
    equations). The frequency is 2 pi / T with T from the first and last zero crossing of
    alpha_z (linear interpolation), crossings being half a period apart.
    """
    m = principal_moments(moments)
    orbit = _circular(orbit)
    a = positive_float(amplitude_rad, "amplitude_rad")
    kz = (m[1] - m[0]) / m[2]
    if not kz > 0:
        raise InputError(f"pitch does not oscillate: expected Kz > 0 (Iy > Ix), found Kz = {kz:.6g}")
    w_lin = orbit.mean_motion_rad_s * math.sqrt(3.0 * kz)
    # the pendulum period grows with amplitude as 2 K(sin^2 a) / pi; simulate long enough
    stretch = 2.0 * ellipk(math.sin(min(a, PITCH_MAX_AMPLITUDE_RAD)) ** 2) / math.pi
    duration = (periods + 0.75) * 2.0 * math.pi / w_lin * stretch * 1.05
    n_samples = int(math.ceil((periods + 0.75) * samples_per_period * 1.05)) + 1
    t = np.linspace(0.0, duration, n_samples)
    h = simulate_nonlinear(m, orbit, np.array([0.0, 0.0, a]), np.zeros(3), t, rtol=rtol)
    period = _zero_crossing_period(h, 2, periods, "pitch")
    return 2.0 * math.pi / period


def _zero_crossing_period(h, axis, periods, what):
    """Period (s) of alpha[axis] from its first 2 periods + 1 zero crossings (linear
    interpolation between samples), crossings being half a period apart."""
    x = h.alpha_rad[:, axis]
    k = np.flatnonzero(np.signbit(x[:-1]) != np.signbit(x[1:]))
    if not h.success or k.size < 2 * periods + 1:
        raise InputError(f"{what} run found {k.size} zero crossings of alpha_{'xyz'[axis]}, expected at least "
                         f"{2 * periods + 1}: the motion is not a {what} oscillation at this amplitude")
    tc = h.time_s[k] - x[k] * (h.time_s[k + 1] - h.time_s[k]) / (x[k + 1] - x[k])
    tc = tc[: 2 * periods + 1]
    return 2.0 * (tc[-1] - tc[0]) / (tc.size - 1)


@dataclass(frozen=True)
class PitchLinearValidity:
    """Amplitude above which the linear pitch frequency n sqrt(3 Kz) is off by more than rel_error.

    linear_frequency_rad_s : float  n sqrt(3 Kz).
    rel_error : float  the threshold (0.01 = 1 %).
    amplitude_rad : float  the amplitude (rad) at which |w_nl / w_lin - 1| = rel_error, to
        amplitude_tol_rad; below it the linear frequency is good to rel_error.
    amplitude_tol_rad : float
    measured : tuple of (amplitude_rad, frequency_rad_s) at the increasing amplitudes tried
        (1, 2, 4, ... deg and the bisection points).
    """

    linear_frequency_rad_s: float
    rel_error: float
    amplitude_rad: float
    amplitude_tol_rad: float
    measured: tuple


def pitch_linear_validity(moments, orbit: Orbit, rel_error=PITCH_REL_ERROR, amplitude_tol_rad=PITCH_AMPLITUDE_TOL_RAD,
                          periods=PITCH_PERIODS, rtol=PITCH_RTOL):
    """Pitch amplitude at which the nonlinear frequency departs from n sqrt(3 Kz) by rel_error.

    The nonlinear frequency is measured (:func:`pitch_frequency_nonlinear`) at 1, 2, 4, ...
    deg until the relative error exceeds rel_error, then bisected to amplitude_tol_rad.

    Raises
    ------
    InputError  if pitch does not oscillate (Kz <= 0) or the error is not reached below 80 deg.
    """
    m = principal_moments(moments)
    orbit = _circular(orbit)
    rel = positive_float(rel_error, "rel_error")
    atol = positive_float(amplitude_tol_rad, "amplitude_tol_rad")
    kz = (m[1] - m[0]) / m[2]
    if not kz > 0:
        raise InputError(f"pitch does not oscillate: expected Kz > 0 (Iy > Ix), found Kz = {kz:.6g}")
    w_lin = orbit.mean_motion_rad_s * math.sqrt(3.0 * kz)
    measured = []

    def err(a):
        w = pitch_frequency_nonlinear(m, orbit, a, periods=periods, rtol=rtol)
        measured.append((a, w))
        return abs(w / w_lin - 1.0)

    amplitude = _amplitude_where_error_exceeds(err, rel, PITCH_MAX_AMPLITUDE_RAD, atol, "pitch")
    return PitchLinearValidity(w_lin, rel, amplitude, atol, tuple(sorted(measured)))


def _amplitude_where_error_exceeds(err, rel, max_amplitude_rad, atol, mode):
    """Amplitude (rad) at which err(amplitude) first exceeds rel: doubling from 1 deg up to
    max_amplitude_rad brackets it, then bisection to atol (rad). Raises InputError when the
    error stays within rel up to max_amplitude_rad."""
    lo, hi = 0.0, None
    a = math.radians(1.0)
    while a <= max_amplitude_rad:
        if err(a) > rel:
            hi = a
            break
        lo = a
        a *= 2.0
    if hi is None:
        if err(max_amplitude_rad) <= rel:
            raise InputError(f"the {mode} frequency stays within {rel:g} of the linear one up to "
                             f"{math.degrees(max_amplitude_rad):g} deg: expected a smaller rel_error, "
                             f"found {rel:g}")
        hi = max_amplitude_rad
    while hi - lo > atol:
        mid = 0.5 * (lo + hi)
        if err(mid) > rel:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


ROLL_YAW_MODES = ("roll_yaw_fast", "roll_yaw_slow")
ROLL_YAW_PERIODS = 2
ROLL_YAW_SAMPLES_PER_PERIOD = 400
ROLL_YAW_RTOL = 1e-11
ROLL_YAW_AMPLITUDE_TOL_RAD = 1e-4
ROLL_YAW_MAX_AMPLITUDE_RAD = math.radians(60.0)
"""A roll-yaw mode is excited alone by starting on its linear eigenvector (see
:func:`roll_yaw_mode_initial_state`); its nonlinear frequency is measured from the zero
crossings of the mode's dominant angle (alpha_x or alpha_y) over ROLL_YAW_PERIODS periods, as
for pitch. The search stays below 60 deg (the 1-2-3 angles are singular at alpha_y = 90 deg)."""


def _roll_yaw_modes(m, orbit):
    """The linear model and its roll-yaw modes, refusing a roll-yaw pair that does not oscillate
    (and a design whose pitch does not: the nonlinear coupling would excite it)."""
    from .linear import linear_model

    n = orbit.mean_motion_rad_s
    lm = linear_model(m, n)
    modes = {md.name: md for md in lm.modes if md.name in ROLL_YAW_MODES}
    kx, ky, _ = lm.k
    bad = [md for md in modes.values() if not (md.frequency_rad_s > 0.0 and md.growth_rate_1_s <= 1e-9 * n)]
    fast, slow = modes["roll_yaw_fast"], modes["roll_yaw_slow"]
    if bad or not fast.frequency_rad_s > slow.frequency_rad_s * (1.0 + 1e-9):
        detail = ", ".join(f"{md.name}: lambda = {md.eigenvalue.real:.4g} + {md.eigenvalue.imag:.4g}i rad/s"
                           for md in modes.values())
        raise InputError(f"the roll-yaw modes are not two distinct stable oscillations (Kx = {kx:.6g}, Ky = {ky:.6g}; "
                         f"{detail}): expected KxKy > 0, 1 + 3Ky + KxKy > 0 and (1 + 3Ky + KxKy)^2 > 16 KxKy")
    kz = lm.k[2]
    if not kz > 0:
        raise InputError(f"pitch is not a stable oscillation (Kz = {kz:.6g}): the nonlinear roll-yaw motion excites "
                         f"pitch, which then leaves the linear regime, so the roll-yaw frequencies cannot be measured; "
                         f"expected Kz > 0 (Iy > Ix)")
    return lm, modes


def roll_yaw_oscillates(moments, orbit: Orbit):
    """True when the roll-yaw pair is two distinct stable oscillations and Kz > 0 (roll_yaw_linear_validity applies)."""
    try:
        _roll_yaw_modes(principal_moments(moments), _circular(orbit))
    except InputError:
        return False
    return True


def roll_yaw_mode_initial_state(moments, orbit: Orbit, mode, amplitude_rad):
    """Initial (alpha0, alpha_dot0, dominant axis) that excite one roll-yaw mode of the linear model.

    The eigenvector v of the eigenvalue +i w is rotated so its dominant angle (the larger of
    |v_x|, |v_y|) is real and positive and scaled so that angle's amplitude is amplitude_rad;
    the real part of v is the state at the mode's phase 0: the dominant angle at its maximum,
    the other angle at zero with its rate. Units rad, rad/s.
    """
    m = principal_moments(moments)
    orbit = _circular(orbit)
    a = positive_float(amplitude_rad, "amplitude_rad")
    if mode not in ROLL_YAW_MODES:
        raise InputError(f"mode must be one of {', '.join(ROLL_YAW_MODES)}; found {mode!r}")
    lm, modes = _roll_yaw_modes(m, orbit)
    target = 1j * modes[mode].frequency_rad_s
    j = int(np.argmin(np.abs(lm.eigenvalues - target)))
    v = lm.eigenvectors[:, j]
    axis = int(np.argmax(np.abs(v[:2])))
    v = v * (a / v[axis])
    x = v.real
    return x[:3].copy(), x[3:].copy(), axis


def roll_yaw_frequency_nonlinear(moments, orbit: Orbit, mode, amplitude_rad, periods=ROLL_YAW_PERIODS,
                                 samples_per_period=ROLL_YAW_SAMPLES_PER_PERIOD, rtol=ROLL_YAW_RTOL):
    """Nonlinear frequency (rad/s) of one roll-yaw mode excited at amplitude_rad.

    Started on the mode's linear eigenvector (:func:`roll_yaw_mode_initial_state`); the
    frequency is 2 pi / T with T from the zero crossings of the dominant angle (linear
    interpolation), over ``periods`` periods. Raises InputError if the run does not cross zero
    often enough (the motion is no longer that oscillation).
    """
    m = principal_moments(moments)
    orbit = _circular(orbit)
    alpha0, rate0, axis = roll_yaw_mode_initial_state(m, orbit, mode, amplitude_rad)
    _, modes = _roll_yaw_modes(m, orbit)
    w_lin = modes[mode].frequency_rad_s
    span = (periods + 0.75) * 1.3  # in linear periods: room for a frequency up to ~25 % lower
    t = np.linspace(0.0, span * 2.0 * math.pi / w_lin, int(math.ceil(span * samples_per_period)) + 1)
    h = simulate_nonlinear(m, orbit, alpha0, rate0, t, rtol=rtol)
    return 2.0 * math.pi / _zero_crossing_period(h, axis, periods, mode.replace("_", "-", 1))


@dataclass(frozen=True)
class RollYawModeValidity:
    """Amplitude above which one roll-yaw mode's linear frequency is off by more than rel_error.

    name : 'roll_yaw_fast' or 'roll_yaw_slow'.
    linear_frequency_rad_s : float  |Im lambda| of the linear model.
    dominant_axis : 'x' or 'y'  the angle with the larger amplitude in the mode, whose
        amplitude is amplitude_rad and whose zero crossings give the frequency.
    amplitude_rad : float  amplitude (rad) at which |w_nl / w_lin - 1| = rel_error, to amplitude_tol_rad.
    frequency_rad_s : float  the nonlinear frequency measured at amplitude_rad (rad/s).
    measured : tuple of (amplitude_rad, frequency_rad_s or nan when the run was no longer
        that oscillation), sorted by amplitude.
    """

    name: str
    linear_frequency_rad_s: float
    dominant_axis: str
    amplitude_rad: float
    frequency_rad_s: float
    measured: tuple


@dataclass(frozen=True)
class RollYawLinearValidity:
    """Both roll-yaw modes (fast, slow) and the settings they hold for."""

    rel_error: float
    amplitude_tol_rad: float
    periods: int
    rtol: float
    modes: tuple


def roll_yaw_linear_validity(moments, orbit: Orbit, rel_error=PITCH_REL_ERROR,
                             amplitude_tol_rad=ROLL_YAW_AMPLITUDE_TOL_RAD, periods=ROLL_YAW_PERIODS,
                             rtol=ROLL_YAW_RTOL):
    """Per roll-yaw mode, the amplitude at which the nonlinear frequency departs from the linear one by rel_error.

    Like :func:`pitch_linear_validity`: the frequency (:func:`roll_yaw_frequency_nonlinear`)
    is measured at 1, 2, 4, ... deg until the relative error exceeds rel_error (a run that is
    no longer that oscillation counts as exceeding), then bisected to amplitude_tol_rad.

    Raises
    ------
    InputError  if the roll-yaw pair is not two distinct stable oscillations, pitch does not
        oscillate (Kz <= 0: the coupling would excite a diverging pitch), or a mode's error
        is not reached below 60 deg.
    """
    m = principal_moments(moments)
    orbit = _circular(orbit)
    rel = positive_float(rel_error, "rel_error")
    atol = positive_float(amplitude_tol_rad, "amplitude_tol_rad")
    _, modes = _roll_yaw_modes(m, orbit)
    out = []
    for name in ROLL_YAW_MODES:
        w_lin = modes[name].frequency_rad_s
        measured = {}

        def err(a, name=name, w_lin=w_lin, measured=measured):
            try:
                w = roll_yaw_frequency_nonlinear(m, orbit, name, a, periods=periods, rtol=rtol)
            except InputError:
                w = math.nan
            measured[a] = w
            return abs(w / w_lin - 1.0) if math.isfinite(w) else math.inf

        amp = _amplitude_where_error_exceeds(err, rel, ROLL_YAW_MAX_AMPLITUDE_RAD, atol, name)
        w_at = roll_yaw_frequency_nonlinear(m, orbit, name, amp, periods=periods, rtol=rtol)
        axis = roll_yaw_mode_initial_state(m, orbit, name, amp)[2]
        out.append(RollYawModeValidity(name, w_lin, "xyz"[axis], amp, w_at, tuple(sorted(measured.items()))))
    return RollYawLinearValidity(rel, atol, int(periods), float(rtol), tuple(out))


# --------------------------------------------------------------------------------------------
# Everything at once
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class RobustnessReport:
    """All robustness measures of one design (simulation parts None when not requested)."""

    moments_kg_m2: np.ndarray
    margins: KPlaneMargins
    inertia: InertiaTolerance
    bounded: BoundedAngles | None
    pitch: PitchLinearValidity | None
    pitch_note: str | None
    roll_yaw: RollYawLinearValidity | None = None
    roll_yaw_note: str | None = None


def robustness(moments, orbit: Orbit | None = None, *, simulate=True, threshold_rad=BOUNDED_THRESHOLD_RAD,
               orbits=BOUNDED_ORBITS, angle_tol_rad=ANGLE_TOL_RAD, eps_tol=EPS_TOL, rel_error=PITCH_REL_ERROR):
    """K-plane margins, inertia tolerance and (with ``simulate`` and an orbit) the simulation measures.

    The pitch validity is skipped, with a note, when pitch does not oscillate (Kz <= 0).
    """
    m = principal_moments(moments)
    kx, ky, kz = (float(v) for v in k_parameters(*m))
    margins = k_plane_margins(kx, ky, kz)
    inertia = inertia_tolerance(m, eps_tol=eps_tol)
    bounded = pitch = note = roll_yaw = ry_note = None
    if simulate:
        if orbit is None:
            raise InputError("simulation measures need an orbit: expected a circular Orbit, found None")
        bounded = bounded_initial_angles(m, orbit, threshold_rad=threshold_rad, orbits=orbits,
                                         angle_tol_rad=angle_tol_rad)
        if kz > 0:
            pitch = pitch_linear_validity(m, orbit, rel_error=rel_error)
        else:
            note = f"pitch does not oscillate (Kz = {kz:.6g} <= 0): no pitch frequency to compare"
        roll_yaw, ry_note = roll_yaw_or_note(m, orbit, rel_error)
    return RobustnessReport(m, margins, inertia, bounded, pitch, note, roll_yaw, ry_note)


def roll_yaw_or_note(moments, orbit, rel_error=PITCH_REL_ERROR):
    """(RollYawLinearValidity, None), or (None, why) when it does not apply to this design."""
    try:
        return roll_yaw_linear_validity(moments, orbit, rel_error=rel_error), None
    except InputError as e:
        return None, f"roll-yaw linear validity not applicable: {e}"
