"""Figure -> SVG or PNG bytes, deterministic, at an exact pixel size.

A figure is laid out at a reference size (about 600 px, dashboard size) and scaled to the
requested pixels, so text, lines and markers keep their proportions: a 1200 px picture is the
600 px one at twice the resolution, and a wide one gets more room rather than smaller text.
SVG output states its size in px (the CSS pixel), so a browser shows it at exactly the
requested size too.
"""

import io
import re
import threading
from contextlib import contextmanager

import matplotlib

matplotlib.use("Agg")
matplotlib.rcParams["svg.hashsalt"] = "gg-attitude"  # stable element ids in SVG output
matplotlib.rcParams["svg.fonttype"] = "path"

from matplotlib.figure import Figure  # noqa: E402

DPI = 100
"""Dots per inch at the reference size (scale 1)."""
FORMATS = {"svg": "image/svg+xml", "png": "image/png"}
"""Format name -> media type."""

_LOCK = threading.Lock()
_SVG_SIZE = re.compile(rb'<svg([^>]*?) width="[0-9.]+pt" height="[0-9.]+pt"')


@contextmanager
def rendering():
    """Hold while building and saving a figure: matplotlib's shared state (mathtext parser, caches)
    is not documented as thread-safe, and pictures are drawn in the worker threads."""
    with _LOCK:
        yield


def new_figure(width_px, height_px, reference_px=(600, 600)):
    """A figure of exactly width_px x height_px pixels, laid out at least at reference_px.

    The scale is min(width / reference width, height / reference height); the figure is
    reference-sized in that direction and larger in the other.
    """
    scale = min(width_px / reference_px[0], height_px / reference_px[1])
    dpi = DPI * scale
    return Figure(figsize=(width_px / dpi, height_px / dpi), dpi=dpi)


def pixel_size(fig):
    """(width, height) in px of the figure's PNG."""
    w, h = fig.get_size_inches() * fig.dpi
    return int(round(w)), int(round(h))


def figure_bytes(fig, fmt):
    """Render to bytes with no timestamps or software tags that would vary between runs."""
    if fmt not in FORMATS:
        raise ValueError(f"format must be one of {', '.join(FORMATS)}, found {fmt!r}")
    buf = io.BytesIO()
    metadata = {"Date": None} if fmt == "svg" else {"Software": None}
    fig.savefig(buf, format=fmt, dpi="figure", metadata=metadata)
    data = buf.getvalue()
    if fmt == "svg":
        w, h = pixel_size(fig)
        data = _SVG_SIZE.sub(lambda m: b'<svg%s width="%dpx" height="%dpx"' % (m.group(1), w, h), data, count=1)
    return data
