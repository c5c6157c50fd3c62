"""Quantiles of |sum of terms| on the grid against closed forms, quadrature and brute-force sampling."""

import math

import numpy as np
import pytest
from scipy import integrate, optimize, stats

from core.pointing.distributions import Term, quantile
from core.pointing.sources import NormalScale, UniformScale

P = 0.9973
GRID = 2e-4
"""The grid's quantile error, relative: cells of 2 L / 16384 (L the support, at most ~4x the quantile), binned
mean-preservingly, so the error is a fraction of a cell, ~1e-4 of the quantile; 2e-4 leaves slack."""
GRID_2D = 3e-3
"""The 2-D grid (256 cells a side, L up to ~4x the quantile): ~1 % of the quantile per cell, binned
mean-preservingly (bilinear), so a fraction of a cell: 3e-3."""
GRID_2D_SMOOTH = 5e-4
"""With Gaussian noise a few cells wide the variance the 2-D grid adds is taken back from the noise (Sheppard's
correction): what is left is of fourth order in the cell, ~1e-4 of the quantile here."""


def term(bias=0.0, harmonics=(), cov=0.0, scale=None, name="s"):
    """A scalar term: bias + sum Re(a e^{i k theta}) for (k, a) in harmonics, noise variance cov."""
    ks = np.array([k for k, _ in harmonics], dtype=np.int64)
    amps = np.array([[a] for _, a in harmonics], dtype=complex).reshape(-1, 1)
    return Term(name, np.array([float(bias)]), ks, amps, np.array([[float(cov)]]), scale)


def batch_quantile(samples, p, batches=20):
    """Quantile and its standard error from the spread of batch quantiles (independent batches)."""
    q = float(np.quantile(samples, p))
    parts = np.array([np.quantile(b, p) for b in np.array_split(samples, batches)])
    return q, float(np.std(parts, ddof=1) / math.sqrt(batches))


def test_gaussian_quantile_is_n_p_sigma():
    sigma = 2e-4
    n_p = math.sqrt(2.0) * float(__import__("scipy.special").special.erfinv(P))
    assert quantile([term(cov=sigma**2)], P) == pytest.approx(n_p * sigma, rel=GRID)
    assert n_p == pytest.approx(3.0, abs=1e-3)


def test_gaussian_with_a_bias_against_its_folded_cdf():
    mu, sigma = 3e-4, 2e-4
    exact = optimize.brentq(lambda q: stats.norm.cdf(q, mu, sigma) - stats.norm.cdf(-q, mu, sigma) - P, 0, 1e-2,
                            xtol=1e-16)
    assert quantile([term(bias=mu), term(cov=sigma**2)], P) == pytest.approx(exact, rel=GRID)


@pytest.mark.parametrize("p", [0.5, 0.9, 0.9973])
def test_a_sinusoid_follows_the_arcsine_law(p):
    """|A sin theta| over uniform theta: P(|X| <= q) = (2 / pi) asin(q / A), so q = A sin(pi p / 2)."""
    a = 1e-3
    got = quantile([term(harmonics=[(3, a * (0.6 - 0.8j))])], p)
    assert got == pytest.approx(a * math.sin(math.pi * p / 2.0), rel=GRID)


@pytest.mark.parametrize("p", [0.5, 0.9973])
def test_uniform_bias(p):
    """f b with f uniform in [0.5, 2]: |X| uniform in [0.5 b, 2 b], q = b (0.5 + 1.5 p)."""
    b = 1e-3
    got = quantile([term(bias=b, scale=UniformScale(0.5, 2.0))], p)
    assert got == pytest.approx(b * (0.5 + 1.5 * p), rel=GRID)


def test_uniform_bias_about_zero_folds():
    """f uniform in [-1, 3] times b: P(|X| <= q) = (2 q) / (4 b) for q <= b, then (q + b) / (4 b)."""
    b = 1e-3
    got = quantile([term(bias=b, scale=UniformScale(-1.0, 3.0))], 0.9)
    assert got == pytest.approx(b * (4 * 0.9 - 1.0), rel=GRID)


def test_normal_bias():
    b, s = 1e-3, 0.2
    exact = optimize.brentq(lambda q: stats.norm.cdf(q, b, s * b) - stats.norm.cdf(-q, b, s * b) - P, 0, 1, xtol=1e-16)
    assert quantile([term(bias=b, scale=NormalScale(1.0, s))], P) == pytest.approx(exact, rel=GRID)


def test_harmonics_of_two_sources_are_phase_locked():
    """Two sources at the same harmonic, opposite in phase, cancel: the quantile is that of their difference,
    not of two independent arcsine laws."""
    a = 1e-3
    got = quantile([term(harmonics=[(1, a)]), term(harmonics=[(1, -0.75 * a)])], P)
    assert got == pytest.approx(0.25 * a * math.sin(math.pi * P / 2.0), rel=GRID)


# --- the three interpretations on a bias + harmonic + noise case ------------------------------------------

B, A1, A2, SIGMA = 1e-3, 6e-4, 2e-4, 1.5e-4
SCALE = UniformScale(0.5, 1.5)


def case_terms():
    """A scaled source with a bias and a harmonic (its factor couples them), an unscaled second harmonic, noise."""
    return [term(bias=B, harmonics=[(1, A1)], scale=SCALE, name="scaled"), term(harmonics=[(2, -1j * A2)]),
            term(cov=SIGMA**2, name="noise")]


def case_mean(theta, f):
    return f * (B + A1 * np.cos(theta)) + A2 * np.sin(2 * theta)


def conditional(q, theta, f):
    """P(|X| <= q | theta, f): the noise is Gaussian."""
    m = case_mean(theta, f)
    return stats.norm.cdf((q - m) / SIGMA) - stats.norm.cdf((-q - m) / SIGMA)


F_NODES, F_WEIGHTS = np.polynomial.legendre.leggauss(64)
F_NODES = SCALE.mean + 0.5 * (SCALE.high - SCALE.low) * F_NODES
F_WEIGHTS = 0.5 * F_WEIGHTS


def test_mixed_against_quadrature_and_sampling():
    theta = 2 * np.pi * np.arange(2048) / 2048  # trapezoid rule: exact to rounding for this smooth periodic integrand

    def cdf(q):
        return float(np.mean(conditional(q, theta[:, None], F_NODES[None, :]) @ F_WEIGHTS))

    exact = optimize.brentq(lambda q: cdf(q) - P, 0, 1e-2, xtol=1e-15)
    got = quantile(case_terms(), P, "mixed")
    assert got == pytest.approx(exact, rel=GRID)
    rng = np.random.default_rng(7)
    n = 2_000_000
    x = case_mean(rng.uniform(0, 2 * np.pi, n), rng.uniform(0.5, 1.5, n)) + SIGMA * rng.standard_normal(n)
    q, se = batch_quantile(np.abs(x), P)
    assert abs(got - q) <= 5 * se  # five standard errors of the sampled quantile


def test_temporal_is_the_worst_member_over_time():
    theta = 2 * np.pi * np.arange(4096) / 4096

    def member(f):
        return optimize.brentq(lambda q: float(np.mean(conditional(q, theta, f))) - P, 0, 1e-2, xtol=1e-15)

    worst = max(member(f) for f in np.linspace(0.5, 1.5, 21))
    assert worst == pytest.approx(member(1.5), rel=1e-12)  # the corner is the worst member here
    got = quantile(case_terms(), P, "temporal")
    assert got == pytest.approx(worst, rel=GRID)
    rng = np.random.default_rng(5)  # brute force: the worst member's history sampled over time and noise
    n = 2_000_000
    q, se = batch_quantile(np.abs(case_mean(rng.uniform(0, 2 * np.pi, n), 1.5) + SIGMA * rng.standard_normal(n)), P)
    assert abs(got - q) <= 5 * se


def test_ensemble_is_the_worst_instant_over_the_ensemble():
    def at(theta):
        return optimize.brentq(lambda q: float(conditional(q, theta, F_NODES) @ F_WEIGHTS) - P, 0, 1e-2, xtol=1e-15)

    grid = np.linspace(0, 2 * np.pi, 721)
    j = int(np.argmax([at(t) for t in grid]))
    res = optimize.minimize_scalar(lambda t: -at(t), bounds=(grid[j] - 0.01, grid[j] + 0.01), method="bounded",
                                   options={"xatol": 1e-10})
    got = quantile(case_terms(), P, "ensemble")
    assert got == pytest.approx(-res.fun, rel=GRID)
    rng = np.random.default_rng(3)  # brute force: the ensemble sampled at that instant
    n = 2_000_000
    x = case_mean(res.x, rng.uniform(0.5, 1.5, n)) + SIGMA * rng.standard_normal(n)
    q, se = batch_quantile(np.abs(x), P)
    assert abs(got - q) <= 5 * se


def test_interpretations_order_for_this_case():
    """Pooling over time and ensemble lets the rare worst combination fall outside p: mixed is below both."""
    mixed, temporal, ensemble = (quantile(case_terms(), P, i) for i in ("mixed", "temporal", "ensemble"))
    assert mixed < temporal and mixed < ensemble


# --- line of sight: a planar distribution ---------------------------------------------------------------


def test_line_of_sight_against_sampling():
    cov = np.array([[4e-8, 1e-8], [1e-8, 1e-8]])
    t1 = Term("bias", np.array([3e-4, -1e-4]), np.zeros(0, dtype=np.int64), np.zeros((0, 2), complex),
              np.zeros((2, 2)), UniformScale(0.5, 1.5))
    t2 = Term("h", np.zeros(2), np.array([1]), np.array([[2e-4, 1e-4j]]), np.zeros((2, 2)))
    t3 = Term("noise", np.zeros(2), np.zeros(0, dtype=np.int64), np.zeros((0, 2), complex), cov)
    got = quantile([t1, t2, t3], P)
    rng = np.random.default_rng(11)
    n = 2_000_000
    th = rng.uniform(0, 2 * np.pi, n)
    f = rng.uniform(0.5, 1.5, n)
    x = f * 3e-4 + 2e-4 * np.cos(th)
    y = -f * 1e-4 - 1e-4 * np.sin(th)
    z = rng.multivariate_normal(np.zeros(2), cov, n)
    q, se = batch_quantile(np.hypot(x + z[:, 0], y + z[:, 1]), P)
    assert abs(got - q) <= 5 * se + GRID_2D * q  # sampling error and the 2-D grid's


def test_line_of_sight_of_a_circular_motion_is_its_radius():
    t = Term("circle", np.zeros(2), np.array([1]), np.array([[1e-3, -1e-3j]]), np.zeros((2, 2)))
    assert quantile([t], P) == pytest.approx(1e-3, rel=GRID_2D)


def test_no_error_is_zero():
    assert quantile([term()], P) == 0.0
    assert quantile([], P) == 0.0


def test_quadrature_check_is_itself_sound():
    """The reference CDF integrates to the right mass (guards the test's own quadrature)."""
    val = integrate.quad(lambda th: float(conditional(1.0, th, F_NODES) @ F_WEIGHTS), 0, 2 * np.pi)[0] / (2 * np.pi)
    assert val == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("interpretation", ["mixed", "temporal", "ensemble"])
def test_a_fixed_bias_is_its_size_in_every_interpretation(interpretation):
    assert quantile([term(bias=-2e-4)], P, interpretation) == pytest.approx(2e-4, rel=1e-12)


def test_noise_far_narrower_than_the_bias_adds_exactly():
    """The worst member f = 1.5 of a scaled bias plus noise 1e-6 of it: 1.5 b + a Gaussian's tail, not a cell off."""
    b, sigma = 1e-3, 1e-9
    exact = optimize.brentq(lambda q: stats.norm.cdf(q, 1.5 * b, sigma) - P, 1.4 * b, 1.6 * b, xtol=1e-18)
    got = quantile([term(bias=b, scale=SCALE), term(cov=sigma**2)], P, "temporal")
    assert got == pytest.approx(exact, rel=1e-9)


def planar_case():
    """A scaled planar bias with a harmonic (one source), isotropic noise: |mu + Z| is Rice-distributed."""
    bias, amp = np.array([4e-4, 1e-4]), np.array([2e-4, -1.5e-4j])
    t = Term("s", bias, np.array([1]), amp[None, :], np.zeros((2, 2)), SCALE)
    n = Term("n", np.zeros(2), np.zeros(0, dtype=np.int64), np.zeros((0, 2), complex), SIGMA**2 * np.eye(2))
    return [t, n], bias, amp


def rice_cdf(q, theta, f, bias, amp):
    mu = f[:, None] * (bias[None, :] + (amp[None, :] * np.exp(1j * theta)).real)
    return stats.rice.cdf(q / SIGMA, np.hypot(mu[:, 0], mu[:, 1]) / SIGMA)


def test_line_of_sight_ensemble_against_the_rice_law():
    terms, bias, amp = planar_case()

    def at(theta):
        return optimize.brentq(lambda q: float(rice_cdf(q, theta, F_NODES, bias, amp) @ F_WEIGHTS) - P, 0, 1e-2,
                               xtol=1e-15)

    grid = np.linspace(0, 2 * np.pi, 361)
    j = int(np.argmax([at(t) for t in grid]))
    res = optimize.minimize_scalar(lambda t: -at(t), bounds=(grid[j] - 0.02, grid[j] + 0.02), method="bounded",
                                   options={"xatol": 1e-10})
    assert quantile(terms, P, "ensemble") == pytest.approx(-res.fun, rel=GRID_2D_SMOOTH)


def test_line_of_sight_temporal_against_the_rice_law():
    terms, bias, amp = planar_case()
    theta = 2 * np.pi * np.arange(512) / 512

    def member(f):
        def cdf(q):
            return float(np.mean([rice_cdf(q, th, np.array([f]), bias, amp)[0] for th in theta]))

        return optimize.brentq(lambda q: cdf(q) - P, 0, 1e-2, xtol=1e-15)

    assert quantile(terms, P, "temporal") == pytest.approx(max(member(0.5), member(1.5)), rel=GRID_2D_SMOOTH)


def test_line_of_sight_mixed_against_the_rice_law():
    terms, bias, amp = planar_case()
    theta = 2 * np.pi * np.arange(512) / 512

    def cdf(q):
        return float(np.mean([rice_cdf(q, th, F_NODES, bias, amp) @ F_WEIGHTS for th in theta]))

    exact = optimize.brentq(lambda q: cdf(q) - P, 0, 1e-2, xtol=1e-15)
    assert quantile(terms, P, "mixed") == pytest.approx(exact, rel=GRID_2D_SMOOTH)
