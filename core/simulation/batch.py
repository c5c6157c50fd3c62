"""Many nonlinear simulations at once, spread over the machine's cores.

Each run is the compiled integration of core.simulation.nonlinear (numba, nogil), so a pool of threads
runs them truly in parallel without numba's parallel threading layers (whose workqueue layer
aborts on concurrent use from several threads, as a web server's thread pool would do) and
without pickling work to processes. Runs are handed out one at a time, so long and short runs
balance across workers. Results come back in input order.
"""

import os
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from core._validate import positive_float
from core.errors import InputError
from core.orbit import Orbit
from core.simulation.inputs import DEFAULT_RTOL
from core.simulation.nonlinear import (
    BOUND_RAD,
    MAX_STEPS,
    PreparedRun,
    SimulationMetrics,
    finish_history,
    finish_metrics,
    prepare_run,
    run_kernel,
)
from core.simulation.results import TimeHistory


def available_workers() -> int:
    """Number of CPUs this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


@dataclass(frozen=True)
class BatchMetrics:
    """Per-run summaries of a metrics-only batch, index i is run i.

    Attributes
    ----------
    success : (R,) bool  The integrator reached the last sample time.
    status : (R,) int  0 finished, -1 integrator failure.
    message : list of str
    max_abs_alpha_rad : (R, 3)  Largest |alpha_x|, |alpha_y|, |alpha_z| (rad).
    max_rotation_rad : (R,)  Largest rotation angle from LVLH (rad).
    bounded : (R,) bool  Finished and max_rotation_rad <= bound_rad.
    jacobi_relative_drift : (R,)  NaN where there is no Jacobi integral (eccentric, torque none).
    nfev, steps, rejected_steps : (R,) int  Integrator counters.
    """

    success: np.ndarray
    status: np.ndarray
    message: list
    max_abs_alpha_rad: np.ndarray
    max_rotation_rad: np.ndarray
    bounded: np.ndarray
    jacobi_relative_drift: np.ndarray
    nfev: np.ndarray
    steps: np.ndarray
    rejected_steps: np.ndarray

    def __len__(self):
        return self.success.size


def _per_run(value, name, runs):
    """Broadcast a (3,) or (R, 3) input to (R, 3)."""
    a = np.asarray(value, dtype=float)
    if a.shape == (3,):
        return np.broadcast_to(a, (runs, 3))
    if a.ndim == 2 and a.shape[1] == 3 and a.shape[0] == runs:
        return a
    raise InputError(f"{name} must have shape (3,) or ({runs}, 3), found shape {a.shape}")


def _run_count(moments, orbit, alpha0, alpha_dot0):
    counts = {np.shape(v)[0] for v in (moments, alpha0, alpha_dot0) if np.ndim(v) == 2}
    if not isinstance(orbit, Orbit):
        try:
            counts.add(len(orbit))
        except TypeError:
            raise InputError(f"orbit must be an Orbit or a sequence of Orbits, found {type(orbit).__name__}") from None
    if len(counts) > 1:
        raise InputError(f"batch inputs disagree on the number of runs: found {sorted(counts)}")
    runs = counts.pop() if counts else 1
    if runs < 1:
        raise InputError("a batch needs at least one run, found 0")
    return runs


def simulate_batch(moments: npt.ArrayLike, orbit: Orbit | Sequence[Orbit], alpha0: npt.ArrayLike,
                   alpha_dot0: npt.ArrayLike, t_s: npt.ArrayLike, torque: str = "gravity_gradient",
                   rtol: float = DEFAULT_RTOL, max_steps: int = MAX_STEPS, metrics_only: bool = False,
                   bound_rad: float = BOUND_RAD, workers: int | None = None,
                   wheel_momentum_n_m_s: npt.ArrayLike | None = None, damper: Any = None,
                   disturbances: Sequence[Any] = (), magnetics: Any = None) -> list[TimeHistory] | BatchMetrics:
    """Run R nonlinear simulations (compiled DOP853) in parallel; inputs vary per run.

    Parameters
    ----------
    moments : (3,) or (R, 3) array  Principal moments Ix, Iy, Iz (kg m^2).
    orbit : Orbit or sequence of R Orbits  Circular or eccentric.
    alpha0 : (3,) or (R, 3) array  Initial 1-2-3 angles relative to LVLH (rad).
    alpha_dot0 : (3,) or (R, 3) array  Their rates (rad/s).
    t_s : (N,) array  Sample times from 0 (s), shared by all runs.
    torque : str  ``gravity_gradient`` or ``none``.
    rtol : float  Tolerance, as core.simulation.nonlinear.simulate_nonlinear.
    max_steps : int  Step guard per run.
    metrics_only : bool  Keep no histories; return BatchMetrics.
    bound_rad : float  Rotation from LVLH (rad) above which a run is not ``bounded``.
    workers : int or None  Threads to use; default the CPUs available to the process.
    wheel_momentum_n_m_s, damper, disturbances : as core.simulation.nonlinear.simulate_nonlinear, the same
        for every run (body-axis wheel (N m s), a core.gyrostat.model damper, core.disturbances.models models).
    magnetics : core.magnetics.Magnetics or None  Field, magnet and rods, the same for every run
        (core.simulation.nonlinear.simulate_nonlinear); metrics_only settles from LVLH, as the kernel measures it.

    Returns
    -------
    list of TimeHistory (one per run, as core.simulation.nonlinear.simulate_nonlinear returns), or BatchMetrics.

    Raises
    ------
    InputError  naming the run whose inputs are invalid, before anything is integrated.
    """
    runs = _run_count(moments, orbit, alpha0, alpha_dot0)
    bound_rad = positive_float(bound_rad, "bound_rad")
    m, a0, ad0 = (_per_run(v, name, runs) for v, name in
                  ((moments, "moments"), (alpha0, "alpha0"), (alpha_dot0, "alpha_dot0")))
    orbits = [orbit] * runs if isinstance(orbit, Orbit) else list(orbit)
    preps = []
    for i in range(runs):
        try:
            preps.append(prepare_run(m[i], orbits[i], a0[i], ad0[i], t_s, torque, rtol, max_steps,
                                     wheel_momentum_n_m_s, damper, disturbances, magnetics=magnetics))
        except InputError as exc:
            raise type(exc)(f"run {i}: {exc}") from None
    if workers is None:
        workers = available_workers()
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise InputError(f"workers must be a positive integer, found {workers!r}")

    def one(prep: PreparedRun) -> TimeHistory | SimulationMetrics:
        run = run_kernel(prep.params, prep.y0, prep.t * prep.orbit.mean_motion_rad_s, prep.rtol, prep.max_steps,
                         not metrics_only, prep.ext)
        return finish_metrics(prep, run, bound_rad) if metrics_only else finish_history(prep, run)

    workers = min(int(workers), runs)
    results: list[Any]
    if workers == 1:
        results = [one(p) for p in preps]
    else:
        with ThreadPoolExecutor(max_workers=workers) as pool:
            results = list(pool.map(one, preps))
    return _collect_metrics(results) if metrics_only else results


def _collect_metrics(results):
    drift = [np.nan if r.jacobi_relative_drift is None else r.jacobi_relative_drift for r in results]
    return BatchMetrics(
        success=np.array([r.success for r in results], dtype=bool),
        status=np.array([r.status for r in results], dtype=int),
        message=[r.message for r in results],
        max_abs_alpha_rad=np.array([r.max_abs_alpha_rad for r in results]).reshape(-1, 3),
        max_rotation_rad=np.array([r.max_rotation_rad for r in results], dtype=float),
        bounded=np.array([r.bounded for r in results], dtype=bool),
        jacobi_relative_drift=np.array(drift, dtype=float),
        nfev=np.array([r.diagnostics["nfev"] for r in results], dtype=int),
        steps=np.array([r.diagnostics["steps"] for r in results], dtype=int),
        rejected_steps=np.array([r.diagnostics["rejected_steps"] for r in results], dtype=int),
    )
