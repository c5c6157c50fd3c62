"""GET /: the dashboard page (app/static: plain HTML, CSS and JavaScript, no build step).

The page calls this server's JSON and picture endpoints with fetch() on relative URLs; its
Content-Security-Policy allows nothing else (no CDN, no external fonts).
"""

from pathlib import Path

from fastapi import APIRouter, HTTPException
from starlette.responses import FileResponse

STATIC_DIR = Path(__file__).resolve().parent.parent / "static"
FILES = {"index.html": "text/html; charset=utf-8", "app.js": "text/javascript; charset=utf-8",
         "style.css": "text/css; charset=utf-8", "presets.json": "application/json"}
"""The files served, with their media types; anything else is 404."""

HEADERS = {
    "Cache-Control": "no-cache",
    "Content-Security-Policy": (
        "default-src 'self'; img-src 'self' blob: data:; style-src 'self'; script-src 'self'; "
        "connect-src 'self'; base-uri 'none'; form-action 'self'; frame-ancestors 'self'"
    ),
    "X-Content-Type-Options": "nosniff",
}

router = APIRouter(include_in_schema=False)


def _file(name: str) -> FileResponse:
    return FileResponse(STATIC_DIR / name, media_type=FILES[name], headers=HEADERS)


@router.api_route("/", methods=["GET", "HEAD"])
async def dashboard() -> FileResponse:
    """The dashboard page."""
    return _file("index.html")


@router.api_route("/static/{name}", methods=["GET", "HEAD"])
async def static_file(name: str) -> FileResponse:
    """The page's script, style sheet and worked examples (presets.json)."""
    if name not in FILES:
        raise HTTPException(status_code=404, detail=f"no static file {name!r}")
    return _file(name)
