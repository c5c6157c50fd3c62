"""Error indices as filters: the gains against direct moving means of synthesised and simulated histories."""

import math

import numpy as np
import pytest
from scipy import integrate, signal

from core.disturbances import models as dist
from core.errors import InputError
from core.orbit import circular_orbit
from core.pointing.budget import gravity_gradient_plant, pointing_budget
from core.pointing.indices import gain, index_spec

ORBIT = circular_orbit(altitude_m=500e3)
N = ORBIT.mean_motion_rad_s
QUAD = 1e-10
"""scipy quad of a smooth sum of sinusoids over a window: ~1e-13 relative; 1e-10 of the amplitude."""

HARMONICS = [(1, 3e-4 - 1e-4j), (2, -2e-4j), (5, 5e-5 + 5e-5j)]
"""e(t) = sum Re(X_k e^{i k n t}) (rad)."""


def history(t):
    return sum((x * np.exp(1j * k * N * np.asarray(t))).real for k, x in HARMONICS)


def filtered(spec, t):
    return sum((complex(gain(spec, np.array([k * N]))[0]) * x * np.exp(1j * k * N * t)).real for k, x in HARMONICS)


def moving_mean(t, dt):
    return integrate.quad(history, t - dt / 2, t + dt / 2, epsabs=0, epsrel=1e-13, limit=200)[0] / dt


@pytest.mark.parametrize("t", [0.0, 1234.5, 4000.0])
def test_window_filters_against_direct_moving_means(t):
    dt, ds = 900.0, 2500.0
    mpe = moving_mean(t, dt)
    assert filtered(index_spec("ape"), t) == pytest.approx(history(t), abs=1e-18)
    assert filtered(index_spec("mpe", dt), t) == pytest.approx(mpe, abs=QUAD * 4e-4)
    assert filtered(index_spec("rpe", dt), t) == pytest.approx(history(t) - mpe, abs=QUAD * 4e-4)
    assert filtered(index_spec("pde", dt, ds), t) == pytest.approx(moving_mean(t + ds, dt) - mpe, abs=QUAD * 4e-4)


def test_a_constant_passes_ape_and_mpe_and_vanishes_from_rpe_and_pde():
    zero = np.zeros(1)
    assert gain(index_spec("ape"), zero)[0] == 1
    assert gain(index_spec("mpe", 60.0), zero)[0] == 1
    assert gain(index_spec("rpe", 60.0), zero)[0] == 0
    assert gain(index_spec("pde", 60.0, 600.0), zero)[0] == 0


def test_window_filters_against_a_simulated_history():
    """A damped plant forced by an orbit harmonic, simulated (scipy lsim) for 3 orbits from its periodic state (the
    frequency response's state at t = 0, so no transient), its last orbit's moving mean against the steady budget's
    harmonic through the MPE gain."""
    plant = gravity_gradient_plant([100.0, 200.0, 250.0], N, [0.5, 1.0, 0.8])
    d = dist.harmonic_torque(2, [0.0, 0.0, 1e-6], [0.0, 1e-6, 0.0])
    h = next(x for x in pointing_budget([100.0, 200.0, 250.0], ORBIT, [d], plant=plant).sources[0].harmonics
             if x.harmonic == 2)
    period = 2 * math.pi / N
    t = np.linspace(0.0, 3 * period, 3 * 4096 + 1)
    u = np.outer(np.cos(2 * N * t), d.cos_n_m) + np.outer(np.sin(2 * N * t), d.sin_n_m)
    a = plant.state_matrix
    x0 = np.linalg.solve(2j * N * np.eye(6) - a, plant.input_matrix @ (d.cos_n_m - 1j * d.sin_n_m)).real
    _, y, _ = signal.lsim((a, plant.input_matrix, plant.output_matrix, np.zeros((3, 3))), u, t, X0=x0)
    half = int(round(300.0 / (t[1] - t[0])))  # a window of 2 half steps, ~600 s
    dt = 2 * half * (t[1] - t[0])
    csum = np.concatenate([np.zeros((1, 3)), integrate.cumulative_trapezoid(y, t, axis=0)])
    centre = np.arange(len(t) - 4096 - half, len(t) - half, 64)
    direct = (csum[centre + half] - csum[centre - half]) / dt
    x = h.cos_rad - 1j * h.sin_rad
    g = complex(gain(index_spec("mpe", dt), np.array([2 * N]))[0])
    expected = (g * x[None, :] * np.exp(1j * 2 * N * t[centre])[:, None]).real
    # lsim's first-order hold and the trapezoid sums: ~(2 pi step / (period / 2))^2 / 12 ~ 2e-6 of the amplitude
    np.testing.assert_allclose(direct, expected, atol=1e-5 * float(np.max(np.abs(x))))


@pytest.mark.parametrize(("args", "message"), [
    (("xpe",), "index must be one of ape, mpe, rpe, pde, found 'xpe'"),
    (("mpe",), "mpe needs window_s"),
    (("ape", 60.0), "ape is instantaneous: expected no window_s"),
    (("pde", 60.0), "pde needs separation_s"),
    (("rpe", 60.0, 10.0), "rpe takes no separation_s"),
    (("mpe", -1.0), "mpe window_s must be positive, found -1"),
])
def test_index_spec_refuses_bad_parameters(args, message):
    with pytest.raises(InputError, match=message):
        index_spec(*args)
