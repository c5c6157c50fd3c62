"""A Python client generated from the committed spec drives a live server, alone (issue 14).

``make client`` (openapi-python-client, pinned in requirements-client.lock, with
clients/python/openapi-python-client.yaml) writes the client from openapi/openapi.json; every
operation of the spec is then called through it against `python -m app.server`, and each answer
must arrive parsed: a JSON body as the typed model the spec names (with no field lost: its
to_dict() is the JSON the server sent), any other body as a File with the bytes the server sent,
every error as an ErrorBody. The generator runs in the test venv: it works with the project's
httpx 0.29 although its metadata asks for httpx < 0.29 (docs/clients.md).
"""

import importlib
import importlib.metadata
import json
import re
import subprocess
import sys
import time
import typing
from pathlib import Path

import pytest

from app.openapi import SPEC_PATH
from app.schemas.optimize import OPTIMIZE_EXAMPLES
from tests.app.server_process import uvicorn_server
from tests.app.test_app_openapi import OPERATIONS

pytestmark = [pytest.mark.slow, pytest.mark.server]

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / "clients" / "python" / "openapi-python-client.yaml"
PACKAGE = "gg_attitude_client"

ACCEPTED_WARNINGS: dict[str, str] = {}
"""Generator output lines accepted, each with the reason. None: every operation is generated whole."""

SPEC = json.loads(SPEC_PATH.read_text())

JOB_PATHS = ("/v1/sweeps", "/v1/design/optimize")
"""Operations of jobs (202, then their state by id): each kind has its own walk below."""
SMALL_SWEEP = {
    "inertia_kg_m2": [100.0, 200.0, 250.0],
    "orbit": {"altitude_km": 500.0},
    "distributions": {"alpha_z_deg": {"kind": "grid", "values": [0, 10]},
                      "alpha_x_deg": {"kind": "uniform", "low": -5, "high": 5}},
    "duration": {"orbits": 0.5},
    "samples": 50,
    "runs": 4,
    "seed": 3,
}
"""Two grid points, four runs each (runs is per point), half an orbit: it finishes in a second."""


def generator_output(out_dir: Path) -> str:
    """Run ``make client`` (the command docs/clients.md gives) with this venv, writing into out_dir."""
    bin_dir = Path(sys.executable).parent
    done = subprocess.run(
        ["make", "-s", "--no-print-directory", "-o", ".venv/.stamp-test", "-o", ".venv/.stamp-run", "client",
         f"BIN={bin_dir}", f"CLIENT_DIR={out_dir}"],
        capture_output=True, text=True, timeout=300, cwd=ROOT,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    return done.stdout + done.stderr


def generator_pin() -> str:
    lines = (ROOT / "requirements-client.lock").read_text().splitlines()
    return next(line.split("==")[1] for line in lines if line.startswith("openapi-python-client=="))


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    assert importlib.metadata.version("openapi-python-client") == generator_pin()  # its typing is what we test
    out = tmp_path_factory.mktemp("client")
    output = generator_output(out)
    lines = [line for line in output.splitlines() if line.strip() and not line.startswith("Generating ")]
    unexpected = [line for line in lines if line not in ACCEPTED_WARNINGS]
    assert not unexpected, "the generator warned:\n" + output
    sys.path.insert(0, str(out))
    try:
        yield importlib.import_module(PACKAGE)
    finally:
        sys.path.remove(str(out))
        for name in [m for m in sys.modules if m == PACKAGE or m.startswith(PACKAGE + ".")]:
            del sys.modules[name]


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with uvicorn_server(tmp_path_factory.mktemp("client-server"), sweep_workers=0, sweep_chunk_runs=2,
                        warm_up=False) as running:
        yield running


@pytest.fixture(scope="module")
def client(generated, server):
    with generated.Client(base_url=server.base, timeout=120.0, raise_on_unexpected_status=True) as c:
        yield c


def operations():
    for path, ops in SPEC["paths"].items():
        for method, op in ops.items():
            yield method, path, op


def module_of(op: dict):
    tag = op["tags"][0].replace("-", "_")
    return importlib.import_module(f"{PACKAGE}.api.{tag}.{op['operationId'].replace('-', '_')}")


def body_type(module):
    hint = typing.get_type_hints(module.sync_detailed)["body"]
    return next(t for t in typing.get_args(hint) or (hint,) if hasattr(t, "from_dict"))


def example_body(module, op: dict):
    examples = op["requestBody"]["content"]["application/json"]["examples"]
    return body_type(module).from_dict(next(iter(examples.values()))["value"])


def expected_types(op: dict, status: str) -> set[str]:
    """The model names the spec allows for that status (one, or the alternatives of a oneOf), or File."""
    media = op["responses"][status].get("content", {})
    if "application/json" in media:
        schema = media["application/json"]["schema"]
        return {ref["$ref"].rsplit("/", 1)[-1] for ref in schema.get("oneOf", [schema])}
    return {"File"}


def check_parsed(response, op: dict, status: int, name: str | None = None):
    """The answer has the status expected and is parsed into the type the spec names (or `name`, one of the
    alternatives it names), losing nothing."""
    assert response.status_code == status, response.content[:500]
    allowed = expected_types(op, str(status))
    name = name or (next(iter(allowed)) if len(allowed) == 1 else type(response.parsed).__name__)
    assert name in allowed and type(response.parsed).__name__ == name, (op["operationId"], type(response.parsed))
    if name == "File":
        assert response.parsed.payload.read() == response.content
    else:
        assert response.parsed.to_dict() == json.loads(response.content), op["operationId"]
    return response.parsed


def formats(generated):
    models = importlib.import_module(f"{PACKAGE}.models")
    return {"simulate-run-table": {"format_": models.TableFormat.CSV},
            "batch-stability-table": {"format_": models.TableFormat.CSV},
            "plots-stability-diagram-get": {"kx": [0.5], "ky": [0.2], "format_": models.ImageFormat.PNG}}


def test_the_generator_warns_of_nothing(generated):
    assert hasattr(generated, "Client")  # the fixture fails on any generator output not accepted above


def test_every_stateless_operation_through_the_client(generated, client):
    extra = formats(generated)
    called = set()
    for method, path, op in operations():
        if path.startswith(JOB_PATHS):
            continue  # a job: test_a_sweep_through_the_client, test_an_optimisation_through_the_client
        module = module_of(op)
        kwargs = dict(extra.get(op["operationId"], {}))
        if method == "post":
            kwargs["body"] = example_body(module, op)
        check_parsed(module.sync_detailed(client=client, **kwargs), op, 200)
        called.add(op["operationId"])
    assert called == {op for (_, path), op in OPERATIONS.items() if not path.startswith(JOB_PATHS)}


def test_tables_and_pictures_arrive_as_files(generated, client):
    from gg_attitude_client.api.batch import batch_stability_table
    from gg_attitude_client.api.plots import plots_stability_diagram_get, plots_time_history
    from gg_attitude_client.api.simulate import simulate_run_table
    from gg_attitude_client.models import TableFormat
    from gg_attitude_client.types import File

    simulate = SPEC["paths"]["/v1/simulate/table"]["post"]
    body = example_body(simulate_run_table, simulate)
    csv = check_parsed(simulate_run_table.sync_detailed(client=client, body=body, format_=TableFormat.CSV),
                       simulate, 200)
    assert csv.payload.getvalue().startswith(b"time_s,alpha_x_rad,")

    batch = SPEC["paths"]["/v1/batch/stability/table"]["post"]
    upload = File(payload=b"Ix,Iy,Iz\n100,200,250\n300,200,100\n", mime_type="text/csv")
    table = check_parsed(batch_stability_table.sync_detailed(client=client, body=upload, format_=TableFormat.CSV,
                                                             altitude_km=500.0), batch, 200)
    assert len(table.payload.getvalue().decode().splitlines()) == 3  # header and two designs

    diagram = SPEC["paths"]["/v1/plots/stability-diagram"]["get"]
    png = check_parsed(plots_stability_diagram_get.sync_detailed(client=client, kx=[0.5], ky=[0.2]), diagram, 200)
    assert png.payload.getvalue().lstrip().startswith(b"<")  # SVG by default
    history = SPEC["paths"]["/v1/plots/time-history"]["post"]
    svg = check_parsed(plots_time_history.sync_detailed(client=client, body=example_body(plots_time_history,
                                                                                         history)), history, 200)
    assert b"<svg" in svg.payload.getvalue()


@pytest.mark.parametrize("fmt, magic", [("svg", b"<?xml"), ("png", b"\x89PNG\r\n\x1a\n")])
def test_damper_and_eccentric_pictures_arrive_as_files(generated, client, fmt, magic):
    """The pictures /v1/design/damper and /v1/eccentric/stability-chart draw by their body format have their
    own operations, so the client receives them (a File), in the format asked for."""
    from gg_attitude_client.api.design import plots_damper_curve_post  # the first tag names the module
    from gg_attitude_client.api.eccentric import plots_eccentric_stability_chart_post
    from gg_attitude_client.models import ImageFormat

    damper = SPEC["paths"]["/v1/plots/damper-curve"]["post"]
    body = example_body(plots_damper_curve_post, damper)
    body.points, body.format_ = 31, ImageFormat(fmt)
    curve = check_parsed(plots_damper_curve_post.sync_detailed(client=client, body=body), damper, 200)
    assert curve.payload.getvalue().startswith(magic)

    chart = SPEC["paths"]["/v1/plots/eccentric-stability-chart"]["post"]
    body_type_ = body_type(plots_eccentric_stability_chart_post)
    small = body_type_.from_dict({"kz": {"min": 0.0, "max": 1.0, "num": 5},
                                  "eccentricity": {"min": 0.0, "max": 0.2, "num": 3}, "format": fmt})
    drawn = check_parsed(plots_eccentric_stability_chart_post.sync_detailed(client=client, body=small), chart, 200)
    assert drawn.payload.getvalue().startswith(magic)


def test_the_eccentric_linear_model_arrives_typed(generated, client):
    """/v1/linear-model's eccentric answer, declared by POST /v1/eccentric/linear-model, parses into its model."""
    from gg_attitude_client.api.eccentric import eccentric_linear_model

    op = SPEC["paths"]["/v1/eccentric/linear-model"]["post"]
    out = check_parsed(eccentric_linear_model.sync_detailed(client=client, body=example_body(eccentric_linear_model,
                                                                                             op)), op, 200)
    assert type(out).__name__ == "EccentricLinearModelOut" and out.model == "eccentric_periodic_pitch"
    assert len(out.state_matrices) == 13 and len(out.floquet_multipliers) == 6 and out.stable is True


def test_linear_model_answers_each_orbit_in_its_declared_model(generated, client):
    """POST /v1/linear-model declares oneOf: the circular answer and the eccentric one each parse into their own."""
    from gg_attitude_client.api.linear_model import linear_model_compute

    op = SPEC["paths"]["/v1/linear-model"]["post"]
    body_type_ = body_type(linear_model_compute)
    circular = body_type_.from_dict({"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0}})
    check_parsed(linear_model_compute.sync_detailed(client=client, body=circular), op, 200, "LinearModelResponse")
    eccentric = body_type_.from_dict({"inertia_kg_m2": [100.0, 200.0, 250.0],
                                      "orbit": {"eccentricity": 0.01, "perigee_altitude_km": 500.0}})
    out = check_parsed(linear_model_compute.sync_detailed(client=client, body=eccentric), op, 200,
                       "EccentricLinearModelOut")
    assert out.model == "eccentric_periodic_pitch"


@pytest.mark.parametrize("name, magic", [("arrow", b"\xff\xff\xff\xff"), ("parquet", b"PAR1")])
def test_arrow_and_parquet_tables_arrive_as_files(generated, client, name, magic):
    from gg_attitude_client.api.simulate import simulate_run_table
    from gg_attitude_client.models import TableFormat

    op = SPEC["paths"]["/v1/simulate/table"]["post"]
    r = simulate_run_table.sync_detailed(client=client, body=example_body(simulate_run_table, op),
                                         format_=TableFormat(name))
    table = check_parsed(r, op, 200)
    assert table.payload.getvalue().startswith(magic)


def test_error_bodies_arrive_as_error_bodies(generated, client):
    from gg_attitude_client.api.stability import stability_compute
    from gg_attitude_client.api.sweeps import sweeps_get
    from gg_attitude_client.models import StabilityRequest

    op = SPEC["paths"]["/v1/stability"]["post"]
    body = StabilityRequest.from_dict({"inertia_kg_m2": [100.0, 100.0, 500.0], "orbit": {"altitude_km": 500.0}})
    error = check_parsed(stability_compute.sync_detailed(client=client, body=body), op, 422)
    assert "triangle" in error.detail or "Ix + Iy" in error.detail, error.detail
    missing = check_parsed(sweeps_get.sync_detailed("no-such-job", client=client),
                           SPEC["paths"]["/v1/sweeps/{job_id}"]["get"], 404)
    assert "no-such-job" in missing.detail


def test_a_sweep_through_the_client(generated, client):
    from gg_attitude_client.api.sweeps import sweeps_cancel, sweeps_create, sweeps_get, sweeps_list, sweeps_runs
    from gg_attitude_client.models import RunsFormat, SweepRequest

    paths = SPEC["paths"]
    job = check_parsed(sweeps_create.sync_detailed(client=client, body=SweepRequest.from_dict(SMALL_SWEEP)),
                       paths["/v1/sweeps"]["post"], 202)
    deadline = time.monotonic() + 120
    while job.state.value not in ("done", "failed"):
        assert time.monotonic() < deadline, "the sweep did not finish in 120 s"
        time.sleep(0.2)
        job = check_parsed(sweeps_get.sync_detailed(job.id, client=client), paths["/v1/sweeps/{job_id}"]["get"], 200)
    assert job.state.value == "done", job.error
    summary = job.summary
    assert type(summary).__name__ == "SweepSummary"
    assert summary.runs == 8 and summary.outcomes.bounded.trials == summary.runs_with_metrics
    assert len(summary.grid_points) == 2 and summary.worst_runs[0].rerun.model.value == "nonlinear"
    assert type(job.spec).__name__ == "SweepRequest" and job.spec.runs == 4

    listed = check_parsed(sweeps_list.sync_detailed(client=client), paths["/v1/sweeps"]["get"], 200)
    assert job.id in [s.id for s in listed.sweeps]

    runs_op = paths["/v1/sweeps/{job_id}/runs"]["get"]
    csv = check_parsed(sweeps_runs.sync_detailed(job.id, client=client, format_=RunsFormat.CSV), runs_op, 200)
    lines = csv.payload.getvalue().decode().splitlines()
    assert lines[0].startswith("run,") and len(lines) == 9
    ndjson = check_parsed(sweeps_runs.sync_detailed(job.id, client=client, format_=RunsFormat.NDJSON), runs_op, 200)
    rows = [json.loads(line) for line in ndjson.payload.getvalue().decode().splitlines()]
    assert [row["run"] for row in rows] == list(range(8))

    removed = sweeps_cancel.sync_detailed(job.id, client=client)  # a finished sweep is removed: 204, no body
    assert removed.status_code == 204 and removed.parsed is None
    check_parsed(sweeps_get.sync_detailed(job.id, client=client), paths["/v1/sweeps/{job_id}"]["get"], 404)


def test_an_optimisation_through_the_client(generated, client):
    from gg_attitude_client.api.design import (
        design_optimize_cancel,
        design_optimize_create,
        design_optimize_evaluations,
        design_optimize_get,
    )
    from gg_attitude_client.models import OptimizeRequest

    paths = SPEC["paths"]
    body = {**OPTIMIZE_EXAMPLES["boom_pitch_torque"]["value"],
            "algorithm": {"population": 8, "generations": 3, "seed": 1}}
    job = check_parsed(design_optimize_create.sync_detailed(client=client, body=OptimizeRequest.from_dict(body)),
                       paths["/v1/design/optimize"]["post"], 202)
    get_op = paths["/v1/design/optimize/{job_id}"]["get"]
    deadline = time.monotonic() + 120
    while job.state.value not in ("done", "failed"):
        assert time.monotonic() < deadline, "the optimisation did not finish in 120 s"
        time.sleep(0.2)
        job = check_parsed(design_optimize_get.sync_detailed(job.id, client=client), get_op, 200)
    assert job.state.value == "done", job.error
    assert job.result.front and all(p.certificate.verdict.value == "stable" for p in job.result.front)
    evaluations = paths["/v1/design/optimize/{job_id}/evaluations"]["get"]
    csv = check_parsed(design_optimize_evaluations.sync_detailed(job.id, client=client), evaluations, 200)
    assert len(csv.payload.getvalue().decode().splitlines()) == 1 + 8 * 3
    removed = design_optimize_cancel.sync_detailed(job.id, client=client)
    assert removed.status_code == 204 and removed.parsed is None
    check_parsed(design_optimize_get.sync_detailed(job.id, client=client), get_op, 404)


def doc_blocks() -> list[str]:
    """The ```py blocks of docs/clients.md (``py``, not ``python``: tests/test_examples.py runs those
    with a TestClient and no generated package; these need both, and are run here)."""
    text = (ROOT / "docs" / "clients.md").read_text()
    return re.findall(r"^```py\n(.*?)^```$", text, flags=re.S | re.M)


def test_the_documented_example_runs_and_prints_what_it_says(generated, server, capsys):
    blocks = doc_blocks()
    assert blocks, "docs/clients.md shows how to use the client"
    for block in blocks:
        assert "http://localhost:8000" in block
        exec(compile(block.replace("http://localhost:8000", server.base), "docs/clients.md", "exec"),  # noqa: S102
             {"__name__": "__doc_example__"})
        printed = capsys.readouterr().out.splitlines()
        lines = block.splitlines()
        expected = [lines[i + 1].strip()[2:] for i, line in enumerate(lines[:-1])
                    if "print(" in line and lines[i + 1].strip().startswith("# ")]
        assert expected and printed == expected
