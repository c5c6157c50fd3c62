"""The web layer's rooms: app/schemas/ holds models only; /v1/simulate reads parse -> compute -> format."""

import ast
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

import app.simulate_output
import app.simulation
from app.main import create_app
from app.settings import Settings

APP = Path(__file__).resolve().parents[2] / "app"

SCHEMA_ALLOWED = {"typing", "math", "dataclasses", "pydantic", "pydantic_core", "numpy", "core", "app.errors",
                  "app.schemas"}
"""What a schema module may import: pydantic models, typing, light numpy for unit conversion, core's
types, constants and validators, the error types, and each other."""
SCHEMA_FORBIDDEN_CORE = {"core.simulation.linear", "core.simulation.nonlinear", "core.integrators",
                         "core.stability.batch",
                         "core.simulation.batch", "core.sweep.runs", "core.linear.rigid_body",
                         "core.attitude.gravity_gradient",
                         "core.body.orientations"}
"""Core modules that compute (simulate, classify in bulk, sweep): routers and app modules call them, not schemas."""


def _imports(path: Path):
    """(absolute module name, line) of every import in path, relative imports resolved inside app."""
    package = ".".join(path.relative_to(APP.parent).with_suffix("").parts[:-1])
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            yield from ((alias.name, node.lineno) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                yield ".".join(base + ([node.module] if node.module else [])), node.lineno
            else:
                yield node.module or "", node.lineno


def _allowed(module: str) -> bool:
    if any(module == c or module.startswith(c + ".") for c in SCHEMA_FORBIDDEN_CORE):
        return False
    return any(module == a or module.startswith(a + ".") for a in SCHEMA_ALLOWED)


def test_schemas_import_only_models_types_and_each_other():
    files = sorted((APP / "schemas").glob("*.py"))
    assert len(files) > 10
    bad = [f"{p.relative_to(APP.parent)}:{line} imports {module}"
           for p in files for module, line in _imports(p) if not _allowed(module)]
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("module", ["orjson", "csv", "fastapi.exceptions", "app.responses", "app.cost",
                                    "core.stability.batch", "core.simulation.nonlinear"])
def test_the_schema_rule_can_fail(module):
    assert not _allowed(module)


def test_simulate_router_parses_computes_once_and_formats_in_one_module():
    imported = {m for m, _ in _imports(APP / "routers" / "simulate.py")}
    core = [m for m in imported if m == "core" or m.startswith("core.")]
    assert not core, f"the router calls core through app.simulation, found imports of {core}"
    assert {m for m in imported if m.startswith("app.schemas")} == {"app.schemas.simulate", "app.schemas.errors"}
    assert {"app.simulation", "app.simulate_output"} <= imported


@pytest.mark.parametrize("model", ["nonlinear", "linear"])
@pytest.mark.parametrize("accept", ["application/json", "text/csv"])
def test_a_simulate_request_calls_the_core_simulator_once_and_formats_once(monkeypatch, tmp_path, model, accept):
    calls = {"core": 0, "format": 0}

    def counted(fn, key):
        def wrapper(*args, **kwargs):
            calls[key] += 1
            return fn(*args, **kwargs)
        return wrapper

    monkeypatch.setattr(app.simulation, "simulate_nonlinear", counted(app.simulation.simulate_nonlinear, "core"))
    monkeypatch.setattr(app.simulation, "simulate_linear", counted(app.simulation.simulate_linear, "core"))
    monkeypatch.setattr(app.simulate_output, "series_columns", counted(app.simulate_output.series_columns, "format"))
    body = {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0},
            "initial": {"alpha_deg": [1.0, 1.0, 1.0]}, "duration": {"orbits": 0.1}, "samples": 11, "model": model}
    with TestClient(create_app(Settings(warm_up=False, sweeps_db_path=str(tmp_path / "sweeps.sqlite3")))) as c:
        r = c.post("/v1/simulate", json=body, headers={"Accept": accept})
    assert r.status_code == 200, r.text
    assert calls == {"core": 1, "format": 1}
