"""Pictures: sizes, validity, and the diagram's colours against the classifier (app.pictures)."""

import io
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from matplotlib.colors import to_rgb
from matplotlib.image import imread

from app.pictures.diagram import LABEL_AT, REGION_COLORS, stability_diagram
from app.pictures.render import figure_bytes
from app.pictures.time_history import time_history_figure
from core.orbit import circular_orbit
from core.simulation.inputs import sample_times
from core.simulation.linear import simulate_linear
from core.stability.classification import region_ids

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
COLOR_TOL = 0.02
"""Per-channel RGB difference allowed when reading a flat fill back from the PNG (8-bit
quantisation is 0.004; anti-aliasing only happens at edges, which the samples avoid)."""


def png_pixels(data):
    assert data[:8] == PNG_MAGIC
    return imread(io.BytesIO(data), format="png")


@pytest.mark.parametrize("width, height", [(600, 600), (400, 500)])
def test_diagram_png_has_the_requested_size(width, height):
    fig, _ = stability_diagram([(0.5, 0.75, "A")], width_px=width, height_px=height, grid=101)
    img = png_pixels(figure_bytes(fig, "png"))
    assert img.shape[:2] == (height, width)


def test_diagram_svg_is_valid_and_sized():
    fig, _ = stability_diagram([(0.5, 0.75, "Design A")], grid=101)
    data = figure_bytes(fig, "svg")
    root = ET.fromstring(data)
    assert root.tag.endswith("svg")
    # the size in CSS px, so a browser shows it at the requested size (the viewBox stays in points)
    assert (root.attrib["width"], root.attrib["height"]) == ("600px", "600px")
    assert root.attrib["viewBox"] == "0 0 432 432"
    assert figure_bytes(stability_diagram([(0.5, 0.75, "Design A")], grid=101)[0], "svg") == data  # deterministic


def test_diagram_colours_agree_with_the_classifier():
    width = height = 600
    fig, ax = stability_diagram([], width_px=width, height_px=height)
    img = png_pixels(figure_bytes(fig, "png"))
    rng = np.random.default_rng(3)
    checked = 0
    for kx, ky in rng.uniform(-0.98, 0.98, (400, 2)):
        rid = int(region_ids(kx, ky))
        # stay clear of boundaries (lines are drawn on top) and of the region numbers
        near_label = any(np.hypot(kx - x, ky - y) < 0.08 for x, y in LABEL_AT.values())
        near_line = min(abs(kx), abs(ky), abs(kx - ky)) < 0.03
        neighbours = {int(region_ids(kx + dx, ky + dy)) for dx in (-0.02, 0.02) for dy in (-0.02, 0.02)}
        if rid == 0 or near_label or near_line or neighbours != {rid}:
            continue
        px, py = ax.transData.transform((kx, ky))
        rgb = img[height - int(round(py)), int(round(px)), :3]
        np.testing.assert_allclose(rgb, to_rgb(REGION_COLORS[rid]), atol=COLOR_TOL, err_msg=f"region {rid} at {kx, ky}")
        checked += 1
    assert checked > 200


def test_time_history_png_overlays_linear_and_nonlinear():
    orbit = circular_orbit(altitude_m=500e3)
    t = sample_times(2 * orbit.period_s, 201)
    lin = simulate_linear([100, 200, 250], orbit, [0.01, 0.01, 0.01], [0, 0, 0], t)
    fig = time_history_figure([lin], orbit.period_s, width_px=640, height_px=480)
    img = png_pixels(figure_bytes(fig, "png"))
    assert img.shape[:2] == (480, 640)
    lines = [ln for ax in fig.axes for ln in ax.get_lines()]
    assert len(lines) == 3
    np.testing.assert_allclose(lines[2].get_ydata(), np.degrees(lin.alpha_rad[:, 2]))
    np.testing.assert_allclose(lines[0].get_xdata()[-1], 2.0)


def test_a_larger_picture_is_the_same_layout_at_a_higher_resolution():
    (small, ax_small), (large, ax_large) = (stability_diagram([], width_px=w, height_px=w, grid=51)
                                            for w in (600, 1200))
    np.testing.assert_allclose(ax_large.get_window_extent().bounds, 2 * np.asarray(ax_small.get_window_extent().bounds))
    assert large.dpi == 2 * small.dpi
    # a wide picture gets more room, not smaller text: the reference scale stays 1
    wide = time_history_figure([], 1.0, width_px=1200, height_px=450)
    assert wide.dpi == 100 and png_pixels(figure_bytes(wide, "png")).shape[:2] == (450, 1200)


def test_a_diverging_curve_is_clipped_at_180_deg():
    orbit = circular_orbit(altitude_m=500e3)
    t = sample_times(3 * orbit.period_s, 301)
    lin = simulate_linear([200, 100, 250], orbit, [0.05, 0.05, 0.05], [0, 0, 0], t)  # pitch unstable
    assert np.degrees(np.abs(lin.alpha_rad[:, 2]).max()) > 1e3
    fig = time_history_figure([lin], orbit.period_s)
    assert fig.axes[2].get_ylim() == pytest.approx((-198.0, 198.0))
    assert fig.axes[0].get_ylim()[1] < 180  # panels that stay small keep their own scale


@pytest.mark.parametrize("top", [1e308, 1.7e308, 1e-310, 5e-324])
def test_a_pareto_front_at_the_ends_of_the_float_range_is_drawn_in_decades(top):
    """CI's random property run found 500s: matplotlib's ticks overflow on a 1e308 span, so values far outside
    DRAWABLE are drawn divided by their decade, and the axis label says by which."""
    from app.pictures.pareto_front import _decade_scaled, pareto_front_figure

    points = [{"a": top, "b": -top}, {"a": -top, "b": top / 3}, {"a": 0.0, "b": 0.0}]
    for fmt in ("svg", "png"):
        fig = pareto_front_figure(points, "a", "b")
        assert figure_bytes(fig, fmt)
        assert fig.axes[0].get_xlabel().startswith("a / 1e")
    scaled, e = _decade_scaled([top, -top])
    assert 0.99 < abs(scaled[0]) < 10.0 and scaled[1] == -scaled[0]  # a subnormal's decade may leave 0.99999...
    assert e == math.floor(math.log10(top))


def test_a_pareto_front_in_the_usual_range_keeps_its_units():
    from app.pictures.pareto_front import _decade_scaled

    assert _decade_scaled([0.002, 3.5]) == ([0.002, 3.5], 0)
