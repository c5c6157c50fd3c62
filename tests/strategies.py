"""Hypothesis strategies named for their domain (moments, K points, attitudes, orbits)."""

import math

import numpy as np
from hypothesis import strategies as st

from core.attitude.frames import a_123

SECOND_MOMENT_MAX = 1e4
"""Largest second moment of mass along one axis (kg m^2) drawn: a ~100 kg body of ~10 m."""


def second_moments(min_value=0.0, max_value=SECOND_MOMENT_MAX):
    """Sxx, Syy, Szz = integral of x^2, y^2, z^2 dm (kg m^2), each >= 0."""
    return st.tuples(*[st.floats(min_value, max_value, allow_nan=False, allow_infinity=False)] * 3)


@st.composite
def physical_moments(draw, min_second_moment=1e-3, max_second_moment=SECOND_MOMENT_MAX):
    """Principal moments [Ix, Iy, Iz] (kg m^2) of a real body.

    Built as Ix = Syy + Szz, etc. from second moments, so the triangle inequalities hold by
    construction (equality when a second moment is 0: a flat body).
    """
    sx, sy, sz = draw(second_moments(min_second_moment, max_second_moment))
    return np.array([sy + sz, sx + sz, sx + sy])


@st.composite
def distinct_moments(draw):
    """Physical moments, all three different (by >= 1 % of the smallest second moment).

    Moments differ exactly as the second moments do (Iy - Ix = Sxx - Syy, ...), so three
    well-separated second moments, shuffled, give three distinct moments.
    """
    a = draw(st.floats(1.0, 1e3))
    g1, g2 = draw(st.floats(1e-2, 10.0)), draw(st.floats(1e-2, 10.0))
    s = [a, a * (1 + g1), a * (1 + g1) * (1 + g2)]
    sx, sy, sz = draw(st.permutations(s))
    return np.array([sy + sz, sx + sz, sx + sy])


def k_values(bound=0.999):
    """A K parameter strictly inside the physical range (dimensionless)."""
    return st.floats(-bound, bound, allow_nan=False)


def k_points(bound=0.999):
    """(Kx, Ky) inside the physical square (dimensionless)."""
    return st.tuples(k_values(bound), k_values(bound))


STRICT = 1e-3
"""Relative distance kept from a region's boundaries when drawing points inside it."""


@st.composite
def lagrange_k_points(draw):
    """(Kx, Ky) in the Lagrange region: 0 < Kx < Ky < 1."""
    kx = draw(st.floats(STRICT, 1.0 - 2 * STRICT))
    ky = kx + (1.0 - STRICT - kx) * draw(st.floats(STRICT, 1.0 - STRICT))
    return kx, ky


def debra_delp_ky_min(kx):
    """Lowest Ky of the DeBra-Delp region at Kx < 0: the upper curve branch or the diagonal."""
    s = 3.0 + kx
    p = 2.0 * s - 16.0 * kx
    upper = (-p + math.sqrt(p * p - 4.0 * s * s)) / (2.0 * s * s)
    return max(upper, kx)


@st.composite
def debra_delp_k_points(draw):
    """(Kx, Ky) in the DeBra-Delp region: Kx < 0, Ky < 0, Ky > Kx, above the stability curve."""
    kx = draw(st.floats(-1.0 + STRICT, -STRICT))
    lo = debra_delp_ky_min(kx)
    ky = lo + (0.0 - lo) * draw(st.floats(STRICT, 1.0 - STRICT))
    return kx, ky


def stable_k_points():
    return st.one_of(lagrange_k_points(), debra_delp_k_points())


def mean_motions():
    """Mean motions from GEO (7.29e-5 rad/s) to very low LEO (1.2e-3 rad/s)."""
    return st.floats(7.0e-5, 1.2e-3, allow_nan=False)


BAD_ROW_KINDS = ("nan", "inf", "zero", "negative", "triangle")


@st.composite
def nonphysical_rows(draw):
    """One [Ix, Iy, Iz] row that core.body.inertia.principal_moments rejects, and its kind."""
    kind = draw(st.sampled_from(BAD_ROW_KINDS))
    m = draw(physical_moments(min_second_moment=1.0))
    i = draw(st.integers(0, 2))
    if kind == "nan":
        m[i] = math.nan
    elif kind == "inf":
        m[i] = draw(st.sampled_from([math.inf, -math.inf]))
    elif kind == "zero":
        m[i] = 0.0
    elif kind == "negative":
        m[i] = -draw(st.floats(1e-6, 1e4))
    else:
        others = np.delete(m, i)
        m[i] = others.sum() * draw(st.floats(1.01, 10.0))
    return m, kind


@st.composite
def design_batches(draw, max_rows=40):
    """An (N, 3) array of designs, some rows non-physical; returns (array, bad row indices)."""
    n = draw(st.integers(1, max_rows))
    rows, bad = [], []
    for r in range(n):
        if draw(st.booleans()) and draw(st.booleans()):
            rows.append(draw(nonphysical_rows())[0])
            bad.append(r)
        else:
            rows.append(draw(physical_moments()))
    return np.array(rows), bad


def angles(max_abs=math.pi):
    return st.floats(-max_abs, max_abs, allow_nan=False)


SINGULARITY_MARGIN = 1e-3
"""Euler angles drawn at least this far (rad) from the sequence's singularity, where the
round trip is ill-conditioned (angle error ~ rounding / distance)."""


@st.composite
def euler_angles(draw, sequence="euler_123"):
    """(theta1, theta2, theta3) (rad) in the canonical range of the sequence, off its singularity."""
    t1 = draw(st.floats(-math.pi + 1e-9, math.pi, allow_nan=False))
    t3 = draw(st.floats(-math.pi + 1e-9, math.pi, allow_nan=False))
    if sequence == "euler_313":
        t2 = draw(st.floats(SINGULARITY_MARGIN, math.pi - SINGULARITY_MARGIN))
    else:
        t2 = draw(st.floats(-math.pi / 2 + SINGULARITY_MARGIN, math.pi / 2 - SINGULARITY_MARGIN))
    return np.array([t1, t2, t3])


@st.composite
def unit_quaternions(draw):
    """Scalar-first unit quaternion with q0 >= 0 (the canonical sign), not near zero length."""
    v = np.array(draw(st.tuples(*[st.floats(-1.0, 1.0, allow_nan=False)] * 4)))
    if np.linalg.norm(v) < 0.1:
        v = v + np.array([1.0, 0.0, 0.0, 0.0])
    q = v / np.linalg.norm(v)
    return q if q[0] >= 0 else -q


@st.composite
def rotation_matrices(draw):
    """A proper rotation matrix (from 1-2-3 angles)."""
    return a_123(draw(euler_angles("euler_123")))
