"""The house's shape, as tests, so it cannot drift: file sizes, who imports whom, one DOP853 loop.

core never importing the web layer is import-linter's contract ([tool.importlinter] in
pyproject.toml, run by tests/test_lint.py); the rest is here. Each known exception is listed with
its size or its import, so the list can only shrink: a listed file that grows, or a new file over a
limit, fails; so does an exception that no longer applies (take it off the list).
"""

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

CORE_MAX_LINES = 600
SCHEMA_MAX_LINES = 400
CORE_OVERSIZE: dict[str, int] = {}
"""Core files over the limit, at most this long, until they are split (the DOP853 tableau is data, not code,
and is well under it)."""
DOP853_LOOPS = {"core/integrators/loop.py"}
"""The one module that steps the DOP853 tableau: every right-hand side runs on its loop."""


def _lines(path: Path) -> int:
    return len(path.read_text().splitlines())


def _py(folder: str) -> list[Path]:
    return sorted(p for p in (ROOT / folder).rglob("*.py") if "__pycache__" not in p.parts)


def _rel(path: Path) -> str:
    return path.relative_to(ROOT).as_posix()


def test_core_files_stay_under_the_limit():
    over = {_rel(p): _lines(p) for p in _py("core") if _lines(p) > CORE_MAX_LINES}
    grown = {f: n for f, n in over.items() if n > CORE_OVERSIZE.get(f, CORE_MAX_LINES)}
    assert not grown, f"core files over {CORE_MAX_LINES} lines (or an exception grown): {grown}; split them"
    assert set(CORE_OVERSIZE) <= set(over), f"no longer over the limit, take off CORE_OVERSIZE: " \
                                            f"{set(CORE_OVERSIZE) - set(over)}"


def test_schema_modules_stay_under_the_limit():
    over = {_rel(p): _lines(p) for p in _py("app/schemas") if _lines(p) > SCHEMA_MAX_LINES}
    assert not over, f"schema modules over {SCHEMA_MAX_LINES} lines: {over}; split them by subject"


def _router_imports(path: Path) -> set[str]:
    """The routers a router module imports (relative imports within app/routers)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level == 1:
            if node.module:
                out.add(node.module.split(".")[0])
            else:
                out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("app.routers."):
            out.add(node.module.split(".")[2])
    return out - {"__init__"}


def test_no_router_imports_another_router():
    found = {(_rel(p), name) for p in _py("app/routers") for name in _router_imports(p)}
    assert not found, f"router-to-router imports: {found}; move the shared piece to core, app/responses or " \
                      "app/pictures"


def test_the_dop853_loop_is_not_written_again():
    """A module that steps the tableau imports it; only the listed ones may."""
    users = set()
    for p in _py("core"):
        tree = ast.parse(p.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.endswith("dop853_tableau"):
                users.add(_rel(p))
    users.discard("core/integrators/__init__.py")  # re-exports the tableau, steps nothing
    assert users <= DOP853_LOOPS, f"a new DOP853 loop in {users - DOP853_LOOPS}: use core/integrators/loop.py"
    assert DOP853_LOOPS <= users, f"gone, take off DOP853_LOOPS: {DOP853_LOOPS - users}"


def test_the_import_check_sees_each_way_of_importing_a_router(tmp_path):
    router = tmp_path / "r.py"
    router.write_text("from . import eccentric\nfrom .plots import x\nfrom app.routers.stability import y\n"
                      "from ..schemas import z\nfrom . import __init__\n")
    assert _router_imports(router) == {"eccentric", "plots", "stability"}


CORE_TOP_LEVEL = {"__init__.py", "constants.py", "errors.py", "orbit.py", "_types.py", "_records.py", "_validate.py"}
"""The only modules directly in core/: what every package shares. A capability is a package."""


def test_core_is_packages_by_capability():
    loose = {p.name for p in (ROOT / "core").glob("*.py")} - CORE_TOP_LEVEL
    assert not loose, f"modules directly in core/: {sorted(loose)}; put each in the package of its capability"
    for pkg in (p for p in (ROOT / "core").iterdir() if p.is_dir() and p.name != "__pycache__"):
        init = pkg / "__init__.py"
        assert init.exists() and ast.get_docstring(ast.parse(init.read_text())), \
            f"core/{pkg.name}/__init__.py must exist and say what the package holds"


def test_the_public_api_resolves_and_import_core_stays_cheap():
    import subprocess
    import sys

    code = ("import sys, core; light = 'numba' not in sys.modules and 'scipy' not in sys.modules; "
            "[getattr(core, n) for n in core.__all__]; print(light, len(core.__all__))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    light, count = out.stdout.split()
    assert light == "True", "import core must not load scipy or numba: the public names load lazily"
    assert int(count) > 20


def _imported_modules(path: Path) -> set[str]:
    """Absolute module names a file imports (import x.y; from x.y import z)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module)
    return out


def test_reference_models_are_test_code():
    """The reference models (tests/reference/) check the service; the service never runs them."""
    users = {_rel(p) for folder in ("core", "app") for p in _py(folder)
             if any(m == "tests" or m.startswith("tests.") for m in _imported_modules(p))}
    assert not users, f"app/ or core/ import test code: {users}"


MODULE_MAP = ROOT / "docs" / "operations.md"


def module_map_names(text: str) -> set[str]:
    """The core/ and app/ paths the module map (the first code block of docs/operations.md's Development
    section) names, as written: 'core/body/', 'app/main.py', ..."""
    section = text.split("## Development", 1)[1]
    block = section.split("```", 2)[1]
    return set(re.findall(r"(?<![\w./])((?:core|app)/[\w./]*\w/?)", block))


def _tree_names() -> set[str]:
    """What the map must name: every core package and public top-level core module, every app module and
    app package (or folder)."""
    names = set()
    for folder in ("core", "app"):
        for p in sorted((ROOT / folder).iterdir()):
            if p.name.startswith(("_", ".")):
                continue
            if p.is_dir():
                names.add(f"{folder}/{p.name}/")
            elif p.suffix == ".py":
                names.add(f"{folder}/{p.name}")
    return names


def test_the_module_map_names_the_tree():
    named = module_map_names(MODULE_MAP.read_text())
    missing = {n for n in named if not (ROOT / n).exists()}
    assert not missing, f"docs/operations.md's module map names what does not exist: {sorted(missing)}"
    unnamed = _tree_names() - named
    assert not unnamed, f"docs/operations.md's module map does not name: {sorted(unnamed)}"


def test_the_module_map_check_reads_paths_only():
    text = ("## Development\n\n```\ncore/body/    inertia (from core import x)\n"
            "app/main.py   app; app/pictures/http.py: y\ntests/core/, tests/app/\n```\n")
    assert module_map_names(text) == {"core/body/", "app/main.py", "app/pictures/http.py"}
