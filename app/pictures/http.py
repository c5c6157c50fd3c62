"""Pictures over HTTP: the responses a picture operation declares, the format a request asks for,
and the response that carries the bytes (shared by every router that draws)."""

from starlette.responses import Response

from ..openapi_responses import picture_responses
from ..responses import negotiate
from ..schemas.errors import HEAVY_RESPONSES
from .render import FORMATS

SVG, PNG = FORMATS["svg"], FORMATS["png"]


def image_responses(what: str) -> dict:
    """The OpenAPI responses of an operation that answers a picture of `what` (and may be busy)."""
    return {**picture_responses(what), **HEAVY_RESPONSES}


def picture_format(fmt: str | None, accept: str | None) -> str:
    """The format asked for by name, else by the Accept header (SVG when it allows both)."""
    if fmt is not None:
        return fmt
    return "svg" if negotiate(accept, offered=(SVG, PNG)) == SVG else "png"


def picture_response(data: bytes, fmt: str, name: str, headers: dict | None = None) -> Response:
    """The picture's bytes, inline, named name.fmt."""
    h = {"Content-Disposition": f'inline; filename="{name}.{fmt}"', **(headers or {})}
    return Response(data, media_type=FORMATS[fmt], headers=h)
