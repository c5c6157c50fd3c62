"""The one-way dependency: core/ is pure numerics and never imports the web layer."""

import ast
from pathlib import Path

CORE = Path(__file__).resolve().parents[1] / "core"
FORBIDDEN = {"app", "fastapi", "pydantic", "pydantic_settings", "starlette", "uvicorn", "httpx", "orjson", "anyio"}


def _imports(path: Path):
    tree = ast.parse(path.read_text(), filename=str(path))
    depth = len(path.relative_to(CORE).parts)  # a relative import may not climb out of core/
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name.split(".")[0], node.lineno
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0:
                yield (node.module or "").split(".")[0], node.lineno
            elif node.level >= depth + 1:
                yield "<outside core>", node.lineno


def test_core_imports_no_web_module():
    files = sorted(CORE.rglob("*.py"))
    assert files
    bad = [f"{p.relative_to(CORE.parent)}:{line} imports {name}"
           for p in files for name, line in _imports(p) if name in FORBIDDEN or name == "<outside core>"]
    assert not bad, "\n".join(bad)
