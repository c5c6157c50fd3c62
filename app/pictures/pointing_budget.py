"""Pointing budget bar chart: peak angle per source and axis (deg), the total last."""

import math

import numpy as np

from .render import new_figure

AXIS_COLORS = ("#1f77b4", "#d62728", "#2ca02c")
"""alpha_x, alpha_y, alpha_z: the colours of the time-history plots."""


def pointing_budget_figure(budget, width_px=700, height_px=450):
    """budget: core.pointing.budget.PointingBudget. An unbounded source gets no bars and a label."""
    fig = new_figure(width_px, height_px, reference_px=(700, 450))
    ax = fig.add_axes((0.1, 0.22, 0.87, 0.68))
    rows = list(budget.sources) + [budget.total]
    x = np.arange(len(rows))
    width = 0.26
    finite = [float(np.max(r.peak_deg)) for r in rows if r.bounded]
    top = max(finite, default=0.0) or 1.0
    for i in range(3):
        heights = [float(r.peak_deg[i]) if r.bounded else 0.0 for r in rows]
        ax.bar(x + (i - 1) * width, heights, width, color=AXIS_COLORS[i], label=rf"$\alpha_{'xyz'[i]}$")
    for j, r in enumerate(rows):
        if not r.bounded:
            ax.text(j, 0.05 * top, f"unbounded\n({r.resonant_mode})", ha="center", va="bottom", fontsize=8,
                    color="0.2", rotation=90)
    ax.set_xticks(x)
    ax.set_xticklabels([r.name for r in rows], rotation=20, ha="right", fontsize=8)
    for label in ax.get_xticklabels():
        label.set_parse_math(False)  # a source name is plain text
    ax.set_ylim(0.0, 1.15 * top)
    ax.set_ylabel("steady peak angle (deg)")
    ax.grid(True, axis="y", lw=0.4, alpha=0.5)
    ax.legend(fontsize=8, ncol=3, loc="upper left", frameon=False)
    total = budget.total
    big = f"largest angle {total.max_angle_deg:.3g} deg" if total.bounded and math.isfinite(total.max_angle_deg) \
        else "total unbounded"
    ax.set_title(f"Pointing budget (linear model, superposition): {big}", fontsize=10, loc="left")
    return fig
