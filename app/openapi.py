"""Write the committed OpenAPI spec: ``python -m app.openapi`` (``--check`` only compares).

The spec does not depend on the settings, so any environment renders the same file.
"""

import json
import sys
from pathlib import Path

SPEC_PATH = Path(__file__).resolve().parent.parent / "openapi" / "openapi.json"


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
