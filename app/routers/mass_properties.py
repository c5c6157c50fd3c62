"""POST /v1/mass-properties: total mass, centre of mass and inertia tensor of a body built from parts."""

from typing import Annotated

import numpy as np
from fastapi import APIRouter, Body

from core.body.inertia import k_parameters

from ..schemas.errors import ERROR_RESPONSES
from ..schemas.mass_properties import (
    MASS_PROPERTIES_EXAMPLES,
    MassPropertiesRequest,
    MassPropertiesResponse,
    PartOut,
)
from ..schemas.results import KParameters

router = APIRouter(prefix="/v1", tags=["mass-properties"])


def mass_properties_out(props) -> MassPropertiesResponse:
    com = np.asarray(props.center_of_mass_m, dtype=float)
    parts = []
    for i, p in enumerate(props.parts):
        d = np.asarray(p.position_m, dtype=float) - com
        share = p.inertia_structure_kg_m2 + p.mass_kg * (float(d @ d) * np.eye(3) - np.outer(d, d))
        parts.append(PartOut(
            index=i, kind=p.kind, name=p.name, mass_kg=p.mass_kg,
            position_m=np.asarray(p.position_m, dtype=float).tolist(),
            dcm_part_from_structure=np.asarray(p.dcm_part_from_structure, dtype=float).tolist(),
            inertia_own_kg_m2=np.asarray(p.inertia_own_kg_m2, dtype=float).tolist(),
            inertia_about_com_kg_m2=share.tolist(),
        ))
    pr = props.principal
    k = None
    if pr is not None:
        kx, ky, kz = (float(v) for v in k_parameters(*pr.moments_kg_m2))
        k = KParameters(kx=kx, ky=ky, kz=kz)
    return MassPropertiesResponse(
        total_mass_kg=props.total_mass_kg,
        center_of_mass_m=com.tolist(),
        inertia_tensor_kg_m2=np.asarray(props.inertia_tensor_kg_m2, dtype=float).tolist(),
        principal_moments_kg_m2=None if pr is None else [float(v) for v in pr.moments_kg_m2],
        dcm_principal_from_structure=None if pr is None else np.asarray(pr.dcm_body_from_given, dtype=float).tolist(),
        k=k,
        principal_note=props.principal_note,
        parts=parts,
    )


@router.post(
    "/mass-properties",
    operation_id="mass-properties-compute",
    summary="Compute the mass, centre of mass and inertia of a body made of parts.",
    response_model=MassPropertiesResponse,
    responses=ERROR_RESPONSES,
)
async def mass_properties_route(
    req: Annotated[MassPropertiesRequest, Body(openapi_examples=MASS_PROPERTIES_EXAMPLES)],
) -> MassPropertiesResponse:
    """Parts (point, box, cylinder, rod) -> mass, centre of mass, tensor about it (parallel-axis theorem),
    principal axes."""
    return mass_properties_out(req.properties)
