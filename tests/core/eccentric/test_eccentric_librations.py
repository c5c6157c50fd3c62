"""Every odd periodic pitch libration at one (Kz, e) (core.eccentric.librations), against an independent
shooting with scipy, the first-order forced libration and the Lagrange design of the e = 0.05 dead end."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from core.eccentric import librations as el
from core.eccentric import pitch as ep
from core.errors import InputError

ISSUE_KZ = (200.0 - 100.0) / 250.0
"""Kz = (Iy - Ix) / Iz of the Lagrange design [100, 200, 250] kg m^2: 0.4, just above the resonance 3 Kz = 1."""
ISSUE_E = 0.05

REF_RTOL = 1e-11
"""Tolerance of the independent scipy integrations (rtol, and atol in rad)."""
ROOT_TOL = 1e-8
"""alpha'(0) of a root, ours against scipy's (rad/rad): F = alpha(pi; s) carries scipy's ~1e-11 rad error and
|dF/ds| is of order 1 at a simple root, so s agrees to ~1e-10; 1e-8 leaves room for |dF/ds| down to 1e-2."""
AMPLITUDE_TOL = 1e-7
"""max |alpha| over the orbit (rad): scipy's dense output sampled at 20001 points locates the peak to
(2 pi / 20000)^2 |alpha''| / 2 ~ 1e-7 rad at worst; ours is the integrator's peak search."""
MULTIPLIER_REF_TOL = 1e-6
"""Floquet multipliers, ours against scipy's (dimensionless): two integrations at 1e-13 and 1e-11 over one orbit
of a 2 x 2 transition matrix whose entries are of order 10 at most here."""
SECOND_ORDER_COEFF = 10.0
"""|alpha'(0) - 2 e / (3 Kz - 1)| <= SECOND_ORDER_COEFF e^2 away from resonance: the measured second-order
coefficient is 2.7 to 4.8 for Kz in {-0.5, 0.2, 0.6, 0.9}."""
PERIODIC_TOL = 1e-8
"""One orbit of the found solution integrated by scipy at REF_RTOL comes back to its start within this (rad)."""


def _rhs(nu, y, kz, e):
    k = 1.0 + e * math.cos(nu)
    return [y[1], (2.0 * e * math.sin(nu) * (y[1] + 1.0) - 3.0 * kz * math.sin(y[0]) * math.cos(y[0])) / k]


def _rhs_var(nu, y, kz, e):
    """Pitch plus its 2 x 2 variational matrix, columns (d, d') row-major in y[2:6]."""
    k = 1.0 + e * math.cos(nu)
    f = _rhs(nu, y[:2], kz, e)
    j10, j11 = -3.0 * kz * math.cos(2.0 * y[0]) / k, 2.0 * e * math.sin(nu) / k
    x = np.reshape(y[2:], (2, 2))
    dx = np.array([x[1], j10 * x[0] + j11 * x[1]])
    return np.concatenate([f, dx.ravel()])


def _alpha_pi(s, kz, e):
    sol = solve_ivp(_rhs, (0.0, math.pi), [0.0, s], method="DOP853", rtol=REF_RTOL, atol=REF_RTOL, args=(kz, e))
    return float(sol.y[0, -1])


def _reference(kz, e, lo, hi, points):
    """Independent search: scipy shots over a fine grid of s, Brent on every sign change; per root the amplitude
    (dense output) and the multipliers (variational equation over one orbit). Librations (|alpha| < pi/2) only."""
    s = np.linspace(lo, hi, points)
    f = np.array([_alpha_pi(x, kz, e) for x in s])
    roots = [brentq(_alpha_pi, a, b, args=(kz, e), xtol=1e-14)
             for a, b, fa, fb in zip(s[:-1], s[1:], f[:-1], f[1:], strict=True) if fa * fb < 0.0]
    out = []
    for r in roots:
        sol = solve_ivp(_rhs_var, (0.0, 2.0 * math.pi), [0.0, r, 1.0, 0.0, 0.0, 1.0], method="DOP853",
                        rtol=REF_RTOL, atol=REF_RTOL, args=(kz, e), dense_output=True)
        amp = float(np.max(np.abs(sol.sol(np.linspace(0.0, 2.0 * math.pi, 20001))[0])))
        if amp < 0.5 * math.pi:
            out.append((r, amp, np.sort_complex(np.linalg.eigvals(sol.y[2:, -1].reshape(2, 2)))))
    return out


@pytest.mark.slow
@pytest.mark.parametrize("kz, e", [(ISSUE_KZ, ISSUE_E), (0.6, 0.05), (0.9, 0.3)])
def test_every_libration_matches_an_independent_scipy_shooting(kz, e):
    found = el.odd_librations(kz, e)
    lo, hi = found.slope_range
    ref = _reference(kz, e, lo, hi, 601)
    assert len(found.librations) == len(ref) >= 1
    for lib, (r, amp, mult) in zip(found.librations, ref, strict=True):
        assert lib.alpha_dot0 == pytest.approx(r, abs=ROOT_TOL)
        assert lib.amplitude_rad == pytest.approx(amp, abs=AMPLITUDE_TOL)
        np.testing.assert_allclose(np.sort_complex(lib.multipliers), mult, atol=MULTIPLIER_REF_TOL)
        assert lib.stable == bool(np.all(np.abs(np.abs(mult) - 1.0) <= ep.MULTIPLIER_TOL))


@pytest.mark.parametrize("kz", [-0.5, 0.2, 0.6, 0.9])
@pytest.mark.parametrize("e", [1e-3, 4e-3])
def test_small_e_continued_branch_is_the_first_order_forced_libration_and_flagged(kz, e):
    found = el.odd_librations(kz, e)
    flagged = [lib for lib in found.librations if lib.continued_from_circular]
    assert found.continued_found and len(flagged) == 1 and found.continued is flagged[0]
    s = flagged[0].alpha_dot0
    assert abs(s - 2.0 * e / (3.0 * kz - 1.0)) <= SECOND_ORDER_COEFF * e * e
    assert s == pytest.approx(ep.periodic_pitch(kz, e).alpha_dot0, abs=el.SAME_ROOT_TOL)
    assert flagged[0].amplitude_rad == pytest.approx(2.0 * e / abs(3.0 * kz - 1.0), abs=SECOND_ORDER_COEFF * e * e)


def test_issue_design_has_a_libration_with_a_verdict_and_no_continued_branch():
    found = el.odd_librations(ISSUE_KZ, ISSUE_E)
    assert not ep.periodic_pitch(ISSUE_KZ, ISSUE_E).found  # the dead end: the continued branch is past its fold
    assert not found.continued_found and found.continued is None
    assert len(found.librations) >= 1
    assert not any(lib.continued_from_circular for lib in found.librations)
    for lib in found.librations:
        assert isinstance(lib.stable, bool)
        assert lib.stable == ep.on_unit_circle(lib.multipliers)
        assert abs(np.prod(lib.multipliers) - 1.0) <= 1e-9  # Liouville: det of the monodromy is 1
        sol = solve_ivp(_rhs, (0.0, 2.0 * math.pi), [0.0, lib.alpha_dot0], method="DOP853", rtol=REF_RTOL,
                        atol=REF_RTOL, args=(ISSUE_KZ, ISSUE_E))
        assert abs(sol.y[0, -1]) <= PERIODIC_TOL and abs(sol.y[1, -1] - lib.alpha_dot0) <= PERIODIC_TOL
        assert lib.periodicity_error_rad <= PERIODIC_TOL
    text = found.summary()
    assert text.startswith(f"{len(found.librations)} odd periodic libration")
    assert "does not reach e = 0.05 (past its fold): the libration above is another branch." in text
    assert "stable of amplitude 44.3 deg" in text


def test_no_root_outside_the_proven_range():
    """The bound from the angular momentum: a scan four widths beyond each end finds no sign change of alpha(pi)."""
    for kz, e in [(ISSUE_KZ, ISSUE_E), (0.9, 0.3), (-0.8, 0.1), (1.0, 0.0)]:
        lo, hi = el.slope_range(kz, e)
        w = hi - lo
        p = np.array([kz, e, 0.0, 0.0])
        for a, b in [(lo - 4.0 * w, lo), (hi, hi + 4.0 * w)]:
            f = np.array([ep._residual(p, s, ep.RTOL)[1] for s in np.linspace(a, b, 400)])
            assert np.all(np.sign(f) == np.sign(f[0])), (kz, e, a, b)


def test_a_pair_of_roots_inside_one_scan_cell_near_the_fold_is_found():
    """Just below the fold of the continued branch (Kz = 0.4, e_fold ~ 0.02246) the continued and the unstable
    libration are 0.004 rad/rad apart, a sixth of a scan cell: the extremum of alpha(pi; s) separates them."""
    found = el.odd_librations(ISSUE_KZ, 0.022463 - 1e-6)
    assert [lib.continued_from_circular for lib in found.librations] == [False, True, False]
    near = found.librations[1:]
    assert near[1].alpha_dot0 - near[0].alpha_dot0 < 0.25 * (found.slope_range[1] - found.slope_range[0]) / 160
    assert near[0].stable and not near[1].stable


def test_circular_orbit_and_zero_kz():
    circular = el.odd_librations(0.4, 0.0)  # the nominal attitude and the free oscillation of period 2 pi, +-
    assert [round(lib.alpha_dot0, 6) for lib in circular.librations] == [-0.611464, 0.0, 0.611464]
    assert circular.continued.alpha_dot0 == 0.0
    zero = el.odd_librations(0.0, 0.05)  # no torque: h = k^2 (1 + alpha') constant, one solution
    (lib,) = zero.librations
    assert lib.alpha_dot0 == pytest.approx((1.0 - 0.05**2) ** 1.5 / 1.05**2 - 1.0, abs=ROOT_TOL)
    assert lib.neutral


def test_cost_is_bounded_and_counted():
    found = el.odd_librations(ISSUE_KZ, ISSUE_E)
    assert found.scan_points == el.SCAN_POINTS
    assert el.SCAN_POINTS <= found.half_orbit_integrations <= 300
    assert found.orbit_integrations == len(found.librations) + found.rotations_count


def test_none_in_range_is_said_and_inputs_are_checked():
    text = el.odd_librations(0.5, 0.6).summary()
    assert text.startswith("No odd periodic librations at Kz = 0.5, e = 0.6 with alpha_z'(0) in [")
    with pytest.raises(InputError, match="scan_points must be at least 3, found 2"):
        el.odd_librations(0.4, 0.05, scan_points=2)
    with pytest.raises(InputError, match="expected Kz = 0.4, e = 0.05"):
        el.odd_librations(0.4, 0.05, continued=ep.periodic_pitch(0.5, 0.05))


def test_at_the_resonance_the_summary_says_no_branch_starts():
    found = el.odd_librations(1.0 / 3.0, 0.05)
    assert found.resonant and not found.continued_found
    assert "(at the resonance 3 Kz = 1 no branch starts)" in found.summary()
    assert not el.odd_librations(ISSUE_KZ, ISSUE_E).resonant  # a fold, not the resonance
