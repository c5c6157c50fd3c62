"""/v1/sweeps: Monte Carlo and grid sweeps as jobs (submit, list, poll, fetch the runs, cancel, delete).

With GG_API_KEYS set, a sweep belongs to the key that created it: other keys get 404 for it, and
each key has its own quota of queued sweeps (GG_MAX_QUEUED_SWEEPS_PER_KEY)."""

from typing import Annotated, Literal

from fastapi import APIRouter, Body, Query, Request
from starlette.responses import Response, StreamingResponse

from ..arrow_io import ARROW, PARQUET
from ..middleware import tenant_of
from ..openapi_responses import content
from ..responses import CSV, NDJSON, dumps, json_response, negotiate
from ..schemas.errors import ErrorBody
from ..schemas.sweeps import SWEEP_EXAMPLES, State, SweepJob, SweepList, SweepRequest
from ..sweeps.job_http import create_responses, job_head, job_pace, not_found_responses
from ..sweeps.runner import service_for
from ..sweeps.tables import arrow_stream, csv_stream, ndjson_stream, parquet_stream

router = APIRouter(prefix="/v1", tags=["sweeps"])

RUN_TABLES = {CSV: (csv_stream, "csv"), NDJSON: (ndjson_stream, "ndjson"), ARROW: (arrow_stream, "arrow"),
              PARQUET: (parquet_stream, "parquet")}
"""Media type of the run table -> (writer, format name and file suffix)."""
NOT_FOUND = not_found_responses("sweep")


def job_body(job, request: Request) -> dict:
    base = f"/v1/sweeps/{job.id}"
    rate, eta = job_pace(job)
    return {
        **job_head(job),
        "progress": {
            "runs_done": job.runs_done,
            "runs_total": job.runs_total,
            "chunks_done": job.chunks_done,
            "chunks_total": job.chunks_total,
            "fraction": job.runs_done / job.runs_total if job.runs_total else 1.0,
            "rate_runs_s": rate,
            "eta_s": eta,
        },
        "error": job.error,
        "spec": job.spec,
        "summary": job.summary,
        "links": {"self": base, "runs": base + "/runs"},
    }


@router.post(
    "/sweeps",
    operation_id="sweeps-create",
    summary="Submit a Monte Carlo or grid sweep of nonlinear runs",
    status_code=202,
    response_model=SweepJob,
    responses=create_responses("GG_MAX_QUEUED_SWEEPS sweeps (or this key's GG_MAX_QUEUED_SWEEPS_PER_KEY)"),
)
def create_sweep(req: Annotated[SweepRequest, Body(openapi_examples=SWEEP_EXAMPLES)], request: Request) -> Response:
    """Submit a sweep; returns its job at once (202) while it runs in the background."""
    job = service_for(request.app).submit(req, owner=tenant_of(request.scope))
    body = job_body(job, request)
    return Response(dumps(body), status_code=202, media_type="application/json",
                    headers={"Location": body["links"]["self"]})


@router.get("/sweeps", operation_id="sweeps-list", response_model=SweepList, responses=NOT_FOUND,
            summary="List your sweeps, newest first, a page at a time (optionally of one state).")
def list_sweeps(
    request: Request,
    limit: Annotated[int, Query(ge=1, le=1000, description="Most sweeps listed (count).")] = 100,
    offset: Annotated[int, Query(ge=0, le=10**9, description="Sweeps skipped before the page, newest first "
                                 "(count); follow next instead of counting.")] = 0,
    state: Annotated[State | None, Query(description="Only sweeps in this state.")] = None,
) -> Response:
    """The caller's sweeps, newest first, a page at a time (with API keys, those of the caller's key only)."""
    jobs = service_for(request.app).list(owner=tenant_of(request.scope), limit=limit + 1, offset=offset, state=state)
    nxt = None
    if len(jobs) > limit:
        jobs = jobs[:limit]
        query = f"limit={limit}&offset={offset + limit}" + (f"&state={state}" if state else "")
        nxt = f"/v1/sweeps?{query}"
    return json_response({"sweeps": [job_body(job, request) for job in jobs], "next": nxt})


@router.get("/sweeps/{job_id}", operation_id="sweeps-get", summary="Get a sweep's state, progress and summary",
            response_model=SweepJob, responses=NOT_FOUND)
def get_sweep(job_id: str, request: Request) -> Response:
    """State, progress and, when done, the summary of a sweep."""
    return json_response(job_body(service_for(request.app).get(job_id, tenant_of(request.scope)), request))


@router.get(
    "/sweeps/{job_id}/runs",
    operation_id="sweeps-runs",
    summary="Download a sweep's run table as CSV or NDJSON",
    responses={
        200: {
            "description": (
                "Every finished run, in run order: inputs (SI, unit in the name) and the metrics kept. CSV "
                "(text/csv, the default), NDJSON (application/x-ndjson), an Arrow IPC stream "
                "(application/vnd.apache.arrow.stream) or Parquet (application/vnd.apache.parquet), by format or "
                "the Accept header. "
                "While the sweep runs, only the finished chunks are listed. X-Sweep-State gives the state."
            ),
            "content": content((CSV, NDJSON, ARROW, PARQUET)),
        },
        406: {"model": ErrorBody, "description": "The Accept header allows none of CSV, NDJSON, Arrow and Parquet."},
        **NOT_FOUND,
    },
)
def sweep_runs(
    job_id: str,
    request: Request,
    format: Annotated[Literal["csv", "ndjson", "arrow", "parquet"] | None,
                      Query(description="csv, ndjson, arrow or parquet; else from Accept.")] = None,
) -> Response:
    """Stream every run's inputs and metrics as CSV, NDJSON, Arrow or Parquet."""
    service = service_for(request.app)
    job = service.get(job_id, tenant_of(request.scope))
    if format is None:
        media = negotiate(request.headers.get("accept"), offered=tuple(RUN_TABLES))
    else:
        media = next(m for m, (_, name) in RUN_TABLES.items() if name == format)
    meta = job.meta
    chunks = service.verified_chunks(job)  # checked before the status line: a damaged table is a 503, not a cut 200
    if not chunks.job_exists:  # deleted since it was looked up: its snapshot holds none of its runs
        from ..errors import NotFoundError

        chunks.close()
        raise NotFoundError(f"no sweep with id {job_id!r}", field="id")
    writer, suffix = RUN_TABLES[media]
    stream = writer(meta, chunks)
    headers = {"Content-Disposition": f'attachment; filename="sweep-{job.id}.{suffix}"', "X-Sweep-State": job.state}
    return StreamingResponse(stream, media_type=f"{media}; charset=utf-8" if media == CSV else media, headers=headers)


@router.delete(
    "/sweeps/{job_id}",
    operation_id="sweeps-cancel",
    summary="Cancel a running sweep or remove a finished one",
    response_model=SweepJob,
    responses={200: {"description": "A queued or running sweep, now cancelled (its finished runs stay readable; "
                      "its running chunks are stopped within about a second). A sweep that finished while the "
                      "DELETE was served is returned in its final state: a second DELETE removes it."},
               204: {"description": "A finished sweep (done, failed, cancelled, interrupted), now removed."},
               **NOT_FOUND},
)
def cancel_sweep(job_id: str, request: Request) -> Response:
    """Cancel a queued or running sweep (200, the job); remove a finished one (204)."""
    job = service_for(request.app).delete(job_id, tenant_of(request.scope))
    if job is None:
        return Response(status_code=204)
    return json_response(job_body(job, request))
