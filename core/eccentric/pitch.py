"""Periodic pitch libration on an eccentric orbit, its Floquet multipliers; the compiled kernels.

Derivation (planar pitch). The body's z axis stays on the orbit normal and its x axis makes the
angle alpha with the LVLH x axis (radial), so the inertial angle of body x is nu + alpha, nu the
true anomaly. c = A_B/LVLH e1 = (cos alpha, -sin alpha, 0) and Euler's equation about z is

    Iz (nu_tt + alpha_tt) = 3 mu / r^3 (Iy - Ix) c1 c2 = -3 mu / r^3 (Iy - Ix) sin alpha cos alpha.

Keplerian orbit: r = p / k, k = 1 + e cos nu, nu_t = N k^2 with N = sqrt(mu / p^3). With
' = d/dnu: x_t = nu_t x', x_tt = nu_t^2 x'' + nu_tt x', nu_tt = nu_t d(nu_t)/dnu = -2 N^2 k^3 e sin nu,
and mu / r^3 = N^2 k^3. Dividing by Iz N^2 k^3:

    k alpha'' - 2 e sin nu (alpha' + 1) + 3 Kz sin alpha cos alpha = 0,        Kz = (Iy - Ix) / Iz,

the equation of docs/physics.md#eccentric-pitch. First order in e and alpha: alpha'' + 3 Kz alpha = 2 e sin nu, forced
libration alpha = 2 e sin nu / (3 Kz - 1).

Periodic solution. The equation is reversible: if alpha(nu) solves it, so does -alpha(-nu). An odd
solution (alpha(0) = 0) that also has alpha(pi) = 0 is therefore 2 pi-periodic. Shooting: the
unknown is s = alpha'(0), the residual F(s) = alpha(pi; s), solved by Newton with dF/ds = delta(pi)
from the variational equation (delta(0) = 0, delta'(0) = 1). Continuation in e at fixed Kz starts
from the circular orbit (e = 0, alpha = 0, s = 0) with the first-order slope ds/de = 2 / (3 Kz - 1),
and steps e up with a secant predictor. **Branch returned**: the odd libration continued from the
nominal attitude of the circular orbit at the same Kz. Along it dF/ds keeps its sign; where it
would change (a fold of the branch: dF/ds = 0, a multiplier +1) the continuation stops and the
answer is "no periodic solution on this branch" (found False), even if other periodic motions
(other branches past the fold, rotations) exist at that (Kz, e): core.eccentric.librations finds every
odd one. At 3 Kz = m^2 (m integer; Kz = 1/3 in the physical range) dF/ds = sin(pi sqrt(3 Kz)) / sqrt(3 Kz)
vanishes already at e = 0: the resonance, no branch starts.

Linearised motion about the periodic solution (Floquet). Pitch: k d'' - 2 e sin nu d' +
3 Kz cos(2 alpha) d = 0. Roll-yaw (derivation in core.eccentric.linear): with u, v the small
rotation components about body x and y and w = 1 + alpha',

    k u'' + 2 k' u' = -(Kx k w^2 + 3 Kx sin^2 alpha) u - 3 (Kz + Kx) sin alpha cos alpha v + (1 - Kx) k w v'
    k v'' + 2 k' v' =  3 (Kz - Ky) sin alpha cos alpha u - (Ky k w^2 + 3 Ky cos^2 alpha) v - (1 - Ky) k w u'

with k' = -e sin nu. The monodromy matrix (the state-transition matrix over nu = 0 .. 2 pi) has the
Floquet multipliers as eigenvalues. Liouville: det Phi(nu) = exp(int tr A) = ((1 + e) / k(nu))^(2 m)
for m degrees of freedom (tr A = 2 m e sin nu / k), so the product of the multipliers over one orbit
is exactly 1 (the motion is Hamiltonian). Stable means every multiplier on the unit circle:
| |lambda| - 1 | <= MULTIPLIER_TOL for all of them.

Compiled kernels (numba, nogil, cache=True). The integrators' one DOP853 loop (core.integrators.loop, its
KIND_PITCH policy) integrates y = [alpha, alpha', X] with the right-hand side of core.integrators.rhs_pitch, X
rows x m columns of the linearised state (rows 0: none; 2: pitch (d, d'); 6: x = [u, v, d, u', v', d'] of
core.eccentric.linear; ROWS_NOMINAL: that state about alpha = 0, forced).
Python callers: core.eccentric.chart (the Kz x e chart), core.eccentric.librations (every odd libration).
"""

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit

from core._types import ComplexArray, FloatArray, Vector
from core._validate import finite_float
from core.body.inertia import k_parameters, principal_moments
from core.errors import InputError
from core.integrators import _cache
from core.integrators.loop import STATUS_DONE, integrate_pitch
from core.integrators.rhs_pitch import (  # noqa: F401  (ROWS_NOMINAL, state_matrix_into: re-exported)
    P_E,
    P_KX,
    P_KY,
    P_KZ,
    ROWS_NOMINAL,
    state_matrix_into,
)

_cache.register(__file__)  # these kernels link the integrators' code

RTOL = 1e-13
"""Relative and absolute tolerance (rad, rad per rad of nu) of every pitch integration."""
MAX_STEPS = 200_000
"""Step attempts allowed per integration over at most one orbit (count)."""
NEWTON_MAX_ITER = 20
NEWTON_TOL = 1e-14
"""Newton stops when |alpha(pi)| <= NEWTON_TOL (rad) or the update is below 1e-15 (1 + |s|)."""
DE_MAX = 0.05
"""Largest continuation step in eccentricity (dimensionless)."""
DE_MIN = 1e-7
"""Continuation gives up (a fold of the branch) when the step in e falls below this."""
DS_MAX = 0.05
"""Largest predicted change of alpha'(0) per continuation step (rad/rad)."""
DEGENERATE_SLOPE = 1e-9
"""|dF/ds| below this at e = 0 means resonance 3 Kz = m^2: no branch starts (rad/(rad/rad))."""
MULTIPLIER_TOL = 1e-6
"""A multiplier counts as on the unit circle when | |lambda| - 1 | <= MULTIPLIER_TOL."""
NEUTRAL_TOL = 1e-9
"""The pitch pair is on a boundary (a double multiplier +1 or -1, the linear motion neutral: Kz = 0, the
resonance, a tongue's edge) when | |tr M| - 2 | <= NEUTRAL_TOL (M has det 1)."""

RESONANCE_KZ = {"sqrt_3kz_one_half": 1.0 / 12.0, "three_kz_one": 1.0 / 3.0, "sqrt_3kz_three_halves": 0.75}
"""Kz where the circular orbit's pitch frequency sqrt(3 Kz) (in units of n) is 1/2, 1 or 3/2: the first
period-doubling tongue (width ~e), the primary resonance (the fold), the next tongue (width ~e^3)."""

STATUS_OK = STATUS_DONE
"""The integration's status when it reached its end (any other: it stopped, core.integrators.loop.STATUS_*)."""
NO_PLATES = np.zeros((0, 8))


# ---------------------------------------------------------------- compiled kernels


@njit(cache=True, nogil=True, error_model="numpy")
def integrate(rows: int, p: FloatArray, y: FloatArray, t0: float, t1: float, rtol: float,
              max_steps: int) -> tuple[int, int, float]:
    """Advance y from nu = t0 to t1 in place (the integrators' DOP853 loop, KIND_PITCH, atol = rtol); returns
    (status, step attempts, peak |alpha|). y holds the state reached (the last accepted one if it stopped)."""
    if not t1 > t0:
        return STATUS_OK, 0, abs(y[0])
    n = y.shape[0]
    tau = np.array([t0, t1])
    y_out = np.empty((2, n))
    peak = np.empty(1)
    ext = np.array([float(rows)])
    work = np.empty((6, 6))
    status, _, _, steps, rejected, _, _ = integrate_pitch(p, y, tau, rtol, rtol, max_steps, math.inf, True, y_out,
                                                          peak, ext, work, NO_PLATES)
    for i in range(n):
        y[i] = y_out[1, i]
    return status, steps + rejected, peak[0]


@njit(cache=True, nogil=True, error_model="numpy")
def _residual(p, s, rtol):
    """(status, alpha(pi), d alpha(pi) / ds, steps) of the odd shot with alpha'(0) = s."""
    y = np.zeros(4)
    y[1] = s
    y[3] = 1.0
    status, steps, _ = integrate(2, p, y, 0.0, math.pi, rtol, MAX_STEPS)
    return status, y[0], y[2], steps


@njit(cache=True, nogil=True, error_model="numpy")
def _newton(p, s, rtol):
    """Newton on alpha(pi; s) = 0 from s; returns (converged, s, dF/ds, iterations, steps)."""
    steps = 0
    for it in range(NEWTON_MAX_ITER):
        status, r, dr, st = _residual(p, s, rtol)
        steps += st
        if status != STATUS_OK or not (math.isfinite(r) and math.isfinite(dr)) or dr == 0.0:
            return False, s, 0.0, it + 1, steps
        if abs(r) <= NEWTON_TOL:
            return True, s, dr, it + 1, steps
        ds = -r / dr
        if abs(ds) > 1.0:  # far outside the predictor's neighbourhood: another branch
            return False, s, dr, it + 1, steps
        s += ds
        if abs(ds) <= 1e-15 * (1.0 + abs(s)):
            status, r, dr, st = _residual(p, s, rtol)
            steps += st
            return status == STATUS_OK and abs(r) <= 1e3 * NEWTON_TOL, s, dr, it + 2, steps
    return False, s, 0.0, NEWTON_MAX_ITER, steps


@njit(cache=True, nogil=True, error_model="numpy")
def _continue_column(kz, kx, ky, e_values, rtol, s_out, found_out, steps_out):
    """Continue the branch in e over increasing e_values (e_values[0] >= 0) at fixed Kz."""
    p = np.array([kz, 0.0, kx, ky])
    status, _r, dr0, st = _residual(p, 0.0, rtol)
    total = st
    for i in range(e_values.shape[0]):
        found_out[i] = False
        s_out[i] = math.nan
    if status != STATUS_OK or abs(dr0) < DEGENERATE_SLOPE:
        steps_out[0] = total
        return
    sign = 1.0 if dr0 > 0.0 else -1.0
    e, s = 0.0, 0.0
    slope = 2.0 / (3.0 * kz - 1.0)
    de = DE_MAX
    for i in range(e_values.shape[0]):
        target = e_values[i]
        ok = True
        while e < target:
            de = min(de, DE_MAX, DS_MAX / max(abs(slope), 1e-300))
            e_try = min(e + de, target)
            if target - e_try < 0.1 * de:
                e_try = target
            p[P_E] = e_try
            s_pred = s + slope * (e_try - e)
            conv, s_new, dr, _, st = _newton(p, s_pred, rtol)
            total += st
            if conv and dr * sign > 0.0 and abs(s_new - s_pred) <= max(DS_MAX, 0.5 * abs(s_new - s)):
                slope = (s_new - s) / (e_try - e)
                e, s = e_try, s_new
                de *= 1.5
            else:
                de *= 0.5
                if de < DE_MIN:
                    ok = False
                    break
        if not ok:
            break
        s_out[i] = s
        found_out[i] = True
    steps_out[0] = total


@njit(cache=True, nogil=True, error_model="numpy")
def _orbit_of(p, s, rows, rtol):
    """Integrate one orbit from (0, s) with the identity as X; returns (status, y(2 pi), peak, steps)."""
    m = 0 if rows == 0 else rows
    y = np.zeros(2 + rows * m)
    y[1] = s
    for i in range(m):
        y[2 + i * m + i] = 1.0
    status, steps, peak = integrate(rows, p, y, 0.0, 2.0 * math.pi, rtol, MAX_STEPS)
    return status, y, peak, steps


@njit(cache=True, nogil=True, error_model="numpy")
def _chart_kernel(kz_values, e_values, kx_values, ky_values, rows, rtol, found, s_out, amp, mono, per_err, steps):
    """Every column kz_values[j] continued over the sorted e_values; monodromy (rows x rows) per point."""
    ne = e_values.shape[0]
    col_s = np.empty(ne)
    col_f = np.zeros(ne, dtype=np.bool_)
    st = np.zeros(1, dtype=np.int64)
    for j in range(kz_values.shape[0]):
        kz, kx, ky = kz_values[j], kx_values[j], ky_values[j]
        _continue_column(kz, kx, ky, e_values, rtol, col_s, col_f, st)
        steps[j] += st[0]
        p = np.array([kz, 0.0, kx, ky])
        for i in range(ne):
            found[i, j] = col_f[i]
            s_out[i, j] = col_s[i]
            if not col_f[i]:
                continue
            p[P_E] = e_values[i]
            status, y, peak, orbit_steps = _orbit_of(p, col_s[i], rows, rtol)
            steps[j] += orbit_steps
            amp[i, j] = peak
            per_err[i, j] = max(abs(y[0]), abs(y[1] - col_s[i]))
            for a in range(rows):
                for b in range(rows):
                    mono[i, j, a, b] = y[2 + a * rows + b]
            if status != STATUS_OK:
                found[i, j] = False


# ---------------------------------------------------------------- Python API


def check_kz(kz: float, name: str = "kz") -> float:
    """Kz in [-1, 1] (the physical range of a K parameter)."""
    x = finite_float(kz, name)
    if not -1.0 <= x <= 1.0:
        raise InputError(f"{name} must be in [-1, 1] (a physical inertia ratio), found {x:g}")
    return x


def check_eccentricity(e: float, name: str = "eccentricity") -> float:
    x = finite_float(e, name)
    if not 0.0 <= x < 1.0:
        raise InputError(f"{name} must be in [0, 1), found {x:g}")
    return x


def on_unit_circle(multipliers: ComplexArray | Sequence[complex], tol: float = MULTIPLIER_TOL) -> bool:
    """True when every multiplier has | |lambda| - 1 | <= tol (None for an empty set)."""
    m = np.abs(np.asarray(multipliers, dtype=complex))
    return bool(np.all(np.abs(m - 1.0) <= tol))


def sort_multipliers(values: ComplexArray | Sequence[complex]) -> ComplexArray:
    """Multipliers sorted by modulus, then argument (deterministic output order)."""
    v = np.asarray(values, dtype=np.complex128) + 0j
    return v[np.lexsort((np.round(np.angle(v), 12), np.round(np.abs(v), 12)))]


@dataclass(frozen=True)
class PeriodicPitch:
    """The odd 2 pi-periodic pitch libration continued from the circular orbit (module docstring).

    Attributes
    ----------
    kz : float  Kz = (Iy - Ix) / Iz (dimensionless).
    eccentricity : float  e (dimensionless).
    found : bool  Whether the branch reaches this e (False past a fold or at the resonance).
    alpha_dot0 : float  alpha'(0) = d alpha / d nu at perigee (rad/rad); NaN if not found.
    amplitude_rad : float  Largest |alpha| over the orbit (rad); NaN if not found.
    periodicity_error_rad : float  max(|alpha(2 pi)|, |alpha'(2 pi) - alpha'(0)|) of one orbit
        integrated from the initial state (rad, rad/rad); NaN if not found.
    monodromy_pitch : (2, 2) array  State-transition matrix of (d, d') over one orbit.
    multipliers_pitch : (2,) complex array  Its eigenvalues (sorted by modulus).
    stable_pitch : bool  Both on the unit circle within MULTIPLIER_TOL.
    monodromy : (6, 6) array or None  Three-axis, state [u, v, d, u', v', d'] (core.eccentric.linear).
    multipliers_roll_yaw : (4,) complex array or None  Eigenvalues of its roll-yaw block.
    stable_roll_yaw : bool or None
    kx, ky : float or None  The inertia ratios of the three-axis analysis.
    integrator_steps : int  DOP853 steps taken: continuation, Newton and the monodromy orbit (count).
    branch : str  Which branch this is.
    """

    kz: float
    eccentricity: float
    found: bool
    alpha_dot0: float
    amplitude_rad: float
    periodicity_error_rad: float
    monodromy_pitch: np.ndarray | None
    multipliers_pitch: np.ndarray | None
    stable_pitch: bool | None
    monodromy: np.ndarray | None = None
    multipliers_roll_yaw: np.ndarray | None = None
    stable_roll_yaw: bool | None = None
    kx: float | None = None
    ky: float | None = None
    integrator_steps: int = 0
    branch: str = ""

    @property
    def pitch_neutral(self) -> bool | None:
        """A double pitch multiplier at +1 or -1 (| |tr M| - 2 | <= NEUTRAL_TOL): a stability boundary, where
        the linearised pitch motion is neutral (grows linearly); stable_pitch is then not a verdict."""
        if not self.found or self.monodromy_pitch is None:
            return None
        return bool(abs(abs(float(np.trace(self.monodromy_pitch))) - 2.0) <= NEUTRAL_TOL)

    @property
    def stable(self) -> bool | None:
        """Planar and (when computed) roll-yaw multipliers all on the unit circle."""
        if not self.found:
            return None
        return bool(self.stable_pitch and (self.stable_roll_yaw is not False))

    @property
    def loses_stability(self) -> str | None:
        """``pitch``, ``roll_yaw``, ``both`` or None (stable, or not computed)."""
        if not self.found or self.stable:
            return None
        if self.stable_roll_yaw is None or self.stable_roll_yaw:
            return "pitch"
        return "roll_yaw" if self.stable_pitch else "both"


BRANCH = ("odd libration (alpha(0) = 0) continued in eccentricity from the nominal attitude alpha = 0 of the "
          "circular orbit at the same Kz; not found past a fold of that branch or at the resonance 3 Kz = 1")

PITCH_INDEX = [2, 5]
ROLL_YAW_INDEX = [0, 1, 3, 4]


def _solve(kz, e, kx, ky, rows, rtol):
    e_values = np.array([e])
    shape1 = (1, 1)
    found = np.zeros(shape1, dtype=bool)
    s = np.full(shape1, np.nan)
    amp = np.full(shape1, np.nan)
    mono = np.full((1, 1, rows, rows), np.nan)
    per = np.full(shape1, np.nan)
    steps = np.zeros(1, dtype=np.int64)
    _chart_kernel(np.array([kz]), e_values, np.array([kx]), np.array([ky]), rows, rtol, found, s, amp, mono, per,
                  steps)
    return bool(found[0, 0]), float(s[0, 0]), float(amp[0, 0]), mono[0, 0], float(per[0, 0]), int(steps[0])


def periodic_pitch(kz: float, eccentricity: float, three_axis: Vector | None = None,
                   rtol: float = RTOL) -> PeriodicPitch:
    """The periodic pitch libration on an eccentric orbit and its Floquet multipliers.

    Parameters
    ----------
    kz : float  Kz = (Iy - Ix) / Iz (dimensionless), in [-1, 1].
    eccentricity : float  e in [0, 1).
    three_axis : (kx, ky) or None  Inertia ratios for the roll-yaw multipliers too (dimensionless).
    rtol : float  Integrator tolerance (rad).

    Returns
    -------
    PeriodicPitch
    """
    kz = check_kz(kz)
    e = check_eccentricity(eccentricity)
    if three_axis is not None:
        kx, ky = (finite_float(v, name) for v, name in zip(three_axis, ("kx", "ky"), strict=False))  # (kx, ky)
    else:
        kx = ky = 0.0
    rows = 6 if three_axis is not None else 2
    found, s, amp, mono, per, steps = _solve(kz, e, kx, ky, rows, rtol)
    if not found:
        return PeriodicPitch(kz, e, False, math.nan, math.nan, math.nan, None, None, None,
                             kx=kx if three_axis is not None else None, ky=ky if three_axis is not None else None,
                             integrator_steps=steps, branch=BRANCH)
    if rows == 6:
        mp = mono[np.ix_(PITCH_INDEX, PITCH_INDEX)]
        ry = sort_multipliers(np.linalg.eigvals(mono[np.ix_(ROLL_YAW_INDEX, ROLL_YAW_INDEX)]))
    else:
        mp, ry = mono, None
    mult = sort_multipliers(np.linalg.eigvals(mp))
    return PeriodicPitch(
        kz, e, True, s, amp, per, mp, mult, on_unit_circle(mult),
        monodromy=mono if rows == 6 else None, multipliers_roll_yaw=ry,
        stable_roll_yaw=None if ry is None else on_unit_circle(ry),
        kx=kx if rows == 6 else None, ky=ky if rows == 6 else None, integrator_steps=steps, branch=BRANCH,
    )


def periodic_pitch_for_moments(moments: Vector, eccentricity: float, three_axis: bool = False,
                               rtol: float = RTOL) -> PeriodicPitch:
    """periodic_pitch for a body given by its principal moments Ix, Iy, Iz (kg m^2)."""
    m = principal_moments(moments)
    kx, ky, kz = (float(v) for v in k_parameters(*m))
    return periodic_pitch(kz, eccentricity, (kx, ky) if three_axis else None, rtol)


def pitch_solution(kz: float, eccentricity: float, alpha_dot0: float, nu: Vector,
                   rtol: float = RTOL) -> tuple[FloatArray, FloatArray]:
    """alpha(nu) and alpha'(nu) (rad, rad/rad) of the pitch equation from alpha(0) = 0, alpha'(0) = alpha_dot0.

    nu : (N,) increasing true anomalies from 0 (rad). Integrates sample to sample.
    """
    nu = np.asarray(nu, dtype=float)
    p = np.array([check_kz(kz), check_eccentricity(eccentricity), 0.0, 0.0])
    out = np.empty((nu.size, 2))
    y = np.array([0.0, float(alpha_dot0)])
    t = 0.0
    for i, target in enumerate(nu):
        if target > t:
            status, _, _ = integrate(0, p, y, t, float(target), rtol, MAX_STEPS)
            if status != STATUS_OK:
                raise InputError(f"the pitch integration stopped at nu = {t:g} rad (status {status})")
            t = float(target)
        out[i] = y
    return out[:, 0].copy(), out[:, 1].copy()

