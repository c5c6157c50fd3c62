"""An optimisation request in core terms: the core.design.DesignProblem it asks to solve (SI units), or a 422
naming the field when no evaluation could answer it. Called where the job is created and where it runs."""

from core.body.mass_models import BOOM_AXES, box
from core.design import Constraint, DesignProblem, PointingSpec
from core.errors import InputError
from core.gyrostat.damper_tuning import rate_damper_design, spherical_damper_design

from .errors import RequestError
from .magnetics import design_magnetics
from .schemas.design_magnetics import DesignSettlingIn
from .schemas.disturbances import core_disturbances
from .schemas.optimize import OptimizeRequest, WheelIn


def design_problem(req: OptimizeRequest) -> DesignProblem:
    """The core.design.DesignProblem (SI); a problem no evaluation could answer is a 422 naming the field."""
    orbit = req.orbit.to_core()
    k = BOOM_AXES.index(req.boom.axis)
    if req.bus is not None:
        parts, root = (box(req.bus.mass_kg, req.bus.size_m, name="bus"),), 0.5 * req.bus.size_m[k]
    else:
        parts, root = tuple(req.mass_model.properties.parts), req.boom.root_m or 0.0
    chosen = [(n, r) for n, r in req.variables if r is not None]
    d, w = req.damper, req.wheel or WheelIn()
    fixed = {"boom_length_m": req.boom.length_m, "tip_mass_kg": req.boom.tip_mass_kg,
             "damper_coefficient_n_m_s": d.coefficient_n_m_s if d is not None else 0.0,
             "wheel_momentum_z_n_m_s": w.momentum_z_n_m_s}
    constraints = tuple(Constraint(q, kind, float(v)) for q, b in req.constraints if b is not None
                        for kind, v in (("max", b.max), ("min", b.min)) if v is not None)
    try:
        mag, magnet = design_magnetics(req.magnetics, orbit)
        design = None
        if d is not None:
            design = (rate_damper_design(d.relative_coefficients) if d.kind == "rate"
                      else spherical_damper_design(d.inertia_kg_m2 if d.inertia_kg_m2 is not None else 0.0))
        return DesignProblem(
            fixed_parts=parts, boom_axis=req.boom.axis, boom_root_m=root,
            boom_mass_per_length_kg_m=req.boom.mass_per_length_kg_m, orbit=orbit,
            variables=tuple(n for n, _ in chosen), low=tuple(r.low for _, r in chosen),
            high=tuple(r.high for _, r in chosen), objectives=tuple(req.objectives),
            disturbances=tuple(core_disturbances(req.disturbances, orbit)), damper=design,
            damper_mass_kg=d.mass_kg if d else 0.0,
            damper_mass_per_coefficient_kg_per_n_m_s=d.mass_per_coefficient_kg_per_n_m_s if d else 0.0,
            wheel_mass_kg=w.mass_kg, wheel_mass_per_momentum_kg_per_n_m_s=w.mass_per_momentum_kg_per_n_m_s,
            magnetics=mag, magnet_torque=magnet,
            magnet_mass_kg=req.magnetics.magnet_mass_kg if req.magnetics else 0.0,
            rod_density_kg_m3=req.magnetics.rod_density_kg_m3 if req.magnetics else 0.0,
            settling=(req.settling or DesignSettlingIn()).to_core(),
            fixed=fixed, constraints=constraints, pointing=PointingSpec(
                req.pointing.index, req.pointing.window_s, req.pointing.probability,
                req.pointing.interpretation,
                None if req.pointing.line_of_sight is None else tuple(req.pointing.line_of_sight),
                req.pointing.separation_s))
    except InputError as exc:
        message = str(exc)
        head = message.split(":", 1)[0]
        first = head.split(" ", 1)[0]
        field = (head if " " not in head else first if first.startswith(("variables.", "magnetics"))
                 else "damper" if "damper" in head else None)
        if field is not None and field.startswith("pointing") and "." not in field:
            field = "pointing"
        raise RequestError(message, field=field) from None
