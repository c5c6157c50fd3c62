"""The short paths for three plain floats of inertia give what the general ones give: check_inertia's checks,
and given_moments / moments_fields against core_inertia / inertia_fields."""

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from app.schemas.base import MAX_INERTIA_KG_M2
from app.schemas.inertia import check_inertia, core_inertia, given_moments, inertia_fields, moments_fields
from app.schemas.stability import StabilityRequest


class _List(list):
    """A list check_inertia takes by its general path (the short one wants exactly list)."""


def _outcome(value):
    try:
        return "ok", check_inertia(value)
    except ValueError as exc:
        return "error", str(exc)


_edges = st.sampled_from([0.0, -0.0, MAX_INERTIA_KG_M2, -MAX_INERTIA_KG_M2, math.nextafter(MAX_INERTIA_KG_M2, math.inf),
                          -1.5 * MAX_INERTIA_KG_M2, 1.5 * MAX_INERTIA_KG_M2,
                          float("nan"), float("inf"), -float("inf"), 1e308, 5e-324])


@pytest.mark.property
@given(st.lists(st.one_of(st.floats(-1e4, 1e4), _edges, st.floats()), min_size=3, max_size=3))
def test_three_floats_get_the_general_paths_answer_and_message(values):
    assert _outcome(list(values)) == _outcome(_List(values))


_moment = st.one_of(st.floats(1e-3, 1e6), st.sampled_from([0.0, -1.0, 1e-300]))


@pytest.mark.property
@given(st.lists(_moment, min_size=3, max_size=3))
def test_given_moments_answer_as_core_inertia_does(values):
    # the single-design path's floats and fields equal those of core_inertia's PrincipalInertia
    from core.errors import InertiaNotPhysicalError

    try:
        principal = core_inertia(values)
    except InertiaNotPhysicalError as exc:
        with pytest.raises(InertiaNotPhysicalError) as caught:
            given_moments(values)
        assert str(caught.value) == str(exc)
        return
    moments = given_moments(values)
    assert moments == tuple(principal.moments_kg_m2.tolist()) and all(type(v) is float for v in moments)
    assert moments_fields(moments) == inertia_fields(principal, values)


def test_tensors_and_mass_models_are_left_to_core_inertia():
    assert given_moments([[100.0, 0.0, 0.0], [0.0, 200.0, 0.0], [0.0, 0.0, 250.0]]) is None
    req = StabilityRequest.model_validate({"mass_model": {"parts": [
        {"kind": "point", "mass_kg": 1.0, "position_m": [1.0, 0.0, 0.0]},
        {"kind": "point", "mass_kg": 1.0, "position_m": [-1.0, 0.0, 0.0]},
        {"kind": "point", "mass_kg": 1.0, "position_m": [0.0, 2.0, 0.0]},
        {"kind": "point", "mass_kg": 1.0, "position_m": [0.0, 0.0, 3.0]}]}, "orbit": {"altitude_km": 500.0}})
    assert given_moments(req.inertia_kg_m2) is None
