"""A sweep's run table streamed while the sweep is deleted is still whole: the stream reads one
snapshot of the store (a read transaction held for the whole stream), so a DELETE, or a purge,
never cuts a 200 short.

The sweeps are written into the store here (inputs and metrics of random numbers, through
SweepStore.write_inputs and save_chunk), not computed: the table only has to be large enough that
the server is still writing it when the DELETE arrives (loopback socket buffers hold a few MB).
"""

import csv
import io
import json
import sqlite3
import time
import uuid

import httpx
import numpy as np
import pytest

from app.sweeps.store import SweepStore
from core.sweep.inputs import QUANTITIES
from core.sweep.runs import VALUE_COLUMNS

from .server_process import uvicorn_server

META = {"layout": "moments", "quantities": list(QUANTITIES), "metrics": ["max_angle"], "grid_points": 1}
SUCCESS = VALUE_COLUMNS.index("integrator_success")


def insert_finished_sweep(store: SweepStore, runs: int, chunk_runs: int, seed: int = 3):
    """A done sweep of runs random rows in chunks of chunk_runs, written into the store; (id, inputs, metrics)."""
    rng = np.random.default_rng(seed)
    inputs = rng.uniform(-1.0, 1.0, (runs, len(QUANTITIES)))
    metrics = rng.uniform(0.0, 1.0, (runs, len(VALUE_COLUMNS)))
    metrics[:, SUCCESS] = 1.0
    job_id = uuid.uuid4().hex
    now = time.time()
    with sqlite3.connect(store.path, isolation_level=None) as c:
        c.execute("INSERT INTO jobs (id, seq, created_at, started_at, finished_at, state, spec, meta, runs_total) "
                  "VALUES (?, (SELECT COALESCE(MAX(seq), 0) + 1 FROM jobs), ?, ?, ?, 'done', '{}', ?, ?)",
                  (job_id, now, now, now, json.dumps({**META, "runs_per_point": runs}), runs))
    c.close()
    store.write_inputs(job_id, inputs, chunk_runs)
    for idx, start in enumerate(range(0, runs, chunk_runs)):
        store.save_chunk(job_id, idx, metrics[start:start + chunk_runs], [])
    return job_id, inputs, metrics


def test_a_snapshot_taken_before_a_delete_reads_every_chunk(tmp_path):
    store = SweepStore(tmp_path / "sweeps.sqlite3")
    try:
        job_id, inputs, metrics = insert_finished_sweep(store, runs=600, chunk_runs=100)
        chunks = store.iter_chunks(job_id, len(QUANTITIES), len(VALUE_COLUMNS))
        first = next(chunks)
        store.delete(job_id)  # another thread's connection, as DELETE /v1/sweeps/{id} would
        assert store.get(job_id) is None
        rest = list(chunks)
        got = [first, *rest]
        assert [c.idx for c in got] == list(range(6))
        assert np.array_equal(np.concatenate([c.inputs for c in got]), inputs)
        assert np.array_equal(np.concatenate([c.metrics for c in got]), metrics)
        # a snapshot taken after the delete holds nothing, and says the job is gone
        after = store.iter_chunks(job_id, len(QUANTITIES), len(VALUE_COLUMNS))
        assert not after.job_exists and list(after) == []
    finally:
        store.close()


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    root = tmp_path_factory.mktemp("runs-stream")
    with uvicorn_server(root, warm_up="false") as running:
        yield running, root / "sweeps.sqlite3"


@pytest.mark.slow  # a server start (about 10 s) and 20 MB tables
@pytest.mark.parametrize("fmt", ["csv", "ndjson"])
def test_deleting_a_sweep_mid_stream_leaves_the_body_whole(server, fmt):
    running, db = server
    runs, chunk_runs = 60_000, 1_000  # about 20 MB of CSV: more than loopback buffers hold
    store = SweepStore(db)
    try:
        job_id, inputs, metrics = insert_finished_sweep(store, runs, chunk_runs)
    finally:
        store.close()
    url = f"{running.base}/v1/sweeps/{job_id}"
    with httpx.Client(timeout=60.0) as client, client.stream("GET", url + "/runs", params={"format": fmt}) as r:
        assert r.status_code == 200
        stream = r.iter_raw(1024)
        head = next(stream)
        gone = httpx.delete(url, timeout=30.0)
        assert gone.status_code == 204, gone.text
        assert httpx.get(url, timeout=30.0).status_code == 404
        body = head + b"".join(stream)  # an incomplete chunked read raises here
    text = body.decode()
    if fmt == "csv":
        rows = list(csv.reader(io.StringIO(text)))
        header, rows = rows[0], rows[1:]
        run = [int(row[0]) for row in rows]
        x = np.array([[float(v) for v in row[1:1 + len(QUANTITIES)]] for row in rows])
        angle = np.array([float(row[header.index("max_rotation_rad")]) for row in rows])
    else:
        rows = [json.loads(line) for line in text.splitlines()]
        run = [row["run"] for row in rows]
        names = [n for n in rows[0] if n != "run"][:len(QUANTITIES)]
        x = np.array([[row[n] for n in names] for row in rows])
        angle = np.array([row["max_rotation_rad"] for row in rows])
    assert run == list(range(runs))
    assert np.array_equal(x, inputs)  # shortest round-trip floats: bit for bit
    assert np.array_equal(angle, metrics[:, VALUE_COLUMNS.index("max_rotation_rad")])
    assert "Traceback" not in running.log() and "TypeError" not in running.log()
