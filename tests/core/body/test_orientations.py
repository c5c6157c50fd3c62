"""Orientations (core.body.orientations): the 24 proper axis assignments, grouped and ranked."""

import numpy as np
import pytest
from hypothesis import given, settings

from core.body.inertia import k_parameters
from core.body.orientations import orientations, proper_assignments
from core.errors import InertiaNotPhysicalError, OrbitNotPhysicalError
from core.linear.rigid_body import natural_modes
from core.stability.classification import VERDICTS, classify
from tests.strategies import distinct_moments, rotation_matrices

N = 1.1e-3


def test_there_are_24_distinct_proper_assignments_in_6_groups_of_4():
    groups = proper_assignments()
    mats = [p for _, g in groups for p in g]
    assert len(groups) == 6 and all(len(g) == 4 for _, g in groups) and len(mats) == 24
    assert len({tuple(p.ravel()) for p in mats}) == 24
    for p in mats:
        np.testing.assert_array_equal(p @ p.T, np.eye(3))
        assert np.linalg.det(p) == pytest.approx(1.0)
    # members of a group differ by a half-turn about a body axis: sign flips of two axes
    for _, g in groups:
        for p in g[1:]:
            d = np.diag(p @ g[0].T)
            assert sorted(d.tolist()) in ([-1.0, -1.0, 1.0], [1.0, 1.0, 1.0])


@settings(max_examples=40)
@given(distinct_moments())
def test_each_option_is_classify_of_its_moments_and_the_lagrange_ones_are_min_x_max_z(m):
    r = orientations(m, N)
    assert len(r.options) == 6 and [o.rank for o in r.options] == list(range(1, 7))
    assert len(r.assignments) == 24
    for o in r.options:
        moments = np.asarray(m)[list(o.permutation)]
        np.testing.assert_array_equal(o.moments_kg_m2, moments)
        kx, ky, kz = (float(v) for v in k_parameters(*moments))
        want = classify(kx, ky, kz)
        assert o.stability == want and o.k == (kx, ky, kz)
        assert [x.frequency_rad_s for x in o.modes] == [x.frequency_rad_s for x in natural_modes(kx, ky, kz, N)]
        for a in o.assignments:
            # the tensor in body axes is diagonal with the option's moments: same physics per sign
            np.testing.assert_allclose(a.dcm_body_from_principal @ np.diag(m) @ a.dcm_body_from_principal.T,
                                       np.diag(moments), rtol=0, atol=1e-12 * max(m))
            np.testing.assert_array_equal(a.dcm_body_from_given, a.dcm_body_from_principal)
    lagrange = [o for o in r.options if o.stability.region_id == 1]
    assert len(lagrange) == 1
    (o,) = lagrange
    assert o.moments_kg_m2[0] == min(m) and o.moments_kg_m2[2] == max(m)
    assert o.verdict == "stable" and len(o.assignments) == 4
    # best first: stable before the rest, then by margin
    codes = [VERDICTS.index(x.verdict) for x in r.options]
    assert codes == sorted(codes)
    stable = [x.margins.distance for x in r.options if x.verdict == "stable"]
    assert stable == sorted(stable, reverse=True)


def test_lagrange_body_flies_smallest_moment_radial_largest_orbit_normal():
    r = orientations([250.0, 100.0, 200.0], N)  # principal axes 1, 2, 3
    best = r.best
    assert best.stability.region_name == "Lagrange"
    np.testing.assert_array_equal(best.moments_kg_m2, [100.0, 200.0, 250.0])
    assert best.permutation == (1, 2, 0)
    assert sorted(a.label for a in best.assignments) == sorted(
        ["x=+2 y=+3 z=+1", "x=+2 y=-3 z=-1", "x=-2 y=+3 z=-1", "x=-2 y=-3 z=+1"])


@settings(max_examples=25)
@given(distinct_moments(), rotation_matrices())
def test_a_full_tensor_gives_rotations_from_the_given_axes(m, rot):
    tensor = rot.T @ np.diag(m) @ rot  # principal axes turned away from the given axes
    r = orientations(tensor, N)
    assert sorted(r.best.moments_kg_m2.tolist()) == pytest.approx(sorted(m), rel=1e-9)
    for _, a in r.assignments:
        body = a.dcm_body_from_given @ tensor @ a.dcm_body_from_given.T
        opt = next(o for o in r.options if o.permutation == a.permutation)
        np.testing.assert_allclose(body, np.diag(opt.moments_kg_m2), atol=1e-9 * max(m))
        assert np.linalg.det(a.dcm_body_from_given) == pytest.approx(1.0)


def test_a_body_with_lagrange_and_debra_delp_ways_ranks_them_by_margin():
    # Kx = -0.3, Ky = -0.05 as moments: Iy > Ix > Iz, DeBra-Delp when flown that way
    m = [100.0, 123.80952380952381, 93.80952380952381]
    r = orientations(m, N)
    names = [o.stability.region_name for o in r.options if o.verdict == "stable"]
    assert sorted(names) == ["DeBra-Delp", "Lagrange"]
    assert r.options[0].margins.distance >= r.options[1].margins.distance


@pytest.mark.parametrize(
    "inertia, n, error, match",
    [
        ([1.0, 1.0, 3.0], N, InertiaNotPhysicalError, "triangle inequality"),
        ([[1.0, 0.0], [0.0, 1.0]], N, InertiaNotPhysicalError, "must be"),
        ([100.0, 200.0, 250.0], 0.0, OrbitNotPhysicalError, "mean_motion_rad_s must be positive, found 0"),
    ],
)
def test_bad_inputs(inertia, n, error, match):
    with pytest.raises(error, match=match):
        orientations(inertia, n)


def test_two_equal_moments_leave_no_stable_way_and_neutral_ranks_first():
    # Iy = Iz on the boundary Kx = 0 when the small moment is radial; every other way diverges
    r = orientations([100.0, 200.0, 200.0], N)
    assert [o.verdict for o in r.options] == ["neutral", "neutral"] + ["unstable"] * 4
    assert all(o.moments_kg_m2[0] == 100.0 for o in r.options[:2])
    growth = [max(m.growth_rate_1_s for m in o.modes) for o in r.options[2:]]
    assert growth == sorted(growth)
