"""core.gyrostat.model: the linear model with a pitch wheel and dampers, against its nonlinear RHS."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from core.body.inertia import k_parameters
from core.errors import InputError
from core.gyrostat.model import (
    EIGEN_TOL,
    SETTLING_FACTOR,
    DamperError,
    RateDamper,
    WheelNotAlongPitchError,
    gyrostat_condition_values,
    gyrostat_conditions,
    gyrostat_linear_model,
    gyrostat_mode_codes,
    gyrostat_state_matrix,
    rate_damper,
    spherical_damper,
    wheel_parameter,
)
from core.linear.rigid_body import analytic_eigenvalues, state_matrix
from core.stability.classification import classify, condition_values, kz_from_kx_ky, mode_codes
from tests.reference.gyrostat import rhs

N = 1.1e-3  # rad/s, ~500 km altitude
LAGRANGE = np.array([100.0, 120.0, 150.0])  # Iz > Iy > Ix: Kx = 0.3, Ky = 0.417
DEBRA_DELP = np.array([100.0, 120.0, 60.0])  # Iy > Ix > Iz

JACOBIAN_TOL = 1e-10
"""The issue's bound for state matrix vs numerical Jacobian, in units of n and n^2. The
Richardson-extrapolated central difference below (step 1e-3 in alpha and alpha'/n) has
truncation error ~h^4 = 1e-12 and rounding ~eps / h ~ 2e-13: both well inside."""


def numerical_jacobian(f, y0, scale, h=1e-3):
    """Jacobian by Richardson-extrapolated central differences in the scaled state y / scale."""
    k = len(y0)
    j = np.zeros((k, k))
    for i in range(k):
        e = np.zeros(k)
        e[i] = scale[i]
        d1 = (f(y0 + h * e) - f(y0 - h * e)) / (2.0 * h)
        d2 = (f(y0 + 2.0 * h * e) - f(y0 - 2.0 * h * e)) / (4.0 * h)
        j[:, i] = (4.0 * d1 - d2) / 3.0 / scale[i]
    return j


def scaled_difference(a, j, n):
    """max |S^-1 (A - J) S| / n with S = diag(1 for angles, n for rates): entries in units of n and n^2."""
    scale = np.ones(a.shape[0])
    scale[3:] = n
    s = np.diag(scale)
    return float(np.max(np.abs(np.linalg.inv(s) @ (a - j) @ s))) / n


CASES = [
    ("no wheel, no damper", LAGRANGE, [0.0, 0.0, 0.0], None),
    ("pitch wheel", LAGRANGE, [0.0, 0.0, 0.08], None),
    ("negative pitch wheel, DeBra-Delp", DEBRA_DELP, [0.0, 0.0, -0.02], None),
    ("rate damper", LAGRANGE, [0.0, 0.0, 0.0], RateDamper((0.01, 0.02, 0.03))),
    ("wheel and rate damper", DEBRA_DELP, [0.0, 0.0, 0.05], RateDamper((0.2, 0.0, 0.1))),
    ("spherical damper", LAGRANGE, [0.0, 0.0, 0.0], spherical_damper(2.0, 0.004)),
    ("wheel and spherical damper", DEBRA_DELP, [0.0, 0.0, -0.03], spherical_damper(5.0, 0.5)),
]


@pytest.mark.parametrize("name, moments, wheel, damper", CASES, ids=[c[0] for c in CASES])
def test_state_matrix_is_the_jacobian_of_the_nonlinear_rhs(name, moments, wheel, damper):
    a = gyrostat_state_matrix(moments, N, wheel, damper)
    h = np.asarray(wheel)
    y0 = np.zeros(a.shape[0])
    scale = np.ones(a.shape[0])
    scale[3:] = N
    j = numerical_jacobian(lambda y: rhs(0.0, y, moments, N, h, damper), y0, scale)
    assert a.shape == (9, 9) if damper is not None and damper.kind == "spherical" else (6, 6)
    assert scaled_difference(a, j, N) <= JACOBIAN_TOL


def test_nominal_attitude_is_an_equilibrium_of_the_rhs():
    for _, moments, wheel, damper in CASES:
        y0 = np.zeros(9 if damper is not None and damper.kind == "spherical" else 6)
        np.testing.assert_array_equal(rhs(0.0, y0, moments, N, np.asarray(wheel), damper), 0.0)


def test_check_can_fail_a_wrong_wheel_sign_is_caught():
    """The Jacobian comparison detects a sign error in the wheel terms (it is able to fail)."""
    wheel = np.array([0.0, 0.0, 0.08])
    a = gyrostat_state_matrix(LAGRANGE, N, -wheel)
    j = numerical_jacobian(lambda y: rhs(0.0, y, LAGRANGE, N, wheel), np.zeros(6), [1, 1, 1, N, N, N])
    assert scaled_difference(a, j, N) > 1e-3


@pytest.mark.parametrize("moments", [LAGRANGE, DEBRA_DELP, np.array([3.0, 2.0, 4.5])])
def test_no_wheel_no_damper_is_todays_state_matrix_bit_for_bit(moments):
    a = gyrostat_state_matrix(moments, N)
    assert np.array_equal(a, state_matrix(moments, N))
    assert np.array_equal(gyrostat_state_matrix(moments, N, [0.0, 0.0, 0.0], None), a)


def test_no_wheel_no_damper_eigenvalues_and_verdict_match_todays():
    """Eigenvalues from numpy's eig of the 6x6 vs the analytic roots (core.linear.rigid_body), 1e-10 n."""
    r = gyrostat_linear_model(LAGRANGE, N)
    kx, ky, kz = k_parameters(*LAGRANGE)
    np.testing.assert_allclose(r.eigenvalues, analytic_eigenvalues(kx, ky, kz, N), rtol=0, atol=1e-10 * N)
    assert r.verdict == classify(kx, ky, kz).verdict == "stable"
    assert not r.asymptotically_stable and r.settling_time_s is None
    c = r.conditions
    assert c.roll_yaw_product == pytest.approx(4 * kx * ky, rel=1e-14)
    assert c.roll_yaw_sum == pytest.approx(1 + 3 * ky + kx * ky, rel=1e-14)


@pytest.mark.parametrize("hz", [-0.2, -0.05, -0.01, 0.01, 0.05, 0.3])
@pytest.mark.parametrize("moments", [LAGRANGE, DEBRA_DELP, np.array([150.0, 120.0, 100.0])])
def test_gyrostat_quartic_roots_are_the_eigenvalues(moments, hz):
    """x^2 + (1 + 3Ky + AB) x + A (B + 3Ky) = 0 (GyrostatConditions) vs numpy's eig of the 6x6."""
    r = gyrostat_linear_model(moments, N, [0.0, 0.0, hz])
    c = r.conditions
    x = np.roots([1.0, c.roll_yaw_sum, c.roll_yaw_product]).astype(complex)
    kz = k_parameters(*moments)[2]
    lam = N * np.sqrt(np.concatenate([x, [-3.0 * kz + 0j]]))
    expected = np.sort_complex(np.concatenate([lam, -lam]))
    got = r.eigenvalues
    for v in expected:
        assert np.min(np.abs(got - v)) <= 1e-9 * N
    eig_verdict = "unstable" if np.max(got.real) > 1e-7 * N else "stable"
    assert c.verdict == eig_verdict


def test_wheel_stabilises_a_roll_yaw_unstable_body():
    """Region 3 (Kx < 0, Ky > 0: roll-yaw real divergence): a large positive hz (A > 0) cures it."""
    moments = np.array([100.0, 150.0, 120.0])  # Kx = -0.3, Ky = 0.13, Kz = 0.42
    assert classify(*k_parameters(*moments)).roll_yaw == "unstable"
    assert gyrostat_linear_model(moments, N).verdict == "unstable"
    stiff = gyrostat_linear_model(moments, N, [0.0, 0.0, 1.0])
    assert stiff.verdict == "stable"
    assert stiff.wheel_parameter == pytest.approx(1.0 / (N * 120.0))


def test_condition_values_from_k_and_wheel_parameter_agree_with_moments():
    hz = 0.07
    r = gyrostat_conditions(DEBRA_DELP, N, hz)
    kx, ky, kz = k_parameters(*DEBRA_DELP)
    values = gyrostat_condition_values(kx, ky, kz, wheel_parameter(hz, N, DEBRA_DELP[2]))
    np.testing.assert_allclose(values, [r.pitch, r.roll_yaw_product, r.roll_yaw_sum, r.roll_yaw_discriminant],
                               rtol=1e-12)


def test_transverse_wheel_is_refused_with_a_pointer_to_equilibria():
    with pytest.raises(WheelNotAlongPitchError) as e:
        gyrostat_state_matrix(LAGRANGE, N, [0.01, 0.0, 0.05])
    assert isinstance(e.value, InputError)
    assert str(e.value).startswith("the linear analysis about LVLH needs a wheel along the body z axis")
    assert "found [0.01, 0, 0.05] N m s" in str(e.value)
    assert "POST /v1/equilibria" in str(e.value)


def test_damper_inputs_are_checked():
    with pytest.raises(DamperError, match=r"coefficients_n_m_s must be >= 0 \(N m s\), found \[0.1, -1.0, 0.0\]"):
        rate_damper([0.1, -1.0, 0.0])
    with pytest.raises(DamperError, match=r"inertia_kg_m2 \(kg m\^2\) must be positive, found -2"):
        spherical_damper(-2.0, 1.0)
    with pytest.raises(DamperError, match="must be None, a RateDamper or a SphericalDamper"):
        gyrostat_state_matrix(LAGRANGE, N, None, {"kind": "rate"})


def test_damped_modes_report_decay_settling_and_asymptotic_stability():
    r = gyrostat_linear_model(LAGRANGE, N, None, rate_damper([0.05, 0.05, 0.05]))
    assert r.asymptotically_stable and r.verdict == "stable"
    assert r.conditions is None
    slowest = min(-r.eigenvalues.real)
    assert r.slowest_decay_rate_1_s == slowest
    assert r.settling_time_s == pytest.approx(math.log(100.0) / slowest, rel=1e-15)
    for mode in r.modes:
        lam = mode.eigenvalue
        assert mode.time_constant_s == pytest.approx(1.0 / abs(lam.real))
        assert mode.settling_time_s == pytest.approx(SETTLING_FACTOR / -lam.real)
        assert mode.damping_ratio == pytest.approx(-lam.real / abs(lam))
        assert lam.imag >= 0.0
    assert len(r.modes) == sum(1 for v in r.eigenvalues if v.imag >= -EIGEN_TOL * N)


def test_an_undamped_axis_is_not_asymptotically_stable():
    r = gyrostat_linear_model(LAGRANGE, N, None, rate_damper([0.05, 0.05, 0.0]))
    assert not r.asymptotically_stable
    assert r.settling_time_s is None
    pitch = [m for m in r.modes if m.dominant_state in ("alpha_z", "alpha_dot_z")]
    assert pitch and all(m.settling_time_s is None for m in pitch)


@settings(max_examples=30, deadline=None)
@given(c=st.floats(1e-4, 10.0), jd=st.floats(0.1, 50.0), hz=st.floats(0.0, 0.05))
def test_spherical_damper_on_a_stable_body_damps_every_mode(c, jd, hz):
    """Invariant: a Lagrange body with hz >= 0 sits at a minimum of its effective potential (A, B only
    grow with hz), so a viscous sphere, which only removes energy, cannot destabilise it: no
    eigenvalue has Re >= 0 beyond rounding. (A negative hz can destabilise the body by itself, and
    a gyroscopically stabilised body can be destabilised by damping: Kelvin-Tait-Chetaev.)"""
    assert gyrostat_linear_model(LAGRANGE, N, [0.0, 0.0, hz]).verdict == "stable"
    r = gyrostat_linear_model(LAGRANGE, N, [0.0, 0.0, hz], spherical_damper(jd, c))
    assert np.max(r.eigenvalues.real) < EIGEN_TOL * N
    assert len(r.eigenvalues) == 9


def test_wheel_mode_codes_with_no_wheel_are_the_stability_maps_off_the_boundaries():
    g = np.linspace(-0.99, 0.99, 121)
    kx, ky = np.meshgrid(g, g)
    kz = kz_from_kx_ky(kx, ky)
    kzv, _, b, disc = condition_values(kx, ky, kz)
    off = np.minimum.reduce([np.abs(kx), np.abs(ky), np.abs(kzv), np.abs(b), np.abs(disc)]) > 1e-6
    p0, r0 = mode_codes(kx, ky, kz)
    p1, r1 = gyrostat_mode_codes(kx, ky, kz, 0.0)
    assert np.array_equal(p0, p1)
    assert np.array_equal(r0[off], r1[off])
    assert off.sum() > 0.9 * off.size


@pytest.mark.parametrize("h_hat", [-0.8, -0.2, 0.3, 2.0])
def test_wheel_mode_codes_agree_with_the_eigenvalues(h_hat):
    """On a grid of bodies, the roll-yaw code from the conditions vs numpy's eig of the 6x6 with hz."""
    rng = np.random.default_rng(5)
    for kx, ky in rng.uniform(-0.95, 0.95, size=(60, 2)):
        ix, iy, iz = 1.0, (1 - kx) / (1 - ky), (1 - kx) / (1 - ky) + kx
        kz = float(kz_from_kx_ky(kx, ky))
        _, code = gyrostat_mode_codes(kx, ky, kz, h_hat)
        a = gyrostat_state_matrix([ix, iy, iz], N, [0.0, 0.0, h_hat * N * iz])
        w = np.linalg.eigvals(a[np.ix_([0, 1, 3, 4], [0, 1, 3, 4])])
        grows = np.max(w.real) > 1e-6 * N
        assert int(code) == (2 if grows else 0), (kx, ky)
