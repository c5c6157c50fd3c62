"""Sweeps: many nonlinear runs from drawn inputs, their per-run metrics, and the summary.

A sweep's inputs are drawn once, centrally (core.sweep.inputs.draw_inputs), then cut into
chunks. :func:`run_chunk` turns one chunk of input rows into one row of metrics per run;
each row's metrics depend on that row's inputs alone (one compiled integration, one
vectorised linear verdict per row), so neither the chunk size nor the worker that ran a chunk
can change a number. :func:`summarise` turns the whole table into probabilities with
Clopper-Pearson intervals, percentiles and the worst runs.

A row whose inputs cannot be run (moments or tensor that no rigid body has, a rate above the
limit) is a run with an error and no metrics: it is counted in the summary
(``runs_with_errors``) and left out of every probability's denominator. A run whose
integration stopped early keeps its metrics over the samples reached; it counts as not
bounded and is counted in ``integrator_failures``.
"""

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, cast

import numpy as np
import numpy.typing as npt

from core._types import FloatArray, Vector
from core._validate import finite_float, positive_float
from core.body.body_axes import check_body_axes
from core.body.design_axes import PrincipalRatesUndefinedError, design_in_principal_axes
from core.body.inertia import principal_axes
from core.errors import InputError
from core.gyrostat.model import check_damper, gyrostat_linear_model
from core.magnetics.settling import SETTLING_TARGETS, metrics_from_history
from core.magnetics.simulation import Magnetics, magnetics_in_principal_axes
from core.orbit import Orbit
from core.pointing.ensemble import member_disturbances, member_generator
from core.simulation.inputs import DEFAULT_RTOL, sample_times
from core.simulation.nonlinear import (
    MAX_STEPS,
    finish_history,
    finish_metrics,
    prepare_run,
    run_kernel,
    stopped_by_wall_budget,
)
from core.stability.batch import batch_stability
from core.stability.classification import VERDICTS
from core.sweep.inputs import GYROSTAT_QUANTITIES, QUANTITIES, TENSOR_QUANTITIES, damper_with_coefficient
from core.sweep.statistics import clopper_pearson, percentiles

VALUE_COLUMNS = (
    "inertia_x_kg_m2", "inertia_y_kg_m2", "inertia_z_kg_m2",
    "integrator_success",
    "max_abs_alpha_x_rad", "max_abs_alpha_y_rad", "max_abs_alpha_z_rad",
    "max_rotation_rad",
    "bounded",
    "linear_verdict",
    "region_id",
    "jacobi_relative_drift",
    "steps",
    "max_rotation_last_orbit_rad",
    "settled",
    "settling_time_s",
    "jacobi_relative_decrease",
    "jacobi_monotone",
)
"""Columns of ChunkResult.values. inertia_*: the principal moments the run used (kg m^2);
integrator_success, bounded: 1.0 / 0.0; max_*: over the samples (rad); max_rotation_rad: the
largest rotation angle from LVLH, 2 acos |q0| (rad); linear_verdict: code into
core.stability.classification.VERDICTS of the linear model; region_id: 1-8 of the Kx-Ky diagram, 0 on a
boundary; jacobi_relative_drift: max |J - J0| / max |J| over the run (dimensionless); steps:
accepted integrator steps (count); max_rotation_last_orbit_rad: the largest rotation over the
last orbit period of the run (rad); settled: 1.0 if the rotation stayed at or below the
threshold from some sample to the end; settling_time_s: the time of that sample (s, NaN if not
settled); jacobi_relative_decrease: (J0 - J_end) / max |J| with a damper (dimensionless);
jacobi_monotone: 1.0 if J never rose between samples beyond integration error (with a damper).
A row with an error is NaN throughout."""

PLAIN_COLUMNS = VALUE_COLUMNS[:VALUE_COLUMNS.index("steps") + 1]
"""The columns a sweep without wheel or damper reports (its summary has no damped outcome or percentiles)."""
DAMPED_COLUMNS = VALUE_COLUMNS[len(PLAIN_COLUMNS):]

COL = {name: j for j, name in enumerate(VALUE_COLUMNS)}

LAYOUTS = {"moments": QUANTITIES, "tensor": TENSOR_QUANTITIES}
"""Input layouts: column names of the input rows (SI units)."""

PERCENTILE_COLUMNS = (
    "max_abs_alpha_x_rad", "max_abs_alpha_y_rad", "max_abs_alpha_z_rad", "max_rotation_rad",
    "jacobi_relative_drift",
)
DAMPED_PERCENTILE_COLUMNS = ("max_rotation_last_orbit_rad", "settling_time_s", "jacobi_relative_decrease")


@dataclass(frozen=True)
class ChunkResult:
    """Metrics of one chunk of runs; row i belongs to input row i.

    values : (M, len(VALUE_COLUMNS)) float64, NaN in the rows listed in ``errors``.
    errors : tuple of (row, message) for runs that could not be run.
    stopped : tuple of (row, message) for runs whose integration stopped early (integrator_success
        0, metrics over the samples reached): the integrator's reason (core.simulation.nonlinear).
    """

    values: np.ndarray
    errors: tuple
    stopped: tuple = ()

    def __len__(self):
        return self.values.shape[0]


def tensor_from_terms(terms: Vector) -> FloatArray:
    """Symmetric 3x3 tensor from its entries (xx, yy, zz, xy, xz, yz) (kg m^2)."""
    xx, yy, zz, xy, xz, yz = (float(v) for v in terms)
    return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


def _check_threshold(threshold_rad):
    return positive_float(threshold_rad, "threshold (rad)")


def quantities_of(layout: str, gyrostat: bool = False) -> tuple[str, ...]:
    """Input columns of a layout, with GYROSTAT_QUANTITIES appended for a wheel/damper sweep."""
    if layout not in LAYOUTS:
        raise InputError(f"layout must be one of {', '.join(LAYOUTS)}, found {layout!r}")
    return LAYOUTS[layout] + (GYROSTAT_QUANTITIES if gyrostat else ())


def _gyrostat_verdict(moments, n, wheel, damper):
    """Code into VERDICTS of core.gyrostat.model's linear model, NaN where it does not apply (transverse wheel)."""
    try:
        return float(VERDICTS.index(gyrostat_linear_model(moments, n, wheel, damper).verdict))
    except InputError:
        return np.nan


def run_chunk(inputs: npt.ArrayLike, orbit: Orbit, duration_s: float, samples: int, threshold_rad: float, *,
              layout: str = "moments", rtol: float = DEFAULT_RTOL, max_steps: int = MAX_STEPS,
              max_rate_rad_s: float | None = None, gyrostat: bool = False, damper: Any = None,
              disturbances: Sequence[Any] = (), body_axes: str = "principal",
              run_wall_s: float | None = None, magnetics: Any = None, settle_target: str = "lvlh",
              ensemble: tuple | None = None) -> ChunkResult:
    """Run every row of a chunk (nonlinear, gravity-gradient torque, metrics only).

    Parameters
    ----------
    inputs : (M, 9) array in QUANTITIES order (layout "moments") or (M, 12) in
        TENSOR_QUANTITIES order (layout "tensor"); kg m^2, rad, rad/s; with gyrostat, 4 more
        columns (GYROSTAT_QUANTITIES: wheel (N m s), damper coefficient (N m s)).
    gyrostat : bool  The inputs carry the wheel and damper columns; the linear verdict is then
        core.gyrostat.model's (NaN for a wheel off the pitch axis) and region_id is NaN.
    damper : RateDamper, SphericalDamper or None  The damper whose coefficient the column sets.
    disturbances : sequence  core.disturbances.models models, the same in every run.
    body_axes : 'principal' or 'given'  With given (layout "tensor"), the angles, rates, wheel,
        damper and disturbance vectors of a row are of and in the tensor's given axes and are
        turned into that run's principal axes (core.body.design_axes; each run's tensor has its own).
        The metrics stay those of the principal axes' libration about LVLH.
    orbit : Orbit  Circular (the linear verdict is that of the circular-orbit model).
    duration_s : float  Duration of every run (s).
    samples : int  Evenly spaced samples over which the maxima are taken (count).
    threshold_rad : float  A run is bounded if it finishes and never turns further than this
        from LVLH (rotation angle, rad).
    rtol, max_steps : integrator settings, as core.simulation.nonlinear.simulate_metrics.
    max_rate_rad_s : float or None  Rows with a larger |alpha_dot| component are errors.
    run_wall_s : float or None  Wall-clock budget of each run (s; None: none). A run that uses it
        up is an error row with the integrator's message, and the chunk goes on with the next.
    magnetics : core.magnetics.Magnetics, a sequence of M of them (one per row), or None  Field,
        magnet and rods of the runs (body vectors in principal axes, or in the given axes with body_axes given).
    settle_target : 'lvlh' or 'field'  What ``settled`` and ``settling_time_s`` measure: the rotation
        from LVLH, or (with magnetics) the magnet's angle from the field line
        (core.magnetics.settling; the runs then keep their samples to measure it).
    ensemble : (seed, first_run) or None  The disturbances vary per run (a scale, or torque noise;
        core.pointing.sources): run first_run + i (its index in the sweep) draws from
        core.pointing.ensemble.member_generator(seed, run) each disturbance's factor and each noise
        source's sinusoids (core.pointing.ensemble.member_disturbances), so a run's torques do not
        depend on its chunk or worker.

    Returns
    -------
    ChunkResult
    """
    width = len(quantities_of(layout, gyrostat))
    damper = check_damper(damper)
    x = np.asarray(inputs, dtype=float)
    if x.ndim != 2 or x.shape[1] != width:
        raise InputError(f"inputs must have shape (M, {width}) for layout {layout}, found shape {x.shape}")
    if not isinstance(orbit, Orbit) or not orbit.is_circular:
        raise InputError("a sweep needs a circular core.orbit.Orbit")
    threshold_rad = _check_threshold(threshold_rad)
    if settle_target not in SETTLING_TARGETS:
        raise InputError(f"settle_target must be one of {', '.join(SETTLING_TARGETS)}; found {settle_target!r}")
    if settle_target == "field" and magnetics is None:
        raise InputError("settle_target field needs magnetics (a magnet and the field), found none")
    if magnetics is not None and not isinstance(magnetics, Magnetics) and len(magnetics) != x.shape[0]:
        raise InputError(f"magnetics must be one Magnetics or one per row: expected {x.shape[0]}, found "
                         f"{len(magnetics)}")
    by_field = settle_target == "field"
    given = check_body_axes(body_axes) == "given" and layout == "tensor"
    max_rate = None if max_rate_rad_s is None else positive_float(max_rate_rad_s, "max_rate_rad_s")
    t = sample_times(duration_s, samples)
    n = orbit.mean_motion_rad_s
    tau = t * n
    last_from = tau[-1] - 2.0 * np.pi  # the last orbit
    values = np.full((x.shape[0], len(VALUE_COLUMNS)), np.nan)
    errors, stopped = [], []
    k = len(LAYOUTS[layout]) - 6  # first angle column
    for i, row in enumerate(x):
        wheel, row_damper = None, None
        try:
            if layout == "tensor":
                axes = principal_axes(tensor_from_terms(row[:6]), "inertia_kg_m2")
                moments = axes.moments_kg_m2
            else:
                moments = row[:3]
            alpha0, rates = row[k:k + 3], row[k + 3:k + 6]
            if max_rate is not None and np.max(np.abs(rates)) > max_rate:
                raise InputError(
                    f"|alpha_dot| = {float(np.max(np.abs(rates))):g} rad/s exceeds the limit of {max_rate:g} rad/s"
                )
            if gyrostat:
                wheel = row[k + 6:k + 9]
                row_damper = damper_with_coefficient(damper, float(row[k + 9]))
            row_disturbances = disturbances
            if ensemble is not None:
                seed, first_run = ensemble
                row_disturbances, _ = member_disturbances(disturbances, member_generator(seed, first_run + i), n)
            row_magnetics = magnetics if magnetics is None or isinstance(magnetics, Magnetics) else magnetics[i]
            if given:
                try:
                    turned = design_in_principal_axes(axes.dcm_body_from_given, alpha0, rates, wheel, row_damper,
                                                      disturbances=row_disturbances)
                except PrincipalRatesUndefinedError:
                    raise InputError("the principal axes' 1-2-3 angles are at their singularity (alpha_y = +-90 deg), "
                                     "so their rates are undefined for this run's given initial state") from None
                alpha0, rates = cast(np.ndarray, turned.alpha_rad), cast(np.ndarray, turned.alpha_dot_rad_s)
                wheel = turned.wheel_momentum_n_m_s
                row_damper, row_disturbances = turned.damper, turned.disturbances
                if row_magnetics is not None:
                    row_magnetics = magnetics_in_principal_axes(row_magnetics, axes.dcm_body_from_given)
            prep = prepare_run(moments, orbit, alpha0, rates, t, "gravity_gradient", rtol, max_steps, wheel,
                               row_damper, row_disturbances, run_wall_s, row_magnetics)
        except InputError as exc:
            errors.append((i, str(exc)))
            continue
        if by_field:
            run = run_kernel(prep.params, prep.y0, tau, prep.rtol, prep.max_steps, True, prep.ext,
                             deadline=prep.deadline())
            m = metrics_from_history(finish_history(prep, run), threshold_rad, 2.0 * np.pi / n, threshold_rad)
        else:
            run = run_kernel(prep.params, prep.y0, tau, prep.rtol, prep.max_steps, False, prep.ext, threshold_rad,
                             last_from, prep.deadline())
            m = finish_metrics(prep, run, threshold_rad)
        if stopped_by_wall_budget(m.diagnostics):
            errors.append((i, m.message))
            continue
        if not m.success:
            stopped.append((i, m.message))
        v = values[i]
        v[0:3] = prep.moments
        v[COL["integrator_success"]] = 1.0 if m.success else 0.0
        v[COL["max_abs_alpha_x_rad"]:COL["max_abs_alpha_z_rad"] + 1] = m.max_abs_alpha_rad
        v[COL["max_rotation_rad"]] = m.max_rotation_rad
        v[COL["bounded"]] = 1.0 if m.bounded else 0.0
        v[COL["jacobi_relative_drift"]] = np.nan if m.jacobi_relative_drift is None else m.jacobi_relative_drift
        v[COL["steps"]] = m.diagnostics["steps"]
        v[COL["max_rotation_last_orbit_rad"]] = m.max_rotation_last_rad
        v[COL["settled"]] = 1.0 if m.settled else 0.0
        v[COL["settling_time_s"]] = np.nan if m.settling_time_s is None else m.settling_time_s
        decrease = m.jacobi_relative_decrease
        v[COL["jacobi_relative_decrease"]] = np.nan if decrease is None else decrease
        v[COL["jacobi_monotone"]] = np.nan if m.jacobi_monotone is None else float(m.jacobi_monotone)
        if gyrostat:
            v[COL["linear_verdict"]] = _gyrostat_verdict(prep.moments, n, wheel, row_damper)
    ok = ~np.isnan(values[:, COL["integrator_success"]])
    if gyrostat:
        return ChunkResult(values=values, errors=tuple(errors), stopped=tuple(stopped))
    if np.any(ok):
        verdicts = batch_stability(values[ok, 0:3], orbit.mean_motion_rad_s, frequencies=False, margins=False,
                                   max_rows=None)
        values[ok, COL["linear_verdict"]] = verdicts.verdict
        values[ok, COL["region_id"]] = verdicts.region_id
    return ChunkResult(values=values, errors=tuple(errors), stopped=tuple(stopped))


def _proportion(successes, trials, confidence):
    p = clopper_pearson(int(successes), int(trials), confidence)
    return {
        "successes": p.successes, "trials": p.trials,
        "estimate": None if p.trials == 0 else p.estimate, "lower": p.lower, "upper": p.upper,
    }


def _num(x):
    x = float(x)
    return None if np.isnan(x) else x


def outcome_counts(values: FloatArray, damped: bool = False) -> dict[str, tuple[int, int]]:
    """Outcome -> (successes, trials) over the runs with metrics (rows without NaN success);
    damped adds ``settled`` (below the threshold from some sample to the end)."""
    ok = ~np.isnan(values[:, COL["integrator_success"]])
    v = values[ok]
    trials = int(ok.sum())
    verdict = v[:, COL["linear_verdict"]]
    out = {
        "bounded": (int(np.sum(v[:, COL["bounded"]] == 1.0)), trials),
        "integrator_failure": (int(np.sum(v[:, COL["integrator_success"]] == 0.0)), trials),
    }
    for code, name in enumerate(VERDICTS):
        out[f"linear_{name}"] = (int(np.sum(verdict == code)), trials)
    if damped:
        out["settled"] = (int(np.sum(v[:, COL["settled"]] == 1.0)), trials)
    return out


def run_record(i: int, inputs: FloatArray, values: FloatArray, quantities: Sequence[str],
               columns: Sequence[str] = PLAIN_COLUMNS) -> dict[str, Any]:
    """One run's inputs and metrics (the given columns) as plain numbers (None for NaN)."""
    return {
        "run": int(i),
        "inputs": {q: _num(inputs[i, j]) for j, q in enumerate(quantities)},
        "metrics": {c: _num(values[i, COL[c]]) for c in columns},
    }


def _percentile_sample(v: FloatArray, ok: np.ndarray, column: str) -> FloatArray:
    """The values a column's percentiles are taken over: the runs with metrics; for settling_time_s
    only those that left the threshold and came back (a run that never left it settles at t = 0,
    which is no settling time: the outcome ``bounded`` counts those)."""
    values = v[ok, COL[column]]
    return values[values > 0.0] if column == "settling_time_s" else values


def summarise(inputs: FloatArray, values: FloatArray, errors: Sequence[tuple[int, str]], *, layout: str = "moments",
              runs_per_point: int | None = None, confidence: float = 0.95, worst: int = 10,
              max_grid_points: int = 1000, gyrostat: bool = False) -> dict[str, Any]:
    """Summary of a finished sweep.

    Parameters
    ----------
    inputs : (N, Q) array  every run's inputs (layout order).
    values : (N, len(VALUE_COLUMNS)) array  every run's metrics (ChunkResult.values stacked).
    errors : sequence of (run, message)  runs with an error, run indices into the sweep.
    runs_per_point : int or None  runs per grid point, when the sweep has a grid; each grid
        point then gets its own probabilities.
    confidence : float  of the Clopper-Pearson intervals.
    worst : int  how many of the runs with the largest rotation from LVLH to list.
    gyrostat : bool  The sweep has a wheel or damper: inputs carry GYROSTAT_QUANTITIES, and the
        summary adds the ``settled`` outcome, the damped metrics' percentiles and columns.

    Returns
    -------
    dict  runs, runs_with_metrics, runs_with_errors, integrator_failures, confidence,
    outcomes (name -> successes, trials, estimate, lower, upper), percentiles
    (column -> p1..p99 over runs with metrics; settling_time_s over the runs that left the threshold
    and settled), worst_runs, first_errors, grid_points.
    Probabilities are over the runs with metrics: runs with an error are not in any denominator.
    """
    quantities = quantities_of(layout, gyrostat)
    columns = VALUE_COLUMNS if gyrostat else PLAIN_COLUMNS
    x = np.asarray(inputs, dtype=float)
    v = np.asarray(values, dtype=float)
    if x.shape[0] != v.shape[0]:
        raise InputError(f"inputs and values disagree on the number of runs: {x.shape[0]} and {v.shape[0]}")
    confidence = finite_float(confidence, "confidence")
    if not 0.0 < confidence < 1.0:
        raise InputError(f"confidence must be in (0, 1), found {confidence:g}")
    counts = outcome_counts(v, gyrostat)
    ok = ~np.isnan(v[:, COL["integrator_success"]])
    rot = v[:, COL["max_rotation_rad"]]
    candidates = np.flatnonzero(ok & ~np.isnan(rot))
    order = candidates[np.argsort(-rot[candidates], kind="stable")][:max(int(worst), 0)]
    summary: dict[str, Any] = {
        "runs": int(x.shape[0]),
        "runs_with_metrics": int(ok.sum()),
        "runs_with_errors": int(x.shape[0] - ok.sum()),
        "integrator_failures": counts["integrator_failure"][0],
        "confidence": confidence,
        "outcomes": {name: _proportion(s, n, confidence) for name, (s, n) in counts.items()},
        "percentiles": {c: percentiles(_percentile_sample(v, ok, c))
                        for c in PERCENTILE_COLUMNS + (DAMPED_PERCENTILE_COLUMNS if gyrostat else ())},
        "worst_runs": [run_record(i, x, v, quantities, columns) for i in order],
        "first_errors": [{"run": int(i), "message": str(m)} for i, m in sorted(errors)[:10]],
        "grid_points": [],
    }
    if runs_per_point and x.shape[0] > runs_per_point:
        points = x.shape[0] // int(runs_per_point)
        for p in range(min(points, max_grid_points)):
            sl = slice(p * runs_per_point, (p + 1) * runs_per_point)
            c = outcome_counts(v[sl], gyrostat)
            summary["grid_points"].append({
                "point": p,
                "first_run": sl.start,
                "outcomes": {name: _proportion(s, n, confidence)
                             for name, (s, n) in c.items() if name in ("bounded", "linear_stable", "settled")},
            })
    return summary
