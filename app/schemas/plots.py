"""/v1/plots/*: picture parameters (size, format) and the stability diagram request.

The time-history picture's request is app.schemas.time_history_plot (a /v1/simulate request plus picture
fields); the picture size and format fields are app.schemas.picture, which every drawing endpoint imports."""


from pydantic import Field, model_validator

from .base import RequestModel, bounded
from .inertia import InertiaInput, InertiaRequest
from .orbit import OrbitIn
from .picture import FORMAT_DESCRIPTION, ImageFormat, height_field, width_field
from .stability import LinearModelName

MAX_DESIGNS = 20
"""Most design points on one diagram (count)."""
MAX_LABEL_CHARS = 40
"""Longest design label (characters)."""
MAX_PLOT_SAMPLES = 20_001
"""Most samples one time-history picture may ask for (count); GG_MAX_SAMPLES applies too."""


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
    wheel_parameter: bounded(1e6) = Field(
        0.0, description="A pitch wheel as h_hat = hz / (n Iz) (dimensionless; /v1/stability-map defines it): "
        "0 draws the rigid body's eight regions, any other value the set that is stable with the wheel, with "
        "the rigid body's stable edges dashed.",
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
    "pitch_wheel": {
        "summary": "With a pitch wheel h_hat = 0.5: the stable set moves (SVG)",
        "value": {"designs": [{"label": "Lagrange", "inertia_kg_m2": [100.0, 200.0, 250.0]}],
                  "wheel_parameter": 0.5},
    },
}
