"""Hysteresis rods and a permanent magnet in a design: their volume and mass, and the settling time by simulation.

The linear models (core.gyrostat.linear, the pointing budget) cannot see hysteresis rods: their
damping comes from the lag of the rods' magnetisation along their loops, which has no linearisation.
So with magnetics in the problem, a design's settling time is measured on the nonlinear simulation
(core.simulation.nonlinear.simulate_nonlinear) of the whole design: the gravity-gradient torque, the
wheel, the damper, the disturbances and the magnetics (field, magnet, rods; core.magnetics.simulation)
from an initial libration, sampled evenly over a horizon; the settling time is that of the first sample
from which the rotation from LVLH, 2 acos |q0|, stays within a threshold to the end
(core.magnetics.settling.settling, target ``lvlh``), exactly as /v1/simulate with that ``settling``
block reports it. A motion must be seen within the threshold for at least the last SETTLED_FOR_ORBITS
of the horizon: a settling later than that (an oscillation that merely ends inside the threshold at
the last samples) counts as never settled, and never settled within the horizon is inf (the linear
model's answer for a mode that never decays). Integrator trouble is returned as the reason, never raised.

The run has no wall-clock budget (only a step guard), so its answer depends on the design alone.
"""

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from core._validate import finite_array, finite_float
from core.errors import InputError
from core.magnetics.settling import settling
from core.magnetics.simulation import Magnetics
from core.orbit import Orbit
from core.simulation.inputs import DEFAULT_RTOL, sample_times
from core.simulation.nonlinear import MAX_STEPS, check_max_steps, check_rtol, simulate_nonlinear

DEFAULT_ALPHA0_RAD = (0.0, 0.0, math.radians(20.0))
"""Initial 1-2-3 angles from LVLH by default (rad): a 20 deg pitch libration."""
MAX_SAMPLES_PER_ORBIT = 1000
SETTLED_FOR_ORBITS = 1.0
"""The motion must stay within the threshold over at least this much of the horizon's end (orbits) to count as
settled: an undamped libration dips inside its threshold twice a period, and may at the last sample."""


@dataclass(frozen=True)
class SettlingSpec:
    """How a design's settling time is simulated (SI units).

    alpha0_rad, alpha_dot0_rad_s : (3,) initial 1-2-3 angles from LVLH (rad) and their rates (rad/s).
    threshold_rad : the rotation from LVLH (rad) within which the motion must stay from the settling sample on.
    horizon_orbits : the simulated duration (orbits).  samples_per_orbit : sample times per orbit (count); the
        settling time's resolution is one sample interval.  rtol : the integrator's tolerance.
    max_steps : the integrator's guard on step attempts (count); reaching it is the evaluation's reason.
    """

    alpha0_rad: tuple = DEFAULT_ALPHA0_RAD
    alpha_dot0_rad_s: tuple = (0.0, 0.0, 0.0)
    threshold_rad: float = math.radians(10.0)
    horizon_orbits: float = 50.0
    samples_per_orbit: int = 10
    rtol: float = DEFAULT_RTOL
    max_steps: int = MAX_STEPS

    def __post_init__(self):
        finite_array(self.alpha0_rad, "settling initial angles (rad)", shape=(3,))
        finite_array(self.alpha_dot0_rad_s, "settling initial rates (rad/s)", shape=(3,))
        thr = finite_float(self.threshold_rad, "settling threshold (rad)")
        if not 0.0 < thr <= math.pi:
            raise InputError(f"settling threshold: expected an angle in (0, pi] rad, found {thr:g}")
        h = finite_float(self.horizon_orbits, "settling horizon (orbits)")
        if not h > SETTLED_FOR_ORBITS:
            raise InputError(f"settling horizon: expected more than {SETTLED_FOR_ORBITS:g} orbit (the motion must "
                             f"be seen settled for that long), found {h:g}")
        k = self.samples_per_orbit
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 1 <= k <= MAX_SAMPLES_PER_ORBIT:
            raise InputError(f"settling samples per orbit: expected an integer in [1, {MAX_SAMPLES_PER_ORBIT}], "
                             f"found {k!r}")
        check_rtol(self.rtol)
        check_max_steps(self.max_steps)

    @property
    def samples(self) -> int:
        """Sample times of the run (count): samples_per_orbit per orbit and t = 0."""
        return max(2, int(round(self.horizon_orbits * self.samples_per_orbit)) + 1)

    def times_s(self, orbit: Orbit) -> np.ndarray:
        """The sample times (s), as /v1/simulate spaces them for duration {orbits: horizon_orbits}."""
        return sample_times(self.horizon_orbits * orbit.period_s, self.samples)


def design_magnetics(spec: Magnetics, rod_volume_m3: float | None) -> Magnetics:
    """The problem's magnetics with every rod's volume set to rod_volume_m3 (m^3), or as given when None."""
    if rod_volume_m3 is None:
        return spec
    return replace(spec, rods=tuple(replace(r, volume_m3=float(rod_volume_m3)) for r in spec.rods))


def rods_volume_m3(spec: Magnetics) -> float:
    """The rods' total volume (m^3)."""
    return float(sum(r.volume_m3 for r in spec.rods))


def settling_time(spec: SettlingSpec, moments: Any, orbit: Orbit, disturbances: tuple, wheel_momentum_n_m_s: Any,
                  damper: Any, mag: Magnetics) -> tuple[float, str | None]:
    """(settling time (s), None) of the design's nonlinear run (see the module docstring); inf when it did not
    settle SETTLED_FOR_ORBITS before the horizon's end; (NaN, why) when the integrator stopped early.
    wheel_momentum_n_m_s (N m s) None or zero: no wheel; mag enters the run only when it exerts a torque (else the
    run is the one without magnetics, as /v1/simulate runs it)."""
    wheel = None
    if wheel_momentum_n_m_s is not None and np.any(np.asarray(wheel_momentum_n_m_s, dtype=float) != 0.0):
        wheel = np.asarray(wheel_momentum_n_m_s, dtype=float)
    design: dict = {}
    if wheel is not None:
        design["wheel_momentum_n_m_s"] = wheel
    if damper is not None:
        design["damper"] = damper
    if disturbances:
        design["disturbances"] = tuple(disturbances)
    if mag.exerts_torque:
        design["magnetics"] = mag
    history = simulate_nonlinear(np.asarray(moments, dtype=float), orbit, np.asarray(spec.alpha0_rad, dtype=float),
                                 np.asarray(spec.alpha_dot0_rad_s, dtype=float), spec.times_s(orbit),
                                 rtol=spec.rtol, max_steps=spec.max_steps, **design)
    if not history.success:
        return math.nan, f"the settling simulation {history.message}"
    s = settling(history, spec.threshold_rad, "lvlh")
    latest = (spec.horizon_orbits - SETTLED_FOR_ORBITS) * orbit.period_s
    t = s.settling_time_s
    if t is None or t > latest:
        return math.inf, None
    return t, None
