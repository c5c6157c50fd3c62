"""POST /v1/linear-model: state matrix, eigen-decomposition and characteristic polynomials."""

from typing import Annotated

import numpy as np
from fastapi import APIRouter, Body, Request

from core.linear import STATE_NAMES, STATE_UNITS, linear_model

from ..compute import run_heavy
from ..schemas.errors import ERROR_RESPONSES
from ..schemas.inertia import InertiaOut, core_inertia
from ..schemas.orbit import OrbitOut
from ..schemas.results import Complex, KParameters, ModeOut, conventions
from ..schemas.stability import (
    STABILITY_EXAMPLES,
    EigenvectorOut,
    LinearModelRequest,
    LinearModelResponse,
    PolynomialOut,
    PolynomialsOut,
)
from . import eccentric

router = APIRouter(prefix="/v1", tags=["linear-model"])


def linear_model_response(req, principal, orbit, lm, state_names, state_units) -> LinearModelResponse:
    kx, ky, kz = lm.k
    gg = lm.model == "gravity_gradient"
    vec = np.asarray(lm.eigenvectors)
    return LinearModelResponse(
        conventions=conventions(),
        model=lm.model,
        inertia=InertiaOut.from_core(principal, req.inertia_kg_m2),
        orbit=OrbitOut.from_core(orbit),
        mean_motion_rad_s=lm.mean_motion_rad_s,
        k=KParameters(kx=kx, ky=ky, kz=kz),
        state_names=list(state_names),
        state_units=list(state_units),
        state_equation="x' = A x, x = [alpha_x, alpha_y, alpha_z, alpha_dot_x, alpha_dot_y, alpha_dot_z]",
        state_matrix=np.asarray(lm.state_matrix, dtype=float).tolist(),
        eigenvalues=[Complex.of(z) for z in lm.eigenvalues],
        eigenvectors=[
            EigenvectorOut(
                eigenvalue=Complex.of(lm.eigenvalues[j]),
                re=(vec[:, j].real + 0.0).tolist(),
                im=(vec[:, j].imag + 0.0).tolist(),
            )
            for j in range(vec.shape[1])
        ],
        characteristic_polynomials=PolynomialsOut(
            roll_yaw=PolynomialOut(
                expression=(
                    "lambda^4 + n^2 (1 + 3Ky + KxKy) lambda^2 + 4 n^4 KxKy" if gg
                    else "lambda^4 + n^2 (1 + KxKy) lambda^2 + n^4 KxKy"
                ),
                coefficients=[float(c) for c in lm.polynomials.roll_yaw],
            ),
            pitch=PolynomialOut(
                expression="lambda^2 + 3 n^2 Kz" if gg else "lambda^2",
                coefficients=[float(c) for c in lm.polynomials.pitch],
            ),
        ),
        modes=[ModeOut.from_core(m) for m in lm.modes],
    )


@router.post(
    "/linear-model",
    operation_id="linear-model-compute",
    summary="Build the linearised state matrix with its eigenvalues and eigenvectors.",
    response_model=LinearModelResponse,
    responses=ERROR_RESPONSES,
)
async def linear_model_route(
    request: Request,
    req: Annotated[LinearModelRequest, Body(openapi_examples=STABILITY_EXAMPLES)],
) -> LinearModelResponse:
    """The 6x6 state matrix of the linearised motion about LVLH, its eigenvalues and eigenvectors.

    On an eccentric orbit (eccentricity with perigee_altitude_km): the periodic 6x6 A(nu) of the motion
    linearised about the periodic pitch libration, sampled over one orbit, its monodromy matrix and Floquet
    multipliers (model eccentric_periodic_pitch; fields as /v1/eccentric documents them).
    """
    principal = core_inertia(req.inertia_kg_m2)
    orbit = req.orbit.to_core(allow_eccentric=True)
    if not orbit.is_circular:  # linearised about the periodic pitch libration (issue 17)
        return await run_heavy(request, eccentric.linear_model_response, req, principal, orbit)
    lm = linear_model(principal.moments_kg_m2, orbit.mean_motion_rad_s, req.model)
    return linear_model_response(req, principal, orbit, lm, STATE_NAMES, STATE_UNITS)
