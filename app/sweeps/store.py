"""The sweep job store: one SQLite file (stdlib sqlite3, WAL mode, one connection per thread).

Tables
------
jobs    one row per sweep: state, the spec as JSON, progress counters, the summary as JSON.
chunks  one row per chunk of a job: its run range, its inputs (float64 bytes, drawn once,
        before anything runs) and, once it has run, its metrics (float64 bytes) and errors.

A job's inputs and every finished chunk are committed as they happen, so a stopped server
loses at most the chunks that were running; at the next start they are run again. Each chunk's
inputs and metrics carry a CRC-32 (``inputs_crc``, ``metrics_crc``): :meth:`SweepStore.verify` reads
a job's table through them before it is served, so damaged pages are an error, not a wrong table.

Ownership: a job's ``owner`` is the name of the API key that created it (NULL without keys).

Kinds: a job's ``kind`` is NULL for a sweep, or names another kind of job that runs on the same
backends and shares the queue, the quotas and the retention (``optimize``: a design optimisation, whose
chunks are added generation by generation, :meth:`SweepStore.add_chunks`).

Retention (:meth:`SweepStore.reclaim`, :meth:`SweepStore.purge`, :meth:`SweepStore.maybe_vacuum`):
a cancelled or failed job's chunks that never ran are deleted at once (its finished runs stay
readable); finished jobs are deleted when older than a time budget, then oldest first beyond a size
budget; the file is vacuumed when enough of it is free. Freed pages are reused by later jobs even
before a vacuum, so submit-and-cancel rounds do not grow the file.
"""

import json
import os
import sqlite3
import threading
import time
import uuid
import zlib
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
    summary TEXT,
    owner TEXT,
    last_ran_at REAL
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
    inputs_crc INTEGER,
    metrics_crc INTEGER,
    PRIMARY KEY (job_id, idx)
);
"""
MIGRATIONS = {  # columns added since the first schema: (table, column) -> type
    ("jobs", "owner"): "TEXT",
    ("jobs", "last_ran_at"): "REAL",
    ("chunks", "inputs_crc"): "INTEGER",
    ("chunks", "metrics_crc"): "INTEGER",
    ("jobs", "kind"): "TEXT",
}
JOURNAL_LIMIT_BYTES = 16 << 20
"""The write-ahead log is cut back to this size after each checkpoint (bytes), so a large job's
inputs do not leave a large -wal file behind."""


class DamagedTableError(RuntimeError):
    """A stored chunk does not match its checksum (or cannot be read)."""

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
    owner: str | None = None
    last_ran_at: float | None = None
    kind: str | None = None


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
        owner=row["owner"], last_ran_at=row["last_ran_at"], kind=row["kind"],
    )


def _array(blob, width) -> np.ndarray:
    return np.frombuffer(blob, dtype="<f8").reshape(-1, width)


def _metrics_array(blob, rows: int, width: int) -> np.ndarray:
    """A chunk's metrics, (rows, width); a chunk stored before columns were appended to
    core.sweep.runs.VALUE_COLUMNS (fewer columns) comes back with NaN in the new ones."""
    a = np.frombuffer(blob, dtype="<f8")
    stored = a.size // max(rows, 1)
    if rows == 0 or stored >= width:
        return a.reshape(-1, width)
    out = np.full((rows, width), np.nan)
    out[:, :stored] = a.reshape(rows, stored)
    return out


class ChunkSnapshot:
    """The chunks of one job as they were when it was made (see SweepStore.iter_chunks): an iterator
    over one read transaction; close() (or the last chunk, or dropping it) ends the transaction."""

    def __init__(self, conn: sqlite3.Connection, job_id: str, width: int, metric_width: int, done_only: bool):
        self._conn: sqlite3.Connection | None = conn
        self.job_id, self._width, self._metric_width = job_id, width, metric_width
        try:
            conn.execute("BEGIN")  # deferred: the snapshot is the one the first SELECT sees
            self.job_exists = conn.execute("SELECT 1 FROM jobs WHERE id = ?", (job_id,)).fetchone() is not None
            """Whether the job was there when the snapshot was taken (it may have been deleted since it
            was looked up)."""
            where = " AND metrics IS NOT NULL" if done_only else ""
            self._ids = [r[0] for r in conn.execute(f"SELECT idx FROM chunks WHERE job_id = ?{where} ORDER BY idx",
                                                    (job_id,)).fetchall()]
        except BaseException:
            self.close()
            raise
        self._next = 0

    def __iter__(self):
        return self

    def __next__(self) -> Chunk:
        conn = self._conn
        if conn is None or self._next >= len(self._ids):
            self.close()
            raise StopIteration
        idx = self._ids[self._next]
        self._next += 1
        r = conn.execute("SELECT idx, start, stop, inputs, metrics, errors FROM chunks WHERE job_id = ? AND idx = ?",
                         (self.job_id, idx)).fetchone()
        if r is None:  # not within one read transaction; a bug, not a deleted job
            self.close()
            raise RuntimeError(f"chunk {idx} of sweep {self.job_id} vanished from a read snapshot")
        return Chunk(
            r["idx"], r["start"], r["stop"], _array(r["inputs"], self._width),
            None if r["metrics"] is None else _metrics_array(r["metrics"], r["stop"] - r["start"], self._metric_width),
            None if r["errors"] is None else json.loads(r["errors"]),
        )

    def close(self) -> None:
        conn, self._conn = self._conn, None
        if conn is not None:
            try:
                conn.close()  # ends the read transaction
            except sqlite3.Error:  # pragma: no cover - closing twice
                pass

    def __del__(self):
        self.close()


class SweepStore:
    """Jobs and chunks in one SQLite file; safe to use from many threads (a connection each)."""

    def __init__(self, path):
        self.path = Path(os.path.expanduser(str(path)))
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._local = threading.local()
        self._all = []
        self._lock = threading.Lock()
        self._closed = False
        try:
            c = self._conn()
            c.executescript(SCHEMA)
            for (table, column), kind in MIGRATIONS.items():
                if column not in {r[1] for r in c.execute(f"PRAGMA table_info({table})")}:
                    c.execute(f"ALTER TABLE {table} ADD COLUMN {column} {kind}")
            c.execute("CREATE INDEX IF NOT EXISTS jobs_owner ON jobs (owner, state)")
        except sqlite3.Error:
            self.close()  # a file that is not a usable database: no connection left open on it
            raise

    def check(self) -> str | None:
        """None if SQLite's quick integrity check passes, else what it found."""
        rows = [r[0] for r in self._conn().execute("PRAGMA quick_check").fetchall()]
        return None if rows == ["ok"] else "; ".join(rows[:3])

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
            c.execute(f"PRAGMA journal_size_limit={JOURNAL_LIMIT_BYTES}")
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

    def create(self, spec: dict, meta: dict, runs_total: int, max_active: int | None = None,
               owner: str | None = None, max_active_owner: int | None = None,
               kind: str | None = None) -> Job | str | None:
        """Insert a queued job and return it; or "full" if max_active jobs (of every kind) are already queued
        or running, "owner" if max_active_owner of this owner's are."""
        job_id = uuid.uuid4().hex
        with self._tx() as c:
            if max_active is not None:
                active = c.execute("SELECT COUNT(*) FROM jobs WHERE state IN ('queued', 'running')").fetchone()[0]
                if active >= max_active:
                    return "full"
            if max_active_owner is not None:
                mine = c.execute("SELECT COUNT(*) FROM jobs WHERE state IN ('queued', 'running') AND owner IS ?",
                                 (owner,)).fetchone()[0]
                if mine >= max_active_owner:
                    return "owner"
            seq = c.execute("SELECT COALESCE(MAX(seq), 0) + 1 FROM jobs").fetchone()[0]
            c.execute(
                "INSERT INTO jobs (id, seq, created_at, state, spec, meta, runs_total, owner, kind) "
                "VALUES (?, ?, ?, 'queued', ?, ?, ?, ?, ?)",
                (job_id, seq, time.time(), json.dumps(spec, sort_keys=True), json.dumps(meta, sort_keys=True),
                 int(runs_total), owner, kind),
            )
        return self.get(job_id)

    def list_jobs(self, owner: str | None = None, any_owner: bool = True, limit: int = 100, offset: int = 0,
                  state: str | None = None, kind: str | None = None) -> list[Job]:
        """Jobs of one kind (None: sweeps) newest first: every owner's when any_owner, else only owner's; only
        those in state if given; limit of them after skipping offset."""
        terms, args = ["kind IS ?"], [kind]
        if not any_owner:
            terms.append("owner IS ?")
            args.append(owner)
        if state is not None:
            terms.append("state = ?")
            args.append(state)
        where = f"WHERE {' AND '.join(terms)}" if terms else ""
        rows = self._conn().execute(f"SELECT * FROM jobs {where} ORDER BY seq DESC LIMIT ? OFFSET ?",
                                    (*args, limit, offset))
        return [_job(r) for r in rows.fetchall()]

    def others_waiting(self, owner: str | None) -> bool:
        """Whether another owner has a job queued (a running job then yields at its slice's end)."""
        row = self._conn().execute("SELECT 1 FROM jobs WHERE state = 'queued' AND owner IS NOT ? LIMIT 1",
                                   (owner,)).fetchone()
        return row is not None

    def get(self, job_id: str) -> Job | None:
        row = self._conn().execute("SELECT * FROM jobs WHERE id = ?", (job_id,)).fetchone()
        return None if row is None else _job(row)

    def active_count(self) -> int:
        return self._conn().execute("SELECT COUNT(*) FROM jobs WHERE state IN ('queued', 'running')").fetchone()[0]

    def next_job(self) -> Job | None:
        """The oldest running job (left unfinished by a stopped server), else a queued one: the
        oldest of the owner served least recently (owners take turns; without keys, oldest first)."""
        row = self._conn().execute(
            "SELECT * FROM jobs j WHERE state IN ('running', 'queued') "
            "ORDER BY CASE state WHEN 'running' THEN 0 ELSE 1 END, "
            "(SELECT COALESCE(MAX(k.last_ran_at), 0) FROM jobs k WHERE k.owner IS j.owner), seq LIMIT 1"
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
                "INSERT INTO chunks (job_id, idx, start, stop, inputs, inputs_crc) VALUES (?, ?, ?, ?, ?, ?)",
                [(job_id, i, s, e, b, zlib.crc32(b)) for i, s, e in bounds for b in (x[s:e].tobytes(),)],
            )
            c.execute("UPDATE jobs SET inputs_ready = 1, width = ?, chunks_total = ?, chunks_done = 0, runs_done = 0 "
                      "WHERE id = ?", (x.shape[1], len(bounds), job_id))

    def add_chunks(self, job_id: str, chunks: list[tuple[int, int, int, np.ndarray]], width: int) -> None:
        """Append chunks (idx, start, stop, inputs) to a job whose chunks come as it runs, replacing any stored
        chunk from the first idx on (one left by an earlier turn that cut the runs otherwise); the counters
        are recounted from what is stored."""
        if not chunks:
            return
        first = min(idx for idx, _, _, _ in chunks)
        with self._tx() as c:
            c.execute("DELETE FROM chunks WHERE job_id = ? AND idx >= ?", (job_id, first))
            c.executemany(
                "INSERT INTO chunks (job_id, idx, start, stop, inputs, inputs_crc) VALUES (?, ?, ?, ?, ?, ?)",
                [(job_id, i, s, e, b, zlib.crc32(b))
                 for i, s, e, x in chunks for b in (np.ascontiguousarray(x, dtype="<f8").tobytes(),)])
            total, done, runs = c.execute(
                "SELECT COUNT(*), COUNT(metrics), "
                "COALESCE(SUM(CASE WHEN metrics IS NULL THEN 0 ELSE stop - start END), 0) FROM chunks WHERE job_id = ?",
                (job_id,)).fetchone()
            c.execute("UPDATE jobs SET inputs_ready = 1, width = ?, chunks_total = ?, chunks_done = ?, runs_done = ? "
                      "WHERE id = ?", (width, total, done, runs, job_id))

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
            c.execute("UPDATE chunks SET metrics = ?, metrics_crc = ?, errors = ?, done_at = ? "
                      "WHERE job_id = ? AND idx = ?",
                      (blob, zlib.crc32(blob), json.dumps([[int(i), str(m)] for i, m in errors]), time.time(),
                       job_id, idx))
            c.execute("UPDATE jobs SET runs_done = runs_done + ?, chunks_done = chunks_done + 1, rate_runs_s = ? "
                      "WHERE id = ?", (row[1] - row[0], rate_runs_s, job_id))

    def iter_chunks(self, job_id: str, width: int, metric_width: int, done_only: bool = True) -> "ChunkSnapshot":
        """Chunks in run order (finished ones only by default), read one at a time from one snapshot.

        The snapshot is taken now, before the first chunk is asked for: a read transaction on a
        connection of the iterator's own, held until the last chunk is read or the iterator is closed
        (or dropped). In WAL mode writers go on meanwhile, and a DELETE of the job (or a purge) does
        not change what the iterator reads, so a run table being streamed is never cut short. A
        streaming response steps the iterator from different worker threads, one step at a time."""
        return ChunkSnapshot(self._snapshot_conn(), job_id, width, metric_width, done_only)

    def _snapshot_conn(self) -> sqlite3.Connection:
        """A connection of its own for one ChunkSnapshot (not the calling thread's: the snapshot
        outlives the step that opened it)."""
        if self._closed:
            raise RuntimeError("the sweep store is closed")
        c = sqlite3.connect(self.path, timeout=30.0, isolation_level=None, check_same_thread=False)
        c.row_factory = sqlite3.Row
        c.execute("PRAGMA busy_timeout=30000")
        return c

    def verify(self, job_id: str) -> int:
        """Read every finished chunk of a job and check it against its CRC-32; the number of chunks.

        Raises DamagedTableError naming the first chunk that does not match (SQLite reports damaged
        pages as sqlite3.DatabaseError, also raised as DamagedTableError)."""
        c = self._conn()
        try:
            ids = [r[0] for r in c.execute("SELECT idx FROM chunks WHERE job_id = ? AND metrics IS NOT NULL "
                                           "ORDER BY idx", (job_id,)).fetchall()]
            for idx in ids:
                r = c.execute("SELECT inputs, inputs_crc, metrics, metrics_crc, errors FROM chunks "
                              "WHERE job_id = ? AND idx = ?", (job_id, idx)).fetchone()
                for name in ("inputs", "metrics"):
                    crc = r[f"{name}_crc"]
                    if crc is not None and zlib.crc32(r[name]) != crc:
                        raise DamagedTableError(f"chunk {idx} of sweep {job_id}: its stored {name} do not match "
                                                "their checksum")
                json.loads(r["errors"]) if r["errors"] is not None else None
        except (sqlite3.DatabaseError, ValueError) as exc:
            raise DamagedTableError(f"sweep {job_id}: a chunk cannot be read ({exc})") from exc
        return len(ids)

    # --- retention -------------------------------------------------------------------------

    def reclaim(self, job_id: str) -> int:
        """Delete the chunks of a job that never ran (cancelled, failed); the number deleted."""
        with self._tx() as c:
            return c.execute("DELETE FROM chunks WHERE job_id = ? AND metrics IS NULL", (job_id,)).rowcount

    def delete(self, job_id: str) -> None:
        """Delete a job and all its chunks."""
        with self._tx() as c:
            c.execute("DELETE FROM chunks WHERE job_id = ?", (job_id,))
            c.execute("DELETE FROM jobs WHERE id = ?", (job_id,))

    def purge(self, keep_s: float, keep_bytes: int, now: float | None = None) -> list[str]:
        """Delete finished jobs that finished more than keep_s ago, and, oldest first, those beyond
        keep_bytes of stored chunks (counted newest first; the newest is never purged for size).
        Returns the ids deleted."""
        now = time.time() if now is None else now
        rows = self._conn().execute(
            "SELECT j.id, j.finished_at, COALESCE((SELECT SUM(LENGTH(inputs) + COALESCE(LENGTH(metrics), 0)) "
            f"FROM chunks c WHERE c.job_id = j.id), 0) FROM jobs j WHERE state IN ({', '.join('?' * len(FINAL))}) "
            "ORDER BY finished_at DESC, seq DESC", FINAL).fetchall()
        gone, total = [], 0
        for i, (job_id, finished_at, size) in enumerate(rows):
            total += size
            expired = finished_at is not None and now - finished_at > keep_s
            if expired or (total > keep_bytes and i > 0):  # the newest is kept whatever its size
                gone.append(job_id)
        for job_id in gone:
            self.delete(job_id)
        return gone

    def sizes(self) -> dict:
        """Pages of the file: total and free (bytes)."""
        c = self._conn()
        page = c.execute("PRAGMA page_size").fetchone()[0]
        return {"file_bytes": page * c.execute("PRAGMA page_count").fetchone()[0],
                "free_bytes": page * c.execute("PRAGMA freelist_count").fetchone()[0]}

    def maybe_vacuum(self, min_free_bytes: int) -> bool:
        """VACUUM when at least min_free_bytes, and a quarter of the file, are free pages."""
        s = self.sizes()
        if s["free_bytes"] < max(min_free_bytes, 1) or 4 * s["free_bytes"] < s["file_bytes"]:
            return False
        c = self._conn()
        c.execute("VACUUM")
        c.execute("PRAGMA wal_checkpoint(TRUNCATE)")
        return True
