"""Batch stability (core.stability.batch) against the one-design functions, row by row."""

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from core.body.inertia import k_parameters, moments_from_k, principal_moments
from core.errors import InertiaNotPhysicalError, InputError, OrbitNotPhysicalError
from core.linear.rigid_body import natural_modes
from core.stability.batch import CHUNK_ROWS, CONDITION_NAMES, INVALID, MODE_NAMES, batch_stability
from core.stability.classification import (
    VERDICTS,
    classify,
    condition_values,
    kz_from_kx_ky,
    mode_codes,
    region_ids,
    region_ids_from_codes,
)
from core.stability.k_plane import BOUNDARY_KEYS, boundary_distances, k_plane_margins
from tests.strategies import design_batches, k_points, mean_motions, physical_moments

N = 1.1e-3
FREQ_RTOL = 1e-13
"""Batch and natural_modes evaluate the same root formulas in the same order; allow a few ulp
in case numpy's vectorised sqrt differs from its scalar path."""


def assert_row_matches_scalar(res, i, moments, n):
    kx, ky, kz = (float(v) for v in k_parameters(*moments))
    r = classify(kx, ky, kz)
    # exact on purpose: K and the conditions are + - * / of the moments, correctly rounded (IEEE 754) in
    # numpy's vectorised loops on every instruction set as in the scalar path; only roots may differ (FREQ_RTOL)
    np.testing.assert_array_equal(res.k[i], [kx, ky, kz])
    assert VERDICTS[res.verdict[i]] == r.verdict
    assert VERDICTS[res.pitch[i]] == r.pitch
    assert VERDICTS[res.roll_yaw[i]] == r.roll_yaw
    assert (int(res.region_id[i]) or None) == r.region_id
    np.testing.assert_array_equal(res.conditions[i], [c.value for c in r.conditions])
    modes = natural_modes(kx, ky, kz, n)
    assert [m.name for m in modes] == list(MODE_NAMES)
    want_f = [m.frequency_rad_s if m.frequency_rad_s > 0 else np.nan for m in modes]
    np.testing.assert_allclose(res.frequencies_rad_s[i], want_f, rtol=FREQ_RTOL, atol=0)
    np.testing.assert_allclose(res.growth_rates_1_s[i], [m.growth_rate_1_s for m in modes],
                               rtol=FREQ_RTOL, atol=1e-300)
    d, _ = boundary_distances(kx, ky)
    assert res.boundary_distance[i] == pytest.approx(float(d.min()), rel=1e-12, abs=1e-15)
    ties = np.flatnonzero(d <= d.min() * (1 + 1e-12))
    assert res.nearest_boundary[i] in ties
    # the signed margin is the one-design signed_margin (same distance tolerance as above)
    signed = k_plane_margins(kx, ky, kz).signed_margin
    assert res.stability_margin[i] == pytest.approx(signed, rel=1e-12, abs=1e-15)


@settings(max_examples=60)
@given(design_batches(), mean_motions())
def test_rows_equal_classify_and_natural_modes_and_bad_rows_are_reported(batch, n):
    rows, bad = batch
    res = batch_stability(rows, n)
    assert [e.row for e in res.errors] == bad
    assert np.array_equal(np.flatnonzero(~res.valid), bad)
    for e in res.errors:
        with pytest.raises(InertiaNotPhysicalError) as exc:
            principal_moments(rows[e.row], name=f"inertia_kg_m2[{e.row}]")
        assert e.message == str(exc.value)
        assert np.all(np.isnan(res.k[e.row])) and res.verdict[e.row] == INVALID and res.region_id[e.row] == INVALID
        assert res.row(e.row) == {"row": e.row, "error": e.message}
    good = [i for i in range(len(rows)) if i not in bad]
    for i in good:
        assert_row_matches_scalar(res, i, rows[i], n)
    if good:  # the other rows are unaffected: same answers as a batch of the good rows alone
        alone = batch_stability(rows[good], n)
        for name in ("k", "verdict", "region_id", "frequencies_rad_s", "conditions", "boundary_distance"):
            np.testing.assert_array_equal(getattr(res, name)[good], getattr(alone, name))


def test_many_rows_across_chunks_equal_the_scalar_functions():
    rng = np.random.default_rng(11)
    s = rng.uniform(0.0, 1.0, (CHUNK_ROWS + 500, 3))
    rows = np.column_stack([s[:, 1] + s[:, 2], s[:, 0] + s[:, 2], s[:, 0] + s[:, 1]])
    rows[CHUNK_ROWS - 1] = [1.0, 1.0, 3.0]  # a bad row at a chunk's end
    res = batch_stability(rows, N)
    assert [e.row for e in res.errors] == [CHUNK_ROWS - 1]
    for i in list(range(0, rows.shape[0], 97)) + [CHUNK_ROWS, CHUNK_ROWS - 2]:
        assert_row_matches_scalar(res, i, rows[i], N)
    assert set(np.unique(res.region_id[res.valid]).tolist()) >= {1, 2, 3, 4, 5, 6, 7, 8}


def test_boundary_designs_are_neutral_region_zero_as_classify_says():
    rows = np.array([[100.0, 100.0, 150.0], [1e-6, 100.0, 100.0], [100.0, 200.0, 200.0], [150.0, 100.0, 100.0]])
    res = batch_stability(rows, N)
    for i, m in enumerate(rows):
        assert_row_matches_scalar(res, i, m, N)
    assert res.region_id.tolist() == [0, 0, 0, 0]


def test_notes_special_case_iy_equal_iz_ix_to_zero():
    res = batch_stability([[1e-9, 100.0, 100.0]], N)
    kx, ky, kz = res.k[0]
    assert kx == 0.0 and ky == pytest.approx(1.0, abs=1e-10) and kz == pytest.approx(1.0, abs=1e-10)
    f = dict(zip(MODE_NAMES, res.frequencies_rad_s[0], strict=True))
    assert f["pitch"] == pytest.approx(N * math.sqrt(3.0), rel=1e-9)
    assert f["roll_yaw_fast"] == pytest.approx(2.0 * N, rel=1e-9)
    assert np.isnan(f["roll_yaw_slow"])  # the zero root on Kx = 0 does not oscillate
    assert VERDICTS[res.verdict[0]] == "neutral" and BOUNDARY_KEYS[res.nearest_boundary[0]] == "kx_zero"


def test_frequencies_are_nan_exactly_where_a_mode_does_not_oscillate():
    # region 5 (Kx > 0, Ky < 0): KxKy < 0 gives one real roll-yaw pair; Kz < 0 a real pitch pair
    m = [float(v) for v in moments_from_k(0.5, -0.5, ix=100.0)]
    res = batch_stability([m], N)
    f, g = res.frequencies_rad_s[0], res.growth_rates_1_s[0]
    assert np.isnan(f[0]) and g[0] > 0  # pitch diverges without oscillating
    assert np.sum(np.isnan(f[1:])) == 1 and np.sum(g[1:] > 0) == 1
    row = res.row(0)
    assert row["frequencies_rad_s"]["pitch"] is None and row["verdict"] == "unstable" and row["region_id"] == 5


def test_per_row_mean_motion_and_its_row_errors():
    rows = np.array([[100.0, 200.0, 250.0]] * 4)
    n = np.array([1e-3, 2e-3, -1.0, np.nan])
    res = batch_stability(rows, n)
    assert [e.row for e in res.errors] == [2, 3]
    assert res.errors[0].message == "mean_motion_rad_s[2] must be positive, found -1"
    assert res.errors[1].message == "mean_motion_rad_s[3] must be finite, found nan"
    assert res.frequencies_rad_s[1, 0] == pytest.approx(2.0 * res.frequencies_rad_s[0, 0], rel=1e-15)
    assert_row_matches_scalar(res, 1, rows[1], 2e-3)


def test_a_row_with_two_faults_reports_both():
    res = batch_stability(np.array([[1.0, 1.0, 3.0]]), np.array([0.0]))
    assert res.errors[0].message == ("inertia_kg_m2[0] violates the triangle inequality: Ix + Iy = 2 < Iz = 3; "
                                     "mean_motion_rad_s[0] must be positive, found 0")


@pytest.mark.parametrize(
    "inertias, n, error, match",
    [
        ([[1.0, 2.0]], N, InertiaNotPhysicalError, r"shape \(N, 3\) with N >= 1, found shape \(1, 2\)"),
        ([1.0, 2.0, 3.0], N, InertiaNotPhysicalError, r"shape \(N, 3\) with N >= 1, found shape \(3,\)"),
        (np.zeros((0, 3)), N, InertiaNotPhysicalError, r"found shape \(0, 3\)"),
        ([["a", 1, 2]], N, InertiaNotPhysicalError, "must be an array of numbers"),
        ([[1.0, 2.0, 2.5]], -1.0, OrbitNotPhysicalError, "mean_motion_rad_s must be positive, found -1"),
        ([[1.0, 2.0, 2.5]], [N, N], OrbitNotPhysicalError, r"expected shape \(1,\), found shape \(2,\)"),
    ],
)
def test_whole_request_errors(inertias, n, error, match):
    with pytest.raises(error, match=match):
        batch_stability(inertias, n)


def test_row_limit():
    rows = np.tile([100.0, 200.0, 250.0], (11, 1))
    with pytest.raises(InputError, match="expected at most 10, found 11"):
        batch_stability(rows, N, max_rows=10)
    assert len(batch_stability(rows, N, max_rows=None)) == 11


def test_optional_parts_are_left_out():
    res = batch_stability([[100.0, 200.0, 250.0]], N, frequencies=False, margins=False)
    assert np.all(np.isnan(res.frequencies_rad_s)) and np.isnan(res.boundary_distance[0])
    assert res.nearest_boundary[0] == INVALID and VERDICTS[res.verdict[0]] == "stable"
    assert res.row(0)["nearest_boundary"] is None
    assert np.isnan(res.stability_margin[0])


def test_stability_margin_signs_follow_the_verdict_and_error_rows_are_nan():
    # Lagrange (stable), DeBra-Delp-like unstable (region 4), a neutral row (Ix = Iy: Kz = 0), a bad row
    res = batch_stability([[100.0, 200.0, 250.0], [200.0, 250.0, 100.0], [100.0, 100.0, 150.0],
                           [50.0, 100.0, 200.0]], N)
    assert [VERDICTS[v] for v in res.verdict[:3]] == ["stable", "unstable", "neutral"]
    assert res.stability_margin[0] == res.boundary_distance[0] > 0
    assert res.stability_margin[1] == -res.boundary_distance[1] < 0
    assert res.stability_margin[2] == 0.0
    assert np.isnan(res.stability_margin[3]) and not res.valid[3]


def test_condition_names_match_classify():
    r = classify(0.3, 0.6, float(kz_from_kx_ky(0.3, 0.6)))
    assert tuple(c.name for c in r.conditions) == CONDITION_NAMES


# --- region ids against the roots of the characteristic polynomials ----------------------------

SPECIAL_K = [0.0, 1e-11, -1e-11, 0.25, -1.0 / 3.0, 1.0, -1.0]
OFF_BOUNDARY = 1e-6
"""Points this close to a boundary (Kx, Ky or Kz = 0, or a double root of the roll-yaw quartic) are
left to the boundary tests: np.roots' rounding there is ~1e-8 relative."""


def region_from_roots(kx: float, ky: float) -> int | None:
    """The region of (Kx, Ky) from the eigenvalues (the region names' own definitions), or None near a
    boundary. Pitch: lambda^2 = -3 Kz n^2; roll-yaw: x^2 + (1 + 3Ky + KxKy) x + 4 KxKy = 0, x = (lambda/n)^2.
    A pair is stable when its x roots are real and negative (lambda imaginary)."""
    kz = (ky - kx) / (1.0 - kx * ky)
    b, c = 1.0 + 3.0 * ky + kx * ky, 4.0 * kx * ky
    if min(abs(kx), abs(ky), abs(kz), abs(b * b - 4.0 * c)) < OFF_BOUNDARY:
        return None
    x = np.roots([1.0, b, c])
    real = bool(np.all(np.abs(x.imag) <= 1e-12 * np.abs(x).max()))
    roll_yaw_stable = real and bool(np.all(x.real < 0))
    if kz > 0:
        if roll_yaw_stable:
            return 1 if kx > 0 else 2  # Lagrange, DeBra-Delp
        return 3 if real and np.any(x.real > 0) else 4  # real or oscillatory roll-yaw divergence
    if kx * ky < 0:
        return 5
    if not roll_yaw_stable:
        return 7
    return 6 if kx > 0 else 8


def test_region_ids_on_a_grid_are_those_of_the_roots():
    g = np.linspace(-0.9975, 0.9975, 400)
    kx, ky = (a.ravel() for a in np.meshgrid(g, g))
    expected = np.array([region_from_roots(a, b) or -1 for a, b in zip(kx, ky, strict=True)])
    off = expected >= 0
    got = region_ids(kx, ky, kz_from_kx_ky(kx, ky))
    np.testing.assert_array_equal(got[off], expected[off])
    assert set(np.unique(expected[off]).tolist()) == set(range(1, 9))


@settings(max_examples=300)
@given(k_points())
def test_region_ids_are_those_of_the_roots(point):
    kx, ky = point
    expected = region_from_roots(kx, ky)
    if expected is not None:
        assert int(region_ids(kx, ky, kz_from_kx_ky(kx, ky))) == expected


@settings(max_examples=300)
@given(st.one_of(k_points(), st.tuples(st.sampled_from(SPECIAL_K), st.sampled_from(SPECIAL_K))))
@example((0.3, 0.3))  # Kz = 0
def test_region_table_from_given_codes_equals_the_codes_it_computes(point):
    """region_ids_from_codes with the caller's mode codes (the batch path) = region_ids computing them."""
    kx, ky = point
    kz = kz_from_kx_ky(kx, ky)
    p, r = mode_codes(kx, ky, kz)
    kxa, kya, kza = (np.atleast_1d(v) for v in (kx, ky, kz))
    assert region_ids_from_codes(kxa, kya, kza, np.atleast_1d(p), np.atleast_1d(r))[0] == region_ids(kx, ky, kz)


@settings(max_examples=50)
@given(physical_moments())
def test_condition_values_of_a_single_valid_row(m):
    res = batch_stability([m], N)
    np.testing.assert_array_equal(res.conditions[0], condition_values(*k_parameters(*m)))


# --- a pitch wheel per row (issue 15) --------------------------------------------------------------

def test_rows_with_a_pitch_wheel_are_the_gyrostats_and_rows_without_are_unchanged():
    from core.gyrostat.model import gyrostat_conditions, gyrostat_linear_model
    from core.stability.batch import WHEEL_REGION

    n = 0.0011
    rows = np.array([[100.0, 200.0, 250.0], [250.0, 100.0, 200.0], [100.0, 200.0, 250.0], [100.0, 190.0, 95.0]])
    hz = np.array([0.0, 50 * n * 200.0, 0.05, -0.01])
    plain = batch_stability(rows, n)
    wheel = batch_stability(rows, n, wheel_hz_n_m_s=hz)
    for name in ("verdict", "roll_yaw", "region_id", "k", "frequencies_rad_s", "stability_margin"):
        assert np.array_equal(getattr(wheel, name)[0], getattr(plain, name)[0], equal_nan=True), name
    for i in (1, 2, 3):
        c = gyrostat_conditions(rows[i], n, hz[i])
        assert wheel.region_id[i] == WHEEL_REGION and np.isnan(wheel.stability_margin[i])
        assert VERDICTS[wheel.verdict[i]] == c.verdict
        # the batch takes Iz/Ix from K (core.body.inertia.moments_from_k), the conditions from the moments: a few ulp
        np.testing.assert_allclose(wheel.conditions[i], [c.pitch, c.roll_yaw_product, c.roll_yaw_sum,
                                                         c.roll_yaw_discriminant], rtol=1e-13, atol=0)
        if c.verdict == "stable":  # oscillating modes: the frequencies are the eigenvalues' imaginary parts
            lam = gyrostat_linear_model(rows[i], n, [0.0, 0.0, hz[i]]).eigenvalues
            expected = np.sort(np.unique(np.round(np.abs(lam.imag[lam.imag > 0]), 15)))
            np.testing.assert_allclose(np.sort(wheel.frequencies_rad_s[i]), expected, rtol=1e-9)
    # a zero wheel everywhere is no wheel, bit for bit
    zero = batch_stability(rows, n, wheel_hz_n_m_s=0.0)
    assert np.array_equal(zero.verdict, plain.verdict) and np.array_equal(zero.region_id, plain.region_id)


def test_a_wheel_must_be_finite():
    with pytest.raises(InputError, match="wheel_hz_n_m_s must be finite numbers"):
        batch_stability([[100.0, 200.0, 250.0]], 0.0011, wheel_hz_n_m_s=[np.nan])
