"""Write the committed OpenAPI spec: ``python -m app.openapi`` (``--check`` only compares).

The spec does not depend on the settings, so any environment renders the same file.
"""

import json
import sys
from pathlib import Path

from .arrow_io import ARROW, PARQUET

SPEC_PATH = Path(__file__).resolve().parent.parent / "openapi" / "openapi.json"


def use_error_body_for_422(spec: dict) -> dict:
    """Make every 422 in the spec the ErrorBody our handler sends, not FastAPI's default.

    FastAPI documents a route that declares no 422 itself with its HTTPValidationError schema
    ({"detail": [...]}), which this service never sends (app.errors rewrites validation errors).
    """
    schemas = spec.setdefault("components", {}).setdefault("schemas", {})
    if "ErrorBody" not in schemas:
        from .schemas.errors import ErrorBody

        body = ErrorBody.model_json_schema(ref_template="#/components/schemas/{model}")
        schemas.update(body.pop("$defs", {}))
        schemas["ErrorBody"] = body
    default = "#/components/schemas/HTTPValidationError"
    for ops in spec.get("paths", {}).values():
        for op in ops.values():
            response = op.get("responses", {}).get("422") if isinstance(op, dict) else None
            media = (response or {}).get("content", {}).get("application/json", {})
            if media.get("schema", {}).get("$ref") == default:
                media["schema"] = {"$ref": "#/components/schemas/ErrorBody"}
                response["description"] = "Invalid input: the body names the field and says what is wrong."
    if default not in json.dumps(spec):
        schemas.pop("HTTPValidationError", None)
        if "#/components/schemas/ValidationError" not in json.dumps(spec):
            schemas.pop("ValidationError", None)
    return spec


def add_components(spec: dict, models) -> dict:
    """Add models (and the models they use) to components/schemas: bodies read by hand (POST
    /v1/batch/stability reads JSON or CSV itself) refer to them by $ref, so a generated client
    gets the one named model, not an inline duplicate."""
    schemas = spec.setdefault("components", {}).setdefault("schemas", {})
    for model in models:
        if model.__name__ in schemas:
            continue
        body = model.model_json_schema(ref_template="#/components/schemas/{model}")
        for name, sub in body.pop("$defs", {}).items():
            schemas.setdefault(name, sub)
        schemas[model.__name__] = body
    return spec


def _walk(node, visit):
    if isinstance(node, dict):
        for key, value in list(node.items()):
            node[key] = _walk(value, visit)
        return visit(node)
    if isinstance(node, list):
        return [_walk(v, visit) for v in node]
    return node


def name_enums(spec: dict) -> dict:
    """Give every inline enum of strings one named component, reused wherever the same values occur.

    A generator makes a class per inline enum (three for the one plot format, and a ``*Type0`` class
    for ``anyOf [enum, null]``); with a $ref it makes one. The name is NAMED_ENUMS[values] when listed,
    else the values in CamelCase joined (``SvgPng``) -- stable, since the values are.
    """
    schemas = spec.setdefault("components", {}).setdefault("schemas", {})

    def visit(node):
        values = node.get("enum")
        if node.get("type") != "string" or not isinstance(values, list) or "$ref" in node or len(values) < 2:
            return node
        key = tuple(values)
        name = NAMED_ENUMS.get(key) or "".join(v.replace("_", " ").title().replace(" ", "") for v in values)
        schemas.setdefault(name, {"type": "string", "enum": values, "title": name})
        ref = {"$ref": f"#/components/schemas/{name}"}
        rest = {k: v for k, v in node.items() if k not in ("enum", "type", "title")}
        return {**rest, **ref} if rest else ref

    for path_item in spec.get("paths", {}).values():
        _walk(path_item, visit)
    for name in list(schemas):
        if "enum" not in schemas[name]:  # an enum component is the target, not a use
            schemas[name] = _walk(schemas[name], visit)
    return spec


NAMED_ENUMS = {
    ("svg", "png"): "ImageFormat",
    ("json", "svg", "png"): "ChartFormat",
    ("csv", "arrow", "parquet"): "TableFormat",
    ("csv", "ndjson"): "RunsFormat",
    ("csv", "ndjson", "arrow", "parquet"): "RunsFormat",  # once the run table also comes as Arrow/Parquet
    ("json", "csv", "arrow", "parquet"): "ResultFormat",
    ("aligned_dipole", "tilted_dipole", "igrf"): "MagneticFieldModel",
    ("constant_body", "constant_lvlh"): "ConstantTorqueKind",
    ("harmonic_body", "harmonic_lvlh"): "HarmonicTorqueKind",
    ("euler_123", "euler_321", "euler_313", "quaternion_scalar_first", "quaternion_scalar_last", "dcm"):
        "AttitudeRepresentation",
    ("fixed", "normal", "uniform", "grid"): "DistributionKind",
    ("gravity_gradient", "none"): "SimulateTorque",
    ("gravity_gradient", "torque_free"): "LinearModelName",
    ("lvlh", "vvlh", "hill", "rtn", "rsw"): "AttitudeFrame",
    ("max_angle", "bounded", "linear_verdict", "jacobi_drift"): "SweepMetric",
    ("nonlinear", "linear"): "SimulateModel",
    ("ok", "degraded"): "HealthStatus",
    ("pitch", "roll_yaw", "both"): "LostMotion",
    ("principal_moments", "tensor", "mass_model"): "InertiaKind",
    ("queued", "running", "done", "failed", "cancelled", "interrupted"): "SweepState",
    ("rad", "deg"): "AngleUnit",
    ("rate", "spherical"): "DamperKind",
    ("real", "oscillatory"): "DivergenceKind",
    ("stable", "neutral", "unstable"): "Verdict",
    ("x", "y", "z"): "BodyAxis",
    ("x", "y", "z", "combined"): "AxisOrCombined",
    ("added_mass_kg", "total_mass_kg", "pointing_rad", "settling_time_s", "stability_margin"): "DesignQuantity",
    ("ape", "mpe", "rpe", "pde"): "PointingIndex",
    ("temporal", "ensemble", "mixed"): "PointingInterpretation",
    ("min", "max"): "ObjectiveSense",
    ("csv", "arrow"): "EvaluationsFormat",
}
"""Names of enums whose CamelCase-joined values would read badly."""


def drop_placeholder_json(spec: dict) -> dict:
    """Remove the application/json FastAPI lists, with an empty schema, beside the media types a route
    declares itself when the route never sends JSON (GET /v1/sweeps/{job_id}/runs streams CSV or NDJSON)."""
    for ops in spec.get("paths", {}).values():
        for op in ops.values():
            for response in op.get("responses", {}).values():
                media = response.get("content", {})
                if len(media) > 1 and media.get("application/json", {}).get("schema") == {}:
                    del media["application/json"]
    return spec


def optional_parameters_not_null(spec: dict) -> dict:
    """An optional query parameter is absent or a value, never null: drop the null branch FastAPI
    writes for ``X | None = None`` (a generator otherwise types it ``None | X | Unset``)."""
    for ops in spec.get("paths", {}).values():
        for op in ops.values():
            for param in op.get("parameters", []):
                schema = param.get("schema", {})
                branches = [b for b in schema.get("anyOf", []) if b.get("type") != "null"]
                if param.get("required") or len(branches) != len(schema.get("anyOf", [])) - 1:
                    continue
                rest = {k: v for k, v in schema.items() if k != "anyOf" and not (k == "default" and v is None)}
                param["schema"] = {**branches[0], **rest} if len(branches) == 1 else {**rest, "anyOf": branches}
    return spec


def csv_bodies_on_the_table_twin(spec: dict) -> dict:
    """Declare POST /v1/batch/stability's table bodies (CSV, Arrow, Parquet) and its CSV-only query parameters
    on its table twin only.

    The server answers a CSV body with CSV by default, which the JSON call of a generated client
    cannot parse; the CSV-only parameters would sit in the JSON call's signature; and a JSON call with
    several body types is generated as code that does not import (openapi-python-client 0.2x writes an
    undefined ``Unset`` in its signature). The server still reads every table body on both paths; the spec
    sends a client that has a table to /v1/batch/stability/table.
    """
    from .schemas.batch import ORBIT_QUERY

    op = spec.get("paths", {}).get("/v1/batch/stability", {}).get("post")
    if op is None:
        return spec
    content = op.get("requestBody", {}).get("content", {})
    for media in ("text/csv", ARROW, PARQUET):
        content.pop(media, None)
    csv_only = set(ORBIT_QUERY) | {"include"}
    op["parameters"] = [p for p in op.get("parameters", []) if p["name"] not in csv_only]
    if not op["parameters"]:
        del op["parameters"]
    return spec


def binary_bodies(spec: dict) -> dict:
    """Declare every non-JSON response body as bytes (``format: binary``), whoever wrote its schema: a
    generated client then returns a file with the bytes sent, whatever the media type (SVG too)."""
    for ops in spec.get("paths", {}).values():
        for op in ops.values():
            for response in op.get("responses", {}).values():
                for media, content in response.get("content", {}).items():
                    schema = content.get("schema")
                    if media != "application/json" and schema is not None and schema.get("type") == "string":
                        schema["format"] = "binary"
    return spec


def unions_alone(spec: dict) -> None:
    """A response declared as oneOf alternatives (e.g. /v1/linear-model: circular or eccentric answer) is the
    union alone: FastAPI merges the route's response_model $ref beside it, which would make both apply."""
    for path in spec.get("paths", {}).values():
        for op in path.values():
            for response in op.get("responses", {}).values():
                for media in response.get("content", {}).values():
                    schema = media.get("schema", {})
                    if "oneOf" in schema:
                        schema.pop("$ref", None)


def postprocess(spec: dict) -> dict:
    """Every rewrite of the generated spec, in order (each idempotent)."""
    from .schemas.batch import BatchStabilityRequest

    use_error_body_for_422(spec)
    add_components(spec, [BatchStabilityRequest])
    drop_placeholder_json(spec)
    binary_bodies(spec)
    csv_bodies_on_the_table_twin(spec)
    optional_parameters_not_null(spec)
    name_enums(spec)
    unions_alone(spec)
    return spec


def install(app) -> None:
    """Serve the spec with postprocess applied (called by create_app)."""
    generate = app.openapi

    def openapi() -> dict:
        return postprocess(generate())  # generate() caches; the rewrites are idempotent

    app.openapi = openapi


def render(spec: dict) -> str:
    """Sorted, indented JSON with a final newline: the committed form."""
    return json.dumps(spec, indent=2, sort_keys=True, ensure_ascii=False) + "\n"


def current_spec() -> dict:
    from .main import create_app
    from .settings import Settings

    return create_app(Settings()).openapi()


def main(argv=None) -> int:
    args = sys.argv[1:] if argv is None else argv
    text = render(current_spec())
    if "--check" in args:
        if not SPEC_PATH.exists() or SPEC_PATH.read_text() != text:
            print(f"{SPEC_PATH} is out of date: run python -m app.openapi", file=sys.stderr)
            return 1
        print(f"{SPEC_PATH} is up to date")
        return 0
    SPEC_PATH.parent.mkdir(parents=True, exist_ok=True)
    SPEC_PATH.write_text(text)
    print(f"wrote {SPEC_PATH}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
