"""One body everywhere: POST /v1/plots/stability-diagram takes a /v1/stability body as it is."""

import json

import pytest

from .conftest import LAGRANGE
from .server_process import ROOT

DIAGRAM = "/v1/plots/stability-diagram"
MASS_MODEL = {"mass_model": json.loads((ROOT / "examples" / "mass-properties.json").read_text()),
              "orbit": {"altitude_km": 500.0}}


@pytest.mark.parametrize("fmt", ["svg", "png"])
def test_a_stability_body_draws_the_diagram_of_its_designs_list(client, fmt):
    for body in (LAGRANGE, {**LAGRANGE, "model": "torque_free"}):
        from_body = client.post(DIAGRAM, json={**body, "format": fmt})
        from_list = client.post(DIAGRAM, json={"designs": [{"inertia_kg_m2": body["inertia_kg_m2"]}], "format": fmt})
        assert from_body.status_code == 200, from_body.text
        assert from_body.content == from_list.content


def test_a_mass_model_body_is_marked_at_its_principal_moments(client):
    moments = client.post("/v1/stability", json=MASS_MODEL).json()["inertia"]["principal_moments_kg_m2"]
    from_body = client.post(DIAGRAM, json=MASS_MODEL)
    assert from_body.status_code == 200, from_body.text
    assert from_body.content == client.post(DIAGRAM, json={"designs": [{"inertia_kg_m2": moments}]}).content


def test_the_bodys_design_comes_first_then_the_list(client):
    other = {"label": "other", "kx": -0.3, "ky": -0.1}
    both = client.post(DIAGRAM, json={**LAGRANGE, "label": "mine", "designs": [other]})
    listed = client.post(DIAGRAM, json={"designs": [{"label": "mine", "inertia_kg_m2": LAGRANGE["inertia_kg_m2"]},
                                                    other]})
    assert both.status_code == 200 and both.content == listed.content
    assert b"mine" in both.content


@pytest.mark.parametrize("body, field, message", [
    ({"orbit": {"altitude_km": 500.0}}, None, "orbit describe the design of inertia_kg_m2 or mass_model; found "
     "orbit but neither of those"),
    ({"inertia_kg_m2": [1.0, 1.0, 5.0], "orbit": {"altitude_km": 500.0}}, "inertia_kg_m2",
     "inertia_kg_m2 violates the triangle inequality"),
    ({**LAGRANGE, "orbit": {"eccentricity": 0.1, "perigee_altitude_km": 500.0}}, "orbit.eccentricity",
     "expected eccentricity 0, found 0.1"),
    ({**LAGRANGE, "designs": [{"kx": 0.1, "ky": 0.2}] * 20}, None, "21 designs (inertia_kg_m2 or mass_model, "
     "and 20 in designs) exceed the limit of 20"),
    ({**MASS_MODEL, "inertia_kg_m2": [1.0, 2.0, 2.5]}, None, "give inertia_kg_m2 or mass_model, not both"),
])
def test_a_stability_body_is_refused_as_there(client, body, field, message):
    r = client.post(DIAGRAM, json=body)
    assert r.status_code == 422, r.text
    assert message in r.json()["detail"]
    assert r.json()["errors"][0]["field"] == field
