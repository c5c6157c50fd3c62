"""Wheel and damper request parts, /v1/equilibria and /v1/design/damper (models only: the responses are
built in app/routers/equilibria.py and app/routers/damper_design.py)."""

from typing import Annotated, Literal

from pydantic import Field, model_validator

from core.gyrostat.model import WHEEL_PARAMETER, RateDamper, SphericalDamper
from core.stability.analysis import has_wheel_or_damper

from .attitude import BodyAxes, vectors_in_field
from .base import RequestModel, ResponseModel, vec3
from .inertia import InertiaOut, InertiaRequest
from .orbit import CIRCULAR_ORBIT, OrbitIn, OrbitOut
from .picture import MAX_PX, MIN_PX
from .results import Complex, Conventions, complex_fields

MAX_WHEEL_N_M_S = 1e9
MAX_DAMPER_N_M_S = 1e12
MAX_DAMPER_INERTIA_KG_M2 = 1e15

NonNegative = Annotated[float, Field(strict=True, ge=0.0, le=MAX_DAMPER_N_M_S, allow_inf_nan=False)]

WHEEL_DESCRIPTION = (
    "Constant stored angular momentum of a wheel, [hx, hy, hz] in body (principal) axes (N m s); null or absent: "
    "no wheel. Only hz (about the orbit normal at the nominal attitude) keeps LVLH an equilibrium."
)


class RateDamperIn(RequestModel):
    """A rate (eddy-current) damper: torque -D omega_rel, D = diag(dx, dy, dz), omega_rel the rate relative to LVLH."""

    kind: Literal["rate"] = Field(description="rate.")
    coefficients_n_m_s: Annotated[list[NonNegative], Field(min_length=3, max_length=3)] = Field(
        description="[dx, dy, dz] >= 0 about body x, y, z (N m s)."
    )

    def to_core(self) -> RateDamper:
        return RateDamper(tuple(self.coefficients_n_m_s))


class SphericalDamperIn(RequestModel):
    """A viscous spherical damper: an inner sphere coupled to the body by the torque c (omega_d - omega)."""

    kind: Literal["spherical"] = Field(description="spherical.")
    inertia_kg_m2: float = Field(gt=0.0, le=MAX_DAMPER_INERTIA_KG_M2, strict=True,
                                 description="The sphere's moment of inertia Jd (kg m^2); not part of the body's.")
    coefficient_n_m_s: NonNegative = Field(description="Viscous coupling c >= 0 (N m s).")

    def to_core(self) -> SphericalDamper:
        return SphericalDamper(self.inertia_kg_m2, self.coefficient_n_m_s)


DamperIn = Annotated[RateDamperIn | SphericalDamperIn, Field(discriminator="kind")]


class DampedModeOut(ResponseModel):
    """One eigenvalue of the linear model (Im >= 0 of a conjugate pair) and what it means in time."""

    eigenvalue: Complex = Field(description="lambda (rad/s).")
    frequency_rad_s: float = Field(description="Im lambda (rad/s).")
    decay_rate_1_s: float = Field(description="-Re lambda (1/s); negative for a growing mode.")
    damping_ratio: float | None = Field(description="-Re lambda / |lambda| (dimensionless); null at lambda = 0.")
    time_constant_s: float | None = Field(description="1 / |Re lambda| (s); null on the imaginary axis.")
    settling_time_s: float | None = Field(
        description="ln(100) / |Re lambda|, the time to 1 % of the amplitude (s); null unless the mode decays."
    )
    dominant_state: str = Field(description="The state with the largest share of the eigenvector (name).")

    @classmethod
    def from_core(cls, m) -> "DampedModeOut":
        return cls(**damped_mode_fields(m))


def damped_mode_fields(m) -> dict:
    """The fields of DampedModeOut for a core.gyrostat.model.DampedMode, in the model's order."""
    return {"eigenvalue": complex_fields(m.eigenvalue), "frequency_rad_s": m.frequency_rad_s,
            "decay_rate_1_s": m.decay_rate_1_s, "damping_ratio": m.damping_ratio,
            "time_constant_s": m.time_constant_s, "settling_time_s": m.settling_time_s,
            "dominant_state": m.dominant_state}


def damping_fields(d) -> dict:
    """The response fields every design answer carries for its wheel, damper and damping, from a
    core.stability.analysis.Damping, as plain data in the models' order (eigen_conditioning only when set)."""
    out = {
        "wheel_momentum_n_m_s": d.wheel_momentum_n_m_s, "wheel_parameter": d.wheel_parameter,
        "damper_kind": None if d.damper is None else d.damper.kind, "asymptotically_stable": d.asymptotically_stable,
        "slowest_decay_rate_1_s": d.slowest_decay_rate_1_s, "settling_time_s": d.settling_time_s,
        "damped_modes": [damped_mode_fields(m) for m in d.damped_modes],
    }
    if d.conditioning is not None:
        out["eigen_conditioning"] = EigenConditioningOut.from_core(d.conditioning)
    return out


class EigenConditioningOut(ResponseModel):
    """How the eigenvalues of a stiff damper's model were found and how well its verdict is known."""

    method: str = Field(description="The computation (docs/stability.md#stiff-dampers).")
    stiffness_ratio: float = Field(
        description="The damper's fastest rate (c / Jd + c / min I, or max D / I) over the librations' largest "
        "rate, at least n (dimensionless).")
    fast_states: list[str] = Field(description="The states treated as fast (the damper's), by name.")
    slowest_decay_relative_accuracy: float = Field(
        description="Estimated relative error of slowest_decay_rate_1_s (dimensionless); 0 when it is exactly 0 "
        "(a mode the damper does not reach).")
    decay_threshold_1_s: float = Field(
        description="The slowest decay rate's magnitude at or below which its sign would be unknown (1/s): 4 times "
        "its estimated error. The verdict rests on the sign of each real part against such a threshold, relative "
        "to that mode's accuracy, not on an absolute tolerance.")

    @classmethod
    def from_core(cls, c) -> "EigenConditioningOut":
        return cls(method=c.method, stiffness_ratio=c.stiffness_ratio, fast_states=list(c.fast_states),
                   slowest_decay_relative_accuracy=c.slowest_decay_relative_accuracy,
                   decay_threshold_1_s=c.decay_threshold_1_s)


EIGEN_CONDITIONING_DESCRIPTION = (
    "Present only with a stiff damper (its rate more than 1e4 times the librations'): the eigenvalues then come from "
    "a slow-fast split with real parts from the energy balance, and this says how well the slowest decay rate, and "
    "so the verdict, is known. Absent otherwise: numpy's eig of the whole state matrix answered, every real part to "
    "about 1e-16 of the largest eigenvalue, and |Re lambda| <= 1e-9 n counts as zero."
)


# --- /v1/equilibria ------------------------------------------------------------------------------


class EquilibriaRequest(InertiaRequest):
    """A body with a wheel (any vector) on a circular orbit: every attitude it can hold fixed in LVLH."""

    body_axes: BodyAxes = Field(
        "principal",
        description="principal (default) or given: with given, wheel_momentum_n_m_s is in the given (structure) "
        "axes of the tensor or mass model, and every attitude and body-axis vector of the answer is of and in them "
        "(vectors_in; docs/physics.md#structure-axes). A rate damper's coefficients are then about the given axes "
        "and must be diagonal about the principal axes too (equal coefficients, or principal axes along the given "
        "ones), else 422.",
    )
    orbit: OrbitIn = Field(description=CIRCULAR_ORBIT)
    wheel_momentum_n_m_s: vec3(MAX_WHEEL_N_M_S) | None = Field(None, description=WHEEL_DESCRIPTION)
    damper: DamperIn | None = Field(
        None, description="Optional damper: it changes the verdicts and eigenvalues, not the equilibria."
    )


EQUILIBRIA_EXAMPLES = {
    "no_wheel": {
        "summary": "No wheel: the 24 axis assignments of /v1/orientations",
        "value": {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0}},
    },
    "skewed_wheel": {
        "summary": "A wheel off the principal axes (0.02, -0.03, 0.01) N m s",
        "value": {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0},
                  "wheel_momentum_n_m_s": [0.02, -0.03, 0.01]},
    },
}


class EquilibriumOut(ResponseModel):
    """One relative equilibrium: the body holds this attitude in LVLH."""

    quaternion_body_from_lvlh: list[float] = Field(
        description="Scalar-first quaternion (dimensionless) of A_B/LVLH, body = the vectors_in axes."
    )
    euler_123_deg: list[float] = Field(
        description="1-2-3 angles of A_B/LVLH (deg); alpha_z = 0 at the singularity alpha_y = +-90 deg."
    )
    dcm_body_from_lvlh: list[list[float]] = Field(description="A_B/LVLH (dimensionless): v_body = A v_LVLH.")
    radial_in_body: list[float] = Field(description="The LVLH x (radial) axis in body axes (dimensionless).")
    orbit_normal_in_body: list[float] = Field(
        description="The LVLH z (orbit normal) axis in body axes (dimensionless).")
    quaternion_given_from_lvlh: list[float] = Field(
        description="Scalar-first quaternion (dimensionless) of the axes the inertia was given in, relative to LVLH "
        "(as /v1/orientations reports it)."
    )
    nominal: bool = Field(description="Body axes on the LVLH axes (A = E).")
    verdict: Literal["stable", "neutral", "unstable"] = Field(
        description="Linear stability from the eigenvalues: stable (every eigenvalue on the imaginary axis or, with a "
        "damper, left of it), neutral (a zero or repeated root: the linear model cannot decide), unstable.")
    stability_kind: Literal["potential_minimum", "gyroscopic", "neutral", "unstable"] = Field(
        description="Which stability: potential_minimum, a strict minimum of the amended potential "
        "3/2 n^2 c.Ic - 1/2 n^2 o.Io - n h.o, so Lyapunov stable for the nonlinear motion (the Jacobi integral is a "
        "Lyapunov function; the 4 stable of 24 rigid-body equilibria in the literature count these); gyroscopic, "
        "linearly stable but not a minimum (stable only by gyroscopic coupling, in the linear model: not shown for "
        "the nonlinear motion, and destroyed by damping that reaches every mode); neutral, linearly neutral and not a "
        "strict minimum; unstable, as verdict.")
    eigenvalues: list[Complex] = Field(description="All eigenvalues of the linearisation (rad/s).")
    modes: list[DampedModeOut] = Field(description="One per conjugate pair, slowest decay first.")
    residual: float = Field(description="max |F_i| of the scaled equilibrium equations (dimensionless).")
    singular: bool = Field(
        description="Near a bifurcation: the smallest singular value of the equilibrium equations' Jacobian is below "
        "1e-6 (jacobian_smallest_singular_value), so other equilibria are about to merge with this one (or to appear "
        "beside it) as the wheel changes. Within ~1e-10 (relative) of the bifurcation such roots can be too close to "
        "tell apart: they are then reported once and complete is false.")
    jacobian_smallest_singular_value: float = Field(
        description="Smallest singular value of the Jacobian of the scaled equilibrium equations (unit vectors c, o; "
        "moments over the largest; dimensionless): 0 at a bifurcation, ~0.003 to 1 away from them.")
    found_by_symmetry: bool = Field(
        description="Found as the image of another equilibrium under a symmetry of the equations (the sign of the "
        "radial axis, a turn by pi that keeps the wheel), not at the end of a homotopy path.")


class EquilibriaResponse(ResponseModel):
    conventions: Conventions = Field(description="Conventions used.")
    vectors_in: BodyAxes = vectors_in_field()
    inertia: InertiaOut = Field(description="Principal moments and axes (body axes).")
    orbit: OrbitOut = Field(description="Orbit used.")
    mean_motion_rad_s: float = Field(description="Mean motion n (rad/s).")
    wheel_momentum_n_m_s: list[float] = Field(description="The wheel used, in the vectors_in axes (N m s).")
    count: int = Field(description="Number of equilibria found (count); 24 without a wheel, 8 to 24 with one.")
    method: str = Field(description="How they were found, and why the list is complete.")
    paths_tracked: int = Field(description="Homotopy paths tracked, the Bezout bound 2^6 (count).")
    paths_converged: int = Field(
        description="Paths that did not go to infinity (count): the number of solutions in complex space, counted "
        "with multiplicity (24 for wheels up to ~30 n max I; fewer beyond, where some complex solutions are too large "
        "to follow).")
    complete: bool = Field(
        description="Shown by counting: every path that stays finite is accounted for by a distinct solution (these "
        "equilibria, closed under the equations' symmetries, or one of complex_solutions), and every solution ends a "
        "path, so none is missing. false when the count does not close, e.g. at a bifurcation (a multiple root ends "
        "several paths; see singular): an equilibrium may then be missing or stand for several.")
    complex_solutions: int = Field(description="Distinct non-real solutions found; they are not attitudes (count).")
    equilibria: list[EquilibriumOut] = Field(description="Stable first, then neutral, then unstable.")


# --- /v1/design/damper ---------------------------------------------------------------------------


class RateDamperDesignIn(RequestModel):
    """A rate damper to tune: D = k diag(r) / max(r), k the coefficient of the curve. It is given as every
    endpoint takes a rate damper, {kind: rate, coefficients_n_m_s: r}; only the ratios of r count here."""

    kind: Literal["rate"] = Field(description="rate.")
    coefficients_n_m_s: Annotated[list[NonNegative], Field(min_length=3, max_length=3)] | None = Field(
        None, description="r = [rx, ry, rz] >= 0, not all zero (N m s): the damper's shape; the curve scales it, "
        "so only the ratios count. Default [1, 1, 1]."
    )
    relative_coefficients: Annotated[list[NonNegative], Field(min_length=3, max_length=3)] | None = Field(
        None, json_schema_extra={"deprecated": True},
        description="Deprecated alias of coefficients_n_m_s (dimensionless ratios)."
    )

    @model_validator(mode="after")
    def _one_shape(self):
        if self.coefficients_n_m_s is not None and self.relative_coefficients is not None:
            raise ValueError("give the damper's shape once: expected coefficients_n_m_s or relative_coefficients "
                             "(its alias), found both")
        return self

    def ratios(self) -> list[float]:
        """r, from whichever name gave it ([1, 1, 1] by default)."""
        return self.coefficients_n_m_s or self.relative_coefficients or [1.0, 1.0, 1.0]


class SphericalDamperDesignIn(RequestModel):
    """A spherical damper to tune: the sphere is given, the coupling c is the coefficient of the curve."""

    kind: Literal["spherical"] = Field(description="spherical.")
    inertia_kg_m2: float = Field(gt=0.0, le=MAX_DAMPER_INERTIA_KG_M2, strict=True,
                                 description="The sphere's moment of inertia Jd (kg m^2); not part of the body's.")


class DamperDesignRequest(InertiaRequest):
    """A body, an orbit, an optional pitch wheel, and a damper whose coefficient is to be chosen."""

    orbit: OrbitIn = Field(description=CIRCULAR_ORBIT)
    wheel_momentum_n_m_s: vec3(MAX_WHEEL_N_M_S) | None = Field(
        None, description="Optional pitch wheel [0, 0, hz] in body axes (N m s); hx, hy must be 0."
    )
    damper: Annotated[RateDamperDesignIn | SphericalDamperDesignIn, Field(discriminator="kind")] = Field(
        description="The damper to tune, without its coefficient."
    )
    coefficient_range_n_m_s: Annotated[list[Annotated[float, Field(gt=0.0, le=MAX_DAMPER_N_M_S, strict=True)]],
                                       Field(min_length=2, max_length=2)] | None = Field(
        None, description="[lo, hi] of the coefficient (N m s); default: 1e-3 to 1e3 times n max(I) (rate) or n Jd "
        "(spherical)."
    )
    points: int = Field(121, ge=11, le=2001, strict=True, description="Grid points of the curve, log-spaced (count).")
    format: Literal["json", "svg", "png"] | None = Field(
        None, description="json (the default), or the curve as a picture: svg (image/svg+xml) or png (image/png). "
        "When absent, the Accept header decides (application/json, image/svg+xml or image/png); JSON by default."
    )
    width_px: int = Field(600, ge=MIN_PX, le=MAX_PX, strict=True,
                          description=f"Picture width (px), {MIN_PX} to {MAX_PX}.")
    height_px: int = Field(450, ge=MIN_PX, le=MAX_PX, strict=True,
                           description=f"Picture height (px), {MIN_PX} to {MAX_PX}.")


DAMPER_EXAMPLES = {
    "rate": {
        "summary": "Equal rate damping on all three axes of a Lagrange body",
        "value": {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0},
                  "damper": {"kind": "rate", "coefficients_n_m_s": [1.0, 1.0, 1.0]}},
    },
    "spherical_with_wheel": {
        "summary": "A 5 kg m^2 viscous sphere and a 0.05 N m s pitch wheel",
        "value": {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0},
                  "wheel_momentum_n_m_s": [0.0, 0.0, 0.05], "damper": {"kind": "spherical", "inertia_kg_m2": 5.0}},
    },
}


class DamperOptimumOut(ResponseModel):
    coefficient_n_m_s: float = Field(
        description="The best coefficient (N m s): c of the sphere, or max(D) of the rate damper."
    )
    coefficients_n_m_s: list[float] | None = Field(
        description="Rate damper: the optimum D = [dx, dy, dz] (N m s); null for the sphere."
    )
    slowest_decay_rate_1_s: float = Field(description="The slowest mode's decay rate -Re lambda at the optimum (1/s).")
    settling_time_s: float = Field(description="ln(100) / slowest decay rate: every mode down to 1 % (s).")
    settling_time_orbits: float = Field(description="The same in orbits (orbits).")
    at_range_edge: bool = Field(
        description="The best grid point is an end of the range: widen coefficient_range_n_m_s.")


class DamperCurveOut(ResponseModel):
    """The tuning curve as columns."""

    coefficient_n_m_s: list[float] = Field(description="Coefficients, log-spaced (N m s).")
    slowest_decay_rate_1_s: list[float] = Field(description="The slowest mode's decay rate at each (1/s).")
    settling_time_s: list[float | None] = Field(
        description="ln(100) / decay rate (s); null where a mode does not decay.")


class DamperDesignResponse(ResponseModel):
    conventions: Conventions = Field(description="Conventions used.")
    inertia: InertiaOut = Field(description="Principal moments and axes (body axes), the body without the sphere.")
    orbit: OrbitOut = Field(description="Orbit used.")
    mean_motion_rad_s: float = Field(description="Mean motion n (rad/s).")
    wheel_momentum_n_m_s: list[float] = Field(description="The wheel used (N m s).")
    wheel_parameter: float = Field(description=f"{WHEEL_PARAMETER} (dimensionless).")
    damper_kind: Literal["rate", "spherical"] = Field(description="The damper tuned.")
    range_chosen: bool = Field(description="True when the default range was used.")
    optimum: DamperOptimumOut | None = Field(description="The optimum; null when no coefficient damps every mode.")
    reason: str | None = Field(description="Why there is no optimum; null when there is one.")
    curve: DamperCurveOut = Field(description="The curve over the range.")


# --- the wheel and damper of a design, for the endpoints that take one -----------------------------

LINEAR_WHEEL_DESCRIPTION = (
    WHEEL_DESCRIPTION + " The linear analysis about LVLH needs hx = hy = 0 (only then is the nominal attitude an "
    "equilibrium): otherwise 422, and POST /v1/equilibria finds the attitudes the body can hold."
)
DAMPER_DESCRIPTION = (
    "Optional damper: {kind: rate, coefficients_n_m_s: [dx, dy, dz]} (torque -D omega_rel) or {kind: spherical, "
    "inertia_kg_m2: Jd, coefficient_n_m_s: c} (an inner sphere, 3 more states; its inertia is not the body's). "
    "Null or absent: none."
)


class WheelDamperIn(RequestModel):
    """A design's optional pitch wheel and damper (a part of the design requests)."""

    wheel_momentum_n_m_s: vec3(MAX_WHEEL_N_M_S) | None = Field(None, description=LINEAR_WHEEL_DESCRIPTION)
    damper: DamperIn | None = Field(None, description=DAMPER_DESCRIPTION)

    def core_damper(self) -> RateDamper | SphericalDamper | None:
        return None if self.damper is None else self.damper.to_core()

    def has_wheel_or_damper(self) -> bool:
        """True unless the wheel is absent or zero and there is no damper (then today's rigid-body answers)."""
        return has_wheel_or_damper(self.wheel_momentum_n_m_s, self.damper)
