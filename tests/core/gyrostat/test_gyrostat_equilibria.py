"""core.gyrostat.equilibria: every relative equilibrium of a gyrostat, and the completeness argument."""

import numpy as np
import pytest

from core.attitude.frames import dcm_from_quaternion, euler_123_from_dcm
from core.body.orientations import orientations
from core.errors import InputError, NotTriaxialError
from core.gyrostat.equilibria import (
    MAX_WHEEL_PARAMETER,
    RESIDUAL_RTOL,
    equations,
    equilibria,
    jacobian,
    linear_state_matrix_at,
    residual,
)
from core.gyrostat.model import gyrostat_state_matrix, rate_damper, spherical_damper
from core.orbit import circular_orbit
from tests.reference.gyrostat import rhs, rhs_quaternion

from .test_gyrostat import JACOBIAN_TOL, N, numerical_jacobian, scaled_difference

TRIAXIAL = np.array([100.0, 120.0, 150.0])
SCALE = float(np.max(TRIAXIAL))


def _key(a):
    return tuple(np.round(np.asarray(a).ravel(), 8))


@pytest.mark.parametrize("moments", [TRIAXIAL, np.array([150.0, 100.0, 120.0]), np.array([60.0, 100.0, 120.0])])
def test_no_wheel_gives_the_24_orientations_with_their_verdicts_and_frequencies(moments):
    """Assignment P (v_LVLH-aligned body = P v_principal) is the attitude A_principal/LVLH = P^T."""
    r = equilibria(moments, N)
    assert len(r.equilibria) == 24
    expected = {}
    for option in orientations(moments, N).options:
        freqs = sorted(m.frequency_rad_s for m in option.modes)
        for a in option.assignments:
            expected[_key(a.dcm_body_from_principal.T)] = (option.verdict, freqs)
    assert {_key(e.dcm_body_from_lvlh) for e in r.equilibria} == set(expected)
    for e in r.equilibria:
        verdict, freqs = expected[_key(e.dcm_body_from_lvlh)]
        assert e.verdict == verdict
        mine = sorted(m.frequency_rad_s for m in e.modes)
        np.testing.assert_allclose(mine[-3:], freqs, rtol=0, atol=1e-9 * N)


@pytest.mark.parametrize("wheel", [[0.0, 0.0, 0.02], [0.0, 0.0, -0.1], [0.03, 0.0, 0.0], [0.0, 0.05, 0.0]])
def test_closed_form_equilibria_for_a_wheel_on_a_principal_axis_are_found(wheel):
    """Wheel along principal axis k: o = +-e_k with c on either other axis satisfies the balance
    exactly (o x Io = o x h = c x Ic = 0): 8 equilibria. Along z, also the tilted family
    c = +-e2, o = (sin t, 0, cos t) with cos t = eps_z / (Ix - Iz) when |.| <= 1 (scaled units)."""
    h = np.asarray(wheel)
    r = equilibria(TRIAXIAL, N, h)
    found = {_key(e.dcm_body_from_lvlh) for e in r.equilibria}
    k = int(np.argmax(np.abs(h)))
    eye = np.eye(3)
    expected = []
    for so in (1.0, -1.0):
        o = so * eye[k]
        for j in (j for j in range(3) if j != k):
            for sc in (1.0, -1.0):
                c = sc * eye[j]
                expected.append(np.column_stack([c, np.cross(o, c), o]))
    if k == 2:
        m = TRIAXIAL / SCALE
        cos_t = h[2] / (N * SCALE) / (m[0] - m[2])
        if abs(cos_t) <= 1.0:
            for st in (np.sqrt(1 - cos_t**2), -np.sqrt(1 - cos_t**2)):
                o = np.array([st, 0.0, cos_t])
                for sc in (1.0, -1.0):
                    c = np.array([0.0, sc, 0.0])
                    expected.append(np.column_stack([c, np.cross(o, c), o]))
            assert len(expected) == 12
    for a in expected:
        assert _key(a) in found


@pytest.mark.parametrize("seed", range(6))
def test_every_equilibrium_satisfies_the_equations_and_a_multistart_newton_finds_nothing_new(seed):
    rng = np.random.default_rng(seed)
    h = rng.normal(size=3) * 10.0 ** rng.uniform(-3, 0) * N * SCALE * 3
    r = equilibria(TRIAXIAL, N, h)
    assert 8 <= len(r.equilibria) <= 24 and len(r.equilibria) % 2 == 0  # c -> -c twins
    assert r.complete and r.paths_tracked == 64
    m, eps = TRIAXIAL / SCALE, h / (N * SCALE)
    xs = [np.concatenate([e.dcm_body_from_lvlh[:, 0], e.dcm_body_from_lvlh[:, 2]]) for e in r.equilibria]
    for e, x in zip(r.equilibria, xs, strict=True):
        assert residual(x, m, eps) <= RESIDUAL_RTOL and e.residual <= RESIDUAL_RTOL
        a = e.dcm_body_from_lvlh
        # the dimensional balance too, relative to n^2 max I + n |h|: n^2 o x Io + n o x h = 3 n^2 c x Ic
        c, o = a[:, 0], a[:, 2]
        bal = N**2 * np.cross(o, TRIAXIAL * o) + N * np.cross(o, h) - 3 * N**2 * np.cross(c, TRIAXIAL * c)
        assert np.max(np.abs(bal)) <= RESIDUAL_RTOL * (N**2 * SCALE + N * np.linalg.norm(h))
        assert abs(np.linalg.det(a) - 1.0) <= 1e-12
    # 300 random starts on SO(3), Newton in R^6 (all at once): every convergent one is a known equilibrium
    q = rng.normal(size=(300, 4))
    a = dcm_from_quaternion(q / np.linalg.norm(q, axis=1, keepdims=True))
    x = np.concatenate([a[:, :, 0], a[:, :, 2]], axis=1)
    with np.errstate(all="ignore"):
        for _k in range(40):
            x = x - np.linalg.solve(jacobian(x, m, eps), equations(x, m, eps)[..., None])[..., 0]
        res = np.max(np.abs(equations(x, m, eps)), axis=1)
    converged = x[res <= 1e-12]
    assert len(converged) >= 100  # the check has material: most starts converge
    for y in converged:
        assert min(np.max(np.abs(y - z)) for z in xs) <= 1e-7


def test_count_follows_the_wheel_from_24_to_8():
    """Along a generic direction the count drops from 24 (h = 0) to 8 (|h| >> n I: o along +-h)."""
    d = np.array([0.3, -0.5, 0.8])
    counts = [len(equilibria(TRIAXIAL, N, s * d * N * SCALE).equilibria) for s in (0.0, 1e-3, 30.0)]
    assert counts[0] == 24 and counts[1] == 24 and counts[2] == 8


def test_equilibrium_linearisation_at_nominal_is_the_gyrostat_state_matrix():
    wheel = [0.0, 0.0, 0.05]
    for damper in (None, rate_damper([0.1, 0.2, 0.3]), spherical_damper(3.0, 0.01)):
        a = linear_state_matrix_at(TRIAXIAL, N, wheel, np.eye(3), damper)
        b = gyrostat_state_matrix(TRIAXIAL, N, wheel, damper)
        assert np.max(np.abs(a - b)) <= 1e-15 * np.max(np.abs(b))


def test_each_equilibrium_carries_its_linearisation_as_a_state_space():
    from core.linear.state_space import StateSpace

    for damper in (None, spherical_damper(3.0, 0.01)):
        found = equilibria(TRIAXIAL, N, [0.0, 0.0, 0.05], damper).equilibria
        for e in found[:3]:
            assert isinstance(e.system, StateSpace) and e.state_matrix is e.system.A
            a = linear_state_matrix_at(TRIAXIAL, N, [0.0, 0.0, 0.05], e.dcm_body_from_lvlh, damper)
            assert np.array_equal(e.system.A, a)
            # a body torque drives phi'' through I^-1 (and a sphere's relative rate through -I^-1); out: phi
            assert np.array_equal(e.system.B[3:6], np.diag(1.0 / TRIAXIAL))
            assert np.array_equal(e.system.C[:, :3], np.eye(3)) and not e.system.C[:, 3:].any()
            states = ("alpha_x", "alpha_y", "alpha_z", "alpha_dot_x", "alpha_dot_y", "alpha_dot_z")
            assert e.system.state_names == states + (("s_x", "s_y", "s_z") if damper is not None else ())
            assert e.system.output_names == states[:3]


def test_equilibrium_linearisation_away_from_nominal_is_the_rhs_jacobian():
    """At a tilted equilibrium, the 1-2-3 angles are a chart whose derivative at the point is not the
    identity; the eigenvalues, which do not depend on the chart, must agree."""
    h = np.array([0.02, -0.03, 0.01])
    r = equilibria(TRIAXIAL, N, h)
    for e in r.equilibria[:6]:
        alpha = euler_123_from_dcm(e.dcm_body_from_lvlh)
        if abs(np.cos(alpha[1])) < 0.2:
            continue
        y0 = np.concatenate([alpha, np.zeros(3)])
        j = numerical_jacobian(lambda y: rhs(0.0, y, TRIAXIAL, N, h), y0, [1, 1, 1, N, N, N])
        ev = np.linalg.eigvals(j)
        for lam in e.eigenvalues:
            assert np.min(np.abs(ev - lam)) <= 1e-8 * N
    nominal = equilibria(TRIAXIAL, N, [0.0, 0.0, 0.05]).equilibria
    e0 = next(e for e in nominal if np.allclose(e.dcm_body_from_lvlh, np.eye(3)))
    j = numerical_jacobian(lambda y: rhs(0.0, y, TRIAXIAL, N, np.array([0, 0, 0.05])), np.zeros(6),
                           [1, 1, 1, N, N, N])
    assert scaled_difference(e0.state_matrix, j, N) <= JACOBIAN_TOL


@pytest.mark.parametrize("moments", [[100.0, 100.0, 150.0], [1e-6, 1.0, 1.0], [5.0, 5.0, 5.0]])
def test_a_body_with_two_equal_moments_is_refused(moments):
    with pytest.raises(NotTriaxialError) as e:
        equilibria(moments, N, [0.0, 0.0, 0.01])
    assert isinstance(e.value, InputError)
    assert str(e.value).startswith("the equilibria can be listed only for a triaxial body: expected three distinct")
    assert "continuous families" in str(e.value)


def test_a_nearly_symmetric_body_still_gives_24():
    assert len(equilibria([100.0, 100.1, 150.0], N).equilibria) == 24


@pytest.mark.parametrize("size", [1e3, 1e5, MAX_WHEEL_PARAMETER])
def test_a_very_large_wheel_gives_8_with_the_orbit_normal_along_it(size):
    d = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    r = equilibria(TRIAXIAL, N, size * N * SCALE * d)
    assert len(r.equilibria) == 8 and r.complete
    for e in r.equilibria:
        assert abs(abs(e.dcm_body_from_lvlh[:, 2] @ d) - 1.0) <= 10.0 / size
        assert e.residual <= RESIDUAL_RTOL
        assert not e.singular  # far from any bifurcation: the wheel's size alone does not make it singular


def test_a_wheel_beyond_the_search_range_is_refused():
    with pytest.raises(InputError, match=r"expected \|h\| / \(n max I\) <= 1e\+06, found 2e\+06"):
        equilibria(TRIAXIAL, N, [0.0, 2e6 * N * SCALE, 0.0])


@pytest.mark.parametrize("wheel", [[0.0, 0.0, 0.0], [0.02, -0.03, 0.01], [0.0, 0.0, -0.04], [1.0, 2.0, -0.5]])
def test_every_equilibrium_is_a_rest_point_of_the_full_dynamics(wheel):
    """Independent of the reduced equations F: at each equilibrium, omega = n o, the quaternion RHS of
    the full Euler + kinematics model (any attitude, no Euler-angle chart) vanishes, to 1e-12 of n
    (quaternion rates, 1/s) and of n^2 (omega', rad/s^2), with and without a damper (at rest
    relative to LVLH it applies no torque)."""
    h = np.asarray(wheel)
    for e in equilibria(TRIAXIAL, N, h).equilibria:
        a = e.dcm_body_from_lvlh
        y = np.concatenate([e.quaternion, N * a[:, 2]])
        f = rhs_quaternion(0.0, y, TRIAXIAL, N, h)
        assert np.max(np.abs(f[0:4])) <= 1e-12 * N
        assert np.max(np.abs(f[4:7])) <= 1e-12 * N**2
        fs = rhs_quaternion(0.0, np.concatenate([y, np.zeros(3)]), TRIAXIAL, N, h, spherical_damper(2.0, 0.1))
        assert np.max(np.abs(fs[4:10])) <= 1e-12 * N**2


# --- near a bifurcation: a wheel along z ---------------------------------------------------------------------------

BODY = np.array([100.0, 200.0, 250.0])
N500 = circular_orbit(altitude_m=500e3).mean_motion_rad_s
ISSUE_HZ = (0.22135668561783722 * (1 + 1e-9), 0.664070061440547 * (1 + 1e-9))
"""The wheels of the report (N m s): about 1.5e-8 and 9e-9 (relative) below the pitchforks at
hz = 4 n (Iz - Iy) and 4 n (Iz - Ix), where four tilted equilibria are 0.0101 and 0.0075 deg from the
axis-aligned ones they are about to merge with."""

DISTINCT = 1e-6
"""Two analytic or grid solutions closer than this (direction cosines) are one: 10x the service's merge
radius at condition numbers up to ~1e8, 40x smaller than the closest pair at 1e-9 from a bifurcation."""


def analytic_equilibria(moments, eps_z):
    """Every equilibrium x = (c, o) for a wheel eps = (0, 0, eps_z) (scaled: I / max I, h / (n max I)).

    Derived from F1..3 = o x (I o + eps) - 3 c x I c = 0 with c, o in a principal plane:
      A. o = +-e3, c = +-e1 or +-e2: o x I o = o x eps = c x I c = 0 (8, every wheel).
      B, C. c and o in the x-z (y-z) plane, o = (a, 0, b) ((0, a, b)), c = +-(b, 0, -a): the balance is
         a (4 (m1 - m3) b - eps) = 0 (x-z), a (4 (m3 - m2) b + eps) = 0 (y-z), so
         b = eps / (4 (m1 - m3)) (b = eps / (4 (m2 - m3))): 4 each while |b| < 1.
      D, E. o in the x-z (y-z) plane, c = +-e2 (+-e1): a ((m1 - m3) b - eps) = 0, b = eps / (m1 - m3)
         (a ((m3 - m2) b + eps) = 0, b = eps / (m2 - m3)): 4 each while |b| < 1.
    At |b| = 1 a tilted family meets the axis-aligned pair o = -sign(eps) e3 (a pitchfork: the pair and
    the four merge), so the count drops by 4 at each of |eps| = m3 - m2, m3 - m1, 4 (m3 - m2), 4 (m3 - m1).
    Completeness of the list is checked by the grid + Newton count below."""
    m = np.asarray(moments, dtype=float) / np.max(moments)
    e1, e2, e3 = np.eye(3)
    out = [np.concatenate([sc * c, so * e3]) for c in (e1, e2) for sc in (1, -1) for so in (1, -1)]

    def tilted(b, plane, radial):
        if abs(b) >= 1.0:
            return
        for a in (np.sqrt(1.0 - b * b), -np.sqrt(1.0 - b * b)):
            o = a * plane + b * e3
            c = b * plane - a * e3 if radial is None else radial
            for sc in (1.0, -1.0):
                out.append(np.concatenate([sc * c, o]))

    tilted(eps_z / (4 * (m[0] - m[2])), e1, None)
    tilted(eps_z / (4 * (m[1] - m[2])), e2, None)
    tilted(eps_z / (m[0] - m[2]), e1, e2)
    tilted(eps_z / (m[1] - m[2]), e2, e1)
    return _distinct(out)


def _distinct(xs, tol=DISTINCT):
    out = []
    for x in xs:
        if all(np.max(np.abs(x - y)) > tol for y in out):
            out.append(x)
    return out


def _plane_grid(k=180):
    """Attitudes with c on a principal axis and o on the circle normal to it, or c and o both in a principal
    plane: Newton is equivariant under the sign flips, so it stays on these sets, and the middle root of a
    pitchfork, whose basin in SO(3) is only ~1e-4 wide so close to the bifurcation, is isolated there."""
    th = np.linspace(0.0, 2.0 * np.pi, k, endpoint=False)
    eye = np.eye(3)
    out = []
    for i, j, n in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        o = np.cos(th)[:, None] * eye[i] + np.sin(th)[:, None] * eye[j]
        in_plane = -np.sin(th)[:, None] * eye[i] + np.cos(th)[:, None] * eye[j]
        for sc in (1.0, -1.0):
            out.append(np.concatenate([sc * np.broadcast_to(eye[n], o.shape), o], axis=1))
            out.append(np.concatenate([sc * in_plane, o], axis=1))
    return np.concatenate(out)


def grid_newton_equilibria(moments, eps, starts=3000, seed=7):
    """An independent count: Newton in R^6 from a dense random grid on SO(3) and _plane_grid, to the
    round-off floor (80 iterations: linear convergence at the triple roots of a pitchfork), deduplicated
    at DISTINCT."""
    m = np.asarray(moments, dtype=float) / np.max(moments)
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(starts, 4))
    a = dcm_from_quaternion(q / np.linalg.norm(q, axis=1, keepdims=True))
    x = np.concatenate([np.concatenate([a[:, :, 0], a[:, :, 2]], axis=1), _plane_grid()])
    with np.errstate(all="ignore"):
        for _k in range(80):
            j, f = jacobian(x, m, eps), equations(x, m, eps)
            singular = np.linalg.slogdet(j)[0] == 0.0  # exactly on a multiple root (or a bad start): stay
            j[singular], f[singular] = np.eye(6), 0.0
            step = np.linalg.solve(j, f[..., None])[..., 0]
            x = x - step
        res = np.max(np.abs(equations(x, m, eps)), axis=1)
        ok = (res <= 1e-12) & (np.max(np.abs(step), axis=1) <= 1e-9)
    return _distinct(x[ok])


def _xs(result):
    return [np.concatenate([e.dcm_body_from_lvlh[:, 0], e.dcm_body_from_lvlh[:, 2]]) for e in result.equilibria]


def _same_sets(found, expected, tol=DISTINCT):
    return (len(found) == len(expected)
            and all(min(np.max(np.abs(x - y)) for y in found) <= tol for x in expected))


@pytest.mark.parametrize("hz, count", [(ISSUE_HZ[0], 16), (ISSUE_HZ[1], 12)])
def test_the_reported_wheels_give_the_whole_symmetric_set(hz, count):
    """The report: 15 (11) found, complete, none singular; one of the tilted quadruple missing."""
    r = equilibria(BODY, N500, [0.0, 0.0, hz])
    eps_z = hz / (N500 * BODY[2])
    assert len(r.equilibria) == count and r.complete
    assert _same_sets(_xs(r), analytic_equilibria(BODY, eps_z))
    assert _same_sets(grid_newton_equilibria(BODY, np.array([0.0, 0.0, eps_z])), analytic_equilibria(BODY, eps_z))
    # the quadruple about to merge, and the pair it merges with, are flagged; the others are not
    tilted = [e for e in r.equilibria if 1e-6 < abs(e.dcm_body_from_lvlh[2, 0]) < 1e-3 or
              1e-6 < abs(e.dcm_body_from_lvlh[0, 2]) < 1e-3 or 1e-6 < abs(e.dcm_body_from_lvlh[1, 2]) < 1e-3]
    assert len(tilted) == 4 and all(e.singular for e in tilted)
    assert sum(e.singular for e in r.equilibria) == 6
    if count == 16:
        deg = {tuple(np.round(np.degrees(e.alpha_123_rad), 4)) for e in tilted}
        assert deg == {(180.0, s * 0.0101, z) for s in (1, -1) for z in (90.0, -90.0)}


BIFURCATIONS = {"4n(Iz-Iy)": 4 * (BODY[2] - BODY[1]), "4n(Iz-Ix)": 4 * (BODY[2] - BODY[0]),
                "n(Iz-Ix)": BODY[2] - BODY[0], "n(Iz-Iy)": BODY[2] - BODY[1]}
"""hz / n at the four pitchforks of analytic_equilibria (kg m^2)."""


@pytest.mark.slow
@pytest.mark.parametrize("name", BIFURCATIONS)
@pytest.mark.parametrize("offset", [-1e-6, -1e-9, 0.0, 1e-9, 1e-6])
def test_counts_at_and_beside_each_bifurcation_agree_with_the_analytic_and_grid_counts(name, offset):
    """At 1e-9 (relative) on either side the set is the analytic one and complete; exactly at the
    bifurcation the merging roots are one triple root: reported once, singular, and complete is False
    (three paths end there: the count cannot be closed); the distinct roots agree with the grid count."""
    hz = N500 * BIFURCATIONS[name] * (1.0 + offset)
    eps = np.array([0.0, 0.0, hz / (N500 * BODY[2])])
    r = equilibria(BODY, N500, [0.0, 0.0, hz])
    expected = analytic_equilibria(BODY, eps[2])
    assert _same_sets(_xs(r), expected)
    assert _same_sets(grid_newton_equilibria(BODY, eps), expected)
    if offset == 0.0:
        assert not r.complete
        assert sum(e.singular for e in r.equilibria) == 2
    else:
        assert r.complete


@pytest.mark.slow
@pytest.mark.parametrize("hz", ISSUE_HZ)
@pytest.mark.parametrize("offset", [-1e-12, -1e-10, -3e-9, 0.0, 3e-9, 1e-10, 1e-12])
def test_complete_is_never_claimed_for_a_wrong_set(hz, offset):
    """Closer to a bifurcation than ~1e-10 the roots about to merge are closer than their conditioning
    lets Newton tell apart (1e-5 apart, known to ~ACCURACY * 4e10): the service may merge them, but then
    it must say complete: false and flag them singular."""
    h = hz * (1.0 + offset)
    r = equilibria(BODY, N500, [0.0, 0.0, h])
    expected = analytic_equilibria(BODY, h / (N500 * BODY[2]))
    if r.complete:
        assert _same_sets(_xs(r), expected)
    else:
        assert any(e.singular for e in r.equilibria)
