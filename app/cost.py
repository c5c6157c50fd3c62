"""What a request will cost, estimated before any work starts (checked against the GG_ limits).

The nonlinear integrator (core.nonlinear, compiled DOP853) takes a number of step attempts that
grows with the duration, the tolerance and the fastest motion in the problem. Measured on the
Lagrange design (100, 200, 250) kg m^2 (tests/app/test_hardening_limits.py checks the formula
against the integrator's own counters):

* about 47 attempts per orbit at rtol = 3e-13 for a body near LVLH, scaling as rtol^(-1/8)
  (71 at 1e-14, 23 at 1e-10, 10 at 1e-6), and never fewer than about 4;
* times the fastest motion in units of the mean motion n: max(1 + |alpha_dot|max / n, F(e)), the
  body's own rate or F(e) = (1 + e)^2 / (1 - e^2)^(3/2), the peak rate of LVLH at perigee (1 on a
  circular orbit, 44 at e = 0.9, 1400 at e = 0.99), whichever is larger.

Step attempts cost about 1 us each, so GG_MAX_INTEGRATOR_STEPS = 1,000,000 is about a second.
"""

import math

from core.simulation_inputs import DEFAULT_RTOL

from .errors import LimitExceededError

STEPS_PER_ORBIT = 47.0
"""Step attempts per orbit at REFERENCE_RTOL for a body near LVLH on a circular orbit (count)."""
REFERENCE_RTOL = 3e-13
MIN_STEPS_PER_ORBIT = 4.0
"""Floor on attempts per orbit at loose tolerances (count)."""


def perigee_rate_factor(eccentricity: float) -> float:
    """Peak rate of LVLH (at perigee) over the mean motion: (1 + e)^2 / (1 - e^2)^(3/2)."""
    e = float(eccentricity)
    if e >= 1.0:
        return math.inf
    return (1.0 + e) ** 2 / (1.0 - e * e) ** 1.5


def integrator_steps(orbits: float, mean_motion_rad_s: float, rtol: float, max_rate_rad_s: float,
                     eccentricity: float = 0.0) -> float:
    """Estimated step attempts of a nonlinear simulation (count; may be inf)."""
    per_orbit = max(MIN_STEPS_PER_ORBIT, STEPS_PER_ORBIT * (REFERENCE_RTOL / rtol) ** 0.125)
    speed = max(1.0 + abs(max_rate_rad_s) / mean_motion_rad_s, perigee_rate_factor(eccentricity))
    return orbits * per_orbit * speed


def check_simulation_limits(req, settings, period_s: float) -> float:
    """Duration (s) of a simulate request after checking the settings' limits; raises LimitExceededError.

    req is an app.schemas.simulate.SimulateRequest (or a subclass); period_s the orbit's period (s).
    """
    if req.samples > settings.max_samples:
        raise LimitExceededError(
            f"samples = {req.samples} exceeds the limit of {settings.max_samples} (GG_MAX_SAMPLES)",
            field="samples",
        )
    duration_s = req.duration.seconds_for(period_s)
    orbits = duration_s / period_s
    if orbits > settings.max_orbits:
        raise LimitExceededError(
            f"the duration is {orbits:.6g} orbits ({duration_s:.6g} s); the limit is {settings.max_orbits:g} "
            "orbits (GG_MAX_ORBITS)",
            field="duration",
        )
    rate = max(abs(v) for v in req.initial.alpha_dot_rad_s)
    if rate > settings.max_rate_rad_s:
        raise LimitExceededError(
            f"|alpha_dot| = {rate:g} rad/s exceeds the limit of {settings.max_rate_rad_s:g} rad/s (GG_MAX_RATE_RAD_S)",
            field="initial.alpha_dot_rad_s",
        )
    if req.model == "nonlinear":
        rtol = DEFAULT_RTOL if req.rtol is None else req.rtol
        e = req.orbit.eccentricity
        steps = integrator_steps(orbits, 2.0 * math.pi / period_s, rtol, rate, e)
        if steps > settings.max_integrator_steps:
            raise LimitExceededError(
                f"the simulation needs about {steps:.3g} integrator steps ({orbits:.6g} orbits at rtol {rtol:g}, "
                f"|alpha_dot| {rate:g} rad/s, eccentricity {e:g}); the limit is {settings.max_integrator_steps} "
                "(GG_MAX_INTEGRATOR_STEPS): shorten the duration or loosen rtol",
                field="duration",
            )
    return duration_s


def check_map_limits(req, settings) -> int:
    """Points of a stability-map request (count) after checking GG_MAX_MAP_POINTS; raises LimitExceededError.

    req is an app.schemas.stability_map.StabilityMapRequest: a list of points, or a kx by ky grid.
    """
    count = len(req.points) if req.points is not None else req.kx.num * req.ky.num
    if count > settings.max_map_points:
        raise LimitExceededError(
            f"the map has {count} points; the limit is {settings.max_map_points} (GG_MAX_MAP_POINTS)",
            field="points" if req.points is not None else "kx.num",
        )
    return count


# --- sweep chunks: sized by the estimate so that owners can take turns (app.sweeps.runner) -------

STEP_ATTEMPT_S = 1e-6
"""Wall time of one step attempt of the plain rigid body (s; see the module docstring)."""
PLATES_PER_ATTEMPT_COST = 30.0
"""Aerodynamic plates that add one STEP_ATTEMPT_S to each attempt (count): 2 M attempts with
2,000 plates took 100-165 s, about 50-80 us an attempt, so each plate adds about 0.03 us."""


def sweep_run_seconds(orbits: float, mean_motion_rad_s: float, rtol: float, max_rate_rad_s: float,
                      max_steps: int | None = None, plates: int = 0) -> float:
    """Estimated wall time of one sweep run (s): its step attempts (integrator_steps, never more than
    the step guard max_steps) times the cost of an attempt, which grows with the aerodynamic plates."""
    steps = integrator_steps(orbits, mean_motion_rad_s, rtol, max_rate_rad_s)
    if max_steps is not None:
        steps = min(steps, float(max_steps))
    return steps * STEP_ATTEMPT_S * (1.0 + plates / PLATES_PER_ATTEMPT_COST)


def sweep_chunk_runs(run_s: float, target_s: float, most: int) -> int:
    """Runs per chunk (count) so that a chunk takes about target_s: at least 1, at most most."""
    if not run_s > 0.0 or not math.isfinite(run_s):
        return max(1, int(most)) if run_s == 0.0 else 1
    return int(min(max(1, int(most)), max(1.0, math.floor(target_s / run_s))))
