"""Atmospheric mass density from NRLMSIS (pymsis), with explicit solar and geomagnetic activity.

pymsis runs offline: F10.7, its 81-day average and the daily Ap are inputs here, so it never
looks up (or downloads) historical indices, and nothing is written to disk.
"""

import math

import numpy as np

from core._records import frozen_dataclass
from core._validate import finite_float, utc_datetime64
from core.errors import InputError
from core.orbit import Orbit

MSIS_VERSIONS = (2.0, 2.1)
DEFAULT_DATE = "2010-01-01T12:00"
"""Epoch used when none is given (the date of pymsis's own single-point test case)."""
F107_RANGE_SFU = (60.0, 400.0)
"""Daily F10.7 accepted (sfu). The quiet Sun never falls below about 60 sfu, and daily values above
400 sfu are outliers of the largest flares. Beyond this box NRLMSIS 2.x returns NaN where the daily
and the averaged flux differ most (e.g. F10.7 = 600 with an average of 60, or 0 with 300, at 200 km):
its exospheric temperature, linear in F10.7 - F10.7a, turns negative. The box (with
F107A_RANGE_SFU and AP_RANGE) gives a finite positive density at 0-1000 km, every latitude,
longitude and season (tests/core/disturbances/test_atmosphere.py)."""
F107A_RANGE_SFU = (60.0, 300.0)
"""81-day average F10.7 accepted (sfu): solar minimum to above the largest cycle maxima observed."""
AP_RANGE = (0.0, 400.0)
"""Daily Ap accepted (nT-equivalent): the full range of the index."""
RANGES = {"f107_sfu": F107_RANGE_SFU, "f107a_sfu": F107A_RANGE_SFU, "ap": AP_RANGE}


def msis_density(altitude_m: float, *, f107_sfu: float, f107a_sfu: float, ap: float, latitude_deg: float = 0.0,
                 longitude_deg: float = 0.0, date: str | np.datetime64 = DEFAULT_DATE, version: float = 2.1) -> float:
    """Total mass density (kg/m^3) from NRLMSIS 2.x at one point and time.

    Parameters
    ----------
    altitude_m : float  Geodetic altitude (m), 0 to 1000 km.
    f107_sfu : float  F10.7 solar radio flux of the previous day (sfu, 1e-22 W m^-2 Hz^-1), in F107_RANGE_SFU.
    f107a_sfu : float  81-day centred average of F10.7 (sfu), in F107A_RANGE_SFU.
    ap : float  Daily geomagnetic Ap index, in AP_RANGE; the seven ap values MSIS takes are all set to it.
    latitude_deg, longitude_deg : float  Geodetic latitude and longitude (deg).
    date : str or numpy.datetime64  Epoch, ISO 8601 (UTC, or with a zone); sets the season and local solar time.
    version : float  NRLMSIS version, 2.0 or 2.1.
    """
    import pymsis  # deferred: only aerodynamic models with an atmosphere need it

    alt_km = finite_float(altitude_m, "altitude_m") / 1e3
    if not 0.0 <= alt_km <= 1000.0:
        raise InputError(f"altitude for the atmosphere model must be 0 to 1000 km, found {alt_km:g} km")
    values = {"f107_sfu": f107_sfu, "f107a_sfu": f107a_sfu, "ap": ap}
    f107, f107a, ap_ = (finite_float(v, k) for k, v in values.items())
    for k, v in zip(values, (f107, f107a, ap_), strict=True):
        lo, hi = RANGES[k]
        if not lo <= v <= hi:
            raise InputError(f"{k} must be in [{lo:g}, {hi:g}] (the range NRLMSIS is valid for), found {v:g}")
    lat = finite_float(latitude_deg, "latitude_deg")
    if not -90.0 <= lat <= 90.0:
        raise InputError(f"latitude_deg must be in [-90, 90], found {lat:g}")
    lon = finite_float(longitude_deg, "longitude_deg")
    if version not in MSIS_VERSIONS:
        raise InputError(f"version must be one of {MSIS_VERSIONS}, found {version!r}")
    when = utc_datetime64(date, "date", DEFAULT_DATE)
    out = pymsis.calculate(when, lon, lat, alt_km, f107, f107a, [[ap_] * 7], version=version)
    rho = float(np.asarray(out).reshape(-1, 11)[0, int(pymsis.Variable.MASS_DENSITY)])
    if not math.isfinite(rho) or rho < 0:
        raise InputError(f"NRLMSIS gave no valid density at {alt_km:g} km (found {rho!r})")
    return rho


@frozen_dataclass
class Atmosphere:
    """What NRLMSIS needs besides the altitude: the activity, and where and when (one point and time, the density
    then held along the orbit). Units and ranges as :func:`msis_density`'s parameters."""

    f107_sfu: float
    f107a_sfu: float
    ap: float
    latitude_deg: float = 0.0
    longitude_deg: float = 0.0
    date: str | np.datetime64 = DEFAULT_DATE


def orbit_density(orbit: Orbit, atmosphere: Atmosphere) -> float:
    """Total mass density (kg/m^3) from NRLMSIS at the orbit's altitude, semi-major axis minus the body radius (m)."""
    return msis_density(orbit.semi_major_axis_m - orbit.body_radius_m, f107_sfu=atmosphere.f107_sfu,
                        f107a_sfu=atmosphere.f107a_sfu, ap=atmosphere.ap, latitude_deg=atmosphere.latitude_deg,
                        longitude_deg=atmosphere.longitude_deg, date=atmosphere.date)
