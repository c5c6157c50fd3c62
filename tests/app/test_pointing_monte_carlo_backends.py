"""A nonlinear Monte Carlo of POST /v1/pointing-budget runs its members on the sweep backend (app.sweeps.members):
the same request and seed give the same bytes inline, on the local process pool, on Dask and for any chunking,
and a request past its deadline stops its members instead of leaving them running."""

import copy
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import pytest

from app.sweeps import runner as runner_module
from app.sweeps.backends import InlineBackend
from app.sweeps.runner import service_for
from app.sweeps.tasks import run_chunk_task

from .conftest import make_client

BODY = {
    "inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0},
    "damper": {"kind": "rate", "coefficients_n_m_s": [0.05, 0.05, 0.05]},
    "disturbances": [
        {"kind": "constant_body", "name": "leak", "torque_n_m": [0.0, 0.0, 1e-7],
         "scale": {"kind": "uniform", "low": 0.5, "high": 1.5}},
        {"kind": "harmonic_body", "name": "orbit rate", "harmonic": 1, "cos_n_m": [1e-7, 0.0, 0.0],
         "sin_n_m": [0.0, 0.0, 0.0]},
        {"kind": "random_body", "name": "noise", "psd_n2_m2_per_hz": [1e-10, 1e-10, 1e-10]},
    ],
    "statistics": {"indices": [{"index": "ape"}, {"index": "rpe", "window_s": 600.0}], "probability": 0.9,
                   "interpretation": "mixed", "line_of_sight": [1.0, 0.0, 0.0],
                   "monte_carlo": {"runs": 7, "seed": 5, "model": "nonlinear"}},
}
"""The rate-damped Lagrange design with a scaled bias, an orbit harmonic and white noise: every member differs."""


def with_runs(runs: int, interpretation: str = "mixed") -> dict:
    body = copy.deepcopy(BODY)
    body["statistics"]["monte_carlo"]["runs"] = runs
    body["statistics"]["interpretation"] = interpretation
    return body


def answer(client, body) -> bytes:
    r = client.post("/v1/pointing-budget", json=body)
    assert r.status_code == 200, r.text
    assert r.json()["statistics"]["monte_carlo"]["failed_runs"] == 0
    return r.content


class RecordingBackend(InlineBackend):
    """The inline backend, keeping every payload it ran."""

    def __init__(self):
        self.payloads = []
        super().__init__(task=self.record)

    def record(self, payload):
        self.payloads.append(payload)
        return run_chunk_task(payload)


def test_the_members_run_as_chunks_on_the_sweep_backend(monkeypatch):
    backend = RecordingBackend()
    monkeypatch.setattr(runner_module, "make_backend", lambda settings: backend)
    with make_client(sweep_workers=2) as c:
        answer(c, BODY)
    assert {p["task"] for p in backend.payloads} == {"monte_carlo"}
    assert sorted((p["start"], p["stop"]) for p in backend.payloads)[0][0] == 0
    covered = sorted(m for p in backend.payloads for m in range(p["start"], p["stop"]))
    assert covered == list(range(7))  # every member once
    assert all(p["deadline_unix_s"] > time.time() for p in backend.payloads)  # the request's deadline, ahead


@pytest.mark.parametrize("interpretation", ["mixed", "ensemble", "temporal"])
def test_any_chunking_gives_the_same_bytes(monkeypatch, interpretation):
    body = with_runs(5, interpretation)
    with make_client(sweep_workers=0) as c:
        answers = set()
        for step in (None, 1, 2, 5):
            from app.sweeps.members import backend_members as evaluator
            monkeypatch.setattr("app.routers.pointing_budget.backend_members",
                                lambda service, step=step, evaluator=evaluator: evaluator(service, step))
            answers.add(answer(c, body))
    assert len(answers) == 1


def test_a_request_past_its_deadline_stops_its_members():
    """GG_COMPUTE_TIMEOUT_S = 1 s and a minute of members: 503, and the compute thread is free again within the
    second the members' wall budget allows (a member stops at its next clock reading), not after every member."""
    body = with_runs(3000)
    with make_client(sweep_workers=0, compute_timeout_s=1.0, max_monte_carlo_work=10**12) as c:
        t0 = time.monotonic()
        r = c.post("/v1/pointing-budget", json=body)
        assert r.status_code == 503, r.text
        assert "GG_COMPUTE_TIMEOUT_S" in r.json()["detail"]
        pool = c.app.state.compute
        while pool.statistics()["abandoned"] and time.monotonic() - t0 < 10.0:
            time.sleep(0.05)
        freed = time.monotonic() - t0
        assert pool.statistics()["abandoned"] == 0 and pool.statistics()["running"] == 0
        assert freed < 4.0, f"the members went on for {freed:.1f} s after the 1 s deadline"


@pytest.mark.slow
def test_inline_local_pool_and_dask_give_the_same_bytes(tmp_path, cluster):
    body = with_runs(12)
    with make_client(sweep_workers=0) as c:
        inline = answer(c, body)
        assert service_for(c.app).members_backend()[0].name == "inline"
    with make_client(sweep_workers=2) as c:
        local = answer(c, body)
        backend = service_for(c.app).members_backend()[0]
        assert backend.name == "local" and backend.pools_started == 1
    with make_client(dask_scheduler=cluster.scheduler_address) as c:
        dask = answer(c, body)
        assert service_for(c.app).members_backend()[0].name == "dask"
    assert inline == local == dask


class SlowLocalBackend(RecordingBackend):
    """Named like the local pool; notes how many Monte Carlos run on it at once."""

    name = "local"

    def __init__(self):
        super().__init__()
        self.running = self.most = 0
        self.guard = threading.Lock()

    def run(self, tasks, stop, on_result):
        with self.guard:
            self.running += 1
            self.most = max(self.most, self.running)
        time.sleep(0.3)
        try:
            return super().run(tasks, stop, on_result)
        finally:
            with self.guard:
                self.running -= 1


def test_a_local_pool_serves_one_monte_carlo_at_a_time(monkeypatch):
    """Ending a local pool's work ends all its processes, so two requests never share it; Dask and inline may."""
    backend = SlowLocalBackend()
    monkeypatch.setattr(runner_module, "make_backend", lambda settings: backend)
    with make_client(sweep_workers=2, compute_threads=2) as c, ThreadPoolExecutor(2) as pool:
        answers = list(pool.map(lambda _: answer(c, BODY), range(2)))
    assert answers[0] == answers[1]
    assert backend.most == 1 and len(backend.payloads) >= 2


@pytest.mark.slow
def test_a_local_pool_past_the_deadline_stops_its_members_and_stays_warm_for_the_next_request():
    """Its members stop themselves at the deadline (no process is ended), so the next request finds the pool
    ready: served within its 3 s, with no fresh pool."""
    with make_client(sweep_workers=2, compute_timeout_s=3.0, max_monte_carlo_work=10**12) as c:
        backend = service_for(c.app).members_backend()[0]
        backend._get_pool()  # its processes started and the kernels loaded, outside the 3 s of a request
        answer(c, BODY)
        assert backend.pools_started == 1
        r = c.post("/v1/pointing-budget", json=with_runs(3000))
        assert r.status_code == 503, r.text
        pool = c.app.state.compute
        t0 = time.monotonic()
        while pool.statistics()["abandoned"] and time.monotonic() - t0 < 10.0:
            time.sleep(0.05)
        assert pool.statistics()["abandoned"] == 0
        answer(c, BODY)
        assert backend.pools_started == 1
