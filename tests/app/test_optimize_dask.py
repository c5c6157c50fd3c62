"""The seed reproduces an optimisation byte for byte inline, on the local process pool and on Dask (a real
dask.distributed.LocalCluster, 2 worker processes): the front, and every evaluation's row; with hysteresis rods
too (each evaluation a nonlinear settling run)."""

import pytest

from app.responses import dumps

from .test_optimize import FRONT, MAGNETIC, wait
from .test_sweeps_api import sweep_client

distributed = pytest.importorskip("distributed")

pytestmark = pytest.mark.slow

SPEC = {**FRONT, "algorithm": {"population": 16, "generations": 8, "seed": 21}}
MAGNETIC_SPEC = {**MAGNETIC, "algorithm": {"population": 8, "generations": 2, "seed": 13}}


def run(c, spec=SPEC):
    r = c.post("/v1/design/optimize", json=spec)
    assert r.status_code == 202, r.text
    job = wait(c, r.json()["id"], timeout=300)
    assert job["state"] == "done", job
    base = f"/v1/design/optimize/{job['id']}/evaluations"
    return job, c.get(base).content, c.get(base, params={"format": "arrow"}).content


@pytest.mark.parametrize("spec", [SPEC, MAGNETIC_SPEC], ids=["boom", "rods"])
def test_the_seed_gives_the_same_front_and_evaluations_on_every_backend(cluster, tmp_path, spec):
    with sweep_client(tmp_path / "inline.sqlite3", sweep_workers=0) as c:
        inline = run(c, spec)
    with sweep_client(tmp_path / "local.sqlite3", sweep_workers=2) as c:
        local = run(c, spec)
    with sweep_client(tmp_path / "dask.sqlite3", dask_scheduler=cluster.scheduler_address) as c:
        dask = run(c, spec)
    assert inline[0]["backend"].startswith("inline")
    assert local[0]["backend"].startswith("local process pool (2 workers")
    assert dask[0]["backend"].startswith(f"dask {cluster.scheduler_address} (2 workers")
    assert dumps(local[0]["result"]) == dumps(dask[0]["result"]) == dumps(inline[0]["result"])
    assert local[1] == dask[1] == inline[1]  # CSV: every evaluation, byte for byte
    assert local[2] == dask[2] == inline[2]  # Arrow
    assert len(local[0]["result"]["front"]) > (3 if spec is SPEC else 0)
