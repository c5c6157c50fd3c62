"""What a sweep job and an optimisation job say alike over HTTP: the job's head fields, its rate and time
left, and the responses of the endpoints that create, find and delete one (app.routers.sweeps,
app.routers.optimize). Each router adds its own progress counts, result and links."""

from typing import Any

from ..schemas.errors import ERROR_RESPONSES, ErrorBody

STORE_UNAVAILABLE: dict[str, Any] = {
    "model": ErrorBody, "description": "The sweeps database is unavailable or damaged (the reason is given)."}


def job_head(job) -> dict:
    """The fields every job body starts with, in their order."""
    return {"id": job.id, "state": job.state, "created_at": job.created_at, "started_at": job.started_at,
            "finished_at": job.finished_at, "backend": job.backend, "resumed": job.resumed}


def job_pace(job) -> tuple[float | None, float | None]:
    """(rate in units per second, time left in s) of a job: the rate while running or done, else None; the time
    left while running (None until a rate is known), 0 when done, else None."""
    rate = job.rate_runs_s if job.state in ("running", "done") else None
    left = job.runs_total - job.runs_done
    eta = (left / rate if rate else None) if job.state == "running" else (0.0 if job.state == "done" else None)
    return rate, eta


def not_found_responses(what: str) -> dict[int | str, dict[str, Any]]:
    """The responses of an endpoint that looks a job up by id: 404 naming ``what`` (a sweep, an optimisation)."""
    return {404: {"model": ErrorBody, "description": f"No {what} with this id (or it belongs to another API key)."},
            503: STORE_UNAVAILABLE, **ERROR_RESPONSES}


def create_responses(quota: str) -> dict[int | str, dict[str, Any]]:
    """The responses of an endpoint that queues a job; ``quota`` says which jobs count against the queue."""
    return {
        202: {"description": "Accepted: the job, queued; poll its links.self. Location names it too."},
        429: {"model": ErrorBody, "description": f"{quota} are already queued or running; retry after Retry-After "
              "seconds.",
              "headers": {"Retry-After": {"schema": {"type": "integer"}, "description": "Seconds to wait (s)."}}},
        503: STORE_UNAVAILABLE,
        **ERROR_RESPONSES,
    }
