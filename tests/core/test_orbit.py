"""Orbits: sizes, central bodies, Kepler's equation (core.orbit)."""

import math

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

from core.constants import MU_MOON_M3_S2, R_MOON_M
from core.errors import OrbitNotPhysicalError
from core.orbit import (
    CIRCULAR_SIZE_NAMES,
    circular_orbit,
    eccentric_from_true,
    eccentric_orbit,
    mean_motion_from_sizes,
    radius_at,
    solve_kepler,
    time_since_perigee,
    true_anomaly_at,
    true_anomaly_rate,
)

GEO_RADIUS_KM = 42164.17
"""Published geostationary radius for a sidereal day of 86164.0905 s (Vallado, Table of constants)."""


def test_leo_500_km_period_is_94_6_minutes():
    # 2 pi sqrt((6878.137 km)^3 / 398600.4418 km^3/s^2) = 5676.98 s, the textbook 94.6 min.
    o = circular_orbit(altitude_m=500e3)
    assert o.period_s == pytest.approx(5676.978, abs=1e-3)
    assert o.mean_motion_rad_s == pytest.approx(math.sqrt(398600.4418e9 / 6878.137e3**3), rel=1e-15)


def test_geostationary_radius_from_sidereal_day():
    o = circular_orbit(period_s=86164.0905)
    assert o.semi_major_axis_m / 1e3 == pytest.approx(GEO_RADIUS_KM, abs=0.01)


@given(st.floats(150e3, 4e7))
def test_altitude_radius_period_mean_motion_agree(alt):
    o = circular_orbit(altitude_m=alt)
    for kw in ({"radius_m": o.semi_major_axis_m}, {"period_s": o.period_s}, {"mean_motion_rad_s": o.mean_motion_rad_s}):
        assert circular_orbit(**kw).semi_major_axis_m == pytest.approx(o.semi_major_axis_m, rel=1e-13)


def test_central_body_override():
    o = circular_orbit(altitude_m=100e3, mu_m3_s2=MU_MOON_M3_S2, body_radius_m=R_MOON_M)
    assert o.period_s == pytest.approx(2 * math.pi * math.sqrt((R_MOON_M + 100e3) ** 3 / MU_MOON_M3_S2))
    assert 7000 < o.period_s < 7200  # a 100 km lunar orbit takes about two hours


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"altitude_m": -10e3}, "orbit radius must exceed the body radius"),
        ({"radius_m": 6000e3}, "orbit radius must exceed the body radius"),
        ({"mean_motion_rad_s": 1.0}, "orbit radius must exceed the body radius"),
        ({"altitude_m": 500e3, "period_s": 6000.0}, "give exactly one of .* found altitude_m, period_s"),
        ({}, "give exactly one of .* found none"),
        ({"period_s": -1.0}, "period_s must be positive, found -1"),
        ({"altitude_m": float("nan")}, "altitude_m must be finite"),
        ({"altitude_m": 500e3, "mu_m3_s2": 0.0}, "mu_m3_s2 must be positive"),
        ({"mean_motion_rad_s": 5e-324}, "orbit out of range: expected a finite positive mean motion"),
        ({"altitude_m": 5e-324, "body_radius_m": 0.0}, "orbit out of range"),
        ({"altitude_m": 500e3, "mu_m3_s2": 5e-324}, "orbit out of range"),
        ({"radius_m": 1e300}, "orbit out of range"),
    ],
)
def test_bad_circular_orbits_say_what_is_wrong(kwargs, message):
    with pytest.raises(OrbitNotPhysicalError, match=message):
        circular_orbit(**kwargs)


BULK_RTOL = 1e-15
"""The same formulas on arrays: numpy's vectorised power may differ from libm's scalar pow by an ulp
(1.1e-16 relative each) in the cube root, and n = sqrt(mu / R^3) carries 1.5 times that."""


@given(st.lists(st.floats(150e3, 4e7), min_size=1, max_size=8))
def test_sizes_in_bulk_equal_circular_orbit(altitudes):
    for name in CIRCULAR_SIZE_NAMES:
        orbits = [circular_orbit(altitude_m=a) for a in altitudes]
        values = {"altitude_m": altitudes, "radius_m": [o.semi_major_axis_m for o in orbits],
                  "period_s": [o.period_s for o in orbits], "mean_motion_rad_s": [o.mean_motion_rad_s for o in orbits]}
        bulk = mean_motion_from_sizes(name, np.array(values[name]))
        assert bulk.valid.all()
        want = [circular_orbit(**{name: v}) for v in values[name]]
        np.testing.assert_allclose(bulk.radius_m, [o.semi_major_axis_m for o in want], rtol=BULK_RTOL, atol=0)
        np.testing.assert_allclose(bulk.mean_motion_rad_s, [o.mean_motion_rad_s for o in want], rtol=BULK_RTOL,
                                   atol=0)


@pytest.mark.parametrize("kwargs", [case[0] for case in [
    ({"altitude_m": -10e3},), ({"radius_m": 6000e3},), ({"mean_motion_rad_s": 1.0},), ({"period_s": -1.0},),
    ({"altitude_m": float("nan")},), ({"mean_motion_rad_s": 5e-324},), ({"radius_m": 1e300},),
    ({"altitude_m": 5e-324, "body_radius_m": 0.0},), ({"mean_motion_rad_s": 0.0},),
]])
def test_rows_circular_orbit_refuses_are_invalid_in_bulk(kwargs):
    (name, value), = ((k, v) for k, v in kwargs.items() if k != "body_radius_m")
    body = {"body_radius_m": kwargs["body_radius_m"]} if "body_radius_m" in kwargs else {}
    with pytest.raises(OrbitNotPhysicalError):
        circular_orbit(**kwargs)
    bulk = mean_motion_from_sizes(name, np.array([value, 1e7 if name != "mean_motion_rad_s" else 1e-3]), **body)
    assert bulk.valid.tolist() == [False, True]
    assert np.isnan(bulk.mean_motion_rad_s[0]) and bulk.mean_motion_rad_s[1] > 0


def test_bulk_sizes_name_the_unknown_size():
    with pytest.raises(OrbitNotPhysicalError, match="size must be one of altitude_m, radius_m, period_s, "
                       "mean_motion_rad_s, found 'altitude_km'"):
        mean_motion_from_sizes("altitude_km", np.array([500.0]))


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"eccentricity": 1.0, "perigee_altitude_m": 500e3}, r"eccentricity must be in \[0, 1\)"),
        ({"eccentricity": 0.5, "semi_major_axis_m": 8000e3}, "perigee radius must exceed the body radius"),
        ({"eccentricity": 0.1}, "give exactly one of"),
    ],
)
def test_bad_eccentric_orbits_say_what_is_wrong(kwargs, message):
    with pytest.raises(OrbitNotPhysicalError, match=message):
        eccentric_orbit(**kwargs)


@given(st.floats(-50, 50), st.floats(0, 0.95))
def test_kepler_solution_satisfies_the_equation(m, e):
    big_e = solve_kepler(m, e)
    assert big_e - e * np.sin(big_e) == pytest.approx(m, abs=1e-12)


def test_true_anomaly_history():
    o = eccentric_orbit(eccentricity=0.2, perigee_altitude_m=500e3, true_anomaly0_rad=0.4)
    assert true_anomaly_at(o, 0.0) == pytest.approx(0.4, abs=1e-14)
    assert true_anomaly_at(o, o.period_s) == pytest.approx(0.4 + 2 * np.pi, abs=1e-12)
    t = np.linspace(0, 3 * o.period_s, 2001)
    nu = true_anomaly_at(o, t)
    assert np.all(np.diff(nu) > 0)  # continuous and increasing
    # nu' from the closed form equals the numerical derivative of nu(t)
    num = np.gradient(nu, t)
    np.testing.assert_allclose(num[1:-1], true_anomaly_rate(o, nu)[1:-1], rtol=1e-4)
    assert radius_at(o, 0.0) == pytest.approx(o.perigee_radius_m)
    assert radius_at(o, np.pi) == pytest.approx(o.apogee_radius_m)


APOGEE_TOL_RAD = 1e-11
"""nu at t = (j + 1/2) periods against (2 j + 1) pi, j < 200: the mean anomaly n t carries the rounding of
t (~1 ulp of 200 periods ~ 2e-13 rad after the product), and Kepler's Newton stops at 1e-15 rad."""


@pytest.mark.parametrize("e", [1e-6, 0.01, 0.05, 0.3, 0.7, 0.9, 0.99])
def test_true_anomaly_at_apogee_samples_is_on_the_right_revolution(e):
    """t = (j + 1/2) periods is apogee: nu = (2 j + 1) pi. The half-angle inversion used to land on
    (2 j + 3) pi or (2 j - 1) pi for about one sample in five (e.g. t = 10.5 periods at e = 0.05)."""
    orbit = eccentric_orbit(eccentricity=e, perigee_altitude_m=500e3)
    j = np.arange(200)
    nu = true_anomaly_at(orbit, (j + 0.5) * orbit.period_s)
    np.testing.assert_allclose(nu, (2 * j + 1) * np.pi, rtol=0, atol=APOGEE_TOL_RAD)
    big_e = eccentric_from_true((2 * j + 1) * np.pi, e)
    np.testing.assert_allclose(big_e, (2 * j + 1) * np.pi, rtol=0, atol=APOGEE_TOL_RAD)


@given(e=st.floats(1e-9, 0.99), nu0=st.floats(-10.0, 10.0), periods=st.floats(0.0, 300.0))
@example(e=0.05, nu0=0.0, periods=10.5)  # slipped to 23 pi before the fix
@example(e=0.01, nu0=0.0, periods=9.5)
def test_true_anomaly_stays_within_half_a_turn_of_the_mean_anomaly(e, nu0, periods):
    """True, eccentric and mean anomaly share a half-revolution: |nu - M| < pi and |E - nu| < pi, with
    cos and sin of nu those of Kepler's E (the unwrap changes whole turns only)."""
    orbit = eccentric_orbit(eccentricity=e, perigee_altitude_m=500e3, true_anomaly0_rad=nu0)
    t = periods * orbit.period_s
    e0 = float(eccentric_from_true(nu0, e))
    mean = e0 - e * math.sin(e0) + orbit.mean_motion_rad_s * t
    nu = float(true_anomaly_at(orbit, t))
    assert abs(nu - mean) <= np.pi
    assert abs(float(eccentric_from_true(nu, e)) - nu) <= np.pi
    big_e = float(solve_kepler(mean, e))
    cos_nu = (math.cos(big_e) - e) / (1.0 - e * math.cos(big_e))
    sin_nu = math.sqrt(1.0 - e * e) * math.sin(big_e) / (1.0 - e * math.cos(big_e))
    # 1e-9: M (~2e3 rad) is known to ~2e-13 rad, and near perigee at e = 0.99 dnu/dM = (1 + e)^2 / (1 - e^2)^1.5 ~ 1.4e3
    assert math.cos(nu) == pytest.approx(cos_nu, abs=1e-9)
    assert math.sin(nu) == pytest.approx(sin_nu, abs=1e-9)


@pytest.mark.parametrize("e", [0.0, 0.05, 0.7])
def test_time_since_perigee_inverts_true_anomaly_at(e):
    """t(nu) from Kepler's equation, then nu(t): back to nu over one orbit, apogee and 2 pi included (1e-12 rad:
    rounding of M = n t at ~2e-16 relative, magnified by dnu/dM <= (1 + e)^2 / (1 - e^2)^1.5 ~ 6.9 at e = 0.7)."""
    orbit = eccentric_orbit(eccentricity=e, perigee_altitude_m=500e3) if e else circular_orbit(altitude_m=500e3)
    nu = np.linspace(0.0, 2.0 * np.pi, 721)
    t = time_since_perigee(orbit, nu)
    assert np.all(np.diff(t) > 0) and t[-1] == pytest.approx(orbit.period_s, rel=1e-14)
    np.testing.assert_allclose(true_anomaly_at(orbit, t), nu, rtol=0, atol=1e-12)


def test_circular_true_anomaly_is_bit_for_bit_nu0_plus_n_t():
    o = circular_orbit(altitude_m=700e3)
    t = (np.arange(50) + 0.5) * o.period_s
    assert np.array_equal(true_anomaly_at(o, t), o.true_anomaly0_rad + o.mean_motion_rad_s * t)


def test_circular_true_anomaly_is_n_t():
    o = circular_orbit(altitude_m=700e3)
    t = np.linspace(0, 1e5, 7)
    np.testing.assert_allclose(true_anomaly_at(o, t), o.mean_motion_rad_s * t, rtol=1e-15)
    np.testing.assert_allclose(true_anomaly_rate(o, t), o.mean_motion_rad_s, rtol=1e-14)
