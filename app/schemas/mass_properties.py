"""/v1/mass-properties and /v1/design/boom-length: bodies built from parts."""

from typing import Literal

from pydantic import Field, model_validator

from core.body.mass_models import BOOM_XTOL_M

from .base import RequestModel, ResponseModel, vec3
from .mass_model import MassModelIn
from .orbit import CIRCULAR_ORBIT, OrbitIn, OrbitOut
from .results import Conventions, KParameters
from .stability import Verdict


class MassPropertiesRequest(MassModelIn):
    """A body as parts (point masses, boxes, cylinders, rods) in one set of structure axes. Unlike a mass_model
    used as an inertia, any positive total mass is accepted (e.g. a two-mass dumbbell, one of whose principal
    moments is 0)."""

    rigid_body_required = False


MASS_PROPERTIES_EXAMPLES = {
    "bus_boom_tip": {
        "summary": "A 100 kg bus, a 10 m, 5 kg boom along x and a 3 kg tip mass",
        "value": {"parts": [
            {"kind": "box", "name": "bus", "mass_kg": 100.0, "size_m": [1.0, 1.2, 1.5]},
            {"kind": "rod", "name": "boom", "mass_kg": 5.0, "length_m": 10.0, "position_m": [5.5, 0.0, 0.0],
             "angles_123_deg": [0.0, 90.0, 0.0]},
            {"kind": "point", "name": "tip", "mass_kg": 3.0, "position_m": [10.5, 0.0, 0.0]},
        ]},
    },
    "dumbbell": {
        "summary": "Two 10 kg point masses 5 m either side of the origin",
        "value": {"parts": [{"kind": "point", "mass_kg": 10.0, "position_m": [5.0, 0.0, 0.0]},
                            {"kind": "point", "mass_kg": 10.0, "position_m": [-5.0, 0.0, 0.0]}]},
    },
}


class PartOut(ResponseModel):
    """One part and what it contributes."""

    index: int = Field(description="Position in the request's parts (count, from 0).")
    kind: str = Field(description="point, box, cylinder or rod.")
    name: str = Field(description="The part's label.")
    mass_kg: float = Field(description="Mass (kg).")
    position_m: list[float] = Field(description="Centre of the part in structure axes (m).")
    dcm_part_from_structure: list[list[float]] = Field(
        description="A_P/S, structure to part components (dimensionless).")
    inertia_own_kg_m2: list[list[float]] = Field(description="Tensor about the part's centre in part axes (kg m^2).")
    inertia_about_com_kg_m2: list[list[float]] = Field(
        description="Its share of the total tensor: A^T J_P A + m (|d|^2 E - d d^T), d from the body's centre of mass, "
        "structure axes (kg m^2)."
    )


class MassPropertiesResponse(ResponseModel):
    total_mass_kg: float = Field(description="Total mass (kg).")
    center_of_mass_m: list[float] = Field(description="Centre of mass in structure axes (m).")
    inertia_tensor_kg_m2: list[list[float]] = Field(
        description="Inertia tensor about the centre of mass in structure axes (kg m^2); as mass_model it is used as "
        "this tensor, or paste it as inertia_kg_m2."
    )
    principal_moments_kg_m2: list[float] | None = Field(
        description="Principal moments about the principal axes nearest to structure x, y, z (kg m^2); null when the "
        "tensor is not that of a rigid body with three positive moments."
    )
    dcm_principal_from_structure: list[list[float]] | None = Field(
        description="A (dimensionless) with diag(principal moments) = A J A^T; rows are the principal axes in "
        "structure components."
    )
    k: KParameters | None = Field(description="K parameters of the principal moments (dimensionless).")
    principal_note: str | None = Field(description="Why there are no principal moments, if there are none.")
    parts: list[PartOut] = Field(description="The parts, in request order.")


# --- bus + boom + tip mass ------------------------------------------------------------------------


class BoomLengthRequest(RequestModel):
    """A box bus centred at the origin, a uniform boom from its face along boom_axis, and a tip mass at the boom's
    end: the shortest boom that reaches a target pitch period or stability margin."""

    bus_mass_kg: float = Field(gt=0, le=1e9, strict=True, description="Bus mass (kg).")
    bus_size_m: vec3(1e4) = Field(description="Bus edges along structure x, y, z (m), each >= 0.")
    boom_mass_per_length_kg_m: float = Field(ge=0, le=1e6, strict=True, description="Boom mass per length (kg/m).")
    tip_mass_kg: float = Field(ge=0, le=1e9, strict=True, description="Tip mass at the boom's end (kg).")
    boom_axis: Literal["x", "y", "z"] = Field(
        "x", description="Structure axis of the boom (structure = LVLH at the nominal attitude): x radial, the classic."
    )
    orbit: OrbitIn = Field(description=CIRCULAR_ORBIT)
    target_pitch_period_s: float | None = Field(
        None, gt=0, le=1e9, strict=True, description="Target pitch period 2 pi / (n sqrt(3 Kz)) (s)."
    )
    target_stability_margin: float | None = Field(
        None, ge=-2, le=2, strict=True,
        description="Target signed distance to the nearest boundary in the Kx-Ky plane (dimensionless; > 0 stable).",
    )
    max_length_m: float = Field(100.0, gt=0, le=1e4, strict=True, description="Longest boom considered (m).")
    xtol_m: float = Field(BOOM_XTOL_M, ge=1e-12, le=1.0, strict=True, description="Tolerance on the boom length (m).")

    @model_validator(mode="after")
    def _one_target(self):
        given = [n for n in ("target_pitch_period_s", "target_stability_margin") if getattr(self, n) is not None]
        if len(given) != 1:
            raise ValueError("give exactly one of target_pitch_period_s, target_stability_margin; found "
                             + (", ".join(given) or "none"))
        if any(v < 0 for v in self.bus_size_m):
            raise ValueError(f"bus_size_m must be >= 0 in each direction, found {self.bus_size_m}")
        return self


BOOM_EXAMPLES = {
    "pitch_period": {
        "summary": "100 kg bus, 0.2 kg/m boom along x, 2 kg tip: the boom for a 60 min pitch period at 500 km",
        "value": {"bus_mass_kg": 100.0, "bus_size_m": [0.5, 1.5, 1.0], "boom_mass_per_length_kg_m": 0.2,
                  "tip_mass_kg": 2.0, "orbit": {"altitude_km": 500.0}, "target_pitch_period_s": 3600.0},
    },
    "margin": {
        "summary": "The same bus: the boom for a stability margin of 0.2 in the Kx-Ky plane",
        "value": {"bus_mass_kg": 100.0, "bus_size_m": [0.5, 1.5, 1.0], "boom_mass_per_length_kg_m": 0.2,
                  "tip_mass_kg": 2.0, "orbit": {"altitude_km": 500.0}, "target_stability_margin": 0.2},
    },
}


class MassModelSummaryOut(ResponseModel):
    total_mass_kg: float = Field(description="Total mass (kg).")
    center_of_mass_m: list[float] = Field(description="Centre of mass in structure axes (m).")
    inertia_tensor_kg_m2: list[list[float]] = Field(description="Tensor about the centre of mass (kg m^2).")


class BoomLengthResponse(ResponseModel):
    conventions: Conventions = Field(description="Conventions used.")
    orbit: OrbitOut = Field(description="Orbit used.")
    boom_length_m: float = Field(description="The shortest boom length that reaches the target (m), to xtol_m.")
    target: str = Field(description="pitch_period_s or stability_margin.")
    target_value: float = Field(description="The requested value (s, or dimensionless).")
    achieved_value: float = Field(description="The value at boom_length_m (s, or dimensionless).")
    xtol_m: float = Field(description="Tolerance on the length (m).")
    moments_kg_m2: list[float] = Field(description="[Ix, Iy, Iz] about the LVLH-aligned structure axes (kg m^2).")
    k: KParameters = Field(description="K parameters (dimensionless).")
    verdict: Verdict = Field(description="Verdict of the design.")
    pitch_period_s: float | None = Field(description="Pitch period (s); null when pitch does not oscillate.")
    stability_margin: float = Field(description="Signed distance to the nearest boundary (dimensionless).")
    mass_properties: MassModelSummaryOut = Field(description="Mass, centre of mass and tensor of the design.")
    mass_model: MassModelIn = Field(
        description="The design as a mass_model (parts in kg and m), ready for any endpoint that takes one."
    )
