"""/v1/sweeps requests: the sweep specification and its plan in SI units (the runner's input)."""

import math
from dataclasses import dataclass
from typing import Any, Literal

from pydantic import Field, model_validator

from core.constants import RTOL_MAX, RTOL_MIN
from core.orbit import Orbit
from core.pointing.ensemble import is_ensemble
from core.sweep.inputs import (
    GYROSTAT_QUANTITIES,
    QUANTITIES,
    TENSOR_QUANTITIES,
    Distribution,
    grid_size,
    nominal_coefficient,
)

from ..errors import LimitExceededError, RequestError
from .attitude import BodyAxes
from .base import RequestModel, vec3
from .disturbances import MAX_DISTURBANCES, Disturbance, core_disturbances
from .gyrostat import MAX_WHEEL_N_M_S, WHEEL_DESCRIPTION, DamperIn
from .inertia import InertiaInput, is_tensor
from .magnetics import MAX_RODS, MagneticsIn, SweepSettlingIn
from .orbit import OrbitIn
from .rod_sweeps import MAGNETIC_KEYS, check_magnetic_distributions, magnetic_distributions
from .simulate import DurationIn, InitialIn
from .sweeps_examples import SWEEP_EXAMPLES  # noqa: F401  (app.schemas.sweeps exports it from here)

DEG = math.pi / 180.0
MAX_GRID_VALUES = 10_000
MAX_VALUE = 1e15

Number = float

IN_UNIT = "(in the quantity's unit: kg m^2, rad, deg or rad/s, as its name says)."
"""The end of every DistributionIn field's description."""


class DistributionIn(RequestModel):
    """How one quantity varies from run to run, in the unit its name ends with.

    fixed: ``value`` (the nominal if absent); normal: ``std`` and ``mean`` (the nominal if
    absent); uniform: ``low`` and ``high``; grid: ``values``, every one run ``runs`` times
    (grid quantities form a Cartesian product).
    """

    kind: Literal["fixed", "normal", "uniform", "grid"] = Field(description="fixed, normal, uniform or grid.")
    value: float | None = Field(None, ge=-MAX_VALUE, le=MAX_VALUE,
                                description="fixed: the value; the nominal if absent " + IN_UNIT)
    mean: float | None = Field(None, ge=-MAX_VALUE, le=MAX_VALUE,
                               description="normal: the mean; the nominal if absent " + IN_UNIT)
    std: float | None = Field(None, ge=0, le=MAX_VALUE, description="normal: the standard deviation, >= 0 " + IN_UNIT)
    low: float | None = Field(None, ge=-MAX_VALUE, le=MAX_VALUE, description="uniform: the lower end " + IN_UNIT)
    high: float | None = Field(None, ge=-MAX_VALUE, le=MAX_VALUE,
                               description="uniform: the upper end, >= low " + IN_UNIT)
    values: list[float] | None = Field(
        None, min_length=1, max_length=MAX_GRID_VALUES, description="grid: the values, 1 to 10000 of them " + IN_UNIT
    )

    @model_validator(mode="after")
    def _fields_of_kind(self):
        needs = {"fixed": (), "normal": ("std",), "uniform": ("low", "high"), "grid": ("values",)}[self.kind]
        allowed = {"fixed": ("value",), "normal": ("mean", "std"), "uniform": ("low", "high"),
                   "grid": ("values",)}[self.kind]
        missing = [n for n in needs if getattr(self, n) is None]
        if missing:
            raise ValueError(f"a {self.kind} distribution needs {' and '.join(missing)}")
        extra = [n for n in ("value", "mean", "std", "low", "high", "values")
                 if n not in allowed and getattr(self, n) is not None]
        if extra:
            raise ValueError(f"a {self.kind} distribution takes {', '.join(allowed)}; found {', '.join(extra)}")
        if self.kind == "uniform" and not self.low <= self.high:
            raise ValueError(f"uniform needs low <= high, found low = {self.low:g} > high = {self.high:g}")
        return self

    def to_core(self, nominal: float, scale: float = 1.0) -> Distribution:
        """core Distribution in SI units (scale converts, e.g. deg -> rad)."""
        if self.kind == "fixed":
            return Distribution("fixed", value=(nominal if self.value is None else self.value * scale))
        if self.kind == "normal":
            mean = nominal if self.mean is None else self.mean * scale
            return Distribution("normal", mean=mean, std=self.std * scale)
        if self.kind == "uniform":
            return Distribution("uniform", low=self.low * scale, high=self.high * scale)
        return Distribution("grid", values=tuple(v * scale for v in self.values))


D = DistributionIn | None
_dist = dict(default=None)


class RodDistributionsIn(RequestModel):
    """How one rod's parameters vary (SI units; the nominal: the rod's own). Loop values vary apparent ones."""

    volume_m3: D = Field(description="The rod's volume (m^3).", **_dist)
    coercivity_a_m: D = Field(description="Apparent coercivity Hc (A/m).", **_dist)
    remanence_t: D = Field(description="Apparent remanence Br (T); a draw at or above Bs is that run's error.",
                           **_dist)
    saturation_t: D = Field(description="Apparent saturation Bs (T).", **_dist)

MOMENT_KEYS = {f"inertia_{a}_kg_m2": f"inertia_{a}" for a in "xyz"}
GYROSTAT_KEYS = {f"wheel_{a}_n_m_s": f"wheel_{a}" for a in "xyz"} | {"damper_coefficient_n_m_s": "damper_coefficient"}
TENSOR_KEYS = {f"inertia_{a}_kg_m2": f"inertia_{a}" for a in ("xx", "yy", "zz", "xy", "xz", "yz")}


class SweepDistributions(RequestModel):
    """The quantities that vary; every one left out stays at its nominal value.

    The moments (inertia_x/y/z_kg_m2) vary when the nominal inertia is [Ix, Iy, Iz]; the tensor
    entries (inertia_xx.._kg_m2, J_xy as it stands in the tensor) when it is a 3x3 tensor, whose
    principal axes are then each run's body axes. Angles in rad or deg (not both for one axis).
    """

    inertia_x_kg_m2: D = Field(description="Principal moment Ix (kg m^2).", **_dist)
    inertia_y_kg_m2: D = Field(description="Principal moment Iy (kg m^2).", **_dist)
    inertia_z_kg_m2: D = Field(description="Principal moment Iz (kg m^2).", **_dist)
    inertia_xx_kg_m2: D = Field(description="Tensor entry J_xx (kg m^2).", **_dist)
    inertia_yy_kg_m2: D = Field(description="Tensor entry J_yy (kg m^2).", **_dist)
    inertia_zz_kg_m2: D = Field(description="Tensor entry J_zz (kg m^2).", **_dist)
    inertia_xy_kg_m2: D = Field(description="Tensor entry J_xy = J_yx (kg m^2).", **_dist)
    inertia_xz_kg_m2: D = Field(description="Tensor entry J_xz = J_zx (kg m^2).", **_dist)
    inertia_yz_kg_m2: D = Field(description="Tensor entry J_yz = J_zy (kg m^2).", **_dist)
    alpha_x_rad: D = Field(description="Initial 1-2-3 angle alpha_x (rad).", **_dist)
    alpha_y_rad: D = Field(description="Initial angle alpha_y (rad).", **_dist)
    alpha_z_rad: D = Field(description="Initial angle alpha_z (rad).", **_dist)
    alpha_x_deg: D = Field(description="Initial angle alpha_x (deg).", **_dist)
    alpha_y_deg: D = Field(description="Initial angle alpha_y (deg).", **_dist)
    alpha_z_deg: D = Field(description="Initial angle alpha_z (deg).", **_dist)
    alpha_dot_x_rad_s: D = Field(description="Initial rate of alpha_x (rad/s), e.g. a tip-off rate.", **_dist)
    alpha_dot_y_rad_s: D = Field(description="Initial rate of alpha_y (rad/s).", **_dist)
    alpha_dot_z_rad_s: D = Field(description="Initial rate of alpha_z (rad/s).", **_dist)
    wheel_x_n_m_s: D = Field(description="Wheel momentum hx in body axes (N m s); nominal: wheel_momentum_n_m_s.",
                             **_dist)
    wheel_y_n_m_s: D = Field(description="Wheel momentum hy (N m s).", **_dist)
    wheel_z_n_m_s: D = Field(description="Wheel momentum hz (N m s).", **_dist)
    damper_coefficient_n_m_s: D = Field(
        description="The damper's coefficient (N m s): the spherical damper's c, or the rate damper's largest "
        "coefficient with the others kept in their given ratios. Needs a damper.", **_dist)

    magnet_moment_a_m2: D = Field(description="The magnet's dipole magnitude (A m^2), its direction kept; nominal: "
                                  "|magnetics.magnet_a_m2|. Needs a magnet.", **_dist)
    rods: list[RodDistributionsIn] | None = Field(
        None, max_length=MAX_RODS, description="The rods' parameters, one entry per rod of magnetics.rods in its order "
        "(fewer is fine; {} varies nothing); columns `rod_<k>_volume_m3`, `rod_<k>_coercivity_a_m`, .. (k from 1).")

    @model_validator(mode="after")
    def _one_unit_per_axis(self):
        for a in "xyz":
            if getattr(self, f"alpha_{a}_rad") is not None and getattr(self, f"alpha_{a}_deg") is not None:
                raise ValueError(f"give alpha_{a}_rad or alpha_{a}_deg, not both")
        return self

    def given(self) -> dict:
        return {name: d for name in type(self).model_fields
                if name not in MAGNETIC_KEYS and (d := getattr(self, name)) is not None}


Metric = Literal["max_angle", "bounded", "linear_verdict", "jacobi_drift", "damping"]
METRICS = ("max_angle", "bounded", "linear_verdict", "jacobi_drift")
"""The default metrics; a sweep with a wheel or damper adds ``damping`` by default."""


class SweepRequest(RequestModel):
    """A Monte Carlo or grid sweep of nonlinear runs around a nominal design."""

    inertia_kg_m2: InertiaInput
    orbit: OrbitIn = Field(description="Orbit (circular).")
    initial: InitialIn = Field(default_factory=InitialIn,
                               description="Nominal initial angles and rates (zeros by default).")
    distributions: SweepDistributions = Field(
        default_factory=SweepDistributions, description="The quantities that vary and how; the rest stay nominal."
    )
    duration: DurationIn = Field(
        default_factory=lambda: DurationIn(orbits=10.0), description="Duration of every run (10 orbits by default)."
    )
    samples: int = Field(
        1001, ge=2, le=10**9, strict=True,
        description="Evenly spaced samples per run over which maxima are taken (count); at most GG_MAX_SAMPLES.",
    )
    runs: int = Field(
        1000, ge=1, le=10**12, strict=True,
        description="Random draws per grid point; the number of runs when nothing is a grid (count). The total, "
        "grid points x runs, is at most GG_MAX_SWEEP_RUNS.",
    )
    seed: int = Field(0, ge=0, le=2**63 - 1, strict=True,
                      description="Seed of the one generator all draws come from (dimensionless).")
    metrics: list[Metric] = Field(
        default_factory=lambda: list(METRICS), min_length=1, max_length=5,
        description=(
            "Metrics kept per run in the run table: max_angle (max |alpha| per axis and max rotation from LVLH), "
            "bounded (within threshold_deg), linear_verdict (and region), jacobi_drift, damping (the largest "
            "rotation over the last orbit, whether it settled below threshold_deg by the end and when, the Jacobi "
            "decrease and whether it was monotone; default when the sweep has a wheel or damper)."
        ),
    )
    wheel_momentum_n_m_s: vec3(MAX_WHEEL_N_M_S) | None = Field(
        None, description=WHEEL_DESCRIPTION + " The same in every run unless distributions vary wheel_*_n_m_s."
    )
    damper: DamperIn | None = Field(
        None, description="Optional damper, the same in every run unless distributions vary damper_coefficient_n_m_s."
    )
    disturbances: list[Disturbance] | None = Field(
        None, max_length=MAX_DISTURBANCES,
        description="Disturbance torques (as /v1/pointing-budget takes them), the same in every run; vectors in "
        "each run's body axes (principal, or the given axes with body_axes given). A scale draws the torque's "
        "factor per run; random_body noise is a sum of random-phase sinusoids matching its PSD, drawn per run "
        "(seeded by the sweep's seed and the run).",
    )
    body_axes: BodyAxes = Field(
        "principal",
        description="principal (default) or given: with given, for a tensor, the initial angles and rates (nominal "
        "and drawn), the wheel, a rate damper's coefficients and the disturbance vectors are of and in the tensor's "
        "given (structure) axes, and each run turns them into its own tensor's principal axes "
        "(docs/physics.md#structure-axes). The metrics stay those of the principal axes' libration about LVLH.",
    )
    threshold_deg: float = Field(
        10.0, gt=0, le=180, strict=True,
        description="A run is bounded if it finishes and never turns further than this from LVLH (deg).",
    )
    confidence: float = Field(0.95, gt=0, lt=1, strict=True,
                              description="Confidence level of the Clopper-Pearson intervals (dimensionless).")
    worst_runs: int = Field(10, ge=0, le=100, strict=True,
                            description="How many worst runs (largest rotation from LVLH) to list (count).")
    rtol: float | None = Field(
        None, ge=RTOL_MIN, le=RTOL_MAX, strict=True,
        description="Integrator tolerance (dimensionless); core default if null."
    )
    magnetics: MagneticsIn | None = Field(
        None, description="A permanent magnet and hysteresis rods in the Earth's field, the same in every run "
                          "(docs/magnetics.md); vectors in body axes. Adds the damping metrics by default.")
    settling: SweepSettlingIn | None = Field(
        None, description="What settled and settling_time_s measure (within threshold_deg: of the field line, or "
                          "of LVLH), and the summary's probability of settling within within_s.")

    @model_validator(mode="after")
    def _consistent(self):
        given = self.distributions.given()
        tensor = is_tensor(self.inertia_kg_m2)
        wrong = [k for k in given if k in (MOMENT_KEYS if tensor else TENSOR_KEYS)]
        if wrong:
            kind = "a 3x3 tensor" if tensor else "principal moments [Ix, Iy, Iz]"
            need = "inertia_xx_kg_m2 .. inertia_yz_kg_m2" if tensor else "inertia_x/y/z_kg_m2"
            raise ValueError(f"the nominal inertia_kg_m2 is {kind}, so distributions vary {need}; found "
                             f"{', '.join(wrong)}")
        if len(set(self.metrics)) != len(self.metrics):
            raise ValueError("metrics lists a metric twice")
        if "damper_coefficient_n_m_s" in given and self.damper is None:
            raise ValueError("distributions vary damper_coefficient_n_m_s, so the sweep needs a damper; found none")
        if self.settling is not None and self.settling.reference == "field":
            magnet = self.magnetics.magnet_a_m2 if self.magnetics is not None else [0.0]
            if not any(v != 0.0 for v in magnet):
                raise ValueError("settling with reference field measures the magnet's angle to the field: expected "
                                 "magnetics with a magnet (magnet_a_m2 not zero), found none")
        check_magnetic_distributions(self.distributions, self.magnetics)
        damped = self.gyrostat or self.magnetic
        if damped and "metrics" not in self.model_fields_set and "damping" not in self.metrics:
            self.metrics = [*self.metrics, "damping"]
        return self

    @property
    def magnetic(self) -> bool:
        """The sweep has magnetics that exert a torque, or asks when its runs settle."""
        return bool((self.magnetics is not None and self.magnetics.active()) or self.settling is not None)

    @property
    def gyrostat(self) -> bool:
        """The sweep has a wheel or a damper (given or varied): its runs carry GYROSTAT_QUANTITIES."""
        given = self.distributions.given()
        return bool(self.wheel_momentum_n_m_s is not None or self.damper is not None
                    or any(k in given for k in GYROSTAT_KEYS))

    def plan(self, settings) -> "SweepPlan":
        """The sweep in SI units, after checking the settings' limits (LimitExceededError)."""
        orbit = self.orbit.to_core()
        if self.samples > settings.max_samples:
            raise LimitExceededError(
                f"samples = {self.samples} exceeds the limit of {settings.max_samples} (GG_MAX_SAMPLES)",
                field="samples",
            )
        duration_s = self.duration.seconds_for(orbit.period_s)
        if duration_s / orbit.period_s > settings.max_orbits:
            raise LimitExceededError(
                f"the duration is {duration_s / orbit.period_s:.6g} orbits per run; the limit is "
                f"{settings.max_orbits:g} orbits (GG_MAX_ORBITS)",
                field="duration",
            )
        rate = max(abs(v) for v in self.initial.alpha_dot_rad_s)
        if rate > settings.max_rate_rad_s:
            raise LimitExceededError(
                f"|alpha_dot| = {rate:g} rad/s exceeds the limit of {settings.max_rate_rad_s:g} rad/s "
                "(GG_MAX_RATE_RAD_S)",
                field="initial.alpha_dot_rad_s",
            )
        tensor = is_tensor(self.inertia_kg_m2)
        layout = "tensor" if tensor else "moments"
        quantities = (TENSOR_QUANTITIES if tensor else QUANTITIES) + (GYROSTAT_QUANTITIES if self.gyrostat else ())
        if tensor:
            j = self.inertia_kg_m2
            nominal = dict(zip(quantities[:6], (j[0][0], j[1][1], j[2][2], j[0][1], j[0][2], j[1][2]), strict=True))
            if any(abs(j[a][b] - j[b][a]) > 1e-9 * max(abs(v) for row in j for v in row)
                   for a, b in ((0, 1), (0, 2), (1, 2))):
                raise RequestError("a swept inertia tensor must be symmetric", field="inertia_kg_m2")
        else:
            nominal = dict(zip(quantities[:3], self.inertia_kg_m2, strict=True))
        alpha = self.initial.alpha()
        for k, a in enumerate("xyz"):
            nominal[f"alpha_{a}"] = float(alpha[k])
            nominal[f"alpha_dot_{a}"] = float(self.initial.alpha_dot_rad_s[k])
        damper = None if self.damper is None else self.damper.to_core()
        if self.gyrostat:
            wheel = self.wheel_momentum_n_m_s or [0.0, 0.0, 0.0]
            for k, a in enumerate("xyz"):
                nominal[f"wheel_{a}"] = float(wheel[k])
            nominal["damper_coefficient"] = nominal_coefficient(damper)
        dists = {name: Distribution("fixed", value=float(v)) for name, v in nominal.items()}
        for key, d in self.distributions.given().items():
            scale = DEG if key.endswith("_deg") else 1.0
            name = GYROSTAT_KEYS.get(key) or key.removesuffix("_kg_m2").removesuffix("_rad_s").removesuffix(
                "_rad").removesuffix("_deg")
            dists[name] = d.to_core(nominal[name], scale)
        magnetic = magnetic_distributions(self.distributions, self.magnetics)
        quantities, dists = quantities + tuple(magnetic), dists | magnetic
        points = grid_size(dists)
        total = points * self.runs
        if total > settings.max_sweep_runs:
            grid = f"{points} grid points x {self.runs} runs = " if points > 1 else ""
            raise LimitExceededError(
                f"the sweep asks for {grid}{total} runs; the limit is {settings.max_sweep_runs} (GG_MAX_SWEEP_RUNS)",
                field="runs",
            )
        return SweepPlan(
            layout=layout, quantities=quantities, distributions=dists, runs_per_point=self.runs,
            grid_points=points, total_runs=total, seed=self.seed, orbit=orbit, duration_s=duration_s,
            samples=self.samples, threshold_rad=self.threshold_deg * DEG, rtol=self.rtol,
            max_rate_rad_s=settings.max_rate_rad_s, metrics=tuple(self.metrics), confidence=self.confidence,
            worst_runs=self.worst_runs, max_steps=max_steps_per_run(settings), gyrostat=self.gyrostat,
            damper=damper, disturbances=tuple(core_disturbances(self.disturbances or [], orbit, ensemble=True)),
            body_axes=self.body_axes, magnetics=self.magnetics, settle_target=(
                "lvlh" if self.settling is None else self.settling.reference),
            within_s=None if self.settling is None else self.settling.within_s,
        )


def max_steps_per_run(settings) -> int | None:
    """The integrator's step guard per run, as /v1/simulate sets it (twice GG_MAX_INTEGRATOR_STEPS)."""
    limit = getattr(settings, "max_integrator_steps", None)
    return None if limit is None else 2 * int(limit)


@dataclass(frozen=True)
class SweepPlan:
    """A validated sweep in SI units: what the runner needs."""

    layout: str
    quantities: tuple
    distributions: dict
    runs_per_point: int
    grid_points: int
    total_runs: int
    seed: int
    orbit: Orbit
    duration_s: float
    samples: int
    threshold_rad: float
    rtol: float | None
    max_rate_rad_s: float
    metrics: tuple
    confidence: float
    worst_runs: int
    max_steps: int | None = None
    gyrostat: bool = False
    damper: Any = None
    disturbances: tuple = ()
    body_axes: str = "principal"
    magnetics: Any = None
    """The request's MagneticsIn (app.magnetics.core_magnetics makes each run's core value), or None."""
    settle_target: str = "lvlh"
    within_s: float | None = None

    @property
    def ensemble(self) -> bool:
        """The disturbances vary per run: a scale, or a random_body torque (sinusoids seeded by the run)."""
        return is_ensemble(self.disturbances)
