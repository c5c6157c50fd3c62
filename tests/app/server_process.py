"""A real server process (`python -m app.server`, as `make serve` and the Dockerfile run it) for the
hardening tests, with its output in a file.

Unlike a pipe nobody reads, a file never fills up and blocks the server (the access log writes a
line per request). The handle gives the process (for SIGTERM and its memory) and the log.
"""

import os
import signal
import socket
import subprocess
import sys
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import httpx

from tests.conftest import point_environment_into

ROOT = Path(__file__).resolve().parents[2]


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@dataclass
class Server:
    base: str
    proc: subprocess.Popen
    log_path: Path

    def log(self) -> str:
        return self.log_path.read_text(errors="replace")

    def rss_bytes(self) -> int:
        for line in Path(f"/proc/{self.proc.pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
        raise RuntimeError("no VmRSS")


@contextmanager
def uvicorn_server(tmp_dir: Path, startup_s: float = 90.0, **settings):
    """Yield a Server running with the GG_* settings given (others from the defaults only)."""
    port = free_port()
    env = {k: v for k, v in os.environ.items() if not k.startswith("GG_")}
    point_environment_into(env, tmp_dir)  # HOME, XDG_*_HOME and the sweeps database: never the user's own
    env.update({f"GG_{k.upper()}": str(v) for k, v in settings.items()})
    log_path = Path(tmp_dir) / f"uvicorn-{port}.log"
    with open(log_path, "wb") as out:
        proc = subprocess.Popen(
            [sys.executable, "-m", "app.server", "--host", "127.0.0.1", "--port", str(port)],
            cwd=ROOT, env=env, stdout=out, stderr=subprocess.STDOUT,
        )
    server = Server(f"http://127.0.0.1:{port}", proc, log_path)
    try:
        deadline = time.monotonic() + startup_s  # start-up may compile the integrator on a cold cache
        while True:
            if proc.poll() is not None:
                raise RuntimeError("uvicorn exited:\n" + server.log())
            try:
                if httpx.get(server.base + "/healthz", timeout=1.0).status_code == 200:
                    break
            except httpx.HTTPError:
                pass
            if time.monotonic() > deadline:
                raise RuntimeError(f"uvicorn did not answer /healthz within {startup_s:g} s:\n" + server.log())
            time.sleep(0.1)
        yield server
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGTERM)
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(timeout=5)
