"""Serve the app: uvicorn with a header read deadline and a bounded shutdown.

    python -m app.server --host 127.0.0.1 --port 8000     (make serve; gg-attitude serve; the Dockerfile)

What uvicorn alone does not do, and where it is done instead:

* Headers (GG_HEADER_TIMEOUT_S): uvicorn never times out a client that sends its request line and
  headers slowly, or not at all. :class:`GuardedH11Protocol` (uvicorn's h11 protocol plus a timer)
  answers 408 and closes the connection when a request's headers are not complete that long after
  its first byte (or after the connection opened). Counted in ``gg_http_read_timeouts{phase="headers"}``.
* Bodies (GG_BODY_TIMEOUT_S, GG_MAX_BUFFERED_BODY_BYTES): in the ASGI app
  (:class:`app.middleware.BodySizeLimit`): the whole body within the deadline, else 408; the bytes
  of bodies held at once are capped, else 503.
* Memory: :func:`tune_malloc` keeps large buffers out of glibc's heap, so they are returned when
  freed, and BodySizeLimit trims the heap once large bodies are gone.
* Shutdown (GG_SHUTDOWN_GRACE_S): uvicorn's ``timeout_graceful_shutdown``: after SIGTERM requests in
  flight have that long to finish, then they are cancelled and the server exits, whatever clients
  are still connected. Idle keep-alive connections close after GG_KEEP_ALIVE_TIMEOUT_S.
"""

import argparse
import ctypes
import logging

import uvicorn
from uvicorn.protocols.http.h11_impl import H11Protocol

log = logging.getLogger("app")


def _timeout_response(seconds: float) -> bytes:
    body = (b'{"detail":"the request headers did not arrive within GG_HEADER_TIMEOUT_S = %s s",'
            b'"errors":[{"field":"headers","message":"the request headers did not arrive within '
            b'GG_HEADER_TIMEOUT_S = %s s"}]}') % ((f"{seconds:g}".encode(),) * 2)
    return (b"HTTP/1.1 408 Request Timeout\r\ncontent-type: application/json\r\nconnection: close\r\n"
            b"content-length: %d\r\n\r\n" % len(body)) + body


class GuardedH11Protocol(H11Protocol):
    """uvicorn's h11 protocol with a deadline on each request's headers (408, then close)."""

    header_timeout_s: float = 30.0
    on_timeout = None
    """Called with "headers" when a client runs out of time (a metric)."""

    def connection_made(self, transport):
        super().connection_made(transport)
        self._header_timer = None
        self._arm()  # the first request's headers are due from the moment the connection opens

    def _waiting_for_headers(self) -> bool:
        return self.cycle is None or self.cycle.response_complete

    def _arm(self):
        if self._header_timer is None:
            self._header_timer = self.loop.call_later(self.header_timeout_s, self._headers_late)

    def _disarm(self):
        if self._header_timer is not None:
            self._header_timer.cancel()
            self._header_timer = None

    def data_received(self, data: bytes) -> None:
        super().data_received(data)
        if self.transport.is_closing() or not self._waiting_for_headers():
            self._disarm()
        else:  # a partial request line or headers: they are due within the deadline
            self._arm()

    def on_response_complete(self) -> None:
        super().on_response_complete()
        self._disarm()  # idle until the next request: the keep-alive timeout applies

    def connection_lost(self, exc) -> None:
        self._disarm()
        super().connection_lost(exc)

    def _headers_late(self) -> None:
        self._header_timer = None
        if self.transport.is_closing() or not self._waiting_for_headers():
            return
        if self.on_timeout is not None:
            self.on_timeout("headers")
        try:
            self.transport.write(_timeout_response(self.header_timeout_s))
        finally:
            self.transport.close()


def protocol_for(settings, on_timeout=None) -> type[GuardedH11Protocol]:
    """A GuardedH11Protocol class with this server's header deadline and metric."""
    return type("GuardedH11Protocol", (GuardedH11Protocol,), {
        "header_timeout_s": float(settings.header_timeout_s),
        "on_timeout": staticmethod(on_timeout) if on_timeout is not None else None,
    })


def config(app, host: str = "127.0.0.1", port: int = 8000, **overrides) -> uvicorn.Config:
    """The uvicorn configuration of a gg-attitude server for this app (its settings in app.state)."""
    settings = app.state.settings
    metrics = getattr(app.state, "metrics", None)
    on_timeout = None if metrics is None else (lambda phase: metrics.read_timeouts.labels(phase).inc())
    return uvicorn.Config(
        app, host=host, port=port, http=protocol_for(settings, on_timeout), lifespan="on",
        timeout_keep_alive=settings.keep_alive_timeout_s,
        timeout_graceful_shutdown=settings.shutdown_grace_s,
        access_log=False,  # app.access writes the one access line per request (JSON); uvicorn's text line was a second
        **overrides,
    )


M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3  # glibc mallopt parameters
MMAP_THRESHOLD_BYTES = 1 << 20


def tune_malloc() -> bool:
    """glibc: allocations of 1 MiB and more (bodies, responses of tens of MB) each in their own
    mmap, handed back to the system when freed. By default glibc raises this threshold (up to 32 MiB)
    after the first such buffer is freed, so later ones come from the heap and resident memory stays
    high after load. False where there is no glibc."""
    try:
        libc = ctypes.CDLL("libc.so.6")
        return bool(libc.mallopt(M_MMAP_THRESHOLD, MMAP_THRESHOLD_BYTES)) and bool(
            libc.mallopt(M_TRIM_THRESHOLD, MMAP_THRESHOLD_BYTES))
    except (OSError, AttributeError):
        return False


def serve(host: str = "127.0.0.1", port: int = 8000) -> None:
    """Run the server until SIGTERM or SIGINT (settings from GG_*)."""
    tune_malloc()
    from .main import app

    uvicorn.Server(config(app, host, port)).run()


def build_parser(parser=None) -> argparse.ArgumentParser:
    parser = parser if parser is not None else argparse.ArgumentParser(
        prog="python -m app.server", description="Serve the gg-attitude API (settings from GG_* variables).")
    parser.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    parser.add_argument("--port", type=int, default=8000, help="TCP port (default 8000)")
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    serve(args.host, args.port)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
