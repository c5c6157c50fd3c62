"""A gravity-gradient design problem: the design vector -> the mass model -> the linear verdicts and budget.

The design: fixed parts (a box bus centred at the origin, or any parts), a boom of uniform rod
from the boom root along +axis (the bus face: core.body.mass_models.boom_model's geometry) with a point
tip mass at its end, and optionally a damper (rate or spherical) and a pitch wheel. The design vector
holds some of

* ``boom_length_m`` (m), ``tip_mass_kg`` (kg): the boom and its tip; they enter the inertia;
* ``damper_coefficient_n_m_s`` (N m s): the damper's coefficient (a rate damper's largest D_i,
  core.gyrostat.damper_tuning.DamperDesign; a sphere's c);
* ``wheel_momentum_z_n_m_s`` (N m s): the pitch wheel's stored momentum hz;
* ``rod_volume_m3`` (m^3): every hysteresis rod's volume (one value for all the rods);

the others hold their fixed values (each rod its own volume). Damper, wheel, magnet and rods count in the
mass (a fixed mass, plus a mass per unit of coefficient, momentum or rod volume), not in the inertia: they
sit near the centre of mass.

With ``magnetics`` (core.magnetics.Magnetics: the field along the orbit, a permanent magnet, hysteresis
rods, vectors in body = principal axes) the settling time is the nonlinear simulation's
(core.design.magnetic, from ``settling``): the linear model cannot see the rods. The verdict and the
stability margin stay those of the linear model without the rods and the magnet; the magnet's torque
enters the budget as a magnetic-dipole disturbance when ``magnet_torque`` gives one.

One evaluation (:func:`evaluate`), all SI:

* mass properties of the parts; body axes are their principal axes (the one nearest each structure
  axis, core.body.inertia.principal_axes), as /v1/stability and /v1/pointing-budget take a mass model;
* verdict: core.stability.classification.classify of the K parameters without wheel and damper, else
  core.gyrostat.gyrostat_linear_model's; region: the K-plane region unless a wheel turns (hz != 0);
* stability_margin: the signed K-plane distance to the nearest boundary (core.stability.k_plane, as
  /v1/design/boom-length and /v1/robustness), > 0 stable; wheel and damper do not enter it. It is the
  dearest number of an evaluation (a search along the stability curve), so it is computed only when an
  objective or a constraint names it, or when asked (the front's certificates); else NaN;
* settling_time_s: ln(100) / the slowest damped mode's decay rate (core.gyrostat.linear); inf when some
  mode does not decay (no damper). With magnetics: the nonlinear run's settling time against LVLH
  (core.design.magnetic.settling_time; inf when it never settles within the horizon), computed only when an
  objective or a constraint names it (it is the dearest number by far), else NaN;
* pointing_rad: from the budget through core.design.pointing.design_pointing (the steady peak, or the
  ECSS statistics at a probability);
* added_mass_kg: boom + tip + damper + wheel + magnet + rods; total_mass_kg: the fixed parts' mass + added.

Feasible: a stable verdict, a bounded budget, and every constraint met. The violation is 0 for a
feasible design and > 0 otherwise (pymoo's g <= 0 convention, summed): each failed part adds a term
that grows with how far it fails, so an optimiser is led back towards feasibility.
"""

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from core.body.inertia import k_parameters
from core.body.mass_models import BOOM_AXES, MassProperties, Part, boom_parts, mass_properties
from core.design.magnetic import SettlingSpec, design_magnetics, rods_volume_m3, settling_time
from core.design.pointing import PointingSpec, design_pointing
from core.errors import InputError
from core.gyrostat.damper_tuning import DamperDesign
from core.gyrostat.linear import gyrostat_linear_model
from core.magnetics.simulation import Magnetics
from core.orbit import Orbit
from core.stability.classification import VERDICTS, classify, mode_codes, overall_code
from core.stability.k_plane import boundary_distances, k_plane_margins, signed_margin

VARIABLES = ("boom_length_m", "tip_mass_kg", "damper_coefficient_n_m_s", "wheel_momentum_z_n_m_s", "rod_volume_m3")
"""Design variables, in design-vector order when chosen (SI, unit in the name)."""
QUANTITIES = ("added_mass_kg", "total_mass_kg", "pointing_rad", "settling_time_s", "stability_margin")
"""What objectives and constraints may name; all minimised but stability_margin (maximised)."""
MAXIMISED = ("stability_margin",)
EVALUATION_COLUMNS = QUANTITIES + ("verdict", "region_id", "bounded", "feasible", "violation", "inertia_x_kg_m2",
                                   "inertia_y_kg_m2", "inertia_z_kg_m2")
"""One evaluation as a row of floats (verdict as its index in core.stability.VERDICTS, region_id NaN where
there is none, bounded and feasible 1.0 / 0.0; NaN where a value could not be computed)."""
COL = {name: i for i, name in enumerate(EVALUATION_COLUMNS)}

FAILED_VIOLATION = 1e6
"""The violation of a design that could not be evaluated (no rigid body, a refused damper): above any
failed constraint's relative excess, so every evaluable design ranks first."""
UNSTABLE_VIOLATION = 1.0
"""Added for an unstable or neutral verdict (plus how far the K-plane margin is below 0), and for an unbounded
budget: a relative excess of 100 %."""
NOT_FINITE_VIOLATION = 1e3
"""Added for a constrained quantity that has no finite value (a settling time with a mode that never decays)."""


@dataclass(frozen=True)
class Constraint:
    """quantity <= bound (kind 'max') or >= bound (kind 'min'), SI units of the quantity."""

    quantity: str
    kind: str
    bound: float

    def violation(self, value: float) -> float:
        """0 when met, else the excess relative to |bound| (or absolute for a zero bound)."""
        if not math.isfinite(value):
            return NOT_FINITE_VIOLATION
        excess = value - self.bound if self.kind == "max" else self.bound - value
        return max(0.0, excess / (abs(self.bound) if self.bound != 0.0 else 1.0))


@dataclass(frozen=True)
class DesignProblem:
    """What an optimisation varies, computes and asks for (see the module docstring).

    fixed_parts : the bus or mass model (core.body.mass_models.Part), structure axes.
    boom_axis, boom_root_m, boom_mass_per_length_kg_m : the boom (root's distance from the origin along the axis, m;
        kg/m).
    orbit : circular core.orbit.Orbit.  disturbances : core.disturbances models (body = principal axes).
    damper : DamperDesign or None.  damper_mass_kg, damper_mass_per_coefficient_kg_per_n_m_s,
        wheel_mass_kg, wheel_mass_per_momentum_kg_per_n_m_s : the parts' masses (kg, kg per N m s).
    magnetics : core.magnetics.Magnetics or None (body = principal axes; each rod's volume its fixed value).
    magnet_mass_kg : the magnet's mass (kg); rod_density_kg_m3 : the rods' mass per volume (kg/m^3).
    magnet_torque : the magnet as a core.disturbances magnetic-dipole model in the same field, added to the
        budget's disturbances (not to the simulation's: the magnetics carry the magnet there), or None.
    settling : SettlingSpec of the nonlinear settling run (with magnetics).
    variables : names from VARIABLES; low, high : their bounds (SI).  fixed : values of the others (SI).
    objectives : names from QUANTITIES.  constraints : tuple of Constraint.  pointing : PointingSpec.
    """

    fixed_parts: tuple
    boom_axis: str
    boom_root_m: float
    boom_mass_per_length_kg_m: float
    orbit: Orbit
    variables: tuple
    low: tuple
    high: tuple
    objectives: tuple
    disturbances: tuple = ()
    damper: DamperDesign | None = None
    damper_mass_kg: float = 0.0
    damper_mass_per_coefficient_kg_per_n_m_s: float = 0.0
    wheel_mass_kg: float = 0.0
    wheel_mass_per_momentum_kg_per_n_m_s: float = 0.0
    fixed: dict = field(default_factory=dict)
    constraints: tuple = ()
    pointing: PointingSpec = field(default_factory=PointingSpec)
    magnetics: Magnetics | None = None
    magnet_mass_kg: float = 0.0
    rod_density_kg_m3: float = 0.0
    magnet_torque: Any = None
    settling: SettlingSpec = field(default_factory=SettlingSpec)

    def __post_init__(self):
        check_problem(self)

    def values(self, x: Sequence[float]) -> dict:
        """Every variable's value (SI) for the design vector x (the chosen variables in order)."""
        out = {name: float(self.fixed.get(name, 0.0)) for name in VARIABLES}
        out.update({name: float(v) for name, v in zip(self.variables, x, strict=True)})
        return out

    @property
    def needs_margin(self) -> bool:
        """Whether an objective or a constraint names stability_margin."""
        return "stability_margin" in self.objectives or any(c.quantity == "stability_margin"
                                                            for c in self.constraints)

    @property
    def needs_settling(self) -> bool:
        """Whether an objective or a constraint names settling_time_s."""
        return "settling_time_s" in self.objectives or any(c.quantity == "settling_time_s" for c in self.constraints)

    def rod_volume(self, values: dict) -> float | None:
        """Every rod's volume (m^3) when rod_volume_m3 is a variable, else None (each rod its own)."""
        return values["rod_volume_m3"] if "rod_volume_m3" in self.variables else None

    def minimised(self, row: np.ndarray) -> np.ndarray:
        """The objectives of an evaluation row as minimised (a maximised one negated)."""
        return np.array([-row[COL[q]] if q in MAXIMISED else row[COL[q]] for q in self.objectives])


def check_problem(p: DesignProblem) -> None:
    """Refuse (InputError naming the field) what no evaluation could answer."""
    if not p.variables:
        raise InputError("variables: expected at least one of " + ", ".join(VARIABLES) + ", found none")
    for name, lo, hi in zip(p.variables, p.low, p.high, strict=True):
        if name not in VARIABLES:
            raise InputError(f"variables: expected names from {', '.join(VARIABLES)}, found {name!r}")
        if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
            raise InputError(f"variables.{name}: expected finite low <= high, found low {lo!r}, high {hi!r}")
        if lo < 0 and name != "wheel_momentum_z_n_m_s":
            raise InputError(f"variables.{name}: expected low >= 0 (a length, a mass or a coefficient), found {lo:g}")
    if not p.objectives or any(q not in QUANTITIES for q in p.objectives) or len(set(p.objectives)) != len(
            p.objectives):
        raise InputError(f"objectives: expected distinct names from {', '.join(QUANTITIES)}, found "
                         f"{list(p.objectives)}")
    if p.boom_axis not in BOOM_AXES:
        raise InputError(f"boom axis: expected one of {', '.join(BOOM_AXES)}, found {p.boom_axis!r}")
    if not p.orbit.is_circular:
        raise InputError("orbit: a design is optimised on a circular orbit, found eccentricity "
                         f"{p.orbit.eccentricity:g}")
    damped = p.damper is not None and ("damper_coefficient_n_m_s" in p.variables
                                       or p.fixed.get("damper_coefficient_n_m_s", 0.0) > 0.0)
    if p.needs_settling and not damped and p.magnetics is None:
        raise InputError("settling_time_s needs a damper or magnetics: without one no libration decays (the settling "
                         "time is infinite); give damper and vary damper_coefficient_n_m_s (or fix it above 0), or "
                         "hysteresis rods in magnetics")
    if "damper_coefficient_n_m_s" in p.variables and p.damper is None:
        raise InputError("variables.damper_coefficient_n_m_s needs a damper kind: give damper")
    if "rod_volume_m3" in p.variables and (p.magnetics is None or not p.magnetics.rods):
        raise InputError("variables.rod_volume_m3 needs hysteresis rods: give magnetics with at least one rod, found "
                         + ("no magnetics" if p.magnetics is None else "none"))
    for name, value in (("magnet_mass_kg", p.magnet_mass_kg), ("rod_density_kg_m3", p.rod_density_kg_m3)):
        if not (math.isfinite(value) and value >= 0.0):
            raise InputError(f"magnetics.{name}: expected a finite value >= 0, found {value!r}")


@dataclass(frozen=True)
class Evaluation:
    """One design evaluated (SI units; see the module docstring).

    values : every variable's value.  row : the EVALUATION_COLUMNS row.
    verdict, region_id, region_name : the linear verdict and K-plane region (None with a turning wheel).
    damper : the core.gyrostat damper used, or None; wheel_momentum_n_m_s : (0, 0, hz).
    mass_properties : of the parts (None when they could not be built).  reason : why the design is
    infeasible, or None.
    """

    values: dict
    row: np.ndarray
    verdict: str | None
    region_id: int | None
    region_name: str | None
    damper: Any
    wheel_momentum_n_m_s: tuple
    mass_properties: MassProperties | None
    reason: str | None

    @property
    def feasible(self) -> bool:
        return self.row[COL["feasible"]] == 1.0

    def quantity(self, name: str) -> float:
        return float(self.row[COL[name]])


def design_parts(problem: DesignProblem, values: dict) -> list[Part]:
    """The fixed parts, the boom and the tip for the variables' values."""
    return list(problem.fixed_parts) + boom_parts(problem.boom_root_m, values["boom_length_m"],
                                                  problem.boom_mass_per_length_kg_m, values["tip_mass_kg"],
                                                  problem.boom_axis)


def evaluate(problem: DesignProblem, x: Sequence[float], margin: bool | None = None) -> Evaluation:
    """Evaluate one design vector (see the module docstring); a design that cannot be built is infeasible
    with the reason, not an error. margin: compute stability_margin (default: when the problem names it)."""
    v = problem.values(x)
    row = np.full(len(EVALUATION_COLUMNS), np.nan)
    c = v["damper_coefficient_n_m_s"]
    hz = v["wheel_momentum_z_n_m_s"]
    added = (problem.boom_mass_per_length_kg_m * v["boom_length_m"] + v["tip_mass_kg"]
             + (problem.damper_mass_kg + problem.damper_mass_per_coefficient_kg_per_n_m_s * c
                if problem.damper is not None else 0.0)
             + (problem.wheel_mass_kg + problem.wheel_mass_per_momentum_kg_per_n_m_s * abs(hz)
                if "wheel_momentum_z_n_m_s" in problem.variables or hz != 0.0 else 0.0))
    mag = None
    if problem.magnetics is not None:
        mag = design_magnetics(problem.magnetics, problem.rod_volume(v))
        added += problem.magnet_mass_kg + problem.rod_density_kg_m3 * rods_volume_m3(mag)
    fixed_mass = float(sum(p.mass_kg for p in problem.fixed_parts))
    row[COL["added_mass_kg"]] = added
    row[COL["total_mass_kg"]] = fixed_mass + added
    damper = problem.damper.damper(c) if problem.damper is not None else None
    wheel = (0.0, 0.0, hz)

    def failed(reason, mp=None, verdict=None, region=(None, None)):
        row[COL["feasible"]] = 0.0
        row[COL["violation"]] = FAILED_VIOLATION
        return Evaluation(v, row, verdict, region[0], region[1], damper, wheel, mp, reason)

    try:
        mp = mass_properties(design_parts(problem, v))
    except InputError as exc:
        return failed(str(exc))
    if mp.principal is None:
        return failed(f"the parts are no rigid body: {mp.principal_note}", mp)
    m = np.asarray(mp.principal.moments_kg_m2, dtype=float)
    row[COL["inertia_x_kg_m2"]:COL["inertia_z_kg_m2"] + 1] = m
    n = problem.orbit.mean_motion_rad_s
    kx, ky, kz = (float(k) for k in k_parameters(*m.tolist()))
    rigid = classify(kx, ky, kz)
    signed = math.nan
    if problem.needs_margin if margin is None else margin:
        # |K| <= 1 but for rounding (the triangle inequality holds): clip as /v1/design/boom-length does
        signed = k_plane_margins(*(min(1.0, max(-1.0, k)) for k in (kx, ky, kz))).signed_margin
    row[COL["stability_margin"]] = signed
    region = (rigid.region_id, rigid.region_name) if hz == 0.0 else (None, None)
    try:
        if damper is None and hz == 0.0:
            verdict, settling = rigid.verdict, math.inf
        else:
            gm = gyrostat_linear_model(m, n, wheel, damper)
            verdict = gm.verdict
            settling = gm.settling_time_s if gm.settling_time_s is not None else math.inf
        budget = problem.disturbances + ((problem.magnet_torque,) if problem.magnet_torque is not None else ())
        bounded, unbounded_reason, pointing = design_pointing(problem.pointing, m, problem.orbit, budget, wheel,
                                                              damper)
    except InputError as exc:  # a damper out of its range, a stiff damper whose verdict has no established sign
        return failed(str(exc), mp, None, region)
    trouble = None
    if mag is not None:  # the rods' damping: the nonlinear run's settling time, when it is asked for
        settling = math.nan
        if problem.needs_settling:
            try:
                settling, trouble = settling_time(problem.settling, m, problem.orbit, problem.disturbances, wheel,
                                                  damper, mag)
            except InputError as exc:  # what only the simulator checks (a damper too stiff for its body)
                trouble = f"the settling simulation refused the design: {exc}"
    row[COL["verdict"]] = VERDICTS.index(verdict)
    row[COL["region_id"]] = np.nan if region[0] is None else region[0]
    row[COL["settling_time_s"]] = settling
    row[COL["bounded"]] = 1.0 if bounded else 0.0
    row[COL["pointing_rad"]] = pointing
    violation, reasons = 0.0, []
    if verdict != "stable":
        violation += UNSTABLE_VIOLATION + (max(0.0, -signed) if math.isfinite(signed) else 0.0)
        reasons.append(f"the linear verdict is {verdict}")
    if not bounded:
        violation += UNSTABLE_VIOLATION
        reasons.append(f"the pointing budget is unbounded ({unbounded_reason})")
    for con in problem.constraints:
        value = float(row[COL[con.quantity]])
        g = con.violation(value)
        if g > 0.0:
            violation += g
            reasons.append(f"{con.quantity} {value:.6g} is {'above' if con.kind == 'max' else 'below'} its "
                           f"{con.kind} {con.bound:.6g}")
    if trouble is not None:  # integrator trouble: the design could not be evaluated
        violation = FAILED_VIOLATION
        reasons.insert(0, trouble)
    row[COL["violation"]] = violation
    row[COL["feasible"]] = 1.0 if violation == 0.0 else 0.0
    return Evaluation(v, row, verdict, region[0], region[1], damper, wheel, mp, "; ".join(reasons) or None)


def evaluate_rows(problem: DesignProblem, xs: np.ndarray) -> tuple[np.ndarray, tuple]:
    """EVALUATION_COLUMNS rows of many design vectors (rows of xs) and (row, reason) of those that could not be
    evaluated. Each row depends on its design vector alone, so any split of xs gives the same rows."""
    xs = np.atleast_2d(np.asarray(xs, dtype=float))
    out = np.empty((xs.shape[0], len(EVALUATION_COLUMNS)))
    errors = []
    for i, x in enumerate(xs):
        e = evaluate(problem, x)
        out[i] = e.row
        if e.row[COL["violation"]] == FAILED_VIOLATION:
            errors.append((i, e.reason))
    return out, tuple(errors)


def stability_margins(moments: np.ndarray) -> np.ndarray:
    """Signed K-plane margins of many designs' principal moments (rows, kg m^2) at once: what :func:`evaluate`
    computes one at a time (core.stability.k_plane.k_plane_margins of the clipped K parameters), by the same
    functions on arrays."""
    m = np.atleast_2d(np.asarray(moments, dtype=float))
    kx, ky, kz = (np.clip(k, -1.0, 1.0) for k in k_parameters(m[:, 0], m[:, 1], m[:, 2]))
    distance, _ = boundary_distances(kx, ky)
    pitch, roll_yaw = mode_codes(kx, ky, kz)
    return np.asarray(signed_margin(distance.min(axis=-1), overall_code(pitch, roll_yaw)), dtype=float)
