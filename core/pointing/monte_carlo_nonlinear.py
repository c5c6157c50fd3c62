"""Monte Carlo of a pointing budget through the nonlinear simulator (core.simulation.nonlinear, compiled DOP853).

Member m draws from core.pointing.ensemble.member_generator(seed, m): every source's amplitude factor,
then each noise source's spectral representation (sinusoids with random phases matching its PSD; the
simulator has no noise input). It starts from the linear model's steady state of that member's torques
at t = 0 (each harmonic and sinusoid through the frequency response), so only the nonlinear correction
has to settle, and is integrated over the same grid as the linear Monte Carlo
(core.pointing.monte_carlo): its 1-2-3 angles are e(t). The members run on a pool of threads (the
compiled integrator releases the GIL), as core.simulation.batch runs its batches. A member whose integration
stops is left out of the statistics and counted (failed_runs). The mixed instants come from the
generator seeded with the seed alone.
"""

import math
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np
import numpy.typing as npt

from core.errors import InputError
from core.orbit import Orbit
from core.pointing.budget import harmonic_response
from core.pointing.ensemble import HIGH_BAND_OVER_N, LOW_BAND_OVER_N, SINUSOIDS, member_disturbances, member_generator
from core.pointing.indices import IndexSpec
from core.pointing.monte_carlo import (
    CHUNK,
    INSTANTS,
    MonteCarloResult,
    Statistics,
    check_request,
    grid,
    unbounded_noise,
)
from core.pointing.sources import RandomBodyTorque, unscaled
from core.simulation.batch import available_workers
from core.simulation.nonlinear import MAX_STEPS, finish_history, prepare_run, run_kernel

RTOL = 1e-7
"""The simulator's tolerance for the members (dimensionless): angles to ~1e-7 of their size, far inside the
statistics' sampling error."""
WINDOW_BAND = 4.0
"""The noise band reaches WINDOW_BAND times 2 pi over the shortest window (rad/s), where RPE lives."""


def noise_band(plant: Any, indices: Sequence[IndexSpec]) -> tuple[float, float]:
    """(w_lo, w_hi) (rad/s) of the sinusoids: the default span in n, widened to the slowest and fastest modes
    and to the shortest window."""
    n = plant.mean_motion_rad_s
    rates = [float(r) for _, lam, _ in plant.modes for r in np.abs(np.atleast_1d(lam)) if r > 0.0]
    lo = min([LOW_BAND_OVER_N * n] + [0.2 * r for r in rates])
    hi = max([HIGH_BAND_OVER_N * n] + [5.0 * r for r in rates]
             + [WINDOW_BAND * 2.0 * math.pi / ix.window_s for ix in indices if ix.window_s])
    return lo, hi


def steady_start(plant: Any, models: Sequence[Any], orbit: Orbit) -> tuple[np.ndarray, np.ndarray]:
    """(alpha0, alpha_dot0) (rad, rad/s) of the linear steady response to the models' torques at t = 0."""
    n = plant.mean_motion_rad_s
    alpha, rate = np.zeros(3), np.zeros(3)
    for d in models:
        for k, (c, s) in d.harmonics(orbit).items():
            ac, as_ = harmonic_response(plant, k, np.asarray(c, dtype=float), np.asarray(s, dtype=float))
            alpha += ac
            rate += k * n * as_
    return alpha, rate


def monte_carlo_nonlinear(plant: Any, moments: npt.ArrayLike, orbit: Orbit, models: Sequence[Any],
                          indices: Sequence[IndexSpec], probability: float,
                          interpretation: str, runs: int, seed: int, line_of_sight: npt.ArrayLike | None = None,
                          confidence: float = 0.95, wheel_momentum_n_m_s: npt.ArrayLike | None = None,
                          damper: Any = None, max_steps: int = MAX_STEPS, max_wall_s: float | None = None,
                          workers: int | None = None, sinusoids: int = SINUSOIDS,
                          axes_dcm: npt.ArrayLike | None = None) -> MonteCarloResult:
    """The nonlinear model's Monte Carlo (see the module docstring).

    plant : the budget's LinearPlant (its modes set the grid and the noise band; its frequency response the
        start).  moments : principal moments (kg m^2).  orbit : circular.  models : the disturbance models
        (core.pointing.sources: scaled or not, RandomBodyTorque noise), principal axes.
    max_steps, max_wall_s : each member's step guard and wall-clock budget (s).
    axes_dcm : (3, 3) or None  The reported axes: e = axes_dcm @ alpha (structure axes: D^T, small angles).
    """
    indices = tuple(indices)
    check_request(indices, probability, interpretation, runs, confidence)
    if not isinstance(orbit, Orbit) or not orbit.is_circular:
        raise InputError("the nonlinear Monte Carlo is for circular orbits: expected eccentricity 0, found "
                         f"{getattr(orbit, 'eccentricity', orbit)!r}")
    bad = unbounded_noise(plant, models)
    if bad is not None:
        return MonteCarloResult(int(runs), int(seed), "nonlinear", interpretation, float(probability),
                                float(confidence), math.nan, math.nan, False, (), bad[2], bad[0], bad[1])
    noises = [unscaled(d) for d in models if isinstance(unscaled(d), RandomBodyTorque)]
    u = None if line_of_sight is None else np.asarray(line_of_sight, dtype=float)
    rng, t, lead, period, instants = grid(plant, indices, noises, seed)
    mixed_s = lead + rng.uniform(0.0, period, runs)
    band = noise_band(plant, indices)
    n = orbit.mean_motion_rad_s
    tau = t * n

    def member(m: int) -> np.ndarray | None:
        dist, _ = member_disturbances(models, member_generator(seed, m), n, band, sinusoids)
        alpha0, rate0 = steady_start(plant, dist, orbit)
        prep = prepare_run(moments, orbit, alpha0, rate0, t, "gravity_gradient", RTOL, max_steps,
                           wheel_momentum_n_m_s, damper, dist, max_wall_s)
        run = run_kernel(prep.params, prep.y0, tau, prep.rtol, prep.max_steps, True, prep.ext,
                         deadline=prep.deadline())
        hist = finish_history(prep, run)
        return np.asarray(hist.alpha_rad) if hist.success else None

    stats = Statistics(indices, runs, INSTANTS, interpretation)
    keep = np.zeros(runs, dtype=bool)
    workers = max(1, min(int(workers or available_workers()), runs))
    with ThreadPoolExecutor(max_workers=workers) as pool:
        for start in range(0, runs, CHUNK):
            stop = min(runs, start + CHUNK)
            hist = list(pool.map(member, range(start, stop)))
            ok = np.array([h is not None for h in hist])
            e = np.stack([h if h is not None else np.zeros((t.size, 3)) for h in hist])
            keep[start:stop] = ok
            if axes_dcm is not None:
                e = e @ np.asarray(axes_dcm, dtype=float).T
            stats.add(start, e, t, instants, mixed_s[start:stop], u, probability)
    failed = int(runs - keep.sum())
    method = (f"nonlinear model: core.simulation.nonlinear (compiled DOP853, rtol {RTOL:g}) from each member's linear "
              f"steady state; noise as {sinusoids} random-phase sinusoids per source matching its PSD over "
              f"{band[0]:.3g} to {band[1]:.3g} rad/s (spectral representation)")
    if keep.sum() < 2:
        return MonteCarloResult(int(runs), int(seed), "nonlinear", interpretation, float(probability),
                                float(confidence), float(t[1] - t[0]), float(t[-1]), False, (),
                                f"{failed} of {runs} members' integrations stopped: no statistics",
                                method=method, failed_runs=failed)
    return MonteCarloResult(
        int(runs), int(seed), "nonlinear", interpretation, float(probability), float(confidence), float(t[1] - t[0]),
        float(t[-1]), True, stats.reduce(probability, confidence, keep, u is not None),
        method=method, failed_runs=failed)
