"""Figure -> SVG or PNG bytes, deterministic, at an exact pixel size."""

import io

import matplotlib

matplotlib.use("Agg")
matplotlib.rcParams["svg.hashsalt"] = "gg-attitude"  # stable element ids in SVG output
matplotlib.rcParams["svg.fonttype"] = "path"

from matplotlib.figure import Figure  # noqa: E402

DPI = 100
FORMATS = {"svg": "image/svg+xml", "png": "image/png"}


def new_figure(width_px, height_px):
    """A figure of exactly width_px x height_px pixels when saved as PNG."""
    return Figure(figsize=(width_px / DPI, height_px / DPI), dpi=DPI)


def figure_bytes(fig, fmt):
    """Render to bytes with no timestamps or software tags that would vary between runs."""
    buf = io.BytesIO()
    metadata = {"Date": None} if fmt == "svg" else {"Software": None}
    fig.savefig(buf, format=fmt, dpi=DPI, metadata=metadata)
    return buf.getvalue()
