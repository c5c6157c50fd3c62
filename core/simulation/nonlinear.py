"""Nonlinear attitude simulation with the compiled DOP853 integrator: the service's one simulator.

Public: :func:`simulate_nonlinear` (a time history) and :func:`simulate_metrics` (only the
summary, no samples kept). core.simulation.batch and core.sweep.runs run many of them through the internals
:func:`prepare_run`, :func:`run_kernel`, :func:`finish_history` and :func:`finish_metrics`.

Circular and Keplerian eccentric orbits. Optional extensions (issues 15 and 16): a constant
wheel momentum in body axes (any direction), a rate or spherical damper (core.gyrostat.model) and
disturbance torques (core.disturbances.models, turned into kernel tables by core.disturbances.tables).
Without them the arithmetic is exactly the plain rigid body's (the kernel's flag is off).
The dynamics (core.integrators.kernels) are integrated in tau = n t units with w = omega / n
(n the mean motion), so rtol = atol means the same for attitude and rate. Angles are relative
to the LVLH frame that follows the true position and velocity: it turns at nu'(t) about the
orbit normal, and the GG torque uses the true distance.

Integrator trouble (step-size collapse, max_steps exceeded, the wall-clock budget max_wall_s
used up, non-finite state) is returned as data: success False, status -1, a message, and the
samples reached so far. Bad inputs raise InputError (or a subclass) as elsewhere in the core.
"""

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from core._types import FloatArray
from core._validate import finite_float, positive_float
from core.attitude.frames import EULER_SINGULARITY_TOL, canonical_angle, dcm_from_quaternion
from core.body.inertia import principal_moments
from core.constants import RTOL_MAX, RTOL_MIN  # re-exported: the simulator's bounds
from core.disturbances.tables import Extensions, extensions
from core.errors import InputError
from core.integrators import kernels
from core.integrators.clock import deadline_after
from core.integrators.kernels import (
    M_J0,
    M_J_LAST,
    M_MAX_AX,
    M_MAX_AZ,
    M_MAX_DJ,
    M_MAX_J,
    M_MAX_RISE,
    M_MAX_ROT,
    M_MAX_ROT_LAST,
    M_SETTLED_TAU,
    N_PARAMS,
    P_E,
    P_EULER_X,
    P_EULER_Y,
    P_EULER_Z,
    P_GG,
    P_IX,
    P_IZ,
    P_SQRT1ME2,
    history_columns,
    no_extensions,
)
from core.integrators.metrics_vector import new_metrics
from core.magnetics.simulation import initial_rod_states, magnetics_history, prepare_magnetics, with_magnetics
from core.orbit import Orbit
from core.simulation.inputs import (
    DEFAULT_RTOL,
    check_times,
    check_torque,
    initial_state,
    integration_params,
    relative_drift,
)
from core.simulation.results import TimeHistory

__all__ = [
    "BOUND_RAD", "MAX_STEPS", "METHOD", "RTOL_MAX", "RTOL_MIN", "SimulationMetrics", "check_max_steps",
    "check_max_wall_s", "check_rtol", "simulate_metrics", "simulate_nonlinear", "stopped_by_wall_budget", "warm_up",
]


MAX_STEPS = 1_000_000
"""Guard on step attempts (accepted + rejected) per run. The default tolerance needs ~40 steps
per orbit, so this is ~25,000 orbits, and at ~1.3 us per step it bounds a run to 1-2 s."""


BOUND_RAD = 0.5 * math.pi
"""Metrics mode: a run counts as bounded if it finished and never turned further than this
from LVLH (rotation angle 2 acos |q0|)."""

METHOD = "DOP853 (compiled, numba), 7th-order dense output"

JACOBI_RISE_TOL = 100.0
"""A damped run's Jacobi integral counts as monotone when no sample rises above the previous one
by more than JACOBI_RISE_TOL * rtol * max |J|: the integration error of J (its relative error
is a few rtol per step, over ~40 steps per orbit, dense output included), not physics."""

_MESSAGES = {
    kernels.STATUS_DONE: "finished: reached the last sample time",
    kernels.STATUS_MAX_STEPS: "stopped: max_steps = {max_steps} step attempts reached at t = {t:.6g} s; "
    "raise rtol or shorten the run",
    kernels.STATUS_STEP_COLLAPSE: "stopped: the step size collapsed (below 10 ulp of tau) at t = {t:.6g} s",
    kernels.STATUS_NON_FINITE: "stopped: the state or its derivative became non-finite at t = {t:.6g} s",
    kernels.STATUS_WALL_TIME: "stopped: the wall-clock budget max_wall_s = {max_wall_s:.3g} s was used up at "
    "t = {t:.6g} s of {t_end:.6g} s, after {attempts} step attempts (expected the run to end within the budget); "
    "shorten the run, loosen rtol or simplify the disturbances",
}


def check_rtol(rtol: float) -> float:
    """Validate the integration tolerance (relative, and absolute in tau units)."""
    r = finite_float(rtol, "rtol")
    if not RTOL_MIN <= r <= RTOL_MAX:
        raise InputError(f"rtol must be in [{RTOL_MIN:.3g}, {RTOL_MAX:g}], found {r:g}")
    return r


def check_max_wall_s(max_wall_s: float | None) -> float | None:
    """Validate the wall-clock budget of one run: None (no budget) or a finite number >= 0 (s)."""
    if max_wall_s is None:
        return None
    x = finite_float(max_wall_s, "max_wall_s")
    if x < 0.0:
        raise InputError(f"max_wall_s must be >= 0 s (or None for no budget), found {x:g}")
    return x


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
               store: bool, ext: Extensions | None = None, threshold_rad: float = math.inf,
               last_from_tau: float = math.inf, deadline: float = math.inf) -> KernelRun:
    """Call the compiled integrator; store=True keeps the states (N, len(y0)), else metrics.

    ext : Extensions or None  Wheel, damper and disturbance tables (None: the plain rigid body).
    threshold_rad, last_from_tau : float  Settling threshold (rad) and start of the final window
        (tau) of the metrics (metrics_vector.new_metrics).
    deadline : float  time.monotonic() reading (s) after which the integration stops with
        kernels.STATUS_WALL_TIME (clock.deadline_after; inf: no wall-clock budget).
    """
    params = np.ascontiguousarray(params, dtype=float)
    y0 = np.ascontiguousarray(y0, dtype=float)
    tau = np.ascontiguousarray(tau, dtype=float)
    y_out = np.empty((tau.size if store else 1, y0.size))
    metrics = new_metrics(float(threshold_rad), float(last_from_tau))
    xv, terms, plates = no_extensions() if ext is None else (ext.ext, ext.terms, ext.plates)
    status, k, nfev, steps, rej, defect, tau_end = kernels.integrate(
        params, y0, tau, float(rtol), float(rtol), int(max_steps), float(deadline), bool(store), y_out, metrics,
        np.ascontiguousarray(xv, dtype=float), np.ascontiguousarray(terms, dtype=float),
        np.ascontiguousarray(plates, dtype=float),
    )
    return KernelRun(int(status), int(k), int(nfev), int(steps), int(rej), float(defect), float(tau_end),
                     y_out[:k] if store else None, None if store else metrics)


def _outcome(prep: "PreparedRun", run: KernelRun) -> tuple[bool, int, str]:
    ok = run.status == kernels.STATUS_DONE
    n = prep.orbit.mean_motion_rad_s
    message = _MESSAGES[run.status].format(
        max_steps=prep.max_steps, t=run.tau_reached / n, max_wall_s=prep.max_wall_s, t_end=float(prep.t[-1]),
        attempts=run.steps + run.rejected)
    return ok, (0 if ok else -1), message


def stopped_by_wall_budget(diagnostics: dict[str, Any]) -> bool:
    """The run's diagnostics say its wall-clock budget (max_wall_s) stopped it."""
    return diagnostics.get("integrator_status") == kernels.STATUS_WALL_TIME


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
    ext: Extensions | None = None
    max_wall_s: float | None = None
    """Wall-clock budget of the integration (s), None for none (see :func:`deadline`)."""
    magnetics: Any = None
    """core.magnetics.simulation.PreparedMagnetics of the run, or None."""

    def deadline(self) -> float:
        """time.monotonic() reading at which the integration, if started now, must stop (s; inf: none)."""
        return deadline_after(self.max_wall_s)


def prepare_run(moments: npt.ArrayLike, orbit: Orbit, alpha0: npt.ArrayLike, alpha_dot0: npt.ArrayLike,
                t_s: npt.ArrayLike, torque: str, rtol: float, max_steps: int,
                wheel_momentum_n_m_s: npt.ArrayLike | None = None, damper: Any = None,
                disturbances: Any = (), max_wall_s: float | None = None, magnetics: Any = None) -> PreparedRun:
    """Validate one run's inputs and build what the compiled integrator needs (raises InputError).

    max_wall_s : float or None  Wall-clock budget of the integration (s; check_max_wall_s).
    magnetics : core.magnetics.Magnetics or None  Field, magnet and rods (core.magnetics.simulation);
        without a magnetic torque (no magnet, zero-volume rods) the run is integrated as without it.

    The spherical damper's states (omega_d - omega) start at zero: the sphere turns with the body.
    """
    m = principal_moments(moments)
    check_torque(torque)
    if not isinstance(orbit, Orbit):
        raise InputError(f"orbit must be a core.orbit.Orbit, found {type(orbit).__name__}")
    t = check_times(t_s)
    y0 = initial_state(orbit, alpha0, alpha_dot0)
    ext = extensions(m, orbit, y0.size, wheel_momentum_n_m_s, damper, disturbances)
    mag = None
    if magnetics is not None:
        mag = prepare_magnetics(magnetics, orbit, y0.size + ext.extra_states, float(t[-1]))
        if mag.exerts_torque:
            ext = with_magnetics(ext, m, mag)
    if not ext.active:
        ext = None
    elif ext.extra_states:
        y0 = np.concatenate([y0, np.zeros(ext.extra_states)])
        if mag is not None and mag.active:
            y0[mag.state_at:] = initial_rod_states(mag, y0)
    return PreparedRun(m, orbit, torque, t, integration_params(m, orbit, torque), y0, check_rtol(rtol),
                       check_max_steps(max_steps), ext, check_max_wall_s(max_wall_s), mag)


def _jacobi_diagnostics(prep: PreparedRun, j0: float, j_end: float, max_dev: float, max_abs: float,
                        max_rise: float) -> dict[str, Any]:
    """jacobi_relative_drift (no damper), or jacobi_decrease (J0 - J_end, in J's unit) and whether
    J fell monotonically over the samples within JACOBI_RISE_TOL * rtol * max |J|."""
    damped = prep.ext is not None and prep.ext.damper is not None
    if not damped:
        return {"jacobi_relative_drift": relative_drift(max_dev, j0, max_abs)}
    return {"jacobi_relative_drift": None, "jacobi_decrease": float(j0 - j_end),
            "jacobi_relative_decrease": float((j0 - j_end) / max(abs(j0), max_abs, 1e-300)),
            "jacobi_max_rise": float(max_rise),
            "jacobi_monotone": bool(max_rise <= JACOBI_RISE_TOL * prep.rtol * max_abs)}


def _has_jacobi(prep: PreparedRun) -> bool:
    """A Jacobi integral exists: circular orbit, GG torque, no disturbance torque."""
    disturbed = prep.ext is not None and prep.ext.disturbed
    return prep.orbit.is_circular and prep.torque == "gravity_gradient" and not disturbed


def finish_history(prep: PreparedRun, run: KernelRun) -> TimeHistory:
    """TimeHistory of a stored kernel run; columns built by the compiled history_columns."""
    orbit = prep.orbit
    n = orbit.mean_motion_rad_s
    ok, status, message = _outcome(prep, run)
    k = run.samples
    t = prep.t[:k]
    q = np.empty((k, 4))
    alpha, alpha_dot, omega, tq = (np.empty((k, 3)) for _ in range(4))
    conserved = _has_jacobi(prep)
    # history_columns fills jac on every circular GG run (with disturbances too, then unused)
    jac = np.empty(k) if orbit.is_circular and prep.torque == "gravity_gradient" else np.empty(1)
    assert run.y is not None, "finish_history needs a stored run (store=True)"
    y = np.ascontiguousarray(run.y[:, :prep.y0.size - (prep.ext.extra_states if prep.ext else 0)])
    singular, norm_error = history_columns(
        y, t * n, prep.params, np.ascontiguousarray(prep.moments, dtype=float), n, orbit.mu_m3_s2,
        orbit.semi_major_axis_m, EULER_SINGULARITY_TOL, q, alpha, alpha_dot, omega, tq, jac,
    )
    alpha = canonical_angle(alpha)  # the kernel's atan2 gives [-pi, pi], and -pi or pi by the last bit at the cut
    diagnostics = _diagnostics(run, prep.rtol, orbit)
    if conserved and prep.ext is not None:
        jac = jac + _jacobi_extension(prep, run.y, q, omega, n)
    if conserved and k:
        rise = float(np.max(np.diff(jac))) if k > 1 else -math.inf
        diagnostics.update(_jacobi_diagnostics(prep, float(jac[0]), float(jac[-1]),
                                               float(np.max(np.abs(jac - jac[0]))), float(np.max(np.abs(jac))), rise))
    else:
        diagnostics["jacobi_relative_drift"] = None
    diagnostics["euler_singular_samples"] = int(singular)
    diagnostics["quaternion_norm_error"] = float(norm_error)
    mag = None if prep.magnetics is None else magnetics_history(prep.magnetics, run.y, t * n)
    return TimeHistory(
        success=ok, status=status, message=message, model="nonlinear", torque=prep.torque,
        time_s=t, alpha_rad=alpha, alpha_dot_rad_s=alpha_dot, omega_rad_s=omega, torque_n_m=tq,
        jacobi_j=jac if conserved else None, quaternion=q, diagnostics=diagnostics, magnetics=mag,
    )


def _jacobi_extension(prep: PreparedRun, y: FloatArray, q: FloatArray, omega: FloatArray, n: float) -> FloatArray:
    """The wheel's -n h.o and the sphere's 1/2 Jd |omega + s - n o|^2 terms of J (J), per sample.

    tests.reference.gyrostat.jacobi_integral is the reference; history_columns gives the rigid body's part."""
    ext = prep.ext
    assert ext is not None
    o = dcm_from_quaternion(q)[:, :, 2]
    extra = -n * (o @ ext.wheel_n_m_s)
    if ext.extra_states:
        j = prep.y0.size - ext.extra_states
        rel = omega + n * y[:, j:j + 3] - n * o
        extra = extra + 0.5 * ext.damper.inertia_kg_m2 * np.sum(rel * rel, axis=1)
    return np.asarray(extra, dtype=float)


def simulate_nonlinear(moments: npt.ArrayLike, orbit: Orbit, alpha0: npt.ArrayLike, alpha_dot0: npt.ArrayLike,
                       t_s: npt.ArrayLike, torque: str = "gravity_gradient", rtol: float = DEFAULT_RTOL,
                       max_steps: int = MAX_STEPS, wheel_momentum_n_m_s: npt.ArrayLike | None = None,
                       damper: Any = None, disturbances: Any = (), max_wall_s: float | None = None,
                       magnetics: Any = None) -> TimeHistory:
    """Nonlinear time history (the service's model) with the compiled DOP853, circular or eccentric orbit.

    The one public entry point for "a nonlinear history": the web layer, core.stability.robustness and
    core.simulation.batch give the same results. Integrator trouble comes back as success=False,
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
    wheel_momentum_n_m_s : (3,) array or None  Constant wheel momentum in body axes (N m s), any
        direction: I omega' + omega x (I omega + h) = M.
    damper : core.gyrostat.model.RateDamper, SphericalDamper or None  Rate damper torque -D omega_rel,
        or an inner sphere (three more states, starting with the body's rate).
    disturbances : sequence  core.disturbances.models models (constant, harmonic, aerodynamic, dipole
        magnetic), evaluated in the kernel (core.disturbances.tables).
    max_wall_s : float or None  Wall-clock budget of the integration (s), from the call's start;
        the integrator reads the clock every clock.CHECK_EVERY step attempts and stops once it is used
        up: success False with a message saying so (diagnostics ``integrator_status`` 4,
        :func:`stopped_by_wall_budget`). None: no budget (max_steps still bounds the work).
    magnetics : core.magnetics.Magnetics or None  The field along the (circular) orbit, a permanent
        magnet and hysteresis rods (one more state each); the history then has ``magnetics``
        (core.magnetics.simulation.MagneticsHistory: the field in body axes, each rod's B and H).

    Returns
    -------
    TimeHistory  jacobi_j is None on an eccentric orbit or with disturbances (no Jacobi integral
    there); it includes the wheel's and sphere's terms. diagnostics: ``jacobi_relative_drift``
    without a damper; with one ``jacobi_decrease`` (J0 - J_end, J), ``jacobi_relative_decrease``,
    ``jacobi_max_rise`` and ``jacobi_monotone`` (docs/physics.md#jacobi-integral). torque_n_m is
    the gravity-gradient torque alone.
    """
    deadline = deadline_after(check_max_wall_s(max_wall_s))
    prep = prepare_run(moments, orbit, alpha0, alpha_dot0, t_s, torque, rtol, max_steps, wheel_momentum_n_m_s,
                       damper, disturbances, max_wall_s, magnetics)
    run = run_kernel(prep.params, prep.y0, prep.t * orbit.mean_motion_rad_s, prep.rtol, prep.max_steps, True,
                     prep.ext, deadline=deadline)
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
    jacobi_relative_decrease : float or None  (J0 - J_end) / max(|J0|, max |J|), with a damper.
    jacobi_monotone : bool or None  J never rose between samples beyond integration error (damper).
    max_rotation_last_rad : float  Largest rotation over the final window (the last orbit in sweeps) (rad).
    settled : bool  The rotation stayed at or below the threshold from some sample to the end.
    settling_time_s : float or None  Time of the first sample from which it stayed there (s).
    """

    success: bool
    status: int
    message: str
    max_abs_alpha_rad: np.ndarray
    max_rotation_rad: float
    bounded: bool
    jacobi_relative_drift: float | None
    diagnostics: dict = field(default_factory=dict)
    jacobi_relative_decrease: float | None = None
    jacobi_monotone: bool | None = None
    max_rotation_last_rad: float = 0.0
    settled: bool = False
    settling_time_s: float | None = None


def finish_metrics(prep: PreparedRun, run: KernelRun, bound_rad: float = BOUND_RAD) -> SimulationMetrics:
    """SimulationMetrics of a metrics-mode kernel run."""
    ok, status, message = _outcome(prep, run)
    mv = run.metrics
    assert mv is not None, "finish_metrics needs a metrics-mode run (store=False)"
    drift = decrease = monotone = None
    if not math.isnan(mv[M_J0]):
        jd = _jacobi_diagnostics(prep, mv[M_J0], mv[M_J_LAST], mv[M_MAX_DJ], mv[M_MAX_J], mv[M_MAX_RISE])
        drift, decrease, monotone = (jd.get(key) for key in ("jacobi_relative_drift", "jacobi_relative_decrease",
                                                             "jacobi_monotone"))
    rot = float(mv[M_MAX_ROT])
    settled_tau = float(mv[M_SETTLED_TAU])
    settled = bool(ok and not math.isnan(settled_tau))
    return SimulationMetrics(
        success=ok, status=status, message=message, max_abs_alpha_rad=mv[M_MAX_AX:M_MAX_AZ + 1].copy(),
        max_rotation_rad=rot, bounded=bool(ok and rot <= bound_rad), jacobi_relative_drift=drift,
        diagnostics=_diagnostics(run, prep.rtol, prep.orbit), jacobi_relative_decrease=decrease,
        jacobi_monotone=monotone, max_rotation_last_rad=float(mv[M_MAX_ROT_LAST]), settled=settled,
        settling_time_s=settled_tau / prep.orbit.mean_motion_rad_s if settled else None,
    )


def simulate_metrics(moments: npt.ArrayLike, orbit: Orbit, alpha0: npt.ArrayLike, alpha_dot0: npt.ArrayLike,
                     t_s: npt.ArrayLike, torque: str = "gravity_gradient", rtol: float = DEFAULT_RTOL,
                     max_steps: int = MAX_STEPS, bound_rad: float = BOUND_RAD,
                     wheel_momentum_n_m_s: npt.ArrayLike | None = None, damper: Any = None,
                     disturbances: Any = (), threshold_rad: float = math.inf,
                     last_window_s: float | None = None, max_wall_s: float | None = None,
                     magnetics: Any = None) -> SimulationMetrics:
    """Like simulate_nonlinear, but returns only SimulationMetrics over the sample times.

    bound_rad : float  Rotation from LVLH (rad) above which the run is not ``bounded``.
    threshold_rad : float  Settling threshold on the rotation from LVLH (rad).
    last_window_s : float or None  Length of the final window of max_rotation_last_rad (s);
        None means one orbit period.
    max_wall_s : float or None  Wall-clock budget of the integration (s), as simulate_nonlinear.
    magnetics : core.magnetics.Magnetics or None  As simulate_nonlinear (settling is from LVLH here;
        core.magnetics.settling measures it from the field line on a history).
    """
    deadline = deadline_after(check_max_wall_s(max_wall_s))
    bound_rad = positive_float(bound_rad, "bound_rad")
    prep = prepare_run(moments, orbit, alpha0, alpha_dot0, t_s, torque, rtol, max_steps, wheel_momentum_n_m_s,
                       damper, disturbances, max_wall_s, magnetics)
    window = orbit.period_s if last_window_s is None else positive_float(last_window_s, "last_window_s")
    n = orbit.mean_motion_rad_s
    run = run_kernel(prep.params, prep.y0, prep.t * n, prep.rtol, prep.max_steps, False, prep.ext,
                     threshold_rad, (prep.t[-1] - window) * n, deadline)
    return finish_metrics(prep, run, bound_rad)


def warm_up() -> float:
    """Compile, or load from numba's cache, every compiled function; return the time taken (s).

    Call once at start-up so no user request pays for compilation. Runs a short eccentric
    problem (so the eccentric branch runs too) with samples stored and in metrics mode; every
    run uses these same argument types, so nothing compiles later.
    """
    start = time.perf_counter()
    params = np.zeros(N_PARAMS)
    params[P_EULER_X], params[P_EULER_Y], params[P_EULER_Z], params[P_GG] = -0.25, 0.75, -0.4, 3.0
    params[P_E], params[P_SQRT1ME2] = 0.1, math.sqrt(1.0 - 0.01)
    params[P_IX:P_IZ + 1] = (0.4, 0.8, 1.0)
    y0 = np.array([1.0, 0.0, 0.0, 0.0, 0.01, 0.0, 1.0, 0.0])
    tau = np.linspace(0.0, 1.0, 3)
    run = run_kernel(params, y0, tau, 1e-8, 1000, True)
    run_kernel(params, y0, tau, 1e-8, 1000, False)
    # compiling integrate compiles its right-hand-side copies (kernels.KINDS); this run
    # (a spherical damper) also checks the extended path runs
    x, terms, plates = no_extensions()
    x[kernels.X_ON], x[kernels.X_SPHERE], x[kernels.X_SPHERE_AT] = 1.0, 1.0, 8.0
    x[kernels.X_INV_IX:kernels.X_INV_IZ + 1] = 1.0
    x[kernels.X_IMAX] = 1.0
    ext = Extensions(x, np.zeros((1, kernels.N_TERM)), np.zeros((1, kernels.N_PLATE)), np.zeros(3), None, True)
    run_kernel(params, np.concatenate([y0, np.zeros(3)]), tau, 1e-8, 1000, False, ext)
    k = run.samples
    outputs = [np.empty((k, 4))] + [np.empty((k, 3)) for _ in range(4)] + [np.empty(k)]
    history_columns(run.y, tau[:k], params, np.array([1.0, 2.0, 2.5]), 1e-3, 4e14, 7e6, EULER_SINGULARITY_TOL,
                    *outputs)
    return time.perf_counter() - start
