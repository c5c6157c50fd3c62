"""/v1/robustness: margins in the Kx-Ky plane, tolerance on the moments, bounded motion by simulation."""

import math
from typing import Literal

from pydantic import Field, model_validator

from core.stability.bounded_motion import ANGLE_TOL_RAD, AXES, BOUNDED_ORBITS, BOUNDED_THRESHOLD_RAD
from core.stability.linear_validity import (
    PITCH_AMPLITUDE_TOL_RAD,
    PITCH_MAX_AMPLITUDE_RAD,
    PITCH_REL_ERROR,
    ROLL_YAW_AMPLITUDE_TOL_RAD,
    ROLL_YAW_MAX_AMPLITUDE_RAD,
    ROLL_YAW_MODES,
)

from ..errors import LimitExceededError
from .base import ResponseModel
from .inertia import InertiaOut, InertiaRequest
from .orbit import CIRCULAR_ORBIT, OrbitIn, OrbitOut
from .results import Conventions, KParameters, conventions
from .stability import RegionOut, Verdict

Axis = Literal["x", "y", "z", "combined"]


class RobustnessRequest(InertiaRequest):
    """A design on a circular orbit: how far it is from losing its verdict."""

    orbit: OrbitIn = Field(description=CIRCULAR_ORBIT)
    simulate: bool = Field(
        False,
        description=(
            "Also run the nonlinear simulations: the largest initial angle per axis (and combined) from which the "
            "motion stays within threshold_deg over orbits, and the pitch amplitude and each roll-yaw mode's "
            "amplitude at which the linear frequency is off by more than rel_error. Bounded by "
            "GG_MAX_ROBUSTNESS_ORBITS, "
            "GG_MIN_ROBUSTNESS_ANGLE_TOL_RAD and GG_MAX_ROBUSTNESS_RUNS."
        ),
    )
    threshold_deg: float = Field(
        round(math.degrees(BOUNDED_THRESHOLD_RAD), 9), gt=0, le=60, strict=True,
        description="Bounded means max |alpha_i| over the run stays within this angle (deg), at most 60.",
    )
    orbits: float = Field(
        BOUNDED_ORBITS, gt=0, le=1e4, strict=True,
        description="Simulated time of each bounded-motion run (orbits); at most GG_MAX_ROBUSTNESS_ORBITS.",
    )
    angle_tol_deg: float = Field(
        math.degrees(ANGLE_TOL_RAD), gt=0, le=10, strict=True,
        description="Bisection tolerance on the initial angles (deg); at least GG_MIN_ROBUSTNESS_ANGLE_TOL_RAD.",
    )
    axes: list[Axis] = Field(
        default_factory=lambda: list(AXES), min_length=1, max_length=4,
        description="Axes to search: x, y, z (one angle, the others 0) and combined (the same angle on all three).",
    )
    rel_error: float = Field(
        PITCH_REL_ERROR, gt=0, le=0.5, strict=True,
        description="Relative error of a linear frequency (pitch n sqrt(3 Kz), the two roll-yaw modes) that counts as "
        "off (dimensionless).",
    )

    @model_validator(mode="after")
    def _known_axes(self):
        if len(set(self.axes)) != len(self.axes):
            raise ValueError(f"axes must be distinct; found {', '.join(self.axes)}")
        return self

    def planned_runs(self, pitch: bool, roll_yaw: bool = False) -> int:
        """Nonlinear runs the request needs at most: per axis one at the threshold plus the bisection steps,
        the pitch search (doublings from 1 deg, then bisection to PITCH_AMPLITUDE_TOL_RAD) and, per roll-yaw
        mode, the same search to ROLL_YAW_AMPLITUDE_TOL_RAD plus one run at the result."""
        steps = max(math.ceil(math.log2(self.threshold_deg / self.angle_tol_deg)), 0)
        runs = len(self.axes) * (1 + steps)
        if pitch:
            doublings = math.ceil(math.log2(math.degrees(PITCH_MAX_AMPLITUDE_RAD))) + 2
            runs += doublings + math.ceil(math.log2(PITCH_MAX_AMPLITUDE_RAD / 2 / PITCH_AMPLITUDE_TOL_RAD))
        if roll_yaw:
            doublings = math.ceil(math.log2(math.degrees(ROLL_YAW_MAX_AMPLITUDE_RAD))) + 2
            per_mode = doublings + math.ceil(math.log2(ROLL_YAW_MAX_AMPLITUDE_RAD / 2 / ROLL_YAW_AMPLITUDE_TOL_RAD)) + 1
            runs += len(ROLL_YAW_MODES) * per_mode
        return runs

    def check_limits(self, settings, pitch: bool, roll_yaw: bool = False) -> None:
        if self.orbits > settings.max_robustness_orbits:
            raise LimitExceededError(
                f"orbits = {self.orbits:g} exceeds the limit of {settings.max_robustness_orbits:g} orbits "
                "(GG_MAX_ROBUSTNESS_ORBITS)", field="orbits")
        tol_rad = math.radians(self.angle_tol_deg)
        if tol_rad < settings.min_robustness_angle_tol_rad:
            raise LimitExceededError(
                f"angle_tol_deg = {self.angle_tol_deg:g} deg ({tol_rad:.3g} rad) is finer than the limit of "
                f"{settings.min_robustness_angle_tol_rad:g} rad (GG_MIN_ROBUSTNESS_ANGLE_TOL_RAD)",
                field="angle_tol_deg")
        runs = self.planned_runs(pitch, roll_yaw)
        if runs > settings.max_robustness_runs:
            raise LimitExceededError(
                f"the request plans {runs} nonlinear runs ({len(self.axes)} axes, threshold {self.threshold_deg:g} deg "
                f"to {self.angle_tol_deg:g} deg); the limit is {settings.max_robustness_runs} (GG_MAX_ROBUSTNESS_RUNS)",
                field="angle_tol_deg")


ROBUSTNESS_EXAMPLES = {
    "margins": {
        "summary": "Lagrange design: K-plane margins and the tolerance on the moments",
        "value": {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0}},
    },
    "simulate": {
        "summary": "The same with the nonlinear bounded-motion search (2 orbits, 30 deg) and the pitch validity",
        "value": {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0}, "simulate": True,
                  "orbits": 2.0, "angle_tol_deg": 0.1},
    },
}


class BoundaryDistanceOut(ResponseModel):
    """Distance in the Kx-Ky plane from the design point to one boundary, and the nearest point on it."""

    key: str = Field(description="kx_zero, ky_zero, kz_zero or stability_curve.")
    name: str = Field(description="The boundary's equation.")
    distance: float = Field(description="Euclidean distance in the Kx-Ky plane (dimensionless).")
    foot_kx: float = Field(description="Kx of the nearest point on the boundary (dimensionless).")
    foot_ky: float = Field(description="Ky of the nearest point on the boundary (dimensionless).")


class KPlaneMarginsOut(ResponseModel):
    """Margins of one design in the Kx-Ky plane."""

    distance: float = Field(description="Distance to the nearest boundary (dimensionless).")
    signed_margin: float = Field(
        description="+distance when stable, -distance when unstable, 0 on a boundary (dimensionless)."
    )
    nearest_boundary: str = Field(description="Key of the nearest boundary.")
    boundaries: list[BoundaryDistanceOut] = Field(description="Every boundary with its distance and nearest point.")
    conditions: list[float] = Field(
        description="Condition values Kz, KxKy, 1 + 3Ky + KxKy, (1 + 3Ky + KxKy)^2 - 16 KxKy (dimensionless)."
    )

    @classmethod
    def from_core(cls, m) -> "KPlaneMarginsOut":
        return cls(
            distance=m.distance, signed_margin=m.signed_margin, nearest_boundary=m.nearest.key,
            boundaries=[BoundaryDistanceOut(key=b.key, name=b.name, distance=b.distance, foot_kx=b.foot_kx,
                                            foot_ky=b.foot_ky) for b in m.boundaries],
            conditions=list(m.conditions),
        )


class WorstCaseOut(ResponseModel):
    """A body in the box just beyond eps whose verdict differs."""

    moments_kg_m2: list[float] = Field(description="Its Ix, Iy, Iz (kg m^2), at eps + eps_tol.")
    kind: str = Field(description="corner (of the box), edge (inside a box edge) or flat_face (on a triangle plane).")
    signs: list[float] | None = Field(description="For a corner: I_i (1 + sign_i eps), signs +-1 (dimensionless).")
    verdict: Verdict = Field(description="Its verdict.")


class InertiaToleranceOut(ResponseModel):
    """The largest relative error of the moments (each within +-eps independently) that keeps the verdict."""

    eps: float = Field(
        description="Every physical body with each moment within I (1 +- eps) has the design's verdict; the true "
        "limit lies in [eps, eps + eps_tol] (dimensionless, 0.01 = 1 %)."
    )
    eps_percent: float = Field(description="eps in percent (dimensionless, %).")
    eps_tol: float = Field(description="Bisection tolerance on eps (dimensionless).")
    limited_by: str = Field(
        description="verdict (a body of a larger box changes verdict), boundary (the design is neutral: eps = 0) "
        "or range (kept up to eps 0.999)."
    )
    eps_box_physical: float = Field(
        description="Largest eps for which every body of the box is physical (dimensionless); beyond it the "
        "impossible bodies of the box are ignored."
    )
    worst_case: WorstCaseOut | None = Field(
        description="The body that changes verdict; null unless limited_by verdict.")

    @classmethod
    def from_core(cls, t) -> "InertiaToleranceOut":
        worst = None
        if t.worst_case_moments_kg_m2 is not None:
            worst = WorstCaseOut(
                moments_kg_m2=[float(v) for v in t.worst_case_moments_kg_m2], kind=t.worst_case_kind,
                signs=list(t.worst_case_signs) if t.worst_case_signs is not None else None,
                verdict=t.worst_case_verdict,
            )
        return cls(eps=t.eps, eps_percent=100.0 * t.eps, eps_tol=t.eps_tol, limited_by=t.limited_by,
                   eps_box_physical=t.eps_box_physical, worst_case=worst)


class BoundedAngleOut(ResponseModel):
    axis: str = Field(description="x, y, z (that angle alone) or combined (the same angle on all three).")
    angle_rad: float = Field(description="Largest initial angle found bounded (rad); checked by simulation.")
    angle_deg: float = Field(description="The same angle (deg).")
    first_unbounded_rad: float | None = Field(
        description="Smallest tried angle that left the bound (rad); the limit lies in [angle_rad, this]. Null when "
        "even the threshold angle itself stayed bounded."
    )
    max_excursion_rad: float = Field(description="max |alpha_i| over the run started at angle_rad (rad).")
    initial_alpha_rad: list[float] = Field(description="The initial 1-2-3 angles of that run (rad); rates 0.")


class PitchPointOut(ResponseModel):
    amplitude_rad: float = Field(description="Initial pitch angle, roll and yaw 0, at rest (rad).")
    frequency_rad_s: float = Field(description="Measured nonlinear pitch frequency (rad/s).")


class PitchValidityOut(ResponseModel):
    """The pitch amplitude at which the linear pitch frequency is off by rel_error."""

    linear_frequency_rad_s: float = Field(description="n sqrt(3 Kz) (rad/s).")
    rel_error: float = Field(description="The threshold (dimensionless).")
    amplitude_rad: float = Field(description="Amplitude at which |w_nl / w_lin - 1| = rel_error (rad).")
    amplitude_deg: float = Field(description="The same (deg).")
    amplitude_tol_rad: float = Field(description="Tolerance of amplitude_rad (rad).")
    measured: list[PitchPointOut] = Field(description="The amplitudes tried and their frequencies.")


class RollYawPointOut(ResponseModel):
    amplitude_rad: float = Field(
        description="Amplitude of the mode's dominant angle, started on its linear eigenvector (rad).")
    frequency_rad_s: float | None = Field(
        description="Measured nonlinear frequency of the mode (rad/s); "
                    "null when the run was no longer that oscillation."
    )


class RollYawModeValidityOut(ResponseModel):
    """One roll-yaw mode: the amplitude at which its linear frequency is off by rel_error."""

    name: str = Field(description="roll_yaw_fast or roll_yaw_slow (as the natural modes of /v1/linear).")
    linear_frequency_rad_s: float = Field(description="|Im lambda| of the linear model (rad/s).")
    dominant_axis: str = Field(
        description="x or y: the angle with the larger amplitude in the mode; amplitude_rad is its amplitude and its "
        "zero crossings give the frequency."
    )
    amplitude_rad: float = Field(description="Amplitude at which |w_nl / w_lin - 1| = rel_error (rad).")
    amplitude_deg: float = Field(description="The same (deg).")
    frequency_rad_s: float = Field(description="Nonlinear frequency measured at amplitude_rad (rad/s).")
    measured: list[RollYawPointOut] = Field(description="The amplitudes tried and their frequencies.")


class RollYawValidityOut(ResponseModel):
    """Per roll-yaw mode, the amplitude at which the linear frequency is off by rel_error."""

    method: str = Field(description="How each mode was excited and its frequency measured.")
    rel_error: float = Field(description="The threshold (dimensionless).")
    amplitude_tol_rad: float = Field(description="Bisection tolerance of amplitude_rad (rad).")
    periods: int = Field(description="Periods over which each frequency is measured (count).")
    rtol: float = Field(description="Integrator tolerance in tau = n t units (dimensionless).")
    modes: list[RollYawModeValidityOut] = Field(description="roll_yaw_fast, then roll_yaw_slow.")


class SimulationOut(ResponseModel):
    """Results of the nonlinear simulations and the settings they hold for."""

    method: str = Field(description="How bounded motion was decided.")
    threshold_rad: float = Field(description="Bound on max |alpha_i| (rad).")
    threshold_deg: float = Field(description="The same (deg).")
    orbits: float = Field(description="Simulated time of each bounded-motion run (orbits).")
    angle_tol_rad: float = Field(description="Bisection tolerance (rad).")
    rtol: float = Field(description="Integrator tolerance in tau = n t units (dimensionless).")
    samples_per_orbit: int = Field(description="Output samples per orbit over which max |alpha| is taken (count).")
    planned_runs: int = Field(description="Nonlinear runs the request was allowed to plan (count).")
    bounded_initial_angles: list[BoundedAngleOut] = Field(description="One entry per requested axis.")
    pitch_linear_validity: PitchValidityOut | None = Field(description="Null when pitch does not oscillate (Kz <= 0).")
    pitch_note: str | None = Field(description="Why the pitch validity is missing, if it is.")
    roll_yaw_linear_validity: RollYawValidityOut | None = Field(
        description="Null when the roll-yaw pair is not two distinct stable oscillations or pitch does not oscillate "
        "(Kz <= 0); see roll_yaw_note."
    )
    roll_yaw_note: str | None = Field(description="Why the roll-yaw validity is missing, if it is.")


class RobustnessResponse(ResponseModel):
    conventions: Conventions = Field(description="Conventions used.")
    inertia: InertiaOut = Field(description="Principal moments and body axes used.")
    orbit: OrbitOut = Field(description="Orbit used.")
    mean_motion_rad_s: float = Field(description="Mean motion n (rad/s).")
    k: KParameters = Field(description="K parameters (dimensionless).")
    verdict: Verdict = Field(description="Verdict of the design (as /v1/stability).")
    region: RegionOut = Field(description="Region of the stability diagram.")
    k_plane_margins: KPlaneMarginsOut = Field(description="Distances to each boundary in the Kx-Ky plane.")
    inertia_tolerance: InertiaToleranceOut = Field(description="Tolerance on the moments of inertia.")
    simulation: SimulationOut | None = Field(description="Nonlinear simulation results; null unless simulate is true.")


def simulation_out(req, report, planned_runs) -> SimulationOut:
    b, p = report.bounded, report.pitch
    return SimulationOut(
        method=(
            "nonlinear model (core.simulation.nonlinear.simulate_nonlinear), started at rest relative to LVLH "
            "(alpha_dot = 0) from alpha0 = angle * axis; bounded when max over samples and axes of "
            "|alpha_i| <= threshold; bisection on [0, threshold]"
        ),
        threshold_rad=b.threshold_rad, threshold_deg=req.threshold_deg, orbits=b.orbits,
        angle_tol_rad=b.angle_tol_rad, rtol=b.rtol, samples_per_orbit=b.samples_per_orbit, planned_runs=planned_runs,
        bounded_initial_angles=[
            BoundedAngleOut(
                axis=a.axis, angle_rad=a.angle_rad, angle_deg=math.degrees(a.angle_rad),
                first_unbounded_rad=a.first_unbounded_rad, max_excursion_rad=a.max_excursion_rad,
                initial_alpha_rad=[a.angle_rad if (a.axis == ax or a.axis == "combined") else 0.0 for ax in "xyz"],
            )
            for a in b.axes
        ],
        pitch_linear_validity=None if p is None else PitchValidityOut(
            linear_frequency_rad_s=p.linear_frequency_rad_s, rel_error=p.rel_error, amplitude_rad=p.amplitude_rad,
            amplitude_deg=math.degrees(p.amplitude_rad), amplitude_tol_rad=p.amplitude_tol_rad,
            measured=[PitchPointOut(amplitude_rad=a, frequency_rad_s=w) for a, w in p.measured],
        ),
        pitch_note=report.pitch_note,
        roll_yaw_linear_validity=roll_yaw_out(report.roll_yaw),
        roll_yaw_note=report.roll_yaw_note,
    )


def roll_yaw_out(r) -> RollYawValidityOut | None:
    if r is None:
        return None
    return RollYawValidityOut(
        method=(
            "nonlinear model started on the mode's linear eigenvector (real part of the eigenvector of +i w, scaled so "
            "the dominant angle's amplitude is the amplitude); frequency from the zero crossings of the dominant angle "
            "(linear interpolation) over the periods; doublings from 1 deg, then bisection"
        ),
        rel_error=r.rel_error, amplitude_tol_rad=r.amplitude_tol_rad, periods=r.periods, rtol=r.rtol,
        modes=[
            RollYawModeValidityOut(
                name=md.name, linear_frequency_rad_s=md.linear_frequency_rad_s, dominant_axis=md.dominant_axis,
                amplitude_rad=md.amplitude_rad, amplitude_deg=math.degrees(md.amplitude_rad),
                frequency_rad_s=md.frequency_rad_s,
                measured=[RollYawPointOut(amplitude_rad=a, frequency_rad_s=w if math.isfinite(w) else None)
                          for a, w in md.measured],
            )
            for md in r.modes
        ],
    )


def response(req, principal, orbit, report, planned_runs) -> RobustnessResponse:
    kx, ky, kz = report.margins.k
    result = report.stability
    return RobustnessResponse(
        conventions=conventions(),
        inertia=InertiaOut.from_core(principal, req.inertia_kg_m2),
        orbit=OrbitOut.from_core(orbit),
        mean_motion_rad_s=orbit.mean_motion_rad_s,
        k=KParameters(kx=kx, ky=ky, kz=kz),
        verdict=result.verdict,
        region=RegionOut(id=result.region_id, name=result.region_name, boundaries=list(result.boundaries)),
        k_plane_margins=KPlaneMarginsOut.from_core(report.margins),
        inertia_tolerance=InertiaToleranceOut.from_core(report.inertia),
        simulation=simulation_out(req, report, planned_runs) if report.bounded is not None else None,
    )
