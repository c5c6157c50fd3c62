"""/v1/eccentric/*: the periodic pitch libration of an eccentric orbit and the Kz-e stability chart."""

from typing import Literal

from pydantic import Field, model_validator

from core.eccentric.pitch import MULTIPLIER_TOL

from ..errors import LimitExceededError
from .base import RequestModel, ResponseModel
from .inertia import InertiaInput, InertiaOut
from .orbit import OrbitIn, OrbitOut
from .picture import height_field, width_field
from .results import Conventions, KParameters
from .stability_map import NUM_DESCRIPTION, KRange, check_range_ends

BRANCH_DESCRIPTION = (
    "Which periodic solution is returned: the odd libration (alpha_z = 0 at perigee) continued in eccentricity from "
    "the nominal attitude of the circular orbit at the same Kz. Past a fold of that branch, or at the resonance "
    "3 Kz = 1, found is false even if other periodic motions exist (POST /v1/eccentric/pitch-libration lists every odd "
    "libration in periodic_solutions)."
)
STABLE_DESCRIPTION = f"All multipliers on the unit circle: | |lambda| - 1 | <= {MULTIPLIER_TOL:g}, none outside."


class EccentricPitchRequest(RequestModel):
    """A design (inertia_kg_m2) or kz alone (planar problem), on an orbit of the given eccentricity."""

    inertia_kg_m2: InertiaInput = Field(
        None, description="The body's inertia (kg m^2), as /v1/stability takes it; give it or kz, not both."
    )
    kz: float | None = Field(
        None, ge=-1.0, le=1.0, strict=True,
        description="Instead of inertia_kg_m2: Kz = (Iy - Ix) / Iz (dimensionless) for the planar problem.",
    )
    orbit: OrbitIn = Field(
        description="The orbit: eccentricity with perigee_altitude_km (as /v1/simulate takes it), or a circular orbit."
    )
    three_axis: bool = Field(
        False, description="Also the six multipliers of the linearised roll-yaw-pitch motion (needs inertia_kg_m2)."
    )
    samples: int = Field(
        361, ge=2, le=100_001, strict=True,
        description="Samples of the periodic solution over one orbit, nu = 0 to 2 pi inclusive (count).",
    )

    @model_validator(mode="after")
    def _design_or_kz(self):
        if (self.inertia_kg_m2 is None) == (self.kz is None):
            raise ValueError("give inertia_kg_m2 or kz, exactly one of them")
        if self.three_axis and self.inertia_kg_m2 is None:
            raise ValueError("three_axis needs inertia_kg_m2 (roll-yaw depends on Kx and Ky, not only on kz)")
        return self

    def check_limits(self, settings) -> None:
        if self.samples > settings.max_samples:
            raise LimitExceededError(
                f"samples = {self.samples} exceeds the limit of {settings.max_samples} (GG_MAX_SAMPLES)",
                field="samples",
            )


PITCH_EXAMPLES = {
    "design": {
        "summary": "Lagrange design on a 500 km x e = 0.05 orbit, three-axis",
        "value": {"inertia_kg_m2": [100.0, 300.0, 350.0],
                  "orbit": {"eccentricity": 0.05, "perigee_altitude_km": 500.0}, "three_axis": True},
    },
    "planar": {
        "summary": "Planar problem, Kz = 0.9, e = 0.1",
        "value": {"kz": 0.9, "orbit": {"eccentricity": 0.1, "perigee_altitude_km": 500.0}, "samples": 181},
    },
}


class Multiplier(ResponseModel):
    """A Floquet multiplier over one orbit (dimensionless)."""

    re: float = Field(description="Real part (dimensionless).")
    im: float = Field(description="Imaginary part (dimensionless).")


class PitchSeries(ResponseModel):
    """The periodic solution over one orbit, from perigee; equal-length columns."""

    true_anomaly_rad: list[float] = Field(description="True anomaly nu from perigee (rad).")
    time_s: list[float] = Field(description="Time since perigee passage (s).")
    alpha_z_rad: list[float] = Field(description="Pitch angle alpha_z relative to LVLH (rad).")
    alpha_z_prime: list[float] = Field(description="d alpha_z / d nu (rad/rad).")
    alpha_dot_z_rad_s: list[float] = Field(description="d alpha_z / dt (rad/s).")


class ThreeAxisOut(ResponseModel):
    kx: float = Field(description="Kx (dimensionless).")
    ky: float = Field(description="Ky (dimensionless).")
    floquet_multipliers: list[Multiplier] = Field(
        description="The six multipliers of the linearised roll-yaw-pitch motion: roll-yaw four, then pitch two."
    )
    roll_yaw_multipliers: list[Multiplier] = Field(description="The four roll-yaw multipliers.")
    stable_roll_yaw: bool = Field(description=STABLE_DESCRIPTION)
    stable: bool = Field(description="Pitch and roll-yaw both stable.")
    loses_stability: Literal["pitch", "roll_yaw", "both"] | None = Field(
        description="Which motion has a multiplier off the unit circle; null when stable."
    )


class PeriodicSolutionOut(ResponseModel):
    """One odd 2 pi-periodic pitch libration at the design's Kz and e (alpha_z = 0 at perigee)."""

    alpha_z_prime0: float = Field(description="d alpha_z / d nu at perigee (rad/rad); alpha_z(0) = 0.")
    alpha_dot_z0_rad_s: float = Field(description="d alpha_z / dt at perigee (rad/s): the initial rate to simulate it.")
    amplitude_rad: float = Field(description="Largest |alpha_z| over the orbit (rad), below pi / 2.")
    periodicity_error_rad: float = Field(
        description="max(|alpha(2 pi)|, |alpha'(2 pi) - alpha'(0)|) of one orbit from the initial state (rad)."
    )
    floquet_multipliers: list[Multiplier] = Field(
        description="The two multipliers of the linearised pitch motion about it over one orbit (dimensionless)."
    )
    stable: bool = Field(description="Pitch (planar): " + STABLE_DESCRIPTION)
    pitch_neutral: bool = Field(
        description="A double multiplier at +1 or -1 (| |tr M| - 2 | <= 1e-9): a stability boundary, where the "
        "linearised pitch motion is neutral; stable is then not a verdict."
    )
    continued_from_circular: bool = Field(
        description="Whether this is the branch continued from the circular orbit (the solution of found, "
        "alpha_z_prime0 and the other top-level fields)."
    )


class PeriodicSearchOut(ResponseModel):
    """How periodic_solutions was searched: a scan of alpha_z'(0) then Brent on alpha_z(pi) = 0."""

    alpha_z_prime0_range: list[float] = Field(
        description="The scanned interval of d alpha_z / d nu at perigee (rad/rad): it holds every odd periodic "
        "solution (a bound from the angular momentum, docs/eccentric.md)."
    )
    scan_points: int = Field(description="Evenly spaced points of the scan (count).")
    half_orbit_integrations: int = Field(description="Integrations from perigee to apogee it took (count).")
    rotations_count: int = Field(
        description="Odd periodic motions found that reach |alpha_z| >= pi / 2, not listed: not librations about "
        "the nominal attitude (count)."
    )


class EccentricPitchResponse(ResponseModel):
    conventions: Conventions = Field(description="Conventions used.")
    inertia: InertiaOut | None = Field(description="The inertia used; null for kz alone.")
    k: KParameters | None = Field(description="K parameters of the design; null for kz alone.")
    kz: float = Field(description="Kz (dimensionless).")
    orbit: OrbitOut = Field(description="Orbit used.")
    branch: str = Field(description=BRANCH_DESCRIPTION)
    found: bool = Field(
        description="Whether the branch continued from the circular orbit reaches this eccentricity; false does not "
        "mean no periodic libration: see periodic_solutions and summary."
    )
    alpha_z_prime0: float | None = Field(description="d alpha_z / d nu at perigee (rad/rad); alpha_z(0) = 0.")
    alpha_dot_z0_rad_s: float | None = Field(
        description="d alpha_z / dt at perigee (rad/s): the initial rate to simulate it."
    )
    amplitude_rad: float | None = Field(description="Largest |alpha_z| over the orbit (rad).")
    periodicity_error_rad: float | None = Field(
        description="max(|alpha(2 pi)|, |alpha'(2 pi) - alpha'(0)|) of one orbit from the initial state (rad)."
    )
    floquet_multipliers: list[Multiplier] | None = Field(
        description="The two multipliers of the linearised pitch motion about the solution (dimensionless)."
    )
    multiplier_tol: float = Field(description="Tolerance of 'on the unit circle' (dimensionless).")
    stable: bool | None = Field(description="Pitch: " + STABLE_DESCRIPTION + " With three_axis, roll-yaw too.")
    pitch_neutral: bool | None = Field(
        description="A double pitch multiplier at +1 or -1 (| |tr M| - 2 | <= 1e-9): a stability boundary (Kz = 0, "
        "a tongue's edge), where the linearised pitch motion is neutral; stable is then not a verdict."
    )
    three_axis: ThreeAxisOut | None = Field(description="The three-axis analysis; null unless three_axis was asked.")
    units: dict[str, str] = Field(description="Unit of each series column.")
    series: PitchSeries | None = Field(description="The solution over one orbit; null when not found.")
    periodic_solutions: list[PeriodicSolutionOut] = Field(
        description="Every odd periodic libration (|alpha_z| < pi / 2) at this Kz and e, by increasing alpha_z_prime0, "
        "the continued branch among them when found is true. Planar pitch verdicts."
    )
    periodic_search: PeriodicSearchOut = Field(description="The search behind periodic_solutions.")
    summary: str = Field(
        description="periodic_solutions in plain words: how many, each one's verdict and amplitude (deg), and "
        "whether the branch continued from the circular orbit reaches this eccentricity."
    )


class ERange(RequestModel):
    """Evenly spaced eccentricities in [0, 1)."""

    min: float = Field(0.0, ge=0.0, lt=1.0, strict=True, description="First value (dimensionless), >= 0.")
    max: float = Field(0.5, ge=0.0, le=0.99, strict=True, description="Last value (dimensionless), <= 0.99.")
    num: int = Field(26, ge=1, le=10_001, strict=True, description=NUM_DESCRIPTION)

    @model_validator(mode="after")
    def _ordered(self):
        check_range_ends(self.min, self.max, self.num)
        return self


class ThreeAxisIn(RequestModel):
    """The three-axis chart: one inertia ratio shared by every column; the other follows from Kz."""

    kx: float | None = Field(None, ge=-1.0, le=1.0, strict=True, description="Shared Kx (dimensionless).")
    ky: float | None = Field(None, ge=-1.0, le=1.0, strict=True, description="Shared Ky (dimensionless).")

    @model_validator(mode="after")
    def _one(self):
        if (self.kx is None) == (self.ky is None):
            raise ValueError("give kx or ky, exactly one of them")
        return self


class ChartDesign(RequestModel):
    """A design to mark on the chart: its Kz (kz, or inertia_kg_m2) and its e (eccentricity, or orbit)."""

    kz: float | None = Field(None, ge=-1.0, le=1.0, strict=True, description="Kz = (Iy - Ix) / Iz (dimensionless).")
    inertia_kg_m2: InertiaInput = Field(
        None, description="Instead of kz: the body's inertia (kg m^2), as /v1/stability takes it."
    )
    eccentricity: float | None = Field(None, ge=0.0, lt=1.0, strict=True, description="e (dimensionless).")
    orbit: OrbitIn | None = Field(None, description="Instead of eccentricity: the orbit (its eccentricity is used).")
    label: str = Field("design", min_length=1, max_length=40, description="Text beside the marker.")

    @model_validator(mode="after")
    def _one_each(self):
        if (self.kz is None) == (self.inertia_kg_m2 is None):
            raise ValueError("design: give kz or inertia_kg_m2, exactly one of them")
        if (self.eccentricity is None) == (self.orbit is None):
            raise ValueError("design: give eccentricity or orbit, exactly one of them")
        return self


class StabilityChartRequest(RequestModel):
    """A grid in Kz x eccentricity, axes as /v1/stability-map gives them."""

    kz: KRange | None = Field(
        None, description="Kz values, the columns (dimensionless), within [-1, 1]. Absent: 41 columns tiling (0, 1] "
        "(the pitch-stable part), finer about the tongue at Kz = 1/12, the resonance 3 Kz = 1 and the tongue from "
        "Kz = 0.75 (docs/eccentric.md)."
    )
    eccentricity: ERange | None = Field(
        None, description="Eccentricities, the rows (dimensionless). Absent: 26 rows from 0 to 0.5."
    )
    design: ChartDesign | None = Field(None, description="A design to mark on the picture (and echo in the JSON).")
    tongue_edges: bool | None = Field(
        None, description="Draw the stability edges |tr M| = 2 of the pitch monodromy as curves interpolated between "
        "grid points (sharper than the cells). Absent: drawn when kz is absent (the default grid)."
    )
    three_axis: ThreeAxisIn | None = Field(
        None, description="Also the roll-yaw stability, with this shared Kx or Ky; null for the planar chart."
    )
    format: Literal["json", "svg", "png"] | None = Field(
        None, description="json (the grid as columns), svg (image/svg+xml) or png (image/png). When absent, the "
        "Accept header decides among application/json, image/svg+xml and image/png; JSON by default.",
    )
    width_px: int = width_field(700)
    height_px: int = height_field(560)


CHART_EXAMPLES = {
    "planar": {
        "summary": "Planar chart, Kz in [0, 1] x e in [0, 0.5]",
        "value": {"kz": {"min": 0.0, "max": 1.0, "num": 41}, "eccentricity": {"min": 0.0, "max": 0.5, "num": 26}},
    },
    "three_axis": {
        "summary": "Three-axis chart with Kx = 0.6, as an SVG picture",
        "value": {"kz": {"min": 0.05, "max": 0.95, "num": 19}, "eccentricity": {"min": 0.0, "max": 0.3, "num": 13},
                  "three_axis": {"kx": 0.6}, "format": "svg"},
    },
}

Grid = list[list[float | None]]
BoolGrid = list[list[bool]]


class ChartGridOut(ResponseModel):
    """2-D arrays indexed [eccentricity index][kz index]."""

    kz: list[float] = Field(description="Kz values, the columns (dimensionless).")
    eccentricity: list[float] = Field(description="Eccentricities, the rows (dimensionless).")
    found: BoolGrid = Field(description="Whether the branch from the circular orbit reaches the point.")
    amplitude_rad: Grid = Field(description="Largest |alpha_z| (rad); null where not found.")
    alpha_z_prime0: Grid = Field(description="d alpha_z / d nu at perigee (rad/rad); null where not found.")
    stable_pitch: BoolGrid = Field(description="Pitch multipliers on the unit circle (false where not found).")
    max_multiplier_pitch: Grid = Field(description="Largest |pitch multiplier| (dimensionless); null where not found.")
    stable_roll_yaw: BoolGrid | None = Field(description="Roll-yaw multipliers on the unit circle; three-axis only.")
    max_multiplier_roll_yaw: Grid | None = Field(
        description="Largest |roll-yaw multiplier| (dimensionless); three-axis only."
    )
    kx: list[float] | None = Field(description="Kx per column (dimensionless); three-axis only.")
    ky: list[float] | None = Field(description="Ky per column (dimensionless); three-axis only.")


class ChartDesignOut(ResponseModel):
    kz: float = Field(description="The design's Kz (dimensionless).")
    eccentricity: float = Field(description="The design's e (dimensionless).")
    label: str = Field(description="Text beside the marker.")
    inside: bool = Field(description="Whether the design lies within the chart's Kz and e ranges.")


class StabilityChartResponse(ResponseModel):
    branch: str = Field(description=BRANCH_DESCRIPTION)
    multiplier_tol: float = Field(description="Tolerance of 'on the unit circle' (dimensionless).")
    points_count: int = Field(description="Number of grid points (count).")
    integrator_steps: int = Field(description="Integrator steps taken (count).")
    resonances: dict[str, float] = Field(
        description="Kz of the resonance lines: sqrt(3 Kz) = 1/2 (tongue), 1 (3 Kz = 1), 3/2 (tongue) (dimensionless)."
    )
    grid: ChartGridOut = Field(description="The chart.")
    design: ChartDesignOut | None = Field(None, description="The marked design; absent when none was given.")


LINEAR_MODEL_EXAMPLES = {
    "lagrange_e005": {
        "summary": "Lagrange design on a 500 km perigee, e = 0.05 orbit",
        "value": {"inertia_kg_m2": [100.0, 300.0, 350.0],
                  "orbit": {"eccentricity": 0.05, "perigee_altitude_km": 500.0}},
    },
}


class EccentricLinearModelOut(ResponseModel):
    """/v1/linear-model on an eccentric orbit: the linearised motion about the periodic pitch libration."""

    conventions: Conventions = Field(description="Conventions used.")
    model: Literal["eccentric_periodic_pitch"] = Field(description="The linear model used.")
    inertia: InertiaOut = Field(description="Principal moments and body axes used.")
    orbit: OrbitOut = Field(description="Orbit used.")
    k: KParameters = Field(description="K parameters (dimensionless).")
    branch: str = Field(description=BRANCH_DESCRIPTION)
    state_names: list[str] = Field(description="State x = [u, v, d, u', v', d']: roll/yaw rotation about body x, y, "
                                   "pitch deviation d, and their derivatives in true anomaly.")
    state_units: list[str] = Field(description="Unit of each state component (rad, rad/rad).")
    state_equation: str = Field(description="The equation the state matrices belong to (' = d/dnu).")
    true_anomaly_rad: list[float] = Field(description="True anomalies where A(nu) is sampled (rad).")
    reference_alpha_z_rad: list[float] = Field(description="The periodic pitch solution there (rad).")
    state_matrices: list[list[list[float]]] = Field(description="A(nu) at each sample, 6x6 row-major (1/rad).")
    monodromy: list[list[float]] = Field(description="State-transition matrix over one orbit (dimensionless).")
    floquet_multipliers: list[Multiplier] = Field(description="Eigenvalues of the monodromy (dimensionless).")
    stable: bool = Field(description=STABLE_DESCRIPTION)
