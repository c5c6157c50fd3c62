"""Mass models (core.body.mass_models): parts, parallel-axis theorem, the notes' dumbbell, boom design."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from core.attitude.frames import a_123
from core.attitude.gravity_gradient import gg_torque_point_masses, gg_torque_tensor, point_mass_properties
from core.body.inertia import k_parameters
from core.body.mass_models import (
    boom_length_for_target,
    boom_model,
    box,
    cylinder,
    mass_properties,
    part_from_spec,
    point_mass,
    rod,
)
from core.constants import MU_EARTH_M3_S2
from core.errors import InertiaNotPhysicalError, MassModelError
from core.linear.rigid_body import natural_modes
from core.stability.classification import classify
from tests.strategies import euler_angles

N = 1.1e-3
R_LEO_M = 6878e3


# --- textbook formulas ---------------------------------------------------------------------------


def test_textbook_values_at_the_part_centre():
    # m = 12 kg so the twelfths are integers
    np.testing.assert_allclose(box(12.0, (1.0, 2.0, 3.0)).inertia_own_kg_m2, np.diag([13.0, 10.0, 5.0]), rtol=1e-15)
    np.testing.assert_allclose(cylinder(12.0, 1.0, 2.0).inertia_own_kg_m2, np.diag([7.0, 7.0, 6.0]), rtol=1e-15)
    np.testing.assert_allclose(rod(12.0, 3.0).inertia_own_kg_m2, np.diag([9.0, 9.0, 0.0]), rtol=1e-15)
    np.testing.assert_array_equal(point_mass(12.0, (1.0, 2.0, 3.0)).inertia_own_kg_m2, np.zeros((3, 3)))


def box_cloud(mass, size, n=40):
    g = [(np.arange(n) + 0.5) / n - 0.5 for _ in range(3)]
    x, y, z = np.meshgrid(*g, indexing="ij")
    p = np.column_stack([x.ravel(), y.ravel(), z.ravel()]) * np.asarray(size)
    return np.full(p.shape[0], mass / p.shape[0]), p


def cylinder_cloud(mass, radius, length, nr=60, nt=64, nz=40):
    r = (np.arange(nr) + 0.5) / nr * radius
    t = np.arange(nt) / nt * 2 * np.pi
    z = ((np.arange(nz) + 0.5) / nz - 0.5) * length
    rr, tt, zz = np.meshgrid(r, t, z, indexing="ij")
    p = np.column_stack([(rr * np.cos(tt)).ravel(), (rr * np.sin(tt)).ravel(), zz.ravel()])
    w = rr.ravel()  # area element r dr dtheta
    return mass * w / w.sum(), p


def rod_cloud(mass, length, n=4000):
    z = ((np.arange(n) + 0.5) / n - 0.5) * length
    return np.full(n, mass / n), np.column_stack([0 * z, 0 * z, z])


CLOUD_RTOL = 2e-3
"""Midpoint quadrature with 40-60 points per dimension: second moments err by ~1/(12 n^2)
relative (exactly 1/n^2 of a^2/12 on a box side), < 1e-3; 2e-3 leaves room for the
cylinder's polar grid."""


def cloud_in_structure(cloud, part):
    m, p = cloud
    return m, p @ part.dcm_part_from_structure + part.position_m  # v_S = A^T v_P + position


@settings(max_examples=10)
@given(euler_angles("euler_123"), st.tuples(*[st.floats(-2.0, 2.0)] * 3))
def test_turned_and_moved_solids_against_point_clouds(angles, offset):
    parts = [
        box(30.0, (0.8, 1.2, 2.0), (0.3, -0.2, 0.5), angles_123_rad=angles, name="bus"),
        cylinder(8.0, 0.4, 1.5, offset, dcm_part_from_structure=a_123(angles[::-1])),
        rod(2.0, 3.0, (1.0, 1.0, -1.0), angles_123_rad=(0.0, 0.7, 0.0)),
        point_mass(5.0, (-1.0, 2.0, 0.5)),
    ]
    clouds = [
        cloud_in_structure(box_cloud(30.0, (0.8, 1.2, 2.0)), parts[0]),
        cloud_in_structure(cylinder_cloud(8.0, 0.4, 1.5), parts[1]),
        cloud_in_structure(rod_cloud(2.0, 3.0), parts[2]),
        (np.array([5.0]), np.array([[-1.0, 2.0, 0.5]])),
    ]
    m = np.concatenate([c[0] for c in clouds])
    p = np.concatenate([c[1] for c in clouds])
    ref = point_mass_properties(m, p)
    got = mass_properties(parts)
    assert got.total_mass_kg == pytest.approx(45.0, rel=1e-15)
    np.testing.assert_allclose(got.center_of_mass_m, ref.center_of_mass_m, rtol=0, atol=1e-12)
    scale = np.max(np.abs(ref.inertia_tensor_kg_m2))
    np.testing.assert_allclose(got.inertia_tensor_kg_m2, ref.inertia_tensor_kg_m2, rtol=0, atol=CLOUD_RTOL * scale)
    assert got.principal is not None
    pm = got.principal
    np.testing.assert_allclose(pm.dcm_body_from_given @ got.inertia_tensor_kg_m2 @ pm.dcm_body_from_given.T,
                               np.diag(pm.moments_kg_m2), atol=1e-9 * scale)


def test_parallel_axis_theorem_for_a_moved_box():
    b = box(6.0, (1.0, 2.0, 3.0), (0.0, 0.0, 0.0))
    moved = mass_properties([b, point_mass(1e-300, (10.0, 0.0, 0.0))])  # COM stays at the box
    np.testing.assert_allclose(moved.inertia_tensor_kg_m2, b.inertia_own_kg_m2, rtol=1e-12)
    two = mass_properties([box(6.0, (1.0, 2.0, 3.0), (0.0, 0.0, -1.0)), box(6.0, (1.0, 2.0, 3.0), (0.0, 0.0, 1.0))])
    # each box 1 m from the common centre along z: + m d^2 about x and y
    np.testing.assert_allclose(two.inertia_tensor_kg_m2, 2 * b.inertia_own_kg_m2 + np.diag([12.0, 12.0, 0.0]),
                               rtol=1e-12)


# --- the notes' two-mass example ------------------------------------------------------------------


def notes_two_mass_torque(m1, m2, r1, r2, c, radius):
    """M1 + M2 with M_i = -r_i x G m_t m_i R_i / |R_i|^3, R_i = R + r_i (seed notes)."""
    big_r = radius * np.asarray(c)
    total = np.zeros(3)
    for m, r in ((m1, r1), (m2, r2)):
        ri = big_r + r
        total += -np.cross(r, MU_EARTH_M3_S2 * m * ri / np.linalg.norm(ri) ** 3)
    return total


@pytest.mark.parametrize("m1, m2", [(10.0, 10.0), (10.0, 30.0)])
def test_dumbbell_tensor_and_exact_torque_reproduce_the_notes(m1, m2):
    length = 10.0
    e = np.array([1.0, 2.0, 2.0]) / 3.0
    p1, p2 = 1.0 * e, (1.0 + length) * e
    mp = mass_properties([point_mass(m1, p1), point_mass(m2, p2)])
    mu_red = m1 * m2 / (m1 + m2)
    np.testing.assert_allclose(mp.inertia_tensor_kg_m2, mu_red * length**2 * (np.eye(3) - np.outer(e, e)),
                               rtol=0, atol=1e-12 * mu_red * length**2)
    assert mp.principal is None and "positive definite" in mp.principal_note  # 0 about its axis
    com = mp.center_of_mass_m
    c = np.array([0.6, 0.0, 0.8])  # radial direction in body axes, 36.9 deg off the dumbbell plane
    exact = gg_torque_point_masses([m1, m2], [p1, p2], c, MU_EARTH_M3_S2, R_LEO_M)
    np.testing.assert_allclose(exact, notes_two_mass_torque(m1, m2, p1 - com, p2 - com, c, R_LEO_M),
                               rtol=1e-6, atol=0)  # the notes' sum cancels ~1e-6 of its terms away
    first = gg_torque_tensor(mp.inertia_tensor_kg_m2, c, MU_EARTH_M3_S2, R_LEO_M)
    # first-order dumbbell torque by hand: 3 mu/R^3 mu_red L^2 (c.e) (e x c)... in M = 3 n^2 c x J c form
    np.testing.assert_allclose(first, 3 * MU_EARTH_M3_S2 / R_LEO_M**3 * mu_red * length**2 * (c @ e) * np.cross(e, c),
                               rtol=1e-12)
    # the error of the first-order formula: O(L/R) for unequal masses, O((L/R)^2) when symmetric
    errs = []
    for radius in (R_LEO_M / 1000, R_LEO_M / 100):
        ex = gg_torque_point_masses([m1, m2], [p1, p2], c, MU_EARTH_M3_S2, radius)
        fo = gg_torque_tensor(mp.inertia_tensor_kg_m2, c, MU_EARTH_M3_S2, radius)
        errs.append(np.linalg.norm(ex - fo) / np.linalg.norm(fo))
    order = math.log10(errs[0] / errs[1])
    assert order == pytest.approx(2.0 if m1 == m2 else 1.0, abs=0.05)


def test_dumbbell_along_the_radial_axis_is_the_notes_special_case():
    # Iy = Iz, Ix -> 0: a small cube keeps Ix > 0; Kx = 0, Ky -> 1, Kz -> 1
    mp = mass_properties([point_mass(50.0, (-5.0, 0.0, 0.0)), point_mass(50.0, (5.0, 0.0, 0.0)),
                          box(1e-3, (0.1, 0.1, 0.1))])
    ix, iy, iz = np.diag(mp.inertia_tensor_kg_m2)
    kx, ky, kz = (float(v) for v in k_parameters(ix, iy, iz))
    assert kx == pytest.approx(0.0, abs=1e-15)
    assert ky == pytest.approx(1.0, abs=1e-6) and kz == pytest.approx(1.0, abs=1e-6)
    f = {m.name: m.frequency_rad_s for m in natural_modes(kx, ky, kz, N)}
    assert f["roll_yaw_fast"] == pytest.approx(2 * N, rel=1e-6)
    assert f["pitch"] == pytest.approx(math.sqrt(3) * N, rel=1e-6)


@settings(max_examples=30)
@given(st.lists(st.tuples(st.floats(0.1, 100.0), st.tuples(*[st.floats(-5.0, 5.0)] * 3)), min_size=2, max_size=8),
       euler_angles("euler_123"))
def test_exact_point_mass_torque_against_the_first_order_formula_with_the_models_tensor(masses, alpha):
    m = [x[0] for x in masses]
    p = np.array([x[1] for x in masses])
    mp = mass_properties([point_mass(mi, pi) for mi, pi in zip(m, p, strict=True)])
    c = a_123(alpha)[:, 0]
    exact = gg_torque_point_masses(m, p, c, MU_EARTH_M3_S2, R_LEO_M)
    first = gg_torque_tensor(mp.inertia_tensor_kg_m2, c, MU_EARTH_M3_S2, R_LEO_M)
    size = float(np.max(np.linalg.norm(p - mp.center_of_mass_m, axis=1)))
    scale = 3 * MU_EARTH_M3_S2 / R_LEO_M**3 * np.trace(mp.inertia_tensor_kg_m2)
    # the next term of the expansion is (size / R) times the first-order scale
    assert np.linalg.norm(exact - first) <= 5 * size / R_LEO_M * scale + 1e-18


# --- parts from plain data, and errors -------------------------------------------------------------


def test_part_from_spec_builds_the_same_parts():
    spec = {"kind": "box", "mass_kg": 12.0, "size_m": [1, 2, 3], "position_m": [0, 0, 1], "angles_123_rad": [0.1, 0, 0]}
    a = part_from_spec(spec)
    b = box(12.0, (1, 2, 3), (0, 0, 1), angles_123_rad=(0.1, 0, 0))
    np.testing.assert_array_equal(a.inertia_structure_kg_m2, b.inertia_structure_kg_m2)
    mp = mass_properties([spec, {"kind": "point", "mass_kg": 1.0, "position_m": [0, 0, 0]}])
    assert mp.total_mass_kg == 13.0


@pytest.mark.parametrize(
    "spec, match",
    [
        ({"kind": "sphere", "mass_kg": 1.0}, "kind must be one of point, box, cylinder, rod; found 'sphere'"),
        ({"kind": "box", "mass_kg": -1.0, "size_m": [1, 1, 1]}, "box mass_kg must be positive, found -1"),
        ({"kind": "box", "mass_kg": 1.0, "size_m": [1, 1]}, r"box size_m must have shape \(3,\), found shape \(2,\)"),
        ({"kind": "box", "mass_kg": 1.0, "size_m": [1, -1, 1]}, "size_m must be >= 0"),
        ({"kind": "rod", "mass_kg": 1.0, "length_m": 1.0, "colour": "red"}, r"unknown keys \['colour'\]"),
        ({"kind": "rod", "mass_kg": 1.0}, "missing 1 required positional argument: 'length_m'"),
        ({"kind": "cylinder", "mass_kg": 1.0, "radius_m": 0.0, "length_m": 1.0}, "radius_m must be positive"),
        ({"kind": "point", "mass_kg": 1.0, "position_m": [0, 0, math.nan]}, "position_m must contain only finite"),
        ({"kind": "box", "mass_kg": 1.0, "size_m": [1, 1, 1], "dcm_part_from_structure": np.diag([1.0, 1.0, -1.0])},
         "must be a proper rotation"),
        ({"kind": "box", "mass_kg": 1.0, "size_m": [1, 1, 1], "angles_123_rad": [0, 0, 0],
          "dcm_part_from_structure": np.eye(3)}, "not both"),
    ],
)
def test_bad_parts_are_named(spec, match):
    with pytest.raises(MassModelError, match=match):
        part_from_spec(spec)


def test_empty_model():
    with pytest.raises(MassModelError, match="at least one part, found none"):
        mass_properties([])


# --- bus + boom + tip mass -----------------------------------------------------------------------

BUS = (100.0, (1.0, 1.5, 1.2))
"""100 kg bus, 1.0 x 1.5 x 1.2 m: Iz > Iy, so a radial boom gives Kx > 0 (Lagrange side)."""


def test_boom_model_moments_by_hand():
    mass, size = BUS
    tip, length = 5.0, 4.0
    mp = mass_properties(boom_model(mass, size, length, 0.0, tip))
    d = 0.5 * size[0] + length  # tip from the bus centre
    mu = mass * tip / (mass + tip)
    bus = np.diag(box(mass, size).inertia_own_kg_m2)
    np.testing.assert_allclose(np.diag(mp.inertia_tensor_kg_m2), bus + np.array([0.0, mu * d**2, mu * d**2]),
                               rtol=1e-13)
    assert mp.center_of_mass_m[0] == pytest.approx(tip * d / (mass + tip), rel=1e-14)


def period_of(design_moments):
    kz = (design_moments[1] - design_moments[0]) / design_moments[2]
    return 2 * math.pi / (N * math.sqrt(3 * kz))


def test_boom_length_for_a_pitch_period():
    target = 1.1 * 2 * math.pi / (N * math.sqrt(3))
    d = boom_length_for_target(*BUS, 0.5, 5.0, N, target_pitch_period_s=target)
    assert d.target == "pitch_period_s" and d.pitch_period_s == pytest.approx(target, rel=1e-9)
    # independent: rebuild the model at that length and compute the period from its moments
    mp = mass_properties(boom_model(*BUS, d.boom_length_m, 0.5, 5.0))
    assert period_of(np.diag(mp.inertia_tensor_kg_m2)) == pytest.approx(target, rel=1e-9)
    shorter = mass_properties(boom_model(*BUS, d.boom_length_m * 0.99, 0.5, 5.0))
    assert period_of(np.diag(shorter.inertia_tensor_kg_m2)) > target  # the shortest such boom
    assert d.verdict == classify(*d.k).verdict == "stable"


def test_boom_length_for_a_margin():
    d = boom_length_for_target(*BUS, 0.5, 5.0, N, target_margin=0.05)
    assert d.stability_margin == pytest.approx(0.05, abs=1e-9) and d.verdict == "stable"
    assert d.stability_margin >= 0.05 - 1e-12
    d0 = boom_length_for_target(*BUS, 0.5, 5.0, N, target_margin=-10.0)
    assert d0.boom_length_m == 0.0  # the bus alone already has it


def test_unreachable_targets_say_what_is_reachable():
    unreachable = (r"target pitch period 1000 s is not reachable with boom lengths 0 to 100 m: "
                   r"expected between .* s \(a long boom tends to 2 pi / \(n sqrt 3\)")
    with pytest.raises(MassModelError, match=unreachable):
        boom_length_for_target(*BUS, 0.5, 5.0, N, target_pitch_period_s=1000.0)
    with pytest.raises(MassModelError, match=r"target stability margin 0.9 is not reachable .* expected at most"):
        boom_length_for_target(*BUS, 0.5, 5.0, N, target_margin=0.9)
    with pytest.raises(MassModelError, match="exactly one of"):
        boom_length_for_target(*BUS, 0.5, 5.0, N)
    with pytest.raises(MassModelError, match="boom_axis must be one of x, y, z; found 'w'"):
        boom_model(*BUS, 1.0, 0.5, 5.0, boom_axis="w")


@pytest.mark.parametrize("thin", [0.0, 5e-324])
def test_a_flat_bus_is_a_lamina_and_the_search_says_what_it_reaches(thin):
    """A bus with no extent along y is a lamina: Kx = (Iz - Iy) / Ix = -1 exactly, which rounding
    pushed past -1 by (Iy + Iz) / Ix ulp once a long boom made Iy, Iz large, so the search failed
    with a bare "Kx must lie in the physical square". In the lamina Kz = 1 at every length, so the
    pitch period is 2 pi / (n sqrt 3) whatever the boom: the answer says so, and a margin is found."""
    target = 1.1 * 2 * math.pi / (N * math.sqrt(3))
    limit = 2 * math.pi / (N * math.sqrt(3))
    with pytest.raises(MassModelError, match=rf"expected between {limit:.6g} s and {limit:.6g} s"):
        boom_length_for_target(100.0, [0.5, thin, 1.0], 0.2, 2.0, N, target_pitch_period_s=target)
    d = boom_length_for_target(100.0, [0.5, thin, 1.0], 0.2, 2.0, N, target_margin=-10.0)
    assert d.k[0] == -1.0 and d.k[2] == 1.0


def test_a_bus_too_light_to_matter_leaves_no_rigid_body_and_says_so():
    """A 1e-300 kg bus leaves the boom and tip on a line (a zero moment about it): no design to size,
    refused in plain words (found by the spec property test on a random seed; it was a 500)."""
    with pytest.raises(InertiaNotPhysicalError, match=r"the bus, boom and tip are no rigid body at boom length"):
        boom_length_for_target(1e-300, [0.5, 1.5, 5e-324], 0.2, 2.0, N, target_pitch_period_s=3600.0)


def test_resolve_mass_model_names_every_refused_part_in_order():
    from core.body.mass_models import resolve_mass_model
    from core.errors import MassModelPartsError

    specs = [{"kind": "box", "mass_kg": 10.0, "size_m": [1.0, 2.0, 3.0]},
             {"kind": "box", "mass_kg": 1.0, "size_m": [1.0, 1.0, 1.0],
              "dcm_part_from_structure": [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 2.0]]},
             {"kind": "rod", "mass_kg": -1.0, "length_m": 1.0}]
    with pytest.raises(MassModelPartsError) as e:
        resolve_mass_model(specs)
    assert [(i, kind) for i, kind, _ in e.value.problems] == [(1, "box"), (2, "rod")]
    assert "box dcm_part_from_structure must be orthonormal" in e.value.problems[0][2]
    assert "rod mass_kg must be positive, found -1" in e.value.problems[1][2]
    assert str(e.value).startswith("part 1 (box): box dcm_part_from_structure must be orthonormal")


def test_resolve_mass_model_refuses_a_line_of_masses_only_as_a_rigid_body():
    from core.body.mass_models import resolve_mass_model

    line = [{"kind": "point", "mass_kg": 1.0, "position_m": [0.0, 0.0, 1.0]},
            {"kind": "point", "mass_kg": 1.0, "position_m": [0.0, 0.0, -1.0]}]
    with pytest.raises(MassModelError, match="must be positive definite: expected all principal moments"):
        resolve_mass_model(line)
    props = resolve_mass_model(line, rigid_body=False)
    assert props.principal is None and props.total_mass_kg == 2.0
