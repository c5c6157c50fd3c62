"""Settling of a passively stabilised spacecraft: when the pointing stays within an angle for good.

Targets: ``field``, the angle between a body axis (by default the magnet's) and the local field
line (the field direction in body axes, from the history's magnetics columns); ``lvlh``, the
rotation angle from LVLH, 2 acos |q0| (the simulator's own settling measure). The settling time is
that of the first sample from which every later sample stays within the threshold; a run whose
last sample is outside has not settled. For sweeps, :func:`settling_probability` turns the runs'
settling times into the probability of settling within a given time (Clopper-Pearson interval).
"""

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from core._validate import finite_array, positive_float
from core.errors import InputError
from core.sweep.statistics import clopper_pearson

__all__ = ["SETTLING_TARGETS", "Settling", "metrics_from_history", "pointing_angle", "settling",
           "settling_probability", "settling_time_s"]

SETTLING_TARGETS = ("field", "lvlh")


@dataclass(frozen=True)
class Settling:
    """When a history's pointing settled within threshold_rad of its target.

    Attributes
    ----------
    target : str  ``field`` or ``lvlh``.
    threshold_rad : float
    settled : bool  The run finished and its pointing stayed within the threshold from some sample on.
    settling_time_s : float or None  Time of that sample (s).
    angle_rad : (N,) array  The pointing angle at each sample (rad).
    final_angle_rad : float  Largest angle over the samples after settling (rad), NaN if not settled.
    """

    target: str
    threshold_rad: float
    settled: bool
    settling_time_s: float | None
    angle_rad: np.ndarray
    final_angle_rad: float


def settling_time_s(time_s: npt.ArrayLike, angle_rad: npt.ArrayLike, threshold_rad: float) -> float:
    """Time (s) of the first sample from which angle_rad stays <= threshold_rad to the end; NaN if the last is above."""
    t = np.asarray(time_s, dtype=float)
    a = np.asarray(angle_rad, dtype=float)
    outside = np.flatnonzero(~(a <= threshold_rad))  # NaN counts as outside
    if t.size == 0 or (outside.size and outside[-1] == t.size - 1):
        return math.nan
    return float(t[outside[-1] + 1]) if outside.size else float(t[0])


def pointing_angle(history: Any, target: str = "field", axis: npt.ArrayLike | None = None) -> np.ndarray:
    """The pointing angle (rad) per sample of a core.simulation.nonlinear history.

    target ``field``: angle between the body axis ``axis`` (default the magnet's direction) and the
    field in body axes (history.magnetics); ``lvlh``: rotation angle from LVLH 2 acos |q0|.
    """
    if target not in SETTLING_TARGETS:
        raise InputError(f"target must be one of {', '.join(SETTLING_TARGETS)}; found {target!r}")
    if target == "lvlh":
        q = history.quaternion
        if q is None:
            raise InputError("the lvlh settling target needs a nonlinear history (quaternions), found none")
        return 2.0 * np.arccos(np.clip(np.abs(q[:, 0]) / np.linalg.norm(q, axis=1), 0.0, 1.0))
    mag = getattr(history, "magnetics", None)
    if mag is None:
        raise InputError("the field settling target needs a history simulated with magnetics, found none")
    if axis is None:
        axis = mag.magnet_a_m2
        if not np.any(axis):
            raise InputError("the field settling target needs a body axis: give axis, or a magnet (magnet_a_m2 "
                             "is zero)")
    a = finite_array(axis, "axis", shape=(3,))
    size = float(np.linalg.norm(a))
    if not size > 0.0:
        raise InputError(f"axis must be a nonzero vector, found {a.tolist()}")
    f = mag.field_body_t
    cosine = (f @ a) / (size * np.maximum(np.linalg.norm(f, axis=1), 1e-300))
    # arctan2 of |a x f| and a.f keeps the small angles accurate (arccos loses them near 1)
    sine = np.linalg.norm(np.cross(f, a), axis=1) / (size * np.maximum(np.linalg.norm(f, axis=1), 1e-300))
    return np.arctan2(sine, cosine)


def settling(history: Any, threshold_rad: float, target: str = "field", axis: npt.ArrayLike | None = None) -> Settling:
    """When the history's pointing settled within threshold_rad (rad) of the field line or of LVLH."""
    thr = positive_float(threshold_rad, "threshold_rad")
    angle = pointing_angle(history, target, axis)
    t = settling_time_s(history.time_s, angle, thr) if history.success else math.nan
    settled = not math.isnan(t)
    final = float(np.max(angle[np.asarray(history.time_s) >= t])) if settled else math.nan
    return Settling(target, thr, settled, t if settled else None, angle, final)


def settling_probability(settling_times_s: npt.ArrayLike, within_s: float, confidence: float = 0.95) -> Any:
    """The probability of settling within within_s (s) from per-run settling times (s; NaN: never settled).

    Returns core.sweep.statistics.Proportion (successes = runs settled by within_s, trials = all runs given,
    the estimate and its exact Clopper-Pearson interval at ``confidence``), as the sweep summary's outcomes.
    """
    t = np.asarray(settling_times_s, dtype=float).ravel()
    within = positive_float(within_s, "within_s")
    c = float(confidence)
    if not 0.0 < c < 1.0:
        raise InputError(f"confidence must be in (0, 1), found {confidence!r}")
    return clopper_pearson(int(np.sum(t <= within)), int(t.size), c)


def metrics_from_history(history: Any, threshold_rad: float, last_window_s: float, bound_rad: float,
                         target: str = "field", axis: npt.ArrayLike | None = None) -> Any:
    """core.simulation.nonlinear.SimulationMetrics of a stored history, settling measured against ``target``.

    What a sweep row needs when its settling is measured from the field line, which the compiled
    metrics cannot see: the maxima as the kernel's update_metrics takes them (|alpha| per axis, the
    rotation from LVLH overall and over the final window of last_window_s), bounded against
    bound_rad, and settled / settling_time_s from :func:`settling` (threshold_rad, target, axis).
    """
    from core.simulation.nonlinear import SimulationMetrics

    rot = pointing_angle(history, "lvlh")
    t = np.asarray(history.time_s, dtype=float)
    ok = bool(history.success)
    s = settling(history, threshold_rad, target, axis)
    max_rot = float(np.max(rot)) if rot.size else 0.0
    last = rot[t >= t[-1] - last_window_s] if t.size else rot
    return SimulationMetrics(
        success=ok, status=history.status, message=history.message,
        max_abs_alpha_rad=np.max(np.abs(history.alpha_rad), axis=0) if t.size else np.zeros(3),
        max_rotation_rad=max_rot, bounded=bool(ok and max_rot <= bound_rad), jacobi_relative_drift=None,
        diagnostics=dict(history.diagnostics), max_rotation_last_rad=float(np.max(last)) if last.size else 0.0,
        settled=s.settled, settling_time_s=s.settling_time_s,
    )
