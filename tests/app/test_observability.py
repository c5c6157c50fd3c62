"""Request ids, JSON access logs, Prometheus metrics, and deterministic bodies."""

import json
import logging
import re

import pytest
from fastapi.testclient import TestClient

from app.main import create_app
from app.settings import Settings

from .conftest import LAGRANGE, make_client

HEX32 = re.compile(r"^[0-9a-f]{32}$")


class Lines(logging.Handler):
    def __init__(self):
        super().__init__()
        self.lines = []

    def emit(self, record):
        self.lines.append(record.getMessage())


@pytest.fixture
def access_lines():
    handler = Lines()
    logger = logging.getLogger("app.access")
    logger.addHandler(handler)
    try:
        yield handler.lines
    finally:
        logger.removeHandler(handler)


def failing_app(**settings):
    app = create_app(Settings(warm_up=False, **settings))

    async def boom():
        raise RuntimeError("a bug")

    app.add_api_route("/v1/boom", boom, methods=["GET"], include_in_schema=False)
    return app


# --- request id ------------------------------------------------------------------------------


def test_a_request_id_is_made_and_echoed(client):
    a = client.get("/healthz").headers["x-request-id"]
    b = client.get("/healthz").headers["x-request-id"]
    assert HEX32.match(a) and HEX32.match(b) and a != b


@pytest.mark.parametrize("incoming", ["abc-123", "0f8fad5b-d9cb-469f-a165-70867728950e", "job:42.run_7", "x" * 128])
def test_a_well_formed_incoming_request_id_is_kept(client, incoming):
    assert client.get("/healthz", headers={"X-Request-ID": incoming}).headers["x-request-id"] == incoming


@pytest.mark.parametrize("incoming", ["", "x" * 129, "a b", "a\tb", "<script>", "é", "a,b", "../../etc"])
def test_a_malformed_incoming_request_id_is_replaced(client, incoming):
    r = client.get("/healthz", headers={"X-Request-ID": incoming.encode("utf-8")})
    assert HEX32.match(r.headers["x-request-id"])


def test_every_kind_of_response_carries_the_request_id():
    with make_client(api_keys=["k"], max_body_bytes=100, cors_origins=["https://d.example"]) as c:
        rid = {"X-Request-ID": "trace-1"}
        for r in (
            c.post("/v1/stability", json=LAGRANGE, headers=rid),  # 401
            c.post("/v1/stability", content=b"x" * 200, headers={**rid, "Authorization": "Bearer k"}),  # 413
            c.post("/v1/stability", json={}, headers={**rid, "Authorization": "Bearer k"}),  # 422
            c.get("/v1/stability", headers={**rid, "Authorization": "Bearer k"}),  # 405
            c.get("/nothing", headers=rid),  # 404
            c.options("/v1/stability", headers={**rid, "Origin": "https://d.example",
                                                "Access-Control-Request-Method": "POST"}),  # CORS preflight
        ):
            assert r.headers["x-request-id"] == "trace-1", (r.status_code, r.text)
    with TestClient(failing_app()) as c:
        r = c.get("/v1/boom", headers={"X-Request-ID": "trace-2"})
        assert r.status_code == 500
        assert r.json() == {"detail": "internal server error",
                            "errors": [{"field": None, "message": "internal server error"}]}
        assert r.headers["x-request-id"] == "trace-2"


# --- access log ------------------------------------------------------------------------------


def test_one_json_line_per_request(client, access_lines):
    r = client.post("/v1/stability?secret=1", json=LAGRANGE,
                    headers={"X-Request-ID": "line-1", "Authorization": "Bearer hidden-key"})
    client.get("/v1/nothing", headers={"X-Request-ID": "line-2"})
    assert len(access_lines) == 2
    first, second = (json.loads(line) for line in access_lines)
    assert set(first) == {"time", "method", "path", "route", "status", "duration_ms", "bytes", "request_id", "client"}
    assert first["method"] == "POST" and first["path"] == "/v1/stability" and first["route"] == "/v1/stability"
    assert first["status"] == 200 and first["request_id"] == "line-1" and first["bytes"] == len(r.content)
    assert first["client"] == "testclient" and 0 < first["duration_ms"] < 10_000
    assert re.match(r"^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z$", first["time"])
    assert "secret" not in access_lines[0] and "hidden-key" not in access_lines[0]
    assert second["status"] == 404 and second["route"] == "unmatched" and second["request_id"] == "line-2"


def test_a_500_is_logged_with_its_request_id(access_lines, caplog):
    with TestClient(failing_app()) as c, caplog.at_level(logging.ERROR, logger="app"):
        c.get("/v1/boom", headers={"X-Request-ID": "trace-3"})
    assert json.loads(access_lines[-1])["status"] == 500
    assert any("trace-3" in rec.getMessage() and rec.exc_info for rec in caplog.records)


def test_the_access_log_can_be_switched_off(access_lines):
    with make_client(access_log=False) as c:
        c.get("/healthz")
    assert access_lines == []


# --- metrics ---------------------------------------------------------------------------------


def sample(text: str, name: str, **labels) -> float:
    want = ",".join(f'{k}="{v}"' for k, v in sorted(labels.items()))
    for line in text.splitlines():
        if line.startswith(name + "{") or line.startswith(name + " "):
            series, value = line.rsplit(" ", 1)
            got = series[len(name):].strip("{}")
            if ",".join(sorted(got.split(","))) == want or (not labels and not got):
                return float(value)
    return 0.0


def test_metrics_count_requests_by_route_template_and_errors():
    with make_client() as c:
        for _ in range(3):
            c.post("/v1/stability", json=LAGRANGE)
        c.post("/v1/stability", json={})
        for i in range(50):  # 50 different unknown URLs: one series, not 50
            c.get(f"/v1/no/such/{i}")
        c.request("BREW", "/v1/stability")
        c.post("/v1/simulate", json={**LAGRANGE, "samples": 11})
        r = c.get("/metrics")
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/plain")
    text = r.text
    assert sample(text, "gg_http_requests_total", method="POST", route="/v1/stability", status="200") == 3
    assert sample(text, "gg_http_requests_total", method="POST", route="/v1/stability", status="422") == 1
    assert sample(text, "gg_http_errors_total", method="POST", route="/v1/stability", status="422") == 1
    assert sample(text, "gg_http_errors_total", method="POST", route="/v1/stability", status="200") == 0
    assert sample(text, "gg_http_requests_total", method="GET", route="unmatched", status="404") == 50
    assert sample(text, "gg_http_requests_total", method="OTHER", route="/v1/stability", status="405") == 1
    assert "/v1/no/such" not in text and "BREW" not in text
    assert sample(text, "gg_http_request_duration_seconds_count", method="POST", route="/v1/stability") == 4
    assert sample(text, "gg_compute_seconds_count", route="/v1/simulate") == 1
    assert sample(text, "gg_compute_running") == 0 and sample(text, "gg_compute_waiting") == 0
    assert 'gg_compute_rejected_total{reason="busy"} 0.0' in text


def test_each_app_has_its_own_registry():
    with make_client() as a, make_client() as b:
        a.get("/healthz")
        a.get("/healthz")
        b.get("/healthz")
        ma, mb = a.get("/metrics").text, b.get("/metrics").text
    assert sample(ma, "gg_http_requests_total", method="GET", route="/healthz", status="200") == 2
    assert sample(mb, "gg_http_requests_total", method="GET", route="/healthz", status="200") == 1


# --- determinism -----------------------------------------------------------------------------

REQUESTS = [
    ("/v1/stability", LAGRANGE, {}),
    ("/v1/linear-model", LAGRANGE, {}),
    ("/v1/torque", {**LAGRANGE, "alpha_deg": [10, 20, 30],
                    "masses": [{"mass_kg": 3, "position_m": [1, 2, 3]}, {"mass_kg": 1, "position_m": [-3, 1, 0]}]}, {}),
    ("/v1/simulate", {**LAGRANGE, "initial": {"alpha_deg": [5, 5, 5]}, "duration": {"orbits": 3}, "samples": 301}, {}),
    ("/v1/simulate", {**LAGRANGE, "model": "linear", "samples": 301}, {"Accept": "text/csv"}),
    ("/v1/simulate", {**LAGRANGE, "orbit": {"perigee_altitude_km": 500, "eccentricity": 0.3}, "samples": 101}, {}),
    ("/v1/stability-map", {"kx": {"num": 41}, "ky": {"num": 41}}, {}),
    ("/v1/info", None, {}),
]


def _send(client, path, payload, headers):
    """GET when there is no payload, else POST it with a request id (which must not reach the body)."""
    if payload is None:
        return client.get(path, headers=headers)
    return client.post(path, json=payload, headers={**headers, "X-Request-ID": "det-1"})


def test_the_same_request_gives_the_same_bytes():
    with make_client() as a, make_client() as b:
        for path, payload, headers in REQUESTS:
            first, second, other = (_send(c, path, payload, headers) for c in (a, a, b))
            assert first.status_code == 200, (path, first.text[:300])
            assert first.content == second.content == other.content, path
            assert b"det-1" not in first.content
            assert first.headers["content-type"] == other.headers["content-type"]
