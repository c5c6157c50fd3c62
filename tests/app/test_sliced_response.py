"""Large response bodies reach the server in slices (app.responses.SlicedResponse): the same bytes, one
Content-Length, in process and over a real uvicorn connection."""

import asyncio

import numpy as np
import orjson
import pytest

from app.responses import SEND_SLICE_BYTES, SlicedResponse

from .conftest import make_client
from .server_process import uvicorn_server


def messages_of(response) -> list:
    sent = []

    async def send(message):
        sent.append(message)

    async def receive():  # never called
        raise AssertionError

    asyncio.run(response(scope={"type": "http"}, receive=receive, send=send))
    return sent


@pytest.mark.parametrize("size", [0, 10, SEND_SLICE_BYTES, SEND_SLICE_BYTES + 1, 3 * SEND_SLICE_BYTES + 5])
def test_a_body_goes_in_slices_of_the_slice_size_under_one_content_length(size):
    body = bytes(np.random.default_rng(size).integers(0, 256, size, dtype=np.uint8))
    start, *parts = messages_of(SlicedResponse(body, media_type="application/octet-stream"))
    assert start["type"] == "http.response.start" and start["status"] == 200
    assert (b"content-length", str(size).encode()) in start["headers"]
    expected = max(1, -(-size // SEND_SLICE_BYTES))  # ceil, and one (possibly empty) message for a small body
    assert len(parts) == expected
    assert b"".join(bytes(p["body"]) for p in parts) == body
    assert [p.get("more_body", False) for p in parts] == [True] * (expected - 1) + [False]
    assert all(len(p["body"]) <= SEND_SLICE_BYTES for p in parts)


def test_a_memoryview_body_is_sliced_without_copies():
    body = memoryview(bytearray(b"x" * (2 * SEND_SLICE_BYTES + 1)))
    _, *parts = messages_of(SlicedResponse(body, media_type="application/octet-stream"))
    assert len(parts) == 3 and all(isinstance(p["body"], memoryview) for p in parts)
    assert all(p["body"].obj is body.obj for p in parts)  # views of the same buffer


ARROW = "application/vnd.apache.arrow.stream"


@pytest.mark.server
@pytest.mark.slow
def test_large_batch_answers_over_http_are_the_in_process_bytes(tmp_path):
    """20,000 designs (JSON answer 3.2 MB, Arrow 1.3 MB: several slices each) through uvicorn's write path."""
    import httpx

    s = np.random.default_rng(4).uniform(1.0, 1000.0, (20_000, 3))
    inertias = np.column_stack([s[:, 1] + s[:, 2], s[:, 0] + s[:, 2], s[:, 0] + s[:, 1]])
    body = orjson.dumps({"inertia_kg_m2": inertias, "orbit": {"altitude_km": 500.0}},
                        option=orjson.OPT_SERIALIZE_NUMPY)
    accepts = ("application/json", "text/csv", ARROW)
    with make_client() as c:
        local = {a: c.post("/v1/batch/stability", content=body, headers={"Content-Type": "application/json",
                                                                          "Accept": a}) for a in accepts}
    with uvicorn_server(tmp_path, warm_up="false") as server, httpx.Client(base_url=server.base, timeout=60) as c:
        remote = {a: c.post("/v1/batch/stability", content=body, headers={"Content-Type": "application/json",
                                                                           "Accept": a}) for a in accepts}
    for a in accepts:
        assert local[a].status_code == remote[a].status_code == 200, a
        assert len(remote[a].content) > 2 * SEND_SLICE_BYTES, a
        assert remote[a].headers["content-length"] == str(len(remote[a].content)), a
        assert remote[a].content == local[a].content, a
