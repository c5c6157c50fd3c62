"""Batches of nonlinear simulations (core.simulation.batch): same answers as single runs, in parallel."""

import numpy as np
import pytest

from core.errors import InertiaNotPhysicalError, InputError
from core.orbit import circular_orbit, eccentric_orbit
from core.simulation import nonlinear
from core.simulation.batch import BatchMetrics, simulate_batch
from core.simulation.inputs import sample_times
from core.simulation.nonlinear import simulate_nonlinear

ORBIT = circular_orbit(altitude_m=500e3)
ECCENTRIC = eccentric_orbit(eccentricity=0.02, perigee_altitude_m=500e3, true_anomaly0_rad=0.3)
T = sample_times(5 * ORBIT.period_s, 501)
MOMENTS = np.array([[100.0, 200.0, 250.0], [100.0, 300.0, 350.0], [200.0, 100.0, 250.0], [120.0, 180.0, 260.0]])
ALPHA0 = np.radians([[1.0, 1.0, 1.0], [5.0, -3.0, 10.0], [0.1, 0.1, 0.1], [30.0, 0.0, 0.0]])
ALPHA_DOT0 = np.array([[0.0, 0.0, 0.0], [1e-5, 0.0, -1e-5], [0.0, 0.0, 0.0], [0.0, 2e-5, 0.0]])
ORBITS = [ORBIT, ORBIT, ORBIT, ECCENTRIC]


@pytest.fixture(scope="module", autouse=True)
def _compiled():
    nonlinear.warm_up()


def _singles():
    return [simulate_nonlinear(m, o, a, ad, T) for m, o, a, ad in zip(MOMENTS, ORBITS, ALPHA0, ALPHA_DOT0, strict=True)]


@pytest.mark.parametrize("workers", [1, 2, 4])
def test_batch_equals_single_runs_exactly(workers):
    batch = simulate_batch(MOMENTS, ORBITS, ALPHA0, ALPHA_DOT0, T, workers=workers)
    assert len(batch) == 4
    for b, s in zip(batch, _singles(), strict=True):
        assert b.success == s.success
        for name in ("alpha_rad", "alpha_dot_rad_s", "omega_rad_s", "torque_n_m", "quaternion"):
            np.testing.assert_array_equal(getattr(b, name), getattr(s, name), err_msg=name)
        assert b.diagnostics == s.diagnostics
    assert batch[3].jacobi_j is None and batch[0].jacobi_j is not None


def test_shared_inputs_broadcast_to_every_run():
    batch = simulate_batch(MOMENTS[0], ORBIT, ALPHA0, [0, 0, 0], T, workers=2)
    for b, a0 in zip(batch, ALPHA0, strict=True):
        np.testing.assert_array_equal(b.alpha_rad, simulate_nonlinear(MOMENTS[0], ORBIT, a0, [0, 0, 0], T).alpha_rad)


def test_metrics_only_batch_summarises_each_run():
    metrics = simulate_batch(MOMENTS, ORBITS, ALPHA0, ALPHA_DOT0, T, metrics_only=True, workers=2)
    assert isinstance(metrics, BatchMetrics) and len(metrics) == 4
    singles = _singles()
    for i, s in enumerate(singles):
        np.testing.assert_allclose(metrics.max_abs_alpha_rad[i], np.max(np.abs(s.alpha_rad), axis=0), rtol=1e-13)
        assert metrics.steps[i] == s.diagnostics["steps"] and metrics.nfev[i] == s.diagnostics["nfev"]
    assert metrics.success.all() and (metrics.status == 0).all()
    np.testing.assert_array_equal(metrics.bounded, [True, True, False, True])  # run 2: Ix > Iy, pitch unstable
    assert np.isnan(metrics.jacobi_relative_drift[3])  # eccentric: no Jacobi integral
    # same samples, J evaluated in n^2 units vs SI: they differ by rounding of J (~1e-15 relative)
    np.testing.assert_allclose(metrics.jacobi_relative_drift[:2],
                               [s.diagnostics["jacobi_relative_drift"] for s in singles[:2]], rtol=1e-2, atol=1e-14)


def test_integrator_trouble_in_a_batch_is_data():
    metrics = simulate_batch(MOMENTS, ORBIT, ALPHA0, ALPHA_DOT0, T, metrics_only=True, max_steps=10, workers=2)
    assert not metrics.success.any() and (metrics.status == -1).all() and not metrics.bounded.any()
    assert all("max_steps = 10" in m for m in metrics.message)
    histories = simulate_batch(MOMENTS, ORBIT, ALPHA0, ALPHA_DOT0, T, max_steps=10, workers=2)
    assert all(not h.success and h.time_s.size < T.size for h in histories)


def test_invalid_run_is_named_before_anything_runs():
    moments = MOMENTS.copy()
    moments[2] = [100.0, 100.0, 300.0]  # Ix + Iy < Iz
    with pytest.raises(InertiaNotPhysicalError, match="run 2: .*triangle inequality"):
        simulate_batch(moments, ORBIT, ALPHA0, ALPHA_DOT0, T)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(alpha0=np.zeros((3, 3))), r"batch inputs disagree on the number of runs: found \[3, 4\]"),
        (dict(alpha0=np.zeros((4, 2))), r"alpha0 must have shape \(3,\) or \(4, 3\)"),
        (dict(orbit=[ORBIT] * 2), r"disagree on the number of runs: found \[2, 4\]"),
        (dict(orbit=42), "orbit must be an Orbit or a sequence of Orbits"),
        (dict(workers=0), "workers must be a positive integer"),
    ],
)
def test_bad_batch_inputs(kwargs, message):
    args = dict(moments=MOMENTS, orbit=ORBIT, alpha0=ALPHA0, alpha_dot0=ALPHA_DOT0, t_s=T) | kwargs
    with pytest.raises(InputError, match=message):
        simulate_batch(**args)
