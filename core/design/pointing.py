"""The pointing objective of a design: one number (rad) from its pointing budget.

:func:`design_pointing` is the one place a design's budget becomes that number:

* by default (index ``ape`` and no probability) the absolute performance error of the steady periodic
  response: the peak over an orbit of the largest axis' total angle, or of the line of sight's error
  angle |alpha x u| (u a unit vector in body axes; to first order a small rotation alpha moves u by
  alpha x u). The steady response is deterministic and orbit-periodic, so its peak is the APE at
  probability 1; :func:`steady_total` computes the budget's total alone (core.pointing.budget, the
  same numbers);
* with a probability (any ECSS-E-ST-60-10C index: ape, mpe, rpe, pde, with its window and separation, and
  an interpretation): the statistics engine's bound of |index| at that probability
  (core.pointing.statistics.ecss_budget), the largest axis' or the line of sight's.
"""

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from core.errors import InputError
from core.orbit import Orbit
from core.pointing.budget import (
    PEAK_SAMPLES,
    HarmonicResponse,
    _trouble,
    angles_at,
    axis_peaks,
    design_plant,
    harmonic_response,
)
from core.pointing.indices import INDICES as ECSS_INDICES
from core.pointing.statistics import INTERPRETATIONS, StatisticsSpec, ecss_budget, statistics_spec

INDICES = ECSS_INDICES
"""Pointing error indices (core.pointing.indices)."""


class PointingIndexError(InputError):
    """A pointing index, window, probability or interpretation the budget cannot answer yet."""


@dataclass(frozen=True)
class PointingSpec:
    """index : one of INDICES; window_s, separation_s : its window and separation (s); probability : in (0, 1),
    or None for the steady peak; interpretation : mixed (default), temporal or ensemble; line_of_sight : a
    vector in body axes (normalised here), or None for the largest axis. See the module docstring."""

    index: str = "ape"
    window_s: float | None = None
    probability: float | None = None
    interpretation: str | None = None
    line_of_sight: tuple | None = None
    separation_s: float | None = None

    def __post_init__(self):
        check_pointing(self)

    @property
    def statistical(self) -> bool:
        """Whether the statistics engine answers (a probability is given)."""
        return self.probability is not None

    def statistics(self) -> StatisticsSpec:
        """The core.pointing.statistics.StatisticsSpec of a statistical spec."""
        u = None if self.line_of_sight is None else np.asarray(self.line_of_sight, dtype=float)
        return statistics_spec([(self.index, self.window_s, self.separation_s)], float(self.probability or 0.0),
                               self.interpretation or "mixed",
                               line_of_sight=None if u is None else u / np.linalg.norm(u))


def check_pointing(spec: PointingSpec) -> None:
    """Refuse (PointingIndexError, InputError) what neither the steady peak nor the statistics can answer."""
    if spec.index not in INDICES:
        raise PointingIndexError(f"pointing.index: expected one of {', '.join(INDICES)}, found {spec.index!r}")
    if not spec.statistical:
        for name in ("window_s", "separation_s", "interpretation"):
            if getattr(spec, name) is not None:
                raise PointingIndexError(
                    f"pointing.{name}: expected a probability with it (the statistics engine's bound), found "
                    f"{name} {getattr(spec, name)!r} without one; without a probability pointing_rad is the steady "
                    "budget's peak, the APE")
        if spec.index != "ape":
            raise PointingIndexError(
                f"pointing.index: {spec.index} needs a probability (the statistics engine's bound at it), found "
                "none; without one pointing_rad is the steady budget's peak, the APE")
    elif spec.interpretation is not None and spec.interpretation not in INTERPRETATIONS:
        raise PointingIndexError(f"pointing.interpretation: expected one of {', '.join(INTERPRETATIONS)}, found "
                                 f"{spec.interpretation!r}")
    if spec.line_of_sight is not None:
        u = np.asarray(spec.line_of_sight, dtype=float)
        if u.shape != (3,) or not np.all(np.isfinite(u)) or not np.linalg.norm(u) > 0:
            raise InputError(f"pointing.line_of_sight: expected a non-zero vector of 3 finite numbers, found "
                             f"{spec.line_of_sight!r}")
    if spec.statistical:
        try:
            spec.statistics()
        except InputError as exc:
            raise PointingIndexError(f"pointing: {exc}") from None


@dataclass(frozen=True)
class SteadyTotal:
    """The total steady response of core.pointing.budget.pointing_budget, without the per-source summaries.

    bounded, reason : as the budget's total.  harmonics : tuple of HarmonicResponse (k = 0 first).
    peak_rad : (3,) max over an orbit of |alpha_i(t)| (rad), NaN when unbounded.  mean_motion_rad_s : n.
    """

    bounded: bool
    reason: str | None
    harmonics: tuple
    peak_rad: np.ndarray
    mean_motion_rad_s: float


def steady_total(moments: npt.ArrayLike, orbit: Orbit, disturbances: Sequence[Any],
                 wheel_momentum_n_m_s: npt.ArrayLike | None = None, damper: object = None) -> SteadyTotal:
    """The budget's total (circular orbit) by core.pointing.budget's own functions in its order, so its peaks are
    pointing_budget(...).total.peak_rad to the bit; the sources' own peaks, RMS, largest angle and tilt (four
    in five of the budget's maximum searches) are not computed. A static-only total's peak is |static| (what
    the search returns for a constant)."""
    n = orbit.mean_motion_rad_s
    plant = design_plant(moments, n, None, wheel_momentum_n_m_s, damper)
    forcing = [d.harmonics(orbit) for d in disturbances]
    sources = []
    for i, h in enumerate(forcing):
        out, problem = [], None
        for k in sorted(h):
            tc, ts = (np.asarray(v, dtype=float) for v in h[k])
            problem = problem or _trouble(plant, k, tc, ts)
            if problem is not None:
                name = disturbances[i].name or f"{disturbances[i].kind} {i}"
                nan = np.full(3, np.nan)
                return SteadyTotal(False, f"{name}: {problem[0]}", (), nan, n)
            out.append(HarmonicResponse(k, k * n, tc, ts, *harmonic_response(plant, k, tc, ts)))
        sources.append(out)
    total_torque: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    for h in forcing:
        for k, (tc, ts) in h.items():
            c0, s0 = total_torque.get(k, (np.zeros(3), np.zeros(3)))
            total_torque[k] = (c0 + tc, s0 + ts)
    parts = []
    for k in sorted(total_torque):
        hs = [h for s in sources for h in s if h.harmonic == k]
        cos_rad: Any = sum(h.cos_rad for h in hs)  # as the budget sums them: 0 + the first + ...
        sin_rad: Any = sum(h.sin_rad for h in hs)
        parts.append(HarmonicResponse(k, k * n, *total_torque[k], cos_rad, sin_rad))
    return SteadyTotal(True, None, tuple(parts), axis_peaks(parts, n)[2], n)


def pointing_error(total: SteadyTotal, spec: PointingSpec) -> float:
    """The pointing objective (rad) of a steady total (:func:`steady_total`; see the module docstring)."""
    if not total.bounded:
        return math.inf
    if spec.line_of_sight is None:
        return float(np.max(total.peak_rad))
    u = np.asarray(spec.line_of_sight, dtype=float)
    u = u / np.linalg.norm(u)
    n = total.mean_motion_rad_s
    t = np.arange(PEAK_SAMPLES) * (2.0 * math.pi / n / PEAK_SAMPLES)
    alpha = angles_at(total, t, n)
    return float(np.max(np.linalg.norm(np.cross(alpha, u), axis=1)))


def design_pointing(spec: PointingSpec, moments: npt.ArrayLike, orbit: Orbit, disturbances: Sequence[Any],
                    wheel_momentum_n_m_s: npt.ArrayLike | None = None,
                    damper: object = None) -> tuple[bool, str | None, float]:
    """(bounded, why not, pointing_rad) of a design: the one place its budget becomes the pointing objective (see
    the module docstring). Unbounded: the steady budget or the index has no finite value (pointing_rad inf)."""
    if not spec.statistical:
        total = steady_total(moments, orbit, disturbances, wheel_momentum_n_m_s, damper)
        return total.bounded, total.reason, pointing_error(total, spec)
    budget, stats = ecss_budget(moments, orbit, disturbances, spec.statistics(),
                                wheel_momentum_n_m_s=wheel_momentum_n_m_s, damper=damper)
    index = stats.indices[0]
    if not budget.total.bounded:
        return False, budget.total.reason, math.inf
    if not index.bounded:
        return False, index.reason, math.inf
    value = index.line_of_sight_rad if spec.line_of_sight is not None else max(index.total_rad)
    return True, None, float(value)
