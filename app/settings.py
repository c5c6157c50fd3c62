"""Service settings: one class, read from the environment with the prefix ``GG_``.

Every limit carries its unit in the name (``max_body_bytes``) or is a plain count
(``max_samples``). ``GG_CORS_ORIGINS`` takes a comma-separated list or a JSON list.
"""

from typing import Annotated

from pydantic import Field, field_validator
from pydantic_settings import BaseSettings, NoDecode, SettingsConfigDict


class Settings(BaseSettings):
    """Limits and switches of one running service (environment variables ``GG_<NAME>``)."""

    model_config = SettingsConfigDict(env_prefix="GG_", extra="ignore", frozen=True)

    max_samples: int = Field(
        100_001, ge=2, description="Most samples one /v1/simulate request may ask for (count)."
    )
    max_orbits: float = Field(
        1000.0, gt=0, description="Longest simulated duration, in orbital periods (orbits)."
    )
    max_rate_rad_s: float = Field(
        0.1, gt=0, description="Largest initial Euler angle rate |alpha_dot| accepted by /v1/simulate (rad/s)."
    )
    max_map_points: int = Field(
        250_000, ge=1, description="Most (Kx, Ky) points one /v1/stability-map request may classify (count)."
    )
    max_point_masses: int = Field(
        10_000, ge=1, description="Most point masses in one /v1/torque request (count)."
    )
    max_body_bytes: int = Field(
        1_048_576, ge=1, description="Largest accepted request body (bytes); larger bodies get 413."
    )
    # --- mission-design tools (/v1/batch, /v1/robustness) ---
    max_batch_rows: int = Field(
        100_000, ge=1, description="Most designs (rows) in one /v1/batch/stability request (count)."
    )
    max_batch_body_bytes: int = Field(
        16_777_216, ge=1,
        description="Largest accepted request body on /v1/batch/* (bytes), instead of GG_MAX_BODY_BYTES; "
                    "larger gets 413.",
    )
    max_robustness_orbits: float = Field(
        20.0, gt=0, description="Longest simulation of one /v1/robustness bounded-motion run (orbits)."
    )
    min_robustness_angle_tol_rad: float = Field(
        1e-4, gt=0,
        description="Finest bisection tolerance on initial angles a /v1/robustness request may ask for (rad).",
    )
    max_robustness_runs: int = Field(
        200, ge=1, description="Most nonlinear simulations one /v1/robustness request may plan (count)."
    )
    max_monte_carlo_work: int = Field(
        20_000_000, ge=1, description="Most work one /v1/pointing-budget Monte Carlo may need, by the server's "
        "estimate (app.cost.monte_carlo_work): plain rigid-body integrator step attempts, about 1 us each (count)."
    )
    compute_threads: int = Field(
        2, ge=1, description="Worker threads for heavy work (simulate, stability maps) (count)."
    )
    compute_analysis_threads: int = Field(
        1, ge=0, description="Extra worker threads for the heavy requests that never integrate (equilibria, maps, "
        "batches, designs), used when every worker is busy, so that queued simulations do not hold them "
        "up; 0: none (count)."
    )
    compute_nice: int = Field(
        5, ge=0, le=19, description="Nice value added to the main compute workers' threads (Linux, per thread), "
        "so the event loop and the analysis lane get the CPU first while simulations run; 0: none (count)."
    )
    max_queued_jobs: int = Field(
        32, ge=0, description="Heavy requests allowed to wait for a worker; beyond this 503 (count)."
    )
    max_integrator_steps: int = Field(
        1_000_000, ge=1,
        description=(
            "Most integrator steps a nonlinear /v1/simulate request may need, by the server's estimate from "
            "its orbits, rtol, rates and eccentricity (count); the integrator stops at twice this."
        ),
    )
    compute_timeout_s: float = Field(
        30.0, gt=0,
        description="Wall-clock limit of one heavy request, waiting for a worker included (s); beyond it 503.",
    )
    api_keys: Annotated[list[str], NoDecode] = Field(
        default_factory=list, repr=False,
        description=(
            "API keys, comma-separated or a JSON list, each a secret or name:secret (the name, never the "
            "secret, appears in logs and metrics); when set, every /v1 request needs exactly one "
            "(Authorization: Bearer <key> or X-API-Key: <key>) and each sweep belongs to the key that created it. "
            "Empty: no authentication."
        ),
    )
    access_log: bool = Field(
        True, description="Write one JSON line per request to the app.access logger (standard output)."
    )
    cors_origins: Annotated[list[str], NoDecode] = Field(
        default_factory=list,
        description="Origins allowed by CORS, e.g. https://dash.example.org; empty disables CORS.",
    )
    warm_up: bool = Field(
        True, description="Compile the nonlinear integrator at start-up (core.simulation.nonlinear.warm_up)."
    )
    # --- sweeps (/v1/sweeps) ---
    sweeps_db_path: str = Field(
        "~/.local/state/gg-attitude/sweeps.sqlite3",
        description="SQLite file holding sweep jobs and their results; created on the first sweep.",
    )
    dask_scheduler: str | None = Field(
        None, description="Address of a Dask scheduler (tcp://host:8786); sweeps then run there, else locally.",
    )
    sweep_workers: int | None = Field(
        None, ge=0,
        description="Worker processes of the local sweep backend (count); default the CPUs available, 0 runs "
        "chunks in the server process (no pool).",
    )
    sweep_chunk_runs: int = Field(
        256, ge=1, le=100_000, description="Runs per chunk of work (count); fewer when the cost estimate of a run "
        "says a chunk would take more than a tenth of GG_SWEEP_SLICE_S.")
    sweep_chunk_retries: int = Field(
        3, ge=0, description="Times a chunk is resubmitted when its worker dies (count); then the sweep fails."
    )
    max_sweep_runs: int = Field(1_000_000, ge=1, description="Most runs one sweep may ask for (count).")
    max_optimize_work: int = Field(
        500_000_000, ge=1, description="Most work the nonlinear settling runs of one /v1/design/optimize job with "
        "magnetics may need in all, by the server's estimate (app.cost.optimize_evaluation_work times the "
        "evaluations): plain rigid-body integrator step attempts, 3 to 4 us each with the rest of an evaluation "
        "(benchmarks/optimize_magnetics.py) (count).")
    max_queued_sweeps: int = Field(
        16, ge=1, description="Sweeps allowed to be queued or running at once; beyond this 429 with Retry-After "
        "(count)."
    )
    sweeps_resume: bool = Field(
        True, description="At start-up, resume sweeps a stopped server left unfinished (else mark them interrupted).",
    )
    max_queued_sweeps_per_key: int = Field(
        4, ge=1, description="When GG_API_KEYS is set: sweeps one key may have queued or running at once; beyond "
        "this 429 with Retry-After (count).",
    )
    sweep_slice_s: float = Field(
        30.0, gt=0, description="When another key has a sweep queued, a running sweep yields the backend after "
        "this long and queues again behind it (s); its finished chunks are kept, its running ones get a quarter "
        "of this to finish and are then stopped (run again later). Chunks are cut to take about a tenth of it.",
    )
    # --- retention of sweeps ---
    sweeps_keep_s: float = Field(
        7 * 86400.0, gt=0, description="Finished sweeps are purged this long after they finished (s).",
    )
    sweeps_keep_bytes: int = Field(
        1 << 30, ge=0, description="Budget for the inputs and results of finished sweeps (bytes); beyond it the "
        "oldest finished sweeps are purged first.",
    )
    sweeps_vacuum_min_bytes: int = Field(
        16 << 20, ge=0, description="The sweeps database is vacuumed when at least this much of it, and a quarter "
        "of the file, is free space (bytes).",
    )
    sweeps_recreate_corrupt_db: bool = Field(
        False, description="When the sweeps database cannot be opened or fails its integrity check, it is moved "
        "aside; true: start a fresh one at once, false: sweeps answer 503 until an operator acts.",
    )
    # --- the HTTP server (python -m app.server, gg-attitude serve) ---
    header_timeout_s: float = Field(
        30.0, gt=0, le=600, description="Time a client has to send a request's headers (s); then 408 and the "
        "connection is closed.",
    )
    body_timeout_s: float = Field(
        60.0, gt=0, le=3600, description="Time a client has to send a request's whole body, from its headers (s); "
        "then 408 and the connection is closed.",
    )
    max_buffered_body_bytes: int = Field(
        64 << 20, ge=1, description="Request bodies held in memory across all connections at once (bytes); a "
        "body that does not fit gets 503 with Retry-After.",
    )
    keep_alive_timeout_s: float = Field(5.0, gt=0,
                                        description="Idle time before a keep-alive connection is closed (s).")
    shutdown_grace_s: float = Field(
        20.0, gt=0, le=300, description="After SIGTERM, time given to requests in flight before they are cancelled "
        "and the server exits (s).",
    )
    max_compute_per_key: int = Field(
        8, ge=1, description="When GG_API_KEYS is set: heavy requests one key may have running or waiting for a "
        "worker at once; beyond this 503 (count).",
    )

    @field_validator("cors_origins", "api_keys", mode="before")
    @classmethod
    def _split_origins(cls, value):
        if isinstance(value, str):
            text = value.strip()
            if text.startswith("["):
                import json

                return json.loads(text)
            return [part.strip() for part in text.split(",") if part.strip()]
        return value
