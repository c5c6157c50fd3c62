"""Attitude angles against time in orbits, linear and nonlinear overlaid."""

import numpy as np
from matplotlib.lines import Line2D

from core.body.inertia import k_parameters
from core.constants import BODIES
from core.orbit import Orbit

from .render import new_figure

STYLES = {"nonlinear": {"ls": "-", "lw": 1.2}, "linear": {"ls": "--", "lw": 1.0}}
COLORS = ("#1f77b4", "#d62728", "#2ca02c")
CLIP_DEG = 180.0
"""A panel whose curves go beyond this (deg) shows only [-1.1, 1.1] times it."""


def body_name(orbit: Orbit) -> str:
    """The central body's name (core.constants.BODIES), or its constants when it has none."""
    for name, (mu, radius) in BODIES.items():
        if orbit.mu_m3_s2 == mu and orbit.body_radius_m == radius:
            return name.capitalize()
    return f"mu {orbit.mu_m3_s2 / 1e9:.6g} km^3/s^2, radius {orbit.body_radius_m / 1e3:.6g} km"


def design_caption(moments_kg_m2, orbit: Orbit) -> str:
    """Two lines naming the design (principal moments, Kx, Ky) and the orbit (altitude, body, period)."""
    kx, ky, _ = (float(v) for v in k_parameters(*moments_kg_m2))
    moments = ", ".join(f"{float(v):.6g}" for v in moments_kg_m2)
    if orbit.eccentricity > 0:
        shape = f"e = {orbit.eccentricity:.4g}, perigee {orbit.altitude_m / 1e3:.6g} km"
    else:
        shape = f"{orbit.altitude_m / 1e3:.6g} km circular"
    return (f"design: Ix, Iy, Iz = {moments} kg m$^2$ (Kx {kx:.3g}, Ky {ky:.3g})\n"
            f"orbit: {shape} about {body_name(orbit)}, period {orbit.period_s / 60:.4g} min")


def time_history_figure(histories, period_s, width_px=600, height_px=450, caption: str | None = None):
    """histories: sequence of TimeHistory (linear and/or nonlinear); period_s: orbit period (s);
    caption: text under the time axis naming the design and orbit (design_caption)."""
    fig = new_figure(width_px, height_px, reference_px=(600, 450))
    axes = fig.subplots(3, 1, sharex=True)
    for h in histories:
        orbits = h.time_s / period_s
        for i, ax in enumerate(axes):
            ax.plot(orbits, np.degrees(h.alpha_rad[:, i]), color=COLORS[i], label=h.model, **STYLES[h.model])
    for i, ax in enumerate(axes):
        ax.set_ylabel(rf"$\alpha_{'xyz'[i]}$ (deg)")
        ax.grid(True, lw=0.4, alpha=0.5)
        peak = max((float(np.nanmax(np.abs(h.alpha_rad[:, i]), initial=0.0)) for h in histories), default=0.0)
        if np.degrees(peak) > CLIP_DEG:
            # a diverging linear solution would flatten every other curve; Euler angles wrap at 180 deg
            ax.set_ylim(-1.1 * CLIP_DEG, 1.1 * CLIP_DEG)
            ax.set_yticks([-180, -90, 0, 90, 180])
            ax.text(0.005, 0.97, f"clipped at \u00b1{CLIP_DEG:g} deg", transform=ax.transAxes, ha="left", va="top",
                    fontsize=7, color="0.3")
    axes[-1].set_xlabel("time (orbits)")
    axes[0].set_title("Attitude relative to LVLH (1-2-3 Euler angles)", fontsize=10, loc="left")
    if caption is not None:
        fig.text(0.13, 0.012, caption, ha="left", va="bottom", fontsize=7, color="0.25", linespacing=1.3)
    # one legend for the line styles, above the top panel, clear of the curves
    handles = [Line2D([], [], color="0.2", label=h.model, **STYLES[h.model]) for h in histories]
    if handles:
        fig.legend(handles=handles, loc="upper right", bbox_to_anchor=(0.97, 1.0), ncol=len(handles), fontsize=8,
                   frameon=False)
    fig.subplots_adjust(left=0.13, right=0.97, top=0.93, bottom=0.11 if caption is None else 0.18, hspace=0.15)
    return fig
