"""/v1/stability answers with bytes its router wrote from plain data (app.routers.stability.stability_response,
orjson): no response model is built or validated on the way, so these tests do it: every answer is a
StabilityResponse and exactly the bytes that model writes, for every example and for random designs,
tensors and mass models among them."""

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from app.schemas.stability import STABILITY_EXAMPLES, StabilityResponse


def assert_bytes_of_the_model(r):
    assert r.status_code == 200, r.text
    assert r.headers["content-type"] == "application/json"
    model = StabilityResponse.model_validate_json(r.content)  # raises if a field is missing or of the wrong type
    assert model.model_dump_json().encode() == r.content  # same fields, same order, same numbers


@pytest.mark.parametrize("name", sorted(STABILITY_EXAMPLES))
def test_each_example_answers_the_bytes_of_a_valid_response_model(client, name):
    assert_bytes_of_the_model(client.post("/v1/stability", json=STABILITY_EXAMPLES[name]["value"]))


moment = st.floats(1.0, 1e4)


@settings(max_examples=60, deadline=None)
@given(m=st.tuples(moment, moment, moment), model=st.sampled_from(["gravity_gradient", "torque_free"]),
       altitude=st.floats(200.0, 40000.0), tensor=st.booleans())
def test_random_designs_answer_the_bytes_of_a_valid_response_model(client, m, model, altitude, tensor):
    ix, iy, iz = sorted(m)
    if iz >= ix + iy:
        iz = 0.99 * (ix + iy)
    if iz <= iy:
        return
    off = 0.01 * ix  # a small product of inertia keeps the tensor positive definite
    inertia = [[ix, off, 0.0], [off, iy, 0.0], [0.0, 0.0, iz]] if tensor else [iy, ix, iz]
    body = {"inertia_kg_m2": inertia, "orbit": {"altitude_km": altitude}, "model": model}
    assert_bytes_of_the_model(client.post("/v1/stability", json=body))


def test_a_mass_model_answers_the_bytes_of_a_valid_response_model(client):
    body = {"mass_model": {"parts": [{"kind": "point", "mass_kg": 10.0, "position_m": [0.0, 0.0, 2.0]},
                                     {"kind": "point", "mass_kg": 10.0, "position_m": [0.0, 0.0, -2.0]},
                                     {"kind": "box", "mass_kg": 50.0, "size_m": [1.0, 1.2, 0.8]}]},
            "orbit": {"altitude_km": 700.0}}
    assert_bytes_of_the_model(client.post("/v1/stability", json=body))
