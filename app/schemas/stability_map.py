"""/v1/stability-map: regions of the Kx-Ky stability diagram."""

from typing import Annotated

from pydantic import Field, model_validator

from core.gyrostat.model import WHEEL_PARAMETER
from core.stability.classification import BOUNDARY_TOL

from .base import RequestModel, ResponseModel, bounded
from .results import Conventions

KValue = bounded(1.0)
MAX_WHEEL_PARAMETER = 1e6
"""Largest |h_hat| of a map (dimensionless): beyond, the wheel's stiffness swamps gravity gradient entirely."""
WHEEL_PARAMETER_DESCRIPTION = (
    f"The pitch wheel as a dimensionless parameter, {WHEEL_PARAMETER}: the wheel's stored momentum hz (N m s, about "
    "the body z axis, the orbit normal) over the body's orbital momentum n Iz about it (n the mean motion). 0 (the "
    "default) is the rigid body's diagram; h_hat > 0 (wheel momentum along the orbit rate) widens the stable "
    "roll-yaw set, h_hat < 0 shrinks it (h_hat = -1 cancels n Iz). With h_hat != 0 the verdicts are the gyrostat's "
    "(docs/physics.md#gyrostat-stability) and region_id is null: the rigid body's regions no longer apply."
)


NUM_DESCRIPTION = "Number of values, both ends included (count); 1 gives the single value min (= max)."


def check_range_ends(low: float, high: float, num: int) -> None:
    """An evenly spaced range runs upward; one value (num = 1) is min, and then max must equal it."""
    if num == 1:
        if high != low:
            raise ValueError(f"with num = 1 the one value is min, so max must equal it; found min = {low:g}, "
                             f"max = {high:g}")
    elif not high > low:
        raise ValueError(f"max must exceed min; found min = {low:g}, max = {high:g}")


class KRange(RequestModel):
    """Evenly spaced values of one K parameter inside the physical range [-1, 1]."""

    min: KValue = Field(-1.0, description="First value (dimensionless), >= -1.")
    max: KValue = Field(1.0, description="Last value (dimensionless), <= 1.")
    num: int = Field(101, ge=1, le=100_001, strict=True, description=NUM_DESCRIPTION)

    @model_validator(mode="after")
    def _ordered(self):
        check_range_ends(self.min, self.max, self.num)
        return self


KPoint = Annotated[list[KValue], Field(min_length=2, max_length=2)]


class StabilityMapRequest(RequestModel):
    """A grid (kx and ky ranges) or a list of (Kx, Ky) points to classify."""

    kx: KRange | None = Field(None, description="Kx values of the grid (dimensionless); give with ky.")
    ky: KRange | None = Field(None, description="Ky values of the grid (dimensionless); give with kx.")
    points: list[KPoint] | None = Field(
        None, min_length=1, description="Instead of a grid: points [Kx, Ky] (dimensionless), each within [-1, 1]."
    )
    curve_points: int = Field(
        401, ge=3, le=10_001, strict=True,
        description="Samples of the curve (1 + 3Ky + KxKy)^2 = 16 KxKy in the returned boundary curves (count).",
    )
    boundary_tol: float = Field(
        BOUNDARY_TOL, ge=0, le=0.1, strict=True,
        description="Half-width of a boundary (dimensionless); a point this close to one gets region 0.",
    )
    wheel_parameter: bounded(MAX_WHEEL_PARAMETER) = Field(0.0, description=WHEEL_PARAMETER_DESCRIPTION)

    @model_validator(mode="after")
    def _grid_or_points(self):
        grid = self.kx is not None or self.ky is not None
        if grid and self.points is not None:
            raise ValueError("give either a grid (kx and ky) or points, not both")
        if not grid and self.points is None:
            raise ValueError("give a grid (kx and ky) or a list of points")
        if grid and (self.kx is None or self.ky is None):
            raise ValueError(f"a grid needs both kx and ky; found only {'kx' if self.kx is not None else 'ky'}")
        return self


STABILITY_MAP_EXAMPLES = {
    "square": {
        "summary": "The physical square on a 201 x 201 grid",
        "value": {"kx": {"min": -1.0, "max": 1.0, "num": 201}, "ky": {"min": -1.0, "max": 1.0, "num": 201}},
    },
    "points": {
        "summary": "Three designs as (Kx, Ky) points",
        "value": {"points": [[0.5, 0.8], [-0.3, -0.1], [0.2, -0.5]]},
    },
    "pitch_wheel": {
        "summary": "With a pitch wheel h_hat = hz / (n Iz) = 0.5: the stable set moves",
        "value": {"kx": {"min": -1.0, "max": 1.0, "num": 101}, "ky": {"min": -1.0, "max": 1.0, "num": 101},
                  "wheel_parameter": 0.5},
    },
}

CodeGrid = list[list[int]]


class MapGridOut(ResponseModel):
    """Grid results; 2-D arrays are indexed [ky index][kx index] (rows of constant Ky)."""

    kx: list[float] = Field(description="Kx values, the columns (dimensionless).")
    ky: list[float] = Field(description="Ky values, the rows (dimensionless).")
    region_id: CodeGrid | None = Field(
        description="Region id per point, 1-8, 0 on a boundary (code); null with a wheel (wheel_parameter != 0)."
    )
    verdict: CodeGrid = Field(description="Overall verdict per point: 0 stable, 1 neutral, 2 unstable (code).")


class MapPointsOut(ResponseModel):
    kx: list[float] = Field(description="Kx of each point (dimensionless).")
    ky: list[float] = Field(description="Ky of each point (dimensionless).")
    region_id: list[int] | None = Field(
        description="Region id per point, 1-8, 0 on a boundary (code); null with a wheel (wheel_parameter != 0)."
    )
    verdict: list[int] = Field(description="Overall verdict per point: 0 stable, 1 neutral, 2 unstable (code).")


class CurveOut(ResponseModel):
    kx: list[float] = Field(description="Kx along the curve (dimensionless).")
    ky: list[float] = Field(description="Ky along the curve (dimensionless).")


class StabilityMapResponse(ResponseModel):
    conventions: Conventions = Field(description="Conventions used.")
    model: str = Field(description="The model of the diagram (gravity_gradient).")
    region_names: dict[str, str] = Field(description="Region id (code) -> name; 0 is a boundary.")
    region_stable: dict[str, bool] = Field(description="Region id (code) -> whether the region is stable.")
    verdict_codes: dict[str, str] = Field(description="Verdict code -> stable, neutral, unstable.")
    boundary_tol: float = Field(description="Half-width of a boundary used (dimensionless).")
    points_count: int = Field(description="Number of classified points (count).")
    grid: MapGridOut | None = Field(description="Grid results; null for a list of points.")
    points: MapPointsOut | None = Field(description="Per-point results; null for a grid.")
    boundary_curves: dict[str, CurveOut] = Field(
        description="Diagram boundaries as polylines in (Kx, Ky): kx_zero, ky_zero, kz_zero, stability_curve_upper, "
        "stability_curve_lower (dimensionless); the rigid body's, whatever the wheel."
    )
    wheel_parameter: float | None = Field(
        None, description="h_hat = hz / (n Iz) used (dimensionless); absent without a wheel (the default 0)."
    )
    region_reason: str | None = Field(None, description="Why region_id is null; absent without a wheel.")
