"""The compiled simulator with a wheel, dampers and disturbance torques, against the numpy references.

References: tests.reference.gyrostat.rhs_quaternion / rhs / jacobi_integral (numpy, plain formulas),
core.gyrostat.model.gyrostat_state_matrix (the linear model's eigenvalues), core.disturbances.models'
torque_body (the disturbance models), and the plain kernel itself for the zero extensions.
"""

import hashlib
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from core.attitude.frames import dcm_from_quaternion, euler_123_from_dcm
from core.disturbances import models as dist
from core.disturbances.tables import disturbance_tables, extensions
from core.errors import InputError
from core.gyrostat.model import gyrostat_state_matrix, rate_damper, spherical_damper
from core.integrators import kernels
from core.orbit import circular_orbit, eccentric_orbit
from core.simulation.inputs import initial_state, integration_params, sample_times
from core.simulation.nonlinear import finish_history, prepare_run, run_kernel, simulate_metrics, simulate_nonlinear
from tests.reference.gyrostat import jacobi_integral, rhs_quaternion

ORBIT = circular_orbit(altitude_m=500e3)
N = ORBIT.mean_motion_rad_s
MOMENTS = np.array([100.0, 200.0, 250.0])  # kg m^2, the benchmark's Lagrange-region design
ALPHA0 = np.radians([5.0, 3.0, 4.0])
RATE0 = np.array([1e-4, -1e-4, 2e-4])  # rad/s
WHEEL_ANY = np.array([0.3, -0.2, 1.0])  # N m s, not along pitch: the nonlinear model takes any vector
DAMPERS = [None, rate_damper([0.5, 0.3, 0.2]), spherical_damper(5.0, 0.4)]
IDS = ["no damper", "rate", "spherical"]

REFERENCE_TOL_RAD = 1e-9
"""Compiled (rtol 1e-12) against solve_ivp DOP853 (rtol 1e-12, atol 1e-14) on the numpy
right-hand side over 3 orbits: both errors ~1e-11 rad (measured 5e-12 quaternion, 1.4e-10 in
omega / n); 1e-9 leaves a margin and still fails on any wrong term (a torque error of 1e-6 of GG
moves the attitude ~1e-6 rad)."""


def _digest(*arrays):
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()[:16]


# ------------------------------------------------------------------ zero extensions: bit for bit

PLAIN_DIGESTS = {
    # sha256 (first 16 hex) of alpha, alpha_dot, omega, quaternion, torque and J of histories computed
    # before the kernel had any extension (commit 8a2cf22); the same machine code must give them
    "circular": "84701e0d76c2d727",
    "eccentric": "55832b66acc0982d",
}


@pytest.mark.parametrize("case", sorted(PLAIN_DIGESTS))
def test_plain_runs_are_bit_for_bit_those_before_the_extensions(case):
    orbit = ORBIT if case == "circular" else eccentric_orbit(eccentricity=0.1, perigee_altitude_m=500e3,
                                                             true_anomaly0_rad=0.3)
    t = np.linspace(0, 5 * orbit.period_s, 301)
    r = simulate_nonlinear(MOMENTS, orbit, [0.1, 0.2, 0.3], [1e-4, -2e-4, 3e-4], t, wheel_momentum_n_m_s=None,
                           damper=None, disturbances=())
    jac = r.jacobi_j if r.jacobi_j is not None else np.zeros(1)
    got = _digest(r.alpha_rad, r.alpha_dot_rad_s, r.omega_rad_s, r.quaternion, r.torque_n_m, jac)
    assert got == PLAIN_DIGESTS[case]


def test_zero_wheel_is_the_plain_run_and_a_zero_rate_damper_changes_no_bit():
    """A zero wheel turns the extension flag off; a rate damper with zero coefficients runs the
    extended path, whose added terms are exact zeros, so every sample is the same bit for bit."""
    t = sample_times(3 * ORBIT.period_s, 61)
    plain = simulate_nonlinear(MOMENTS, ORBIT, ALPHA0, RATE0, t)
    zero_wheel = simulate_nonlinear(MOMENTS, ORBIT, ALPHA0, RATE0, t, wheel_momentum_n_m_s=[0.0, 0.0, 0.0])
    zero_damper = simulate_nonlinear(MOMENTS, ORBIT, ALPHA0, RATE0, t, damper=rate_damper([0.0, 0.0, 0.0]))
    for other in (zero_wheel, zero_damper):
        assert np.array_equal(other.quaternion, plain.quaternion)
        assert np.array_equal(other.omega_rad_s, plain.omega_rad_s)
        assert other.diagnostics["steps"] == plain.diagnostics["steps"]
    assert zero_wheel.diagnostics == plain.diagnostics
    assert prepare_run(MOMENTS, ORBIT, ALPHA0, RATE0, t, "gravity_gradient", 1e-12, 1000, [0, 0, 0]).ext is None


# ------------------------------------------------------------------ against the numpy reference


def _reference(history, wheel, damper, t):
    """solve_ivp on tests.reference.gyrostat.rhs_quaternion from the compiled run's first sample."""
    extra = [np.zeros(3)] if damper is not None and damper.kind == "spherical" else []
    y0 = np.concatenate([history.quaternion[0], history.omega_rad_s[0]] + extra)
    sol = solve_ivp(rhs_quaternion, (0.0, t[-1]), y0, t_eval=t, args=(MOMENTS, N, wheel, damper), method="DOP853",
                    rtol=1e-12, atol=1e-14)
    q = sol.y[:4].T
    return q / np.linalg.norm(q, axis=1)[:, None], sol.y[4:7].T, sol.y[7:].T


@pytest.mark.parametrize("damper", DAMPERS, ids=IDS)
def test_compiled_run_follows_the_numpy_gyrostat_reference(damper):
    t = sample_times(3 * ORBIT.period_s, 61)
    h = simulate_nonlinear(MOMENTS, ORBIT, ALPHA0, RATE0, t, rtol=1e-12, wheel_momentum_n_m_s=WHEEL_ANY,
                           damper=damper)
    assert h.success
    q_ref, w_ref, _ = _reference(h, WHEEL_ANY, damper, t)
    sign = np.sign(np.sum(q_ref * h.quaternion, axis=1))[:, None]
    assert np.max(np.abs(sign * q_ref - h.quaternion)) < REFERENCE_TOL_RAD
    assert np.max(np.abs(w_ref - h.omega_rad_s)) / N < REFERENCE_TOL_RAD


def test_check_can_fail_the_reference_sees_a_wrong_wheel():
    t = sample_times(3 * ORBIT.period_s, 61)
    h = simulate_nonlinear(MOMENTS, ORBIT, ALPHA0, RATE0, t, rtol=1e-12, wheel_momentum_n_m_s=WHEEL_ANY)
    q_ref, _, _ = _reference(h, WHEEL_ANY * (1.0 + 1e-4), None, t)
    assert np.max(np.abs(q_ref - h.quaternion)) > 100 * REFERENCE_TOL_RAD


# ------------------------------------------------------------------ disturbances against torque_body


def _kernel_torque(model, q, w, tau, orbit=ORBIT):
    """Body torque (N m) the kernel adds for one disturbance at quaternion q, rate w / n, time tau."""
    y = np.concatenate([q, w])
    params = integration_params(MOMENTS, orbit, "gravity_gradient")
    ext = extensions(MOMENTS, orbit, y.size, disturbances=[model])
    plain, full = np.zeros(7), np.zeros(7)
    none, terms0, plates0 = kernels.no_extensions()
    kernels.rhs_full(tau, y, params, none, terms0, plates0, plain)
    kernels.rhs_full(tau, y, params, ext.ext, ext.terms, ext.plates, full)
    n = orbit.mean_motion_rad_s
    return (full[4:7] - plain[4:7]) * MOMENTS * n * n


DISTURBANCES = {
    "constant_body": dist.constant_torque([1e-6, -2e-6, 3e-6], "body"),
    "constant_lvlh": dist.constant_torque([1e-6, -2e-6, 3e-6], "lvlh"),
    "harmonic_body": dist.harmonic_torque(2, [1e-6, 0.0, -1e-6], [0.0, 2e-6, 1e-6], "body"),
    "harmonic_lvlh": dist.harmonic_torque(3, [1e-6, 0.5e-6, -1e-6], [0.3e-6, 2e-6, 1e-6], "lvlh"),
    "aerodynamic_box": dist.aerodynamic_torque(density_kg_m3=1e-12, projected_areas_m2=[1.0, 2.0, 0.5],
                                               cp_offset_m=[0.05, -0.02, 0.1]),
    "aerodynamic_plates": dist.aerodynamic_torque(
        density_kg_m3=1e-12, plates=[(1.0, [0, 1, 0], [0.1, 0.2, 0.0]), (0.5, [0, -1, 0], [0.0, -0.1, 0.3]),
                                     (2.0, [1, 1, 0], [0.2, 0.0, -0.1])]),
    "magnetic_dipole": dist.magnetic_dipole_torque([0.1, -0.2, 0.3], inclination_rad=1.2, raan_rad=0.4,
                                                   arg_latitude0_rad=0.7, tilt_rad=0.2, axis_longitude_rad=1.0),
}

TORQUE_RTOL = 1e-12
"""Kernel torque vs the numpy model's: the same products in another order (and, for the dipole,
the field through its exact degree-1 Fourier series), so a few ulp relative to the torque's size;
the kernel's torque comes out of w' (dw/dtau times I n^2), whose rounding is relative to the GG
part, ~1e-5 N m here: 1e-12 of it is ~1e-17 N m, far below the 1e-6-ish torques."""


@pytest.mark.parametrize("name", sorted(DISTURBANCES))
def test_kernel_disturbance_torque_is_the_models_torque_body(name):
    model = DISTURBANCES[name]
    rng = np.random.default_rng(16)
    for _ in range(5):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        w = rng.normal(size=3)
        t_s = float(rng.uniform(0.0, 3.0 * ORBIT.period_s))
        got = _kernel_torque(model, q, w, t_s * N)
        want = model.torque_body(t_s, dcm_from_quaternion(q), ORBIT).reshape(3)
        scale = max(float(np.max(np.abs(want))), 1e-300)
        assert np.max(np.abs(got - want)) <= TORQUE_RTOL * scale, (got, want)
        assert np.any(want != 0.0)


def test_dipole_field_table_is_exact_not_a_fit():
    """The centred-dipole field along a circular orbit is degree 1 in the orbit angle: its table
    has rows k = 0 and 1 only and reproduces the field at any time."""
    model = DISTURBANCES["magnetic_dipole"]
    terms, plates = disturbance_tables([model], ORBIT)
    assert plates.shape == (0, kernels.N_PLATE)
    assert sorted(terms[:, kernels.T_HARMONIC].tolist()) == [0.0, 1.0]


def test_disturbances_the_kernel_cannot_take_are_refused_in_plain_words():
    igrf = dist.igrf_magnetic_torque([0.1, 0, 0], inclination_rad=1.0)
    with pytest.raises(InputError, match="IGRF field is not periodic in the orbit"):
        disturbance_tables([igrf], ORBIT)
    ecc = eccentric_orbit(eccentricity=0.1, perigee_altitude_m=500e3)
    with pytest.raises(InputError, match=r"disturbances\[0\] \(aerodynamic\) needs a circular orbit .* "
                                         r"expected eccentricity 0, found 0.1"):
        disturbance_tables([DISTURBANCES["aerodynamic_box"]], ecc)
    with pytest.raises(InputError, match="disturbances must be a sequence"):
        extensions(MOMENTS, ORBIT, 7, disturbances="constant")


def test_harmonic_torque_runs_on_an_eccentric_orbit_with_the_mean_motion_phase():
    ecc = eccentric_orbit(eccentricity=0.05, perigee_altitude_m=500e3)
    h = simulate_nonlinear(MOMENTS, ecc, ALPHA0, RATE0, sample_times(ecc.period_s, 11),
                           disturbances=[DISTURBANCES["harmonic_body"]])
    assert h.success and h.jacobi_j is None


def test_disturbed_run_has_no_jacobi_integral_and_a_constant_pitch_torque_tilts_pitch():
    """Tz / (3 n^2 (Iy - Ix)) is the static pitch offset (issue 16); a damped run settles near it."""
    tz = 2e-6  # N m
    t = sample_times(30 * ORBIT.period_s, 301)
    h = simulate_nonlinear(MOMENTS, ORBIT, [0, 0, 0], [0, 0, 0], t, damper=rate_damper([0.0, 0.0, 0.5]),
                           disturbances=[dist.constant_torque([0.0, 0.0, tz])])
    assert h.jacobi_j is None and h.diagnostics["jacobi_relative_drift"] is None
    static = tz / (3.0 * N * N * (MOMENTS[1] - MOMENTS[0]))
    assert h.alpha_rad[-1, 2] == pytest.approx(static, rel=1e-3)  # linear model: O(angle^2) ~ 1e-5 relative


# ------------------------------------------------------------------ Jacobi integral


def _rhs_states(h, s):
    """[alpha, alpha_dot] (+ s) per sample: the state of tests.reference.gyrostat.rhs / jacobi_integral."""
    return np.concatenate([h.alpha_rad, h.alpha_dot_rad_s] + ([s] if s is not None else []), axis=1)


@pytest.mark.parametrize("damper", DAMPERS, ids=IDS)
def test_kernel_jacobi_integral_is_core_gyrostats(damper):
    t = sample_times(2 * ORBIT.period_s, 21)
    prep = prepare_run(MOMENTS, ORBIT, ALPHA0, RATE0, t, "gravity_gradient", 1e-12, 100_000, WHEEL_ANY, damper)
    run = run_kernel(prep.params, prep.y0, t * N, prep.rtol, prep.max_steps, True, prep.ext)
    h = finish_history(prep, run)
    s = run.y[:, 7:10] * N if damper is not None and damper.kind == "spherical" else None
    want = [jacobi_integral(x, MOMENTS, N, WHEEL_ANY, damper) for x in _rhs_states(h, s)]
    np.testing.assert_allclose(h.jacobi_j, want, rtol=1e-12, atol=0)


def test_jacobi_is_conserved_with_a_wheel_and_no_damper():
    t = sample_times(10 * ORBIT.period_s, 501)
    h = simulate_nonlinear(MOMENTS, ORBIT, ALPHA0, RATE0, t, wheel_momentum_n_m_s=WHEEL_ANY)
    m = simulate_metrics(MOMENTS, ORBIT, ALPHA0, RATE0, t, wheel_momentum_n_m_s=WHEEL_ANY)
    # default rtol 3e-13 over 10 orbits: drift ~1e-12 (DEFAULT_RTOL's note: ~1e-11 over 100)
    assert h.diagnostics["jacobi_relative_drift"] < 1e-10
    assert m.jacobi_relative_drift == pytest.approx(h.diagnostics["jacobi_relative_drift"], rel=1e-6)
    assert "jacobi_decrease" not in h.diagnostics


@pytest.mark.parametrize("damper", DAMPERS[1:], ids=IDS[1:])
def test_jacobi_decreases_monotonically_with_a_damper(damper):
    t = sample_times(10 * ORBIT.period_s, 501)
    h = simulate_nonlinear(MOMENTS, ORBIT, ALPHA0, RATE0, t, wheel_momentum_n_m_s=WHEEL_ANY, damper=damper)
    d = h.diagnostics
    assert d["jacobi_relative_drift"] is None
    # once the motion has died out J sits at its minimum and rounding (~1e-19 J) may tick it up
    assert d["jacobi_monotone"] is True and d["jacobi_max_rise"] <= 1e-15 * np.max(np.abs(h.jacobi_j))
    assert d["jacobi_decrease"] == pytest.approx(h.jacobi_j[0] - h.jacobi_j[-1], rel=1e-12)
    assert d["jacobi_relative_decrease"] > 1e-6 and d["jacobi_decrease"] > 0.0
    m = simulate_metrics(MOMENTS, ORBIT, ALPHA0, RATE0, t, wheel_momentum_n_m_s=WHEEL_ANY, damper=damper)
    assert m.jacobi_monotone is True
    assert m.jacobi_relative_decrease == pytest.approx(d["jacobi_relative_decrease"], rel=1e-6)


def test_check_can_fail_a_rising_jacobi_is_not_monotone():
    """A negative rate-damper coefficient pumps energy in; core.gyrostat.model refuses it, so build the
    kernel input directly: the monotone flag must go off."""
    t = sample_times(3 * ORBIT.period_s, 101)
    prep = prepare_run(MOMENTS, ORBIT, ALPHA0, RATE0, t, "gravity_gradient", 1e-12, 100_000,
                       damper=rate_damper([0.1, 0.1, 0.1]))
    prep.ext.ext[kernels.X_DX:kernels.X_DZ + 1] *= -1.0
    h = finish_history(prep, run_kernel(prep.params, prep.y0, t * N, prep.rtol, prep.max_steps, True, prep.ext))
    assert h.diagnostics["jacobi_monotone"] is False and h.diagnostics["jacobi_decrease"] < 0.0


# ------------------------------------------------------------------ damped decay and settling


@pytest.mark.parametrize("damper", [rate_damper([0.002, 0.004, 0.003]), spherical_damper(5.0, 0.002)],
                         ids=["rate", "spherical"])
def test_weakly_damped_mode_decays_at_the_linear_models_rate(damper):
    """Start the compiled run on the slowest mode of core.gyrostat.model's linear model (1e-3 rad) and
    project the sampled state on its left eigenvector: the log-modulus falls at Re lambda.
    Nonlinear corrections at 1e-3 rad are ~1e-3 relative; 1 % allowed."""
    moments = np.array([100.0, 120.0, 150.0])
    wheel = np.array([0.0, 0.0, 0.05])
    a = gyrostat_state_matrix(moments, N, wheel, damper)
    w, vr = np.linalg.eig(a)
    j = int(np.argmax(w.real + np.where(w.imag >= 0, 0.0, -np.inf)))
    lam, wl = w[j], np.linalg.inv(vr)[j]
    scale = np.ones(a.shape[0])
    scale[3:] = N
    v = vr[:, j].real
    x0 = 1e-3 * v / np.max(np.abs(v / scale))
    t = np.linspace(0.0, 2.0 / -lam.real, 401)
    prep = prepare_run(moments, ORBIT, x0[0:3], x0[3:6], t, "gravity_gradient", 1e-11, 1_000_000, wheel, damper)
    y0 = prep.y0.copy()
    if a.shape[0] == 9:
        y0[7:10] = x0[6:9] / N
    run = run_kernel(prep.params, y0, t * N, prep.rtol, prep.max_steps, True, prep.ext)
    h = finish_history(prep, run)
    assert h.success
    s = run.y[:, 7:10] * N if a.shape[0] == 9 else None
    z = _rhs_states(h, s) @ wl
    slope = np.polyfit(t, np.log(np.abs(z)), 1)[0]
    assert slope == pytest.approx(lam.real, rel=0.01)


def test_settling_metrics_agree_with_the_sampled_history():
    threshold = math.radians(0.5)
    t = sample_times(20 * ORBIT.period_s, 401)
    damper = rate_damper([2.0, 2.0, 2.0])
    h = simulate_nonlinear(MOMENTS, ORBIT, ALPHA0, RATE0, t, damper=damper)
    m = simulate_metrics(MOMENTS, ORBIT, ALPHA0, RATE0, t, damper=damper, threshold_rad=threshold)
    rot = 2.0 * np.arccos(np.minimum(1.0, np.abs(h.quaternion[:, 0])))
    above = np.nonzero(rot > threshold)[0]
    assert above.size and above[-1] < t.size - 1  # starts above, settles before the end
    assert m.settled and m.settling_time_s == t[above[-1] + 1]
    last = t >= t[-1] - ORBIT.period_s
    assert m.max_rotation_last_rad == pytest.approx(np.max(rot[last]), rel=1e-9)
    never = simulate_metrics(MOMENTS, ORBIT, ALPHA0, RATE0, t, threshold_rad=threshold)  # undamped: no settling
    assert not never.settled and never.settling_time_s is None
    assert np.allclose(euler_123_from_dcm(dcm_from_quaternion(h.quaternion[-1])), h.alpha_rad[-1], atol=1e-12)


def test_spherical_damper_state_starts_with_the_body_and_adds_three_states():
    t = sample_times(ORBIT.period_s, 5)
    prep = prepare_run(MOMENTS, ORBIT, ALPHA0, RATE0, t, "gravity_gradient", 1e-12, 1000,
                       damper=spherical_damper(5.0, 0.4))
    plain = initial_state(ORBIT, ALPHA0, RATE0)
    assert prep.y0.size == plain.size + 3 and np.array_equal(prep.y0[:7], plain) and not np.any(prep.y0[7:])


def test_batch_runs_take_the_wheel_and_damper_and_equal_single_runs():
    from core.simulation.batch import simulate_batch

    t = sample_times(2 * ORBIT.period_s, 41)
    a0s = np.array([ALPHA0, 2 * ALPHA0])
    damper = spherical_damper(5.0, 0.4)
    runs = simulate_batch(MOMENTS, ORBIT, a0s, RATE0, t, wheel_momentum_n_m_s=WHEEL_ANY, damper=damper, workers=2)
    for a0, h in zip(a0s, runs, strict=True):
        one = simulate_nonlinear(MOMENTS, ORBIT, a0, RATE0, t, wheel_momentum_n_m_s=WHEEL_ANY, damper=damper)
        assert np.array_equal(h.quaternion, one.quaternion) and h.diagnostics == one.diagnostics
