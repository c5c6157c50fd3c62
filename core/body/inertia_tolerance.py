"""Tolerance on the moments of inertia: the largest relative error that keeps the verdict.

:func:`inertia_tolerance`: the largest relative error eps of the moments (each within +-eps
independently) for which every physical body in the box keeps the design's verdict, by
bisection, with the worst-case corner. Units: kg m^2; eps dimensionless.
"""

from dataclasses import dataclass
from itertools import product
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy.optimize import brentq, minimize_scalar

from core._types import FloatArray, IntArray
from core._validate import positive_float
from core.body.inertia import k_parameters, principal_moments
from core.stability.classification import BOUNDARY_TOL, VERDICTS, classify, mode_codes, overall_code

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


def plane_contact_eps(moments: npt.ArrayLike, normal: npt.ArrayLike) -> float:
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

    def f(t: float) -> float:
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


def box_candidates(moments: npt.ArrayLike, eps: float) -> tuple[FloatArray, npt.NDArray[np.object_], IntArray]:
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
    verdict : str  the design's verdict (core.stability.classification.classify).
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


def inertia_tolerance(moments: npt.ArrayLike, eps_tol: float = EPS_TOL, tol: float = BOUNDARY_TOL) -> InertiaTolerance:
    """Largest eps such that every physical body in [I (1 - eps), I (1 + eps)]^3 keeps the verdict.

    Parameters
    ----------
    moments : (3,) Ix, Iy, Iz (kg m^2), physical.
    eps_tol : float  bisection tolerance on eps (dimensionless).
    tol : float  boundary half-width of core.stability.classification.

    Returns
    -------
    InertiaTolerance

    Notes
    -----
    Bisection on eps with the test "every candidate body of the box has the design's verdict"; why these
    candidates suffice is proved in docs/physics.md#inertia-tolerance.
    """
    i0 = principal_moments(moments)
    eps_tol = positive_float(eps_tol, "eps_tol")
    kx, ky, kz = (float(v) for v in k_parameters(*i0))
    verdict = classify(kx, ky, kz, tol=tol).verdict
    # the triangle inequalities are half-spaces, so the whole box is physical iff its corners are
    eps_box = min(plane_contact_eps(i0, a) for a in _TRIANGLE_NORMALS)
    common: dict[str, Any] = dict(moments_kg_m2=i0, verdict=verdict, eps_tol=eps_tol, eps_box_physical=eps_box)
    none: dict[str, Any] = dict(worst_case_moments_kg_m2=None, worst_case_kind=None, worst_case_signs=None,
                                worst_case_verdict=None)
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

