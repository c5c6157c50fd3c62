"""Lint and the core -> app rule, as the tools the project pins run them (pyproject.toml's config).

- ``ruff check .``: the rule set of [tool.ruff.lint] over the whole tree.
- ``lint-imports``: the contracts of [tool.importlinter] (core imports neither app nor a web
  library), on this checkout's packages (PYTHONPATH first, so not another editable install's);
  a copy of core/ with one forbidden import shows the contract can break.
"""

import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent


def tool(name: str) -> str:
    """The executable beside this interpreter, else on PATH; skip when neither has it."""
    found = BIN / name if (BIN / name).exists() else shutil.which(name)
    if found is None:
        pytest.skip(f"{name} is not installed (pinned in requirements-test.lock: make test installs it)")
    return str(found)


def run(args, cwd, **env) -> subprocess.CompletedProcess:
    return subprocess.run(args, cwd=cwd, capture_output=True, text=True, timeout=300,
                          env={**os.environ, "PYTHONPATH": str(cwd), **env})


def test_ruff_finds_nothing():
    out = run([tool("ruff"), "check", "--no-cache", "."], ROOT)
    assert out.returncode == 0, out.stdout + out.stderr


def test_core_imports_no_web_module():
    out = run([tool("lint-imports"), "--no-cache"], ROOT)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "0 broken" in out.stdout, out.stdout


def test_the_import_contract_breaks_on_a_forbidden_import(tmp_path):
    shutil.copytree(ROOT / "core", tmp_path / "core", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "app", tmp_path / "app", ignore=shutil.ignore_patterns("__pycache__", "static"))
    (tmp_path / "core" / "_leak.py").write_text("from app.settings import Settings  # noqa\n")
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
    contract = config["contracts"][0]
    lines = ["[tool.importlinter]", f"root_packages = {config['root_packages']!r}",
             f"include_external_packages = {str(config['include_external_packages']).lower()}", "",
             "[[tool.importlinter.contracts]]", *(f"{k} = {contract[k]!r}" for k in
                                                  ("name", "type", "source_modules", "forbidden_modules"))]
    (tmp_path / "pyproject.toml").write_text("\n".join(lines).replace("'", '"') + "\n")
    out = run([tool("lint-imports"), "--no-cache"], tmp_path)
    assert out.returncode == 1, out.stdout + out.stderr
    assert "1 broken" in out.stdout and "core._leak -> app.settings" in out.stdout, out.stdout
