"""core.gyrostat.damper_tuning: the tuning curve, a true optimum, and a nonlinear check of its settling time."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from core.gyrostat.damper_tuning import (
    DEFAULT_POINTS,
    default_range,
    rate_damper_design,
    slowest_decay_rate,
    spherical_damper_design,
    tune_damper,
)
from core.gyrostat.model import DamperError, WheelNotAlongPitchError, gyrostat_linear_model
from tests.reference.gyrostat import rhs

from .test_gyrostat import LAGRANGE, N

DESIGNS = [
    ("rate, equal", rate_damper_design([1.0, 1.0, 1.0]), None),
    ("rate, unequal, with wheel", rate_damper_design([1.0, 0.5, 2.0]), [0.0, 0.0, 0.03]),
    ("spherical", spherical_damper_design(20.0), None),
    ("spherical, with wheel", spherical_damper_design(5.0), [0.0, 0.0, 0.05]),
]

FINE_REL = 1e-9
"""Neighbours on the fine grid may beat the optimum by at most 1e-9 relative: the bounded search
stops with log10(c) known to XTOL_LOG10 = 1e-6, and at a kink sigma changes by ~1e-6 relative
over that; we test well inside with a grid whose spacing is below the search tolerance too."""


@pytest.mark.parametrize("name, design, wheel", DESIGNS, ids=[d[0] for d in DESIGNS])
def test_optimum_is_a_true_optimum_of_the_curve(name, design, wheel):
    curve = tune_damper(LAGRANGE, N, design, wheel)
    opt = curve.optimum
    assert curve.range_chosen and len(curve.coefficient_n_m_s) == DEFAULT_POINTS
    lo, hi = default_range(LAGRANGE, N, design)
    assert curve.coefficient_n_m_s[0] == pytest.approx(lo) and curve.coefficient_n_m_s[-1] == pytest.approx(hi)
    assert not opt.at_range_edge
    assert opt.slowest_decay_rate_1_s >= np.max(curve.slowest_decay_rate_1_s)
    fine = opt.coefficient_n_m_s * np.logspace(-0.02, 0.02, 201)
    sig = [slowest_decay_rate(LAGRANGE, N, wheel, design.damper(c)) for c in fine]
    assert max(sig) <= opt.slowest_decay_rate_1_s * (1.0 + FINE_REL)
    assert opt.settling_time_s == pytest.approx(math.log(100.0) / opt.slowest_decay_rate_1_s, rel=1e-15)
    # the optimum's decay rate is the damped linear model's at that coefficient
    r = gyrostat_linear_model(LAGRANGE, N, wheel, design.damper(opt.coefficient_n_m_s))
    assert r.slowest_decay_rate_1_s == pytest.approx(opt.slowest_decay_rate_1_s, rel=1e-12)
    assert r.settling_time_s == pytest.approx(opt.settling_time_s, rel=1e-12)


def test_rate_damper_curve_scales_the_relative_coefficients():
    design = rate_damper_design([2.0, 1.0, 0.5])
    d = design.damper(0.4)
    assert d.coefficients_n_m_s == (0.4, 0.2, 0.1)


def test_given_range_at_the_edge_is_flagged():
    design = rate_damper_design([1.0, 1.0, 1.0])
    opt = tune_damper(LAGRANGE, N, design).optimum
    low = tune_damper(LAGRANGE, N, design, coefficient_range_n_m_s=(opt.coefficient_n_m_s / 100,
                                                                    opt.coefficient_n_m_s / 10), points=21)
    assert not low.range_chosen and low.optimum.at_range_edge
    assert low.optimum.coefficient_n_m_s == pytest.approx(opt.coefficient_n_m_s / 10)


def test_an_undamped_axis_has_no_optimum_and_says_why():
    curve = tune_damper(LAGRANGE, N, rate_damper_design([1.0, 1.0, 0.0]))
    assert curve.optimum is None
    assert curve.reason.startswith("no coefficient in [")
    assert "a mode is left undamped" in curve.reason


def test_bad_inputs_are_refused():
    with pytest.raises(DamperError, match=r"must be >= 0 and not all zero, found \[0.0, 0.0, 0.0\]"):
        rate_damper_design([0.0, 0.0, 0.0])
    with pytest.raises(DamperError, match=r"0 < lo < hi \(N m s\), found \[2, 1\]"):
        tune_damper(LAGRANGE, N, rate_damper_design([1, 1, 1]), coefficient_range_n_m_s=(2.0, 1.0))
    with pytest.raises(DamperError, match=r"points must be an integer in \[11, 2001\], found 5"):
        tune_damper(LAGRANGE, N, rate_damper_design([1, 1, 1]), points=5)
    with pytest.raises(WheelNotAlongPitchError):
        tune_damper(LAGRANGE, N, spherical_damper_design(1.0), [0.1, 0.0, 0.0])


def _settled_time(design, wheel):
    """Time after which the largest angle stays below 1 % of its start, from a 0.5 deg tip-off,
    integrated with the plain-numpy nonlinear RHS (scipy DOP853, rtol 1e-10)."""
    opt = tune_damper(LAGRANGE, N, design, wheel).optimum
    damper = design.damper(opt.coefficient_n_m_s)
    h = np.zeros(3) if wheel is None else np.asarray(wheel, dtype=float)
    y0 = np.zeros(9 if design.kind == "spherical" else 6)
    y0[:3] = math.radians(0.5)
    t_end = 2.0 * opt.settling_time_s
    sol = solve_ivp(rhs, (0.0, t_end), y0, args=(LAGRANGE, N, h, damper), method="DOP853", rtol=1e-10,
                    atol=1e-14, dense_output=True)
    assert sol.success
    t = np.linspace(0.0, t_end, 40001)
    amp = np.max(np.abs(sol.sol(t)[:3]), axis=0)
    envelope = np.maximum.accumulate(amp[::-1])[::-1]
    return float(t[np.argmax(envelope <= 0.01 * amp[0])]), opt.settling_time_s


SETTLING_RTOL = 0.10
"""The tip-off excites every mode; at the optimum two or three modes share the slowest decay rate
(the kink), so the sum of their oscillations crosses 1 % of the start within a fraction of a
libration period of ln(100) / sigma, and with initial amplitudes that differ from the sum's by
a factor f the crossing moves by ln(f) / sigma: f ~ 1.5 gives ~9 % of ln(100) / sigma."""


@pytest.mark.slow
@pytest.mark.parametrize("name, design, wheel", DESIGNS, ids=[d[0] for d in DESIGNS])
def test_nonlinear_tip_off_settles_in_the_optimum_settling_time(name, design, wheel):
    settled, predicted = _settled_time(design, wheel)
    assert settled == pytest.approx(predicted, rel=SETTLING_RTOL)


def test_nonlinear_check_can_fail_far_from_the_optimum():
    """Ten times too little damping: the linear settling time is far longer than the optimum's."""
    design = rate_damper_design([1.0, 1.0, 1.0])
    opt = tune_damper(LAGRANGE, N, design).optimum
    weak = gyrostat_linear_model(LAGRANGE, N, None, design.damper(opt.coefficient_n_m_s / 10))
    assert weak.settling_time_s > (1 + 3 * SETTLING_RTOL) * opt.settling_time_s
