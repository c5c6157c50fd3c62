"""The field along the orbit (core.magnetics.field) against ppigrf's own values and the dipole model.

References: core.disturbances.models.igrf_field_lvlh (ppigrf.igrf_gc at each point, GMST by the IAU 1982
formula) and dipole_field_lvlh (the closed-form dipole). The table is checked at points between its nodes.
"""

import numpy as np
import pytest

from core.disturbances import models as dist
from core.errors import InputError
from core.integrators import kernels
from core.integrators import magnetics_rhs as mr
from core.magnetics import field as fm
from core.magnetics import magnetic_field, magnetics
from core.magnetics.simulation import prepare_magnetics
from core.orbit import circular_orbit, eccentric_orbit

ORBIT = circular_orbit(altitude_m=600e3)
N = ORBIT.mean_motion_rad_s
IGRF = magnetic_field("igrf", inclination_rad=np.radians(55.0), raan_rad=0.4, arg_latitude0_rad=0.3,
                      epoch="2012-09-13T06:00")
POLAR = magnetic_field("igrf", inclination_rad=np.radians(90.0), raan_rad=-1.0, epoch="2024-03-01T00:00")
PPIGRF_RELATIVE = 2e-11
"""The reference's own rounding: core.disturbances.models.gmst_rad reduces ~4e8 s of sidereal time mod
86400 s, so its GMST carries ~6e-8 s (4e-12 rad) of rounding, a few 1e-12 of |B| through the field's
longitude gradient. The table's interpolation error is ~1e-14 (test_table_against_the_series)."""
TABLE_RELATIVE = 3e-14
"""Septic Hermite between nodes 2 pi / 256 apart: bound ~1e-17 for a degree-15 harmonic; what is left is the
rounding of the phases (tau up to ~300 rad here, 1e-13 rad of ulp in the highest harmonics' phase)."""


DIPOLE_ROWS_RELATIVE = 1e-14
"""The dipole's degree-1 rows by a 64-point FFT against its closed form: rounding of a few terms."""


def _random_times(days, count, seed):
    return np.sort(np.random.default_rng(seed).uniform(0.0, days * 86400.0, count))


@pytest.mark.parametrize("model", [IGRF, POLAR], ids=["55deg", "polar"])
def test_igrf_series_against_ppigrf(model):
    t = _random_times(3.0, 200, 1)
    reference = fm.field_lvlh(model, ORBIT, t)
    series = fm.igrf_series(model, ORBIT, fm.igrf_coefficients(model, ORBIT), t * N)[0]
    assert np.max(np.abs(series - reference)) <= PPIGRF_RELATIVE * np.max(np.abs(reference))


@pytest.mark.parametrize("model", [IGRF, POLAR], ids=["55deg", "polar"])
def test_igrf_table_against_ppigrf_between_nodes(model):
    table = fm.igrf_table(model, ORBIT, 3.0 * 86400.0)
    t = _random_times(3.0, 300, 2)
    tau = t * N
    frac = (tau / table.dtau) % 1.0
    assert np.min(np.abs(frac - 0.5)) < 0.5 and np.mean((frac > 0.05) & (frac < 0.95)) > 0.8  # between nodes
    reference = fm.field_lvlh(model, ORBIT, t)
    assert np.max(np.abs(table(tau) - reference)) <= PPIGRF_RELATIVE * np.max(np.abs(reference))


def test_table_against_the_series():
    table = fm.igrf_table(IGRF, ORBIT, 86400.0)
    tau = _random_times(1.0, 2000, 3) * N
    exact = fm.igrf_series(IGRF, ORBIT, fm.igrf_coefficients(IGRF, ORBIT), tau)[0]
    assert np.max(np.abs(table(tau) - exact)) <= TABLE_RELATIVE * np.max(np.abs(exact))
    coarse = fm.igrf_table(IGRF, ORBIT, 86400.0, per_orbit=64)  # the check can fail: 64 nodes are ~1e-10 off
    assert np.max(np.abs(coarse(tau) - exact)) > 100 * TABLE_RELATIVE * np.max(np.abs(exact))


def test_the_compiled_field_is_the_table_and_its_rate():
    prep = prepare_magnetics(magnetics(IGRF, [0.0, 0.0, 0.3]), ORBIT, 7, 86400.0)
    ext = np.concatenate([np.zeros(kernels.N_EXT), prep.block])
    tau = np.linspace(0.0, 86400.0 * N, 501)
    values = np.array([mr.field_lvlh(x, ext, kernels.N_EXT) for x in tau])
    assert np.max(np.abs(values[:, :3] - prep.table(tau))) <= 1e-15 * np.max(np.abs(values[:, :3]))
    exact = fm.igrf_series(IGRF, ORBIT, fm.igrf_coefficients(IGRF, ORBIT), tau, derivatives=1)
    assert np.max(np.abs(values[:, 3:] - exact[1])) <= 1e-11 * np.max(np.abs(exact[1]))


def test_dipole_rows_are_the_dipole_field():
    model = magnetic_field("tilted_dipole", inclination_rad=1.2, raan_rad=0.3, arg_latitude0_rad=-0.7,
                           axis_longitude_rad=0.5)
    rows = fm.fourier_rows(model, ORBIT)
    assert [k for k, _, _ in rows] == [0, 1]
    tau = np.linspace(0.0, 4 * np.pi, 77)
    summed = sum(np.cos(k * tau)[:, None] * c + np.sin(k * tau)[:, None] * s for k, c, s in rows)
    reference = dist.dipole_field_lvlh(ORBIT.semi_major_axis_m, 1.2, 0.3, -0.7 + tau,
                                       tilt_rad=dist.EARTH_DIPOLE_TILT_RAD, axis_longitude_rad=0.5)
    assert np.max(np.abs(summed - reference)) <= DIPOLE_ROWS_RELATIVE * np.max(np.abs(reference))


def test_field_inputs_are_checked():
    with pytest.raises(InputError, match="field must be one of aligned_dipole, tilted_dipole, igrf; found 'wmm'"):
        magnetic_field("wmm", inclination_rad=1.0)
    with pytest.raises(InputError, match="epoch must lie within the IGRF coefficients"):
        magnetic_field("igrf", inclination_rad=1.0, epoch="2040-01-01T00:00")
    with pytest.raises(InputError, match="tilt_rad goes with the tilted_dipole field"):
        magnetic_field("aligned_dipole", inclination_rad=1.0, tilt_rad=0.2)
    with pytest.raises(InputError, match="circular"):
        fm.field_lvlh(IGRF, eccentric_orbit(eccentricity=0.1, perigee_altitude_m=500e3), [0.0])
