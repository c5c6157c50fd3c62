"""ASGI middleware: the request body size limit (GG_MAX_BODY_BYTES -> 413 with a JSON body) and
optional API keys (GG_API_KEYS -> 401)."""

import hashlib
import hmac

from .errors import AuthenticationError, BodyTooLargeError, error_response


class BodySizeLimit:
    """Reject request bodies larger than max_body_bytes before the app sees them.

    A Content-Length above the limit is refused at once; otherwise the body is read (up to the
    limit) and replayed to the app, so chunked uploads are bounded too.
    """

    def __init__(self, app, max_body_bytes: int, path_limits=()):
        self.app = app
        self.max_body_bytes = max_body_bytes
        self.path_limits = tuple(path_limits)
        """(path prefix, limit in bytes, setting name) overriding max_body_bytes, e.g. /v1/batch/."""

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

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        path, root = scope.get("path", ""), scope.get("root_path", "")
        limit, setting = self._limit_for(path[len(root):] if root and path.startswith(root) else path)
        for name, value in scope.get("headers", ()):
            if name == b"content-length":
                try:
                    length = int(value)
                except ValueError:
                    length = None
                if length is not None and length > limit:
                    error = self._too_large(f"{length} bytes", limit, setting)
                    return await error_response(error)(scope, receive, send)
        chunks, size, more = [], 0, True
        while more:
            message = await receive()
            if message["type"] == "http.disconnect":
                return
            chunk = message.get("body", b"")
            size += len(chunk)
            if size > limit:
                error = self._too_large(f"more than {limit} bytes", limit, setting)
                return await error_response(error)(scope, receive, send)
            chunks.append(chunk)
            more = message.get("more_body", False)
        body = b"".join(chunks)
        replayed = False

        async def replay():
            nonlocal replayed
            if not replayed:
                replayed = True
                return {"type": "http.request", "body": body, "more_body": False}
            return await receive()

        await self.app(scope, replay, send)


# --- API keys ----------------------------------------------------------------------------------


def _digest(key: str | bytes) -> bytes:
    return hashlib.sha256(key.encode() if isinstance(key, str) else key).digest()


class ApiKeyAuth:
    """When GG_API_KEYS is set: every /v1 request needs a valid key, else 401 with a JSON body.

    The key comes as ``Authorization: Bearer <key>`` or ``X-API-Key: <key>``. Keys are compared
    as SHA-256 digests with hmac.compare_digest against every configured key (no early exit),
    so the time taken says nothing about how much of a key matched or which one. Paths outside
    /v1 (/healthz, /metrics, the docs and the dashboard page) stay open. Installed outside the
    body limit, so a request without a key is refused before its body is read.
    """

    def __init__(self, app, keys):
        self.app = app
        self.digests = [_digest(k) for k in keys]

    def _valid(self, presented: list[bytes]) -> bool:
        ok = False
        for candidate in presented:
            d = _digest(candidate)
            for expected in self.digests:
                ok |= hmac.compare_digest(d, expected)
        return ok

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
        if self._valid(presented):
            return await self.app(scope, receive, send)
        message = (
            "the API key is not valid" if presented else "this server requires an API key"
        ) + ": send Authorization: Bearer <key> or X-API-Key: <key> (GG_API_KEYS)"
        error = AuthenticationError(message, field="Authorization", headers={"WWW-Authenticate": "Bearer"})
        await error_response(error)(scope, receive, send)
