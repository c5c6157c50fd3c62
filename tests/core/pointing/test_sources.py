"""Ensemble scales and random torque noise as source models."""

import math

import numpy as np
import pytest

from core.attitude.frames import a_123
from core.disturbances import models as dist
from core.errors import InputError
from core.orbit import circular_orbit
from core.pointing.sources import (
    NormalScale,
    RandomBodyTorque,
    ScaledDisturbance,
    UniformScale,
    in_principal_axes,
    random_body_torque,
    scale_distribution,
    scale_of,
    scaled_member,
    unscaled,
    with_scale,
)
from tests.core.tolerances import ROUNDING

ORBIT = circular_orbit(altitude_m=500e3)


def test_uniform_moments():
    s = scale_distribution("uniform", low=0.5, high=2.0)
    assert isinstance(s, UniformScale) and s.bounded
    assert s.mean == 1.25 and s.variance == pytest.approx(1.5**2 / 12, rel=ROUNDING)
    assert math.sqrt(s.variance) == pytest.approx(0.75 / math.sqrt(3), rel=ROUNDING)  # half-width / sqrt 3


def test_normal_is_unbounded():
    s = scale_distribution("normal", mean=1.0, std=0.1)
    assert isinstance(s, NormalScale) and not s.bounded and s.second_moment == pytest.approx(1.01, rel=ROUNDING)


@pytest.mark.parametrize(("kind", "params", "message"), [
    ("uniform", {"low": 2, "high": 1}, "a uniform scale needs low <= high, found low 2 and high 1"),
    ("normal", {"mean": 1, "std": -1}, "a normal scale needs std >= 0, found -1"),
    ("normal", {"mean": 1}, "a normal scale takes mean and std"),
    ("beta", {}, "scale kind must be one of uniform, normal, found 'beta'"),
])
def test_scale_distribution_refuses(kind, params, message):
    with pytest.raises(InputError, match=message):
        scale_distribution(kind, **params)


def test_random_body_torque_has_no_deterministic_part():
    r = random_body_torque([1e-12, 0.0, 2e-12], 0.01, name="wheel jitter")
    np.testing.assert_array_equal(r.psd_n2_m2_per_hz, np.diag([1e-12, 0.0, 2e-12]))
    assert r.harmonics(ORBIT) == {} and r.kind == "random_body"
    assert not np.any(r.torque_body(np.arange(4.0), np.eye(3), ORBIT))


@pytest.mark.parametrize(("args", "message"), [
    (([1e-12, -1.0, 0.0],), "psd_n2_m2_per_hz must be >= 0 on every axis"),
    (([1e-12, 1.0, 0.0], 0.0), "corner_frequency_hz must be positive, found 0"),
    (([1e-12, 1.0, 0.0], 1e4), "corner_frequency_hz must be at most 1000 Hz"),
    (([[0, 1, 0], [1, 0, 0], [0, 0, 0]],), "positive semi-definite"),
])
def test_random_body_torque_refuses(args, message):
    with pytest.raises(InputError, match=message):
        random_body_torque(*args)


def test_with_scale_is_the_nominal_model_elsewhere():
    d = dist.constant_torque([1e-7, 0, 0], name="leak")
    assert with_scale(d, None) is d
    s = with_scale(d, UniformScale(0.5, 1.5))
    assert isinstance(s, ScaledDisturbance) and scale_of(s) == UniformScale(0.5, 1.5) and unscaled(s) is d
    assert (s.name, s.kind) == ("leak", "constant_body")
    assert with_scale(s, NormalScale(1.0, 0.1)).disturbance is d  # rescaling replaces, never nests
    np.testing.assert_array_equal(s.torque_n_m, d.torque_n_m)  # the nominal model's parameters show through
    with pytest.raises(AttributeError):
        _ = s.no_such_parameter


MODELS = [
    dist.constant_torque([1e-7, 2e-7, -1e-7]),
    dist.harmonic_torque(2, [1e-7, 0, 0], [0, 0, 3e-8], frame="lvlh"),
    dist.aerodynamic_torque(density_kg_m3=1e-12, projected_areas_m2=[0.5, 1.0, 0.5], cp_offset_m=[0.05, 0, 0.02]),
    dist.magnetic_dipole_torque([0.01, 0.0, 0.05], inclination_rad=1.7),
]


@pytest.mark.parametrize("model", MODELS, ids=lambda m: m.kind)
def test_a_member_is_the_torque_times_its_factor(model):
    t = np.linspace(0.0, 5000.0, 7)
    dcm = a_123(np.array([0.01, -0.02, 0.03]))
    member = scaled_member(with_scale(model, UniformScale(0.5, 1.5)), 1.3)
    assert type(member) is type(model)  # what the compiled simulators dispatch on
    np.testing.assert_allclose(member.torque_body(t, dcm, ORBIT), 1.3 * model.torque_body(t, dcm, ORBIT),
                               rtol=1e-13, atol=1e-30)


def test_a_member_of_noise_scales_its_psd_by_the_square():
    r = random_body_torque([1e-12, 2e-12, 3e-12])
    np.testing.assert_allclose(scaled_member(r, 2.0).psd_n2_m2_per_hz, 4.0 * r.psd_n2_m2_per_hz, rtol=ROUNDING)


def test_negative_density_refused():
    with pytest.raises(InputError, match="expected a factor >= 0, found -0.5"):
        scaled_member(MODELS[2], -0.5)


def test_noise_turns_into_principal_axes_as_a_covariance():
    d = a_123(np.array([0.3, -0.2, 0.5]))
    r = random_body_torque([1e-12, 2e-12, 3e-12])
    turned = in_principal_axes(r, d)
    assert isinstance(turned, RandomBodyTorque)
    np.testing.assert_allclose(turned.psd_n2_m2_per_hz, d @ np.diag([1e-12, 2e-12, 3e-12]) @ d.T, rtol=1e-12)
    s = in_principal_axes(with_scale(MODELS[0], UniformScale(0.5, 1.5)), d)
    assert scale_of(s) == UniformScale(0.5, 1.5)
    np.testing.assert_allclose(unscaled(s).torque_n_m, d @ MODELS[0].torque_n_m, rtol=1e-12)
