"""GET /: the dashboard page (app/static: plain HTML, CSS and JavaScript modules, no build step).

The page calls this server's JSON and picture endpoints with fetch() on relative URLs; its
Content-Security-Policy allows nothing else (no CDN, no external fonts). Its script is a set of ES
modules in app/static/js (main.js imports the others); every module found there is served, nothing else.
"""

from pathlib import Path

from fastapi import APIRouter, HTTPException
from starlette.responses import FileResponse

STATIC_DIR = Path(__file__).resolve().parent.parent / "static"
JS_TYPE = "text/javascript; charset=utf-8"
FILES = {"index.html": "text/html; charset=utf-8", "style.css": "text/css; charset=utf-8",
         "presets.json": "application/json",
         **{f"js/{p.name}": JS_TYPE for p in sorted((STATIC_DIR / "js").glob("*.js"))}}
"""The files served (paths under app/static), with their media types; anything else is 404. A module is a
browser's <script type="module">: it must come as JavaScript, or the browser refuses it."""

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


@router.api_route("/static/{name:path}", methods=["GET", "HEAD"])
async def static_file(name: str) -> FileResponse:
    """The page's script modules (js/*.js), style sheet and worked examples (presets.json)."""
    if name not in FILES:
        raise HTTPException(status_code=404, detail=f"no static file {name!r}")
    return _file(name)
