"""Monte Carlo of a pointing budget: ensemble members drawn, integrated in time, each index's empirical quantile.

An ensemble member is one draw of every source's amplitude factor (its ``scale``: uniform or normal,
1 when absent) and one realisation of every noise source. Its pointing error e(t) (rad, the three
small angles of the linear model, or the 1-2-3 angles of the nonlinear one) is integrated over one
orbit plus the longest window and separation, on a grid fine enough for the windows, the orbit and
the plant's modes. The error indices are linear filters of e:

    APE(t) = e(t);  MPE(t) = (1/W) int_{t-W/2}^{t+W/2} e;  RPE = e - MPE;  PDE(t) = MPE(t + D) - MPE(t),

evaluated with the trapezoidal integral of e and linear interpolation (error O(dt^2)), per body axis
and, with a line of sight u, as the small-angle error of that direction |index x u|.

Linear model: the deterministic sources' steady periodic responses are exact (the budget's harmonics,
each times the member's factor); each noise source drives its own copy of the plant's reachable, stable
part (core.pointing.noise.noise_model: white noise of one-sided PSD S has the intensity Q = S / 2,
Markov noise adds its three states), discretised exactly over the grid step dt (Van Loan: Phi = e^{A dt},
Qd = int_0^dt e^{A s} G Q G^T e^{A^T s} ds) and started from its stationary covariance P (the Lyapunov
equation A P + P A^T + G Q G^T = 0), so every sample is a draw of the stationary process.

Nonlinear model (monte_carlo_nonlinear): the compiled simulator has no noise input, so each noise
source is a sum of sinusoids with random phases whose amplitudes match the PSD (the spectral
representation, Shinozuka): SINUSOIDS log-spaced bands from the plant's slowest to fastest
relevant frequency, one frequency drawn uniformly inside each band, amplitude sqrt(2 S(f) df) per
axis. Each sinusoid is one harmonic row of the simulator's tables (a non-integer multiple of n).

Statistics (probability p, confidence c, order statistics of iid samples, binomial):

* mixed: one instant per member, uniform over the orbit (iid over time and ensemble): the p-quantile
  of |index| and its distribution-free interval [x_(l), x_(u)], l and u from Binomial(N, p);
* ensemble: at each of INSTANTS instants of the orbit, the p-quantile over the members and its
  interval; the worst instant's (the interval is that of the worst instant's estimate);
* temporal: each member's p-quantile over the instants, the worst member's; the worst of N draws
  estimates the supremum of a bounded ensemble from below, so no interval is claimed (null).
"""

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy.linalg import expm
from scipy.stats import binom

from core.errors import InputError
from core.pointing.indices import IndexSpec
from core.pointing.noise import noise_model
from core.pointing.sources import RandomBodyTorque, UniformScale, scale_of, unscaled

INTERPRETATIONS = ("mixed", "temporal", "ensemble")
MODELS = ("linear", "nonlinear")
MAX_RUNS = 100_000
"""Most ensemble members of one Monte Carlo (count); the service's cost limit is usually tighter."""
INSTANTS = 256
"""Instants per orbit at which the temporal and ensemble statistics are taken (count)."""
STEPS_PER_ORBIT = 512
STEPS_PER_WINDOW = 16
STEPS_PER_MODE_PERIOD = 24
"""The grid step dt is the smallest of T / STEPS_PER_ORBIT, W_min / STEPS_PER_WINDOW and the fastest mode's
period (or a Markov corner's 1 / f_c) over STEPS_PER_MODE_PERIOD: the trapezoid's O(dt^2) error is then below
1e-3 of a window's mean and a mode's swing (dimensionless counts)."""
CHUNK = 256
"""Members integrated together (count): bounds the memory; the draws do not depend on it."""


@dataclass(frozen=True)
class MonteCarloIndex:
    """One index's empirical quantile at the probability, with its interval (rad; None where the runs are too
    few for the interval's end, or for the temporal interpretation)."""

    index: str
    window_s: float | None
    separation_s: float | None
    quantile_rad: tuple
    lower_rad: tuple | None
    upper_rad: tuple | None
    line_of_sight_rad: float | None
    line_of_sight_lower_rad: float | None
    line_of_sight_upper_rad: float | None


@dataclass(frozen=True)
class MonteCarloResult:
    """A Monte Carlo's indices (bounded) or why there is no number (bounded False, reason, source, mode)."""

    runs: int
    seed: int
    model: str
    interpretation: str
    probability: float
    confidence: float
    step_s: float
    duration_s: float
    bounded: bool
    indices: tuple = ()
    reason: str | None = None
    source: str | None = None
    mode: str | None = None
    method: str = ""
    failed_runs: int = 0


def quantile_interval(values: npt.ArrayLike, probability: float,
                      confidence: float) -> tuple[float, float | None, float | None]:
    """(estimate, lower, upper) of the p-quantile of iid samples (order statistics, distribution-free).

    estimate = x_(ceil(p N)); [x_(l), x_(u)] covers the quantile with probability >= confidence: with B the
    number of samples below the quantile, Binomial(N, p), l = B's quantile at (1 - c) / 2 and u = its
    quantile at (1 + c) / 2 plus one (1-based), so P(l <= B < u) >= c. An end beyond the samples is None
    (too few runs for it).
    """
    x = np.sort(np.asarray(values, dtype=float))
    n = x.size
    k = min(max(int(math.ceil(probability * n)), 1), n)
    a = 1.0 - confidence
    lo = int(binom.ppf(a / 2.0, n, probability))
    hi = int(binom.ppf(1.0 - a / 2.0, n, probability)) + 1
    return float(x[k - 1]), (float(x[lo - 1]) if lo >= 1 else None), (float(x[hi - 1]) if hi <= n else None)


def _window(ix: IndexSpec) -> float:
    return 0.0 if ix.window_s is None else float(ix.window_s)


def _separation(ix: IndexSpec) -> float:
    return 0.0 if ix.separation_s is None else float(ix.separation_s)


def grid_step(n_rad_s: float, indices: Sequence[IndexSpec], rates_rad_s: Sequence[float]) -> float:
    """The grid step dt (s) (see STEPS_PER_WINDOW): orbit, windows and the fastest rates (rad/s)."""
    dt = 2.0 * math.pi / n_rad_s / STEPS_PER_ORBIT
    for ix in indices:
        if ix.window_s is not None:
            dt = min(dt, _window(ix) / STEPS_PER_WINDOW)
    fastest = max([abs(r) for r in rates_rad_s] + [0.0])
    if fastest > 0.0:
        dt = min(dt, 2.0 * math.pi / fastest / STEPS_PER_MODE_PERIOD)
    return dt


def history_span(n_rad_s: float, indices: Sequence[IndexSpec]) -> tuple[float, float]:
    """(lead, duration) (s): instants run over [lead, lead + T); the history over [0, duration]."""
    lead = max([_window(ix) / 2.0 for ix in indices] + [0.0])
    tail = max([_separation(ix) + _window(ix) / 2.0 for ix in indices] + [0.0])
    return lead, lead + 2.0 * math.pi / n_rad_s + tail


def van_loan(a: np.ndarray, q: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(Phi, Qd) of x' = A x + G w over dt, q = G Q_w G^T (Van Loan 1978)."""
    m = a.shape[0]
    big = np.zeros((2 * m, 2 * m))
    big[:m, :m], big[:m, m:], big[m:, m:] = -a, q, a.T
    e = expm(big * dt)
    phi = e[m:, m:].T
    qd = phi @ e[:m, m:]
    return phi, 0.5 * (qd + qd.T)


def _sqrt_psd(p: np.ndarray) -> np.ndarray:
    """L with L L^T = P for a symmetric positive semi-definite P (eigen-decomposition; rounding clipped)."""
    w, v = np.linalg.eigh(0.5 * (p + p.T))
    return v * np.sqrt(np.clip(w, 0.0, None))


def noise_unbounded(plant: Any, noise: Any) -> tuple[str, str] | None:
    """(mode, reason) where a noise source drives a mode without stationary variance (core.pointing.noise)."""
    model = noise_model(plant, noise.psd_n2_m2_per_hz, noise.corner_frequency_hz)
    return None if model.bounded else (str(model.mode), str(model.reason))


def noise_histories(plant: Any, noise: Any, t: np.ndarray, rng: np.random.Generator, members: int) -> np.ndarray:
    """(members, len(t), 3) angle histories (rad) of the noise (core.pointing.sources.RandomBodyTorque):
    stationary from the first sample, exact discretisation (Van Loan) of its reachable, stable part
    (core.pointing.noise.noise_model: z' = a z + g w, g Q g^T = -(a P + P a^T) from its covariance P)."""
    model = noise_model(plant, noise.psd_n2_m2_per_hz, noise.corner_frequency_hz)
    out = np.zeros((members, t.size, 3))
    if model.covariance.size == 0:
        return out
    a, c, p = model.a, model.c, model.covariance
    phi, qd = van_loan(a, -(a @ p + p @ a.T), float(t[1] - t[0]))
    lq = _sqrt_psd(qd)
    x = _sqrt_psd(p) @ rng.standard_normal((a.shape[0], members))
    out[:, 0] = (c @ x).T
    for j in range(1, t.size):
        x = phi @ x + lq @ rng.standard_normal((a.shape[0], members))
        out[:, j] = (c @ x).T
    return out


def index_values(e: np.ndarray, t: np.ndarray, spec: IndexSpec, at_s: np.ndarray) -> np.ndarray:
    """The index of histories e (M, J, 3) on the even grid t (J,) at times at_s (M, K) (s): (M, K, 3) (rad)."""
    dt = float(t[1] - t[0])
    cum = np.concatenate([np.zeros_like(e[:, :1]), np.cumsum(0.5 * (e[:, 1:] + e[:, :-1]) * dt, axis=1)], axis=1)

    def interp(f, s):
        u = np.clip((s - t[0]) / dt, 0.0, t.size - 1.000001)
        j = np.floor(u).astype(int)
        w = (u - j)[..., None]
        rows = np.arange(f.shape[0])[:, None]
        return f[rows, j] * (1.0 - w) + f[rows, j + 1] * w

    def mean(s):
        half = _window(spec) / 2.0
        return (interp(cum, s + half) - interp(cum, s - half)) / _window(spec)

    if spec.index == "ape":
        return interp(e, at_s)
    if spec.index == "mpe":
        return mean(at_s)
    if spec.index == "rpe":
        return interp(e, at_s) - mean(at_s)
    return mean(at_s + _separation(spec)) - mean(at_s)


def magnitudes(v: np.ndarray, line_of_sight: np.ndarray | None) -> np.ndarray:
    """(..., 4): |v_x|, |v_y|, |v_z| and the line of sight's error |v x u| (NaN without u) (rad)."""
    los = (np.linalg.norm(np.cross(v, line_of_sight), axis=-1) if line_of_sight is not None
           else np.full(v.shape[:-1], np.nan))
    return np.concatenate([np.abs(v), los[..., None]], axis=-1)


def check_request(indices: Sequence[IndexSpec], probability: float, interpretation: str, runs: int,
                  confidence: float) -> None:
    """Raise InputError for indices, an interpretation, probability, confidence or run count out of range."""
    if interpretation not in INTERPRETATIONS:
        raise InputError(f"interpretation must be one of {', '.join(INTERPRETATIONS)}, found {interpretation!r}")
    if not 0.0 < float(probability) < 1.0:
        raise InputError(f"probability must be in (0, 1), found {probability!r}")
    if not 0.0 < float(confidence) < 1.0:
        raise InputError(f"confidence must be in (0, 1), found {confidence!r}")
    if isinstance(runs, bool) or not isinstance(runs, (int, np.integer)) or not 2 <= runs <= MAX_RUNS:
        raise InputError(f"runs must be an integer from 2 to {MAX_RUNS}, found {runs!r}")
    if not indices or not all(isinstance(ix, IndexSpec) for ix in indices):
        raise InputError("indices must be core.pointing.indices.IndexSpec objects (index_spec), at least one")


class Statistics:
    """Collects |index| samples chunk by chunk and reduces them under the interpretation."""

    def __init__(self, specs: Sequence[IndexSpec], runs: int, instants: int, interpretation: str):
        self.specs = tuple(specs)
        self.interpretation = interpretation
        # the ensemble interpretation keeps every instant of every member: float32 (7 digits, far inside the
        # sampling error of any feasible run count) halves that memory
        ensemble = interpretation == "ensemble"
        shape = (len(specs), runs, instants, 4) if ensemble else (len(specs), runs, 4)
        self.samples = np.empty(shape, dtype=np.float32 if ensemble else np.float64)

    def add(self, start: int, e: np.ndarray, t: np.ndarray, instants_s: np.ndarray, mixed_s: np.ndarray,
            u: np.ndarray | None, probability: float) -> None:
        stop = start + e.shape[0]
        at = np.broadcast_to(instants_s, (e.shape[0], instants_s.size))
        for i, spec in enumerate(self.specs):
            if self.interpretation == "mixed":
                self.samples[i, start:stop] = magnitudes(index_values(e, t, spec, mixed_s[:, None]), u)[:, 0]
                continue
            inst = magnitudes(index_values(e, t, spec, at), u)
            if self.interpretation == "ensemble":
                self.samples[i, start:stop] = inst
            else:
                self.samples[i, start:stop] = np.quantile(inst, probability, axis=1, method="inverted_cdf")

    def reduce(self, probability: float, confidence: float, keep: np.ndarray, with_los: bool) -> tuple:
        out = []
        for i, spec in enumerate(self.specs):
            q, lo, hi = [], [], []
            for col in range(4):
                if self.interpretation == "mixed":
                    est, low, up = quantile_interval(self.samples[i, keep, col], probability, confidence)
                elif self.interpretation == "ensemble":
                    per = [quantile_interval(self.samples[i, keep, k, col], probability, confidence)
                           for k in range(self.samples.shape[2])]
                    est, low, up = max(per, key=lambda r: r[0])
                else:
                    est, low, up = float(np.max(self.samples[i, keep, col])), None, None
                q.append(est)
                lo.append(low)
                hi.append(up)
            out.append(MonteCarloIndex(
                spec.index, spec.window_s, spec.separation_s, tuple(q[:3]),
                None if any(v is None for v in lo[:3]) else tuple(lo[:3]),
                None if any(v is None for v in hi[:3]) else tuple(hi[:3]),
                q[3] if with_los else None, lo[3] if with_los else None, hi[3] if with_los else None))
        return tuple(out)


def grid(plant: Any, indices: Sequence[IndexSpec], noises: Sequence[Any],
         seed: int) -> tuple[np.random.Generator, np.ndarray, float, float, np.ndarray]:
    """(generator, t (s), lead (s), period (s), instants (s)) of a Monte Carlo: the even history grid, the
    orbit of instants from lead, and the generator seeded with seed."""
    n = plant.mean_motion_rad_s
    rates = [float(np.max(np.abs(lam))) for _, lam, *_ in plant.modes if np.size(lam)]
    rates += [2.0 * math.pi * nz.corner_frequency_hz for nz in noises if nz.corner_frequency_hz]
    dt = grid_step(n, indices, rates)
    lead, duration = history_span(n, indices)
    steps = int(math.ceil(duration / dt))
    t = np.arange(steps + 1) * (duration / steps)
    period = 2.0 * math.pi / n
    return np.random.default_rng(int(seed)), t, lead, period, lead + np.arange(INSTANTS) * (period / INSTANTS)


def unbounded_noise(plant: Any, models: Sequence[Any]) -> tuple[str, str, str] | None:
    """(source name, mode, reason) of the first noise source without a stationary variance, else None."""
    for d in models:
        nominal = unscaled(d)
        if isinstance(nominal, RandomBodyTorque):
            bad = noise_unbounded(plant, nominal)
            if bad is not None:
                return (str(getattr(d, "name", "")),) + bad
    return None


def monte_carlo(plant: Any, budget: Any, models: Sequence[Any], indices: Sequence[IndexSpec], probability: float,
                interpretation: str, runs: int, seed: int, line_of_sight: npt.ArrayLike | None = None,
                confidence: float = 0.95, axes_dcm: npt.ArrayLike | None = None) -> MonteCarloResult:
    """The linear model's Monte Carlo (see the module docstring).

    plant : core.pointing.budget.LinearPlant.  budget : its PointingBudget of the models (sources in order, then
    eccentricity, which has no scale).  models : the disturbance models (core.pointing.sources: scaled or not,
    RandomBodyTorque noise).  indices : IndexSpec each.  probability, confidence : in (0, 1).  line_of_sight :
    (3,) unit vector in the reported axes or None.  runs : members (count).  seed : the generator's.
    axes_dcm : (3, 3) or None  The reported axes: e = axes_dcm @ e_plant (structure axes: D^T).
    Draw order: every source's factors (in the budget's order, all members at once), the mixed instants, then
    the noise realisations chunk by chunk (CHUNK members, noise source by noise source).
    """
    indices = tuple(indices)
    check_request(indices, probability, interpretation, runs, confidence)
    bad = unbounded_noise(plant, models)
    if bad is not None:
        return MonteCarloResult(int(runs), int(seed), "linear", interpretation, float(probability),
                                float(confidence), math.nan, math.nan, False, (), bad[2], bad[0], bad[1])
    bad_source = next((s for s in budget.sources if not s.bounded), None)
    if bad_source is not None:
        return MonteCarloResult(int(runs), int(seed), "linear", interpretation, float(probability),
                                float(confidence), math.nan, math.nan, False, (), bad_source.reason, bad_source.name,
                                bad_source.resonant_mode)
    from core.pointing.budget import angles_at  # the budget's harmonic sum (rad)

    noises = [unscaled(d) for d in models if isinstance(unscaled(d), RandomBodyTorque)]
    u = None if line_of_sight is None else np.asarray(line_of_sight, dtype=float)
    rng, t, lead, period, instants = grid(plant, indices, noises, seed)
    n = plant.mean_motion_rad_s
    scales = [scale_of(d) for d in models] + [None] * (len(budget.sources) - len(models))
    shapes, factors, noise_factors = [], [], []
    for s, sc, d in zip(budget.sources, scales, list(models) + [None] * len(budget.sources), strict=False):
        if sc is None:
            f = np.ones(runs)
        elif isinstance(sc, UniformScale):
            f = rng.uniform(sc.low, sc.high, runs)
        else:
            f = rng.normal(sc.mean, sc.std, runs)
        if d is not None and isinstance(unscaled(d), RandomBodyTorque):
            noise_factors.append((unscaled(d), f))
        else:
            shapes.append(angles_at(s, t, n))
            factors.append(f)
    shape = np.stack(shapes) if shapes else np.zeros((0, t.size, 3))
    factor = np.stack(factors) if factors else np.zeros((0, runs))
    mixed_s = lead + rng.uniform(0.0, period, runs)
    stats = Statistics(indices, runs, INSTANTS, interpretation)
    for start in range(0, runs, CHUNK):
        stop = min(runs, start + CHUNK)
        e = np.einsum("sm,sjk->mjk", factor[:, start:stop], shape)
        for nz, f in noise_factors:
            e += f[start:stop, None, None] * noise_histories(plant, nz, t, rng, stop - start)
        if axes_dcm is not None:
            e = e @ np.asarray(axes_dcm, dtype=float).T
        stats.add(start, e, t, instants, mixed_s[start:stop], u, probability)
    return MonteCarloResult(
        int(runs), int(seed), "linear", interpretation, float(probability), float(confidence), float(t[1] - t[0]),
        float(t[-1]), True, stats.reduce(probability, confidence, np.ones(runs, dtype=bool), u is not None),
        method="linear model: each member's factors times the sources' exact steady harmonics; noise by exact "
               "discretisation (Van Loan) from its stationary covariance; indices by trapezoidal window means")
