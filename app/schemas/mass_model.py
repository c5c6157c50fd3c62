"""A rigid body given as parts (point masses, boxes, cylinders, rods): request and response models."""

from typing import Annotated, Any, ClassVar, Literal

import numpy as np
from pydantic import ConfigDict, Field, PrivateAttr, ValidationError, model_validator
from pydantic_core import InitErrorDetails, PydanticCustomError

from core.body import mass_models
from core.errors import MassModelPartsError

from .base import MAX_ANGLE_DEG, MAX_ANGLE_RAD, RequestModel, ResponseModel, add_to_schema, at_most_one, vec3

MAX_PARTS = 10_000
"""Most parts in one mass model (count)."""

NonNegativeLength = Annotated[float, Field(strict=True, ge=0, le=1e7, allow_inf_nan=False)]


class _PartBase(RequestModel):
    name: str = Field("", max_length=200, description="Optional label, echoed in messages and responses (text).")
    mass_kg: float = Field(gt=0, le=1e12, strict=True, description="Mass of the part (kg).")

    def spec(self) -> dict:
        """The part as core.body.mass_models.part_from_spec takes it (plain data, SI units)."""
        return {"kind": self.kind, "name": self.name, "mass_kg": self.mass_kg, **self._shape()}  # type: ignore[attr-defined]

    def _shape(self) -> dict:
        return {}

    def data_problem(self) -> str | None:
        """What makes the part's data contradictory (before core sees it), or None."""
        return None


class PointPartIn(_PartBase):
    """A point mass."""

    kind: Literal["point"] = Field(description="point: a point mass.")
    position_m: vec3(1e7) = Field(description="Position in structure axes (m).")

    def _shape(self) -> dict:
        return {"position_m": self.position_m}


class _SolidBase(_PartBase):
    model_config = ConfigDict(json_schema_extra=lambda schema, cls: add_to_schema(
        schema, allOf=[{"not": at_most_one("angles_123_deg", "angles_123_rad", "dcm_part_from_structure")}]))

    position_m: vec3(1e7) = Field(
        default_factory=lambda: [0.0, 0.0, 0.0], description="Position of the part's centre in structure axes (m)."
    )
    angles_123_deg: vec3(MAX_ANGLE_DEG) | None = Field(
        None,
        description="Orientation as 1-2-3 angles (deg): A_P/S = R3 R2 R1 maps structure to part components. "
        "Give at most one of angles_123_deg, angles_123_rad, dcm_part_from_structure; aligned by default.",
    )
    angles_123_rad: vec3(MAX_ANGLE_RAD) | None = Field(None, description="The same angles in radians (rad).")
    dcm_part_from_structure: Annotated[list[vec3(2.0)], Field(min_length=3, max_length=3)] | None = Field(
        None, description="Orientation as the rotation matrix A_P/S, rows = part axes in structure components "
        "(dimensionless)."
    )

    def data_problem(self) -> str | None:
        given = [n for n in ("angles_123_deg", "angles_123_rad", "dcm_part_from_structure")
                 if getattr(self, n) is not None]
        return f"give at most one orientation; found {', '.join(given)}" if len(given) > 1 else None

    def _orientation(self) -> dict:
        if self.angles_123_deg is not None:
            return {"angles_123_rad": np.radians(self.angles_123_deg)}
        if self.angles_123_rad is not None:
            return {"angles_123_rad": self.angles_123_rad}
        if self.dcm_part_from_structure is not None:
            return {"dcm_part_from_structure": self.dcm_part_from_structure}
        return {}


class BoxPartIn(_SolidBase):
    """A uniform box; its own tensor is m/12 diag(b^2 + c^2, a^2 + c^2, a^2 + b^2)."""

    kind: Literal["box"] = Field(description="box: a uniform rectangular box.")
    size_m: Annotated[list[NonNegativeLength], Field(min_length=3, max_length=3)] = Field(
        description="Edges [a, b, c] along part x, y, z (m)."
    )

    def _shape(self) -> dict:
        return {"size_m": self.size_m, "position_m": self.position_m, **self._orientation()}


class CylinderPartIn(_SolidBase):
    """A uniform solid cylinder along part z; own tensor diag(m(3r^2 + h^2)/12, same, m r^2/2)."""

    kind: Literal["cylinder"] = Field(description="cylinder: a uniform solid cylinder, axis along part z.")
    radius_m: float = Field(gt=0, le=1e7, strict=True, description="Radius (m).")
    length_m: NonNegativeLength = Field(description="Length along part z (m).")

    def _shape(self) -> dict:
        return {"radius_m": self.radius_m, "length_m": self.length_m, "position_m": self.position_m,
                **self._orientation()}


class RodPartIn(_SolidBase):
    """A uniform thin rod along part z; own tensor diag(m L^2/12, m L^2/12, 0)."""

    kind: Literal["rod"] = Field(description="rod: a uniform thin rod along part z.")
    length_m: NonNegativeLength = Field(description="Length along part z (m).")

    def _shape(self) -> dict:
        return {"length_m": self.length_m, "position_m": self.position_m, **self._orientation()}


PartIn = Annotated[PointPartIn | BoxPartIn | CylinderPartIn | RodPartIn, Field(discriminator="kind")]


class MassModelIn(RequestModel):
    """A rigid body given as parts; its inertia tensor about the centre of mass (parallel-axis theorem) is
    used as a tensor given in structure axes (LVLH-aligned at the nominal attitude).

    The parts only describe data: core.body.mass_models.resolve_mass_model builds and checks them all, and a
    part it refuses is named by its place in the request (parts[i].kind), every refused part at once.
    """

    parts: list[PartIn] = Field(
        min_length=1, max_length=MAX_PARTS,
        description=f"The parts (point, box, cylinder, rod), all in one set of structure axes (count <= {MAX_PARTS}).",
    )

    _properties: Any = PrivateAttr(None)
    rigid_body_required: ClassVar[bool] = True
    """Used as an inertia: the tensor must have three positive moments (not, e.g., a two-mass dumbbell)."""

    @model_validator(mode="after")
    def _resolve(self):
        problems = {i: m for i, p in enumerate(self.parts) if (m := p.data_problem()) is not None}
        given = [i for i in range(len(self.parts)) if i not in problems]
        props = None
        try:
            if given:  # the other parts still checked, so that one answer names every refused part
                props = mass_models.resolve_mass_model([self.parts[i].spec() for i in given],
                                                       self.rigid_body_required and not problems)
        except MassModelPartsError as e:
            problems.update({given[i]: message for i, _, message in e.problems})
        if problems:
            # one located error per part, as if each part's own validator had raised it
            raise ValidationError.from_exception_data(type(self).__name__, [InitErrorDetails(
                type=PydanticCustomError("value_error", "Value error, {error}", {"error": problems[i]}),
                loc=("parts", i, self.parts[i].kind), input=self.parts[i].spec()) for i in sorted(problems)]) from None
        self._properties = props
        return self

    @property
    def properties(self):
        """core.body.mass_models.MassProperties of the parts."""
        return self._properties


class MassModelTensor(list):
    """The inertia tensor (kg m^2) resolved from a request's mass_model: rows of a 3x3 list, as if given
    as inertia_kg_m2, carrying the core.body.mass_models.MassProperties it came from."""

    def __init__(self, properties):
        super().__init__(np.asarray(properties.inertia_tensor_kg_m2, dtype=float).tolist())
        self.mass_properties = properties


class MassModelOut(ResponseModel):
    """Mass properties of the mass model the inertia came from."""

    parts: int = Field(description="Number of parts (count).")
    total_mass_kg: float = Field(description="Total mass (kg).")
    center_of_mass_m: list[float] = Field(description="Centre of mass in structure axes (m).")
    inertia_tensor_kg_m2: list[list[float]] = Field(
        description="Inertia tensor about the centre of mass in structure axes (kg m^2): the tensor that was used."
    )

    @classmethod
    def from_core(cls, props) -> "MassModelOut":
        return cls(**mass_model_fields(props))


def mass_model_fields(props) -> dict:
    """The fields of MassModelOut for core mass properties, in the model's order."""
    return {
        "parts": len(props.parts),
        "total_mass_kg": float(props.total_mass_kg),
        "center_of_mass_m": np.asarray(props.center_of_mass_m, dtype=float).tolist(),
        "inertia_tensor_kg_m2": np.asarray(props.inertia_tensor_kg_m2, dtype=float).tolist(),
    }


def part_spec(p) -> dict:
    """A core.mass_models.Part as a part of a request's mass_model (plain data; SI units)."""
    spec = {"kind": p.kind, "name": p.name, "mass_kg": p.mass_kg,
            "position_m": np.asarray(p.position_m, dtype=float).tolist()}
    spec.update({k: (list(v) if isinstance(v, tuple) else v) for k, v in p.dimensions_m.items()})
    if p.kind != "point" and not np.array_equal(p.dcm_part_from_structure, np.eye(3)):
        spec["dcm_part_from_structure"] = np.asarray(p.dcm_part_from_structure, dtype=float).tolist()
    return spec
