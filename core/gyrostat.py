"""A gyrostat about LVLH: a constant-momentum wheel and a damper, linear model and reference RHS.

Model (PHYSICS.md, "Extensions: wheel, dampers"): a rigid body of principal moments Ix, Iy, Iz
(body axes), a wheel of constant stored momentum h (N m s, body axes), and optionally a damper:

* ``RateDamper``: torque -D omega_rel, D = diag(dx, dy, dz) (N m s), omega_rel the body rate
  relative to LVLH (an idealised eddy-current or rate damper);
* ``SphericalDamper``: an inner sphere of inertia Jd (kg m^2) and inertial rate omega_d (body
  components), coupled by the viscous torque c (omega_d - omega) on the body. It adds no GG torque
  and its inertia is not part of the body's.

Equations (omega inertial, body components; ' = time derivative of body components):

    I omega' + omega x (I omega + h) = 3 n^2 c x (I c) + M_d
    sphere: Jd (omega_d' + omega x omega_d) = -c (omega_d - omega)

The sphere's state is s = omega_d - omega (rad/s), zero at the nominal attitude:
    s' = -(c / Jd) s - omega x s - omega'.

State of the linear model and of :func:`rhs`: x = [ax, ay, az, ax', ay', az'] (rad, rad/s),
followed by [sx, sy, sz] (rad/s) for the spherical damper: 6 states, or 9.

Only h = (0, 0, hz) keeps the nominal attitude (body axes on LVLH) an equilibrium: the wheel
term n e3 x h vanishes only then. Other wheels move the equilibria (core.equilibria).
"""

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any, cast

import numpy as np
import numpy.typing as npt

from ._records import frozen_dataclass
from ._validate import finite_array, finite_float, positive_float
from .errors import InputError, OrbitNotPhysicalError
from .frames import a_123, dcm_from_quaternion, euler_rate_matrix_123, quaternion_multiply
from .gravity_gradient import gg_torque
from .inertia import k_parameters, moments_from_k, principal_moments
from .linear import STATE_NAMES, Roots, check_model, principal_roots, sort_eigenvalues, state_matrix
from .stability import BOUNDARY_TOL, NEUTRAL, STABLE, UNSTABLE, kz_from_kx_ky, mode_codes, overall_code

SETTLING_FRACTION = 0.01
"""A mode has settled when its amplitude is down to 1 % of its start: t = ln(100) / |Re lambda|."""
SETTLING_FACTOR = math.log(1.0 / SETTLING_FRACTION)

EIGEN_TOL = 1e-9
"""An eigenvalue with |Re lambda| <= EIGEN_TOL n is on the imaginary axis (rad/s, relative to n).
numpy's eig of these 6x6 / 9x9 matrices puts pure-imaginary roots at |Re| ~ 1e-16 n, so 1e-9 n
separates them from the weakest damping anyone can build (a decay time of 1e9 / n, ~3e7 orbits)."""

STATE_NAMES_DAMPER = ("s_x", "s_y", "s_z")
"""Spherical damper states: the sphere's rate relative to the body, omega_d - omega (rad/s)."""

WHEEL_PARAMETER = "h_hat = hz / (n Iz)"
"""The dimensionless wheel parameter: the wheel's momentum over the body's orbital momentum about
the orbit normal (n Iz). h_hat = -1 cancels the body's own spin momentum n Iz."""


class WheelNotAlongPitchError(InputError):
    """A wheel with hx or hy nonzero: the nominal attitude is not an equilibrium."""


class DamperError(InputError):
    """A damper description is not valid."""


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
    """A damper described in structure axes G, in the principal axes P (v_P = D v_G, core.body_axes).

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


def cross_matrix(v: Any) -> np.ndarray:
    """[v x], the cross-product matrix."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def with_damper(a6: np.ndarray, moments: npt.ArrayLike, n_rad_s: float, orbit_normal: npt.ArrayLike,
                damper: Any) -> np.ndarray:
    """Add a damper's terms to an undamped 6x6 state matrix (first order about an equilibrium).

    Parameters
    ----------
    a6 : (6, 6)  State matrix in [phi, phi'] with phi the small rotation of the body away from the
        equilibrium (the 1-2-3 angles at the nominal attitude), so that omega_rel = phi' and
        delta omega = phi' + n [o x] phi to first order.
    moments : (3,)  Ix, Iy, Iz (kg m^2).
    n_rad_s : float  Mean motion (rad/s).
    orbit_normal : (3,)  o, the orbit normal in body axes at the equilibrium (e3 at nominal).
    damper : RateDamper, SphericalDamper or None.

    Rate damper: I phi'' gets -D phi'. Spherical: I phi'' gets + c s, and
    s' = -(c/Jd) s - n [o x] s - delta omega' with delta omega' = phi'' + n [o x] phi'.
    Returns a new (6, 6) or (9, 9) array; a6 itself when damper is None.
    """
    if damper is None:
        return a6
    inv_i = 1.0 / np.asarray(moments, dtype=float)
    n = float(n_rad_s)
    if isinstance(damper, RateDamper):
        a = a6.copy()
        a[3:6, 3:6] -= np.diag(np.asarray(damper.coefficients_n_m_s) * inv_i)
        return a
    c, jd = damper.coefficient_n_m_s, damper.inertia_kg_m2
    o_hat = n * cross_matrix(np.asarray(orbit_normal, dtype=float))
    a = np.zeros((9, 9))
    a[0:6, 0:6] = a6
    a[3:6, 6:9] = np.diag(c * inv_i)
    a[6:9, :] = -a[3:6, :]
    a[6:9, 3:6] -= o_hat
    a[6:9, 6:9] -= (c / jd) * np.eye(3) + o_hat
    return a


def gyrostat_state_matrix(moments: npt.ArrayLike, n_rad_s: float, wheel_momentum_n_m_s: npt.ArrayLike | None = None,
                          damper: object = None) -> np.ndarray:
    """State matrix about the nominal attitude with a pitch wheel and a damper.

    The undamped part is core.linear.state_matrix plus the wheel's terms (PHYSICS.md):
        Ix (ax'' - n ay') + ((Iz - Iy) n + hz)(ay' + n ax) = 0
        Iy (ay'' + n ax') - ((Iz - Ix) n + hz)(ax' - n ay) = 3 n^2 (Ix - Iz) ay
    so ax'' gains -hz/Ix (ay' + n ax) and ay'' gains +hz/Iy (ax' - n ay); pitch is unchanged. With
    hz = 0 and no damper the result is core.linear.state_matrix itself, bit for bit.

    Parameters
    ----------
    moments : (3,)  Ix, Iy, Iz (kg m^2).
    n_rad_s : float  Mean motion (rad/s).
    wheel_momentum_n_m_s : (3,) or None  Wheel momentum (N m s); hx = hy = 0 required.
    damper : RateDamper, SphericalDamper or None.

    Returns
    -------
    (6, 6) or (9, 9) array; states as in the module docstring.
    """
    m = principal_moments(moments)
    n = positive_float(n_rad_s, "n_rad_s", OrbitNotPhysicalError)
    hz = check_pitch_wheel(wheel_momentum_n_m_s, m, n)
    damper = check_damper(damper)
    a = state_matrix(m, n)
    if hz != 0.0:
        a[3, 0] -= n * hz / m[0]
        a[3, 4] -= hz / m[0]
        a[4, 1] -= n * hz / m[1]
        a[4, 3] += hz / m[1]
    return with_damper(a, m, n, (0.0, 0.0, 1.0), damper)


def block_states(damper: object) -> tuple[list[int], list[int]]:
    """(roll-yaw, pitch) state indices of :func:`gyrostat_state_matrix`: with a pitch wheel and a
    diagonal or spherical damper the two blocks stay uncoupled (the sphere's s_x, s_y join roll-yaw,
    s_z joins pitch)."""
    if isinstance(damper, SphericalDamper):
        return [0, 1, 3, 4, 6, 7], [2, 5, 8]
    return [0, 1, 3, 4], [2, 5]


def torque_input_matrix(moments: np.ndarray, damper: object) -> np.ndarray:
    """B of x' = A x + B u for a body torque u (N m) in the states of core.gyrostat (6, or 9 with the sphere).

    alpha'' gets I^-1 u; the sphere's state s = omega_d - omega gets -I^-1 u (s' has -omega').
    """
    count = state_count(damper)
    b = np.zeros((count, 3))
    b[3:6] = np.diag(1.0 / np.asarray(moments, dtype=float))
    if count == 9:
        b[6:9] = -b[3:6]
    return b


@dataclass(frozen=True)
class GyrostatConditions:
    """Stability conditions of the undamped gyrostat (pitch wheel), each must be > 0.

    Derivation (PHYSICS.md's wheel equations; Hughes, "Spacecraft Attitude Dynamics", ch. 9 treats
    the gyrostat in orbit the same way): with x = lambda^2 / n^2 and
        A = Kx + hz / (n Ix),   B = Ky + hz / (n Iy)
    the roll-yaw pair [ax, ay] ~ e^(lambda t) gives
        (x + A) ax + (A - 1) (lambda/n) ay = 0
        (1 - B) (lambda/n) ax + (x + B + 3 Ky) ay = 0
    whose determinant is the quartic
        x^2 + (1 + 3 Ky + A B) x + A (B + 3 Ky) = 0.
    Both roots x must be real and negative: b = 1 + 3Ky + AB > 0, d = A (B + 3Ky) > 0,
    b^2 - 4 d > 0. Pitch (Iz az'' = 3 n^2 (Ix - Iy) az) is untouched by hz: Kz > 0. With hz = 0:
    A = Kx, B = Ky, d = 4 KxKy and the classic four conditions.

    Attributes
    ----------
    wheel_parameter : float  h_hat = hz / (n Iz) (dimensionless).
    a_coefficient, b_coefficient : float  A and B above (dimensionless).
    pitch, roll_yaw_product, roll_yaw_sum, roll_yaw_discriminant : float  Kz, d, b, b^2 - 4d
        (dimensionless); each must be > 0 (CONDITION_EXPRESSIONS).
    verdict : str  'unstable' if one is < -tol, 'stable' if all are > tol, else 'neutral'.
    """

    wheel_parameter: float
    a_coefficient: float
    b_coefficient: float
    pitch: float
    roll_yaw_product: float
    roll_yaw_sum: float
    roll_yaw_discriminant: float
    verdict: str


CONDITION_EXPRESSIONS = {
    "pitch": "Kz > 0",
    "roll_yaw_product": "A (B + 3 Ky) > 0",
    "roll_yaw_sum": "1 + 3 Ky + A B > 0",
    "roll_yaw_discriminant": "(1 + 3 Ky + A B)^2 - 4 A (B + 3 Ky) > 0",
}
"""GyrostatConditions field -> the condition it holds, A = Kx + hz / (n Ix), B = Ky + hz / (n Iy)."""


def gyrostat_condition_values(kx: npt.ArrayLike, ky: npt.ArrayLike, kz: npt.ArrayLike,
                              h_hat: npt.ArrayLike) -> tuple[Any, Any, Any, Any]:
    """(Kz, d, b, b^2 - 4d) of GyrostatConditions from K and h_hat = hz / (n Iz), elementwise.

    hz / (n Ix) = h_hat Iz / Ix and hz / (n Iy) = h_hat Iz / Iy, the ratios from K
    (core.inertia.moments_from_k).
    """
    kx, ky, kz, h_hat = (np.asarray(v, dtype=float) for v in (kx, ky, kz, h_hat))
    ix, iy, iz = moments_from_k(kx, ky)
    a = kx + h_hat * iz / ix
    b = ky + h_hat * iz / iy
    d = a * (b + 3.0 * ky)
    s = 1.0 + 3.0 * ky + a * b
    return kz, d, s, s * s - 4.0 * d


def gyrostat_mode_codes(kx: npt.ArrayLike, ky: npt.ArrayLike, kz: npt.ArrayLike, h_hat: npt.ArrayLike,
                        tol: float = BOUNDARY_TOL) -> tuple[np.ndarray, np.ndarray]:
    """Per-mode verdict codes (pitch, roll_yaw) with a pitch wheel h_hat = hz / (n Iz), elementwise.

    Codes as core.stability.mode_codes (0 stable, 1 neutral, 2 unstable), for the stability map
    with a wheel. Pitch is core.stability's (hz does not enter it). Roll-yaw, from the quartic of
    GyrostatConditions: stable when d, b and b^2 - 4d all exceed tol; neutral on d = 0 (a zero root)
    with b >= -tol, or on b^2 = 4d inside (a repeated pair); unstable otherwise. With h_hat = 0
    this is core.stability.mode_codes away from the boundaries.
    """
    pitch, _ = mode_codes(kx, ky, kz, tol=tol)
    _, d, b, disc = gyrostat_condition_values(kx, ky, kz, h_hat)
    ry = np.full(np.shape(d), UNSTABLE, dtype=np.int8)
    ry = np.where((np.abs(d) <= tol) & (b > -tol), NEUTRAL, ry)
    interior = (d > tol) & (b > tol)
    ry = np.where(interior & (disc > tol), STABLE, ry)
    ry = np.where(interior & (np.abs(disc) <= tol), NEUTRAL, ry)
    return pitch, ry.astype(np.int8)


def gyrostat_stability_map(kx: np.ndarray, ky: np.ndarray, h_hat: float, tol: float = BOUNDARY_TOL) -> dict:
    """Verdict codes of (Kx, Ky) points with a pitch wheel h_hat = hz / (n Iz): the map with a wheel.

    As core.stability.stability_map without region_id (the diagram's regions are those of the
    rigid body; a wheel moves the roll-yaw boundaries, docs/physics.md#gyrostat-stability): dict of
    kz, pitch, roll_yaw (:func:`gyrostat_mode_codes`) and verdict (core.stability.overall_code).
    With h_hat = 0 the codes are core.stability.stability_map's away from the boundaries.
    """
    kx = np.asarray(kx, dtype=float)
    ky = np.asarray(ky, dtype=float)
    kz = kz_from_kx_ky(kx, ky)
    with np.errstate(divide="ignore", invalid="ignore"):  # moments_from_k is singular at KxKy = 1
        pitch, ry = gyrostat_mode_codes(kx, ky, kz, h_hat, tol)
    return {"kz": kz, "verdict": overall_code(pitch, ry), "pitch": pitch, "roll_yaw": ry}


def gyrostat_conditions(moments: Sequence[float] | np.ndarray, n_rad_s: float, hz_n_m_s: float,
                        tol: float = BOUNDARY_TOL) -> "GyrostatConditions":
    """GyrostatConditions of a body with a pitch wheel hz (N m s); verdict as core.stability."""
    ix, iy, iz = (float(v) for v in moments)
    n = float(n_rad_s)
    kx, ky, kz = (float(v) for v in k_parameters(ix, iy, iz))
    a = kx + hz_n_m_s / (n * ix)
    b = ky + hz_n_m_s / (n * iy)
    d = a * (b + 3.0 * ky)
    s = 1.0 + 3.0 * ky + a * b
    disc = s * s - 4.0 * d
    values = (kz, d, s, disc)
    if min(values) < -tol:
        verdict = "unstable"
    elif min(values) > tol:
        verdict = "stable"
    else:
        verdict = "neutral"
    return GyrostatConditions(wheel_parameter(hz_n_m_s, n, iz), a, b, kz, d, s, disc, verdict)


@frozen_dataclass
class DampedMode:
    """One eigenvalue of the (possibly damped) linear model, Im >= 0 of a conjugate pair.

    eigenvalue : complex (rad/s)
    frequency_rad_s : float  Im lambda.
    decay_rate_1_s : float  -Re lambda (1/s); negative for a growing mode.
    damping_ratio : float or None  -Re lambda / |lambda|; None at lambda = 0.
    time_constant_s : float or None  1 / |Re lambda| (s); None on the imaginary axis.
    settling_time_s : float or None  ln(100) / |Re lambda| (s), the time to 1 % of the
        amplitude; None unless the mode decays.
    dominant_state : str  The state with the largest share of the eigenvector (angles in rad,
        rates in units of n).
    """

    eigenvalue: complex
    frequency_rad_s: float
    decay_rate_1_s: float
    damping_ratio: float | None
    time_constant_s: float | None
    settling_time_s: float | None
    dominant_state: str


def modes_from_eigenpairs(pairs: Iterable[tuple[complex, Sequence[complex]]], n_rad_s: float,
                          names: Sequence[str], tol: float = EIGEN_TOL) -> list["DampedMode"]:
    """DampedMode list of (eigenvalue (rad/s), eigenvector) pairs: Im >= 0 of each conjugate pair.

    Roots within tol n of the real axis are put on it, and within tol n of the imaginary axis on
    that one (eig's ~1e-16 n noise). Sorted by decay rate, slowest (or fastest growing) first,
    then by frequency: an order that does not depend on the solver's.
    """
    n = float(n_rad_s)
    t = tol * n
    modes = []
    for lam, vec in pairs:
        lam = complex(lam)
        re, im = lam.real, lam.imag
        if im < -t:
            continue
        if abs(im) <= t:
            im = 0.0
        on_axis = abs(re) <= t
        if on_axis:
            re = 0.0
        lam = complex(re, im)
        shares = [abs(x) for x in vec[:3]] + [abs(x) / n for x in vec[3:]]  # rates in units of n, to compare
        dominant = shares.index(max(shares))  # the first of equal shares
        size = abs(lam)
        modes.append(DampedMode(  # positional (built for every answer): the fields in their order
            lam,  # eigenvalue
            im,  # frequency_rad_s
            0.0 - re,  # decay_rate_1_s: 0.0, not -0.0, on the axis
            ((0.0 - re) / size) if size > 0.0 else None,  # damping_ratio: 0.0, not -0.0, on the axis
            None if on_axis else 1.0 / abs(re),  # time_constant_s
            SETTLING_FACTOR / -re if re < -t else None,  # settling_time_s
            names[dominant],  # dominant_state
        ))
    modes.sort(key=lambda m: (m.decay_rate_1_s, m.frequency_rad_s))
    return modes


def damped_modes(a: np.ndarray, n_rad_s: float, names: Sequence[str],
                 tol: float = EIGEN_TOL) -> tuple[np.ndarray, list["DampedMode"]]:
    """Eigenvalues (sorted as core.linear.sort_eigenvalues) and DampedMode list of a state matrix."""
    w, v = np.linalg.eig(a)
    return sort_eigenvalues(w), modes_from_eigenpairs(zip(w.tolist(), v.T.tolist(), strict=True), n_rad_s,
                                                      names, tol)


def rigid_damped_modes(moments: Sequence[float] | np.ndarray, n_rad_s: float, model: str = "gravity_gradient",
                       tol: float = EIGEN_TOL, roots: Roots | None = None) -> list["DampedMode"]:
    """damped_modes of the rigid body's 6x6 state matrix (core.linear.state_matrix), without eig.

    The roots are core.linear.principal_roots' (lambda = +-n sqrt(x); ``roots`` if the caller has them
    already); each root's eigenvector
    comes from the two blocks of the linear equations (docs/physics.md#linear-equations), written
    in K parameters with g = 3 for gravity gradient and 0 torque-free:

        pitch:    lambda^2 az = -g n^2 Kz az                          v = (az, az') = (1, lambda)
        roll-yaw: (lambda^2 + n^2 Kx) ax = n (1 - Kx) lambda ay
                  (lambda^2 + (1 + g) n^2 Ky) ay = -n (1 - Ky) lambda ax

    The roll-yaw vector (ax, ay) is taken from the equation with the larger coefficients (either
    holds at a root; the larger avoids a zero vector where one degenerates). Only the roots with
    Im >= -tol n are built (the others are the conjugates modes_from_eigenpairs drops).
    """
    n = float(n_rad_s)
    ix, iy, iz = ([float(v) for v in moments] if isinstance(moments, (list, tuple))
                  else np.asarray(moments, dtype=float).tolist())
    kx, ky, kz = cast(tuple[float, float, float], k_parameters(ix, iy, iz))  # floats in, floats out
    g = 3.0 if check_model(model) == "gravity_gradient" else 0.0
    lp, lf, ls = principal_roots(kx, ky, kz, n, model) if roots is None else roots
    t = -tol * n
    pairs: list[tuple[complex, tuple[complex, ...]]] = []
    for r, pitch in ((lp, True), (lf, False), (ls, False)):
        for root in (r, -r):
            if root.imag < t:
                continue
            if pitch:
                pairs.append((root, (0j, 0j, 1 + 0j, 0j, 0j, root)))
                continue
            sq = root * root
            u = (n * (1.0 - kx) * root, sq + n * n * kx)  # from the first roll-yaw equation
            w = (sq + (1.0 + g) * n * n * ky, -n * (1.0 - ky) * root)  # from the second
            ax, ay = u if abs(u[0]) + abs(u[1]) >= abs(w[0]) + abs(w[1]) else w
            pairs.append((root, (ax, ay, 0j, root * ax, root * ay, 0j)))
    return modes_from_eigenpairs(pairs, n, STATE_NAMES, tol)


@dataclass(frozen=True)
class GyrostatLinearModel:
    """Linear model about the nominal attitude with a pitch wheel and a damper.

    state_matrix : (6, 6) or (9, 9); state_names : tuple
    eigenvalues : all of them (rad/s), sorted by real then imaginary part.
    modes : list of DampedMode, slowest decay first.
    asymptotically_stable : bool  Every eigenvalue has Re lambda < -EIGEN_TOL n.
    slowest_decay_rate_1_s : float  min over the eigenvalues of -Re lambda (1/s).
    settling_time_s : float or None  ln(100) / slowest decay rate, when asymptotically stable.
    verdict : 'stable' | 'neutral' | 'unstable'  From the conditions without a damper, else
        'unstable' if some Re lambda > EIGEN_TOL n, 'neutral' if a root is at zero, else 'stable'.
    conditions : GyrostatConditions or None  (None with a damper: they do not apply).
    wheel_parameter : float  h_hat = hz / (n Iz).
    """

    moments_kg_m2: np.ndarray
    mean_motion_rad_s: float
    wheel_momentum_n_m_s: np.ndarray
    damper: object
    state_matrix: np.ndarray
    state_names: tuple
    eigenvalues: np.ndarray
    modes: list
    asymptotically_stable: bool
    slowest_decay_rate_1_s: float
    settling_time_s: float | None
    verdict: str
    conditions: GyrostatConditions | None
    wheel_parameter: float


def verdict_from_eigenvalues(eigenvalues: npt.ArrayLike, n_rad_s: float, tol: float = EIGEN_TOL) -> str:
    """'unstable' if some Re lambda > tol n, 'neutral' if some |lambda| <= tol n, else 'stable'."""
    w = np.asarray(eigenvalues)
    t = tol * float(n_rad_s)
    if np.max(w.real) > t:
        return "unstable"
    if np.min(np.abs(w)) <= t:
        return "neutral"
    return "stable"


def gyrostat_linear_model(moments: npt.ArrayLike, n_rad_s: float, wheel_momentum_n_m_s: npt.ArrayLike | None = None,
                          damper: object = None, tol: float = EIGEN_TOL) -> "GyrostatLinearModel":
    """The linear model with wheel and damper, its modes and its verdicts (GyrostatLinearModel)."""
    m = principal_moments(moments)
    n = positive_float(n_rad_s, "n_rad_s", OrbitNotPhysicalError)
    damper = check_damper(damper)
    a = gyrostat_state_matrix(m, n, wheel_momentum_n_m_s, damper)
    hz = check_pitch_wheel(wheel_momentum_n_m_s, m, n)
    names = state_names(damper)
    eig, modes = damped_modes(a, n, names, tol)
    slowest = min(m.decay_rate_1_s for m in modes)  # on-axis roots count as 0, not eig's rounding noise
    stable = slowest > tol * n
    conditions = gyrostat_conditions(m, n, hz) if damper is None else None
    verdict = conditions.verdict if conditions is not None else verdict_from_eigenvalues(eig, n, tol)
    return GyrostatLinearModel(
        moments_kg_m2=m, mean_motion_rad_s=n, wheel_momentum_n_m_s=np.array([0.0, 0.0, hz]), damper=damper,
        state_matrix=a, state_names=names, eigenvalues=eig, modes=modes, asymptotically_stable=bool(stable),
        slowest_decay_rate_1_s=slowest, settling_time_s=SETTLING_FACTOR / slowest if stable else None,
        verdict=verdict, conditions=conditions, wheel_parameter=wheel_parameter(hz, n, m[2]),
    )


def body_rates(alpha: npt.ArrayLike, alpha_dot: np.ndarray,
               n_rad_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(omega, omega_rel, A) at 1-2-3 angles alpha (rad) and rates alpha_dot (rad/s)."""
    a = a_123(alpha)
    w_rel = euler_rate_matrix_123(alpha) @ alpha_dot
    return w_rel + n_rad_s * a[:, 2], w_rel, a


def body_acceleration(moments: npt.ArrayLike, n_rad_s: float, wheel: npt.ArrayLike, damper: object, a: np.ndarray,
                      omega: np.ndarray, omega_rel: np.ndarray, s: Any) -> np.ndarray:
    """omega' (rad/s^2) from Euler's equations with wheel, GG torque and damper torque.

    GG torque: core.gravity_gradient.gg_torque with mu / R^3 = n^2 (mu = n^2, R = 1).
    """
    i = np.asarray(moments, dtype=float)
    torque = gg_torque(i, a[:, 0], n_rad_s**2, 1.0)
    if isinstance(damper, RateDamper):
        torque = torque - np.asarray(damper.coefficients_n_m_s) * omega_rel
    elif isinstance(damper, SphericalDamper):
        torque = torque + damper.coefficient_n_m_s * s
    return (torque - np.cross(omega, i * omega + wheel)) / i


def rhs(t: float, y: np.ndarray, moments: npt.ArrayLike, n_rad_s: float, wheel_momentum_n_m_s: npt.ArrayLike,
        damper: Any = None) -> np.ndarray:
    """Nonlinear right-hand side in the linear model's states (reference model, plain numpy).

    y = [alpha (rad), alpha' (rad/s)] (+ [s (rad/s)] for the spherical damper); circular orbit.
    omega = B(alpha) alpha' + n A(alpha) e3, so
        alpha'' = B^-1 (omega' - B' alpha' - n d(A e3)/dt),  d(A e3)/dt = -omega_rel x (A e3)
    (A_B/LVLH' = -[omega_rel x] A_B/LVLH), omega' from :func:`body_acceleration`, and for the
    sphere s' = -(c / Jd) s - omega x s - omega'. Any wheel vector; singular at alpha_y = +-90 deg.
    Inputs are not validated here (hot loop); pass validated moments, wheel (3,) and damper.
    """
    alpha, ad = y[0:3], y[3:6]
    s = y[6:9] if isinstance(damper, SphericalDamper) else None
    omega, w_rel, a = body_rates(alpha, ad, n_rad_s)
    wdot = body_acceleration(moments, n_rad_s, wheel_momentum_n_m_s, damper, a, omega, w_rel, s)
    sy, cy = math.sin(alpha[1]), math.cos(alpha[1])
    sz, cz = math.sin(alpha[2]), math.cos(alpha[2])
    ayd, azd = ad[1], ad[2]
    bdot = np.array([
        [-sy * cz * ayd - cy * sz * azd, cz * azd, 0.0],
        [sy * sz * ayd - cy * cz * azd, -sz * azd, 0.0],
        [cy * ayd, 0.0, 0.0],
    ])
    o = a[:, 2]
    add = np.linalg.solve(euler_rate_matrix_123(alpha), wdot - bdot @ ad + n_rad_s * np.cross(w_rel, o))
    if s is None:
        return np.concatenate([ad, add])
    c, jd = damper.coefficient_n_m_s, damper.inertia_kg_m2
    sdot = -(c / jd) * s - np.cross(omega, s) - wdot
    return np.concatenate([ad, add, sdot])


def rhs_quaternion(t: float, y: np.ndarray, moments: npt.ArrayLike, n_rad_s: float, wheel_momentum_n_m_s: npt.ArrayLike,
                   damper: Any = None) -> np.ndarray:
    """The same dynamics as :func:`rhs` in non-singular states (the layout of the compiled kernels).

    y = [q (4), omega (3)] (+ [s (3)] for the sphere): q the scalar-first quaternion of A_B/LVLH
    (core.frames), omega the inertial rate in body axes (rad/s). Kinematics
    q' = 1/2 q (x) [0, omega_rel] with omega_rel = omega - n A e3 (core.frames' convention);
    omega' from :func:`body_acceleration`, s' as in :func:`rhs`. Valid at any attitude.
    """
    q, omega = y[0:4], y[4:7]
    s = y[7:10] if isinstance(damper, SphericalDamper) else None
    a = dcm_from_quaternion(q)
    w_rel = omega - n_rad_s * a[:, 2]
    wdot = body_acceleration(moments, n_rad_s, wheel_momentum_n_m_s, damper, a, omega, w_rel, s)
    qdot = 0.5 * quaternion_multiply(q, np.concatenate([[0.0], w_rel]))
    if s is None:
        return np.concatenate([qdot, wdot])
    c, jd = damper.coefficient_n_m_s, damper.inertia_kg_m2
    return np.concatenate([qdot, wdot, -(c / jd) * s - np.cross(omega, s) - wdot])


def jacobi_integral(y: np.ndarray, moments: npt.ArrayLike, n_rad_s: float, wheel_momentum_n_m_s: npt.ArrayLike,
                    damper: Any = None) -> float:
    """Jacobi integral (J) of the gyrostat with its damper, at state y of :func:`rhs` (circular orbit).

        J = 1/2 w_r.I w_r + 3/2 n^2 c.I c - 1/2 n^2 o.I o - n h.o  [+ 1/2 Jd |omega_d - n o|^2]

    (w_r = omega - n o the rate relative to LVLH, c and o the radial and orbit-normal directions in
    body axes). The wheel's term -n h.o is T0's share of the stored momentum (L = T - V with
    T = 1/2 w.I w + w.h, w = w_r + n o). The sphere adds its kinetic energy relative to LVLH (its
    inertia is isotropic, so its T0 is a constant, left out). Along the motion
        dJ/dt = -w_r.D w_r (rate damper)  or  -c |omega_d - omega|^2 (sphere),
    so J is conserved without a damper and never increases with one. It is the numpy reference
    for the compiled kernel's Jacobi integral (core.integrators.kernels.jacobi_over_n2 has no wheel).
    """
    i = np.asarray(moments, dtype=float)
    h = np.asarray(wheel_momentum_n_m_s, dtype=float)
    n = float(n_rad_s)
    omega, w_rel, a = body_rates(y[0:3], y[3:6], n)
    c, o = a[:, 0], a[:, 2]
    j = 0.5 * w_rel @ (i * w_rel) + 1.5 * n * n * c @ (i * c) - 0.5 * n * n * o @ (i * o) - n * h @ o
    if isinstance(damper, SphericalDamper):
        rel = omega + y[6:9] - n * o
        j += 0.5 * damper.inertia_kg_m2 * rel @ rel
    return float(j)


def jacobi_rate(y: np.ndarray, moments: npt.ArrayLike, n_rad_s: float, damper: Any) -> float:
    """dJ/dt (W) of :func:`jacobi_integral`: -w_r.D w_r, -c |s|^2, or 0 without a damper."""
    if isinstance(damper, RateDamper):
        _, w_rel, _ = body_rates(y[0:3], y[3:6], float(n_rad_s))
        return float(-w_rel @ (np.asarray(damper.coefficients_n_m_s) * w_rel))
    if isinstance(damper, SphericalDamper):
        s = y[6:9]
        return float(-damper.coefficient_n_m_s * s @ s)
    return 0.0
