"""A property over the whole served spec: whatever a client draws from it, with extreme floats, is answered
with a 2xx whose body conforms to the spec, or with a 4xx that names the field; never a 5xx.

For every operation of /openapi.json, schemathesis' hypothesis strategy draws schema-valid requests, or one of
the spec's example requests is taken (valid bodies, so that extreme numbers in them reach the numerics);
hypothesis then puts extreme floats in their numbers (the smallest subnormal 5e-324, the smallest normal, +-1e308, the
largest float, -0.0) and lengthens some of their arrays (the arrays of a request are small as drawn; its limits
let them be long). A number or an array put outside the schema's bounds must be refused naming its field, one
inside them must be answered: 2xx, and the body, status and content type must be what the spec declares
(schemathesis' checks). Everything runs in process, through the ASGI app (TestClient), with small GG_ limits,
so that an accepted request stays cheap: the whole test takes about two minutes.

Sweeps: a sweep is a job. Small ones (with a damper, plain, on a grid) are created first and waited for, so GET
/v1/sweeps, /v1/sweeps/{id} and its runs answer with real jobs (a drawn id is replaced by one of theirs three
times in four; a drawn DELETE keeps its drawn id, so the jobs stay), and every sweep a drawn POST creates is
deleted at once (cancelled before a chunk runs, or removed), so nothing is left running when the client closes.
Sweeps run in the server process (GG_SWEEP_WORKERS=0): no worker pool is started.
"""

import copy
import json
import math
import os

import pytest
import schemathesis
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from schemathesis.checks import not_a_server_error
from schemathesis.generation import GenerationMode
from schemathesis.specs.openapi.checks import (
    content_type_conformance,
    response_schema_conformance,
    status_code_conformance,
)

from .conftest import make_client
from .test_app_openapi import OPERATIONS
from .test_sweeps_api import wait

EXAMPLES_PER_OPERATION = int(os.environ.get("SPEC_EXAMPLES_PER_OPERATION", "15"))
"""Drawn requests per operation (count): with the example sweep below, about three minutes in all. A deeper
hunt for 500s sets SPEC_EXAMPLES_PER_OPERATION (docs/operations.md)."""

EXTREME_FLOATS = (5e-324, -5e-324, 2.2250738585072014e-308, -2.2250738585072014e-308, 1e308, -1e308,
                  1.7976931348623157e308, -0.0, 0.0, 1e-300, 1e300)
"""Subnormal, smallest normal, huge, largest, signed zeros: where numerics overflow, underflow or divide by 0."""
LONGER = (10, 100)
"""Factors a drawn array is lengthened by (its entries repeated)."""
MAX_LONG_ITEMS = 2000
"""An array is lengthened only up to this many entries (count), so a request stays cheap."""

CHECKS = [not_a_server_error, status_code_conformance, content_type_conformance, response_schema_conformance]
"""What a response must pass: no 5xx; a status, content type and body the spec declares for the operation."""

NO_FIELD_STATUSES = {404: "an id that names nothing", 413: "the body's size, not a field",
                     429: "a full queue, not a field"}
"""4xx answers that concern no request field, with why."""

SETTINGS = dict(
    max_samples=201, max_orbits=5.0, max_map_points=2000, max_point_masses=50, max_integrator_steps=20_000,
    max_batch_rows=200, max_robustness_orbits=2.0, max_robustness_runs=8, min_robustness_angle_tol_rad=1e-2,
    compute_threads=2, max_queued_jobs=64, compute_timeout_s=120, max_sweep_runs=4, max_queued_sweeps=1000,
    sweep_workers=0, sweep_chunk_runs=4, access_log=False,
)
"""Small limits: every accepted request is a fraction of a second; a sweep four short runs."""

SMALL_SWEEP = {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0},
               "distributions": {"alpha_z_deg": {"kind": "uniform", "low": -5, "high": 5}},
               "duration": {"orbits": 0.5}, "samples": 21, "runs": 4, "seed": 3}
FINISHED_SWEEPS = {
    "damper": {**SMALL_SWEEP, "damper": {"kind": "spherical", "inertia_kg_m2": 5.0, "coefficient_n_m_s": 0.02}},
    "plain": SMALL_SWEEP,
    "grid": {**SMALL_SWEEP, "distributions": {"alpha_z_deg": {"kind": "grid", "values": [0, 10]}}, "runs": 2},
}
"""Sweeps made before the drawn requests, so the sweep GETs answer with finished jobs of each kind."""


@pytest.fixture(scope="module")
def api():
    with make_client(**SETTINGS) as client:
        spec = client.get("/openapi.json").json()
        schema = schemathesis.openapi.from_dict(spec)
        operations = {}
        for op in (r.ok() for r in schema.get_all_operations()):
            method = op.method.lower()
            operations[(method, op.path)] = (op, request_fields(spec, spec["paths"][op.path][method]),
                                             json_examples(spec["paths"][op.path][method]))
        job_ids = []
        for spec_of_sweep in FINISHED_SWEEPS.values():
            job = client.post("/v1/sweeps", json=spec_of_sweep)
            assert job.status_code == 202, job.text
            job_ids.append(job.json()["id"])
        for job_id in job_ids:
            assert wait(client, job_id)["state"] == "done"
        yield client, operations, job_ids
        for listed in client.get("/v1/sweeps").json().get("sweeps", []):  # nothing left queued or running
            if listed["state"] in ("queued", "running"):
                client.delete(f"/v1/sweeps/{listed['id']}")


@pytest.mark.slow
def test_the_served_spec_has_the_operations_tested(api):
    _, operations, _ = api
    assert set(operations) == set(OPERATIONS)


def extreme(data, value):
    """value with, now and then, a float made extreme or an array made longer (drawn from data)."""
    if isinstance(value, float):
        return data.draw(st.sampled_from(EXTREME_FLOATS)) if data.draw(st.integers(0, 3)) == 0 else value
    if isinstance(value, dict):
        return {k: extreme(data, v) for k, v in value.items()}
    if isinstance(value, list):
        items = [extreme(data, v) for v in value]
        if items and data.draw(st.integers(0, 7)) == 0:
            factor = data.draw(st.sampled_from(LONGER))
            items = (items * factor)[:max(MAX_LONG_ITEMS, len(items))]
        return items
    return value


def request_fields(spec: dict, operation: dict) -> set[str]:
    """Every field an operation's request may have: its parameters and its body schema's properties, nested."""
    names = {p["name"] for p in operation.get("parameters", [])}
    seen = set()

    def walk(node):
        if isinstance(node, dict):
            ref = node.get("$ref")
            if ref is not None:
                if ref not in seen:
                    seen.add(ref)
                    walk(spec["components"]["schemas"][ref.rsplit("/", 1)[-1]])
                return
            names.update(node.get("properties", {}))
            for v in node.values():
                walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)

    walk(operation.get("requestBody", {}))
    return names


def json_examples(operation: dict) -> list:
    """The operation's example JSON bodies (valid requests the spec gives)."""
    content = operation.get("requestBody", {}).get("content", {}).get("application/json", {})
    return [e["value"] for e in content.get("examples", {}).values()]


def assert_names_the_field(response, fields: set[str]):
    """A 4xx says which field is wrong: an error's field, or (a core error's message) a field of the request."""
    if response.status_code in NO_FIELD_STATUSES:
        return
    body = response.json()
    if any(e.get("field") for e in body["errors"]):
        return
    assert any(name in body["detail"] for name in fields), (response.status_code, body)


def send(client, case):
    kwargs = case.as_transport_kwargs(base_url="http://testserver")
    if "data" in kwargs:
        kwargs["content"] = kwargs.pop("data")
    kwargs.pop("cookies", None)
    response = client.request(**kwargs)
    if case.method.upper() == "POST" and case.path == "/v1/sweeps" and response.status_code == 202:
        client.delete(f"/v1/sweeps/{response.json()['id']}")  # no background work outlives the request
    return response


@pytest.mark.slow
@pytest.mark.property  # hypothesis runs inside the test (one strategy per operation), so conftest cannot see it
@pytest.mark.parametrize(("method", "path"), sorted(OPERATIONS))
def test_every_drawn_request_is_answered_per_the_spec_or_refused_naming_its_field(api, method, path):
    client, operations, job_ids = api
    operation, fields, examples = operations[(method, path)]
    cases = operation.as_strategy(generation_mode=GenerationMode.POSITIVE)
    if examples:  # the spec's own examples, valid bodies whose numbers then turn extreme, and drawn ones
        cases = st.one_of(st.sampled_from(examples).map(
            lambda body: operation.Case(body=copy.deepcopy(body), media_type="application/json")), cases)

    @settings(max_examples=EXAMPLES_PER_OPERATION, deadline=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much, HealthCheck.data_too_large,
                                     HealthCheck.large_base_example])
    @given(case=cases, data=st.data())
    def check(case, data):
        if case.body is not None and case.media_type == "application/json":
            case.body = extreme(data, case.body)
        # the finished sweeps are read, not deleted: a drawn DELETE gets the drawn id (404)
        if method == "get" and "job_id" in (case.path_parameters or {}) and data.draw(st.integers(0, 3)) != 0:
            case.path_parameters = {**case.path_parameters, "job_id": data.draw(st.sampled_from(job_ids))}
        response = send(client, case)
        assert response.status_code < 500, (response.status_code, response.text[:2000], json.dumps(case.body)[:2000])
        if 400 <= response.status_code < 500:
            assert_names_the_field(response, fields)
        case.validate_response(response, checks=CHECKS)
        if response.status_code < 300 and response.headers.get("content-type", "").startswith("application/json"):
            assert_finite(response.json())

    check()


SWEPT_EXTREMES = (5e-324, 1e308, -0.0)
"""What test_each_number_of_each_example_made_extreme puts in each number in turn: the smallest subnormal, a huge
number and negative zero (the ones that break numerics in range; the others follow from them)."""
PLOTS_LIKE_THEIR_TWIN = "/v1/plots/"
"""Plots are left out of that sweep: each takes the request model of a JSON twin and renders its answer (0.1-0.3 s
a picture); the twin is swept, and the property above draws plot requests too."""


def leaves(value, path=()):
    """(path, float) for every float in a JSON value."""
    if isinstance(value, float):
        yield path, value
    elif isinstance(value, dict):
        for k, v in value.items():
            yield from leaves(v, (*path, k))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from leaves(v, (*path, i))


def replaced(value, path, new):
    out = copy.deepcopy(value)
    node = out
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = new
    return out


@pytest.mark.slow
@pytest.mark.parametrize(("method", "path"), [op for op in sorted(OPERATIONS)
                                             if not op[1].startswith(PLOTS_LIKE_THEIR_TWIN)])
def test_each_number_of_each_example_made_extreme(api, method, path):
    """Every float of every example request of the spec, in turn, made subnormal, huge or -0.0: the answer is a
    conforming 2xx or a 4xx naming the field. Deterministic, so the cases a few drawn examples may miss are all
    tried (a spherical damper's inertia_kg_m2 of 5e-324)."""
    client, operations, _ = api
    operation, fields, examples = operations[(method, path)]
    failures = []
    for body in examples:
        for where, _ in leaves(body):
            for value in SWEPT_EXTREMES:
                case = operation.Case(body=replaced(body, where, value), media_type="application/json")
                response = send(client, case)
                try:
                    assert response.status_code < 500, (response.status_code, response.text[:300])
                    if 400 <= response.status_code < 500:
                        assert_names_the_field(response, fields)
                    case.validate_response(response, checks=CHECKS)
                except Exception as exc:  # an AssertionError, or schemathesis' FailureGroup
                    failures.append(f"{'.'.join(map(str, where))} = {value!r}: {str(exc)[:300]}")
    assert not failures, f"{len(failures)} failures:\n" + "\n".join(failures[:20])


def assert_finite(value, where="body"):
    """No NaN or infinity in a JSON answer (orjson would write them as null; Python's json as NaN)."""
    if isinstance(value, float):
        assert math.isfinite(value), where
    elif isinstance(value, dict):
        for k, v in value.items():
            assert_finite(v, f"{where}.{k}")
    elif isinstance(value, list):
        for i, v in enumerate(value):
            assert_finite(v, f"{where}[{i}]")


@pytest.mark.parametrize(("values", "representation"), [
    ([1.0, 1.0, 0.0, 0.0], "quaternion_scalar_first"),  # |q| = sqrt 2
    ([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 5e-324]], "dcm"),  # not orthonormal
])
def test_convert_values_that_are_no_rotation_are_refused_naming_values(client, values, representation):
    """What the property found: core's AttitudeError reached the client with no field."""
    r = client.post("/v1/attitude/convert", json={"values": values, "from": {"representation": representation},
                                                  "to": {"representation": "euler_123"}})
    assert r.status_code == 422, r.text
    [error] = r.json()["errors"]
    assert error["field"] == "values", error
