"""Nonlinear attitude simulation with the compiled DOP853 integrator: the service's one simulator.

Public: :func:`simulate_nonlinear` (a time history) and :func:`simulate_metrics` (only the
summary, no samples kept). core.batch and core.sweep run many of them through the internals
:func:`prepare_run`, :func:`run_kernel`, :func:`finish_history` and :func:`finish_metrics`.

Circular and Keplerian eccentric orbits. The dynamics (core.integrators.kernels) are integrated
in tau = n t units with w = omega / n (n the mean motion), so rtol = atol means the same for
attitude and rate. Angles are relative to the LVLH frame that follows the true position and
velocity: it turns at nu'(t) about the orbit normal, and the GG torque uses the true distance.

Integrator trouble (step-size collapse, max_steps exceeded, non-finite state) is returned as
data: success False, status -1, a message, and the samples reached so far. Bad inputs raise
InputError (or a subclass) as elsewhere in the core.
"""

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from ._types import FloatArray
from ._validate import finite_float, positive_float
from .errors import InputError
from .frames import EULER_SINGULARITY_TOL
from .inertia import principal_moments
from .integrators import kernels
from .integrators.kernels import (
    M_J0,
    M_MAX_AX,
    M_MAX_AZ,
    M_MAX_DJ,
    M_MAX_J,
    M_MAX_ROT,
    N_PARAMS,
    P_E,
    P_GG,
    P_IX,
    P_IZ,
    P_KX,
    P_KY,
    P_KZ,
    P_SQRT1ME2,
    history_columns,
    new_metrics,
)
from .orbit import Orbit
from .results import TimeHistory
from .simulation_inputs import (
    DEFAULT_RTOL,
    check_times,
    check_torque,
    initial_state,
    integration_params,
    jacobi_relative_drift,
    relative_drift,
)

__all__ = [
    "BOUND_RAD", "MAX_STEPS", "METHOD", "RTOL_MAX", "RTOL_MIN", "SimulationMetrics", "check_max_steps", "check_rtol",
    "simulate_metrics", "simulate_nonlinear", "warm_up",
]


MAX_STEPS = 1_000_000
"""Guard on step attempts (accepted + rejected) per run. The default tolerance needs ~40 steps
per orbit, so this is ~25,000 orbits, and at ~1.3 us per step it bounds a run to 1-2 s."""

RTOL_MIN = 1e-14
"""Tightest tolerance accepted (~45 eps, the web schema's floor too). DOP853 still behaves
there (100 orbits of a 40 deg pitch libration: ~6,900 steps, no collapse); much below it the
error estimate is rounding noise."""
RTOL_MAX = 1e-3
"""Loosest tolerance accepted; beyond it the history is not worth computing."""

BOUND_RAD = 0.5 * math.pi
"""Metrics mode: a run counts as bounded if it finished and never turned further than this
from LVLH (rotation angle 2 acos |q0|)."""

METHOD = "DOP853 (compiled, numba), 7th-order dense output"

_MESSAGES = {
    kernels.STATUS_DONE: "finished: reached the last sample time",
    kernels.STATUS_MAX_STEPS: "stopped: max_steps = {max_steps} step attempts reached at t = {t:.6g} s; "
    "raise rtol or shorten the run",
    kernels.STATUS_STEP_COLLAPSE: "stopped: the step size collapsed (below 10 ulp of tau) at t = {t:.6g} s",
    kernels.STATUS_NON_FINITE: "stopped: the state or its derivative became non-finite at t = {t:.6g} s",
}


def check_rtol(rtol: float) -> float:
    """Validate the integration tolerance (relative, and absolute in tau units)."""
    r = finite_float(rtol, "rtol")
    if not RTOL_MIN <= r <= RTOL_MAX:
        raise InputError(f"rtol must be in [{RTOL_MIN:.3g}, {RTOL_MAX:g}], found {r:g}")
    return r


def check_max_steps(max_steps: int) -> int:
    """Validate the step guard: a positive integer."""
    if isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer)) or max_steps < 1:
        raise InputError(f"max_steps must be a positive integer, found {max_steps!r}")
    return int(max_steps)


@dataclass(frozen=True)
class KernelRun:
    """Raw outcome of one compiled integration (tau units)."""

    status: int
    samples: int
    nfev: int
    steps: int
    rejected: int
    norm_defect: float
    tau_reached: float
    y: np.ndarray | None
    metrics: np.ndarray | None


def run_kernel(params: FloatArray, y0: FloatArray, tau: FloatArray, rtol: float, max_steps: int,
               store: bool) -> KernelRun:
    """Call the compiled integrator; store=True keeps the states (N, len(y0)), else metrics."""
    params = np.ascontiguousarray(params, dtype=float)
    y0 = np.ascontiguousarray(y0, dtype=float)
    tau = np.ascontiguousarray(tau, dtype=float)
    y_out = np.empty((tau.size if store else 1, y0.size))
    metrics = new_metrics()
    status, k, nfev, steps, rej, defect, tau_end = kernels.integrate(
        params, y0, tau, float(rtol), float(rtol), int(max_steps), bool(store), y_out, metrics
    )
    return KernelRun(int(status), int(k), int(nfev), int(steps), int(rej), float(defect), float(tau_end),
                     y_out[:k] if store else None, None if store else metrics)


def _outcome(run: KernelRun, n: float, max_steps: int) -> tuple[bool, int, str]:
    ok = run.status == kernels.STATUS_DONE
    message = _MESSAGES[run.status].format(max_steps=max_steps, t=run.tau_reached / n)
    return ok, (0 if ok else -1), message


def _diagnostics(run: KernelRun, rtol: float, orbit: Orbit) -> dict[str, Any]:
    return {
        "method": METHOD, "rtol": rtol, "atol": rtol, "nfev": run.nfev, "steps": run.steps,
        "rejected_steps": run.rejected, "samples_reached": run.samples,
        "quaternion_projection_max": run.norm_defect, "eccentricity": float(orbit.eccentricity),
        "integrator_status": run.status,
    }


@dataclass(frozen=True)
class PreparedRun:
    """One run's validated inputs and what the compiled integrator needs (see prepare_run)."""

    moments: np.ndarray
    orbit: Orbit
    torque: str
    t: np.ndarray
    params: np.ndarray
    y0: np.ndarray
    rtol: float
    max_steps: int


def prepare_run(moments: npt.ArrayLike, orbit: Orbit, alpha0: npt.ArrayLike, alpha_dot0: npt.ArrayLike,
                t_s: npt.ArrayLike, torque: str, rtol: float, max_steps: int) -> PreparedRun:
    """Validate one run's inputs and build what the compiled integrator needs (raises InputError)."""
    m = principal_moments(moments)
    check_torque(torque)
    if not isinstance(orbit, Orbit):
        raise InputError(f"orbit must be a core.orbit.Orbit, found {type(orbit).__name__}")
    t = check_times(t_s)
    return PreparedRun(m, orbit, torque, t, integration_params(m, orbit, torque),
                       initial_state(orbit, alpha0, alpha_dot0), check_rtol(rtol), check_max_steps(max_steps))


def finish_history(prep: PreparedRun, run: KernelRun) -> TimeHistory:
    """TimeHistory of a stored kernel run; columns built by the compiled history_columns."""
    orbit = prep.orbit
    n = orbit.mean_motion_rad_s
    ok, status, message = _outcome(run, n, prep.max_steps)
    k = run.samples
    t = prep.t[:k]
    q = np.empty((k, 4))
    alpha, alpha_dot, omega, tq = (np.empty((k, 3)) for _ in range(4))
    conserved = orbit.is_circular and prep.torque == "gravity_gradient"
    jac = np.empty(k) if conserved else np.empty(1)
    singular, norm_error = history_columns(
        run.y, t * n, prep.params, np.ascontiguousarray(prep.moments, dtype=float), n, orbit.mu_m3_s2,
        orbit.semi_major_axis_m, EULER_SINGULARITY_TOL, q, alpha, alpha_dot, omega, tq, jac,
    )
    diagnostics = _diagnostics(run, prep.rtol, orbit)
    diagnostics["jacobi_relative_drift"] = jacobi_relative_drift(jac) if conserved else None
    diagnostics["euler_singular_samples"] = int(singular)
    diagnostics["quaternion_norm_error"] = float(norm_error)
    return TimeHistory(
        success=ok, status=status, message=message, model="nonlinear", torque=prep.torque,
        time_s=t, alpha_rad=alpha, alpha_dot_rad_s=alpha_dot, omega_rad_s=omega, torque_n_m=tq,
        jacobi_j=jac if conserved else None, quaternion=q, diagnostics=diagnostics,
    )


def simulate_nonlinear(moments: npt.ArrayLike, orbit: Orbit, alpha0: npt.ArrayLike, alpha_dot0: npt.ArrayLike,
                       t_s: npt.ArrayLike, torque: str = "gravity_gradient", rtol: float = DEFAULT_RTOL,
                       max_steps: int = MAX_STEPS) -> TimeHistory:
    """Nonlinear time history (the service's model) with the compiled DOP853, circular or eccentric orbit.

    The one public entry point for "a nonlinear history": the web layer, core.robustness and
    core.batch give the same results. Integrator trouble comes back as success=False,
    status=-1 with the samples reached; counters are in diagnostics.

    Parameters
    ----------
    moments : (3,) array  Principal moments Ix, Iy, Iz (kg m^2).
    orbit : Orbit  Keplerian orbit; angles are relative to the LVLH of the true position.
    alpha0 : (3,) array  Initial 1-2-3 angles relative to LVLH (rad).
    alpha_dot0 : (3,) array  Their initial rates (rad/s).
    t_s : (N,) array  Sample times, increasing from 0 (s).
    torque : str  ``gravity_gradient`` or ``none``.
    rtol : float  Relative tolerance, also the absolute tolerance in tau = n t units.
    max_steps : int  Guard on step attempts; reaching it is reported, not raised.

    Returns
    -------
    TimeHistory  jacobi_j is None on an eccentric orbit (no Jacobi integral there).
    """
    prep = prepare_run(moments, orbit, alpha0, alpha_dot0, t_s, torque, rtol, max_steps)
    run = run_kernel(prep.params, prep.y0, prep.t * orbit.mean_motion_rad_s, prep.rtol, prep.max_steps, True)
    return finish_history(prep, run)


@dataclass(frozen=True)
class SimulationMetrics:
    """Summary of a nonlinear run that kept no samples.

    Attributes
    ----------
    success : bool  False when the integrator stopped early (metrics cover the samples reached).
    status : int  0 finished, -1 integrator failure.
    message : str
    max_abs_alpha_rad : (3,) array  Largest |alpha_x|, |alpha_y|, |alpha_z| over the samples (rad).
    max_rotation_rad : float  Largest rotation angle from LVLH, 2 acos |q0| (rad).
    bounded : bool  Finished and max_rotation_rad <= bound_rad.
    jacobi_relative_drift : float or None  max |J - J0| / max(|J0|, max |J|); circular GG only.
    diagnostics : dict  Integrator counters.
    """

    success: bool
    status: int
    message: str
    max_abs_alpha_rad: np.ndarray
    max_rotation_rad: float
    bounded: bool
    jacobi_relative_drift: float | None
    diagnostics: dict = field(default_factory=dict)


def finish_metrics(prep: PreparedRun, run: KernelRun, bound_rad: float = BOUND_RAD) -> SimulationMetrics:
    """SimulationMetrics of a metrics-mode kernel run."""
    ok, status, message = _outcome(run, prep.orbit.mean_motion_rad_s, prep.max_steps)
    mv = run.metrics
    assert mv is not None, "finish_metrics needs a metrics-mode run (store=False)"
    drift = None
    if not math.isnan(mv[M_J0]):
        drift = relative_drift(mv[M_MAX_DJ], mv[M_J0], mv[M_MAX_J])
    rot = float(mv[M_MAX_ROT])
    return SimulationMetrics(
        success=ok, status=status, message=message, max_abs_alpha_rad=mv[M_MAX_AX:M_MAX_AZ + 1].copy(),
        max_rotation_rad=rot, bounded=bool(ok and rot <= bound_rad), jacobi_relative_drift=drift,
        diagnostics=_diagnostics(run, prep.rtol, prep.orbit),
    )


def simulate_metrics(moments: npt.ArrayLike, orbit: Orbit, alpha0: npt.ArrayLike, alpha_dot0: npt.ArrayLike,
                     t_s: npt.ArrayLike, torque: str = "gravity_gradient", rtol: float = DEFAULT_RTOL,
                     max_steps: int = MAX_STEPS, bound_rad: float = BOUND_RAD) -> SimulationMetrics:
    """Like simulate_nonlinear, but returns only SimulationMetrics over the sample times.

    bound_rad : float  Rotation from LVLH (rad) above which the run is not ``bounded``.
    """
    bound_rad = positive_float(bound_rad, "bound_rad")
    prep = prepare_run(moments, orbit, alpha0, alpha_dot0, t_s, torque, rtol, max_steps)
    run = run_kernel(prep.params, prep.y0, prep.t * orbit.mean_motion_rad_s, prep.rtol, prep.max_steps, False)
    return finish_metrics(prep, run, bound_rad)


def warm_up() -> float:
    """Compile, or load from numba's cache, every compiled function; return the time taken (s).

    Call once at start-up so no user request pays for compilation. Runs a short eccentric
    problem (so the eccentric branch runs too) with samples stored and in metrics mode; every
    run uses these same argument types, so nothing compiles later.
    """
    start = time.perf_counter()
    params = np.zeros(N_PARAMS)
    params[P_KX], params[P_KY], params[P_KZ], params[P_GG] = -0.25, 0.75, -0.4, 3.0
    params[P_E], params[P_SQRT1ME2] = 0.1, math.sqrt(1.0 - 0.01)
    params[P_IX:P_IZ + 1] = (0.4, 0.8, 1.0)
    y0 = np.array([1.0, 0.0, 0.0, 0.0, 0.01, 0.0, 1.0, 0.0])
    tau = np.linspace(0.0, 1.0, 3)
    run = run_kernel(params, y0, tau, 1e-8, 1000, True)
    run_kernel(params, y0, tau, 1e-8, 1000, False)
    k = run.samples
    outputs = [np.empty((k, 4))] + [np.empty((k, 3)) for _ in range(4)] + [np.empty(k)]
    history_columns(run.y, tau[:k], params, np.array([1.0, 2.0, 2.5]), 1e-3, 4e14, 7e6, EULER_SINGULARITY_TOL,
                    *outputs)
    return time.perf_counter() - start
