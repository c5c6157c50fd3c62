"""Attitude angles against time in orbits, linear and nonlinear overlaid."""

import numpy as np

from .render import new_figure

STYLES = {"nonlinear": {"ls": "-", "lw": 1.2}, "linear": {"ls": "--", "lw": 1.0}}
COLORS = ("#1f77b4", "#d62728", "#2ca02c")


def time_history_figure(histories, period_s, width_px=600, height_px=450):
    """histories: sequence of TimeHistory (linear and/or nonlinear); period_s: orbit period (s)."""
    fig = new_figure(width_px, height_px)
    axes = fig.subplots(3, 1, sharex=True)
    for h in histories:
        orbits = h.time_s / period_s
        for i, ax in enumerate(axes):
            ax.plot(orbits, np.degrees(h.alpha_rad[:, i]), color=COLORS[i], label=h.model, **STYLES[h.model])
    for i, ax in enumerate(axes):
        ax.set_ylabel(rf"$\alpha_{'xyz'[i]}$ (deg)")
        ax.grid(True, lw=0.4, alpha=0.5)
        if len(histories) > 1:
            ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("time (orbits)")
    axes[0].set_title("Attitude relative to LVLH (1-2-3 Euler angles)", fontsize=10)
    fig.subplots_adjust(left=0.13, right=0.97, top=0.93, bottom=0.11, hspace=0.15)
    return fig
