"""POST /v1/pointing-budget (JSON) and POST /v1/plots/pointing-budget (bar chart, SVG or PNG).

The budget is the exact steady periodic response of the linear model (core.pointing.budget);
the optional nonlinear check integrates the full dynamics. Both run in the worker pool; a nonlinear Monte
Carlo's members run on the sweep backend from there (app.sweeps.members).
"""

import math
from dataclasses import dataclass
from typing import Annotated

import numpy as np
from fastapi import APIRouter, Body, Request
from pydantic import Field
from starlette.responses import Response

from core.body.design_axes import design_in_principal_axes, results_in_given_axes
from core.body.inertia import PrincipalInertia
from core.gyrostat.model import WheelNotAlongPitchError, rate_damper
from core.orbit import Orbit
from core.pointing.budget import (
    LinearPlant,
    NonlinearCheck,
    PointingBudget,
    SourceResponse,
    design_plant,
    nonlinear_check,
    pointing_budget,
)
from core.pointing.ensemble import member_disturbances, member_generator
from core.pointing.monte_carlo import INSTANTS, monte_carlo
from core.pointing.monte_carlo import grid as monte_carlo_grid
from core.pointing.monte_carlo_nonlinear import RTOL as NONLINEAR_RTOL
from core.pointing.monte_carlo_nonlinear import monte_carlo_nonlinear, noise_band
from core.pointing.sources import RandomBodyTorque, in_principal_axes, unscaled
from core.pointing.statistics import pointing_statistics, statistics_sources
from core.simulation.nonlinear import MAX_STEPS

from ..compute import run_heavy
from ..cost import (
    check_monte_carlo_memory,
    check_monte_carlo_samples,
    check_monte_carlo_work,
    design_work,
    monte_carlo_work,
)
from ..errors import RequestError
from ..pictures.http import image_responses, picture_format, picture_response
from ..pictures.pointing_budget import pointing_budget_figure, pointing_statistics_figure
from ..pictures.render import figure_bytes, rendering
from ..responses import json_response
from ..schemas.disturbances import core_disturbances
from ..schemas.errors import HEAVY_RESPONSES
from ..schemas.inertia import InertiaOut, core_inertia
from ..schemas.orbit import OrbitOut
from ..schemas.picture import FORMAT_DESCRIPTION, ImageFormat, height_field, width_field
from ..schemas.pointing_budget import (
    POINTING_BUDGET_EXAMPLES,
    HarmonicOut,
    NonlinearCheckOut,
    PointingBudgetRequest,
    PointingBudgetResponse,
    SourceOut,
)
from ..schemas.pointing_statistics import statistics_out
from ..schemas.sweeps_request import max_steps_per_run
from ..sweeps.members import backend_members
from ..sweeps.runner import service_for

router = APIRouter(prefix="/v1", tags=["pointing-budget"])


class PointingBudgetPlotRequest(PointingBudgetRequest):
    """A /v1/pointing-budget request, drawn: peak angle per source and axis (the nonlinear check is not drawn)."""

    format: ImageFormat | None = Field(None, description=FORMAT_DESCRIPTION)
    width_px: int = width_field(700)
    height_px: int = height_field(450)


def _list(v) -> list[float | None]:
    """Floats for JSON, None where the value is NaN (an unbounded response)."""
    return [None if not math.isfinite(x) else float(x) for x in np.asarray(v, dtype=float)]


def _num(x: float) -> float | None:
    return None if not math.isfinite(x) else float(x)


def source_out(s: SourceResponse) -> SourceOut:
    harmonics = [
        HarmonicOut(harmonic=h.harmonic, frequency_rad_s=h.frequency_rad_s, torque_cos_n_m=_list(h.torque_cos_n_m),
                    torque_sin_n_m=_list(h.torque_sin_n_m), cos_rad=_list(h.cos_rad), sin_rad=_list(h.sin_rad),
                    amplitude_rad=_list(h.amplitude_rad), amplitude_deg=_list(h.amplitude_deg))
        for h in s.harmonics
    ]
    return SourceOut(name=s.name, kind=s.kind, bounded=s.bounded, reason=s.reason, resonant_mode=s.resonant_mode,
                     static_rad=_list(s.static_rad), peak_rad=_list(s.peak_rad), peak_deg=_list(s.peak_deg),
                     rms_rad=_list(s.rms_rad), rms_deg=_list(s.rms_deg), max_angle_rad=_num(s.max_angle_rad),
                     max_angle_deg=_num(s.max_angle_deg), max_tilt_rad=_num(s.max_tilt_rad),
                     max_tilt_deg=_num(s.max_tilt_deg), harmonics=harmonics)


def check_out(c: NonlinearCheck) -> NonlinearCheckOut:
    return NonlinearCheckOut(orbits=c.orbits, damped=c.damped, window=c.window, success=c.success, message=c.message,
                             method=c.method, peak_rad=_list(c.peak_rad), peak_deg=_list(c.peak_deg),
                             rms_rad=_list(c.rms_rad), max_angle_rad=_num(c.max_angle_rad),
                             linear_peak_rad=_list(c.linear_peak_rad),
                             linear_max_angle_rad=_num(c.linear_max_angle_rad), nfev=c.nfev)


def budget_response(req, principal, orbit, budget: PointingBudget,
                    check: NonlinearCheck | None) -> PointingBudgetResponse:
    return PointingBudgetResponse(
        inertia=InertiaOut.from_core(principal, req.inertia_kg_m2), orbit=OrbitOut.from_core(orbit),
        vectors_in=req.body_axes, model=budget.plant_description, mean_motion_rad_s=budget.mean_motion_rad_s,
        superposition=budget.superposition, notes=list(budget.notes),
        sources=[source_out(s) for s in budget.sources], total=source_out(budget.total),
        nonlinear_check=None if check is None else check_out(check),
    )


@dataclass(frozen=True)
class BudgetInputs:
    """The request in SI units and principal axes (the given axes' vectors turned, body_axes given)."""

    principal: PrincipalInertia
    orbit: Orbit
    disturbances: tuple
    wheel_momentum_n_m_s: np.ndarray | list[float] | None
    damper: object
    rate_damping_n_m_s: list[float] | None
    given: bool


def _prepare(req: PointingBudgetRequest) -> BudgetInputs:
    principal = core_inertia(req.inertia_kg_m2)
    orbit = req.orbit.to_core(allow_eccentric=True)
    if req.statistics is None and any(d.kind == "random_body" for d in req.disturbances):
        raise RequestError("a random_body torque has no steady response, only statistics: expected a statistics "
                           "block with it, found none", field="statistics")
    mc = None if req.statistics is None else req.statistics.monte_carlo
    if mc is not None and mc.model == "nonlinear" and not orbit.is_circular:
        raise RequestError("the nonlinear Monte Carlo is for circular orbits: expected eccentricity 0, found "
                           f"{orbit.eccentricity:g}", field="statistics.monte_carlo.model")
    if req.nonlinear_check is not None and not orbit.is_circular:
        raise RequestError("the nonlinear check is for circular orbits: expected eccentricity 0, found "
                           f"{orbit.eccentricity:g}", field="nonlinear_check")
    if req.has_wheel_or_damper() and not orbit.is_circular:
        raise RequestError("a wheel or a damper is analysed on circular orbits: expected eccentricity 0, found "
                           f"{orbit.eccentricity:g}", field="orbit")
    disturbances = tuple(core_disturbances(req.disturbances, orbit, ensemble=True))
    wheel, damper, rate = req.wheel_momentum_n_m_s, req.core_damper(), req.rate_damping_n_m_s
    given = req.body_axes == "given"
    if given:  # every body-axis vector of the request in principal axes (docs/physics.md#structure-axes)
        if req.nonlinear_check is not None:
            raise RequestError("the nonlinear check reports the principal axes' angles: expected body_axes principal "
                               "with nonlinear_check, found body_axes given", field="nonlinear_check")
        d = principal.dcm_body_from_given
        turned = design_in_principal_axes(d, wheel_momentum_n_m_s=wheel, damper=damper, rate_damping_n_m_s=rate)
        wheel, damper, rate = turned.wheel_momentum_n_m_s, turned.damper, turned.rate_damping_n_m_s
        # core.pointing.sources.in_principal_axes: the plain models as core.disturbances turns them, a scaled one's
        # nominal model, and a noise's PSD matrix as a covariance (D S D^T)
        disturbances = tuple(in_principal_axes(x, d) for x in disturbances)
    return BudgetInputs(principal, orbit, disturbances, wheel, damper, rate, given)


def _plant(inputs: BudgetInputs) -> LinearPlant:
    """core.pointing.budget.design_plant of the request's design, wheel and damper (principal axes)."""
    try:
        return design_plant(inputs.principal.moments_kg_m2, inputs.orbit.mean_motion_rad_s,
                            inputs.rate_damping_n_m_s, inputs.wheel_momentum_n_m_s, inputs.damper)
    except WheelNotAlongPitchError as exc:
        raise RequestError(str(exc), field="wheel_momentum_n_m_s") from None


def _budget(inputs: BudgetInputs, plant: LinearPlant | None = None) -> tuple[PointingBudget, PointingBudget]:
    """core.pointing.budget.pointing_budget of the request's design, wheel and damper: (in principal axes, in the
    request's axes)."""
    budget = pointing_budget(inputs.principal.moments_kg_m2, inputs.orbit, inputs.disturbances,
                             plant=plant or _plant(inputs))
    return budget, (results_in_given_axes(budget, inputs.principal.dcm_body_from_given) if inputs.given else budget)


def _statistics(req: PointingBudgetRequest, inputs: BudgetInputs, plant: LinearPlant, budget: PointingBudget,
                settings, with_monte_carlo: bool = True, members=None) -> tuple:
    """(core.pointing.statistics.PointingStatistics, core.pointing.monte_carlo.MonteCarloResult or None) of the
    principal axes' budget, reported in the request's axes (given: e_G = D^T e_P, D = dcm_body_from_given).
    members: where a nonlinear Monte Carlo's members run (core.pointing.monte_carlo_nonlinear.MemberEvaluator)."""
    spec = req.statistics.to_core()
    axes = inputs.principal.dcm_body_from_given.T if inputs.given else None
    stats = pointing_statistics(plant, statistics_sources(budget, inputs.disturbances), spec, axes_dcm=axes)
    mc = req.statistics.monte_carlo
    if mc is None or not with_monte_carlo:
        return stats, None
    check_monte_carlo_memory(mc.runs, len(spec.indices), spec.interpretation, INSTANTS)
    check_monte_carlo_work(_monte_carlo_work(mc, inputs, plant, spec, settings), settings, mc.runs, mc.model)
    args = (spec.indices, spec.probability, spec.interpretation, mc.runs, mc.seed, spec.line_of_sight,
            mc.confidence)
    if mc.model == "linear":
        return stats, monte_carlo(plant, budget, inputs.disturbances, *args, axes_dcm=axes)
    return stats, monte_carlo_nonlinear(plant, inputs.principal.moments_kg_m2, inputs.orbit, inputs.disturbances,
                                        *args, wheel_momentum_n_m_s=inputs.wheel_momentum_n_m_s,
                                        damper=inputs.damper or _rate_damper(inputs),
                                        max_steps=max_steps_per_run(settings) or MAX_STEPS, axes_dcm=axes,
                                        evaluate=members)


def _rate_damper(inputs: BudgetInputs):
    d = inputs.rate_damping_n_m_s
    return None if d is None or not any(d) else rate_damper(d)


def _monte_carlo_work(mc, inputs: BudgetInputs, plant: LinearPlant, spec, settings) -> float:
    """app.cost.monte_carlo_work of the request: its grid (at most GG_MAX_SAMPLES), its noise sources and, nonlinear,
    one member."""
    noises = [unscaled(d) for d in inputs.disturbances if isinstance(unscaled(d), RandomBodyTorque)]
    _, t, _, period, _ = monte_carlo_grid(plant, spec.indices, noises, mc.seed)
    check_monte_carlo_samples(t.size, float(t[1] - t[0]), settings)
    if mc.model == "linear":
        return monte_carlo_work(mc.runs, t.size, len(spec.indices), len(noises), "linear")
    n = inputs.orbit.mean_motion_rad_s
    band = noise_band(plant, spec.indices)
    member, _ = member_disturbances(inputs.disturbances, member_generator(mc.seed, 0), n, band)
    design = {"wheel_momentum_n_m_s": inputs.wheel_momentum_n_m_s, "damper": inputs.damper or _rate_damper(inputs),
              "disturbances": member}
    orbits = float(t[-1]) / period
    per = design_work(orbits, inputs.principal.moments_kg_m2, inputs.orbit, NONLINEAR_RTOL, np.zeros(3), 0.0, design)
    return monte_carlo_work(mc.runs, t.size, len(spec.indices), len(noises), "nonlinear", per,
                            band[1] / n if noises else 0.0, orbits)


@router.post("/pointing-budget", operation_id="pointing-budget-compute", response_model=PointingBudgetResponse,
             summary="Steady pointing error per disturbance source and in total.", responses=HEAVY_RESPONSES)
async def pointing_budget_route(
    req: Annotated[PointingBudgetRequest, Body(openapi_examples=POINTING_BUDGET_EXAMPLES)], request: Request
) -> Response:
    """Steady pointing error per disturbance source and in total, exact for the linear model.

    Constant torques go through the static stiffness, orbit harmonics through the frequency
    response at k n; a mode forced at its own frequency, a zero static stiffness or a diverging
    mode makes a source `bounded: false` with the mode named. Sources add by superposition. An
    eccentric orbit adds the line `eccentricity` (forced pitch 2e / (3 Kz - 1) to first order).
    With `nonlinear_check` the full dynamics are integrated with the same disturbances (core.simulation.nonlinear).
    A pitch wheel (`wheel_momentum_n_m_s` = [0, 0, hz]) and a `damper` (rate or spherical) make the plant the
    linear gyrostat of core.gyrostat.model; the nonlinear check integrates them too.
    """
    inputs = _prepare(req)
    settings = request.app.state.settings
    members = backend_members(service_for(request.app))

    def work() -> Response:
        plant = _plant(inputs)
        principal, budget = _budget(inputs, plant)
        check = None
        if req.nonlinear_check is not None:  # the nominal member: no noise, every scale 1
            nominal = tuple(unscaled(d) for d in inputs.disturbances if not isinstance(unscaled(d), RandomBodyTorque))
            check = nonlinear_check(inputs.principal.moments_kg_m2, inputs.orbit, nominal,
                                    inputs.rate_damping_n_m_s, orbits=req.nonlinear_check.orbits, budget=budget,
                                    wheel_momentum_n_m_s=inputs.wheel_momentum_n_m_s, damper=inputs.damper)
        out = budget_response(req, inputs.principal, inputs.orbit, budget, check)
        if req.statistics is None:
            return json_response(out.model_dump(mode="json", exclude={"statistics"}))
        out.statistics = statistics_out(*_statistics(req, inputs, plant, principal, settings, members=members))
        return json_response(out.model_dump(mode="json"))

    return await run_heavy(request, work)


@router.post("/plots/pointing-budget", operation_id="plots-pointing-budget-post",
             summary="Pointing budget bar chart (SVG or PNG)", response_class=Response, tags=["plots"],
             responses=image_responses("Peak angle per source and axis"))
async def pointing_budget_plot(
    req: Annotated[PointingBudgetPlotRequest, Body(openapi_examples=POINTING_BUDGET_EXAMPLES)], request: Request
) -> Response:
    """Bar chart of the budget: the steady peak angle (deg) about x, y, z for each source and the total; with
    statistics, each index's value at the probability per axis, stacked by source, with its requirement."""
    fmt = picture_format(req.format, request.headers.get("accept"))
    inputs = _prepare(req)
    settings = request.app.state.settings

    def work() -> Response:
        plant = _plant(inputs)
        principal, budget = _budget(inputs, plant)
        stats = None if req.statistics is None else _statistics(req, inputs, plant, principal, settings, False)[0]
        with rendering():
            fig = (pointing_budget_figure(budget, req.width_px, req.height_px) if stats is None
                   else pointing_statistics_figure(stats, req.width_px, req.height_px))
            data = figure_bytes(fig, fmt)
        return picture_response(data, fmt, "pointing-budget")

    return await run_heavy(request, work)
