"""Compiled nonlinear simulator (core.simulation.nonlinear, core.integrators) on circular orbits.

References: scipy's solve_ivp DOP853 at rtol 1e-13 (tests.reference.rigid_body.simulate_nonlinear_scipy:
a right-hand side in plain floats written apart from the compiled kernel, and an independent
integrator, step control and dense output), the Jacobi integral (numpy, from frames.dcm_from_quaternion, so a wrong
right-hand side shows as drift), and the numpy post-processing tests.reference.rigid_body.history_from_states.
"""

import numpy as np
import pytest
from scipy.integrate._ivp import dop853_coefficients as scipy_dop853

from core.attitude.frames import ANGLE_CUT_TOL, EULER_SINGULARITY_TOL, a_123, quaternion_from_dcm
from core.errors import InputError
from core.integrators import dop853_tableau, kernels
from core.orbit import circular_orbit
from core.simulation import nonlinear
from core.simulation.inputs import DEFAULT_RTOL, initial_state, integration_params, sample_times
from core.simulation.nonlinear import simulate_nonlinear
from tests.reference.rigid_body import history_from_states, simulate_nonlinear_scipy

ORBIT = circular_orbit(altitude_m=500e3)
N = ORBIT.mean_motion_rad_s
LAGRANGE = np.array([100.0, 200.0, 250.0])  # Iz > Iy > Ix: region 1

ANGLE_TARGET_RAD = 1e-8
"""Issue 4: angles within 1e-8 rad of an rtol 1e-13 reference over 100 orbits at the default rtol."""
JACOBI_TARGET = 1e-9
"""Issue 4: relative drift of the Jacobi integral over 100 orbits at the default rtol."""
REFERENCE_RTOL = 1e-13
REFERENCES_AGREE_RAD = 1e-9
"""scipy at 1e-13 and the compiled DOP853 at 3e-14 differ by ~1e-10 rad in the worst case below
(40 deg pitch); 1e-9 shows the reference is an order better than the target it checks."""
DENSE_OUTPUT_RAD = 1e-12
"""The same steps sampled on two grids: the shared sample times must agree to rounding."""
DENSE_SAMPLES_RAD = 1e-9
"""10 orbits, ~10 samples per step, against scipy's own dense output at rtol 1e-13: ~1e-11 rad
with the 7th-order interpolant; linear interpolation between steps is off by ~1e-3 rad."""
COLUMNS_ATOL = 1e-12
"""Compiled and numpy post-processing of the same states: same formulas, different rounding."""

# Regular (non-chaotic) motions in the Lagrange region, 0.1 to 40 deg. Large angles on all three
# axes at once (e.g. 10 deg each) are chaotic: two references at 1e-13 and 3e-14 already differ
# by 2e-8 rad over 100 orbits there (O(1) rad at 40 deg), so no integrator can meet 1e-8.
REGULAR_CASES = {
    "0.1 deg on each axis": (0.1, 0.1, 0.1),
    "10 deg pitch, 1 deg roll and yaw": (1.0, 1.0, 10.0),
    "40 deg about x": (40.0, 0.0, 0.0),
    "40 deg pitch": (0.0, 0.0, 40.0),
}


def _hundred_orbits(samples):
    return sample_times(100 * ORBIT.period_s, samples)


@pytest.fixture(scope="module", autouse=True)
def _compiled():
    nonlinear.warm_up()


def test_tableau_is_scipys_dop853():
    for name in ("A", "B", "C", "D", "E3", "E5"):
        np.testing.assert_array_equal(getattr(dop853_tableau, name), getattr(scipy_dop853, name), err_msg=name)
    assert dop853_tableau.INTERPOLATOR_POWER == 7 and dop853_tableau.N_STAGES_EXTENDED == 16


@pytest.mark.parametrize("degrees", REGULAR_CASES.values(), ids=REGULAR_CASES.keys())
def test_default_tolerance_meets_the_accuracy_target_over_100_orbits(degrees):
    t = _hundred_orbits(2001)
    a0 = np.radians(degrees)
    ref = simulate_nonlinear_scipy(LAGRANGE, ORBIT, a0, [0, 0, 0], t, rtol=REFERENCE_RTOL)
    h = simulate_nonlinear(LAGRANGE, ORBIT, a0, [0, 0, 0], t)
    assert ref.success and h.success and h.status == 0
    assert np.max(np.abs(h.alpha_rad - ref.alpha_rad)) < ANGLE_TARGET_RAD
    assert np.max(np.abs(h.alpha_dot_rad_s - ref.alpha_dot_rad_s)) < ANGLE_TARGET_RAD * N
    assert h.diagnostics["jacobi_relative_drift"] < JACOBI_TARGET
    assert h.diagnostics["rtol"] == DEFAULT_RTOL


@pytest.mark.slow
@pytest.mark.parametrize("degrees", REGULAR_CASES.values(), ids=REGULAR_CASES.keys())
def test_the_two_references_agree(degrees):
    t = _hundred_orbits(20001)
    a0 = np.radians(degrees)
    scipy_ref = simulate_nonlinear_scipy(LAGRANGE, ORBIT, a0, [0, 0, 0], t, rtol=REFERENCE_RTOL)
    compiled_ref = simulate_nonlinear(LAGRANGE, ORBIT, a0, [0, 0, 0], t, rtol=3e-14)
    assert np.max(np.abs(compiled_ref.alpha_rad - scipy_ref.alpha_rad)) < REFERENCES_AGREE_RAD


def test_global_error_shrinks_with_the_tolerance():
    t = sample_times(20 * ORBIT.period_s, 401)
    a0 = np.radians([40.0, 0.0, 0.0])
    ref = simulate_nonlinear_scipy(LAGRANGE, ORBIT, a0, [0, 0, 0], t, rtol=REFERENCE_RTOL)
    errors = [np.max(np.abs(simulate_nonlinear(LAGRANGE, ORBIT, a0, [0, 0, 0], t, rtol=r).alpha_rad - ref.alpha_rad))
              for r in (1e-8, 1e-10)]
    assert errors[1] < errors[0] / 20  # about proportional to rtol for DOP853


def test_samples_come_from_the_dense_output_not_the_steps():
    a0 = np.radians([5.0, -3.0, 8.0])
    t = sample_times(10 * ORBIT.period_s, 10001)
    coarse = simulate_nonlinear(LAGRANGE, ORBIT, a0, [0, 0, 0], t[::1000])
    fine = simulate_nonlinear(LAGRANGE, ORBIT, a0, [0, 0, 0], t)
    assert coarse.diagnostics["steps"] == fine.diagnostics["steps"]  # sample count never forces steps
    assert fine.diagnostics["steps"] < 1000  # so ~10 samples per step are interpolated
    np.testing.assert_allclose(fine.alpha_rad[::1000], coarse.alpha_rad, atol=DENSE_OUTPUT_RAD)
    ref = simulate_nonlinear_scipy(LAGRANGE, ORBIT, a0, [0, 0, 0], t, rtol=REFERENCE_RTOL)
    assert np.max(np.abs(fine.alpha_rad - ref.alpha_rad)) < DENSE_SAMPLES_RAD


def test_quaternion_stays_normalised():
    rtol = 1e-8
    t = sample_times(50 * ORBIT.period_s, 5001)
    h = simulate_nonlinear(LAGRANGE, ORBIT, np.radians([30, -20, 25]), [1e-4, 0, -1e-4], t, rtol=rtol)
    np.testing.assert_allclose(np.linalg.norm(h.quaternion, axis=1), 1.0, atol=1e-15)
    # |q| is projected to 1 after every step, so the raw samples' defect stays at the dense
    # output's local error (~2 rtol) over the whole run instead of accumulating
    assert h.diagnostics["quaternion_norm_error"] < 5 * rtol
    assert 0.0 < h.diagnostics["quaternion_projection_max"] < rtol


def test_the_lvlh_equilibrium_is_kept_exactly():
    h = simulate_nonlinear(LAGRANGE, ORBIT, [0, 0, 0], [0, 0, 0], sample_times(10 * ORBIT.period_s, 101))
    assert h.success
    np.testing.assert_array_equal(h.alpha_rad, 0.0)
    np.testing.assert_array_equal(h.torque_n_m, 0.0)
    np.testing.assert_array_equal(h.omega_rad_s, np.tile([0.0, 0.0, N], (101, 1)))


def test_torque_free_motion_conserves_inertial_momentum_and_energy():
    t = sample_times(2 * ORBIT.period_s, 201)
    h = simulate_nonlinear(LAGRANGE, ORBIT, np.radians([20, -10, 30]), [1e-3, -2e-3, 5e-4], t, torque="none")
    hmag = np.linalg.norm(LAGRANGE * h.omega_rad_s, axis=1)
    energy = 0.5 * np.sum(LAGRANGE * h.omega_rad_s**2, axis=1)
    np.testing.assert_allclose(hmag, hmag[0], rtol=1e-11)
    np.testing.assert_allclose(energy, energy[0], rtol=1e-11)
    np.testing.assert_array_equal(h.torque_n_m, 0.0)
    assert h.jacobi_j is None and h.diagnostics["jacobi_relative_drift"] is None


def test_diagnostics_report_the_integrator_counters():
    t = sample_times(3 * ORBIT.period_s, 301)
    h = simulate_nonlinear(LAGRANGE, ORBIT, np.radians([1, 2, 3]), [0, 0, 0], t, rtol=1e-10)
    d = h.diagnostics
    assert d["rtol"] == d["atol"] == 1e-10
    assert d["samples_reached"] == 301 and d["integrator_status"] == 0
    # 12 evaluations per attempted step, 3 more for the dense output of a step holding samples
    assert 12 * (d["steps"] + d["rejected_steps"]) < d["nfev"] <= 15 * d["steps"] + 12 * d["rejected_steps"] + 2
    assert "DOP853" in d["method"] and h.message.startswith("finished")


def test_max_steps_exceeded_is_returned_as_data():
    t = sample_times(10 * ORBIT.period_s, 1001)
    h = simulate_nonlinear(LAGRANGE, ORBIT, np.radians([1, 1, 1]), [0, 0, 0], t, max_steps=20)
    assert not h.success and h.status == -1
    assert "max_steps = 20" in h.message
    k = h.time_s.size
    assert 1 < k < t.size and h.alpha_rad.shape == (k, 3) and h.jacobi_j.shape == (k,)
    full = simulate_nonlinear(LAGRANGE, ORBIT, np.radians([1, 1, 1]), [0, 0, 0], t)
    np.testing.assert_allclose(h.alpha_rad, full.alpha_rad[:k], atol=1e-12)  # the samples reached are right


def _prepared(t):
    return nonlinear.prepare_run(LAGRANGE, ORBIT, np.radians([1, 1, 1]), [0, 0, 0], t, "gravity_gradient",
                                 DEFAULT_RTOL, nonlinear.MAX_STEPS)


def test_step_size_collapse_is_returned_as_data():
    t = sample_times(ORBIT.period_s, 11)
    prep = _prepared(t)
    run = nonlinear.run_kernel(prep.params, prep.y0, t * N, 1e-300, prep.max_steps, True)  # unreachable tolerance
    assert run.status == kernels.STATUS_STEP_COLLAPSE and run.samples == 1
    h = nonlinear.finish_history(prep, run)
    assert not h.success and h.status == -1 and "step size collapsed" in h.message and h.time_s.size == 1


def test_non_finite_state_is_returned_as_data():
    t = sample_times(ORBIT.period_s, 11)
    prep = _prepared(t)
    params = prep.params.copy()
    params[0] = np.nan
    run = nonlinear.run_kernel(params, prep.y0, t * N, DEFAULT_RTOL, prep.max_steps, True)
    assert run.status == kernels.STATUS_NON_FINITE
    h = nonlinear.finish_history(prep, run)
    assert not h.success and h.status == -1 and "non-finite" in h.message


@pytest.mark.parametrize("rtol", [0.0, -1e-9, 1e-15, 0.1, float("nan")])
def test_bad_tolerances_are_input_errors(rtol):
    with pytest.raises(InputError, match="rtol must"):
        simulate_nonlinear(LAGRANGE, ORBIT, [0, 0, 0], [0, 0, 0], [0.0, 1.0], rtol=rtol)


def test_bad_max_steps_is_an_input_error():
    with pytest.raises(InputError, match="max_steps must be a positive integer"):
        simulate_nonlinear(LAGRANGE, ORBIT, [0, 0, 0], [0, 0, 0], [0.0, 1.0], max_steps=0)


def _states(alpha, rates, orbit=ORBIT):
    n = orbit.mean_motion_rad_s
    return np.array([np.concatenate([quaternion_from_dcm(a_123(a)), initial_state(orbit, a, r)[4:7]])
                     for a, r in zip(alpha, rates, strict=True)]), n


def _compiled_columns(y, t, orbit, torque, moments=LAGRANGE):
    n = orbit.mean_motion_rad_s
    k = y.shape[0]
    out = [np.empty((k, 4))] + [np.empty((k, 3)) for _ in range(4)] + [np.empty(k)]
    params = integration_params(moments, orbit, torque)
    singular, norm_error = kernels.history_columns(np.ascontiguousarray(y), t * n, params, moments, n, orbit.mu_m3_s2,
                                                   orbit.semi_major_axis_m, EULER_SINGULARITY_TOL, *out)
    return out, singular, norm_error


@pytest.mark.parametrize("torque", ["gravity_gradient", "none"])
def test_compiled_columns_equal_the_numpy_post_processing(torque):
    rng = np.random.default_rng(4)
    alpha = rng.uniform(-3.0, 3.0, (200, 3))
    alpha[:, 1] = rng.uniform(-1.5, 1.5, 200)
    alpha[:3, 1] = [np.pi / 2, -np.pi / 2, np.pi / 2]  # exactly at the 1-2-3 singularity
    y, n = _states(alpha, rng.normal(0, 2 * N, (200, 3)))
    y[:, :4] *= rng.uniform(0.999, 1.001, (200, 1))  # the columns normalise q
    t = np.arange(200.0)
    ref = history_from_states(LAGRANGE, ORBIT, t, y, torque, True, 0, "", {})
    (q, alpha_c, alpha_dot, omega, tq, jac), singular, norm_error = _compiled_columns(y, t, ORBIT, torque)
    np.testing.assert_allclose(q, ref.quaternion, atol=1e-15)
    np.testing.assert_allclose(alpha_c, ref.alpha_rad, atol=COLUMNS_ATOL)
    np.testing.assert_allclose(alpha_dot, ref.alpha_dot_rad_s, atol=COLUMNS_ATOL * N)  # NaN where singular
    np.testing.assert_array_equal(omega, ref.omega_rad_s)
    np.testing.assert_allclose(tq, ref.torque_n_m, rtol=1e-12, atol=1e-12 * np.max(np.abs(ref.torque_n_m)) + 1e-300)
    if torque == "gravity_gradient":
        np.testing.assert_allclose(jac, ref.jacobi_j, rtol=1e-12)
    assert singular == ref.diagnostics["euler_singular_samples"] >= 3
    assert norm_error == pytest.approx(ref.diagnostics["quaternion_norm_error"], rel=1e-9)


def test_metrics_mode_matches_the_full_history():
    t = sample_times(20 * ORBIT.period_s, 2001)
    a0, ad0 = np.radians([30.0, 5.0, 20.0]), [0, 1e-5, 0]
    h = simulate_nonlinear(LAGRANGE, ORBIT, a0, ad0, t)
    m = nonlinear.simulate_metrics(LAGRANGE, ORBIT, a0, ad0, t)
    assert m.success and m.status == 0 and m.diagnostics["steps"] == h.diagnostics["steps"]
    np.testing.assert_allclose(m.max_abs_alpha_rad, np.max(np.abs(h.alpha_rad), axis=0), rtol=1e-13)
    rotation = 2 * np.arccos(np.minimum(1.0, np.abs(h.quaternion[:, 0])))
    assert m.max_rotation_rad == pytest.approx(np.max(rotation), rel=1e-12)
    assert m.bounded == (np.max(rotation) <= nonlinear.BOUND_RAD)
    # same samples, J evaluated in n^2 units vs SI: they differ by rounding of J (~1e-15 relative)
    assert m.jacobi_relative_drift == pytest.approx(h.diagnostics["jacobi_relative_drift"], rel=1e-2, abs=1e-14)


def test_metrics_mode_flags_a_tumbling_body_as_unbounded():
    t = sample_times(10 * ORBIT.period_s, 1001)
    pitch_unstable = [200.0, 100.0, 250.0]  # Ix > Iy: Kz < 0
    m = nonlinear.simulate_metrics(pitch_unstable, ORBIT, np.radians([0.1, 0.1, 0.1]), [0, 0, 0], t)
    assert m.success and not m.bounded and m.max_rotation_rad > np.pi / 2
    small = nonlinear.simulate_metrics(LAGRANGE, ORBIT, np.radians([0.1, 0.1, 0.1]), [0, 0, 0], t)
    assert small.bounded and np.all(small.max_abs_alpha_rad < np.radians(0.3))


def _signature_counts():
    # the entry points called from Python; functions they call are linked into them (and, when
    # loaded from numba's cache, never compiled on their own)
    return [len(f.signatures) for f in (kernels.integrate, kernels.history_columns)]


def test_warm_up_compiles_everything_a_request_needs():
    assert nonlinear.warm_up() > 0.0
    before = _signature_counts()
    assert all(c >= 1 for c in before)
    t = sample_times(ORBIT.period_s, 11)
    moments_view = np.array([[100.0, 0.0], [200.0, 0.0], [250.0, 0.0]])[:, 0]  # non-contiguous input
    simulate_nonlinear(moments_view, ORBIT, [0.01, 0, 0], [0, 0, 0], t)
    nonlinear.simulate_metrics(LAGRANGE, ORBIT, [0.01, 0, 0], [0, 0, 0], t)
    assert _signature_counts() == before  # no compilation on a user's request


@pytest.mark.parametrize("alpha0", [[np.pi, 0.0, 0.0], [-np.pi, 0.0, 0.0], [0.0, 0.0, -np.pi]])
def test_history_angles_are_canonical_at_the_cut(alpha0):
    """A relative equilibrium turned half a turn: its angle sits on the cut; the compiled atan2 gave -pi."""
    h = simulate_nonlinear(LAGRANGE, ORBIT, alpha0, [0, 0, 0], sample_times(ORBIT.period_s, 41))
    a = h.alpha_rad
    assert np.all((a == np.pi) | (np.abs(a) < np.pi - ANGLE_CUT_TOL)), "an angle on or near the cut's -pi side"
    assert not np.any(np.signbit(a) & (a == 0.0)), "-0.0 in the angles"
    axis = int(np.flatnonzero(alpha0)[0])
    assert a[0, axis] == np.pi  # exact: the same attitude from +pi and from -pi is one angle
