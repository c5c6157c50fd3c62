"""Peak memory of a real server answering decompression-bomb batch bodies (Arrow IPC, Parquet).

    .venv/bin/python benchmarks/bomb_memory.py [--root CHECKOUT] [--max-rss-mib 3072] [--only NAME,...]

Loopback only: starts ``python -m app.server`` from --root (default: this checkout) on a free
127.0.0.1 port with GG_WARM_UP=false and a sweeps database in a temporary directory, sends each body
to POST /v1/batch/stability?altitude_km=500 (a new server per case, after one small request),
and samples the server's resident memory (VmRSS) every
5 ms while the request runs. Printed per case: body size, rows the body holds, status, seconds, RSS
before and at peak, and the growth (MiB). Bounded: the server is killed as soon as its RSS passes
--max-rss-mib (the case then reads "killed"), so an old checkout cannot take the machine down, and
every case's body is built here from columns of zeros (calloc'd: they take no memory until read).
"""

import argparse
import os
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import httpx
import numpy as np
import pyarrow as pa
import pyarrow.ipc as ipc
import pyarrow.parquet as pq

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from benchmarks.server import free_port, rss_mib  # noqa: E402

ARROW = "application/vnd.apache.arrow.stream"
PARQUET = "application/vnd.apache.parquet"


def arrow_body(rows: int, batch_rows: int, compression: str | None = "zstd", random: bool = False) -> bytes:
    """An Arrow IPC stream of rows rows (Ix, Iy, Iz) in batches of batch_rows: zeros, or random numbers."""
    z = np.random.default_rng(1).uniform(100.0, 200.0, batch_rows) if random else np.zeros(batch_rows)
    batch = pa.record_batch({"Ix": z, "Iy": z + 50.0 if random else z, "Iz": z + 100.0 if random else z})
    sink = pa.BufferOutputStream()
    with ipc.new_stream(sink, batch.schema, options=ipc.IpcWriteOptions(compression=compression)) as w:
        for _ in range(rows // batch_rows):
            w.write_batch(batch)
    return sink.getvalue().to_pybytes()


def parquet_body(rows: int, group_rows: int) -> bytes:
    z = np.zeros(group_rows)
    table = pa.table({"Ix": z, "Iy": z, "Iz": z})
    sink = pa.BufferOutputStream()
    with pq.ParquetWriter(sink, table.schema, compression="zstd") as w:
        for _ in range(rows // group_rows):
            w.write_table(table, row_group_size=group_rows)
    return sink.getvalue().to_pybytes()


CASES = {  # name -> (builder, Content-Type, rows, concurrent requests)
    "arrow-50M-batches": (lambda: arrow_body(50_000_000, 125_000), ARROW, 50_000_000, 1),
    "arrow-50M-one-batch": (lambda: arrow_body(50_000_000, 50_000_000), ARROW, 50_000_000, 1),
    "arrow-50M-x8": (lambda: arrow_body(50_000_000, 125_000), ARROW, 50_000_000, 8),
    "parquet-150M": (lambda: parquet_body(150_000_000, 1_000_000), PARQUET, 150_000_000, 1),
    "arrow-16MiB-numbers": (lambda: arrow_body(690_000, 1_000, compression=None, random=True), ARROW, 690_000, 1),
    "arrow-100k-allowed": (lambda: arrow_body(100_000, 10_000, random=True), ARROW, 100_000, 1),
}


class Server:
    """python -m app.server from root on a loopback port, killed if its RSS passes max_rss_mib."""

    def __init__(self, root: Path, tmp: Path, max_rss_mib: float):
        self.port = free_port()
        env = {k: v for k, v in os.environ.items() if not k.startswith("GG_")}
        env.update({"PYTHONPATH": str(root), "GG_WARM_UP": "false", "HOME": str(tmp),
                    "GG_SWEEPS_DB_PATH": str(tmp / "sweeps.sqlite3")})
        self.proc = subprocess.Popen([sys.executable, "-m", "app.server", "--host", "127.0.0.1", "--port",
                                      str(self.port)], cwd=root, env=env, stdout=subprocess.DEVNULL,
                                     stderr=subprocess.DEVNULL)
        self.url = f"http://127.0.0.1:{self.port}"
        self.max_rss_mib = max_rss_mib
        self.killed = False
        deadline = time.monotonic() + 120
        while True:
            try:
                if httpx.get(self.url + "/healthz", timeout=1.0).status_code == 200:
                    return
            except httpx.HTTPError:
                pass
            if self.proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError("the server did not start")
            time.sleep(0.1)

    def peak_during(self, work):
        """(result of work(), RSS before, peak RSS while it ran) in MiB; the server is killed past the cap."""
        before = rss_mib(self.proc.pid)
        peak = [before]
        done = threading.Event()

        def sample():
            while not done.is_set():
                try:
                    now = rss_mib(self.proc.pid)
                except (OSError, RuntimeError):
                    return
                peak[0] = max(peak[0], now)
                if now > self.max_rss_mib and not self.killed:
                    self.killed = True
                    self.proc.kill()
                    return
                time.sleep(0.005)

        t = threading.Thread(target=sample)
        t.start()
        try:
            result = work()
        finally:
            done.set()
            t.join()
        return result, before, peak[0]

    def stop(self):
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.proc.kill()


def post(url: str, body: bytes, media: str):
    try:
        r = httpx.post(url + "/v1/batch/stability", params={"altitude_km": 500}, content=body,
                       headers={"Content-Type": media, "Accept": "application/json"}, timeout=120.0)
        return r.status_code, r.json()["errors"][0]["message"] if r.status_code != 200 else ""
    except httpx.HTTPError as e:
        return type(e).__name__, ""


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", default=str(Path(__file__).resolve().parents[1]),
                    help="checkout whose app/ the server runs (default: this one)")
    ap.add_argument("--max-rss-mib", type=float, default=3072.0, help="kill the server past this RSS (MiB)")
    ap.add_argument("--only", type=lambda v: v.split(","), default=list(CASES), help="cases, comma-separated")
    args = ap.parse_args(argv)
    print(f"root {args.root}; pyarrow {pa.__version__}; server killed past {args.max_rss_mib:g} MiB")
    print("| case | body | rows | status | s | RSS before, peak (MiB) | growth (MiB) | message |")
    print("|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory(prefix="bomb-memory-") as tmp:
        server = None
        for name in args.only:
            build, media, rows, concurrent = CASES[name]
            body = build()
            if server is not None:
                server.stop()
            # a new server per case: what one case's allocations leave behind (allocator arenas kept for
            # reuse) would hide the next case's peak
            server = Server(Path(args.root), Path(tmp), args.max_rss_mib)
            post(server.url, arrow_body(10, 10, random=True), ARROW)  # imports and first-request costs
            time.sleep(0.5)

            def work(body=body, media=media, concurrent=concurrent, server=server):
                with ThreadPoolExecutor(concurrent) as pool:
                    return list(pool.map(lambda _: post(server.url, body, media), range(concurrent)))

            start = time.perf_counter()
            results, before, peak = server.peak_during(work)
            seconds = time.perf_counter() - start
            statuses = ",".join(sorted({str(s) for s, _ in results}))
            if server.killed:
                statuses = f"killed past {args.max_rss_mib:g} MiB"
            size = f"{len(body) / 1024:.0f} KiB" + (f" x{concurrent}" if concurrent > 1 else "")
            print(f"| {name} | {size} | {rows:,} | {statuses} | {seconds:.2f} | {before:.0f}, {peak:.0f} | "
                  f"{peak - before:.0f} | {results[0][1][:90]} |", flush=True)
        if server is not None:
            server.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
