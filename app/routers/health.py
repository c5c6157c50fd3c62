"""GET /healthz: liveness, served on the event loop (never waits for a worker).

The process is alive while it answers (always 200, so an orchestrator does not restart a server
whose stateless endpoints work); ``status`` is ``degraded`` when a part is unavailable, e.g. the
sweeps database was moved aside, with the reason per part."""

from fastapi import APIRouter, Request

from ..schemas.info import HealthResponse
from ..sweeps.runner import service_for

router = APIRouter(tags=["health"])


@router.get("/healthz", operation_id="health-check",
            summary="Report that the service is alive, or which part is degraded.",
            response_model=HealthResponse, response_model_exclude_none=True)
async def healthz(request: Request) -> HealthResponse:
    """Liveness probe: {"status": "ok"}, or {"status": "degraded", "degraded": {part: reason}}."""
    sweeps = service_for(request.app).health()
    if sweeps is not None:
        return HealthResponse(status="degraded", degraded={"sweeps": sweeps})
    return HealthResponse(status="ok")
