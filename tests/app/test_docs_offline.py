"""/docs and /redoc load everything from this app: no CDN, so they work without internet.

The browser half (the page renders its operations with the network cut off) is in
tests/app/test_browser.py; this half reads the HTML.
"""

import re
from urllib.parse import urlsplit

import pytest
from fastapi.testclient import TestClient

from app.main import DOCS_ASSETS_URL, create_app
from app.settings import Settings

ASSET = re.compile(r"""(?:src|href|spec-url)\s*=\s*["']([^"']+)["']|url:\s*["']([^"']+)["']""")


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    db = str(tmp_path_factory.mktemp("docs-offline") / "sweeps.sqlite3")
    with TestClient(create_app(Settings(warm_up=False, sweeps_db_path=db))) as c:
        yield c


def _assets(html: str) -> list[str]:
    return [a or b for a, b in ASSET.findall(html)]


@pytest.mark.parametrize("page", ["/docs", "/redoc"])
def test_docs_page_references_only_local_assets_that_load(client, page):
    response = client.get(page)
    assert response.status_code == 200
    html = response.text
    urls = _assets(html)
    assert any(u.endswith(".js") for u in urls), f"{page} loads no script: {urls}"
    external = [u for u in urls if urlsplit(u).scheme or u.startswith("//")]
    assert not external, f"{page} loads assets from outside this app: {external}"
    assert "cdn" not in html.lower() and "fonts.googleapis" not in html
    for url in urls:
        asset = client.get(url)
        assert asset.status_code == 200, f"{page}: {url} -> {asset.status_code}"
    assert any(u.startswith(DOCS_ASSETS_URL + "/") for u in urls)
    assert "/openapi.json" in urls or "'/openapi.json'" in html


def test_the_asset_check_can_fail():
    html = '<script src="https://cdn.jsdelivr.net/npm/swagger-ui-dist@5/swagger-ui-bundle.js"></script>'
    assert [u for u in _assets(html) if urlsplit(u).scheme] == [
        "https://cdn.jsdelivr.net/npm/swagger-ui-dist@5/swagger-ui-bundle.js"]


def test_swagger_ui_bundle_is_served_with_a_script_type(client):
    response = client.get(f"{DOCS_ASSETS_URL}/swagger-ui-bundle.js")
    assert response.status_code == 200
    assert "javascript" in response.headers["content-type"]
    assert len(response.content) > 100_000  # the real bundle, not a stub


def test_redoc_may_load_nothing_from_elsewhere(client):
    """ReDoc's footer asks a CDN for a logo; the page's policy refuses it (the browser test sees it)."""
    policy = client.get("/redoc").headers["content-security-policy"]
    assert "default-src 'self'" in policy and "img-src 'self' data:" in policy
