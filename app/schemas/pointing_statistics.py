"""The pointing budget's statistics: a disturbance's `scale`, the `statistics` request block and its answer.

The error indices (APE, MPE, RPE, PDE), interpretations and methods are those of ECSS-E-ST-60-10C and the
ESA Pointing Error Engineering Handbook (docs/physics.md, docs/pointing.md). Windows and separations are
in seconds, requirements in degrees (converted here, once), every answer angle in radians.
"""

import math
from typing import Any, Literal

from pydantic import Field, model_validator

from core.pointing.sources import scale_distribution
from core.pointing.statistics import statistics_spec

from .base import RequestModel, ResponseModel, bounded, vec3

MAX_SCALE = 1e6
"""Largest amplitude factor a scale may give (dimensionless)."""
MAX_WINDOW_S = 1e8
MAX_INDICES = 16
MAX_MONTE_CARLO_RUNS = 100_000
"""Most ensemble members one request may ask for (count); GG_MAX_MONTE_CARLO_WORK bounds their cost."""
INDEX_NAMES = ("ape", "mpe", "rpe", "pde")


class ScaleIn(RequestModel):
    """A disturbance's amplitude factor across the ensemble (dimensionless): uniform (low, high) or normal
    (mean, std). Absent: 1 in every member."""

    kind: Literal["uniform", "normal"] = Field(description="uniform or normal (code).")
    low: float | None = Field(None, ge=-MAX_SCALE, le=MAX_SCALE, strict=True,
                              description="uniform: the lower end (dimensionless).")
    high: float | None = Field(None, ge=-MAX_SCALE, le=MAX_SCALE, strict=True,
                               description="uniform: the upper end, >= low (dimensionless).")
    mean: float | None = Field(None, ge=-MAX_SCALE, le=MAX_SCALE, strict=True,
                               description="normal: the mean (dimensionless).")
    std: float | None = Field(None, ge=0, le=MAX_SCALE, strict=True,
                              description="normal: the standard deviation, >= 0 (dimensionless).")

    @model_validator(mode="after")
    def _fields_of_kind(self):
        needs = {"uniform": ("low", "high"), "normal": ("mean", "std")}[self.kind]
        missing = [n for n in needs if getattr(self, n) is None]
        if missing:
            raise ValueError(f"a {self.kind} scale needs {' and '.join(missing)}")
        extra = [n for n in ("low", "high", "mean", "std") if n not in needs and getattr(self, n) is not None]
        if extra:
            raise ValueError(f"a {self.kind} scale takes {' and '.join(needs)}; found {', '.join(extra)}")
        if self.kind == "uniform" and not self.low <= self.high:
            raise ValueError(f"uniform needs low <= high, found low = {self.low:g} > high = {self.high:g}")
        return self

    def to_core(self) -> Any:
        """core.pointing.sources' UniformScale or NormalScale."""
        if self.kind == "uniform":
            return scale_distribution("uniform", low=self.low, high=self.high)
        return scale_distribution("normal", mean=self.mean, std=self.std)


class IndexIn(RequestModel):
    """One error index: APE (no window), MPE and RPE (window_s), PDE (window_s and separation_s)."""

    index: Literal["ape", "mpe", "rpe", "pde"] = Field(description="ape, mpe, rpe or pde (code).")
    window_s: float | None = Field(None, gt=0, le=MAX_WINDOW_S, strict=True,
                                   description="mpe, rpe, pde: the averaging window Delta t, centred on t (s).")
    separation_s: float | None = Field(None, gt=0, le=MAX_WINDOW_S, strict=True,
                                       description="pde: the separation Delta t_s of the two windows (s).")

    @model_validator(mode="after")
    def _window(self):
        if self.index == "ape" and (self.window_s is not None or self.separation_s is not None):
            raise ValueError("ape is the error itself: it takes no window_s or separation_s")
        if self.index != "ape" and self.window_s is None:
            raise ValueError(f"{self.index} is over a window: give window_s (s)")
        if self.index != "pde" and self.separation_s is not None:
            raise ValueError(f"separation_s goes with pde; {self.index} takes window_s only")
        if self.index == "pde" and self.separation_s is None:
            raise ValueError("pde compares two windows: give separation_s (s)")
        return self


class MonteCarloIn(RequestModel):
    """Draw ensemble members and integrate them in time; report each index's empirical quantile beside the
    analytic one."""

    runs: int = Field(ge=2, le=MAX_MONTE_CARLO_RUNS, strict=True,
                      description=f"Ensemble members (count), 2 to {MAX_MONTE_CARLO_RUNS}; the estimated work is at "
                                  "most GG_MAX_MONTE_CARLO_WORK.")
    seed: int = Field(0, ge=0, le=2**63 - 1, strict=True,
                      description="Seed of the one generator every draw comes from (dimensionless).")
    model: Literal["linear", "nonlinear"] = Field(
        "linear", description="linear: the budget's linear model, noise discretised exactly; nonlinear: the compiled "
        "simulator, noise as a sum of random-phase sinusoids matching its PSD (code).")
    confidence: float = Field(0.95, gt=0, lt=1, strict=True,
                              description="Confidence level of the order-statistics intervals (dimensionless).")


class StatisticsIn(RequestModel):
    """The budget the ECSS way: error indices at a probability under a statistical interpretation."""

    indices: list[IndexIn] = Field(min_length=1, max_length=MAX_INDICES,
                                   description=f"The error indices to evaluate (1 to {MAX_INDICES}).")
    probability: float = Field(0.9973, gt=0, lt=1, strict=True,
                               description="The probability level P of every index (dimensionless); 0.9973 is "
                                           "'3 sigma'.")
    interpretation: Literal["mixed", "temporal", "ensemble"] = Field(
        "mixed", description="mixed: pooled over time and ensemble; temporal: the worst ensemble member, the "
        "fraction P of the time; ensemble: the worst instant, the fraction P of the ensemble (code). Temporal "
        "needs bounded scales (uniform).")
    method: Literal["advanced", "simplified"] = Field(
        "advanced", description="advanced: the quantile of the actual distribution; simplified: the ECSS "
        "summation |sum of means| + n_P sqrt(sum of variances) (code).")
    line_of_sight: vec3(1e6) | None = Field(
        None, description="A direction in body axes (normalised here): its small-angle error |e x u| is reported "
                          "with the same statistics (dimensionless).")
    requirements_deg: dict[str, vec3(360.0)] | None = Field(
        None, max_length=len(INDEX_NAMES), description="Per index name (ape, mpe, rpe, pde: every index of that "
        "name), the requirement per body axis x, y, z (deg); the answer says compliant and the margin.")
    line_of_sight_requirements_deg: dict[str, bounded(360.0)] | None = Field(
        None, max_length=len(INDEX_NAMES), description="Per index name, the requirement on the line of sight's "
        "error (deg); needs line_of_sight.")
    monte_carlo: MonteCarloIn | None = Field(None, description="Also a Monte Carlo of the ensemble; null: none.")

    @model_validator(mode="after")
    def _consistent(self):
        if self.line_of_sight is not None and not math.fsum(v * v for v in self.line_of_sight) > 0.0:
            raise ValueError("line_of_sight must be a non-zero direction, found [0, 0, 0]")
        asked = {ix.index for ix in self.indices}
        if self.line_of_sight_requirements_deg and self.line_of_sight is None:
            raise ValueError("line_of_sight_requirements_deg needs line_of_sight, found none")
        if any(not 0 <= v <= 360 for v in (self.line_of_sight_requirements_deg or {}).values()):
            raise ValueError("line_of_sight_requirements_deg must be from 0 to 360 deg")
        missing = sorted((set(self.requirements_deg or {}) | set(self.line_of_sight_requirements_deg or {})) - asked)
        if missing:
            raise ValueError(f"the requirements name {', '.join(missing)}, which indices does not ask for")
        if self.requirements_deg and any(v < 0 for r in self.requirements_deg.values() for v in r):
            raise ValueError("requirements_deg must be >= 0 on every axis")
        return self

    def to_core(self) -> Any:
        """core.pointing.statistics.StatisticsSpec in SI units (deg -> rad, the line of sight normalised)."""
        u = self.line_of_sight
        if u is not None:
            size = math.sqrt(math.fsum(v * v for v in u))
            u = [v / size for v in u]
        rad = {k: [math.radians(v) for v in r] for k, r in (self.requirements_deg or {}).items()}
        los = {k: math.radians(v) for k, v in (self.line_of_sight_requirements_deg or {}).items()}
        return statistics_spec([(ix.index, ix.window_s, ix.separation_s) for ix in self.indices], self.probability,
                               self.interpretation, self.method, u, rad or None, los or None)


# --- answer ------------------------------------------------------------------------------------

Vec = list[float | None]


class SourceStatisticsOut(ResponseModel):
    """One source's index through the filter: its mean and standard deviation per axis."""

    name: str = Field(description="The source's name.")
    mean_rad: Vec = Field(description="Mean of the index per axis over the interpretation's population (rad).")
    std_rad: Vec = Field(description="Standard deviation of the index per axis (rad).")


class MonteCarloIndexOut(ResponseModel):
    """The index's empirical quantile at the probability, with its order-statistics interval."""

    quantile_rad: list[float] = Field(description="Empirical quantile of |index| per axis (rad).")
    lower_rad: Vec | None = Field(description="Lower end of the interval per axis (rad); null where the runs are "
                                              "too few, and for temporal (see method).")
    upper_rad: Vec | None = Field(description="Upper end of the interval per axis (rad); null as lower_rad.")
    line_of_sight_rad: float | None = Field(description="Empirical quantile of the line of sight's error (rad).")
    line_of_sight_lower_rad: float | None = Field(description="Its interval's lower end (rad).")
    line_of_sight_upper_rad: float | None = Field(description="Its interval's upper end (rad).")


class IndexOut(ResponseModel):
    """One error index at the probability, under the interpretation."""

    index: str = Field(description="ape, mpe, rpe or pde.")
    window_s: float | None = Field(description="The window (s); null for ape.")
    separation_s: float | None = Field(description="The separation (s); null except for pde.")
    total_rad: Vec = Field(description="The index's value at the probability per axis x, y, z (rad); null if "
                                       "unbounded.")
    line_of_sight_rad: float | None = Field(description="The line of sight's error at the probability (rad); null "
                                                        "without line_of_sight.")
    sources: list[SourceStatisticsOut] = Field(description="Each source's mean and standard deviation.")
    bounded: bool = Field(description="False where a source's variance or amplitude is infinite: no number then.")
    reason: str | None = Field(description="Why unbounded; null when bounded.")
    source: str | None = Field(description="The unbounded source; null when bounded.")
    mode: str | None = Field(description="The mode it forces without bound; null when bounded.")
    requirement_rad: Vec | None = Field(description="The requirement per axis (rad); null if none.")
    compliant: bool | None = Field(description="Every axis within its requirement (false when unbounded); null "
                                               "without one.")
    margin_rad: Vec | None = Field(description="Requirement minus value per axis (rad); negative: violated.")
    line_of_sight_requirement_rad: float | None = Field(description="The line of sight's requirement (rad).")
    line_of_sight_compliant: bool | None = Field(description="The line of sight within its requirement.")
    line_of_sight_margin_rad: float | None = Field(description="Its requirement minus its value (rad).")
    monte_carlo: MonteCarloIndexOut | None = Field(description="The Monte Carlo's estimate; null unless asked.")


class MonteCarloOut(ResponseModel):
    """How the Monte Carlo ran."""

    runs: int = Field(description="Ensemble members (count).")
    seed: int = Field(description="The generator's seed (dimensionless).")
    model: str = Field(description="linear or nonlinear.")
    confidence: float = Field(description="Confidence level of the intervals (dimensionless).")
    step_s: float | None = Field(description="Sample step of every member's history (s).")
    duration_s: float | None = Field(description="Length of every member's history (s).")
    failed_runs: int = Field(description="Members whose integration stopped (left out) (count).")
    bounded: bool = Field(description="False where a noise source forces an undamped mode: no numbers.")
    reason: str | None = Field(description="Why there is no number; null when bounded.")
    method: str = Field(description="How the members were drawn, integrated and reduced.")


class StatisticsOut(ResponseModel):
    """The indices at the probability, per source and in total, and the Monte Carlo beside them."""

    probability: float = Field(description="P (dimensionless).")
    interpretation: str = Field(description="mixed, temporal or ensemble.")
    method: str = Field(description="advanced or simplified.")
    line_of_sight: list[float] | None = Field(
        description="The unit direction used, body axes (dimensionless); null if none.")
    bounded: bool = Field(description="False where a variance or an amplitude is infinite (white noise on an "
                                      "undamped mode, a resonance): no number is given then.")
    reason: str | None = Field(description="Why unbounded; null when bounded.")
    source: str | None = Field(description="The unbounded source's name; null when bounded.")
    mode: str | None = Field(description="The mode it forces without bound; null when bounded.")
    indices: list[IndexOut] = Field(description="One entry per requested index, in the request's order.")
    monte_carlo: MonteCarloOut | None = Field(description="The Monte Carlo's run; null unless asked.")
    notes: list[str] = Field(description="What the computation assumed.")


def _vec(v) -> Vec | None:
    return None if v is None else [None if x is None or not math.isfinite(x) else float(x) for x in v]


def _num(x) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def monte_carlo_index_out(m) -> MonteCarloIndexOut:
    return MonteCarloIndexOut(quantile_rad=[float(x) for x in m.quantile_rad], lower_rad=_vec(m.lower_rad),
                              upper_rad=_vec(m.upper_rad), line_of_sight_rad=_num(m.line_of_sight_rad),
                              line_of_sight_lower_rad=_num(m.line_of_sight_lower_rad),
                              line_of_sight_upper_rad=_num(m.line_of_sight_upper_rad))


def statistics_out(stats, mc=None) -> StatisticsOut:
    """The answer of core.pointing.statistics.PointingStatistics and a core.pointing.monte_carlo.MonteCarloResult."""
    mc_indices = list(mc.indices) if mc is not None and mc.bounded else []
    indices = []
    for i, ix in enumerate(stats.indices):
        indices.append(IndexOut(
            index=ix.index, window_s=ix.window_s, separation_s=ix.separation_s, total_rad=_vec(ix.total_rad) or
            [None, None, None], line_of_sight_rad=_num(ix.line_of_sight_rad),
            sources=[SourceStatisticsOut(name=s.name, mean_rad=_vec(s.mean_rad) or [None, None, None],
                                         std_rad=_vec(s.std_rad) or [None, None, None]) for s in ix.sources],
            bounded=ix.bounded, reason=ix.reason, source=ix.source, mode=ix.mode,
            requirement_rad=_vec(ix.requirement_rad), compliant=ix.compliant, margin_rad=_vec(ix.margin_rad),
            line_of_sight_requirement_rad=_num(ix.line_of_sight_requirement_rad),
            line_of_sight_compliant=ix.line_of_sight_compliant,
            line_of_sight_margin_rad=_num(ix.line_of_sight_margin_rad),
            monte_carlo=monte_carlo_index_out(mc_indices[i]) if i < len(mc_indices) else None))
    bad = next((ix for ix in stats.indices if not ix.bounded), None)
    mc_out = None if mc is None else MonteCarloOut(
        runs=mc.runs, seed=mc.seed, model=mc.model, confidence=mc.confidence, step_s=_num(mc.step_s),
        duration_s=_num(mc.duration_s), failed_runs=mc.failed_runs, bounded=mc.bounded, reason=mc.reason,
        method=mc.method)
    return StatisticsOut(
        probability=stats.probability, interpretation=stats.interpretation, method=stats.method,
        line_of_sight=None if stats.line_of_sight is None else [float(x) for x in stats.line_of_sight],
        bounded=bad is None, reason=None if bad is None else bad.reason, source=None if bad is None else bad.source,
        mode=None if bad is None else bad.mode, indices=indices, monte_carlo=mc_out, notes=list(stats.notes))
