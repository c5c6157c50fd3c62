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
# plain-data answer and the model could part (a null region, a neutral mode, a divergence kind, Kx Ky -> 1).
K_EDGES = [0.0, 1e-10, -1e-10, 1.0000001e-10, -1.0000001e-10, 0.3, -0.3, 0.5, -0.5, 0.999999, -0.999999]
k_value = st.one_of(st.sampled_from(K_EDGES), st.floats(-0.999999, 0.999999))
DEGENERATE_MOMENTS = [[100.0, 100.0, 100.0], [100.0, 100.0, 200.0], [100.0, 200.0, 200.0], [200.0, 100.0, 100.0],
                      [100.0, 200.0, 100.0], [100.0, 100.0, 1e-3], [1e-3, 100.0, 100.0], [100.0, 1e-3, 100.0],
                      [1.0, 1.0, 2.0], [1.0, 2.0, 1.0], [2.0, 1.0, 1.0]]
"""Equal moments (axisymmetric and spherical bodies: Kx, Ky or Kz = 0) and bodies on a triangle inequality
(Ix + Iy = Iz: K on the square's edge)."""


def both_answers(moments, model, altitude_km=700.0):
    """The rigid body's answer written by the fast path (plain data, orjson) and by the model path
    (stability_model: pydantic models of the same core.stability.analysis result), as bytes."""
    import orjson

    from app.routers.stability import model_bytes, stability_model, stability_response
    from app.schemas.inertia import moments_fields
    from core.body.inertia import checked_moments
    from core.orbit import circular_orbit
    from core.stability.analysis import analyse_design

    m = checked_moments(moments, "inertia_kg_m2")  # refuses what the service refuses
    orbit = circular_orbit(altitude_m=altitude_km * 1e3)
    a = analyse_design(m, orbit.mean_motion_rad_s, model)
    inertia = moments_fields(m)
    return orjson.dumps(stability_response(orbit, a, inertia)), model_bytes(stability_model(orbit, a, inertia)).body


@settings(max_examples=300, deadline=None)
@given(kx=k_value, ky=k_value, model=st.sampled_from(["gravity_gradient", "torque_free"]),
       scale=st.sampled_from([1.0, 100.0, 1e6]), altitude=st.sampled_from([200.0, 700.0, 35786.0]))
def test_the_fast_answer_is_the_models_over_the_k_plane_and_its_boundaries(kx, ky, model, scale, altitude):
    from core.body.inertia import moments_from_k
    from core.errors import InertiaNotPhysicalError

    moments = [float(v) for v in moments_from_k(kx, ky, scale)]
    try:
        fast, model_built = both_answers(moments, model, altitude)
    except InertiaNotPhysicalError:  # rounding can put a point on the square's edge a hair outside the body
        return
    assert fast == model_built


@pytest.mark.parametrize("model", ["gravity_gradient", "torque_free"])
@pytest.mark.parametrize("moments", DEGENERATE_MOMENTS)
def test_the_fast_answer_is_the_models_for_degenerate_moments(moments, model):
    fast, model_built = both_answers(moments, model)
    assert fast == model_built


@pytest.mark.parametrize("moments", DEGENERATE_MOMENTS[:3])
def test_degenerate_moments_answer_the_bytes_of_a_valid_response_model(client, moments):
    assert_bytes_of_the_model(client.post("/v1/stability", json={"inertia_kg_m2": moments,
                                                                 "orbit": {"altitude_km": 500.0}}))
