"""Response parts every endpoint shares: the conventions, complex numbers, K parameters, modes."""

from pydantic import Field

from .base import ResponseModel

CONVENTIONS = {
    "frame": (
        "LVLH: x radial (outward from the central body's centre), y along-track (along the velocity "
        "on a circular orbit), z orbit normal (along the orbital angular momentum); LVLH turns at n about z"
    ),
    "euler_sequence": "1-2-3",
    "attitude": (
        "A_B/LVLH = A_123(alpha_x, alpha_y, alpha_z) = R3(alpha_z) R2(alpha_y) R1(alpha_x); it maps LVLH "
        "components to body components"
    ),
    "body_axes": "principal axes x, y, z with moments Ix, Iy, Iz; they coincide with LVLH at alpha = 0",
    "angular_velocity": (
        "omega is the inertial angular velocity in body components; alpha_dot are the rates of the "
        "1-2-3 angles"
    ),
    "torque": "gravity-gradient torque in body components (N m)",
    "k_parameters": "Kx = (Iz - Iy)/Ix, Ky = (Iz - Ix)/Iy, Kz = (Iy - Ix)/Iz",
    "units": (
        "SI: s, m, kg, rad, rad/s, N m, J; km only where a field name ends in _km, degrees only where "
        "it ends in _deg"
    ),
}


class Conventions(ResponseModel):
    """Frames, attitude parameterisation and units used by the response."""

    frame: str = Field(description="Reference frame (LVLH) and its axes.")
    euler_sequence: str = Field(description="Euler angle sequence of the attitude angles alpha.")
    attitude: str = Field(description="Meaning of the attitude angles alpha.")
    body_axes: str = Field(description="What the body axes are.")
    angular_velocity: str = Field(description="Meaning of omega and alpha_dot.")
    torque: str = Field(description="Frame and unit of torques.")
    k_parameters: str = Field(description="Definition of the inertia ratios Kx, Ky, Kz.")
    units: str = Field(description="Unit system of every field.")


def conventions() -> Conventions:
    return Conventions(**CONVENTIONS)


def complex_fields(z) -> dict:
    """The fields of Complex for the number z (-0.0 shown as 0.0)."""
    z = complex(z)
    return {"re": z.real + 0.0, "im": z.imag + 0.0}


def mode_fields(mode) -> dict:
    """The fields of ModeOut for a core.linear.rigid_body.Mode, in the model's order."""
    return {"name": mode.name, "frequency_rad_s": mode.frequency_rad_s, "period_s": mode.period_s,
            "growth_rate_1_s": mode.growth_rate_1_s, "eigenvalue": complex_fields(mode.eigenvalue)}


class Complex(ResponseModel):
    """A complex number with its unit in the field description."""

    re: float = Field(description="Real part (rad/s).")
    im: float = Field(description="Imaginary part (rad/s).")

    @classmethod
    def of(cls, z) -> "Complex":
        return cls(**complex_fields(z))


class KParameters(ResponseModel):
    """Inertia ratios of the linearised dynamics."""

    kx: float = Field(description="Kx = (Iz - Iy) / Ix (dimensionless).")
    ky: float = Field(description="Ky = (Iz - Ix) / Iy (dimensionless).")
    kz: float = Field(description="Kz = (Iy - Ix) / Iz (dimensionless).")


class ModeOut(ResponseModel):
    """A natural mode of the linear model (a +-lambda pair of eigenvalues)."""

    name: str = Field(description="pitch, roll_yaw_fast or roll_yaw_slow (by |lambda|).")
    frequency_rad_s: float = Field(description="Oscillation frequency |Im lambda| (rad/s); 0 if it does not oscillate.")
    period_s: float | None = Field(
        description="Oscillation period 2 pi / frequency (s); null if it does not oscillate.")
    growth_rate_1_s: float = Field(description="Divergence rate |Re lambda| (1/s); > 0 means the mode diverges.")
    eigenvalue: Complex = Field(description="The root with Re >= 0 and Im >= 0 (rad/s).")

    @classmethod
    def from_core(cls, mode) -> "ModeOut":
        return cls(**mode_fields(mode))
