"""/healthz and /v1/info."""

from typing import Literal

from pydantic import Field

from .base import ResponseModel
from .results import Conventions


class HealthResponse(ResponseModel):
    status: Literal["ok", "degraded"] = Field(
        description="ok, or degraded when a part (e.g. sweeps) is unavailable while the rest serves requests.")
    degraded: dict[str, str] = Field(  # absent, never null, when ok (the route excludes None)
        None, json_schema_extra=lambda schema: schema.pop("default", None),
        description="Only when degraded: each part that is unavailable and why, e.g. {\"sweeps\": \"...\"}.")


class BodyConstants(ResponseModel):
    mu_km3_s2: float = Field(description="Gravitational parameter (km^3/s^2).")
    radius_km: float = Field(description="Equatorial radius (km).")


class LimitsOut(ResponseModel):
    """Limits of this server (settings, environment `GG_<NAME>`)."""

    max_samples: int = Field(description="Most samples per simulation (count).")
    max_orbits: float = Field(description="Longest simulation (orbits).")
    max_rate_rad_s: float = Field(description="Largest initial Euler angle rate (rad/s).")
    max_map_points: int = Field(description="Most points per stability map (count).")
    max_point_masses: int = Field(description="Most point masses per torque request (count).")
    max_body_bytes: int = Field(description="Largest request body (bytes).")
    max_batch_rows: int = Field(description="Most designs per /v1/batch/stability request (count).")
    max_batch_body_bytes: int = Field(description="Largest request body on /v1/batch/* (bytes).")
    max_robustness_orbits: float = Field(description="Longest /v1/robustness bounded-motion run (orbits).")
    min_robustness_angle_tol_rad: float = Field(description="Finest /v1/robustness angle tolerance (rad).")
    max_robustness_runs: int = Field(description="Most nonlinear runs one /v1/robustness request may plan (count).")
    compute_threads: int = Field(description="Worker threads for heavy requests (count).")
    max_queued_jobs: int = Field(description="Heavy requests allowed to wait for a worker (count).")
    max_integrator_steps: int = Field(
        description="Most estimated integrator steps per nonlinear simulation (count)."
    )
    compute_timeout_s: float = Field(description="Wall-clock limit of one heavy request (s).")
    api_key_required: bool = Field(description="Whether /v1 requests need an API key (GG_API_KEYS set).")


class ModelsOut(ResponseModel):
    stability: list[str] = Field(description="Models of /v1/stability and /v1/linear-model.")
    simulate: list[str] = Field(description="Models of /v1/simulate.")
    torque: list[str] = Field(description="External torques of /v1/simulate.")


class InfoResponse(ResponseModel):
    name: str = Field(description="Service name.")
    version: str = Field(description="Service version.")
    api_version: str = Field(description="Version of the HTTP API (path prefix).")
    conventions: Conventions = Field(description="Conventions of every endpoint.")
    default_body: str = Field(
        description="Central body used when the orbit gives no body, mu_km3_s2 or body_radius_km.")
    bodies: dict[str, BodyConstants] = Field(
        description="Constants of known central bodies (km^3/s^2, km); an orbit chooses one by name (orbit.body).")
    boundary_tol: float = Field(description="Default half-width of a stability-diagram boundary (dimensionless).")
    region_names: dict[str, str] = Field(description="Stability-diagram region id (code) -> name.")
    models: ModelsOut = Field(description="Model names accepted by the endpoints.")
    limits: LimitsOut = Field(description="Limits of this server.")
