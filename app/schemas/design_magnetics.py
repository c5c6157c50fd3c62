"""/v1/design/optimize's magnetics: the /v1/simulate magnetics block with the parts' masses, and how the settling
time is simulated (the `settling` block).

Vectors (the magnet, the rods' axes) are in body axes, which here are the principal axes (as the disturbances'
are). Units are SI but the angles (deg), converted here once.
"""

import math

from pydantic import Field

from core.constants import RTOL_MAX, RTOL_MIN
from core.design import SettlingSpec

from .attitude import alpha_radians
from .base import MAX_RATE_RAD_S, RequestModel, vec3
from .magnetics import MagneticsIn

HYMU80_DENSITY_KG_M3 = 8700.0
"""HyMu-80's density (kg/m^3), the rods' mass per volume by default."""
MAX_DENSITY_KG_M3 = 1e5
MAX_HORIZON_ORBITS = 1e5
"""Schema bound of the settling horizon (orbits); GG_MAX_ORBITS and the cost estimate refuse less."""


class DesignMagneticsIn(MagneticsIn):
    """Passive magnetic damping: a permanent magnet and hysteresis rods in the Earth's field, as /v1/simulate's
    magnetics block takes them (body = principal axes), with their masses. Each rod's volume_m3 is its volume when
    rod_volume_m3 is not a variable; with the variable every rod has the variable's volume."""

    rod_density_kg_m3: float = Field(
        HYMU80_DENSITY_KG_M3, ge=0, le=MAX_DENSITY_KG_M3, strict=True,
        description="The rods' mass per volume (kg/m^3), HyMu-80's by default; the rods' mass counts in "
                    "added_mass_kg (not in the inertia). 0 leaves them out of the mass.")
    magnet_mass_kg: float = Field(0.0, ge=0, le=1e9, strict=True,
                                  description="The magnet's mass (kg), counted in added_mass_kg (not in the inertia).")


class DesignSettlingIn(RequestModel):
    """How settling_time_s is measured with magnetics: a nonlinear run of the design (gravity gradient, wheel,
    damper, disturbances and magnetics) from an initial libration, sampled evenly over the horizon; the settling
    time is the first sample from which the rotation from LVLH (2 acos |q0|) stays within angle_deg to the end,
    as /v1/simulate's settling with reference lvlh gives it. Settled later than one orbit before the horizon's end,
    or not at all: infinite (a constraint on it fails)."""

    initial_alpha_deg: vec3(180.0) = Field(
        default_factory=lambda: [0.0, 0.0, 20.0],
        description="The initial 1-2-3 Euler angles of the body from LVLH (deg), a 20 deg pitch libration by "
                    "default; as /v1/simulate's initial.alpha_deg.")
    initial_alpha_dot_rad_s: vec3(MAX_RATE_RAD_S) = Field(
        default_factory=lambda: [0.0, 0.0, 0.0],
        description="Their initial rates (rad/s), at most GG_MAX_RATE_RAD_S; as /v1/simulate's initial.")
    angle_deg: float = Field(10.0, gt=0, le=180, strict=True,
                             description="The settling threshold on the rotation from LVLH (deg).")
    horizon_orbits: float = Field(50.0, gt=1, le=MAX_HORIZON_ORBITS, strict=True, description=(
        "The simulated duration (orbits), more than 1 and at most GG_MAX_ORBITS; a settling after horizon - 1 "
        "orbits is none."))
    samples_per_orbit: int = Field(10, ge=1, le=1000, strict=True, description=(
        "Samples per orbit (count): the settling time's resolution is one sample interval; horizon_orbits x "
        "samples_per_orbit + 1 is at most GG_MAX_SAMPLES."))
    rtol: float | None = Field(None, ge=RTOL_MIN, le=RTOL_MAX, strict=True, description=(
        "The integrator's relative tolerance (dimensionless), /v1/simulate's default when absent; looser is "
        "cheaper."))

    def to_core(self) -> SettlingSpec:
        """The core.design.SettlingSpec (SI units)."""
        alpha0 = alpha_radians(None, self.initial_alpha_deg)
        extra = {} if self.rtol is None else {"rtol": self.rtol}
        return SettlingSpec(alpha0_rad=tuple(float(a) for a in alpha0),
                            alpha_dot0_rad_s=tuple(float(a) for a in self.initial_alpha_dot_rad_s),
                            threshold_rad=math.radians(self.angle_deg), horizon_orbits=self.horizon_orbits,
                            samples_per_orbit=self.samples_per_orbit, **extra)
