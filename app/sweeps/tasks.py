"""The function every backend runs on a chunk: core.sweep.runs.run_chunk on one payload, or, for a design
optimisation's chunk (payload task "design"), core.design.evaluate_rows, or, for a nonlinear Monte Carlo's
members (payload task "monte_carlo"), core.pointing.monte_carlo_nonlinear.member_samples.

Kept import-light (core only) so a Dask worker or a spawned pool process loads little.
"""

from core.sweep.runs import run_chunk


def run_chunk_task(payload: dict):
    """(values, messages) of one chunk; payload holds the inputs and the run settings. messages:
    (row, text) for runs without metrics (errors) and for runs whose integration stopped early."""
    if payload.get("task") == "design":
        return run_design_task(payload)
    if payload.get("task") == "monte_carlo":
        return run_members_task(payload)
    result = run_chunk(
        payload["inputs"], payload["orbit"], payload["duration_s"], payload["samples"], payload["threshold_rad"],
        layout=payload["layout"], max_rate_rad_s=payload["max_rate_rad_s"],
        **({} if payload.get("rtol") is None else {"rtol": payload["rtol"]}),
        **({} if payload.get("max_steps") is None else {"max_steps": payload["max_steps"]}),
        gyrostat=payload.get("gyrostat", False), damper=payload.get("damper"),
        disturbances=payload.get("disturbances", ()), body_axes=payload.get("body_axes", "principal"),
        magnetics=payload.get("magnetics"), settle_target=payload.get("settle_target", "lvlh"),
        **({} if "ensemble_seed" not in payload else {"ensemble": (payload["ensemble_seed"], payload["first_run"])}),
        **({} if "magnetic_quantities" not in payload else {"magnetic_quantities": payload["magnetic_quantities"]}),
    )
    # a run stopped early keeps its metrics and gets the integrator's reason in the error column
    return result.values, tuple(sorted(result.errors + result.stopped))


def warm_worker() -> float:
    """Load the compiled kernels in a fresh worker process (numba's cache); the time taken (s)."""
    from core.simulation.nonlinear import warm_up

    return warm_up()


def run_design_task(payload: dict):
    """(rows, messages) of a design optimisation's chunk: each design vector evaluated (core.design); the
    inputs' first column is the generation, the others the design vector. messages: (row, reason) of the
    designs that could not be evaluated."""
    from core.design import evaluate_rows

    return evaluate_rows(payload["problem"], payload["inputs"][:, 1:])


def run_members_task(payload: dict):
    """(samples, status) of a nonlinear Monte Carlo's members start .. stop - 1
    (core.pointing.monte_carlo_nonlinear.member_samples; deadline_unix_s: a time.time() reading or None)."""
    from core.pointing.monte_carlo_nonlinear import member_samples

    return member_samples(payload["ensemble"], payload["start"], payload["stop"], payload.get("deadline_unix_s"))
