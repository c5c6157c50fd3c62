"""/v1/batch/stability's request and response formats, for OpenAPI and for validating the small parts.

The body itself is read in bulk by app.batch_table (no pydantic model per row); these models
document the format and validate the orbit parts.
"""

from pydantic import Field

from .base import RequestModel, ResponseModel
from .orbit import CIRCULAR_SIZES, OrbitIn, OrbitOut, upper_bound
from .results import Conventions

INCLUDE = ("mode_verdicts", "growth_rates", "conditions", "mean_motion", "inertia")
"""Optional column groups (the default columns are always present)."""

ORBIT_QUERY = CIRCULAR_SIZES + ("mu_km3_s2", "body_radius_km")
"""Query parameters of a CSV body: the orbit of every row, or the central body of per-row orbits."""


# --- the format, for OpenAPI --------------------------------------------------------------------


class BatchOrbitsIn(RequestModel):
    """One circular orbit per row: exactly one size array, as long as inertia_kg_m2."""

    altitude_km: list[float] | None = Field(None, description="Altitude of each row's circular orbit (km).")
    radius_km: list[float] | None = Field(None, description="Orbit radius of each row (km).")
    period_s: list[float] | None = Field(None, description="Orbital period of each row (s).")
    mean_motion_rad_s: list[float] | None = Field(None, description="Mean motion of each row (rad/s).")
    mu_km3_s2: float = Field(
        OrbitIn.model_fields["mu_km3_s2"].default, gt=0, le=upper_bound("mu_km3_s2"), strict=True,
        description="Gravitational parameter of the central body, all rows (km^3/s^2); Earth by default.",
    )
    body_radius_km: float = Field(
        OrbitIn.model_fields["body_radius_km"].default, ge=0, le=upper_bound("body_radius_km"), strict=True,
        description="Radius of the central body, all rows (km); Earth by default.",
    )


class BatchStabilityRequest(RequestModel):
    """Many designs: principal moments per row, one orbit for all rows (orbit) or one per row (orbits)."""

    inertia_kg_m2: list[list[float]] = Field(
        description="Principal moments [Ix, Iy, Iz] of each design (kg m^2); at most GG_MAX_BATCH_ROWS rows (count)."
    )
    orbit: OrbitIn | None = Field(None, description="One circular orbit for every row.")
    orbits: BatchOrbitsIn | None = Field(None, description="Instead of orbit: one circular orbit per row.")
    wheel_hz_n_m_s: float | list[float] | None = Field(
        None,
        description=(
            "A pitch wheel hz about the body z axis (N m s): one number for every row, or an array with one per row "
            "(CSV: an optional last column wheel_hz_n_m_s). A row with hz != 0 gets the gyrostat's verdicts, "
            "conditions and roll-yaw frequencies (h_hat = hz / (n Iz), as /v1/stability), region_id 9 and no "
            "stability_margin / nearest_boundary (the rigid body's boundaries do not apply)."
        ),
    )
    include: list[str] = Field(
        default_factory=list,
        description=(
            "Optional column groups: mode_verdicts (pitch_verdict, roll_yaw_verdict), growth_rates (three "
            "*_growth_rate_1_s), conditions (the four condition values), mean_motion (mean_motion_rad_s), "
            "inertia (ix_kg_m2, iy_kg_m2, iz_kg_m2)."
        ),
    )


BATCH_EXAMPLES = {
    "three": {
        "summary": "Three designs on one 500 km orbit; the third violates the triangle inequality",
        "value": {
            "inertia_kg_m2": [[100.0, 200.0, 250.0], [100.0, 190.0, 95.0], [50.0, 100.0, 200.0]],
            "orbit": {"altitude_km": 500.0},
        },
    },
    "per_row_orbits": {
        "summary": "One orbit per row, with mode verdicts and conditions",
        "value": {
            "inertia_kg_m2": [[100.0, 200.0, 250.0], [100.0, 200.0, 250.0]],
            "orbits": {"altitude_km": [500.0, 36000.0]},
            "include": ["mode_verdicts", "conditions"],
        },
    },
    "pitch_wheel": {
        "summary": "A roll-yaw unstable design without and with a pitch wheel (one hz per row)",
        "value": {
            "inertia_kg_m2": [[250.0, 100.0, 200.0], [250.0, 100.0, 200.0]],
            "orbit": {"altitude_km": 500.0},
            "wheel_hz_n_m_s": [0.0, 11.0],
            "include": ["mode_verdicts"],
        },
    },
}

CSV_REQUEST_EXAMPLE = "Ix,Iy,Iz,altitude_km\n100,200,250,500\n100,190,95,500\n50,100,200,500\n"
CSV_RESPONSE_EXAMPLE = (
    "kx,ky,kz,pitch_frequency_rad_s,roll_yaw_fast_frequency_rad_s,roll_yaw_slow_frequency_rad_s,stability_margin,"
    "region_id,verdict,nearest_boundary,error\n"
    "0.5,0.75,0.4,0.0012124205196619108,0.0019639083692514834,0.0007639232334487397,0.17677669529663687,1,stable,"
    "kz_zero,\n"
    "-0.95,-0.02631578947368421,0.9473684210526315,0.00186587581019543,0.0010051720700871925,0.00038537620637418217,"
    "0.02607551977936344,2,stable,stability_curve,\n"
    ",,,,,,,,,,\"inertia_kg_m2[2] violates the triangle inequality: Ix + Iy = 150 < Iz = 200\"\n"
)

Column = list[float | None]
Labels = list[str | None]


class BatchColumns(ResponseModel):
    """Equal-length columns, one entry per row; null on an error row (and where the description says)."""

    kx: Column = Field(description="Kx = (Iz - Iy) / Ix (dimensionless).")
    ky: Column = Field(description="Ky = (Iz - Ix) / Iy (dimensionless).")
    kz: Column = Field(description="Kz = (Iy - Ix) / Iz (dimensionless).")
    ix_kg_m2: Column | None = Field(None, description="Ix as given (kg m^2); include inertia.")
    iy_kg_m2: Column | None = Field(None, description="Iy as given (kg m^2); include inertia.")
    iz_kg_m2: Column | None = Field(None, description="Iz as given (kg m^2); include inertia.")
    mean_motion_rad_s: Column | None = Field(
        None, description="Mean motion n of the row's orbit (rad/s); include mean_motion.")
    pitch_frequency_rad_s: Column = Field(
        description="Pitch frequency |Im lambda| (rad/s), 0 if it does not oscillate (as /v1/stability's modes)."
    )
    roll_yaw_fast_frequency_rad_s: Column = Field(description="Fast roll-yaw frequency (rad/s), 0 if none.")
    roll_yaw_slow_frequency_rad_s: Column = Field(description="Slow roll-yaw frequency (rad/s), 0 if none.")
    pitch_growth_rate_1_s: Column | None = Field(
        None, description="Pitch divergence rate |Re lambda| (1/s); include growth_rates.")
    roll_yaw_fast_growth_rate_1_s: Column | None = Field(None, description="Fast roll-yaw divergence rate (1/s).")
    roll_yaw_slow_growth_rate_1_s: Column | None = Field(None, description="Slow roll-yaw divergence rate (1/s).")
    stability_margin: Column = Field(
        description=(
            "Signed distance in the Kx-Ky plane to the nearest stability boundary (dimensionless): + for a stable "
            "design, - for an unstable one, 0 on a boundary."
        )
    )
    condition_pitch: Column | None = Field(None, description="Kz (dimensionless); include conditions.")
    condition_roll_yaw_product: Column | None = Field(None, description="Kx Ky (dimensionless).")
    condition_roll_yaw_sum: Column | None = Field(None, description="1 + 3Ky + KxKy (dimensionless).")
    condition_roll_yaw_discriminant: Column | None = Field(
        None, description="(1 + 3Ky + KxKy)^2 - 16 KxKy (dimensionless)."
    )
    region_id: list[int | None] = Field(
        description="Region 1-8 of the diagram, 0 on a boundary, 9 for a row with a pitch wheel (code)."
    )
    verdict: Labels = Field(description="stable, neutral or unstable.")
    pitch_verdict: Labels | None = Field(None, description="Verdict of pitch; include mode_verdicts.")
    roll_yaw_verdict: Labels | None = Field(None, description="Verdict of roll-yaw; include mode_verdicts.")
    nearest_boundary: Labels = Field(description="Key of the nearest boundary (boundary_names).")
    error: Labels = Field(description="null, or why the row is not a physical design.")


class BatchRowError(ResponseModel):
    row: int = Field(description="Row index, from 0 (count).")
    message: str = Field(description="Why the row was not answered.")


class BatchStabilityResponse(ResponseModel):
    conventions: Conventions = Field(description="Conventions used.")
    model: str = Field(description="gravity_gradient.")
    rows: int = Field(description="Number of rows (count).")
    valid_rows: int = Field(description="Rows answered (count).")
    error_rows: int = Field(description="Rows with an error (count).")
    orbit: OrbitOut | None = Field(description="The orbit of every row; null with per-row orbits.")
    boundary_tol: float = Field(description="Half-width of a boundary (dimensionless).")
    region_names: dict[str, str] = Field(description="Region id (code) -> name.")
    boundary_names: dict[str, str] = Field(description="Boundary key -> its equation.")
    units: dict[str, str] = Field(description="Unit of each column.")
    columns: BatchColumns = Field(description="The results, one entry per row.")
    errors: list[BatchRowError] = Field(description="The error rows and their messages.")
