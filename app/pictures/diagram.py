"""The Kx-Ky gravity-gradient stability diagram (docs/physics.md#regions), with design points."""

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from core.gyrostat.model import gyrostat_stability_map
from core.stability.classification import REGION_NAMES, REGION_STABLE, boundary_curves, stability_map

from .render import new_figure

GRID = 601
"""Cells per axis of the shaded region map (a cell is 1/300 of a K unit)."""

REGION_COLORS = {
    0: "#ffffff",
    1: "#4caf50",  # stable
    2: "#9ccc65",  # stable
    3: "#ffb74d",  # roll-yaw unstable: oranges
    4: "#ffe0b2",
    5: "#e57373",  # pitch and roll-yaw unstable: reds
    6: "#64b5f6",  # pitch unstable: blues
    7: "#ffcdd2",
    8: "#bbdefb",
}
"""Fill colour per region id (0 = boundary)."""

LABEL_AT = {1: (0.35, 0.72), 2: (-0.16, -0.045), 3: (-0.5, 0.5), 4: (-0.8, -0.45),
            5: (0.5, -0.5), 6: (0.72, 0.35), 7: (-0.35, -0.8), 8: (-0.04, -0.12)}
"""(Kx, Ky) where each region's number is written; each point lies inside its region."""

LABEL_CHAR_K = 0.03
"""Width of one character of a design label in K units, roughly (9 pt text in the reference layout)."""

SOLID_LABEL = "boundaries: Kx = 0, Ky = 0, Ky = Kx,\nb = 4 sqrt(KxKy), b = 1 + 3Ky + KxKy"
"""Legend entry of the solid lines: where a mode's verdict changes."""

DASHED_LABEL = "b = -4 sqrt(KxKy): in 7, roll-yaw growth\nreal right of it, oscillatory left"
"""Legend entry of the dashed lower branch of b^2 = 16 KxKy: not a stability boundary (roll-yaw
is unstable on both sides), the line where its divergence changes kind."""

AXES_RECT = (0.13, 0.31, 0.82, 0.62)
"""Position of the Kx-Ky square in the figure (left, bottom, width, height; figure fractions)."""


def region_image(grid=GRID):
    """Region id on a grid x grid lattice over the square [-1, 1]^2 (rows = Ky)."""
    g = np.linspace(-1.0, 1.0, grid)
    kx, ky = np.meshgrid(g, g)
    return stability_map(kx, ky)["region_id"]


VERDICT_COLORS = ("#4caf50", "#ffffff", "#e0e0e0")
"""Fill colour per verdict code (stable, neutral, unstable) of the diagram with a wheel."""


def verdict_image(wheel_parameter, grid=GRID):
    """Verdict code with a pitch wheel h_hat on a grid x grid lattice over [-1, 1]^2 (rows = Ky)."""
    g = np.linspace(-1.0, 1.0, grid)
    kx, ky = np.meshgrid(g, g)
    return gyrostat_stability_map(kx, ky, wheel_parameter)["verdict"]


def wheel_diagram(points=(), width_px=600, height_px=600, grid=GRID, wheel_parameter=0.0):
    """The diagram with a pitch wheel h_hat = hz / (n Iz): stable points shaded (core.gyrostat.model), the rigid
    body's boundaries dashed for comparison, so the picture shows how the stable set moved."""
    fig = new_figure(width_px, height_px, reference_px=(600, 600))
    ax = fig.add_axes(AXES_RECT)
    cmap = ListedColormap(list(VERDICT_COLORS))
    ax.imshow(verdict_image(wheel_parameter, grid), origin="lower", extent=(-1, 1, -1, 1), cmap=cmap, vmin=-0.5,
              vmax=2.5, interpolation="nearest", aspect="auto")
    stable_ids = [i for i in REGION_STABLE if REGION_STABLE[i]]
    rigid = np.isin(region_image(grid), stable_ids).astype(float)
    g = np.linspace(-1.0, 1.0, grid)
    ax.contour(g, g, rigid, levels=[0.5], colors="black", linewidths=0.8, linestyles="--")
    _mark(ax, points)
    ax.set_title(f"Gravity-gradient stability with a pitch wheel, h_hat = hz / (n Iz) = {wheel_parameter:g}",
                 fontsize=9)
    handles = [Patch(facecolor=VERDICT_COLORS[0], edgecolor="0.4", label="stable with the wheel"),
               Patch(facecolor=VERDICT_COLORS[2], edgecolor="0.4", label="unstable with the wheel"),
               Line2D([], [], color="black", lw=0.8, ls="--", label="edge of the stable regions without a wheel")]
    fig.legend(handles=handles, loc="lower center", ncol=1, fontsize=7, frameon=False, bbox_to_anchor=(0.5, 0.02))
    return fig, ax


def _mark(ax, points):
    """Design points and labels, and the axes' limits and names."""
    for kx, ky, label in points:
        ax.plot([kx], [ky], marker="o", ms=7, mfc="black", mec="white", mew=1.5, ls="none", clip_on=False,
                zorder=5)
        # the label goes right and up of the point unless it would leave the square there
        right, up = kx + 0.05 + LABEL_CHAR_K * len(label) <= 1.0, ky < 0.9
        ax.annotate(label, (kx, ky), xytext=(6 if right else -6, 6 if up else -6), textcoords="offset points",
                    ha="left" if right else "right", va="bottom" if up else "top", fontsize=9,
                    parse_math=False, zorder=6,  # a label is plain text, never mathtext
                    bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "0.5", "alpha": 0.85})
    ax.set_xlim(-1, 1)
    ax.set_ylim(-1, 1)
    ax.set_xlabel(r"$K_x = (I_z - I_y) / I_x$")
    ax.set_ylabel(r"$K_y = (I_z - I_x) / I_y$")


def stability_diagram(points=(), width_px=600, height_px=600, grid=GRID, wheel_parameter=0.0):
    """Draw the diagram; points is a sequence of (kx, ky, label). Returns (figure, axes).

    wheel_parameter h_hat != 0 draws :func:`wheel_diagram` instead.
    """
    if wheel_parameter != 0.0:
        return wheel_diagram(points, width_px, height_px, grid, wheel_parameter)
    fig = new_figure(width_px, height_px, reference_px=(600, 600))
    ax = fig.add_axes(AXES_RECT)
    ids = region_image(grid)
    cmap = ListedColormap([REGION_COLORS[i] for i in range(9)])
    ax.imshow(ids, origin="lower", extent=(-1, 1, -1, 1), cmap=cmap, vmin=-0.5, vmax=8.5,
              interpolation="nearest", aspect="auto")
    curves = boundary_curves()
    for key in ("kx_zero", "ky_zero", "kz_zero"):
        ax.plot(*curves[key].T, color="black", lw=1.0)
    ax.plot(*curves["stability_curve_upper"].T, color="black", lw=1.0)
    ax.plot(*curves["stability_curve_lower"].T, color="black", lw=0.8, ls="--")
    for rid, (x, y) in LABEL_AT.items():
        ax.text(x, y, str(rid), ha="center", va="center", fontsize=10 if rid != 2 else 8, weight="bold")
    _mark(ax, points)
    ax.set_title("Gravity-gradient stability about LVLH", fontsize=11)
    handles = [
        Patch(facecolor=REGION_COLORS[i], edgecolor="0.4",
              label=f"{i} {REGION_NAMES[i]}".replace(" (", "\n   (") + (" (stable)" if REGION_STABLE[i] else ""))
        for i in range(1, 9)
    ]
    handles.insert(4, Line2D([], [], color="black", lw=1.0, label=SOLID_LABEL))
    handles.append(Line2D([], [], color="black", lw=0.8, ls="--", label=DASHED_LABEL))
    fig.legend(handles=handles, loc="lower center", ncol=2, fontsize=6.5, frameon=False,
               bbox_to_anchor=(0.5, 0.0), labelspacing=0.3, columnspacing=1.0)
    return fig, ax
