"""A hysteresis rod's B-H loop: the descending and ascending branches, Hc and Br marked."""

import numpy as np

from .render import new_figure

DESCENDING, ASCENDING = "#d62728", "#1f77b4"


def hysteresis_loop_figure(h_a_m, b_descending_t, b_ascending_t, *, coercivity_a_m: float, remanence_t: float,
                           saturation_t: float, loop_area_j_m3: float, width_px=600, height_px=450):
    """B (T) against H (A/m): the two branches of one traced cycle, the saturation asymptotes dotted, +-Hc and
    +-Br marked, and the loop's area (J/m^3) written in the corner."""
    fig = new_figure(width_px, height_px, reference_px=(600, 450))
    ax = fig.subplots()
    h = np.asarray(h_a_m, dtype=float)
    ax.plot(h, b_descending_t, color=DESCENDING, lw=1.4, label="descending (from +H max)")
    ax.plot(h, b_ascending_t, color=ASCENDING, lw=1.4, label="ascending (from -H max)")
    for s in (-saturation_t, saturation_t):
        ax.axhline(s, color="0.55", lw=0.7, ls=":")
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.axvline(0.0, color="0.5", lw=0.6)
    ax.plot([-coercivity_a_m, coercivity_a_m], [0.0, 0.0], "o", color="0.2", ms=4)
    ax.plot([0.0, 0.0], [-remanence_t, remanence_t], "s", color="0.2", ms=4)
    ax.text(0.02, 0.97, f"Hc {coercivity_a_m:.4g} A/m, Br {remanence_t:.4g} T, Bs {saturation_t:.4g} T\n"
                        f"loop area {loop_area_j_m3:.4g} J/m$^3$ per cycle",
            transform=ax.transAxes, ha="left", va="top", fontsize=8)
    ax.set_xlabel("H along the rod (A/m)")
    ax.set_ylabel("B (T)")
    ax.set_title("Hysteresis rod: B-H loop (Flatley-Henretty)", fontsize=10, loc="left")
    ax.set_ylim(-1.12 * saturation_t, 1.12 * saturation_t)
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.legend(loc="lower right", fontsize=8, frameon=False)
    fig.subplots_adjust(left=0.14, right=0.97, top=0.92, bottom=0.12)
    return fig
