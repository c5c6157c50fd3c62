"""Monte Carlo of a pointing budget through the nonlinear simulator (core.simulation.nonlinear, compiled DOP853).

Member m draws from core.pointing.ensemble.member_generator(seed, m): every source's amplitude factor,
then each noise source's spectral representation (sinusoids with random phases matching its PSD; the
simulator has no noise input). It starts from the linear model's steady state of that member's torques
at t = 0 (each harmonic and sinusoid through the frequency response), so only the nonlinear correction
has to settle, and is integrated over the same grid as the linear Monte Carlo
(core.pointing.monte_carlo): its 1-2-3 angles are e(t). The mixed instants come from the generator seeded
with the seed alone.

The members are independent: :func:`member_samples` integrates members start .. stop - 1 of a
:class:`NonlinearEnsemble` (the whole request, picklable) and returns each one's index samples, computed
member by member, so any cut of the members into calls, run anywhere (threads here, the service's process
pool or Dask cluster), gives the same bytes. The caller's evaluator (default: a pool of threads, the
compiled integrator releases the GIL) hands every member's samples back; the statistics are reduced here. A
member whose integration stops is left out of the statistics and counted (failed_runs).
"""

import math
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from core.errors import InputError
from core.orbit import Orbit
from core.pointing.budget import harmonic_response
from core.pointing.ensemble import HIGH_BAND_OVER_N, LOW_BAND_OVER_N, SINUSOIDS, member_disturbances, member_generator
from core.pointing.indices import IndexSpec
from core.pointing.monte_carlo import (
    INSTANTS,
    MonteCarloResult,
    Statistics,
    check_request,
    grid,
    unbounded_noise,
)
from core.pointing.sources import RandomBodyTorque, unscaled
from core.simulation.batch import available_workers
from core.simulation.nonlinear import MAX_STEPS, finish_history, prepare_run, run_kernel, stopped_by_wall_budget

RTOL = 1e-7
"""The simulator's tolerance for the members (dimensionless): angles to ~1e-7 of their size, far inside the
statistics' sampling error."""
WINDOW_BAND = 4.0
"""The noise band reaches WINDOW_BAND times 2 pi over the shortest window (rad/s), where RPE lives."""
MEMBER_DONE, MEMBER_STOPPED, MEMBER_OUT_OF_TIME = 0, 1, 2
"""A member's status: integrated; its integration stopped (step guard, step-size collapse: left out and
counted); not finished by the caller's deadline (the caller answers that the work ran out of time)."""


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


@dataclass(frozen=True)
class NonlinearEnsemble:
    """Everything a member's integration and index samples depend on (picklable: a pool process or a Dask
    worker gets it whole and needs nothing else). Units as in :func:`monte_carlo_nonlinear`."""

    plant: Any
    moments: np.ndarray
    orbit: Orbit
    models: tuple
    indices: tuple
    probability: float
    interpretation: str
    runs: int
    seed: int
    line_of_sight: np.ndarray | None
    wheel_momentum_n_m_s: Any
    damper: Any
    max_steps: int
    sinusoids: int
    axes_dcm: np.ndarray | None

    @property
    def band(self) -> tuple[float, float]:
        """The noise sinusoids' band (rad/s), :func:`noise_band`."""
        return noise_band(self.plant, self.indices)

    def history_grid(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t, instants, mixed instants) (s): the members' grid, the orbit's instants and every member's mixed
        instant, drawn from the generator seeded with the seed alone (core.pointing.monte_carlo.grid)."""
        noises = [unscaled(d) for d in self.models if isinstance(unscaled(d), RandomBodyTorque)]
        rng, t, lead, period, instants = grid(self.plant, self.indices, noises, self.seed)
        return t, instants, lead + rng.uniform(0.0, period, self.runs)


def member_history(ens: NonlinearEnsemble, member: int, t: np.ndarray,
                   max_wall_s: float | None = None) -> tuple[np.ndarray | None, int]:
    """(alpha (len(t), 3) (rad) in the reported axes or None, status) of one member: its disturbances drawn
    from (seed, member) (core.pointing.ensemble), integrated from its linear steady state."""
    n = ens.orbit.mean_motion_rad_s
    dist, _ = member_disturbances(ens.models, member_generator(ens.seed, member), n, ens.band, ens.sinusoids)
    alpha0, rate0 = steady_start(ens.plant, dist, ens.orbit)
    prep = prepare_run(ens.moments, ens.orbit, alpha0, rate0, t, "gravity_gradient", RTOL, ens.max_steps,
                       ens.wheel_momentum_n_m_s, ens.damper, dist, max_wall_s)
    run = run_kernel(prep.params, prep.y0, t * n, prep.rtol, prep.max_steps, True, prep.ext, deadline=prep.deadline())
    hist = finish_history(prep, run)
    if not hist.success:
        return None, MEMBER_OUT_OF_TIME if stopped_by_wall_budget(hist.diagnostics) else MEMBER_STOPPED
    alpha = np.asarray(hist.alpha_rad)
    return (alpha if ens.axes_dcm is None else alpha @ ens.axes_dcm.T), MEMBER_DONE


def member_samples(ens: NonlinearEnsemble, start: int, stop: int,
                   deadline_unix_s: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(samples, status) of the members start .. stop - 1: their |index| samples, as
    core.pointing.monte_carlo.Statistics keeps them (index, member, ...) (rad; zeros where a member has none),
    and each member's status (MEMBER_DONE, MEMBER_STOPPED, MEMBER_OUT_OF_TIME).

    Each member is integrated and sampled on its own, from (seed, member) alone, so the numbers do not depend
    on how the members are cut into calls nor on where a call runs. deadline_unix_s : a time.time() reading (s)
    after which no member starts and a running one stops (MEMBER_OUT_OF_TIME); None: no deadline.
    """
    if not 0 <= start < stop <= ens.runs:
        raise InputError(f"members must lie in 0 .. {ens.runs} with start < stop, found {start!r} .. {stop!r}")
    t, instants, mixed_s = ens.history_grid()
    stats = Statistics(ens.indices, stop - start, INSTANTS, ens.interpretation)
    stats.samples[...] = 0.0
    status = np.zeros(stop - start, dtype=np.int8)
    for j, m in enumerate(range(start, stop)):
        wall = None if deadline_unix_s is None else deadline_unix_s - time.time()
        if wall is not None and wall <= 0.0:
            status[j:] = MEMBER_OUT_OF_TIME
            break
        e, status[j] = member_history(ens, m, t, wall)
        if e is not None:
            stats.add(j, e[None], t, instants, mixed_s[m:m + 1], ens.line_of_sight, ens.probability)
    return stats.samples, status


MemberEvaluator = Callable[[NonlinearEnsemble], Iterable[tuple[int, np.ndarray, np.ndarray]]]
"""Runs the members of an ensemble somewhere: (start, samples, status) of :func:`member_samples` for every
member exactly once, in any cut and any order."""


def thread_members(workers: int | None = None) -> MemberEvaluator:
    """The members one at a time on a pool of threads (the compiled integrator releases the GIL), as
    core.simulation.batch runs its batches."""

    def evaluate(ens: NonlinearEnsemble) -> list[tuple[int, np.ndarray, np.ndarray]]:
        count = max(1, min(int(workers or available_workers()), ens.runs))
        with ThreadPoolExecutor(max_workers=count) as pool:
            return [(m, *r) for m, r in zip(range(ens.runs), pool.map(lambda m: member_samples(ens, m, m + 1),
                                                                      range(ens.runs)), strict=True)]

    return evaluate


def monte_carlo_nonlinear(plant: Any, moments: npt.ArrayLike, orbit: Orbit, models: Sequence[Any],
                          indices: Sequence[IndexSpec], probability: float,
                          interpretation: str, runs: int, seed: int, line_of_sight: npt.ArrayLike | None = None,
                          confidence: float = 0.95, wheel_momentum_n_m_s: npt.ArrayLike | None = None,
                          damper: Any = None, max_steps: int = MAX_STEPS, workers: int | None = None,
                          sinusoids: int = SINUSOIDS, axes_dcm: npt.ArrayLike | None = None,
                          evaluate: MemberEvaluator | None = None) -> MonteCarloResult:
    """The nonlinear model's Monte Carlo (see the module docstring).

    plant : the budget's LinearPlant (its modes set the grid and the noise band; its frequency response the
        start).  moments : principal moments (kg m^2).  orbit : circular.  models : the disturbance models
        (core.pointing.sources: scaled or not, RandomBodyTorque noise), principal axes.
    max_steps : each member's step guard.
    axes_dcm : (3, 3) or None  The reported axes: e = axes_dcm @ alpha (structure axes: D^T, small angles).
    evaluate : where the members run (:data:`MemberEvaluator`); default :func:`thread_members` (workers).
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
    ens = NonlinearEnsemble(
        plant, np.asarray(moments, dtype=float), orbit, tuple(models), indices, float(probability), interpretation,
        int(runs), int(seed), None if line_of_sight is None else np.asarray(line_of_sight, dtype=float),
        wheel_momentum_n_m_s, damper, int(max_steps), int(sinusoids),
        None if axes_dcm is None else np.asarray(axes_dcm, dtype=float))
    stats = Statistics(indices, runs, INSTANTS, interpretation)
    status = np.full(runs, -1, dtype=np.int8)
    for start, samples, st in (evaluate or thread_members(workers))(ens):
        stop = start + st.size
        if np.any(status[start:stop] != -1):
            raise RuntimeError(f"members {start} .. {stop - 1} were evaluated twice")
        stats.samples[:, start:stop] = samples
        status[start:stop] = st
    if np.any(status == -1):
        raise RuntimeError(f"{int(np.sum(status == -1))} of {runs} members were not evaluated")
    keep = status == MEMBER_DONE
    failed = int(runs - keep.sum())
    t = ens.history_grid()[0]
    band = ens.band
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
        float(t[-1]), True, stats.reduce(probability, confidence, keep, ens.line_of_sight is not None),
        method=method, failed_runs=failed)
