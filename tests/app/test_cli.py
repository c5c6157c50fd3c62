"""The command line: `gg-attitude sweep spec.json` locally and against a server."""

import json
import subprocess
import sys
from importlib import metadata
from pathlib import Path

from app import cli

from .test_sweeps_api import STRADDLE, run_table, sweep_client

SPEC = {**STRADDLE, "runs": 40}


def test_the_entry_point_is_installed():
    scripts = {ep.name: ep.value for ep in metadata.entry_points(group="console_scripts")}
    assert scripts.get("gg-attitude") == "app.cli:main"


def test_local_and_server_runs_write_the_servers_run_table(tmp_path, capsys):
    capsys.readouterr()
    spec = tmp_path / "spec.json"
    spec.write_text(json.dumps(SPEC))
    with sweep_client(tmp_path / "server.sqlite3", sweep_workers=0, sweep_chunk_runs=25) as c:
        job, expected = run_table(c, SPEC)
        assert cli.main(["sweep", str(spec), "--out", str(tmp_path / "server.csv"),
                         "--summary", str(tmp_path / "remote.json")], client=c) == 0
        remote = json.loads((tmp_path / "remote.json").read_text())
    assert (tmp_path / "server.csv").read_bytes() == expected
    assert remote["state"] == "done" and remote["summary"] == job["summary"]

    out = tmp_path / "local.csv"
    assert cli.main(["sweep", str(spec), "--local", "--workers", "0", "--chunk-runs", "7", "--out", str(out),
                     "--summary", str(tmp_path / "summary.json")]) == 0
    captured = capsys.readouterr()
    assert out.read_bytes() == expected
    assert json.loads((tmp_path / "summary.json").read_text())["summary"] == job["summary"]
    assert "40/40 runs" in captured.err and "runs written to" in captured.err

    nd = tmp_path / "local.ndjson"
    assert cli.main(["sweep", str(spec), "--workers", "0", "--out", str(nd), "--no-progress"]) == 0
    assert len(nd.read_text().splitlines()) == 40 and json.loads(nd.read_text().splitlines()[0])["run"] == 0


def test_a_refused_spec_exits_2_with_the_reason(tmp_path, capsys):
    spec = tmp_path / "spec.json"
    spec.write_text(json.dumps({**SPEC, "distributions": {"alpha_x_deg": {"kind": "normal"}}}))
    assert cli.main(["sweep", str(spec), "--workers", "0", "--out", str(tmp_path / "x.csv")]) == 2
    assert "distributions.alpha_x_deg: a normal distribution needs std" in capsys.readouterr().err
    with sweep_client(tmp_path / "db.sqlite3", sweep_workers=0) as c:
        assert cli.main(["sweep", str(spec), "--out", str(tmp_path / "x.csv")], client=c) == 2
    assert "the server refused the sweep (422)" in capsys.readouterr().err
    assert cli.main(["sweep", str(tmp_path / "missing.json")]) == 2


def test_the_installed_command_runs_a_sweep(tmp_path):
    spec = tmp_path / "spec.json"
    spec.write_text(json.dumps({**SPEC, "runs": 5}))
    exe = Path(sys.executable).with_name("gg-attitude")
    r = subprocess.run([str(exe), "sweep", str(spec), "--workers", "0", "--out", str(tmp_path / "runs.csv")],
                       capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["summary"]["runs"] == 5
    assert len((tmp_path / "runs.csv").read_text().splitlines()) == 6
