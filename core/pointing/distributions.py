"""Quantiles of |sum of sources| for the ECSS advanced method, on a grid, without a normal approximation.

A term is one source's part of a scalar (d = 1) or planar (d = 2, the line of sight) error,

    f [ bias + sum_k Re(a_k e^{i k theta}) ] + f Z,    theta = n t uniform over the orbit,

f its ensemble factor (core.pointing.sources: uniform, normal, or 1), Z Gaussian noise of covariance
``covariance``; a term is deterministic (bias and harmonics) or noise, not both. The terms are independent
of each other except through theta: every orbit harmonic is phase-locked to the orbit, so the harmonics of
all sources are one periodic function of theta (its time distribution: the arcsine law for one sinusoid),
not independent random phases.

The distribution of the sum is built on a grid of cells (1-D: GRID_1D cells, 2-D: GRID_2D^2) as the
convolution (FFT) of independent components, each discretised mass-preservingly:

* the time group, the unscaled deterministic terms plus every scaled term that varies in time: their sum at
  TIME_SAMPLES equally spaced theta (or, with scaled periodic terms, at LATTICE_POINTS nodes of a
  deterministic Kronecker lattice in (theta, u), f = F^-1(u)), linearly binned onto the cell nodes;
* a scaled bias f b: exact cell masses of a uniform or a normal (1-D) or nodes along its segment (2-D);
* unscaled noise: exact Gaussian cell masses (erf differences; in 2-D on axes along its principal axes);
* scaled noise: a mixture over Gauss nodes of f of Gaussians (1-D exact masses, 2-D its characteristic function).

The quantile of |X| (or |X| in the plane) is read from the cumulative masses, each cell's mass spread over
its width; the variance the grid adds (binning, cells) is taken back from a Gaussian part wide enough to
spare it (Sheppard's correction), so the error is of fourth order in the cell there. Where the grid would
cost a whole cell, the answer is taken without it: a noise-free sum from its nodes, noise narrower than a
cell added to the nodes exactly.

Interpretations: ``mixed`` pools theta, f and Z; ``temporal`` takes the worst corner of the box of
bounded factors (each member's distribution over theta and Z); ``ensemble`` the worst instant theta (the
distribution over f and Z at that instant), searched on samples and refined on finer ones.
"""

import functools
import itertools
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import scipy.fft as sfft
from scipy.special import ndtr, roots_hermitenorm, roots_legendre

from core._records import frozen_dataclass
from core.pointing.grid import (
    TAIL_SIGMAS,
    Grid,
    gaussian_cells,
    line_atoms,
    line_cells,
    rows_line_spectra,
    rows_quantile_abs,
)

GRID_1D = 8192
"""Cells of the 1-D grid: the quantile's discretisation error is ~(2 L / GRID_1D)^2 / L relative (L the support)."""
GRID_2D = 256
"""Cells per side of the 2-D grid (line of sight)."""
TIME_SAMPLES = 8192
"""theta samples per orbit of the unscaled periodic part: 264 per period of the highest orbit harmonic (31)."""
LATTICE_POINTS = 16384
"""(theta, u) nodes when scaled sources vary in time."""
SCALE_NODES = 12
"""Gauss nodes in f of a scaled noise's mixture: the integrand is analytic in f (a Gaussian CDF of x / f), so 12
Legendre or Hermite nodes integrate it to ~1e-10."""
SEARCH_SAMPLES = 1024
"""theta samples where the ensemble interpretation screens for the worst instant."""
CANDIDATES = 3
"""Worst-instant or worst-member candidates evaluated exactly after the screening."""
REFINE = 33
"""Instants per refinement pass of the worst instant: two passes over +-SEARCH_STEP samples locate it to
(2 SEARCH_STEP / 32)^2 / 16 ~ 0.016 of a sample, where the quantile is flat to second order."""
REFINE_2D = 17
"""The same for the line of sight (one 2-D convolution per instant): 2 SEARCH_STEP / 16 ~ 1 sample, then 1/16."""
SEARCH_REACH = 16
SEARCH_STEP = 8
"""The ensemble search evaluates the quantile every SEARCH_STEP samples within +-SEARCH_REACH samples of each
screening peak: the screening score (|mean| + 3 std) peaks up to ~10 samples away from the quantile's peak."""
SEARCH_GRID_1D = 2048
SEARCH_GRID_2D = 128
"""Coarser grids locate the worst instant (where the quantile is flat); the finest grid gives its value."""
WIDE_CELLS = 3.0
"""A Gaussian at least this many cells wide enters by its sampled characteristic function: beyond the grid's
Nyquist frequency it is below e^-44, so the sampled and the exact kernels agree to rounding."""
NARROW_CELLS = 2.0
"""Noise narrower than this many cells of the grid the atoms would need is added exactly instead (the atoms'
Gaussian mixture CDF solved for q): on the grid it would be a cell-wide error."""
MAX_CORNERS_ENUMERATED = 12
"""Temporal: up to this many scaled terms every corner of the box of factors is screened; more, a greedy ascent."""


@frozen_dataclass
class Term:
    """One source's part of the error (rad): see the module docstring.

    bias : (d,)  harmonics : (K,) ints >= 1  amplitudes : (K, d) complex  covariance : (d, d)  scale : or None.
    """

    name: str
    bias: np.ndarray
    harmonics: np.ndarray
    amplitudes: np.ndarray
    covariance: np.ndarray
    scale: Any = None

    def values(self, theta: np.ndarray | int) -> np.ndarray:
        """bias + sum_k Re(a_k e^{i k theta}) at theta (N,), or at N equally spaced theta = 2 pi j / N for an int N:
        (N, d) (rad)."""
        count = theta if isinstance(theta, int) else theta.size
        if not self.harmonics.size:
            return np.broadcast_to(self.bias, (count, self.bias.size)).copy()
        if isinstance(theta, int):  # Re(a e^{i k theta}) = Re(a) cos(k theta) - Im(a) sin(k theta): one real product
            out = _real_basis(theta, tuple(int(k) for k in self.harmonics)) @ np.concatenate(
                [self.amplitudes.real, -self.amplitudes.imag])
        else:
            out = (np.exp(1j * np.outer(theta, self.harmonics)) @ self.amplitudes).real
        out += self.bias
        return out

    @property
    def periodic(self) -> bool:
        return bool(self.harmonics.size) and bool(self.amplitudes.any())

    @property
    def deterministic(self) -> bool:
        return self.periodic or bool(self.bias.any())

    @property
    def noisy(self) -> bool:
        return bool(self.covariance.any())


@functools.lru_cache(maxsize=256)
def _phasor(count, k):
    """e^{i k theta} at theta = 2 pi j / count, j = 0 .. count - 1 (read-only, shared)."""
    out = np.exp(2j * np.pi * ((k * np.arange(count)) % count) / count)  # the phase reduced exactly, mod 2 pi
    out.setflags(write=False)
    return out


@functools.lru_cache(maxsize=64)
def _real_basis(count, ks):
    """(count, 2 K) [cos(k theta_j) | sin(k theta_j)] of several harmonics (read-only, shared)."""
    ph = np.stack([_phasor(count, k) for k in ks], axis=1)
    out = np.ascontiguousarray(np.concatenate([ph.real, ph.imag], axis=1))
    out.setflags(write=False)
    return out


def _spread(scale):
    return scale is not None and (scale.kind == "normal" and scale.std > 0 or scale.kind == "uniform"
                                  and scale.high > scale.low)


def _fixed(term):
    """A term whose factor has no spread, with that factor applied (f = 1 for no scale)."""
    s = term.scale
    if s is None:
        return term
    f = s.mean
    return Term(term.name, f * term.bias, term.harmonics, f * term.amplitudes, f * f * term.covariance, None)


def _max_abs(scale):
    if scale.kind == "uniform":
        return max(abs(scale.low), abs(scale.high))
    return abs(scale.mean) + TAIL_SIGMAS * scale.std


@functools.lru_cache(maxsize=8)
def _legendre():
    return roots_legendre(SCALE_NODES)


@functools.lru_cache(maxsize=8)
def _hermite():
    return roots_hermitenorm(SCALE_NODES)


def _scale_nodes(scale):
    """(f nodes, weights) integrating smooth functions of f against its distribution."""
    if scale.kind == "uniform":
        x, w = _legendre()
        return scale.mean + 0.5 * (scale.high - scale.low) * x, 0.5 * w
    x, w = _hermite()
    return scale.mean + scale.std * x, w / math.sqrt(2.0 * math.pi)


def _corrected(grid, cov0, binned, celled):
    """cov0 less the variance the grid adds (Sheppard's correction), when cov0 can spare it.

    Linear binning of atoms adds h^2 / 6 per axis on average (a point at fraction f of a cell gets variance
    f (1 - f) h^2), a component's cell masses and the read-out (each cell's mass spread over its width)
    h^2 / 12 each: ``binned`` and ``celled`` count them. Taking that much from the Gaussian keeps the
    sum's variance exact; it is applied while the Gaussian keeps at least 3/4 of its variance.
    """
    added = grid.h * grid.h * (binned / 6.0 + (celled + 2) / 12.0)  # + the Gaussian's own cells, the read-out
    diag = cov0.diagonal()
    if diag.size and float(np.min(diag)) > 4.0 * added:
        return cov0 - added * np.eye(cov0.shape[0])
    return cov0


@functools.lru_cache(maxsize=8)
def _cell_average(n):
    """sinc(w_k h / 2) = np.sinc(k / n), k = 0 .. n / 2: the transform of a cell's average (read-only, shared)."""
    out = np.sinc(np.arange(n // 2 + 1) / n)
    out.setflags(write=False)
    return out


def _gaussian_cells_spectrum(grid, mean, sigma):
    """The 1-D spectrum of a Gaussian's exact cell masses, e^{-i w mean - sigma^2 w^2 / 2} sinc(w h / 2) (the cell
    average's transform), when it is at least WIDE_CELLS cells wide: then the aliased copies the cell masses' DFT
    adds are below e^-44 and this is that DFT to rounding, without an FFT. None when narrower."""
    if not sigma >= WIDE_CELLS * grid.h:
        return None
    (wx,) = grid.frequencies()
    spec = np.exp(-0.5 * sigma * sigma * wx * wx) * _cell_average(grid.n)
    return spec * np.exp(-1j * wx * mean) if mean else spec.astype(complex)


def _line_spectrum(prob, grid, t):
    """Spectrum of a scaled bias f b: a wide normal one in closed form (1-D), else its cells' or atoms' FFT."""
    if prob.dim == 1 and t.scale.kind == "normal":
        v = float(t.bias[0])
        spec = _gaussian_cells_spectrum(grid, v * t.scale.mean, abs(v) * t.scale.std)
        if spec is not None:
            return spec
    return grid.spectrum(prob.line(grid, t.bias, t.scale))


def _noise_spectrum(grid, cov0, scaled_noise):
    """Spectrum of the unscaled Gaussian (principal axes along the grid's in 2-D) times the scaled mixtures."""
    if grid.dim == 1:
        sigma0 = math.sqrt(max(float(cov0[0, 0]), 0.0))
        spec = _gaussian_cells_spectrum(grid, 0.0, sigma0)
        if spec is None:
            spec = grid.spectrum(gaussian_cells(grid, sigma0))
        for cov, scale in scaled_noise:
            f, w = _scale_nodes(scale)
            sig = math.sqrt(max(float(cov[0, 0]), 0.0))
            if float(np.min(np.abs(f))) * sig >= WIDE_CELLS * grid.h:  # its characteristic function, sampled
                (wx,) = grid.frequencies()
                spec = spec * _mixture_cf(sig * sig * wx * wx, f, w)
            else:  # narrow (or f near 0): exact cell masses of each node's Gaussian
                mix = sum(wi * gaussian_cells(grid, abs(fi) * sig) for fi, wi in zip(f, w, strict=True))
                spec = spec * grid.spectrum(mix)
        return spec
    g = [gaussian_cells(Grid(1, grid.h * grid.n / 2.0, grid.n), math.sqrt(max(float(cov0[i, i]), 0.0)))
         for i in range(2)]
    spec = np.outer(sfft.fft(g[0]), sfft.rfft(g[1]))  # the product's 2-D transform: the transforms' product
    if scaled_noise:
        wx, wy = grid.frequencies()
        for cov, scale in scaled_noise:
            f, w = _scale_nodes(scale)
            quad = cov[0, 0] * wx * wx + 2.0 * cov[0, 1] * wx * wy + cov[1, 1] * wy * wy
            # sampled characteristic function: exact for noise a few cells wide, a cell-wide error below that;
            # under a cell wide, the mixture is within that error of the Gaussian of the same variance
            if math.sqrt(float(np.max(np.linalg.eigvalsh(cov)))) * float(np.max(np.abs(f))) < grid.h:
                spec = spec * np.exp(-0.5 * scale.second_moment * quad)
            else:
                spec = spec * _mixture_cf(quad, f, w)
    return spec


def _mixture_cf(quad, f, w):
    """sum_i w_i exp(-f_i^2 quad / 2), the characteristic function of a Gaussian scale mixture at the grid's
    frequencies (quad = omega^T cov omega), evaluated only where a node's term exceeds e^-40 (zero elsewhere)."""
    out = np.zeros(quad.shape)
    live = 0.5 * float(np.min(f * f)) * quad < 40.0
    q = quad[live]
    out[live] = sum(wi * np.exp(-0.5 * fi * fi * q) for fi, wi in zip(f, w, strict=True))
    return out


@functools.lru_cache(maxsize=8)
def _kronecker(count, dims):
    """Deterministic low-discrepancy points in (0, 1)^dims: frac(1/2 + i alpha), alpha from the generalised
    golden ratio (Roberts' R sequence)."""
    phi = 2.0
    for _ in range(60):
        phi = (1.0 + phi) ** (1.0 / (dims + 2))
    alpha = np.array([phi ** -(j + 2) for j in range(dims)]) % 1.0
    pts = (0.5 + np.outer(np.arange(count), alpha)) % 1.0
    pts.setflags(write=False)  # cached and shared
    return pts


def _atoms_gaussian_quantile(values, sigma, p):
    """p-quantile of |x_j + Z| over equally weighted atoms x_j and Z ~ N(0, sigma^2): the exact mixture CDF
    mean_j [Phi((q - x_j) / sigma) - Phi((-q - x_j) / sigma)], solved for q (for noise narrower than a cell)."""
    from scipy.optimize import brentq

    hi = float(np.max(np.abs(values))) + TAIL_SIGMAS * sigma

    def excess(q):
        return float(np.mean(ndtr((q - values) / sigma) - ndtr((-q - values) / sigma))) - p

    return float(brentq(excess, 0.0, hi, xtol=1e-15 * max(hi, 1e-300), rtol=1e-13)) if excess(hi) > 0 else hi


def _sample_quantile(values, p):
    """p-quantile of equally weighted nodes, linearly interpolated between order statistics."""
    return float(np.quantile(values, p)) if values.size else 0.0


def _norms(x):
    return np.abs(x[:, 0]) if x.shape[1] == 1 else np.hypot(x[:, 0], x[:, 1])


def _merged(terms, dim):
    """The unscaled deterministic terms as one (their biases and each harmonic's amplitudes summed)."""
    if len(terms) <= 1:
        return terms
    ks = sorted({int(k) for t in terms for k in t.harmonics})
    amps = np.zeros((len(ks), dim), dtype=complex)
    for t in terms:
        for k, a in zip(t.harmonics, t.amplitudes, strict=True):
            amps[ks.index(int(k))] += a
    return [Term("fixed", sum((t.bias for t in terms), np.zeros(dim)), np.array(ks, dtype=np.int64), amps,
                 np.zeros((dim, dim)))]


class _Problem:
    """The terms sorted into the components of the module docstring."""

    def __init__(self, terms, dim):
        self.dim = dim
        terms = [t if _spread(t.scale) else _fixed(t) for t in terms]
        if dim == 2:  # turn the plane so that the unscaled noise's principal axes lie along the grid's
            cov0 = sum((t.covariance for t in terms if t.scale is None), np.zeros((2, 2)))
            _, rot = np.linalg.eigh(cov0)
            terms = [Term(t.name, rot.T @ t.bias, t.harmonics, t.amplitudes @ rot, rot.T @ t.covariance @ rot,
                          t.scale) for t in terms]
        self.fixed = _merged([t for t in terms if t.scale is None and t.deterministic], dim)
        self.cov0 = sum((t.covariance for t in terms if t.scale is None), np.zeros((dim, dim)))
        self.scaled_noise = [(t.covariance, t.scale) for t in terms if t.scale is not None and t.noisy]
        self.biases = [t for t in terms if t.scale is not None and t.deterministic and not t.periodic]
        self.coupled = [t for t in terms if t.scale is not None and t.periodic]

    @property
    def only_atoms(self):
        """No noise and no scaled bias: the distribution is that of the time group's nodes alone."""
        return not (self.cov0.any() or self.scaled_noise or self.biases)

    def fixed_values(self, theta):
        out = np.zeros((theta if isinstance(theta, int) else theta.size, self.dim))
        for t in self.fixed:
            out += t.values(theta)
        return out

    def noise_extent(self, cov0=None):
        cov0 = self.cov0 if cov0 is None else cov0
        e = TAIL_SIGMAS * math.sqrt(max(float(np.max(np.linalg.eigvalsh(cov0))), 0.0))
        for cov, scale in self.scaled_noise:
            e += TAIL_SIGMAS * math.sqrt(max(float(np.max(np.linalg.eigvalsh(cov))), 0.0)) * _max_abs(scale)
        return e

    def grid(self, extent):
        n = GRID_1D if self.dim == 1 else GRID_2D
        return Grid(self.dim, 1.02 * extent + 1e-300, n)

    def line(self, grid, v, scale):
        return line_cells(grid, float(v[0]), scale) if self.dim == 1 else line_atoms(grid, v, scale)


def quantile(terms: Sequence[Term], probability: float, interpretation: str = "mixed") -> float:
    """The p-quantile of |sum of terms| (rad) under the interpretation (mixed, temporal or ensemble).

    Temporal needs bounded factors (uniform or none); the caller refuses normal ones with a message.
    """
    if not terms:
        return 0.0
    prob = _Problem(terms, int(terms[0].bias.size))
    if interpretation == "mixed":
        return _mixed(prob, probability)
    if interpretation == "temporal":
        return _temporal(prob, probability)
    return _ensemble(prob, probability)


def _mixed(prob, p):
    if prob.coupled:
        pts = _kronecker(LATTICE_POINTS, len(prob.coupled))
        x = prob.fixed_values(LATTICE_POINTS)
        for j, t in enumerate(prob.coupled):
            x += t.scale.ppf(pts[:, j])[:, None] * t.values(LATTICE_POINTS)
    else:
        x = prob.fixed_values(TIME_SAMPLES)
    if prob.only_atoms:
        return _sample_quantile(_norms(x), p)
    narrow = prob.dim == 1 and not (prob.scaled_noise or prob.biases)
    if narrow and math.sqrt(float(prob.cov0[0, 0])) < NARROW_CELLS * 2.0 * float(np.max(np.abs(x))) / GRID_1D:
        return _atoms_gaussian_quantile(x[:, 0], math.sqrt(float(prob.cov0[0, 0])), p)
    extent = float(np.max(_norms(x))) + prob.noise_extent()
    extent += sum(float(np.linalg.norm(t.bias)) * _max_abs(t.scale) for t in prob.biases)
    if extent <= 0.0:
        return 0.0
    grid = prob.grid(extent)
    spec = grid.spectrum(grid.bin(x, np.full(x.shape[0], 1.0 / x.shape[0])))
    for t in prob.biases:
        spec = spec * _line_spectrum(prob, grid, t)
    lines = len(prob.biases)
    cov0 = _corrected(grid, prob.cov0, 1 + (lines if prob.dim == 2 else 0), lines if prob.dim == 1 else 0)
    spec = spec * _noise_spectrum(grid, cov0, prob.scaled_noise)
    return grid.quantile_abs(grid.masses(spec), p)


def _temporal(prob, p):
    scaled = prob.biases + prob.coupled
    cov = prob.cov0 + sum((c * _max_abs(s) ** 2 for c, s in prob.scaled_noise), np.zeros((prob.dim, prob.dim)))
    base = prob.fixed_values(TIME_SAMPLES)
    parts = [t.values(TIME_SAMPLES) for t in scaled]
    sigma = math.sqrt(max(float(np.trace(cov)), 0.0))
    coarse = slice(None, None, TIME_SAMPLES // SEARCH_SAMPLES)
    nodes = [(t.scale.low, t.scale.high) for t in scaled]

    def proxy(corners):  # the quantile over theta of |e| + n sigma, for many corners at once (cheap screening)
        x = base[coarse, None, :] + sum(np.asarray(c)[None, :, None] * v[coarse, None, :]
                                        for c, v in zip(np.asarray(corners).T, parts, strict=True))
        return np.quantile(np.linalg.norm(x, axis=2), p, axis=0) + 3.0 * sigma

    if not scaled:
        corners = [()]
    elif len(scaled) <= MAX_CORNERS_ENUMERATED:
        every = np.array(list(itertools.product(*nodes)))
        order = np.argsort(-proxy(every), kind="stable")
        corners = [tuple(every[i]) for i in order[:CANDIDATES]]
    else:  # greedy: flip one factor to its other bound while the screening value grows
        best = [max(n, key=abs) for n in nodes]
        value = float(proxy([best])[0])
        for _ in range(2 * len(nodes)):
            trials = [best[:j] + [nodes[j][1] if best[j] == nodes[j][0] else nodes[j][0]] + best[j + 1:]
                      for j in range(len(nodes))]
            vals = proxy(trials)
            j = int(np.argmax(vals))
            if vals[j] <= value:
                break
            best, value = trials[j], float(vals[j])
        corners = [tuple(best)]
    result = 0.0
    for c in corners:
        x = base + sum((f * v for f, v in zip(c, parts, strict=True)), np.zeros_like(base))
        if not np.any(cov):  # no noise: the member's distribution is the time distribution of its samples
            result = max(result, _sample_quantile(_norms(x), p))
            continue
        if prob.dim == 1 and math.sqrt(float(cov[0, 0])) < NARROW_CELLS * 2.0 * float(np.max(np.abs(x))) / GRID_1D:
            result = max(result, _atoms_gaussian_quantile(x[:, 0], math.sqrt(float(cov[0, 0])), p))
            continue
        extent = float(np.max(_norms(x))) + prob.noise_extent(cov)
        if extent <= 0.0:
            continue
        grid = prob.grid(extent)
        spec = grid.spectrum(grid.bin(x, np.full(x.shape[0], 1.0 / x.shape[0])))
        spec = spec * _noise_spectrum(grid, _corrected(grid, cov, 1, 0), [])
        result = max(result, grid.quantile_abs(grid.masses(spec), p))
    return result


def _moments_at(prob, theta):
    """Mean (N, d) and total variance (N,) of the error at instants theta over f and the noise (screening)."""
    mean = prob.fixed_values(theta)
    var = np.full(theta.size, float(np.trace(prob.cov0)))
    for t in prob.biases + prob.coupled:
        v = t.values(theta)
        mean += t.scale.mean * v
        var += t.scale.variance * np.sum(v * v, axis=1)
    for cov, scale in prob.scaled_noise:
        var += scale.second_moment * float(np.trace(cov))
    return mean, var


def _shift_spectrum(grid, x, exact=False):
    """Spectrum of an atom at x (d,): e^{-i w x} exactly (for a sum whose Gaussian part is a few cells wide, so
    the fractional shift does not ring), else binned (bi)linearly, (1 - f) e^{-i w i0 h} + f e^{-i w (i0 + 1) h}."""
    freqs = grid.frequencies()
    out = np.ones(freqs[0].shape, dtype=complex)
    for axis, w in enumerate(freqs):
        if exact:
            out = out * np.exp(-1j * w * float(x[axis]))
            continue
        u = float(x[axis]) / grid.h
        i0 = math.floor(u)
        fr = u - i0
        out = out * np.exp(-1j * w * grid.h * (i0 % grid.n)) * ((1.0 - fr) + fr * np.exp(-1j * w * grid.h))
    return out


def _ensemble(prob, p):
    if prob.only_atoms and not prob.coupled:  # nothing random: the worst instant's value itself
        return float(np.max(_norms(prob.fixed_values(TIME_SAMPLES)))) if prob.fixed else 0.0
    theta = 2.0 * np.pi * np.arange(SEARCH_SAMPLES) / SEARCH_SAMPLES
    fixed = prob.fixed_values(theta)
    extent = float(np.max(_norms(fixed))) + prob.noise_extent()
    extent += sum(float(np.linalg.norm(t.bias)) * _max_abs(t.scale) for t in prob.biases)
    extent += sum(float(np.max(_norms(t.values(theta)))) * _max_abs(t.scale) for t in prob.coupled)
    if extent <= 0.0:
        return 0.0

    def evaluator(grid):
        """The quantile at each instant of an array theta (the distribution over f and the noise there)."""
        lines = len(prob.biases) + len(prob.coupled)
        diag = prob.cov0.diagonal()
        exact = bool(diag.size) and float(np.min(diag)) >= (WIDE_CELLS * grid.h) ** 2  # the shift needs no binning
        cov0 = _corrected(grid, prob.cov0, (0 if exact else 1) + (lines if prob.dim == 2 else 0),
                          lines if prob.dim == 1 else 0)
        still = _noise_spectrum(grid, cov0, prob.scaled_noise)
        for t in prob.biases:
            still = still * _line_spectrum(prob, grid, t)

        def one(th):
            th_a = np.array([th])
            spec = still * _shift_spectrum(grid, prob.fixed_values(th_a)[0], exact)
            for t in prob.coupled:
                spec = spec * grid.spectrum(prob.line(grid, t.values(th_a)[0], t.scale))
            return grid.quantile_abs(grid.masses(spec), p)

        def many(ths):
            ths = np.atleast_1d(np.asarray(ths, dtype=float))
            if prob.dim == 2:
                return np.array([one(th) for th in ths])
            u = prob.fixed_values(ths)[:, 0] / grid.h  # the unscaled part shifts (see _shift_spectrum)
            k = np.arange(grid.n // 2 + 1)[None, :]
            if exact:
                spec = still[None, :] * np.exp(-2j * np.pi * k * u[:, None] / grid.n)
            else:
                i0 = np.floor(u)
                fr = (u - i0)[:, None]
                phase = np.exp(-2j * np.pi * k * (i0[:, None] % grid.n) / grid.n)
                spec = still[None, :] * phase * ((1.0 - fr) + fr * np.exp(-2j * np.pi * k / grid.n))
            for t in prob.coupled:
                spec = spec * rows_line_spectra(grid, t.values(ths)[:, 0], t.scale)
            m = np.clip(sfft.irfft(spec, n=grid.n, axis=1), 0.0, None)
            m /= np.maximum(m.sum(axis=1, keepdims=True), 1e-300)
            return rows_quantile_abs(grid, m, p)

        return many

    # the grid must hold the worst instant between samples too (1 % beyond the sampled extent)
    fine = evaluator(prob.grid(1.01 * extent))
    if not (prob.coupled or any(t.periodic for t in prob.fixed)):
        return float(fine(0.0)[0])
    n = SEARCH_GRID_1D if prob.dim == 1 else SEARCH_GRID_2D
    coarse = evaluator(Grid(prob.dim, 1.02 * 1.01 * extent, n))
    mean, var = _moments_at(prob, theta)
    score = _norms(mean) + 3.0 * np.sqrt(var)
    peaks = np.flatnonzero((score >= np.roll(score, 1)) & (score >= np.roll(score, -1)))
    peaks = peaks[np.argsort(-score[peaks], kind="stable")][:CANDIDATES]
    step = 2.0 * np.pi / SEARCH_SAMPLES
    # the screening score's peak is near, not at, the quantile's: exact (coarse-grid) values around each
    tried = np.unique(np.concatenate([theta[j] + step * np.arange(-SEARCH_REACH, SEARCH_REACH + 1, SEARCH_STEP)
                                      for j in peaks]))
    best = float(tried[int(np.argmax(coarse(tried)))])
    # then two passes of REFINE points, each over the spacing of the pass before
    width = SEARCH_STEP * step
    count = REFINE if prob.dim == 1 else REFINE_2D
    for _ in range(2):
        pts = best + np.linspace(-width, width, count)
        best = float(pts[int(np.argmax(coarse(pts)))])
        width = 2.0 * width / (count - 1)
    return float(np.max(fine(np.array([best]))))
