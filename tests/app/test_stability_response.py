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


# Points of the K plane on and just off every boundary (BOUNDARY_TOL = 1e-10), and inside each region: where the
# plain-data answer and the model could part (a null region, a neutral mode, a NaN-free Kz at Kx Ky -> 1).
K_EDGES = [0.0, 1e-10, -1e-10, 1.0000001e-10, -1.0000001e-10, 0.3, -0.3, 0.5, -0.5, 0.999999, -0.999999]
k_value = st.one_of(st.sampled_from(K_EDGES), st.floats(-0.999999, 0.999999))
DEGENERATE_MOMENTS = [[100.0, 100.0, 100.0], [100.0, 100.0, 200.0], [100.0, 200.0, 200.0], [200.0, 100.0, 100.0],
                      [100.0, 200.0, 100.0], [100.0, 100.0, 1e-3], [1e-3, 100.0, 100.0], [100.0, 1e-3, 100.0],
                      [1.0, 1.0, 2.0], [1.0, 2.0, 1.0], [2.0, 1.0, 1.0]]
"""Equal moments (axisymmetric and spherical bodies, Kx = 0, Ky = 0 or Kz = 0) and thin bodies on a triangle
inequality (Ix + Iy = Iz: K on the square's edge)."""


@settings(max_examples=120, deadline=None)
@given(kx=k_value, ky=k_value, model=st.sampled_from(["gravity_gradient", "torque_free"]),
       scale=st.sampled_from([1.0, 100.0, 1e6]))
def test_the_k_plane_with_its_boundaries_answers_the_bytes_of_a_valid_response_model(client, kx, ky, model, scale):
    from core.body.inertia import moments_from_k

    moments = [float(v) for v in moments_from_k(kx, ky, scale)]
    body = {"inertia_kg_m2": moments, "orbit": {"altitude_km": 700.0}, "model": model}
    r = client.post("/v1/stability", json=body)
    if r.status_code == 422:  # rounding can put an edge point a hair outside the triangle inequalities
        assert "triangle" in r.text or "inequalit" in r.text, r.text
        return
    assert_bytes_of_the_model(r)


@pytest.mark.parametrize("model", ["gravity_gradient", "torque_free"])
@pytest.mark.parametrize("moments", DEGENERATE_MOMENTS)
def test_degenerate_moments_answer_the_bytes_of_a_valid_response_model(client, moments, model):
    assert_bytes_of_the_model(client.post("/v1/stability", json={"inertia_kg_m2": moments,
                                                                 "orbit": {"altitude_km": 500.0}, "model": model}))
