"""Periodic pitch libration on an eccentric orbit (core.eccentric.pitch): the solution, its Floquet
multipliers and the Kz-e chart, against first-order theory and independent integrations.

Reference results used here (derived in the test docstrings, not taken from the code under test):

* Forced libration (PHYSICS.md): alpha = 2 e sin nu / (3 Kz - 1) to first order in e.
* Circular orbit: pitch multipliers exp(+-i 2 pi sqrt(3 Kz)); roll-yaw multipliers the eigenvalues
  of expm(2 pi A) with A = core.linear.rigid_body.state_matrix in units of n (one orbit is tau = 2 pi).
* Fold of the branch near 3 Kz = 1 (the no-solution region): harmonic balance on
  alpha'' + 3 Kz (alpha - 2/3 alpha^3) = 2 e sin nu with alpha = A sin nu gives
  (3 Kz - 1) A - 3/2 Kz A^3 = 2 e, whose fold is at A_f = sqrt(2 (3 Kz - 1) / (9 Kz)),
  e_f = A_f (3 Kz - 1) / 3 (the Duffing resonance of a softening pendulum).
* The tongue at sqrt(3 Kz) = 1/2 (Kz = 1/12): d = exp(-e cos nu) y turns the variational equation
  into Mathieu's y'' + (3 Kz + e (1 - 3 Kz) cos nu) y = 0 to first order in e, whose first tongue is
  3 Kz = 1/4 +- (3/4) e / 2: Kz = 1/12 +- e / 8.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from core.body.inertia import moments_from_k
from core.eccentric import chart as ec
from core.eccentric import pitch as ep
from core.errors import InputError
from core.linear.rigid_body import state_matrix as circular_state_matrix
from core.orbit import eccentric_orbit, true_anomaly_at, true_anomaly_rate
from core.simulation.nonlinear import simulate_nonlinear

KZ = 0.5
"""A pitch-stable design away from the resonances (3 Kz = 1.5)."""
PERIODIC_RAD = 1e-10
"""The issue's periodicity target: one orbit from the initial state returns within 1e-10 rad."""
REFERENCE_RTOL = 1e-13
"""solve_ivp DOP853 tolerance of the independent pitch integrations (error ~1e-12 rad per orbit)."""
LIOUVILLE = 1e-11
"""det of a 2x2 or 6x6 transition matrix over <= one orbit at rtol 1e-13: ~1e-12 observed."""


@pytest.fixture(scope="module", autouse=True)
def _compiled():
    ec.warm_up()


def _pitch_rhs(kz, e):
    def f(nu, y):
        k = 1.0 + e * math.cos(nu)
        return [y[1], (2.0 * e * math.sin(nu) * (y[1] + 1.0) - 3.0 * kz * math.sin(y[0]) * math.cos(y[0])) / k]

    return f


# ---------------------------------------------------------------- small e: first-order theory


def test_small_e_amplitude_tends_to_the_forced_libration_with_error_shrinking_like_e():
    """|amplitude - 2e/|3Kz-1|| / (2e/|3Kz-1|) <= e and shrinks at least like e (it is ~e^2:
    the second harmonic vanishes at the peak of sin nu)."""
    for kz in (0.5, 0.2, -0.2, 0.9):
        errors = []
        for e in (1e-2, 1e-3, 1e-4):
            r = ep.periodic_pitch(kz, e)
            assert r.found
            first_order = 2.0 * e / abs(3.0 * kz - 1.0)
            errors.append(abs(r.amplitude_rad - first_order) / first_order)
        assert errors[0] <= 1e-2, (kz, errors)
        assert errors[1] <= 1.5 * errors[0] / 10.0 and errors[2] <= 1.5 * errors[1] / 10.0, (kz, errors)


def test_small_e_sign_of_the_libration_follows_3kz_minus_1():
    """alpha'(0) = 2 e / (3 Kz - 1) (1 + O(e)): in phase above the resonance, opposite below
    (relative error within 3 e; ~1.2 e observed)."""
    assert ep.periodic_pitch(0.5, 1e-3).alpha_dot0 == pytest.approx(2e-3 / 0.5, rel=3e-3)
    assert ep.periodic_pitch(0.2, 1e-3).alpha_dot0 == pytest.approx(2e-3 / -0.4, rel=3e-3)


def test_multipliers_tend_to_the_circular_orbit_values():
    """|lambda - exp(+-i 2 pi sqrt(3 Kz))| = O(e): within 20 e here, and exact at e = 0 (1e-11)."""
    for kz in (0.5, 0.2, 0.9):
        exact = np.exp(np.array([-1j, 1j]) * 2.0 * math.pi * math.sqrt(3.0 * kz))
        exact = exact[np.argsort(exact.imag)]
        for e in (0.0, 1e-3, 1e-2):
            m = ep.periodic_pitch(kz, e).multipliers_pitch
            m = m[np.argsort(m.imag)]
            assert np.max(np.abs(m - exact)) <= max(20.0 * e, 1e-11), (kz, e, m, exact)


def test_boundaries_are_called_neutral():
    """Kz = 0 on the circular orbit (no pitch stiffness: double multiplier 1) and Kz = 1/12 (sqrt(3 Kz) =
    1/2: double multiplier -1) are boundaries; Kz = 0.5 is not."""
    assert ep.periodic_pitch(0.0, 0.0).pitch_neutral
    assert ep.periodic_pitch(1.0 / 12.0, 0.0).pitch_neutral
    assert not ep.periodic_pitch(0.5, 0.0).pitch_neutral
    assert not ep.periodic_pitch(0.5, 0.05).pitch_neutral


def test_negative_kz_is_pitch_unstable_with_real_multipliers():
    r = ep.periodic_pitch(-0.2, 0.0)
    big = math.exp(2.0 * math.pi * math.sqrt(0.6))
    assert r.found and not r.stable_pitch
    np.testing.assert_allclose(np.sort(r.multipliers_pitch.real), [1.0 / big, big], rtol=1e-10)


# ---------------------------------------------------------------- periodicity, Liouville


@pytest.mark.parametrize("kz, e", [(0.5, 0.05), (0.2, 0.1), (0.9, 0.2), (0.6, 0.12)])
def test_the_solution_is_periodic_by_an_independent_integration(kz, e):
    r = ep.periodic_pitch(kz, e)
    assert r.found and r.stable_pitch
    sol = solve_ivp(_pitch_rhs(kz, e), (0.0, 2.0 * math.pi), [0.0, r.alpha_dot0], method="DOP853",
                    rtol=REFERENCE_RTOL, atol=REFERENCE_RTOL, dense_output=True)
    end = sol.y[:, -1]
    assert abs(end[0]) <= PERIODIC_RAD and abs(end[1] - r.alpha_dot0) <= PERIODIC_RAD
    assert r.periodicity_error_rad <= PERIODIC_RAD
    grid = np.linspace(0.0, 2.0 * math.pi, 20001)
    assert r.amplitude_rad == pytest.approx(np.max(np.abs(sol.sol(grid)[0])), rel=1e-7)
    al, _ = ep.pitch_solution(kz, e, r.alpha_dot0, grid)
    np.testing.assert_allclose(al, sol.sol(grid)[0], rtol=0, atol=1e-11)


def test_nonlinear_simulation_started_on_the_solution_stays_on_it_for_10_orbits():
    """The full rigid-body simulator (core.simulation.nonlinear, time as variable, quaternions) follows the
    periodic solution: |alpha_z - alpha_periodic(nu)| <= 1e-9 rad over 10 orbits (DOP853 at its default
    3e-13 gives ~2e-11), roll and yaw stay 0."""
    moments = np.array([100.0, 300.0, 350.0])  # Kz = 4/7, Lagrange region
    e = 0.05
    orbit = eccentric_orbit(eccentricity=e, perigee_altitude_m=500e3)
    r = ep.periodic_pitch_for_moments(moments, e, three_axis=True)
    assert r.stable
    t = np.linspace(0.0, 10.0 * orbit.period_s, 2001)
    h = simulate_nonlinear(moments, orbit, [0.0, 0.0, 0.0], [0.0, 0.0, r.alpha_dot0 * true_anomaly_rate(orbit, 0.0)], t)
    assert h.success
    # nu at the samples from the integrator's own LVLH rate: alpha_dot_z = nu_t (alpha' ), so use Kepler
    nu = true_anomaly_at(orbit, t)
    worst = 0.0
    for k in range(10):
        sel = (nu >= 2 * math.pi * k) & (nu < 2 * math.pi * (k + 1))
        al, _ = ep.pitch_solution(r.kz, e, r.alpha_dot0, nu[sel] - 2 * math.pi * k)
        worst = max(worst, float(np.max(np.abs(h.alpha_rad[sel, 2] - al))))
    assert worst <= 1e-9
    assert np.max(np.abs(h.alpha_rad[:, :2])) == 0.0


@pytest.mark.parametrize("rows, m_dof", [(2, 1), (6, 3)])
def test_liouville_product_of_multipliers_and_transition_determinant(rows, m_dof):
    """det Phi(nu) = exp(int_0^nu tr A) = ((1 + e) / (1 + e cos nu))^(2 m) (tr A = 2 m e sin nu / k),
    checked at partial orbits, and the product of the multipliers over one orbit is exactly 1."""
    kz, e, kx = 0.9, 0.3, 0.4  # on the branch, pitch-unstable (the upper tongue)
    ky = float(ec.ky_from_kz_kx(kz, kx))
    r = ep.periodic_pitch(kz, e, three_axis=(kx, ky))
    p = np.array([kz, e, kx, ky])
    for nu1 in (1.0, 2.5, 4.0, 2 * math.pi):
        y = np.zeros(2 + rows * rows)
        y[1] = r.alpha_dot0
        y[2:] = np.eye(rows).ravel()
        status, _, _ = ep.integrate(rows, p, y, 0.0, nu1, ep.RTOL, ep.MAX_STEPS)
        assert status == ep.STATUS_OK
        wronskian = ((1.0 + e) / (1.0 + e * math.cos(nu1))) ** (2 * m_dof)
        assert np.linalg.det(y[2:].reshape(rows, rows)) == pytest.approx(wronskian, rel=LIOUVILLE)
    assert np.prod(r.multipliers_pitch).real == pytest.approx(1.0, abs=LIOUVILLE)
    assert np.prod(r.multipliers_roll_yaw).real == pytest.approx(1.0, abs=1e-9)


def test_unstable_point_grows_in_a_nonlinear_simulation_by_its_largest_multiplier():
    """Inside the tongue at Kz = 1/12 (e = 0.05, multiplier ~ -1.13, period doubling), a 1e-7
    perturbation along the unstable eigenvector, simulated by core.simulation.nonlinear, grows by |lambda| per
    orbit: the growth over 20 orbits matches |lambda|^20 within 1 %, and it alternates in sign."""
    kz, e, kx = 1.0 / 12.0, 0.05, 0.5
    ky = float(ec.ky_from_kz_kx(kz, kx))
    r = ep.periodic_pitch(kz, e)
    assert r.found and not r.stable_pitch
    w, v = np.linalg.eig(r.monodromy_pitch)
    i = int(np.argmax(np.abs(w)))
    lam, vec = float(w[i].real), np.real(v[:, i])
    assert lam < -1.05
    x0 = 1e-7 * vec / np.linalg.norm(vec)
    ix, iy, iz = (float(np.asarray(x)) for x in moments_from_k(kx, ky))
    orbit = eccentric_orbit(eccentricity=e, perigee_altitude_m=500e3)
    rate0 = float(true_anomaly_rate(orbit, 0.0))
    t = orbit.period_s * np.arange(21.0)
    h = simulate_nonlinear([ix, iy, iz], orbit, [0.0, 0.0, x0[0]], [0.0, 0.0, (r.alpha_dot0 + x0[1]) * rate0], t)
    assert h.success
    dev = np.stack([h.alpha_rad[:, 2], h.alpha_dot_rad_s[:, 2] / rate0 - r.alpha_dot0], axis=-1)
    growth = np.linalg.norm(dev[20]) / np.linalg.norm(dev[0])
    assert growth == pytest.approx(abs(lam) ** 20, rel=1e-2)
    assert np.all(np.sign(dev[1:, 0] * dev[:-1, 0]) < 0)


# ---------------------------------------------------------------- three-axis


def test_three_axis_at_zero_eccentricity_is_the_circular_linear_model():
    """Roll-yaw multipliers = eigenvalues of expm(2 pi A_circular) (A in units of n); A(nu) at
    e = 0, alpha = 0 equals core.linear.rigid_body.state_matrix with n = 1."""
    from core.eccentric.linear import state_matrix

    kz, kx = 0.5, 0.3
    ky = float(ec.ky_from_kz_kx(kz, kx))
    moments = np.array([float(np.asarray(x)) for x in moments_from_k(kx, ky)])
    a = circular_state_matrix(moments, 1.0)
    np.testing.assert_allclose(state_matrix(kx, ky, kz, 0.0, 1.3, 0.0, 0.0), a, rtol=0, atol=1e-14)
    r = ep.periodic_pitch(kz, 0.0, three_axis=(kx, ky))
    expected = np.linalg.eigvals(expm(2 * math.pi * a)[np.ix_(ep.ROLL_YAW_INDEX, ep.ROLL_YAW_INDEX)])
    np.testing.assert_allclose(ep.sort_multipliers(expected), r.multipliers_roll_yaw, atol=1e-10)
    assert r.stable and r.loses_stability is None


def test_three_axis_says_which_motion_loses_stability():
    """Kz = 0.6: with Kx = 0.3 (Ky = 0.76, stable on the circular orbit) roll-yaw loses stability at
    e = 0.05 while pitch stays stable; with Kx = 0.6 both stay stable; inside the pitch tongue
    (Kz = 1/12, e = 0.05) pitch is unstable."""
    def solve(kz, e, kx):
        return ep.periodic_pitch(kz, e, three_axis=(kx, float(ec.ky_from_kz_kx(kz, kx))))

    assert solve(0.6, 0.0, 0.3).stable
    r = solve(0.6, 0.05, 0.3)
    assert r.stable_pitch and not r.stable_roll_yaw and r.loses_stability == "roll_yaw"
    assert solve(0.6, 0.05, 0.6).stable
    r = solve(1.0 / 12.0, 0.05, 0.6)
    assert not r.stable_pitch and r.loses_stability in ("pitch", "both")


# ---------------------------------------------------------------- the chart


def _harmonic_balance_fold(kz):
    d = 3.0 * kz - 1.0
    return math.sqrt(2.0 * d / (9.0 * kz)) * d / 3.0


def test_chart_resonance_at_3kz_equal_1():
    """At Kz = 1/3 no branch starts; just below, the libration 2 e / |3 Kz - 1| (within 1 %: the
    softening shortens it by ~0.5 % at this amplitude) exists; just above it exists for e below the fold
    and not above."""
    assert not ep.periodic_pitch(1.0 / 3.0, 1e-4).found
    below = ep.periodic_pitch(1.0 / 3.0 - 0.01, 1e-4)
    assert below.found and below.amplitude_rad == pytest.approx(2e-4 / 0.03, rel=0.01)
    ef = _harmonic_balance_fold(1.0 / 3.0 + 0.01)
    assert ep.periodic_pitch(1.0 / 3.0 + 0.01, 0.5 * ef).found
    assert not ep.periodic_pitch(1.0 / 3.0 + 0.01, 1.5 * ef).found


@pytest.mark.parametrize("kz", [0.35, 0.4, 0.5])
def test_chart_no_solution_region_starts_at_the_duffing_fold(kz):
    """Points at 0.95 and 1.05 times the harmonic-balance fold e_f(Kz): found below, not above
    (the computed fold is within 0.3 % at Kz = 0.35 and 2.3 % at 0.5 of e_f)."""
    ef = _harmonic_balance_fold(kz)
    c = ec.stability_chart([kz], [0.95 * ef, 1.05 * ef])
    assert c.found[:, 0].tolist() == [True, False]
    assert math.isnan(c.amplitude_rad[1, 0])


@pytest.mark.parametrize("e", [0.01, 0.02])
def test_chart_unstable_tongue_at_kz_one_twelfth_opens_like_mathieu(e):
    """Boundaries Kz = 1/12 +- e/8 (+ O(e^2)): points at 0.6 and 1.4 times e/8 from the centre on
    each side are unstable inside, stable outside; found everywhere."""
    half = e / 8.0
    kzs = 1.0 / 12.0 + half * np.array([-1.4, -0.6, 0.6, 1.4])
    c = ec.stability_chart(kzs, [e])
    assert c.found.all()
    assert c.stable_pitch[0].tolist() == [True, False, False, True]
    assert np.all(c.max_multiplier_pitch[0, 1:3] > 1.0 + ep.MULTIPLIER_TOL)


def test_chart_upper_tongue_bends_to_larger_kz_with_e():
    """The tongue from sqrt(3 Kz) = 3/2 is third order in e (closed at small e) and moves to larger
    Kz as the libration grows: at e = 0.2 it lies about Kz = 0.81-0.83 (computed), stable at 0.80
    and 0.84; at e = 0.02 the whole band 0.6-0.95 is stable."""
    c = ec.stability_chart([0.80, 0.815, 0.84], [0.2])
    assert c.stable_pitch[0].tolist() == [True, False, True]
    c = ec.stability_chart(np.linspace(0.6, 0.95, 36), [0.02])
    assert c.stable_pitch.all()


def test_chart_grid_matches_single_solves_and_keeps_input_order():
    kz = [0.5, 0.2, 0.9]
    es = [0.1, 0.0, 0.05]
    c = ec.stability_chart(kz, es)
    assert c.found.shape == (3, 3)
    for i, e in enumerate(es):
        for j, k in enumerate(kz):
            r = ep.periodic_pitch(k, e)
            assert c.found[i, j] == r.found
            assert c.amplitude_rad[i, j] == pytest.approx(r.amplitude_rad, rel=1e-9, abs=1e-15, nan_ok=True)
    assert np.all(c.amplitude_rad[1] == 0.0)


def test_chart_three_axis_columns_match_single_solves():
    """A shared Ky: each column's Kx = (Ky - Kz) / (1 - Ky Kz) (inside [-1, 1] for |Ky|, |Kz| <= 1)."""
    kzs, ky = [0.2, 0.6, 0.9], 0.9
    c = ec.stability_chart(kzs, [0.05], three_axis_ky=ky)
    for j, kz in enumerate(kzs):
        kx = (ky - kz) / (1.0 - ky * kz)
        assert c.kx[j] == pytest.approx(kx, rel=1e-14)
        r = ep.periodic_pitch(kz, 0.05, three_axis=(kx, ky))
        assert c.stable_roll_yaw[0, j] == r.stable_roll_yaw
        assert c.max_multiplier_roll_yaw[0, j] == pytest.approx(np.max(np.abs(r.multipliers_roll_yaw)), rel=1e-9)


def test_inputs_are_checked_with_plain_messages():
    with pytest.raises(InputError, match=r"kz must be in \[-1, 1\] \(a physical inertia ratio\), found 1.5"):
        ep.periodic_pitch(1.5, 0.1)
    with pytest.raises(InputError, match=r"eccentricity must be in \[0, 1\), found 1"):
        ep.periodic_pitch(0.5, 1.0)
    with pytest.raises(InputError, match="give three_axis_kx or three_axis_ky, not both"):
        ec.stability_chart([0.5], [0.1], three_axis_kx=0.1, three_axis_ky=0.2)


@settings(max_examples=40, deadline=None, derandomize=True)
@given(kz=st.floats(-1.0, 1.0), e=st.floats(0.0, 0.6))
def test_invariants_of_any_found_solution(kz, e):
    """Wherever the branch is found: det of the pitch monodromy = 1 (Liouville; relative to the size of
    the matrix, which reaches exp(2 pi sqrt 3) ~ 5e4 at Kz = -1), the solution is odd about perigee
    (alpha(2 pi - nu) = -alpha(nu)), and no sample exceeds the amplitude."""
    r = ep.periodic_pitch(kz, e)
    if not r.found:
        return
    size = float(np.max(np.abs(r.monodromy_pitch)))
    assert abs(np.linalg.det(r.monodromy_pitch) - 1.0) <= 1e-12 * size**2 + 1e-11
    nu = np.linspace(0.0, 2 * math.pi, 65)
    al, _ = ep.pitch_solution(kz, e, r.alpha_dot0, nu)
    tol = 1e-12 * max(1.0, size)
    np.testing.assert_allclose(al[::-1], -al, atol=tol)
    assert np.max(np.abs(al)) <= r.amplitude_rad * (1 + 1e-12) + tol


PINNED_BRANCH = {
    (0.5, 0.1): (False, 16262, None, None),
    (0.9, 0.05): (True, 300, "0x1.ae9b077f89f7bp-5", "-0x1.069d33d7b74bdp+0"),
    (0.2, 0.02): (True, 204, "-0x1.8facc9b579c58p-4", "-0x1.03b8ee3f41e95p+0"),
    (0.6, 0.02): (True, 168, "0x1.8fe2eafc59ae1p-5", "-0x1.015592db189c3p+0"),
}
"""(found, step attempts, alpha'(0), monodromy[0, 0]) as float.hex, three-axis (Kx, Ky) = (0.3, 0.4), computed
by the eccentric module's own DOP853 loop before it ran on core.integrators.loop: the shared loop's KIND_PITCH
policy must reproduce every step, so the figures are equal to the last bit (no tolerance)."""
PINNED_SOLUTION = ["0x0.0p+0", "0x1.e9a7fa4d30bd2p-3", "-0x1.577cbc13de827p-2", "0x1.ff48402490818p-3",
                   "0x1.8d18a0780c912p-3"]
"""alpha(nu) of pitch_solution(0.5, 0.1, 0.05, nu = 0, 2.5, ..., 10), by the same former loop."""


@pytest.mark.parametrize(("kz", "e"), sorted(PINNED_BRANCH))
def test_the_shared_loop_takes_the_former_loops_steps(kz, e):
    found, steps, s0, m00 = PINNED_BRANCH[(kz, e)]
    r = ep.periodic_pitch(kz, e, (0.3, 0.4))
    assert (r.found, r.integrator_steps) == (found, steps)
    if found:
        assert (float(r.alpha_dot0).hex(), float(r.monodromy[0, 0]).hex()) == (s0, m00)


def test_the_shared_loop_gives_the_former_pitch_solution():
    alpha, _ = ep.pitch_solution(0.5, 0.1, 0.05, np.linspace(0.0, 10.0, 5))
    assert [float(a).hex() for a in alpha] == PINNED_SOLUTION
