"""ASGI middleware: the request body size limit (GG_MAX_BODY_BYTES -> 413 with a JSON body), its read
deadline (GG_BODY_TIMEOUT_S -> 408) and memory budget (GG_MAX_BUFFERED_BODY_BYTES -> 503), optional
API keys (GG_API_KEYS -> 401; each request's key name in scope["state"]["tenant"]), security headers
on every response, and relative redirects."""

import asyncio
import ctypes
import hashlib
import hmac
import re

from .errors import AuthenticationError, BodyTooLargeError, error_response, json_error


class BodyBudget:
    """Bytes of request bodies held in memory across all connections of one app (GG_MAX_BUFFERED_BODY_BYTES).

    A request reserves its body's size (its Content-Length, or as it arrives when chunked) before
    the body is read and keeps it until its response is complete, since the parsed body lives that
    long; a body that does not fit gets 503. One event loop serves the app, so no lock is needed.
    """

    def __init__(self, limit_bytes: int):
        self.limit_bytes = int(limit_bytes)
        self.held_bytes = 0
        self.peak_bytes = 0
        self.refused = 0

    def take(self, n: int) -> bool:
        if n > 0 and self.held_bytes + n > self.limit_bytes:
            self.refused += 1
            return False
        self.held_bytes += n
        self.peak_bytes = max(self.peak_bytes, self.held_bytes)
        return True

    def give(self, n: int) -> None:
        self.held_bytes -= n


TRIM_AFTER_BYTES = 1 << 20
"""After a request whose body held at least this much (bytes), once no body is held, the C heap's
free pages are returned to the system (glibc malloc_trim), so resident memory falls back after load."""


def _load_malloc_trim():
    try:
        return ctypes.CDLL("libc.so.6").malloc_trim
    except (OSError, AttributeError):  # not glibc: nothing to trim
        return None


_malloc_trim = _load_malloc_trim()


def trim_memory() -> bool:
    """Give the C heap's free memory back to the system (glibc only); True if something was released."""
    return bool(_malloc_trim(0)) if _malloc_trim is not None else False


class BodySizeLimit:
    """Reject request bodies larger than max_body_bytes before the app sees them; bound the time and
    the memory bodies take.

    A Content-Length above the limit is refused at once (413); otherwise the body is read (up to the
    limit) and replayed to the app, so chunked uploads are bounded too. The whole body must arrive
    within body_timeout_s of the headers, else 408 and the connection is closed (a client sending 1
    byte/s, or stopping short of its Content-Length, holds nothing for long). Bodies held at once, over
    all connections, are bounded by the budget (GG_MAX_BUFFERED_BODY_BYTES): a body that does not fit
    gets 503 with Retry-After, unread.
    """

    def __init__(self, app, max_body_bytes: int, path_limits=(), body_timeout_s: float | None = None,
                 budget: BodyBudget | None = None, on_timeout=None):
        self.app = app
        self.max_body_bytes = max_body_bytes
        self.path_limits = tuple(path_limits)
        """(path prefix, limit in bytes, setting name) overriding max_body_bytes, e.g. /v1/batch/."""
        self.body_timeout_s = body_timeout_s
        self.budget = budget if budget is not None else BodyBudget(1 << 62)
        self.on_timeout = on_timeout
        """Called with "body" when a body does not arrive in time (for a metric)."""

    def _limit_for(self, path: str) -> tuple[int, str]:
        for prefix, limit, setting in self.path_limits:
            if path.startswith(prefix):
                return limit, setting
        return self.max_body_bytes, "GG_MAX_BODY_BYTES"

    def _too_large(self, size_text: str, limit: int, setting: str) -> BodyTooLargeError:
        return BodyTooLargeError(
            f"the request body is {size_text}; the limit is {limit} bytes ({setting})",
            field="body",
        )

    def _no_room(self, size_text: str):
        b = self.budget
        return json_error(503, [{"field": "body", "message": (
            f"the server already holds {b.held_bytes} bytes of request bodies and {size_text} more do not fit "
            f"within GG_MAX_BUFFERED_BODY_BYTES = {b.limit_bytes} bytes; retry later")}],
            {"Retry-After": "2", "Connection": "close"})

    def _timed_out(self, received: int, expected: int | None):
        if self.on_timeout is not None:
            self.on_timeout("body")
        of = f" of {expected}" if expected is not None else ""
        return json_error(408, [{"field": "body", "message": (
            f"the request body did not arrive within GG_BODY_TIMEOUT_S = {self.body_timeout_s:g} s "
            f"({received}{of} bytes received)")}], {"Connection": "close"})

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        path, root = scope.get("path", ""), scope.get("root_path", "")
        limit, setting = self._limit_for(path[len(root):] if root and path.startswith(root) else path)
        length = None
        for name, value in scope.get("headers", ()):
            if name == b"content-length":
                try:
                    length = int(value)
                except ValueError:
                    length = None
                if length is not None and length > limit:
                    error = self._too_large(f"{length} bytes", limit, setting)
                    return await error_response(error)(scope, receive, send)
        reserved = 0
        try:
            if length:
                if not self.budget.take(length):
                    return await self._no_room(f"{length} bytes")(scope, receive, send)
                reserved = length
            chunks, size, more = [], 0, True
            loop = asyncio.get_running_loop()
            deadline = None if self.body_timeout_s is None else loop.time() + self.body_timeout_s
            while more:
                try:
                    async with asyncio.timeout_at(deadline):
                        message = await receive()
                except TimeoutError:
                    return await self._timed_out(size, length)(scope, receive, send)
                if message["type"] == "http.disconnect":
                    return
                chunk = message.get("body", b"")
                size += len(chunk)
                if size > limit:
                    error = self._too_large(f"more than {limit} bytes", limit, setting)
                    return await error_response(error)(scope, receive, send)
                if size > reserved:  # chunked, or more than announced
                    if not self.budget.take(size - reserved):
                        return await self._no_room(f"{size - reserved} bytes")(scope, receive, send)
                    reserved = size
                chunks.append(chunk)
                more = message.get("more_body", False)
            body = b"".join(chunks)
            del chunks
            replayed = False

            async def replay():
                nonlocal replayed
                if not replayed:
                    replayed = True
                    return {"type": "http.request", "body": body, "more_body": False}
                return await receive()

            await self.app(scope, replay, send)
        finally:
            self.budget.give(reserved)
            if reserved >= TRIM_AFTER_BYTES and self.budget.held_bytes == 0:
                asyncio.get_running_loop().run_in_executor(None, trim_memory)


# --- API keys ----------------------------------------------------------------------------------


def _digest(key: str | bytes) -> bytes:
    return hashlib.sha256(key.encode() if isinstance(key, str) else key).digest()


_KEY_NAME = re.compile(r"[A-Za-z0-9_.-]{1,64}")


def parse_keys(entries) -> list[tuple[str, str]]:
    """(name, secret) of each GG_API_KEYS entry: ``name:secret``, or a bare secret, named
    ``key-<8 hex digits of its SHA-256>`` (so logs and metrics never show a secret)."""
    keys = []
    for entry in entries:
        name, sep, secret = entry.partition(":")
        if sep and secret and _KEY_NAME.fullmatch(name):
            keys.append((name, secret))
        else:
            keys.append(("key-" + hashlib.sha256(entry.encode()).hexdigest()[:8], entry))
    return keys


def tenant_of(scope) -> str | None:
    """The name of the API key that opened this request (None when GG_API_KEYS is not set)."""
    return scope.get("state", {}).get("tenant")


class ApiKeyAuth:
    """When GG_API_KEYS is set: every /v1 request needs exactly one valid key, else 401 with a JSON body.

    The key comes as ``Authorization: Bearer <key>`` or ``X-API-Key: <key>``; a request carrying
    more than one (several headers, or both kinds) is refused, so one request tests one guess.
    Keys are compared as SHA-256 digests with hmac.compare_digest against every configured key
    (no early exit), so the time taken says nothing about how much of a key matched or which one.
    The matching key's name goes to ``scope["state"]["tenant"]`` (sweep ownership, quotas, the
    access log). Paths outside /v1 (/healthz, /metrics, the docs and the dashboard page) stay open.
    Installed outside the body limit, so a request without a key is refused before its body is read.
    """

    def __init__(self, app, keys):
        self.app = app
        self.keys = [(name, _digest(secret)) for name, secret in parse_keys(keys)]

    def _match(self, presented: bytes) -> str | None:
        d = _digest(presented)
        found = None
        for name, expected in self.keys:
            if hmac.compare_digest(d, expected):
                found = name
        return found

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        path = scope.get("path", "")
        root = scope.get("root_path", "")
        if root and path.startswith(root):
            path = path[len(root):]
        if not (path == "/v1" or path.startswith("/v1/")):
            return await self.app(scope, receive, send)
        presented = []
        for name, value in scope.get("headers", ()):
            if name == b"authorization":
                scheme, _, token = value.strip().partition(b" ")
                if scheme.lower() == b"bearer" and token.strip():
                    presented.append(token.strip())
            elif name == b"x-api-key" and value.strip():
                presented.append(value.strip())
        tenant = self._match(presented[0]) if len(presented) == 1 else None
        if tenant is not None:
            scope.setdefault("state", {})["tenant"] = tenant
            return await self.app(scope, receive, send)
        if len(presented) > 1:
            message = f"send one API key, found {len(presented)} (Authorization: Bearer and X-API-Key headers)"
        else:
            message = (
                "the API key is not valid" if presented else "this server requires an API key"
            ) + ": send Authorization: Bearer <key> or X-API-Key: <key> (GG_API_KEYS)"
        error = AuthenticationError(message, field="Authorization", headers={"WWW-Authenticate": "Bearer"})
        await error_response(error)(scope, receive, send)


# --- response headers --------------------------------------------------------------------------

API_CSP = b"default-src 'none'; frame-ancestors 'none'"
"""For responses that are data (JSON, CSV, pictures): nothing may load or frame them."""


class SecurityHeaders:
    """Every response gets ``X-Content-Type-Options: nosniff`` and every data response (not an HTML
    page: the dashboard sets its own policy, /docs needs its scripts)
    ``Content-Security-Policy: default-src 'none'; frame-ancestors 'none'``.
    A redirect's ``Location`` is made relative (path and query), never built from the Host header."""

    def __init__(self, app):
        self.app = app

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)

        async def send_with_headers(message):
            if message["type"] == "http.response.start":
                headers = list(message.get("headers", ()))
                names = {k.lower() for k, _ in headers}
                if b"x-content-type-options" not in names:
                    headers.append((b"x-content-type-options", b"nosniff"))
                html = any(k.lower() == b"content-type" and v.startswith(b"text/html") for k, v in headers)
                if b"content-security-policy" not in names and not html:  # pages (/docs) set their own
                    headers.append((b"content-security-policy", API_CSP))
                if 300 <= message["status"] < 400:
                    headers = [(k, _relative(v) if k.lower() == b"location" else v) for k, v in headers]
                message = {**message, "headers": headers}
            await send(message)

        await self.app(scope, receive, send_with_headers)


def _relative(location: bytes) -> bytes:
    """http://whatever-host/v1/x?y -> /v1/x?y (a relative Location needs no trusted Host)."""
    scheme, sep, rest = location.partition(b"://")
    if not sep or b"/" in scheme:
        return location
    _, slash, tail = rest.partition(b"/")
    return b"/" + tail if slash else b"/"
