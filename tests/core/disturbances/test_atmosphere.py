"""core.disturbances.atmosphere: the input box NRLMSIS is valid for, and epochs read as fixed UTC times."""

import warnings

import numpy as np
import pytest

from core._validate import utc_datetime64
from core.disturbances import atmosphere
from core.disturbances.atmosphere import AP_RANGE, F107_RANGE_SFU, F107A_RANGE_SFU, msis_density
from core.errors import InputError

CORNERS = [(f, fa, ap) for f in F107_RANGE_SFU for fa in F107A_RANGE_SFU for ap in AP_RANGE]
"""Every corner of the accepted (F10.7, F10.7a, Ap) box: NRLMSIS's NaNs lie where F10.7 and its average
differ most, so the corners are where the box would break first."""
ALTITUDES_M = [0.0, 100e3, 150e3, 200e3, 300e3, 500e3, 1000e3]
"""The accepted altitudes' ends and the thermosphere, where the NaNs of an out-of-range flux appear."""
PLACES_AND_SEASONS = [(lat, lon, date) for lat in (-90.0, 0.0, 60.0) for lon in (0.0, 180.0)
                      for date in ("2010-01-01T12:00", "2010-07-01T00:00")]


@pytest.mark.parametrize(("f107", "f107a", "ap"), CORNERS)
def test_every_corner_of_the_accepted_box_gives_a_finite_positive_density(f107, f107a, ap):
    for alt in ALTITUDES_M:
        for lat, lon, date in PLACES_AND_SEASONS:
            rho = msis_density(alt, f107_sfu=f107, f107a_sfu=f107a, ap=ap, latitude_deg=lat, longitude_deg=lon,
                               date=date)
            assert np.isfinite(rho) and rho > 0, (alt, lat, lon, date, rho)


def test_outside_the_box_nrlmsis_itself_gives_nan_so_it_is_refused():
    """The reason for the box: pymsis's own answer at F10.7 = 1000 (the old schema's maximum) is NaN."""
    import pymsis

    out = pymsis.calculate(np.datetime64("2010-01-01T12:00", "s"), 0.0, 0.0, 200.0, 1000.0, 150.0, [[4.0] * 7],
                           version=2.1)
    assert np.isnan(np.asarray(out).reshape(-1, 11)[0, int(pymsis.Variable.MASS_DENSITY)])
    with pytest.raises(InputError, match=r"f107_sfu must be in \[60, 400\] \(the range NRLMSIS is valid for\), "
                                         r"found 1000"):
        msis_density(200e3, f107_sfu=1000.0, f107a_sfu=150.0, ap=4.0)
    with pytest.raises(InputError, match=r"f107a_sfu must be in \[60, 300\] .* found 0"):
        msis_density(200e3, f107_sfu=150.0, f107a_sfu=0.0, ap=4.0)
    with pytest.raises(InputError, match=r"ap must be in \[0, 400\] .* found 401"):
        msis_density(200e3, f107_sfu=150.0, f107a_sfu=150.0, ap=401.0)


@pytest.mark.parametrize("date", ["", "NaT", "100", "2010", "now", "today", "2010-02-30T00:00", "2010-01-01T24:00",
                                  "yesterday", "2010-01-01T12:00+25:00"])
def test_a_date_that_names_no_fixed_time_is_refused(date):
    with pytest.raises(InputError, match=r"date must be an ISO 8601 date-time such as '2010-01-01T12:00' "
                                         r"\(UTC, or with a zone: Z, \+HH:MM\), found "):
        msis_density(400e3, f107_sfu=150, f107a_sfu=150, ap=3, date=date)


@pytest.mark.parametrize(("text", "utc"), [
    ("2010-01-01T12:00", "2010-01-01T12:00:00"),
    ("2010-01-01", "2010-01-01T00:00:00"),
    ("2010-01-01 12:00:30.9", "2010-01-01T12:00:30"),  # seconds, as numpy's "s" unit: the fraction dropped
    ("2025-01-01T00:00:00Z", "2025-01-01T00:00:00"),
    ("2025-01-01T01:30:00+02:00", "2024-12-31T23:30:00"),
    ("2025-01-01T00:00-0530", "2025-01-01T05:30:00"),
])
def test_iso_dates_with_zones_are_read_as_utc_without_numpy_warnings(text, utc):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # numpy warns "no explicit representation of timezones" on a zone
        assert utc_datetime64(text, "date", atmosphere.DEFAULT_DATE) == np.datetime64(utc, "s")


def test_a_date_with_a_zone_gives_the_density_of_the_same_utc_time_without_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        zoned = msis_density(400e3, f107_sfu=150, f107a_sfu=150, ap=3, date="2010-01-01T14:00+02:00")
    assert zoned == msis_density(400e3, f107_sfu=150, f107a_sfu=150, ap=3, date="2010-01-01T12:00")
