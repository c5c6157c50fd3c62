"""/v1/orientations: every proper way to put the principal axes on the LVLH axes, best first."""

from pydantic import Field

from .base import ResponseModel
from .inertia import InertiaOut, InertiaRequest
from .orbit import CIRCULAR_ORBIT, OrbitIn, OrbitOut
from .results import Conventions, KParameters, ModeOut
from .robustness import KPlaneMarginsOut
from .stability import ModeVerdicts, RegionOut, Verdict

ROLES = ("radial", "along-track", "orbit normal")


class OrientationsRequest(InertiaRequest):
    """A body (principal moments, a tensor or a mass model) on a circular orbit: which way to fly it."""

    orbit: OrbitIn = Field(description=CIRCULAR_ORBIT)


ORIENTATIONS_EXAMPLES = {
    "moments": {
        "summary": "Principal moments 250, 100, 200 kg m^2 (not in flying order)",
        "value": {"inertia_kg_m2": [250.0, 100.0, 200.0], "orbit": {"altitude_km": 500.0}},
    },
    "tensor": {
        "summary": "A full tensor in structure axes",
        "value": {"inertia_kg_m2": [[200.0, 20.0, 0.0], [20.0, 120.0, 0.0], [0.0, 0.0, 250.0]],
                  "orbit": {"altitude_km": 700.0}},
    },
}


class AxisAssignmentOut(ResponseModel):
    """One proper (det +1) assignment of principal axes to the LVLH axes x, y, z."""

    label: str = Field(description="e.g. x=+1 y=-3 z=+2: LVLH x carries principal axis 1, y minus axis 3, z axis 2.")
    signs: list[float] = Field(description="+-1 per LVLH axis x, y, z (dimensionless).")
    dcm_body_from_principal: list[list[float]] = Field(
        description="Signed permutation A (dimensionless): v_body = A v_principal, body axes = LVLH at the nominal "
        "attitude."
    )
    dcm_body_from_given: list[list[float]] = Field(
        description="A_body/given (dimensionless): v_body = A v_given for the axes the tensor (or mass model) was "
        "given in; the tensor in body axes is A J A^T = diag(moments_kg_m2)."
    )
    quaternion_given_from_lvlh: list[float] = Field(
        description="Scalar-first quaternion (dimensionless) of A_given/LVLH = A^T: the attitude of the given "
        "(structure) axes relative to LVLH when flown this way."
    )
    euler_123_given_from_lvlh_deg: list[float] = Field(
        description="The same attitude as 1-2-3 angles (deg); alpha_z = 0 at the singularity alpha_y = +-90 deg."
    )


class OrientationOptionOut(ResponseModel):
    """One permutation of the principal axes, with its four sign variants (the same physics)."""

    rank: int = Field(description="1 = best (count).")
    principal_axes_on_lvlh: list[int] = Field(
        description="Principal axis number (1-3, as numbered in inertia) carried by LVLH x, y, z (code)."
    )
    description: str = Field(description="The assignment in words.")
    moments_kg_m2: list[float] = Field(description="The moments about LVLH x, y, z: [Ix, Iy, Iz] (kg m^2).")
    k: KParameters = Field(description="K parameters of this assignment (dimensionless).")
    verdict: Verdict = Field(description="Overall verdict (as /v1/stability with moments_kg_m2).")
    mode_verdicts: ModeVerdicts = Field(description="Per-mode verdicts.")
    region: RegionOut = Field(description="Region of the stability diagram.")
    modes: list[ModeOut] = Field(description="Natural modes: pitch, roll_yaw_fast, roll_yaw_slow.")
    margins: KPlaneMarginsOut = Field(description="Distances to the boundaries in the Kx-Ky plane.")
    assignments: list[AxisAssignmentOut] = Field(
        description="The 4 proper sign variants; they differ only by sign (half-turns about a body axis), so they "
        "share moments, K, verdict and frequencies."
    )


class OrientationsResponse(ResponseModel):
    conventions: Conventions = Field(description="Conventions used.")
    inertia: InertiaOut = Field(description="Principal moments, numbered 1, 2, 3 in this order, and their axes.")
    orbit: OrbitOut = Field(description="Orbit used.")
    mean_motion_rad_s: float = Field(description="Mean motion n (rad/s).")
    assignments_count: int = Field(description="Proper assignments in all: 24 (count).")
    ranking: str = Field(description="How the options are ordered.")
    best: str = Field(description="The best option in words: fly it this way.")
    options: list[OrientationOptionOut] = Field(description="The 6 options (permutations), best first.")
