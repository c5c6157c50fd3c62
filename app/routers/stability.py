"""POST /v1/stability: linear stability of the nominal LVLH attitude, with an optional pitch wheel and damper."""

from typing import Annotated

import numpy as np
import orjson
from fastapi import APIRouter, Body
from starlette.responses import Response

from core.body.inertia import k_parameters
from core.gyrostat.model import (
    CONDITION_EXPRESSIONS,
    EIGEN_TOL,
    SETTLING_FACTOR,
    WheelNotAlongPitchError,
    block_states,
    gyrostat_conditions,
    gyrostat_linear_model,
    gyrostat_mode_codes,
    rigid_damped_modes,
    verdict_from_eigenvalues,
)
from core.linear.rigid_body import analytic_eigenvalue_list, natural_modes, principal_roots
from core.stability.classification import BOUNDARY_TOL, VERDICTS, classify

from ..errors import RequestError
from ..json_body_route import JsonBodyRoute
from ..responses import JSON
from ..schemas.errors import ERROR_RESPONSES
from ..schemas.gyrostat import DampedModeOut, EigenConditioningOut, damped_mode_fields
from ..schemas.inertia import InertiaOut, core_inertia, given_moments, inertia_fields, moments_fields
from ..schemas.orbit import OrbitOut, orbit_fields
from ..schemas.results import CONVENTIONS, Complex, KParameters, complex_fields, conventions, mode_fields
from ..schemas.stability import (
    STABILITY_EXAMPLES,
    ConditionOut,
    ModeVerdicts,
    RegionOut,
    StabilityRequest,
    StabilityResponse,
)

router = APIRouter(prefix="/v1", tags=["stability"], route_class=JsonBodyRoute)

GYROSTAT_CONDITION_NOTE = ", A = Kx + hz / (n Ix), B = Ky + hz / (n Iy)"
REGION_REASON = (
    "a pitch wheel (hz != 0) moves the stable regions: the classic diagram's region does not apply; conditions "
    "holds the gyrostat's (POST /v1/stability-map with wheel_parameter draws the moved regions)"
)


def gyrostat_model(req, principal, orbit):
    """core.gyrostat.model.gyrostat_linear_model of the request's design, wheel and damper (GG model only)."""
    if req.model != "gravity_gradient":
        raise RequestError(f"a wheel or a damper needs model gravity_gradient, found {req.model}", field="model")
    try:
        return gyrostat_linear_model(principal.moments_kg_m2, orbit.mean_motion_rad_s, req.wheel_momentum_n_m_s,
                                     req.core_damper())
    except WheelNotAlongPitchError as exc:
        raise RequestError(str(exc), field="wheel_momentum_n_m_s") from None


def block_eigenvalues(gm) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues (rad/s) of the roll-yaw and of the pitch block of the gyrostat's state matrix (the stiff
    damper's split found them already)."""
    if gm.block_eigenvalues is not None:
        return gm.block_eigenvalues
    a = np.asarray(gm.state_matrix)
    return tuple(np.linalg.eigvals(a[np.ix_(ix, ix)]) for ix in block_states(gm.damper))


def rigid_fields(moments, n_rad_s: float, model: str, roots=None) -> dict:
    """gyrostat_fields of the rigid body without wheel or damper, for either linear model (plain data).

    roots : core.linear.rigid_body.principal_roots of the design, if the caller has them already."""
    modes = rigid_damped_modes(moments, n_rad_s, model, roots=roots)
    slowest = min(m.decay_rate_1_s for m in modes)  # on-axis roots count as 0
    stable = slowest > EIGEN_TOL * n_rad_s
    return dict(
        wheel_momentum_n_m_s=[0.0, 0.0, 0.0], wheel_parameter=0.0, damper_kind=None, asymptotically_stable=stable,
        slowest_decay_rate_1_s=slowest, settling_time_s=SETTLING_FACTOR / slowest if stable else None,
        damped_modes=[damped_mode_fields(m) for m in modes],
    )


def gyrostat_fields(gm) -> dict:
    """The response fields every design endpoint adds for the wheel and the damper."""
    return dict(
        wheel_momentum_n_m_s=[float(v) for v in gm.wheel_momentum_n_m_s],
        wheel_parameter=gm.wheel_parameter,
        damper_kind=None if gm.damper is None else gm.damper.kind,
        asymptotically_stable=gm.asymptotically_stable,
        slowest_decay_rate_1_s=gm.slowest_decay_rate_1_s,
        settling_time_s=gm.settling_time_s,
        damped_modes=[DampedModeOut.from_core(m) for m in gm.modes],
        eigen_conditioning=None if gm.conditioning is None else EigenConditioningOut.from_core(gm.conditioning),
    )


def model_bytes(model: StabilityResponse) -> Response:
    """The response's JSON, serialised once by its own model: FastAPI's response_model then only documents it
    (returning a Response skips FastAPI validating the model again and serialising it a second way); the bytes
    are those FastAPI writes for the model."""
    return Response(model.__pydantic_serializer__.to_json(model), media_type=JSON)


def stability_response(orbit, result, modes, eigenvalues, inertia: dict, moments, roots=None) -> dict:
    """The StabilityResponse of a rigid body as plain data, in the model's field order.

    inertia : inertia_fields (or moments_fields) of the request's inertia; moments : its principal moments
    (floats); eigenvalues : core.linear.rigid_body.analytic_eigenvalue_list. Serialised as it is (orjson): the bytes are
    those of StabilityResponse(**it).model_dump_json(), without building its 29 models on every request
    (tests/app/test_stability_response.py checks both, for every example and for random designs).
    """
    kx, ky, kz = result.k
    return {
        "conventions": CONVENTIONS,
        "model": result.model,
        "inertia": inertia,
        "orbit": orbit_fields(orbit),
        "mean_motion_rad_s": orbit.mean_motion_rad_s,
        "k": {"kx": kx, "ky": ky, "kz": kz},
        "eigenvalues": [complex_fields(z) for z in eigenvalues],
        "verdict": result.verdict,
        "mode_verdicts": {"pitch": result.pitch, "roll_yaw": result.roll_yaw},
        "region": {"id": result.region_id, "name": result.region_name, "boundaries": list(result.boundaries)},
        "region_reason": None,
        "conditions": [
            {"name": c.name, "expression": c.expression, "value": c.value, "satisfied": c.satisfied}
            for c in result.conditions
        ],
        "failed_conditions": list(result.failed),
        "roll_yaw_divergence": result.roll_yaw_divergence,
        "modes": [mode_fields(m) for m in modes],
        **rigid_fields(moments, orbit.mean_motion_rad_s, result.model, roots),
    }


def gyrostat_stability_response(req, principal, orbit, result, gm) -> StabilityResponse:
    """/v1/stability with a wheel or a damper: verdicts from the gyrostat's conditions or eigenvalues.

    Without a damper the verdicts are the gyrostat conditions' (core.gyrostat.model.GyrostatConditions,
    docs/physics.md#gyrostat-stability); with one, the eigenvalues'. The region of the classic diagram
    only applies with hz = 0.
    """
    n = orbit.mean_motion_rad_s
    kx, ky, kz = result.k
    hz = float(gm.wheel_momentum_n_m_s[2])
    ry_eig, pitch_eig = block_eigenvalues(gm)
    if gm.damper is None:
        _, ry_code = gyrostat_mode_codes(kx, ky, kz, gm.wheel_parameter)
        pitch, roll_yaw = result.pitch, VERDICTS[int(ry_code)]
    elif gm.block_verdicts is not None:  # a stiff damper: real parts of established sign
        roll_yaw, pitch = gm.block_verdicts
    else:
        pitch, roll_yaw = verdict_from_eigenvalues(pitch_eig, n), verdict_from_eigenvalues(ry_eig, n)
    if hz != 0.0:
        c = gyrostat_conditions(principal.moments_kg_m2, n, hz)  # of the undamped gyrostat, damper or not
        conditions = [
            ConditionOut(name=name, expression=CONDITION_EXPRESSIONS[name] + GYROSTAT_CONDITION_NOTE,
                         value=float(getattr(c, name)), satisfied=bool(getattr(c, name) > BOUNDARY_TOL))
            for name in CONDITION_EXPRESSIONS
        ]
        region, reason = None, REGION_REASON
    else:
        conditions = [ConditionOut(name=x.name, expression=x.expression, value=x.value, satisfied=x.satisfied)
                      for x in result.conditions]
        region = RegionOut(id=result.region_id, name=result.region_name, boundaries=list(result.boundaries))
        reason = None
    divergence = None
    if roll_yaw == "unstable":
        worst = ry_eig[int(np.argmax(ry_eig.real))]
        divergence = "real" if abs(worst.imag) <= EIGEN_TOL * n else "oscillatory"
    return StabilityResponse(
        conventions=conventions(), model=result.model, inertia=InertiaOut.from_core(principal, req.inertia_kg_m2),
        orbit=OrbitOut.from_core(orbit), mean_motion_rad_s=n, k=KParameters(kx=kx, ky=ky, kz=kz),
        eigenvalues=[Complex.of(z) for z in gm.eigenvalues], verdict=gm.verdict,
        mode_verdicts=ModeVerdicts(pitch=pitch, roll_yaw=roll_yaw), region=region, region_reason=reason,
        conditions=conditions, failed_conditions=[x.name for x in conditions if not x.satisfied],
        roll_yaw_divergence=divergence, modes=[], **gyrostat_fields(gm),
    )


@router.post(
    "/stability",
    operation_id="stability-compute",
    summary="Classify the stability of a design about the LVLH frame.",
    response_model=StabilityResponse,
    responses=ERROR_RESPONSES,
)
async def stability(
    req: Annotated[StabilityRequest, Body(openapi_examples=STABILITY_EXAMPLES)],
) -> Response:
    """Verdicts (overall, pitch, roll-yaw), region 1-8, failed conditions, eigenvalues and modes.

    With a pitch wheel (`wheel_momentum_n_m_s` = [0, 0, hz]) the gyrostat's conditions replace the diagram's
    (region null with a reason); with a `damper` the state matrix grows by the damper's states and the verdicts
    come from its eigenvalues. Every design gets `asymptotically_stable`, `settling_time_s` and `damped_modes`.
    """
    wheel_or_damper = req.has_wheel_or_damper()
    # principal moments given as such: validated floats, no arrays (the rigid answer needs none)
    moments = None if wheel_or_damper else given_moments(req.inertia_kg_m2)
    principal = core_inertia(req.inertia_kg_m2) if moments is None else None
    if principal is not None:
        moments = tuple(principal.moments_kg_m2.tolist())
    orbit = req.orbit.to_core()
    n = orbit.mean_motion_rad_s
    kx, ky, kz = k_parameters(*moments)
    result = classify(kx, ky, kz, req.model)
    if wheel_or_damper:
        gm = gyrostat_model(req, principal, orbit)
        return model_bytes(gyrostat_stability_response(req, principal, orbit, result, gm))
    roots = principal_roots(kx, ky, kz, n, req.model)
    modes = natural_modes(kx, ky, kz, n, req.model, roots)
    eigenvalues = analytic_eigenvalue_list(kx, ky, kz, n, req.model, roots)
    inertia = moments_fields(moments) if principal is None else inertia_fields(principal, req.inertia_kg_m2)
    return Response(orjson.dumps(stability_response(orbit, result, modes, eigenvalues, inertia, moments, roots)),
                    media_type=JSON)
