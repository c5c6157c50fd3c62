"""A Pareto front: one objective against another, the points joined in order of the horizontal one."""

import math

from .render import new_figure

LABELS = {"added_mass_kg": "added mass (kg)", "total_mass_kg": "total mass (kg)",
          "pointing_rad": "pointing error (rad)", "settling_time_s": "settling time (s)",
          "stability_margin": "stability margin (K plane, maximised)"}


DRAWABLE = (1e-100, 1e100)
"""Largest |value| range matplotlib's tick and margin arithmetic takes as it is (1e308 spans overflow it)."""


def _decade_scaled(values):
    """(values / 10**e, e): e = 0 while the largest |value| is within DRAWABLE, else its decade."""
    top = max((abs(v) for v in values), default=0.0)
    if top == 0.0 or DRAWABLE[0] <= top <= DRAWABLE[1]:
        return list(values), 0
    e = math.floor(math.log10(top))
    if e > 0:
        return [v / 10.0 ** e for v in values], e
    return [(v * 1e200) * 10.0 ** (-e - 200) for v in values], e  # 10**-e alone overflows below 1e-308


def _label(label, e):
    return label if e == 0 else f"{label} / 1e{e}"


def pareto_front_figure(points, x: str, y: str | None, width_px=640, height_px=460):
    """points: dicts of objective values (None: infinite, not drawn); y None draws x against the point's rank."""
    fig = new_figure(width_px, height_px, reference_px=(640, 460))
    ax = fig.subplots()
    if y is None:
        pairs = [(i, p.get(x)) for i, p in enumerate(points)]
        xlabel, ylabel = "front point", LABELS.get(x, x)
    else:
        pairs = [(p.get(x), p.get(y)) for p in points]
        xlabel, ylabel = LABELS.get(x, x), LABELS.get(y, y)
    pairs = sorted((a, b) for a, b in pairs
                   if a is not None and b is not None and math.isfinite(a) and math.isfinite(b))
    ex = ey = 0
    if pairs:
        (xs, ex), (ys, ey) = (_decade_scaled(column) for column in zip(*pairs, strict=True))
        ax.step(xs, ys, where="post", color="0.6", lw=0.8)
        ax.plot(xs, ys, "o", color="#1f77b4", ms=4)
    else:
        ax.text(0.02, 0.95, "no point with finite objectives", transform=ax.transAxes, fontsize=8, va="top")
    ax.set_xlabel(_label(xlabel, ex))
    ax.set_ylabel(_label(ylabel, ey))
    ax.set_title(f"Pareto front: {len(pairs)} designs", fontsize=10, loc="left")
    ax.grid(True, lw=0.4, alpha=0.5)
    fig.subplots_adjust(left=0.14, right=0.97, top=0.92, bottom=0.12)
    return fig
