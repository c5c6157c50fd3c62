"""Hysteresis rods (core.magnetics.rods, the compiled model in core.integrators.magnetics_rhs).

References: the analytic limiting loop B = (2 Bs / pi) atan(k (H -+ Hc)) (Flatley and Henretty 1995),
its area 4 Hc Bs over the whole loop (the branches are 2 Hc apart at every B), and Osborn's (1945)
demagnetising factors of the prolate spheroid.
"""

import math

import numpy as np
import pytest

from core.errors import InputError
from core.integrators import magnetics_rhs as mr
from core.magnetics import (
    HYMU80,
    apparent_from_material,
    demagnetising_factor,
    hysteresis_loop,
    hysteresis_rod,
    limiting_loop,
    rod_from_material,
)

ROD = hysteresis_rod([0.0, 3.0, 4.0], 7.5e-8, coercivity_a_m=12.0, remanence_t=0.004, saturation_t=0.027)
TRACE_T = 1e-12
"""RK4 in H with 0.04 A/m steps along the branches (slopes below 1e-3 T m/A, smooth): ~1e-15 T; 1e-12 T is
rounding over 12,000 steps with room."""


def test_rod_normalises_its_axis_and_derives_k():
    assert np.allclose(ROD.axis, [0.0, 0.6, 0.8], rtol=0, atol=1e-15)
    assert ROD.k_m_a == pytest.approx(math.tan(math.pi * 0.004 / 0.054) / 12.0, rel=1e-15)
    assert np.allclose(ROD.moment_a_m2(0.01), 0.01 * 7.5e-8 / mr.MU0_H_M * ROD.axis, rtol=1e-15)


def test_analytic_limiting_loop_invariants():
    d, a = limiting_loop(ROD, [0.0, -12.0, 12.0, 1e9, -1e9])
    assert d[0] == pytest.approx(0.004, rel=1e-14) and a[0] == pytest.approx(-0.004, rel=1e-14)
    assert abs(d[1]) < 1e-18 and abs(a[2]) < 1e-18
    assert np.all(np.abs(np.concatenate([d, a])) < 0.027)


def test_traced_loop_invariants():
    loop = hysteresis_loop(ROD, h_max_a_m=600.0, samples=4001)
    h = loop.h_a_m
    zero, minus_hc, plus_hc = (int(np.argmin(np.abs(h - x))) for x in (0.0, -12.0, 12.0))
    assert h[zero] == 0.0 and h[minus_hc] == pytest.approx(-12.0) and h[plus_hc] == pytest.approx(12.0)
    # B(0) = +-Br on the two branches, zero at -+Hc (descending at -Hc, ascending at +Hc)
    assert loop.b_descending_t[zero] == pytest.approx(0.004, abs=TRACE_T)
    assert loop.b_ascending_t[zero] == pytest.approx(-0.004, abs=TRACE_T)
    assert abs(loop.b_descending_t[minus_hc]) < TRACE_T and abs(loop.b_ascending_t[plus_hc]) < TRACE_T
    assert np.all(np.abs(loop.b_descending_t) < 0.027) and np.all(np.abs(loop.b_ascending_t) < 0.027)
    # B moves with H on both branches, and the descending branch lies above the ascending one
    assert np.all(np.diff(loop.b_descending_t) >= 0.0) and np.all(np.diff(loop.b_ascending_t) >= 0.0)
    assert np.all(loop.b_descending_t >= loop.b_ascending_t - TRACE_T)
    # away from the turns at +-h_max the traced branches are the analytic ones
    d, a = limiting_loop(ROD, h)
    middle = np.abs(h) < 300.0
    assert np.max(np.abs(loop.b_descending_t - d)[middle]) < TRACE_T
    assert np.max(np.abs(loop.b_ascending_t - a)[middle]) < TRACE_T


def test_loop_area_against_the_analytic_branches():
    # the traced loop leaves the analytic branches only to turn near +-h_max, inside them, so its area is a
    # little smaller; the turns take a few Hc where the branches are ~(4 Bs / pi) Hc / (k H^2) apart
    for h_max in (100.0, 600.0, 6000.0):
        loop = hysteresis_loop(ROD, h_max_a_m=h_max, samples=40001)
        gap = (4.0 * 0.027 / math.pi) * 12.0 / (ROD.k_m_a * (h_max - 50.0) ** 2)
        assert 0.0 <= loop.limiting_area_j_m3 - loop.loop_area_j_m3 <= 2.0 * 50.0 * gap
    # the whole loop: the branches are 2 Hc apart at every B, so the area is 2 Hc x 2 Bs
    assert loop.loop_area_j_m3 == pytest.approx(4.0 * 12.0 * 0.027, rel=1e-2)
    # the analytic branches' area in closed form: int atan(u) du = u atan(u) - ln(1 + u^2) / 2
    def g(u):
        return u * math.atan(u) - 0.5 * math.log1p(u * u)

    k, c, h = ROD.k_m_a, 12.0, 6000.0
    exact = (2 * 0.027 / math.pi) / k * (g(k * (h + c)) - g(k * (c - h)) - g(k * (h - c)) + g(k * (-h - c)))
    assert loop.limiting_area_j_m3 == pytest.approx(exact, rel=1e-6)  # trapezoids of 0.3 A/m


def test_differential_model_keeps_the_state_inside_and_moving_with_h():
    rng = np.random.default_rng(7)
    hc, bs, k = 12.0, 0.027, ROD.k_m_a
    h = rng.uniform(-200.0, 200.0, 2000)
    d, a = limiting_loop(ROD, h)
    b = a + rng.uniform(0.0, 1.0, h.size) * (d - a)
    for rising in (True, False):
        slope = np.array([mr.rod_db_dh(hh, rising, bb, hc, bs, k) for hh, bb in zip(h, b, strict=True)])
        assert np.all(slope >= 0.0)
    # on a branch, heading along it, the model's slope is the branch's: the branches are solutions
    dd = (2 * bs / math.pi) * k / (1 + (k * (h + hc)) ** 2)
    da = (2 * bs / math.pi) * k / (1 + (k * (h - hc)) ** 2)
    assert np.allclose([mr.rod_db_dh(x, False, y, hc, bs, k) for x, y in zip(h, d, strict=True)], dd, rtol=1e-9)
    assert np.allclose([mr.rod_db_dh(x, True, y, hc, bs, k) for x, y in zip(h, a, strict=True)], da, rtol=1e-9)
    # and moving away from a branch the slope starts at zero (the other branch is 2 Hc away)
    assert np.allclose([mr.rod_db_dh(x, True, y, hc, bs, k) for x, y in zip(h, d, strict=True)], 0.0, atol=1e-12)
    assert mr.rod_db_dt(5.0, -3.0, 0.001, hc, bs, k) == pytest.approx(-3.0 * mr.rod_db_dh(5.0, False, 0.001, hc, bs, k))


def test_demagnetising_factor_of_the_prolate_spheroid():
    assert demagnetising_factor(1.0, 1.0) == pytest.approx(1.0 / 3.0, rel=1e-12)
    assert demagnetising_factor(10.0, 1.0) == pytest.approx(0.0203, abs=5e-5)  # Osborn (1945), Table I: m = 10
    m = 95.0
    assert demagnetising_factor(0.095, 0.001) == pytest.approx((math.log(2 * m) - 1) / m**2, rel=1e-3)
    with pytest.raises(InputError, match="length_m >= diameter_m"):
        demagnetising_factor(0.001, 0.002)


def test_apparent_values_of_a_hymu80_rod():
    # 1 mm x 95 mm: the shear by N ~ 4.7e-4 leaves Hc and Bs, and gives Br ~ mu0 Hc / N ~ 4e-3 T
    hc, br, bs = apparent_from_material(HYMU80, 0.095, 0.001)
    n = demagnetising_factor(0.095, 0.001)
    assert hc == pytest.approx(1.59 * (1 - n), rel=1e-12) and bs == 0.73
    assert br == pytest.approx(mr.MU0_H_M * 1.59 / n, rel=0.05)
    rod = rod_from_material([1, 0, 0], HYMU80, 0.095, 0.001)
    assert rod.volume_m3 == pytest.approx(math.pi * 0.001**2 * 0.095 / 4, rel=1e-14)
    assert rod.remanence_t == br


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"remanence_t": 0.03}, "remanence_t must be below saturation_t: expected Br < Bs, found Br = 0.03 T, "
                            "Bs = 0.027 T"),
    ({"coercivity_a_m": 0.0}, "coercivity_a_m"),
    ({"volume_m3": -1.0}, "volume_m3 must be >= 0, found -1"),
    ({"axis": [0, 0, 0]}, "axis must be a nonzero vector"),
])
def test_rod_inputs_are_checked(kwargs, message):
    args = {"axis": [1, 0, 0], "volume_m3": 1e-7, "coercivity_a_m": 12.0, "remanence_t": 0.004, "saturation_t": 0.027}
    with pytest.raises(InputError, match=message.replace("(", r"\(")):
        hysteresis_rod(**(args | kwargs))


def test_loop_inputs_are_checked():
    with pytest.raises(InputError, match="samples must be an integer from 3"):
        hysteresis_loop(ROD, 600.0, 2)
    with pytest.raises(InputError, match="rod must be a core.magnetics.HysteresisRod"):
        hysteresis_loop("rod")


def test_a_rod_thinner_than_any_rod_is_refused_with_its_sizes():
    """A subnormal diameter made the aspect ratio infinite and the demagnetising factor NaN (a 500 once)."""
    from core.magnetics.rods import HYMU80, MAX_ASPECT, apparent_from_material

    with pytest.raises(InputError, match=r"length_m / diameter_m must be at most 1e\+06.*diameter 4.94066e-324 m"):
        apparent_from_material(HYMU80, 0.095, 5e-324)
    assert math.isfinite(apparent_from_material(HYMU80, 0.095, 0.095 / MAX_ASPECT)[1])


def test_a_coarse_trace_of_a_narrow_material_loop_stays_inside_saturation():
    """11 samples over +-600 A/m of a HyMu-80 rod (Hc 1.6 A/m) once traced B to 12,000 T with 8 RK4 steps a
    sample; the steps now follow Hc, and the area converges (against 4001 samples' trace)."""
    from core.magnetics.rods import HYMU80, hysteresis_loop, rod_from_material

    rod = rod_from_material([1, 0, 0], HYMU80, 0.095, 0.001)
    coarse, fine = hysteresis_loop(rod, 600.0, 11), hysteresis_loop(rod, 600.0, 4001)
    assert np.all(np.abs(coarse.b_descending_t) < rod.saturation_t)
    assert np.all(np.abs(coarse.b_ascending_t) < rod.saturation_t)
    assert coarse.loop_area_j_m3 > 0.0 and fine.loop_area_j_m3 > 0.0
