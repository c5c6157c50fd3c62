"""The Dask backend on a real dask.distributed.LocalCluster (2 worker processes, 1 thread each):
the same run table as the local backend, also when a worker process is killed mid-sweep."""

import os
import signal
import time

import pytest

from .test_sweeps_api import STRADDLE, run_table, sweep_client, wait

distributed = pytest.importorskip("distributed")

pytestmark = pytest.mark.slow

SPEC = {**STRADDLE, "runs": 1500, "seed": 5}


@pytest.fixture(scope="module")
def local_table(tmp_path_factory):
    with sweep_client(tmp_path_factory.mktemp("local") / "db.sqlite3", sweep_workers=2, sweep_chunk_runs=40) as c:
        return run_table(c, SPEC)


def test_dask_gives_the_local_backends_numbers(cluster, local_table, tmp_path):
    with sweep_client(tmp_path / "db.sqlite3", dask_scheduler=cluster.scheduler_address, sweep_chunk_runs=25) as c:
        job, body = run_table(c, SPEC)
    assert job["backend"].startswith(f"dask {cluster.scheduler_address} (2 workers")
    assert body == local_table[1]
    assert job["summary"] == local_table[0]["summary"]


def test_a_worker_killed_mid_sweep_changes_nothing(cluster, local_table, tmp_path):
    with distributed.Client(cluster.scheduler_address, set_as_default=False) as client:
        pids = client.run(os.getpid)  # worker address -> process id
        with sweep_client(tmp_path / "db.sqlite3", dask_scheduler=cluster.scheduler_address,
                          sweep_chunk_runs=10) as c:
            job_id = c.post("/v1/sweeps", json=SPEC).json()["id"]
            deadline = time.monotonic() + 60
            while (job := c.get(f"/v1/sweeps/{job_id}").json())["progress"]["chunks_done"] < 5:
                assert time.monotonic() < deadline and job["state"] in ("queued", "running"), job
                time.sleep(0.01)
            victim = sorted(pids.values())[0]
            os.kill(victim, signal.SIGKILL)
            at_kill = c.get(f"/v1/sweeps/{job_id}").json()["progress"]
            job = wait(c, job_id)
            body = c.get(f"/v1/sweeps/{job_id}/runs").content
        assert at_kill["chunks_done"] < at_kill["chunks_total"], "the sweep ended before the kill"
        client.wait_for_workers(2, timeout=60)  # the nanny started a new worker process
        assert victim not in client.run(os.getpid).values()
    assert job["state"] == "done", job
    assert body == local_table[1]
    assert job["summary"] == local_table[0]["summary"]
