"""check_inertia's short path for three plain floats gives what its general checks give."""

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from app.schemas.base import MAX_INERTIA_KG_M2
from app.schemas.inertia import check_inertia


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
