"""The cost estimate of a run with magnetics (app.cost): the magnet's libration and the rods' states counted, so a
run the step guard would stop is refused up front, and the estimate stays under the integrator's own count.

Reference: the integrator's step counter (diagnostics steps) on the same run; the plain body's estimate."""

import math

import numpy as np
import pytest
from fastapi.testclient import TestClient

from app.cost import design_work, integrator_steps
from app.errors import LimitExceededError
from app.main import create_app
from app.schemas.simulate import SimulateRequest
from app.settings import Settings
from app.simulation import prepare
from core.disturbances.models import EARTH_DIPOLE_FIELD_T
from core.simulation.inputs import DEFAULT_RTOL
from core.simulation.nonlinear import simulate_metrics

ROD = {"volume_m3": 7.5e-8, "coercivity_a_m": 12.0, "remanence_t": 0.004, "saturation_t": 0.027}
AXES = ([1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0, 0.0])
MAGNETICS = {"field": "aligned_dipole", "inclination_deg": 60.0, "magnet_a_m2": [0.0, 0.0, 0.3],
             "rods": [{"axis": a, **ROD} for a in AXES]}
BODY = {"inertia_kg_m2": [0.0419, 0.0419, 0.0067], "orbit": {"altitude_km": 600.0},
        "initial": {"alpha_rad": [0.3, 0.5, 0.2]}, "samples": 101, "model": "nonlinear", "magnetics": MAGNETICS}
"""A 3U CubeSat with a 0.3 A m^2 magnet and four rods (benchmarks/magnetics_cost.py)."""
TEN_YEARS = {"seconds": 3652.5 * 86400.0}
LONG = Settings(warm_up=False, max_orbits=1e6, max_integrator_steps=3_000_000)
"""Limits under which a plain ten-year run passes the estimate (59,000 orbits x 47 attempts = 2.8e6)."""


def _request(**change):
    return SimulateRequest.model_validate({**BODY, **change})


def test_a_ten_year_magnetic_run_is_refused_up_front_where_the_plain_one_passes():
    plain = _request(duration=TEN_YEARS, magnetics=None)
    prepare(plain, LONG, allow_eccentric=False)  # passes the estimate: ~2.8e6 attempts
    with pytest.raises(LimitExceededError, match=r"the field and magnet and 4 rods.*GG_MAX_INTEGRATOR_STEPS"):
        prepare(_request(duration=TEN_YEARS), LONG, allow_eccentric=False)
    with TestClient(create_app(LONG)) as c:
        r = c.post("/v1/simulate", json={**BODY, "duration": TEN_YEARS})
    assert r.status_code == 422, r.text
    assert "GG_MAX_INTEGRATOR_STEPS" in r.text and "4 rods" in r.text


def test_two_months_with_magnetics_are_refused_under_the_default_limit():
    """60 days (894 orbits): 42,000 plain attempts, but ~2,500 plain attempts' work per orbit with the magnet."""
    settings = Settings(warm_up=False)
    prepare(_request(duration={"seconds": 60 * 86400.0}, magnetics=None), settings, allow_eccentric=False)
    with pytest.raises(LimitExceededError, match="the field and magnet and 4 rods"):
        prepare(_request(duration={"seconds": 60 * 86400.0}), settings, allow_eccentric=False)
    prepare(_request(duration={"seconds": 10 * 86400.0}), settings, allow_eccentric=False)  # ten days stay allowed


def test_the_estimate_counts_the_magnet_and_rods_and_stays_under_the_integrator():
    req = _request(duration={"orbits": 3.0})
    inputs = prepare(req, Settings(warm_up=False), allow_eccentric=False)
    mag = inputs.design_options["magnetics"]
    orbits = 3.0
    w = design_work(orbits, inputs.principal.moments_kg_m2, inputs.orbit, DEFAULT_RTOL, inputs.alpha0_rad, 0.0,
                    inputs.design_options)
    plain = integrator_steps(orbits, inputs.orbit.mean_motion_rad_s, DEFAULT_RTOL, 0.0)
    m = simulate_metrics(inputs.principal.moments_kg_m2, inputs.orbit, inputs.alpha0_rad, np.zeros(3),
                         np.linspace(0.0, orbits * inputs.orbit.period_s, 101), magnetics=mag)
    steps = m.diagnostics["steps"]
    # the magnet drives ~20x the plain body's attempts; the estimate sees at least 10x and never more than it takes
    assert 10.0 * plain < w["attempts"] <= steps, (plain, w["attempts"], steps)
    assert w["cost_per_attempt"] == pytest.approx(1.0 + 0.25 + 4 * 0.5, rel=1e-12)
    # the magnet's libration about the equatorial field at 600 km, over n (the same arithmetic, to rounding)
    b_t = EARTH_DIPOLE_FIELD_T * (6371.2e3 / inputs.orbit.semi_major_axis_m) ** 3
    assert w["speed"] == pytest.approx(math.sqrt(0.3 * b_t / 0.0419) / inputs.orbit.mean_motion_rad_s, rel=1e-12)


def test_a_magnetic_sweep_is_cut_into_smaller_chunks():
    """Chunks are sized by the run's estimated time: the magnet's ~50x the plain body's work gives smaller chunks
    (the same runs and results: only the turns between owners change)."""
    from app.schemas.sweeps_request import SweepRequest
    from app.sweeps.planning import chunks_for
    from core.sweep.inputs import draw_inputs

    settings = Settings(warm_up=False, sweep_chunk_runs=10_000, sweep_slice_s=10.0)
    spec = {"inertia_kg_m2": BODY["inertia_kg_m2"], "orbit": BODY["orbit"], "duration": {"orbits": 100},
            "runs": 1000, "magnetics": MAGNETICS,
            "distributions": {"magnet_moment_a_m2": {"kind": "uniform", "low": 0.1, "high": 0.3}}}
    plans = {name: SweepRequest.model_validate(s).plan(settings) for name, s in (
        ("magnetic", spec), ("plain", {k: v for k, v in spec.items() if k not in ("magnetics", "distributions")}))}
    runs = {name: chunks_for(p, draw_inputs(p.distributions, p.runs_per_point, p.seed, p.quantities), settings)
            for name, p in plans.items()}
    # plain: 100 orbits x 47 attempts x 1 us = 4.7 ms a run, 1 s a chunk; magnetic: x 11.9 x 1.4 x 3.25
    assert runs["plain"] == pytest.approx(1.0 / 4.7e-3, rel=0.05)
    # = 3.9 chunks' worth, cut down to whole runs
    assert runs["magnetic"] == int(runs["plain"] / (11.9 * 1.4 * 3.25)) == 3, runs
