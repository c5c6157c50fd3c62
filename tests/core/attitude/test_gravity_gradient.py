"""Gravity-gradient torque: first-order, linearised, exact point masses (core.attitude.gravity_gradient)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from core.attitude.frames import a_123
from core.attitude.gravity_gradient import (
    gg_torque,
    gg_torque_at_attitude,
    gg_torque_linearised,
    gg_torque_point_masses,
    gg_torque_tensor,
    point_mass_properties,
    radial_unit_vector,
)
from core.constants import MU_EARTH_M3_S2
from core.errors import MassModelError

R_LEO_M = 6878.137e3
MOMENTS = np.array([100.0, 200.0, 250.0])
N2 = MU_EARTH_M3_S2 / R_LEO_M**3
angles = st.tuples(*[st.floats(-np.pi, np.pi)] * 3).map(np.array)


def test_zero_when_principal_axes_align_with_lvlh():
    for alpha in ([0, 0, 0], [np.pi, 0, 0], [0, 0, np.pi], [np.pi / 2, 0, 0]):
        # sin(pi) is 1.2e-16 in float64: allow that times the torque scale 3 n^2 max(I)
        np.testing.assert_allclose(gg_torque_at_attitude(MOMENTS, alpha, MU_EARTH_M3_S2, R_LEO_M), 0.0,
                                   atol=1e-15 * 3 * N2 * 250)


@given(angles)
def test_torque_is_orthogonal_to_the_radial_direction(alpha):
    c = radial_unit_vector(alpha)
    m = gg_torque(MOMENTS, c, MU_EARTH_M3_S2, R_LEO_M)
    assert abs(m @ c) <= 1e-12 * max(np.linalg.norm(m), 3 * N2 * 250)


def test_known_value_at_45_deg_pitch():
    # c = [cos az, -sin az, 0]: Mz = 3 n^2 (Iy - Ix) c1 c2 = -3 n^2 (100) / 2 at az = 45 deg.
    m = gg_torque_at_attitude(MOMENTS, [0, 0, np.pi / 4], MU_EARTH_M3_S2, R_LEO_M)
    np.testing.assert_allclose(m, [0, 0, -1.5 * N2 * 100.0], rtol=1e-13, atol=1e-22)


@given(angles, angles)
def test_tensor_form_equals_component_form_and_is_covariant(alpha, beta):
    c = radial_unit_vector(alpha)
    np.testing.assert_allclose(
        gg_torque_tensor(np.diag(MOMENTS), c, MU_EARTH_M3_S2, R_LEO_M),
        gg_torque(MOMENTS, c, MU_EARTH_M3_S2, R_LEO_M), rtol=1e-12, atol=1e-20,
    )
    # Rotate the body description: J' = R J R^T, c' = R c gives M' = R M.
    r = a_123(beta)
    m1 = gg_torque_tensor(r @ np.diag(MOMENTS) @ r.T, r @ c, MU_EARTH_M3_S2, R_LEO_M)
    np.testing.assert_allclose(m1, r @ gg_torque(MOMENTS, c, MU_EARTH_M3_S2, R_LEO_M), rtol=1e-9, atol=1e-18)


def test_linearised_torque_matches_first_order_to_second_order():
    n = np.sqrt(N2)
    direction = np.array([0.3, -0.6, 0.5])
    errs = []
    for eps in (1e-2, 5e-3):
        alpha = eps * direction
        exact = gg_torque_at_attitude(MOMENTS, alpha, MU_EARTH_M3_S2, R_LEO_M)
        errs.append(np.max(np.abs(exact - gg_torque_linearised(MOMENTS, alpha, n))))
    assert errs[0] / errs[1] == pytest.approx(4.0, rel=0.05)


def test_point_mass_properties_of_a_dumbbell():
    # Two masses m1, m2 on the body x axis at distance d: CoM at m2 d / (m1 + m2),
    # Iy = Iz = m1 m2 d^2 / (m1 + m2), Ix = 0.
    p = point_mass_properties([10.0, 30.0], [[0, 0, 0], [2.0, 0, 0]])
    assert p.total_mass_kg == 40.0
    np.testing.assert_allclose(p.center_of_mass_m, [1.5, 0, 0])
    np.testing.assert_allclose(p.inertia_tensor_kg_m2, np.diag([0, 30.0, 30.0]), atol=1e-12)


def naive_point_mass_torque(masses, positions, c, mu, radius):
    """The notes' M_i = -r_i x G m_t m_i R_i / |R_i|^3 summed directly (no cancellation care)."""
    p = point_mass_properties(masses, positions)
    big_r = radius * np.asarray(c)
    total = np.zeros(3)
    for m, r in zip(masses, p.positions_from_com_m, strict=True):
        ri = big_r + r
        total += -np.cross(r, mu * m * ri / np.linalg.norm(ri) ** 3)
    return total


def test_notes_two_mass_example_direct_sum():
    masses = [50.0, 50.0]
    positions = [[-5e3, 0, 0], [5e3, 3e3, 0]]  # a 10 km tether: no cancellation issue
    c = radial_unit_vector([0.2, 0.1, 0.3])
    np.testing.assert_allclose(
        gg_torque_point_masses(masses, positions, c, MU_EARTH_M3_S2, R_LEO_M),
        naive_point_mass_torque(masses, positions, c, MU_EARTH_M3_S2, R_LEO_M), rtol=1e-9,
    )


@pytest.mark.parametrize("symmetric, order", [(False, 1), (True, 2)])
def test_exact_torque_converges_to_first_order_formula(symmetric, order):
    """Relative error of the first-order formula shrinks like (size/R)^order.

    An unbalanced body has an octupole term ~ size/R; a body symmetric about its centre of
    mass (odd moments vanish) is good to (size/R)^2.
    """
    base = np.array([[1.0, 0.2, -0.3], [-0.7, 0.5, 0.4], [0.1, -0.9, 0.6], [0.3, 0.4, -0.8]])
    masses = np.array([3.0, 1.0, 2.0, 1.5])
    if symmetric:
        base = np.vstack([base, -base])
        masses = np.concatenate([masses, masses])
    c = radial_unit_vector([0.4, -0.3, 0.7])
    ratios = []
    for size in (1e4, 5e3, 2.5e3):
        pos = size * base
        j = point_mass_properties(masses, pos).inertia_tensor_kg_m2
        exact = gg_torque_point_masses(masses, pos, c, MU_EARTH_M3_S2, R_LEO_M)
        approx = gg_torque_tensor(j, c, MU_EARTH_M3_S2, R_LEO_M)
        ratios.append(np.linalg.norm(exact - approx) / np.linalg.norm(approx))
    assert ratios[0] / ratios[1] == pytest.approx(2.0**order, rel=0.1)
    assert ratios[1] / ratios[2] == pytest.approx(2.0**order, rel=0.1)
    assert ratios[-1] < 10 * (2.5e3 / R_LEO_M) ** order


def test_exact_torque_of_a_ten_metre_body_keeps_its_digits():
    masses = [3.0, 1.0, 2.0]
    pos = [[1.0, 0.2, -0.3], [-0.7, 0.5, 0.4], [0.1, -0.9, 0.6]]
    c = radial_unit_vector([0.4, -0.3, 0.7])
    j = point_mass_properties(masses, pos).inertia_tensor_kg_m2
    exact = gg_torque_point_masses(masses, pos, c, MU_EARTH_M3_S2, R_LEO_M)
    approx = gg_torque_tensor(j, c, MU_EARTH_M3_S2, R_LEO_M)
    # difference ~ (1 m / 6878 km) relative: far above rounding, so both are accurate
    assert np.linalg.norm(exact - approx) / np.linalg.norm(approx) < 1e-5


@pytest.mark.parametrize(
    "masses, positions, message",
    [
        ([], [], "non-empty"),
        ([1.0, -2.0], [[0, 0, 0], [1, 0, 0]], "every mass_kg must be positive"),
        ([1.0], [[0, 0]], r"needs a position \[x, y, z\]"),
        ([1.0], [[0, float("nan"), 0]], "finite"),
    ],
)
def test_bad_mass_models(masses, positions, message):
    with pytest.raises(MassModelError, match=message):
        point_mass_properties(masses, positions)


def test_a_mass_at_the_attracting_centre_is_refused():
    # two masses: CoM at the origin of the body frame, one of them exactly at -R c
    c = np.array([1.0, 0.0, 0.0])
    with pytest.raises(MassModelError, match="mass 0 lies at the centre of the central body"):
        gg_torque_point_masses([1.0, 1.0], [[-R_LEO_M, 0, 0], [R_LEO_M, 0, 0]], c, MU_EARTH_M3_S2, R_LEO_M)
