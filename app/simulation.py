"""/v1/simulate (and the time-history picture): a validated request in, one core simulation out.

The request models (app.schemas.simulate) parse; :func:`prepare` converts to SI once and checks
the cost limits; :func:`run` calls the core simulator once; app.simulate_output formats. In a
worker of the compute pool the nonlinear simulator gets what remains of the request's deadline
as its wall-clock budget (app.compute.compute_budget), so it stops when the request gets 503.
"""

from dataclasses import dataclass, field, replace

import numpy as np

from core.body.body_axes import vectors_to_given
from core.body.design_axes import PrincipalRatesUndefinedError, design_in_principal_axes, results_in_given_axes
from core.body.inertia import PrincipalInertia
from core.eccentric.linear import simulate_linear_eccentric
from core.errors import InputError
from core.orbit import Orbit
from core.simulation.inputs import sample_times
from core.simulation.linear import simulate_linear
from core.simulation.nonlinear import simulate_nonlinear, stopped_by_wall_budget

from .compute import compute_budget
from .cost import check_design_cost, check_simulation_limits
from .errors import RequestError
from .magnetics import core_magnetics
from .schemas.disturbances import core_disturbances
from .schemas.inertia import core_inertia


@dataclass(frozen=True)
class SimulationInputs:
    """A simulate request in SI units, within the limits: what the core simulators take."""

    principal: PrincipalInertia
    orbit: Orbit
    duration_s: float
    times_s: np.ndarray
    alpha0_rad: np.ndarray
    alpha_dot0_rad_s: np.ndarray
    torque: str
    nonlinear_options: dict = field(default_factory=dict)
    """rtol (if given) and max_steps, the hard guard behind the cost estimate (GG_MAX_INTEGRATOR_STEPS)."""
    body_axes: str = "principal"
    """The request's body_axes: with given, alpha0/alpha_dot0 are the principal ones converted from the given
    axes' and run returns the history of and in the given axes (core.body.design_axes)."""
    design_options: dict = field(default_factory=dict)
    """wheel_momentum_n_m_s (3,) N m s, damper (core.gyrostat), disturbances (core.disturbances.models) and
    magnetics (core.magnetics.simulation), each only when the request has it: without them the simulators get the
    rigid body's arguments only."""


def prepare(req, settings, allow_eccentric: bool) -> SimulationInputs:
    """The request (a SimulateRequest or a subclass) in SI units, after checking the settings' limits."""
    principal = core_inertia(req.inertia_kg_m2)
    orbit = req.orbit.to_core(allow_eccentric=allow_eccentric)
    duration_s = check_simulation_limits(req, settings, orbit.period_s)
    options = {} if req.rtol is None else {"rtol": req.rtol}
    alpha0 = np.asarray(req.initial.alpha(), dtype=float)
    alpha_dot0 = np.asarray(req.initial.alpha_dot_rad_s, dtype=float)
    body_axes = getattr(req, "body_axes", "principal")
    d = principal.dcm_body_from_given
    if body_axes == "given":  # every body-axis vector of the request in principal axes (core.body.design_axes)
        try:
            turned = design_in_principal_axes(d, alpha0, alpha_dot0)
        except PrincipalRatesUndefinedError as exc:
            raise RequestError(
                "initial: the principal axes' 1-2-3 angles are at their singularity (alpha_y = +-90 deg, found "
                f"{np.degrees(exc.alpha_principal_rad[1]):.6g} deg), so their rates are undefined: expected an "
                "initial attitude away from it, or body_axes principal", field="initial") from None
        alpha0, alpha_dot0 = turned.alpha_rad, turned.alpha_dot_rad_s
    max_steps = getattr(settings, "max_integrator_steps", None)
    if max_steps:
        options["max_steps"] = 2 * max_steps
    wheel = None
    if req.wheel_momentum_n_m_s is not None and any(v != 0.0 for v in req.wheel_momentum_n_m_s):
        wheel = np.asarray(req.wheel_momentum_n_m_s, dtype=float)
    damper = None if req.damper is None else req.damper.to_core()
    disturbances = tuple(core_disturbances(req.disturbances, orbit)) if req.disturbances else ()
    if body_axes == "given":
        turned = design_in_principal_axes(d, wheel_momentum_n_m_s=wheel, damper=damper, disturbances=disturbances)
        wheel, damper, disturbances = turned.wheel_momentum_n_m_s, turned.damper, turned.disturbances
    design = {}
    if wheel is not None:
        design["wheel_momentum_n_m_s"] = wheel
    if req.damper is not None:
        design["damper"] = damper
    if req.disturbances:
        design["disturbances"] = disturbances
    try:
        mag = core_magnetics(getattr(req, "magnetics", None), d if body_axes == "given" else None)
    except InputError as exc:  # what only core checks (the IGRF's dates): the block is the field to fix
        raise RequestError(str(exc), field="magnetics") from None
    if mag is not None:
        models = req.plotted_models() if hasattr(req, "plotted_models") else [req.model]
        if "linear" in models:
            field = "models" if getattr(req, "models", None) is not None else "model"
            raise RequestError("magnetics (a magnet and hysteresis rods) is simulated by the nonlinear model only: "
                               "expected model nonlinear, found linear", field=field)
        if not orbit.is_circular:
            raise RequestError("magnetics is simulated on circular orbits (the field models take one): expected "
                               f"eccentricity 0, found {orbit.eccentricity:g}", field="orbit")
        design["magnetics"] = mag
    settling = getattr(req, "settling", None)
    if settling is not None and req.model != "nonlinear":
        raise RequestError("settling is measured on the nonlinear model's attitude: expected model nonlinear, found "
                           f"{req.model}", field="settling")
    if settling is not None and settling.reference == "field":
        if mag is None:
            raise RequestError("settling with reference field measures the angle to the field along a run with "
                               "magnetics: expected a magnetics block with a magnet or a rod of nonzero volume, found "
                               "none", field="settling")
        try:
            settling.settling_axis(req.magnetics)
        except ValueError as exc:
            raise RequestError(str(exc), field="settling") from None
    if design and not orbit.is_circular:
        raise RequestError("a wheel, a damper or disturbances are simulated on circular orbits: expected "
                           f"eccentricity 0, found {orbit.eccentricity:g}", field="orbit")
    check_design_cost(req, settings, duration_s / orbit.period_s, principal.moments_kg_m2, orbit, alpha0, design)
    return SimulationInputs(
        principal=principal,
        orbit=orbit,
        duration_s=duration_s,
        times_s=sample_times(duration_s, req.samples),
        alpha0_rad=alpha0,
        alpha_dot0_rad_s=alpha_dot0,
        torque=req.torque,
        nonlinear_options=options,
        body_axes=body_axes,
        design_options=design,
    )


def run(inputs: SimulationInputs, model: str):
    """The time history of one model (core.simulation.linear, core.eccentric.linear.simulate_linear_eccentric
    or core.simulation.nonlinear.simulate_nonlinear)."""
    history = _run(inputs, model)
    if inputs.body_axes != "given":
        return history
    d = inputs.principal.dcm_body_from_given
    given = results_in_given_axes(history, d)
    if history.magnetics is not None:  # the field in the given axes too, like every body-axis vector
        field = vectors_to_given(history.magnetics.field_body_t, d)
        given = replace(given, magnetics=replace(history.magnetics, field_body_t=field))
    return given


def _run(inputs: SimulationInputs, model: str):
    args = (inputs.principal.moments_kg_m2, inputs.orbit, inputs.alpha0_rad, inputs.alpha_dot0_rad_s, inputs.times_s)
    if model == "linear":  # eccentric: linearised about the periodic pitch libration (core.eccentric.linear)
        linear = simulate_linear if inputs.orbit.is_circular else simulate_linear_eccentric
        return linear(*args, torque=inputs.torque, **inputs.design_options)
    budget = compute_budget()
    wall = {} if budget is None else {"max_wall_s": budget.remaining_s()}
    history = simulate_nonlinear(*args, torque=inputs.torque, **inputs.nonlinear_options, **inputs.design_options,
                                 **wall)
    if budget is not None and stopped_by_wall_budget(history.diagnostics):
        reached = float(history.time_s[-1]) if history.time_s.size else 0.0
        raise budget.exceeded(f"after {history.diagnostics['steps'] + history.diagnostics['rejected_steps']} "
                              f"integrator step attempts, the samples up to t = {reached:.6g} s of "
                              f"{inputs.duration_s:.6g} s done")
    return history
