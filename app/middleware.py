"""ASGI middleware: the request body size limit (GG_MAX_BODY_BYTES -> 413 with a JSON body)."""

from .errors import BodyTooLargeError, error_response


class BodySizeLimit:
    """Reject request bodies larger than max_body_bytes before the app sees them.

    A Content-Length above the limit is refused at once; otherwise the body is read (up to the
    limit) and replayed to the app, so chunked uploads are bounded too.
    """

    def __init__(self, app, max_body_bytes: int):
        self.app = app
        self.max_body_bytes = max_body_bytes

    def _too_large(self, size_text: str) -> BodyTooLargeError:
        return BodyTooLargeError(
            f"the request body is {size_text}; the limit is {self.max_body_bytes} bytes (GG_MAX_BODY_BYTES)",
            field="body",
        )

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        limit = self.max_body_bytes
        for name, value in scope.get("headers", ()):
            if name == b"content-length":
                try:
                    length = int(value)
                except ValueError:
                    length = None
                if length is not None and length > limit:
                    return await error_response(self._too_large(f"{length} bytes"))(scope, receive, send)
        chunks, size, more = [], 0, True
        while more:
            message = await receive()
            if message["type"] == "http.disconnect":
                return
            chunk = message.get("body", b"")
            size += len(chunk)
            if size > limit:
                return await error_response(self._too_large(f"more than {limit} bytes"))(scope, receive, send)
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
