"""Fixtures for the web layer: an app per settings, driven in-process by TestClient."""

import os
import tempfile
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from app.main import WARM_UP_MODULES, create_app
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


@pytest.fixture(scope="session", autouse=True)
def _compiled_kernels():
    """Every compiled kernel loaded, or on a cold numba cache compiled (~15 s on a quiet machine, a minute on a
    loaded one), once before any app test: the apps here run with warm_up=False, and a request that compiled
    would spend that inside its GG_COMPUTE_TIMEOUT_S and answer 503 on a busy machine."""
    for module in WARM_UP_MODULES:
        module.warm_up()


@pytest.fixture(scope="module")
def client():
    with make_client() as c:
        yield c


@pytest.fixture(scope="module")
def cluster():
    """A dask.distributed.LocalCluster of 2 worker processes, 1 thread each, for a module's Dask tests (skipped
    where distributed is not installed)."""
    distributed = pytest.importorskip("distributed")
    c = distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None,
                                 silence_logs=40)
    try:
        yield c
    finally:
        c.close()
