"""Stability verdicts, the eight regions and the Kx-Ky map (core.stability.classification)."""

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from core.body.inertia import k_parameters, moments_from_k
from core.linear.rigid_body import state_matrix
from core.stability.classification import (
    REGION_STABLE,
    boundary_curves,
    classify,
    condition_values,
    kz_from_kx_ky,
    stability_curve,
    stability_map,
)

N = 1.1e-3
GROWTH_TOL = 1e-7
"""max Re(lambda)/n above this is a divergence. eig on the 6x6 with roots separated by
>= 1e-2 n is good to ~1e-14 n, so 1e-7 separates 'marginal' from 'growing' with room."""
OFF_BOUNDARY = 1e-4
"""Points this far (in condition value) from every boundary are tested against eig."""

k_value = st.floats(-0.999, 0.999, allow_nan=False)

# (Kx, Ky) inside each region, worked by hand from the conditions in PHYSICS.md.
REGION_POINTS = {
    1: (0.3, 0.6),      # Kx, Ky > 0, Ky > Kx
    2: (-0.3, -0.05),   # b = 0.865, b^2 = 0.748 > 16 KxKy = 0.24
    3: (-0.5, 0.5),     # KxKy < 0, Kz > 0
    4: (-0.9, -0.5),    # Ky > Kx, b = -0.05 < 0
    5: (0.5, -0.5),     # KxKy < 0, Kz < 0
    6: (0.6, 0.3),      # Ky < Kx in the first quadrant
    7: (-0.2, -0.3),    # Ky < Kx, b^2 = 0.0256 < 16 KxKy = 0.96
    8: (-0.02, -0.04),  # Ky < Kx, b^2 = 0.776 > 16 KxKy = 0.0128
}


def eigen_verdict(kx, ky, model="gravity_gradient"):
    ix, iy, iz = moments_from_k(kx, ky, ix=100.0)
    lam = np.linalg.eigvals(state_matrix([float(ix), float(iy), float(iz)], N, model))
    return "unstable" if np.max(lam.real) / N > GROWTH_TOL else "stable"


@pytest.mark.parametrize("region, point", sorted(REGION_POINTS.items()))
def test_each_region_at_an_interior_point(region, point):
    kx, ky = point
    kz = float(kz_from_kx_ky(kx, ky))
    r = classify(kx, ky, kz)
    assert r.region_id == region
    assert r.verdict == ("stable" if REGION_STABLE[region] else "unstable")
    assert r.verdict == eigen_verdict(kx, ky)
    assert (r.pitch == "unstable") == (region in (5, 6, 7, 8))
    assert (r.roll_yaw == "unstable") == (region in (3, 4, 5, 7))


def test_lagrange_and_debra_delp_by_inertia_ordering():
    assert classify(*k_parameters(100, 200, 250)).region_name == "Lagrange"  # Iz > Iy > Ix
    # DeBra-Delp needs Iy > Ix > Iz and the curve condition: Kx = -0.3, Ky = -0.05 in inertias
    ix, iy, iz = (float(v) for v in moments_from_k(-0.3, -0.05, ix=100.0))
    assert iy > ix > iz
    assert classify(*k_parameters(ix, iy, iz)).region_name == "DeBra-Delp"


@settings(max_examples=400)
@given(k_value, k_value)
@example(-0.3, -0.05)
@example(-0.1, -0.72)
def test_condition_verdict_agrees_with_eigenvalues_off_the_boundaries(kx, ky):
    kz = float(kz_from_kx_ky(kx, ky))
    _, c, b, disc = condition_values(kx, ky, kz)
    assume(min(abs(kx), abs(ky), abs(kz), abs(float(disc))) > OFF_BOUNDARY)
    r = classify(kx, ky, kz)
    assert r.verdict in ("stable", "unstable")
    assert r.verdict == eigen_verdict(kx, ky)
    assert r.region_id is not None and REGION_STABLE[r.region_id] == (r.verdict == "stable")


@settings(max_examples=100)
@given(k_value, k_value)
def test_torque_free_verdict(kx, ky):
    assume(min(abs(kx), abs(ky)) > OFF_BOUNDARY)
    r = classify(kx, ky, float(kz_from_kx_ky(kx, ky)), model="torque_free")
    assert r.pitch == "neutral"  # no restoring torque about the orbit normal
    assert r.roll_yaw == ("stable" if kx * ky > 0 else "unstable")
    assert r.verdict == ("neutral" if kx * ky > 0 else "unstable")


def test_notes_special_case_is_neutral_on_the_kx_zero_boundary():
    r = classify(*k_parameters(1e-6, 100.0, 100.0))
    assert r.verdict == "neutral" and r.roll_yaw == "neutral" and r.pitch == "stable"
    assert r.region_id is None and r.region_name == "boundary"
    assert r.boundaries == ["Kx = 0"]


def test_equal_ix_iy_is_pitch_neutral_on_the_kz_zero_boundary():
    r = classify(*k_parameters(100.0, 100.0, 150.0))
    assert r.pitch == "neutral" and r.roll_yaw == "stable" and r.verdict == "neutral"
    assert r.region_id is None and "Kz = 0 (Ky = Kx)" in r.boundaries


def test_point_on_the_stability_curve_is_a_repeated_root_and_neutral():
    kx, ky = stability_curve(num=11)["upper"][5]
    r = classify(kx, ky, float(kz_from_kx_ky(kx, ky)))
    assert r.roll_yaw == "neutral" and r.region_id is None
    assert "(1 + 3Ky + KxKy)^2 = 16 KxKy" in r.boundaries


def test_failed_conditions_are_named_with_values():
    kx, ky = REGION_POINTS[7]
    r = classify(kx, ky, float(kz_from_kx_ky(kx, ky)))
    failed = {c.name: c for c in r.conditions if not c.satisfied}
    assert set(failed) == {"pitch", "roll_yaw_discriminant"}
    assert failed["roll_yaw_discriminant"].value == pytest.approx((1 - 0.9 + 0.06) ** 2 - 16 * 0.06)
    assert r.roll_yaw_divergence == "oscillatory"
    assert classify(0.5, -0.5, float(kz_from_kx_ky(0.5, -0.5))).roll_yaw_divergence == "real"


def test_boundary_curves_lie_on_their_equations():
    curves = boundary_curves()
    for name in ("stability_curve_upper", "stability_curve_lower"):
        kx, ky = curves[name].T
        assert len(kx) > 10
        np.testing.assert_allclose((1 + 3 * ky + kx * ky) ** 2, 16 * kx * ky, atol=1e-12)
        assert np.all(np.abs(ky) <= 1) and np.all(kx <= 0)
    kx, ky = curves["stability_curve_upper"].T
    assert np.all(1 + 3 * ky + kx * ky >= 0)
    kx, ky = curves["stability_curve_lower"].T
    assert np.all(1 + 3 * ky + kx * ky <= 0)
    np.testing.assert_allclose(curves["kz_zero"][:, 0], curves["kz_zero"][:, 1])


def test_vectorised_map_equals_scalar_classification():
    rng = np.random.default_rng(7)
    kx, ky = rng.uniform(-1, 1, (2, 500))
    kx[:5] = 0.0  # include boundary points
    out = stability_map(kx, ky)
    for i in range(kx.size):
        r = classify(kx[i], ky[i], float(out["kz"][i]))
        assert (r.region_id or 0) == out["region_id"][i]
        assert ("stable", "neutral", "unstable")[out["verdict"][i]] == r.verdict


def test_map_on_a_grid_has_all_eight_regions():
    g = np.linspace(-0.99, 0.99, 201)
    kx, ky = np.meshgrid(g, g)
    ids = set(np.unique(stability_map(kx, ky)["region_id"]).tolist())
    assert ids == set(range(0, 9))


def test_condition_values_of_floats_equal_the_array_path():
    """condition_values takes plain arithmetic for Python floats (classify's fast path): same values bit for bit."""
    rng = np.random.default_rng(12)
    kx, ky, kz = rng.uniform(-1.0, 1.0, (3, 200))
    arrays = condition_values(kx, ky, kz)
    for i in range(200):
        scalars = condition_values(float(kx[i]), float(ky[i]), float(kz[i]))
        assert all(type(v) is float for v in scalars)
        assert [float(a[i]) for a in arrays] == list(scalars)
