"""POST /v1/linear-model: state matrix, eigen-decomposition and characteristic polynomials."""

from typing import Annotated

import numpy as np
from fastapi import APIRouter, Body, Request

from core.body.inertia import k_parameters
from core.gyrostat.model import block_states
from core.linear.rigid_body import STATE_NAMES, STATE_UNITS, linear_model
from core.stability.analysis import DesignAnalysis

from ..compute import run_heavy
from ..design_analysis import analyse_request
from ..eccentric_output import eccentric_linear_model_response
from ..errors import RequestError
from ..schemas.errors import ERROR_RESPONSES
from ..schemas.gyrostat import damping_fields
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

router = APIRouter(prefix="/v1", tags=["linear-model"])


def linear_model_response(req, principal, orbit, lm, state_names, state_units,
                          analysis: DesignAnalysis) -> LinearModelResponse:
    """The rigid body's linear model (core.linear.rigid_body.linear_model), with the added fields of no wheel."""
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
        verdict=analysis.verdict,
        modes=[ModeOut.from_core(m) for m in lm.modes],
        **damping_fields(analysis.damping),
    )


def eigenvectors_out(a, eigenvalues) -> list[EigenvectorOut]:
    """One unit eigenvector of A per eigenvalue (in that order), phase fixed as in core.linear.rigid_body."""
    w, v = np.linalg.eig(a)
    used = np.zeros(w.size, dtype=bool)
    out = []
    for target in eigenvalues:
        i = int(np.argmin(np.abs(w - target) + np.where(used, np.inf, 0.0)))
        used[i] = True
        vj = v[:, i]
        k = int(np.argmax(np.abs(vj)))
        vj = vj * (abs(vj[k]) / vj[k]) if vj[k] != 0 else vj
        out.append(EigenvectorOut(eigenvalue=Complex.of(target), re=(vj.real + 0.0).tolist(),
                                  im=(vj.imag + 0.0).tolist()))
    return out


def gyrostat_linear_model_response(req, principal, orbit, analysis: DesignAnalysis) -> LinearModelResponse:
    """/v1/linear-model with a wheel or a damper: core.gyrostat's state matrix (6 + 3 states with the sphere)."""
    gm = analysis.gyrostat
    kx, ky, kz = (float(v) for v in k_parameters(*principal.moments_kg_m2))
    a = np.asarray(gm.state_matrix, dtype=float)
    ry, pitch = block_states(gm.damper)
    names = list(gm.state_names)
    units = ["rad"] * 3 + ["rad/s"] * (len(names) - 3)

    def poly(ix) -> PolynomialOut:
        states = ", ".join(names[i] for i in ix)
        return PolynomialOut(expression=f"det(lambda E - A_block), block of the states {states}",
                             coefficients=[float(c) for c in np.real(np.poly(a[np.ix_(ix, ix)]))])

    return LinearModelResponse(
        conventions=conventions(), model="gravity_gradient", inertia=InertiaOut.from_core(principal, req.inertia_kg_m2),
        orbit=OrbitOut.from_core(orbit), mean_motion_rad_s=gm.mean_motion_rad_s, k=KParameters(kx=kx, ky=ky, kz=kz),
        state_names=names, state_units=units, state_equation=f"x' = A x, x = [{', '.join(names)}]",
        state_matrix=a.tolist(), eigenvalues=[Complex.of(z) for z in gm.eigenvalues],
        eigenvectors=eigenvectors_out(a, gm.eigenvalues),
        characteristic_polynomials=PolynomialsOut(roll_yaw=poly(ry), pitch=poly(pitch)),
        verdict=analysis.verdict, modes=[], **damping_fields(analysis.damping),
    )


@router.post(
    "/linear-model",
    operation_id="linear-model-compute",
    summary="Build the linearised state matrix with its eigenvalues and eigenvectors.",
    response_model=LinearModelResponse,
    responses={
        200: {
            "description": "LinearModelResponse about LVLH on a circular orbit; EccentricLinearModelOut (model "
                           "eccentric_periodic_pitch, as POST /v1/eccentric/linear-model answers) on an eccentric one.",
            "content": {"application/json": {"schema": {"oneOf": [
                {"$ref": "#/components/schemas/LinearModelResponse"},
                {"$ref": "#/components/schemas/EccentricLinearModelOut"},
            ]}}},
        },
        **ERROR_RESPONSES,
    },
)
async def linear_model_route(
    request: Request,
    req: Annotated[LinearModelRequest, Body(openapi_examples=STABILITY_EXAMPLES)],
) -> LinearModelResponse:
    """The 6x6 state matrix of the linearised motion about LVLH, its eigenvalues and eigenvectors.

    With a pitch wheel and/or a damper: core.gyrostat.model's state matrix (9x9 with a spherical damper), all its
    eigenvalues, damped modes, settling time and `asymptotically_stable` beside `verdict`.

    On an eccentric orbit (eccentricity with perigee_altitude_km): the periodic 6x6 A(nu) of the motion
    linearised about the periodic pitch libration, sampled over one orbit, its monodromy matrix and Floquet
    multipliers (model eccentric_periodic_pitch; fields as /v1/eccentric documents them).
    """
    principal = core_inertia(req.inertia_kg_m2)
    orbit = req.orbit.to_core(allow_eccentric=True)
    if not orbit.is_circular:  # linearised about the periodic pitch libration
        if req.has_wheel_or_damper():
            raise RequestError("a wheel or a damper is analysed on circular orbits: expected eccentricity 0, found "
                               f"{orbit.eccentricity:g}", field="orbit")
        return await run_heavy(request, eccentric_linear_model_response, req, principal, orbit)
    analysis = analyse_request(req, principal.moments_kg_m2, orbit.mean_motion_rad_s)
    if analysis.gyrostat is not None:
        return gyrostat_linear_model_response(req, principal, orbit, analysis)
    lm = linear_model(principal.moments_kg_m2, orbit.mean_motion_rad_s, req.model)
    return linear_model_response(req, principal, orbit, lm, STATE_NAMES, STATE_UNITS, analysis)
