"""Wheel and damper inputs of the gyrostat (core.gyrostat.model): what they are, how they are checked.

* ``RateDamper``: torque -D omega_rel, D = diag(dx, dy, dz) (N m s), omega_rel the body rate
  relative to LVLH (an idealised eddy-current or rate damper);
* ``SphericalDamper``: an inner sphere of inertia Jd (kg m^2) and inertial rate omega_d (body
  components), coupled by the viscous torque c (omega_d - omega) on the body. It adds no GG torque
  and its inertia is not part of the body's.
* a wheel of constant stored momentum h (N m s, body axes); only h = (0, 0, hz) keeps the nominal
  attitude an equilibrium.
"""

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from core._validate import finite_array, finite_float, positive_float
from core.errors import InputError
from core.linear.rigid_body import STATE_NAMES

STATE_NAMES_DAMPER = ("s_x", "s_y", "s_z")
"""Spherical damper states: the sphere's rate relative to the body, omega_d - omega (rad/s)."""

WHEEL_PARAMETER = "h_hat = hz / (n Iz)"
"""The dimensionless wheel parameter: the wheel's momentum over the body's orbital momentum about
the orbit normal (n Iz). h_hat = -1 cancels the body's own spin momentum n Iz."""

class WheelNotAlongPitchError(InputError):
    """A wheel with hx or hy nonzero: the nominal attitude is not an equilibrium."""


class DamperError(InputError):
    """A damper description is not valid."""


class DamperInertiaRangeError(DamperError):
    """A sphere's inertia outside DAMPER_INERTIA_RANGE of the body's moments."""


class DamperCoefficientRangeError(DamperError):
    """A spherical damper's coefficient outside DAMPER_COEFFICIENT_RANGE of n times the body's smallest moment."""


class RateDamperCoefficientRangeError(DamperError):
    """A rate damper's coefficient outside DAMPER_COEFFICIENT_RANGE of n times the body's smallest moment."""


@dataclass(frozen=True)
class RateDamper:
    """Torque -D omega_rel on the body; coefficients_n_m_s = (dx, dy, dz) >= 0 (N m s)."""

    coefficients_n_m_s: tuple
    kind: str = "rate"


@dataclass(frozen=True)
class SphericalDamper:
    """Inner sphere of inertia Jd (kg m^2) coupled by c (N m s): torque c (omega_d - omega)."""

    inertia_kg_m2: float
    coefficient_n_m_s: float
    kind: str = "spherical"


def rate_damper(coefficients_n_m_s: npt.ArrayLike) -> RateDamper:
    d = finite_array(coefficients_n_m_s, "damper coefficients_n_m_s (N m s)", shape=(3,), error=DamperError)
    if np.any(d < 0.0):
        raise DamperError(f"damper coefficients_n_m_s must be >= 0 (N m s), found {d.tolist()}")
    return RateDamper(tuple(float(v) for v in d))


def spherical_damper(inertia_kg_m2: float, coefficient_n_m_s: float) -> SphericalDamper:
    jd = positive_float(inertia_kg_m2, "damper inertia_kg_m2 (kg m^2)", DamperError)
    c = finite_float(coefficient_n_m_s, "damper coefficient_n_m_s (N m s)", DamperError)
    if c < 0.0:
        raise DamperError(f"damper coefficient_n_m_s must be >= 0 (N m s), found {c:g}")
    return SphericalDamper(jd, c)


DIAGONAL_RTOL = 1e-12
"""Off-diagonal terms of a turned rate damper below this fraction of its largest coefficient are rounding."""


def damper_in_principal_axes(damper: object, dcm_body_from_given: npt.ArrayLike) -> RateDamper | SphericalDamper | None:
    """A damper described in structure axes G, in the principal axes P (v_P = D v_G, core.body.body_axes).

    A spherical damper has no axes. A rate damper's D_G = diag(d) becomes D_P = D D_G D^T, which
    must again be diagonal (equal coefficients, or principal axes that are the given ones up to order
    and sign): the compiled model holds one coefficient per principal axis.

    Raises DamperError, naming the largest off-diagonal term, when it is not.
    """
    damper = check_damper(damper)
    if not isinstance(damper, RateDamper):
        return damper
    d = np.asarray(dcm_body_from_given, dtype=float)
    turned = d @ np.diag(damper.coefficients_n_m_s) @ d.T
    off = turned - np.diag(np.diag(turned))
    worst = float(np.max(np.abs(off)))
    if worst > DIAGONAL_RTOL * max(damper.coefficients_n_m_s):
        i, j = np.unravel_index(int(np.argmax(np.abs(off))), off.shape)
        raise DamperError(
            f"a rate damper given in the structure axes must be diagonal about the principal axes too: expected "
            f"equal coefficients or principal axes along the given ones, found D[{i}][{j}] = {turned[i, j]:.6g} N m s "
            "about the principal axes (give its coefficients about the principal axes with body_axes principal)")
    return RateDamper(tuple(float(v) for v in np.diag(turned)))


def check_damper(damper: object) -> RateDamper | SphericalDamper | None:
    """None, a RateDamper or a SphericalDamper (validated again: dataclasses can be built directly)."""
    if damper is None:
        return None
    if isinstance(damper, RateDamper):
        return rate_damper(damper.coefficients_n_m_s)
    if isinstance(damper, SphericalDamper):
        return spherical_damper(damper.inertia_kg_m2, damper.coefficient_n_m_s)
    raise DamperError(f"damper must be None, a RateDamper or a SphericalDamper, found {damper!r}")


DAMPER_INERTIA_RANGE = (1e-9, 1.0)
"""The sphere's inertia Jd within [1e-9 min(I), 1.0 max(I)] (kg m^2), I the body's principal moments.

Below 1e-9 of the body's smallest moment the sphere holds a vanishing share of the angular momentum: its
damping (of order Jd / I times the coupling's best rate, n) would take more than 1e9 / n, some 1e8 orbits,
below the 1e-9 n on which eig's verdicts put a root on the imaginary axis, and c / Jd, the sphere's own rate,
overflows for a subnormal Jd. Above the body's largest moment the inner sphere is the larger part of the
spacecraft, and the model (a rigid body carrying a damper that adds no gravity-gradient torque and no
inertia of its own to the body) no longer describes it."""
DAMPER_COEFFICIENT_RANGE = (1e-12, 1e15)
"""A damper coefficient (c, or each rate-damper D_i, N m s) is 0 (no coupling) or within
[1e-12, 1e15] n min(I), with n the mean motion and I the body's principal moments.

n min(I) is the torque per rate of the body's own gyroscopic and gravity-gradient terms: below 1e-12 of it
the damper's terms in the state matrix are under the rounding of the others (eps ~ 2e-16 relative, times the
stiffer entries), so its effect is not resolved. Up to 1e15 of it core.gyrostat.stiff's split resolves the slow
modes (their decay ~ 1e-15 n, to better than 1e-9 relative, tests/core/gyrostat/test_gyrostat_stiff.py), while c / Jd
(at most 1e24 n with DAMPER_INERTIA_RANGE) stays far from overflow."""


RANGE_EDGE_RTOL = 1e-12
"""The ranges' edges as printed are accepted: 1e-9 * 100 kg m^2 is 1.0000000000000001e-07 in floating point, and
a client typing 1e-07 is on the edge, not below it."""


def check_damper_for_body(damper: object, moments: npt.ArrayLike,
                          n_rad_s: float) -> RateDamper | SphericalDamper | None:
    """check_damper, and its values within the ranges the body sets (DAMPER_INERTIA_RANGE, DAMPER_COEFFICIENT_RANGE).

    moments : (3,) principal moments (kg m^2), validated; n_rad_s : mean motion (rad/s), validated.
    Raises DamperInertiaRangeError, DamperCoefficientRangeError or RateDamperCoefficientRangeError, each
    saying the accepted range in SI and relative to the body, and the value found.
    """
    damper = check_damper(damper)
    if damper is None:
        return None
    i = np.asarray(moments, dtype=float)
    i_min, i_max, n = float(np.min(i)), float(np.max(i)), float(n_rad_s)
    lo, hi = DAMPER_COEFFICIENT_RANGE
    c_lo, c_hi = lo * n * i_min, hi * n * i_min
    slack_lo, slack_hi = 1.0 - RANGE_EDGE_RTOL, 1.0 + RANGE_EDGE_RTOL
    where = (f"[{lo:g}, {hi:g}] x n min(I) = [{c_lo:.6g}, {c_hi:.6g}] N m s (n = {n:.6g} rad/s, min(I) = "
             f"{i_min:.6g} kg m^2)")
    if isinstance(damper, SphericalDamper):
        jd = damper.inertia_kg_m2
        j_lo, j_hi = DAMPER_INERTIA_RANGE[0] * i_min, DAMPER_INERTIA_RANGE[1] * i_max
        if not j_lo * slack_lo <= jd <= j_hi * slack_hi:
            raise DamperInertiaRangeError(
                f"damper inertia_kg_m2 must be within [{DAMPER_INERTIA_RANGE[0]:g} min(I), max(I)] = "
                f"[{j_lo:.6g}, {j_hi:.6g}] kg m^2 for this body (principal moments {i.tolist()} kg m^2): expected a "
                f"sphere that holds a real share of the body's momentum and is not the larger part of it, found "
                f"{jd:.6g} kg m^2")
        c = damper.coefficient_n_m_s
        if c != 0.0 and not c_lo * slack_lo <= c <= c_hi * slack_hi:
            raise DamperCoefficientRangeError(
                f"damper coefficient_n_m_s must be 0 or within {where}: expected a coupling the linear model can "
                f"resolve, found {c:.6g} N m s")
        return damper
    bad = [d for d in damper.coefficients_n_m_s if d != 0.0 and not c_lo * slack_lo <= d <= c_hi * slack_hi]
    if bad:
        raise RateDamperCoefficientRangeError(
            f"damper coefficients_n_m_s must each be 0 or within {where}: expected coefficients the linear model "
            f"can resolve, found {list(damper.coefficients_n_m_s)} N m s")
    return damper


def state_count(damper: object) -> int:
    """6, or 9 with a spherical damper."""
    return 9 if isinstance(damper, SphericalDamper) else 6


def state_names(damper: object) -> tuple[str, ...]:
    return STATE_NAMES + (STATE_NAMES_DAMPER if isinstance(damper, SphericalDamper) else ())


def check_wheel(wheel_momentum_n_m_s: npt.ArrayLike | None) -> np.ndarray:
    """The wheel vector (3,) in N m s; None means no wheel."""
    if wheel_momentum_n_m_s is None:
        return np.zeros(3)
    return finite_array(wheel_momentum_n_m_s, "wheel_momentum_n_m_s (N m s)", shape=(3,))


def check_pitch_wheel(wheel_momentum_n_m_s: npt.ArrayLike | None, moments: npt.ArrayLike, n_rad_s: float) -> float:
    """hz of a wheel along the orbit normal; WheelNotAlongPitchError if hx or hy is not zero.

    "Zero" is exact up to 1e-12 of the body's orbital momentum n max(I): a wheel typed as
    [0, 0, hz] passes, one with any real transverse part does not.
    """
    h = check_wheel(wheel_momentum_n_m_s)
    scale = 1e-12 * float(n_rad_s) * float(np.max(moments))
    if abs(h[0]) > scale or abs(h[1]) > scale:
        raise WheelNotAlongPitchError(
            "the linear analysis about LVLH needs a wheel along the body z axis (the orbit normal): expected "
            f"wheel_momentum_n_m_s = [0, 0, hz], found [{h[0]:g}, {h[1]:g}, {h[2]:g}] N m s. With hx or hy "
            "nonzero the nominal attitude is not an equilibrium; find the equilibria with POST /v1/equilibria"
        )
    return float(h[2])


def wheel_parameter(hz_n_m_s: float, n_rad_s: float, iz_kg_m2: float) -> float:
    """h_hat = hz / (n Iz) (dimensionless), see WHEEL_PARAMETER."""
    return float(hz_n_m_s) / (float(n_rad_s) * float(iz_kg_m2))
