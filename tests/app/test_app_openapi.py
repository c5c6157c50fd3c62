"""The committed spec equals the served one; operationIds, descriptions with units, examples."""

import re

import pytest
from fastapi.testclient import TestClient

from app.main import create_app
from app.openapi import SPEC_PATH, main, render
from app.settings import Settings

OPERATIONS = {
    ("get", "/healthz"): "health-check",
    ("get", "/v1/info"): "info-get",
    ("post", "/v1/stability"): "stability-compute",
    ("post", "/v1/linear-model"): "linear-model-compute",
    ("post", "/v1/torque"): "torque-compute",
    ("post", "/v1/simulate"): "simulate-run",
    ("post", "/v1/simulate/table"): "simulate-run-table",
    ("post", "/v1/stability-map"): "stability-map-compute",
    ("get", "/v1/plots/stability-diagram"): "plots-stability-diagram-get",
    ("post", "/v1/plots/stability-diagram"): "plots-stability-diagram-post",
    ("post", "/v1/plots/time-history"): "plots-time-history",
    ("post", "/v1/batch/stability"): "batch-stability",
    ("post", "/v1/batch/stability/table"): "batch-stability-table",
    ("post", "/v1/orientations"): "orientations-compute",
    ("post", "/v1/robustness"): "robustness-compute",
    ("post", "/v1/mass-properties"): "mass-properties-compute",
    ("post", "/v1/design/boom-length"): "design-boom-length",
    ("post", "/v1/design/optimize"): "design-optimize-create",
    ("get", "/v1/design/optimize/{job_id}"): "design-optimize-get",
    ("get", "/v1/design/optimize/{job_id}/evaluations"): "design-optimize-evaluations",
    ("delete", "/v1/design/optimize/{job_id}"): "design-optimize-cancel",
    ("post", "/v1/plots/pareto-front"): "plots-pareto-front-post",
    ("post", "/v1/attitude/convert"): "attitude-convert",
    ("post", "/v1/eccentric/pitch-libration"): "eccentric-pitch-libration",
    ("post", "/v1/eccentric/stability-chart"): "eccentric-stability-chart",
    ("post", "/v1/plots/eccentric-stability-chart"): "plots-eccentric-stability-chart-post",
    ("post", "/v1/eccentric/linear-model"): "eccentric-linear-model",
    ("post", "/v1/equilibria"): "equilibria-compute",
    ("post", "/v1/design/damper"): "design-damper",
    ("post", "/v1/plots/damper-curve"): "plots-damper-curve-post",
    ("post", "/v1/pointing-budget"): "pointing-budget-compute",
    ("post", "/v1/plots/pointing-budget"): "plots-pointing-budget-post",
    ("post", "/v1/magnetics/hysteresis-loop"): "magnetics-hysteresis-loop",
    ("post", "/v1/plots/hysteresis-loop"): "plots-hysteresis-loop-post",
    ("post", "/v1/sweeps"): "sweeps-create",
    ("get", "/v1/sweeps"): "sweeps-list",
    ("get", "/v1/sweeps/{job_id}"): "sweeps-get",
    ("get", "/v1/sweeps/{job_id}/runs"): "sweeps-runs",
    ("delete", "/v1/sweeps/{job_id}"): "sweeps-cancel",
}
ACCEPTED = {"/v1/sweeps": 202, "/v1/design/optimize": 202}
"""Status of a valid request where it is not 200 (a sweep or an optimisation is a job: 202 Accepted)."""

UNIT = re.compile(
    r"\([^()]*\b(rad|rad/s|s|m|km|kg|kg m\^2|N m|J|deg|km\^3/s\^2|1/s|dimensionless|count|code|orbits|bytes|px|T)"
    r"\b[^()]*\)"
)


@pytest.fixture(scope="module")
def served():
    with TestClient(create_app(Settings(warm_up=False))) as c:
        r = c.get("/openapi.json")
    assert r.status_code == 200
    return r.json()


def test_committed_spec_is_what_the_app_serves(served):
    assert SPEC_PATH.exists(), "run python -m app.openapi"
    assert SPEC_PATH.read_text() == render(served), "openapi/openapi.json is stale: run python -m app.openapi"
    assert main(["--check"]) == 0


def test_spec_does_not_depend_on_the_settings(served):
    other = create_app(Settings(warm_up=False, max_samples=7, cors_origins=["https://x.example"])).openapi()
    assert render(other) == render(served)


def test_operation_ids_are_stable(served):
    found = {(m, p): op["operationId"] for p, ops in served["paths"].items() for m, op in ops.items()}
    assert found == OPERATIONS


def _numeric(schema) -> bool:
    if schema.get("type") in ("number", "integer"):
        return True
    if "items" in schema and isinstance(schema["items"], dict):
        return _numeric(schema["items"])
    return any(_numeric(s) for s in schema.get("anyOf", []) + schema.get("oneOf", []))


def test_every_field_has_a_description_and_numbers_have_units(served):
    problems = []
    for name, schema in served["components"]["schemas"].items():
        for prop, sub in schema.get("properties", {}).items():
            text = sub.get("description", "")
            if not text:
                problems.append(f"{name}.{prop}: no description")
            elif _numeric(sub) and not UNIT.search(text):
                problems.append(f"{name}.{prop}: no unit in {text!r}")
    assert not problems, "\n".join(problems)


def test_every_endpoint_has_an_example_request(served):
    for (method, path), _ in OPERATIONS.items():
        op = served["paths"][path][method]
        assert op.get("summary") or op.get("description"), path
        if method == "post":
            examples = op["requestBody"]["content"]["application/json"]["examples"]
            assert examples and all("value" in e for e in examples.values()), path


def test_examples_in_the_spec_are_valid_requests(served, tmp_path):
    with TestClient(create_app(Settings(warm_up=False, sweeps_db_path=str(tmp_path / "sweeps.sqlite3"),
                                        sweep_workers=0))) as c:
        for (method, path), _ in OPERATIONS.items():
            if method != "post":
                continue
            for name, example in served["paths"][path][method]["requestBody"]["content"]["application/json"][
                "examples"
            ].items():
                r = c.post(path, json=example["value"])
                assert r.status_code == ACCEPTED.get(path, 200), (path, name, r.text)


def test_simulate_documents_json_and_csv(served):
    ok = served["paths"]["/v1/simulate"]["post"]["responses"]["200"]["content"]
    assert ok["application/json"]["schema"]["$ref"].endswith("/SimulateResponse")
    assert "text/csv" in ok
    series = served["components"]["schemas"]["SimulateSeries"]["properties"]
    for name in ("time_s", "alpha_x_rad", "alpha_dot_z_rad_s", "omega_y_rad_s", "torque_z_n_m", "jacobi_j"):
        assert name in series


def test_errors_are_documented(served):
    for (method, path), _ in OPERATIONS.items():
        if method == "post":
            responses = served["paths"][path][method]["responses"]
            assert responses["422"]["content"]["application/json"]["schema"]["$ref"].endswith("/ErrorBody")
            assert "413" in responses


def _refs(schema, out):
    if isinstance(schema, dict):
        ref = schema.get("$ref")
        if ref:
            out.add(ref.rsplit("/", 1)[-1])
        for value in schema.values():
            _refs(value, out)
    elif isinstance(schema, list):
        for value in schema:
            _refs(value, out)
    return out


def test_every_request_model_forbids_unknown_fields(served):
    schemas = served["components"]["schemas"]
    names = set()
    for ops in served["paths"].values():
        for op in ops.values():
            _refs(op.get("requestBody", {}), names)
    seen = set()
    while names - seen:  # follow nested models
        name = (names - seen).pop()
        seen.add(name)
        _refs(schemas[name], names)
    assert {"StabilityRequest", "OrbitIn", "TorqueRequest", "PointMassIn", "SimulateRequest", "InitialIn",
            "DurationIn", "StabilityMapRequest", "KRange"} <= seen
    for name in seen:
        if "enum" not in schemas[name]:  # a named enum (app.openapi.name_enums) has no properties
            assert schemas[name].get("additionalProperties") is False, name


SUMMARY_PENDING = {"robustness-compute", "sweeps-create", "sweeps-get", "sweeps-runs", "sweeps-cancel"}
"""Operations whose routers other branches own (core-house: robustness; hostile: sweeps): their
summaries land with those branches. The lead empties this set at merge."""


def test_every_operation_has_a_written_summary(served):
    # FastAPI's fallback is the function name title-cased ("Linear Model Route"): a written summary is
    # a sentence of at least three words, not that fallback
    import importlib
    import pkgutil

    import app.routers

    routes = {}
    for info in pkgutil.iter_modules(app.routers.__path__):
        router = getattr(importlib.import_module(f"app.routers.{info.name}"), "router", None)
        routes.update({r.operation_id: r for r in getattr(router, "routes", []) if getattr(r, "operation_id", None)})
    from app.openapi_responses import TABLE_TWINS

    missing = []
    for (method, path), op in OPERATIONS.items():
        summary = served["paths"][path][method].get("summary", "")
        if op.endswith("-table") and op.removesuffix("-table") in TABLE_TWINS:  # registered by add_table_twins
            assert summary == TABLE_TWINS[op.removesuffix("-table")], op
            continue
        fallback = routes[op].name.replace("_", " ").title()
        if op in SUMMARY_PENDING:
            continue
        if routes[op].summary is None or summary == fallback or len(summary.split()) < 3 or not summary[0].isupper():
            missing.append(f"{op}: {summary!r}")
    assert not missing, "operations without a written summary: " + "; ".join(missing)


def test_the_committed_spec_is_valid_openapi():
    """openapi-spec-validator (the reference validator of OpenAPI 3.x documents) finds nothing."""
    import json

    from openapi_spec_validator import validate
    from openapi_spec_validator.readers import read_from_filename

    spec, _ = read_from_filename(str(SPEC_PATH))
    validate(spec)  # raises OpenAPIValidationError naming the first problem
    broken = json.loads(SPEC_PATH.read_text())
    broken["paths"]["/v1/stability"]["post"]["responses"]["200"] = {"content": {}}  # a response needs a description
    with pytest.raises(Exception, match="description"):
        validate(broken)


def test_every_body_a_generator_reads_is_declared_exactly(served):
    """Every non-JSON body is a binary schema (a generated client returns a file); JSON only where
    JSON is sent (no empty placeholder schema); every request and response body is a named component."""
    for path, ops in served["paths"].items():
        for method, op in ops.items():
            bodies = [("request", m, c) for m, c in op.get("requestBody", {}).get("content", {}).items()]
            bodies += [(status, m, c) for status, r in op["responses"].items() for m, c in r.get("content", {}).items()]
            for where, media, content in bodies:
                schema = content.get("schema", {})
                if media == "application/json":  # a named component, or a union of named components
                    alternatives = schema.get("oneOf", [schema]) if set(schema) == {"oneOf"} else [schema]
                    assert all(set(a) == {"$ref"} for a in alternatives), (method, path, where, schema)
                else:
                    assert schema.get("type") == "string" and schema.get("format") == "binary", (path, where, media)


def test_one_named_enum_per_set_of_values(served):
    schemas = served["components"]["schemas"]
    inline = []

    def walk(node, where):
        if isinstance(node, dict):
            if "enum" in node and where.count("/") > 1 and len(node["enum"]) > 1:
                inline.append(where)
            for key, value in node.items():
                walk(value, f"{where}/{key}")
        elif isinstance(node, list):
            for i, value in enumerate(node):
                walk(value, f"{where}/{i}")

    walk(served["paths"], "#/paths")
    for name, schema in schemas.items():
        if "enum" not in schema:
            walk(schema, f"#/components/schemas/{name}")
    assert not inline, inline
    values = [tuple(s["enum"]) for s in schemas.values() if "enum" in s]
    assert len(values) == len(set(values)), "two enum components with the same values"
    assert "ImageFormat" in schemas and "TableFormat" in schemas


def test_optional_parameters_are_never_null(served):
    for path, ops in served["paths"].items():
        for method, op in ops.items():
            for param in op.get("parameters", []):
                branches = param["schema"].get("anyOf", [])
                assert {"type": "null"} not in branches, (method, path, param["name"])


def test_each_json_operation_with_tables_has_a_table_twin(served, tmp_path):
    """POST /v1/simulate and /v1/batch/stability answer JSON or, by Accept, tables: a generated client
    reads one representation per status, so each table comes from the twin at path + /table."""
    from app.openapi_responses import TABLE_MEDIA, TABLE_TWINS

    paths = served["paths"]
    twins = {op["operationId"]: path for path, ops in paths.items() for op in ops.values()}
    for op_id in TABLE_TWINS:
        path = twins[op_id]
        twin = paths[path + "/table"]["post"]
        assert twin["operationId"] == op_id + "-table"
        assert set(twin["responses"]["200"]["content"]) == set(TABLE_MEDIA)
        assert set(paths[path]["post"]["responses"]["200"]["content"]) == {"application/json", *TABLE_MEDIA}
        (fmt,) = [p for p in twin["parameters"] if p["name"] == "format"]
        assert fmt["schema"]["$ref"].endswith("/TableFormat")
    # table bodies only on the twin: with several body types the generated JSON call does not import
    assert set(paths["/v1/batch/stability"]["post"]["requestBody"]["content"]) == {"application/json"}
    assert set(paths["/v1/batch/stability/table"]["post"]["requestBody"]["content"]) == {"application/json",
                                                                                          *TABLE_MEDIA}
    assert "parameters" not in paths["/v1/batch/stability"]["post"]  # the CSV-only ones are on the twin
    with TestClient(create_app(Settings(warm_up=False))) as c:
        body = {"inertia_kg_m2": [[100.0, 200.0, 250.0]], "orbit": {"altitude_km": 500.0}}
        r = c.post("/v1/batch/stability/table", params={"format": "csv"}, json=body)
        assert r.status_code == 200 and r.headers["content-type"].startswith("text/csv"), r.text
        wrong = c.post("/v1/batch/stability/table", params={"format": "xlsx"}, json=body)
        assert wrong.status_code == 422 and "format" in wrong.json()["detail"]


def _markdown_texts(node):
    """Every description and summary in the spec (Swagger UI renders them as Markdown)."""
    if isinstance(node, dict):
        for key, value in node.items():
            if key in ("description", "summary") and isinstance(value, str):
                yield value
            else:
                yield from _markdown_texts(value)
    elif isinstance(node, list):
        for item in node:
            yield from _markdown_texts(item)


def test_angle_bracket_placeholders_are_code_spans_so_markdown_keeps_them():
    """Markdown passes <key> through as an HTML tag, and the page shows nothing in its place."""
    spec = create_app().openapi()
    bare = [(m.group(0), text[:60]) for text in _markdown_texts(spec)
            for m in re.finditer(r"<[A-Za-z_][\w-]*>", re.sub(r"`[^`]*`", "", text))]
    assert bare == []
