"""The sweep job lifecycle, in one background thread per server.

submit() stores a queued job and wakes the runner. The runner takes jobs oldest first:

1. draw every run's inputs once (core.sweep_inputs.draw_inputs, one seeded generator) and
   store them cut into chunks of GG_SWEEP_CHUNK_RUNS runs, in one transaction;
2. hand the chunks not yet finished to the backend, and store each chunk's metrics as it
   completes (progress: runs done, rate, time left);
3. check the cancel flag (DELETE) between chunks; when every chunk is in, summarise
   (core.sweep.summarise) and store the summary: state done.

Only one runner per database file works at a time: it holds an exclusive flock on
``<db>.lock`` (released by the OS if the process dies). When it gets the lock, any job still
marked running was left by a stopped server: it is resumed (inputs and finished chunks are
stored, so only the missing chunks run, and the result is the same), or, with
GG_SWEEPS_RESUME=false, marked interrupted.
"""

import fcntl
import logging
import threading
import time
from pathlib import Path

import numpy as np

from core.stability import VERDICTS
from core.sweep import VALUE_COLUMNS, summarise
from core.sweep_inputs import draw_inputs

from ..errors import ConflictError, NotFoundError, ServerBusyError
from ..schemas.sweeps import SweepRequest
from .backends import make_backend
from .store import ACTIVE, SweepStore
from .tables import input_name

log = logging.getLogger("app.sweeps")


def plan_meta(plan) -> dict:
    """What the run table and the summary need to know about a plan (stored with the job)."""
    return {
        "layout": plan.layout, "quantities": list(plan.quantities), "metrics": list(plan.metrics),
        "grid_points": plan.grid_points, "runs_per_point": plan.runs_per_point,
    }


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
    return body


def readable_metrics(metrics: dict) -> dict:
    """Metric codes as the run table writes them: booleans, verdict names, integers."""
    out = dict(metrics)
    for name in ("integrator_success", "bounded"):
        if out.get(name) is not None:
            out[name] = out[name] == 1.0
    if out.get("linear_verdict") is not None:
        out["linear_verdict"] = VERDICTS[int(out["linear_verdict"])]
    for name in ("region_id", "steps"):
        if out.get(name) is not None:
            out[name] = int(out[name])
    return out


class SweepService:
    """The store, the backend and the runner thread of one app."""

    def __init__(self, settings):
        self.settings = settings
        self._store = None
        self._backend = None
        self._thread = None
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._wake = threading.Event()
        self._lock_file = None
        self.has_lock = threading.Event()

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
                self._store = SweepStore(self.db_path)
            return self._store

    def start(self, only_if_exists: bool = True):
        """Start the runner thread (once); by default only if the database already exists,
        so a server that never ran a sweep creates no file."""
        if only_if_exists and not self.db_path.exists():
            return
        self.store  # noqa: B018 - open (and create) the database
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
        if self._backend is not None:
            try:
                self._backend.close()
            except Exception:  # pragma: no cover - a backend that fails to close is not fatal
                log.exception("closing the sweep backend failed")
            self._backend = None
        if self._store is not None:
            self._store.close()
        if self._lock_file is not None:
            self._lock_file.close()
            self._lock_file = None

    # --- requests ------------------------------------------------------------------------

    def submit(self, req: SweepRequest):
        plan = req.plan(self.settings)
        job = self.store.create(req.model_dump(mode="json", exclude_none=True), plan_meta(plan), plan.total_runs,
                                max_active=self.settings.max_queued_sweeps)
        if job is None:
            raise ServerBusyError(
                f"{self.settings.max_queued_sweeps} sweeps are already queued or running (GG_MAX_QUEUED_SWEEPS); "
                "retry later", headers={"Retry-After": "10"})
        self.start(only_if_exists=False)
        self._wake.set()
        return job

    def get(self, job_id: str):
        job = self.store.get(job_id) if self.db_path.exists() else None
        if job is None:
            raise NotFoundError(f"no sweep with id {job_id!r}", field="id")
        return job

    def cancel(self, job_id: str):
        job = self.get(job_id)
        if job.state not in ACTIVE:
            raise ConflictError(f"sweep {job_id} is already {job.state}; only a queued or running sweep can be "
                                "cancelled", field="id")
        job = self.store.request_cancel(job_id)
        self._wake.set()
        return job

    def wait(self, job_id: str, timeout_s: float = 60.0, states=("done", "failed", "cancelled", "interrupted")):
        """Poll until the job reaches one of states (tests, the CLI); returns the job."""
        deadline = time.monotonic() + timeout_s
        while True:
            job = self.get(job_id)
            if job.state in states or time.monotonic() > deadline:
                return job
            time.sleep(0.05)

    # --- the runner thread ---------------------------------------------------------------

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
        store = self.store
        for job in store.orphans():
            if self.settings.sweeps_resume:
                log.info("resuming sweep %s (%d of %d runs were done)", job.id, job.runs_done, job.runs_total)
                store.update(job.id, resumed=job.resumed + 1)
            else:
                store.update(job.id, state="interrupted", finished_at=time.time(),
                             error="the server stopped while this sweep ran (GG_SWEEPS_RESUME is false)")
        while not self._stop.is_set():
            job = store.next_job()
            if job is None:
                self._wake.wait(1.0)
                self._wake.clear()
                continue
            self._execute(job)

    def _get_backend(self):
        if self._backend is None:
            self._backend = make_backend(self.settings)
        return self._backend

    def _execute(self, job):
        store = self.store
        try:
            plan = SweepRequest.model_validate(job.spec).plan(self.settings)
            backend = self._get_backend()
            store.update(job.id, state="running", started_at=time.time(), backend=backend.describe())
            if not job.inputs_ready:
                inputs = draw_inputs(plan.distributions, plan.runs_per_point, plan.seed, plan.quantities)
                store.write_inputs(job.id, inputs, self.settings.sweep_chunk_runs)
            width = len(plan.quantities)
            common = {
                "orbit": plan.orbit, "duration_s": plan.duration_s, "samples": plan.samples,
                "threshold_rad": plan.threshold_rad, "layout": plan.layout, "rtol": plan.rtol,
                "max_rate_rad_s": plan.max_rate_rad_s, "max_steps": plan.max_steps,
                "die_once": self.settings.sweep_test_die_once,
            }
            tasks = [(c.idx, {**common, "idx": c.idx, "inputs": c.inputs}) for c in store.pending_chunks(job.id, width)]
            started, counted = time.monotonic(), [0]
            sizes = {idx: p["inputs"].shape[0] for idx, p in tasks}

            def on_result(idx, result):
                values, errors = result
                counted[0] += sizes[idx]
                store.save_chunk(job.id, idx, values, errors, counted[0] / max(time.monotonic() - started, 1e-9))

            def stop():
                return self._stop.is_set() or store.cancel_requested(job.id)

            finished = backend.run(tasks, stop, on_result)
            if not finished:
                if store.cancel_requested(job.id):
                    store.update(job.id, state="cancelled", finished_at=time.time())
                return  # the server is stopping: the job stays 'running' and resumes at the next start
            summary = self._summary(job.id, plan, width)
            store.update(job.id, state="done", finished_at=time.time(), summary=summary)
        except Exception as exc:
            log.exception("sweep %s failed", job.id)
            if self._backend is not None and self._backend.name == "dask":
                self._backend = None  # reconnect for the next job
            store.update(job.id, state="failed", finished_at=time.time(), error=f"{type(exc).__name__}: {exc}")

    def _summary(self, job_id, plan, width):
        store = self.store
        xs, vs, errors = [], [], []
        for c in store.iter_chunks(job_id, width, len(VALUE_COLUMNS)):
            xs.append(c.inputs)
            vs.append(c.metrics)
            errors += [(c.start + i, m) for i, m in c.errors]
        x, v = np.concatenate(xs), np.concatenate(vs)
        if x.shape[0] != plan.total_runs:
            raise RuntimeError(f"only {x.shape[0]} of {plan.total_runs} runs are stored")
        s = summarise(x, v, errors, layout=plan.layout,
                      runs_per_point=plan.runs_per_point if plan.grid_points > 1 else None,
                      confidence=plan.confidence, worst=plan.worst_runs)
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
        service = app.state.sweeps = SweepService(app.state.settings)
    return service
