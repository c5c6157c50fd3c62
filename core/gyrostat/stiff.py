"""Eigenvalues of the gyrostat with a stiff damper: the damper's fast states and the librations apart.

A damper much faster than the librations (c / Jd and c / I, or D / I, far above the librations'
rates) makes the state matrix A of core.gyrostat.linear stiff: its entries span c / Jd ~ 1e11 1/s
and n^2 ~ 1e-6 1/s^2. Any eig of the whole matrix has a backward error of about eps ||A||, so the
slow eigenvalues come out with an absolute error of that size. The slow modes' decay, though, goes
as 1 / c (the sphere locks to the body and slips ever less; a stiff rate damper pins the rate, and
the attitude creeps back at K / D): at c = 1e6 N m s their decay rate is below eps ||A|| and its
sign is rounding. This module computes those eigenvalues from pieces that hold no such cancellation.

1. Split the states into fast F (the sphere's s; the rates of the axes whose D / I is stiff) and
   slow S (the rest) within each uncoupled block (core.gyrostat.linear.block_states).
2. Fast eigenvalues: the |F| largest of eig(A_block); they are of size ||A|| and eig finds them to
   rounding relative to themselves.
3. Slow eigenvalues: the nonlinear eigenproblem of the slow states with the fast ones eliminated,
       [A_SS + A_SF (lambda - A_FF)^-1 A_FS] x_S = lambda x_S,
   solved by fixed-point iteration from lambda = 0 (the Schur complement: the locked body, or the
   body pinned to LVLH). (lambda - A_FF)^-1 changes by |lambda| / |A_FF| < 1 / STIFF_RATIO across the
   slow spectrum, so each step gains four digits or more. The matrix of the slow states has entries of
   the librations' size only: the frequencies come out to rounding. Their real parts still do not (the
   1 / c terms are below rounding of that matrix), hence:
4. Real parts from the energy balance. With P the Hessian of the Jacobi integral at the nominal
   attitude and Q the damper's dissipation form (dJ/dt = -x^T Q x: c |s|^2, or w_r^T D w_r),
       P A + A^T P = -2 Q   (exactly, for the linear model),
   so every eigenpair A x = lambda x has
       Re lambda = -(x^H Q x) / (x^H P x).
   The fast part of a slow eigenvector, x_F = (lambda - A_FF)^-1 A_FS x_S, is a product without
   cancellation, known to rounding relative to itself, so the quotient is too: the real parts come out
   with a relative accuracy (:func:`energy_quotient`) instead of an absolute one.

The relative accuracy of each real part is estimated by first-order propagation of the rounding in
the slow eigenvector (eps ||M|| / gap, gap the distance to the nearest other slow eigenvalue), in
x_F, and in the two quadratic forms (whose magnitudes |x|^T |P| |x| against |x^H P x| measure any
cancellation: none in the Lagrange region, where P is definite). A mode whose real part is not zero
exactly (a mode the damper does not reach) and whose relative accuracy is not better than
1 / ACCURACY_MARGIN cannot be given a sign: that design is refused (StiffDamperError) with the figures.
"""

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from core.gyrostat.inputs import DamperError, RateDamper, SphericalDamper

STIFF_RATIO = 1e4
"""The damper is stiff, and this module's path is taken, when its fastest rate (c / Jd + c / min I, or
max D / I, in 1/s) exceeds STIFF_RATIO times the librations' scale (the largest |lambda| of the undamped
model, at least n). Below it numpy's eig of the whole state matrix gives the slowest decay rate to better
than 1e-6 relative (tests/core/gyrostat/test_gyrostat_stiff.py measures it against an exact reference), and its
answers are kept as they are; above it the split gains ever more (at c = 1e12 N m s on a 100 kg m^2
body eig has no correct digit left)."""
ACCURACY_MARGIN = 4.0
"""A real part counts as known when its estimated error is below 1 / ACCURACY_MARGIN of its size."""
EPS = float(np.finfo(float).eps)
TINY = float(np.finfo(float).tiny)
MAX_ITERATIONS = 30
"""Fixed-point steps of the slow eigenproblem; each gains log10(STIFF_RATIO) = 4 digits or more."""
METHOD = ("slow-fast split: fast eigenvalues from eig of the state matrix, slow ones from the slow states' "
          "eigenproblem with the fast states eliminated, real parts from the energy balance "
          "Re lambda = -x^H Q x / x^H P x")


class StiffDamperError(DamperError):
    """A stiff damper whose slowest mode's decay rate cannot be told from zero with the accuracy at hand."""


@dataclass(frozen=True)
class StiffEigenpair:
    """One eigenvalue of the split computation.

    eigenvalue : complex (rad/s); vector : (m,) complex, in the block's global state order (zeros elsewhere).
    relative_accuracy : float  Estimated relative error of -Re lambda (0 when Re lambda is exactly 0:
        the damper does not reach the mode).
    fast : bool  One of the damper's fast eigenvalues.
    """

    eigenvalue: complex
    vector: np.ndarray
    relative_accuracy: float
    fast: bool


def energy_forms(moments: npt.ArrayLike, n_rad_s: float, hz_n_m_s: float,
                 damper: object) -> tuple[np.ndarray, np.ndarray]:
    """(P, Q): the Hessian of the Jacobi integral and the damper's dissipation form, in the linear states.

    From tests.reference.gyrostat.jacobi_integral to second order about the nominal attitude (c ~ (1, -az, ay),
    o ~ (-ay, ax, 1) to first order, |c| = |o| = 1):
        J2 = 1/2 sum_i K_i a_i^2 + 1/2 a'^T I a' [+ 1/2 Jd |a' + s|^2]
        K = (n^2 (Iz - Iy) + n hz, 4 n^2 (Iz - Ix) + n hz, 3 n^2 (Iy - Ix))   (N m / rad)
    (the diagonal stiffness of core.gyrostat.linear.gyrostat_state_matrix times I), and
        dJ/dt = -c |s|^2 (sphere) or -a'^T D a' (rate damper) = -x^T Q x.
    P (kg m^2 / s^2 and kg m^2 blocks) and Q (N m s) are symmetric; P A + A^T P = -2 Q holds to rounding.
    """
    ix, iy, iz = (float(v) for v in np.asarray(moments, dtype=float))
    n, hz = float(n_rad_s), float(hz_n_m_s)
    size = 9 if isinstance(damper, SphericalDamper) else 6
    p = np.zeros((size, size))
    q = np.zeros((size, size))
    p[0, 0] = n * n * (iz - iy) + n * hz
    p[1, 1] = 4.0 * n * n * (iz - ix) + n * hz
    p[2, 2] = 3.0 * n * n * (iy - ix)
    p[3:6, 3:6] = np.diag([ix, iy, iz])
    if isinstance(damper, SphericalDamper):
        jd = damper.inertia_kg_m2
        for i in range(3):
            p[3 + i, 3 + i] += jd
            p[3 + i, 6 + i] = p[6 + i, 3 + i] = p[6 + i, 6 + i] = jd
            q[6 + i, 6 + i] = damper.coefficient_n_m_s
    elif isinstance(damper, RateDamper):
        q[3:6, 3:6] = np.diag(damper.coefficients_n_m_s)
    return p, q


def libration_scale(a6: np.ndarray, n_rad_s: float) -> float:
    """The librations' rate scale (1/s): the largest |lambda| of the undamped 6x6 model, at least n."""
    return max(float(n_rad_s), float(np.max(np.abs(np.linalg.eigvals(a6)))))


def damper_rates(moments: npt.ArrayLike, damper: object) -> np.ndarray:
    """The damper's own rate per fast-state candidate (1/s): c / Jd + c / I_i for s_i, D_i / I_i for a_i'."""
    i = np.asarray(moments, dtype=float)
    if isinstance(damper, SphericalDamper):
        c = damper.coefficient_n_m_s
        return c / damper.inertia_kg_m2 + c / i
    if isinstance(damper, RateDamper):
        return np.asarray(damper.coefficients_n_m_s, dtype=float) / i
    return np.zeros(3)


def fast_states(moments: npt.ArrayLike, damper: object, scale_1_s: float) -> tuple[list[int], float]:
    """(fast state indices, stiffness ratio): the states whose damper rate exceeds STIFF_RATIO * scale.

    The stiffness ratio is the fastest damper rate over the librations' scale (dimensionless).
    """
    rates = damper_rates(moments, damper)
    ratio = float(np.max(rates)) / scale_1_s
    first = 6 if isinstance(damper, SphericalDamper) else 3
    fast = [first + i for i in range(3) if rates[i] > STIFF_RATIO * scale_1_s]
    return fast, ratio


def _slow_matrix(a_ss: np.ndarray, a_sf: np.ndarray, a_fs: np.ndarray, a_ff: np.ndarray,
                 lam: complex) -> tuple[np.ndarray, np.ndarray]:
    """(M(lambda), R(lambda)) with R = (lambda - A_FF)^-1 A_FS and M = A_SS + A_SF R; real for real lambda."""
    shift = lam.real if lam.imag == 0.0 else lam
    r = np.linalg.solve(shift * np.eye(a_ff.shape[0]) - a_ff, a_fs)
    return a_ss + a_sf @ r, r


def energy_quotient(x: np.ndarray, dx: np.ndarray, p: np.ndarray, q: np.ndarray) -> tuple[float, float, float]:
    """(-x^H Q x / x^H P x, its relative accuracy, x^H Q x) for a vector x with componentwise error bound dx.

    Each form's error: 2 |x|^T |F| dx (the vector's) + 4 eps |x|^T |F| |x| (the sums'), over its value.
    """
    ax = np.abs(x)
    num = float(np.real(np.conj(x) @ q @ x))
    den = float(np.real(np.conj(x) @ p @ x))
    dnum = 2.0 * ax @ np.abs(q) @ dx + 4.0 * EPS * ax @ np.abs(q) @ ax
    dden = 2.0 * ax @ np.abs(p) @ dx + 4.0 * EPS * ax @ np.abs(p) @ ax
    if num == 0.0:
        return 0.0, 0.0, 0.0
    if den == 0.0:
        return float("nan"), float("inf"), num
    return -num / den, float(dnum / abs(num) + dden / abs(den)), num


def _slow_pairs(a: np.ndarray, p: np.ndarray, q: np.ndarray, slow: list[int], fast: list[int],
                size: int, block: list[int]) -> list[StiffEigenpair]:
    """The slow eigenpairs of one block (local indices slow / fast into a; global ones through block)."""
    a_ss, a_sf = a[np.ix_(slow, slow)], a[np.ix_(slow, fast)]
    a_fs, a_ff = a[np.ix_(fast, slow)], a[np.ix_(fast, fast)]
    m0, _ = _slow_matrix(a_ss, a_sf, a_fs, a_ff, 0j)
    out = []
    for mu in np.linalg.eigvals(m0).tolist():
        mu = complex(mu)
        if mu.imag < 0.0:
            continue  # the conjugate of one built below
        lam = mu
        for _ in range(MAX_ITERATIONS):
            m, r = _slow_matrix(a_ss, a_sf, a_fs, a_ff, lam)
            w, v = np.linalg.eig(m)
            j = int(np.argmin(np.abs(w - lam)))
            new = complex(w[j])
            if lam.imag == 0.0:
                new = complex(new.real, 0.0)
            done = abs(new - lam) <= 4.0 * EPS * abs(new)
            lam = new
            if done:
                break
        m, r = _slow_matrix(a_ss, a_sf, a_fs, a_ff, lam)
        w, v = np.linalg.eig(m)
        j = int(np.argmin(np.abs(w - lam)))
        xs = v[:, j] / np.linalg.norm(v[:, j])
        xf = r @ xs
        others = np.delete(w, j)
        gap = float(np.min(np.abs(others - w[j]))) if others.size else float("inf")
        step = abs(complex(w[j]) - lam)  # the iteration's last change
        # eig(M)'s error: eps ||M|| times the eigenvalue's condition |y| |x| / |y^H x| (y a row of V^-1),
        # and eps ||M|| / gap for the eigenvector
        norm_m = float(np.linalg.norm(m))
        try:
            cond = float(np.linalg.norm(np.linalg.inv(v)[j]) * np.linalg.norm(v[:, j]))
        except np.linalg.LinAlgError:
            cond = float("inf")
        eig_err = 4.0 * EPS * norm_m * cond + step
        vec_err = 4.0 * EPS * (norm_m / gap if gap > 0.0 else np.inf) + step / max(gap, abs(lam), TINY)
        dxs = np.full(len(slow), vec_err + EPS)
        dxf = np.abs(r) @ dxs + 4.0 * EPS * (np.abs(r) @ np.abs(xs))
        x = np.zeros(len(block), dtype=complex)
        dx = np.zeros(len(block))
        x[slow], x[fast], dx[slow], dx[fast] = xs, xf, dxs, dxf
        re, rel, _ = energy_quotient(x, dx, p, q)
        # the energy balance gives a real part to a relative accuracy, the slow matrix's eig to an absolute one:
        # near the imaginary axis (the damped librations) the first wins, far from it (a divergence, whose energy
        # x^H P x cancels, or a stiff rate damper's creep) the second
        if not (rel * abs(re) <= eig_err) and lam.real != 0.0:
            re, rel = lam.real, eig_err / abs(lam.real)
        lam = complex(re, lam.imag)
        vec = np.zeros(size, dtype=complex)
        vec[block] = x
        out.append(StiffEigenpair(lam, vec, rel, False))
        if lam.imag != 0.0:
            out.append(StiffEigenpair(lam.conjugate(), vec.conj(), rel, False))
    return out


def stiff_eigenpairs(a: np.ndarray, p: np.ndarray, q: np.ndarray, fast: Sequence[int],
                     blocks: Sequence[Sequence[int]], eigen_tol_1_s: float) -> list[StiffEigenpair]:
    """Every eigenpair of A, block by block (the blocks uncouple A, P and Q), as the module docstring says.

    A block without fast states is eig's, its roots within eigen_tol_1_s of an axis put on it (as
    core.gyrostat.linear.modes_from_eigenpairs does), relative accuracy eps ||A_block|| / |Re lambda|.
    """
    size = a.shape[0]
    pairs: list[StiffEigenpair] = []
    for block in blocks:
        block = list(block)
        ab = a[np.ix_(block, block)]
        w, v = np.linalg.eig(ab)
        f_local = [k for k, i in enumerate(block) if i in fast]
        s_local = [k for k, i in enumerate(block) if i not in fast]
        order = np.argsort(-np.abs(w), kind="stable")
        keep = order[:len(f_local)] if f_local else order
        scale = float(np.linalg.norm(ab))
        for k in keep.tolist():
            lam = complex(w[k])
            re, im = lam.real, lam.imag
            if not f_local:  # an unstiff block: eig's roots, on an axis within the tolerance
                re = 0.0 if abs(re) <= eigen_tol_1_s else re
                im = 0.0 if abs(im) <= eigen_tol_1_s else im
            vec = np.zeros(size, dtype=complex)
            vec[block] = v[:, k]
            rel = 0.0 if re == 0.0 else EPS * scale / abs(re)
            pairs.append(StiffEigenpair(complex(re, im), vec, rel, bool(f_local)))
        if f_local:
            pb, qb = p[np.ix_(block, block)], q[np.ix_(block, block)]
            pairs += _slow_pairs(ab, pb, qb, s_local, f_local, size, block)
    return pairs


def check_answerable(pairs: Sequence[StiffEigenpair], ratio: float) -> float:
    """The relative accuracy of the slowest decay rate; StiffDamperError if some real part has no known sign."""
    for pr in pairs:
        re = pr.eigenvalue.real
        if re != 0.0 and not pr.relative_accuracy * ACCURACY_MARGIN < 1.0:
            raise StiffDamperError(
                f"the damper is {ratio:.3g} times faster than the librations and the decay rate {-re:.3g} 1/s of a "
                f"mode at {abs(pr.eigenvalue.imag):.6g} rad/s is known only to a relative accuracy of "
                f"{pr.relative_accuracy:.3g} (expected better than {1.0 / ACCURACY_MARGIN:g}): its sign, and the "
                "stability verdict, cannot be told; the energy of that mode nearly cancels (a design stabilised "
                "by gyroscopic coupling, or on a stability boundary)")
    slowest = min(pairs, key=lambda pr: -pr.eigenvalue.real)
    return slowest.relative_accuracy
