"""core.gyrostat.model.rigid_damped_modes (closed form) against damped_modes of the same state matrix (numpy eig)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from core.gyrostat.model import damped_modes, modes_from_eigenpairs, rigid_damped_modes
from core.linear.rigid_body import STATE_NAMES, state_matrix

N = 0.0011
EIG_TOL_N = 1e-10
"""|closed form - eig| allowed, in units of n: eig's backward error on this 6x6 (entries ~n, n^2) is
~1e-16 of its norm, so roots agree to ~1e-15 n away from repeated roots; 1e-10 n leaves room for the
conditioning near a double root and still catches any wrong formula (errors of order n)."""
SHARE_TIE = 1e-8
"""Relative gap below which two eigenvector shares are a tie: the dominant state is then eig's rounding."""


def tied_eigenvalues(a):
    """The eigenvalues of a whose dominant state is not defined: repeated ones (any vector of their
    eigenspace is an eigenvector) and those whose eigenvector has two equal largest shares."""
    w, v = np.linalg.eig(a)
    scale = np.array([1.0, 1.0, 1.0, N, N, N])
    tied = []
    for j in range(6):
        s = np.sort(np.abs(v[:, j]) / scale)
        repeated = np.sum(np.abs(w - w[j]) <= 1e-6 * N) > 1
        if repeated or s[-1] - s[-2] <= SHARE_TIE * s[-1]:
            tied.append(complex(w[j]))
    return tied


def check_against_eig(moments, model):
    a = state_matrix(moments, N, model)
    _, by_eig = damped_modes(a, N, STATE_NAMES)
    closed = rigid_damped_modes(moments, N, model)
    tied = tied_eigenvalues(a)
    assert len(closed) == len(by_eig)
    for x, y in zip(by_eig, closed, strict=True):
        assert abs(x.eigenvalue - y.eigenvalue) <= EIG_TOL_N * N
        assert (x.frequency_rad_s, x.decay_rate_1_s, x.settling_time_s is None) == pytest.approx(
            (y.frequency_rad_s, y.decay_rate_1_s, y.settling_time_s is None), abs=EIG_TOL_N * N)
        if not any(abs(x.eigenvalue - z) <= EIG_TOL_N * N or abs(x.eigenvalue.conjugate() - z) <= EIG_TOL_N * N
                   for z in tied):
            assert x.dominant_state == y.dominant_state


moment = st.floats(1.0, 1000.0)


@settings(max_examples=300, deadline=None)
@given(ix=moment, iy=moment, iz=moment, model=st.sampled_from(["gravity_gradient", "torque_free"]))
def test_closed_form_modes_equal_eig_modes(ix, iy, iz, model):
    if max(ix, iy, iz) >= min(ix, iy, iz) + sorted([ix, iy, iz])[1]:
        return  # not a physical body (triangle inequality)
    check_against_eig([ix, iy, iz], model)


@pytest.mark.parametrize("moments", [
    [100.0, 200.0, 250.0],  # Lagrange
    [100.0, 190.0, 95.0],  # DeBra-Delp
    [200.0, 100.0, 250.0],  # real roll-yaw divergence
    [250.0, 200.0, 100.0],  # oscillatory divergence (complex roots)
    [100.0, 100.0, 150.0],  # Kz = 0: pitch double root at 0
    [100.0, 150.0, 250.0],  # Iz = Ix + Iy (a flat plate): Kx = 1 - the first equation degenerates
    [100.0, 150.0, 150.0],  # Kx = 0
])
@pytest.mark.parametrize("model", ["gravity_gradient", "torque_free"])
def test_closed_form_modes_on_the_diagram_and_its_boundaries(moments, model):
    check_against_eig(moments, model)


def test_modes_are_ordered_by_decay_then_frequency_whatever_the_solver_order():
    a = state_matrix([100.0, 200.0, 250.0], N)
    w, v = np.linalg.eig(a)
    forward = modes_from_eigenpairs(zip(w.tolist(), v.T.tolist(), strict=True), N, STATE_NAMES)
    backward = modes_from_eigenpairs(zip(w.tolist()[::-1], v.T.tolist()[::-1], strict=True), N, STATE_NAMES)
    assert [m.dominant_state for m in forward] == [m.dominant_state for m in backward]
    assert [m.frequency_rad_s for m in forward] == sorted(m.frequency_rad_s for m in forward)
