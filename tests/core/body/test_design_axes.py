"""core.body.design_axes: a design's body-axis inputs into the principal axes, its results back into the given ones."""

import numpy as np
import pytest

from core.attitude.frames import a_123, dcm_from_quaternion
from core.body.design_axes import (
    PrincipalRatesUndefinedError,
    design_in_principal_axes,
    equilibria_in_given_axes,
    results_in_given_axes,
)
from core.body.inertia import principal_axes
from core.disturbances.models import constant_torque
from core.gyrostat.equilibria import equilibria
from core.gyrostat.inputs import RateDamper, spherical_damper

TENSOR = np.array([[120.0, 5.0, -3.0], [5.0, 210.0, 4.0], [-3.0, 4.0, 260.0]])
N = 1.1e-3
ROUNDING = 1e-13
"""Relative error of a few 3x3 products and an Euler-angle extraction: ~100 ulp."""


def axes():
    return principal_axes(TENSOR, "inertia_kg_m2").dcm_body_from_given


def test_every_input_is_turned_by_d():
    d = axes()
    alpha, rates = np.radians([5.0, -3.0, 10.0]), np.array([1e-4, 0.0, -2e-4])
    wheel = np.array([0.01, -0.02, 0.3])
    out = design_in_principal_axes(d, alpha, rates, wheel, spherical_damper(0.5, 0.02), [0.1, 0.1, 0.1],
                                   [constant_torque([1e-5, 0.0, 0.0], frame="body")])
    np.testing.assert_allclose(a_123(out.alpha_rad), d @ a_123(alpha), atol=ROUNDING)  # A_P = D A_G
    np.testing.assert_allclose(out.wheel_momentum_n_m_s, d @ wheel, rtol=ROUNDING)
    assert out.rate_damping_n_m_s == pytest.approx([0.1, 0.1, 0.1], rel=ROUNDING)  # equal coefficients: any axes
    assert out.damper.kind == "spherical"  # a sphere has no axes
    np.testing.assert_allclose(out.disturbances[0].torque_n_m, d @ [1e-5, 0.0, 0.0], rtol=ROUNDING)


def test_nothing_given_is_nothing_turned():
    out = design_in_principal_axes(axes())
    assert (out.alpha_rad, out.alpha_dot_rad_s, out.wheel_momentum_n_m_s, out.damper, out.rate_damping_n_m_s,
            out.disturbances) == (None, None, None, None, None, ())


def test_a_rate_damper_that_is_not_diagonal_about_the_principal_axes_is_refused():
    from core.gyrostat.inputs import DamperError

    with pytest.raises(DamperError, match="must be diagonal about the principal axes too"):
        design_in_principal_axes(axes(), damper=RateDamper((0.1, 0.2, 0.3)))


def test_angles_whose_principal_angles_are_singular_raise_with_the_angles():
    d = axes()
    # the given attitude whose principal attitude has alpha_y = 90 deg: A_G = D^T A_P
    from core.attitude.frames import euler_123_from_dcm

    alpha_g = euler_123_from_dcm(d.T @ a_123([0.0, np.pi / 2, 0.0]))
    with pytest.raises(PrincipalRatesUndefinedError, match=r"alpha_y = \+-90 deg, found 90 deg\), so their rates"):
        design_in_principal_axes(d, alpha_g, [1e-4, 0.0, 0.0])


def test_equilibria_come_back_with_the_given_axes_attitudes():
    d = axes()
    m = principal_axes(TENSOR, "inertia_kg_m2").moments_kg_m2
    result = equilibria(m, N, [0.0, 0.0, 0.05])
    given = results_in_given_axes(result, d)
    assert len(given.equilibria) == len(result.equilibria)
    for e, g in zip(result.equilibria, given.equilibria, strict=True):
        np.testing.assert_allclose(g.dcm_body_from_lvlh, d.T @ e.dcm_body_from_lvlh, atol=ROUNDING)
        np.testing.assert_allclose(dcm_from_quaternion(g.quaternion), g.dcm_body_from_lvlh, atol=ROUNDING)
        np.testing.assert_allclose(a_123(g.alpha_123_rad), g.dcm_body_from_lvlh, atol=ROUNDING)
        assert (g.verdict, g.eigenvalues.tolist()) == (e.verdict, e.eigenvalues.tolist())  # not the axes'
    np.testing.assert_allclose(given.wheel_momentum_n_m_s, d.T @ result.wheel_momentum_n_m_s, rtol=ROUNDING)
    assert equilibria_in_given_axes(result, np.eye(3)).equilibria[0].verdict == result.equilibria[0].verdict


def test_anything_else_is_refused():
    with pytest.raises(TypeError, match="expected a TimeHistory, PointingBudget or Equilibria, found dict"):
        results_in_given_axes({}, np.eye(3))
