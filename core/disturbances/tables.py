"""core.disturbances.models models, a wheel and a damper as the arrays the compiled kernel evaluates.

The compiled right-hand side (core.integrators.rhs, its extensions) cannot call the models'
numpy ``torque_body``; this module turns each model into rows of two tables, in the kernel's
units (torques over n^2, momenta over n, so in kg m^2):

* ``terms``: Fourier rows in the orbit angle tau = n t (rad): a body torque, an LVLH torque or,
  for a residual dipole m, the LVLH magnetic field B (T) whose torque is m x (A B). Constant and
  harmonic torques are one row each; the centred dipole field along a circular orbit is a
  trigonometric polynomial of degree 1 in the argument of latitude u = u0 + n t, so its
  core.disturbances.models.fourier_harmonics rows (k = 0, 1) are exact, not an approximation.
* ``plates``: the aerodynamic model's plates (a box's projected areas become three two-sided
  plates at the centre of pressure), with 1/2 rho V^2 Cd A / n^2.

Harmonic torques use cos(k n t) and sin(k n t) on every orbit, eccentric ones too (n the mean
motion, so the phase is the mean anomaly's advance since t = 0), as core.disturbances.models does. The
aerodynamic and magnetic models assume a circular orbit (the velocity along LVLH y, the field
at the fixed radius): on an eccentric orbit they are refused. The IGRF model is not periodic in
the orbit and has no table here: it is refused with a message that says so.
"""

from collections.abc import Sequence
from typing import Any

import numpy as np

from core._types import FloatArray
from core.disturbances.models import (
    FOURIER_SAMPLES,
    AerodynamicTorque,
    ConstantTorque,
    HarmonicTorque,
    MagneticDipoleTorque,
    fourier_harmonics,
)
from core.errors import InputError
from core.gyrostat.model import RateDamper, SphericalDamper, check_damper_for_body, check_wheel
from core.integrators.kernels import (
    N_PLATE,
    N_TERM,
    PL_AREA,
    PL_CENTER,
    PL_NORMAL,
    PL_TWO_SIDED,
    T_COS,
    T_DIPOLE,
    T_HARMONIC,
    T_KIND,
    T_SIN,
    TERM_BODY,
    TERM_FIELD,
    TERM_LVLH,
    X_DISTURBED,
    X_DX,
    X_DZ,
    X_HX,
    X_HZ,
    X_IMAX,
    X_INV_IX,
    X_INV_IZ,
    X_ON,
    X_SPHERE,
    X_SPHERE_AT,
    X_SPHERE_C,
    X_SPHERE_J,
    X_SPHERE_RATE,
    no_extensions,
)
from core.orbit import Orbit

__all__ = ["Extensions", "disturbance_tables", "extensions"]


def _term(kind: float, k: int, cos: Any, sin: Any, dipole: Any = (0.0, 0.0, 0.0)) -> FloatArray:
    row = np.zeros(N_TERM)
    row[T_KIND], row[T_HARMONIC] = kind, float(k)
    row[T_COS:T_COS + 3], row[T_SIN:T_SIN + 3], row[T_DIPOLE:T_DIPOLE + 3] = cos, sin, dipole
    return row


def _plate(area: float, normal: Any, center: Any, two_sided: bool) -> FloatArray:
    row = np.zeros(N_PLATE)
    row[PL_AREA], row[PL_NORMAL:PL_NORMAL + 3], row[PL_CENTER:PL_CENTER + 3] = area, normal, center
    row[PL_TWO_SIDED] = 1.0 if two_sided else 0.0
    return row


def disturbance_tables(disturbances: Sequence[Any], orbit: Orbit) -> tuple[FloatArray, FloatArray]:
    """(terms, plates) of the kernel for core.disturbances.models model objects (see the module docstring).

    Parameters
    ----------
    disturbances : sequence of ConstantTorque, HarmonicTorque, AerodynamicTorque, MagneticDipoleTorque.
    orbit : Orbit  The run's orbit (mean motion n rad/s; circular for drag and magnetic models).

    Returns
    -------
    (terms (T, N_TERM), plates (P, N_PLATE)) float arrays in the kernel's units.
    """
    n = orbit.mean_motion_rad_s
    n2 = n * n
    terms: list[FloatArray] = []
    plates: list[FloatArray] = []
    zero = np.zeros(3)
    for i, d in enumerate(disturbances):
        if isinstance(d, ConstantTorque):
            terms.append(_term(TERM_BODY if d.frame == "body" else TERM_LVLH, 0, np.asarray(d.torque_n_m) / n2, zero))
        elif isinstance(d, HarmonicTorque):
            terms.append(_term(TERM_BODY if d.frame == "body" else TERM_LVLH, d.harmonic,
                               np.asarray(d.cos_n_m) / n2, np.asarray(d.sin_n_m) / n2))
        elif isinstance(d, (AerodynamicTorque, MagneticDipoleTorque)):
            if not orbit.is_circular:
                raise InputError(f"disturbances[{i}] ({d.kind}) needs a circular orbit in the nonlinear simulation: "
                                 f"expected eccentricity 0, found {orbit.eccentricity:g}")
            if isinstance(d, AerodynamicTorque):
                qcd = d.dynamic_pressure_pa(orbit) * d.drag_coefficient / n2
                if d.projected_areas_m2 is not None:
                    for axis in range(3):
                        plates.append(_plate(qcd * float(d.projected_areas_m2[axis]), np.eye(3)[axis],
                                             d.cp_offset_m, True))
                else:
                    assert d.normals is not None and d.areas_m2 is not None and d.centers_m is not None
                    for p in range(len(d.areas_m2)):
                        plates.append(_plate(qcd * float(d.areas_m2[p]), d.normals[p], d.centers_m[p], False))
            else:
                tau = np.arange(FOURIER_SAMPLES) * (2.0 * np.pi / FOURIER_SAMPLES)
                field = fourier_harmonics(d.field_lvlh(tau / n, orbit))
                for k, (c, s) in field.items():
                    terms.append(_term(TERM_FIELD, k, c, s, np.asarray(d.dipole_a_m2) / n2))
        else:
            kind = getattr(d, "kind", type(d).__name__)
            raise InputError(
                f"disturbances[{i}]: the compiled simulator takes constant, harmonic, aerodynamic and dipole-field "
                f"magnetic torques; found {type(d).__name__} ({kind}). The IGRF field is not periodic in the orbit "
                "and has no kernel table: use the dipole field"
            )
    return (np.array(terms).reshape(-1, N_TERM), np.array(plates).reshape(-1, N_PLATE))


class Extensions:
    """What a run adds to the plain rigid body: the kernel's (ext, terms, plates) and its description.

    Attributes
    ----------
    ext, terms, plates : float arrays  Kernel inputs (core.integrators.rhs, its extensions).
    wheel_n_m_s : (3,) array  Wheel momentum (N m s), zeros for none.
    damper : RateDamper, SphericalDamper or None.
    disturbed : bool  Any disturbance torque.
    extra_states : int  3 with a spherical damper, else 0.
    """

    def __init__(self, ext: FloatArray, terms: FloatArray, plates: FloatArray, wheel_n_m_s: FloatArray,
                 damper: Any, disturbed: bool) -> None:
        self.ext, self.terms, self.plates = ext, terms, plates
        self.wheel_n_m_s, self.damper, self.disturbed = wheel_n_m_s, damper, disturbed
        self.extra_states = 3 if isinstance(damper, SphericalDamper) else 0

    @property
    def active(self) -> bool:
        """True when the run differs from the plain rigid body."""
        return bool(self.ext[X_ON] != 0.0)


def extensions(moments: FloatArray, orbit: Orbit, state_size: int, wheel_momentum_n_m_s: Any = None,
               damper: Any = None, disturbances: Sequence[Any] = ()) -> Extensions:
    """Validate a wheel, a damper and disturbances and build the kernel's tables.

    Parameters
    ----------
    moments : (3,) array  Principal moments Ix, Iy, Iz (kg m^2), validated.
    orbit : Orbit  The run's orbit.
    state_size : int  Length of the plain state (7 circular, 8 eccentric): the sphere's states follow it.
    wheel_momentum_n_m_s : (3,) array or None  Wheel momentum in body axes (N m s), any direction.
    damper : RateDamper, SphericalDamper or None  As core.gyrostat.model.rate_damper / spherical_damper build them.
    disturbances : sequence  core.disturbances.models model objects.
    """
    wheel = check_wheel(wheel_momentum_n_m_s)
    damper = check_damper_for_body(damper, moments, orbit.mean_motion_rad_s)
    if isinstance(disturbances, (str, bytes)) or not isinstance(disturbances, Sequence):
        raise InputError(f"disturbances must be a sequence of core.disturbances.models models, found {disturbances!r}")
    terms, plates = disturbance_tables(disturbances, orbit)
    ext, _, _ = no_extensions()
    if np.any(wheel != 0.0) or damper is not None or terms.shape[0] or plates.shape[0]:
        n = orbit.mean_motion_rad_s
        i = np.asarray(moments, dtype=float)
        ext[X_ON] = 1.0
        ext[X_INV_IX:X_INV_IZ + 1] = 1.0 / i
        ext[X_HX:X_HZ + 1] = wheel / n
        ext[X_IMAX] = float(np.max(i))
        if isinstance(damper, RateDamper):
            ext[X_DX:X_DZ + 1] = np.asarray(damper.coefficients_n_m_s) / n
        elif isinstance(damper, SphericalDamper):
            ext[X_SPHERE] = 1.0
            ext[X_SPHERE_C] = damper.coefficient_n_m_s / n
            ext[X_SPHERE_RATE] = damper.coefficient_n_m_s / (damper.inertia_kg_m2 * n)
            ext[X_SPHERE_J] = damper.inertia_kg_m2 / ext[X_IMAX]
            ext[X_SPHERE_AT] = float(state_size)
        ext[X_DISTURBED] = 1.0 if (terms.shape[0] or plates.shape[0]) else 0.0
    return Extensions(ext, terms, plates, wheel, damper, bool(terms.shape[0] or plates.shape[0]))
