"""A nonlinear Monte Carlo's members on the sweep backends, inside a synchronous request.

POST /v1/pointing-budget with ``monte_carlo.model: nonlinear`` stays one request: its compute thread cuts
the members into chunks, hands them to the backend the sweep settings name (GG_DASK_SCHEDULER: the Dask
cluster; else GG_SWEEP_WORKERS processes on this machine, 0: inline, in the request's thread) and waits for
every chunk, within the request's deadline (GG_COMPUTE_TIMEOUT_S; the work itself is bounded before it starts
by GG_MAX_MONTE_CARLO_WORK). A chunk is core.pointing.monte_carlo_nonlinear.member_samples (app.sweeps.tasks),
whose numbers depend on (request, seed, member) alone, so the answer is the same bytes on every backend and
for any chunking.

The service keeps a backend of its own for this (SweepService.members_backend), apart from the one the sweep
runner drives: stopping one's work (a cancel, a yield, a deadline) then never ends the other's. A local pool
serves one Monte Carlo at a time (a lock taken within the deadline), because ending its work ends every
process of the pool; a Dask client and the inline backend serve any number at once.

The deadline: every chunk carries it as a time.time() reading, so a member running in a worker stops at its
next clock reading once it has passed (the compiled integrator's max_wall_s) and no later member starts;
the backend is told to stop then too: no chunk starts, the chunks running (stopping themselves) are waited
for STOP_GRACE_S, and only work still running then is ended (a local pool's processes, Dask's futures). So a
local pool stays warm for the next request. The request is answered 503 (ComputeTimeoutError), as the compute
lane answers any computation past its deadline.
"""

import math
import time

import numpy as np

from core.pointing.monte_carlo_nonlinear import MEMBER_OUT_OF_TIME, NonlinearEnsemble

from ..compute import compute_budget

STOP_GRACE_S = 2.0
"""How long the chunks running at the deadline may take to stop themselves before their work is ended (s): a
member reads the clock every 256 step attempts, a chunk skips its members not started."""
CHUNKS_PER_WORKER = 4
"""Chunks per worker (count): enough that the workers finish together and a stop has little to wait for."""


def backend_parallelism(backend) -> int:
    """Chunks a backend runs at once (count): its workers, or a Dask cluster's threads; inline 1."""
    if backend.name == "dask":
        return backend._threads()
    return int(getattr(backend, "workers", 1) or 1) if backend.name == "local" else 1


def member_chunks(runs: int, parallelism: int, most: int) -> list[tuple[int, int]]:
    """(start, stop) of each chunk: CHUNKS_PER_WORKER per worker, at most ``most`` members each."""
    step = max(1, min(int(most), math.ceil(runs / (CHUNKS_PER_WORKER * max(1, parallelism)))))
    return [(s, min(s + step, runs)) for s in range(0, runs, step)]


def backend_members(service, chunk_members: int | None = None):
    """An evaluator of core.pointing.monte_carlo_nonlinear (MemberEvaluator) on the service's members backend;
    chunk_members: members per chunk (default :func:`member_chunks`)."""

    def evaluate(ens: NonlinearEnsemble):
        budget = compute_budget()
        backend, lock = service.members_backend()
        step = chunk_members or 0
        chunks = ([(s, min(s + step, ens.runs)) for s in range(0, ens.runs, step)] if step
                  else member_chunks(ens.runs, backend_parallelism(backend), service.settings.sweep_chunk_runs))
        deadline = None if budget is None else time.time() + budget.remaining_s()
        tasks = [(i, {"task": "monte_carlo", "ensemble": ens, "start": s, "stop": e, "deadline_unix_s": deadline})
                 for i, (s, e) in enumerate(chunks)]
        results: dict[int, tuple] = {}

        def stop():
            return STOP_GRACE_S if budget is not None and budget.remaining_s() <= 0.0 else None

        def on_result(i, result):
            results[i] = result

        if lock is not None and not lock.acquire(timeout=-1 if budget is None else budget.remaining_s()):
            raise budget.exceeded(f"waiting for the {backend.describe()}, busy with another Monte Carlo")
        try:
            finished = backend.run(tasks, stop, on_result)
        except Exception:
            service.members_backend_failed(backend)
            raise
        finally:
            if lock is not None:
                lock.release()
        late = sum(int(np.sum(r[1] == MEMBER_OUT_OF_TIME)) for r in results.values())
        if budget is not None and (not finished or late):
            done = sum(int(np.sum(r[1] != MEMBER_OUT_OF_TIME)) for r in results.values())
            raise budget.exceeded(f"{done} of {ens.runs} nonlinear Monte Carlo members integrated on the "
                                  f"{backend.describe()}")
        return [(chunks[i][0], samples, status) for i, (samples, status) in sorted(results.items())]

    return evaluate
