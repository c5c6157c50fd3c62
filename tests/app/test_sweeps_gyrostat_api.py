"""/v1/sweeps with a wheel, a damper and disturbances (issues 15 and 16)."""

import csv
import io
import time

import numpy as np
import pytest
from fastapi.testclient import TestClient

from app.main import create_app
from app.settings import Settings
from core.gyrostat.model import rate_damper
from core.orbit import circular_orbit
from core.simulation.inputs import sample_times
from core.simulation.nonlinear import simulate_metrics

DAMPED = {
    "inertia_kg_m2": [100.0, 200.0, 250.0],
    "orbit": {"altitude_km": 500.0},
    "initial": {"alpha_deg": [5.0, 0.0, 5.0]},
    "wheel_momentum_n_m_s": [0.0, 0.0, 0.02],
    "damper": {"kind": "rate", "coefficients_n_m_s": [1.0, 0.5, 1.0]},
    "distributions": {
        "damper_coefficient_n_m_s": {"kind": "grid", "values": [0.0, 0.5]},
        "wheel_z_n_m_s": {"kind": "normal", "std": 0.005},
    },
    "duration": {"orbits": 12},
    "samples": 241,
    "runs": 4,
    "seed": 5,
    "threshold_deg": 1.0,
}
"""A rate-damper coefficient grid (0 and 0.5 N m s, largest axis) and a random pitch wheel: the
undamped runs keep librating at ~5 deg, the damped ones settle below 1 deg within 12 orbits."""


@pytest.fixture
def client(tmp_path):
    db = tmp_path / "db.sqlite3"
    with TestClient(create_app(Settings(warm_up=False, sweeps_db_path=str(db), sweep_workers=0))) as c:
        yield c


def _run(c, spec):
    r = c.post("/v1/sweeps", json=spec)
    assert r.status_code == 202, r.text
    job = r.json()
    deadline = time.monotonic() + 120
    while job["state"] not in ("done", "failed") and time.monotonic() < deadline:
        time.sleep(0.05)
        job = c.get(f"/v1/sweeps/{job['id']}").json()
    assert job["state"] == "done", job
    return job


@pytest.fixture
def damped(client):
    job = _run(client, DAMPED)
    table = client.get(f"/v1/sweeps/{job['id']}/runs").text
    return job, list(csv.DictReader(io.StringIO(table)))


def test_damped_sweep_summary_table_and_rows(damped):
    """One sweep (fixtures are per test: the data guard of tests/conftest.py), three checks."""
    _summary_reports_settling_per_grid_point(damped)
    _run_table_has_the_gyrostat_inputs_and_damping_columns(damped)
    _a_damped_row_is_the_core_simulation(damped)


def _summary_reports_settling_per_grid_point(damped):
    job, _ = damped
    s = job["summary"]
    assert job["spec"]["metrics"][-1] == "damping"  # the default with a damper
    assert [p["outcomes"]["settled"]["estimate"] for p in s["grid_points"]] == [0.0, 1.0]
    assert [p["inputs"] for p in s["grid_points"]] == [{"damper_coefficient_n_m_s": 0.0},
                                                       {"damper_coefficient_n_m_s": 0.5}]
    assert s["outcomes"]["settled"] == {**s["outcomes"]["settled"], "successes": 4, "trials": 8}
    assert s["percentiles"]["settling_time_s"]["p50"] > 0
    worst = s["worst_runs"][0]
    assert worst["metrics"]["settled"] is False and worst["inputs"]["damper_coefficient_n_m_s"] == 0.0
    assert worst["rerun"]["damper"] == {"kind": "rate", "coefficients_n_m_s": [0.0, 0.0, 0.0]}
    assert worst["rerun"]["wheel_momentum_n_m_s"][2] == worst["inputs"]["wheel_z_n_m_s"]


def _run_table_has_the_gyrostat_inputs_and_damping_columns(damped):
    _, rows = damped
    assert len(rows) == 8
    names = list(rows[0])
    assert names[names.index("alpha_dot_z_rad_s") + 1:][:4] == [
        "wheel_x_n_m_s", "wheel_y_n_m_s", "wheel_z_n_m_s", "damper_coefficient_n_m_s"]
    assert names[-6:] == ["max_rotation_last_orbit_rad", "settled", "settling_time_s", "jacobi_relative_decrease",
                          "jacobi_monotone", "error"]
    assert [r["settled"] for r in rows] == ["false"] * 4 + ["true"] * 4
    assert all(r["jacobi_monotone"] == "true" for r in rows[4:])


def _a_damped_row_is_the_core_simulation(damped):
    """Row 5 of the table rerun with core.simulation.nonlinear.simulate_metrics gives the same numbers."""
    _, rows = damped
    r = rows[5]
    orbit = circular_orbit(altitude_m=500e3)
    c = float(r["damper_coefficient_n_m_s"])
    m = simulate_metrics([float(r[f"inertia_{a}_kg_m2"]) for a in "xyz"], orbit,
                         [float(r[f"alpha_{a}_rad"]) for a in "xyz"], [0.0, 0.0, 0.0],
                         sample_times(12 * orbit.period_s, 241),
                         wheel_momentum_n_m_s=[float(r[f"wheel_{a}_n_m_s"]) for a in "xyz"],
                         damper=rate_damper(np.array([1.0, 0.5, 1.0]) * c), threshold_rad=np.radians(1.0))
    assert float(r["settling_time_s"]) == m.settling_time_s
    assert float(r["max_rotation_last_orbit_rad"]) == m.max_rotation_last_rad


def test_disturbances_run_in_a_sweep_and_a_coefficient_needs_a_damper(client):
    spec = {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0}, "duration": {"orbits": 2},
            "samples": 41, "runs": 2,
            "disturbances": [{"kind": "constant_body", "torque_n_m": [0.0, 0.0, 2e-5]}]}
    job = _run(client, spec)
    assert "damping" not in job["spec"]["metrics"]
    assert job["summary"]["percentiles"]["max_abs_alpha_z_rad"]["p50"] > 0.0  # the torque turns it in pitch
    bad = client.post("/v1/sweeps", json={**DAMPED, "damper": None})
    assert bad.status_code == 422
    assert "distributions vary damper_coefficient_n_m_s, so the sweep needs a damper; found none" in bad.text


def test_a_chunk_stored_with_fewer_metric_columns_reads_with_nan_in_the_new_ones():
    """Jobs finished before the damping columns were appended stay readable."""
    from app.sweeps.store import _metrics_array
    from core.sweep.runs import PLAIN_COLUMNS, VALUE_COLUMNS

    old = np.arange(2.0 * len(PLAIN_COLUMNS)).reshape(2, -1)
    got = _metrics_array(old.astype("<f8").tobytes(), 2, len(VALUE_COLUMNS))
    assert got.shape == (2, len(VALUE_COLUMNS)) and np.array_equal(got[:, :len(PLAIN_COLUMNS)], old)
    assert np.all(np.isnan(got[:, len(PLAIN_COLUMNS):]))


def test_a_sweep_in_given_axes_turns_each_runs_inputs(client):
    """One run at the nominal tensor: with body_axes given it is the principal-axes run of the turned inputs, and
    its rerun body says body_axes given."""
    from core.attitude.frames import dcm_from_quaternion
    from core.body.body_axes import rates_to_principal, vectors_to_principal
    from core.body.inertia import principal_axes

    turn = dcm_from_quaternion(np.array([0.9, 0.25, -0.3, 0.2]))
    tensor = (turn.T @ np.diag([100.0, 200.0, 250.0]) @ turn).tolist()
    d = principal_axes(tensor).dcm_body_from_given
    alpha_g, rates_g, torque_g = [0.05, -0.02, 0.03], [1e-4, -2e-4, 5e-5], [2e-6, -1e-6, 3e-6]
    alpha_p, rates_p = rates_to_principal(alpha_g, rates_g, d)
    base = {"inertia_kg_m2": tensor, "orbit": {"altitude_km": 500.0}, "duration": {"orbits": 2}, "samples": 101,
            "runs": 1, "metrics": ["max_angle"]}
    given = _run(client, {**base, "body_axes": "given",
                          "initial": {"alpha_rad": alpha_g, "alpha_dot_rad_s": rates_g},
                          "disturbances": [{"kind": "constant_body", "torque_n_m": torque_g}]})
    principal = _run(client, {**base, "initial": {"alpha_rad": alpha_p.tolist(), "alpha_dot_rad_s": rates_p.tolist()},
                              "disturbances": [{"kind": "constant_body",
                                                "torque_n_m": vectors_to_principal(torque_g, d).tolist()}]})
    rows = [list(csv.DictReader(io.StringIO(client.get(f"/v1/sweeps/{j['id']}/runs").text)))[0]
            for j in (given, principal)]
    for name in ("max_abs_alpha_x_rad", "max_abs_alpha_y_rad", "max_abs_alpha_z_rad", "max_rotation_rad"):
        assert float(rows[0][name]) == pytest.approx(float(rows[1][name]), rel=1e-12), name
    assert given["summary"]["worst_runs"][0]["rerun"]["body_axes"] == "given"
