"""Hostile payloads: each gets its 4xx and a message that says what is wrong; the server stays healthy.

The table runs in-process (precise: status, message fragment, error shape, no 5xx) and then once
more, whole, against a real uvicorn server, which must still answer /healthz and a valid request.
"""

import json
import re
import socket

import httpx
import pytest

from .conftest import LAGRANGE, make_client
from .server_process import uvicorn_server

JSON = {"Content-Type": "application/json"}
LEO = {"altitude_km": 500.0}  # a circular orbit 500 km up
I3 = [100.0, 200.0, 250.0]


def raw(text: str) -> bytes:
    return text.encode()


def body(obj) -> bytes:
    return json.dumps(obj).encode()


def deep(n: int, open_: str = "[", close: str = "]") -> bytes:
    return (open_ * n + close * n).encode()


# (id, method, path, content, headers, status, message regex) -- content is bytes (sent as is)
HOSTILE = [
    # unknown fields, at every level, named with a suggestion
    ("typo-top", "POST", "/v1/stability", body({**LAGRANGE, "modle": "x"}), JSON, 422, r"modle: is not a known field"),
    ("typo-nested", "POST", "/v1/stability", body({"inertia_kg_m2": I3, "orbit": {"altitude_kms": 500}}), JSON,
     422, r"orbit\.altitude_kms: is not a known field \(did you mean altitude_km\?\)"),
    ("typo-deeper", "POST", "/v1/torque",
     body({**LAGRANGE, "alpha_rad": [0, 0, 0], "masses": [{"mass_kg": 1, "position_m": [0, 0, 1], "pos": 1}]}),
     JSON, 422, r"masses\[0\]\.pos: is not a known field"),
    ("typo-simulate-initial", "POST", "/v1/simulate", body({**LAGRANGE, "initial": {"alpha_degs": [1, 1, 1]}}), JSON,
     422, r"did you mean alpha_deg\?"),
    ("unicode-field", "POST", "/v1/stability", body({**LAGRANGE, "h\u00f6he_km": 5}), JSON, 422,
     r"is not a known field"),
    ("nul-field", "POST", "/v1/stability", body({**LAGRANGE, "\u0000": 5}), JSON, 422, r"is not a known field"),
    ("huge-field-name", "POST", "/v1/stability", body({**LAGRANGE, "x" * 100_000: 1}), JSON, 422,
     r"x{50}\.\.\.: is not a known field"),
    ("20k-unknown-fields", "POST", "/v1/stability", body({**LAGRANGE, **{f"k{i}": i for i in range(20_000)}}), JSON,
     422, r"and 19980 more problems"),
    # non-finite and absurd numbers
    ("nan", "POST", "/v1/stability", raw('{"inertia_kg_m2": [NaN, 200, 250], "orbit": {"altitude_km": 500}}'), JSON,
     422, r"entry \[0\] must be a finite number, found NaN"),
    ("infinity", "POST", "/v1/stability", raw('{"inertia_kg_m2": [100, 200, 250], "orbit": {"altitude_km": Infinity}}'),
     JSON, 422, r"orbit\.altitude_km: must be a finite number, found Infinity"),
    ("minus-infinity", "POST", "/v1/torque",
     raw('{"inertia_kg_m2": [100, 200, 250], "orbit": {"altitude_km": 500}, "alpha_rad": [0, -Infinity, 0]}'), JSON,
     422, r"alpha_rad\[1\]: must be a finite number, found -Infinity"),
    ("1e308", "POST", "/v1/stability", raw('{"inertia_kg_m2": [100, 200, 250], "orbit": {"altitude_km": 1e308}}'),
     JSON, 422, r"orbit\.altitude_km: must be <= 1e\+09, found 1e\+308"),
    ("1e309-overflows", "POST", "/v1/stability",
     raw('{"inertia_kg_m2": [100, 200, 250], "orbit": {"altitude_km": 1e309}}'), JSON, 422,
     r"must be a finite number, found Infinity"),
    ("1e308-inertia", "POST", "/v1/stability",
     raw('{"inertia_kg_m2": [1e308, 1e308, 1e308], "orbit": {"altitude_km": 500}}'), JSON, 422,
     r"must be at most 1e\+15 kg m\^2"),
    ("400-digit-int", "POST", "/v1/simulate",
     raw('{"inertia_kg_m2": [100, 200, 250], "orbit": {"altitude_km": 500}, "samples": 1' + "0" * 400 + "}"), JSON,
     422, r"samples: must be <= 1e\+09"),
    ("denormal-mu", "POST", "/v1/stability",
     body({"inertia_kg_m2": I3, "orbit": {"altitude_km": 1e-12, "mu_km3_s2": 5e-324}}), JSON, 422,
     r"gives no finite mean motion and period"),
    ("denormal-mean-motion", "POST", "/v1/simulate",
     body({"inertia_kg_m2": I3, "orbit": {"mean_motion_rad_s": 5e-324}}), JSON, 422,
     r"gives no finite mean motion and period"),
    ("tiny-radius", "POST", "/v1/linear-model",
     body({"inertia_kg_m2": I3, "orbit": {"altitude_km": 5e-324, "body_radius_km": 0}}), JSON, 422,
     r"gives no finite mean motion"),
    ("mass-at-the-centre", "POST", "/v1/torque",
     body({**LAGRANGE, "alpha_rad": [0, 0, 0], "masses": [{"mass_kg": 1, "position_m": [-6878137.0, 0, 0]},
                                                           {"mass_kg": 1, "position_m": [6878137.0, 0, 0]}]}),
     JSON, 422, r"masses\[0\] is 0 m from the central body's centre"),
    # wrong shapes and types
    ("inertia-2", "POST", "/v1/stability", body({"inertia_kg_m2": [100, 200], "orbit": LEO}), JSON, 422,
     r"must be \[Ix, Iy, Iz\] .* or a symmetric 3x3 tensor"),
    ("inertia-2x3", "POST", "/v1/stability", body({"inertia_kg_m2": [[1, 2, 3], [4, 5, 6]], "orbit": LEO}), JSON, 422,
     r"must be \[Ix, Iy, Iz\]"),
    ("inertia-ragged", "POST", "/v1/stability", body({"inertia_kg_m2": [[1, 0, 0], [0, 1], [0, 0, 1]], "orbit": LEO}),
     JSON, 422, r"found rows of lengths \[3, 2, 3\]"),
    ("inertia-mixed", "POST", "/v1/stability", body({"inertia_kg_m2": [1, [1, 2, 3], 3], "orbit": LEO}), JSON, 422,
     r"found a mix of numbers and lists"),
    ("inertia-object", "POST", "/v1/stability", body({"inertia_kg_m2": {"Ix": 1}, "orbit": LEO}), JSON, 422,
     r'found \{"Ix": 1\}'),
    ("inertia-string", "POST", "/v1/stability", body({"inertia_kg_m2": "100,200,250", "orbit": LEO}), JSON, 422,
     r'found "100,200,250"'),
    ("inertia-null", "POST", "/v1/stability", body({"inertia_kg_m2": None, "orbit": LEO}), JSON, 422, r"found null"),
    ("number-as-string", "POST", "/v1/stability", body({"inertia_kg_m2": I3, "orbit": {"altitude_km": "500"}}), JSON,
     422, r'orbit\.altitude_km: must be a number, found "500"'),
    ("bool-as-number", "POST", "/v1/stability", body({"inertia_kg_m2": [100, True, 250], "orbit": LEO}), JSON, 422,
     r"entry \[1\] must be a number"),
    ("bool-samples", "POST", "/v1/simulate", body({**LAGRANGE, "samples": True}), JSON, 422,
     r"samples: must be an integer, found true"),
    ("float-samples", "POST", "/v1/simulate", body({**LAGRANGE, "samples": 10.5}), JSON, 422, r"samples: must be"),
    ("list-for-object", "POST", "/v1/stability", body({"inertia_kg_m2": I3, "orbit": [500]}), JSON, 422,
     r"orbit: must be an object \(JSON object\), found \[500\]"),
    ("null-orbit", "POST", "/v1/stability", body({"inertia_kg_m2": I3, "orbit": None}), JSON, 422,
     r"orbit: must be an object"),
    ("object-for-list", "POST", "/v1/stability-map", body({"points": {"kx": 0.1}}), JSON, 422,
     r"points: must be a list \(JSON array\)"),
    ("string-in-points", "POST", "/v1/stability-map", body({"points": [[0.5, "x"]]}), JSON, 422,
     r'points\[0\]\[1\]: must be a number, found "x"'),
    ("50k-bad-points", "POST", "/v1/stability-map", body({"points": [["x", "y"]] * 50_000}), JSON, 422,
     r"and 99980 more problems"),
    ("long-string", "POST", "/v1/stability", body({**LAGRANGE, "model": "x" * 100_000}), JSON, 422,
     r'model: must be one of .*found "x+\.\.\.$'),
    ("enum-number", "POST", "/v1/simulate", body({**LAGRANGE, "model": 3}), JSON, 422, r"model: must be one of"),
    # empty things
    ("empty-inertia", "POST", "/v1/stability", body({"inertia_kg_m2": [], "orbit": LEO}), JSON, 422, r"found \[\]"),
    ("empty-alpha", "POST", "/v1/torque", body({**LAGRANGE, "alpha_deg": []}), JSON, 422,
     r"alpha_deg: must have at least 3 entries, found 0"),
    ("empty-points", "POST", "/v1/stability-map", body({"points": []}), JSON, 422, r"points: must have at least 1"),
    ("empty-masses", "POST", "/v1/torque", body({**LAGRANGE, "alpha_rad": [0, 0, 0], "masses": []}), JSON, 422,
     r"masses: must have at least 1"),
    ("empty-orbit", "POST", "/v1/stability", body({"inertia_kg_m2": I3, "orbit": {}}), JSON, 422,
     r"give exactly one of altitude_km"),
    ("empty-object", "POST", "/v1/stability", b"{}", JSON, 422, r"inertia_kg_m2: is required"),
    ("empty-body", "POST", "/v1/stability", b"", JSON, 422, r"the request needs a JSON body"),
    # bodies that are not a JSON object
    ("body-null", "POST", "/v1/stability", b"null", JSON, 422, r"must be an object \(JSON object\), found null"),
    ("body-string", "POST", "/v1/stability", b'"hello"', JSON, 422, r"must be a JSON object"),
    ("body-number", "POST", "/v1/stability", b"42", JSON, 422, r"must be an object"),
    ("body-array", "POST", "/v1/stability", b"[1, 2, 3]", JSON, 422, r"must be an object"),
    ("truncated", "POST", "/v1/stability", b'{"inertia_kg_m2": [100, 200', JSON, 422, r"not valid JSON"),
    ("trailing-garbage", "POST", "/v1/stability", body(LAGRANGE) + b" xyz", JSON, 422, r"not valid JSON: Extra data"),
    ("single-quotes", "POST", "/v1/stability", b"{'inertia_kg_m2': [1, 2, 3]}", JSON, 422, r"not valid JSON"),
    ("invalid-utf8", "POST", "/v1/stability", b'{"model": "\xff\xfe"}', JSON, 422, r"it is not UTF-8 text"),
    ("nested-arrays-100k", "POST", "/v1/stability", deep(100_000), JSON, 422, r"nested too deeply"),
    ("nested-objects-50k", "POST", "/v1/stability", b'{"a":' * 50_000 + b"1" + b"}" * 50_000, JSON, 422,
     r"nested too deeply"),
    ("nested-in-a-field", "POST", "/v1/stability-map", b'{"kx": ' + deep(5000) + b', "ky": {}}', JSON, 422,
     r"nested too deeply"),
    ("nested-900", "POST", "/v1/stability", b'{"inertia_kg_m2": ' + deep(900) + b', "orbit": {"altitude_km": 500}}',
     JSON, 422, r"inertia_kg_m2: must be \[Ix, Iy, Iz\]"),
    ("text-plain", "POST", "/v1/stability", body(LAGRANGE), {"Content-Type": "text/plain"}, 422,
     r"sent with Content-Type: application/json"),
    ("form-encoded", "POST", "/v1/stability", b"inertia_kg_m2=1", {"Content-Type": "application/x-www-form-urlencoded"},
     422, r"sent with Content-Type: application/json"),
    ("multipart", "POST", "/v1/stability", b'--x\r\nContent-Disposition: form-data; name="a"\r\n\r\n1\r\n--x--\r\n',
     {"Content-Type": "multipart/form-data; boundary=x"}, 422, r"sent with Content-Type: application/json"),
    # size
    ("body-over-limit", "POST", "/v1/torque",
     body({**LAGRANGE, "alpha_rad": [0, 0, 0], "masses": [{"mass_kg": 1.0, "position_m": [1.0, 2.0, 3.0]}] * 40_000}),
     JSON, 413, r"the request body is \d+ bytes; the limit is 1048576 bytes \(GG_MAX_BODY_BYTES\)"),
    ("lying-content-length", "POST", "/v1/stability", body(LAGRANGE), {**JSON, "Content-Length": "99999999999"},
     413, r"the request body is 99999999999 bytes"),
    # methods, paths, negotiation
    ("get-on-post", "GET", "/v1/stability", b"", {}, 405, r"GET is not allowed on /v1/stability; allowed: POST"),
    ("odd-method", "PATCH", "/v1/simulate", b"", {}, 405, r"allowed: POST"),
    ("unknown-path", "GET", "/v1/nothing", b"", {}, 404, r"Not Found"),
    ("long-path", "GET", "/v1/" + "a" * 8000, b"", {}, 404, r"Not Found"),
    ("accept-xml", "POST", "/v1/simulate", body(LAGRANGE), {**JSON, "Accept": "application/xml"}, 406,
     r"allows none of application/json, text/csv"),
    ("accept-q0", "POST", "/v1/simulate", body(LAGRANGE), {**JSON, "Accept": "application/json;q=0, text/csv;q=0"},
     406, r"allows none of"),
    ("accept-garbage", "POST", "/v1/simulate", body(LAGRANGE), {**JSON, "Accept": ";;;,,,q=x"}, 406, r"allows none"),
    # limits (the default ones) are refused before any work
    ("over-samples", "POST", "/v1/simulate", body({**LAGRANGE, "samples": 10**9}), JSON, 422,
     r"samples = 1000000000 exceeds the limit of 100001 \(GG_MAX_SAMPLES\)"),
    ("over-orbits", "POST", "/v1/simulate", body({**LAGRANGE, "duration": {"orbits": 1e6}}), JSON, 422,
     r"the limit is 1000 orbits \(GG_MAX_ORBITS\)"),
    ("over-steps", "POST", "/v1/simulate",
     body({**LAGRANGE, "duration": {"orbits": 1000}, "initial": {"alpha_dot_rad_s": [0.1, 0, 0]}, "rtol": 1e-14}), JSON,
     422, r"integrator steps .* \(GG_MAX_INTEGRATOR_STEPS\)"),
    ("over-map", "POST", "/v1/stability-map", body({"kx": {"num": 100_001}, "ky": {"num": 100_001}}), JSON, 422,
     r"the map has 10000200001 points; the limit is 250000 \(GG_MAX_MAP_POINTS\)"),
]


@pytest.fixture(scope="module")
def hclient():
    with make_client() as c:
        yield c


def raw_exchange(base: str, request: bytes, timeout_s: float = 10.0):
    """Send raw bytes to the server; return (status line and headers, b"", body start)."""
    host, port = base.removeprefix("http://").split(":")
    with socket.create_connection((host, int(port)), timeout=timeout_s) as sock:
        sock.sendall(request)
        data = b""
        while True:  # the head, then as much body as its Content-Length says (or until the server closes)
            head, sep, rest = data.partition(b"\r\n\r\n")
            if sep:
                length = re.search(rb"(?im)^content-length: *(\d+)", head)
                if length is None or len(rest) >= int(length.group(1)):
                    break
            chunk = sock.recv(65536)
            if not chunk:
                break
            data += chunk
    head, sep, rest = data.partition(b"\r\n\r\n")
    return head, sep, rest


def send(c, method, path, content, headers):
    return c.request(method, path, content=content if content else None, headers=headers)


@pytest.mark.parametrize("name, method, path, content, headers, status, message", HOSTILE,
                         ids=[h[0] for h in HOSTILE])
def test_hostile_payload_gets_its_4xx_and_a_plain_message(hclient, name, method, path, content, headers, status,
                                                          message):
    r = send(hclient, method, path, content, headers)
    assert r.status_code == status, (name, r.status_code, r.text[:500])
    out = r.json()
    assert set(out) == {"detail", "errors"}
    assert re.search(message, out["detail"]), (name, out["detail"][:500])
    assert all(set(e) == {"field", "message"} for e in out["errors"])
    assert len(r.content) < 10_000, "an error answer is never much larger than a page"
    assert r.headers["x-request-id"]


def test_chunked_body_over_the_limit_is_413(hclient):
    def chunks():
        yield b'{"inertia_kg_m2": [100, 200, 250], "orbit": {"altitude_km": 500}, "pad": "'
        for _ in range(300):
            yield b"x" * 4096
        yield b'"}'

    r = hclient.post("/v1/stability", content=chunks(), headers=JSON)
    assert r.status_code == 413
    assert "the request body is more than 1048576 bytes; the limit is 1048576 bytes (GG_MAX_BODY_BYTES)" in \
        r.json()["detail"]


def test_the_table_covers_what_the_issue_lists():
    names = {h[0] for h in HOSTILE}
    for needed in ("typo-nested", "nan", "infinity", "1e308", "inertia-2x3", "number-as-string", "empty-inertia",
                   "nested-arrays-100k", "body-over-limit"):
        assert needed in names
    assert len(HOSTILE) >= 60


@pytest.mark.server
def test_the_whole_table_against_a_real_server_leaves_it_healthy(tmp_path):
    with uvicorn_server(tmp_path, warm_up="false") as server, httpx.Client(base_url=server.base, timeout=30) as c:
        for name, method, path, content, headers, status, message in HOSTILE:
            if "Content-Length" in headers:
                continue  # httpx will not send a lying Content-Length; a raw socket does, below
            r = c.request(method, path, content=content or None, headers=headers)
            assert r.status_code == status, (name, r.status_code, r.text[:300])
            assert re.search(message, r.json()["detail"]), name
        head, _, rest = raw_exchange(server.base, b"POST /v1/stability HTTP/1.1\r\nHost: x\r\n"
                                     b"Content-Type: application/json\r\nContent-Length: 99999999999\r\n\r\n{")
        assert head.startswith(b"HTTP/1.1 413"), head
        assert b"GG_MAX_BODY_BYTES" in rest
        assert c.get("/healthz").json() == {"status": "ok"}
        assert c.post("/v1/stability", json=LAGRANGE).status_code == 200
        metrics = c.get("/metrics").text
    assert 'status="500"' not in metrics
    assert "Traceback" not in server.log()
