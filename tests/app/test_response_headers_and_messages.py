"""The smaller findings of the hostile-client review, each fixed: relative redirects, nosniff and a
CSP on every response, the alias in "did you mean", the boom-length message without "inf s", a
client disconnect counted as 499 (not 500), the body deadline and the body memory budget in-process."""

import asyncio
import json

import pytest

from app.main import create_app
from app.middleware import BodyBudget, BodySizeLimit
from app.settings import Settings

from .conftest import LAGRANGE

BOOM = {"bus_mass_kg": 100.0, "bus_size_m": [0.5, 1.5, 1.0], "boom_mass_per_length_kg_m": 0.2, "tip_mass_kg": 2.0,
        "orbit": {"altitude_km": 500.0}}


def test_a_trailing_slash_redirect_never_echoes_the_host_header(client):
    r = client.get("/v1/info/?x=1", headers={"Host": "evil.example"}, follow_redirects=False)
    assert r.status_code == 307
    assert r.headers["location"] == "/v1/info?x=1"


@pytest.mark.parametrize("method, path, body", [
    ("GET", "/healthz", None), ("POST", "/v1/stability", LAGRANGE), ("POST", "/v1/stability", {"x": 1}),
    ("GET", "/v1/nothing", None), ("GET", "/metrics", None), ("GET", "/openapi.json", None),
])
def test_every_response_says_nosniff_and_carries_a_csp(client, method, path, body):
    r = client.request(method, path, json=body)
    assert r.headers["x-content-type-options"] == "nosniff"
    assert r.headers["content-security-policy"] == "default-src 'none'; frame-ancestors 'none'"


def test_html_pages_are_not_given_the_data_csp(client):
    docs = client.get("/docs")
    assert docs.status_code == 200 and docs.headers["x-content-type-options"] == "nosniff"
    assert "default-src 'none'" not in docs.headers.get("content-security-policy", "")  # its scripts must load


def test_the_dashboard_keeps_its_own_csp(client):
    r = client.get("/")
    if r.status_code == 404:
        pytest.skip("no dashboard page")
    assert r.headers["x-content-type-options"] == "nosniff"
    assert r.headers["content-security-policy"] != "default-src 'none'; frame-ancestors 'none'"
    assert r.headers["content-security-policy"].count("content-security-policy") == 0


def test_did_you_mean_names_the_field_as_clients_spell_it(client):
    r = client.post("/v1/attitude/convert", json={"fromm": "lvlh"})
    assert r.status_code == 422
    assert ("fromm: is not a known field (did you mean from?); allowed fields are inertia_kg_m2, mass_model, values, "
            "from, to") in r.json()["detail"]
    assert "from_" not in r.text


def test_an_unreachable_pitch_period_names_real_periods(client):
    stable = client.post("/v1/design/boom-length", json={**BOOM, "boom_axis": "x", "target_pitch_period_s": 100.0})
    assert stable.status_code == 422
    assert "expected between 3278.42 s and inf s (a long boom tends to" in stable.json()["detail"]
    never = client.post("/v1/design/boom-length", json={**BOOM, "boom_axis": "z", "target_pitch_period_s": 100.0})
    assert never.status_code == 422
    assert never.json()["detail"] == (
        "target_pitch_period_s: target pitch period 100 s is not reachable with boom lengths 0 to 100 m: expected a "
        "boom length at which pitch oscillates, found none (pitch is not stable at any length from 0 to 100 m)")
    assert "inf s and inf s" not in never.text


def call(app, scope, messages):
    """Drive an ASGI app with these receive messages; return what it sent."""
    sent = []
    feed = list(messages)

    async def receive():
        if feed:
            return feed.pop(0)
        await asyncio.sleep(3600)

    async def send(message):
        sent.append(message)

    asyncio.run(app(scope, receive, send))
    return sent


def scope(path="/v1/stability", length=None):
    headers = [(b"content-type", b"application/json")]
    if length is not None:
        headers.append((b"content-length", str(length).encode()))
    return {"type": "http", "method": "POST", "path": path, "raw_path": path.encode(), "root_path": "",
            "query_string": b"", "headers": headers, "client": ("127.0.0.1", 1), "server": ("t", 80),
            "scheme": "http", "http_version": "1.1", "state": {}}


def test_a_client_gone_before_its_body_arrived_is_a_499_not_a_500(capsys):
    app = create_app(Settings(warm_up=False))
    sent = call(app, scope(length=100), [{"type": "http.request", "body": b"{", "more_body": True},
                                         {"type": "http.disconnect"}])
    assert sent == []  # nothing to answer
    lines = [json.loads(x) for x in capsys.readouterr().out.splitlines() if x.startswith('{"time"')]
    assert lines[-1]["status"] == 499
    assert not any(x["status"] == 500 for x in lines)


def test_a_body_that_stalls_gets_408_and_a_closed_connection():
    inner_called = []

    async def inner(scope, receive, send):  # pragma: no cover - must not be reached
        inner_called.append(True)

    timeouts = []
    limit = BodySizeLimit(inner, max_body_bytes=1000, body_timeout_s=0.2, on_timeout=timeouts.append)
    sent = call(limit, scope(length=10), [{"type": "http.request", "body": b"123456789", "more_body": True}])
    assert sent[0]["status"] == 408 and (b"connection", b"close") in sent[0]["headers"]
    assert json.loads(sent[1]["body"])["detail"] == (
        "body: the request body did not arrive within GG_BODY_TIMEOUT_S = 0.2 s (9 of 10 bytes received)")
    assert timeouts == ["body"] and not inner_called


def test_bodies_beyond_the_memory_budget_get_503_unread_and_the_budget_is_returned():
    budget = BodyBudget(100)
    held = []

    async def inner(scope, receive, send):
        await receive()
        held.append(budget.held_bytes)
        await send({"type": "http.response.start", "status": 200, "headers": []})
        await send({"type": "http.response.body", "body": b"ok"})

    limit = BodySizeLimit(inner, max_body_bytes=1000, body_timeout_s=5, budget=budget)
    ok = call(limit, scope(length=60), [{"type": "http.request", "body": b"x" * 60}])
    assert ok[0]["status"] == 200 and held == [60] and budget.held_bytes == 0
    budget.take(60)  # another request holds 60 bytes
    refused = call(limit, scope(length=60), [{"type": "http.request", "body": b"x" * 60}])
    assert refused[0]["status"] == 503 and (b"retry-after", b"2") in refused[0]["headers"]
    assert json.loads(refused[1]["body"])["detail"] == (
        "body: the server already holds 60 bytes of request bodies and 60 bytes more do not fit within "
        "GG_MAX_BUFFERED_BODY_BYTES = 100 bytes; retry later")
    chunked = call(limit, scope(length=None), [{"type": "http.request", "body": b"x" * 30, "more_body": True},
                                               {"type": "http.request", "body": b"x" * 30}])
    assert chunked[0]["status"] == 503  # counted as it arrives when there is no Content-Length
    assert budget.held_bytes == 60 and budget.refused == 2


def test_the_server_configuration_follows_the_settings():
    from app.cli import build_parser
    from app.server import GuardedH11Protocol, config

    app = create_app(Settings(warm_up=False, header_timeout_s=7, shutdown_grace_s=9, keep_alive_timeout_s=3))
    cfg = config(app, "127.0.0.1", 8123)
    assert issubclass(cfg.http, GuardedH11Protocol) and cfg.http.header_timeout_s == 7.0
    assert (cfg.timeout_graceful_shutdown, cfg.timeout_keep_alive, cfg.port) == (9, 3, 8123)
    cfg.http.on_timeout("headers")  # counted in the app's metrics
    assert app.state.metrics.read_timeouts.labels("headers")._value.get() == 1
    args = build_parser().parse_args(["serve", "--host", "0.0.0.0", "--port", "9000"])
    assert (args.command, args.host, args.port) == ("serve", "0.0.0.0", 9000)


def test_defaults_are_within_the_issue_bounds():
    s = Settings(warm_up=False)
    assert s.header_timeout_s <= 60 and s.body_timeout_s <= 60 and s.shutdown_grace_s <= 30
    assert s.max_buffered_body_bytes >= s.max_batch_body_bytes  # a near-limit batch body always fits alone
