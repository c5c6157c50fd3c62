"""core.linear.state_space: the one linear-system type, against systems solved by hand."""

import numpy as np
import pytest

from core.errors import InputError
from core.linear.state_space import ANGLE_OUTPUTS, TORQUE_INPUTS, attitude_system, state_space

RTOL = 1e-13
"""Relative error of a 2x2 or 6x6 solve at these well-conditioned frequencies: ~10 ulp."""


def oscillator(w0=2.0, zeta=0.1, inertia=5.0):
    """I x'' + 2 zeta w0 I x' + w0^2 I x = u, y = x: G(i w) = 1 / (I (w0^2 - w^2 + 2 i zeta w0 w))."""
    a = np.array([[0.0, 1.0], [-w0 * w0, -2.0 * zeta * w0]])
    return state_space(a, [[0.0], [1.0 / inertia]], [[1.0, 0.0]], None, ("x", "x_dot"), ("u",), ("y",))


def test_frequency_response_is_the_oscillators():
    w0, zeta, inertia = 2.0, 0.1, 5.0
    w = np.array([0.0, 0.5, 1.9, 2.0, 7.0])
    g = oscillator(w0, zeta, inertia).frequency_response(w)
    assert g.shape == (5, 1, 1)
    expected = 1.0 / (inertia * (w0 * w0 - w * w + 2j * zeta * w0 * w))
    np.testing.assert_allclose(g[:, 0, 0], expected, rtol=RTOL)


def test_steady_state_and_output_give_the_frequency_response_times_the_input():
    sys = oscillator()
    u = np.array([0.3 - 0.7j])
    for w in (0.0, 1.3):
        y = sys.output(sys.steady_state(w, u), u)
        np.testing.assert_allclose(y, sys.frequency_response(w)[0] @ u, rtol=RTOL)


def test_a_singular_resolvent_raises_and_least_squares_leaves_the_unforced_mode_at_zero():
    # two decoupled undamped oscillators at 1 rad/s and 3 rad/s; the input forces only the second
    a = np.zeros((4, 4))
    a[0, 2] = a[1, 3] = 1.0
    a[2, 0], a[3, 1] = -1.0, -9.0
    sys = state_space(a, [[0.0], [0.0], [0.0], [1.0]])
    with pytest.raises(np.linalg.LinAlgError):
        sys.steady_state(1.0, np.array([1.0 + 0j]))
    x = sys.least_squares_steady_state(1.0, np.array([1.0 + 0j]))
    np.testing.assert_allclose(x, [0.0, 1.0 / 8.0, 0.0, 1j / 8.0], atol=1e-15)


def test_feedthrough_adds_to_the_output_and_a_zero_one_adds_nothing():
    d = state_space([[-1.0]], [[1.0]], [[2.0]], [[0.5]])
    np.testing.assert_allclose(d.frequency_response(0.0)[0], [[2.0 + 0.5]], rtol=RTOL)
    np.testing.assert_allclose(d.output(np.array([1.0]), np.array([2.0])), [3.0], rtol=RTOL)
    zero = state_space([[-1.0, 0.0], [0.0, -2.0]], [[1.0], [1.0]], [[1.0, 0.0], [0.0, 1.0]])
    x = np.array([-0.0, 1e-300])
    assert zero.output(x, np.array([1.0])).tobytes() == (zero.C @ x).tobytes()  # bit for bit: D u not added


def test_eigenvalues_are_those_of_a_sorted():
    sys = oscillator(2.0, 0.0)
    np.testing.assert_allclose(sys.eigenvalues(), [-2j, 2j], atol=1e-15)


def test_default_names_are_python_controls_and_the_arrays_are_not_copied():
    a = np.array([[0.0, 1.0], [-1.0, 0.0]])
    sys = state_space(a)
    assert sys.A is a
    assert (sys.state_names, sys.input_names, sys.output_names) == (("x[0]", "x[1]"), (), ("y[0]", "y[1]"))
    assert (sys.nstates, sys.ninputs, sys.noutputs) == (2, 0, 2)
    named = state_space(a, state_names=("p", "q"))
    assert named.output_names == ("p", "q")  # C = E: the outputs are the states


@pytest.mark.parametrize(("args", "message"), [
    (([[1.0, 2.0]],), r"A must be a square matrix: expected shape \(n, n\), found \(1, 2\)"),
    (([[1.0]], [[1.0], [2.0]]), r"B must have one row per state: expected shape \(1, m\), found \(2, 1\)"),
    (([[1.0]], [[1.0]], [[1.0, 2.0]]), r"C must have one column per state: expected shape \(p, 1\), found \(1, 2\)"),
    (([[1.0]], [[1.0]], [[1.0]], [[1.0, 1.0]]), r"D maps the inputs to the outputs: expected shape \(1, 1\), found"),
    (([[1.0]], None, None, None, ("a", "b")), "state_names: expected 1 names, one per x, found 2"),
])
def test_shapes_and_names_are_checked(args, message):
    with pytest.raises(InputError, match=message):
        state_space(*args)


def test_attitude_system_takes_torques_and_gives_the_angles():
    moments = np.array([100.0, 200.0, 250.0])
    sys = attitude_system(np.zeros((9, 9)), moments, tuple(f"s{i}" for i in range(9)))
    assert (sys.input_names, sys.output_names) == (TORQUE_INPUTS, ANGLE_OUTPUTS)
    np.testing.assert_array_equal(sys.B[3:6], np.diag(1.0 / moments))
    np.testing.assert_array_equal(sys.B[6:9], -np.diag(1.0 / moments))  # the sphere's rate relative to the body
    np.testing.assert_array_equal(sys.C, np.hstack([np.eye(3), np.zeros((3, 6))]))
