"""Pareto helpers for minimisation: domination, the non-dominated set, and the hypervolume.

a dominates b when a <= b in every objective and a < b in at least one (all objectives minimised;
a maximised quantity enters as its negative). The hypervolume of a set is the measure of the region
its points dominate and that dominates the reference point r (Zitzler and Thiele 1998): the larger,
the better the front. Computed exactly by slicing (HSO, While et al. 2006): sort by the last
objective, and sum slab heights times the hypervolume of the points above each slab in one
dimension fewer; exact and quick for the few objectives and points of a design front.
"""

import numpy as np
import numpy.typing as npt

from core.errors import InputError


def _matrix(points: npt.ArrayLike, name: str) -> np.ndarray:
    f = np.asarray(points, dtype=float)
    if f.ndim != 2:
        raise InputError(f"{name} must be a 2-d array (points x objectives), found shape {f.shape}")
    return f


def dominates(a: npt.ArrayLike, b: npt.ArrayLike) -> bool:
    """Whether a dominates b (minimisation): a <= b everywhere and a < b somewhere."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return bool(np.all(a <= b) and np.any(a < b))


def non_dominated(points: npt.ArrayLike) -> np.ndarray:
    """Boolean mask of the points no other point dominates (minimisation; equal points keep each other)."""
    f = _matrix(points, "points")
    n = f.shape[0]
    keep = np.ones(n, dtype=bool)
    for i in range(n):
        if not keep[i]:
            continue
        # points i dominates drop out; i itself drops out when some point dominates it
        le = np.all(f[i] <= f, axis=1) & np.any(f[i] < f, axis=1)
        keep &= ~le
        if np.any(np.all(f <= f[i], axis=1) & np.any(f < f[i], axis=1)):
            keep[i] = False
    return keep


def hypervolume(points: npt.ArrayLike, reference: npt.ArrayLike) -> float:
    """Hypervolume of the points against the reference point (minimisation, objective units multiplied).

    Points that do not strictly dominate the reference in every objective add nothing.
    """
    f = _matrix(points, "points")
    r = np.asarray(reference, dtype=float)
    if r.shape != (f.shape[1],):
        raise InputError(f"reference must have one value per objective ({f.shape[1]}), found shape {r.shape}")
    f = f[np.all(f < r, axis=1)]
    if f.shape[0] == 0:
        return 0.0
    return _slice(f[non_dominated(f)], r)


def _slice(f: np.ndarray, r: np.ndarray) -> float:
    if f.shape[1] == 1:
        return float(r[0] - f[:, 0].min())
    if f.shape[1] == 2:  # a staircase: sorted by x, y falls along the front
        order = np.lexsort((f[:, 1], f[:, 0]))
        x, y = f[order, 0], f[order, 1]
        best = np.minimum.accumulate(y)
        right = np.append(x[1:], r[0])
        return float(np.sum((right - x) * (r[1] - best)))
    order = np.argsort(f[:, -1], kind="stable")
    f = f[order]
    total = 0.0
    for i in range(f.shape[0]):
        top = f[i + 1, -1] if i + 1 < f.shape[0] else r[-1]
        depth = top - f[i, -1]
        if depth > 0:
            front = f[: i + 1, :-1]
            total += depth * _slice(front[non_dominated(front)], r[:-1])
    return float(total)
