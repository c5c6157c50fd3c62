"""Sweeps a user meets: refusals at submission, a full queue (429 with Retry-After), the listing."""

import json

import pytest

from app import cli

from .test_sweeps_api import STRADDLE, sweep_client, wait

NOT_A_BODY = {**STRADDLE, "inertia_kg_m2": [1.0, 1.0, 5.0], "runs": 10,
              "distributions": {"alpha_x_deg": {"kind": "normal", "std": 1.0}}}
"""A nominal design that breaks the triangle inequality (Ix + Iy < Iz)."""


@pytest.fixture
def inline(tmp_path):
    with sweep_client(tmp_path / "db.sqlite3", sweep_workers=0, sweep_chunk_runs=25) as c:
        yield c


@pytest.mark.parametrize("inertia", [[1.0, 1.0, 5.0], [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 5.0]]])
def test_a_nominal_design_that_is_no_body_gets_422_at_submission(inline, inertia):
    r = inline.post("/v1/sweeps", json={**NOT_A_BODY, "inertia_kg_m2": inertia})
    assert r.status_code == 422, r.text
    assert "violates the triangle inequality: Ix + Iy = 2 < Iz = 5" in r.json()["detail"]
    assert r.json()["errors"][0]["field"] == "inertia_kg_m2"
    assert inline.get("/v1/sweeps").json()["sweeps"] == []  # no job was made


def test_the_cli_exits_2_for_it_locally_and_against_a_server(inline, tmp_path, capsys):
    spec = tmp_path / "spec.json"
    spec.write_text(json.dumps(NOT_A_BODY))
    assert cli.main(["sweep", str(spec), "--workers", "0", "--out", str(tmp_path / "x.csv")]) == 2
    assert "violates the triangle inequality" in capsys.readouterr().err
    assert cli.main(["sweep", str(spec), "--out", str(tmp_path / "x.csv")], client=inline) == 2
    assert "the server refused the sweep (422)" in capsys.readouterr().err
    assert not (tmp_path / "x.csv").exists()


def test_a_full_queue_answers_429_with_retry_after_and_the_cli_exits_1(tmp_path, capsys):
    with sweep_client(tmp_path / "db.sqlite3", sweep_workers=0, max_queued_sweeps=1) as c:
        first = c.post("/v1/sweeps", json={**STRADDLE, "runs": 20000})
        assert first.status_code == 202
        r = c.post("/v1/sweeps", json=STRADDLE)
        assert r.status_code == 429 and r.headers["retry-after"] == "10"
        assert r.json()["detail"] == ("1 sweeps are already queued or running (GG_MAX_QUEUED_SWEEPS); retry later")
        spec = tmp_path / "spec.json"
        spec.write_text(json.dumps(STRADDLE))
        assert cli.main(["sweep", str(spec), "--out", str(tmp_path / "x.csv")], client=c) == 1
        err = capsys.readouterr().err
        assert "could not take the sweep (429)" in err and "(Retry-After: 10 s)" in err
        c.delete(f"/v1/sweeps/{first.json()['id']}")


def test_the_listing_is_newest_first_paged_and_filtered_by_state(inline):
    small = {**STRADDLE, "runs": 4, "samples": 21, "duration": {"orbits": 1}}
    ids = []
    for seed in range(5):
        r = inline.post("/v1/sweeps", json={**small, "seed": seed})
        assert r.status_code == 202
        ids.append(r.json()["id"])
        wait(inline, ids[-1])
    assert inline.delete(f"/v1/sweeps/{ids[1]}").status_code == 204  # removed: not listed
    cancelled = inline.post("/v1/sweeps", json={**small, "runs": 20000}).json()["id"]
    inline.delete(f"/v1/sweeps/{cancelled}")
    wait(inline, cancelled)  # a running job's cancellation lands at its next chunk boundary
    newest_first = [cancelled, ids[4], ids[3], ids[2], ids[0]]

    pages, path = [], "/v1/sweeps?limit=2"
    while path:
        body = inline.get(path).json()
        pages.append([job["id"] for job in body["sweeps"]])
        path = body["next"]
    assert pages == [newest_first[0:2], newest_first[2:4], newest_first[4:]]

    done = inline.get("/v1/sweeps", params={"state": "done", "limit": 3}).json()
    assert [job["id"] for job in done["sweeps"]] == newest_first[1:4]
    assert done["next"] == "/v1/sweeps?limit=3&offset=3&state=done"
    rest = inline.get(done["next"]).json()
    assert [job["id"] for job in rest["sweeps"]] == newest_first[4:] and rest["next"] is None
    states = inline.get("/v1/sweeps", params={"state": "cancelled"}).json()["sweeps"]
    assert [(job["id"], job["state"]) for job in states] == [(cancelled, "cancelled")]
    bad = inline.get("/v1/sweeps", params={"state": "finished"})
    assert bad.status_code == 422 and "state" in bad.json()["detail"]
