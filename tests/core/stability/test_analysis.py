"""core.stability.analysis.analyse_design: one design's verdicts, their source and damping, decided once."""

import numpy as np
import pytest

from core.gyrostat.inputs import WheelNotAlongPitchError, rate_damper, spherical_damper
from core.gyrostat.linear import EIGEN_TOL, SETTLING_FACTOR, gyrostat_linear_model
from core.stability.analysis import analyse_design, has_wheel_or_damper
from core.stability.classification import classify

N = 1.1e-3
LAGRANGE = (100.0, 200.0, 250.0)
ROLL_YAW_UNSTABLE = (100.0, 250.0, 200.0)  # Kx = -0.5 < 0 < Ky = 0.4: region 3, roll-yaw diverges (real)
OSCILLATORY = (200.0, 250.0, 100.0)  # region 4: roll-yaw diverges oscillating


@pytest.mark.parametrize("model", ["gravity_gradient", "torque_free"])
@pytest.mark.parametrize("moments", [LAGRANGE, ROLL_YAW_UNSTABLE, OSCILLATORY, (100.0, 100.0, 150.0)])
def test_the_rigid_body_is_the_diagrams(moments, model):
    from core.body.inertia import k_parameters

    a = analyse_design(moments, N, model)
    c = classify(*k_parameters(*moments), model)
    assert (a.verdict, a.pitch, a.roll_yaw, a.roll_yaw_divergence) == (c.verdict, c.pitch, c.roll_yaw,
                                                                        c.roll_yaw_divergence)
    assert a.region_applies and a.conditions == c.conditions and a.gyrostat is None and len(a.modes) == 3
    assert len(a.eigenvalues) == 6
    assert not a.damping.asymptotically_stable and a.damping.settling_time_s is None  # undamped: at best marginal


def test_a_pitch_wheel_brings_the_gyrostats_conditions_and_drops_the_region():
    a = analyse_design(ROLL_YAW_UNSTABLE, N, wheel_momentum_n_m_s=[0.0, 0.0, 1.0])
    assert not a.region_applies
    assert [c.name for c in a.conditions] == ["pitch", "roll_yaw_product", "roll_yaw_sum", "roll_yaw_discriminant"]
    assert all(c.expression.endswith(", A = Kx + hz / (n Ix), B = Ky + hz / (n Iy)") for c in a.conditions)
    assert a.gyrostat is not None and a.verdict == a.gyrostat.verdict
    assert a.pitch == classify(*a.k).pitch  # the wheel does not reach pitch


def test_a_damper_decides_from_the_blocks_eigenvalues_and_settles():
    a = analyse_design(LAGRANGE, N, damper=rate_damper([0.05, 0.05, 0.05]))
    gm = gyrostat_linear_model(LAGRANGE, N, None, rate_damper([0.05, 0.05, 0.05]))
    assert (a.verdict, a.pitch, a.roll_yaw) == ("stable", "stable", "stable")
    assert a.region_applies  # no wheel: the diagram's region still describes the body
    assert a.damping.asymptotically_stable
    assert a.damping.settling_time_s == SETTLING_FACTOR / gm.slowest_decay_rate_1_s
    assert a.damping.damper is not None and a.damping.damper.kind == "rate"


@pytest.mark.parametrize(("moments", "kind"), [(ROLL_YAW_UNSTABLE, "real"), (OSCILLATORY, "oscillatory")])
def test_the_divergence_kind_is_that_of_the_fastest_growing_roll_yaw_root(moments, kind):
    a = analyse_design(moments, N, damper=spherical_damper(0.5, 0.01))
    assert a.roll_yaw == "unstable" and a.roll_yaw_divergence == kind
    assert classify(*a.k).roll_yaw_divergence == kind  # and the rigid body's, the damper being weak
    worst = max(np.linalg.eigvals(np.asarray(a.gyrostat.state_matrix)), key=lambda z: z.real)
    assert (abs(worst.imag) <= EIGEN_TOL * N) == (kind == "real")


def test_a_zero_wheel_and_no_damper_is_the_rigid_body():
    assert not has_wheel_or_damper([0.0, 0.0, 0.0], None) and has_wheel_or_damper(None, rate_damper([1, 1, 1]))
    assert analyse_design(LAGRANGE, N, wheel_momentum_n_m_s=[0.0, 0.0, 0.0]).gyrostat is None


def test_a_wheel_off_the_pitch_axis_is_refused():
    with pytest.raises(WheelNotAlongPitchError, match=r"expected wheel_momentum_n_m_s = \[0, 0, hz\]"):
        analyse_design(LAGRANGE, N, wheel_momentum_n_m_s=[0.1, 0.0, 0.0])
