"""The gyrostat's linear model about LVLH (pitch wheel, rate or spherical damper): state matrix, modes, verdicts.

States: x = [ax, ay, az, ax', ay', az'] (rad, rad/s), followed by [sx, sy, sz] (rad/s), the
sphere's rate relative to the body omega_d - omega, for the spherical damper (core.gyrostat.model).
"""

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any, cast

import numpy as np
import numpy.typing as npt

from core._records import frozen_dataclass
from core._validate import positive_float
from core.body.inertia import k_parameters, principal_moments
from core.errors import OrbitNotPhysicalError
from core.gyrostat.conditions import GyrostatConditions, gyrostat_conditions
from core.gyrostat.inputs import (
    RateDamper,
    SphericalDamper,
    check_damper,
    check_damper_for_body,
    check_pitch_wheel,
    state_count,
    state_names,
    wheel_parameter,
)
from core.gyrostat.stiff import (
    ACCURACY_MARGIN,
    METHOD,
    STIFF_RATIO,
    StiffEigenpair,
    check_answerable,
    damper_rates,
    energy_forms,
    fast_states,
    libration_scale,
    stiff_eigenpairs,
)
from core.linear.rigid_body import STATE_NAMES, Roots, check_model, principal_roots, sort_eigenvalues, state_matrix
from core.linear.state_space import StateSpace, attitude_system
from core.linear.state_space import torque_input_matrix as state_space_torque_input

SETTLING_FRACTION = 0.01
"""A mode has settled when its amplitude is down to 1 % of its start: t = ln(100) / |Re lambda|."""
SETTLING_FACTOR = math.log(1.0 / SETTLING_FRACTION)

EIGEN_TOL = 1e-9
"""An eigenvalue with |Re lambda| <= EIGEN_TOL n is on the imaginary axis (rad/s, relative to n).
numpy's eig of these 6x6 / 9x9 matrices puts pure-imaginary roots at |Re| ~ 1e-16 n, so 1e-9 n
separates them from the weakest damping anyone can build (a decay time of 1e9 / n, ~3e7 orbits)."""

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
    Returns a new (6, 6) or (9, 9) array; a6 itself when damper is None. A damper outside the ranges the
    body sets is refused (core.gyrostat.inputs.check_damper_for_body).
    """
    if damper is None:
        return a6
    checked = check_damper_for_body(damper, moments, n_rad_s)
    if checked is None:  # pragma: no cover - a damper that was not None stays one
        return a6
    damper = checked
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

    The undamped part is core.linear.rigid_body.state_matrix plus the wheel's terms (PHYSICS.md):
        Ix (ax'' - n ay') + ((Iz - Iy) n + hz)(ay' + n ax) = 0
        Iy (ay'' + n ax') - ((Iz - Ix) n + hz)(ax' - n ay) = 3 n^2 (Ix - Iz) ay
    so ax'' gains -hz/Ix (ay' + n ax) and ay'' gains +hz/Iy (ax' - n ay); pitch is unchanged. With
    hz = 0 and no damper the result is core.linear.rigid_body.state_matrix itself, bit for bit.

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
    """B of x' = A x + B u for a body torque u (N m) in the states of core.gyrostat (6, or 9 with the sphere):
    core.linear.state_space.torque_input_matrix of the damper's state count."""
    return state_space_torque_input(moments, state_count(damper))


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
    """Eigenvalues (sorted as core.linear.rigid_body.sort_eigenvalues) and DampedMode list of a state matrix."""
    w, v = np.linalg.eig(a)
    return sort_eigenvalues(w), modes_from_eigenpairs(zip(w.tolist(), v.T.tolist(), strict=True), n_rad_s,
                                                      names, tol)


def rigid_damped_modes(moments: Sequence[float] | np.ndarray, n_rad_s: float, model: str = "gravity_gradient",
                       tol: float = EIGEN_TOL, roots: Roots | None = None) -> list["DampedMode"]:
    """damped_modes of the rigid body's 6x6 state matrix (core.linear.rigid_body.state_matrix), without eig.

    The roots are core.linear.rigid_body.principal_roots' (lambda = +-n sqrt(x); ``roots`` if the caller has them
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
class EigenConditioning:
    """How the eigenvalues of a stiff damper's model were found, and how well the verdict is known.

    method : str  core.gyrostat.stiff.METHOD.
    stiffness_ratio : float  The damper's fastest rate over the librations' scale (dimensionless).
    fast_states : tuple of str  The states treated as fast.
    slowest_decay_relative_accuracy : float  Estimated relative error of slowest_decay_rate_1_s (0 when
        it is exactly 0: a mode the damper does not reach).
    decay_threshold_1_s : float  |Re lambda| of the slowest mode at or below which its sign would be
        unknown: ACCURACY_MARGIN times its estimated error (1/s).
    """

    method: str
    stiffness_ratio: float
    fast_states: tuple[str, ...]
    slowest_decay_relative_accuracy: float
    decay_threshold_1_s: float


@dataclass(frozen=True)
class GyrostatLinearModel:
    """Linear model about the nominal attitude with a pitch wheel and a damper.

    system : core.linear.state_space.StateSpace  x' = A x + B u, y = C x with A the (6, 6) or (9, 9) state matrix,
        u the body torque (N m), y the three angles (rad); state_matrix and state_names are its A and state names.
    eigenvalues : all of them (rad/s), sorted by real then imaginary part.
    modes : list of DampedMode, slowest decay first.
    asymptotically_stable : bool  Every eigenvalue has Re lambda < -EIGEN_TOL n (with a stiff damper:
        Re lambda < 0 with its sign established, see conditioning).
    slowest_decay_rate_1_s : float  min over the eigenvalues of -Re lambda (1/s).
    settling_time_s : float or None  ln(100) / slowest decay rate, when asymptotically stable.
    verdict : 'stable' | 'neutral' | 'unstable'  From the conditions without a damper, else
        'unstable' if some Re lambda > EIGEN_TOL n, 'neutral' if a root is at zero, else 'stable'.
    conditions : GyrostatConditions or None  (None with a damper: they do not apply).
    wheel_parameter : float  h_hat = hz / (n Iz).
    conditioning : EigenConditioning or None  Set when the damper is stiff (core.gyrostat.stiff), None
        when numpy's eig of the whole state matrix answered.
    block_eigenvalues : (roll-yaw, pitch) arrays or None  With a stiff damper, each block's eigenvalues
        (rad/s) as found by the split; None otherwise (then they are eig's of the blocks).
    block_verdicts : (roll-yaw, pitch) or None  With a stiff damper, each block's verdict.
    """

    moments_kg_m2: np.ndarray
    mean_motion_rad_s: float
    wheel_momentum_n_m_s: np.ndarray
    damper: object
    system: StateSpace
    eigenvalues: np.ndarray
    modes: list
    asymptotically_stable: bool
    slowest_decay_rate_1_s: float
    settling_time_s: float | None
    verdict: str
    conditions: GyrostatConditions | None
    wheel_parameter: float
    conditioning: EigenConditioning | None = None
    block_eigenvalues: tuple[np.ndarray, np.ndarray] | None = None
    block_verdicts: tuple[str, str] | None = None

    @property
    def state_matrix(self) -> np.ndarray:
        """A of the system (1/s and 1/s^2 blocks)."""
        return self.system.A

    @property
    def state_names(self) -> tuple[str, ...]:
        return self.system.state_names


def verdict_from_eigenvalues(eigenvalues: npt.ArrayLike, n_rad_s: float, tol: float = EIGEN_TOL) -> str:
    """'unstable' if some Re lambda > tol n, 'neutral' if some |lambda| <= tol n, else 'stable'."""
    w = np.asarray(eigenvalues)
    t = tol * float(n_rad_s)
    if np.max(w.real) > t:
        return "unstable"
    if np.min(np.abs(w)) <= t:
        return "neutral"
    return "stable"


def split_verdict(eigenvalues: npt.ArrayLike) -> str:
    """The verdict of eigenvalues whose real parts are exact in sign (core.gyrostat.stiff): 'unstable' if some
    Re lambda > 0, 'neutral' if some is exactly 0, else 'stable'."""
    re = np.real(np.asarray(eigenvalues))
    if np.max(re) > 0.0:
        return "unstable"
    if np.any(re == 0.0):
        return "neutral"
    return "stable"


@dataclass(frozen=True)
class StiffSplit:
    """The eigenpairs of a stiff damper's model (core.gyrostat.stiff) with the figures they rest on."""

    pairs: list[StiffEigenpair]
    ratio: float
    fast: list[int]

    def block_eigenvalues(self, damper: object) -> tuple[np.ndarray, np.ndarray]:
        """(roll-yaw, pitch) eigenvalues (rad/s): each pair's vector lives in one block (block_states)."""
        ry, pitch = block_states(damper)
        return (np.array([pr.eigenvalue for pr in self.pairs if np.any(pr.vector[ry] != 0.0)]),
                np.array([pr.eigenvalue for pr in self.pairs if np.any(pr.vector[pitch] != 0.0)]))


def stiff_split(a: np.ndarray, moments: np.ndarray, n_rad_s: float, hz_n_m_s: float, damper: object,
                tol: float = EIGEN_TOL) -> StiffSplit | None:
    """core.gyrostat.stiff's eigenpairs of the state matrix a when the damper is stiff, else None.

    Stiff: some damper rate (core.gyrostat.stiff.damper_rates) above STIFF_RATIO times the librations'
    scale. Refuses (StiffDamperError) a design whose slowest real part has no established sign.
    """
    found = stiff_fast_states(moments, n_rad_s, hz_n_m_s, damper)
    if found is None:
        return None
    fast, ratio = found
    n = float(n_rad_s)
    p, q = energy_forms(moments, n, hz_n_m_s, damper)
    pairs = stiff_eigenpairs(a, p, q, fast, block_states(damper), tol * n)
    return StiffSplit(pairs, ratio, fast)


def stiff_fast_states(moments: np.ndarray, n_rad_s: float, hz_n_m_s: float,
                      damper: object) -> tuple[list[int], float] | None:
    """(fast state indices, stiffness ratio) when the damper is stiff (core.gyrostat.stiff), else None.

    Stiff: some damper rate (core.gyrostat.stiff.damper_rates) above STIFF_RATIO times the librations' scale.
    """
    if damper is None:
        return None
    n = float(n_rad_s)
    if float(np.max(damper_rates(moments, damper))) <= STIFF_RATIO * n:
        return None  # the scale is at least n: not stiff, and no eig of the undamped model needed
    scale = libration_scale(gyrostat_state_matrix(moments, n, (0.0, 0.0, hz_n_m_s)), n)
    fast, ratio = fast_states(moments, damper, scale)
    return (fast, ratio) if fast else None


def stiff_static_stiffness(a: np.ndarray, moments: np.ndarray, n_rad_s: float, hz_n_m_s: float,
                           damper: object) -> np.ndarray | None:
    """With a stiff damper, the static stiffness of the state matrix a: its angle block of the angle-acceleration
    rows (1/s^2), which no damper enters; None otherwise (then -A^-1 B u answers as it always has)."""
    if stiff_fast_states(moments, n_rad_s, hz_n_m_s, damper) is None:
        return None
    return np.array(a[3:6, 0:3])


def gyrostat_block_eigenvalues(a: np.ndarray, moments: np.ndarray, n_rad_s: float, hz_n_m_s: float,
                               damper: object) -> tuple[np.ndarray, np.ndarray]:
    """(roll-yaw, pitch) eigenvalues (rad/s) of the state matrix a: eigvals of each block, or with a stiff
    damper core.gyrostat.stiff's split (StiffDamperError where a real part's sign cannot be told)."""
    split = stiff_split(a, moments, n_rad_s, hz_n_m_s, damper)
    if split is not None:
        check_answerable(split.pairs, split.ratio)
        return split.block_eigenvalues(damper)
    ry, pitch = block_states(damper)
    return np.linalg.eigvals(a[np.ix_(ry, ry)]), np.linalg.eigvals(a[np.ix_(pitch, pitch)])


def gyrostat_linear_model(moments: npt.ArrayLike, n_rad_s: float, wheel_momentum_n_m_s: npt.ArrayLike | None = None,
                          damper: object = None, tol: float = EIGEN_TOL) -> "GyrostatLinearModel":
    """The linear model with wheel and damper, its modes and its verdicts (GyrostatLinearModel).

    With a stiff damper (core.gyrostat.stiff) the eigenvalues come from the slow-fast split and the
    verdicts from real parts of established sign; otherwise from numpy's eig of the state matrix.
    """
    m = principal_moments(moments)
    n = positive_float(n_rad_s, "n_rad_s", OrbitNotPhysicalError)
    damper = check_damper(damper)
    a = gyrostat_state_matrix(m, n, wheel_momentum_n_m_s, damper)
    hz = check_pitch_wheel(wheel_momentum_n_m_s, m, n)
    names = state_names(damper)
    split = stiff_split(a, m, n, hz, damper, tol)
    if split is not None:
        return _stiff_model(m, n, hz, damper, a, names, split)
    eig, modes = damped_modes(a, n, names, tol)
    slowest = min(m.decay_rate_1_s for m in modes)  # on-axis roots count as 0, not eig's rounding noise
    stable = slowest > tol * n
    conditions = gyrostat_conditions(m, n, hz) if damper is None else None
    verdict = conditions.verdict if conditions is not None else verdict_from_eigenvalues(eig, n, tol)
    return GyrostatLinearModel(
        moments_kg_m2=m, mean_motion_rad_s=n, wheel_momentum_n_m_s=np.array([0.0, 0.0, hz]), damper=damper,
        system=attitude_system(a, m, names), eigenvalues=eig, modes=modes, asymptotically_stable=bool(stable),
        slowest_decay_rate_1_s=slowest, settling_time_s=SETTLING_FACTOR / slowest if stable else None,
        verdict=verdict, conditions=conditions, wheel_parameter=wheel_parameter(hz, n, m[2]),
    )


def _stiff_model(m: np.ndarray, n: float, hz: float, damper: object, a: np.ndarray, names: tuple[str, ...],
                 split: StiffSplit) -> GyrostatLinearModel:
    """GyrostatLinearModel from core.gyrostat.stiff's eigenpairs: verdicts from real parts of known sign."""
    accuracy = check_answerable(split.pairs, split.ratio)
    w = np.array([pr.eigenvalue for pr in split.pairs])
    eig = sort_eigenvalues(w)
    # the real parts are exact in sign (or exactly 0): no tolerance band around the axes
    modes = modes_from_eigenpairs(((pr.eigenvalue, pr.vector.tolist()) for pr in split.pairs), n, names, 0.0)
    slowest = min(md.decay_rate_1_s for md in modes)
    stable = slowest > 0.0
    blocks = split.block_eigenvalues(damper)
    conditioning = EigenConditioning(METHOD, split.ratio, tuple(names[i] for i in split.fast), accuracy,
                                     ACCURACY_MARGIN * accuracy * abs(slowest))
    return GyrostatLinearModel(
        moments_kg_m2=m, mean_motion_rad_s=n, wheel_momentum_n_m_s=np.array([0.0, 0.0, hz]), damper=damper,
        system=attitude_system(a, m, names), eigenvalues=eig, modes=modes, asymptotically_stable=bool(stable),
        slowest_decay_rate_1_s=slowest, settling_time_s=SETTLING_FACTOR / slowest if stable else None,
        verdict=split_verdict(w), conditions=None, wheel_parameter=wheel_parameter(hz, n, m[2]),
        conditioning=conditioning, block_eigenvalues=(blocks[0], blocks[1]),
        block_verdicts=(split_verdict(blocks[0]), split_verdict(blocks[1])),
    )
