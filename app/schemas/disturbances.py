"""Disturbance torques (the `disturbances` list) and the /v1/pointing-budget request and response models.

Each item has a `kind` and an optional `name` for the reports. Unit conversion (deg -> rad) happens
here, once: `to_core(orbit)` returns the core.disturbances.models model in SI units. Vectors are in body
axes unless the kind ends in _lvlh: the principal axes of the given inertia, or, in /v1/simulate with
body_axes given, the given (structure) axes (turned by core.disturbances.models.in_principal_axes).
"""

import math
from typing import Annotated, Literal

from pydantic import AfterValidator, ConfigDict, Field, field_validator, model_validator

from core._validate import utc_datetime64
from core.disturbances import models as dist
from core.disturbances.atmosphere import AP_RANGE, DEFAULT_DATE, F107_RANGE_SFU, F107A_RANGE_SFU, Atmosphere
from core.errors import InputError
from core.pointing.sources import random_body_torque, with_scale

from ..errors import RequestError
from .base import RequestModel, add_to_schema, exactly_one, given, vec3
from .pointing_statistics import ScaleIn

MAX_DISTURBANCES = 20
"""Most disturbance items in one request (count)."""
MAX_TORQUE_N_M = 1e3
MAX_DIPOLE_A_M2 = 1e4
MAX_LENGTH_M = 1e3
MAX_AREA_M2 = 1e4
MAX_PLATES = 100
MAX_NONLINEAR_ORBITS = 20
"""Most orbits the nonlinear check may integrate (count); ~0.1 s per orbit."""

Name = Annotated[str, Field(min_length=1, max_length=60, pattern=r"^[^\x00-\x1f\x7f]+$")]

ISO_DATE_TIME_PATTERN = (
    r"^([1-9][0-9]{3}|0[1-9][0-9]{2}|00[1-9][0-9]|000[1-9])-(0[1-9]|1[0-2])-(0[1-9]|[12][0-9]|3[01])"
    r"([T ]([01][0-9]|2[0-3])(:[0-5][0-9](:[0-5][0-9]([.,][0-9]+)?)?)?(Z|[+-]([01][0-9]|2[0-3])(:?[0-5][0-9])?)?)?$"
)
"""The ISO 8601 date-times core._validate.utc_datetime64 reads (years 0001 to 9999, as Python's datetime), as the
spec's pattern (a generated client or fuzzer meets it); the validator also refuses the days a month does not have."""


def date_time_field(default: str, description: str):
    """An ISO 8601 date-time string field; its pattern is declared in the spec and checked by utc_datetime64
    (the plain message), not by pydantic's pattern check."""
    return Field(default, max_length=40, description=description,
                 json_schema_extra={"pattern": ISO_DATE_TIME_PATTERN})


def checked_date_time(value: str, example: str) -> str:
    """value unchanged if it is an ISO 8601 date-time; else ValueError saying what was expected."""
    try:
        utc_datetime64(value, None, example)
    except InputError as exc:
        raise ValueError(str(exc)) from None
    return value


# --- the Earth's field along the orbit: named once, for the magnetic_dipole disturbance and the magnetics block

FieldModel = Literal["aligned_dipole", "tilted_dipole", "igrf"]
FIELD_MODEL_DESCRIPTION = (
    "aligned_dipole: axis along the rotation axis; tilted_dipole: tilted by the IGRF-13 2020 dipole's 9.4 deg "
    "towards right ascension dipole_axis_ra_deg, held fixed in inertial space; igrf: the full IGRF (ppigrf, degree "
    "13) at epoch, the Earth turning under the orbit (code).")
InclinationDeg = Annotated[float, Field(ge=0, le=180, strict=True, description="Orbit inclination (deg).")]
RaanDeg = Annotated[float, Field(ge=-360, le=360, strict=True,
                                 description="Right ascension of the ascending node (deg).")]
ArgLatitude0Deg = Annotated[float, Field(ge=-360, le=360, strict=True,
                                         description="Argument of latitude at t = 0 (deg); u = u0 + n t.")]
DipoleAxisRaDeg = Annotated[float, Field(ge=-360, le=360, strict=True, description=(
    "tilted_dipole: right ascension the dipole axis leans towards (deg)."))]
FieldT = Annotated[float, Field(ge=0, le=1e-2, strict=True, description=(
    "Dipoles: equatorial field at 6371.2 km (T, kg A^-1 s^-2); IGRF-13 2020's by default."))]
EPOCH_EXAMPLE = "2020-01-01T00:00"
IgrfEpoch = Annotated[str, AfterValidator(lambda value: checked_date_time(value, EPOCH_EXAMPLE))]


def epoch_field():
    """The igrf epoch, as both field-model users declare it."""
    return date_time_field(EPOCH_EXAMPLE, f"igrf: epoch of t = 0, ISO 8601 date-time, UTC or with a zone (Z, "
                                          f"+HH:MM), {dist.IGRF_DATES[0]} to {dist.IGRF_DATES[1]}; sets the "
                                          "coefficients and GMST.")


def field_si(m) -> dict:
    """A field model's parameters (a model with the fields above) in SI units (rad, T), as core takes them."""
    return {"field": m.field, "inclination_rad": math.radians(m.inclination_deg),
            "raan_rad": math.radians(m.raan_deg), "arg_latitude0_rad": math.radians(m.arg_latitude0_deg),
            "epoch": m.epoch, "axis_longitude_rad": math.radians(m.dipole_axis_ra_deg), "field_t": m.field_t}


class _Item(RequestModel):
    name: Name | None = Field(None, description="Label of the source in the reports; `<kind> <index>` by default.")
    scale: ScaleIn | None = Field(
        None, description="The torque's amplitude factor across the ensemble (dimensionless): uniform (low, high) "
        "or normal (mean, std); absent: 1. Read by /v1/pointing-budget statistics and /v1/sweeps (a draw per run).")


class ConstantTorqueIn(_Item):
    """A constant torque, fixed in body axes (constant_body) or in LVLH axes (constant_lvlh)."""

    kind: Literal["constant_body", "constant_lvlh"] = Field(description="constant_body or constant_lvlh (code).")
    torque_n_m: vec3(MAX_TORQUE_N_M) = Field(description="Torque components x, y, z (N m).")

    def to_core(self, orbit, name):
        return dist.constant_torque(self.torque_n_m, frame=self.kind.split("_")[1], name=name)


class HarmonicTorqueIn(_Item):
    """An orbit harmonic: cos_n_m cos(k n t) + sin_n_m sin(k n t), in body or LVLH axes."""

    kind: Literal["harmonic_body", "harmonic_lvlh"] = Field(description="harmonic_body or harmonic_lvlh (code).")
    harmonic: int = Field(ge=1, le=dist.MAX_HARMONIC, strict=True,
                          description=f"k, the multiple of the orbit rate n (count), 1 to {dist.MAX_HARMONIC}.")
    cos_n_m: vec3(MAX_TORQUE_N_M) = Field(description="Torque amplitude multiplying cos(k n t) (N m).")
    sin_n_m: vec3(MAX_TORQUE_N_M) = Field(description="Torque amplitude multiplying sin(k n t) (N m).")

    def to_core(self, orbit, name):
        return dist.harmonic_torque(self.harmonic, self.cos_n_m, self.sin_n_m, frame=self.kind.split("_")[1],
                                    name=name)


class PlateIn(RequestModel):
    """One flat plate: its front faces the flow when normal . velocity > 0."""

    area_m2: float = Field(ge=0, le=MAX_AREA_M2, strict=True, description="Plate area (m^2).")
    normal: vec3(1e6) = Field(description="Outward normal in body axes (dimensionless; normalised here).")
    center_m: vec3(MAX_LENGTH_M) = Field(description="Plate centre from the centre of mass, body axes (m).")


class AtmosphereIn(RequestModel):
    """NRLMSIS 2.1 (pymsis) at the orbit altitude, one point and time, with explicit activity."""

    f107_sfu: float = Field(150.0, ge=F107_RANGE_SFU[0], le=F107_RANGE_SFU[1], strict=True,
                            description="F10.7 of the previous day (sfu, a dimensionless index), "
                                        f"{F107_RANGE_SFU[0]:g} to {F107_RANGE_SFU[1]:g}: the range NRLMSIS is valid "
                                        "for.")
    f107a_sfu: float = Field(150.0, ge=F107A_RANGE_SFU[0], le=F107A_RANGE_SFU[1], strict=True,
                             description="81-day average F10.7 (sfu, a dimensionless index), "
                                         f"{F107A_RANGE_SFU[0]:g} to {F107A_RANGE_SFU[1]:g}.")
    ap: float = Field(4.0, ge=AP_RANGE[0], le=AP_RANGE[1], strict=True,
                      description="Daily Ap index (dimensionless, nT-equivalent).")
    date: str = date_time_field(DEFAULT_DATE, "Epoch, ISO 8601 date-time: UTC, or with a zone (Z, +HH:MM); sets "
                                              "the season and local solar time.")
    latitude_deg: float = Field(0.0, ge=-90, le=90, strict=True, description="Geodetic latitude (deg).")
    longitude_deg: float = Field(0.0, ge=-360, le=360, strict=True, description="Longitude (deg).")

    @field_validator("date")
    @classmethod
    def _date(cls, value):
        return checked_date_time(value, DEFAULT_DATE)


def _aerodynamic_schema(schema: dict, cls) -> None:
    """What _one_of_each checks, stated in the spec."""
    add_to_schema(schema, oneOf=exactly_one("density_kg_m3", "atmosphere"), allOf=[
        {"oneOf": exactly_one("plates", "projected_areas_m2")}, {"not": given("plates", "cp_offset_m")},
        {"properties": {"projected_areas_m2": {"anyOf": [{"type": "null"}, {"items": {"minimum": 0}}]}}}])


class AerodynamicIn(_Item):
    """Drag torque: flat plates, or a box's projected face areas with a centre-of-pressure offset.

    The flow is the circular orbital velocity along LVLH y (atmosphere at rest in inertial space).
    Density is given (density_kg_m3) or comes from NRLMSIS (atmosphere), held along the orbit.
    """

    model_config = ConfigDict(json_schema_extra=_aerodynamic_schema)

    kind: Literal["aerodynamic"] = Field(description="aerodynamic (code).")
    drag_coefficient: float = Field(2.2, gt=0, le=10, strict=True, description="Cd (dimensionless).")
    density_kg_m3: float | None = Field(None, ge=0, le=1e-3, strict=True,
                                        description="Atmospheric density (kg/m^3); or give atmosphere.")
    atmosphere: AtmosphereIn | None = Field(
        None, description="Instead of density_kg_m3: NRLMSIS at the orbit altitude.")
    plates: list[PlateIn] | None = Field(None, min_length=1, max_length=MAX_PLATES,
                                         description=f"Flat plates (at most {MAX_PLATES}, count); "
                                                     "or projected_areas_m2.")
    projected_areas_m2: vec3(MAX_AREA_M2) | None = Field(
        None, description="Box: areas of the faces normal to body x, y, z (m^2); or plates.")
    cp_offset_m: vec3(MAX_LENGTH_M) | None = Field(
        None, description="Box: centre of pressure from the centre of mass, body axes (m); zeros by default.")

    @model_validator(mode="after")
    def _one_of_each(self):
        if (self.density_kg_m3 is None) == (self.atmosphere is None):
            raise ValueError("give exactly one of density_kg_m3 and atmosphere")
        if (self.plates is None) == (self.projected_areas_m2 is None):
            raise ValueError("give exactly one of plates and projected_areas_m2")
        if self.plates is not None and self.cp_offset_m is not None:
            raise ValueError("cp_offset_m goes with projected_areas_m2; each plate has its own center_m")
        if any(a < 0 for a in self.projected_areas_m2 or ()):
            raise ValueError("projected_areas_m2 must be >= 0")
        return self

    def to_core(self, orbit, name):
        """The core model: with atmosphere, core.disturbances resolves the density at the orbit (NRLMSIS)."""
        plates = None if self.plates is None else [(p.area_m2, p.normal, p.center_m) for p in self.plates]
        a = self.atmosphere
        atmosphere = None if a is None else Atmosphere(a.f107_sfu, a.f107a_sfu, a.ap, a.latitude_deg, a.longitude_deg,
                                                        a.date)
        return dist.aerodynamic_torque(density_kg_m3=self.density_kg_m3, drag_coefficient=self.drag_coefficient,
                                       plates=plates, projected_areas_m2=self.projected_areas_m2,
                                       cp_offset_m=self.cp_offset_m, name=name, atmosphere=atmosphere, orbit=orbit)


class MagneticDipoleIn(_Item):
    """A residual dipole (body axes) in the Earth's centred dipole field along the orbit: torque m x B."""

    kind: Literal["magnetic_dipole"] = Field(description="magnetic_dipole (code).")
    dipole_a_m2: vec3(MAX_DIPOLE_A_M2) = Field(description="Residual magnetic dipole in body axes (A m^2).")
    inclination_deg: InclinationDeg
    raan_deg: RaanDeg = 0.0
    arg_latitude0_deg: ArgLatitude0Deg = 0.0
    field: FieldModel = Field("aligned_dipole", description=FIELD_MODEL_DESCRIPTION)
    epoch: IgrfEpoch = epoch_field()
    dipole_axis_ra_deg: DipoleAxisRaDeg = 0.0
    field_t: FieldT = dist.EARTH_DIPOLE_FIELD_T

    def to_core(self, orbit, name):
        p = field_si(self)
        if self.field == "igrf":
            return dist.igrf_magnetic_torque(
                self.dipole_a_m2, inclination_rad=p["inclination_rad"], raan_rad=p["raan_rad"],
                arg_latitude0_rad=p["arg_latitude0_rad"], epoch=self.epoch, name=name)
        tilt = dist.EARTH_DIPOLE_TILT_RAD if self.field == "tilted_dipole" else 0.0
        return dist.magnetic_dipole_torque(
            self.dipole_a_m2, inclination_rad=p["inclination_rad"], raan_rad=p["raan_rad"],
            arg_latitude0_rad=p["arg_latitude0_rad"], field_t=self.field_t, tilt_rad=tilt,
            axis_longitude_rad=p["axis_longitude_rad"], name=name)


MAX_PSD_N2_M2_PER_HZ = 1e-2
MAX_CORNER_HZ = 1e3


class RandomBodyIn(_Item):
    """Stationary Gaussian torque noise in body axes with one-sided PSD S per axis (the variance in a band
    [f1, f2] is S (f2 - f1)); with corner_frequency_hz, first-order (Markov) noise of that low-frequency PSD."""

    kind: Literal["random_body"] = Field(description="random_body (code).")
    psd_n2_m2_per_hz: vec3(MAX_PSD_N2_M2_PER_HZ) = Field(
        description="One-sided power spectral density of the torque about body x, y, z, each >= 0 (N^2 m^2 / Hz).")
    corner_frequency_hz: float | None = Field(
        None, gt=0, le=MAX_CORNER_HZ, strict=True,
        description="Corner frequency of first-order noise (Hz, 1/s); null: white noise.")

    @model_validator(mode="after")
    def _nonnegative(self):
        if any(v < 0 for v in self.psd_n2_m2_per_hz):
            raise ValueError(f"psd_n2_m2_per_hz must be >= 0 on every axis, found {self.psd_n2_m2_per_hz}")
        return self

    def to_core(self, orbit, name):
        return random_body_torque(self.psd_n2_m2_per_hz, self.corner_frequency_hz, name=name)


Disturbance = Annotated[ConstantTorqueIn | HarmonicTorqueIn | AerodynamicIn | MagneticDipoleIn | RandomBodyIn,
                        Field(discriminator="kind")]

ENSEMBLE_ONLY = ("a random_body torque and a scale describe an ensemble: /v1/pointing-budget (statistics) and "
                 "/v1/sweeps take them")


def core_disturbances(items, orbit, ensemble: bool = False) -> list:
    """The request's disturbances as core.disturbances.models models (SI units); random_body as
    core.pointing.sources.RandomBodyTorque and a scale attached (with_scale) when ensemble. Without ensemble
    (one deterministic run: /v1/simulate), a random_body torque or a scale is refused with RequestError."""
    out = []
    for i, d in enumerate(items):
        if not ensemble and (d.kind == "random_body" or d.scale is not None):
            found = "kind random_body" if d.kind == "random_body" else "a scale"
            raise RequestError(f"disturbances[{i}]: {ENSEMBLE_ONLY}; found {found}", field=f"disturbances.{i}")
        model = d.to_core(orbit, d.name or f"{d.kind} {i}")
        out.append(model if d.scale is None else with_scale(model, d.scale.to_core()))
    return out
