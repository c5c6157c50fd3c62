"""/v1/plots/*: the Kx-Ky stability diagram and time-history pictures, SVG or PNG.

Simulating and drawing are CPU work: both run in the bounded worker pool (app.compute).
"""

import difflib
from typing import Annotated

import numpy as np
from fastapi import APIRouter, Body, Query, Request
from pydantic import Field
from starlette.responses import Response

from core.body.inertia import inertia_from_input, k_parameters
from core.errors import InertiaNotPhysicalError

from ..compute import run_heavy
from ..errors import LimitExceededError, RequestError, clip
from ..pictures.diagram import stability_diagram
from ..pictures.http import image_responses, picture_format, picture_response
from ..pictures.render import figure_bytes, rendering
from ..pictures.time_history import design_caption, time_history_figure
from ..schemas.inertia import check_inertia
from ..schemas.picture import MAX_PX, MIN_PX, ImageFormat
from ..schemas.plots import (
    MAX_DESIGNS,
    MAX_LABEL_CHARS,
    MAX_PLOT_SAMPLES,
    STABILITY_DIAGRAM_EXAMPLES,
    DesignPoint,
    StabilityDiagramRequest,
    check_label,
)
from ..schemas.time_history_plot import TIME_HISTORY_EXAMPLES, TimeHistoryPlotRequest
from ..simulation import prepare, run

router = APIRouter(prefix="/v1/plots", tags=["plots"])

LETTERS = "ABCDEFGHIJKLMNOPQRSTUVWXYZ"


def design_points(designs: list[DesignPoint], names=None, fields=None) -> list[tuple[float, float, str]]:
    """(kx, ky, label) per design; inertias go through core.body.inertia (422 when not physical).

    names[i] is how an error calls design i's inertia (designs[i].inertia_kg_m2 by default), fields[i]
    the field the 422 names (names[i] by default)."""
    points = []
    for i, d in enumerate(designs):
        if d.inertia_kg_m2 is not None:
            name = names[i] if names else f"designs[{i}].inertia_kg_m2"
            try:
                principal = inertia_from_input(d.inertia_kg_m2, name)
            except InertiaNotPhysicalError as exc:
                exc.field = fields[i] if fields else name
                raise
            kx, ky, _ = (float(v) for v in k_parameters(*principal.moments_kg_m2))
        else:
            kx, ky = d.kx, d.ky
        points.append((kx, ky, d.label if d.label is not None else LETTERS[i % len(LETTERS)]))
    return points


async def render_diagram(request: Request, points, fmt: str, width_px: int, height_px: int,
                         wheel_parameter: float = 0.0) -> Response:
    def work() -> Response:
        with rendering():
            fig, _ = stability_diagram(points, width_px=width_px, height_px=height_px, wheel_parameter=wheel_parameter)
            data = figure_bytes(fig, fmt)
        return picture_response(data, fmt, "stability-diagram")

    return await run_heavy(request, work)


@router.post(
    "/stability-diagram",
    operation_id="plots-stability-diagram-post",
    summary="Stability diagram with designs (SVG or PNG)",
    response_class=Response,
    responses=image_responses("The Kx-Ky stability diagram"),
)
async def stability_diagram_post(
    req: Annotated[StabilityDiagramRequest, Body(openapi_examples=STABILITY_DIAGRAM_EXAMPLES)], request: Request
) -> Response:
    """The Kx-Ky stability diagram (docs/physics.md#regions) with design points marked.

    The physical square, the boundary curves (Kx = 0, Ky = 0, Kx = Ky, and
    (1 + 3Ky + KxKy)^2 = 16 KxKy), the eight regions shaded and numbered, a legend with their
    names, and each design marked and labelled. Designs are inertias (principal moments or a
    tensor) or (Kx, Ky) points. The body of a /v1/stability request (inertia_kg_m2 or mass_model,
    orbit, model) is accepted as it is: its design is marked first, A unless label is given.
    With `wheel_parameter` h_hat = hz / (n Iz) != 0: the set that is stable with that pitch wheel, the
    rigid body's stable edges dashed.
    """
    fmt = picture_format(req.format, request.headers.get("accept"))
    if req.orbit is not None:
        req.orbit.to_core()  # the checks of /v1/stability (a circular orbit); Kx, Ky do not depend on it
    designs = req.marked()
    own = len(designs) - len(req.designs)
    names = ["inertia_kg_m2"] * own + [f"designs[{i}].inertia_kg_m2" for i in range(len(req.designs))]
    points = design_points(designs, names)
    return await render_diagram(request, points, fmt, req.width_px, req.height_px, req.wheel_parameter)


KQuery = list[Annotated[float, Field(ge=-1.0, le=1.0, allow_inf_nan=False)]]
KxQuery = Annotated[KQuery, Query(
    description="Kx of a design point (dimensionless), within [-1, 1]; repeat for several points, each with its ky.")]
KyQuery = Annotated[KQuery, Query(description="Ky of a design point (dimensionless), within [-1, 1]; as many as kx.")]
InertiaQuery = Annotated[list[str], Query(
    description="A design by its principal moments 'Ix,Iy,Iz' (kg m^2), e.g. 100,200,250; repeat for several.")]
LabelQuery = Annotated[list[str], Query(
    description=("Labels of the designs in order: first the (kx, ky) points, then the inertias; "
                 "A, B, C ... for those without one."))]
FormatQuery = Annotated[ImageFormat | None, Query(
    description="svg or png; when absent the Accept header decides, SVG by default.")]
WidthQuery = Annotated[int, Query(ge=MIN_PX, le=MAX_PX, description=f"Picture width (px), {MIN_PX} to {MAX_PX}.")]
HeightQuery = Annotated[int, Query(ge=MIN_PX, le=MAX_PX, description=f"Picture height (px), {MIN_PX} to {MAX_PX}.")]
WheelQuery = Annotated[float, Query(ge=-1e6, le=1e6, allow_inf_nan=False, description=(
    "A pitch wheel as h_hat = hz / (n Iz) (dimensionless), as the POST form's wheel_parameter; 0 by default."))]
GET_PARAMETERS = ("kx", "ky", "inertia", "label", "format", "width_px", "height_px", "wheel_parameter")


@router.get(
    "/stability-diagram",
    operation_id="plots-stability-diagram-get",
    summary="Stability diagram from query parameters (SVG or PNG)",
    response_class=Response,
    responses=image_responses("The Kx-Ky stability diagram"),
)
async def stability_diagram_get(
    request: Request,
    kx: KxQuery = [],
    ky: KyQuery = [],
    inertia: InertiaQuery = [],
    label: LabelQuery = [],
    format: FormatQuery = None,
    width_px: WidthQuery = 600,
    height_px: HeightQuery = 600,
    wheel_parameter: WheelQuery = 0.0,
) -> Response:
    """The stability diagram for query parameters, for an <img src> or a link.

    For example /v1/plots/stability-diagram?kx=0.5&ky=0.75&label=A, or
    ?inertia=100,200,250&label=Lagrange&format=png. The POST form also takes full tensors.
    """
    for name in request.query_params:
        if name not in GET_PARAMETERS:
            close = difflib.get_close_matches(name.lower(), GET_PARAMETERS, n=1)
            hint = f" (did you mean {close[0]}?)" if close else ""
            raise RequestError(
                f"{name} is not a known query parameter{hint}; allowed are {', '.join(GET_PARAMETERS)}", field=name
            )
    if len(kx) != len(ky):
        raise RequestError(f"give as many ky as kx; found {len(kx)} kx and {len(ky)} ky", field="ky")
    count = len(kx) + len(inertia)
    if count > MAX_DESIGNS:
        raise LimitExceededError(f"{count} designs exceed the limit of {MAX_DESIGNS}", field="kx")
    if len(label) > count:
        raise RequestError(f"{len(label)} labels for {count} designs; give at most one label per design", field="label")
    for i, text in enumerate(label):
        if not 1 <= len(text) <= MAX_LABEL_CHARS:
            raise RequestError(f"label[{i}] must have 1 to {MAX_LABEL_CHARS} characters, found {len(text)}",
                               field="label")
        try:
            check_label(text)
        except ValueError as exc:
            raise RequestError(f"label[{i}]: {exc}", field="label") from None
    designs = [DesignPoint(kx=x, ky=y) for x, y in zip(kx, ky, strict=True)]
    for i, text in enumerate(inertia):
        parts = [p.strip() for p in text.split(",")]
        try:
            values = [float(p) for p in parts]
            if len(values) != 3 or not all(np.isfinite(values)):
                raise ValueError
        except ValueError:
            raise RequestError(
                f"inertia[{i}] must be three finite numbers 'Ix,Iy,Iz' (kg m^2), found {clip(text)!r}",
                field="inertia",
            ) from None
        try:
            designs.append(DesignPoint(inertia_kg_m2=check_inertia(values)))
        except ValueError as exc:
            raise RequestError(f"inertia[{i}] {exc}", field="inertia") from None
    for i, text in enumerate(label):
        designs[i] = designs[i].model_copy(update={"label": text})
    fmt = picture_format(format, request.headers.get("accept"))
    names = [f"kx[{i}]" for i in range(len(kx))] + [f"inertia[{i}]" for i in range(len(inertia))]
    points = design_points(designs, names, [name.split("[")[0] for name in names])
    return await render_diagram(request, points, fmt, width_px, height_px, wheel_parameter)


@router.post(
    "/time-history",
    operation_id="plots-time-history",
    summary="Time history of the angles (SVG or PNG)",
    response_class=Response,
    responses=image_responses("The attitude angles against time"),
)
async def time_history(
    req: Annotated[TimeHistoryPlotRequest, Body(openapi_examples=TIME_HISTORY_EXAMPLES)], request: Request
) -> Response:
    """Euler angles alpha_x, alpha_y, alpha_z (deg) against time (orbits), for a /v1/simulate body.

    With models ["nonlinear", "linear"] both are drawn from the same initial state, the
    nonlinear solid and the linear dashed. The header X-Integrator-Success is false when the
    nonlinear integrator stopped early (the picture then ends there).
    """
    fmt = picture_format(req.format, request.headers.get("accept"))
    models = req.plotted_models()
    if req.samples > MAX_PLOT_SAMPLES:
        raise LimitExceededError(
            f"samples = {req.samples} exceeds the limit of {MAX_PLOT_SAMPLES} for a picture "
            "(use /v1/simulate for the numbers)",
            field="samples",
        )
    inputs = prepare(req, request.app.state.settings, allow_eccentric=True)

    def work() -> Response:
        histories = [run(inputs, model) for model in models]
        with rendering():
            fig = time_history_figure(histories, inputs.orbit.period_s, width_px=req.width_px, height_px=req.height_px,
                                      caption=design_caption(inputs.principal.moments_kg_m2, inputs.orbit))
            data = figure_bytes(fig, fmt)
        success = all(h.success for h in histories)
        return picture_response(data, fmt, "time-history", {"X-Integrator-Success": "true" if success else "false"})

    return await run_heavy(request, work)
