"""/v1/stability answers with bytes its router serialised (app.routers.stability.model_bytes): FastAPI's
response_model no longer validates them, so these tests do: every example's body is a StabilityResponse
and is exactly the bytes that model writes."""

import pytest

from app.schemas.stability import STABILITY_EXAMPLES, StabilityResponse


@pytest.mark.parametrize("name", sorted(STABILITY_EXAMPLES))
def test_each_example_answers_the_bytes_of_a_valid_response_model(client, name):
    r = client.post("/v1/stability", json=STABILITY_EXAMPLES[name]["value"])
    assert r.status_code == 200, r.text
    assert r.headers["content-type"] == "application/json"
    model = StabilityResponse.model_validate_json(r.content)  # raises if a field is missing or of the wrong type
    assert model.model_dump_json().encode() == r.content
