"""Write the committed OpenAPI spec: ``python -m app.openapi`` (``--check`` only compares).

The spec does not depend on the settings, so any environment renders the same file.
"""

import json
import sys
from pathlib import Path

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


def install(app) -> None:
    """Serve the spec with use_error_body_for_422 applied (called by create_app)."""
    generate = app.openapi

    def openapi() -> dict:
        return use_error_body_for_422(generate())  # generate() caches; the rewrite is idempotent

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
