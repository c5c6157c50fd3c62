"""Torque noise through the linear model: Lyapunov against the spectral integral and closed forms."""

import math

import numpy as np
import pytest

from core.orbit import circular_orbit
from core.pointing.budget import gravity_gradient_plant
from core.pointing.indices import index_spec
from core.pointing.noise import index_covariance, noise_model, spectral_covariance

N = circular_orbit(altitude_m=500e3).mean_motion_rad_s
DAMPED = gravity_gradient_plant([100.0, 200.0, 250.0], N, [0.05, 0.1, 0.08])
PSD = np.array([[1e-12, 2e-13, 0.0], [2e-13, 2e-12, 0.0], [0.0, 0.0, 3e-12]])
SPECTRAL = 1e-8
"""The adaptive spectral quadrature (epsrel 1e-10, split at every mode's peak) against the exact covariance:
both are accurate to ~1e-10; 1e-8 leaves room for the peaks' conditioning (damping ratios ~0.05-0.3)."""
CLOSED = 1e-12
"""A scalar closed form against the matrix computation: a handful of float64 operations."""

SLOW = pytest.mark.slow  # the windowed gains oscillate: the adaptive quadrature takes 2-25 s each
INDICES = [index_spec("ape"), pytest.param(index_spec("mpe", 600.0), marks=SLOW),
           pytest.param(index_spec("rpe", 600.0), marks=SLOW),
           pytest.param(index_spec("pde", 600.0, 3000.0), marks=SLOW),
           pytest.param(index_spec("pde", 600.0, 200.0), marks=SLOW)]


@pytest.mark.parametrize("corner_hz", [None, 1e-3])
@pytest.mark.parametrize("spec", INDICES, ids=["ape", "mpe", "rpe", "pde-apart", "pde-overlapping"])
def test_covariance_equals_the_spectral_integral(spec, corner_hz):
    exact = index_covariance(noise_model(DAMPED, PSD, corner_hz), spec)
    spectral = spectral_covariance(DAMPED, PSD, corner_hz, spec)
    np.testing.assert_allclose(exact, spectral, rtol=SPECTRAL, atol=SPECTRAL * float(np.max(np.abs(exact))))


def scalar_plant(a):
    """x' = -a x + u_x, e = (x, 0, 0): an Ornstein-Uhlenbeck angle."""
    return (np.array([[-a]]), np.array([[1.0, 0.0, 0.0]]), np.array([[1.0], [0.0], [0.0]]))


def test_white_noise_on_a_first_order_lag_closed_forms():
    """P = (S / 2) / (2 a); the window mean of R(tau) = P e^{-a |tau|}: Var = 2 P (x - 1 + e^{-x}) / x^2, x = a dt;
    RPE: P + Var(m) - 2 Cov(x, m), Cov(x, m) = 2 P (1 - e^{-x/2}) / x."""
    a, s, dt = 0.01, 4e-12, 300.0
    model = noise_model(scalar_plant(a), np.diag([s, 0.0, 0.0]))
    p = s / (4.0 * a)
    x = a * dt
    vm = 2.0 * p * (x - 1.0 + math.exp(-x)) / x**2
    cxm = 2.0 * p * (1.0 - math.exp(-x / 2.0)) / x
    assert index_covariance(model, index_spec("ape"))[0, 0] == pytest.approx(p, rel=CLOSED)
    assert index_covariance(model, index_spec("mpe", dt))[0, 0] == pytest.approx(vm, rel=CLOSED)
    assert index_covariance(model, index_spec("rpe", dt))[0, 0] == pytest.approx(p + vm - 2 * cxm, rel=1e-10)


def test_markov_torque_variance_is_its_spectrum_integrated():
    """A first-order torque of low-frequency PSD S and corner fc has variance S pi fc / 2; through x' = u (no
    dynamics, a fast lag to keep it stationary) the Markov state's own variance shows in the augmented model."""
    s, fc = 1e-12, 0.01
    # a lag much faster than the corner passes the torque: x ~ u / a, Var x ~ S pi fc / 2 / a^2
    a = 1e3
    model = noise_model(scalar_plant(a), np.diag([s, 0.0, 0.0]), fc)
    var = index_covariance(model, index_spec("ape"))[0, 0]
    assert var * a * a == pytest.approx(s * math.pi * fc / 2.0, rel=1e-4)  # the lag's 1 / (1 + (w/a)^2) ~ 1e-5


def test_pde_of_far_apart_windows_doubles_the_mpe_variance():
    """Windows far beyond the correlation time are independent: Var(m2 - m1) = 2 Var(m)."""
    model = noise_model(scalar_plant(0.1), np.diag([1e-12, 0.0, 0.0]))
    vm = index_covariance(model, index_spec("mpe", 100.0))[0, 0]
    pde = index_covariance(model, index_spec("pde", 100.0, 1e4))[0, 0]
    assert pde == pytest.approx(2.0 * vm, rel=1e-12)


def test_noise_on_an_undamped_mode_is_unbounded_and_named():
    plant = gravity_gradient_plant([100.0, 200.0, 250.0], N)
    model = noise_model(plant, np.diag([1e-12, 0.0, 0.0]))
    assert not model.bounded
    assert model.mode in {"roll_yaw_fast", "roll_yaw_slow"}
    assert "undamped" in model.reason and model.mode in model.reason


def test_undamped_modes_the_noise_does_not_reach_are_left_out():
    """Only pitch damped and only pitch forced: the roll-yaw modes stay at rest, the pitch variance is finite."""
    plant = gravity_gradient_plant([100.0, 200.0, 250.0], N, [0.0, 0.0, 0.08])
    model = noise_model(plant, np.diag([0.0, 0.0, 1e-12]))
    assert model.bounded
    cov = index_covariance(model, index_spec("ape"))
    # pitch alone: Iz az'' + D az' + 3 n^2 (Iy - Ix) az = Mz: P_az = (S / 2) / (2 D k), k = 3 n^2 (Iy - Ix)
    k = 3.0 * N * N * (200.0 - 100.0)
    assert cov[2, 2] == pytest.approx(0.5e-12 / (2.0 * 0.08 * k), rel=1e-9)
    assert cov[0, 0] == 0.0 and cov[1, 1] == 0.0


def test_zero_noise_is_zero():
    model = noise_model(DAMPED, np.zeros((3, 3)))
    assert model.bounded
    assert not np.any(index_covariance(model, index_spec("rpe", 60.0)))


def test_a_state_space_or_plain_matrices_serve_as_the_plant():
    reference = index_covariance(noise_model(DAMPED, PSD), index_spec("ape"))
    for plant in (DAMPED.system, (DAMPED.state_matrix, DAMPED.input_matrix, DAMPED.output_matrix)):
        np.testing.assert_array_equal(index_covariance(noise_model(plant, PSD), index_spec("ape")), reference)
