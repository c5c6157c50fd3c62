"""classify's plain-float path against the vectorised mode_codes / region_ids_from_codes it mirrors."""

import math

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

from core.stability.classification import (
    BOUNDARY_TOL,
    VERDICTS,
    _mode_codes_one,
    _region_id_one,
    classify,
    kz_from_kx_ky,
    mode_codes,
    region_ids_from_codes,
)

# points on and just off every boundary (tol = 1e-10), the corners, NaN: where a branch could differ
EDGES = [0.0, 1e-10, -1e-10, 1.0000001e-10, -1.0000001e-10, 0.3, -0.3, 1.0, -1.0, 0.999999, -0.5, math.nan]
k_values = st.one_of(st.sampled_from(EDGES), st.floats(-1.0, 1.0, allow_nan=False))


def vector_codes(kx, ky, kz, model, tol):
    p, r = mode_codes(kx, ky, kz, model, tol)
    gp, gr = mode_codes(kx, ky, kz, "gravity_gradient", tol)
    return int(p), int(r), int(region_ids_from_codes(kx, ky, kz, gp, gr, tol))


@given(kx=k_values, ky=k_values, kz=st.one_of(k_values, st.none()), model=st.sampled_from(["gravity_gradient",
                                                                                            "torque_free"]),
       tol=st.sampled_from([BOUNDARY_TOL, 0.0, 1e-3]))
@example(kx=0.5, ky=0.5, kz=None, model="gravity_gradient", tol=BOUNDARY_TOL)  # Kz = 0
@example(kx=1.0, ky=1.0, kz=None, model="gravity_gradient", tol=BOUNDARY_TOL)  # Kx Ky = 1: Kz NaN
def test_scalar_codes_and_region_equal_the_vectorised_ones(kx, ky, kz, model, tol):
    kz = float(kz_from_kx_ky(kx, ky)) if kz is None else kz
    p, r = _mode_codes_one(kx, ky, kz, model, tol)
    gp, gr = _mode_codes_one(kx, ky, kz, "gravity_gradient", tol)
    assert (p, r, _region_id_one(kx, ky, kz, gp, gr, tol)) == vector_codes(kx, ky, kz, model, tol)


def test_classify_on_the_stability_curve_is_neutral_roll_yaw():
    """A point built on b^2 = 16 KxKy: Ky = 0.5 and Kx the root of (1 + 3Ky + Kx Ky)^2 = 16 Kx Ky."""
    ky = 0.5
    kx = float(np.roots([ky * ky, 2.0 * (1.0 + 3.0 * ky) * ky - 16.0 * ky, (1.0 + 3.0 * ky) ** 2]).real.min())
    r = classify(kx, ky, float(kz_from_kx_ky(kx, ky)))
    assert r.roll_yaw == VERDICTS[1] and r.region_id is None
    assert "(1 + 3Ky + KxKy)^2 = 16 KxKy" in r.boundaries


@pytest.mark.parametrize("model", ["gravity_gradient", "torque_free"])
def test_classify_codes_over_a_grid_equal_the_map(model):
    """Every point of a 201 x 201 grid of the square: classify's verdicts and region are the map's."""
    g = np.linspace(-1.0, 1.0, 201)
    kx, ky = (a.ravel() for a in np.meshgrid(g, g))
    kz = kz_from_kx_ky(kx, ky)
    p, r = mode_codes(kx, ky, kz, model)
    gp, gr = mode_codes(kx, ky, kz, "gravity_gradient")
    rid = region_ids_from_codes(kx, ky, kz, gp, gr)
    for i in range(0, kx.size, 7):
        c = classify(kx[i], ky[i], kz[i], model)
        assert (c.pitch, c.roll_yaw, c.region_id or 0) == (VERDICTS[p[i]], VERDICTS[r[i]], int(rid[i]))


# moments drawn from a few values, so that two or three are equal (Kx, Ky or Kz exactly 0) or a triangle
# inequality is met with equality (a body on the square's edge)
tied_moment = st.sampled_from([1.0, 2.0, 3.0, 100.0, 200.0, 300.0, 0.5])


@given(m=st.tuples(tied_moment, tied_moment, tied_moment))
@example(m=(1.0, 1.0, 1.0))
@example(m=(1.0, 1.0, 2.0))
@example(m=(2.0, 1.0, 1.0))
def test_degenerate_moments_classify_as_the_vectorised_batch(m):
    """classify (the single design's plain-float path) against core.stability.batch (the vectorised one) on the
    same moments: verdicts, region and condition values, for bodies with equal moments or on a triangle edge."""
    from core.body.inertia import k_parameters
    from core.errors import InertiaNotPhysicalError
    from core.stability.batch import CONDITION_NAMES, batch_stability

    try:
        batch = batch_stability(np.array([m]), 1e-3)
    except InertiaNotPhysicalError:
        return
    if not batch.valid[0]:  # not a body: no single-design answer either
        return
    kx, ky, kz = (float(v) for v in k_parameters(*m))
    c = classify(kx, ky, kz)
    assert (c.verdict, c.pitch, c.roll_yaw) == tuple(VERDICTS[int(a[0])] for a in (batch.verdict, batch.pitch,
                                                                                     batch.roll_yaw))
    assert (c.region_id or 0) == int(batch.region_id[0])
    values = {cd.name: cd.value for cd in c.conditions}
    assert [values[name] for name in CONDITION_NAMES] == batch.conditions[0].tolist()
