"""Given (structure) axes and principal axes (core.body.body_axes): round trips and covariance."""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from core.attitude.frames import a_123, dcm_from_quaternion, omega_from_euler_rates
from core.attitude.gravity_gradient import gg_torque, gg_torque_tensor, radial_unit_vector
from core.body.body_axes import (
    alpha_to_given,
    alpha_to_principal,
    check_body_axes,
    dcm_to_given,
    dcm_to_principal,
    rates_to_given,
    rates_to_principal,
    vectors_to_given,
    vectors_to_principal,
)
from core.body.inertia import principal_axes
from core.errors import AttitudeError
from tests.core.tolerances import ROTATION

angle = st.floats(-np.pi, np.pi, allow_nan=False)
regular_alpha = st.tuples(angle, st.floats(-1.5, 1.5), angle).map(np.array)
rate = st.floats(-1e-2, 1e-2, allow_nan=False)
component = st.floats(-1.0, 1.0, allow_nan=False)
rotation = st.tuples(component, component, component, component).filter(
    lambda q: np.linalg.norm(q) > 0.1).map(lambda q: dcm_from_quaternion(np.array(q)))
moments = st.tuples(st.floats(1.0, 2.0), st.floats(1.0, 2.0), st.floats(1.0, 2.0)).map(np.array)
vector = st.tuples(component, component, component).map(np.array)

ROUND_TRIP = 1e-9
"""Angles through the other axes' 1-2-3 angles: the extraction loses ~eps / |cos(alpha_y)| and the
strategies keep |cos(alpha_y)| >= 1e-3 on both sides, so ~1e-13 rad; 1e-9 leaves room for the rates
(divided by cos(alpha_y) once more)."""

MOU = 3.986004418e14  # m^3/s^2, Earth
RADIUS_M = 6.8e6


def assert_same_angles(actual, desired):
    """Equal modulo 2 pi (pi and -pi are the same angle)."""
    diff = np.angle(np.exp(1j * (np.asarray(actual) - np.asarray(desired))))
    np.testing.assert_allclose(diff, 0.0, rtol=0, atol=ROUND_TRIP)


def tensor(r, m):
    """J = R^T diag(m) R: the tensor in given axes of a body whose principal axes are R's rows."""
    return r.T @ np.diag(m) @ r


@given(rotation, moments, regular_alpha)
def test_attitude_round_trip_given_principal_given(r, m, alpha_g):
    d = principal_axes(tensor(r, m)).dcm_body_from_given
    alpha_p = alpha_to_principal(alpha_g, d)
    assume(abs(np.cos(alpha_p[1])) > 1e-3 and abs(np.cos(alpha_g[1])) > 1e-3)
    assert_same_angles(alpha_to_given(alpha_p, d), alpha_g)
    np.testing.assert_allclose(a_123(alpha_p), d @ a_123(alpha_g), rtol=0, atol=ROTATION)


@given(rotation, moments, vector)
def test_vector_round_trip_given_principal_given(r, m, v_g):
    d = principal_axes(tensor(r, m)).dcm_body_from_given
    v_p = vectors_to_principal(v_g, d)
    np.testing.assert_allclose(np.linalg.norm(v_p), np.linalg.norm(v_g), rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(vectors_to_given(v_p, d), v_g, rtol=0, atol=ROTATION)


@given(rotation, regular_alpha)
def test_attitude_matrices_round_trip(r, alpha):
    a = a_123(alpha)
    np.testing.assert_allclose(dcm_to_given(dcm_to_principal(a, r), r), a, rtol=0, atol=ROTATION)


@settings(max_examples=50)
@given(rotation, moments, regular_alpha, st.tuples(rate, rate, rate).map(np.array))
def test_rates_round_trip_and_rotate_the_relative_rate(r, m, alpha_g, alpha_dot_g):
    d = principal_axes(tensor(r, m)).dcm_body_from_given
    alpha_p, alpha_dot_p = rates_to_principal(alpha_g, alpha_dot_g, d)
    assume(abs(np.cos(alpha_p[1])) > 1e-3 and abs(np.cos(alpha_g[1])) > 1e-3)
    # the rate relative to LVLH is one vector: w_P = D w_G
    np.testing.assert_allclose(omega_from_euler_rates(alpha_p, alpha_dot_p, 0.0),
                               d @ omega_from_euler_rates(alpha_g, alpha_dot_g, 0.0), rtol=0, atol=1e-14)
    back_alpha, back_rates = rates_to_given(alpha_p, alpha_dot_p, d)
    assert_same_angles(back_alpha, alpha_g)
    np.testing.assert_allclose(back_rates, alpha_dot_g, rtol=0, atol=ROUND_TRIP)


@given(rotation, moments, regular_alpha)
def test_given_axes_torque_is_c_cross_jc_in_given_axes(r, m, alpha_g):
    """Through the principal axes and back equals the tensor formula in the given axes."""
    j = tensor(r, m)
    p = principal_axes(j)
    alpha_p = alpha_to_principal(alpha_g, p.dcm_body_from_given)
    via_principal = vectors_to_given(gg_torque(p.moments_kg_m2, radial_unit_vector(alpha_p), MOU, RADIUS_M),
                                     p.dcm_body_from_given)
    direct = gg_torque_tensor(j, radial_unit_vector(alpha_g), MOU, RADIUS_M)
    scale = 3 * MOU / RADIUS_M**3 * np.max(m)
    np.testing.assert_allclose(via_principal, direct, rtol=0, atol=1e-12 * scale)


@pytest.mark.parametrize("split", [0.0, 1e-12, 1e-6])
def test_equal_moments_given_axes_do_not_depend_on_the_principal_axes_chosen(split):
    """Equal (or nearly equal) moments: the principal axes are not unique (core picks some), the
    given-axes torque is (docs/physics.md#structure-axes)."""
    r = dcm_from_quaternion(np.array([0.9, 0.2, -0.3, 0.25]))
    j = tensor(r, np.array([100.0, 100.0 + split, 150.0]))
    p = principal_axes(j)
    alpha_g = np.array([0.3, -0.2, 0.7])
    alpha_p = alpha_to_principal(alpha_g, p.dcm_body_from_given)
    torque_g = vectors_to_given(gg_torque(p.moments_kg_m2, radial_unit_vector(alpha_p), MOU, RADIUS_M),
                                p.dcm_body_from_given)
    expected = gg_torque_tensor(j, radial_unit_vector(alpha_g), MOU, RADIUS_M)
    np.testing.assert_allclose(torque_g, expected, rtol=0, atol=1e-12 * np.max(np.abs(expected)))


def test_identity_for_principal_moments():
    alpha = np.array([0.1, 0.2, 0.3])
    np.testing.assert_allclose(alpha_to_given(alpha, np.eye(3)), alpha, rtol=0, atol=1e-15)


def test_body_axes_names_are_checked():
    assert check_body_axes("given") == "given"
    with pytest.raises(AttitudeError, match="body_axes must be 'principal' or 'given', found 'structure'"):
        check_body_axes("structure")


def test_a_non_rotation_is_refused():
    with pytest.raises(AttitudeError, match="dcm_body_from_given must be orthonormal"):
        vectors_to_given([1.0, 0.0, 0.0], 2 * np.eye(3))
