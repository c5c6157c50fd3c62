"""The command line, mirroring the HTTP API: ``gg-attitude COMMAND BODY [--server URL] [--format F]``.

Each endpoint command (stability, linear-model, simulate, batch, torque, ...; see ENDPOINTS)
takes the same JSON body as its endpoint, from a file or stdin (``-``). By default it computes on
this machine: the request goes through the web app itself, in-process (the same validation,
errors and JSON as the server; GG_* settings apply, except API keys). With ``--server URL`` it is
sent to that server (``--api-key`` for one with GG_API_KEYS). The answer is printed on stdout
(or written to ``--out``) exactly as the endpoint answers it: JSON, or CSV / Arrow / SVG / PNG
with ``--format``, which is passed on as the Accept header. An error's JSON body goes to stderr.

``gg-attitude sweep spec.json`` submits a sweep and follows it to the end (``--server``), or runs
it on this machine through the server's own runner and store: the local process pool, or Dask if
GG_DASK_SCHEDULER is set (a temporary SQLite file unless --db). The runs are written to --out
(CSV, or NDJSON for a .ndjson name) and the summary is printed on stdout as JSON.
``gg-attitude serve [--host H] [--port P]`` serves the web API (app.server).

Exit codes (EXIT_CODES): 0 done; 2 the input was refused (a 4xx answer, e.g. 422 with the reason,
or a body that cannot be read); 1 a server or other failure (5xx, no connection, a sweep that
failed or was cancelled); 130 interrupted.
"""

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

DONE_STATES = ("done", "failed", "cancelled", "interrupted")

EXIT_CODES = {0: "done", 1: "a server or other failure (5xx, 429 retry later, no connection, a failed sweep)",
              2: "the input was refused (4xx, e.g. 422 with the reason; an unreadable body file)",
              130: "interrupted"}

ENDPOINTS: dict[str, tuple[str, str, str]] = {
    # command: (method, path, what it does)
    "info": ("GET", "/v1/info", "version, constants (central bodies), conventions and limits"),
    "stability": ("POST", "/v1/stability", "stability verdict, region and modes of a design"),
    "linear-model": ("POST", "/v1/linear-model", "the 6x6 linear model, eigenvectors, polynomials"),
    "simulate": ("POST", "/v1/simulate", "time history, linear or nonlinear (JSON, or --format csv/arrow)"),
    "batch": ("POST", "/v1/batch/stability", "stability of many designs (JSON or CSV body; --format csv/arrow)"),
    "torque": ("POST", "/v1/torque", "gravity-gradient torque at an attitude"),
    "orientations": ("POST", "/v1/orientations", "every assignment of principal axes to LVLH, best first"),
    "robustness": ("POST", "/v1/robustness", "K-plane margins, tolerance on the moments, bounded motion"),
    "mass-properties": ("POST", "/v1/mass-properties", "mass, centre of mass and tensor of a body built from parts"),
    "stability-map": ("POST", "/v1/stability-map", "regions of the Kx-Ky stability diagram, as data"),
    "equilibria": ("POST", "/v1/equilibria", "relative equilibria, with a wheel or without"),
    "pointing-budget": ("POST", "/v1/pointing-budget", "disturbance torques and the pointing error they cause"),
    "pointing-statistics": ("POST", "/v1/pointing-budget", "the ECSS indices of a budget (its statistics block), "
                            "scale and random_body sources, a Monte Carlo"),
    "eccentric-pitch": ("POST", "/v1/eccentric/pitch-libration", "periodic pitch libration on an eccentric orbit"),
    "eccentric-chart": ("POST", "/v1/eccentric/stability-chart", "stability chart against eccentricity"),
    "eccentric-linear-model": ("POST", "/v1/eccentric/linear-model", "A(nu), monodromy and Floquet multipliers"),
    "damper": ("POST", "/v1/design/damper", "damper tuning for a design"),
    "boom-length": ("POST", "/v1/design/boom-length", "boom length for a target pitch period or margin"),
    "attitude-convert": ("POST", "/v1/attitude/convert", "convert an attitude between representations"),
    "diagram": ("POST", "/v1/plots/stability-diagram", "the stability diagram with designs (SVG, or --format png)"),
    "time-history": ("POST", "/v1/plots/time-history", "the angles against time, a picture (SVG or PNG)"),
}
"""The endpoint commands: each sends its body to one endpoint and prints the answer."""

MEDIA = {"json": "application/json", "csv": "text/csv", "arrow": "application/vnd.apache.arrow.stream",
         "ndjson": "application/x-ndjson", "svg": "image/svg+xml", "png": "image/png"}
"""--format name -> the Accept header sent."""
BODY_TYPES = {".csv": "text/csv", ".arrow": "application/vnd.apache.arrow.stream",
              ".parquet": "application/vnd.apache.parquet"}
"""Body file suffix -> its Content-Type (JSON otherwise)."""


class ProgressBar:
    """A one-line progress bar on a terminal; occasional plain lines elsewhere."""

    def __init__(self, stream=None, width=30, enabled=True):
        self.stream = stream if stream is not None else sys.stderr
        self.width = width
        self.enabled = enabled
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self._last = 0.0

    def update(self, state, done, total, rate=None, eta=None, final=False):
        if not self.enabled:
            return
        now = time.monotonic()
        if not (self.tty or final or now - self._last >= 2.0):
            return
        self._last = now
        frac = done / total if total else 1.0
        filled = int(round(frac * self.width))
        bar = "#" * filled + "." * (self.width - filled)
        parts = [f"[{bar}] {100 * frac:5.1f}% {done}/{total} runs", state]
        if rate:
            parts.append(f"{rate:.0f} runs/s")
        if eta is not None and state == "running":
            parts.append(f"ETA {eta:.0f} s")
        line = "  ".join(parts)
        if self.tty:
            self.stream.write("\r" + line.ljust(90) + ("\n" if final else ""))
        else:
            self.stream.write(line + "\n")
        self.stream.flush()


def _fmt(path: Path, given: str | None) -> str:
    if given:
        return given
    return "ndjson" if path.suffix in (".ndjson", ".jsonl") else "csv"


def _print_summary(job: dict, out: Path, summary_path: Path | None):
    text = json.dumps({"id": job["id"], "state": job["state"], "summary": job.get("summary")}, indent=2)
    if summary_path:
        summary_path.write_text(text + "\n")
    else:
        print(text)
    print(f"runs written to {out}", file=sys.stderr)


def exit_code(status: int) -> int:
    """The exit code of an HTTP status: 2 for a refused input (4xx), 1 for a failure the caller can
    only retry (5xx, 429 with Retry-After), 0 for success."""
    if status < 400:
        return 0
    return 2 if status < 500 and status != 429 else 1


def api_headers(api_key: str | None) -> dict[str, str]:
    return {"X-API-Key": api_key} if api_key else {}


def sweep_on_server(spec: dict, server: str | None, out: Path, fmt: str, bar: ProgressBar, summary_path=None,
                    client=None, poll_s: float = 0.5, api_key: str | None = None) -> int:
    """Submit to a server, follow the job, download the runs. ``client``: an httpx.Client to use."""
    import httpx

    own = client is None
    if own:
        client = httpx.Client(base_url=server.rstrip("/"), timeout=60.0, headers=api_headers(api_key))
    try:
        try:
            r = client.post("/v1/sweeps", json=spec)
        except httpx.HTTPError as exc:
            print(f"gg-attitude: cannot reach {server}: {exc}", file=sys.stderr)
            return 1
        if r.status_code != 202:
            try:
                detail = r.json().get("detail", r.text)
            except ValueError:
                detail = r.text
            code = exit_code(r.status_code)
            verb = "refused" if code == 2 else "could not take"
            retry = f" (Retry-After: {r.headers['retry-after']} s)" if "retry-after" in r.headers else ""
            print(f"gg-attitude: the server {verb} the sweep ({r.status_code}): {detail}{retry}", file=sys.stderr)
            return code
        job = r.json()
        print(f"sweep {job['id']} submitted", file=sys.stderr)
        try:
            while job["state"] not in DONE_STATES:
                p = job["progress"]
                bar.update(job["state"], p["runs_done"], p["runs_total"], p["rate_runs_s"], p["eta_s"])
                time.sleep(poll_s)
                job = client.get(f"/v1/sweeps/{job['id']}").json()
        except KeyboardInterrupt:
            client.delete(f"/v1/sweeps/{job['id']}")
            print(f"\ngg-attitude: interrupted; sweep {job['id']} cancelled", file=sys.stderr)
            return 130
        p = job["progress"]
        bar.update(job["state"], p["runs_done"], p["runs_total"], p["rate_runs_s"], p["eta_s"], final=True)
        with client.stream("GET", f"/v1/sweeps/{job['id']}/runs", params={"format": fmt}) as runs, \
                open(out, "wb") as f:
            for part in runs.iter_bytes():
                f.write(part)
        if job["state"] != "done":
            print(f"gg-attitude: sweep {job['id']} {job['state']}: {job.get('error')}", file=sys.stderr)
            return 1
        _print_summary(job, out, summary_path)
        return 0
    finally:
        if own:
            client.close()


def sweep_locally(spec: dict, out: Path, fmt: str, bar: ProgressBar, summary_path=None, workers=None, db=None,
                  chunk_runs=None) -> int:
    """Run the sweep on this machine through the server's own runner and store."""
    from pydantic import ValidationError

    from core.errors import InputError
    from core.sweep.runs import VALUE_COLUMNS

    from .errors import QueueFullError, ServerBusyError, ServiceError, validation_errors
    from .schemas.sweeps import SweepRequest
    from .settings import Settings
    from .sweeps.runner import SweepService
    from .sweeps.tables import csv_stream, ndjson_stream

    try:
        req = SweepRequest.model_validate(spec)
    except ValidationError as exc:
        from fastapi.exceptions import RequestValidationError

        errors = validation_errors(RequestValidationError(exc.errors()), SweepRequest)
        for e in errors:
            print(f"gg-attitude: {e['field'] or 'spec'}: {e['message']}", file=sys.stderr)
        return 2
    tmp = None
    if db is None:
        tmp = tempfile.TemporaryDirectory(prefix="gg-sweep-")
        db = Path(tmp.name) / "sweeps.sqlite3"
    overrides = {"sweeps_db_path": str(db), "warm_up": False}
    if workers is not None:
        overrides["sweep_workers"] = workers
    if chunk_runs is not None:
        overrides["sweep_chunk_runs"] = chunk_runs
    service = SweepService(Settings(**overrides))
    try:
        try:
            job = service.submit(req)
        except (InputError, ServiceError) as exc:
            print(f"gg-attitude: {exc}", file=sys.stderr)
            return 1 if isinstance(exc, (QueueFullError, ServerBusyError)) else 2
        try:
            while job.state not in DONE_STATES:
                bar.update(job.state, job.runs_done, job.runs_total, job.rate_runs_s,
                           (job.runs_total - job.runs_done) / job.rate_runs_s if job.rate_runs_s else None)
                time.sleep(0.2)
                job = service.get(job.id)
        except KeyboardInterrupt:
            service.cancel(job.id)
            print("\ngg-attitude: interrupted; sweep cancelled", file=sys.stderr)
            return 130
        bar.update(job.state, job.runs_done, job.runs_total, job.rate_runs_s, 0.0, final=True)
        chunks = service.store.iter_chunks(job.id, len(job.meta["quantities"]), len(VALUE_COLUMNS))
        stream = csv_stream(job.meta, chunks) if fmt == "csv" else ndjson_stream(job.meta, chunks)
        with open(out, "wb") as f:
            for part in stream:
                f.write(part)
        if job.state != "done":
            print(f"gg-attitude: sweep {job.state}: {job.error}", file=sys.stderr)
            return 1
        _print_summary({"id": job.id, "state": job.state, "summary": job.summary}, out, summary_path)
        return 0
    finally:
        service.close()
        if tmp is not None:
            tmp.cleanup()


INTEGRATING = frozenset({"/v1/simulate", "/v1/simulate/table", "/v1/plots/time-history", "/v1/pointing-budget",
                         "/v1/eccentric/pitch-libration", "/v1/eccentric/stability-chart",
                         "/v1/eccentric/linear-model"})
"""Paths whose answer runs a compiled integrator: in process, the kernels are compiled (or loaded
from numba's cache) before the request, so a cold cache's compilation is not charged to the
request's compute deadline."""


async def _local_request(method: str, path: str, **kw: Any) -> Any:
    import httpx

    from .main import create_app
    from .settings import Settings

    with tempfile.TemporaryDirectory(prefix="gg-cli-") as tmp:
        settings = Settings(warm_up=path in INTEGRATING, api_keys=[], access_log=False,
                            sweeps_db_path=str(Path(tmp) / "sweeps.sqlite3"))
        app = create_app(settings)
        async with app.router.lifespan_context(app):
            transport = httpx.ASGITransport(app=app, raise_app_exceptions=False)
            async with httpx.AsyncClient(transport=transport, base_url="http://gg-attitude.local") as c:
                return await c.request(method, path, **kw)


def send(server: str | None, client: Any, method: str, path: str, **kw: Any) -> Any:
    """One request: to ``client`` if given, else to the server at ``server``, else to the web app in
    this process (no network; the same validation, errors and JSON; GG_* settings apply except API
    keys and the access log; a temporary sweeps database; the integrator compiles on first use)."""
    import asyncio

    import httpx

    if client is not None:
        return client.request(method, path, **kw)
    if server:
        with httpx.Client(base_url=server.rstrip("/"), timeout=300.0) as c:
            return c.request(method, path, **kw)
    return asyncio.run(_local_request(method, path, **kw))


def read_body(name: str) -> bytes:
    """The body file's bytes ('-': stdin)."""
    return sys.stdin.buffer.read() if name == "-" else Path(name).read_bytes()


def call_endpoint(args: argparse.Namespace, client=None) -> int:
    """Send the body to the command's endpoint, print the answer; the exit code of EXIT_CODES."""
    import httpx

    method, path, _ = ENDPOINTS[args.command]
    headers = api_headers(args.api_key)
    if args.format:
        headers["Accept"] = MEDIA[args.format]
    body = None
    if method == "POST":
        try:
            body = read_body(args.body)
        except OSError as exc:
            print(f"gg-attitude: cannot read the body {args.body}: {exc}", file=sys.stderr)
            return 2
        headers["Content-Type"] = args.content_type or BODY_TYPES.get(Path(args.body).suffix.lower(),
                                                                       "application/json")
    params = []
    for item in args.param or []:
        name, sep, value = item.partition("=")
        if not sep:
            print(f"gg-attitude: --param takes NAME=VALUE, found {item!r}", file=sys.stderr)
            return 2
        params.append((name, value))
    try:
        r = send(args.server, client, method, path, content=body, headers=headers, params=params)
    except httpx.HTTPError as exc:
        print(f"gg-attitude: cannot reach {args.server}: {exc}", file=sys.stderr)
        return 1
    if r.status_code >= 400:
        text = r.text
        sys.stderr.write(text if text.endswith("\n") else text + "\n")
        return exit_code(r.status_code)
    data = r.content
    if args.indent is not None and r.headers.get("content-type", "").startswith("application/json"):
        data = json.dumps(json.loads(data), indent=args.indent).encode()
    if args.out:
        args.out.write_bytes(data)
        return 0
    if r.headers.get("content-type", "").startswith(("application/json", "text/")) and not data.endswith(b"\n"):
        data += b"\n"
    try:
        sys.stdout.buffer.write(data)
        sys.stdout.flush()
    except BrokenPipeError:  # e.g. | head: the reader has what it wanted; nothing more to flush at exit
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    return 0


def _where(p: argparse.ArgumentParser) -> None:
    p.add_argument("--server", metavar="URL",
                   help="send to this gg-attitude server, e.g. http://127.0.0.1:8000 (default: compute here)")
    p.add_argument("--api-key", metavar="KEY", help="the API key of a server with GG_API_KEYS (X-API-Key header)")


def build_parser() -> argparse.ArgumentParser:
    codes = "; ".join(f"{k} {v}" for k, v in EXIT_CODES.items())
    parser = argparse.ArgumentParser(
        prog="gg-attitude",
        description=("gg-attitude command line: each command takes the JSON body of its endpoint "
                     "(docs/ and /docs) and prints the endpoint's answer. Examples: examples/*.json."),
        epilog=f"Exit codes: {codes}.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    for command, (method, path, what) in ENDPOINTS.items():
        ep = sub.add_parser(command, help=f"{what} ({method} {path})",
                            description=f"{what}: {method} {path}.", epilog=f"Exit codes: {codes}.")
        if method == "POST":
            ep.add_argument("body", help=f"the body of {method} {path}: a JSON file ('-' for stdin)")
            ep.add_argument("--content-type", help="the body's media type (default from its suffix: .csv text/csv, "
                                                   ".arrow, .parquet; else application/json)")
        ep.add_argument("--format", choices=tuple(MEDIA),
                        help="the answer's format, sent as the Accept header (where the endpoint offers it)")
        ep.add_argument("--param", action="append", metavar="NAME=VALUE", help="a query parameter; repeat for more")
        ep.add_argument("--out", type=Path, help="write the answer here instead of stdout")
        ep.add_argument("--indent", type=int, nargs="?", const=2, metavar="N",
                        help="print a JSON answer indented by N spaces (2 when N is left out), for reading")
        _where(ep)
    sp = sub.add_parser("sweep", help="run a Monte Carlo or grid sweep (the body of POST /v1/sweeps)",
                        epilog=f"Exit codes: {codes}.")
    sp.add_argument("spec", type=Path, help="the sweep specification, a JSON file ('-' for stdin)")
    where = sp.add_mutually_exclusive_group()
    where.add_argument("--server", metavar="URL", help="submit to this gg-attitude server, e.g. http://127.0.0.1:8000")
    where.add_argument("--local", action="store_true", help="run on this machine (the default)")
    sp.add_argument("--api-key", metavar="KEY", help="the API key of a server with GG_API_KEYS (X-API-Key header)")
    sp.add_argument("--out", type=Path, default=Path("runs.csv"), help="where to write the runs (default runs.csv)")
    sp.add_argument("--format", choices=("csv", "ndjson"), help="format of --out (default from its suffix, else csv)")
    sp.add_argument("--summary", type=Path, help="write the summary JSON here instead of stdout")
    sp.add_argument("--workers", type=int, help="local: worker processes (default GG_SWEEP_WORKERS or the CPUs)")
    sp.add_argument("--chunk-runs", type=int, help="local: runs per chunk (default GG_SWEEP_CHUNK_RUNS)")
    sp.add_argument("--db", type=Path, help="local: keep the job in this SQLite file (default a temporary one)")
    sp.add_argument("--no-progress", action="store_true", help="no progress bar")
    from .server import build_parser as server_parser

    server_parser(sub.add_parser("serve", help="serve the web API (uvicorn with read deadlines; GG_* settings)"))
    return parser


def main(argv: list[str] | None = None, client: Any = None) -> int:
    """Run the command line; returns the exit code. ``client``: an httpx.Client to send to (tests)."""
    args = build_parser().parse_args(argv)
    if args.command == "serve":
        from .server import serve

        serve(args.host, args.port)
        return 0
    if args.command in ENDPOINTS:
        return call_endpoint(args, client)
    try:
        text = sys.stdin.read() if str(args.spec) == "-" else args.spec.read_text()
        spec = json.loads(text)
    except (OSError, ValueError) as exc:
        print(f"gg-attitude: cannot read the spec {args.spec}: {exc}", file=sys.stderr)
        return 2
    bar = ProgressBar(enabled=not args.no_progress)
    fmt = _fmt(args.out, args.format)
    if args.server or client is not None:
        return sweep_on_server(spec, args.server, args.out, fmt, bar, args.summary, client=client,
                               api_key=args.api_key)
    return sweep_locally(spec, args.out, fmt, bar, args.summary, workers=args.workers, db=args.db,
                         chunk_runs=args.chunk_runs)


if __name__ == "__main__":
    raise SystemExit(main())
