"""POST /v1/equilibria: every attitude a gyrostat can hold fixed in LVLH, each with its linear verdict."""

from typing import Annotated

import numpy as np
from fastapi import APIRouter, Body, Request

from core.body.design_axes import design_in_principal_axes, results_in_given_axes
from core.body.inertia import PrincipalInertia
from core.gyrostat.equilibria import Equilibria, equilibria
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
    """The response of one request from core.gyrostat.equilibria's result (no unit conversion: all SI): attitudes
    and the wheel of the principal axes, or with body_axes given of the given axes (core.body.design_axes)."""
    given = results_in_given_axes(result, principal.dcm_body_from_given)  # A_G/LVLH, reported either way
    shown = given if req.body_axes == "given" else result
    out = []
    for e, g, s in zip(result.equilibria, given.equilibria, shown.equilibria, strict=True):
        a = s.dcm_body_from_lvlh
        out.append(EquilibriumOut(
            quaternion_body_from_lvlh=s.quaternion.tolist(),
            euler_123_deg=np.degrees(s.alpha_123_rad).tolist(),
            dcm_body_from_lvlh=a.tolist(),
            radial_in_body=a[:, 0].tolist(),
            orbit_normal_in_body=a[:, 2].tolist(),
            quaternion_given_from_lvlh=g.quaternion.tolist(),
            nominal=bool(np.max(np.abs(e.dcm_body_from_lvlh - np.eye(3))) <= 1e-12),
            verdict=e.verdict,
            eigenvalues=[Complex.of(v) for v in e.eigenvalues],
            modes=[DampedModeOut.from_core(m) for m in e.modes],
            residual=e.residual,
            singular=e.singular,
            stability_kind=e.stability_kind,
            jacobian_smallest_singular_value=1.0 / e.condition,
            found_by_symmetry=e.by_symmetry,
        ))
    return EquilibriaResponse(
        conventions=conventions(), vectors_in=req.body_axes, inertia=InertiaOut.from_core(principal, req.inertia_kg_m2),
        orbit=OrbitOut.from_core(orbit), mean_motion_rad_s=result.mean_motion_rad_s,
        wheel_momentum_n_m_s=np.asarray(shown.wheel_momentum_n_m_s, dtype=float).tolist(), count=len(out),
        method=result.method, paths_tracked=result.paths_tracked, paths_converged=result.paths_converged,
        complete=result.complete, complex_solutions=result.complex_solutions, equilibria=out,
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
        turned = design_in_principal_axes(principal.dcm_body_from_given, wheel_momentum_n_m_s=wheel, damper=damper)
        wheel, damper = turned.wheel_momentum_n_m_s, turned.damper

    def work() -> EquilibriaResponse:
        result = equilibria(principal.moments_kg_m2, orbit.mean_motion_rad_s, wheel, damper)
        return equilibria_response(req, principal, orbit, result)

    return await run_heavy(request, work)
