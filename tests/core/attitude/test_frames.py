"""Frames, Euler angles, quaternions and kinematics (core.attitude.frames)."""

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from core.attitude.frames import (
    ANGLE_CUT_TOL,
    a_123,
    a_123_small,
    a_lvlh,
    canonical_angle,
    dcm_from_quaternion,
    euler_123_from_dcm,
    euler_123_singular,
    euler_from_dcm,
    euler_rates_from_omega,
    omega_from_euler_rates,
    omega_linearised,
    quaternion_from_dcm,
    quaternion_multiply,
)
from core.errors import EulerSingularityError
from tests.core.tolerances import ROTATION

angle = st.floats(-np.pi, np.pi, allow_nan=False)
regular_alpha = st.tuples(angle, st.floats(-1.5, 1.5), angle).map(np.array)
rate = st.floats(-1e-2, 1e-2, allow_nan=False)
N_LEO = 1.1e-3  # rad/s, a low-orbit mean motion


def r1(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, s], [0, -s, c]])


def r2(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, -s], [0, 1, 0], [s, 0, c]])


def r3(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]])


def skew(w):
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


@given(regular_alpha)
def test_a_123_is_the_product_of_elementary_rotations(alpha):
    np.testing.assert_allclose(a_123(alpha), r3(alpha[2]) @ r2(alpha[1]) @ r1(alpha[0]), atol=ROTATION)


@given(regular_alpha)
def test_a_123_is_orthonormal_with_det_one(alpha):
    a = a_123(alpha)
    np.testing.assert_allclose(a @ a.T, np.eye(3), atol=ROTATION)
    assert np.linalg.det(a) == pytest.approx(1.0, abs=ROTATION)


@given(regular_alpha)
@example(np.array([3.1415926535897927, -1.5, 1.0]))  # alpha_x a hair below pi comes back a hair above -pi
def test_euler_123_round_trip(alpha):
    back = euler_123_from_dcm(a_123(alpha))
    np.testing.assert_allclose(a_123(back), a_123(alpha), atol=ROTATION)
    # the same angles up to whole turns: +-pi are one angle, and rounding may land on either side
    np.testing.assert_allclose(np.angle(np.exp(1j * (back - alpha))), 0.0, atol=1e-9)


def test_a_lvlh_quarter_turn_and_orthonormality():
    a = a_lvlh(np.pi / 2)
    # after a quarter orbit the LVLH x axis points along inertial y
    np.testing.assert_allclose(a @ [0.0, 1.0, 0.0], [1.0, 0.0, 0.0], atol=ROTATION)
    th = np.linspace(0, 7, 11)
    m = a_lvlh(th)
    np.testing.assert_allclose(m @ np.swapaxes(m, -1, -2), np.broadcast_to(np.eye(3), m.shape), atol=ROTATION)


def test_singularity_is_flagged_and_strict_mode_raises():
    a = a_123([0.3, np.pi / 2, 0.2])
    assert euler_123_singular(a)
    with pytest.raises(EulerSingularityError, match=r"undefined at alpha_y = \+-90 deg"):
        euler_123_from_dcm(a, strict=True)
    back = euler_123_from_dcm(a)
    assert back[2] == 0.0 and back[1] == pytest.approx(np.pi / 2)
    np.testing.assert_allclose(a_123(back), a, atol=NEAR_SINGULAR_ROUND_TRIP)  # only ax + az is defined there


NEAR_SINGULAR_ROUND_TRIP = 1e-14
"""max |A_123(angles(A)) - A| near alpha_y = +-90 deg: the extraction (quaternion, then one arctan2 per
half sum and half difference) and A_123 each round a few times at ~1.1e-16 per entry; 20,000 random draws
with distances 1e-17..1e-3 from the singularity gave at most 2.1e-15. Reading alpha_x and alpha_z off the
matrix and forcing alpha_z = 0 within 1e-9 of the singularity (the old extraction) missed by up to ~2e-9."""


@settings(max_examples=300)
@given(angle, st.floats(-17.0, -3.0), st.sampled_from([-1.0, 1.0]), angle)
@example(0.3, -10.0, 1.0, 0.2)  # alpha_y = 90 deg - 1e-10: old alpha_z = 0 missed A by 1e-10
@example(1e-3, -9.5, -1.0, -2.5)
@example(0.3, -17.0, 1.0, 0.2)  # at the singularity in float64: alpha_z folds into alpha_x
def test_euler_123_round_trip_near_the_singularity(ax, log10_distance, side, az):
    a = a_123([ax, side * (np.pi / 2 - 10.0**log10_distance), az])
    back = euler_123_from_dcm(a)
    assert np.max(np.abs(a_123(back) - a)) <= NEAR_SINGULAR_ROUND_TRIP
    assert -np.pi / 2 <= back[1] <= np.pi / 2 and np.all(np.abs(back[[0, 2]]) <= np.pi)


def test_euler_123_is_the_conventions_extraction():
    """One implementation: core.attitude.conventions' 1-2-3 angles are core.attitude.frames' (bit for bit)."""
    from core.attitude.conventions import euler_from_dcm as conventions_euler

    rng = np.random.default_rng(7)
    q = rng.normal(size=(200, 4))
    a = dcm_from_quaternion(q)
    a[:3] = a_123([[0.3, np.pi / 2, 0.2], [0.3, np.pi / 2 - 1e-10, 0.2], [-1.0, -np.pi / 2 + 1e-7, 2.0]])
    assert np.array_equal(euler_123_from_dcm(a), conventions_euler(a, "euler_123"))


def test_small_angle_form_is_second_order():
    direction = np.array([0.3, -0.5, 0.8])
    errors = []
    for eps in (1e-2, 5e-3):
        alpha = eps * direction
        errors.append(np.max(np.abs(a_123(alpha) - a_123_small(alpha))))
    assert errors[0] / errors[1] == pytest.approx(4.0, rel=0.05)


@given(regular_alpha)
def test_quaternion_round_trip(alpha):
    a = a_123(alpha)
    q = quaternion_from_dcm(a)
    assert np.linalg.norm(q) == pytest.approx(1.0, abs=ROTATION)
    assert q[0] >= 0
    np.testing.assert_allclose(dcm_from_quaternion(q), a, atol=ROTATION)


def test_quaternion_of_a_single_axis_rotation():
    # A rotation of the body by +30 deg about z: A = R3(30 deg), q = [cos 15, 0, 0, sin 15].
    q = quaternion_from_dcm(r3(np.radians(30)))
    np.testing.assert_allclose(q, [np.cos(np.radians(15)), 0, 0, np.sin(np.radians(15))], atol=ROTATION)


@settings(max_examples=30)
@given(regular_alpha, st.tuples(rate, rate, rate).map(np.array))
def test_quaternion_kinematics_match_dcm_kinematics(alpha, w):
    """q' = 1/2 q (x) [0, w] must give A' = -[w x] A for A = dcm_from_quaternion(q)."""
    q = quaternion_from_dcm(a_123(alpha))
    qdot = 0.5 * quaternion_multiply(q, np.concatenate([[0.0], w]))
    h = 1e-6
    adot = (dcm_from_quaternion(q + h * qdot) - dcm_from_quaternion(q - h * qdot)) / (2 * h)
    np.testing.assert_allclose(adot, -skew(w) @ a_123(alpha), atol=1e-9)


@settings(max_examples=30)
@given(regular_alpha, st.tuples(rate, rate, rate).map(np.array))
def test_omega_from_euler_rates_matches_finite_differences_of_body_inertial_matrix(alpha, alpha_dot):
    """Independent check: A_BI(t) = A_123(alpha(t)) A_LVLH(n t), and A_BI' = -[omega x] A_BI."""
    t0, h = 100.0, 1e-3

    def a_bi(t):
        return a_123(alpha + alpha_dot * (t - t0)) @ a_lvlh(N_LEO * t)

    adot = (a_bi(t0 + h) - a_bi(t0 - h)) / (2 * h)
    w_skew = -adot @ a_bi(t0).T
    w_fd = np.array([w_skew[2, 1], w_skew[0, 2], w_skew[1, 0]])
    np.testing.assert_allclose(omega_from_euler_rates(alpha, alpha_dot, N_LEO), w_fd, atol=1e-8)


@given(regular_alpha, st.tuples(rate, rate, rate).map(np.array))
def test_euler_rates_from_omega_inverts(alpha, alpha_dot):
    w = omega_from_euler_rates(alpha, alpha_dot, N_LEO)
    np.testing.assert_allclose(euler_rates_from_omega(alpha, w, N_LEO), alpha_dot, atol=1e-12 / np.cos(alpha[1]) ** 2)


def test_euler_rates_strict_raises_at_singularity():
    with pytest.raises(EulerSingularityError, match="Euler rates are undefined"):
        euler_rates_from_omega([0.0, np.pi / 2, 0.0], [0.0, 0.0, 0.0], N_LEO)
    loose = euler_rates_from_omega([0.0, np.pi / 2, 0.0], [0.0, 0.0, 0.0], N_LEO, strict=False)
    assert np.isnan(loose[0])


def test_linearised_kinematics_match_exact_to_second_order():
    direction = np.array([0.4, -0.7, 0.2])
    rate_dir = np.array([0.3, 0.1, -0.5]) * N_LEO
    errs = []
    for eps in (1e-2, 5e-3):
        alpha, alpha_dot = eps * direction, eps * rate_dir
        exact = omega_from_euler_rates(alpha, alpha_dot, N_LEO)
        errs.append(np.max(np.abs(exact - omega_linearised(alpha, alpha_dot, N_LEO))))
    assert errs[0] / errs[1] == pytest.approx(4.0, rel=0.05)


def test_batched_inputs_keep_their_shape():
    alpha = np.zeros((4, 5, 3))
    assert a_123(alpha).shape == (4, 5, 3, 3)
    assert euler_123_from_dcm(a_123(alpha)).shape == (4, 5, 3)
    assert quaternion_from_dcm(a_123(alpha)).shape == (4, 5, 4)


# ---------------------------------------------------------------- the canonical interval (-pi, pi]

ULP_PI = float(np.spacing(np.pi))
WHOLE_TURNS_TOL = 1e-9
"""|(x - canonical_angle(x)) / 2 pi - k| for |x| <= 1e6 rad: the subtraction rounds at ulp(1e6) ~ 1e-10 rad
(2e-11 of a turn), whole turns are of float 2 pi (2.4e-16 short of 2 pi each, 4e-11 over 1.6e5 turns),
plus at most ANGLE_CUT_TOL moved at the cut; 1e-9 of a turn is a factor 10 above that."""


def in_canonical_set(x) -> bool:
    """Every value pi exactly or strictly inside the cut's band: (-pi + tol, pi - tol) or {pi}."""
    x = np.asarray(x, dtype=float)
    return bool(np.all((x == np.pi) | (np.abs(x) < np.pi - ANGLE_CUT_TOL)))


ROUND_TRIP_AT_CUT = NEAR_SINGULAR_ROUND_TRIP + 3 * ANGLE_CUT_TOL
"""max |A(angles(A)) - A| for any angles: the extraction's rounding (NEAR_SINGULAR_ROUND_TRIP), plus each of
the three angles moved by at most ANGLE_CUT_TOL at the cut, which moves A by at most as much (|dA/dtheta| = 1)."""

near_cut = st.builds(lambda sign, k: sign * np.pi + k * ULP_PI, st.sampled_from([-1.0, 1.0]), st.integers(-8, 8))
near_odd_turns = st.builds(lambda m, k: (2 * m + 1) * np.pi + k * ULP_PI, st.integers(-2, 1), st.integers(-2, 2))
near_whole_turns = st.builds(lambda m, d: m * 2 * np.pi + d, st.integers(-1000, 1000),
                             st.floats(-1e-6, 1e-6, allow_subnormal=True))
special_angles = st.sampled_from([0.0, -0.0, np.pi, -np.pi, 2 * np.pi, -2 * np.pi, 5e-324, -5e-324, 1e308, -1e308])
any_angle = st.one_of(st.floats(allow_nan=False, allow_infinity=False), near_cut, near_odd_turns, near_whole_turns,
                      special_angles)


@given(any_angle)
@example(-3.1415926535897927)  # 1 ulp above -pi: one path's alpha_z where another gave pi
@example(-np.pi)
@example(-0.0)
@example(1e308)
def test_canonical_angle_lies_in_minus_pi_to_pi(x):
    w = canonical_angle(x)
    assert np.isfinite(w) and -np.pi < w <= np.pi
    assert in_canonical_set(w)
    assert not np.signbit(w) or w < 0  # no -0.0
    assert 180.0 >= np.degrees(w) > -180.0  # the interval in degrees: (-180, 180]


@given(st.floats(-1e6, 1e6).filter(lambda x: x != 0.0) | near_cut | near_odd_turns | near_whole_turns)
def test_canonical_angle_removes_whole_turns_only(x):
    turns = (x - float(canonical_angle(x))) / (2 * np.pi)
    assert abs(turns - round(turns)) <= WHOLE_TURNS_TOL


@given(near_cut | near_odd_turns)
def test_canonical_angle_maps_the_cut_to_pi_from_both_sides(x):
    assert float(canonical_angle(x)) == np.pi  # exact: one answer at the cut, whichever side it came from


@given(st.floats(-np.pi + ANGLE_CUT_TOL, np.pi - ANGLE_CUT_TOL, exclude_min=True, exclude_max=True))
def test_canonical_angle_keeps_angles_inside_bit_for_bit(x):
    # exact on purpose: an angle away from the cut is returned unchanged, so results elsewhere keep every bit
    assert float(canonical_angle(x)) == x + 0.0


@given(any_angle)
def test_canonical_angle_is_idempotent(x):
    w = canonical_angle(x)
    assert canonical_angle(w).tobytes() == w.tobytes()  # bit for bit, -0.0 vs 0.0 included


def test_canonical_angle_keeps_shapes_and_gives_nan_for_non_finite():
    x = np.array([[np.pi, -np.pi, 0.0], [-0.0, 7.0, -7.0]])
    w = canonical_angle(x)
    assert w.shape == x.shape
    np.testing.assert_array_equal(w, [[np.pi, np.pi, 0.0], [0.0, 7.0 - 2 * np.pi, -7.0 + 2 * np.pi]])
    assert not np.any(np.signbit(w[1, :1]))
    assert np.all(np.isnan(canonical_angle([np.nan, np.inf, -np.inf])))


def test_the_cut_is_pi_on_both_paths_of_the_euler_extraction():
    """alpha_x a hair below pi used to come back a hair above -pi (-3.1415926535897922)."""
    back = euler_123_from_dcm(a_123([3.1415926535897927, -1.5, 1.0]))
    assert back[0] == np.pi  # exact: the cut has one side
    # the same attitude reached the other way round the cut gives the same angle
    assert euler_123_from_dcm(a_123([-3.1415926535897927, -1.5, 1.0]))[0] == np.pi


@settings(max_examples=300)
@given(st.sampled_from(["euler_123", "euler_321", "euler_313"]), st.tuples(any_angle, any_angle, any_angle))
def test_every_sequence_returns_canonical_angles(sequence, angles):
    from core.attitude.conventions import dcm_from_euler

    d = dcm_from_euler(np.array(angles), sequence)
    back = euler_from_dcm(d, sequence)
    assert in_canonical_set(back)
    assert np.max(np.abs(dcm_from_euler(back, sequence) - d)) <= ROUND_TRIP_AT_CUT
