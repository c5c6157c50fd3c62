"""/v1/sweeps responses: a sweep job, its progress and the summary of a finished sweep."""

from typing import Literal

from pydantic import Field

from .base import ResponseModel
from .simulate import SimulateRequest
from .stability import Verdict
from .sweeps_request import SweepRequest

State = Literal["queued", "running", "done", "failed", "cancelled", "interrupted"]


class ProgressOut(ResponseModel):
    runs_done: int = Field(description="Runs finished (count).")
    runs_total: int = Field(description="Runs in the sweep (count).")
    chunks_done: int = Field(description="Chunks finished (count).")
    chunks_total: int = Field(description="Chunks the sweep is cut into (count); 0 until the inputs are drawn.")
    fraction: float = Field(description="runs_done / runs_total (dimensionless).")
    rate_runs_s: float | None = Field(description="Runs finished per second since the sweep (re)started (1/s).")
    eta_s: float | None = Field(description="Estimated time left at that rate (s).")


# --- the summary of a finished sweep (core.sweep.runs.summarise, app.sweeps.runner) -------------------


class Proportion(ResponseModel):
    """An estimated probability with its Clopper-Pearson interval."""

    successes: int = Field(description="Runs with the outcome (count).")
    trials: int = Field(description="Runs with metrics, the denominator (count).")
    estimate: float | None = Field(description="successes / trials (dimensionless); null when trials is 0.")
    lower: float = Field(description="Lower end of the Clopper-Pearson interval (dimensionless).")
    upper: float = Field(description="Upper end of the Clopper-Pearson interval (dimensionless).")


DAMPED = "With a wheel, a damper or magnetics only (absent otherwise): "
SETTLED = (DAMPED + "the rotation from LVLH (with settling reference field: the magnet's angle from the field) stayed "
           "at or below threshold_deg from some sample to the end (probability, dimensionless).")


class SweepOutcomes(ResponseModel):
    bounded: Proportion = Field(description="Finished within threshold_deg of LVLH (probability, dimensionless).")
    integrator_failure: Proportion = Field(description="The integrator stopped early (probability, dimensionless).")
    linear_stable: Proportion = Field(description="The linear model is stable (probability, dimensionless).")
    linear_neutral: Proportion = Field(description="The linear model is neutral (probability, dimensionless).")
    linear_unstable: Proportion = Field(description="The linear model is unstable (probability, dimensionless).")
    settled: Proportion | None = Field(None, description=SETTLED)
    settled_within: Proportion | None = Field(
        None, description="With settling only (absent otherwise): the run settled within threshold_deg of its "
                          "settling reference by settling.within_s (probability, dimensionless).")


class GridPointOutcomes(ResponseModel):
    bounded: Proportion = Field(description="Finished within threshold_deg of LVLH (probability, dimensionless).")
    linear_stable: Proportion = Field(description="The linear model is stable (probability, dimensionless).")
    settled: Proportion | None = Field(None, description=SETTLED)


PERCENTILE_UNIT = "(unit of the column: rad, s for settling_time_s, dimensionless for the Jacobi columns)"


class Percentiles(ResponseModel):
    """Percentiles over the runs with metrics (core.sweep.statistics.PERCENTILES) of the column's finite
    values; every entry is null when the column has no finite value in any run (e.g. every run is an
    error, or settling_time_s when no run settled)."""

    p1: float | None = Field(description="1st percentile " + PERCENTILE_UNIT + "; null as above.")
    p5: float | None = Field(description="5th percentile " + PERCENTILE_UNIT + "; null as above.")
    p25: float | None = Field(description="25th percentile " + PERCENTILE_UNIT + "; null as above.")
    p50: float | None = Field(description="Median " + PERCENTILE_UNIT + "; null as above.")
    p75: float | None = Field(description="75th percentile " + PERCENTILE_UNIT + "; null as above.")
    p95: float | None = Field(description="95th percentile " + PERCENTILE_UNIT + "; null as above.")
    p99: float | None = Field(description="99th percentile " + PERCENTILE_UNIT + "; null as above.")


class SweepPercentiles(ResponseModel):
    max_abs_alpha_x_rad: Percentiles = Field(description="Of max |alpha_x| over each run (rad).")
    max_abs_alpha_y_rad: Percentiles = Field(description="Of max |alpha_y| over each run (rad).")
    max_abs_alpha_z_rad: Percentiles = Field(description="Of max |alpha_z| over each run (rad).")
    max_rotation_rad: Percentiles = Field(description="Of the largest rotation from LVLH over each run (rad).")
    jacobi_relative_drift: Percentiles = Field(
        description="Of max |J - J0| / max |J| over each run (dimensionless); null entries where J is not conserved "
        "(a damper).")
    max_rotation_last_orbit_rad: Percentiles | None = Field(
        None, description=DAMPED + "of the largest rotation from LVLH over each run's last orbit (rad).")
    settling_time_s: Percentiles | None = Field(
        None, description=DAMPED + "of the settling time of the runs that left threshold_deg and settled back "
        "within it (s); a run that never left it (the outcome bounded) has no settling time and is not counted; "
        "null entries when no run left and settled.")
    jacobi_relative_decrease: Percentiles | None = Field(
        None, description=DAMPED + "of (J0 - J_end) / max |J| over each run (dimensionless).")


class RunMetrics(ResponseModel):
    """One run's metrics as the run table writes them (null where the run has none)."""

    inertia_x_kg_m2: float | None = Field(description="Principal moment the run used (kg m^2).")
    inertia_y_kg_m2: float | None = Field(description="Principal moment the run used (kg m^2).")
    inertia_z_kg_m2: float | None = Field(description="Principal moment the run used (kg m^2).")
    integrator_success: bool | None = Field(description="The integrator finished.")
    max_abs_alpha_x_rad: float | None = Field(description="max |alpha_x| over the samples (rad).")
    max_abs_alpha_y_rad: float | None = Field(description="max |alpha_y| over the samples (rad).")
    max_abs_alpha_z_rad: float | None = Field(description="max |alpha_z| over the samples (rad).")
    max_rotation_rad: float | None = Field(description="Largest rotation angle from LVLH, 2 acos |q0| (rad).")
    bounded: bool | None = Field(description="Finished and never further than threshold_deg from LVLH.")
    linear_verdict: Verdict | None = Field(description="stable, neutral or unstable: the linear model's verdict.")
    region_id: int | None = Field(description="Region of the Kx-Ky diagram, 1-8, 0 on a boundary (code).")
    jacobi_relative_drift: float | None = Field(description="max |J - J0| / max |J| over the run (dimensionless).")
    steps: int | None = Field(description="Accepted integrator steps (count).")
    max_rotation_last_orbit_rad: float | None = Field(
        None, description=DAMPED + "the largest rotation from LVLH over the run's last orbit (rad).")
    settled: bool | None = Field(
        None, description=DAMPED + "the rotation stayed at or below threshold_deg from some sample to the end.")
    settling_time_s: float | None = Field(
        None, description=DAMPED + "the time of that sample (s); null when the run did not settle.")
    jacobi_relative_decrease: float | None = Field(
        None, description=DAMPED + "(J0 - J_end) / max |J| (dimensionless); null without a damper.")
    jacobi_monotone: bool | None = Field(
        None, description=DAMPED + "J never rose between samples beyond integration error; null without a damper.")


class WorstRun(ResponseModel):
    run: int = Field(description="Run index in the sweep (count from 0).")
    inputs: dict[str, float | None] = Field(
        description="The run's drawn inputs by name, SI unit in the name (kg m^2, rad, rad/s).")
    metrics: RunMetrics = Field(description="The run's metrics.")
    rerun: SimulateRequest = Field(description="A /v1/simulate body that reruns this run on its own.")


class RunError(ResponseModel):
    run: int = Field(description="Run index in the sweep (count from 0).")
    message: str = Field(description="Why the run has no metrics (a non-physical draw, a rate above the limit).")


class GridPointSummary(ResponseModel):
    point: int = Field(description="Grid point index (count from 0).")
    first_run: int = Field(description="Index of its first run (count from 0).")
    outcomes: GridPointOutcomes = Field(description="Its probabilities over its own runs.")
    inputs: dict[str, float] = Field(description="The grid quantities at this point, SI unit in the name.")


class SweepSummary(ResponseModel):
    """What a finished sweep found (core.sweep.runs.summarise)."""

    runs: int = Field(description="Runs in the sweep (count).")
    runs_with_metrics: int = Field(description="Runs that produced metrics (count).")
    runs_with_errors: int = Field(
        description="Non-physical draws and rates above the limit (count): left out of every denominator.")
    integrator_failures: int = Field(description="Runs whose integrator stopped early (count).")
    confidence: float = Field(description="Confidence of the Clopper-Pearson intervals (dimensionless).")
    outcomes: SweepOutcomes = Field(description="Probability of each outcome over the runs with metrics.")
    percentiles: SweepPercentiles = Field(description="Percentiles of each metric over the runs with metrics.")
    worst_runs: list[WorstRun] = Field(description="The runs with the largest rotation from LVLH, largest first.")
    first_errors: list[RunError] = Field(description="The first runs (at most 10) without metrics, and why.")
    grid_points: list[GridPointSummary] = Field(
        description="Per-point probabilities when the sweep has a grid (else empty), at most 1000 points.")


class JobHeadOut(ResponseModel):
    """The fields every job starts with (a sweep's, an optimisation's): app.sweeps.job_http.job_head."""

    id: str = Field(description="Job id.")
    state: State = Field(description="queued, running, done, failed, cancelled or interrupted.")
    created_at: float = Field(description="Submission time (Unix time, s).")
    started_at: float | None = Field(description="When it (last) started running (Unix time, s).")
    finished_at: float | None = Field(description="When it reached a final state (Unix time, s).")
    backend: str | None = Field(description="Where it runs: local process pool, inline, or a Dask scheduler.")
    resumed: int = Field(description="Times it was resumed after a server restart (count).")


class SweepJob(JobHeadOut):
    """A sweep job: its state, progress and, when done, its summary."""

    progress: ProgressOut = Field(description="Runs done of total, rate, time left.")
    error: str | None = Field(description="Why it failed, if it did.")
    spec: SweepRequest = Field(description="The specification as submitted (with defaults filled in).")
    summary: SweepSummary | None = Field(
        description="When done: what the sweep found; null until then (and for failed or cancelled sweeps)."
    )
    links: dict[str, str] = Field(description="URLs of this job and its run table.")


class SweepList(ResponseModel):
    """The caller's sweeps (with API keys, only those its key created), newest first."""

    sweeps: list[SweepJob] = Field(description="The sweeps, newest first (at most limit).")
    next: str | None = Field(None, description="The next page (a path with its query), or null on the last page.")
