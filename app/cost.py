"""What a request will cost, estimated before any work starts (checked against the GG_ limits).

The nonlinear integrator (core.simulation.nonlinear, compiled DOP853) takes a number of step attempts that
grows with the duration, the tolerance and the fastest motion in the problem. Measured on the
Lagrange design (100, 200, 250) kg m^2 (tests/app/test_request_limits.py checks the formula
against the integrator's own counters):

* about 47 attempts per orbit at rtol = 3e-13 for a body near LVLH, scaling as rtol^(-1/8)
  (71 at 1e-14, 23 at 1e-10, 10 at 1e-6), and never fewer than about 4;
* times the fastest motion in units of the mean motion n: max(1 + |alpha_dot|max / n, F(e)), the
  body's own rate or F(e) = (1 + e)^2 / (1 - e^2)^(3/2), the peak rate of LVLH at perigee (1 on a
  circular orbit, 44 at e = 0.9, 1400 at e = 0.99), whichever is larger.

Step attempts cost about 1 us each, so GG_MAX_INTEGRATOR_STEPS = 1,000,000 is about a second.

With a wheel, a damper or disturbances (:func:`check_design_cost`) the limit is on work: step
attempts times what one costs over the plain rigid body's, every term that costs per step counted.
Measured (in process, best of 3, the slope between a run and one five times as long, so fixed costs
cancel; rtol 1e-10, (100, 200, 250) kg m^2, 500 km, 1 deg initial angles; a loaded 2-core AMD EPYC):

* per attempt: a disturbance term (a Fourier row: harmonic, LVLH, dipole) ~0.3 of the plain
  body's whole attempt (a cosine and a sine per stage), a plate ~0.03 (1,000 plates: 32x), a
  sphere's three states ~0.3 (measured 1.83x the plain step for 9 states against 6); a wheel or rate damper ~0;
* attempts per orbit, times the fastest motion: a wheel h drives nutation at about
  |h| / sqrt(I_a I_b), written |h| / (n Imax) (under it: h on y gave 5.4x, 1 + h / (n Imax) 4.6x;
  on x 37x against 37x); a rate damper makes the problem stiff: the explicit method needs
  h lambda <~ 6 (measured 6.4) for its decay rate lambda = max D_i / I_i, so at least
  2 pi lambda / 7 attempts per orbit; a sphere's relative rate, forced by the body's motion, decays
  at lambda = c (1 / Jd + 1 / Imin) and costs ~22 lambda^0.6 more attempts per orbit (rtol 1e-13,
  Jd = 5 kg m^2, 10 deg: 123, 545, 1,487 more at lambda = 19, 95, 382; 1,865 at 1,909 and 1e-10);
* plate kinks: max(0, n.v) and |n.v| have a kink where a plate turns edge-on to the flow, and each
  crossing costs ~2.9 attempts at rtol 1e-10 (100 plates tumbling at 9 n: 5,160 more attempts
  per orbit); a plate crosses ~2 (w_rel) + 4 theta times per orbit, w_rel the rate relative to
  LVLH over n, theta the angle the body turns from LVLH (1 deg: 0.38 more attempts per plate per
  orbit, 10 deg: 2.7);
* disturbances drive the motion: torques bounded by M (the sum of the tables' amplitudes) can give
  the body at most the energy M theta_d over the angle theta_d it turns, theta_d = 2 pi min(1,
  M / (3 n^2 (Imax - Imin))) (beyond the gravity-gradient torque's scale it tumbles), so its rate
  reaches sqrt(2 M theta_d / Imin).

With magnetics (a magnet and hysteresis rods, core.magnetics.simulation) the work counts both. Measured with
`PYTHONPATH=$PWD python benchmarks/magnetics_cost.py` (the slope between 10 and 50 orbits, best of 3;
3U CubeSat (0.0419, 0.0419, 0.0067) kg m^2, 600 km, aligned dipole at 60 deg, rods of 7.5e-8 m^3, rtol 3e-13;
the loaded 2-core machine; the plain body 88 attempts per orbit at 1.9 us):

* per attempt (noisy under load: two runs' figures): the field and the magnet 0.25 to 1 plain attempt (magnet
  only: 2.4 and 3.7 us), each rod's state 0.6 to 2 (magnet and 1 rod: 6.2 and 7.3 us, and 4 rods: 6.9 and
  12.4 us, so magnet + 4 rods 3.7x to 6.6x the plain attempt);
* attempts per orbit: the magnet librates about the field line at w_m = sqrt(|m| B / I), faster than the
  orbit (0.3 A m^2: w_m / n = 12 with B the equatorial field at the orbit's radius and I the largest moment;
  measured 727 attempts per orbit, 8.3x the plain body's; 3 A m^2 with 4 rods: w_m / n = 38, 5,248 attempts);
  the rods' minor loops add ~10 % per rod (4 rods alone: 126 attempts per orbit, 1.43x; with the magnet 2.8x).

So the estimate of a magnet of 0.3 A m^2 and four rods is ~2,500 plain attempts' work per orbit (the truth
2,049 attempts of 3.7x to 6.6x: 7,600 to 13,500): GG_MAX_INTEGRATOR_STEPS (1,000,000) refuses such a run
beyond about 390 orbits (26 days), and a ten-year one up front.

The coefficients are rounded down (an estimate over the truth would refuse work the server can
do); what the estimate misses, the integrator's wall-clock budget (the compute deadline) stops.

A design optimisation with magnetics runs one such simulation per evaluation (its settling time;
:func:`optimize_evaluation_work`): each is held to GG_MAX_INTEGRATOR_STEPS as /v1/simulate is, and the
job's evaluations times the dearest one to GG_MAX_OPTIMIZE_WORK. Measured with
`PYTHONPATH=$PWD python benchmarks/optimize_magnetics.py` (docs/optimisation.md's rods example, 60 orbits;
the loaded 2-core machine): 3.7e3 units of estimated work took 15.9 ms at rtol 1e-10 (63 evaluations/s on
one core), 7.6e3 took 23.7 ms at 3e-13 (42/s): 3 to 4 us per unit with the rest of an evaluation.
"""

import math

import numpy as np

from core.disturbances.models import IGRF_REFERENCE_RADIUS_M
from core.disturbances.tables import extensions
from core.gyrostat.model import RateDamper, SphericalDamper
from core.integrators.kernels import N_STATE, PL_AREA, PL_CENTER, T_COS, T_DIPOLE, T_KIND, T_SIN, TERM_FIELD
from core.simulation.inputs import DEFAULT_RTOL, initial_state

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


TERM_COST = 0.3
"""Cost of one disturbance term (a Fourier row of the kernel's tables) per step attempt, over the plain body's."""
PLATE_COST = 0.03
"""Cost of one aerodynamic plate per step attempt, over the plain body's."""
SPHERE_COST = 0.3
"""Cost of a spherical damper's three states per step attempt, over the plain body's."""
STABILITY_STEP = 7.0
"""h lambda (dimensionless) the step of DOP853 reaches on a decay rate lambda (measured 6.4)."""
SPHERE_ATTEMPTS, SPHERE_EXPONENT = 18.0, 0.6
"""A sphere decaying at lambda (over n) adds SPHERE_ATTEMPTS lambda^SPHERE_EXPONENT attempts per orbit (fit: 22)."""
KINK_ATTEMPTS = 2.5
"""Step attempts per plate kink crossed (count; measured ~2.9 at rtol 1e-10)."""
FIELD_COST = 0.25
"""Cost of the field along the orbit and the magnet's torque per step attempt, over the plain body's (0.25 to 1)."""
ROD_COST = 0.5
"""Cost of one hysteresis rod's state per step attempt, over the plain body's (measured 0.6 to 2)."""
ROD_ATTEMPTS = 0.1
"""More attempts per rod, as a fraction (the rods' minor loops; measured 0.11 per rod alone, 0.45 with a magnet)."""


def magnetic_load(mag, moments, orbit) -> tuple[float, int]:
    """(w_m / n, rods): the magnet's libration rate about the field line over the orbit rate, w_m = sqrt(|m| B / I)
    with B the dipole field at the orbit's radius on the equator (T) and I the largest moment (kg m^2), and the
    rods that exert a torque (count); (0, 0) without magnetics."""
    if mag is None:
        return 0.0, 0
    b_t = mag.field.field_t * (IGRF_REFERENCE_RADIUS_M / orbit.semi_major_axis_m) ** 3
    w = math.sqrt(float(np.linalg.norm(mag.magnet_a_m2)) * b_t / float(np.max(moments)))
    return w / orbit.mean_motion_rad_s, sum(1 for r in mag.rods if r.volume_m3 > 0.0)


def _torque_bound_n2(terms, plates) -> float:
    """Bound on the disturbance torque over n^2 (kg m^2): the sum of the tables' amplitudes."""
    amp = np.abs(terms[:, T_COS:T_COS + 3]).sum(axis=1) + np.abs(terms[:, T_SIN:T_SIN + 3]).sum(axis=1)
    field = terms[:, T_KIND] == TERM_FIELD
    amp = np.where(field, amp * np.linalg.norm(terms[:, T_DIPOLE:T_DIPOLE + 3], axis=1), amp)
    arm = np.linalg.norm(plates[:, PL_CENTER:PL_CENTER + 3], axis=1)
    return float(amp.sum() + np.sum(np.abs(plates[:, PL_AREA]) * arm))


def design_work(orbits: float, moments, orbit, rtol: float, alpha0, rate_rad_s: float, design: dict) -> dict:
    """Estimated work of a nonlinear run with a wheel, damper or disturbances (see the module docstring).

    Returns {"work": step attempts times their cost over the plain body's, "attempts", "cost_per_attempt",
    "speed": the fastest motion over n, "stiff_per_orbit", "kinks_per_orbit", "plates", "terms"}.
    """
    i = np.asarray(moments, dtype=float)
    n = orbit.mean_motion_rad_s
    ext = extensions(i, orbit, N_STATE, design.get("wheel_momentum_n_m_s"), design.get("damper"),
                     tuple(design.get("disturbances", ())))
    terms, plates = ext.terms, ext.plates
    m_n2 = _torque_bound_n2(terms, plates)
    gg_n2 = 3.0 * float(i.max() - i.min())
    theta_d = 2.0 * math.pi * (1.0 if m_n2 >= gg_n2 else m_n2 / gg_n2)
    driven = math.sqrt(2.0 * m_n2 * theta_d / float(i.min()))
    wheel = float(np.linalg.norm(ext.wheel_n_m_s)) / (n * float(i.max()))
    mag = design.get("magnetics")
    magnet, rods = magnetic_load(mag, i, orbit)
    speed = max(1.0 + abs(rate_rad_s) / n, perigee_rate_factor(orbit.eccentricity), 1.0 + wheel, 1.0 + driven,
                magnet)
    damper, stiff = ext.damper, 0.0
    if isinstance(damper, RateDamper):
        stiff = 2.0 * math.pi * float(np.max(np.asarray(damper.coefficients_n_m_s) / i)) / n / STABILITY_STEP
    elif isinstance(damper, SphericalDamper):
        decay = damper.coefficient_n_m_s * (1.0 / damper.inertia_kg_m2 + 1.0 / float(i.min())) / n
        stiff = SPHERE_ATTEMPTS * decay**SPHERE_EXPONENT
    q0 = abs(float(initial_state(orbit, alpha0, np.zeros(3))[0]))
    theta = min(math.pi, 2.0 * math.acos(min(1.0, q0)) + theta_d)
    kinks = KINK_ATTEMPTS * plates.shape[0] * (2.0 * (speed - 1.0) + 4.0 * theta)
    per_orbit = max(MIN_STEPS_PER_ORBIT, STEPS_PER_ORBIT * (REFERENCE_RTOL / rtol) ** 0.125)
    if isinstance(damper, SphericalDamper):
        attempts = orbits * (per_orbit * speed + stiff + kinks)
    else:
        attempts = orbits * (max(per_orbit * speed, stiff) + kinks)
    attempts *= 1.0 + ROD_ATTEMPTS * rods
    cost = 1.0 + TERM_COST * terms.shape[0] + PLATE_COST * plates.shape[0] + (SPHERE_COST if ext.extra_states else 0.0)
    if mag is not None:
        cost += FIELD_COST + ROD_COST * rods
    return {"work": attempts * cost, "attempts": attempts, "cost_per_attempt": cost, "speed": speed,
            "stiff_per_orbit": stiff, "kinks_per_orbit": kinks, "plates": int(plates.shape[0]),
            "terms": int(terms.shape[0]), "magnetics": mag is not None, "rods": rods}


def check_design_cost(req, settings, orbits: float, moments, orbit, alpha0, design: dict) -> None:
    """Refuse (LimitExceededError, 422) a nonlinear run with a wheel, damper or disturbances whose estimated work
    (design_work, in plain-body step attempts) is over GG_MAX_INTEGRATOR_STEPS."""
    if req.model != "nonlinear" or not design:
        return
    rtol = DEFAULT_RTOL if req.rtol is None else req.rtol
    rate = max(abs(v) for v in req.initial.alpha_dot_rad_s)
    w = design_work(orbits, moments, orbit, rtol, alpha0, rate, design)
    magnetic = f", the field and magnet and {w['rods']} rods" if w["magnetics"] else ""
    if w["work"] > settings.max_integrator_steps:
        raise LimitExceededError(
            f"the simulation needs about {w['work']:.3g} integrator steps' work of the plain rigid body "
            f"({w['attempts']:.3g} step attempts over {orbits:.6g} orbits at rtol {rtol:g}, each "
            f"{w['cost_per_attempt']:.3g} times the plain body's for {w['terms']} disturbance terms and {w['plates']} "
            f"plates{magnetic}; motion up to {w['speed']:.3g} times the orbit rate, {w['kinks_per_orbit']:.3g} "
            f"attempts per orbit at the plates' kinks, {w['stiff_per_orbit']:.3g} for the damper's stiffness); the "
            f"limit is {settings.max_integrator_steps} (GG_MAX_INTEGRATOR_STEPS): shorten the duration, loosen rtol, "
            "or use fewer plates or weaker disturbances",
            field="duration",
        )


def optimize_evaluation_work(problem, settings) -> float:
    """Estimated work of one evaluation's nonlinear settling run of an optimisation (plain-body step attempts; 0
    when its settling time is the linear model's or is not asked for; settling_run_work). Refuses
    (LimitExceededError) a horizon over GG_MAX_ORBITS, samples over GG_MAX_SAMPLES, rates over GG_MAX_RATE_RAD_S,
    and one run's work over GG_MAX_INTEGRATOR_STEPS, as /v1/simulate would."""
    if problem.magnetics is None or not problem.needs_settling:
        return 0.0
    spec = problem.settling
    if spec.horizon_orbits > settings.max_orbits:
        raise LimitExceededError(f"settling.horizon_orbits is {spec.horizon_orbits:g} orbits; the limit is "
                                 f"{settings.max_orbits:g} orbits (GG_MAX_ORBITS)", field="settling.horizon_orbits")
    if spec.samples > settings.max_samples:
        raise LimitExceededError(f"the settling run has {spec.samples} samples (horizon_orbits x samples_per_orbit + "
                                 f"1); the limit is {settings.max_samples} (GG_MAX_SAMPLES)",
                                 field="settling.samples_per_orbit")
    rate = max(abs(v) for v in spec.alpha_dot0_rad_s)
    if rate > settings.max_rate_rad_s:
        raise LimitExceededError(f"|settling.initial_alpha_dot_rad_s| = {rate:g} rad/s exceeds the limit of "
                                 f"{settings.max_rate_rad_s:g} rad/s (GG_MAX_RATE_RAD_S)",
                                 field="settling.initial_alpha_dot_rad_s")
    w = settling_run_work(problem)
    if w["work"] > settings.max_integrator_steps:
        raise LimitExceededError(
            f"each evaluation's settling run needs up to about {w['work']:.3g} integrator steps' work of the plain "
            f"rigid body ({w['attempts']:.3g} step attempts over {spec.horizon_orbits:g} orbits at rtol "
            f"{spec.rtol:g}, each {w['cost_per_attempt']:.3g} times the plain body's, {w['rods']} rods); the limit is "
            f"{settings.max_integrator_steps} (GG_MAX_INTEGRATOR_STEPS): shorten settling.horizon_orbits or loosen "
            "settling.rtol", field="settling")
    return float(w["work"])


def settling_run_work(problem) -> dict:
    """design_work of an optimisation's settling run for the problem's dearest design within its variables'
    bounds: the lightest boom and tip (the smallest moments: the fastest magnet libration, the stiffest damper),
    the largest damper coefficient, wheel momentum and rod volume; {"work": 0.0} when that design has no rigid
    body (those evaluations fail as data) or the problem has no magnetics."""
    from core.body.mass_models import mass_properties
    from core.design import design_magnetics, design_parts
    from core.errors import InputError

    if problem.magnetics is None:
        return {"work": 0.0}
    spec, orbit = problem.settling, problem.orbit
    rate = max(abs(v) for v in spec.alpha_dot0_rad_s)
    low = dict(zip(problem.variables, problem.low, strict=True))
    high = dict(zip(problem.variables, problem.high, strict=True))
    v = problem.values([low.get(n, high.get(n)) for n in problem.variables])
    v["damper_coefficient_n_m_s"] = high.get("damper_coefficient_n_m_s", v["damper_coefficient_n_m_s"])
    if "wheel_momentum_z_n_m_s" in high:
        v["wheel_momentum_z_n_m_s"] = max(abs(low["wheel_momentum_z_n_m_s"]), abs(high["wheel_momentum_z_n_m_s"]))
    mag = design_magnetics(problem.magnetics, high.get("rod_volume_m3"))
    design: dict = {"disturbances": problem.disturbances} if problem.disturbances else {}
    if v["wheel_momentum_z_n_m_s"] != 0.0:
        design["wheel_momentum_n_m_s"] = np.array([0.0, 0.0, v["wheel_momentum_z_n_m_s"]])
    if mag.exerts_torque:
        design["magnetics"] = mag
    try:
        principal = mass_properties(design_parts(problem, v)).principal
    except InputError:
        principal = None
    if principal is None:  # no rigid body at that corner: those designs fail as data, the estimate has no moments
        return {"work": 0.0}
    moments = np.asarray(principal.moments_kg_m2, dtype=float)
    try:
        damped = design | ({"damper": problem.damper.damper(v["damper_coefficient_n_m_s"])} if problem.damper else {})
        w = design_work(spec.horizon_orbits, moments, orbit, spec.rtol, spec.alpha0_rad, rate, damped)
    except InputError:  # a damper the simulator refuses for that body: that evaluation fails as data
        w = design_work(spec.horizon_orbits, moments, orbit, spec.rtol, spec.alpha0_rad, rate, design)
    return w


def check_optimize_work(evaluations: int, per_evaluation: float, settings) -> None:
    """Refuse (LimitExceededError, 422 naming algorithm) an optimisation whose nonlinear settling runs need more
    than GG_MAX_OPTIMIZE_WORK in all: evaluations x optimize_evaluation_work."""
    work = evaluations * per_evaluation
    if work > settings.max_optimize_work:
        most = max(0, int(settings.max_optimize_work / per_evaluation))
        raise LimitExceededError(
            f"the optimisation's settling runs need about {work:.3g} integrator steps' work ({evaluations} evaluations "
            f"of about {per_evaluation:.3g} each); the limit is {settings.max_optimize_work} (GG_MAX_OPTIMIZE_WORK): "
            f"ask for at most about {most} evaluations (population x generations), a shorter settling.horizon_orbits "
            "or a looser settling.rtol", field="algorithm")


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
                      max_steps: int | None = None, plates: int = 0, magnetic: tuple | None = None) -> float:
    """Estimated wall time of one sweep run (s): its step attempts (integrator_steps, never more than
    the step guard max_steps) times the cost of an attempt, which grows with the aerodynamic plates;
    magnetic: (w_m / n, rods) of the runs' fastest magnet and their rods (magnetic_load), which drive more
    attempts and cost more each (FIELD_COST, ROD_COST, ROD_ATTEMPTS; the step guard still caps the attempts)."""
    steps = integrator_steps(orbits, mean_motion_rad_s, rtol, max_rate_rad_s)
    cost = 1.0 + plates / PLATES_PER_ATTEMPT_COST
    if magnetic is not None:
        magnet, rods = magnetic
        steps *= max(1.0, magnet / (1.0 + abs(max_rate_rad_s) / mean_motion_rad_s)) * (1.0 + ROD_ATTEMPTS * rods)
        cost += FIELD_COST + ROD_COST * rods
    if max_steps is not None:
        steps = min(steps, float(max_steps))
    return steps * STEP_ATTEMPT_S * cost


def sweep_chunk_runs(run_s: float, target_s: float, most: int) -> int:
    """Runs per chunk (count) so that a chunk takes about target_s: at least 1, at most most."""
    if not run_s > 0.0 or not math.isfinite(run_s):
        return max(1, int(most)) if run_s == 0.0 else 1
    return int(min(max(1, int(most)), max(1.0, math.floor(target_s / run_s))))


# --- the pointing budget's Monte Carlo ----------------------------------------------------------

LINEAR_NOISE_STEP_COST = 0.3
"""Work of one member's step of one noise source in the linear Monte Carlo (a small matrix product and its
normal draws, vectorised over the members), in plain step attempts: measured ~0.5 us (2,000 members, 1,530
steps, one white source on the rate-damped (100, 200, 250) kg m^2 body: 0.77-1.3 s with two indices)."""
LINEAR_INDEX_STEP_COST = 0.05
"""Work of one index per member and sample (the trapezoidal integral and the interpolations), in plain attempts."""
SINUSOID_ATTEMPTS_PER_CYCLE = 5.0
"""Step attempts per cycle of the fastest noise sinusoid in the nonlinear Monte Carlo (rtol 1e-7: measured ~7)."""


def monte_carlo_work(runs: int, samples: int, indices: int, noises: int, model: str, per_member: dict | None = None,
                     fastest_over_n: float = 0.0, orbits: float = 1.0) -> float:
    """Estimated work of a Monte Carlo of the budget (plain-body step attempts).

    linear: runs x samples x (LINEAR_NOISE_STEP_COST per noise source + LINEAR_INDEX_STEP_COST per index);
    nonlinear: runs x (design_work of one member (per_member), with at least SINUSOID_ATTEMPTS_PER_CYCLE
    attempts per cycle of the fastest sinusoid, fastest_over_n cycles per orbit, times its cost per attempt),
    plus the same index work.
    """
    index_work = runs * samples * LINEAR_INDEX_STEP_COST * indices
    if model == "linear":
        return runs * samples * LINEAR_NOISE_STEP_COST * noises + index_work
    w = per_member or {"attempts": 0.0, "cost_per_attempt": 1.0}
    attempts = max(w["attempts"], SINUSOID_ATTEMPTS_PER_CYCLE * fastest_over_n * orbits)
    return runs * attempts * w["cost_per_attempt"] + index_work


def check_monte_carlo_work(work: float, settings, runs: int, model: str) -> None:
    """Refuse (LimitExceededError, 422 naming statistics.monte_carlo.runs) a Monte Carlo whose work is over
    GG_MAX_MONTE_CARLO_WORK."""
    if work > settings.max_monte_carlo_work:
        fewer = max(1, int(runs * settings.max_monte_carlo_work / work))
        raise LimitExceededError(
            f"the Monte Carlo needs about {work:.3g} integrator steps' work ({runs} {model} members); the limit is "
            f"{settings.max_monte_carlo_work} (GG_MAX_MONTE_CARLO_WORK): ask for at most about {fewer} runs, "
            "longer windows or the linear model", field="statistics.monte_carlo.runs")


MONTE_CARLO_ENSEMBLE_BYTES = 256 * 2**20
"""Most memory the ensemble interpretation's samples may take (bytes): every member's |index| per axis and the
line of sight at each of core.pointing.monte_carlo.INSTANTS instants, float32, for every index."""


def check_monte_carlo_memory(runs: int, indices: int, interpretation: str, instants: int) -> None:
    """Refuse (LimitExceededError) an ensemble-interpretation Monte Carlo whose samples exceed
    MONTE_CARLO_ENSEMBLE_BYTES: it keeps runs x instants x 4 x indices float32 values."""
    if interpretation != "ensemble":
        return
    need = runs * instants * 4 * indices * 4
    if need > MONTE_CARLO_ENSEMBLE_BYTES:
        most = MONTE_CARLO_ENSEMBLE_BYTES // (instants * 4 * indices * 4)
        raise LimitExceededError(
            f"the ensemble interpretation keeps every member at {instants} instants: {runs} runs and {indices} "
            f"indices need {need / 2**20:.0f} MiB; the limit is {MONTE_CARLO_ENSEMBLE_BYTES / 2**20:.0f} MiB: ask "
            f"for at most {most} runs", field="statistics.monte_carlo.runs")


def check_monte_carlo_samples(samples: int, step_s: float, settings) -> None:
    """Refuse (LimitExceededError) a Monte Carlo whose members' histories need more than GG_MAX_SAMPLES samples
    (the longest window and separation beside an orbit, at the step the shortest window and the modes need)."""
    if samples > settings.max_samples:
        raise LimitExceededError(
            f"each Monte Carlo member's history needs {samples} samples ({samples * step_s:.6g} s at {step_s:.3g} s); "
            f"the limit is {settings.max_samples} (GG_MAX_SAMPLES): use shorter windows and separations",
            field="statistics.monte_carlo")
