"""core.gyrostat.amended_potential: Lyapunov (energy) stability against linear stability (rigid body, gyrostats)."""

from collections import Counter

import numpy as np
import pytest

from core.gyrostat.amended_potential import amended_potential, potential_hessian, stability_kind
from core.gyrostat.equilibria import equilibria
from core.gyrostat.model import rate_damper, spherical_damper

N = 1.1e-3  # rad/s, ~500 km
LAGRANGE = np.array([100.0, 200.0, 250.0])
"""Iz > Iy > Ix at the nominal attitude: region 1."""
DEBRA_DELP = np.array([90.95, 100.0, 180.95])
"""Principal moments of a body in region 2 when x (radial) is the 100, y (along-track) the 180.95, z (normal)
the 90.95 axis: Kx = -0.9, Ky = -0.05 (to 4 digits), which meets (1 + 3 Ky + Kx Ky)^2 > 16 Kx Ky."""
HESSIAN_TOL = 1e-12
"""Hessian against the linearisation's stiffness, relative to n^2 max I: two formulas of the same second
derivatives, a few round-offs apart."""
FD_STEP = 1e-4
FD_TOL = 1e-6
"""Central second differences of U with step 1e-4 rad: truncation ~ step^2 / 12 of the fourth derivative
(O(n^2 max I)) ~ 1e-9, round-off ~ 1e-16 / step^2 ~ 1e-8; 1e-6 of n^2 max I bounds both."""


def _rodrigues(v):
    """exp([v x]): with v = -phi this is A = exp(-[phi x]) A*, the Hessian's parametrisation to all orders."""
    angle = np.linalg.norm(v)
    if angle == 0.0:
        return np.eye(3)
    k = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]]) / angle
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def _kinds(r):
    return Counter(e.stability_kind for e in r.equilibria)


def test_rigid_body_has_four_potential_minima_the_lagrange_attitudes():
    """The published count: 4 of the 24 are stable (Lyapunov): the largest axis on the orbit normal, the
    smallest radial, with either sign of each. No other is linearly stable for this body."""
    r = equilibria(LAGRANGE, N)
    assert len(r.equilibria) == 24 and _kinds(r) == {"potential_minimum": 4, "unstable": 20}
    for e in r.equilibria:
        a = e.dcm_body_from_lvlh
        lagrange = abs(a[0, 0]) == 1.0 and abs(a[2, 2]) == 1.0  # c = +-x (100), o = +-z (250)
        assert (e.stability_kind == "potential_minimum") == lagrange
        assert (e.verdict == "stable") == lagrange


def test_debra_delp_attitudes_are_only_gyroscopically_stable_and_a_damper_destroys_them():
    """Eight linearly stable attitudes, four of them (o on the smallest axis, c on the intermediate: region 2)
    with a potential that is not a minimum (one pair of negative Hessian eigenvalues); with a damper those four
    become unstable (Kelvin-Tait-Chetaev) and the four minima stay stable."""
    r = equilibria(DEBRA_DELP, N)
    assert _kinds(r) == {"potential_minimum": 4, "gyroscopic": 4, "unstable": 16}
    assert Counter(e.verdict for e in r.equilibria)["stable"] == 8
    for e in r.equilibria:
        a = e.dcm_body_from_lvlh
        if e.stability_kind == "gyroscopic":
            assert abs(a[1, 0]) == 1.0 and abs(a[0, 2]) == 1.0  # c = +-y (100), o = +-x (90.95)
            assert int(np.sum(np.linalg.eigvalsh(e.potential_hessian) < 0.0)) == 2
        if e.stability_kind == "potential_minimum":
            assert abs(a[0, 0]) == 1.0 and abs(a[2, 2]) == 1.0
    for damper in (spherical_damper(5.0, 0.05), rate_damper([0.05, 0.05, 0.05])):
        damped = equilibria(DEBRA_DELP, N, None, damper)
        assert _kinds(damped) == {"potential_minimum": 4, "unstable": 20}
        assert all(e.verdict == "stable" for e in damped.equilibria if e.stability_kind == "potential_minimum")


@pytest.mark.parametrize("moments, wheel", [(LAGRANGE, [0.0, 0.0, 0.0]), (DEBRA_DELP, [0.0, 0.0, 0.0]),
                                            (LAGRANGE, [0.02, -0.03, 0.01]), (LAGRANGE, [0.0, 0.0, 0.2])])
def test_hessian_is_the_stiffness_and_the_second_difference_of_the_potential(moments, wheel):
    """At every equilibrium: U is stationary, its Hessian (closed form) equals minus I times the
    angle block of the state matrix (the linearised stiffness) and the central second differences of U."""
    r = equilibria(moments, N, wheel)
    scale = N * N * float(np.max(moments))
    for e in r.equilibria:
        a = e.dcm_body_from_lvlh
        stiffness = -np.diag(moments) @ e.state_matrix[3:6, 0:3]
        assert np.max(np.abs(stiffness - e.potential_hessian)) <= HESSIAN_TOL * scale

        def u(phi, a=a):
            return amended_potential(moments, N, wheel, _rodrigues(-phi) @ a)

        eye = np.eye(3) * FD_STEP
        grad = [(u(eye[i]) - u(-eye[i])) / (2 * FD_STEP) for i in range(3)]
        assert np.max(np.abs(grad)) <= FD_TOL * scale
        fd = np.array([[(u(eye[i] + eye[j]) - u(eye[i] - eye[j]) - u(-eye[i] + eye[j]) + u(-eye[i] - eye[j]))
                        / (4 * FD_STEP**2) for j in range(3)] for i in range(3)])
        assert np.max(np.abs(fd - potential_hessian(moments, N, wheel, a))) <= FD_TOL * scale


def test_stability_kind_rules():
    scale = N * N * 250.0
    assert stability_kind("unstable", np.eye(3) * scale, N, 250.0) == "unstable"
    assert stability_kind("stable", np.eye(3) * scale, N, 250.0) == "potential_minimum"
    assert stability_kind("stable", np.diag([1.0, -1.0, -1.0]) * scale, N, 250.0) == "gyroscopic"
    assert stability_kind("neutral", np.diag([1.0, 0.0, 1.0]) * scale, N, 250.0) == "neutral"
