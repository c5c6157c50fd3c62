"""Every relative equilibrium of a gyrostat in LVLH (circular orbit), with its linear verdict.

A relative equilibrium is an attitude A = A_B/LVLH held fixed in LVLH: omega = n o, with
c = A e1 (radial) and o = A e3 (orbit normal) in body axes. Euler's equations with a wheel h
(core.gyrostat.model) reduce to the torque balance

    n^2 o x (I o) + n o x h = 3 n^2 c x (I c),   |c| = |o| = 1,  c . o = 0.

In the scaled unknowns (I / max I, eps = h / (n max I)) this is a square system of six quadratic
equations in x = (c, o) in R^6:

    F1..3 = o x (I o + eps) - 3 c x (I c),  F4 = c.c - 1,  F5 = o.o - 1,  F6 = c.o.

Completeness. Bezout's theorem bounds the isolated solutions of six quadratics in C^6 by
2^6 = 64. The total-degree homotopy H(x, t) = (1 - t) gamma G(x) + t F(x), G_i = x_i^2 - 1, with
a random complex gamma, has 64 start points (x_i = +-1) and, with probability one in gamma, its
64 paths are smooth for t in [0, 1) and end at every isolated nonsingular solution of F = 0
(Morgan, "Solving Polynomial Systems Using Continuation", 1987, ch. 3; Sommese and Wampler,
"The Numerical Solution of Systems of Polynomials", 2005, thm. 8.4.1). An isolated solution of
multiplicity mu ends exactly mu paths, so the solutions in C^6, counted with multiplicity, number
the paths that stay finite (24 for every wheel up to ~30 n max I tried; the other 40 end at
solutions at infinity, which are not attitudes; with larger wheels some complex solutions grow
past |x| = DIVERGED and their paths are not counted: 21 to 24, 8 beyond ~1e3 n max I).

Endpoints. Every finite endpoint is refined by complex Newton on F, then, if its imaginary part is
below what its conditioning can resolve, by real Newton: near a multiple root the tracker stops a
little before t = 1 with an error of order (its accuracy)^(1 / multiplicity), ~1e-4 for the triple
roots of a pitchfork, so an endpoint there is neither at t = 1 nor nearly real, and must not be
dropped (it was, and the equilibria on either side of a bifurcation went missing).

Completeness, shown by counting. The real solutions are closed under the symmetries of F
(core.gyrostat.equilibria_symmetry: the sign of c, and the turns by pi that the wheel leaves invariant),
the complex ones under those and conjugation. Every solution ends at least one path, so if every
path that stays finite is accounted for by a distinct solution (each path's refined endpoint is a
solution no other path reached; the paths that ended on an already reached solution, or whose
endpoint did not refine, are no more than the solutions found only by symmetry), no solution is
missing: `complete`. This takes the paths that pass |x| = DIVERGED as ending at infinity or at a
complex solution that large, never at an attitude (|x| = sqrt(2)). Otherwise, e.g. at a
bifurcation where a multiple root ends several paths, or when roots closer than the accuracy
their conditioning allows are merged, `complete` is False and says so; the equilibria with an
ill-conditioned Jacobian are flagged `singular`.

With h = 0 the equilibria are the 24 axis assignments of core.body.orientations (c and o along
principal axes); the literature counts 8 to 24 for a triaxial gyrostat (Sarychev and Gutnik,
1984), and every one comes with its sign twin c -> -c (the equations are even in c).
"""

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from core._types import FloatArray, Vector
from core._validate import positive_float
from core.attitude.frames import euler_123_from_dcm, quaternion_from_dcm
from core.body.inertia import principal_moments
from core.errors import InputError, NotTriaxialError, OrbitNotPhysicalError
from core.gyrostat.amended_potential import potential_hessian, stability_kind
from core.gyrostat.equilibria_symmetry import ACCURACY, KAPPA_CAP, SAME_TOL, SolutionSet
from core.gyrostat.model import (
    EIGEN_TOL,
    DampedMode,
    RateDamper,
    SphericalDamper,
    check_damper,
    check_wheel,
    cross_matrix,
    damped_modes,
    state_names,
    verdict_from_eigenvalues,
    with_damper,
)
from core.linear.state_space import StateSpace, attitude_system

RESIDUAL_RTOL = 1e-12
"""An equilibrium is returned only if max |F_i| <= RESIDUAL_RTOL relative to the size of the terms:
torques relative to n^2 max I + n |h| (1 + |eps| scaled), the constraints relative to 1."""

MAX_WHEEL_PARAMETER = 1e6
"""Largest |h| / (n max I) accepted (dimensionless). Beyond ~1e6 the wheel's torque swamps the GG
terms that fix the radial axis by more than 1e-10 of float64's precision: the equilibria are then
o = +-h/|h| with c on the principal axes of I projected on the plane normal to h."""

REAL_TOL = 1e-6
"""A refined endpoint is real if max |Im x| <= REAL_TOL + ACCURACY min(kappa, KAPPA_CAP) (kappa the
Jacobian's condition number there: an imaginary part below what the conditioning resolves is round-off)."""

SINGULAR_CONDITION = 1e6
"""An equilibrium whose Jacobian dF/dx has 1 / sigma_min above this (condition; a regular equilibrium
has 1 to ~300, whatever the wheel) is flagged singular: near a bifurcation.
Why 1e6: the smallest singular value sigma of dF/dx vanishes at a bifurcation. At a fold
(saddle-node, generic wheel) the partner root is at a distance ~ sigma, so ~1e-6 at this threshold,
the size of the tracker's error at a double root (its ~1e-12 accuracy, square-rooted): closer
partners are not reliably separated. At a pitchfork (a wheel on a principal axis) sigma grows like
the wheel's distance to the bifurcation and the partners are at ~ sqrt(sigma), ~1e-3 rad here: a
margin (for [100, 200, 250] kg m^2, wheels 1.5e-8 and 9e-9 (relative) from the pitchforks at
hz = 4 n (Iz - Iy) and 4 n (Iz - Ix) give 1 / sigma ~ 1e8, and are flagged). It is also where the
position is known to no better than ACCURACY * 1e6 = 1e-9."""

NEWTON_ITERATIONS = 60
"""Newton on F converges linearly at a multiple root (error x (mu - 1) / mu per step), from the
tracker's ~1e-4 at a triple root to the round-off floor in ~60 steps; it stops earlier at a step
below 1e-15. An endpoint counts as refined if its residual is below RESIDUAL_RTOL and Newton's last
step below SAME_TOL (near a multiple root a small residual alone does not mean a root is near: F is
of order error^mu there)."""

FAR = 1e3
"""A path that stops before t = 1 (step below 1e-12) with |x| above this goes to infinity: the paths
to infinity stop at |x| ~ 5e3 (their solutions at infinity are singular), and every attitude has
|x| = sqrt(2). A path that passes |x| = DIVERGED, or stops beyond FAR, is not counted among the
finite ones: it ends at infinity or at a complex solution that large (with a wheel above ~30 n max I
some complex solutions reach |x| ~ 1e3 and beyond), never at an attitude."""

TRIAXIAL_RTOL = 1e-6
"""Principal moments closer than this (relative to the largest) count as equal: the body is not
triaxial and its equilibria form continuous families (turns about the symmetry axis), not a list."""

MAX_DT = 0.05
"""Largest step in the homotopy parameter t; a step is also refused when the corrector moves the
point more than 5 % of its size or does not converge in 3 Newton iterations (then halved).
If two paths still end at the same nonsingular solution (a path jumped onto another: each
isolated nonsingular solution ends exactly one path), all are tracked again with steps 4x
smaller, up to RETRIES times."""
RETRIES = 2
MAX_PATH_STEPS = 4000
DIVERGED = 1e4
"""|x| beyond this: the path goes to a solution at infinity. Every attitude has |x| = sqrt(2), and
the paths to finite solutions stay within |x| ~ 10 in practice; the diverging ones pass 1e4 at
t ~ 1 - 1e-4 and would otherwise cost many tiny steps."""

Damper = RateDamper | SphericalDamper | None
"""A damper of core.gyrostat.model, or none."""

_GAMMA = np.exp(1j * 2.0 * np.pi * 0.3617280196)
"""The homotopy's gamma: a fixed 'random' point on the unit circle, so results are reproducible."""


def check_triaxial(moments: FloatArray) -> FloatArray:
    m = np.sort(np.asarray(moments, dtype=float))
    gaps = np.diff(m) / m[-1]
    if np.min(gaps) <= TRIAXIAL_RTOL:
        raise NotTriaxialError(
            "the equilibria can be listed only for a triaxial body: expected three distinct principal moments "
            f"(differences above {TRIAXIAL_RTOL:g} of the largest), found {m[0]:.9g}, {m[1]:.9g}, {m[2]:.9g} kg m^2; "
            "with two equal moments the equilibria form continuous families (turns about the symmetry axis)"
        )
    return moments


def _solve(a, b):
    """Batched solve of a x = b (..., 6); NaN rows where a matrix is singular."""
    try:
        return np.linalg.solve(a, b[..., None])[..., 0]
    except np.linalg.LinAlgError:
        out = np.full(b.shape, np.nan, dtype=np.result_type(a, b))
        for i in range(b.shape[0]):
            try:
                out[i] = np.linalg.solve(a[i], b[i])
            except np.linalg.LinAlgError:
                pass
        return out


def _parts(x):
    return x[..., 0:3], x[..., 3:6]


def _cross(u, v):
    """u x v over the last axis (..., 3); plain slicing, ~5x faster than np.cross on small batches."""
    out = np.empty(np.broadcast_shapes(u.shape, v.shape), dtype=np.result_type(u, v))
    out[..., 0] = u[..., 1] * v[..., 2] - u[..., 2] * v[..., 1]
    out[..., 1] = u[..., 2] * v[..., 0] - u[..., 0] * v[..., 2]
    out[..., 2] = u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]
    return out


def equations(x: NDArray[Any], moments: FloatArray, eps: FloatArray) -> NDArray[Any]:
    """F(x) (..., 6) of the module docstring; x = (c, o) (..., 6), moments scaled, eps = h / (n Imax)."""
    c, o = _parts(x)
    f = np.empty(x.shape, dtype=x.dtype)
    f[..., 0:3] = _cross(o, moments * o + eps) - 3.0 * _cross(c, moments * c)
    f[..., 3] = (c * c).sum(-1) - 1.0
    f[..., 4] = (o * o).sum(-1) - 1.0
    f[..., 5] = (c * o).sum(-1)
    return f


def _cross_jac(u):
    """[u x] (..., 3, 3): d(u x v)/dv = [u x], d(u x v)/du = -[v x]."""
    out = np.zeros(u.shape + (3,), dtype=u.dtype)
    out[..., 0, 1], out[..., 0, 2] = -u[..., 2], u[..., 1]
    out[..., 1, 0], out[..., 1, 2] = u[..., 2], -u[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -u[..., 1], u[..., 0]
    return out


def jacobian(x: NDArray[Any], moments: FloatArray, eps: FloatArray) -> NDArray[Any]:
    """dF/dx (..., 6, 6)."""
    c, o = _parts(x)
    j = np.zeros(x.shape[:-1] + (6, 6), dtype=x.dtype)
    # d/dc [-3 c x Ic] = -3 ([c x] I - [Ic x]);  d/do [o x (Io + eps)] = [o x] I - [(Io + eps) x]
    j[..., 0:3, 0:3] = -3.0 * (_cross_jac(c) * moments - _cross_jac(moments * c))
    j[..., 0:3, 3:6] = _cross_jac(o) * moments - _cross_jac(moments * o + eps)
    j[..., 3, 0:3] = 2.0 * c
    j[..., 4, 3:6] = 2.0 * o
    j[..., 5, 0:3] = o
    j[..., 5, 3:6] = c
    return j


def _track(moments, eps, max_dt=MAX_DT):
    """Track the 64 total-degree paths from t = 0 to 1 together; returns (endpoints, reached t = 1, t)."""
    starts = np.array(np.meshgrid(*[[1.0, -1.0]] * 6, indexing="ij")).reshape(6, -1).T.astype(complex)
    p = starts.shape[0]
    x = starts.copy()
    t = np.zeros(p)
    dt = np.full(p, 0.5 * max_dt)
    active = np.ones(p, dtype=bool)
    done = np.zeros(p, dtype=bool)

    diag = np.arange(6)

    def h_and_jac(xx, tt):
        g = xx * xx - 1.0
        f = equations(xx, moments, eps)
        jg = np.zeros(xx.shape + (6,), dtype=xx.dtype)
        jg[:, diag, diag] = 2.0 * xx
        jf = jacobian(xx, moments, eps)
        tt = tt[:, None]
        h = (1.0 - tt) * _GAMMA * g + tt * f
        return h, (1.0 - tt[..., None]) * _GAMMA * jg + tt[..., None] * jf, f - _GAMMA * g

    for _ in range(MAX_PATH_STEPS):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        xi, ti, dti = x[idx], t[idx], np.minimum(dt[idx], 1.0 - t[idx])
        # predictor: RK2 (midpoint) on dx/dt = -H_x^-1 H_t
        _, jx, ht = h_and_jac(xi, ti)
        k1 = -_solve(jx, ht)
        _, jx2, ht2 = h_and_jac(xi + 0.5 * dti[:, None] * k1, ti + 0.5 * dti)
        k2 = -_solve(jx2, ht2)
        xn, tn = xi + dti[:, None] * k2, ti + dti
        ok = np.ones(idx.size, dtype=bool)
        for _k in range(3):  # corrector: Newton at fixed t
            hv, jv, _ = h_and_jac(xn, tn)
            step = _solve(jv, hv)
            xn = xn - step
            small = np.linalg.norm(step, axis=-1) <= 1e-9 * (1.0 + np.linalg.norm(xn, axis=-1))
            ok = small if _k == 2 else ok
            if np.all(small):
                ok = small
                break
        rel = np.linalg.norm(xn - xi - dti[:, None] * k2, axis=-1) / (1.0 + np.linalg.norm(xi, axis=-1))
        ok &= rel < 0.05
        ok &= np.all(np.isfinite(xn), axis=-1)
        acc = idx[ok]
        x[acc], t[acc] = xn[ok], tn[ok]
        dt[acc] = np.minimum(dt[acc] * 1.6, max_dt)
        dt[idx[~ok]] *= 0.5
        finished = acc[t[acc] >= 1.0]
        done[finished] = True
        active[finished] = False
        lost = (np.linalg.norm(x, axis=-1) > DIVERGED) | (dt < 1e-12)
        active &= ~lost
    return x, done, t


def residual(x: NDArray[Any], moments: FloatArray, eps: FloatArray) -> float:
    """max |F_i| relative to the terms' size: torques over 1 + |eps|, constraints as they are (x real or complex)."""
    f = np.abs(equations(x, moments, eps))
    return float(max(np.max(f[..., 0:3]) / (1.0 + np.linalg.norm(eps)), np.max(f[..., 3:6])))


def smallest_singular_value(x: NDArray[Any], moments: FloatArray, eps: FloatArray) -> float:
    """sigma_min of dF/dx at x (dimensionless): 0 exactly at a bifurcation."""
    return float(np.linalg.svd(jacobian(x, moments, eps), compute_uv=False)[-1])


def condition(x: NDArray[Any], moments: FloatArray, eps: FloatArray) -> float:
    """1 / sigma_min of dF/dx at x (inf where it is singular): the conditioning of the root.

    x and the equations are O(1) (unit vectors, scaled moments), so this is the condition number
    without the factor ||dF/dx|| ~ 1 + |eps|, which grows with the wheel and says nothing about a
    bifurcation (the torque rows carry |eps|, the constraint rows 1)."""
    s = smallest_singular_value(x, moments, eps)
    return 1.0 / s if s > 0.0 else float("inf")


def _newton(x, moments, eps, iterations=NEWTON_ITERATIONS):
    """Newton on F from x (real or complex), to the round-off floor: (the iterate of least residual, that
    residual, the size of the last step). Linear convergence at a multiple root starts by raising the
    residual (it is of order error^mu there), so the iteration never stops on a rising residual."""
    best, best_r, last = x, residual(x, moments, eps), np.inf
    for _ in range(iterations):
        try:
            step = np.linalg.solve(jacobian(x, moments, eps), equations(x, moments, eps))
        except np.linalg.LinAlgError:
            break
        x = x - step
        last = float(np.max(np.abs(step)))
        if not np.all(np.isfinite(x)) or last > DIVERGED:
            break
        r = residual(x, moments, eps)
        if r <= best_r:
            best, best_r = x, r
        if last <= 1e-15:
            break
    return best, best_r, last


@dataclass(frozen=True)
class Roots:
    """What solve_equilibria found (scaled units).

    real : (k, 6)  The real solutions x = (c, o), sorted. kappas : (k,)  Their Jacobian condition numbers.
    by_symmetry : (k,) bool  Found only as the image of another under the symmetries.
    complex_count : int  Distinct non-real solutions (closed under the symmetries and conjugation).
    finite_paths : int  Paths that did not go to infinity (the solutions' count with multiplicity).
    complete : bool  Every finite path is accounted for by a distinct solution (module docstring).
    """

    real: FloatArray
    kappas: FloatArray
    by_symmetry: NDArray[np.bool_]
    complex_count: int
    finite_paths: int
    complete: bool


def _roots(moments, eps, max_dt):
    ends, done, t = _track(moments, eps, max_dt)
    size = np.linalg.norm(ends, axis=-1)
    finite = (size <= DIVERGED) & (done | (size <= FAR))
    real, cplx = SolutionSet(), SolutionSet()
    unresolved = 0
    for z0 in ends[finite]:
        z, r, last = _newton(z0, moments, eps)
        size = max(1.0, float(np.linalg.norm(z)))  # complex solutions can be large: F is quadratic in x
        if r > RESIDUAL_RTOL * size**2 or last > SAME_TOL * size:
            unresolved += 1  # an endpoint that does not refine: its path is counted, its solution unknown
            continue
        kz = condition(z, moments, eps)
        if np.max(np.abs(z.imag)) > REAL_TOL + ACCURACY * min(kz, KAPPA_CAP):
            cplx.add(z, kz)
            continue
        xr, rr, last = _newton(z.real.copy(), moments, eps)
        if rr <= RESIDUAL_RTOL and last <= SAME_TOL:
            real.add(xr, condition(xr, moments, eps))
        else:
            unresolved += 1
    real.close(eps)
    cplx.close(eps, conjugate=True)
    return real, cplx, int(np.count_nonzero(finite)), _accounted(real, cplx, unresolved)


def _accounted(real, cplx, unresolved):
    """Completeness by counting paths (module docstring): the paths not attributed one to one, those
    that ended at a solution another path had reached, or whose endpoint did not refine, number at
    most the solutions that no path reached (found by symmetry or conjugation), so every path is
    accounted for by a distinct solution. A solution reached twice counts against completeness even if
    it is singular: a multiple root and two unresolved nearby roots look the same."""
    hits = real.hits + cplx.hits
    deficit = unresolved + sum(max(0, h - 1) for h in hits)
    return sum(h == 0 for h in hits) >= deficit


def solve_equilibria(moments: Vector, eps: Vector) -> Roots:
    """All real solutions x = (c, o) of F = 0 found by the total-degree homotopy, deduplicated, and the count.

    Parameters
    ----------
    moments : (3,)  Principal moments scaled by their maximum (dimensionless).
    eps : (3,)  h / (n max I) (dimensionless).

    Returns
    -------
    Roots. When the count does not close and no root is ill-conditioned (which would explain it: a
    multiple root ends several paths), all paths are tracked again with steps 4x smaller, up to
    RETRIES times (a path may have jumped onto another).
    """
    m = np.asarray(moments, dtype=float)
    e = np.asarray(eps, dtype=float)
    max_dt = MAX_DT
    for _attempt in range(RETRIES + 1):
        real, cplx, b, complete = _roots(m, e, max_dt)
        if complete or any(k > SINGULAR_CONDITION for k in real.kappas + cplx.kappas):
            break
        max_dt /= 4.0
    out = np.array(real.points).reshape(-1, 6)
    order = np.lexsort(np.round(out, 9).T[::-1])
    return Roots(out[order], np.array(real.kappas)[order], np.array(real.by_symmetry, dtype=bool)[order],
                 len(cplx), b, complete)


@dataclass(frozen=True)
class Equilibrium:
    """One relative equilibrium attitude of the gyrostat.

    dcm_body_from_lvlh : (3, 3)  A_B/LVLH; columns c (radial), b = o x c, o (orbit normal) in body axes.
    quaternion : (4,)  Scalar-first quaternion of A_B/LVLH (core.attitude.frames), q0 >= 0.
    alpha_123_rad : (3,)  1-2-3 angles of A_B/LVLH (rad); alpha_z = 0 at the singularity.
    residual : float  :func:`residual`, max |F_i| relative to the size of the terms.
    singular : bool  condition > SINGULAR_CONDITION: near a bifurcation (equilibria about to merge or to
        be born nearby: see SINGULAR_CONDITION).
    condition : float  1 / sigma_min of dF/dx (scaled equations, dimensionless; inf where singular).
    system : core.linear.state_space.StateSpace  The linearisation in [phi, phi'] (+ damper), phi the small body
        rotation away from the equilibrium (equal to the 1-2-3 angles at the nominal attitude): A (6 x 6, or
        9 x 9 with a sphere), a body torque in (N m), the three angles phi out (rad); state_matrix is its A.
    eigenvalues : sorted (rad/s); modes : list of core.gyrostat.model.DampedMode
    verdict : 'stable' | 'neutral' | 'unstable'  (core.gyrostat.model.verdict_from_eigenvalues): linear stability.
    potential_hessian : (3, 3)  Hessian of the amended potential (N m), core.gyrostat.amended_potential.
    stability_kind : 'potential_minimum' | 'gyroscopic' | 'neutral' | 'unstable'
        (core.gyrostat.amended_potential.stability_kind): 'potential_minimum' is Lyapunov stable by energy;
        'gyroscopic' is linearly stable only (no dissipation, linear model).
    by_symmetry : bool  Found as the image of another equilibrium under the symmetries of the equations
        (core.gyrostat.equilibria_symmetry), not at the end of a homotopy path.
    """

    dcm_body_from_lvlh: np.ndarray
    quaternion: np.ndarray
    alpha_123_rad: np.ndarray
    residual: float
    singular: bool
    system: StateSpace
    eigenvalues: np.ndarray
    modes: list[DampedMode]
    verdict: str
    condition: float
    potential_hessian: np.ndarray
    stability_kind: str
    by_symmetry: bool

    @property
    def state_matrix(self) -> np.ndarray:
        """A of the linearisation (1/s and 1/s^2 blocks)."""
        return self.system.A


@dataclass(frozen=True)
class Equilibria:
    """All equilibria found, with how they were found.

    equilibria : tuple of Equilibrium, stable first, then neutral, then unstable.
    paths_tracked : int  64 (Bezout bound of the polynomial system).
    paths_converged : int  Paths that did not go to infinity: they reached t = 1, or stopped just before it
        at a finite point (a multiple root). The number of solutions in C^6 with multiplicity.
    complete : bool  Every path that stays finite is accounted for by a distinct solution (real, closed under
        the symmetries, or complex), so none is missing (module docstring). False near a bifurcation, where a
        multiple root ends several paths or nearly equal roots are not resolved: a solution may then be
        missing or stand for several (those are flagged singular).
    complex_solutions : int  Distinct non-real solutions found (not attitudes; they enter the count).
    found_by_symmetry : int  Equilibria found only as images under the symmetries.
    method : str
    """

    moments_kg_m2: np.ndarray
    mean_motion_rad_s: float
    wheel_momentum_n_m_s: np.ndarray
    equilibria: tuple[Equilibrium, ...]
    paths_tracked: int
    paths_converged: int
    complete: bool
    complex_solutions: int
    found_by_symmetry: int
    method: str


METHOD = ("total-degree homotopy continuation of the 6 quadratic equilibrium equations in (c, o): 64 = 2^6 "
          "paths (Bezout), endpoints refined by Newton, the set closed under the equations' symmetries (the sign "
          "of the radial axis, the turns by pi that keep the wheel), complete when every path that stays finite is "
          "accounted for by a distinct solution")


def linear_state_matrix_at(moments: Vector, n_rad_s: float, wheel: Vector, dcm_body_from_lvlh: FloatArray,
                           damper: Damper = None) -> FloatArray:
    """Linearisation about an equilibrium A* (first order in phi, A = (E - [phi x]) A*).

    With o*, c* the orbit normal and radial direction in body axes, omega* = n o*,
    delta omega = phi' + n [o* x] phi, delta c = [c* x] phi:
        I (phi'' + n [o* x] phi') = -G delta omega + 3 n^2 ([c* x] I [c* x] - [(I c*) x][c* x]) phi
    with G = [omega* x] I - [(I omega* + h) x] (the linearised omega x (I omega + h)).
    At the nominal attitude with h = (0, 0, hz) this is core.gyrostat.model.gyrostat_state_matrix.
    """
    i = np.asarray(moments, dtype=float)
    n = float(n_rad_s)
    a = np.asarray(dcm_body_from_lvlh, dtype=float)
    c, o = a[:, 0], a[:, 2]
    im, inv = np.diag(i), np.diag(1.0 / i)
    w = n * o
    g = cross_matrix(w) @ im - cross_matrix(i * w + np.asarray(wheel, dtype=float))
    s = cross_matrix(c) @ im @ cross_matrix(c) - cross_matrix(i * c) @ cross_matrix(c)
    on = n * cross_matrix(o)
    m = np.zeros((6, 6))
    m[0:3, 3:6] = np.eye(3)
    m[3:6, 0:3] = inv @ (-g @ on + 3.0 * n * n * s)
    m[3:6, 3:6] = -on - inv @ g
    return with_damper(m, i, n, o, damper)


def _equilibrium(x, moments, n, wheel, damper, names, scaled, eps, kappa, by_symmetry):
    c, o = x[0:3], x[3:6]
    a = np.column_stack([c, np.cross(o, c), o])
    m = linear_state_matrix_at(moments, n, wheel, a, damper)
    eig, modes = damped_modes(m, n, names)
    verdict = verdict_from_eigenvalues(eig, n, EIGEN_TOL)
    hessian = potential_hessian(moments, n, wheel, a)
    return Equilibrium(
        dcm_body_from_lvlh=a, quaternion=quaternion_from_dcm(a), alpha_123_rad=euler_123_from_dcm(a),
        residual=residual(x, scaled, eps), singular=bool(kappa > SINGULAR_CONDITION),
        system=attitude_system(m, moments, names),
        eigenvalues=eig, modes=modes, verdict=verdict,
        condition=float(kappa), potential_hessian=hessian,
        stability_kind=stability_kind(verdict, hessian, n, float(np.max(moments))), by_symmetry=bool(by_symmetry),
    )


def equilibria(moments: Vector, n_rad_s: float, wheel_momentum_n_m_s: Vector | None = None,
               damper: Damper = None) -> Equilibria:
    """Every relative equilibrium in LVLH of a body with a wheel (any vector), see the module docstring.

    Parameters
    ----------
    moments : (3,)  Principal moments Ix, Iy, Iz (kg m^2).
    n_rad_s : float  Mean motion (rad/s).
    wheel_momentum_n_m_s : (3,) or None  Wheel momentum in body axes (N m s).
    damper : core.gyrostat.model damper or None  Changes the verdicts, not the equilibria.

    Returns
    -------
    Equilibria
    """
    m = check_triaxial(principal_moments(moments))
    n = positive_float(n_rad_s, "n_rad_s", OrbitNotPhysicalError)
    h = check_wheel(wheel_momentum_n_m_s)
    damper = check_damper(damper)
    scale = float(np.max(m))
    scaled, eps = m / scale, h / (n * scale)
    if np.linalg.norm(eps) > MAX_WHEEL_PARAMETER:
        raise InputError(
            f"the wheel is too large for the equilibrium search: expected |h| / (n max I) <= {MAX_WHEEL_PARAMETER:g}, "
            f"found {np.linalg.norm(eps):.3g} (|h| = {np.linalg.norm(h):.6g} N m s, n max I = {n * scale:.6g} N m s); "
            "the equilibria are then the orbit normal along +-h with the radial axis on the principal axes of the "
            "inertia projected on the plane normal to h"
        )
    roots = solve_equilibria(scaled, eps)
    names = state_names(damper)
    found = [_equilibrium(x, m, n, h, damper, names, scaled, eps, k, s)
             for x, k, s in zip(roots.real, roots.kappas, roots.by_symmetry, strict=True)]
    order = {"stable": 0, "neutral": 1, "unstable": 2}
    found.sort(key=lambda e: order[e.verdict])
    return Equilibria(m, n, h, tuple(found), 64, roots.finite_paths, roots.complete, roots.complex_count,
                      int(np.count_nonzero(roots.by_symmetry)), METHOD)
