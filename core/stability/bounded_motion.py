"""Bounded motion by nonlinear simulation: the largest initial angles the verdict survives.

:func:`bounded_initial_angles`: per axis, the largest initial angle (at rest relative to LVLH)
from which the nonlinear motion stays within a threshold, by bisection over simulations with
:func:`core.simulation.nonlinear.simulate_nonlinear`. Units: rad, s.
"""

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from core._validate import positive_float
from core.body.inertia import principal_moments
from core.errors import DurationError, InputError
from core.orbit import Orbit
from core.simulation.inputs import circular_only
from core.simulation.nonlinear import simulate_nonlinear

BOUNDED_THRESHOLD_RAD = math.radians(30.0)
"""Default bound on max |alpha_i| (all three 1-2-3 angles) for 'the motion stays bounded'."""

BOUNDED_ORBITS = 3.0
"""Default simulated time (orbits): long enough for the roll-yaw and pitch modes (periods
<= ~1 orbit in the stable regions away from the boundaries) to show growth, short enough
for an interactive request."""

ANGLE_TOL_RAD = 1e-3
"""Default bisection tolerance on initial angles (rad), ~0.06 deg."""

SIM_RTOL = 1e-9
"""Integration tolerance for the bisection simulations (tau = n t units). The bound test
compares angles of order 0.1-1 rad with a threshold; 1e-9 is far below what matters and
keeps each simulation short."""

SAMPLES_PER_ORBIT = 360
"""Output samples per orbit: max |alpha| is taken over samples; at 1 deg of orbit phase the
sampled maximum of a mode of frequency <= 2 n is within 1 - cos(2 deg) = 6e-4 of the true one."""

AXES = ("x", "y", "z", "combined")


def _axis_vector(axis):
    if axis == "combined":
        return np.ones(3)
    if axis not in ("x", "y", "z"):
        raise InputError(f"axis must be one of {', '.join(AXES)}; found {axis!r}")
    e = np.zeros(3)
    e["xyz".index(axis)] = 1.0
    return e


def max_excursion(moments: npt.ArrayLike, orbit: Orbit, alpha0: npt.ArrayLike, orbits: float = BOUNDED_ORBITS,
                  samples_per_orbit: float = SAMPLES_PER_ORBIT, rtol: float = SIM_RTOL) -> float:
    """max over samples and axes of |alpha_i(t)| (rad), nonlinear model, zero initial rates.

    Returns inf if the integrator stops early (treated as unbounded).
    """
    n_samples = max(int(math.ceil(orbits * samples_per_orbit)) + 1, 2)
    t = np.linspace(0.0, orbits * orbit.period_s, n_samples)
    h = simulate_nonlinear(moments, orbit, np.asarray(alpha0, dtype=float), np.zeros(3), t, rtol=rtol)
    if not h.success or h.alpha_rad.shape[0] != t.size:
        return math.inf
    return float(np.max(np.abs(h.alpha_rad)))


@dataclass(frozen=True)
class BoundedAngle:
    """Largest initial angle (rad) about one axis from which the motion stays bounded.

    axis : 'x', 'y', 'z' or 'combined' (alpha0 = angle * (1, 1, 1)).
    angle_rad : float  bounded from here (checked); the limit lies in [angle_rad, first_unbounded_rad].
    first_unbounded_rad : float or None  smallest tested angle that exceeded the threshold
        (None when even the threshold angle itself stayed within it).
    max_excursion_rad : float  max |alpha| over the run started at angle_rad.
    """

    axis: str
    angle_rad: float
    first_unbounded_rad: float | None
    max_excursion_rad: float


@dataclass(frozen=True)
class BoundedAngles:
    """Bounded-motion angles per axis; the settings they hold for."""

    threshold_rad: float
    orbits: float
    angle_tol_rad: float
    rtol: float
    samples_per_orbit: int
    axes: tuple


def bounded_initial_angles(moments: npt.ArrayLike, orbit: Orbit, *, threshold_rad: float = BOUNDED_THRESHOLD_RAD,
                           orbits: float = BOUNDED_ORBITS, angle_tol_rad: float = ANGLE_TOL_RAD,
                           axes: Sequence[str] = AXES, rtol: float = SIM_RTOL,
                           samples_per_orbit: int = SAMPLES_PER_ORBIT) -> BoundedAngles:
    """Largest initial angle per axis from which max |alpha| stays within threshold_rad.

    Started at rest relative to LVLH (alpha_dot0 = 0) with alpha0 = angle * e_axis (or
    angle * (1, 1, 1) for 'combined'), simulated with the nonlinear model for ``orbits``
    orbits; 'bounded' means max over samples and axes of |alpha_i| <= threshold_rad.
    Bisection on [0, threshold_rad] to angle_tol_rad (the initial state alpha = 0 is an
    equilibrium, so 0 is always bounded).

    Parameters
    ----------
    moments : (3,) Ix, Iy, Iz (kg m^2).  orbit : Orbit (circular).
    threshold_rad : float  bound on |alpha| (rad), at most 60 deg (1-2-3 angles stay far
        from their singularity at alpha_y = 90 deg).
    orbits : float  simulated time (orbits).  angle_tol_rad : float  bisection tolerance (rad).

    Returns
    -------
    BoundedAngles
    """
    m = principal_moments(moments)
    orbit = circular_only(orbit)
    thr = positive_float(threshold_rad, "threshold_rad")
    if thr > math.radians(60.0):
        raise InputError(f"threshold_rad must be at most 60 deg (1.047 rad), found {thr:.4g} rad")
    orbits = positive_float(orbits, "orbits", DurationError)
    tol = positive_float(angle_tol_rad, "angle_tol_rad")
    out = []
    for axis in axes:
        e = _axis_vector(axis)
        top = max_excursion(m, orbit, thr * e, orbits, samples_per_orbit, rtol)
        if top <= thr:
            out.append(BoundedAngle(axis, thr, None, top))
            continue
        lo, hi, lo_top = 0.0, thr, 0.0
        while hi - lo > tol:
            mid = 0.5 * (lo + hi)
            ex = max_excursion(m, orbit, mid * e, orbits, samples_per_orbit, rtol)
            if ex <= thr:
                lo, lo_top = mid, ex
            else:
                hi = mid
        out.append(BoundedAngle(axis, lo, hi, lo_top))
    return BoundedAngles(thr, orbits, tol, float(rtol), int(samples_per_orbit), tuple(out))

