"""The command line: every endpoint command on its example body (examples/), locally and against a
live server, with the endpoint's answers, errors and exit codes; `gg-attitude sweep spec.json`."""

import csv
import io
import json
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import httpx
import pytest

from app import cli

from .server_process import ROOT, free_port, uvicorn_server
from .test_sweeps_api import STRADDLE, run_table, sweep_client

SPEC = {**STRADDLE, "runs": 40}
EXAMPLES = ROOT / "examples"
PICTURES = ("diagram", "time-history")


def run(argv, capsysbinary, client=None):
    """(exit code, stdout bytes, stderr text) of one command."""
    capsysbinary.readouterr()
    code = cli.main([str(a) for a in argv], client=client)
    out, err = capsysbinary.readouterr()
    return code, out, err.decode()


def test_every_endpoint_command_and_the_sweep_have_an_example():
    names = {p.stem for p in EXAMPLES.glob("*.json")}
    posts = {c for c, (method, _, _) in cli.ENDPOINTS.items() if method == "POST"}
    assert names == posts | {"sweep"}


@pytest.mark.parametrize("command", [c for c in cli.ENDPOINTS if c not in PICTURES])
def test_each_command_prints_what_its_endpoint_answers(command, client, capsysbinary):
    method, path, _ = cli.ENDPOINTS[command]
    argv = [command] + ([EXAMPLES / f"{command}.json"] if method == "POST" else [])
    code, out, err = run(argv, capsysbinary)
    assert code == 0, err
    body = json.loads((EXAMPLES / f"{command}.json").read_text()) if method == "POST" else None
    expected = client.request(method, path, json=body)
    assert expected.status_code == 200
    assert json.loads(out) == expected.json()


@pytest.mark.parametrize("command", PICTURES)
def test_picture_commands_write_the_picture(command, tmp_path, capsysbinary):
    code, _, err = run([command, EXAMPLES / f"{command}.json", "--format", "png", "--out", tmp_path / "p.png"],
                       capsysbinary)
    assert code == 0, err
    assert (tmp_path / "p.png").read_bytes().startswith(b"\x89PNG")
    code, out, _ = run([command, EXAMPLES / f"{command}.json"], capsysbinary)
    assert code == 0 and b"<svg" in out[:1000]


def test_indent_prints_the_same_answer_indented(client, capsysbinary):
    code, plain, _ = run(["stability", EXAMPLES / "stability.json"], capsysbinary)
    code_i, indented, err = run(["stability", EXAMPLES / "stability.json", "--indent"], capsysbinary)
    assert code == code_i == 0, err
    assert json.loads(indented) == json.loads(plain)
    assert indented.startswith(b'{\n  "') and len(indented.splitlines()) > 20
    code, four, _ = run(["stability", EXAMPLES / "stability.json", "--indent", "4"], capsysbinary)
    assert four.startswith(b'{\n    "')


def test_integrating_commands_compile_before_their_request():
    """In process, the kernels are ready before a simulation's deadline starts; cheap ones skip it."""
    assert {cli.ENDPOINTS[c][1] for c in ("simulate", "time-history", "pointing-budget", "eccentric-pitch")} \
        <= cli.INTEGRATING
    assert cli.ENDPOINTS["stability"][1] not in cli.INTEGRATING


def test_format_csv_is_the_endpoints_csv_and_stdin_is_read(client, capsysbinary, monkeypatch):
    body = (EXAMPLES / "simulate.json").read_bytes()
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(body)))
    code, out, err = run(["simulate", "-", "--format", "csv"], capsysbinary)
    assert code == 0, err
    expected = client.post("/v1/simulate", content=body, headers={"Content-Type": "application/json",
                                                                  "Accept": "text/csv"})
    assert out == expected.content and out.startswith(b"time_s,")


def test_a_csv_body_is_sent_as_csv_with_query_parameters(tmp_path, capsysbinary):
    designs = tmp_path / "designs.csv"
    designs.write_text("ix_kg_m2,iy_kg_m2,iz_kg_m2\n100,200,250\n200,100,250\n")
    code, out, err = run(["batch", designs, "--param", "altitude_km=500", "--format", "csv"], capsysbinary)
    assert code == 0, err
    rows = list(csv.DictReader(io.StringIO(out.decode())))
    assert len(rows) == 2


def test_a_refused_body_exits_2_with_the_422_body_on_stderr(tmp_path, capsysbinary, client):
    bad = {"inertia_kg_m2": [1.0, 1.0, 5.0], "orbit": {"altitude_km": 500.0}}
    (tmp_path / "bad.json").write_text(json.dumps(bad))
    code, out, err = run(["stability", tmp_path / "bad.json"], capsysbinary)
    assert code == 2 and out == b""
    assert json.loads(err) == client.post("/v1/stability", json=bad).json()
    assert "violates the triangle inequality" in json.loads(err)["detail"]
    (tmp_path / "broken.json").write_text("{not json")
    code, _, err = run(["stability", tmp_path / "broken.json"], capsysbinary)
    assert code == 2 and "detail" in json.loads(err)
    code, _, err = run(["stability", tmp_path / "missing.json"], capsysbinary)
    assert code == 2 and "cannot read the body" in err
    code, _, err = run(["stability", EXAMPLES / "stability.json", "--param", "oops"], capsysbinary)
    assert code == 2 and "--param takes NAME=VALUE, found 'oops'" in err


def test_server_faults_and_no_connection_exit_1(capsysbinary):
    fault = httpx.Client(base_url="http://test", transport=httpx.MockTransport(
        lambda request: httpx.Response(503, json={"detail": "busy"}, headers={"Retry-After": "1"})))
    code, _, err = run(["stability", EXAMPLES / "stability.json"], capsysbinary, client=fault)
    assert code == 1 and json.loads(err) == {"detail": "busy"}
    code, _, err = run(["stability", EXAMPLES / "stability.json", "--server", f"http://127.0.0.1:{free_port()}"],
                       capsysbinary)
    assert code == 1 and "cannot reach http://127.0.0.1:" in err


def test_help_documents_the_exit_codes(capsys):
    with pytest.raises(SystemExit):
        cli.main(["stability", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "Exit codes: 0 done; 1 a server or other failure (5xx, 429 retry later" in text
    assert "2 the input was refused (4xx" in text


@pytest.mark.slow
def test_commands_against_a_live_server_with_an_api_key(tmp_path, capsysbinary):
    with uvicorn_server(tmp_path, warm_up=False, api_keys="cli:s3cret") as server:
        for command in ("stability", "torque", "batch", "info"):
            method = cli.ENDPOINTS[command][0]
            argv = [command] + ([EXAMPLES / f"{command}.json"] if method == "POST" else [])
            code, out, err = run(argv + ["--server", server.base, "--api-key", "s3cret"], capsysbinary)
            assert code == 0, err
            local, local_out, _ = run(argv, capsysbinary)
            remote, here = json.loads(out), json.loads(local_out)
            if command == "info":  # the one difference: the local app takes no API keys
                assert remote["limits"].pop("api_key_required") and not here["limits"].pop("api_key_required")
            assert local == 0 and remote == here
        code, out, err = run(["stability", EXAMPLES / "stability.json", "--server", server.base], capsysbinary)
        assert code == 2 and out == b"" and "requires an API key" in json.loads(err)["detail"]
        code, out, err = run(["sweep", EXAMPLES / "sweep.json", "--server", server.base, "--api-key", "s3cret",
                              "--out", tmp_path / "runs.csv", "--no-progress"], capsysbinary)
        assert code == 0, err
        runs = json.loads(out)["summary"]["runs"]
        assert runs == 5 * 100  # the example: a 5-point grid times 100 runs
        assert len((tmp_path / "runs.csv").read_text().splitlines()) == 1 + runs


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


def documented_commands():
    """Each gg-attitude line of a console block in README.md and docs/cli.md, as its arguments."""
    import re
    import shlex

    lines = []
    for page in (ROOT / "README.md", ROOT / "docs" / "cli.md"):
        for block in re.findall(r"```console\n(.*?)```", page.read_text(), re.S):
            for line in block.splitlines():
                if line.startswith(".venv/bin/gg-attitude "):
                    lines.append(shlex.split(line)[1:])
    return lines


def test_the_documented_commands_run(tmp_path, capsysbinary, monkeypatch):
    commands = documented_commands()
    assert {c[0] for c in commands} >= {"stability", "simulate", "sweep", "info"}
    monkeypatch.chdir(tmp_path)  # where --out files land
    for argv in commands:
        argv = [str(EXAMPLES / Path(a).name) if a.startswith("examples/") else a for a in argv]
        if argv[0] == "sweep":
            argv += ["--workers", "0"]
        code, _, err = run(argv, capsysbinary)
        assert code == 0, (argv, err)
    assert (tmp_path / "diagram.png").read_bytes().startswith(b"\x89PNG")
