"""The integrators' wall-clock budget (core.integrators.clock, kernels.STATUS_WALL_TIME).

A run given max_wall_s stops inside the compiled loop once the budget is used up and comes
back as data (success False, a message with the budget and how far it got), in every copy of
the integrator, in both output modes, and in core.sweep.runs.run_chunk as an error row.
"""

import math
import time

import numpy as np
import pytest
from numba import njit

from core.disturbances import models as dist
from core.errors import InputError
from core.gyrostat.model import spherical_damper
from core.integrators import kernels
from core.integrators.clock import CHECK_EVERY, deadline_after, monotonic_s
from core.orbit import circular_orbit
from core.simulation import nonlinear
from core.sweep.runs import COL, run_chunk

MOMENTS = np.array([100.0, 200.0, 250.0])  # kg m^2
ORBIT = circular_orbit(altitude_m=500e3)
ALPHA0 = np.radians([1.0, 1.0, 1.0])
LONG = np.linspace(0.0, 20_000 * ORBIT.period_s, 11)
"""20,000 orbits at rtol 1e-13: ~1.4 M step attempts (~2 s) near LVLH, far more than the budgets below allow."""
TUMBLING = [0.0, 0.0, 0.02]
"""Initial rates (rad/s): ~18 times the orbit rate, so no damper settles the run into long steps."""

OVERRUN_S = 0.25
"""How far past its budget a run may end: CHECK_EVERY attempts between clock readings (at most
~40 ms for the 2,000 plates below at ~160 us per attempt), finishing the result, and the
scheduling of a machine shared by other work; the point is "about the budget", not "100 s later"."""


def heavy_plates(items=20, plates=100, seed=1):
    """The issue's hostile design: items aerodynamic models of plates one-sided plates each, facing every way."""
    rng = np.random.default_rng(seed)
    return [dist.aerodynamic_torque(density_kg_m3=1e-11,
                                    plates=[(1.0, rng.normal(size=3), rng.normal(size=3)) for _ in range(plates)])
            for _ in range(items)]


@njit(cache=True, nogil=True)
def _read_clock():
    return monotonic_s()


def test_the_compiled_clock_is_pythons_monotonic_clock():
    _read_clock()  # compile first
    before = time.monotonic()
    now = _read_clock()
    after = time.monotonic()
    assert before <= now <= after


@pytest.mark.parametrize("case", ["plain", "sphere", "disturbed"])
def test_a_budget_stops_the_run_about_when_it_is_used_up(case):
    kw = {"plain": {}, "sphere": {"damper": spherical_damper(5.0, 0.01)},
          "disturbed": {"disturbances": heavy_plates()}}[case]
    nonlinear.simulate_nonlinear(MOMENTS, ORBIT, ALPHA0, [0, 0, 0], LONG[:2] / 1e7, rtol=1e-13, **kw)  # compiled
    budget = 0.2
    start = time.monotonic()
    h = nonlinear.simulate_nonlinear(MOMENTS, ORBIT, ALPHA0, TUMBLING, LONG, rtol=1e-13, max_wall_s=budget, **kw)
    elapsed = time.monotonic() - start
    d = h.diagnostics
    assert not h.success and h.status == -1
    assert d["integrator_status"] == kernels.STATUS_WALL_TIME and nonlinear.stopped_by_wall_budget(d)
    assert budget <= elapsed <= budget + OVERRUN_S
    assert d["samples_reached"] < LONG.size
    attempts = d["steps"] + d["rejected_steps"]
    assert attempts % CHECK_EVERY == 0  # it stopped at a clock reading
    assert h.message.startswith("stopped: the wall-clock budget max_wall_s = 0.2 s was used up at t = ")
    assert f"of {LONG[-1]:.6g} s, after {attempts} step attempts" in h.message


def test_an_exhausted_budget_stops_before_the_first_step():
    h = nonlinear.simulate_metrics(MOMENTS, ORBIT, ALPHA0, [0, 0, 0], LONG, max_wall_s=0.0)
    assert not h.success and not h.bounded
    assert h.diagnostics["steps"] == 0 and h.diagnostics["rejected_steps"] == 0
    assert "max_wall_s = 0 s was used up at t = 0 s" in h.message


def test_a_budget_that_is_not_used_up_changes_no_bit():
    t = LONG[:3] / 1000  # 4 orbits
    free = nonlinear.simulate_nonlinear(MOMENTS, ORBIT, ALPHA0, [0, 0, 0], t)
    budgeted = nonlinear.simulate_nonlinear(MOMENTS, ORBIT, ALPHA0, [0, 0, 0], t, max_wall_s=60.0)
    assert budgeted.success and budgeted.message == free.message
    assert budgeted.alpha_rad.tobytes() == free.alpha_rad.tobytes()
    assert budgeted.diagnostics == free.diagnostics


@pytest.mark.parametrize("bad, found", [(-1.0, "found -1"), (math.nan, "must be finite"), ("soon", "a number")])
def test_a_budget_must_be_a_number_of_seconds(bad, found):
    with pytest.raises(InputError, match=found):
        nonlinear.simulate_nonlinear(MOMENTS, ORBIT, ALPHA0, [0, 0, 0], LONG, max_wall_s=bad)


def test_no_budget_is_an_infinite_deadline():
    assert deadline_after(None) == math.inf
    assert deadline_after(1.0) > time.monotonic()


def test_a_sweep_run_over_its_budget_is_an_error_row_and_the_chunk_goes_on():
    rows = np.array([[100.0, 200.0, 250.0, *ALPHA0, 0.0, 0.0, 0.0],
                     [100.0, 200.0, 250.0, *ALPHA0, 0.0, 0.0, 0.09],  # tumbling: ~80x the steps
                     [100.0, 200.0, 250.0, *ALPHA0, 0.0, 0.0, 0.0]])
    duration = 200 * ORBIT.period_s
    free = run_chunk(rows, ORBIT, duration, 11, 0.2, rtol=1e-13)
    assert free.errors == ()
    slow_s = 0.15
    chunk = run_chunk(rows, ORBIT, duration, 11, 0.2, rtol=1e-13, run_wall_s=slow_s)
    assert [i for i, _ in chunk.errors] == [1]
    assert chunk.errors[0][1].startswith("stopped: the wall-clock budget max_wall_s = 0.15 s was used up")
    assert np.all(np.isnan(chunk.values[1]))
    for i in (0, 2):
        assert chunk.values[i].tobytes() == free.values[i].tobytes()
        assert chunk.values[i, COL["integrator_success"]] == 1.0
