"""Every public function of core/ carries type annotations (mypy then checks them: `python -m mypy core`)."""

import ast
from pathlib import Path

CORE = Path(__file__).resolve().parents[2] / "core"

NOT_ANNOTATED: dict[str, str] = {"integrators/kernels.py": "the kernels' plain-numpy helpers sit among @njit code"}
"""Modules exempt as a whole, with the reason."""


def _compiled(node):
    """numba compiles @njit functions from the argument types at call time; annotations would not be used."""
    for d in node.decorator_list:
        target = d.func if isinstance(d, ast.Call) else d
        if getattr(target, "id", None) == "njit" or getattr(target, "attr", None) == "njit":
            return True
    return False


def _public_functions(tree):
    """(qualified name, node) of module-level functions and methods of module-level classes, not _private."""
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and not node.name.startswith("_"):
            yield node.name, node
        elif isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
            for sub in node.body:
                if isinstance(sub, ast.FunctionDef) and not sub.name.startswith("_"):
                    yield f"{node.name}.{sub.name}", sub


def _missing(node):
    a = node.args
    args = [x for x in a.posonlyargs + a.args + a.kwonlyargs if x.arg not in ("self", "cls")]
    args += [x for x in (a.vararg, a.kwarg) if x is not None]
    missing = [x.arg for x in args if x.annotation is None]
    if node.returns is None:
        missing.append("return")
    return missing


def test_public_core_functions_are_annotated():
    files = sorted(CORE.rglob("*.py"))
    assert files
    bad = []
    for path in files:
        rel = path.relative_to(CORE).as_posix()
        if rel in NOT_ANNOTATED:
            continue
        for name, node in _public_functions(ast.parse(path.read_text(), filename=str(path))):
            if _compiled(node):
                continue
            if missing := _missing(node):
                bad.append(f"core/{rel}:{node.lineno} {name}: no annotation for {', '.join(missing)}")
    assert not bad, "\n".join(bad)


def test_the_check_finds_an_unannotated_function():
    tree = ast.parse("def f(x, y: int = 1):\n    return x\n\nclass C:\n    def m(self) -> int:\n        return 1\n"
                     "@njit(cache=True)\ndef g(x):\n    return x\n")
    found = {name: _missing(node) for name, node in _public_functions(tree) if not _compiled(node)}
    assert found == {"f": ["x", "return"], "C.m": []}
