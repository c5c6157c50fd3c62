"""Keplerian orbits: size from altitude, radius, period or mean motion; Kepler's equation.

SI units throughout (m, s, rad, m^3/s^2). The central body defaults to Earth.
"""

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from core._records import frozen_dataclass
from core._types import FloatArray, Real
from core._validate import finite_float, positive_float
from core.constants import MU_EARTH_M3_S2, R_EARTH_M
from core.errors import OrbitNotPhysicalError, OrbitOutOfRangeError

KEPLER_TOL = 1e-15
"""Newton iterations on Kepler's equation stop when |dE| < KEPLER_TOL (rad)."""


@frozen_dataclass
class Orbit:
    """A Keplerian orbit about a point-mass central body.

    Attributes
    ----------
    semi_major_axis_m : float  Semi-major axis a (m); the radius of a circular orbit.
    eccentricity : float  e in [0, 1).
    mu_m3_s2 : float  Gravitational parameter of the central body (m^3/s^2).
    body_radius_m : float  Radius of the central body (m).
    true_anomaly0_rad : float  True anomaly at t = 0 (rad); angles of LVLH are measured from it.
    """

    semi_major_axis_m: float
    eccentricity: float = 0.0
    mu_m3_s2: float = MU_EARTH_M3_S2
    body_radius_m: float = R_EARTH_M
    true_anomaly0_rad: float = 0.0

    @property
    def mean_motion_rad_s(self) -> float:
        """n = sqrt(mu / a^3) (rad/s)."""
        return math.sqrt(self.mu_m3_s2 / self.semi_major_axis_m**3)

    @property
    def period_s(self) -> float:
        """Orbital period 2 pi / n (s)."""
        return 2.0 * math.pi / self.mean_motion_rad_s

    @property
    def is_circular(self) -> bool:
        return self.eccentricity == 0.0

    @property
    def perigee_radius_m(self) -> float:
        return self.semi_major_axis_m * (1.0 - self.eccentricity)

    @property
    def apogee_radius_m(self) -> float:
        return self.semi_major_axis_m * (1.0 + self.eccentricity)

    @property
    def altitude_m(self) -> float:
        """Altitude of a circular orbit, or of perigee (m)."""
        return self.perigee_radius_m - self.body_radius_m

    @property
    def semi_latus_rectum_m(self) -> float:
        return self.semi_major_axis_m * (1.0 - self.eccentricity**2)


def _central_body(mu_m3_s2, body_radius_m):
    mu = positive_float(mu_m3_s2, "mu_m3_s2", OrbitNotPhysicalError)
    rb = finite_float(body_radius_m, "body_radius_m", OrbitNotPhysicalError)
    if rb < 0:
        raise OrbitNotPhysicalError(f"body_radius_m must be >= 0, found {rb:g}")
    return mu, rb


CIRCULAR_SIZE_NAMES = ("altitude_m", "radius_m", "period_s", "mean_motion_rad_s")
"""The sizes a circular orbit can be given by (SI)."""


def _radius_from_size(name, value, mu, rb):
    """Orbit radius (m) of a circular orbit of the given size: floats or arrays alike.

    altitude h: R = R_body + h; period T: R = (mu (T / 2 pi)^2)^(1/3); mean motion n: R = (mu / n^2)^(1/3)
    (from n = sqrt(mu / R^3) = 2 pi / T).
    """
    if name == "altitude_m":
        return rb + value
    if name == "radius_m":
        return value
    if name == "period_s":
        return (mu * (value / (2.0 * math.pi)) ** 2) ** (1.0 / 3.0)
    return (mu / value**2) ** (1.0 / 3.0)


def _radius_or_nan(name, value, mu, rb):
    """_radius_from_size for floats, NaN when it under- or overflows (refused by _checked)."""
    try:
        return _radius_from_size(name, value, mu, rb)
    except (ZeroDivisionError, OverflowError):
        return math.nan


def circular_orbit(
    *,
    altitude_m: float | None = None,
    radius_m: float | None = None,
    period_s: float | None = None,
    mean_motion_rad_s: float | None = None,
    mu_m3_s2: float = MU_EARTH_M3_S2,
    body_radius_m: float = R_EARTH_M,
) -> Orbit:
    """Circular orbit from exactly one of altitude, radius, period or mean motion.

    Parameters
    ----------
    altitude_m : float  Height above the body's surface (m).
    radius_m : float  Orbit radius R = body radius + altitude (m).
    period_s : float  Orbital period (s).
    mean_motion_rad_s : float  n = sqrt(mu / R^3) (rad/s).
    mu_m3_s2, body_radius_m : float  Central body (Earth by default).

    Raises
    ------
    OrbitNotPhysicalError  if not exactly one size is given, or the orbit lies inside the body.
    """
    mu, rb = _central_body(mu_m3_s2, body_radius_m)
    sizes = (altitude_m, radius_m, period_s, mean_motion_rad_s)
    given = [(k, v) for k, v in zip(CIRCULAR_SIZE_NAMES, sizes, strict=True) if v is not None]
    if len(given) != 1:
        names = ", ".join(k for k, _ in given) or "none"
        raise OrbitNotPhysicalError(
            "give exactly one of altitude_m, radius_m, period_s, mean_motion_rad_s; found " + names
        )
    (name, value), = given
    if name in ("altitude_m", "radius_m"):
        size = finite_float(value, name, OrbitNotPhysicalError)
    else:
        size = positive_float(value, name, OrbitNotPhysicalError)
    radius = _radius_or_nan(name, size, mu, rb)
    if not math.isfinite(radius):
        raise OrbitOutOfRangeError(
            f"orbit out of range: expected a finite positive mean motion and period, found {name} = "
            f"{float(value):.6g}, whose orbit radius under- or overflows"
        )
    if not radius > rb:
        raise OrbitNotPhysicalError(
            f"orbit radius must exceed the body radius {rb:.6g} m, found {radius:.6g} m (from {name})"
        )
    return _checked(Orbit(semi_major_axis_m=radius, eccentricity=0.0, mu_m3_s2=mu, body_radius_m=rb), name)


@dataclass(frozen=True)
class CircularOrbits:
    """Many circular orbits about one central body, one per row (see :func:`mean_motion_from_sizes`).

    Attributes
    ----------
    radius_m : (N,) float  Orbit radius R (m); NaN where the size is not a finite number.
    mean_motion_rad_s : (N,) float  n = sqrt(mu / R^3) (rad/s); NaN on an invalid row.
    valid : (N,) bool  True where the row is a circular orbit outside the body with a finite
        positive mean motion and period (what :func:`circular_orbit` accepts).
    """

    radius_m: np.ndarray
    mean_motion_rad_s: np.ndarray
    valid: np.ndarray


def mean_motion_from_sizes(size: str, values: ArrayLike, mu_m3_s2: float = MU_EARTH_M3_S2,
                           body_radius_m: float = R_EARTH_M) -> CircularOrbits:
    """Mean motion of many circular orbits, each given by a size of the same kind, vectorised.

    The maths of :func:`circular_orbit` on arrays; a row it would refuse is marked invalid
    instead of raising, so the other rows are answered.

    Parameters
    ----------
    size : str  One of CIRCULAR_SIZE_NAMES: altitude_m, radius_m, period_s, mean_motion_rad_s.
    values : (N,) array  The size of each row (m, m, s or rad/s).
    mu_m3_s2 : float  Gravitational parameter of the central body (m^3/s^2); Earth by default.
    body_radius_m : float  Radius of the central body (m); Earth by default.

    Returns
    -------
    CircularOrbits

    Raises
    ------
    OrbitNotPhysicalError  if size is not one of CIRCULAR_SIZE_NAMES, or the central body is not physical.
    """
    if size not in CIRCULAR_SIZE_NAMES:
        raise OrbitNotPhysicalError(f"size must be one of {', '.join(CIRCULAR_SIZE_NAMES)}, found {size!r}")
    mu, rb = _central_body(mu_m3_s2, body_radius_m)
    v = np.asarray(values, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore", under="ignore"):
        ok = np.isfinite(v) if size in ("altitude_m", "radius_m") else np.isfinite(v) & (v > 0)
        radius = np.where(np.isfinite(v), _radius_from_size(size, v, mu, rb), np.nan)
        n = np.sqrt(mu / radius**3)
        ok &= np.isfinite(radius) & (radius > rb) & np.isfinite(n) & (n > 0) & np.isfinite(2.0 * math.pi / n)
    return CircularOrbits(radius_m=radius, mean_motion_rad_s=np.where(ok, n, np.nan), valid=ok)


def _checked(orbit, name):
    """Refuse an orbit whose mean motion or period is not a finite positive float.

    Extreme but finite inputs (mu or n near the smallest float, a near the largest) make
    a^3, mu / n^2 or 2 pi / n under- or overflow; say so instead of dividing by zero.
    """
    a = orbit.semi_major_axis_m
    try:
        n = orbit.mean_motion_rad_s
        period = orbit.period_s
    except (ZeroDivisionError, OverflowError):
        n = period = math.nan
    if not (math.isfinite(a) and math.isfinite(n) and n > 0 and math.isfinite(period)):
        raise OrbitOutOfRangeError(
            f"orbit out of range: expected a finite positive mean motion and period, found semi-major axis "
            f"{a:.6g} m and mean motion {n:.6g} rad/s (from {name})"
        )
    return orbit


def eccentric_orbit(
    *,
    eccentricity: float,
    perigee_altitude_m: float | None = None,
    perigee_radius_m: float | None = None,
    semi_major_axis_m: float | None = None,
    true_anomaly0_rad: float = 0.0,
    mu_m3_s2: float = MU_EARTH_M3_S2,
    body_radius_m: float = R_EARTH_M,
) -> Orbit:
    """Elliptic orbit from e and exactly one of perigee altitude, perigee radius or a (m)."""
    mu, rb = _central_body(mu_m3_s2, body_radius_m)
    e = finite_float(eccentricity, "eccentricity", OrbitNotPhysicalError)
    if not 0.0 <= e < 1.0:
        raise OrbitNotPhysicalError(f"eccentricity must be in [0, 1), found {e:g}")
    nu0 = finite_float(true_anomaly0_rad, "true_anomaly0_rad", OrbitNotPhysicalError)
    given = {
        k: v
        for k, v in dict(
            perigee_altitude_m=perigee_altitude_m, perigee_radius_m=perigee_radius_m,
            semi_major_axis_m=semi_major_axis_m,
        ).items()
        if v is not None
    }
    if len(given) != 1:
        names = ", ".join(given) or "none"
        raise OrbitNotPhysicalError(
            "give exactly one of perigee_altitude_m, perigee_radius_m, semi_major_axis_m; found " + names
        )
    (name, value), = given.items()
    v = finite_float(value, name, OrbitNotPhysicalError)
    if name == "perigee_altitude_m":
        a = (rb + v) / (1.0 - e)
    elif name == "perigee_radius_m":
        a = v / (1.0 - e)
    else:
        a = v
    rp = a * (1.0 - e)
    if not rp > rb:
        raise OrbitNotPhysicalError(
            f"perigee radius must exceed the body radius {rb:.6g} m, found {rp:.6g} m (from {name})"
        )
    orbit = Orbit(semi_major_axis_m=a, eccentricity=e, mu_m3_s2=mu, body_radius_m=rb, true_anomaly0_rad=nu0)
    return _checked(orbit, name)


def _align(x: FloatArray, ref: FloatArray) -> FloatArray:
    """x moved by whole turns to the revolution of ref: x - ref in [-pi, pi] (rad).

    The true, eccentric and mean anomalies of one instant lie in the same half-revolution
    [j pi, (j + 1) pi], so they differ by less than pi; the half-angle formulas' branch index
    round(angle / 2 pi) can slip by one where the angle is an odd multiple of pi (apogee: rounding
    decides on which side of pi / 2 the half-angle falls), and this puts such a value back.
    """
    return x + 2.0 * np.pi * np.round((ref - x) / (2.0 * np.pi))


def eccentric_from_true(nu: Real, e: float) -> Real:
    """Eccentric anomaly E (rad) of true anomaly nu (rad), continuous across revolutions (|E - nu| < pi)."""
    nu = np.asarray(nu, dtype=float)
    half = 0.5 * nu
    k = np.round(half / np.pi)
    r = half - k * np.pi  # in [-pi/2, pi/2]
    big_e = 2.0 * np.arctan(np.sqrt((1.0 - e) / (1.0 + e)) * np.tan(r))
    return _align(big_e + 2.0 * np.pi * k, nu)


def solve_kepler(mean_anomaly: Real, e: float) -> Real:
    """Eccentric anomaly E from M = E - e sin E (Newton, vectorised, |dE| < KEPLER_TOL).

    M is reduced to [-pi, pi] first and the revolutions are added back, so E is continuous.
    """
    m = np.asarray(mean_anomaly, dtype=float)
    k = np.round(m / (2.0 * np.pi))
    mr = m - 2.0 * np.pi * k
    big_e = mr + e * np.sin(mr) if e < 0.8 else np.pi * np.sign(mr)
    for _ in range(60):
        d = (big_e - e * np.sin(big_e) - mr) / (1.0 - e * np.cos(big_e))
        big_e = big_e - d
        if np.all(np.abs(d) < KEPLER_TOL):
            break
    return big_e + 2.0 * np.pi * k


def true_anomaly_at(orbit: Orbit, t_s: Real) -> Real:
    """True anomaly nu(t) (rad), continuous (not wrapped), with nu(0) = orbit.true_anomaly0_rad.

    Eccentric orbits (docs/physics.md#true-anomaly): nu from E by the half-angle formula, then put on
    the mean anomaly's revolution (nu - M in [-pi, pi]), so nu(t) is continuous and increasing also at
    apogee samples.
    """
    t = np.asarray(t_s, dtype=float)
    e = orbit.eccentricity
    n = orbit.mean_motion_rad_s
    if e == 0.0:
        return orbit.true_anomaly0_rad + n * t
    e0 = eccentric_from_true(orbit.true_anomaly0_rad, e)
    m = e0 - e * np.sin(e0) + n * t
    big_e = solve_kepler(m, e)
    half = 0.5 * big_e
    k = np.round(half / np.pi)
    r = half - k * np.pi
    return _align(2.0 * np.arctan(np.sqrt((1.0 + e) / (1.0 - e)) * np.tan(r)) + 2.0 * np.pi * k, m)


def time_since_perigee(orbit: Orbit, nu: Real) -> Real:
    """Time t(nu) since perigee passage (s) at true anomaly nu (rad): Kepler's equation, M = E - e sin E = n t.

    Circular orbits: nu / n (nu then counts from the orbit's reference direction).
    """
    e = orbit.eccentricity
    if e == 0.0:
        return np.asarray(nu, dtype=float) / orbit.mean_motion_rad_s
    big_e = eccentric_from_true(nu, e)
    return (big_e - e * np.sin(big_e)) / orbit.mean_motion_rad_s


def radius_at(orbit: Orbit, nu: Real) -> Real:
    """Orbit radius r = p / (1 + e cos nu) (m) at true anomaly nu (rad)."""
    return orbit.semi_latus_rectum_m / (1.0 + orbit.eccentricity * np.cos(nu))


def true_anomaly_rate(orbit: Orbit, nu: Real) -> Real:
    """nu' = sqrt(mu p) / r^2 (rad/s): the rate of LVLH about the orbit normal."""
    r = radius_at(orbit, nu)
    return np.sqrt(orbit.mu_m3_s2 * orbit.semi_latus_rectum_m) / r**2
