"""The Earth's field along a circular orbit: aligned and tilted dipoles, IGRF, and its kernel tables.

Models (core.disturbances.models has the reference evaluations, whose parameters these share):

* ``aligned_dipole``: a centred dipole along the rotation axis, B0 (a / r)^3 [3 (m.r) r - m];
* ``tilted_dipole``: the same dipole tilted by tilt_rad towards right ascension axis_longitude_rad,
  held fixed in inertial space (the Earth's rotation under the orbit is left out);
* ``igrf``: IGRF (ppigrf's coefficients at the epoch, geocentric), with the Earth turning under the
  orbit at GMST(epoch + t).

The dipoles' LVLH components are trigonometric polynomials of degree 1 in the argument of latitude
u = u0 + n t: their Fourier rows are exact. IGRF is not periodic in the orbit but it is doubly
periodic in (u, GMST): at a fixed radius the Cartesian field of a degree-l term is a polynomial of
degree l + 1 in the unit position, so the LVLH components have degree <= 15 in u and in GMST for
l <= 13. IGRF_GRID samples in each angle give its 2-D Fourier series exactly (to rounding); from it
the field and its first three derivatives in tau = n t are exact at any time, and the kernel's table
(:func:`igrf_table`) is a septic Hermite polynomial per interval through them: error about
h^8 max|B^(8)| / (8! 256) for an interval h (tau units), below 1e-15 of |B| at TABLE_PER_ORBIT.
"""

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
import numpy.typing as npt

from core._validate import finite_float, utc_datetime64
from core.disturbances import models as dist
from core.errors import InputError
from core.orbit import Orbit

__all__ = [
    "FIELDS", "FieldModel", "FieldTable", "field_lvlh", "fourier_rows", "igrf_coefficients", "igrf_series",
    "igrf_table", "magnetic_field",
]

FIELDS = ("aligned_dipole", "tilted_dipole", "igrf")

IGRF_GRID = 32
"""Samples of IGRF in u and in GMST per turn: degree 15 in each needs more than 30."""
TABLE_PER_ORBIT = 256
"""Table intervals per orbit (tau step 2 pi / 256 = 0.0245 rad): the septic Hermite error bound for
a degree-15 harmonic of relative size 1e-3 is then (15 h)^8 1e-3 / (8! 256) ~ 1e-17."""
MAX_TABLE_INTERVALS = 2_000_000
"""Largest table (intervals): 2e6 x 24 floats is 384 MB; at TABLE_PER_ORBIT ~ 7,800 orbits, over a year."""



def gmst_rate_rad_s(epoch: Any) -> float:
    """d GMST / dt (rad/s) of core.disturbances.models.gmst_rad's IAU 1982 formula at the epoch.

    GMST is taken as linear in t from the epoch at this rate: the formula's curvature (its T^2 term)
    moves it by 0.093104 s (t / 36525 d)^2, 5e-13 rad after ten days and 2e-11 rad after 60.
    """
    j2000 = np.datetime64("2000-01-01T12:00:00", "s")
    tc = float((utc_datetime64(epoch, "epoch", "2020-01-01T00:00") - j2000) / np.timedelta64(1, "s")) / 3155760000.0
    seconds_per_second = (3155760000.0 + 8640184.812866 + 2.0 * 0.093104 * tc - 3.0 * 6.2e-6 * tc * tc) / 3155760000.0
    return 2.0 * math.pi / 86400.0 * seconds_per_second


@dataclass(frozen=True)
class FieldModel:
    """The field along a circular orbit (angles in rad, field in T, epoch ISO 8601 UTC).

    Attributes
    ----------
    field : str  One of FIELDS.
    inclination_rad, raan_rad, arg_latitude0_rad : float  Orbit plane and the argument of latitude at t = 0.
    field_t : float  Dipole field B0 at the IGRF reference radius (T), dipoles only.
    tilt_rad, axis_longitude_rad : float  Dipole tilt from the pole and the right ascension it leans to.
    epoch : str  Date of t = 0 (IGRF: coefficients and GMST).
    max_degree : int  Highest IGRF degree, 1 to 13.
    """

    field: str
    inclination_rad: float
    raan_rad: float = 0.0
    arg_latitude0_rad: float = 0.0
    field_t: float = dist.EARTH_DIPOLE_FIELD_T
    tilt_rad: float = 0.0
    axis_longitude_rad: float = 0.0
    epoch: str = "2020-01-01T00:00:00"
    max_degree: int = 13

    def dipole(self) -> "dist.MagneticDipoleTorque":
        """The core.disturbances.models dipole model of this field (zero dipole moment): its field_lvlh."""
        return dist.MagneticDipoleTorque(np.zeros(3), self.inclination_rad, self.raan_rad, self.arg_latitude0_rad,
                                         self.field_t, self.tilt_rad, self.axis_longitude_rad)

    def igrf(self) -> "dist.IgrfMagneticTorque":
        """The core.disturbances.models IGRF model of this field (zero dipole moment): ppigrf's values."""
        return dist.IgrfMagneticTorque(np.zeros(3), self.inclination_rad, self.raan_rad, self.arg_latitude0_rad,
                                       self.epoch, self.max_degree)


def magnetic_field(field: str = "aligned_dipole", *, inclination_rad: float, raan_rad: float = 0.0,
                   arg_latitude0_rad: float = 0.0, field_t: float = dist.EARTH_DIPOLE_FIELD_T,
                   tilt_rad: float | None = None, axis_longitude_rad: float = 0.0, epoch: Any = "2020-01-01T00:00",
                   max_degree: int = 13) -> FieldModel:
    """A FieldModel after checking its inputs.

    tilt_rad : float or None  tilted_dipole only; None gives the IGRF-13 2020 tilt (about 9.4 deg).
    The others as core.disturbances.models.magnetic_dipole_torque and igrf_magnetic_torque check them.
    """
    if field not in FIELDS:
        raise InputError(f"field must be one of {', '.join(FIELDS)}; found {field!r}")
    if field == "igrf":
        m = dist.igrf_magnetic_torque(np.zeros(3), inclination_rad=inclination_rad, raan_rad=raan_rad,
                                      arg_latitude0_rad=arg_latitude0_rad, epoch=epoch, max_degree=max_degree)
        return FieldModel("igrf", m.inclination_rad, m.raan_rad, m.arg_latitude0_rad, epoch=m.epoch,
                          max_degree=m.max_degree)
    if field == "aligned_dipole":
        tilt = 0.0
        if tilt_rad not in (None, 0.0):
            raise InputError(f"tilt_rad goes with the tilted_dipole field; the aligned dipole has none, "
                             f"found {tilt_rad}")
    else:
        tilt = dist.EARTH_DIPOLE_TILT_RAD if tilt_rad is None else finite_float(tilt_rad, "tilt_rad")
    d = dist.magnetic_dipole_torque(np.zeros(3), inclination_rad=inclination_rad, raan_rad=raan_rad,
                                    arg_latitude0_rad=arg_latitude0_rad, field_t=field_t, tilt_rad=tilt,
                                    axis_longitude_rad=axis_longitude_rad)
    return FieldModel(field, d.inclination_rad, d.raan_rad, d.arg_latitude0_rad, d.field_t, d.tilt_rad,
                      d.axis_longitude_rad)


def _check(model: Any, orbit: Any) -> None:
    if not isinstance(model, FieldModel):
        raise InputError(f"field must be a core.magnetics.FieldModel (magnetic_field), found {type(model).__name__}")
    if not isinstance(orbit, Orbit) or not orbit.is_circular:
        found = type(orbit).__name__ if not isinstance(orbit, Orbit) else f"eccentricity {orbit.eccentricity:g}"
        raise InputError(f"the magnetic field model needs a circular core.orbit.Orbit, found {found}")


def field_lvlh(model: FieldModel, orbit: Orbit, t_s: npt.ArrayLike) -> np.ndarray:
    """The field (T) in LVLH components at times t_s (s), (..., 3): the reference (ppigrf for IGRF)."""
    _check(model, orbit)
    if model.field == "igrf":
        return model.igrf().field_lvlh(t_s, orbit)
    return model.dipole().field_lvlh(t_s, orbit)


def fourier_rows(model: FieldModel, orbit: Orbit) -> list[tuple[int, np.ndarray, np.ndarray]]:
    """A dipole field's exact rows (k, cos (3), sin (3)) in tau = n t: B_L = sum cos cos k tau + sin sin k tau."""
    _check(model, orbit)
    if model.field == "igrf":
        raise InputError("the IGRF field is not periodic in the orbit: it has a table (igrf_table), not Fourier rows")
    n = orbit.mean_motion_rad_s
    tau = np.arange(dist.FOURIER_SAMPLES) * (2.0 * np.pi / dist.FOURIER_SAMPLES)
    harmonics = dist.fourier_harmonics(model.dipole().field_lvlh(tau / n, orbit))
    return [(k, c, s) for k, (c, s) in sorted(harmonics.items())]


def igrf_coefficients(model: FieldModel, orbit: Orbit) -> np.ndarray:
    """2-D Fourier coefficients of the IGRF field along the orbit (see _igrf_coefficients); cached, read-only."""
    _check(model, orbit)
    return _cached_coefficients(model.epoch, model.max_degree, orbit.semi_major_axis_m, model.inclination_rad,
                                model.raan_rad, model.arg_latitude0_rad)


@lru_cache(maxsize=64)
def _cached_coefficients(epoch: str, max_degree: int, radius_m: float, inclination_rad: float, raan_rad: float,
                         arg_latitude0_rad: float) -> np.ndarray:
    c = _igrf_coefficients(FieldModel("igrf", inclination_rad, raan_rad, arg_latitude0_rad, epoch=epoch,
                                      max_degree=max_degree), radius_m)
    c.flags.writeable = False
    return c


def _igrf_coefficients(model: FieldModel, radius_m: float) -> np.ndarray:
    """2-D Fourier coefficients C (IGRF_GRID, IGRF_GRID, 3) of the LVLH field in (u, GMST) (T).

    B_L(u, g) = sum_ab C[a, b] exp(i (a u + b g)) with a, b the FFT frequencies (np.fft.fftfreq * IGRF_GRID),
    from ppigrf on the grid u = u0 + 2 pi (j + 1/2) / IGRF_GRID (the half step keeps a polar orbit's grid
    off the poles, where ppigrf divides by sin(colatitude)), g = 2 pi j / IGRF_GRID.
    """
    m = IGRF_GRID
    du = 2.0 * np.pi / m
    u = (np.arange(m) + 0.5) * du
    g = np.arange(m) * du
    # times at which the orbit sits at (u0 + u_j) and GMST = g_l: GMST(epoch + t) = g0 + rate t
    g0 = float(dist.gmst_rad(model.epoch, 0.0))
    t = ((g[None, :] - g0) / gmst_rate_rad_s(model.epoch)) * np.ones((m, 1))
    uu = model.arg_latitude0_rad + u[:, None] * np.ones((1, m))
    b = dist.igrf_field_lvlh(radius_m, model.inclination_rad, model.raan_rad, uu.ravel(), model.epoch,
                             t.ravel(), model.max_degree).reshape(m, m, 3)
    c = np.fft.fft2(b, axes=(0, 1)) / (m * m)
    # the u grid starts half a step after u0: shift its phase back
    a = np.fft.fftfreq(m) * m
    return c * np.exp(-1j * a * 0.5 * du)[:, None, None]


def _weighted(coefficients: np.ndarray, ratio: float, p: int) -> np.ndarray:
    """C[a, b] (i (a + b ratio))^p: the coefficients of d^p/dtau^p, as the phase is (a + b ratio) tau + b g0."""
    m = coefficients.shape[0]
    freq = np.fft.fftfreq(m) * m
    return coefficients * ((1j * (freq[:, None] + ratio * freq[None, :])) ** p)[:, :, None]


def igrf_series(model: FieldModel, orbit: Orbit, coefficients: np.ndarray, tau: npt.ArrayLike,
                derivatives: int = 0) -> np.ndarray:
    """d^p B_L / dtau^p (T per rad^p) for p = 0..derivatives at tau = n t (any times) from the 2-D series.

    u - u0 = tau and g = GMST(epoch) + (rate / n) tau. Returns (derivatives + 1, N, 3).
    """
    tau = np.atleast_1d(np.asarray(tau, dtype=float))
    freq = np.fft.fftfreq(coefficients.shape[0]) * coefficients.shape[0]
    ratio = gmst_rate_rad_s(model.epoch) / orbit.mean_motion_rad_s
    g0 = float(dist.gmst_rad(model.epoch, 0.0))
    eu = np.exp(1j * freq[None, :] * tau[:, None])
    eg = np.exp(1j * freq[None, :] * (g0 + ratio * tau[:, None]))
    return np.stack([np.einsum("abc,na,nb->nc", _weighted(coefficients, ratio, p), eu, eg, optimize=True).real
                     for p in range(derivatives + 1)])


def _grid_series(model: FieldModel, orbit: Orbit, coefficients: np.ndarray, per_orbit: int, count: int,
                 derivatives: int) -> np.ndarray:
    """igrf_series at tau_j = 2 pi j / per_orbit, j < count. With j = k per_orbit + i the phase is
    a tau_i + b (g0 + ratio tau_i) + b ratio 2 pi k (a integer): the sums over a and b are done once
    for the nodes i of one orbit, and orbit k only multiplies the b terms by exp(i b ratio 2 pi k)."""
    m = coefficients.shape[0]
    freq = np.fft.fftfreq(m) * m
    ratio = gmst_rate_rad_s(model.epoch) / orbit.mean_motion_rad_s
    g0 = float(dist.gmst_rad(model.epoch, 0.0))
    tau_orbit = np.arange(per_orbit) * (2.0 * np.pi / per_orbit)
    eu = np.exp(1j * freq[None, :] * tau_orbit[:, None])  # (i, a)
    eg = np.exp(1j * freq[None, :] * (g0 + ratio * tau_orbit)[:, None])  # (i, b)
    orbits = -(-count // per_orbit)
    turn = np.exp(1j * 2.0 * np.pi * ratio * np.arange(orbits)[:, None] * freq[None, :])  # (k, b)
    out = np.empty((derivatives + 1, count, 3))
    for p in range(derivatives + 1):
        q = (eu @ _weighted(coefficients, ratio, p).reshape(m, m * 3)).reshape(per_orbit, m, 3) * eg[:, :, None]
        full = (turn @ q.transpose(1, 0, 2).reshape(m, per_orbit * 3)).real
        out[p] = full.reshape(orbits * per_orbit, 3)[:count]
    return out


# septic Hermite: p(s) = sum c_j s^j with p^(r)(0) = f0_r and p^(r)(1) = f1_r, r = 0..3 (s units)
_HERMITE_HIGH = np.linalg.inv(np.array([[math.perm(j, r) for j in range(4, 8)] for r in range(4)], dtype=float))


@dataclass(frozen=True)
class FieldTable:
    """A field along the orbit as one polynomial per interval, the kernel's FIELD_TABLE source.

    Attributes
    ----------
    tau0, dtau : float  Start and spacing (tau = n t, rad).
    coefficients : (J, 3, 8) array  Per interval and component, the septic's c_0..c_7 in s = (tau - tau_j) / dtau (T).
    """

    tau0: float
    dtau: float
    coefficients: np.ndarray

    @property
    def degree(self) -> int:
        return self.coefficients.shape[2] - 1

    def __call__(self, tau: npt.ArrayLike) -> np.ndarray:
        """The tabulated field (T) at tau (N,) -> (N, 3) (numpy; the kernel evaluates the same)."""
        x = (np.atleast_1d(np.asarray(tau, dtype=float)) - self.tau0) / self.dtau
        i = np.clip(np.floor(x).astype(int), 0, self.coefficients.shape[0] - 1)
        s = (x - i)[:, None]
        c = self.coefficients[i]
        v = c[:, :, -1]
        for j in range(self.degree - 1, -1, -1):
            v = v * s + c[:, :, j]
        return np.asarray(v)


def igrf_table(model: FieldModel, orbit: Orbit, t_end_s: float, per_orbit: int = TABLE_PER_ORBIT) -> FieldTable:
    """The IGRF field from t = 0 to t_end_s (s) as a FieldTable with per_orbit intervals per orbit.

    The last few tables are kept (runs of a sweep share theirs); their arrays are read-only.
    """
    if model.field != "igrf":
        raise InputError(f"igrf_table needs the igrf field, found {model.field!r}")
    _check(model, orbit)
    dtau = 2.0 * np.pi / per_orbit
    intervals = max(1, math.ceil(float(t_end_s) * orbit.mean_motion_rad_s / dtau))
    if intervals > MAX_TABLE_INTERVALS:
        raise InputError(f"the IGRF table of this run would need {intervals} intervals; expected at most "
                         f"{MAX_TABLE_INTERVALS} ({MAX_TABLE_INTERVALS // per_orbit} orbits): shorten the run")
    return _cached_table(model, orbit, intervals, per_orbit)


@lru_cache(maxsize=4)
def _cached_table(model: FieldModel, orbit: Orbit, intervals: int, per_orbit: int) -> FieldTable:
    coefficients = igrf_coefficients(model, orbit)
    dtau = 2.0 * np.pi / per_orbit
    d = _grid_series(model, orbit, coefficients, per_orbit, intervals + 1, 3)  # (4, J + 1, 3)
    scale = dtau ** np.arange(4)
    f0 = d[:, :-1, :] * scale[:, None, None]  # derivatives in s units
    f1 = d[:, 1:, :] * scale[:, None, None]
    low = np.stack([f0[0], f0[1], f0[2] / 2.0, f0[3] / 6.0], axis=-1)  # (J, 3, 4): c_0..c_3
    # the end conditions sum_j perm(j, r) c_j = f1_r; subtract the low coefficients' share, solve for c_4..c_7
    rhs = np.stack([f1[r] - sum(math.perm(j, r) * low[..., j] for j in range(r, 4)) for r in range(4)], axis=-1)
    high = rhs @ _HERMITE_HIGH.T
    table = np.ascontiguousarray(np.concatenate([low, high], axis=-1))
    table.flags.writeable = False
    return FieldTable(0.0, dtau, table)
