"""core.disturbances.models.in_principal_axes: a disturbance described in structure axes G, turned into principal axes
P, exerts the same physical torque (docs/physics.md#structure-axes): T_P(A_P) = D T_G(A_G), A_P = D A_G."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from core.attitude.frames import a_123
from core.disturbances import models as dist
from core.errors import InputError
from core.orbit import circular_orbit

ORBIT = circular_orbit(altitude_m=500e3)
TURN_RTOL = 1e-12
"""A rotation of 3-vectors and a second product with the attitude: a few roundings of quantities of the torque's
size, so agreement to ~1e-15 of the largest torque; 1e-12 leaves room and still fails on any wrong axis."""

angles = st.tuples(*[st.floats(-3.0, 3.0)] * 3)


def sources():
    return [
        dist.constant_torque([1e-5, -2e-5, 3e-5]),
        dist.constant_torque([1e-5, 2e-5, 0.0], frame="lvlh"),
        dist.harmonic_torque(2, [1e-5, 0.0, -1e-5], [0.0, 3e-5, 1e-5]),
        dist.harmonic_torque(1, [1e-5, 0.0, 0.0], [0.0, 0.0, 2e-5], frame="lvlh"),
        dist.aerodynamic_torque(density_kg_m3=3e-12, plates=[(2.0, [0.3, -1.0, 0.2], [0.4, 0.1, -0.3]),
                                                              (1.0, [0.0, 1.0, 0.0], [-0.2, 0.0, 0.5])]),
        dist.aerodynamic_torque(density_kg_m3=3e-12, projected_areas_m2=[1.0, 2.5, 0.7], cp_offset_m=[0.1, -0.2, 0.3]),
        dist.magnetic_dipole_torque([0.5, -1.0, 2.0], inclination_rad=1.2, raan_rad=0.4, arg_latitude0_rad=0.3),
    ]


@settings(max_examples=60, deadline=None)
@given(turn=angles, attitude=angles, t_orbits=st.floats(0.0, 3.0))
def test_the_torque_is_the_same_physical_vector_in_either_axes(turn, attitude, t_orbits):
    d = a_123(turn)  # dcm_body_from_given: any rotation
    a_given = a_123(attitude)  # attitude of the structure axes
    a_principal = d @ a_given
    t = t_orbits * ORBIT.period_s
    for source in sources():
        in_given = source.torque_body(t, a_given, ORBIT)
        in_principal = dist.in_principal_axes(source, d).torque_body(t, a_principal, ORBIT)
        scale = max(np.max(np.abs(in_given)), 1e-300)
        assert np.max(np.abs(in_principal - d @ in_given)) <= TURN_RTOL * scale, source.kind


def test_lvlh_vectors_are_left_as_they_are():
    d = a_123([0.3, -0.2, 1.0])
    lvlh = dist.constant_torque([1.0, 2.0, 3.0], frame="lvlh")
    assert dist.in_principal_axes(lvlh, d) is lvlh


def test_a_box_becomes_its_six_faces():
    box = dist.aerodynamic_torque(density_kg_m3=1e-12, projected_areas_m2=[1.0, 2.0, 3.0], cp_offset_m=[0.0, 0.0, 1.0])
    faces = dist.in_principal_axes(box, np.eye(3))
    assert faces.projected_areas_m2 is None and faces.normals.shape == (6, 3)
    for attitude in ([0.0, 0.0, 0.0], [0.4, -0.7, 2.0]):
        a = a_123(attitude)
        np.testing.assert_allclose(faces.torque_body(0.0, a, ORBIT), box.torque_body(0.0, a, ORBIT), rtol=1e-14,
                                   atol=1e-30)


def test_something_else_is_refused_in_plain_words():
    with pytest.raises(InputError, match="expected a disturbance model of core.disturbances.models, found dict"):
        dist.in_principal_axes({"kind": "constant_body"}, np.eye(3))
