"""The ECSS budget end to end: per-source moments, methods, interpretations, unbounded sources, requirements."""

import math

import numpy as np
import pytest
from scipy.stats import norm as stats_norm

from core.attitude.frames import a_123
from core.disturbances import models as dist
from core.errors import InputError, UnboundedScaleError
from core.orbit import circular_orbit
from core.pointing.budget import budget_in_given_axes, design_plant, pointing_budget
from core.pointing.indices import index_spec
from core.pointing.noise import index_covariance, noise_model
from core.pointing.sources import random_body_torque, scale_distribution, with_scale
from core.pointing.statistics import (
    StatisticsSource,
    ecss_budget,
    pointing_statistics,
    statistics_sources,
    statistics_spec,
)
from tests.core.tolerances import ROUNDING

ORBIT = circular_orbit(altitude_m=500e3)
N = ORBIT.mean_motion_rad_s
MOMENTS = [100.0, 200.0, 250.0]
DAMPING = [0.05, 0.1, 0.08]
UNIFORM = scale_distribution("uniform", low=0.5, high=1.5)
INDICES = [("ape",), ("mpe", 600.0), ("rpe", 600.0), ("pde", 600.0, 3000.0)]
GRID = 2e-4
"""The 1-D grid's quantile error (tests/core/pointing/test_distributions.py)."""


def sources():
    return [with_scale(dist.constant_torque([1e-7, 2e-7, 1e-7], name="leak"), UNIFORM),
            dist.harmonic_torque(1, [5e-8, 0, 0], [0, 1e-7, 0], name="orbit rate"),
            random_body_torque([1e-14, 2e-14, 1e-14], name="noise")]


def run(interpretation="mixed", method="advanced", disturbances=None, **kw):
    spec = statistics_spec(INDICES, 0.9973, interpretation, method, **kw)
    return ecss_budget(MOMENTS, ORBIT, sources() if disturbances is None else disturbances, spec,
                       rate_damping_n_m_s=DAMPING)


def test_uniform_bias_sigma_is_half_width_over_sqrt3():
    budget, stats = run()
    static = budget.sources[0].static_rad
    row = stats.indices[0].sources[0]
    np.testing.assert_allclose(row.mean_rad, static, rtol=ROUNDING)
    # f in [0.5, 1.5]: the angle spans static * [0.5, 1.5], half-width static / 2
    np.testing.assert_allclose(row.std_rad, np.abs(static) / 2 / math.sqrt(3), rtol=1e-12)


def test_harmonic_std_is_amplitude_over_sqrt2_and_noise_std_its_lyapunov():
    budget, stats = run()
    h = budget.sources[1].harmonics[0]
    row = stats.indices[0].sources[1]
    np.testing.assert_allclose(row.mean_rad, 0.0, atol=0)
    np.testing.assert_allclose(row.std_rad, h.amplitude_rad / math.sqrt(2), rtol=1e-12)
    plant = design_plant(MOMENTS, N, DAMPING)
    cov = index_covariance(noise_model(plant, np.diag([1e-14, 2e-14, 1e-14])), index_spec("ape"))
    np.testing.assert_allclose(stats.indices[0].sources[2].std_rad, np.sqrt(np.diag(cov)), rtol=1e-12)


def test_simplified_is_the_ecss_summation():
    _, stats = run(method="simplified")
    # n_P: the two-sided Gaussian quantile, from the normal's inverse CDF (not erfinv)
    assert stats.n_p == pytest.approx(float(stats_norm.ppf(0.5 + 0.9973 / 2)), rel=1e-12)
    for ix in stats.indices:
        mean = np.sum([r.mean_rad for r in ix.sources], axis=0)
        var = np.sum([np.square(r.std_rad) for r in ix.sources], axis=0)
        np.testing.assert_allclose(ix.total_rad, np.abs(mean) + stats.n_p * np.sqrt(var), rtol=1e-12)


def test_advanced_is_at_most_the_simplified_here_and_at_least_the_largest_mean():
    """The summation adds worst cases (|means| and n_P sigma): for a bounded mix it is conservative."""
    _, adv = run()
    _, simple = run(method="simplified")
    for a, s in zip(adv.indices, simple.indices, strict=True):
        mean = np.abs(np.sum([r.mean_rad for r in a.sources], axis=0))
        assert np.all(np.array(a.total_rad) <= np.array(s.total_rad) * (1 + GRID))  # equal for pure noise
        assert np.all(np.array(a.total_rad) >= mean * (1 - GRID))


def test_rpe_and_pde_drop_the_bias():
    _, stats = run()
    rpe = stats.indices[2].sources[0]
    pde = stats.indices[3].sources[0]
    assert rpe.mean_rad == (0.0, 0.0, 0.0) and pde.mean_rad == (0.0, 0.0, 0.0)
    assert rpe.std_rad == (0.0, 0.0, 0.0)


def test_temporal_refuses_a_normal_scale_naming_the_source():
    ds = sources()
    ds[0] = with_scale(dist.constant_torque([1e-7, 0, 0], name="leak"), scale_distribution("normal", mean=1, std=0.1))
    with pytest.raises(UnboundedScaleError, match="expected a uniform scale \\(or none\\), found normal on source "
                                                  "'leak'"):
        run("temporal", disturbances=ds)
    run("mixed", disturbances=ds)  # the other interpretations take it


def test_noise_on_an_undamped_mode_is_unbounded_never_a_number():
    spec = statistics_spec(INDICES, 0.9973, requirements_rad={"ape": [1e-3] * 3})
    _, stats = ecss_budget(MOMENTS, ORBIT, sources(), spec)  # no damper
    for ix in stats.indices:
        assert not ix.bounded and ix.total_rad is None and ix.margin_rad is None
        assert ix.source == "noise" and ix.mode in {"roll_yaw_fast", "roll_yaw_slow", "pitch"}
        assert "noise" in ix.reason
    assert stats.indices[0].compliant is False
    rows = stats.indices[0].sources
    assert rows[2].bounded is False and rows[2].std_rad is None
    assert rows[0].bounded and rows[0].mean_rad is not None


def test_a_source_the_steady_budget_finds_unbounded_is_reported_with_its_mode():
    plant = design_plant(MOMENTS, N, DAMPING)
    bad = StatisticsSource("resonant", "harmonic_body", bounded=False, reason="resonance: ...", mode="pitch")
    stats = pointing_statistics(plant, [bad], statistics_spec([("ape",)], 0.9))
    ix = stats.indices[0]
    assert (ix.bounded, ix.source, ix.mode, ix.total_rad) == (False, "resonant", "pitch", None)


def test_requirements_compliance_and_margin():
    _, base = run()
    ape = base.indices[0].total_rad
    req = [ape[0] * 1.1, ape[1] * 0.9, ape[2] * 2]
    _, stats = run(requirements_rad={"ape": req})
    ix = stats.indices[0]
    assert ix.requirement_rad == tuple(req) and ix.compliant is False
    np.testing.assert_allclose(ix.margin_rad, np.array(req) - np.array(ape), rtol=1e-12)
    assert stats.indices[1].requirement_rad is None and stats.indices[1].compliant is None


def test_line_of_sight_of_an_error_about_one_axis():
    """Only y errs (a pitch-free, roll-free source): along x the line of sight sees |e_y|, along y nothing."""
    plant = design_plant(MOMENTS, N, DAMPING)
    src = StatisticsSource("y only", "constant_body", ((0, np.array([0.0, 2e-4, 0.0]), np.zeros(3)),
                                                       (1, np.array([0.0, 1e-4, 0.0]), np.zeros(3))), scale=UNIFORM)
    along_x = pointing_statistics(plant, [src], statistics_spec([("ape",)], 0.99, line_of_sight=[1, 0, 0]))
    along_y = pointing_statistics(plant, [src], statistics_spec([("ape",)], 0.99, line_of_sight=[0, 1, 0]))
    ix = along_x.indices[0]
    assert ix.line_of_sight_rad == pytest.approx(ix.total_rad[1], rel=3e-3)  # the 2-D grid's error
    assert along_y.indices[0].line_of_sight_rad == pytest.approx(0.0, abs=1e-12)


def test_reported_axes_turn_the_totals():
    """Reported axes that permute x, y, z permute the per-axis totals."""
    perm = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    spec = statistics_spec([("ape",), ("rpe", 60.0)], 0.9973)
    budget, stats = ecss_budget(MOMENTS, ORBIT, sources(), spec, rate_damping_n_m_s=DAMPING)
    plant = design_plant(MOMENTS, N, DAMPING)
    turned = pointing_statistics(plant, statistics_sources(budget, sources()), spec, axes_dcm=perm)
    for a, b in zip(stats.indices, turned.indices, strict=True):
        np.testing.assert_allclose(b.total_rad, perm @ np.array(a.total_rad), rtol=GRID)


def test_without_scales_the_steady_budget_is_unchanged():
    plain = [dist.constant_torque([1e-7, 2e-7, 1e-7], name="leak"),
             dist.harmonic_torque(1, [5e-8, 0, 0], [0, 1e-7, 0], name="orbit rate")]
    scaled = [with_scale(plain[0], UNIFORM), with_scale(plain[1], scale_distribution("normal", mean=1, std=0.3))]
    a = pointing_budget(MOMENTS, ORBIT, plain, rate_damping_n_m_s=DAMPING)
    b = pointing_budget(MOMENTS, ORBIT, scaled, rate_damping_n_m_s=DAMPING)
    for sa, sb in zip(a.sources + (a.total,), b.sources + (b.total,), strict=True):
        assert sa.name == sb.name and sa.kind == sb.kind
        np.testing.assert_array_equal(sa.peak_rad, sb.peak_rad)
        np.testing.assert_array_equal(sa.rms_rad, sb.rms_rad)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"probability": 1.0}, "probability must lie strictly between 0 and 1, found 1.0"),
    ({"interpretation": "worst"}, "interpretation must be one of mixed, temporal, ensemble, found 'worst'"),
    ({"method": "fast"}, "method must be one of advanced, simplified, found 'fast'"),
    ({"line_of_sight": [1, 1, 0]}, "line_of_sight must be a unit vector, found norm 1.41421"),
    ({"requirements_rad": {"mpe": [1, 1, 1]}}, "a requirement for 'mpe' names no index of the budget"),
    ({"line_of_sight_requirements_rad": {"ape": 1e-3}}, "a line-of-sight requirement needs line_of_sight"),
])
def test_spec_refuses_bad_inputs(kwargs, message):
    args = {"indices": [("ape",)], "probability": 0.9973} | kwargs
    with pytest.raises(InputError, match=message.replace("(", "\\(").replace(")", "\\)")):
        statistics_spec(**args)


def test_structure_axes_through_axes_dcm_match_the_turned_steady_budget():
    """With axes_dcm = D^T (D = dcm_body_from_given) the per-source means are the given-axes budget's static angles."""
    d = a_123(np.array([0.2, -0.1, 0.3]))
    spec = statistics_spec([("ape",)], 0.9973)
    budget, _ = ecss_budget(MOMENTS, ORBIT, sources(), spec, rate_damping_n_m_s=DAMPING)
    plant = design_plant(MOMENTS, N, DAMPING)
    stats = pointing_statistics(plant, statistics_sources(budget, sources()), spec, axes_dcm=d.T)
    given = budget_in_given_axes(budget, d)
    np.testing.assert_allclose(stats.indices[0].sources[0].mean_rad, given.sources[0].static_rad, rtol=1e-12)
