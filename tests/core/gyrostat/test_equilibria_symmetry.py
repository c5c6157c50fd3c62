"""core.gyrostat.equilibria_symmetry: the symmetries of the equilibrium equations, derived and applied."""

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from core.gyrostat.equilibria import equations, equilibria
from core.gyrostat.equilibria_symmetry import SAME_TOL, images, symmetry_signs
from core.orbit import circular_orbit

BODY = np.array([100.0, 200.0, 250.0])
N500 = circular_orbit(altitude_m=500e3).mean_motion_rad_s
IDENTITY_TOL = 1e-15
"""F(S c, S o; eps) and det(S) S F(c, o; S eps) are the same arithmetic up to the order of the terms:
they agree to a few round-offs of the O(1) terms."""


@pytest.mark.parametrize("seed", range(5))
def test_the_reflection_identity_the_symmetries_rest_on(seed):
    """For every sign matrix S (any eps, x not a solution): F1..3(S c, S o; eps) = det(S) S F1..3(c, o; S eps),
    the constraints are unchanged, and the torque part is even in c."""
    rng = np.random.default_rng(seed)
    m = np.sort(rng.uniform(0.1, 1.0, 3))
    eps = rng.normal(size=3)
    x = rng.normal(size=6)
    for k in range(8):
        s = np.array([-1.0 if k >> i & 1 else 1.0 for i in range(3)])
        lhs = equations(np.concatenate([s * x[0:3], s * x[3:6]]), m, eps)
        rhs = equations(x, m, s * eps)
        np.testing.assert_allclose(lhs[0:3], np.prod(s) * s * rhs[0:3], rtol=0, atol=IDENTITY_TOL * 10)
        np.testing.assert_allclose(lhs[3:6], rhs[3:6], rtol=0, atol=IDENTITY_TOL * 10)
    flipped = equations(np.concatenate([-x[0:3], x[3:6]]), m, eps)
    np.testing.assert_allclose(flipped[0:3], equations(x, m, eps)[0:3], rtol=0, atol=IDENTITY_TOL * 10)


@pytest.mark.parametrize("eps, size", [([0, 0, 0], 16), ([0, 0, 0.3], 8), ([0.2, 0, 0], 8), ([0.1, 0, 0.3], 4),
                                       ([0.1, -0.2, 0.3], 2)])
def test_the_group_has_two_times_two_to_the_free_axes_elements_that_keep_the_wheel(eps, size):
    group = symmetry_signs(np.asarray(eps, dtype=float))
    assert len(group) == size
    assert len({(sc, *s) for sc, s in group}) == size
    for _sc, s in group:
        assert np.array_equal(s * np.asarray(eps, dtype=float), np.asarray(eps, dtype=float))


def _x(e):
    return np.concatenate([e.dcm_body_from_lvlh[:, 0], e.dcm_body_from_lvlh[:, 2]])


def _closed(r, eps):
    xs = [_x(e) for e in r.equilibria]
    for x in xs:
        for y in images(x, eps):
            assert min(np.max(np.abs(y - z)) for z in xs) <= SAME_TOL


def _away_from_bifurcations(eps_axis):
    """Closer than 1e-9 (relative) to a pitchfork (|eps| = 4 |dI| or |dI|, dI a difference of scaled moments)
    roots may merge and complete may honestly be false: tests/core/gyrostat/test_gyrostat_equilibria.py covers that."""
    m = BODY / BODY.max()
    gaps = [abs(a - b) for a in m for b in m if a != b]
    return all(abs(abs(eps_axis) - k * g) > 1e-9 * k * g for g in gaps for k in (1.0, 4.0))


@pytest.mark.slow
@settings(max_examples=12, deadline=None)
@given(st.floats(-3.0, 3.0).filter(lambda v: abs(v) > 1e-3 and _away_from_bifurcations(v)), st.integers(0, 2))
@example(0.22135668561783722 * (1 + 1e-9) / (N500 * 250.0), 2)
@example(0.664070061440547 * (1 + 1e-9) / (N500 * 250.0), 2)
def test_a_wheel_on_a_principal_axis_gives_a_set_closed_under_its_eight_symmetries(eps_axis, axis):
    """Random hz (and hx, hy) up to 3 n max I, past every bifurcation of the body: the set is closed under
    the 8 maps (sign of c) x (sign flips of the two axes normal to the wheel), each an exact equilibrium,
    the count is a multiple of the orbits' sizes (8 generic, 4 on a principal plane or axis), and complete."""
    h = np.zeros(3)
    h[axis] = eps_axis * N500 * 250.0
    r = equilibria(BODY, N500, h)
    eps = h / (N500 * 250.0)
    assert len(symmetry_signs(eps)) == 8
    _closed(r, eps)
    assert r.complete
    assert len(r.equilibria) % 4 == 0


@pytest.mark.slow
@settings(max_examples=6, deadline=None)
@given(st.lists(st.floats(-2.0, 2.0), min_size=3, max_size=3), st.integers(0, 3))
def test_any_wheel_gives_a_set_closed_under_the_maps_that_keep_it(eps_list, zeros):
    """A wheel with `zeros` components set to 0 (0: generic, 1: in a principal plane, 2: on an axis, 3: none)."""
    eps = np.asarray(eps_list, dtype=float)
    eps[:zeros] = 0.0
    r = equilibria(BODY, N500, eps * N500 * 250.0)
    _closed(r, eps)
    assert len(r.equilibria) % 2 == 0
