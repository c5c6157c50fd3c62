"""The sweep job store: one SQLite file (stdlib sqlite3, WAL mode, one connection per thread).

Tables
------
jobs    one row per sweep: state, the spec as JSON, progress counters, the summary as JSON.
chunks  one row per chunk of a job: its run range, its inputs (float64 bytes, drawn once,
        before anything runs) and, once it has run, its metrics (float64 bytes) and errors.

A job's inputs and every finished chunk are committed as they happen, so a stopped server
loses at most the chunks that were running; at the next start they are run again.
"""

import json
import os
import sqlite3
import threading
import time
import uuid
from dataclasses import dataclass
from pathlib import Path

import numpy as np

SCHEMA = """
CREATE TABLE IF NOT EXISTS jobs (
    id TEXT PRIMARY KEY,
    seq INTEGER NOT NULL,
    created_at REAL NOT NULL,
    started_at REAL,
    finished_at REAL,
    state TEXT NOT NULL,
    spec TEXT NOT NULL,
    meta TEXT NOT NULL DEFAULT '{}',
    runs_total INTEGER NOT NULL,
    runs_done INTEGER NOT NULL DEFAULT 0,
    chunks_total INTEGER NOT NULL DEFAULT 0,
    chunks_done INTEGER NOT NULL DEFAULT 0,
    inputs_ready INTEGER NOT NULL DEFAULT 0,
    width INTEGER NOT NULL DEFAULT 0,
    cancel_requested INTEGER NOT NULL DEFAULT 0,
    resumed INTEGER NOT NULL DEFAULT 0,
    backend TEXT,
    rate_runs_s REAL,
    error TEXT,
    summary TEXT
);
CREATE INDEX IF NOT EXISTS jobs_state ON jobs (state, seq);
CREATE TABLE IF NOT EXISTS chunks (
    job_id TEXT NOT NULL,
    idx INTEGER NOT NULL,
    start INTEGER NOT NULL,
    stop INTEGER NOT NULL,
    inputs BLOB NOT NULL,
    metrics BLOB,
    errors TEXT,
    done_at REAL,
    PRIMARY KEY (job_id, idx)
);
"""

ACTIVE = ("queued", "running")
FINAL = ("done", "failed", "cancelled", "interrupted")


@dataclass(frozen=True)
class Job:
    id: str
    created_at: float
    started_at: float | None
    finished_at: float | None
    state: str
    spec: dict
    meta: dict
    runs_total: int
    runs_done: int
    chunks_total: int
    chunks_done: int
    inputs_ready: bool
    width: int
    cancel_requested: bool
    resumed: int
    backend: str | None
    rate_runs_s: float | None
    error: str | None
    summary: dict | None


@dataclass(frozen=True)
class Chunk:
    idx: int
    start: int
    stop: int
    inputs: np.ndarray
    metrics: np.ndarray | None
    errors: list | None


def _job(row) -> Job:
    return Job(
        id=row["id"], created_at=row["created_at"], started_at=row["started_at"], finished_at=row["finished_at"],
        state=row["state"], spec=json.loads(row["spec"]), meta=json.loads(row["meta"]),
        runs_total=row["runs_total"], runs_done=row["runs_done"],
        chunks_total=row["chunks_total"], chunks_done=row["chunks_done"], inputs_ready=bool(row["inputs_ready"]),
        width=row["width"], cancel_requested=bool(row["cancel_requested"]), resumed=row["resumed"],
        backend=row["backend"], rate_runs_s=row["rate_runs_s"], error=row["error"],
        summary=None if row["summary"] is None else json.loads(row["summary"]),
    )


def _array(blob, width) -> np.ndarray:
    return np.frombuffer(blob, dtype="<f8").reshape(-1, width)


class SweepStore:
    """Jobs and chunks in one SQLite file; safe to use from many threads (a connection each)."""

    def __init__(self, path):
        self.path = Path(os.path.expanduser(str(path)))
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._local = threading.local()
        self._all = []
        self._lock = threading.Lock()
        self._closed = False
        self._conn().executescript(SCHEMA)

    # --- connections -----------------------------------------------------------------------

    def _conn(self) -> sqlite3.Connection:
        c = getattr(self._local, "conn", None)
        if c is None:
            if self._closed:
                raise RuntimeError("the sweep store is closed")
            c = sqlite3.connect(self.path, timeout=30.0, isolation_level=None, check_same_thread=False)
            c.row_factory = sqlite3.Row
            c.execute("PRAGMA journal_mode=WAL")
            c.execute("PRAGMA synchronous=NORMAL")
            c.execute("PRAGMA busy_timeout=30000")
            self._local.conn = c
            with self._lock:
                self._all.append(c)
        return c

    class _Tx:
        def __init__(self, conn):
            self.conn = conn

        def __enter__(self):
            self.conn.execute("BEGIN IMMEDIATE")
            return self.conn

        def __exit__(self, kind, exc, tb):
            self.conn.execute("COMMIT" if kind is None else "ROLLBACK")
            return False

    def _tx(self):
        return self._Tx(self._conn())

    def close(self):
        """Close every thread's connection."""
        with self._lock:
            self._closed = True
            conns, self._all = self._all, []
        for c in conns:
            try:
                c.close()
            except sqlite3.Error:  # pragma: no cover - closing twice
                pass

    # --- jobs ------------------------------------------------------------------------------

    def create(self, spec: dict, meta: dict, runs_total: int, max_active: int | None = None) -> Job | None:
        """Insert a queued job; None if max_active jobs are already queued or running."""
        job_id = uuid.uuid4().hex
        with self._tx() as c:
            if max_active is not None:
                active = c.execute("SELECT COUNT(*) FROM jobs WHERE state IN ('queued', 'running')").fetchone()[0]
                if active >= max_active:
                    return None
            seq = c.execute("SELECT COALESCE(MAX(seq), 0) + 1 FROM jobs").fetchone()[0]
            c.execute(
                "INSERT INTO jobs (id, seq, created_at, state, spec, meta, runs_total) "
                "VALUES (?, ?, ?, 'queued', ?, ?, ?)",
                (job_id, seq, time.time(), json.dumps(spec, sort_keys=True), json.dumps(meta, sort_keys=True),
                 int(runs_total)),
            )
        return self.get(job_id)

    def get(self, job_id: str) -> Job | None:
        row = self._conn().execute("SELECT * FROM jobs WHERE id = ?", (job_id,)).fetchone()
        return None if row is None else _job(row)

    def active_count(self) -> int:
        return self._conn().execute("SELECT COUNT(*) FROM jobs WHERE state IN ('queued', 'running')").fetchone()[0]

    def next_job(self) -> Job | None:
        """The oldest running (left unfinished by a stopped server) or queued job."""
        row = self._conn().execute(
            "SELECT * FROM jobs WHERE state IN ('running', 'queued') "
            "ORDER BY CASE state WHEN 'running' THEN 0 ELSE 1 END, seq LIMIT 1"
        ).fetchone()
        return None if row is None else _job(row)

    def orphans(self) -> list[Job]:
        rows = self._conn().execute("SELECT * FROM jobs WHERE state = 'running' ORDER BY seq").fetchall()
        return [_job(r) for r in rows]

    def update(self, job_id: str, **fields):
        if not fields:
            return
        names = ", ".join(f"{k} = ?" for k in fields)
        values = [json.dumps(v) if k == "summary" and v is not None else v for k, v in fields.items()]
        with self._tx() as c:
            c.execute(f"UPDATE jobs SET {names} WHERE id = ?", (*values, job_id))

    def request_cancel(self, job_id: str) -> Job | None:
        """Cancel: a queued job at once, a running one at its runner's next check. Returns the job."""
        with self._tx() as c:
            c.execute("UPDATE jobs SET cancel_requested = 1 WHERE id = ? AND state IN ('queued', 'running')",
                      (job_id,))
            c.execute("UPDATE jobs SET state = 'cancelled', finished_at = ? WHERE id = ? AND state = 'queued'",
                      (time.time(), job_id))
        return self.get(job_id)

    def cancel_requested(self, job_id: str) -> bool:
        row = self._conn().execute("SELECT cancel_requested FROM jobs WHERE id = ?", (job_id,)).fetchone()
        return bool(row and row[0])

    # --- chunks ----------------------------------------------------------------------------

    def write_inputs(self, job_id: str, inputs: np.ndarray, chunk_runs: int):
        """Store the drawn inputs cut into chunks; one transaction, then inputs_ready."""
        x = np.ascontiguousarray(inputs, dtype="<f8")
        n = x.shape[0]
        bounds = [(i, s, min(s + chunk_runs, n)) for i, s in enumerate(range(0, n, chunk_runs))]
        with self._tx() as c:
            c.execute("DELETE FROM chunks WHERE job_id = ?", (job_id,))
            c.executemany(
                "INSERT INTO chunks (job_id, idx, start, stop, inputs) VALUES (?, ?, ?, ?, ?)",
                [(job_id, i, s, e, x[s:e].tobytes()) for i, s, e in bounds],
            )
            c.execute("UPDATE jobs SET inputs_ready = 1, width = ?, chunks_total = ?, chunks_done = 0, runs_done = 0 "
                      "WHERE id = ?", (x.shape[1], len(bounds), job_id))

    def pending_chunks(self, job_id: str, width: int) -> list[Chunk]:
        rows = self._conn().execute(
            "SELECT idx, start, stop, inputs FROM chunks WHERE job_id = ? AND metrics IS NULL ORDER BY idx", (job_id,)
        ).fetchall()
        return [Chunk(r["idx"], r["start"], r["stop"], _array(r["inputs"], width), None, None) for r in rows]

    def save_chunk(self, job_id: str, idx: int, metrics: np.ndarray, errors, rate_runs_s=None):
        """Record one finished chunk and advance the job's counters (once per chunk)."""
        blob = np.ascontiguousarray(metrics, dtype="<f8").tobytes()
        with self._tx() as c:
            row = c.execute("SELECT start, stop, metrics IS NOT NULL FROM chunks WHERE job_id = ? AND idx = ?",
                            (job_id, idx)).fetchone()
            if row is None or row[2]:
                return
            c.execute("UPDATE chunks SET metrics = ?, errors = ?, done_at = ? WHERE job_id = ? AND idx = ?",
                      (blob, json.dumps([[int(i), str(m)] for i, m in errors]), time.time(), job_id, idx))
            c.execute("UPDATE jobs SET runs_done = runs_done + ?, chunks_done = chunks_done + 1, rate_runs_s = ? "
                      "WHERE id = ?", (row[1] - row[0], rate_runs_s, job_id))

    def iter_chunks(self, job_id: str, width: int, metric_width: int, done_only: bool = True):
        """Chunks in run order (finished ones only by default), read one at a time.

        Each step uses the calling thread's connection: a streaming response may step this
        generator from different worker threads."""
        where = " AND metrics IS NOT NULL" if done_only else ""
        ids = [r[0] for r in self._conn().execute(f"SELECT idx FROM chunks WHERE job_id = ?{where} ORDER BY idx",
                                                  (job_id,)).fetchall()]
        for idx in ids:
            r = self._conn().execute("SELECT idx, start, stop, inputs, metrics, errors FROM chunks WHERE job_id = ? AND idx = ?",
                             (job_id, idx)).fetchone()
            yield Chunk(
                r["idx"], r["start"], r["stop"], _array(r["inputs"], width),
                None if r["metrics"] is None else _array(r["metrics"], metric_width),
                None if r["errors"] is None else json.loads(r["errors"]),
            )
