"""Validity of the linear model (core.stability.linear_validity): pitch and roll-yaw frequency vs amplitude."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar
from scipy.special import ellipk

from core.body.inertia import moments_from_k
from core.errors import InputError
from core.linear.rigid_body import linear_model
from core.orbit import circular_orbit
from core.simulation.nonlinear import simulate_nonlinear
from core.stability.linear_validity import (
    ROLL_YAW_MODES,
    pitch_frequency_nonlinear,
    pitch_linear_validity,
    roll_yaw_frequency_nonlinear,
    roll_yaw_linear_validity,
    roll_yaw_mode_initial_state,
)

ORBIT = circular_orbit(altitude_m=500e3)


def pendulum_amplitude_for(rel_error):
    """Pure pitch: alpha_z'' = -(3/2) n^2 Kz sin 2 alpha_z, a pendulum in 2 alpha_z, whose
    frequency is w_lin pi / (2 K(sin^2 a)) at amplitude a."""
    return brentq(lambda a: math.pi / (2 * ellipk(math.sin(a) ** 2)) - (1 - rel_error), 1e-3, 1.5)


def test_nonlinear_pitch_frequency_is_the_pendulum_frequency():
    m = [100.0, 200.0, 250.0]
    w_lin = ORBIT.mean_motion_rad_s * math.sqrt(3 * (200.0 - 100.0) / 250.0)
    for a in (0.05, 0.3, 1.0):
        w = pitch_frequency_nonlinear(m, ORBIT, a)
        assert w / w_lin == pytest.approx(math.pi / (2 * ellipk(math.sin(a) ** 2)), rel=1e-7)


def test_linear_pitch_frequency_is_off_by_one_percent_at_the_pendulum_amplitude():
    r = pitch_linear_validity([100.0, 200.0, 250.0], ORBIT, rel_error=0.01, amplitude_tol_rad=1e-4)
    assert r.amplitude_rad == pytest.approx(pendulum_amplitude_for(0.01), abs=2e-4)
    assert math.degrees(r.amplitude_rad) == pytest.approx(11.5, abs=0.1)
    amps, freqs = np.array(r.measured).T
    assert np.all(np.diff(freqs[np.argsort(amps)]) < 0)  # softening: frequency falls with amplitude


def test_pitch_validity_needs_an_oscillating_pitch():
    with pytest.raises(InputError, match="expected Kz > 0"):
        pitch_linear_validity([200.0, 100.0, 250.0], ORBIT)


def test_roll_yaw_modes_at_small_amplitude_oscillate_at_the_linear_frequencies():
    """Independent of the zero-crossing measurement: a linear-model time history started on the
    eigenvector, and the nonlinear one's frequency by a least-squares sinusoid fit."""
    m = [100.0, 200.0, 250.0]
    n = ORBIT.mean_motion_rad_s
    lm = linear_model(m, n)
    linear = {md.name: md.frequency_rad_s for md in lm.modes}
    for mode in ROLL_YAW_MODES:
        w_lin = linear[mode]
        a0, r0, axis = roll_yaw_mode_initial_state(m, ORBIT, mode, 1e-3)
        assert a0[axis] == pytest.approx(1e-3) and a0[2] == r0[2] == 0.0
        # the state lies in the mode's plane: A x = -w^2 x for the angles
        x = np.concatenate([a0, r0])
        assert np.allclose(lm.state_matrix @ (lm.state_matrix @ x), -(w_lin**2) * x, atol=1e-12 * w_lin**2)
        w = roll_yaw_frequency_nonlinear(m, ORBIT, mode, 1e-3)
        assert abs(w / w_lin - 1.0) < 1e-4
        # independent: fit cos/sin at trial frequencies to the nonlinear history; best fit at w_lin
        t = np.linspace(0.0, 3 * 2 * math.pi / w_lin, 1201)
        h = simulate_nonlinear(m, ORBIT, a0, r0, t, rtol=1e-11)
        y = h.alpha_rad[:, axis]

        def residual(wt, t=t, y=y):
            basis = np.stack([np.cos(wt * t), np.sin(wt * t)], axis=1)
            return np.linalg.lstsq(basis, y, rcond=None)[1][0]

        best = minimize_scalar(residual, bounds=(0.99 * w_lin, 1.01 * w_lin), method="bounded",
                               options={"xatol": 1e-9 * w_lin}).x
        assert abs(best / w_lin - 1.0) < 1e-4


def test_roll_yaw_validity_amplitude_is_tight():
    m, rel = [100.0, 200.0, 250.0], 0.01
    r = roll_yaw_linear_validity(m, ORBIT, rel_error=rel, amplitude_tol_rad=1e-4)
    assert [md.name for md in r.modes] == list(ROLL_YAW_MODES)
    for md in r.modes:
        assert 0.0 < md.amplitude_rad < math.radians(60.0)
        assert abs(md.frequency_rad_s / md.linear_frequency_rad_s - 1.0) == pytest.approx(rel, rel=0.02)

        def err(a, md=md):
            return abs(roll_yaw_frequency_nonlinear(m, ORBIT, md.name, a) / md.linear_frequency_rad_s - 1.0)

        assert err(0.9 * md.amplitude_rad) < rel < err(1.1 * md.amplitude_rad)


def test_roll_yaw_validity_refuses_an_unstable_roll_yaw_pair():
    m = moments_from_k(0.5, -0.5)  # Kx Ky < 0: the roll-yaw pair diverges
    with pytest.raises(InputError, match="roll-yaw modes are not two distinct stable oscillations"):
        roll_yaw_linear_validity(m, ORBIT)
    with pytest.raises(InputError, match=r"pitch is not a stable oscillation \(Kz = -0.4\)"):
        roll_yaw_linear_validity([200.0, 100.0, 250.0], ORBIT)  # roll-yaw stable, pitch diverges
