"""Linearised attitude dynamics about LVLH on a circular orbit: state matrices and modes.

State x = [ax, ay, az, ax', ay', az'] (rad, rad/s); x' = A x + B u with u the body torque (N m), a
core.linear.state_space.StateSpace whose outputs are the three angles. Two models:
``gravity_gradient`` (docs/physics.md#linear-equations) and ``torque_free`` (a body that
follows LVLH with no external torque, docs/physics.md#torque-free).
"""

import cmath
import math
from dataclasses import dataclass

import numpy as np

from core._records import frozen_dataclass
from core._types import ComplexArray, FloatArray, Vector
from core.body.inertia import k_parameters
from core.errors import InputError
from core.linear.state_space import (  # noqa: F401 (sort_eigenvalues re-exported: the order of every model's roots)
    StateSpace,
    attitude_system,
    eigenvalue_order,
    sort_eigenvalues,
)

MODELS = ("gravity_gradient", "torque_free")
STATE_NAMES = ("alpha_x", "alpha_y", "alpha_z", "alpha_dot_x", "alpha_dot_y", "alpha_dot_z")
STATE_UNITS = ("rad", "rad", "rad", "rad/s", "rad/s", "rad/s")


def check_model(model: object) -> str:
    if model not in MODELS:
        raise InputError(f"model must be one of {', '.join(MODELS)}; found {model!r}")
    return model


def state_matrix(moments: Vector, n_rad_s: float, model: str = "gravity_gradient") -> FloatArray:
    """6x6 state matrix built directly from the linearised Euler equations (docs/physics.md#linear-equations):

        Ix ax'' + n (Iz - Iy - Ix) ay' + n^2 (Iz - Iy) ax = 0
        Iy ay'' + n (Ix + Iy - Iz) ax' + n^2 (Iz - Ix) ay = 3 n^2 (Ix - Iz) ay   [GG term]
        Iz az''                                           = 3 n^2 (Ix - Iy) az   [GG term]

    Parameters
    ----------
    moments : (3,) array  Ix, Iy, Iz (kg m^2).
    n_rad_s : float  Mean motion (rad/s).
    model : str  ``gravity_gradient`` or ``torque_free``.
    """
    check_model(model)
    ix, iy, iz = (float(v) for v in moments)
    n = float(n_rad_s)
    gg = 1.0 if model == "gravity_gradient" else 0.0
    a = np.zeros((6, 6))
    a[0:3, 3:6] = np.eye(3)
    a[3, 0] = -(n**2) * (iz - iy) / ix
    a[3, 4] = -n * (iz - iy - ix) / ix
    a[4, 1] = (-(n**2) * (iz - ix) + gg * 3.0 * n**2 * (ix - iz)) / iy
    a[4, 3] = -n * (ix + iy - iz) / iy
    a[5, 2] = gg * 3.0 * n**2 * (ix - iy) / iz
    return a


@dataclass(frozen=True)
class CharacteristicPolynomials:
    """Coefficients, highest power first, in lambda (rad/s).

    roll_yaw : (5,) quartic lambda^4 + n^2 b lambda^2 + n^4 d, with GG
        b = 1 + 3Ky + KxKy, d = 4 KxKy (torque-free: b = 1 + KxKy, d = KxKy).
    pitch : (3,) quadratic lambda^2 + 3 n^2 Kz (torque-free: lambda^2).
    """

    roll_yaw: np.ndarray
    pitch: np.ndarray


def characteristic_polynomials(kx: float, ky: float, kz: float, n_rad_s: float,
                               model: str = "gravity_gradient") -> CharacteristicPolynomials:
    """Characteristic polynomials of the roll-yaw pair and of pitch (docs/physics.md#characteristic-polynomials)."""
    check_model(model)
    n2 = float(n_rad_s) ** 2
    if model == "gravity_gradient":
        b, d, p = 1.0 + 3.0 * ky + kx * ky, 4.0 * kx * ky, 3.0 * kz
    else:
        b, d, p = 1.0 + kx * ky, kx * ky, 0.0
    return CharacteristicPolynomials(
        roll_yaw=np.array([1.0, 0.0, n2 * b, 0.0, n2 * n2 * d]), pitch=np.array([1.0, 0.0, n2 * p])
    )


def _quadratic_roots(b, c):
    """Roots of x^2 + b x + c = 0 without cancellation; complex if the discriminant < 0."""
    disc = b * b - 4.0 * c
    if disc >= 0.0:
        s = math.sqrt(disc)
        x1 = -0.5 * (b + math.copysign(s, b)) if b != 0.0 else -s / 2.0
        x2 = c / x1 if x1 != 0.0 else -b - x1
        return complex(x1), complex(x2)
    s = 1j * math.sqrt(-disc)
    return (-b + s) / 2.0, (-b - s) / 2.0


@frozen_dataclass
class Mode:
    """One natural mode: a +-lambda pair of the linear model.

    name : str  ``pitch``, ``roll_yaw_fast`` or ``roll_yaw_slow`` (by |lambda|).
    eigenvalue : complex  The root with Im >= 0 and Re >= 0 (rad/s); its pair is -eigenvalue
        (and the conjugates).
    frequency_rad_s : float  |Im lambda|; 0 for a non-oscillating mode.
    growth_rate_1_s : float  |Re lambda|; > 0 means the mode diverges.
    period_s : float or None  2 pi / frequency when the mode oscillates.
    """

    name: str
    eigenvalue: complex
    frequency_rad_s: float
    growth_rate_1_s: float
    period_s: float | None


def _mode(name, lam):
    # lam = n sqrt(x), the principal square root of lambda^2 = n^2 x, folded to Re >= 0, Im >= 0.
    lam = complex(abs(lam.real), abs(lam.imag))
    freq = lam.imag
    return Mode(name, lam, freq, lam.real, (2.0 * math.pi / freq) if freq > 0.0 else None)


def lambda_squared_roots(kx: float, ky: float, kz: float,
                         model: str = "gravity_gradient") -> tuple[complex, complex, complex]:
    """Roots x = lambda^2 / n^2 of pitch and of the roll-yaw pair: (pitch, fast, slow).

    Roll-yaw: x^2 + b x + d = 0 (see CharacteristicPolynomials); fast has the larger |x|.
    """
    check_model(model)
    if model == "gravity_gradient":
        x1, x2 = _quadratic_roots(1.0 + 3.0 * ky + kx * ky, 4.0 * kx * ky)
        xp = complex(-3.0 * kz)
    else:
        x1, x2 = complex(-1.0), complex(-kx * ky)
        xp = 0j
    fast, slow = sorted([x1, x2], key=abs, reverse=True)
    return xp, fast, slow


Roots = tuple[complex, complex, complex]


def principal_roots(kx: float, ky: float, kz: float, n_rad_s: float, model: str = "gravity_gradient") -> Roots:
    """lambda = n sqrt(x) (rad/s), the principal square root, of each root x of lambda_squared_roots:
    (pitch, fast, slow). The six eigenvalues are +-lambda.

    natural_modes, analytic_eigenvalues and core.gyrostat.model.rigid_damped_modes take them as ``roots``
    when a caller needs more than one of those (cmath.sqrt and np.sqrt agree bit for bit).
    """
    n = float(n_rad_s)
    xp, fast, slow = lambda_squared_roots(kx, ky, kz, model)
    return n * cmath.sqrt(xp), n * cmath.sqrt(fast), n * cmath.sqrt(slow)


def natural_modes(kx: float, ky: float, kz: float, n_rad_s: float, model: str = "gravity_gradient",
                  roots: Roots | None = None) -> list[Mode]:
    """Pitch and the two roll-yaw modes from the characteristic polynomials (analytic roots).

    roots : principal_roots(kx, ky, kz, n_rad_s, model), if the caller has them already.
    Returns a list of three Mode: pitch, roll_yaw_fast, roll_yaw_slow.
    """
    lp, lf, ls = principal_roots(kx, ky, kz, n_rad_s, model) if roots is None else roots
    return [_mode("pitch", lp), _mode("roll_yaw_fast", lf), _mode("roll_yaw_slow", ls)]


def analytic_eigenvalues(kx: float, ky: float, kz: float, n_rad_s: float, model: str = "gravity_gradient",
                         roots: Roots | None = None) -> ComplexArray:
    """The six eigenvalues (rad/s), +-n sqrt(x) for each root x of lambda_squared_roots, sorted.

    roots : principal_roots(kx, ky, kz, n_rad_s, model), if the caller has them already.
    """
    return np.array(analytic_eigenvalue_list(kx, ky, kz, n_rad_s, model, roots), dtype=complex)


def analytic_eigenvalue_list(kx: float, ky: float, kz: float, n_rad_s: float, model: str = "gravity_gradient",
                             roots: Roots | None = None) -> list[complex]:
    """analytic_eigenvalues as a list of Python complex numbers (no numpy: one design's answer)."""
    lp, lf, ls = principal_roots(kx, ky, kz, n_rad_s, model) if roots is None else roots
    return eigenvalue_order([lp, -lp, lf, -lf, ls, -ls])


@dataclass(frozen=True)
class LinearModel:
    """Linearised model: the state-space system, eigen-decomposition, polynomials and modes.

    system : core.linear.state_space.StateSpace  x' = A x + B u, y = C x: u the body torque (N m), y the three
        angles (rad), A = :func:`state_matrix`.
    """

    model: str
    mean_motion_rad_s: float
    k: tuple
    system: StateSpace
    eigenvalues: np.ndarray
    eigenvectors: np.ndarray
    polynomials: CharacteristicPolynomials
    modes: list

    @property
    def state_matrix(self) -> np.ndarray:
        """A (1/s and 1/s^2 blocks) of the system."""
        return self.system.A


def linear_model(moments: Vector, n_rad_s: float, model: str = "gravity_gradient") -> LinearModel:
    """Build the linear model; eigenvalues are the analytic roots, eigenvectors from numpy.

    Eigenvector column j belongs to eigenvalues[j], normalised to unit 2-norm; at repeated
    roots (zero pitch roots of the torque-free model) it is one vector of the eigenspace.
    """
    kx, ky, kz = (float(v) for v in k_parameters(*moments))
    a = state_matrix(moments, n_rad_s, model)
    modes = natural_modes(kx, ky, kz, n_rad_s, model)
    lam = analytic_eigenvalues(kx, ky, kz, n_rad_s, model)
    w, v = np.linalg.eig(a)
    vec = np.empty((6, 6), dtype=complex)
    used = np.zeros(6, dtype=bool)
    for j, target in enumerate(lam):
        d = np.abs(w - target) + np.where(used, np.inf, 0.0)
        i = int(np.argmin(d))
        used[i] = True
        vj = v[:, i]
        k = int(np.argmax(np.abs(vj)))
        vec[:, j] = vj * (abs(vj[k]) / vj[k]) if vj[k] != 0 else vj  # fix the arbitrary phase
    return LinearModel(model, float(n_rad_s), (kx, ky, kz), attitude_system(a, moments, STATE_NAMES), lam, vec,
                       characteristic_polynomials(kx, ky, kz, n_rad_s, model), modes)
