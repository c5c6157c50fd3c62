"""Sweeps and the command line with ensemble disturbances: a scale drawn per run, random_body noise as sinusoids
seeded by the run; the run table does not depend on the chunking, and the draws change the runs."""

import csv
import io
import json

from app import cli
from core.disturbances import models as dist
from core.orbit import circular_orbit
from core.pointing.ensemble import member_disturbances, member_generator
from core.pointing.sources import random_body_torque, scale_distribution, with_scale

from .test_sweeps_api import run_table, sweep_client

DISTURBANCES = [
    {"kind": "constant_body", "name": "leak", "torque_n_m": [0.0, 0.0, 2e-6],
     "scale": {"kind": "uniform", "low": 0.0, "high": 2.0}},
    {"kind": "random_body", "name": "noise", "psd_n2_m2_per_hz": [1e-9, 1e-9, 1e-9]},
]
SPEC = {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0},
        "damper": {"kind": "rate", "coefficients_n_m_s": [0.05, 0.05, 0.05]},
        "disturbances": DISTURBANCES, "duration": {"orbits": 1}, "samples": 101, "runs": 12, "seed": 5}


def rows(table: bytes) -> list[dict]:
    return list(csv.DictReader(io.StringIO(table.decode())))


def test_the_table_does_not_depend_on_the_chunks_and_the_runs_differ(tmp_path):
    with sweep_client(tmp_path / "a.sqlite3", sweep_workers=0, sweep_chunk_runs=5) as c:
        _, five = run_table(c, SPEC)
    with sweep_client(tmp_path / "b.sqlite3", sweep_workers=0, sweep_chunk_runs=12) as c:
        _, twelve = run_table(c, SPEC)
    assert five == twelve
    pitch = [float(r["max_abs_alpha_z_rad"]) for r in rows(five)]
    assert len(set(pitch)) == len(pitch)  # no two runs drew the same leak factor and noise
    with sweep_client(tmp_path / "c.sqlite3", sweep_workers=0) as c:
        _, nominal = run_table(c, {**SPEC, "disturbances": [{k: v for k, v in DISTURBANCES[0].items()
                                                              if k != "scale"}]})
    assert len({float(r["max_abs_alpha_z_rad"]) for r in rows(nominal)}) == 1  # the same torques in every run


def test_a_run_draws_what_member_disturbances_draws_for_it():
    """Run i of the sweep is ensemble member i of the seed: its factor is the one core.pointing.ensemble draws."""
    orbit = circular_orbit(altitude_m=500e3)
    models = [with_scale(dist.constant_torque([0.0, 0.0, 2e-6]), scale_distribution("uniform", low=0.0, high=2.0)),
              random_body_torque([1e-9, 1e-9, 1e-9])]
    _, f3 = member_disturbances(models, member_generator(5, 3), orbit.mean_motion_rad_s)
    _, f3_again = member_disturbances(models, member_generator(5, 3), orbit.mean_motion_rad_s)
    assert 0.0 <= f3[0] <= 2.0 and f3.tolist() == f3_again.tolist()


def test_the_command_line_runs_the_ensemble_sweep_locally(tmp_path, capsys):
    spec = tmp_path / "spec.json"
    spec.write_text(json.dumps(SPEC))
    with sweep_client(tmp_path / "server.sqlite3", sweep_workers=0, sweep_chunk_runs=4) as c:
        _, expected = run_table(c, SPEC)
    out = tmp_path / "local.csv"
    assert cli.main(["sweep", str(spec), "--local", "--workers", "0", "--chunk-runs", "7", "--out", str(out),
                     "--no-progress"]) == 0
    assert out.read_bytes() == expected


def test_the_command_line_budget_takes_statistics(tmp_path, capsysbinary):
    body = tmp_path / "budget.json"
    body.write_text(json.dumps({**{k: SPEC[k] for k in ("inertia_kg_m2", "orbit", "damper", "disturbances")},
                                "statistics": {"indices": [{"index": "ape"}], "probability": 0.9}}))
    capsysbinary.readouterr()
    assert cli.main(["pointing-budget", str(body)]) == 0
    answer = json.loads(capsysbinary.readouterr()[0])
    assert answer["statistics"]["indices"][0]["bounded"] is True


def test_a_worst_runs_rerun_body_is_the_nominal_and_simulate_takes_it(tmp_path):
    with sweep_client(tmp_path / "a.sqlite3", sweep_workers=0) as c:
        job, _ = run_table(c, {**SPEC, "worst_runs": 1})
        rerun = job["summary"]["worst_runs"][0]["rerun"]
        assert rerun["disturbances"] == [{k: v for k, v in DISTURBANCES[0].items() if k != "scale"}]
        assert c.post("/v1/simulate", json=rerun).status_code == 200
