"""Optional API keys (GG_API_KEYS): off by default; when set, every /v1 request needs a valid key."""

import pytest

from app.middleware import ApiKeyAuth, parse_keys
from app.settings import Settings

from .conftest import LAGRANGE, make_client

KEYS = ["k-alpha-0123456789", "k-beta-9876543210"]


@pytest.fixture(scope="module")
def locked():
    with make_client(api_keys=KEYS, cors_origins=["https://dash.example.org"]) as c:
        yield c


def test_auth_is_off_by_default(client):
    assert Settings(warm_up=False).api_keys == []
    assert client.post("/v1/stability", json=LAGRANGE).status_code == 200
    assert client.get("/v1/info").json()["limits"]["api_key_required"] is False


@pytest.mark.parametrize("headers", [
    {"Authorization": "Bearer k-alpha-0123456789"},
    {"Authorization": "bearer   k-beta-9876543210  "},
    {"X-API-Key": "k-beta-9876543210"},
    {"Authorization": "Basic dXNlcjpwYXNz", "X-API-Key": "k-alpha-0123456789"},
])
def test_a_valid_key_opens_v1(locked, headers):
    r = locked.post("/v1/stability", json=LAGRANGE, headers=headers)
    assert r.status_code == 200, r.text
    assert locked.get("/v1/info", headers=headers).json()["limits"]["api_key_required"] is True


@pytest.mark.parametrize("headers, message", [
    ({}, r"this server requires an API key: send Authorization: Bearer <key> or X-API-Key: <key>"),
    ({"Authorization": "Bearer wrong"}, r"the API key is not valid"),
    ({"X-API-Key": "k-alpha-012345678"}, r"the API key is not valid"),  # a prefix of a key
    ({"X-API-Key": "k-alpha-0123456789x"}, r"the API key is not valid"),  # a key plus one character
    ({"Authorization": "Bearer"}, r"requires an API key"),
    ({"Authorization": "Basic k-alpha-0123456789"}, r"requires an API key"),  # not the bearer scheme
    ({"Authorization": "k-alpha-0123456789"}, r"requires an API key"),
])
def test_a_missing_or_wrong_key_is_401(locked, headers, message):
    for method, path in (("POST", "/v1/stability"), ("GET", "/v1/info"), ("POST", "/v1/simulate"),
                         ("GET", "/v1/nothing-here")):
        r = locked.request(method, path, json=LAGRANGE if method == "POST" else None, headers=headers)
        assert r.status_code == 401, (path, r.text)
        assert r.headers["www-authenticate"] == "Bearer"
        assert set(r.json()) == {"detail", "errors"}
        assert message.split(":")[0].replace("\\", "") in r.json()["detail"]
        assert "k-alpha" not in r.text and "k-beta" not in r.text  # no key is ever echoed


def test_a_request_without_a_key_is_refused_before_its_body_is_read(locked):
    r = locked.post("/v1/stability", content=b"x" * 5_000_000, headers={"Content-Type": "application/json"})
    assert r.status_code == 401  # not 413: the body was never read


def test_health_metrics_docs_and_the_page_stay_open(locked):
    assert locked.get("/healthz").json() == {"status": "ok"}
    assert locked.get("/metrics").status_code == 200
    assert locked.get("/openapi.json").status_code == 200
    assert locked.get("/docs").status_code == 200


def test_401_carries_cors_headers_and_preflight_needs_no_key(locked):
    origin = {"Origin": "https://dash.example.org"}
    pre = locked.options("/v1/stability", headers={**origin, "Access-Control-Request-Method": "POST",
                                                   "Access-Control-Request-Headers": "authorization, content-type"})
    assert pre.status_code == 200
    assert "authorization" in pre.headers["access-control-allow-headers"].lower()
    r = locked.post("/v1/stability", json=LAGRANGE, headers=origin)
    assert r.status_code == 401
    assert r.headers["access-control-allow-origin"] == "https://dash.example.org"


def test_keys_from_the_environment_and_never_in_repr(monkeypatch):
    monkeypatch.setenv("GG_API_KEYS", " key-one , key-two,,key-three ")
    s = Settings(warm_up=False)
    assert s.api_keys == ["key-one", "key-two", "key-three"]
    assert "key-" not in repr(s) and "key-" not in str(s)
    monkeypatch.setenv("GG_API_KEYS", '["a,b", "c"]')
    assert Settings(warm_up=False).api_keys == ["a,b", "c"]


def test_every_configured_key_is_compared(monkeypatch):
    """Constant time: the check compares the presented key's digest with every configured key's
    digest (hmac.compare_digest, no early exit), whichever matches."""
    calls = []
    import app.middleware as middleware

    real = middleware.hmac.compare_digest

    def counting(a, b):
        calls.append((a, b))
        return real(a, b)

    monkeypatch.setattr(middleware.hmac, "compare_digest", counting)
    auth = ApiKeyAuth(None, ["a", "b", "c"])
    assert auth._match(b"a") == parse_keys(["a"])[0][0]
    assert len(calls) == 3  # the first key matched, yet all three were compared
    calls.clear()
    assert auth._match(b"zzz") is None
    assert len(calls) == 3
    assert all(len(a) == len(b) == 32 for a, b in calls)  # digests: the length of a key does not show
