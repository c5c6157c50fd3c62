"""The body of every error response, and the error responses each kind of operation declares."""

from pydantic import Field

from .base import ResponseModel


class ErrorItem(ResponseModel):
    field: str | None = Field(description="Dotted path of the request field, e.g. orbit.altitude_km; null if none.")
    message: str = Field(description="What is wrong, in plain words.")


class ErrorBody(ResponseModel):
    """Body of every 4xx/5xx response."""

    detail: str = Field(description="All problems in one sentence, each prefixed with its field.")
    errors: list[ErrorItem] = Field(description="The problems one by one.")


AUTH_RESPONSES = {
    401: {"model": ErrorBody, "description": "Missing or invalid API key; only when the server sets GG_API_KEYS."},
}
ERROR_RESPONSES = {
    422: {"model": ErrorBody, "description": "Invalid input: the body names the field and says what is wrong."},
    413: {"model": ErrorBody, "description": "Request body larger than GG_MAX_BODY_BYTES."},
    **AUTH_RESPONSES,
}
HEAVY_RESPONSES = {
    **ERROR_RESPONSES,
    503: {
        "model": ErrorBody,
        "description": (
            "All workers busy and the queue full (GG_MAX_QUEUED_JOBS), or the request ran longer than "
            "GG_COMPUTE_TIMEOUT_S; retry later (Retry-After)."
        ),
    },
}
