"""/v1/design/optimize: the design problem (request), the job, its front; /v1/plots/pareto-front's request.

Units are SI and named in the fields; the request becomes a core.design.DesignProblem once (problem()).
"""

from typing import Annotated, Any, Literal

from pydantic import Field, model_validator

from .base import RequestModel, ResponseModel, vec3
from .design_magnetics import DesignMagneticsIn, DesignSettlingIn
from .disturbances import MAX_DISTURBANCES, Disturbance
from .magnetics import MAX_ROD_VOLUME_M3
from .mass_model import MassModelIn
from .orbit import CIRCULAR_ORBIT, OrbitIn
from .picture import FORMAT_DESCRIPTION, ImageFormat, height_field, width_field
from .sweeps_result import JobHeadOut

Quantity = Literal["added_mass_kg", "total_mass_kg", "pointing_rad", "settling_time_s", "stability_margin"]
QUANTITY_DESCRIPTION = (
    "added_mass_kg (boom, tip, damper, wheel, magnet and rods, kg), total_mass_kg (the bus or mass model too, kg), "
    "pointing_rad (from pointing, rad), settling_time_s (the slowest damped mode to 1 %; with magnetics the "
    "nonlinear run's settling, see settling; s), stability_margin (signed K-plane distance to the nearest boundary, "
    "dimensionless; maximised)")
Mass = Annotated[float, Field(ge=0, le=1e9, strict=True)]


class BusIn(RequestModel):
    """A uniform box centred at the structure origin (as /v1/design/boom-length)."""

    mass_kg: float = Field(gt=0, le=1e9, strict=True, description="Bus mass (kg).")
    size_m: vec3(1e4) = Field(description="Bus edges along structure x, y, z (m), each >= 0.")


class MassModelFixedIn(MassModelIn):
    """The fixed parts of the design (the boom and tip are added to them): any positive mass."""

    rigid_body_required = False


class BoomIn(RequestModel):
    """A uniform boom from the bus face (or root_m) along +axis, with a point tip mass at its end."""

    axis: Literal["x", "y", "z"] = Field("x", description="Structure axis of the boom (x radial at the nominal "
                                         "attitude: the classic).")
    mass_per_length_kg_m: float = Field(ge=0, le=1e6, strict=True, description="Boom mass per length (kg/m).")
    root_m: float | None = Field(None, ge=0, le=1e4, strict=True, description=(
        "With mass_model: the boom root's distance from the structure origin along the axis (m), 0 by default. "
        "With bus the root is the bus face (half the bus edge); give none."))
    length_m: float = Field(0.0, ge=0, le=1e4, strict=True,
                            description="Boom length when boom_length_m is not a variable (m).")
    tip_mass_kg: Mass = Field(0.0, description="Tip mass when tip_mass_kg is not a variable (kg).")


class DamperDesignIn(RequestModel):
    """A damper whose coefficient is a variable (or fixed): rate (D = c r / max r) or spherical (Jd, c)."""

    kind: Literal["rate", "spherical"] = Field(description="rate or spherical (code).")
    relative_coefficients: vec3(1e6) = Field(
        default_factory=lambda: [1.0, 1.0, 1.0],
        description="rate: relative coefficients r per principal axis (dimensionless, >= 0, not all 0).")
    inertia_kg_m2: float | None = Field(None, gt=0, le=1e9, strict=True,
                                        description="spherical: the sphere's inertia Jd (kg m^2).")
    coefficient_n_m_s: float = Field(0.0, ge=0, le=1e12, strict=True, description=(
        "The coefficient when damper_coefficient_n_m_s is not a variable (N m s): the rate damper's largest D_i, "
        "the sphere's c."))
    mass_kg: Mass = Field(0.0, description="The damper's mass (kg), counted in added_mass_kg (not in the inertia).")
    mass_per_coefficient_kg_per_n_m_s: Mass = Field(
        0.0, description="Mass added per unit of coefficient (kg per N m s).")


class WheelIn(RequestModel):
    """A pitch wheel (stored momentum hz along z)."""

    momentum_z_n_m_s: float = Field(0.0, ge=-1e6, le=1e6, strict=True,
                                    description="hz when wheel_momentum_z_n_m_s is not a variable (N m s).")
    mass_kg: Mass = Field(0.0, description="The wheel's mass (kg), counted in added_mass_kg (not in the inertia).")
    mass_per_momentum_kg_per_n_m_s: Mass = Field(0.0, description="Mass added per unit of |hz| (kg per N m s).")


class RangeIn(RequestModel):
    low: float = Field(ge=-1e12, le=1e12, strict=True, description="Lower bound (the variable's unit).")
    high: float = Field(ge=-1e12, le=1e12, strict=True, description="Upper bound (the variable's unit), >= low.")


class VariablesIn(RequestModel):
    """Ranges of the variables the optimiser moves (at least one); the others keep their fixed values."""

    boom_length_m: RangeIn | None = Field(None, description="Boom length (m).")
    tip_mass_kg: RangeIn | None = Field(None, description="Tip mass (kg).")
    damper_coefficient_n_m_s: RangeIn | None = Field(None, description="Damper coefficient (N m s); needs damper.")
    wheel_momentum_z_n_m_s: RangeIn | None = Field(None, description="Pitch wheel momentum hz (N m s).")
    rod_volume_m3: RangeIn | None = Field(None, description=f"Every hysteresis rod's volume (m^3), at most "
                                          f"{MAX_ROD_VOLUME_M3:g}; needs magnetics with rods.")


class BoundIn(RequestModel):
    max: float | None = Field(None, ge=-1e12, le=1e12, strict=True, description="Upper bound (the quantity's unit).")
    min: float | None = Field(None, ge=-1e12, le=1e12, strict=True, description="Lower bound (the quantity's unit).")

    @model_validator(mode="after")
    def _some(self):
        if self.max is None and self.min is None:
            raise ValueError("give max, min or both")
        return self


class ConstraintsIn(RequestModel):
    """Bounds on the objectives' quantities (each optional)."""

    added_mass_kg: BoundIn | None = Field(None, description="kg.")
    total_mass_kg: BoundIn | None = Field(None, description="kg.")
    pointing_rad: BoundIn | None = Field(None, description="rad.")
    settling_time_s: BoundIn | None = Field(None, description="s.")
    stability_margin: BoundIn | None = Field(None, description="Dimensionless.")


class PointingIn(RequestModel):
    """How the budget becomes pointing_rad: the steady peak (APE, no probability), or the ECSS statistics engine's
    bound of |index| at a probability (see docs/optimisation.md)."""

    index: Literal["ape", "mpe", "rpe", "pde"] = Field(
        "ape", description="ECSS error index (code); mpe, rpe and pde need a probability and a window.")
    window_s: float | None = Field(None, gt=0, le=1e9, strict=True, description="Window of mpe, rpe, pde (s).")
    separation_s: float | None = Field(None, gt=0, le=1e9, strict=True, description="Separation of pde (s).")
    probability: float | None = Field(None, gt=0, lt=1, strict=True, description=(
        "Probability (dimensionless) of the statistics engine's bound; none: the steady budget's peak."))
    interpretation: Literal["temporal", "ensemble", "mixed"] | None = Field(
        None, description="Statistical interpretation (code), mixed by default; with a probability only.")
    line_of_sight: vec3(1e6) | None = Field(
        None, description="A line of sight in body axes (dimensionless, normalised here): its error angle "
        "|alpha x u| instead of the largest axis' angle.")


class AlgorithmIn(RequestModel):
    population: int = Field(40, ge=4, le=1000, strict=True, description="NSGA-II population (count).")
    generations: int = Field(40, ge=1, le=10_000, strict=True, description="Generations (count), the first "
                             "the random initial population.")
    seed: int = Field(0, ge=0, le=2**32 - 1, strict=True,
                      description="Seed of the optimiser's generator (count, any integer).")


class OptimizeRequest(RequestModel):
    """A bus (or mass model) with a boom and tip, an orbit, disturbances, optional damper and wheel: the designs
    that best trade the objectives, feasible (stable, bounded budget, constraints met)."""

    bus: BusIn | None = Field(None, description="A box bus; or mass_model.")
    mass_model: MassModelFixedIn | None = Field(None, description="Instead of bus: the fixed parts.")
    boom: BoomIn = Field(description="The boom and its tip mass.")
    orbit: OrbitIn = Field(description=CIRCULAR_ORBIT)
    disturbances: list[Disturbance] = Field(default_factory=list, max_length=MAX_DISTURBANCES, description=(
        "Disturbance torques as /v1/pointing-budget takes them, body = principal axes."))
    damper: DamperDesignIn | None = Field(None, description="A damper (its coefficient may be a variable).")
    wheel: WheelIn | None = Field(None, description="A pitch wheel's fixed momentum and mass per momentum.")
    magnetics: DesignMagneticsIn | None = Field(None, description=(
        "A permanent magnet and hysteresis rods (body = principal axes) with their masses; settling_time_s is then "
        "the nonlinear run's (see settling) and the magnet's torque enters the pointing budget."))
    settling: DesignSettlingIn | None = Field(None, description=(
        "With magnetics: how settling_time_s is simulated (defaults when absent)."))
    variables: VariablesIn = Field(description="The variables' ranges.")
    objectives: list[Quantity] = Field(min_length=1, max_length=5, description=QUANTITY_DESCRIPTION)
    constraints: ConstraintsIn = Field(default_factory=ConstraintsIn, description="Bounds on the quantities.")
    pointing: PointingIn = Field(default_factory=PointingIn, description="How pointing_rad is computed.")
    algorithm: AlgorithmIn = Field(default_factory=AlgorithmIn, description="NSGA-II's size and seed.")

    @model_validator(mode="after")
    def _one_body(self):
        if (self.bus is None) == (self.mass_model is None):
            raise ValueError("give exactly one of bus and mass_model")
        if self.bus is not None and self.boom.root_m is not None:
            raise ValueError("boom.root_m goes with mass_model; with bus the boom starts at the bus face")
        if self.bus is not None and any(v < 0 for v in self.bus.size_m):
            raise ValueError(f"bus.size_m must be >= 0 in each direction, found {self.bus.size_m}")
        if self.settling is not None and self.magnetics is None:
            raise ValueError("settling goes with magnetics (the nonlinear run that sees the rods); without magnetics "
                             "settling_time_s is the linear model's: give magnetics, or no settling")
        rods = self.variables.rod_volume_m3
        if rods is not None and rods.high > MAX_ROD_VOLUME_M3:
            raise ValueError(f"variables.rod_volume_m3.high must be at most {MAX_ROD_VOLUME_M3:g} m^3 (a rod's "
                             f"largest volume, as magnetics.rods takes it), found {rods.high:g}")
        return self


OPTIMIZE_EXAMPLES = {
    "boom_pitch_torque": {
        "summary": "Least boom + tip mass against added mass and pitch offset under a constant pitch torque",
        "value": {
            "bus": {"mass_kg": 100.0, "size_m": [0.5, 1.5, 1.0]},
            "boom": {"axis": "x", "mass_per_length_kg_m": 0.2},
            "orbit": {"altitude_km": 500.0},
            "disturbances": [{"kind": "constant_body", "name": "leak", "torque_n_m": [0.0, 0.0, 1e-6]}],
            "variables": {"boom_length_m": {"low": 0.0, "high": 10.0}, "tip_mass_kg": {"low": 0.0, "high": 10.0}},
            "objectives": ["added_mass_kg", "pointing_rad"],
            "constraints": {"pointing_rad": {"max": 0.01}},
            "algorithm": {"population": 24, "generations": 20, "seed": 1},
        },
    },
    "damped": {
        "summary": "A rate damper's coefficient too: settling time against added mass",
        "value": {
            "bus": {"mass_kg": 100.0, "size_m": [0.5, 1.5, 1.0]},
            "boom": {"axis": "x", "mass_per_length_kg_m": 0.2, "tip_mass_kg": 2.0},
            "orbit": {"altitude_km": 500.0},
            "damper": {"kind": "rate", "mass_per_coefficient_kg_per_n_m_s": 10.0},
            "variables": {"boom_length_m": {"low": 1.0, "high": 10.0},
                          "damper_coefficient_n_m_s": {"low": 0.0, "high": 0.5}},
            "objectives": ["added_mass_kg", "settling_time_s"],
            "algorithm": {"population": 16, "generations": 10, "seed": 3},
        },
    },
    "rods": {
        "summary": "Hysteresis rods' volume: rod mass against the settling of a pitch libration (nonlinear runs)",
        "value": {
            "bus": {"mass_kg": 10.0, "size_m": [0.2, 0.6, 0.2]},
            "boom": {"axis": "x", "mass_per_length_kg_m": 0.05, "length_m": 2.0, "tip_mass_kg": 1.0},
            "orbit": {"altitude_km": 500.0},
            "magnetics": {"field": "aligned_dipole", "inclination_deg": 90.0, "rods": [
                {"axis": axis, "volume_m3": 0.0, "coercivity_a_m": 12.0, "remanence_t": 0.004, "saturation_t": 0.027}
                for axis in ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0])]},
            "settling": {"initial_alpha_deg": [0.0, 0.0, 20.0], "angle_deg": 10.0, "horizon_orbits": 60.0,
                         "rtol": 1e-10},
            "variables": {"rod_volume_m3": {"low": 0.0, "high": 3e-5}},
            "objectives": ["added_mass_kg", "settling_time_s"],
            "constraints": {"settling_time_s": {"max": 300000.0}},
            "algorithm": {"population": 8, "generations": 3, "seed": 5},
        },
    },
}


# --- the job and its result -------------------------------------------------------------------------------------


class OptimizeProgress(ResponseModel):
    evaluations_done: int = Field(description="Designs evaluated (count).")
    evaluations_total: int = Field(description="population x generations, the most it evaluates (count); the "
                                   "number evaluated once done.")
    fraction: float = Field(description="evaluations_done / evaluations_total (dimensionless).")
    rate_evaluations_s: float | None = Field(description="Designs evaluated per second this turn (1/s).")
    eta_s: float | None = Field(description="Estimated time left at that rate (s).")


class RegionCertificate(ResponseModel):
    id: int | None = Field(description="K-plane region 1-8 (code); null on a boundary.")
    name: str = Field(description="Region name.")


class Certificate(ResponseModel):
    """What the design's feasibility rests on: re-evaluate it with /v1/stability and /v1/pointing-budget."""

    verdict: Literal["stable", "neutral", "unstable"] = Field(description="The linear verdict.")
    region: RegionCertificate | None = Field(description="K-plane region; null with a wheel (hz != 0).")
    stability_margin: float = Field(description="Signed K-plane distance to the nearest boundary (dimensionless).")
    settling_time_s: float | None = Field(description="ln(100) / slowest decay rate (s); null without damping. With "
                                          "magnetics the nonlinear run's settling (s); null when not asked for or "
                                          "never settled.")
    principal_moments_kg_m2: list[float] = Field(description="Principal moments Ix, Iy, Iz (kg m^2).")
    wheel_momentum_n_m_s: list[float] = Field(description="The wheel, body axes (N m s).")
    damper: dict[str, Any] | None = Field(description="The damper as /v1/stability takes it; null without one.")
    mass_model: dict[str, Any] = Field(description="The parts ({parts: [...]}, as /v1/stability's mass_model).")
    magnetics: dict[str, Any] | None = Field(None, description="The magnetics as /v1/simulate takes it (principal "
                                             "axes; the design's rod volumes); null without.")


class FrontPoint(ResponseModel):
    evaluation: int = Field(description="Row of the evaluations table (count from 0).")
    generation: int = Field(description="Generation that evaluated it (count from 0).")
    variables: dict[str, float] = Field(description="The variables' values (SI, unit in the name).")
    objectives: dict[str, float | None] = Field(description="The objectives' values (null: infinite).")
    constraints: dict[str, float | None] = Field(description="The constrained quantities' values.")
    certificate: Certificate = Field(description="The linear verdict, region, margin, settling and mass model.")


class OptimizeResult(ResponseModel):
    algorithm: str = Field(description="The optimiser (NSGA-II, pymoo's version).")
    objectives: list[Quantity] = Field(description="The objectives, in order.")
    senses: dict[str, Literal["min", "max"]] = Field(description="Whether each objective is minimised or maximised.")
    front: list[FrontPoint] = Field(description="The non-dominated feasible designs of every evaluation, by the "
                                    "first objective then the evaluation.")
    best: FrontPoint | None = Field(description="With one objective: the best feasible design; else null.")
    evaluations: int = Field(description="Designs evaluated (count).")
    feasible_evaluations: int = Field(description="Of them feasible (count).")
    generations: int = Field(description="Generations run (count).")


class OptimizeJob(JobHeadOut):
    """A design optimisation job: its state, progress and, when done, its front."""

    progress: OptimizeProgress = Field(description="Evaluations done of total, rate, time left.")
    error: str | None = Field(description="Why it failed, if it did.")
    spec: OptimizeRequest = Field(description="The request as submitted (with defaults filled in).")
    result: OptimizeResult | None = Field(description="When done: the front; null until then.")
    links: dict[str, str] = Field(description="URLs of this job and its evaluations table.")


class ParetoPointIn(RequestModel):
    """A front point as result.front gives it (only objectives is needed)."""

    objectives: dict[str, float | None] = Field(description="The objectives' values (null: infinite, not drawn).")
    evaluation: int | None = Field(None, description="Its evaluation (count); ignored here.")
    generation: int | None = Field(None, description="Its generation (count); ignored here.")
    variables: dict[str, float] | None = Field(None, description="Ignored here.")
    constraints: dict[str, float | None] | None = Field(None, description="Ignored here.")
    certificate: dict[str, Any] | None = Field(None, description="Ignored here.")


class ParetoFrontPlotRequest(RequestModel):
    """A front (result.front of GET /v1/design/optimize/{id}), drawn as objective against objective."""

    front: list[ParetoPointIn] = Field(min_length=1, max_length=10_000, description="The front's points.")
    x: Quantity | None = Field(None, description="Objective on the horizontal axis; the first by default.")
    y: Quantity | None = Field(None, description="Objective on the vertical axis; the second by default.")
    format: ImageFormat | None = Field(None, description=FORMAT_DESCRIPTION)
    width_px: int = width_field(640)
    height_px: int = height_field(460)


PARETO_EXAMPLES = {
    "front": {
        "summary": "Three designs: added mass against pointing error",
        "value": {"front": [{"objectives": {"added_mass_kg": 1.2, "pointing_rad": 0.009}},
                            {"objectives": {"added_mass_kg": 2.0, "pointing_rad": 0.004}},
                            {"objectives": {"added_mass_kg": 3.5, "pointing_rad": 0.002}}], "format": "svg"},
    },
}
