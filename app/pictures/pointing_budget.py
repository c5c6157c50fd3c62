"""Pointing budget bar charts: peak angle per source and axis (deg), the total last; with statistics, the ECSS
indices per axis stacked by source with their requirements."""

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


SOURCE_COLORS = ("#4c72b0", "#dd8452", "#55a868", "#c44e52", "#8172b3", "#937860", "#da8bc3", "#8c8c8c",
                 "#ccb974", "#64b5cd")
"""One colour per source, cycled."""


def _shares(ix, n_p):
    """(sources, 3) each source's share of the index's total per axis (deg): its |mean| + n_P std, scaled so the
    shares add up to the total (the index itself does not add across sources)."""
    raw = np.array([[abs(m or 0.0) + n_p * (s or 0.0) for m, s in zip(src.mean_rad or (0.0,) * 3,
                                                                    src.std_rad or (0.0,) * 3, strict=True)]
                    for src in ix.sources]).reshape(-1, 3)
    total = np.array([t or 0.0 for t in ix.total_rad])
    sums = raw.sum(axis=0)
    return np.degrees(np.where(sums > 0, raw / np.where(sums > 0, sums, 1.0), 0.0) * total)


def pointing_statistics_figure(stats, width_px=700, height_px=450):
    """stats: core.pointing.statistics.PointingStatistics. Per index a group of three bars (x, y, z): the index's
    value at the probability (deg), stacked by source (each source's |mean| + n_P std, scaled to the total), a
    black line at each axis's requirement; an unbounded index gets no bars and a label."""
    fig = new_figure(width_px, height_px, reference_px=(700, 450))
    ax = fig.add_axes((0.1, 0.22, 0.87, 0.66))
    width = 0.26
    names = [s.name for s in (stats.indices[0].sources if stats.indices else ())]
    tops = [0.0]
    for j, ix in enumerate(stats.indices):
        if not ix.bounded:
            ax.text(j, 0.0, f"unbounded\n({ix.mode})", ha="center", va="bottom", fontsize=8, color="0.2", rotation=90)
            continue
        shares = _shares(ix, stats.n_p)
        for i in range(3):
            x = j + (i - 1) * width
            bottom = 0.0
            for k, h in enumerate(shares[:, i]):
                ax.bar(x, h, width * 0.9, bottom=bottom, color=SOURCE_COLORS[k % len(SOURCE_COLORS)],
                       label=names[k] if j == 0 and i == 0 else None)
                bottom += h
            ax.text(x, bottom, "xyz"[i], ha="center", va="bottom", fontsize=7, color="0.3")
            tops.append(bottom)
            if ix.requirement_rad is not None:
                r = math.degrees(ix.requirement_rad[i])
                ax.plot([x - width / 2, x + width / 2], [r, r], color="black", lw=1.5,
                        label="requirement" if not any(t.get_label() == "requirement" for t in ax.lines) else None)
                tops.append(r)
    ax.set_xticks(np.arange(len(stats.indices)))
    labels = [ix.index.upper() + ("" if ix.window_s is None else f" {ix.window_s:g} s") for ix in stats.indices]
    ax.set_xticklabels(labels, fontsize=8)
    ax.set_ylim(0.0, 1.2 * (max(tops) or 1.0))
    ax.set_ylabel(f"|index| at p = {stats.probability:g} (deg)")
    ax.grid(True, axis="y", lw=0.4, alpha=0.5)
    legend = ax.legend(fontsize=7, ncol=4, loc="upper left", frameon=False)
    for text in legend.get_texts():
        text.set_parse_math(False)  # a source name is plain text
    ax.set_title(f"ECSS indices ({stats.interpretation}, {stats.method}): stacked by source, x y z per index",
                 fontsize=10, loc="left")
    return fig
