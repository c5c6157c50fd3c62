"""Disturbance torques besides gravity gradient: constant, orbit-harmonic, aerodynamic, magnetic.

Every model is a frozen dataclass with

* ``torque_body(t_s, dcm, orbit)``: the torque (N m, body axes) at times t_s (s) and attitudes
  dcm = A_B/LVLH (..., 3, 3) on a circular orbit; what a simulation integrates;
* ``harmonics(orbit)``: the torque at the nominal attitude (body = LVLH) as a Fourier series in
  the orbit angle n t, ``{k: (cos_n_m, sin_n_m)}`` with the torque
  ``sum_k cos_k cos(k n t) + sin_k sin(k n t)``; what the pointing budget forces the linear
  model with (core.pointing.budget).

Geometry (circular orbit of radius R, mean motion n): LVLH x radial, y along the velocity, z the
orbit normal. ECI components of the LVLH axes follow from the inclination i, the node Omega and
the argument of latitude u = u0 + n t. The atmosphere is at rest in inertial space (its
co-rotation with the Earth, ~7 % of the orbital speed, is left out) and the flow is the orbital
velocity V = n R along LVLH y.
"""

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import numpy.typing as npt

from core._validate import finite_array, finite_float, positive_float, utc_datetime64
from core.body.body_axes import vectors_to_principal
from core.disturbances.atmosphere import Atmosphere, orbit_density
from core.errors import InputError
from core.orbit import Orbit

KINDS = ("constant_body", "constant_lvlh", "harmonic_body", "harmonic_lvlh", "aerodynamic", "magnetic_dipole")

FOURIER_SAMPLES = 64
"""Samples per orbit of the FFT that turns an orbit-periodic nominal torque into harmonics. Exact
(to rounding) for trigonometric polynomials of degree < 32 in the orbit angle: the aerodynamic
torque with a fixed density is degree 0, the dipole field's torque degree 2."""
MAX_HARMONIC = 31
"""Highest orbit harmonic k a harmonic_* torque may have (FOURIER_SAMPLES / 2 - 1)."""

# IGRF-13 dipole (degree 1) Gauss coefficients at 2020.0 (nT), reference radius 6371.2 km.
IGRF13_2020_G10_NT, IGRF13_2020_G11_NT, IGRF13_2020_H11_NT = -29404.8, -1450.9, 4652.5
IGRF_REFERENCE_RADIUS_M = 6371.2e3
"""Reference radius a of the IGRF spherical-harmonic expansion (m)."""
EARTH_DIPOLE_FIELD_T = 1e-9 * math.sqrt(IGRF13_2020_G10_NT**2 + IGRF13_2020_G11_NT**2 + IGRF13_2020_H11_NT**2)
"""B0: equatorial field of the IGRF-13 2020 dipole at the reference radius (T), about 29.8 uT."""
EARTH_DIPOLE_TILT_RAD = math.acos(-IGRF13_2020_G10_NT * 1e-9 / EARTH_DIPOLE_FIELD_T)
"""Angle between the IGRF-13 2020 dipole axis and the rotation axis (rad), about 9.4 deg."""


def _vec3(value, name):
    return finite_array(value, name, shape=(3,))


def _nonnegative(value, name):
    x = finite_float(value, name)
    if x < 0.0:
        raise InputError(f"{name} must be >= 0, found {x:g}")
    return x


def _times(t_s):
    return np.asarray(t_s, dtype=float)


def _rotate(dcm, v_lvlh):
    """Body components A_B/LVLH v of LVLH vectors v (..., 3); dcm (..., 3, 3) or (3, 3)."""
    return np.einsum("...ij,...j->...i", np.asarray(dcm, dtype=float), v_lvlh)


def cross(a: Any, b: Any) -> np.ndarray:
    """a x b over the last axis, broadcasting: np.cross's axis handling costs ~40 us a call, which
    dominated the nonlinear check's right-hand side."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1], a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def fourier_harmonics(samples: npt.ArrayLike, rtol: float = 1e-13) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Harmonics of one period sampled at N equal steps from 0: ``{k: (cos, sin)}`` per column.

    samples : (N, 3) array at angles 2 pi j / N. Harmonics below rtol times the largest
    coefficient are dropped (rounding noise), so a constant comes back as ``{0: (c, 0)}``.
    """
    s = np.asarray(samples, dtype=float)
    n = s.shape[0]
    f = np.fft.rfft(s, axis=0) / n
    scale = max(float(np.max(np.abs(f))), 1e-300)
    out = {}
    for k in range(n // 2):  # the Nyquist term cannot be split into cos and sin
        c = 2.0 * f[k].real if k else f[0].real
        si = -2.0 * f[k].imag if k else np.zeros(3)
        c = np.where(np.abs(c) > rtol * scale, c, 0.0)
        si = np.where(np.abs(si) > rtol * scale, si, 0.0)
        if np.any(c) or np.any(si):
            out[k] = (c, si)
    return out


def _sampled_harmonics(model, orbit):
    n = orbit.mean_motion_rad_s
    t = np.arange(FOURIER_SAMPLES) * (2.0 * np.pi / FOURIER_SAMPLES) / n
    return fourier_harmonics(model.torque_body(t, np.eye(3), orbit) * np.ones((t.size, 3)))


@dataclass(frozen=True)
class ConstantTorque:
    """A constant torque (N m) fixed in body axes (frame ``body``) or in LVLH axes (``lvlh``)."""

    torque_n_m: np.ndarray
    frame: str = "body"
    name: str = ""

    @property
    def kind(self) -> str:
        return f"constant_{self.frame}"

    def torque_body(self, t_s: npt.ArrayLike, dcm: np.ndarray, orbit: Any) -> np.ndarray:
        t = _times(t_s)
        if self.frame == "body":
            return np.broadcast_to(self.torque_n_m, np.shape(t) + (3,)).copy()
        return _rotate(dcm, np.broadcast_to(self.torque_n_m, np.shape(t) + (3,)))

    def harmonics(self, orbit: Any) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        return {0: (np.array(self.torque_n_m, dtype=float), np.zeros(3))} if np.any(self.torque_n_m) else {}


@dataclass(frozen=True)
class HarmonicTorque:
    """``cos_n_m cos(k n t) + sin_n_m sin(k n t)`` (N m), in body or LVLH axes; k = harmonic >= 1."""

    harmonic: int
    cos_n_m: np.ndarray
    sin_n_m: np.ndarray
    frame: str = "body"
    name: str = ""

    @property
    def kind(self) -> str:
        return f"harmonic_{self.frame}"

    def _lvlh_or_body(self, t_s, orbit):
        ph = self.harmonic * orbit.mean_motion_rad_s * _times(t_s)
        return np.cos(ph)[..., None] * self.cos_n_m + np.sin(ph)[..., None] * self.sin_n_m

    def torque_body(self, t_s: npt.ArrayLike, dcm: np.ndarray, orbit: Any) -> np.ndarray:
        m = self._lvlh_or_body(t_s, orbit)
        return m if self.frame == "body" else _rotate(dcm, m)

    def harmonics(self, orbit: Any) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        return {self.harmonic: (np.array(self.cos_n_m, dtype=float), np.array(self.sin_n_m, dtype=float))}


def constant_torque(torque_n_m: npt.ArrayLike, frame: str = "body", name: str = "") -> "ConstantTorque":
    """A ConstantTorque after checking its inputs (frame ``body`` or ``lvlh``)."""
    if frame not in ("body", "lvlh"):
        raise InputError(f"frame must be body or lvlh, found {frame!r}")
    return ConstantTorque(_vec3(torque_n_m, "torque_n_m"), frame, name)


def harmonic_torque(harmonic: int, cos_n_m: npt.ArrayLike, sin_n_m: npt.ArrayLike, frame: str = "body",
                    name: str = "") -> "HarmonicTorque":
    """A HarmonicTorque after checking its inputs (1 <= harmonic <= MAX_HARMONIC)."""
    if frame not in ("body", "lvlh"):
        raise InputError(f"frame must be body or lvlh, found {frame!r}")
    if isinstance(harmonic, bool) or not isinstance(harmonic, (int, np.integer)) or not 1 <= harmonic <= MAX_HARMONIC:
        raise InputError(f"harmonic must be an integer from 1 to {MAX_HARMONIC}, found {harmonic!r}")
    return HarmonicTorque(int(harmonic), _vec3(cos_n_m, "cos_n_m"), _vec3(sin_n_m, "sin_n_m"), frame, name)


# --- aerodynamic -------------------------------------------------------------------------------


@dataclass(frozen=True)
class AerodynamicTorque:
    """Drag torque of flat plates (or a box given by its projected areas) in free-molecular flow.

    Plate j (area A_j, outward unit normal n_j, centre r_j from the centre of mass, body axes)
    takes the force F_j = -1/2 rho V^2 Cd A_j max(0, n_j . v) v when its front faces the flow
    (v the unit velocity in body axes) and the torque r_j x F_j. A box given by projected areas
    (Ax, Ay, Az) of its faces normal to x, y, z has the projected area Ax |vx| + Ay |vy| + Az |vz|
    and its force acts at the centre of pressure ``cp_offset_m``.

    Attributes
    ----------
    density_kg_m3 : float  Atmospheric density (kg/m^3), held along the orbit.
    drag_coefficient : float  Cd (dimensionless), about 2.2 for free-molecular flow.
    normals, areas_m2, centers_m : (P, 3), (P,), (P, 3)  Plates, or None for a box.
    projected_areas_m2 : (3,) or None  Box face areas normal to x, y, z (m^2).
    cp_offset_m : (3,)  Centre of pressure of the box from the centre of mass (m).
    """

    density_kg_m3: float
    drag_coefficient: float
    normals: Any = None
    areas_m2: Any = None
    centers_m: Any = None
    projected_areas_m2: Any = None
    cp_offset_m: np.ndarray | None = None
    name: str = ""
    kind: str = "aerodynamic"

    def dynamic_pressure_pa(self, orbit: Any) -> float:
        """q = 1/2 rho V^2 with V = n R the circular orbital speed (Pa)."""
        v = orbit.mean_motion_rad_s * orbit.semi_major_axis_m
        return 0.5 * self.density_kg_m3 * v * v

    def torque_body(self, t_s: npt.ArrayLike, dcm: np.ndarray, orbit: Any) -> np.ndarray:
        t = _times(t_s)
        vhat = _rotate(dcm, np.array([0.0, 1.0, 0.0])) * np.ones(np.shape(t) + (1,))
        qcd = self.dynamic_pressure_pa(orbit) * self.drag_coefficient
        if self.projected_areas_m2 is not None:
            area = np.abs(vhat) @ self.projected_areas_m2
            return cross(self.cp_offset_m, -qcd * area[..., None] * vhat)
        cosines = np.maximum(vhat @ self.normals.T, 0.0)  # (..., P)
        forces = -qcd * (cosines * self.areas_m2)[..., None] * vhat[..., None, :]  # (..., P, 3)
        return np.sum(cross(self.centers_m, forces), axis=-2)

    def harmonics(self, orbit: Any) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        return _sampled_harmonics(self, orbit)


def aerodynamic_torque(*, density_kg_m3: float | None = None, drag_coefficient: float = 2.2, plates: Any = None,
                       projected_areas_m2: npt.ArrayLike | None = None, cp_offset_m: npt.ArrayLike | None = None,
                       name: str = "", atmosphere: Atmosphere | None = None,
                       orbit: Orbit | None = None) -> "AerodynamicTorque":
    """An AerodynamicTorque after checking its inputs.

    density_kg_m3 : float  The density (kg/m^3); or atmosphere with the orbit: NRLMSIS at the orbit's altitude
        (core.disturbances.atmosphere.orbit_density).
    plates : sequence of (area_m2, normal (3,), center_m (3,)); or projected_areas_m2 (3,) with
    cp_offset_m (3,). Give exactly one of the two descriptions.
    """
    if (density_kg_m3 is None) == (atmosphere is None):
        raise InputError("give exactly one of density_kg_m3 and atmosphere for the aerodynamic model")
    if atmosphere is not None:
        if orbit is None:
            raise InputError("the atmosphere's density is taken at the orbit's altitude: expected an orbit, found none")
        density_kg_m3 = orbit_density(orbit, atmosphere)
    rho = _nonnegative(density_kg_m3, "density_kg_m3")
    cd = positive_float(drag_coefficient, "drag_coefficient")
    if (plates is None) == (projected_areas_m2 is None):
        raise InputError("give exactly one of plates and projected_areas_m2 for the aerodynamic model")
    if projected_areas_m2 is not None:
        areas = _vec3(projected_areas_m2, "projected_areas_m2")
        if np.any(areas < 0):
            raise InputError(f"projected_areas_m2 must be >= 0, found {areas.tolist()}")
        cp = _vec3(np.zeros(3) if cp_offset_m is None else cp_offset_m, "cp_offset_m")
        return AerodynamicTorque(rho, cd, projected_areas_m2=areas, cp_offset_m=cp, name=name)
    if cp_offset_m is not None:
        raise InputError("cp_offset_m goes with projected_areas_m2; a plate has its own center_m")
    if len(plates) == 0:
        raise InputError("plates must hold at least one plate, found none")
    areas, normals, centers = [], [], []
    for j, (area, normal, center) in enumerate(plates):
        a = _nonnegative(area, f"plates[{j}].area_m2")
        nrm = _vec3(normal, f"plates[{j}].normal")
        size = float(np.linalg.norm(nrm))
        if not size > 0.0:
            raise InputError(f"plates[{j}].normal must be a nonzero vector, found {nrm.tolist()}")
        areas.append(a)
        normals.append(nrm / size)
        centers.append(_vec3(center, f"plates[{j}].center_m"))
    return AerodynamicTorque(rho, cd, normals=np.array(normals), areas_m2=np.array(areas),
                             centers_m=np.array(centers), name=name)


# --- magnetic ----------------------------------------------------------------------------------


def lvlh_axes_eci(inclination_rad: float, raan_rad: float, u_rad: npt.ArrayLike) -> tuple[Any, Any, Any]:
    """ECI components of the LVLH unit vectors (x radial, y along-track, z orbit normal).

    Returns three (..., 3) arrays for arguments of latitude u (rad).
    """
    u = np.asarray(u_rad, dtype=float)
    ci, si = math.cos(inclination_rad), math.sin(inclination_rad)
    co, so = math.cos(raan_rad), math.sin(raan_rad)
    cu, su = np.cos(u), np.sin(u)
    x = np.stack([cu * co - su * ci * so, cu * so + su * ci * co, su * si], axis=-1)
    y = np.stack([-su * co - cu * ci * so, -su * so + cu * ci * co, cu * si], axis=-1)
    z = np.broadcast_to(np.array([si * so, -si * co, ci]), x.shape)
    return x, y, z


def dipole_field_lvlh(radius_m: float, inclination_rad: float, raan_rad: float, u_rad: Any,
                      field_t: float = EARTH_DIPOLE_FIELD_T, tilt_rad: float = 0.0, axis_longitude_rad: float = 0.0,
                      reference_radius_m: float = IGRF_REFERENCE_RADIUS_M) -> np.ndarray:
    """Field of a centred dipole along the orbit in LVLH components (T).

    B = B0 (a / r)^3 [3 (m . rhat) rhat - m], m the unit dipole axis: -z_ECI for the aligned
    dipole (the field points north at the equator), tilted by tilt_rad towards the ECI
    direction at right ascension axis_longitude_rad (held fixed in inertial space: the Earth's
    rotation under the orbit is left out).
    """
    st, ct = math.sin(tilt_rad), math.cos(tilt_rad)
    m = -np.array([st * math.cos(axis_longitude_rad), st * math.sin(axis_longitude_rad), ct])
    ex, ey, ez = lvlh_axes_eci(inclination_rad, raan_rad, u_rad)
    scale = field_t * (reference_radius_m / radius_m) ** 3
    # 3 (m . rhat) rhat - m in LVLH components: rhat = ex, so x gets 2 m.ex, y and z get -m.e
    return scale * np.stack([2.0 * (ex @ m), -(ey @ m), -(ez @ m)], axis=-1)


@dataclass(frozen=True)
class MagneticDipoleTorque:
    """Torque m x B (N m) of a residual dipole m (A m^2, body axes) in the Earth's dipole field.

    Attributes
    ----------
    dipole_a_m2 : (3,)  Residual dipole in body axes (A m^2).
    inclination_rad, raan_rad : float  Orbit inclination and right ascension of the node (rad).
    arg_latitude0_rad : float  Argument of latitude at t = 0 (rad); u = u0 + n t.
    field_t : float  Equatorial dipole field B0 at the reference radius (T).
    tilt_rad, axis_longitude_rad : float  Tilt of the dipole axis from the pole and the right
        ascension it leans towards (rad); 0 for the aligned dipole.
    """

    dipole_a_m2: np.ndarray
    inclination_rad: float
    raan_rad: float = 0.0
    arg_latitude0_rad: float = 0.0
    field_t: float = EARTH_DIPOLE_FIELD_T
    tilt_rad: float = 0.0
    axis_longitude_rad: float = 0.0
    name: str = ""
    kind: str = "magnetic_dipole"

    def field_lvlh(self, t_s: npt.ArrayLike, orbit: Any) -> np.ndarray:
        u = self.arg_latitude0_rad + orbit.mean_motion_rad_s * _times(t_s)
        return dipole_field_lvlh(orbit.semi_major_axis_m, self.inclination_rad, self.raan_rad, u, self.field_t,
                                 self.tilt_rad, self.axis_longitude_rad)

    def torque_body(self, t_s: npt.ArrayLike, dcm: np.ndarray, orbit: Any) -> np.ndarray:
        b_body = _rotate(dcm, self.field_lvlh(t_s, orbit))
        return cross(self.dipole_a_m2, b_body)

    def harmonics(self, orbit: Any) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        return _sampled_harmonics(self, orbit)


def magnetic_dipole_torque(dipole_a_m2: npt.ArrayLike, *, inclination_rad: float, raan_rad: float = 0.0,
                           arg_latitude0_rad: float = 0.0, field_t: float = EARTH_DIPOLE_FIELD_T, tilt_rad: float = 0.0,
                           axis_longitude_rad: float = 0.0, name: str = "") -> "MagneticDipoleTorque":
    """A MagneticDipoleTorque after checking its inputs (angles in rad, field in T)."""
    inc = finite_float(inclination_rad, "inclination_rad")
    if not 0.0 <= inc <= math.pi:
        raise InputError(f"inclination_rad must be in [0, pi], found {inc:g}")
    return MagneticDipoleTorque(
        _vec3(dipole_a_m2, "dipole_a_m2"), inc, finite_float(raan_rad, "raan_rad"),
        finite_float(arg_latitude0_rad, "arg_latitude0_rad"), _nonnegative(field_t, "field_t"),
        finite_float(tilt_rad, "tilt_rad"), finite_float(axis_longitude_rad, "axis_longitude_rad"), name,
    )


POLE_GUARD_RAD = 1e-8
"""Smallest colatitude handed to ppigrf (rad): its Bphi divides by sin(theta)."""
IGRF_DATES = ("1900-01-01", "2030-01-01")
"""Epochs the IGRF coefficients shipped with ppigrf cover (IGRF-14: 1900 to 2030)."""


def _epoch(value, name="epoch"):
    """An ISO 8601 epoch (UTC, or with a zone) as datetime64[s]; "now" and other moving times are refused."""
    return utc_datetime64(value, name, "2020-01-01T00:00")


def gmst_rad(epoch: Any, t_s: npt.ArrayLike = 0.0) -> Any:
    """Greenwich mean sidereal time (rad, in [0, 2 pi)) at epoch + t_s, IAU 1982 (UT1 taken as UTC).

    GMST = 67310.54841 s + (876600 h + 8640184.812866 s) T + 0.093104 s T^2 - 6.2e-6 s T^3, T in
    Julian centuries of UT1 from J2000.0 (2000-01-01T12:00) (Vallado, Fundamentals of Astrodynamics).
    """
    j2000 = np.datetime64("2000-01-01T12:00:00", "s")
    days = (_epoch(epoch) - j2000) / np.timedelta64(1, "s") / 86400.0 + np.asarray(t_s, dtype=float) / 86400.0
    tc = days / 36525.0
    sec = 67310.54841 + (876600.0 * 3600.0 + 8640184.812866) * tc + 0.093104 * tc**2 - 6.2e-6 * tc**3
    return np.mod(sec, 86400.0) * (2.0 * np.pi / 86400.0)


def igrf_field_lvlh(radius_m: float, inclination_rad: float, raan_rad: float, u_rad: npt.ArrayLike, epoch: Any,
                    t_s: npt.ArrayLike, max_degree: int = 13) -> np.ndarray:
    """IGRF field (ppigrf, geocentric) along a circular orbit in LVLH components (T).

    The position in ECI (from i, node, u) is turned into the Earth-fixed frame by GMST(epoch + t),
    the field (Br, Btheta, Bphi) is evaluated there at the epoch's coefficients, and turned back.
    """
    import ppigrf  # deferred: only the igrf field needs it (and pandas)

    t = np.atleast_1d(np.asarray(t_s, dtype=float))
    u = np.broadcast_to(np.asarray(u_rad, dtype=float), t.shape)
    ex, ey, ez = lvlh_axes_eci(inclination_rad, raan_rad, u)
    g = gmst_rad(epoch, t)
    cg, sg = np.cos(g), np.sin(g)
    x = cg * ex[..., 0] + sg * ex[..., 1]  # Earth-fixed components of rhat
    y = -sg * ex[..., 0] + cg * ex[..., 1]
    z = ex[..., 2]
    # colatitude kept 1e-8 rad (7 cm) off the poles, where ppigrf divides Bphi by sin(theta)
    theta = np.clip(np.arccos(np.clip(z, -1.0, 1.0)), POLE_GUARD_RAD, np.pi - POLE_GUARD_RAD)
    phi = np.arctan2(y, x)
    when = _epoch(epoch).astype("datetime64[us]").astype(object)
    br, bth, bph = (np.asarray(b, dtype=float).reshape(t.shape) * 1e-9 for b in ppigrf.igrf_gc(
        np.full(t.shape, radius_m / 1e3), np.degrees(theta), np.degrees(phi), when, max_degree=max_degree))
    st, ct, sp, cp = np.sin(theta), np.cos(theta), np.sin(phi), np.cos(phi)
    bx = br * st * cp + bth * ct * cp - bph * sp
    by = br * st * sp + bth * ct * sp + bph * cp
    bz = br * ct - bth * st
    b_eci = np.stack([cg * bx - sg * by, sg * bx + cg * by, bz], axis=-1)
    return np.stack([np.sum(b_eci * ex, -1), np.sum(b_eci * ey, -1), np.sum(b_eci * ez, -1)], axis=-1)


@dataclass(frozen=True)
class IgrfMagneticTorque:
    """Torque m x B (N m) of a residual dipole m (A m^2, body axes) in the IGRF field (ppigrf).

    The Earth turns under the orbit, so the field is not periodic in the orbit: the budget's
    harmonics are those of the first orbit from the epoch. Evaluating ppigrf costs ~20 ms per
    call, so a simulation uses :meth:`tabulated` (a cubic spline of B in LVLH over the run).
    """

    dipole_a_m2: np.ndarray
    inclination_rad: float
    raan_rad: float
    arg_latitude0_rad: float
    epoch: str
    max_degree: int = 13
    name: str = ""
    kind: str = "magnetic_dipole"

    def field_lvlh(self, t_s: npt.ArrayLike, orbit: Any) -> np.ndarray:
        t = _times(t_s)
        u = self.arg_latitude0_rad + orbit.mean_motion_rad_s * t
        b = igrf_field_lvlh(orbit.semi_major_axis_m, self.inclination_rad, self.raan_rad, u, self.epoch, t,
                            self.max_degree)
        return b.reshape(np.shape(t) + (3,))

    def torque_body(self, t_s: npt.ArrayLike, dcm: np.ndarray, orbit: Any) -> np.ndarray:
        return cross(self.dipole_a_m2, _rotate(dcm, self.field_lvlh(t_s, orbit)))

    def harmonics(self, orbit: Any) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        return _sampled_harmonics(self, orbit)

    def tabulated(self, orbit: Any, t_end_s: float, per_orbit: int = 128) -> "TabulatedFieldTorque":
        """The same torque with B(t) from a cubic spline through per_orbit samples per orbit."""
        from scipy.interpolate import CubicSpline

        count = max(math.ceil(t_end_s / orbit.period_s * per_orbit), 4) + 1
        t = np.linspace(0.0, float(t_end_s), count)
        return TabulatedFieldTorque(self.dipole_a_m2, CubicSpline(t, self.field_lvlh(t, orbit), axis=0), self.name)


@dataclass(frozen=True)
class TabulatedFieldTorque:
    """m x B with B(t) in LVLH from a spline (see IgrfMagneticTorque.tabulated)."""

    dipole_a_m2: np.ndarray
    field_spline: Any
    name: str = ""
    kind: str = "magnetic_dipole"

    def torque_body(self, t_s: npt.ArrayLike, dcm: np.ndarray, orbit: Any) -> np.ndarray:
        return cross(self.dipole_a_m2, _rotate(dcm, self.field_spline(_times(t_s))))


def igrf_magnetic_torque(dipole_a_m2: npt.ArrayLike, *, inclination_rad: float, raan_rad: float = 0.0,
                         arg_latitude0_rad: float = 0.0, epoch: Any = "2020-01-01T00:00", max_degree: int = 13,
                         name: str = "") -> "IgrfMagneticTorque":
    """An IgrfMagneticTorque after checking its inputs (angles in rad, epoch ISO 8601 UTC)."""
    inc = finite_float(inclination_rad, "inclination_rad")
    if not 0.0 <= inc <= math.pi:
        raise InputError(f"inclination_rad must be in [0, pi], found {inc:g}")
    when = _epoch(epoch)
    lo, hi = (np.datetime64(d, "s") for d in IGRF_DATES)
    if not lo <= when <= hi:
        raise InputError(f"epoch must lie within the IGRF coefficients, {IGRF_DATES[0]} to {IGRF_DATES[1]}; "
                         f"found {when}")
    if isinstance(max_degree, bool) or not isinstance(max_degree, (int, np.integer)) or not 1 <= max_degree <= 13:
        raise InputError(f"max_degree must be an integer from 1 to 13, found {max_degree!r}")
    return IgrfMagneticTorque(_vec3(dipole_a_m2, "dipole_a_m2"), inc, finite_float(raan_rad, "raan_rad"),
                              finite_float(arg_latitude0_rad, "arg_latitude0_rad"), str(when), int(max_degree), name)


def in_principal_axes(disturbance: Any, dcm_body_from_given: npt.ArrayLike) -> Any:
    """The disturbance with its body-axis vectors given in structure axes G turned into the principal axes P.

    v_P = D v_G with D = dcm_body_from_given (core.body.body_axes, docs/physics.md#structure-axes): body
    torques and harmonic amplitudes, dipoles, plate normals and centres. LVLH vectors are unchanged.
    A box of projected areas along G becomes its six faces as plates (normals +-e_i of G, each at the
    box's centre of pressure): max(0, n.v) + max(0, -n.v) = |n.v|, so the torque is the box's exactly.

    Raises InputError for an object that is not one of this module's models.
    """
    def turn(v):
        return vectors_to_principal(v, dcm_body_from_given)

    if isinstance(disturbance, ConstantTorque):
        if disturbance.frame != "body":
            return disturbance
        return replace(disturbance, torque_n_m=turn(disturbance.torque_n_m))
    if isinstance(disturbance, HarmonicTorque):
        if disturbance.frame != "body":
            return disturbance
        return replace(disturbance, cos_n_m=turn(disturbance.cos_n_m), sin_n_m=turn(disturbance.sin_n_m))
    if isinstance(disturbance, AerodynamicTorque):
        if disturbance.projected_areas_m2 is not None:
            faces = np.vstack([np.eye(3), -np.eye(3)])
            return replace(disturbance, normals=turn(faces), areas_m2=np.tile(disturbance.projected_areas_m2, 2),
                           centers_m=np.tile(turn(disturbance.cp_offset_m), (6, 1)), projected_areas_m2=None,
                           cp_offset_m=None)
        return replace(disturbance, normals=turn(disturbance.normals), centers_m=turn(disturbance.centers_m))
    if isinstance(disturbance, MagneticDipoleTorque | IgrfMagneticTorque | TabulatedFieldTorque):
        return replace(disturbance, dipole_a_m2=turn(disturbance.dipole_a_m2))
    raise InputError(f"expected a disturbance model of core.disturbances.models, found {type(disturbance).__name__}")
