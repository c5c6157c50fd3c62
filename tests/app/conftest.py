"""Fixtures for the web layer: an app per settings, driven in-process by TestClient."""

import os
import tempfile
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from app.main import create_app
from app.settings import Settings

LAGRANGE = {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0}}
"""A stable (Lagrange region) design on a 500 km circular orbit."""


def make_client(**settings) -> TestClient:
    """A TestClient (use as a context manager, so the lifespan runs) for an app with these settings.

    Unless given, the sweeps database is a new file beside the one GG_SWEEPS_DB_PATH names (the
    test's tmp_path, or the suite's temporary directory for module-scoped clients; tests/conftest.py),
    so no two clients share sweeps and none resumes another's.
    """
    if "sweeps_db_path" not in settings:
        here = Path(os.environ["GG_SWEEPS_DB_PATH"]).parent
        settings["sweeps_db_path"] = str(Path(tempfile.mkdtemp(prefix="client-", dir=here)) / "sweeps.sqlite3")
    return TestClient(create_app(Settings(warm_up=False, **settings)))


@pytest.fixture(scope="module")
def client():
    with make_client() as c:
        yield c
