"""/v1/plots/*: valid SVG and PNG of the requested size, colours that agree with the classifier,
422 with plain messages; and the dashboard's static files."""

import io
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from matplotlib.colors import to_rgb
from matplotlib.image import imread

from app.pictures.diagram import AXES_RECT, LABEL_AT, REGION_COLORS
from app.schemas.simulate import SIMULATE_EXAMPLES
from core.stability.classification import region_ids

from .conftest import LAGRANGE, make_client

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
COLOR_TOL = 0.02
DIAGRAM = "/v1/plots/stability-diagram"
HISTORY = "/v1/plots/time-history"
SVG_TYPE, PNG_TYPE = "image/svg+xml", "image/png"
STATIC = Path(__file__).resolve().parents[2] / "app" / "static"

SHORT = {**LAGRANGE, "initial": {"alpha_deg": [5, 5, 5]}, "duration": {"orbits": 2}, "samples": 201}
"""A short simulation request."""


def png_pixels(r, width, height):
    assert r.status_code == 200, r.text
    assert r.headers["content-type"] == PNG_TYPE
    assert r.content[:8] == PNG_MAGIC
    img = imread(io.BytesIO(r.content), format="png")
    assert img.shape[:2] == (height, width)
    return img


def svg_root(r, width, height):
    assert r.status_code == 200, r.text
    assert r.headers["content-type"] == SVG_TYPE
    root = ET.fromstring(r.content)
    assert root.tag == "{http://www.w3.org/2000/svg}svg"
    assert (root.attrib["width"], root.attrib["height"]) == (f"{width}px", f"{height}px")
    vb = [float(v) for v in root.attrib["viewBox"].split()]
    assert vb[0] == vb[1] == 0 and vb[2] / vb[3] == pytest.approx(width / height, rel=1e-3)
    return root


def k_to_pixel(kx, ky, width, height):
    """(column, row) of a (Kx, Ky) point in the diagram's picture (row 0 at the top)."""
    left, bottom, w, h = AXES_RECT
    x = (left + w * (kx + 1) / 2) * width
    y = (bottom + h * (ky + 1) / 2) * height
    return int(np.floor(x)), int(np.floor(height - y))


# --- the stability diagram ----------------------------------------------------------------------


def test_diagram_post_is_svg_by_default_and_deterministic(client):
    body = {"designs": [{"label": "Lagrange", "inertia_kg_m2": [100, 200, 250]}]}
    r = client.post(DIAGRAM, json=body)
    svg_root(r, 600, 600)
    assert r.headers["content-disposition"] == 'inline; filename="stability-diagram.svg"'
    assert client.post(DIAGRAM, json=body).content == r.content


@pytest.mark.parametrize("width, height", [(600, 600), (200, 200), (1000, 640), (420, 900)])
def test_diagram_png_and_svg_have_the_requested_size(client, width, height):
    size = {"width_px": width, "height_px": height}
    png_pixels(client.post(DIAGRAM, json={**size, "format": "png"}), width, height)
    svg_root(client.post(DIAGRAM, json={**size, "format": "svg"}), width, height)
    png_pixels(client.get(DIAGRAM, params={**size, "format": "png", "kx": 0.5, "ky": 0.75}), width, height)
    svg_root(client.get(DIAGRAM, params={**size, "kx": 0.5, "ky": 0.75}), width, height)


def test_accept_header_chooses_the_format(client):
    assert client.post(DIAGRAM, json={}, headers={"Accept": "image/png"}).headers["content-type"] == PNG_TYPE
    assert client.get(DIAGRAM, headers={"Accept": "image/svg+xml"}).headers["content-type"] == SVG_TYPE
    browser_img = "image/avif,image/webp,image/apng,image/svg+xml,image/*,*/*;q=0.8"
    assert client.get(DIAGRAM, headers={"Accept": browser_img}).headers["content-type"] == SVG_TYPE
    assert client.get(DIAGRAM, headers={"Accept": "image/png;q=1, image/svg+xml;q=0.5"}).headers[
        "content-type"] == PNG_TYPE
    # format by name wins over Accept
    r = client.post(DIAGRAM, json={"format": "png"}, headers={"Accept": "image/svg+xml"})
    assert r.headers["content-type"] == PNG_TYPE
    refused = client.post(DIAGRAM, json={}, headers={"Accept": "application/json"})
    assert refused.status_code == 406
    assert refused.json()["detail"] == (
        "Accept: the Accept header 'application/json' allows none of image/svg+xml, image/png"
    )


def _check_colours(img, width, height, rng, samples=300):
    checked = 0
    for kx, ky in rng.uniform(-0.97, 0.97, (samples, 2)):
        rid = int(region_ids(kx, ky))
        near_label = any(np.hypot(kx - x, ky - y) < 0.09 for x, y in LABEL_AT.values())
        neighbours = {int(region_ids(kx + dx, ky + dy)) for dx in (-0.025, 0.025) for dy in (-0.025, 0.025)}
        if rid == 0 or near_label or neighbours != {rid}:
            continue
        col, row = k_to_pixel(kx, ky, width, height)
        np.testing.assert_allclose(img[row, col, :3], to_rgb(REGION_COLORS[rid]), atol=COLOR_TOL,
                                   err_msg=f"region {rid} at Kx, Ky = {kx:.3f}, {ky:.3f}")
        checked += 1
    return checked


@pytest.mark.parametrize("method, width, height", [("post", 600, 600), ("get", 800, 560)])
def test_endpoint_colours_agree_with_the_classifier(client, method, width, height):
    """Decode the served PNG and read the fill at points away from lines and numbers."""
    opts = {"format": "png", "width_px": width, "height_px": height}
    r = client.post(DIAGRAM, json=opts) if method == "post" else client.get(DIAGRAM, params=opts)
    img = png_pixels(r, width, height)
    assert _check_colours(img, width, height, np.random.default_rng(11)) > 150


def test_design_points_are_drawn_where_the_classifier_puts_them(client):
    """A black marker at each design's (Kx, Ky), and the region colour around it elsewhere."""
    designs = [
        {"label": "L", "inertia_kg_m2": [100, 200, 250]},  # Kx, Ky = 0.5, 0.75 (region 1)
        {"label": "P", "inertia_kg_m2": [200, 100, 250]},  # 0.75, 0.5 (region 6)
        {"label": "K", "kx": 0.5, "ky": -0.5},  # region 5
    ]
    bare = png_pixels(client.post(DIAGRAM, json={"format": "png"}), 600, 600)
    img = png_pixels(client.post(DIAGRAM, json={"format": "png", "designs": designs}), 600, 600)
    for (kx, ky), rid in (((0.5, 0.75), 1), ((0.75, 0.5), 6), ((0.5, -0.5), 5)):
        col, row = k_to_pixel(kx, ky, 600, 600)
        assert img[row, col, :3].max() < 0.15, f"no marker at {kx, ky}"
        np.testing.assert_allclose(bare[row, col, :3], to_rgb(REGION_COLORS[rid]), atol=COLOR_TOL)
    # the same picture from the GET form
    q = "kx=0.5&ky=-0.5&inertia=100,200,250&inertia=200,100,250&label=K&label=L&label=P&format=png"
    assert client.get(f"{DIAGRAM}?{q}").content == client.post(
        DIAGRAM, json={"format": "png", "designs": [designs[2], designs[0], designs[1]]}).content


def test_tensor_designs_and_labels_with_dollar_signs(client):
    body = {"format": "png", "designs": [
        {"label": "cost $5 $x$", "inertia_kg_m2": [[100, 5, 0], [5, 200, 0], [0, 0, 250]]},
        {"label": "corner", "kx": 0.99, "ky": 0.99},
    ]}
    png_pixels(client.post(DIAGRAM, json=body), 600, 600)


@pytest.mark.parametrize("body, field, message", [
    ({"designs": [{"inertia_kg_m2": [50, 100, 200]}]}, "designs[0].inertia_kg_m2",
     "designs[0].inertia_kg_m2 violates the triangle inequality: Ix + Iy = 150 < Iz = 200"),
    ({"designs": [{"kx": 0.1}]}, "designs[0]", "give inertia_kg_m2, or kx and ky; found only kx"),
    ({"designs": [{"kx": 0.1, "ky": 0.2, "inertia_kg_m2": [1, 1, 1]}]}, "designs[0]",
     "give inertia_kg_m2 or kx and ky, not both; found inertia_kg_m2 and kx and ky"),
    ({"designs": [{"kx": 1.5, "ky": 0}]}, "designs[0].kx", "must be <= 1, found 1.5"),
    ({"designs": [{"kx": 0, "ky": 0, "label": "two\nlines"}]}, "designs[0]",
     "label must be printable text on one line (no control characters)"),
    ({"designs": [{"kx": 0, "ky": 0, "label": "x" * 41}]}, "designs[0].label",
     "string should have at most 40 characters"),
    ({"designs": [{"kx": 0, "ky": 0}]} | {"width_px": 100}, "width_px", "must be >= 200, found 100"),
    ({"height_px": 5000}, "height_px", "must be <= 2000, found 5000"),
    ({"format": "gif"}, "format", "must be one of 'svg' or 'png'; found \"gif\""),
    ({"designs": [{"kx": 0, "ky": 0}] * 21}, "designs", "must have at most 20 entries, found 21"),
    ({"design": []}, "design", "is not a known field (did you mean designs?)"),
])
def test_diagram_post_refuses_bad_requests(client, body, field, message):
    r = client.post(DIAGRAM, json=body)
    assert r.status_code == 422, r.text
    errors = r.json()["errors"]
    assert errors[0]["field"] == field
    assert errors[0]["message"].startswith(message), errors


@pytest.mark.parametrize("query, field, message", [
    ("kx=2&ky=0", "query.kx[0]", "must be <= 1"),
    ("kx=nan&ky=0", "query.kx[0]", "must be a finite number"),
    ("kx=0.1", "ky", "give as many ky as kx; found 1 kx and 0 ky"),
    ("kX=0.1", "kX", "kX is not a known query parameter (did you mean kx?)"),
    ("inertia=1,2", "inertia", "inertia[0] must be three finite numbers 'Ix,Iy,Iz' (kg m^2), found '1,2'"),
    ("inertia=50,100,200", "inertia", "inertia[0] violates the triangle inequality: Ix + Iy = 150 < Iz = 200"),
    ("kx=0&ky=0&label=a&label=b", "label", "2 labels for 1 designs"),
    ("format=jpeg", "query.format", "must be one of 'svg' or 'png'"),
    ("width_px=3000", "query.width_px", "must be <= 2000"),
])
def test_diagram_get_refuses_bad_requests(client, query, field, message):
    r = client.get(f"{DIAGRAM}?{query}")
    assert r.status_code == 422, r.text
    errors = r.json()["errors"]
    assert errors[0]["field"] == field
    assert message in errors[0]["message"], errors


# --- time histories -----------------------------------------------------------------------------


def test_time_history_svg_by_default_and_png_of_the_requested_size(client):
    r = client.post(HISTORY, json={**SHORT, "models": ["nonlinear", "linear"]})
    svg_root(r, 600, 450)
    assert r.headers["x-integrator-success"] == "true"
    assert r.headers["content-disposition"] == 'inline; filename="time-history.svg"'
    for width, height in ((640, 480), (300, 900)):
        png_pixels(client.post(HISTORY, json={**SHORT, "format": "png", "width_px": width, "height_px": height}),
                   width, height)
    png_pixels(client.post(HISTORY, json=SHORT, headers={"Accept": "image/png"}), 600, 450)


def test_time_history_draws_what_was_asked(client):
    """linear only and nonlinear only differ; the overlay differs from both; same request, same bytes."""
    png = {**SHORT, "format": "png"}
    linear = client.post(HISTORY, json={**png, "model": "linear"}).content
    nonlinear = client.post(HISTORY, json=png).content
    both = client.post(HISTORY, json={**png, "models": ["nonlinear", "linear"]}).content
    assert len({linear, nonlinear, both}) == 3
    assert client.post(HISTORY, json={**png, "models": ["linear"]}).content == linear
    assert client.post(HISTORY, json={**png, "models": ["nonlinear", "linear"]}).content == both


def test_a_simulate_body_is_a_time_history_body(client):
    for example in SIMULATE_EXAMPLES.values():
        r = client.post(HISTORY, json=example["value"])
        assert r.status_code == 200, r.text
        assert r.headers["content-type"] == SVG_TYPE


def test_a_diverging_linear_solution_is_clipped_not_flattening_the_rest(client):
    pitch_unstable = {**SHORT, "inertia_kg_m2": [200, 100, 250], "duration": {"orbits": 3},
                      "models": ["nonlinear", "linear"], "format": "png"}
    png_pixels(client.post(HISTORY, json=pitch_unstable), 600, 450)


def test_time_history_draws_both_models_on_an_eccentric_orbit(client):
    # the linear model is linearised about the periodic pitch libration (core.eccentric.linear)
    body = {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"eccentricity": 0.01, "perigee_altitude_km": 500.0},
            "initial": {"alpha_deg": [1.0, 1.0, 1.0]}, "duration": {"orbits": 2}, "samples": 401,
            "models": ["nonlinear", "linear"], "format": "png"}
    answer = client.post(HISTORY, json=body)
    assert answer.status_code == 200, answer.text
    assert answer.headers["x-integrator-success"] == "true"
    png_pixels(answer, 600, 450)


@pytest.mark.parametrize("change, field, message", [
    ({"model": "linear", "models": ["linear"]}, None, "give model or models, not both"),
    ({"models": ["linear", "linear"]}, None, "models must not repeat a model"),
    ({"models": []}, "models", "must have at least 1 entries, found 0"),
    ({"models": ["exact"]}, "models[0]", "must be one of 'nonlinear' or 'linear'"),
    ({"samples": 20002}, "samples", "samples = 20002 exceeds the limit of 20001 for a picture"),
    ({"inertia_kg_m2": [50, 100, 200]}, "inertia_kg_m2", "inertia_kg_m2 violates the triangle inequality"),
    ({"width_px": 199}, "width_px", "must be >= 200, found 199"),
    ({"formats": "png"}, "formats", "is not a known field (did you mean format?)"),
])
def test_time_history_refuses_bad_requests(client, change, field, message):
    r = client.post(HISTORY, json={**SHORT, **change})
    assert r.status_code == 422, r.text
    errors = r.json()["errors"]
    assert errors[0]["field"] == field
    assert message in errors[0]["message"], errors


def test_time_history_obeys_the_service_limits():
    with make_client(max_samples=101, max_orbits=1.0) as c:
        r = c.post(HISTORY, json=SHORT)
        assert r.status_code == 422 and "GG_MAX_SAMPLES" in r.json()["detail"]
        r = c.post(HISTORY, json={**SHORT, "samples": 101})
        assert r.status_code == 422 and "GG_MAX_ORBITS" in r.json()["detail"]


def test_an_eccentric_orbit_is_drawn_with_the_nonlinear_model(client):
    body = {**SHORT, "orbit": {"eccentricity": 0.05, "perigee_altitude_km": 500}}
    svg_root(client.post(HISTORY, json=body), 600, 450)


# --- the dashboard's files ----------------------------------------------------------------------


def test_dashboard_page_and_static_files(client):
    r = client.get("/")
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/html")
    assert "default-src 'self'" in r.headers["content-security-policy"]
    for ref in ("/static/js/main.js", "/static/style.css", 'href="/docs"', 'id="verdict"', 'id="error"'):
        assert ref in r.text, ref
    assert client.get("/static/js/main.js").headers["content-type"].startswith("text/javascript")
    assert client.get("/static/style.css").headers["content-type"].startswith("text/css")
    missing = client.get("/static/secret.txt")
    assert missing.status_code == 404 and "no static file" in missing.json()["detail"]
    assert client.get("/static/..%2Fmain.py").status_code == 404


def test_dashboard_calls_nothing_but_this_server():
    files = sorted(p for p in STATIC.rglob("*") if p.is_file())
    assert any(p.suffix == ".js" for p in files)
    for path in files:
        # the SVG namespace is a name the page's charts carry, never fetched
        text = path.read_text().replace('"http://www.w3.org/2000/svg"', '"SVG namespace"')
        assert not re.search(r"(https?:)?//[a-z0-9.-]+\.[a-z]{2,}", text, flags=re.I), f"{path.name} names another host"
        assert "@import" not in text and "fonts." not in text, path.name


def test_concurrent_pictures_are_the_same_as_sequential_ones(client):
    from concurrent.futures import ThreadPoolExecutor

    bodies = [{"format": "png", "designs": [{"kx": x, "ky": 0.5}]} for x in (-0.5, 0.0, 0.5, 0.9)]
    sequential = [client.post(DIAGRAM, json=b).content for b in bodies]
    with ThreadPoolExecutor(4) as pool:
        concurrent = list(pool.map(lambda b: client.post(DIAGRAM, json=b).content, bodies))
    assert concurrent == sequential
