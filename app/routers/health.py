"""GET /healthz: liveness, served on the event loop (never waits for a worker)."""

from fastapi import APIRouter

from ..schemas.info import HealthResponse

router = APIRouter(tags=["health"])


@router.get(
    "/healthz",
    operation_id="health-check",
    summary="Report that the service is alive.",
    response_model=HealthResponse,
)
async def healthz() -> HealthResponse:
    """Liveness probe: {"status": "ok"} while the process serves requests."""
    return HealthResponse(status="ok")
