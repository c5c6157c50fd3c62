"""Linear model about LVLH: state matrix, characteristic polynomials, modes (core.linear.rigid_body)."""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from core.body.inertia import k_parameters
from core.errors import InputError
from core.linear.rigid_body import (
    analytic_eigenvalue_list,
    analytic_eigenvalues,
    characteristic_polynomials,
    linear_model,
    natural_modes,
    sort_eigenvalues,
    state_matrix,
)
from tests.core.tolerances import EIGEN_RTOL
from tests.strategies import physical_moments

N = 1.1e-3  # rad/s


def match(a, b):
    """Pair each value of a with the nearest unused value of b; return max distance."""
    b = list(b)
    worst = 0.0
    for x in a:
        i = int(np.argmin([abs(x - y) for y in b]))
        worst = max(worst, abs(x - b.pop(i)))
    return worst


def min_separation(values):
    v = np.asarray(values)
    d = np.abs(v[:, None] - v[None, :]) + np.eye(v.size) * 1e9
    return float(d.min())


def test_notes_special_case_roll_yaw_2n_and_pitch_n_sqrt3():
    """Iy = Iz, Ix -> 0: Kx = 0, Ky -> 1, Kz -> 1, roll-yaw 2n, pitch n sqrt(3) (seed notes)."""
    m = [1e-9, 100.0, 100.0]
    kx, ky, kz = k_parameters(*m)
    assert kx == 0.0 and ky == pytest.approx(1.0, abs=1e-10) and kz == pytest.approx(1.0, abs=1e-10)
    modes = {md.name: md for md in natural_modes(kx, ky, kz, N)}
    assert modes["roll_yaw_fast"].frequency_rad_s == pytest.approx(2 * N, rel=1e-9)
    assert modes["pitch"].frequency_rad_s == pytest.approx(np.sqrt(3) * N, rel=1e-9)
    assert modes["pitch"].period_s == pytest.approx(2 * np.pi / (np.sqrt(3) * N), rel=1e-9)
    w = np.linalg.eigvals(state_matrix(m, N))
    assert np.max(np.abs(w.imag)) == pytest.approx(2 * N, rel=1e-9)


def k_form_state_matrix(kx, ky, kz, n, gg=True):
    """PHYSICS.md's K-form equations, written independently of core.linear.rigid_body."""
    a = np.zeros((6, 6))
    a[:3, 3:] = np.eye(3)
    a[3, 0], a[3, 4] = -(n**2) * kx, -n * (kx - 1)
    a[4, 1], a[4, 3] = -(4 if gg else 1) * n**2 * ky, -n * (1 - ky)
    a[5, 2] = -3 * n**2 * kz if gg else 0.0
    return a


@given(physical_moments())
def test_state_matrix_from_euler_equations_equals_the_k_form(m):
    k = k_parameters(*m)
    # Compare in units of n^2 (angle columns) and n (rate columns), where entries are K-sized.
    # The two forms round differently: (Ix + Iy - Iz) / Iy against 1 - (Iz - Ix) / Iy loses
    # up to eps * max(I) / min(I) to cancellation, so that is the tolerance (times 64 ulp).
    scale = np.array([N**2] * 3 + [N] * 3)
    atol = 64 * np.finfo(float).eps * max(m) / min(m)
    for model, gg in (("gravity_gradient", True), ("torque_free", False)):
        np.testing.assert_allclose(state_matrix(m, N, model) / scale, k_form_state_matrix(*k, N, gg) / scale,
                                   rtol=0, atol=atol)


@settings(max_examples=200)
@given(physical_moments())
def test_eigenvalues_equal_roots_of_the_characteristic_equations(m):
    kx, ky, kz = (float(v) for v in k_parameters(*m))
    # PHYSICS.md: lambda^4 + n^2 lambda^2 (1 + 3Ky + KxKy) + 4 n^4 KxKy = 0 and lambda^2 + 3 n^2 Kz = 0
    quartic = np.roots([1, 0, N**2 * (1 + 3 * ky + kx * ky), 0, 4 * N**4 * kx * ky])
    pitch = np.roots([1, 0, 3 * N**2 * kz])
    published = np.concatenate([quartic, pitch])
    assume(min_separation(published) > 1e-3 * N)  # repeated roots are ill-conditioned for eig
    numeric = np.linalg.eigvals(state_matrix(m, N))
    assert match(numeric, published) <= EIGEN_RTOL * N * 10
    assert match(analytic_eigenvalues(kx, ky, kz, N), published) <= EIGEN_RTOL * N


@given(physical_moments())
def test_torque_free_roots_are_n_and_n_sqrt_kxky(m):
    """Without GG: lambda^2 = -n^2 or -n^2 KxKy (PHYSICS.md), pitch a double zero."""
    kx, ky, kz = (float(v) for v in k_parameters(*m))
    expected = np.concatenate([np.sqrt(complex(-1)) * N * np.array([1, -1]),
                               np.sqrt(complex(-kx * ky)) * N * np.array([1, -1]), [0, 0]])
    assert match(analytic_eigenvalues(kx, ky, kz, N, "torque_free"), expected) <= 1e-15


def test_notes_typo_polynomial_disagrees_with_the_state_matrix():
    """The notes once print 1 + 3Kx + KxKy; only 1 + 3Ky + KxKy matches the dynamics."""
    m = [100.0, 200.0, 250.0]
    kx, ky, kz = k_parameters(*m)
    pitch_freq = np.sqrt(3 * kz) * N
    ry = [w for w in np.linalg.eigvals(state_matrix(m, N)) if abs(abs(w.imag) - pitch_freq) > 1e-9 * N]
    assert len(ry) == 4
    right = np.roots([1, 0, N**2 * (1 + 3 * ky + kx * ky), 0, 4 * N**4 * kx * ky])
    typo = np.roots([1, 0, N**2 * (1 + 3 * kx + kx * ky), 0, 4 * N**4 * kx * ky])
    assert match(ry, right) < 1e-12 * N
    assert match(ry, typo) > 1e-2 * N


@given(physical_moments())
def test_eigenvectors_satisfy_a_v_equals_lambda_v(m):
    lm = linear_model(m, N)
    assume(min_separation(lm.eigenvalues) > 1e-3 * N)
    resid = lm.state_matrix @ lm.eigenvectors - lm.eigenvectors * lm.eigenvalues
    assert np.max(np.abs(resid)) < 1e-9 * N


def test_polynomial_coefficients_vanish_at_the_eigenvalues():
    m = [100.0, 200.0, 250.0]
    lm = linear_model(m, N)
    p = lm.polynomials
    ry = [lam for lam in lm.eigenvalues if abs(np.polyval(p.pitch, lam)) > 1e-12 * N**2]
    assert len(ry) == 4
    for lam in ry:
        assert abs(np.polyval(p.roll_yaw, lam)) < 1e-12 * N**4
    cp = characteristic_polynomials(*k_parameters(*m), N, "torque_free")
    np.testing.assert_allclose(cp.pitch, [1, 0, 0])


def test_modes_report_frequency_growth_and_period():
    # Region 6 (pitch unstable): Kz < 0 gives a real pitch root with growth n sqrt(-3Kz).
    m = [200.0, 100.0, 250.0]
    kx, ky, kz = k_parameters(*m)
    pitch = natural_modes(kx, ky, kz, N)[0]
    assert pitch.frequency_rad_s == 0.0 and pitch.period_s is None
    assert pitch.growth_rate_1_s == pytest.approx(N * np.sqrt(-3 * kz), rel=1e-12)


def test_unknown_model_is_refused():
    with pytest.raises(InputError, match="model must be one of gravity_gradient, torque_free; found 'gg'"):
        state_matrix([1, 1, 1], N, "gg")


def _numpy_sort(values):
    """The order sort_eigenvalues had with numpy: lexsort on np.round(., 14) of the parts, after + 0.0."""
    v = np.asarray(values, dtype=complex) + 0.0
    with np.errstate(over="ignore"):  # x 1e14 overflows for the largest floats: inf keys
        return v[np.lexsort((np.round(v.imag, 14), np.round(v.real, 14)))]


_parts = st.one_of(
    st.sampled_from([0.0, -0.0, 1e-15, -1e-15, 5e-15, -5e-15, 1.5e-14, 2.5e-14, 1e-3, -1e-3]),
    st.floats(-1e3, 1e3, allow_nan=False),
    st.floats(-1e-12, 1e-12, allow_nan=False),  # around the 14-decimal rounding
    st.floats(allow_nan=False, allow_infinity=False),
)


@pytest.mark.property
@given(st.lists(st.builds(complex, _parts, _parts), min_size=0, max_size=12))
def test_sort_eigenvalues_is_numpys_lexsort_bit_for_bit(values):
    got, want = sort_eigenvalues(values), _numpy_sort(values)
    assert got.dtype == want.dtype and got.shape == want.shape
    assert [(z.real, z.imag) for z in got.tolist()] == [(z.real, z.imag) for z in want.tolist()]
    assert all(str(a) == str(b) for a, b in zip(got.tolist(), want.tolist(), strict=True))  # signs of zeros too


def test_sort_eigenvalues_takes_arrays_and_non_finite_values():
    w = np.array([1j, -1j, 0.0, np.nan, 2.0 + 0j, -np.inf])
    np.testing.assert_array_equal(sort_eigenvalues(w), _numpy_sort(w))
    assert sort_eigenvalues(np.array([1e300 + 1j, -1e300])).tolist() == [-1e300 + 0j, 1e300 + 1j]


_k = st.one_of(st.floats(-1.0, 1.0), st.sampled_from([0.0, -0.0, 1.0, -1.0, 0.5, 1e-12]))


@pytest.mark.property
@given(_k, _k, st.sampled_from(["gravity_gradient", "torque_free"]))
def test_eigenvalues_from_shared_roots_are_the_old_formulas_bit_for_bit(kx, ky, model):
    # before principal_roots: s * n * sqrt(x) for s = +-1, sorted by numpy's lexsort
    import cmath

    from core.linear.rigid_body import lambda_squared_roots, principal_roots
    from core.stability.classification import kz_from_kx_ky

    kz = float(kz_from_kx_ky(kx, ky))
    assume(kz == kz)
    n = 0.0011
    old = _numpy_sort(np.array([s * n * cmath.sqrt(x) for x in lambda_squared_roots(kx, ky, kz, model)
                                for s in (1.0, -1.0)], dtype=complex))
    roots = principal_roots(kx, ky, kz, n, model)
    for got in (analytic_eigenvalues(kx, ky, kz, n, model), analytic_eigenvalues(kx, ky, kz, n, model, roots)):
        assert [str(z) for z in got.tolist()] == [str(z) for z in old.tolist()]
    assert natural_modes(kx, ky, kz, n, model, roots) == natural_modes(kx, ky, kz, n, model)
    listed = analytic_eigenvalue_list(kx, ky, kz, n, model, roots)
    assert all(type(z) is complex for z in listed) and [str(z) for z in listed] == [str(z) for z in old.tolist()]
