"""Passive magnetic stabilisation: the `magnetics` block (a permanent magnet and hysteresis rods in the Earth's
field, on /v1/simulate, /v1/simulate/table, /v1/plots/time-history and /v1/sweeps), the `settling` request,
and /v1/magnetics/hysteresis-loop.

The field parameters are named as the magnetic_dipole disturbance names them (app.schemas.disturbances);
vectors (the magnet, the rod axes) are in body axes, as the disturbances' are. Unit conversion (deg -> rad)
happens here, once.
"""

import math
from typing import Literal

from pydantic import Field, field_validator, model_validator

from core.disturbances import models as dist

from .base import RequestModel, ResponseModel, vec3
from .disturbances import (
    FIELD_MODEL_DESCRIPTION,
    MAX_DIPOLE_A_M2,
    ArgLatitude0Deg,
    DipoleAxisRaDeg,
    FieldModel,
    FieldT,
    IgrfEpoch,
    InclinationDeg,
    RaanDeg,
    epoch_field,
    field_si,
)
from .picture import FORMAT_DESCRIPTION, ImageFormat, height_field, width_field

MAX_RODS = 8
"""Most hysteresis rods in one request (count)."""
MAX_ROD_VOLUME_M3 = 1e-3
MAX_COERCIVITY_A_M = 1e5
MIN_COERCIVITY_A_M = 1e-6
"""Below this the loop is a step (k = tan(pi Br / 2 Bs) / Hc overflows): apparent rods have ~1-100 A/m."""
MAX_FLUX_DENSITY_T = 3.0
MAX_ROD_SIZE_M = 10.0
MAX_LOOP_H_A_M = 1e5
"""Largest h_max of a traced loop (A/m): 10^4 times a soft rod's coercivity."""
MIN_LOOP_SAMPLES, MAX_LOOP_SAMPLES = 11, 100_001
"""Samples of a traced loop's H grid (count)."""
MU0 = 4e-7 * math.pi
"""Vacuum permeability (T m / A), as core uses it in H = B_along_axis / mu0."""

class RodParametersIn(RequestModel):
    """A hysteresis rod's Flatley-Henretty loop: B = (2 Bs / pi) atan(k (H -+ Hc)), k = tan(pi Br / (2 Bs)) / Hc.

    parameters apparent: coercivity_a_m, remanence_t and saturation_t are the rod's own loop (measured on the
    rod, shape included); material: they are the material's, and the rod's length and diameter give the
    apparent loop through the rod's demagnetising factor (docs/magnetics.md#apparent-and-material-values).
    """

    parameters: Literal["apparent", "material"] = Field(
        "apparent", description="apparent (the rod's measured loop, the default) or material (the material's loop, "
                                "made apparent with length_m and diameter_m) (code).")
    coercivity_a_m: float = Field(ge=MIN_COERCIVITY_A_M, le=MAX_COERCIVITY_A_M, strict=True,
                                  description="Coercive field Hc, where B = 0 on the limiting loop (A/m).")
    remanence_t: float = Field(gt=0, le=MAX_FLUX_DENSITY_T, strict=True,
                               description="Remanent flux density Br, B at H = 0 on the limiting loop (T); less than "
                                           "saturation_t.")
    saturation_t: float = Field(gt=0, le=MAX_FLUX_DENSITY_T, strict=True,
                                description="Saturation flux density Bs, the loop's asymptote (T).")
    length_m: float | None = Field(None, gt=0, le=MAX_ROD_SIZE_M, strict=True,
                                   description="material: the rod's length (m).")
    diameter_m: float | None = Field(None, gt=0, le=MAX_ROD_SIZE_M, strict=True,
                                     description="material: the rod's diameter (m), less than its length.")

    @model_validator(mode="after")
    def _consistent(self):
        if not self.remanence_t < self.saturation_t:
            raise ValueError(f"remanence_t must be less than saturation_t (the loop's atan reaches Br only below Bs); "
                             f"found remanence_t = {self.remanence_t:g} T >= saturation_t = {self.saturation_t:g} T")
        sizes = {"length_m": self.length_m, "diameter_m": self.diameter_m}
        if self.parameters == "material":
            missing = [k for k, v in sizes.items() if v is None]
            if missing:
                raise ValueError(f"material values need the rod's length_m and diameter_m (for its demagnetising "
                                 f"factor); found no {' and no '.join(missing)}")
            if not self.diameter_m < self.length_m:
                raise ValueError(f"a rod's diameter_m must be less than its length_m; found diameter_m = "
                                 f"{self.diameter_m:g} m >= length_m = {self.length_m:g} m")
        elif any(v is not None for v in sizes.values()):
            raise ValueError("length_m and diameter_m go with parameters material (apparent values already hold the "
                             "rod's shape); found parameters apparent")
        return self

    def si(self) -> dict:
        """The loop parameters in SI units, as core's rod model takes them (keywords)."""
        out = {"coercivity_a_m": self.coercivity_a_m, "remanence_t": self.remanence_t,
               "saturation_t": self.saturation_t}
        if self.parameters == "material":
            out.update(length_m=self.length_m, diameter_m=self.diameter_m)
        return out


class RodIn(RodParametersIn):
    """One hysteresis rod fixed in the body: its loop, its axis and its volume. Its moment is B V / mu0 along
    the axis, B following H = (field . axis) / mu0 on the loop."""

    axis: vec3(1e6) = Field(description="The rod's axis in body axes (dimensionless; normalised here, not zero).")
    volume_m3: float | None = Field(
        None, ge=0, le=MAX_ROD_VOLUME_M3, strict=True,
        description="The rod's volume V (m^3); 0 is no rod. Required with apparent values; with material values "
                    "pi d^2 L / 4 when absent.")

    @field_validator("axis")
    @classmethod
    def _axis(cls, v):
        norm = math.sqrt(sum(x * x for x in v))
        if not norm > 0.0:
            raise ValueError("a rod's axis must not be zero: expected a direction in body axes, found [0, 0, 0]")
        return [x / norm for x in v]

    @model_validator(mode="after")
    def _volume(self):
        if self.volume_m3 is None:
            if self.parameters == "apparent":
                raise ValueError("a rod with apparent values needs volume_m3 (m^3); found none")
            self.volume_m3 = math.pi * self.diameter_m ** 2 * self.length_m / 4.0
        return self


class MagneticFieldIn(RequestModel):
    """The Earth's field along a circular orbit, named as the magnetic_dipole disturbance names it (the same field
    definitions, app.schemas.disturbances); the simulator samples IGRF along the orbit and interpolates it."""

    field: FieldModel = Field("aligned_dipole", description=FIELD_MODEL_DESCRIPTION)
    inclination_deg: InclinationDeg
    raan_deg: RaanDeg = 0.0
    arg_latitude0_deg: ArgLatitude0Deg = 0.0
    epoch: IgrfEpoch = epoch_field()
    dipole_axis_ra_deg: DipoleAxisRaDeg = 0.0
    field_t: FieldT = dist.EARTH_DIPOLE_FIELD_T

    def field_si(self) -> dict:
        """The field's parameters in SI units (rad, T), as core's field models take them (keywords)."""
        return field_si(self)


class MagneticsIn(MagneticFieldIn):
    """Passive magnetic stabilisation: a permanent magnet and hysteresis rods in the Earth's field.

    The nonlinear model on circular orbits. No magnet (or a zero one) and no rods (or zero-volume ones) is no
    magnetics: the answer is the one without this block, byte for byte. Otherwise the series gain the field in
    body axes (`field_body_x_t`, ..) and each rod's `rod_<k>_b_t` and `rod_<k>_h_a_m` (k from 1, in the order
    given), and the torque columns include the magnetic torque.
    """

    magnet_a_m2: vec3(MAX_DIPOLE_A_M2) = Field(
        default_factory=lambda: [0.0, 0.0, 0.0],
        description="The permanent magnet's dipole moment in body axes (A m^2); zeros (no magnet) by default.")
    rods: list[RodIn] = Field(default_factory=list, max_length=MAX_RODS,
                              description=f"Hysteresis rods (at most {MAX_RODS}, count), each with its axis in body "
                                          "axes and its loop.")

    def active(self) -> bool:
        """A magnet or a rod with volume: anything that can turn the body."""
        return any(v != 0.0 for v in self.magnet_a_m2) or any(r.volume_m3 > 0.0 for r in self.rods)


SettlingReference = Literal["field", "lvlh"]


class SettlingIn(RequestModel):
    """When the motion settles: the first sample from which the angle stays within angle_deg to the end.

    reference field: the angle between a body axis (the magnet's by default) and the local field line; lvlh:
    the rotation angle of the body from LVLH, 2 acos |q0| (the sweeps' settled metric).
    """

    reference: SettlingReference = Field("field", description="field (a body axis against the local field) or "
                                                              "lvlh (the rotation from LVLH) (code).")
    angle_deg: float = Field(10.0, ge=1e-6, le=180, strict=True, description="The settling angle (deg).")
    axis: vec3(1e6) | None = Field(
        None, description="field: the body axis that settles along the field (dimensionless, normalised here); the "
                          "magnet's direction when absent.")

    @field_validator("axis")
    @classmethod
    def _axis(cls, v):
        if v is None:
            return v
        norm = math.sqrt(sum(x * x for x in v))
        if not norm > 0.0:
            raise ValueError("settling.axis must not be zero: expected a direction in body axes, found [0, 0, 0]")
        return [x / norm for x in v]

    @model_validator(mode="after")
    def _lvlh_has_no_axis(self):
        if self.reference == "lvlh" and self.axis is not None:
            raise ValueError("settling.axis goes with reference field (lvlh measures the whole rotation); found "
                             "reference lvlh with an axis")
        return self

    def settling_axis(self, magnetics: MagneticsIn | None) -> list[float] | None:
        """The body axis of a field settling (unit), or None for lvlh; ValueError when there is none to use."""
        if self.reference == "lvlh":
            return None
        if self.axis is not None:
            return self.axis
        magnet = None if magnetics is None else magnetics.magnet_a_m2
        norm = 0.0 if magnet is None else math.sqrt(sum(x * x for x in magnet))
        if norm == 0.0:
            raise ValueError("settling with reference field needs a body axis: expected settling.axis or a magnet "
                             "(magnetics.magnet_a_m2 not zero); found neither")
        return [x / norm for x in magnet]


class SweepSettlingIn(RequestModel):
    """Settling in a sweep: within the sweep's threshold_deg of the field line (the magnet's axis against the local
    field) or of LVLH; the summary gives the probability of settling within within_s."""

    reference: SettlingReference = Field("field", description="field (the magnet's axis against the local field) or "
                                                              "lvlh (the rotation from LVLH) (code).")
    within_s: float = Field(gt=0, le=1e12, strict=True,
                            description="A run counts as settled_within if it settles at or before this time (s).")


class SettlingOut(ResponseModel):
    """When the simulated motion settled within the angle."""

    reference: SettlingReference = Field(description="field or lvlh (code).")
    angle_deg: float = Field(description="The settling angle (deg).")
    axis: list[float] | None = Field(description="field: the unit body axis measured against the field "
                                                 "(dimensionless); null for lvlh.")
    settled: bool = Field(description="The angle stayed within angle_deg from some sample to the end.")
    settling_time_s: float | None = Field(description="The time of that sample (s); null if it never settled.")
    settling_time_days: float | None = Field(description="The same in days (days of 86400 s, count); null if not.")
    settling_time_orbits: float | None = Field(description="The same in orbital periods (orbits); null if not.")
    final_angle_deg: float | None = Field(description="The angle at the last sample (deg); null without samples.")


class RodOut(ResponseModel):
    """One rod as simulated: its unit axis, volume and apparent loop."""

    axis: list[float] = Field(description="The rod's unit axis in body axes (dimensionless).")
    volume_m3: float = Field(description="The rod's volume (m^3).")
    coercivity_a_m: float = Field(description="The apparent coercivity the model used (A/m).")
    remanence_t: float = Field(description="The apparent remanence the model used (T).")
    saturation_t: float = Field(description="The apparent saturation the model used (T).")


class MagneticsOut(ResponseModel):
    """What an active magnetics block simulated, and the series columns it added."""

    field: FieldModel = Field(description="The field model (code).")
    magnet_a_m2: list[float] = Field(description="The magnet's dipole in body axes (A m^2).")
    rods: list[RodOut] = Field(description="The rods in the order given; rod k (from 1) names `rod_<k>_*` columns.")
    columns: list[str] = Field(description="The series columns magnetics added, in order.")


class HysteresisLoopRequest(RequestModel):
    """A rod's loop traced by the simulator's own rod model: H from 0 up to +h_max, down to -h_max and up to
    +h_max again; the descending and ascending branches of that last cycle are returned on one H grid."""

    rod: RodParametersIn = Field(description="The rod's loop parameters (apparent, or material with its size).")
    h_max_a_m: float = Field(600.0, gt=0, le=MAX_LOOP_H_A_M, strict=True,
                             description=f"The field's amplitude (A/m), at most {MAX_LOOP_H_A_M:g}; above the "
                                         "coercivity for the limiting loop, below it a minor loop.")
    samples: int = Field(4001, ge=MIN_LOOP_SAMPLES, le=MAX_LOOP_SAMPLES, strict=True,
                         description=f"Points of the H grid from -h_max to +h_max (count), {MIN_LOOP_SAMPLES} to "
                                     f"{MAX_LOOP_SAMPLES}.")
    volume_m3: float | None = Field(None, gt=0, le=MAX_ROD_VOLUME_M3, strict=True,
                                    description="Optional: the rod's volume (m^3), for the energy per cycle "
                                                "loop_energy_j.")


class HysteresisLoopPlotRequest(HysteresisLoopRequest):
    """A /v1/magnetics/hysteresis-loop request, drawn: B against H, both branches."""

    format: ImageFormat | None = Field(None, description=FORMAT_DESCRIPTION)
    width_px: int = width_field(600)
    height_px: int = height_field(450)


class HysteresisLoopResponse(ResponseModel):
    """The traced loop (SI units)."""

    rod: dict = Field(description="The rod as given, with its defaults filled in.")
    coercivity_a_m: float = Field(description="The apparent coercivity the model used (A/m).")
    remanence_t: float = Field(description="The apparent remanence the model used (T).")
    saturation_t: float = Field(description="The apparent saturation the model used (T).")
    h_max_a_m: float = Field(description="The field's amplitude (A/m).")
    samples: int = Field(description="Points of each branch (count).")
    h_a_m: list[float] = Field(description="The H grid, -h_max to +h_max (A/m).")
    b_descending_t: list[float] = Field(description="B on the branch traced from +h_max down to -h_max (T).")
    b_ascending_t: list[float] = Field(description="B on the branch traced from -h_max up to +h_max (T).")
    loop_area_j_m3: float = Field(description="The loop's area, the integral of (B_desc - B_asc) dH: the energy "
                                              "the rod takes per cycle per unit volume (J/m^3).")
    limiting_area_j_m3: float = Field(
        description="The area between the analytic limiting branches from -h_max to +h_max (J/m^3): the traced loop "
                    "turns inside them near +-h_max, so its area is a little smaller.")
    loop_energy_j: float | None = Field(description="loop_area_j_m3 times volume_m3 (J); null without a volume.")


MAGNETICS_EXAMPLE = {
    "field": "igrf", "inclination_deg": 51.6, "epoch": "2024-03-20T06:00",
    "magnet_a_m2": [0.0, 0.0, 0.3],
    "rods": [{"axis": [1.0, 0.0, 0.0], "volume_m3": 7.5e-8, "coercivity_a_m": 12.0, "remanence_t": 0.004,
              "saturation_t": 0.027},
             {"axis": [0.0, 1.0, 0.0], "volume_m3": 7.5e-8, "coercivity_a_m": 12.0, "remanence_t": 0.004,
              "saturation_t": 0.027}],
}
"""A 3U CubeSat's magnet along body z and two rods across it (CSSWE-like values)."""

HYSTERESIS_LOOP_EXAMPLES = {
    "apparent": {
        "summary": "A rod's apparent loop (Hc 12 A/m, Br 0.004 T, Bs 0.027 T) between -600 and 600 A/m",
        "value": {"rod": {"coercivity_a_m": 12.0, "remanence_t": 0.004, "saturation_t": 0.027}, "h_max_a_m": 600.0,
                  "samples": 4001},
    },
    "material": {
        "summary": "HyMu-80 material values and a 95 mm x 1 mm rod: the apparent loop through its demagnetising "
                   "factor",
        "value": {"rod": {"parameters": "material", "coercivity_a_m": 1.59, "remanence_t": 0.35,
                          "saturation_t": 0.73, "length_m": 0.095, "diameter_m": 0.001},
                  "h_max_a_m": 600.0, "samples": 2001, "volume_m3": 7.5e-8},
    },
}
