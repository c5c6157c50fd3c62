"""The damper tuning curve: slowest decay rate (and settling time) against the coefficient."""

import numpy as np

from .render import new_figure


def damper_curve_figure(curve, period_s, width_px=600, height_px=450):
    """curve: core.gyrostat.damper_tuning.DamperCurve; period_s: orbit period (s) for the settling-time axis."""
    fig = new_figure(width_px, height_px, reference_px=(600, 450))
    ax = fig.subplots()
    c = curve.coefficient_n_m_s
    sig = curve.slowest_decay_rate_1_s
    ax.semilogx(c, sig * period_s, color="#1f77b4", lw=1.4)
    ax.axhline(0.0, color="0.5", lw=0.6)
    o = curve.optimum
    if o is not None:
        ax.plot([o.coefficient_n_m_s], [o.slowest_decay_rate_1_s * period_s], "o", color="#d62728", ms=6)
        ax.annotate(
            f"optimum {o.coefficient_n_m_s:.3g} N m s\nsettles in {o.settling_time_s / period_s:.3g} orbits",
            (o.coefficient_n_m_s, o.slowest_decay_rate_1_s * period_s), textcoords="offset points", xytext=(8, -28),
            fontsize=8, color="#d62728",
        )
    else:
        ax.text(0.02, 0.95, "no coefficient damps every mode", transform=ax.transAxes, fontsize=8, va="top")
    label = "max(D)" if curve.design.kind == "rate" else "c"
    ax.set_xlabel(f"damper coefficient {label} (N m s)")
    ax.set_ylabel("slowest decay rate (1/orbit)")
    ax.set_title(f"{curve.design.kind} damper: decay of the slowest mode", fontsize=10, loc="left")
    ax.grid(True, which="both", lw=0.4, alpha=0.5)
    top = float(np.nanmax(sig * period_s)) if np.any(np.isfinite(sig)) else 1.0
    if top > 0:
        ax.set_ylim(min(0.0, float(np.nanmin(sig * period_s))), 1.15 * top)
    fig.subplots_adjust(left=0.13, right=0.97, top=0.92, bottom=0.12)
    return fig
