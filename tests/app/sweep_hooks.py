"""Faults for the sweep pool's workers, in a module that imports little (a spawned worker imports
it to unpickle the task, and a test's slice should not pay for importing the web app)."""

import time

from app.sweeps.tasks import run_chunk_task


def slow_then_run(seconds: float, marker: str, payload: dict):
    """A chunk far slower than its estimate: note its start in the marker file, spin a CPU for
    seconds, then run it."""
    with open(marker, "a") as f:
        f.write(f"{payload['idx']}\n")
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        pass
    return run_chunk_task(payload)
