"""/v1/plots/*: pictures (SVG or PNG) of the stability diagram and of time histories."""

from typing import Literal

from pydantic import Field, model_validator

from .base import RequestModel, bounded
from .inertia import InertiaInput, InertiaRequest
from .orbit import OrbitIn
from .simulate import SIMULATE_EXAMPLES, Model, SimulateRequest
from .stability import LinearModelName

ImageFormat = Literal["svg", "png"]

MIN_PX = 200
"""Smallest picture side (px)."""
MAX_PX = 2000
"""Largest picture side (px)."""
MAX_DESIGNS = 20
"""Most design points on one diagram (count)."""
MAX_LABEL_CHARS = 40
"""Longest design label (characters)."""
MAX_PLOT_SAMPLES = 20_001
"""Most samples one time-history picture may ask for (count); GG_MAX_SAMPLES applies too."""

FORMAT_DESCRIPTION = (
    "Picture format: svg (image/svg+xml) or png (image/png). When absent, the Accept header decides "
    "(image/svg+xml or image/png); SVG by default."
)


def width_field(default: int):
    return Field(
        default, ge=MIN_PX, le=MAX_PX, strict=True,
        description=f"Picture width (px), {MIN_PX} to {MAX_PX}; text and lines scale with the picture.",
    )


def height_field(default: int):
    return Field(default, ge=MIN_PX, le=MAX_PX, strict=True, description=f"Picture height (px), {MIN_PX} to {MAX_PX}.")


def check_label(label: str | None) -> None:
    if label is not None and any(not ch.isprintable() for ch in label):
        raise ValueError("label must be printable text on one line (no control characters)")


class DesignPoint(RequestModel):
    """A design marked on the diagram: an inertia, or a (Kx, Ky) point directly."""

    label: str | None = Field(
        None, min_length=1, max_length=MAX_LABEL_CHARS,
        description=f"Text written beside the point, at most {MAX_LABEL_CHARS} characters; A, B, C ... by default.",
    )
    inertia_kg_m2: InertiaInput = None
    kx: bounded(1.0) | None = Field(
        None, description="Instead of an inertia: Kx = (Iz - Iy)/Ix of the point (dimensionless), within [-1, 1]."
    )
    ky: bounded(1.0) | None = Field(
        None, description="With kx: Ky = (Iz - Ix)/Iy of the point (dimensionless), within [-1, 1]."
    )

    @model_validator(mode="after")
    def _inertia_or_k(self):
        check_label(self.label)
        k = [name for name in ("kx", "ky") if getattr(self, name) is not None]
        if self.inertia_kg_m2 is not None and k:
            raise ValueError(f"give inertia_kg_m2 or kx and ky, not both; found inertia_kg_m2 and {' and '.join(k)}")
        if self.inertia_kg_m2 is None and len(k) != 2:
            raise ValueError(
                "give inertia_kg_m2, or kx and ky; found " + (f"only {k[0]}" if k else "neither")
            )
        return self


class StabilityDiagramRequest(InertiaRequest):
    """The Kx-Ky stability diagram with design points marked and labelled.

    A /v1/stability body (inertia_kg_m2 or mass_model, orbit, model) is accepted as it is: its design
    is marked first (label A unless label is given), then the designs list, if any."""

    inertia_kg_m2: InertiaInput = None
    orbit: OrbitIn | None = Field(
        None, description=("The orbit of a /v1/stability body: checked as there (circular), it does not move the "
                           "point, since Kx and Ky depend on the inertia alone."))
    model: LinearModelName | None = Field(
        None, description="The model of a /v1/stability body: accepted, it does not move the point.")
    label: str | None = Field(
        None, min_length=1, max_length=MAX_LABEL_CHARS,
        description=f"Text beside the design of inertia_kg_m2 or mass_model, at most {MAX_LABEL_CHARS} characters; "
                    "A by default.",
    )
    designs: list[DesignPoint] = Field(
        default_factory=list, max_length=MAX_DESIGNS,
        description=f"Designs to mark, at most {MAX_DESIGNS} (count) with the one of inertia_kg_m2 or mass_model; "
                    "none draws the bare diagram.",
    )
    format: ImageFormat | None = Field(None, description=FORMAT_DESCRIPTION)
    width_px: int = width_field(600)
    height_px: int = height_field(600)

    @model_validator(mode="after")
    def _design_parts(self):
        check_label(self.label)
        if self.inertia_kg_m2 is None:
            stray = [name for name in ("orbit", "model", "label") if getattr(self, name) is not None]
            if stray:
                raise ValueError(
                    f"{' and '.join(stray)} describe the design of inertia_kg_m2 or mass_model; found "
                    f"{' and '.join(stray)} but neither of those (list designs in designs)"
                )
        elif len(self.designs) + 1 > MAX_DESIGNS:
            raise ValueError(
                f"{len(self.designs) + 1} designs (inertia_kg_m2 or mass_model, and {len(self.designs)} in designs) "
                f"exceed the limit of {MAX_DESIGNS}"
            )
        return self

    def marked(self) -> list[DesignPoint]:
        """Every design to mark, in order: the body's (if given), then the designs list."""
        if self.inertia_kg_m2 is None:
            return list(self.designs)
        body = DesignPoint.model_construct(label=self.label, inertia_kg_m2=self.inertia_kg_m2, kx=None, ky=None)
        return [body, *self.designs]


STABILITY_DIAGRAM_EXAMPLES = {
    "stability_body": {
        "summary": "The body of a /v1/stability request as it is: its design marked A",
        "value": {"inertia_kg_m2": [100.0, 190.0, 95.0], "orbit": {"period_s": 5400.0}},
    },
    "two_designs": {
        "summary": "A Lagrange design and a pitch-unstable one, SVG",
        "value": {
            "designs": [
                {"label": "Lagrange", "inertia_kg_m2": [100.0, 200.0, 250.0]},
                {"label": "pitch unstable", "inertia_kg_m2": [200.0, 100.0, 250.0]},
            ]
        },
    },
    "k_point_png": {
        "summary": "A (Kx, Ky) point and a full tensor, PNG 800 x 800 px",
        "value": {
            "designs": [
                {"label": "K point", "kx": -0.3, "ky": -0.1},
                {"label": "tensor", "inertia_kg_m2": [[100.0, 5.0, 0.0], [5.0, 200.0, 0.0], [0.0, 0.0, 250.0]]},
            ],
            "format": "png",
            "width_px": 800,
            "height_px": 800,
        },
    },
}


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
