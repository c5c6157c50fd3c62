"""The command line: ``gg-attitude serve [--host H] [--port P]`` (the web service, app.server) and
``gg-attitude sweep spec.json [--server URL | --local] [--out runs.csv]``.

With --server the spec goes to POST /v1/sweeps of that server; the job is polled with a
progress bar on stderr, then the run table is downloaded. Without it (or with --local) the
same sweep runs on this machine: the local process pool, or Dask if GG_DASK_SCHEDULER is set,
through the same job runner and store as the server (a temporary SQLite file unless --db).
Either way the runs are written to --out (CSV, or NDJSON for a .ndjson name) and the summary
is printed on stdout as JSON.

Exit codes: 0 done, 1 the sweep failed or was cancelled, 2 the spec was refused, 130 interrupted.
"""

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

DONE_STATES = ("done", "failed", "cancelled", "interrupted")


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


def sweep_on_server(spec: dict, server: str | None, out: Path, fmt: str, bar: ProgressBar, summary_path=None,
                    client=None, poll_s: float = 0.5) -> int:
    """Submit to a server, follow the job, download the runs. ``client``: an httpx.Client to use."""
    import httpx

    own = client is None
    if own:
        client = httpx.Client(base_url=server.rstrip("/"), timeout=60.0)
    try:
        r = client.post("/v1/sweeps", json=spec)
        if r.status_code != 202:
            try:
                detail = r.json().get("detail", r.text)
            except ValueError:
                detail = r.text
            print(f"gg-attitude: the server refused the sweep ({r.status_code}): {detail}", file=sys.stderr)
            return 2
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
    from core.sweep import VALUE_COLUMNS

    from .errors import ServiceError, validation_errors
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
            return 2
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


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="gg-attitude", description="gg-attitude command line.")
    sub = parser.add_subparsers(dest="command", required=True)
    sp = sub.add_parser("sweep", help="run a Monte Carlo or grid sweep (the body of POST /v1/sweeps)")
    sp.add_argument("spec", type=Path, help="the sweep specification, a JSON file ('-' for stdin)")
    where = sp.add_mutually_exclusive_group()
    where.add_argument("--server", metavar="URL", help="submit to this gg-attitude server, e.g. http://127.0.0.1:8000")
    where.add_argument("--local", action="store_true", help="run on this machine (the default)")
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


def main(argv=None, client=None) -> int:
    args = build_parser().parse_args(argv)
    if args.command == "serve":
        from .server import serve

        serve(args.host, args.port)
        return 0
    try:
        text = sys.stdin.read() if str(args.spec) == "-" else args.spec.read_text()
        spec = json.loads(text)
    except (OSError, ValueError) as exc:
        print(f"gg-attitude: cannot read the spec {args.spec}: {exc}", file=sys.stderr)
        return 2
    bar = ProgressBar(enabled=not args.no_progress)
    fmt = _fmt(args.out, args.format)
    if args.server or client is not None:
        return sweep_on_server(spec, args.server, args.out, fmt, bar, args.summary, client=client)
    return sweep_locally(spec, args.out, fmt, bar, args.summary, workers=args.workers, db=args.db,
                         chunk_runs=args.chunk_runs)


if __name__ == "__main__":
    raise SystemExit(main())
