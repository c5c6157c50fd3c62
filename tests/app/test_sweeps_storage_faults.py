"""Broken storage and retention: a truncated or page-damaged sweeps database, a damaged run table,
reclaiming cancelled sweeps, purging finished ones (the newest kept), vacuuming."""

import os
import time
from pathlib import Path

import pytest

from app.sweeps.store import SweepStore

from .conftest import LAGRANGE
from .test_sweeps_api import STRADDLE, sweep_client, wait

SMALL = {**STRADDLE, "runs": 10, "samples": 51, "duration": {"orbits": 1}}


def db_bytes(db: Path) -> int:
    """The database file and its write-ahead log (bytes)."""
    return sum(p.stat().st_size for p in (db, Path(f"{db}-wal")) if p.exists())


def make_db(db: Path, spec=SMALL) -> dict:
    """A database holding one finished sweep; returns its job."""
    with sweep_client(db, sweep_workers=0, sweep_chunk_runs=5) as c:
        job = wait(c, c.post("/v1/sweeps", json=spec).json()["id"])
        assert job["state"] == "done"
    assert not Path(f"{db}-wal").exists()  # the last connection checkpointed: everything is in db
    return job


def assert_degraded(c, db: Path, job_id: str):
    health = c.get("/healthz").json()
    assert health["status"] == "degraded", health
    reason = health["degraded"]["sweeps"]
    assert reason.startswith("sweeps are unavailable: the sweeps database failed its check") and ".corrupt-" in reason
    assert str(db.parent) not in reason  # the server's paths go to its log, not to clients
    assert c.post("/v1/stability", json=LAGRANGE).status_code == 200  # stateless endpoints work
    for method, path, body in (("POST", "/v1/sweeps", SMALL), ("GET", f"/v1/sweeps/{job_id}", None),
                               ("GET", f"/v1/sweeps/{job_id}/runs", None), ("GET", "/v1/sweeps", None)):
        r = c.request(method, path, json=body)
        assert r.status_code == 503, (method, path, r.text)
        assert r.json()["detail"] == reason and r.headers["retry-after"] == "60"
    moved = [p for p in db.parent.glob(db.name + ".corrupt-*") if not p.name.endswith(("-wal", "-shm"))]
    assert len(moved) == 1 and not db.exists()  # moved aside, kept for recovery
    metrics = c.get("/metrics").text
    assert 'gg_sweeps_storage_faults_total{kind="moved_aside"} 1.0' in metrics
    assert "gg_sweeps_degraded 1.0" in metrics


def test_a_truncated_database_leaves_the_service_up_and_sweeps_503(tmp_path):
    db = tmp_path / "sweeps.sqlite3"
    job = make_db(db)
    with open(db, "r+b") as f:
        f.truncate(db.stat().st_size // 2 + 100)
    with sweep_client(db, sweep_workers=0) as c:
        assert_degraded(c, db, job["id"])


def test_a_database_with_damaged_pages_leaves_the_service_up_and_sweeps_503(tmp_path):
    db = tmp_path / "sweeps.sqlite3"
    job = make_db(db)
    page = 4096
    with open(db, "r+b") as f:  # garbage over every page but the header page
        size = db.stat().st_size
        for offset in range(page, size, page):
            f.seek(offset)
            f.write(os.urandom(page // 2))
    with sweep_client(db, sweep_workers=0) as c:
        assert_degraded(c, db, job["id"])


def test_with_recreate_a_fresh_database_is_started(tmp_path):
    db = tmp_path / "sweeps.sqlite3"
    make_db(db)
    db.write_bytes(db.read_bytes()[:5000])
    with sweep_client(db, sweep_workers=0, sweeps_recreate_corrupt_db=True) as c:
        assert c.get("/healthz").json() == {"status": "ok"}
        assert wait(c, c.post("/v1/sweeps", json=SMALL).json()["id"])["state"] == "done"
    assert len([p for p in tmp_path.glob("sweeps.sqlite3.corrupt-*") if not p.name.endswith(("-wal", "-shm"))]) == 1


def test_a_damaged_run_table_is_a_503_never_a_200(tmp_path):
    """Bytes of one stored result changed in place: the pages stay well formed (SQLite's check
    passes), but the chunk's checksum does not, so the table is refused before its status line."""
    db = tmp_path / "sweeps.sqlite3"
    job = make_db(db)
    store = SweepStore(db)
    blob = store._conn().execute("SELECT metrics FROM chunks WHERE job_id = ? AND idx = 1", (job["id"],)).fetchone()[0]
    store.close()
    data = bytearray(db.read_bytes())
    at = data.find(blob)
    assert at > 0 and data.find(blob, at + 1) < 0
    data[at + 9] ^= 0x40  # one bit of one float
    db.write_bytes(bytes(data))
    with sweep_client(db, sweep_workers=0) as c:
        assert c.get("/healthz").json() == {"status": "ok"}  # the file itself is well formed
        assert c.get(f"/v1/sweeps/{job['id']}").status_code == 200  # the job and its summary are readable
        r = c.get(f"/v1/sweeps/{job['id']}/runs")
        assert r.status_code == 503, r.text[:200]
        assert r.json()["detail"] == (f"the run table cannot be served: chunk 1 of sweep {job['id']}: its stored "
                                      "metrics do not match their checksum; the sweeps database is damaged "
                                      "(see /healthz)")
        assert 'gg_sweeps_storage_faults_total{kind="damaged_table"} 1.0' in c.get("/metrics").text


def start_and_cancel(c, runs: int) -> dict:
    job = c.post("/v1/sweeps", json={**STRADDLE, "runs": runs}).json()
    deadline = time.monotonic() + 60
    while c.get(f"/v1/sweeps/{job['id']}").json()["progress"]["chunks_total"] == 0:  # inputs not stored yet
        assert time.monotonic() < deadline
        time.sleep(0.02)
    assert c.delete(f"/v1/sweeps/{job['id']}").status_code == 200
    return wait(c, job["id"])


def test_submit_and_cancel_rounds_leave_the_database_size_flat(tmp_path):
    """200,000 runs' inputs (about 14 MB) stored then cancelled, three times: the unrun inputs are
    deleted at once and their pages reused, so the file does not grow round after round."""
    db = tmp_path / "sweeps.sqlite3"
    sizes = []
    with sweep_client(db, sweep_workers=0, sweep_chunk_runs=1000, sweeps_vacuum_min_bytes=1 << 40) as c:
        for _ in range(3):
            job = start_and_cancel(c, 200_000)
            assert job["state"] == "cancelled"
            store = c.app.state.sweeps.store
            kept = store._conn().execute("SELECT COUNT(*) FROM chunks WHERE job_id = ?", (job["id"],)).fetchone()[0]
            assert kept == job["progress"]["chunks_done"]  # only the chunks that ran are kept
            sizes.append(db_bytes(db))
    print("database + WAL after each round (MB):", [round(s / 1e6, 1) for s in sizes])
    assert max(sizes[1:]) <= sizes[0] * 1.10 + (1 << 20), sizes  # flat: within 10 % + 1 MiB of round one


def test_the_database_is_vacuumed_when_it_pays(tmp_path):
    db = tmp_path / "sweeps.sqlite3"
    with sweep_client(db, sweep_workers=0, sweep_chunk_runs=1000, sweeps_vacuum_min_bytes=1 << 20) as c:
        start_and_cancel(c, 200_000)
        deadline = time.monotonic() + 30
        while db_bytes(db) > 4 << 20:  # the runner's housekeeping after the cancelled job
            assert time.monotonic() < deadline, db_bytes(db)
            time.sleep(0.05)
        assert c.app.state.sweeps.store.sizes()["free_bytes"] < 1 << 20


def test_a_size_budget_purges_the_oldest_finished_sweeps_and_keeps_the_newest(tmp_path):
    with sweep_client(tmp_path / "db.sqlite3", sweep_workers=0, sweeps_keep_bytes=1) as c:
        ids = []
        for _ in range(3):
            job_id = c.post("/v1/sweeps", json=SMALL).json()["id"]
            assert wait(c, job_id)["state"] == "done"
            ids.append(job_id)
        deadline = time.monotonic() + 30
        while any(c.get(f"/v1/sweeps/{i}").status_code != 404 for i in ids[:2]):
            assert time.monotonic() < deadline
            time.sleep(0.05)
        assert c.get(f"/v1/sweeps/{ids[2]}").json()["state"] == "done"
        assert c.get(f"/v1/sweeps/{ids[2]}/runs").text.count("\n") == 11
        assert [s["id"] for s in c.get("/v1/sweeps").json()["sweeps"]] == [ids[2]]


def test_a_time_budget_purges_every_finished_sweep_older_than_it(tmp_path):
    db = tmp_path / "sweeps.sqlite3"
    old = make_db(db)
    store = SweepStore(db)
    try:
        finished = store.get(old["id"]).finished_at
        assert store.purge(keep_s=100.0, keep_bytes=1 << 30, now=finished + 99.0) == []
        assert store.purge(keep_s=100.0, keep_bytes=1 << 30, now=finished + 101.0) == [old["id"]]
        assert store.get(old["id"]) is None
        assert store._conn().execute("SELECT COUNT(*) FROM chunks").fetchone()[0] == 0
    finally:
        store.close()


def test_delete_removes_a_done_sweep(tmp_path):
    with sweep_client(tmp_path / "db.sqlite3", sweep_workers=0) as c:
        job_id = c.post("/v1/sweeps", json=SMALL).json()["id"]
        assert wait(c, job_id)["state"] == "done"
        assert c.delete(f"/v1/sweeps/{job_id}").status_code == 204
        assert c.get(f"/v1/sweeps/{job_id}/runs").status_code == 404


@pytest.mark.parametrize("state", ["failed", "cancelled"])
def test_a_failed_or_cancelled_sweep_keeps_only_the_chunks_that_ran(tmp_path, state):
    db = tmp_path / "sweeps.sqlite3"
    store = SweepStore(db)
    try:
        import numpy as np

        job = store.create({"x": 1}, {"quantities": ["a"]}, 10)
        store.write_inputs(job.id, np.zeros((10, 1)), 2)
        store.save_chunk(job.id, 0, np.zeros((2, 3)), [])
        store.update(job.id, state=state)
        assert store.reclaim(job.id) == 4
        assert [r[0] for r in store._conn().execute("SELECT idx FROM chunks")] == [0]
    finally:
        store.close()


def test_a_database_that_cannot_be_opened_is_left_alone_and_sweeps_503(tmp_path):
    blocker = tmp_path / "not-a-directory"
    blocker.write_text("a file where the database's directory should be")
    db = blocker / "sweeps.sqlite3"
    with sweep_client(db, sweep_workers=0) as c:
        r = c.post("/v1/sweeps", json=SMALL)
        assert r.status_code == 503
        assert r.json()["detail"].startswith("sweeps are unavailable: the sweeps database cannot be opened (")
        assert str(tmp_path) not in r.text  # the server's paths go to its log, not to clients
        assert r.json()["detail"].endswith("fix the storage (GG_SWEEPS_DB_PATH) and restart the server")
        assert c.get("/healthz").json()["degraded"]["sweeps"] == r.json()["detail"]
        assert c.post("/v1/stability", json=LAGRANGE).status_code == 200
    assert blocker.read_text().startswith("a file")  # nothing moved or overwritten
