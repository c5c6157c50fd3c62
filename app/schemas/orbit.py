"""The orbit of a request (converted to a core.orbit.Orbit in SI units) and of a response."""

import math
from typing import Any, Literal

from pydantic import ConfigDict, Field, model_validator

from core.constants import BODIES, MU_EARTH_M3_S2, R_EARTH_M
from core.errors import OrbitOutOfRangeError
from core.orbit import Orbit, circular_orbit, eccentric_orbit

from ..errors import RequestError
from .base import KM, KM3, RequestModel, ResponseModel, add_to_schema, given

CIRCULAR_SIZES = ("altitude_km", "radius_km", "period_s", "mean_motion_rad_s")
ORBIT_SIZES = CIRCULAR_SIZES + ("perigee_altitude_km",)
CIRCULAR_ORBIT = f"Circular orbit; exactly one of {', '.join(CIRCULAR_SIZES)}."
"""Description of an ``orbit`` field that takes a circular orbit."""
BodyName = Literal[tuple(BODIES)]  # type: ignore[valid-type]
"""Central bodies known by name (core.constants.BODIES; advertised by /v1/info)."""
BODY_CONSTANTS_KM = {name: {"mu_km3_s2": mu / KM3, "body_radius_km": r / KM} for name, (mu, r) in BODIES.items()}
"""Each named body's mu_km3_s2 (km^3/s^2) and body_radius_km (km), as an orbit states them."""


def _orbit_schema(schema: dict, cls) -> None:
    """The spec states what _one_size and _body_by_name check: exactly one size, a circular one with eccentricity 0
    (or none) and perigee_altitude_km for an eccentric orbit; body or mu_km3_s2 / body_radius_km, not both."""
    def alone(n):  # this size, and no other
        return {**given(n), "not": {"anyOf": [given(m) for m in ORBIT_SIZES if m != n]}}

    def circular(n):
        size = alone(n)
        return {**size, "properties": {**size["properties"], "eccentricity": {"maximum": 0}}}

    add_to_schema(schema, oneOf=[circular(n) for n in CIRCULAR_SIZES] + [alone("perigee_altitude_km")],
                  allOf=[{"not": given("body", n)} for n in ("mu_km3_s2", "body_radius_km")])


class OrbitIn(RequestModel):
    """Orbit about a point-mass central body (Earth by default). Give exactly one size."""

    model_config = ConfigDict(json_schema_extra=_orbit_schema)

    altitude_km: float | None = Field(
        None, gt=0, le=1e9, strict=True, description="Circular orbit altitude above the body's surface (km).",
        examples=[500.0],
    )
    radius_km: float | None = Field(
        None, gt=0, le=1e9, strict=True, description="Circular orbit radius from the body's centre (km)."
    )
    period_s: float | None = Field(None, gt=0, le=1e12, strict=True, description="Orbital period (s).")
    mean_motion_rad_s: float | None = Field(
        None, gt=0, le=10.0, strict=True, description="Mean motion n = sqrt(mu / R^3) (rad/s)."
    )
    mu_km3_s2: float = Field(
        MU_EARTH_M3_S2 / KM3, gt=0, le=1e12, strict=True,
        description="Gravitational parameter of the central body (km^3/s^2); Earth by default.",
    )
    body_radius_km: float = Field(
        R_EARTH_M / KM, ge=0, le=1e7, strict=True, description="Radius of the central body (km); Earth by default."
    )
    body: BodyName | None = Field(
        None,
        description=(
            "Central body by name (" + ", ".join(BODIES) + "; constants in /v1/info): sets mu_km3_s2 and "
            "body_radius_km. Give body or those two, not both."
        ),
        examples=["moon"],
    )
    eccentricity: float = Field(
        0.0, ge=0, lt=1, strict=True,
        description=(
            "Orbit eccentricity (dimensionless). Nonzero is accepted by /v1/simulate (linear: about the "
            "periodic pitch libration; nonlinear), /v1/linear-model, /v1/plots/time-history and /v1/eccentric/*; "
            "an eccentric orbit is sized by perigee_altitude_km."
        ),
    )
    perigee_altitude_km: float | None = Field(
        None, gt=0, le=1e9, strict=True, description="Perigee altitude above the body's surface (km)."
    )
    true_anomaly_deg: float = Field(
        0.0, ge=-1e6, le=1e6, strict=True,
        description="True anomaly at t = 0 (deg); no effect on a circular orbit.",
    )

    @model_validator(mode="before")
    @classmethod
    def _body_by_name(cls, data: Any) -> Any:
        """body sets mu_km3_s2 and body_radius_km; other values for them alongside it are refused.

        The body's own values are accepted with it, so a validated orbit dumped and read back
        (a stored sweep spec) validates again."""
        if not isinstance(data, dict) or not isinstance(data.get("body"), str) or data["body"] not in BODIES:
            return data  # no body, or one the field itself refuses
        constants = BODY_CONSTANTS_KM[data["body"]]
        clash = [f"{k} = {data[k]!r}" for k, v in constants.items() if k in data and data[k] != v]
        if clash:
            raise ValueError(
                f"give body or mu_km3_s2 / body_radius_km, not both: body {data['body']!r} sets mu_km3_s2 = "
                f"{constants['mu_km3_s2']:.10g} and body_radius_km = {constants['body_radius_km']:.10g}; "
                f"found {' and '.join(clash)}"
            )
        return {**data, **constants}

    @model_validator(mode="after")
    def _one_size(self):
        given = self.__dict__
        sizes = [name for name in ORBIT_SIZES if given[name] is not None]
        if self.eccentricity > 0:
            if sizes != ["perigee_altitude_km"]:
                raise ValueError(
                    f"an eccentric orbit (eccentricity {self.eccentricity:g}) is sized by perigee_altitude_km "
                    f"alone; found {', '.join(sizes) or 'none'}"
                )
        elif len(sizes) != 1:
            raise ValueError(
                "give exactly one of altitude_km, radius_km, period_s, mean_motion_rad_s; found "
                + (", ".join(sizes) if sizes else "none")
            )
        if self.radius_km is not None and not self.radius_km > self.body_radius_km:
            raise ValueError(
                f"radius_km = {self.radius_km:.10g} must exceed body_radius_km = {self.body_radius_km:.10g}"
            )
        return self

    def to_core(self, allow_eccentric: bool = False) -> Orbit:
        """core.orbit.Orbit in SI units. Eccentric orbits only where the endpoint supports them."""
        mu = self.mu_km3_s2 * KM3
        rb = self.body_radius_km * KM
        if self.eccentricity > 0 and not allow_eccentric:
            raise RequestError(
                "eccentric orbits are supported by /v1/simulate, /v1/linear-model, /v1/plots/time-history and "
                "/v1/eccentric/*, not here; expected "
                f"eccentricity 0, found {self.eccentricity:g}",
                field="orbit.eccentricity",
            )
        try:
            if self.perigee_altitude_km is not None:
                orbit = eccentric_orbit(
                    eccentricity=self.eccentricity,
                    perigee_altitude_m=self.perigee_altitude_km * KM,
                    true_anomaly0_rad=math.radians(self.true_anomaly_deg),
                    mu_m3_s2=mu,
                    body_radius_m=rb,
                )
            else:
                orbit = circular_orbit(
                    altitude_m=None if self.altitude_km is None else self.altitude_km * KM,
                    radius_m=None if self.radius_km is None else self.radius_km * KM,
                    period_s=self.period_s,
                    mean_motion_rad_s=self.mean_motion_rad_s,
                    mu_m3_s2=mu,
                    body_radius_m=rb,
                )
        except OrbitOutOfRangeError:  # say it in the request's own units
            size = next(name for name in ORBIT_SIZES if getattr(self, name) is not None)
            raise RequestError(
                f"mu_km3_s2 = {self.mu_km3_s2:g} with {size} = {getattr(self, size):g} and body_radius_km = "
                f"{self.body_radius_km:g} gives no finite mean motion and period (floating-point range exceeded); "
                "check the units",
                field="orbit",
            ) from None
        return orbit


def upper_bound(name: str) -> float:
    """The le bound of an OrbitIn field (in the field's unit), for models that take the same quantity."""
    return next(m.le for m in OrbitIn.model_fields[name].metadata if hasattr(m, "le"))


SIZE_LIMITS = {name: upper_bound(name) for name in CIRCULAR_SIZES}
"""Upper bound of each circular size (km, km, s, rad/s): OrbitIn's, for sizes checked in bulk."""


class OrbitOut(ResponseModel):
    """The orbit the computation used."""

    eccentricity: float = Field(description="Eccentricity (dimensionless); 0 for a circular orbit.")
    semi_major_axis_km: float = Field(description="Semi-major axis; the radius of a circular orbit (km).")
    altitude_km: float = Field(description="Altitude of a circular orbit, or of perigee (km).")
    period_s: float = Field(description="Orbital period (s).")
    mean_motion_rad_s: float = Field(description="Mean motion n = sqrt(mu / a^3) (rad/s).")
    mu_km3_s2: float = Field(description="Gravitational parameter of the central body (km^3/s^2).")
    body_radius_km: float = Field(description="Radius of the central body (km).")

    @classmethod
    def from_core(cls, orbit: Orbit) -> "OrbitOut":
        return cls(**orbit_fields(orbit))


def orbit_fields(orbit: Orbit) -> dict:
    """The fields of OrbitOut for a core Orbit (SI to km once, here), in the model's order."""
    return {
        "eccentricity": orbit.eccentricity,
        "semi_major_axis_km": orbit.semi_major_axis_m / KM,
        "altitude_km": orbit.altitude_m / KM,
        "period_s": orbit.period_s,
        "mean_motion_rad_s": orbit.mean_motion_rad_s,
        "mu_km3_s2": orbit.mu_m3_s2 / KM3,
        "body_radius_km": orbit.body_radius_m / KM,
    }
