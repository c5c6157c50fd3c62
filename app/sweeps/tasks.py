"""The function every backend runs on a chunk: core.sweep.run_chunk on one payload.

Kept import-light (core only) so a Dask worker or a spawned pool process loads little.
"""

import os

from core.sweep import run_chunk

DIE_ONCE_CHUNK = 2
"""TEST ONLY: with GG_SWEEP_TEST_DIE_ONCE set, the process that runs this chunk index exits
(once: the marker file records it), as a worker that dies would."""


def run_chunk_task(payload: dict):
    """(values, errors) of one chunk; payload holds the inputs and the run settings."""
    die_once = payload.get("die_once")
    if die_once and payload["idx"] == DIE_ONCE_CHUNK:
        try:
            fd = os.open(die_once, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            pass
        else:
            os.write(fd, f"chunk {payload['idx']} killed process {os.getpid()}\n".encode())
            os.close(fd)
            os._exit(75)
    result = run_chunk(
        payload["inputs"], payload["orbit"], payload["duration_s"], payload["samples"], payload["threshold_rad"],
        layout=payload["layout"], max_rate_rad_s=payload["max_rate_rad_s"],
        **({} if payload.get("rtol") is None else {"rtol": payload["rtol"]}),
        **({} if payload.get("max_steps") is None else {"max_steps": payload["max_steps"]}),
    )
    return result.values, result.errors
