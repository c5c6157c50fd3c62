"""Attitude conventions (core.attitude.conventions): round trips, known attitudes, definitions, errors."""

import math

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from core.attitude.conventions import (
    FRAMES,
    convert,
    dcm_from_euler,
    euler_from_dcm,
    frame_dcm,
    from_internal,
    representation_from_dcm,
    to_internal,
)
from core.attitude.frames import a_123
from core.errors import AttitudeError, EulerSingularityError
from tests.strategies import SINGULARITY_MARGIN, euler_angles, rotation_matrices, unit_quaternions

ROUND_TRIP = 1e-12
"""Round trips through a few trig/arctan2 evaluations and 3x3 products: rounding ~1e-15,
amplified at most 1e3 x by the distance kept from the Euler singularities (1e-3 rad)."""

EULER = ("euler_123", "euler_321", "euler_313")
QUATS = ("quaternion_scalar_first", "quaternion_scalar_last")
frames = st.sampled_from(FRAMES + ("rtn", "hill"))


def wrapped(a):
    return np.angle(np.exp(1j * np.asarray(a)))


def assert_angles_equal(a, b):
    np.testing.assert_allclose(wrapped(np.asarray(a) - np.asarray(b)), 0.0, atol=ROUND_TRIP)


@settings(max_examples=150)
@given(st.sampled_from(EULER).flatmap(lambda s: st.tuples(st.just(s), euler_angles(s))), frames)
def test_euler_angles_round_trip_through_the_internal_attitude(rep_angles, frame):
    rep, angles = rep_angles
    alpha = to_internal(angles, frame, rep).alpha_123_rad
    assume(abs(math.cos(alpha[1])) > SINGULARITY_MARGIN)  # off the internal 1-2-3 singularity too
    back = from_internal(alpha, frame, rep).values
    assert_angles_equal(back, angles)


@settings(max_examples=150)
@given(euler_angles("euler_123"), frames, st.sampled_from(EULER + QUATS + ("dcm",)))
def test_internal_attitude_round_trips_through_every_convention(alpha, frame, rep):
    out = from_internal(alpha, frame, rep)
    if rep in ("euler_321", "euler_313"):  # keep off the output sequence's own singularity
        t2 = out.values[1]
        assume(abs(math.cos(t2) if rep == "euler_321" else math.sin(t2)) > SINGULARITY_MARGIN)
    # the values the convention gives must be a valid input of that convention
    back = to_internal(out.values, frame, rep).alpha_123_rad
    # 1-2-3 angles relative to LVLH are unique off the singularity the strategy avoids
    assert_angles_equal(back, alpha)


def assert_same_rotation_quaternion(a, b):
    """q and -q are the same rotation (the sign is only canonical, q0 >= 0, when q0 != 0)."""
    a, b = np.asarray(a), np.asarray(b)
    assert min(np.max(np.abs(a - b)), np.max(np.abs(a + b))) <= ROUND_TRIP


@settings(max_examples=100)
@given(unit_quaternions(), frames)
def test_quaternions_round_trip_scalar_first_and_last(q, frame):
    alpha = to_internal(q, frame, "quaternion_scalar_first").alpha_123_rad
    assume(abs(math.cos(alpha[1])) > SINGULARITY_MARGIN)  # off the internal 1-2-3 singularity
    assert_same_rotation_quaternion(from_internal(alpha, frame, "quaternion_scalar_first").values, q)
    q_last = np.roll(q, -1)  # [q1, q2, q3, q0]
    np.testing.assert_allclose(to_internal(q_last, frame, "quaternion_scalar_last").alpha_123_rad, alpha,
                               atol=ROUND_TRIP)
    assert_same_rotation_quaternion(from_internal(alpha, frame, "quaternion_scalar_last").values, q_last)


@settings(max_examples=100)
@given(rotation_matrices(), frames, frames, st.sampled_from(EULER + QUATS + ("dcm",)))
def test_convert_between_conventions_and_back(dcm, f_in, f_out, rep):
    there = convert(dcm, f_in, "dcm", f_out, rep)
    if rep in ("euler_321", "euler_313"):
        t2 = there.values[1]
        assume(abs(math.cos(t2) if rep == "euler_321" else math.sin(t2)) > SINGULARITY_MARGIN)
    back = convert(there.values, f_out, rep, f_in, "dcm")
    np.testing.assert_allclose(back.values, dcm, atol=ROUND_TRIP)
    np.testing.assert_allclose(a_123(there.alpha_123_rad), a_123(back.alpha_123_rad), atol=ROUND_TRIP)


def test_a_body_aligned_with_vvlh_is_at_the_internal_singularity_and_still_exact():
    # body z nadir, x along-track: A_B/LVLH = A_VVLH/LVLH has alpha_y = -90 deg exactly
    alpha = to_internal(np.eye(3), "vvlh", "dcm").alpha_123_rad
    assert alpha[1] == pytest.approx(-math.pi / 2, abs=1e-15) and alpha[2] == 0.0
    for rep in EULER + QUATS + ("dcm",):
        out = from_internal(alpha, "vvlh", rep)
        np.testing.assert_allclose(to_internal(out.values, "vvlh", "dcm" if rep == "dcm" else rep).dcm_body_from_frame,
                                   np.eye(3), atol=1e-15)


def test_nominal_lvlh_attitude_seen_from_vvlh():
    # body = LVLH. VVLH axes in LVLH: x_V = y_L, y_V = -z_L, z_V = -x_L, so
    # A_B/V = A_V/L^T: body x (= x_L = -z_V), body y (= y_L = x_V), body z (= z_L = -y_V)
    want = np.array([[0.0, 0.0, -1.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    np.testing.assert_array_equal(from_internal([0, 0, 0], "vvlh", "dcm").values, want)
    # a 120 deg turn about (1, 1, -1)/sqrt 3: q = [cos 60, sin 60 (1, 1, -1)/sqrt 3]
    np.testing.assert_allclose(from_internal([0, 0, 0], "vvlh", "quaternion_scalar_first").values,
                               [0.5, 0.5, 0.5, -0.5], atol=1e-15)
    np.testing.assert_allclose(from_internal([0, 0, 0], "vvlh", "quaternion_scalar_last").values,
                               [0.5, 0.5, -0.5, 0.5], atol=1e-15)
    np.testing.assert_allclose(from_internal([0, 0, 0], "vvlh", "euler_123").values,
                               np.radians([90.0, 0.0, -90.0]), atol=1e-15)
    # and a body aligned with VVLH (z nadir) is, internally, rotated by A_VVLH/LVLH
    alpha = to_internal(np.eye(3), "vvlh", "dcm").alpha_123_rad
    np.testing.assert_allclose(a_123(alpha), frame_dcm("vvlh"), atol=1e-15)
    assert to_internal(np.eye(3), "vvlh", "dcm").frame_description.startswith("VVLH")


def test_vvlh_axes_are_nadir_along_track_and_anti_normal():
    a = frame_dcm("vvlh")  # rows: VVLH axes in LVLH components
    np.testing.assert_array_equal(a[2], [-1.0, 0.0, 0.0])  # z nadir
    np.testing.assert_array_equal(a[1], [0.0, 0.0, -1.0])  # y opposite the orbit normal
    np.testing.assert_array_equal(a[0], np.cross(a[1], a[2]))  # x completes: along-track
    np.testing.assert_array_equal(a[0], [0.0, 1.0, 0.0])
    for alias in ("rtn", "hill", "rsw", "LVLH"):
        np.testing.assert_array_equal(frame_dcm(alias), np.eye(3))


def r1(t):
    return a_123([t, 0.0, 0.0])


def r2(t):
    return a_123([0.0, t, 0.0])


def r3(t):
    return a_123([0.0, 0.0, t])


@settings(max_examples=50)
@given(st.tuples(*[st.floats(-math.pi, math.pi)] * 3))
def test_euler_sequences_are_the_products_of_elementary_rotations_in_order(t):
    t1, t2, t3 = t
    np.testing.assert_allclose(dcm_from_euler(t, "euler_321"), r1(t3) @ r2(t2) @ r3(t1), atol=1e-15)
    np.testing.assert_allclose(dcm_from_euler(t, "euler_313"), r3(t3) @ r1(t2) @ r3(t1), atol=1e-15)
    np.testing.assert_allclose(dcm_from_euler(t, "euler_123"), r3(t3) @ r2(t2) @ r1(t1), atol=1e-15)


@pytest.mark.parametrize("rep, angles", [
    ("euler_321", [0.4, math.pi / 2, 0.3]), ("euler_321", [0.4, -math.pi / 2, 0.3]),
    ("euler_313", [0.4, 0.0, 0.3]), ("euler_313", [0.4, math.pi, 0.3]),
])
def test_at_the_singularity_theta3_is_zero_and_the_matrix_is_kept(rep, angles):
    d = dcm_from_euler(angles, rep)
    got = euler_from_dcm(d, rep)
    assert got[2] == 0.0
    np.testing.assert_allclose(dcm_from_euler(got, rep), d, atol=1e-14)
    with pytest.raises(EulerSingularityError, match="undefined"):
        euler_from_dcm(d, rep, strict=True)


NEAR_SINGULAR_MATRIX = 4e-15
"""max |A(angles) - A| for angles read off a matrix A within 1e-3 rad of the sequence's
singularity: a quaternion from the matrix and three arctan2 (rounding ~1e-16 each), then the
3x3 product of elementary rotations (~1e-15); no amplification by the distance, since the
ill-conditioned half difference only enters the matrix multiplied by that distance."""


@settings(max_examples=150)
@given(st.sampled_from(EULER), euler_angles("euler_123"), st.floats(-18.0, -3.0), st.sampled_from([-1.0, 1.0]))
@example("euler_313", np.array([0.0, 9.69e-13, 0.0]), -18.0, 1.0)  # issue 11: a 1-2-3 pitch of 9.69e-13 rad
def test_near_the_singularity_the_angles_still_give_the_matrix(rep, alpha, log_distance, side):
    """Issue 11: 1-2-3 [0, 9.69e-13, 0] in 3-1-3 came back as [0, 9.69e-13, 0] (a roll, not a pitch):
    theta3 = 0 was imposed in the whole 1e-9 band, losing the attitude by ~the distance."""
    d = a_123(alpha)
    if log_distance > -18.0:  # else: the matrix as drawn (the pinned case)
        t = np.array([alpha[0], 0.0, alpha[2]])
        distance = side * 10.0 ** log_distance
        t[1] = distance if rep == "euler_313" else side * (math.pi / 2 - abs(distance))
        d = dcm_from_euler(t, rep)
    got = euler_from_dcm(d, rep)
    np.testing.assert_allclose(dcm_from_euler(got, rep), d, rtol=0, atol=NEAR_SINGULAR_MATRIX)


def test_stacked_inputs():
    a = np.random.default_rng(3).uniform(-1.0, 1.0, (5, 3))
    out = from_internal(a, "vvlh", "euler_313")
    assert out.values.shape == (5, 3)
    np.testing.assert_allclose(to_internal(out.values, "vvlh", "euler_313").alpha_123_rad, a, atol=ROUND_TRIP)
    q = from_internal(a, "lvlh", "quaternion_scalar_last").values
    assert q.shape == (5, 4) and np.all(q[:, 3] >= 0)


@pytest.mark.parametrize(
    "values, frame, rep, match",
    [
        ([0, 0, 0], "eci", "euler_123", "frame must be one of lvlh, vvlh, hill, rtn, rsw; found 'eci'"),
        ([0, 0, 0], "lvlh", "euler_213", "representation must be one of"),
        ([1.0, 0.1, 0.0, 0.0], "lvlh", "quaternion_scalar_first", r"unit quaternion: expected \|q\| = 1 within 1e-06"),
        ([0, 0], "lvlh", "euler_123", r"must have shape \(\.\.\., 3\), found shape \(2,\)"),
        ([0, math.inf, 0], "lvlh", "euler_321", "must be finite"),
        (np.diag([1.0, 1.0, -1.0]), "lvlh", "dcm", "proper rotation: expected det = \\+1"),
        (2 * np.eye(3), "lvlh", "dcm", "orthonormal"),
    ],
)
def test_bad_attitudes(values, frame, rep, match):
    with pytest.raises(AttitudeError, match=match):
        to_internal(values, frame, rep)


def test_quaternion_output_is_canonical():
    q = representation_from_dcm(a_123([3.0, 0.2, -2.5]), "quaternion_scalar_first")
    assert q[0] >= 0 and np.linalg.norm(q) == pytest.approx(1.0)
