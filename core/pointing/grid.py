"""The grid the ECSS quantiles are computed on (core.pointing.distributions): cells, binning, cell masses.

Cells of width h are centred on x = i h, i in [-n/2, n/2) per axis, stored circularly (index i mod n), so a
circular convolution (FFT) of components whose supports add up to less than the grid is their exact sum.
Atoms are binned linearly (1-D) or bilinearly (2-D), which keeps the mean; analytic laws (Gaussian, uniform)
get exact cell masses from their CDF. The quantile of |X| (or of the norm in 2-D) reads the cumulative masses,
each cell's mass spread over its width.
"""

import functools
import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import scipy.fft as sfft
from numba import njit
from scipy.special import ndtr

TAIL_SIGMAS = 9.0
"""Gaussian support kept on the grid (std): the mass beyond is 2e-19."""


class Grid:
    """Cells of width h centred on x = i h, i in [-n/2, n/2) per axis, stored circularly (index i mod n)."""

    def __init__(self, dim: int, half_width: float, n: int) -> None:
        self.dim, self.n = dim, n
        self.h = 2.0 * half_width / n
        self.shape = (n,) * dim
        self.idx = np.arange(-(n // 2), n // 2)
        self._frequencies: tuple | None = None

    def bin(self, points: np.ndarray, weights: np.ndarray) -> np.ndarray:
        """Linear (1-D) or bilinear (2-D) binning of atoms (M, d) with weights (M,): mean-preserving."""
        u = np.ascontiguousarray(points / self.h)
        w = np.ascontiguousarray(weights, dtype=float)
        if self.dim == 1:
            return _bin_1d(u[:, 0].copy(), w, self.n)
        return _bin_2d(u, w, self.n).reshape(self.shape)

    def place(self, masses_natural: np.ndarray) -> np.ndarray:
        """1-D masses in natural order (i = -n/2 .. n/2 - 1) into circular storage."""
        return np.roll(masses_natural, -(self.n // 2))

    def cell_masses(self, cdf: Callable[[np.ndarray], np.ndarray], lo: float = -math.inf,
                    hi: float = math.inf) -> np.ndarray:
        """Masses of the cells [x_i - h/2, x_i + h/2] of a 1-D distribution given by its CDF (circular), evaluated
        only on the cells that meet its support [lo, hi] (the rest hold no mass)."""
        half = self.n // 2
        first = max(int(math.floor(lo / self.h - 0.5)) - 1, -half) if math.isfinite(lo) else -half
        last = min(int(math.ceil(hi / self.h + 0.5)) + 1, half - 1) if math.isfinite(hi) else half - 1
        out = np.zeros(self.n)
        if last < first:
            return out
        edges = (np.arange(first, last + 2) - 0.5) * self.h
        out[np.arange(first, last + 1) % self.n] = np.diff(cdf(edges))
        return out

    def spectrum(self, masses: np.ndarray) -> np.ndarray:
        """The real FFT of masses (scipy.fft: in 2-D a third of numpy.fft's time, the same transform)."""
        return sfft.rfftn(masses)

    def frequencies(self) -> Sequence[np.ndarray]:
        """Angular frequencies (rad per rad of error) of the rfftn bins, per axis (computed once per grid)."""
        if self._frequencies is None:
            full = 2.0 * np.pi * np.fft.fftfreq(self.n, d=self.h)
            half = 2.0 * np.pi * np.fft.rfftfreq(self.n, d=self.h)
            freqs = (half,) if self.dim == 1 else tuple(np.meshgrid(full, half, indexing="ij"))
            for w in freqs:
                w.setflags(write=False)  # shared by every caller
            self._frequencies = freqs
        return self._frequencies

    def masses(self, spectrum: np.ndarray) -> np.ndarray:
        m = sfft.irfftn(spectrum, s=self.shape, axes=tuple(range(self.dim)))
        np.maximum(m, 0.0, out=m)
        total = float(m.sum())
        return m / total if total > 0 else m

    def quantile_abs(self, masses: np.ndarray, p: float) -> float:
        """p-quantile of |X| (1-D) or of the norm of X (2-D) from the cell masses."""
        if self.dim == 1:
            c = self.n // 2  # circular storage: index 0 is x = 0, index n - i is x = -i h
            folded = np.empty(c + 1)
            folded[0] = masses[0]
            folded[1:c] = masses[1:c] + masses[:c:-1]
            folded[c] = masses[c]
            step = self.h
            first = 0.5 * self.h
        else:
            lo, frac = radial_bins(self.n)
            folded = _fold_radial(np.ascontiguousarray(masses).reshape(-1), lo, frac, int(lo.max()) + 2)
            step = 0.5 * self.h  # radial nodes every h / 2
            first = 0.25 * self.h
        cum = np.cumsum(folded)
        k = int(np.searchsorted(cum, p * cum[-1]))
        k = min(k, cum.size - 1)
        below = cum[k - 1] if k else 0.0
        lo_edge = 0.0 if k == 0 else first + (k - 1) * step
        hi_edge = first + k * step
        frac_k = 0.0 if folded[k] <= 0 else (p * cum[-1] - below) / folded[k]
        return lo_edge + min(max(frac_k, 0.0), 1.0) * (hi_edge - lo_edge)


@functools.lru_cache(maxsize=4)
def radial_bins(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Radial node (every h / 2) below each 2-D cell centre and the linear-binning fraction, circular order."""
    i = np.fft.ifftshift(np.arange(-(n // 2), n // 2))
    r = np.hypot(i[:, None], i[None, :]).reshape(-1) * 2.0
    lo = np.floor(r).astype(np.int64)
    frac = r - lo
    lo.setflags(write=False)  # cached and shared
    frac.setflags(write=False)
    return lo, frac


# Compiled loops of the binning and the radial fold. Each accumulates in the order np.bincount does (the atoms in
# order, one corner's weights after another's), so the masses are those of the bincount formulation bit for bit.


@njit(cache=True, nogil=True)
def _bin_1d(u, weights, n):
    """Cell masses of atoms at u (M,) cells with weights (M,): (1 - f) w to cell floor(u), f w to the next."""
    lower = np.zeros(n)
    upper = np.zeros(n)
    for i in range(u.size):
        i0 = math.floor(u[i])
        fr = u[i] - i0
        j = int(i0) % n
        w1 = weights[i] * fr
        lower[j] += weights[i] - w1
        upper[j + 1 if j + 1 < n else 0] += w1
    return lower + upper


@njit(cache=True, nogil=True)
def _bin_2d(u, weights, n):
    """Bilinear cell masses (n * n, flat) of atoms at u (M, 2) cells with weights (M,)."""
    out = np.zeros(n * n)
    m = u.shape[0]
    ix = np.empty(m, dtype=np.int64)  # row offsets of the lower and upper x cells, the lower and upper y cells
    jx = np.empty(m, dtype=np.int64)
    iy = np.empty(m, dtype=np.int64)
    jy = np.empty(m, dtype=np.int64)
    fx = np.empty(m)
    fy = np.empty(m)
    for i in range(m):
        x0 = math.floor(u[i, 0])
        y0 = math.floor(u[i, 1])
        fx[i] = u[i, 0] - x0
        fy[i] = u[i, 1] - y0
        a = int(x0) % n
        b = int(y0) % n
        ix[i] = a * n
        jx[i] = (a + 1 if a + 1 < n else 0) * n
        iy[i] = b
        jy[i] = b + 1 if b + 1 < n else 0
    for i in range(m):
        out[ix[i] + iy[i]] += weights[i] * (1.0 - fx[i]) * (1.0 - fy[i])
    for i in range(m):
        out[jx[i] + iy[i]] += weights[i] * fx[i] * (1.0 - fy[i])
    for i in range(m):
        out[ix[i] + jy[i]] += weights[i] * (1.0 - fx[i]) * fy[i]
    for i in range(m):
        out[jx[i] + jy[i]] += weights[i] * fx[i] * fy[i]
    return out


@njit(cache=True, nogil=True)
def _fold_radial(flat, lo, frac, size):
    """Masses on the radial nodes: each cell's mass split linearly between the nodes lo and lo + 1."""
    inner = np.zeros(size)
    outer = np.zeros(size)
    for i in range(flat.size):
        inner[lo[i]] += flat[i] * (1.0 - frac[i])
        outer[lo[i] + 1] += flat[i] * frac[i]
    return inner + outer


def gaussian_cells(grid: Grid, sigma: float) -> np.ndarray:
    if sigma <= 0.0:
        return grid.place(np.where(grid.idx == 0, 1.0, 0.0))
    reach = TAIL_SIGMAS * sigma
    return grid.cell_masses(lambda x: ndtr(x / sigma), -reach, reach)


def line_cells(grid: Grid, v: float, scale: Any) -> np.ndarray:
    """Cell masses of f v for a scalar v (1-D)."""
    if scale.kind == "uniform":
        a, b = sorted((v * scale.low, v * scale.high))
        if b - a <= 1e-9 * grid.h:
            return grid.bin(np.array([[0.5 * (a + b)]]), np.ones(1))
        return grid.cell_masses(lambda x: np.clip((x - a) / (b - a), 0.0, 1.0), a, b)
    m, s = v * scale.mean, abs(v) * scale.std
    if s <= 1e-9 * grid.h:
        return grid.bin(np.array([[m]]), np.ones(1))
    return grid.cell_masses(lambda x: ndtr((x - m) / s), m - TAIL_SIGMAS * s, m + TAIL_SIGMAS * s)


def line_atoms(grid: Grid, v: np.ndarray, scale: Any) -> np.ndarray:
    """Masses of f v for a planar v: nodes at the factor's quantiles (2 n of them) along the segment."""
    q = 2 * grid.n
    f = scale.ppf((np.arange(q) + 0.5) / q)
    return grid.bin(f[:, None] * v[None, :], np.full(q, 1.0 / q))


def rows_quantile_abs(grid: Grid, masses: np.ndarray, p: float) -> np.ndarray:
    """quantile_abs of each row of 1-D masses (M, n)."""
    c = grid.n // 2
    nat = np.roll(masses, c, axis=1)
    folded = np.empty((masses.shape[0], c + 1))
    folded[:, 0] = nat[:, c]
    folded[:, 1:c] = nat[:, c + 1:] + nat[:, c - 1:0:-1]
    folded[:, c] = nat[:, 0]
    cum = np.cumsum(folded, axis=1)
    target = p * cum[:, -1]
    k = np.minimum(np.argmax(cum >= target[:, None], axis=1), c)
    rows = np.arange(masses.shape[0])
    below = np.where(k > 0, cum[rows, np.maximum(k - 1, 0)], 0.0)
    lo_edge = np.where(k > 0, (k - 0.5) * grid.h, 0.0)
    hi_edge = (k + 0.5) * grid.h
    mass = folded[rows, k]
    frac = np.clip(np.where(mass > 0, (target - below) / np.where(mass > 0, mass, 1.0), 0.0), 0.0, 1.0)
    return lo_edge + frac * (hi_edge - lo_edge)


def rows_line_spectra(grid: Grid, v: np.ndarray, scale: Any) -> np.ndarray:
    """Spectra (M, n/2 + 1) of f v_m for scalars v (M,): uniform or normal, each at least 1e-6 cell wide."""
    edges = (np.append(grid.idx, grid.n // 2) - 0.5) * grid.h
    floor = 1e-6 * grid.h
    if scale.kind == "uniform":
        a = np.minimum(v * scale.low, v * scale.high)[:, None]
        width = np.maximum(np.abs(v) * (scale.high - scale.low), floor)[:, None]
        cdf = np.clip((edges[None, :] - a) / width, 0.0, 1.0)
    else:
        m = (v * scale.mean)[:, None]
        sd = np.maximum(np.abs(v) * scale.std, floor)[:, None]
        cdf = ndtr((edges[None, :] - m) / sd)
    return sfft.rfft(np.roll(np.diff(cdf, axis=1), -(grid.n // 2), axis=1), axis=1)
