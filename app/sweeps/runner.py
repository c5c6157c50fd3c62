"""The sweep job lifecycle, in one background thread per server.

submit() stores a queued job and wakes the runner. The runner takes jobs oldest first:

1. draw every run's inputs once (core.sweep.inputs.draw_inputs, one seeded generator) and
   store them cut into chunks, in one transaction: GG_SWEEP_CHUNK_RUNS runs each, or fewer when
   the cost estimate of a run says a chunk would take more than planning.CHUNK_SLICE_FRACTION of
   GG_SWEEP_SLICE_S (planning.chunks_for);
2. hand the chunks not yet finished to the backend, and store each chunk's metrics as it
   completes (progress: runs done, rate, time left);
3. check the cancel flag (DELETE) every backends.POLL_S: a cancelled job's running chunks are
   stopped at once (the local pool's worker processes are terminated); when every chunk is in,
   summarise (core.sweep.runs.summarise) and store the summary: state done.

Owners take turns: when API keys are on, each job belongs to its key; the next job is the oldest
of the key served least recently, and a running job yields after GG_SWEEP_SLICE_S when another
key has one queued (it goes back to the queue, its finished chunks kept): no chunk starts after
that, the chunks running get YIELD_GRACE_FRACTION of a slice to finish, and those still running
then are stopped and run again at the job's next turn. So another key's sweep starts within about
a slice and a quarter, whatever the first sweep's runs cost. A job that stored no chunk in its turn
(a chunk longer than its slice and grace: the estimate was far off) gets twice the slice at its
next turn (MAX_SLICE_DOUBLINGS), so that it progresses too.

Retention: a cancelled or failed job's unrun inputs are deleted at once; finished jobs are kept
GG_SWEEPS_KEEP_S and within GG_SWEEPS_KEEP_BYTES (oldest purged first); DELETE removes a finished
job; the file is vacuumed when GG_SWEEPS_VACUUM_MIN_BYTES and a quarter of it are free.

Storage faults: a database that cannot be opened or fails its quick check at start-up is moved
aside (``<db>.corrupt-<time>``); sweeps then answer 503 with the reason (or a fresh database is
started, GG_SWEEPS_RECREATE_CORRUPT_DB), /healthz says degraded, everything else works.

Only one runner per database file works at a time: it holds an exclusive flock on
``<db>.lock`` (released by the OS if the process dies). When it gets the lock, any job still
marked running was left by a stopped server: it is resumed (inputs and finished chunks are
stored, so only the missing chunks run, and the result is the same), or, with
GG_SWEEPS_RESUME=false, marked interrupted.
"""

import fcntl
import logging
import math
import os
import sqlite3
import threading
import time
from pathlib import Path

import numpy as np

from core.magnetics.settling import settling_probability
from core.stability.classification import VERDICTS
from core.sweep.inputs import draw_inputs, is_magnetic_quantity
from core.sweep.runs import VALUE_COLUMNS, summarise
from core.sweep.statistics import clopper_pearson

from ..errors import NotFoundError, QueueFullError, ServerBusyError
from ..magnetics import core_magnetics
from ..schemas.inertia import core_inertia
from ..schemas.sweeps import SweepRequest
from .backends import make_backend
from .planning import check_plan, chunks_for
from .store import ACTIVE, SweepStore
from .tables import input_name

log = logging.getLogger("app.sweeps")


def plan_meta(plan) -> dict:
    """What the run table and the summary need to know about a plan (stored with the job)."""
    meta = {
        "layout": plan.layout, "quantities": list(plan.quantities), "metrics": list(plan.metrics),
        "grid_points": plan.grid_points, "runs_per_point": plan.runs_per_point,
    }
    if plan.gyrostat:  # only then: a plain sweep's stored job has no gyrostat fields
        meta["gyrostat"] = True
    return meta


YIELD_GRACE_FRACTION = 0.25
"""When a job yields, the chunks running may take this fraction of GG_SWEEP_SLICE_S to finish
before they are stopped (and run again at the job's next turn)."""
MAX_SLICE_DOUBLINGS = 8
"""A job that stores no chunk in its turn gets twice the slice the next time, up to 2^8 slices."""


def rerun_body(spec: dict, layout: str, inputs: dict) -> dict:
    """A /v1/simulate request body that reruns one run of the sweep on its own."""
    if layout == "tensor":
        t = {k: inputs[f"inertia_{k}_kg_m2"] for k in ("xx", "yy", "zz", "xy", "xz", "yz")}
        inertia = [[t["xx"], t["xy"], t["xz"]], [t["xy"], t["yy"], t["yz"]], [t["xz"], t["yz"], t["zz"]]]
    else:
        inertia = [inputs[f"inertia_{a}_kg_m2"] for a in "xyz"]
    body = {
        "inertia_kg_m2": inertia,
        "orbit": {k: v for k, v in spec["orbit"].items() if v is not None},
        "initial": {"alpha_rad": [inputs[f"alpha_{a}_rad"] for a in "xyz"],
                    "alpha_dot_rad_s": [inputs[f"alpha_dot_{a}_rad_s"] for a in "xyz"]},
        "duration": {k: v for k, v in spec["duration"].items() if v is not None},
        "samples": spec["samples"],
        "model": "nonlinear",
    }
    if spec.get("rtol") is not None:
        body["rtol"] = spec["rtol"]
    if "wheel_x_n_m_s" in inputs:
        body["wheel_momentum_n_m_s"] = [inputs[f"wheel_{a}_n_m_s"] for a in "xyz"]
    if spec.get("damper") is not None:
        damper = dict(spec["damper"])
        c = inputs.get("damper_coefficient_n_m_s")
        if damper["kind"] == "spherical" and c is not None:
            damper["coefficient_n_m_s"] = c
        elif c is not None:
            top = max(damper["coefficients_n_m_s"])
            damper["coefficients_n_m_s"] = [d * (c / top) if top > 0 else c for d in damper["coefficients_n_m_s"]]
        body["damper"] = damper
    if spec.get("disturbances"):
        # /v1/simulate runs one deterministic motion: the nominal torques (factor 1, no noise)
        body["disturbances"] = [{k: v for k, v in d.items() if k != "scale"} for d in spec["disturbances"]
                                if d.get("kind") != "random_body"]
    if spec.get("body_axes") == "given":
        body["body_axes"] = "given"
    if spec.get("magnetics") is not None:
        body["magnetics"] = drawn_magnetics(spec["magnetics"], inputs)
    if spec.get("settling") is not None:  # the sweep's settling: within threshold_deg
        body["settling"] = {"reference": spec["settling"]["reference"], "angle_deg": spec.get("threshold_deg", 10.0)}
    return body


def drawn_magnetics(block: dict, inputs: dict) -> dict:
    """The spec's magnetics block with one run's drawn magnet magnitude and rod parameters (its inputs' magnet and
    rod columns) written in; the block itself when the sweep draws none."""
    names = [n for n in inputs if n.startswith(("rod_", "magnet_moment"))]
    if not names:
        return block
    block = {**block, "rods": [dict(r) for r in block.get("rods", [])]}
    if "magnet_moment_a_m2" in inputs:
        size = math.sqrt(sum(v * v for v in block["magnet_a_m2"]))
        block["magnet_a_m2"] = [v * (inputs["magnet_moment_a_m2"] / size) for v in block["magnet_a_m2"]]
    for name in (n for n in names if n.startswith("rod_")):
        k, _, key = name.removeprefix("rod_").partition("_")
        block["rods"][int(k) - 1][key] = inputs[name]
    return block


def settling_outcomes(values: np.ndarray, within_s: float, confidence: float) -> dict:
    """The outcomes settled (within threshold_deg by the end) and settled_within (by within_s) over the runs with
    metrics, with their Clopper-Pearson intervals (core.magnetics.settling.settling_probability)."""
    ok = ~np.isnan(values[:, VALUE_COLUMNS.index("integrator_success")])
    times = values[ok, VALUE_COLUMNS.index("settling_time_s")]  # NaN: never settled
    out = {}
    for name, p in (("settled", clopper_pearson(int(np.sum(~np.isnan(times))), int(times.size), confidence)),
                    ("settled_within", settling_probability(times, within_s, confidence))):
        out[name] = {"successes": p.successes, "trials": p.trials,
                     "estimate": None if p.trials == 0 else p.estimate, "lower": p.lower, "upper": p.upper}
    return out


def readable_metrics(metrics: dict) -> dict:
    """Metric codes as the run table writes them: booleans, verdict names, integers."""
    out = dict(metrics)
    for name in ("integrator_success", "bounded", "settled", "jacobi_monotone"):
        if out.get(name) is not None:
            out[name] = out[name] == 1.0
    if out.get("linear_verdict") is not None:
        out["linear_verdict"] = VERDICTS[int(out["linear_verdict"])]
    for name in ("region_id", "steps"):
        if out.get(name) is not None:
            out[name] = int(out[name])
    return out


class StorageUnavailableError(ServerBusyError):
    """The sweeps database cannot be used (moved aside at start-up, or failing now): 503 with the reason."""


class SweepService:
    """The store, the backend and the runner thread of one app.

    ``owner`` arguments: the name of the API key of the request (None when GG_API_KEYS is not set,
    and then every sweep is visible to every client). A sweep of another owner is answered as if it
    did not exist (404).
    """

    def __init__(self, settings, backend=None, metrics=None):
        self.settings = settings
        self.metrics = metrics
        self._store = None
        self._backend = backend
        self._members: tuple | None = None
        """(backend, lock or None) of the nonlinear Monte Carlo's members (app.sweeps.members), made on first use."""
        self._members_lock = threading.Lock()
        self._thread = None
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._wake = threading.Event()
        self._lock_file = None
        self._idle_turns: dict[str, int] = {}
        """Job id -> its last turns in a row that stored no chunk (in memory: a restart starts afresh)."""
        self.has_lock = threading.Event()
        self.unavailable: str | None = None
        """Why sweeps answer 503 (the database was moved aside or fails), else None; /healthz shows it."""

    # --- set-up --------------------------------------------------------------------------

    @property
    def closed(self) -> bool:
        return self._stop.is_set()

    @property
    def db_path(self) -> Path:
        return Path(self.settings.sweeps_db_path).expanduser()

    @property
    def store(self) -> SweepStore:
        with self._lock:
            if self._store is None:
                if self.unavailable is not None:
                    raise StorageUnavailableError(self.unavailable, headers={"Retry-After": "60"})
                self._store = self._open_store()
            return self._store

    def _open_store(self) -> SweepStore:
        """Open the database; one that cannot be opened or fails its integrity check is moved aside."""
        store = None
        try:
            store = SweepStore(self.db_path)
            problem = store.check()
        except (sqlite3.OperationalError, OSError) as exc:  # locked, read-only, no space, no such directory
            # the answer (and /healthz) never names the server's paths; the log does
            reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
            self.unavailable = (
                f"sweeps are unavailable: the sweeps database cannot be opened ({type(exc).__name__}: {reason}); "
                "fix the storage (GG_SWEEPS_DB_PATH) and restart the server")
            log.error("the sweeps database %s cannot be opened: %s", self.db_path, exc)
            if self.metrics is not None:
                self.metrics.sweeps_degraded.set(1)
            raise StorageUnavailableError(self.unavailable, headers={"Retry-After": "60"}) from exc
        except sqlite3.DatabaseError as exc:  # not a database, or a damaged one: moved aside
            problem = f"{type(exc).__name__}: {exc}"
        if problem is None and store is not None:
            return store
        if store is not None:
            store.close()
        moved = self._move_aside(str(problem))
        if self.settings.sweeps_recreate_corrupt_db:
            log.error("started a fresh sweeps database at %s (GG_SWEEPS_RECREATE_CORRUPT_DB)", self.db_path)
            return SweepStore(self.db_path)
        self.unavailable = (
            f"sweeps are unavailable: the sweeps database failed its check ({problem}) and was moved aside, beside "
            f"it with the suffix {moved.name.removeprefix(self.db_path.name)} (the server log gives the path); "
            "restart the server to start a fresh one (or set GG_SWEEPS_RECREATE_CORRUPT_DB=true), and recover "
            "what you can from the moved file")
        if self.metrics is not None:
            self.metrics.sweeps_degraded.set(1)
        raise StorageUnavailableError(self.unavailable, headers={"Retry-After": "60"})

    def _move_aside(self, problem: str) -> Path:
        stamp = time.strftime("%Y%m%dT%H%M%SZ", time.gmtime())
        target = self.db_path.with_name(f"{self.db_path.name}.corrupt-{stamp}")
        for suffix in ("", "-wal", "-shm"):
            src = Path(str(self.db_path) + suffix)
            if src.exists():
                os.replace(src, Path(str(target) + suffix))
        log.error("the sweeps database %s cannot be used (%s); moved it to %s", self.db_path, problem, target)
        if self.metrics is not None:
            self.metrics.storage_faults.labels("moved_aside").inc()
        return target

    def _failed(self, exc: sqlite3.Error) -> StorageUnavailableError:
        """A database error while serving: 503 naming it (a full disk, damaged pages, ...)."""
        log.error("the sweeps database %s failed: %s", self.db_path, exc)
        return StorageUnavailableError(f"the sweeps database failed ({type(exc).__name__}: {exc}); retry later",
                                       headers={"Retry-After": "30"})

    def start(self, only_if_exists: bool = True):
        """Start the runner thread (once); by default only if the database already exists,
        so a server that never ran a sweep creates no file. A database that fails its check
        leaves sweeps unavailable (503) and everything else working."""
        if only_if_exists and not self.db_path.exists():
            return
        try:
            self.store  # noqa: B018 - open (and create) the database
        except StorageUnavailableError:
            return
        with self._lock:
            if self._thread is None and not self._stop.is_set():
                self._thread = threading.Thread(target=self._main, name="gg-sweep-runner", daemon=True)
                self._thread.start()

    def close(self, timeout_s: float = 60.0):
        """Stop the runner (a running job stays 'running', to be resumed), close backend and store."""
        self._stop.set()
        self._wake.set()
        if self._thread is not None:
            self._thread.join(timeout_s)
        self._close_backend()
        self._close_members_backend()
        if self._store is not None:
            self._store.close()
        if self._lock_file is not None:
            self._lock_file.close()
            self._lock_file = None

    def _close_backend(self):
        backend, self._backend = self._backend, None
        if backend is not None:
            try:
                backend.close()
            except Exception:  # pragma: no cover - a backend that fails to close is not fatal
                log.exception("closing the sweep backend failed")

    def members_backend(self):
        """(backend, lock) for a nonlinear Monte Carlo's members (app.sweeps.members): a backend of its own, made
        from the sweep settings (make_backend) on first use; the lock (a local pool's only, else None) is held
        while one Monte Carlo uses it."""
        with self._members_lock:
            if self._members is None:
                backend = make_backend(self.settings)
                self._members = (backend, threading.Lock() if backend.name == "local" else None)
            return self._members

    def members_backend_failed(self, backend) -> None:
        """A Monte Carlo's chunks failed on the backend: a Dask client is made afresh for the next one (its
        cluster may have gone); a local pool replaces its broken processes itself."""
        if backend.name != "dask":
            return
        with self._members_lock:
            if self._members is not None and self._members[0] is backend:
                self._members = None
        try:
            backend.close()
        except Exception:  # pragma: no cover - a client that fails to close is not fatal
            log.exception("closing the Monte Carlo's Dask client failed")

    def _close_members_backend(self):
        with self._members_lock:
            members, self._members = self._members, None
        if members is not None:
            try:
                members[0].close()
            except Exception:  # pragma: no cover - a backend that fails to close is not fatal
                log.exception("closing the Monte Carlo's backend failed")

    # --- requests ------------------------------------------------------------------------

    def submit(self, req: SweepRequest, owner: str | None = None):
        plan = req.plan(self.settings)
        core_inertia(req.inertia_kg_m2)  # a nominal design that is no physical body: 422 now, as everywhere
        check_plan(req, plan)
        return self.enqueue(req.model_dump(mode="json", exclude_none=True), plan_meta(plan), plan.total_runs, owner)

    def enqueue(self, spec: dict, meta: dict, runs_total: int, owner: str | None = None, kind: str | None = None):
        """Store a queued job of a kind (None: a sweep) and wake the runner; 429 when the queue (shared by every
        kind) or the owner's quota is full."""
        try:
            job = self.store.create(spec, meta, runs_total, max_active=self.settings.max_queued_sweeps, owner=owner,
                                    max_active_owner=self.settings.max_queued_sweeps_per_key if owner else None,
                                    kind=kind)
        except sqlite3.Error as exc:
            raise self._failed(exc) from exc
        if job == "full":  # 429: the caller may retry; nothing is wrong with the server
            raise QueueFullError(
                f"{self.settings.max_queued_sweeps} sweeps are already queued or running (GG_MAX_QUEUED_SWEEPS); "
                "retry later", headers={"Retry-After": "10"})
        if job == "owner":
            raise QueueFullError(
                f"the key {owner!r} already has {self.settings.max_queued_sweeps_per_key} sweeps queued or running "
                "(GG_MAX_QUEUED_SWEEPS_PER_KEY); wait for one to finish or cancel one", headers={"Retry-After": "10"})
        self.start(only_if_exists=False)
        self._wake.set()
        return job

    KIND_NAMES = {None: "sweep", "optimize": "optimisation"}

    def get(self, job_id: str, owner: str | None = None, kind: str | None = None):
        if self.unavailable is None and not self.db_path.exists():
            job = None
        else:
            try:
                job = self.store.get(job_id)
            except sqlite3.Error as exc:
                raise self._failed(exc) from exc
        if job is None or (owner is not None and job.owner != owner) or job.kind != kind:
            raise NotFoundError(f"no {self.KIND_NAMES.get(kind, kind)} with id {job_id!r}", field="id")
        return job

    def list(self, owner: str | None = None, limit: int = 100, offset: int = 0, state: str | None = None,
             kind: str | None = None):
        """The owner's jobs of a kind (every one without keys), newest first; a page of them, in state if given."""
        if self.unavailable is None and not self.db_path.exists():
            return []
        try:
            return self.store.list_jobs(owner, any_owner=owner is None, limit=limit, offset=offset, state=state,
                                        kind=kind)
        except sqlite3.Error as exc:
            raise self._failed(exc) from exc

    def cancel(self, job_id: str, owner: str | None = None, kind: str | None = None):
        """Cancel a queued or running sweep; its unrun chunks are reclaimed at once. A sweep that is
        already finished (it may have finished a moment ago) is returned as it is."""
        job = self.get(job_id, owner, kind)
        if job.state not in ACTIVE:
            return job
        self._idle_turns.pop(job_id, None)
        try:
            job = self.store.request_cancel(job_id)
            if job is not None and job.state == "cancelled":
                self.store.reclaim(job_id)
        except sqlite3.Error as exc:
            raise self._failed(exc) from exc
        self._wake.set()
        return job

    def delete(self, job_id: str, owner: str | None = None, kind: str | None = None):
        """Remove a finished sweep (its summary and run table); a queued or running one is cancelled
        instead (see cancel). Returns the job as it was."""
        job = self.get(job_id, owner, kind)
        if job.state in ACTIVE:
            return self.cancel(job_id, owner, kind)
        try:
            self.store.delete(job_id)
        except sqlite3.Error as exc:
            raise self._failed(exc) from exc
        self._housekeep_due = True
        self._wake.set()
        return None

    def verified_chunks(self, job):
        """The job's finished chunks, for the run table, once every one has passed its checksum."""
        from .store import DamagedTableError

        try:
            self.store.verify(job.id)
        except DamagedTableError as exc:
            log.error("damaged run table: %s", exc)
            if self.metrics is not None:
                self.metrics.storage_faults.labels("damaged_table").inc()
            raise StorageUnavailableError(
                f"the run table cannot be served: {exc}; the sweeps database is damaged (see /healthz)",
                headers={"Retry-After": "60"}) from exc
        return self.store.iter_chunks(job.id, len(job.meta["quantities"]), len(VALUE_COLUMNS))

    def wait(self, job_id: str, timeout_s: float = 60.0, states=("done", "failed", "cancelled", "interrupted"),
             kind: str | None = None):
        """Poll until the job reaches one of states (tests, the CLI); returns the job."""
        deadline = time.monotonic() + timeout_s
        while True:
            job = self.get(job_id, kind=kind)
            if job.state in states or time.monotonic() > deadline:
                return job
            time.sleep(0.05)

    def health(self) -> str | None:
        """None when sweeps work (or were never used), else why not."""
        return self.unavailable

    # --- the runner thread ---------------------------------------------------------------

    _housekeep_due = True
    HOUSEKEEP_EVERY_S = 60.0

    def _acquire(self) -> bool:
        path = self.db_path.with_name(self.db_path.name + ".lock")
        f = open(path, "a+")  # noqa: SIM115 - held for the runner's life
        while not self._stop.is_set():
            try:
                fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                self._stop.wait(0.5)
                continue
            self._lock_file = f
            self.has_lock.set()
            return True
        f.close()
        return False

    def _main(self):
        if not self._acquire():
            return
        try:
            self._serve_jobs()
        except sqlite3.Error as exc:  # the database failed under the runner: sweeps stop, the rest serves
            log.exception("the sweep runner stopped: the sweeps database failed")
            self.unavailable = (f"sweeps are unavailable: the sweeps database failed ({type(exc).__name__}: {exc}); "
                                "restart the server once the storage is fixed")
            if self.metrics is not None:
                self.metrics.sweeps_degraded.set(1)
        finally:
            # in this thread: pool workers are started by it and die with it (PR_SET_PDEATHSIG)
            self._close_backend()

    def _serve_jobs(self):
        store = self.store
        for job in store.orphans():
            if self.settings.sweeps_resume:
                log.info("resuming sweep %s (%d of %d runs were done)", job.id, job.runs_done, job.runs_total)
                store.update(job.id, resumed=job.resumed + 1)
            else:
                store.update(job.id, state="interrupted", finished_at=time.time(),
                             error="the server stopped while this sweep ran (GG_SWEEPS_RESUME is false)")
                store.reclaim(job.id)
        last_housekeep = 0.0
        while not self._stop.is_set():
            if self._housekeep_due or time.monotonic() - last_housekeep > self.HOUSEKEEP_EVERY_S:
                self._housekeep_due = False
                last_housekeep = time.monotonic()
                self.housekeep()
            job = store.next_job()
            if job is None:
                self._wake.wait(1.0)
                self._wake.clear()
                continue
            self._execute(job)
            self._housekeep_due = True

    def housekeep(self):
        """Retention: purge finished sweeps beyond GG_SWEEPS_KEEP_S / GG_SWEEPS_KEEP_BYTES (oldest first),
        then vacuum when at least GG_SWEEPS_VACUUM_MIN_BYTES, and a quarter of the file, is free."""
        store = self.store
        gone = store.purge(self.settings.sweeps_keep_s, self.settings.sweeps_keep_bytes)
        if gone:
            log.info("purged %d finished sweeps (GG_SWEEPS_KEEP_S / GG_SWEEPS_KEEP_BYTES)", len(gone))
        if store.maybe_vacuum(self.settings.sweeps_vacuum_min_bytes):
            log.info("vacuumed the sweeps database %s", self.db_path)

    def _get_backend(self):
        if self._backend is None:
            self._backend = make_backend(self.settings)
        return self._backend

    def _turn(self, job):
        """The stop() a backend polls during one turn of a job (backends.stop_grace), and what the turn is
        given: (stop, yielded, slice_s). yielded[0] becomes True when the job yields to another key's job."""
        store = self.store
        # a job whose last turns stored no chunk (its chunks take longer than a slice and its grace)
        # gets twice the slice at each such turn, so that it progresses while others still take turns
        idle_turns = self._idle_turns.get(job.id, 0)
        slice_s = self.settings.sweep_slice_s * 2.0 ** min(idle_turns, MAX_SLICE_DOUBLINGS)
        yielded = [False]
        turn = []  # when the backend first asks: the slice counts from when chunks can run

        def stop():
            """None to go on, else how long the running chunks may still take (s; backends.stop_grace)."""
            if self._stop.is_set() or store.cancel_requested(job.id):
                return 0.0  # cancelled, or the server stops: a chunk cut short runs again at the next start
            if not turn:
                turn.append(time.monotonic())
            if time.monotonic() - turn[0] > slice_s and store.others_waiting(job.owner):
                yielded[0] = True  # another key's job is queued: take turns
                return YIELD_GRACE_FRACTION * self.settings.sweep_slice_s
            return None

        return stop, yielded, slice_s

    def _end_turn(self, job, yielded: bool, stored: int, slice_s: float) -> None:
        """A turn the backend ended early: a cancel (the job is cancelled, its unrun chunks reclaimed), a yield
        (back to the queue), or the server stopping (the job stays running, to resume at the next start)."""
        store = self.store
        if store.cancel_requested(job.id):
            store.reclaim(job.id)  # first, so a client that sees 'cancelled' sees the space reclaimed
            store.update(job.id, state="cancelled", finished_at=time.time(), last_ran_at=time.time())
            self._idle_turns.pop(job.id, None)
        elif yielded and not self._stop.is_set():
            idle_turns = self._idle_turns.get(job.id, 0)
            self._idle_turns[job.id] = 0 if stored else idle_turns + 1
            log.info("%s %s yields to another key's job after %.0f s (%d runs stored in its turn)",
                     self.KIND_NAMES.get(job.kind, job.kind), job.id, slice_s, stored)
            store.update(job.id, state="queued", last_ran_at=time.time())

    def _fail(self, job, exc: Exception) -> None:
        """A job that raised: failed with the reason (its unrun chunks reclaimed); the runner goes on."""
        store = self.store
        if isinstance(exc, sqlite3.OperationalError):  # e.g. the disk is full
            log.exception("%s %s failed: the sweeps database refused a write", self.KIND_NAMES.get(job.kind, job.kind),
                          job.id)
            store.reclaim(job.id)  # if the database refuses even this, the runner stops (see _main)
            store.update(job.id, state="failed", finished_at=time.time(), last_ran_at=time.time(),
                         error=f"the sweeps database failed: {type(exc).__name__}: {exc}")
            return
        log.exception("%s %s failed", self.KIND_NAMES.get(job.kind, job.kind), job.id)
        if self._backend is not None and self._backend.name == "dask":
            self._backend = None  # reconnect for the next job
        store.reclaim(job.id)
        store.update(job.id, state="failed", finished_at=time.time(), error=f"{type(exc).__name__}: {exc}",
                     last_ran_at=time.time())

    def _execute(self, job):
        store = self.store
        try:
            if job.kind == "optimize":
                from .optimize import execute_optimization  # pymoo loads with the first optimisation

                execute_optimization(self, job)
                return
            plan = SweepRequest.model_validate(job.spec).plan(self.settings)
            backend = self._get_backend()
            store.update(job.id, state="running", started_at=job.started_at or time.time(),
                         backend=backend.describe())
            if not job.inputs_ready:
                inputs = draw_inputs(plan.distributions, plan.runs_per_point, plan.seed, plan.quantities)
                store.write_inputs(job.id, inputs, chunks_for(plan, inputs, self.settings))
                del inputs
            width = len(plan.quantities)
            common = {
                "orbit": plan.orbit, "duration_s": plan.duration_s, "samples": plan.samples,
                "threshold_rad": plan.threshold_rad, "layout": plan.layout, "rtol": plan.rtol,
                "max_rate_rad_s": plan.max_rate_rad_s, "max_steps": plan.max_steps,
            }
            if plan.gyrostat or plan.disturbances:
                common.update(gyrostat=plan.gyrostat, damper=plan.damper, disturbances=plan.disturbances)
            if plan.body_axes == "given":  # only then: a principal-axes sweep's payload has no body_axes key
                common["body_axes"] = "given"
            drawn = tuple(q for q in plan.quantities if is_magnetic_quantity(q))
            magnetics = core_magnetics(plan.magnetics, always=bool(drawn))
            if magnetics is not None:  # only then: a sweep without magnetics runs as it always did
                common["magnetics"] = magnetics
            if drawn:  # each run's magnet and rods from its own columns
                common["magnetic_quantities"] = drawn
            if plan.settle_target != "lvlh":
                common["settle_target"] = plan.settle_target
            if plan.ensemble:  # only then: the torques vary per run, drawn from (seed, run)
                common["ensemble_seed"] = plan.seed
            tasks = [(c.idx, {**common, "idx": c.idx, "inputs": c.inputs, **({"first_run": c.start} if plan.ensemble
                                                                             else {})})
                     for c in store.pending_chunks(job.id, width)]
            started, counted = time.monotonic(), [0]
            sizes = {idx: p["inputs"].shape[0] for idx, p in tasks}
            stop, yielded, slice_s = self._turn(job)

            def on_result(idx, result):
                values, errors = result
                counted[0] += sizes[idx]
                store.save_chunk(job.id, idx, values, errors, counted[0] / max(time.monotonic() - started, 1e-9))

            finished = backend.run(tasks, stop, on_result)
            if not finished:
                self._end_turn(job, yielded[0], counted[0], slice_s)
                return  # the server is stopping: the job stays 'running' and resumes at the next start
            summary = self._summary(job.id, plan, width)
            store.update(job.id, state="done", finished_at=time.time(), summary=summary, last_ran_at=time.time())
            self._idle_turns.pop(job.id, None)
        except sqlite3.OperationalError as exc:  # e.g. the disk is full: this job fails, the runner goes on
            self._fail(job, exc)
        except sqlite3.DatabaseError:
            raise  # the database itself is damaged: the runner stops (see _main)
        except Exception as exc:
            self._fail(job, exc)

    def _summary(self, job_id, plan, width):
        store = self.store
        xs, vs, errors = [], [], []
        success = VALUE_COLUMNS.index("integrator_success")
        for c in store.iter_chunks(job_id, width, len(VALUE_COLUMNS)):
            xs.append(c.inputs)
            vs.append(c.metrics)
            # errors are the runs without metrics; a run stopped early has metrics and counts as an
            # integrator failure (its reason is in the run table)
            errors += [(c.start + i, m) for i, m in c.errors if np.isnan(c.metrics[int(i), success])]
        x, v = np.concatenate(xs), np.concatenate(vs)
        if x.shape[0] != plan.total_runs:
            raise RuntimeError(f"only {x.shape[0]} of {plan.total_runs} runs are stored")
        s = summarise(x, v, errors, layout=plan.layout,
                      runs_per_point=plan.runs_per_point if plan.grid_points > 1 else None,
                      confidence=plan.confidence, worst=plan.worst_runs, gyrostat=plan.gyrostat,
                      magnetic_quantities=tuple(q for q in plan.quantities if is_magnetic_quantity(q)))
        if plan.within_s is not None:
            s["outcomes"].update(settling_outcomes(v, plan.within_s, plan.confidence))
        spec = store.get(job_id).spec
        for w in s["worst_runs"]:
            w["inputs"] = {input_name(q): value for q, value in w["inputs"].items()}
            w["metrics"] = readable_metrics(w["metrics"])
            w["rerun"] = rerun_body(spec, plan.layout, w["inputs"])
        for p in s["grid_points"]:
            row = x[p["first_run"]]
            p["inputs"] = {input_name(q): float(row[j]) for j, q in enumerate(plan.quantities)
                           if plan.distributions[q].kind == "grid"}
        return s


def service_for(app) -> SweepService:
    """The app's SweepService (created on first use when the lifespan did not run)."""
    service = getattr(app.state, "sweeps", None)
    if service is None or service.closed:
        service = app.state.sweeps = SweepService(app.state.settings, metrics=getattr(app.state, "metrics", None))
    elif service.metrics is None:
        service.metrics = getattr(app.state, "metrics", None)
    return service
