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
    compute_threads: int = Field(
        2, ge=1, description="Worker threads for heavy work (simulate, stability maps) (count)."
    )
    max_queued_jobs: int = Field(
        32, ge=0, description="Heavy requests allowed to wait for a worker; beyond this 503 (count)."
    )
    cors_origins: Annotated[list[str], NoDecode] = Field(
        default_factory=list,
        description="Origins allowed by CORS, e.g. https://dash.example.org; empty disables CORS.",
    )
    warm_up: bool = Field(
        True, description="Compile the nonlinear integrator at start-up (core.nonlinear.warm_up, if present)."
    )

    @field_validator("cors_origins", mode="before")
    @classmethod
    def _split_origins(cls, value):
        if isinstance(value, str):
            text = value.strip()
            if text.startswith("["):
                import json

                return json.loads(text)
            return [part.strip() for part in text.split(",") if part.strip()]
        return value
