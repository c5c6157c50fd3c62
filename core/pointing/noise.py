"""Torque noise through the linear model: stationary covariance of the angles and of each error index.

The plant is x' = A x + B u, e = C x (core.pointing.budget's LinearPlant, or any object with
``a, b, c`` or ``state_matrix, input_matrix, output_matrix``). The torque u is

* white: one-sided PSD S (N^2 m^2 / Hz), i.e. continuous white noise of intensity Q = S / 2
  (E[u(t) u(s)^T] = Q delta(t - s)); the state is x itself;
* first-order (Markov) with corner frequency fc: u' = -wc u + wc w, wc = 2 pi fc, w white of PSD S,
  so u has the PSD S / (1 + (f / fc)^2); the state is augmented to [x, u].

The steady covariance P solves the Lyapunov equation A P + P A^T + G Q G^T = 0 (G the noise input),
on the part of the state space the noise reaches: modes on the imaginary axis that the noise does not
drive are split off first (an ordered real Schur form, stable block first). A marginal or diverging mode
the noise drives has no stationary variance: :class:`NoiseModel` then says ``bounded = False`` and names
it.

Windowed indices come from the autocovariance R(tau) = E[x(t + tau) x(t)^T] = e^{A tau} P (tau >= 0),
integrated exactly with matrix exponentials (Van Loan): with G2(tau) = int_0^tau (tau - s) R(s) ds for
tau >= 0 and G2(-tau) = G2(tau)^T, the window mean m of length dt has

  Cov(m(t + D), m(t)) = [G2(D + dt) + G2(D - dt) - 2 G2(D)] / dt^2,   Cov(x, m) = [K P + P K^T] / dt,

K = int_0^{dt/2} e^{A s} ds. These equal the spectral integrals int_0^inf |H(i w)|^2 S_e(f) df of the
index's gain H (core.pointing.indices), which :func:`spectral_covariance` evaluates numerically as a check.
"""

import math
from typing import Any

import numpy as np
import scipy.linalg as sla
from scipy.integrate import quad_vec

from core._records import frozen_dataclass
from core.pointing.indices import IndexSpec, gain

MARGINAL_RTOL = 1e-9
"""A mode is marginal (no stationary variance when driven) when Re(lambda) >= -MARGINAL_RTOL * scale, scale
the plant's mean motion n (rad/s) or, without one, its largest |lambda|: the steady budget's resonance test."""
DRIVEN_RTOL = 1e-9
"""The noise drives the marginal part when |Z2^T G L| > DRIVEN_RTOL |G L| (L = Q^(1/2)): rounding is ~1e-16."""


def plant_matrices(plant: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C) of a plant given as a tuple, a core.linear.state_space.StateSpace (A, B, C), an object with a, b,
    c, or one with state_matrix, input_matrix, output_matrix (core.pointing.budget.LinearPlant)."""
    if isinstance(plant, tuple | list) and len(plant) == 3:
        a, b, c = plant
    elif all(hasattr(plant, k) for k in ("A", "B", "C")):
        a, b, c = plant.A, plant.B, plant.C
    elif all(hasattr(plant, k) for k in ("a", "b", "c")):
        a, b, c = plant.a, plant.b, plant.c
    else:
        a, b, c = plant.state_matrix, plant.input_matrix, plant.output_matrix
    return np.asarray(a, dtype=float), np.asarray(b, dtype=float), np.asarray(c, dtype=float)


def mode_name(plant: Any, eigenvalue: complex) -> str:
    """The plant's name for the mode nearest to an eigenvalue (LinearPlant.modes), else the eigenvalue itself."""
    best, dist = None, math.inf
    for name, lam, *_ in getattr(plant, "modes", ()) or ():
        lam = np.atleast_1d(np.asarray(lam, dtype=complex))
        if lam.size:
            d = float(np.min(np.abs(lam - eigenvalue)))
            if d < dist:
                best, dist = str(name), d
    if best is not None and dist <= 1e-6 * max(abs(eigenvalue), 1e-300) + 1e-12:
        return best
    return f"the mode at lambda = {eigenvalue.real:.6g}{eigenvalue.imag:+.6g}i rad/s"


@frozen_dataclass
class NoiseModel:
    """The noise's reachable, stable part: z' = a z + g w, e = c z, stationary covariance (rad^2 for e).

    bounded : False when the noise drives a marginal or diverging mode (then mode and reason say which and
        the arrays are empty).
    a : (m, m)  Stable block (1/s).  c : (3, m)  Angles from z.  covariance : (m, m)  P of z.
    integrals : the block's window integrals (its eigen-decomposition, computed once for every index).
    """

    bounded: bool
    mode: str | None
    reason: str | None
    a: np.ndarray
    c: np.ndarray
    covariance: np.ndarray
    integrals: Any = None


def augmented_system(plant: Any, psd_n2_m2_per_hz: np.ndarray, corner_frequency_hz: float | None
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A, G, C, Q) of the plant driven by the noise: x' = A x + G w, e = C x, w of intensity Q = S / 2."""
    a, b, c = plant_matrices(plant)
    q = 0.5 * np.asarray(psd_n2_m2_per_hz, dtype=float)
    if corner_frequency_hz is None:
        return a, b, c, q
    wc = 2.0 * math.pi * float(corner_frequency_hz)
    m = a.shape[0]
    aa = np.zeros((m + 3, m + 3))
    aa[:m, :m] = a
    aa[:m, m:] = b
    aa[m:, m:] = -wc * np.eye(3)
    g = np.zeros((m + 3, 3))
    g[m:, :] = wc * np.eye(3)
    return aa, g, np.hstack([c, np.zeros((3, 3))]), q


def _psd_root(q):
    w, v = np.linalg.eigh(0.5 * (q + q.T))
    return v * np.sqrt(np.clip(w, 0.0, None))


def noise_model(plant: Any, psd_n2_m2_per_hz: np.ndarray, corner_frequency_hz: float | None = None) -> NoiseModel:
    """The stationary response of the plant to torque noise (see the module docstring)."""
    a, g, c, q = augmented_system(plant, psd_n2_m2_per_hz, corner_frequency_hz)
    gl = g @ _psd_root(q)
    size = float(np.linalg.norm(gl))
    empty = np.zeros((0, 0))
    if size == 0.0:
        return NoiseModel(True, None, None, empty, np.zeros((3, 0)), empty)
    lam = np.linalg.eigvals(a)
    scale = float(getattr(plant, "mean_motion_rad_s", 0.0) or np.max(np.abs(lam)) or 1.0)
    tol = MARGINAL_RTOL * scale
    t, z, sdim = sla.schur(a, output="real", sort=lambda re, im: re < -tol)
    z1, z2 = z[:, :sdim], z[:, sdim:]
    driven = z2.T @ gl
    if z2.shape[1] and float(np.linalg.norm(driven)) > DRIVEN_RTOL * size:
        t22 = t[sdim:, sdim:]
        lam2, left = sla.eig(t22, left=True, right=False)
        reach = np.linalg.norm(left.conj().T @ driven, axis=1)
        j = int(np.argmax(reach))
        ev = complex(lam2[j])
        name = mode_name(plant, ev)
        what = "diverges" if ev.real > tol else "is undamped"
        return NoiseModel(False, name, f"torque noise drives {name}, which {what}: its variance grows without bound",
                          empty, np.zeros((3, 0)), empty)
    a1 = t[:sdim, :sdim]
    g1 = z1.T @ gl
    p = sla.solve_continuous_lyapunov(a1, -(g1 @ g1.T))
    return NoiseModel(True, None, None, a1, c @ z1, 0.5 * (p + p.T), _Integrals(a1))


EIGEN_COND_MAX = 1e6
"""Above this condition number of the stable block's eigenvectors (rounding ~1e6 eps = 2e-10) the window
integrals use the block exponential instead of the eigen-decomposition (a nearly defective block); the
attitude plants have ~1e2 to 4e3."""


def _phi(x):
    """(e^x - 1) / x and (e^x - 1 - x) / x^2 elementwise (complex), by series near 0 (no cancellation)."""
    small = np.abs(x) < 1e-3
    xs = np.where(small, 1.0, x)
    p1 = np.where(small, 1.0 + x / 2.0 + x * x / 6.0 + x**3 / 24.0, np.expm1(xs) / xs)
    p2 = np.where(small, 0.5 + x / 6.0 + x * x / 24.0 + x**3 / 120.0, (np.expm1(xs) - xs) / (xs * xs))
    return p1, p2


class _Integrals:
    """K(tau) = int_0^tau e^{a s} ds and J(tau) = int_0^tau (tau - s) e^{a s} ds of one stable block: by its
    eigen-decomposition, K = V diag(tau phi1(lambda tau)) V^-1, J = V diag(tau^2 phi2(lambda tau)) V^-1, or
    Van Loan's block exponential when the eigenvectors are ill-conditioned."""

    def __init__(self, a):
        self.a = a
        lam, v = np.linalg.eig(a)
        self.exact = np.linalg.cond(v) > EIGEN_COND_MAX
        if not self.exact:
            self.lam, self.v, self.vinv = lam, v, np.linalg.inv(v)

    def __call__(self, tau):
        if self.exact:
            m = self.a.shape[0]
            blk = np.zeros((3 * m, 3 * m))
            blk[:m, :m] = self.a * tau
            blk[:m, m:2 * m] = np.eye(m) * tau
            blk[m:2 * m, 2 * m:] = np.eye(m) * tau
            e = sla.expm(blk)
            return e[:m, m:2 * m], e[:m, 2 * m:]
        p1, p2 = _phi(self.lam * tau)
        k = (self.v * (tau * p1)) @ self.vinv
        j = (self.v * (tau * tau * p2)) @ self.vinv
        return k.real, j.real


def state_index_covariance(model: NoiseModel, spec: IndexSpec) -> np.ndarray:
    """Covariance of the index applied to the state z (m, m)."""
    p = model.covariance
    if spec.index == "ape" or p.size == 0:
        return p
    integrals = model.integrals if model.integrals is not None else _Integrals(model.a)

    def g2(tau):  # G2(tau) = int_0^tau (tau - s) R(s) ds, R(s) = e^{a s} P (s >= 0), R(-s) = R(s)^T
        if tau == 0.0:
            return np.zeros_like(p)
        j = integrals(abs(tau))[1] @ p
        return j if tau > 0 else j.T

    dt = float(spec.window_s)  # type: ignore[arg-type]
    vm = (g2(dt) + g2(-dt)) / dt**2
    if spec.index == "mpe":
        return vm
    if spec.index == "rpe":
        k = integrals(0.5 * dt)[0]
        cxm = (k @ p + p @ k.T) / dt
        return p - cxm - cxm.T + vm
    d = float(spec.separation_s)  # type: ignore[arg-type]
    cmm = (g2(d + dt) + g2(d - dt) - 2.0 * g2(d)) / dt**2
    return 2.0 * vm - cmm - cmm.T


def index_covariance(model: NoiseModel, spec: IndexSpec) -> np.ndarray:
    """Covariance (3, 3) of the index of the angles e (rad^2); the model must be bounded."""
    if not model.bounded:
        raise ValueError(f"no stationary covariance: {model.reason}")
    if model.covariance.size == 0:
        return np.zeros((3, 3))
    cov = model.c @ state_index_covariance(model, spec) @ model.c.T
    return 0.5 * (cov + cov.T)


def spectral_covariance(plant: Any, psd_n2_m2_per_hz: np.ndarray, corner_frequency_hz: float | None,
                        spec: IndexSpec, epsrel: float = 1e-10) -> np.ndarray:
    """int_0^inf |H(i w)|^2 C (i w - A)^-1 B S_u(f) B^T (..)^H C^T df (rad^2), by adaptive quadrature.

    S_u(f) = S / (1 + (f / fc)^2) (white: S). The frequency axis is split at each mode's frequency
    |Im lambda| and a few half-widths |Re lambda| either side, so lightly damped peaks are resolved; the
    tail above the fastest break is mapped to a finite interval. For checks: the exact covariance is
    :func:`index_covariance`.
    """
    a, b, c = plant_matrices(plant)
    s = np.asarray(psd_n2_m2_per_hz, dtype=float)
    eye = np.eye(a.shape[0])
    fc = corner_frequency_hz

    def density(w):
        h = c @ np.linalg.solve(1j * w * eye - a, b)
        su = s if fc is None else s / (1.0 + (w / (2.0 * math.pi * fc)) ** 2)
        val = (h @ su @ h.conj().T).real * abs(complex(gain(spec, np.array([w]))[0])) ** 2
        return val / (2.0 * math.pi)  # df = dw / (2 pi)

    lam = np.linalg.eigvals(a)
    pts = {0.0}
    for ev in lam:
        wi, wr = abs(ev.imag), abs(ev.real)
        for k in (0.0, 1.0, 4.0, 16.0):
            pts.update({max(wi - k * wr, 0.0), wi + k * wr})
    if fc is not None:
        pts.add(2.0 * math.pi * fc)
    if spec.window_s is not None:
        pts.update(2.0 * math.pi * k / spec.window_s for k in range(1, 5))
    edges = sorted(p for p in pts if np.isfinite(p))
    top = max(edges[-1], 1e-300) * 2.0 + 1e-300
    edges.append(top)
    total = np.zeros((3, 3))
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        if hi > lo:
            total += quad_vec(density, lo, hi, epsrel=epsrel, limit=2000)[0]
    # tail w in [top, inf): w = top / u, dw = top / u^2 du, u in (0, 1]
    total += quad_vec(lambda u: density(top / u) * top / u**2 if u > 0 else np.zeros((3, 3)), 0.0, 1.0,
                      epsrel=epsrel, limit=2000)[0]
    return 0.5 * (total + total.T)
