"""The pointing objective of a design: one number (rad) from its steady pointing budget.

:func:`pointing_error` is the one place the budget becomes that number. Today it is the absolute
performance error (APE) of the steady periodic response (core.pointing_budget): the peak over an
orbit of the largest axis' total angle, or of the line of sight's error angle |alpha x u| (u a unit
vector in body axes; to first order a small rotation alpha moves u by alpha x u). The steady
response is deterministic and orbit-periodic, so its peak is the APE at any window and at probability
1 in the temporal interpretation; the other indices, windows, probabilities and interpretations
(ECSS-E-ST-60-10C) need the statistics engine and are refused (:func:`check_pointing`) until it is
called here.
"""

import math
from dataclasses import dataclass

import numpy as np

from core.errors import InputError
from core.pointing_budget import PEAK_SAMPLES, PointingBudget, angles_at

INDICES = ("ape",)
"""Pointing error indices answered today."""


class PointingIndexError(InputError):
    """A pointing index, window, probability or interpretation the budget cannot answer yet."""


@dataclass(frozen=True)
class PointingSpec:
    """index : 'ape'; window_s, probability, interpretation : None (see the module docstring);
    line_of_sight : unit vector in body axes, or None for the largest axis."""

    index: str = "ape"
    window_s: float | None = None
    probability: float | None = None
    interpretation: str | None = None
    line_of_sight: tuple | None = None

    def __post_init__(self):
        check_pointing(self)


def check_pointing(spec: PointingSpec) -> None:
    """Refuse (PointingIndexError) what the steady budget cannot answer; check the line of sight."""
    if spec.index not in INDICES:
        raise PointingIndexError(
            f"pointing.index: expected 'ape' (the steady budget's peak), found {spec.index!r}: the other ECSS indices "
            "need the pointing statistics engine, which this server does not have yet")
    for name in ("window_s", "probability", "interpretation"):
        if getattr(spec, name) is not None:
            raise PointingIndexError(
                f"pointing.{name}: expected none (the steady budget's APE is its peak, whatever the window, at "
                f"probability 1, temporal), found {getattr(spec, name)!r}: windows, probabilities and "
                "interpretations need the pointing statistics engine, which this server does not have yet")
    if spec.line_of_sight is not None:
        u = np.asarray(spec.line_of_sight, dtype=float)
        if u.shape != (3,) or not np.all(np.isfinite(u)) or not np.linalg.norm(u) > 0:
            raise InputError(f"pointing.line_of_sight: expected a non-zero vector of 3 finite numbers, found "
                             f"{spec.line_of_sight!r}")


def pointing_error(budget: PointingBudget, spec: PointingSpec) -> float:
    """The pointing objective (rad) of a bounded core.pointing_budget.PointingBudget (see the module docstring)."""
    total = budget.total
    if not total.bounded:
        return math.inf
    if spec.line_of_sight is None:
        return float(np.max(total.peak_rad))
    u = np.asarray(spec.line_of_sight, dtype=float)
    u = u / np.linalg.norm(u)
    n = budget.mean_motion_rad_s
    t = np.arange(PEAK_SAMPLES) * (2.0 * math.pi / n / PEAK_SAMPLES)
    alpha = angles_at(total, t, n)
    return float(np.max(np.linalg.norm(np.cross(alpha, u), axis=1)))
