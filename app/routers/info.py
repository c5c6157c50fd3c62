"""GET /v1/info: version, constants, conventions and this server's limits."""

from fastapi import APIRouter, Request

from core import __version__ as core_version
from core.constants import BODIES
from core.linear.rigid_body import MODELS
from core.simulation.inputs import TORQUES
from core.stability.classification import BOUNDARY_TOL, REGION_NAMES

from .. import __version__
from ..schemas.base import KM, KM3
from ..schemas.errors import AUTH_RESPONSES
from ..schemas.info import BodyConstants, InfoResponse, LimitsOut, ModelsOut
from ..schemas.results import conventions
from ..schemas.simulate import Model

router = APIRouter(prefix="/v1", tags=["info"])


@router.get(
    "/info",
    operation_id="info-get",
    summary="Read the service's version, physical constants, conventions and limits.",
    response_model=InfoResponse,
    responses=AUTH_RESPONSES,
)
async def info(request: Request) -> InfoResponse:
    """Service and core version, physical constants, conventions and limits."""
    s = request.app.state.settings
    return InfoResponse(
        name="gg-attitude",
        version=__version__ if __version__ == core_version else f"{__version__} (core {core_version})",
        api_version="v1",
        conventions=conventions(),
        default_body="earth",
        bodies={name: BodyConstants(mu_km3_s2=mu / KM3, radius_km=r / KM) for name, (mu, r) in BODIES.items()},
        boundary_tol=BOUNDARY_TOL,
        region_names={str(k): v for k, v in REGION_NAMES.items()},
        models=ModelsOut(stability=list(MODELS), simulate=list(Model.__args__), torque=list(TORQUES)),
        limits=LimitsOut(**{name: getattr(s, name) for name in LimitsOut.model_fields if name != "api_key_required"},
                         api_key_required=bool(s.api_keys)),
    )
