"""POST /v1/equilibria: every attitude a gyrostat can hold fixed in LVLH, each with its linear verdict."""

from typing import Annotated

import numpy as np
from fastapi import APIRouter, Body, Request

from core.attitude.frames import euler_123_from_dcm, quaternion_from_dcm
from core.body.body_axes import dcm_to_given, vectors_to_given, vectors_to_principal
from core.body.inertia import PrincipalInertia
from core.gyrostat.equilibria import Equilibria, equilibria
from core.gyrostat.model import damper_in_principal_axes
from core.orbit import Orbit

from ..compute import run_heavy
from ..schemas.errors import HEAVY_RESPONSES
from ..schemas.gyrostat import (
    EQUILIBRIA_EXAMPLES,
    DampedModeOut,
    EquilibriaRequest,
    EquilibriaResponse,
    EquilibriumOut,
)
from ..schemas.inertia import InertiaOut, core_inertia
from ..schemas.orbit import OrbitOut
from ..schemas.results import Complex, conventions

router = APIRouter(prefix="/v1", tags=["gyrostat"])


def equilibria_response(req: EquilibriaRequest, principal: PrincipalInertia, orbit: Orbit, result: Equilibria
                        ) -> EquilibriaResponse:
    """The response of one request from core.gyrostat.equilibria's result (no unit conversion: all SI)."""
    given = np.asarray(principal.dcm_body_from_given, dtype=float)
    in_given = req.body_axes == "given"
    out = []
    for e in result.equilibria:
        a_principal = e.dcm_body_from_lvlh
        a = dcm_to_given(a_principal, given) if in_given else a_principal  # of the vectors_in axes
        out.append(EquilibriumOut(
            quaternion_body_from_lvlh=quaternion_from_dcm(a).tolist() if in_given else e.quaternion.tolist(),
            euler_123_deg=np.degrees(euler_123_from_dcm(a) if in_given else e.alpha_123_rad).tolist(),
            dcm_body_from_lvlh=a.tolist(),
            radial_in_body=a[:, 0].tolist(),
            orbit_normal_in_body=a[:, 2].tolist(),
            quaternion_given_from_lvlh=quaternion_from_dcm(given.T @ a_principal).tolist(),
            nominal=bool(np.max(np.abs(a_principal - np.eye(3))) <= 1e-12),
            verdict=e.verdict,
            eigenvalues=[Complex.of(v) for v in e.eigenvalues],
            modes=[DampedModeOut.from_core(m) for m in e.modes],
            residual=e.residual,
            singular=e.singular,
            stability_kind=e.stability_kind,
            jacobian_smallest_singular_value=1.0 / e.condition,
            found_by_symmetry=e.by_symmetry,
        ))
    wheel = vectors_to_given(result.wheel_momentum_n_m_s, given) if in_given else result.wheel_momentum_n_m_s
    return EquilibriaResponse(
        conventions=conventions(), vectors_in=req.body_axes, inertia=InertiaOut.from_core(principal, req.inertia_kg_m2),
        orbit=OrbitOut.from_core(orbit), mean_motion_rad_s=result.mean_motion_rad_s,
        wheel_momentum_n_m_s=np.asarray(wheel, dtype=float).tolist(), count=len(out), method=result.method,
        paths_tracked=result.paths_tracked, paths_converged=result.paths_converged, complete=result.complete,
        complex_solutions=result.complex_solutions, equilibria=out,
    )


@router.post("/equilibria", operation_id="equilibria-compute", response_model=EquilibriaResponse,
             responses=HEAVY_RESPONSES,
             summary="List every attitude a body with a wheel can hold fixed in LVLH, with its linear verdict.")
async def equilibria_route(
    req: Annotated[EquilibriaRequest, Body(openapi_examples=EQUILIBRIA_EXAMPLES)], request: Request
) -> EquilibriaResponse:
    """Every relative equilibrium (quaternion, 1-2-3 angles), found by homotopy continuation over all 64 paths."""
    orbit = req.orbit.to_core()
    principal = core_inertia(req.inertia_kg_m2)
    damper = None if req.damper is None else req.damper.to_core()
    wheel = req.wheel_momentum_n_m_s
    if req.body_axes == "given":  # the wheel and damper in principal axes (docs/physics.md#structure-axes)
        damper = damper_in_principal_axes(damper, principal.dcm_body_from_given)
        wheel = None if wheel is None else vectors_to_principal(wheel, principal.dcm_body_from_given).tolist()

    def work() -> EquilibriaResponse:
        result = equilibria(principal.moments_kg_m2, orbit.mean_motion_rad_s, wheel, damper)
        return equilibria_response(req, principal, orbit, result)

    return await run_heavy(request, work)
