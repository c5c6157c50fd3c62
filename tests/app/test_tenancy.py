"""Two API keys: each sweep belongs to its key (others get 404), per-key quotas on the sweep queue
and the compute pool, owners take turns on the sweep runner, key names (never secrets) in logs."""

import asyncio
import json
import threading
import time

import pytest

from app.compute import ComputePool
from app.errors import ServerBusyError
from app.middleware import parse_keys
from app.settings import Settings

from .conftest import LAGRANGE, make_client
from .test_sweeps_api import STRADDLE, sweep_client

KEYS = "alice:secret-alice-1,bob:secret-bob-2"
ALICE = {"X-API-Key": "secret-alice-1"}
BOB = {"Authorization": "Bearer secret-bob-2"}
FINAL = ("done", "failed", "cancelled", "interrupted")


def wait(c, job_id, headers=None, until=(), timeout=120.0):
    deadline = time.monotonic() + timeout
    while True:
        job = c.get(f"/v1/sweeps/{job_id}", headers=headers).json()
        if job["state"] in until + FINAL or time.monotonic() > deadline:
            return job
        time.sleep(0.05)


def test_key_names_plain_secrets_and_the_secret_never_shown():
    keys = parse_keys(["alice:secret-alice-1", "plain-secret", "not a name:x"])
    assert keys[0] == ("alice", "secret-alice-1")
    assert keys[1][0].startswith("key-") and len(keys[1][0]) == 12 and keys[1][1] == "plain-secret"
    assert keys[2][1] == "not a name:x"  # not name:secret, so the whole entry is the secret
    with make_client(api_keys="plain-secret") as c:  # a bare secret keeps working
        assert c.post("/v1/stability", json=LAGRANGE, headers={"X-API-Key": "plain-secret"}).status_code == 200


def test_each_sweep_belongs_to_its_key_and_others_get_404(tmp_path):
    with sweep_client(tmp_path / "db.sqlite3", api_keys=KEYS, sweep_workers=0, sweep_chunk_runs=25) as c:
        r = c.post("/v1/sweeps", json={**STRADDLE, "runs": 20}, headers=ALICE)
        assert r.status_code == 202
        job_id = r.json()["id"]
        assert wait(c, job_id, ALICE)["state"] == "done"
        for method, path in (("GET", f"/v1/sweeps/{job_id}"), ("GET", f"/v1/sweeps/{job_id}/runs"),
                             ("DELETE", f"/v1/sweeps/{job_id}")):
            other = c.request(method, path, headers=BOB)
            assert other.status_code == 404, (method, path, other.text)
            assert other.json()["detail"] == f"id: no sweep with id {job_id!r}"  # as if it did not exist
        assert c.get("/v1/sweeps", headers=BOB).json() == {"sweeps": [], "next": None}
        mine = c.get("/v1/sweeps", headers=ALICE).json()["sweeps"]
        assert [s["id"] for s in mine] == [job_id]
        assert c.get(f"/v1/sweeps/{job_id}/runs", headers=ALICE).text.count("\n") == 21  # header + 20 runs
        assert c.delete(f"/v1/sweeps/{job_id}", headers=ALICE).status_code == 204


def test_a_request_with_more_than_one_credential_is_refused():
    with make_client(api_keys=KEYS) as c:
        for headers in (
            [("X-API-Key", "secret-alice-1"), ("X-API-Key", "secret-bob-2")],
            [("X-API-Key", "wrong"), ("X-API-Key", "secret-bob-2")],  # one right guess among several
            [("Authorization", "Bearer secret-alice-1"), ("X-API-Key", "secret-alice-1")],
        ):
            r = c.post("/v1/stability", json=LAGRANGE, headers=headers)
            assert r.status_code == 401, headers
            assert r.json()["detail"].startswith("Authorization: send one API key, found 2")
            assert "secret" not in r.text


def test_the_sweep_queue_quota_is_per_key_and_owners_take_turns(tmp_path):
    """alice tries to starve bob: she fills her quota with long sweeps; bob still submits, and his
    sweep finishes while hers is unfinished (hers yields after GG_SWEEP_SLICE_S)."""
    with sweep_client(tmp_path / "db.sqlite3", api_keys=KEYS, sweep_workers=0, sweep_chunk_runs=25,
                      max_queued_sweeps_per_key=2, sweep_slice_s=0.3) as c:
        big = [c.post("/v1/sweeps", json={**STRADDLE, "runs": 20000}, headers=ALICE) for _ in range(2)]
        assert [r.status_code for r in big] == [202, 202]
        third = c.post("/v1/sweeps", json=STRADDLE, headers=ALICE)
        assert third.status_code == 429 and third.headers["retry-after"] == "10"
        assert third.json()["detail"] == ("the key 'alice' already has 2 sweeps queued or running "
                                          "(GG_MAX_QUEUED_SWEEPS_PER_KEY); wait for one to finish or cancel one")
        wait(c, big[0].json()["id"], ALICE, until=("running",))
        mine = c.post("/v1/sweeps", json=STRADDLE, headers=BOB)
        assert mine.status_code == 202
        t0 = time.monotonic()
        done = wait(c, mine.json()["id"], BOB, timeout=60)
        took = time.monotonic() - t0
        assert done["state"] == "done"
        hers = [c.get(f"/v1/sweeps/{r.json()['id']}", headers=ALICE).json() for r in big]
        assert all(h["state"] in ("queued", "running") and h["progress"]["runs_done"] < 20000 for h in hers), hers
        print(f"bob's 120-run sweep done {took:.2f} s after submission, behind alice's two 20000-run sweeps")
        for r in big:
            assert c.delete(f"/v1/sweeps/{r.json()['id']}", headers=ALICE).status_code == 200


def test_the_compute_pool_quota_is_per_key():
    """alice holds GG_MAX_COMPUTE_PER_KEY heavy requests: her next one gets 503 at once, bob's is served."""
    settings = Settings(warm_up=False, compute_threads=1, max_queued_jobs=4, max_compute_per_key=2)
    release = threading.Event()

    def blocked():
        release.wait(10)
        return "alice"

    async def scenario():
        pool = ComputePool(settings)
        hers = [asyncio.create_task(pool.run(blocked, tenant="alice")) for _ in range(2)]
        await asyncio.sleep(0.1)
        assert pool.per_key == {"alice": 2}
        with pytest.raises(ServerBusyError, match=r"the key 'alice' already has 2 heavy requests running or "
                                                  r"waiting \(GG_MAX_COMPUTE_PER_KEY = 2\)"):
            await pool.run(blocked, tenant="alice")
        his = asyncio.create_task(pool.run(lambda: "bob", tenant="bob"))  # waits for the worker, not refused
        await asyncio.sleep(0.1)
        assert not his.done() and pool.statistics()["waiting"] == 2
        release.set()
        results = await asyncio.gather(*hers, his)
        assert pool.per_key == {}
        await pool.shutdown()
        return results

    assert asyncio.run(scenario()) == ["alice", "alice", "bob"]


def test_heavy_requests_carry_their_key_name_to_the_pool_and_the_log(capsys):
    seen = []
    with make_client(api_keys=KEYS) as c:
        pool = c.app.state.compute
        real = pool.run

        async def spy(fn, route="unknown", tenant=None):
            seen.append(tenant)
            return await real(fn, route, tenant)

        pool.run = spy
        body = {**LAGRANGE, "duration": {"orbits": 1}, "samples": 11}
        assert c.post("/v1/simulate", json=body, headers=BOB).status_code == 200
        metrics = c.get("/metrics").text
    assert seen == ["bob"]
    line = [json.loads(x) for x in capsys.readouterr().out.splitlines() if '"/v1/simulate"' in x][-1]
    assert line["tenant"] == "bob"
    assert 'gg_tenant_requests_total{status="200",tenant="bob"} 1.0' in metrics
    assert "secret" not in metrics
