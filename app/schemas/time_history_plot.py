"""/v1/plots/time-history: a /v1/simulate request plus the picture's fields."""

from pydantic import Field, model_validator

from .picture import FORMAT_DESCRIPTION, ImageFormat, height_field, width_field
from .simulate import SIMULATE_EXAMPLES, Model, SimulateRequest


class TimeHistoryPlotRequest(SimulateRequest):
    """A /v1/simulate request, drawn: the Euler angles against time (in orbits).

    `models` overlays the linear and the nonlinear motion from the same initial state. The picture
    shows the internal 1-2-3 angles relative to LVLH; attitude_output, if given, does not change it.
    """

    models: list[Model] | None = Field(
        None, min_length=1, max_length=2,
        description=(
            "Models to draw and overlay: nonlinear (solid lines) and/or linear (dashed); [model] when absent. "
            "Give model or models, not both."
        ),
    )
    format: ImageFormat | None = Field(None, description=FORMAT_DESCRIPTION)
    width_px: int = width_field(600)
    height_px: int = height_field(450)

    @model_validator(mode="after")
    def _model_or_models(self):
        if self.models is not None:
            if "model" in self.model_fields_set:
                raise ValueError("give model or models, not both")
            if len(set(self.models)) != len(self.models):
                raise ValueError(f"models must not repeat a model; found {self.models}")
        return self

    def plotted_models(self) -> list[str]:
        return list(self.models) if self.models is not None else [self.model]


TIME_HISTORY_EXAMPLES = {
    "overlay": {
        "summary": "Lagrange design, 5 deg initial angles, 5 orbits, linear and nonlinear overlaid",
        "value": {
            "inertia_kg_m2": [100.0, 200.0, 250.0],
            "orbit": {"altitude_km": 500.0},
            "initial": {"alpha_deg": [5.0, 5.0, 5.0]},
            "duration": {"orbits": 5},
            "samples": 1001,
            "models": ["nonlinear", "linear"],
        },
    },
    "simulate_body_png": {
        "summary": "The body of a /v1/simulate request as it is, PNG",
        "value": {**SIMULATE_EXAMPLES["libration"]["value"], "format": "png"},
    },
}
