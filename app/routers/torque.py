"""POST /v1/torque: gravity-gradient torque at one attitude."""

from typing import Annotated

import numpy as np
from fastapi import APIRouter, Body, Request

from core.attitude.gravity_gradient import (
    gg_torque_at_attitude,
    gg_torque_linearised,
    gg_torque_point_masses,
    gg_torque_tensor,
    point_mass_properties,
    radial_unit_vector,
)
from core.body.body_axes import alpha_to_principal, vectors_to_given

from ..errors import LimitExceededError, RequestError
from ..schemas.errors import ERROR_RESPONSES
from ..schemas.inertia import InertiaOut, core_inertia
from ..schemas.orbit import OrbitOut
from ..schemas.results import conventions
from ..schemas.torque import TORQUE_EXAMPLES, PointMassTorqueOut, TorqueRequest, TorqueResponse

router = APIRouter(prefix="/v1", tags=["torque"])


def check_masses_outside_body(props, c, radius_m: float, body_radius_m: float) -> None:
    """Every point mass must lie outside the central body (else the exact integral is meaningless or inf)."""
    distance = np.linalg.norm(radius_m * np.asarray(c, dtype=float) + props.positions_from_com_m, axis=1)
    inside = np.flatnonzero(~(distance > body_radius_m))
    if inside.size:
        i = int(inside[0])
        raise RequestError(
            f"masses[{i}] is {distance[i]:.6g} m from the central body's centre, inside its radius "
            f"{body_radius_m:.6g} m: every point mass must lie outside the central body",
            field=f"masses[{i}].position_m",
        )


def point_mass_out(props, exact, first) -> PointMassTorqueOut:
    exact = np.asarray(exact, dtype=float)
    first = np.asarray(first, dtype=float)
    return PointMassTorqueOut(
        count=int(props.positions_from_com_m.shape[0]),
        total_mass_kg=props.total_mass_kg,
        center_of_mass_m=np.asarray(props.center_of_mass_m, dtype=float).tolist(),
        inertia_tensor_kg_m2=np.asarray(props.inertia_tensor_kg_m2, dtype=float).tolist(),
        exact_n_m=exact.tolist(),
        first_order_n_m=first.tolist(),
        approximation_error_n_m=(first - exact).tolist(),
    )


def torque_response(req, principal, orbit, alpha, c, first, linear, pm=None, alpha_principal=None) -> TorqueResponse:
    """The response; alpha, c, first and linear are in the request's body_axes (alpha_principal: principal angles)."""
    first = np.asarray(first, dtype=float)
    linear = np.asarray(linear, dtype=float)
    alpha_principal = alpha if alpha_principal is None else alpha_principal
    return TorqueResponse(
        conventions=conventions(),
        vectors_in=getattr(req, "body_axes", "principal"),
        inertia=InertiaOut.from_core(principal, req.inertia_kg_m2),
        orbit=OrbitOut.from_core(orbit),
        alpha_rad=np.asarray(alpha, dtype=float).tolist(),
        alpha_principal_rad=np.asarray(alpha_principal, dtype=float).tolist(),
        radial_unit_vector=np.asarray(c, dtype=float).tolist(),
        first_order_n_m=first.tolist(),
        linearised_n_m=linear.tolist(),
        linearisation_error_n_m=(linear - first).tolist(),
        point_masses=pm,
        attitude=req.attitude.out() if req.attitude is not None else None,
    )


@router.post(
    "/torque",
    operation_id="torque-compute",
    summary="Compute the gravity-gradient torque on a body at one attitude.",
    response_model=TorqueResponse,
    responses=ERROR_RESPONSES,
)
async def torque(
    req: Annotated[TorqueRequest, Body(openapi_examples=TORQUE_EXAMPLES)], request: Request
) -> TorqueResponse:
    """First-order and linearised GG torque side by side; the exact integral for point masses."""
    limit = request.app.state.settings.max_point_masses
    if req.masses is not None and len(req.masses) > limit:
        raise LimitExceededError(
            f"{len(req.masses)} point masses exceed the limit of {limit} (GG_MAX_POINT_MASSES)", field="masses"
        )
    principal = core_inertia(req.inertia_kg_m2)
    orbit = req.orbit.to_core()
    mu, radius = orbit.mu_m3_s2, orbit.semi_major_axis_m
    alpha = req.alpha()  # of the request's body_axes
    given = req.body_axes == "given"
    dcm = principal.dcm_body_from_given
    alpha_p = alpha_to_principal(alpha, dcm) if given else alpha
    first = gg_torque_at_attitude(principal.moments_kg_m2, alpha_p, mu, radius)
    linear = gg_torque_linearised(principal.moments_kg_m2, alpha_p, orbit.mean_motion_rad_s)
    c = radial_unit_vector(alpha_p)
    if given:  # every vector of the response in the given axes (docs/physics.md#structure-axes)
        c, first, linear = (vectors_to_given(v, dcm) for v in (c, first, linear))
    pm = None
    if req.masses is not None:
        masses = np.array([m.mass_kg for m in req.masses])
        positions = np.array([m.position_m for m in req.masses])
        props = point_mass_properties(masses, positions)
        check_masses_outside_body(props, c, radius, orbit.body_radius_m)
        exact = gg_torque_point_masses(masses, positions, c, mu, radius)
        if not np.all(np.isfinite(exact)):
            raise RequestError("the exact torque of the point masses is not finite (a mass is too close to the "
                               "central body's centre)", field="masses")
        pm = point_mass_out(props, exact, gg_torque_tensor(props.inertia_tensor_kg_m2, c, mu, radius))
    return torque_response(req, principal, orbit, alpha, c, first, linear, pm, alpha_p)
