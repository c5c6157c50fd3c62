"""Inertia validation, principal axes and K parameters (core.body.inertia)."""

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from core.attitude.frames import a_123
from core.body.inertia import inertia_from_input, k_parameters, moments_from_k, principal_axes, principal_moments
from core.errors import InertiaNotPhysicalError
from tests.core.tolerances import ROTATION
from tests.strategies import physical_moments


@pytest.mark.parametrize(
    "value, message",
    [
        ([50, 100, 200], r"^inertia_kg_m2 violates the triangle inequality: Ix \+ Iy = 150 < Iz = 200$"),
        ([300, 100, 150], r"violates the triangle inequality: Iy \+ Iz = 250 < Ix = 300"),
        ([100, 300, 150], r"violates the triangle inequality: Iz \+ Ix = 250 < Iy = 300"),
        ([0, 100, 100], "Ix must be positive, found 0"),
        ([100, -5, 100], "Iy must be positive, found -5"),
        ([100, 100, float("nan")], "must contain only finite numbers"),
        ([100, 100, float("inf")], "must contain only finite numbers"),
        ([100, 100], "must be .* found an array of shape"),
        ("abc", "must be"),
    ],
)
def test_bad_moments_name_the_problem(value, message):
    with pytest.raises(InertiaNotPhysicalError, match=message):
        inertia_from_input(value)


def test_flat_plate_equality_is_accepted():
    assert principal_moments([100.0, 200.0, 300.0]).tolist() == [100.0, 200.0, 300.0]


def test_asymmetric_tensor_is_refused_with_the_entries():
    j = [[100, 1, 0], [0, 200, 0], [0, 0, 250]]
    with pytest.raises(InertiaNotPhysicalError, match=r"must be symmetric.*J\[0\]\[1\] = 1 but J\[1\]\[0\] = 0"):
        principal_axes(j)


def test_indefinite_tensor_is_refused():
    with pytest.raises(InertiaNotPhysicalError, match="positive definite"):
        principal_axes([[100, 0, 0], [0, 200, 0], [0, 0, -250]])


# Three rotations of at most 0.25 rad compose to at most 0.75 rad < 45 deg, so each
# principal axis stays nearest to the given axis it came from.
@given(physical_moments(), st.tuples(*[st.floats(-0.25, 0.25)] * 3))
def test_tensor_gives_back_its_principal_moments_on_the_nearest_axes(m, angles):
    """J = R^T diag(m) R for a rotation R under 45 deg: body x, y, z keep the moments m."""
    r = a_123(np.array(angles))
    j = r.T @ np.diag(m) @ r
    p = principal_axes(j)
    spread = np.min(np.abs(np.subtract.outer(m, m)) + np.eye(3) * 1e9) / np.max(m)
    assume(spread > 1e-3)  # distinct moments: the axes are defined
    np.testing.assert_allclose(p.moments_kg_m2, m, rtol=1e-9)
    d = p.dcm_body_from_given
    np.testing.assert_allclose(d @ j @ d.T, np.diag(p.moments_kg_m2), atol=1e-9 * np.max(m))
    assert np.linalg.det(d) == pytest.approx(1.0, abs=ROTATION)
    np.testing.assert_allclose(np.abs(d), np.abs(r), atol=1e-6)


def test_diagonal_tensor_permuted_axes_keep_their_names():
    p = principal_axes(np.diag([250.0, 100.0, 200.0]))
    assert p.moments_kg_m2.tolist() == [250.0, 100.0, 200.0]
    np.testing.assert_allclose(p.dcm_body_from_given, np.eye(3))


def test_k_parameters_definition():
    kx, ky, kz = k_parameters(100.0, 200.0, 250.0)
    assert (kx, ky, kz) == (50 / 100, 150 / 200, 100 / 250)


@given(physical_moments())
def test_k_parameters_obey_the_physical_identities(m):
    kx, ky, kz = k_parameters(*m)
    assert abs(kx) <= 1 + 1e-12 and abs(ky) <= 1 + 1e-12
    assume(abs(1 - kx * ky) > 1e-6)
    assert kz == pytest.approx((ky - kx) / (1 - kx * ky), abs=1e-9)


@given(st.floats(-0.99, 0.99), st.floats(-0.99, 0.99))
def test_moments_from_k_round_trip(kx, ky):
    ix, iy, iz = moments_from_k(kx, ky, ix=10.0)
    m = principal_moments([float(ix), float(iy), float(iz)])
    np.testing.assert_allclose(k_parameters(*m)[:2], [kx, ky], atol=1e-12)


def _outcome(f, value):
    try:
        p = f(value)
    except InertiaNotPhysicalError as exc:
        return "error", str(exc)
    if isinstance(p, np.ndarray):
        return "moments", p.dtype, p.tolist()
    return "inertia", p.moments_kg_m2.tolist(), p.dcm_body_from_given.tolist(), p.tensor_kg_m2.tolist()


@pytest.mark.property
@given(st.lists(st.one_of(st.floats(-10.0, 500.0),
                          st.sampled_from([0.0, -0.0, 1e-300, 1e300, float("nan"), float("inf")])),
                min_size=3, max_size=3))
def test_three_floats_take_a_short_path_with_the_same_answer_and_message(values):
    # a list of three Python floats skips numpy's checks; a numpy array of the same numbers takes them
    for f in (principal_moments, inertia_from_input):
        assert _outcome(f, list(values)) == _outcome(f, np.array(values, dtype=float)), f.__name__
        assert _outcome(f, tuple(values)) == _outcome(f, np.array(values, dtype=float)), f.__name__


def test_principal_inertia_arrays_are_new_each_time():
    a, b = inertia_from_input([100.0, 200.0, 250.0]), inertia_from_input([100.0, 200.0, 250.0])
    a.dcm_body_from_given[0, 0] = 5.0
    assert b.dcm_body_from_given[0, 0] == 1.0 and inertia_from_input([1.0, 1.0, 1.0]).dcm_body_from_given[0, 0] == 1.0
