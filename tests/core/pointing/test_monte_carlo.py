"""core.pointing.monte_carlo and core.pointing.ensemble against independent computations: the spectral integral of
the noise, a direct moving mean, order statistics of known distributions, the PSD's integral, chunk independence."""

import math

import numpy as np
import pytest
from scipy.special import erfinv

from core.disturbances import models as dist
from core.orbit import circular_orbit
from core.pointing.budget import design_plant, pointing_budget
from core.pointing.ensemble import member_disturbances, member_generator, noise_sinusoids
from core.pointing.indices import index_spec
from core.pointing.monte_carlo import index_values, monte_carlo, quantile_interval
from core.pointing.noise import spectral_covariance
from core.pointing.sources import random_body_torque, scale_distribution, with_scale

ORBIT = circular_orbit(altitude_m=500e3)
MOMENTS = [100.0, 200.0, 250.0]
PLANT = design_plant(MOMENTS, ORBIT.mean_motion_rad_s, [0.05, 0.05, 0.05])
NOISE = random_body_torque([1e-10, 4e-10, 1e-10], name="noise")
CONFIDENCE = 0.999
"""Level of the intervals checked below: each holds the true value but with probability 1e-3 (fixed seeds)."""


def test_the_interval_holds_a_known_quantile_at_its_rate():
    """Uniform samples: the p-quantile is p. Over 400 seeds the 90 % interval misses it in at most ~10 %
    (binomial: 40 expected at most; 60 is beyond 3 sigma of the worst case), and never more often."""
    rng = np.random.default_rng(1)
    misses = 0
    for _ in range(400):
        _, lo, hi = quantile_interval(rng.uniform(size=300), 0.9, 0.9)
        misses += not (lo <= 0.9 <= hi)
    assert misses <= 60


def test_too_few_runs_give_no_upper_end():
    est, lo, hi = quantile_interval(np.arange(10.0), 0.9973, 0.95)
    assert est == 9.0 and hi is None


def test_window_filters_match_a_direct_moving_mean():
    """index_values' trapezoidal window means against the mean of a densely sampled history of the same signal
    (1e-3 of the signal: the grid is 1/64 of the window, the error O(dt^2))."""
    t = np.linspace(0.0, 2000.0, 4001)
    w = 2.0 * math.pi / 300.0
    e = np.stack([np.sin(w * t), np.cos(0.3 * w * t), 0.5 + 0.0 * t], axis=-1)[None]
    at = np.array([[400.0, 777.7, 1200.0]])
    window, sep = 120.0, 350.0

    def direct_mean(c):
        s = np.linspace(c - window / 2, c + window / 2, 20001)
        return np.stack([np.sin(w * s), np.cos(0.3 * w * s), 0.5 + 0.0 * s], axis=-1).mean(axis=0)

    mpe = np.array([direct_mean(c) for c in at[0]])
    ape = np.stack([np.sin(w * at[0]), np.cos(0.3 * w * at[0]), 0.5 + 0.0 * at[0]], axis=-1)
    pde = np.array([direct_mean(c + sep) for c in at[0]]) - mpe
    for name, want in (("ape", ape), ("mpe", mpe), ("rpe", ape - mpe), ("pde", pde)):
        spec = index_spec(name, None if name == "ape" else window, sep if name == "pde" else None)
        np.testing.assert_allclose(index_values(e, t, spec, at)[0], want, atol=1e-3)


def test_noise_quantiles_agree_with_the_spectral_integral():
    """White noise alone: APE and RPE per axis are Gaussian with the variance of the spectral integral of the
    filtered response (quadrature, no Lyapunov equation), so |index| has the quantile sigma sqrt(2) erfinv(p)."""
    p = 0.9
    specs = [index_spec("ape"), index_spec("rpe", 60.0)]
    budget = pointing_budget(MOMENTS, ORBIT, [NOISE], plant=PLANT)
    mc = monte_carlo(PLANT, budget, [NOISE], specs, p, "mixed", 3000, 11, confidence=CONFIDENCE)
    assert mc.bounded
    for spec, ix in zip(specs, mc.indices, strict=True):
        sigma = np.sqrt(np.diag(spectral_covariance(PLANT, NOISE.psd_n2_m2_per_hz, None, spec)))
        want = sigma * math.sqrt(2.0) * erfinv(p)
        for lo, w, hi in zip(ix.lower_rad, want, ix.upper_rad, strict=True):
            assert lo <= w <= hi, (spec.index, lo, w, hi)


def test_a_uniform_bias_alone_has_its_quantile_exactly():
    """A constant torque with a uniform factor in [0.5, 1.5]: |e_z| = f |b| is uniform, its p-quantile
    (0.5 + p) |b|; the empirical one is inside its interval."""
    leak = with_scale(dist.constant_torque([0.0, 0.0, 1e-7], name="leak"),
                      scale_distribution("uniform", low=0.5, high=1.5))
    budget = pointing_budget(MOMENTS, ORBIT, [leak], plant=PLANT)
    b = abs(budget.sources[0].static_rad[2])
    mc = monte_carlo(PLANT, budget, [leak], [index_spec("ape")], 0.9, "mixed", 2000, 5, confidence=CONFIDENCE)
    ix = mc.indices[0]
    assert ix.lower_rad[2] <= 1.4 * b <= ix.upper_rad[2]
    assert ix.quantile_rad[0] == 0.0 and ix.quantile_rad[1] == 0.0


def test_temporal_takes_the_worst_member_from_below():
    """Temporal, a uniform bias factor: the worst of N members is at most the supremum 1.5 |b| and near it."""
    leak = with_scale(dist.constant_torque([0.0, 0.0, 1e-7], name="leak"),
                      scale_distribution("uniform", low=0.5, high=1.5))
    budget = pointing_budget(MOMENTS, ORBIT, [leak], plant=PLANT)
    b = abs(budget.sources[0].static_rad[2])
    ix = monte_carlo(PLANT, budget, [leak], [index_spec("ape")], 0.9, "temporal", 200, 5).indices[0]
    assert 1.45 * b <= ix.quantile_rad[2] <= 1.5 * b * (1 + 1e-9)
    assert ix.lower_rad is None and ix.upper_rad is None


def test_noise_on_an_undamped_mode_is_unbounded_with_its_name():
    plant = design_plant(MOMENTS, ORBIT.mean_motion_rad_s)
    budget = pointing_budget(MOMENTS, ORBIT, [NOISE], plant=plant)
    mc = monte_carlo(plant, budget, [NOISE], [index_spec("ape")], 0.9, "mixed", 10, 0)
    assert not mc.bounded and mc.source == "noise" and mc.mode and mc.indices == ()


def test_the_sinusoids_carry_the_psd_over_their_band():
    """Sum over the sinusoids of amplitude^2 / 2 per axis is the PSD's integral over the band, in expectation (the
    frequencies are drawn inside log bands); over 200 draws within 5 % (the draws' spread is ~2 %)."""
    n = ORBIT.mean_motion_rad_s
    lo, hi = 0.05 * n, 30.0 * n
    markov = random_body_torque([1e-10, 4e-10, 0.0], corner_frequency_hz=2.0 * n / (2.0 * math.pi))
    fc = markov.corner_frequency_hz
    f1, f2 = lo / (2 * math.pi), hi / (2 * math.pi)
    want = np.array([1e-10, 4e-10, 0.0]) * fc * (math.atan(f2 / fc) - math.atan(f1 / fc))
    got = np.zeros(3)
    for seed in range(200):
        rows = noise_sinusoids(markov, member_generator(seed, 0), n, (lo, hi))
        got += sum(0.5 * (np.asarray(h.cos_n_m) ** 2 + np.asarray(h.sin_n_m) ** 2) for h in rows)
    np.testing.assert_allclose(got / 200, want, rtol=0.05, atol=1e-30)


def test_members_depend_on_the_seed_and_the_member_alone():
    leak = with_scale(dist.constant_torque([0.0, 0.0, 1e-7], name="leak"),
                      scale_distribution("normal", mean=1.0, std=0.2))
    models = [leak, NOISE]
    n = ORBIT.mean_motion_rad_s
    a, fa = member_disturbances(models, member_generator(3, 17), n)
    b, fb = member_disturbances(models, member_generator(3, 17), n)
    c, fc = member_disturbances(models, member_generator(3, 18), n)
    assert fa.tolist() == fb.tolist() and fa[0] != fc[0] and fa[1] == 1.0
    assert len(a) == 1 + 48 and np.array_equal(a[5].cos_n_m, b[5].cos_n_m)
    assert a[0].torque_n_m[2] == pytest.approx(1e-7 * fa[0], rel=1e-15)
