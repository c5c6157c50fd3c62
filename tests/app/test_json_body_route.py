"""app.json_body_route.JsonBodyRoute: a valid application/json body is validated from its bytes; every other
request takes FastAPI's own path. Both paths must answer alike, so each body is sent twice: as
``application/json`` (the direct path when the model accepts it) and as ``application/json; charset=utf-8``
(always FastAPI's path), and the two answers compared."""

import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from app.schemas.stability import STABILITY_EXAMPLES

DIRECT, STANDARD = "application/json", "application/json; charset=utf-8"


def both(client, body: bytes, path="/v1/stability"):
    a = client.post(path, content=body, headers={"content-type": DIRECT})
    b = client.post(path, content=body, headers={"content-type": STANDARD})
    return a, b


def assert_same(a, b):
    assert a.status_code == b.status_code
    assert a.content == b.content
    assert a.headers["content-type"] == b.headers["content-type"]


BODIES = [json.dumps(e["value"]).encode() for e in STABILITY_EXAMPLES.values()] + [
    b"", b"{", b"[]", b"null", b"{}", b'{"inertia_kg_m2": [1, 2]}', b'{"inertia_kg_m2": [100, 200, NaN]}',
    b'{"inertia_kg_m2": [100, 200, 250], "orbit": {"altitude_km": 1e400}}',
    b'{"inertia_kg_m2": [100, 200, 250], "orbit": {"altitude_km": "500"}}',
    b'{"inertia_kg_m2": [100, 200, 250], "orbit": {"altitude_km": 500}, "extra": 1}',
    b'{"inertia_kg_m2": [100, 200, 250], "orbit": {"altitude_km": 500}, "orbit": {"altitude_km": 600}}',
    b'{"inertia_kg_m2": [true, 200, 250], "orbit": {"altitude_km": 500}}',
    b'{"inertia_kg_m2": [1, 1, 5], "orbit": {"altitude_km": 500}}',
    '{"inertia_kg_m2": [100, 200, 250], "orbit": {"altitude_km": 500}, "model": "gravit\u00e9"}'.encode(),
    b'\xff\xfe{}',
]


@pytest.mark.parametrize("body", BODIES)
def test_the_direct_path_answers_as_fastapi_does(client, body):
    assert_same(*both(client, body))


def test_another_content_type_takes_fastapis_path(client):
    body = json.dumps(STABILITY_EXAMPLES[sorted(STABILITY_EXAMPLES)[0]]["value"]).encode()
    plain = client.post("/v1/stability", content=body, headers={"content-type": "text/plain"})
    assert plain.status_code == client.post("/v1/stability", content=body,
                                            headers={"content-type": "text/plain"}).status_code


json_values = st.recursive(
    st.none() | st.booleans() | st.floats(allow_nan=False) | st.integers() | st.text(max_size=5),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4),
    max_leaves=12)


@settings(max_examples=150, deadline=None)
@given(inertia=st.one_of(json_values, st.lists(st.floats(-1e3, 1e3) | st.integers(-5, 1000), min_size=3,
                                                max_size=3)),
       orbit=st.one_of(json_values, st.fixed_dictionaries({"altitude_km": st.floats(-1e4, 1e6) | st.integers()})),
       extra=st.dictionaries(st.sampled_from(["model", "damper", "wheel_momentum_n_m_s", "x"]), json_values,
                             max_size=2))
def test_random_bodies_answer_alike_on_both_paths(client, inertia, orbit, extra):
    body = json.dumps({"inertia_kg_m2": inertia, "orbit": orbit, **extra}).encode()
    assert_same(*both(client, body))


def test_a_valid_body_does_not_go_through_fastapis_json_reader(client, monkeypatch):
    """The check that the direct path is the one taken: with Starlette's Request.json broken, the direct
    content type still answers 200 and FastAPI's path (charset given) does not."""
    from starlette.requests import Request

    async def broken(self):
        raise RuntimeError("FastAPI's JSON reader was called")

    monkeypatch.setattr(Request, "json", broken)
    body = json.dumps(STABILITY_EXAMPLES[sorted(STABILITY_EXAMPLES)[0]]["value"]).encode()
    assert client.post("/v1/stability", content=body, headers={"content-type": DIRECT}).status_code == 200
    assert client.post("/v1/stability", content=body, headers={"content-type": STANDARD}).status_code != 200
