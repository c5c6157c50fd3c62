"""Ensemble members of a disturbance set: amplitude factors and noise as sinusoids, for the nonlinear simulator.

The compiled simulator (core.simulation.nonlinear) takes deterministic torque tables only. A member of an
ensemble is therefore a deterministic disturbance set: every source times its drawn amplitude
factor (core.pointing.sources.scaled_member), and every noise source replaced by one realisation of
its spectral representation (Shinozuka 1972; Shinozuka and Deodatis 1991): the band [f_lo, f_hi]
cut into ``count`` log-spaced bands, one frequency f_j drawn uniformly inside band j, and the torque
sqrt(2 df_j) sum_m L_m cos(w_j t + phi_jm) with L L^T = S(f_j) (the PSD matrix; its columns L_m per
axis for a diagonal S) and independent uniform phases phi_jm, as one harmonic row
cos_n_m cos(w_j t) + sin_n_m sin(w_j t) of the simulator's tables (w_j / n need not be an integer).
Its variance in expectation is the PSD's integral over the band, exactly; for a linear response
with gain |H|, E[sum_j S(f_j) |H(f_j)|^2 df_j] = int S |H|^2 df over the band, exactly, because
f_j is uniform in its band. Outside [f_lo, f_hi] the noise is left out.

Members are reproducible from (seed, member): :func:`member_generator` seeds numpy's generator
with both, so a sweep's run gets the same draws on any worker and in any chunk.
"""

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from core.disturbances.models import HarmonicTorque
from core.errors import InputError
from core.pointing.sources import RandomBodyTorque, scale_of, scaled_member, unscaled

SINUSOIDS = 48
"""Sinusoids per noise source (count): 48 log-spaced bands over the default span are ~15 per decade."""
LOW_BAND_OVER_N = 0.05
HIGH_BAND_OVER_N = 30.0
"""Default band of the representation, in units of the mean motion n: from 0.05 n to 30 n (rad/s), which holds
the gravity-gradient modes (below 2 n) with room on both sides (dimensionless)."""
ENSEMBLE_STREAM = 0x5CA1E
"""The third word of a member's generator seed: keeps its draws apart from any other use of (seed, run)."""


def member_generator(seed: int, member: int) -> np.random.Generator:
    """The generator of one member's draws, from (seed, member) alone."""
    return np.random.default_rng([int(seed), int(member), ENSEMBLE_STREAM])


def noise_sinusoids(noise: RandomBodyTorque, rng: np.random.Generator, n_rad_s: float,
                    band_rad_s: tuple[float, float] | None = None, count: int = SINUSOIDS) -> list[HarmonicTorque]:
    """One realisation of the noise as ``count`` body-axis harmonic torques (see the module docstring).

    band_rad_s : (w_lo, w_hi) (rad/s); default (LOW_BAND_OVER_N n, HIGH_BAND_OVER_N n). Each returned
    HarmonicTorque has a real ``harmonic`` w_j / n (the simulator's tables take any multiple of n).
    """
    lo, hi = band_rad_s or (LOW_BAND_OVER_N * n_rad_s, HIGH_BAND_OVER_N * n_rad_s)
    if not 0.0 < lo < hi:
        raise InputError(f"the noise band must have 0 < low < high, found {lo!r} to {hi!r} rad/s")
    edges = np.geomspace(lo, hi, int(count) + 1) / (2.0 * math.pi)  # Hz
    f = rng.uniform(edges[:-1], edges[1:])
    phase = rng.uniform(0.0, 2.0 * math.pi, (f.size, 3))
    s = np.asarray(noise.psd_n2_m2_per_hz, dtype=float)
    w, v = np.linalg.eigh(0.5 * (s + s.T))
    root = v * np.sqrt(np.clip(w, 0.0, None))  # L L^T = S at f = 0
    fc = noise.corner_frequency_hz
    out = []
    for j in range(f.size):
        shape = 1.0 if fc is None else 1.0 / math.sqrt(1.0 + (f[j] / fc) ** 2)
        amp = root * (shape * math.sqrt(2.0 * (edges[j + 1] - edges[j])))  # (3, 3) N m, column m
        # L_m cos(w t + phi) = L_m cos(phi) cos(w t) - L_m sin(phi) sin(w t); the harmonic is w / n, real: the
        # simulator's tables take any multiple of n (the budget's orbit harmonics are the integer ones)
        out.append(HarmonicTorque(float(2.0 * math.pi * f[j] / n_rad_s), amp @ np.cos(phase[j]),  # type: ignore[arg-type]
                                  -(amp @ np.sin(phase[j])), "body", f"{noise.name} sinusoid {j}"))
    return out


def draw_factor(scale: Any, rng: np.random.Generator) -> float:
    """One amplitude factor (dimensionless): 1 without a scale, else uniform (low, high) or normal (mean, std)."""
    if scale is None:
        return 1.0
    if scale.kind == "uniform":
        return float(rng.uniform(scale.low, scale.high))
    return float(rng.normal(scale.mean, scale.std))


def member_disturbances(models: Sequence[Any], rng: np.random.Generator, n_rad_s: float,
                        band_rad_s: tuple[float, float] | None = None,
                        count: int = SINUSOIDS) -> tuple[list[Any], np.ndarray]:
    """(deterministic models, factors) of one member of the models (core.pointing.sources: scaled or not,
    noise or not): every factor drawn first (1 where no scale), then every noise source's sinusoids (times
    its factor)."""
    factors = np.array([draw_factor(scale_of(d), rng) for d in models])
    out: list[Any] = []
    for d, f in zip(models, factors, strict=True):
        nominal = unscaled(d)
        if isinstance(nominal, RandomBodyTorque):
            out.extend(scaled_member(h, f) for h in noise_sinusoids(nominal, rng, n_rad_s, band_rad_s, count))
        else:
            out.append(nominal if f == 1.0 else scaled_member(nominal, f))
    return out, factors


def is_ensemble(models: Sequence[Any]) -> bool:
    """Any model with a scale, or any torque noise: its members differ."""
    return any(scale_of(d) is not None or isinstance(unscaled(d), RandomBodyTorque) for d in models)
