"""The Kz-e chart of the periodic pitch libration on eccentric orbits (style of the Kx-Ky diagram)."""

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from core.eccentric.pitch import RESONANCE_KZ

from .render import new_figure

CLASS_NAMES = {
    0: "no periodic solution on the branch",
    1: "pitch unstable",
    2: "roll-yaw unstable (pitch stable)",
    3: "stable",
}
CLASS_COLORS = {0: "#bdbdbd", 1: "#64b5f6", 2: "#ffb74d", 3: "#4caf50"}
"""Fill colour per class (blue pitch unstable, orange roll-yaw unstable: as in the Kx-Ky diagram)."""

RESONANCE_LABELS = {"sqrt_3kz_one_half": r"$\sqrt{3K_z} = 1/2$", "three_kz_one": r"$3K_z = 1$",
                    "sqrt_3kz_three_halves": r"$\sqrt{3K_z} = 3/2$"}
"""Labels of the resonance lines at core.eccentric.pitch.RESONANCE_KZ."""

AXES_RECT = (0.11, 0.25, 0.85, 0.67)


SINGLE_VALUE_HALF_WIDTH = 0.01
"""Half the drawn width of a grid axis that holds one value (Kz or e, dimensionless)."""


def chart_classes(chart):
    """Class per point (see CLASS_NAMES), rows = eccentricity."""
    cls = np.where(chart.found, 1, 0)
    stable_p = chart.found & chart.stable_pitch
    if chart.stable_roll_yaw is None:
        return np.where(stable_p, 3, cls)
    cls = np.where(stable_p, 2, cls)
    return np.where(stable_p & chart.stable_roll_yaw, 3, cls)


DESIGN_STYLE = {"marker": "*", "markersize": 15, "color": "#d81b60", "markeredgecolor": "black", "linestyle": "none"}
"""The design marker: a magenta star, apart from the four class colours."""


def design_text(design):
    """The legend (and SVG) text of a design marker: its label, Kz and e."""
    text = f"{design['label']}: Kz = {design['kz']:.4g}, e = {design['eccentricity']:.4g}"
    return text if design["inside"] else text + " (outside the chart)"


def chart_figure(chart, width_px=700, height_px=560, three_axis_label=None, design=None, tongue_edges=False):
    """Draw the chart (a core.eccentric.chart.EccentricChart). Returns (figure, axes).

    design: None or {"kz", "eccentricity", "label", "inside"}, marked with a star. tongue_edges: draw the zero
    contour of |tr M| - 2 of the pitch monodromy (the chart's trace_pitch), the edges of the unstable tongues
    interpolated between grid points (tr M is smooth across them, the cell classes are not)."""
    fig = new_figure(width_px, height_px, reference_px=(700, 560))
    ax = fig.add_axes(AXES_RECT)
    kz, e = chart.kz, chart.eccentricity
    order = np.argsort(e, kind="stable")
    cls = chart_classes(chart)[order]
    e = e[order]

    def edges(v):
        v = np.asarray(v, dtype=float)
        if v.size == 1:  # a one-value cut: a thin band at that value, its tick the value itself
            return np.array([v[0] - SINGLE_VALUE_HALF_WIDTH, v[0] + SINGLE_VALUE_HALF_WIDTH])
        mid = 0.5 * (v[1:] + v[:-1])
        return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])

    cmap = ListedColormap([CLASS_COLORS[i] for i in range(4)])
    ax.pcolormesh(edges(kz), edges(e), cls, cmap=cmap, vmin=-0.5, vmax=3.5, shading="flat")
    lo, hi = float(min(kz)), float(max(kz))
    for key, x in RESONANCE_KZ.items():
        label = RESONANCE_LABELS[key]
        if lo <= x <= hi:
            ax.axvline(x, color="black", lw=1.0, ls="--")
            ax.text(x, 1.01, label, transform=ax.get_xaxis_transform(), ha="center", va="bottom", fontsize=8)
    ax.set_xlim(edges(kz)[0], edges(kz)[-1])
    ax.set_ylim(edges(e)[0], edges(e)[-1])
    if len(kz) == 1:
        ax.set_xticks([float(kz[0])])
    if len(e) == 1:
        ax.set_yticks([float(e[0])])
    ax.set_xlabel(r"$K_z = (I_y - I_x) / I_z$")
    ax.set_ylabel("eccentricity e")
    title = "Periodic pitch libration on an eccentric orbit"
    if three_axis_label:
        title += f" ({three_axis_label})"
    ax.set_title(title, fontsize=11, pad=16)
    used = [0, 1, 3] if chart.stable_roll_yaw is None else [0, 1, 2, 3]
    handles = [Patch(facecolor=CLASS_COLORS[i], edgecolor="0.4", label=CLASS_NAMES[i]) for i in used]
    trace = chart.trace_pitch
    if tongue_edges and trace is not None and len(kz) >= 2 and len(e) >= 2:
        gap = np.abs(np.asarray(trace, dtype=float)[order]) - 2.0
        if np.nanmin(gap) < 0.0 < np.nanmax(gap):
            ax.contour(kz, e, gap, levels=[0.0], colors="black", linewidths=1.0)
        handles.append(Line2D([], [], color="black", lw=1.0, label="stability edge |tr M| = 2 (interpolated)"))
    if design is not None:
        if design["inside"]:
            ax.plot([design["kz"]], [design["eccentricity"]], **DESIGN_STYLE)
        handles.append(Line2D([], [], **DESIGN_STYLE, label=design_text(design)))
    fig.legend(handles=handles, loc="lower center", ncol=2, fontsize=8, frameon=False, bbox_to_anchor=(0.5, 0.0))
    return fig, ax
