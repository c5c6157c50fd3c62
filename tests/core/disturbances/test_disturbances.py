"""Disturbance torque models and the NRLMSIS density wrapper against hand-worked and published cases."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from core.attitude.frames import a_123
from core.disturbances import models as dist
from core.disturbances.atmosphere import msis_density
from core.errors import InputError
from core.orbit import circular_orbit
from tests.core.tolerances import ROUNDING, assert_rounding

ORBIT = circular_orbit(altitude_m=500e3)
V = ORBIT.mean_motion_rad_s * ORBIT.semi_major_axis_m

MSIS_FLOAT32 = 1e-5
"""pymsis returns float32 and its own tests compare at rtol 1e-5; the published tables carry 4 digits,
so those comparisons use 5e-4 (half a unit in the 4th digit)."""
TABLE_4_DIGITS = 5e-4


# --- constant and harmonic ---------------------------------------------------------------------


def test_constant_lvlh_torque_turns_with_the_body():
    t = dist.constant_torque([1.0, 2.0, 3.0], frame="lvlh")
    dcm = a_123([0.1, -0.2, 0.3])
    assert_rounding(t.torque_body(0.0, dcm, ORBIT), dcm @ [1.0, 2.0, 3.0])
    assert_rounding(dist.constant_torque([1.0, 2.0, 3.0]).torque_body(0.0, dcm, ORBIT), [1.0, 2.0, 3.0])


def test_harmonic_torque_is_cos_plus_sin_at_k_n():
    h = dist.harmonic_torque(2, [1.0, 0.0, 0.0], [0.0, 0.0, 2.0])
    t = np.array([0.0, 0.3, 1.7]) * ORBIT.period_s
    ph = 2 * ORBIT.mean_motion_rad_s * t
    expected = np.stack([np.cos(ph), 0 * ph, 2 * np.sin(ph)], axis=-1)
    assert_rounding(h.torque_body(t, np.eye(3), ORBIT), expected)
    assert h.harmonics(ORBIT)[2][0].tolist() == [1.0, 0.0, 0.0]


def test_harmonic_number_is_checked():
    with pytest.raises(InputError, match=r"harmonic must be an integer from 1 to 31, found 0"):
        dist.harmonic_torque(0, [0, 0, 0], [0, 0, 0])
    with pytest.raises(InputError, match=r"frame must be body or lvlh, found 'eci'"):
        dist.constant_torque([0, 0, 0], frame="eci")


@given(st.lists(st.floats(-1, 1), min_size=3, max_size=3), st.integers(1, 31))
def test_fourier_harmonics_recovers_a_trigonometric_polynomial(c, k):
    h = dist.harmonic_torque(k, c, [0.5, -0.25, 0.0])
    got = dist._sampled_harmonics(h, ORBIT)
    assert set(got) == {k}  # the sin part is never below the noise floor
    # coefficients below 1e-13 of the largest are dropped as FFT rounding: absolute tolerance ROUNDING
    np.testing.assert_allclose(got[k][0], c, rtol=0, atol=ROUNDING)
    np.testing.assert_allclose(got[k][1], [0.5, -0.25, 0.0], rtol=0, atol=ROUNDING)


# --- aerodynamic -------------------------------------------------------------------------------


def test_flat_plate_hand_worked():
    """One 2 m^2 plate facing the flow (normal +y), centre 0.1 m along x and 0.05 m along z.

    F = -1/2 rho V^2 Cd A y = -q Cd A y; M = r x F = (0.1, 0, 0.05) x (0, -F, 0) = (0.05 F, 0, -0.1 F)
    with F = q Cd A. rho 1e-12 kg/m^3, Cd 2.2.
    """
    plate = dist.aerodynamic_torque(density_kg_m3=1e-12, drag_coefficient=2.2,
                                    plates=[(2.0, [0, 1, 0], [0.1, 0.0, 0.05])])
    f = 0.5 * 1e-12 * V**2 * 2.2 * 2.0
    assert_rounding(plate.torque_body(0.0, np.eye(3), ORBIT), [0.05 * f, 0.0, -0.1 * f])
    assert plate.harmonics(ORBIT).keys() == {0}
    # turned 60 deg about z the plate sees cos 60 of the flow, which now comes along the body's rotated y
    dcm = a_123([0.0, 0.0, math.radians(60)])
    v = dcm @ [0, 1, 0]
    expected = np.cross([0.1, 0.0, 0.05], -0.5 * 1e-12 * V**2 * 2.2 * 2.0 * v[1] * v)
    assert_rounding(plate.torque_body(0.0, dcm, ORBIT), expected)


def test_plate_facing_away_takes_no_force():
    plate = dist.aerodynamic_torque(density_kg_m3=1e-12, plates=[(2.0, [0, -1, 0], [0.1, 0.0, 0.0])])
    assert plate.torque_body(0.0, np.eye(3), ORBIT).tolist() == [0.0, 0.0, 0.0]


def test_box_projected_areas_equal_its_front_plates():
    """A box of face areas (1, 2, 3) m^2 with all faces' forces at cp: the same as the 3 front plates at cp."""
    cp = [0.02, -0.01, 0.03]
    box = dist.aerodynamic_torque(density_kg_m3=2e-12, projected_areas_m2=[1.0, 2.0, 3.0], cp_offset_m=cp)
    plates = dist.aerodynamic_torque(density_kg_m3=2e-12, plates=[
        (a, s * np.eye(3)[i], cp) for i, a in enumerate([1.0, 2.0, 3.0]) for s in (1, -1)])
    for alpha in ([0, 0, 0], [0.3, -0.2, 0.5], [1.0, 0.4, -2.0]):
        dcm = a_123(alpha)
        assert_rounding(box.torque_body(0.0, dcm, ORBIT), plates.torque_body(0.0, dcm, ORBIT), atol=1e-20)


def test_aerodynamic_inputs_are_checked():
    with pytest.raises(InputError, match="give exactly one of plates and projected_areas_m2"):
        dist.aerodynamic_torque(density_kg_m3=1e-12)
    with pytest.raises(InputError, match=r"density_kg_m3 must be >= 0, found -1"):
        dist.aerodynamic_torque(density_kg_m3=-1, projected_areas_m2=[1, 1, 1])
    with pytest.raises(InputError, match=r"plates\[0\].normal must be a nonzero vector, found \[0.0, 0.0, 0.0\]"):
        dist.aerodynamic_torque(density_kg_m3=1e-12, plates=[(1.0, [0, 0, 0], [0, 0, 0])])


# --- density (NRLMSIS through pymsis) ----------------------------------------------------------


def test_density_pymsis_single_point_test_case():
    """pymsis tests/test_msis.py fixtures: 2010-01-01T12:00, lon 0, lat 0, 200 km, F10.7 = F10.7a = 150,
    Ap 3: mass density 2.466441e-10 kg/m^3 (expected_output[0])."""
    rho = msis_density(200e3, f107_sfu=150, f107a_sfu=150, ap=3, date="2010-01-01T12:00")
    assert rho == pytest.approx(2.466441e-10, rel=MSIS_FLOAT32)


def test_density_pymsis_reference_table_line():
    """pymsis tests/msis2.1_test_ref_dp.txt, line 'iyd 9051 sec 37540 alt 318.9 glat 28.8 glong 55.6
    f107a 69.7 f107 69.0 Ap 5.0': rho 0.6509E-14 g/cm^3 = 6.509e-12 kg/m^3 (NRLMSIS 2.1)."""
    date = np.datetime64("2009-01-01") + np.timedelta64(50, "D") + np.timedelta64(37540, "s")
    rho = msis_density(318.9e3, f107_sfu=69.0, f107a_sfu=69.7, ap=5.0, latitude_deg=28.8, longitude_deg=55.6,
                       date=date)
    assert rho == pytest.approx(6.509e-12, rel=TABLE_4_DIGITS)


def test_density_inputs_are_checked():
    with pytest.raises(InputError, match=r"altitude for the atmosphere model must be 0 to 1000 km, found 2000 km"):
        msis_density(2000e3, f107_sfu=150, f107a_sfu=150, ap=3)
    with pytest.raises(InputError, match=r"date must be an ISO 8601 date-time"):
        msis_density(400e3, f107_sfu=150, f107a_sfu=150, ap=3, date="yesterday")


def test_density_grows_with_solar_activity():
    low = msis_density(500e3, f107_sfu=70, f107a_sfu=70, ap=4)
    high = msis_density(500e3, f107_sfu=250, f107a_sfu=250, ap=4)
    assert high > 5 * low


# --- magnetic ----------------------------------------------------------------------------------


def test_dipole_field_equatorial_hand_worked():
    """Equatorial orbit, aligned dipole: B = B0 (a/r)^3 along the orbit normal (north) everywhere."""
    b0 = dist.EARTH_DIPOLE_FIELD_T * (dist.IGRF_REFERENCE_RADIUS_M / ORBIT.semi_major_axis_m) ** 3
    mag = dist.magnetic_dipole_torque([0.0, 0.0, 0.0], inclination_rad=0.0)
    t = np.linspace(0, ORBIT.period_s, 7)
    assert_rounding(mag.field_lvlh(t, ORBIT), np.tile([0.0, 0.0, b0], (7, 1)), atol=ROUNDING * b0)


def test_magnetic_torque_equatorial_hand_worked():
    """Equatorial orbit, aligned dipole, B = (0, 0, B) in LVLH. A dipole along the orbit normal takes no
    torque (m parallel to B); 1 A m^2 along x takes m x B = (1, 0, 0) x (0, 0, B) = (0, -B, 0)."""
    b = dist.EARTH_DIPOLE_FIELD_T * (dist.IGRF_REFERENCE_RADIUS_M / ORBIT.semi_major_axis_m) ** 3
    normal = dist.magnetic_dipole_torque([0.0, 0.0, 2.0], inclination_rad=0.0)
    assert np.max(np.abs(normal.torque_body(np.linspace(0, 6000, 5), np.eye(3), ORBIT))) < ROUNDING * b
    radial = dist.magnetic_dipole_torque([1.0, 0.0, 0.0], inclination_rad=0.0)
    assert_rounding(radial.torque_body(1234.0, np.eye(3), ORBIT), [0.0, -b, 0.0], atol=ROUNDING * b)
    h = radial.harmonics(ORBIT)
    assert h.keys() == {0}
    assert_rounding(h[0][0], [0.0, -b, 0.0], atol=ROUNDING * b)


def test_dipole_field_polar_orbit_over_the_pole():
    """Polar orbit (i = 90 deg) at u = 90 deg is over the north pole: B = -2 B0 (a/r)^3 radial (down)."""
    b = dist.EARTH_DIPOLE_FIELD_T * (dist.IGRF_REFERENCE_RADIUS_M / ORBIT.semi_major_axis_m) ** 3
    field = dist.dipole_field_lvlh(ORBIT.semi_major_axis_m, math.pi / 2, 0.0, math.pi / 2)
    assert_rounding(field, [-2 * b, 0.0, 0.0], atol=ROUNDING * b)


def test_tilted_dipole_field_is_degree_two_at_most():
    mag = dist.magnetic_dipole_torque([0.1, -0.2, 0.3], inclination_rad=1.2, raan_rad=0.4,
                                      tilt_rad=dist.EARTH_DIPOLE_TILT_RAD, axis_longitude_rad=2.0)
    assert set(mag.harmonics(ORBIT)) <= {0, 1, 2}
    assert math.degrees(dist.EARTH_DIPOLE_TILT_RAD) == pytest.approx(9.4, abs=0.1)


def test_magnetic_inputs_are_checked():
    with pytest.raises(InputError, match=r"inclination_rad must be in \[0, pi\], found 4"):
        dist.magnetic_dipole_torque([0, 0, 1], inclination_rad=4.0)
    with pytest.raises(InputError, match=r"dipole_a_m2 must have shape \(3,\), found shape \(2,\)"):
        dist.magnetic_dipole_torque([0, 1], inclination_rad=0.0)


def test_density_needs_no_index_lookup(monkeypatch):
    """With F10.7, F10.7a and Ap given, pymsis never reads or downloads its space-weather file."""
    import pymsis.msis

    def refuse(*args, **kwargs):
        raise AssertionError("pymsis tried to look up historical indices")

    monkeypatch.setattr(pymsis.msis, "get_f107_ap", refuse)
    assert msis_density(400e3, f107_sfu=100, f107a_sfu=100, ap=4) > 0


# --- IGRF (ppigrf) -----------------------------------------------------------------------------

GMST_VALLADO = 1e-6
"""deg: Vallado's example is printed to 1e-9 deg; IAU-82 in float64 over 8 years of seconds keeps ~1e-8 deg."""


def test_gmst_vallado_example_3_5():
    """Vallado, Fundamentals of Astrodynamics, Example 3-5: 1992-08-20 12:14 UT1, GMST 152.578787886 deg."""
    assert math.degrees(dist.gmst_rad("1992-08-20T12:14:00")) == pytest.approx(152.578787886, abs=GMST_VALLADO)
    assert math.degrees(dist.gmst_rad("2000-01-01T12:00:00")) == pytest.approx(280.46061837, abs=GMST_VALLADO)


def test_igrf_degree_one_is_the_centred_dipole():
    """ppigrf limited to degree 1 is a centred dipole: B0 m = (g11, h11, g10) in Earth-fixed axes, read back
    from its radial field 2 (g11, h11, g10) at r = a on the x, y and z axes. Turned into ECI by GMST(t),
    dipole_field_lvlh with that axis must give the same LVLH field at every point: this checks the
    Earth-fixed/ECI rotation, the spherical unit vectors and the LVLH projection of the IGRF path."""
    import ppigrf

    epoch = "2021-06-01T03:00"
    when = np.datetime64(epoch, "s").astype("datetime64[us]").astype(object)
    a_km = dist.IGRF_REFERENCE_RADIUS_M / 1e3
    with np.errstate(invalid="ignore", divide="ignore"):  # its Bphi is 0/0 on the pole; Br is what is read
        br = [float(np.ravel(ppigrf.igrf_gc(a_km, th, ph, when, max_degree=1)[0])[0]) * 0.5e-9
              for th, ph in ((90.0, 0.0), (90.0, 90.0), (0.0, 0.0))]
    b0 = float(np.linalg.norm(br))
    mag = dist.igrf_magnetic_torque([0.0, 0.0, 0.0], inclination_rad=1.1, raan_rad=0.7, arg_latitude0_rad=0.3,
                                    epoch=epoch, max_degree=1)
    for t in (0.0, 1500.0, 4000.0):
        g = float(dist.gmst_rad(epoch, t))
        m_ecef = np.array(br) / b0
        m_eci = np.array([math.cos(g) * m_ecef[0] - math.sin(g) * m_ecef[1],
                          math.sin(g) * m_ecef[0] + math.cos(g) * m_ecef[1], m_ecef[2]])
        tilt = math.acos(-m_eci[2])
        ra = math.atan2(-m_eci[1], -m_eci[0])
        u = 0.3 + ORBIT.mean_motion_rad_s * t
        want = dist.dipole_field_lvlh(ORBIT.semi_major_axis_m, 1.1, 0.7, u, b0, tilt, ra)
        got = mag.field_lvlh(np.array([t]), ORBIT)[0]
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-9 * b0)  # ppigrf's Legendre recursion: ~1e-12


def test_igrf_full_field_near_the_dipole():
    """All 13 degrees vs the tilted dipole along a polar orbit: same size within the non-dipole part (< 25 %)."""
    mag = dist.igrf_magnetic_torque([0.0, 0.0, 1.0], inclination_rad=math.radians(97.4))
    t = np.linspace(0, ORBIT.period_s, 32)
    full = np.linalg.norm(mag.field_lvlh(t, ORBIT), axis=1)
    dipole = dist.magnetic_dipole_torque([0, 0, 1], inclination_rad=math.radians(97.4))
    dip = np.linalg.norm(dipole.field_lvlh(t, ORBIT), axis=1)
    assert np.mean(full) == pytest.approx(np.mean(dip), rel=0.25)


def test_igrf_tabulated_matches_direct():
    mag = dist.igrf_magnetic_torque([0.1, 0.0, 0.05], inclination_rad=1.0)
    tab = mag.tabulated(ORBIT, 2 * ORBIT.period_s)
    t = np.array([123.0, 2345.0, 7000.0])
    dcm = a_123([0.1, 0.2, -0.1])
    direct = mag.torque_body(t, dcm, ORBIT)
    np.testing.assert_allclose(tab.torque_body(t, dcm, ORBIT), direct, rtol=0, atol=1e-6 * np.max(np.abs(direct)))


def test_igrf_over_the_pole_is_finite():
    mag = dist.igrf_magnetic_torque([0.0, 0.0, 1.0], inclination_rad=math.pi / 2, epoch="2000-03-20T00:00")
    assert np.all(np.isfinite(mag.field_lvlh(np.array([ORBIT.period_s / 4]), ORBIT)))  # u = 90 deg: the pole


def test_igrf_epoch_checked():
    with pytest.raises(InputError, match=r"epoch must lie within the IGRF coefficients, 1900-01-01 to 2030-01-01; "
                                         r"found 2040-01-01T00:00:00"):
        dist.igrf_magnetic_torque([0, 0, 1], inclination_rad=0.5, epoch="2040-01-01")


def test_aligned_dipole_field_inclined_orbit_closed_form():
    """Aligned dipole (m = -z_ECI), orbit inclination i, argument of latitude u: m.rhat = -sin i sin u,
    m.y = -sin i cos u, m.z = -cos i, so B = B0 (a/r)^3 (-2 sin i sin u, sin i cos u, cos i)."""
    i = math.radians(63.4)
    u = np.linspace(0, 2 * np.pi, 9)
    b = dist.EARTH_DIPOLE_FIELD_T * (dist.IGRF_REFERENCE_RADIUS_M / ORBIT.semi_major_axis_m) ** 3
    want = b * np.stack([-2 * math.sin(i) * np.sin(u), math.sin(i) * np.cos(u), math.cos(i) + 0 * u], axis=-1)
    got = dist.dipole_field_lvlh(ORBIT.semi_major_axis_m, i, 1.234, u)  # the node does not matter here
    np.testing.assert_allclose(got, want, rtol=0, atol=ROUNDING * b)


angles = st.lists(st.floats(-math.pi, math.pi), min_size=3, max_size=3)
component = st.one_of(st.just(0.0), st.floats(1e-6, 1.0), st.floats(-1.0, -1e-6))
"""Zero or at least 1e-6: a norm of 1e-200-sized components underflows, and the test would measure nothing."""
vectors = st.lists(component, min_size=3, max_size=3)


@given(angles, vectors, vectors)
def test_magnetic_torque_is_perpendicular_to_dipole_and_field(alpha, m, orbit_angles):
    mag = dist.magnetic_dipole_torque(m, inclination_rad=abs(orbit_angles[0]) * math.pi / 2 + 0.5,
                                      raan_rad=orbit_angles[1], tilt_rad=0.17, axis_longitude_rad=orbit_angles[2])
    dcm = a_123(alpha)
    tq = mag.torque_body(321.0, dcm, ORBIT)
    b = dcm @ mag.field_lvlh(321.0, ORBIT)
    scale = np.linalg.norm(m) * np.linalg.norm(b)
    assert abs(tq @ np.asarray(m)) <= ROUNDING * scale
    assert abs(tq @ b) <= ROUNDING * scale


@given(angles, vectors, st.lists(st.one_of(st.just(0.0), st.floats(1e-6, 5.0)), min_size=3, max_size=3))
def test_box_drag_torque_is_perpendicular_to_flow_and_offset(alpha, cp, areas):
    box = dist.aerodynamic_torque(density_kg_m3=1e-12, projected_areas_m2=areas, cp_offset_m=cp)
    dcm = a_123(alpha)
    tq = box.torque_body(0.0, dcm, ORBIT)
    v = dcm @ [0.0, 1.0, 0.0]
    # |M| <= q Cd (Ax + Ay + Az) |cp|: the size the rounding is measured against
    scale = box.dynamic_pressure_pa(ORBIT) * box.drag_coefficient * sum(areas) * float(np.linalg.norm(cp))
    assert abs(tq @ v) <= ROUNDING * scale
    assert abs(tq @ np.asarray(cp)) <= ROUNDING * scale * float(np.linalg.norm(cp))
    assert np.linalg.norm(tq) <= scale * (1 + ROUNDING)


@pytest.mark.parametrize("epoch", ["now", "today", "NaT", "", "2020"])
def test_igrf_epoch_must_be_a_fixed_time(epoch):
    """"now" would make the answer depend on when it was asked."""
    with pytest.raises(InputError, match=r"epoch must be an ISO 8601 date-time such as '2020-01-01T00:00'"):
        dist.igrf_magnetic_torque([0, 0, 1], inclination_rad=0.5, epoch=epoch)


def test_igrf_epoch_in_utc_with_z_gives_no_numpy_warning():
    """numpy warns "no explicit representation of timezones" when it parses a zone; the epoch's zone is
    applied before numpy sees it, and the field is that of the same UTC time."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        zulu = dist.igrf_magnetic_torque([0, 0, 1], inclination_rad=0.5, epoch="2025-01-01T00:00:00Z")
        b_zulu = zulu.field_lvlh(np.array([0.0, 600.0]), ORBIT)
        shifted = dist.igrf_magnetic_torque([0, 0, 1], inclination_rad=0.5, epoch="2025-01-01T02:00:00+02:00")
        b_shifted = shifted.field_lvlh(np.array([0.0, 600.0]), ORBIT)
    plain = dist.igrf_magnetic_torque([0, 0, 1], inclination_rad=0.5, epoch="2025-01-01T00:00")
    np.testing.assert_array_equal(b_zulu, plain.field_lvlh(np.array([0.0, 600.0]), ORBIT))  # the same UTC time
    np.testing.assert_array_equal(b_shifted, b_zulu)


def test_an_atmosphere_gives_the_nrlmsis_density_at_the_orbit_altitude():
    """The aerodynamic model resolves NRLMSIS itself (core.disturbances.atmosphere.orbit_density), at the orbit's
    altitude: the same density as msis_density there, bit for bit."""
    from core.disturbances.atmosphere import Atmosphere

    orbit = circular_orbit(altitude_m=400e3)
    atmosphere = Atmosphere(180.0, 160.0, 10.0, 20.0, -30.0, "2015-06-01T00:00")
    model = dist.aerodynamic_torque(atmosphere=atmosphere, orbit=orbit, projected_areas_m2=[1.0, 1.0, 1.0])
    assert model.density_kg_m3 == msis_density(400e3, f107_sfu=180.0, f107a_sfu=160.0, ap=10.0, latitude_deg=20.0,
                                               longitude_deg=-30.0, date="2015-06-01T00:00")
    with pytest.raises(InputError, match="give exactly one of density_kg_m3 and atmosphere"):
        dist.aerodynamic_torque(density_kg_m3=1e-12, atmosphere=atmosphere, orbit=orbit, projected_areas_m2=[1, 1, 1])
    with pytest.raises(InputError, match="give exactly one of density_kg_m3 and atmosphere"):
        dist.aerodynamic_torque(projected_areas_m2=[1, 1, 1])
    with pytest.raises(InputError, match="at the orbit's altitude: expected an orbit, found none"):
        dist.aerodynamic_torque(atmosphere=atmosphere, projected_areas_m2=[1, 1, 1])
