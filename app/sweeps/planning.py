"""What the runner decides about a plan before it runs: whether to refuse it at submission
(check_plan: what would make every run an error) and how many runs a chunk holds (chunks_for: by
the cost estimate of a run, so that a chunk takes about CHUNK_SLICE_FRACTION of a slice)."""

import math
import re

import numpy as np

from core.disturbances.models import AerodynamicTorque, constant_torque
from core.disturbances.tables import extensions
from core.errors import InputError
from core.pointing.ensemble import SINUSOIDS
from core.pointing.sources import unscaled
from core.simulation.inputs import DEFAULT_RTOL

from ..cost import PLATES_PER_ATTEMPT_COST, TERM_COST, sweep_chunk_runs, sweep_run_seconds
from ..errors import RequestError
from ..schemas.inertia import core_inertia

CHUNK_SLICE_FRACTION = 0.1
"""A chunk is cut to take about this fraction of GG_SWEEP_SLICE_S by the cost estimate: well within
the grace a yielding job's chunks get (app.sweeps.runner.YIELD_GRACE_FRACTION), even when the estimate is 2.5 times
short (a loaded machine)."""


def plates_of(disturbances) -> int:
    """Aerodynamic plates of a plan's disturbances (count; a box counts as its 3 faces), and for each random_body
    torque the plates whose cost its sinusoids' rows match (a row costs TERM_COST of an attempt, a plate
    1 / PLATES_PER_ATTEMPT_COST)."""
    count = 0
    for d in map(unscaled, disturbances):
        if isinstance(d, AerodynamicTorque):
            count += 3 if d.areas_m2 is None else len(d.areas_m2)
        elif getattr(d, "kind", "") == "random_body":
            count += math.ceil(SINUSOIDS * TERM_COST * PLATES_PER_ATTEMPT_COST)
    return count


def chunks_for(plan, inputs: np.ndarray, settings) -> int:
    """Runs per chunk (count): GG_SWEEP_CHUNK_RUNS, or fewer so that a chunk of the most expensive
    runs (the largest drawn rate, up to the limit) takes about CHUNK_SLICE_FRACTION of a slice."""
    rate_columns = [j for j, q in enumerate(plan.quantities) if q.startswith("alpha_dot_")]
    rates = np.abs(inputs[:, rate_columns]) if inputs.size else np.zeros((1, 1))
    rate = float(np.nanmax(rates)) if np.isfinite(rates).any() else 0.0
    run_s = sweep_run_seconds(plan.duration_s / plan.orbit.period_s, plan.orbit.mean_motion_rad_s,
                              DEFAULT_RTOL if plan.rtol is None else plan.rtol, min(rate, plan.max_rate_rad_s),
                              plan.max_steps, plates_of(plan.disturbances))
    return sweep_chunk_runs(run_s, CHUNK_SLICE_FRACTION * settings.sweep_slice_s, settings.sweep_chunk_runs)


NEGATIVE_DRAW_SIGMAS = 3.0
"""A normal damper coefficient is refused when its mean is less than this many standard deviations
above 0: it would then draw a negative coefficient (a run without metrics) in more than 0.13 % of runs."""


def _negative_coefficients(d) -> str | None:
    """Why a damper coefficient distribution (N m s) draws negative values, or None if it does not."""
    if d.kind == "fixed" and d.value < 0:
        return f"is fixed at {d.value:g} N m s"
    if d.kind == "grid" and min(d.values) < 0:
        return f"has the grid value {min(d.values):g} N m s"
    if d.kind == "uniform" and d.low < 0:
        share = 1.0 if d.high <= d.low else min(1.0, -d.low / (d.high - d.low))
        return f"is uniform from {d.low:g} to {d.high:g} N m s, so {share:.3g} of its draws are negative; use low >= 0"
    if d.kind == "normal" and d.mean < NEGATIVE_DRAW_SIGMAS * d.std:
        share = 0.5 * math.erfc(d.mean / (d.std * math.sqrt(2.0))) if d.std > 0 else 1.0
        return (f"is normal with mean {d.mean:g} and std {d.std:g} N m s, so {share:.3g} of its draws are negative; "
                f"use a mean of at least {NEGATIVE_DRAW_SIGMAS:g} std (at most 0.13 % negative draws)")
    return None


def check_plan(req, plan) -> None:
    """Refuse at submission (RequestError, 422 naming the field) what would make every run an error,
    as /v1/simulate refuses it: disturbances the compiled simulator has no table for (the IGRF
    field), and a damper coefficient distribution that draws negative coefficients."""
    given = req.distributions.given()
    if "damper_coefficient_n_m_s" in given:
        why = _negative_coefficients(plan.distributions["damper_coefficient"])
        if why is not None:
            raise RequestError(f"the damper's coefficient must be >= 0 N m s (a negative one damps nothing: "
                               f"the run is refused), but the distribution {why}",
                               field="distributions.damper_coefficient_n_m_s")
    if plan.disturbances:
        moments = core_inertia(req.inertia_kg_m2).moments_kg_m2
        try:
            # a random_body torque becomes sinusoids in each run (core.pointing.ensemble): nothing to check here
            nominal = [constant_torque(np.zeros(3)) if d.kind == "random_body" else unscaled(d)
                       for d in plan.disturbances]
            extensions(moments, plan.orbit, 7, None, None, nominal)
        except InputError as exc:
            where = re.match(r"disturbances\[(\d+)\]", str(exc))
            raise RequestError(str(exc), field=f"disturbances.{where.group(1)}" if where else "disturbances") from exc
