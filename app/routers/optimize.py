"""/v1/design/optimize: multi-objective design optimisation as a job on the sweep backends (submit, poll, fetch
the evaluations, cancel, delete), and POST /v1/plots/pareto-front.

The job shares the sweeps' store, queue, quotas (GG_MAX_QUEUED_SWEEPS, GG_MAX_QUEUED_SWEEPS_PER_KEY), retention
(GG_SWEEPS_KEEP_S, GG_SWEEPS_KEEP_BYTES) and backend (the local pool or GG_DASK_SCHEDULER); with GG_API_KEYS it
belongs to the key that created it."""

from typing import Annotated, Literal

from fastapi import APIRouter, Body, Query, Request
from starlette.responses import Response, StreamingResponse

from ..arrow_io import ARROW
from ..compute import run_heavy
from ..cost import check_optimize_work, optimize_evaluation_work
from ..design_problem import design_problem
from ..errors import LimitExceededError, NotFoundError, RequestError
from ..middleware import tenant_of
from ..openapi_responses import content
from ..pictures.http import image_responses, picture_format, picture_response
from ..pictures.pareto_front import pareto_front_figure
from ..pictures.render import figure_bytes, rendering
from ..responses import CSV, dumps, json_response, negotiate
from ..schemas.errors import ErrorBody
from ..schemas.optimize import (
    OPTIMIZE_EXAMPLES,
    PARETO_EXAMPLES,
    OptimizeJob,
    OptimizeRequest,
    ParetoFrontPlotRequest,
)
from ..sweeps.job_http import create_responses, job_head, job_pace, not_found_responses
from ..sweeps.runner import service_for

router = APIRouter(prefix="/v1", tags=["design"])

KIND = "optimize"
NOT_FOUND = not_found_responses("optimisation")


def job_body(job) -> dict:
    base = f"/v1/design/optimize/{job.id}"
    rate, eta = job_pace(job)
    return {
        **job_head(job),
        "progress": {
            "evaluations_done": job.runs_done, "evaluations_total": job.runs_total,
            "fraction": job.runs_done / job.runs_total if job.runs_total else 1.0, "rate_evaluations_s": rate,
            "eta_s": eta,
        },
        "error": job.error, "spec": job.spec, "result": job.summary,
        "links": {"self": base, "evaluations": base + "/evaluations"},
    }


@router.post(
    "/design/optimize",
    operation_id="design-optimize-create",
    summary="Submit a multi-objective design optimisation (NSGA-II) as a job",
    status_code=202,
    response_model=OptimizeJob,
    responses=create_responses("GG_MAX_QUEUED_SWEEPS jobs (sweeps and optimisations), or this key's "
                               "GG_MAX_QUEUED_SWEEPS_PER_KEY,"),
)
def create_optimization(req: Annotated[OptimizeRequest, Body(openapi_examples=OPTIMIZE_EXAMPLES)],
                        request: Request) -> Response:
    """Submit an optimisation; returns its job at once (202) while the generations run on the sweep backend."""
    from ..sweeps.optimize import job_meta

    settings = request.app.state.settings
    total = req.algorithm.population * req.algorithm.generations
    if total > settings.max_sweep_runs:
        raise LimitExceededError(f"population x generations must be at most {settings.max_sweep_runs} evaluations "
                                 f"(GG_MAX_SWEEP_RUNS), found {total}", field="algorithm")
    problem = design_problem(req)  # a problem no evaluation could answer: 422 now, not a failed job
    per_evaluation = optimize_evaluation_work(problem, settings)  # the rods' nonlinear settling runs
    if per_evaluation > 0.0:
        check_optimize_work(total, per_evaluation, settings)
    service = service_for(request.app)
    job = service.enqueue(req.model_dump(mode="json", exclude_none=True), job_meta(req), total,
                          owner=tenant_of(request.scope), kind=KIND)
    body = job_body(job)
    return Response(dumps(body), status_code=202, media_type="application/json",
                    headers={"Location": body["links"]["self"]})


@router.get("/design/optimize/{job_id}", operation_id="design-optimize-get", response_model=OptimizeJob,
            summary="Get an optimisation's state, progress and, when done, its front", responses=NOT_FOUND)
def get_optimization(job_id: str, request: Request) -> Response:
    """State, progress and, when done, the result (the front, the best design with one objective)."""
    return json_response(job_body(service_for(request.app).get(job_id, tenant_of(request.scope), KIND)))


TABLES = {CSV: "csv", ARROW: "arrow"}


@router.get(
    "/design/optimize/{job_id}/evaluations",
    operation_id="design-optimize-evaluations",
    summary="Download every evaluation of an optimisation as CSV or Arrow",
    responses={
        200: {"description": "Every design evaluated, in evaluation order: generation, variables (SI), the "
              "quantities, verdict, region, feasibility and violation. CSV (the default) or an Arrow IPC stream, by "
              "format or Accept. While it runs, the finished chunks only. X-Sweep-State gives the state.",
              "content": content((CSV, ARROW))},
        406: {"model": ErrorBody, "description": "The Accept header allows neither CSV nor Arrow."},
        **NOT_FOUND,
    },
)
def optimization_evaluations(
    job_id: str, request: Request,
    format: Annotated[Literal["csv", "arrow"] | None, Query(description="csv or arrow; else from Accept.")] = None,
) -> Response:
    """Stream every evaluation as CSV or Arrow."""
    from core.design import EVALUATION_COLUMNS

    from ..sweeps.optimize import arrow_stream, csv_stream

    service = service_for(request.app)
    job = service.get(job_id, tenant_of(request.scope), KIND)
    media = negotiate(request.headers.get("accept"), offered=tuple(TABLES)) if format is None else (
        CSV if format == "csv" else ARROW)
    service.store.verify(job.id)
    chunks = service.store.iter_chunks(job.id, len(job.meta["variables"]) + 1, len(EVALUATION_COLUMNS))
    if not chunks.job_exists:
        chunks.close()
        raise NotFoundError(f"no optimisation with id {job_id!r}", field="id")
    writer = csv_stream if media == CSV else arrow_stream
    headers = {"Content-Disposition": f'attachment; filename="optimize-{job.id}.{TABLES[media]}"',
               "X-Sweep-State": job.state}
    return StreamingResponse(writer(job.meta, chunks), media_type=f"{media}; charset=utf-8" if media == CSV else media,
                             headers=headers)


@router.delete(
    "/design/optimize/{job_id}",
    operation_id="design-optimize-cancel",
    summary="Cancel a running optimisation or remove a finished one",
    response_model=OptimizeJob,
    responses={200: {"description": "A queued or running optimisation, now cancelled (its finished evaluations stay "
                      "readable; its running chunks are stopped within about a second)."},
               204: {"description": "A finished optimisation, now removed."}, **NOT_FOUND},
)
def cancel_optimization(job_id: str, request: Request) -> Response:
    """Cancel a queued or running optimisation (200, the job); remove a finished one (204)."""
    job = service_for(request.app).delete(job_id, tenant_of(request.scope), KIND)
    if job is None:
        return Response(status_code=204)
    return json_response(job_body(job))


@router.post("/plots/pareto-front", operation_id="plots-pareto-front-post", tags=["plots"],
             summary="Draw a Pareto front (SVG or PNG)", response_class=Response,
             responses=image_responses("The front, objective against objective"))
async def pareto_front_plot(req: Annotated[ParetoFrontPlotRequest, Body(openapi_examples=PARETO_EXAMPLES)],
                            request: Request) -> Response:
    """The front of GET /v1/design/optimize/{id} (result.front) drawn: x against y (the first two objectives by
    default; one objective is drawn against the point's rank)."""
    fmt = picture_format(req.format, request.headers.get("accept"))
    names = list(req.front[0].objectives)
    x = req.x or (names[0] if names else None)
    y = req.y or (next((n for n in names if n != x), None) if req.x is None or req.y is None else req.y)
    for axis, name in (("x", x), ("y", y)):
        if name is not None and any(name not in p.objectives for p in req.front):
            raise RequestError(f"{axis}: expected an objective every front point has, found {name!r}", field=axis)
    if x is None:
        raise RequestError("front: expected points with objectives, found none", field="front")
    points = [p.objectives for p in req.front]

    def work() -> Response:
        with rendering():
            data = figure_bytes(pareto_front_figure(points, x, y, req.width_px, req.height_px), fmt)
        return picture_response(data, fmt, "pareto-front")

    return await run_heavy(request, work)
