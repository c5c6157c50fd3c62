"""Central bodies by name: orbit.body sets mu and radius, as /v1/info advertises them."""

import pytest

from app.schemas.orbit import OrbitIn
from core.constants import BODIES

from .conftest import LAGRANGE


def test_every_body_in_info_can_be_chosen_by_name(client):
    bodies = client.get("/v1/info").json()["bodies"]
    assert set(bodies) == set(BODIES) and {"moon", "mars"} <= set(bodies)
    for name, constants in bodies.items():
        by_name = client.post("/v1/stability", json={**LAGRANGE, "orbit": {"altitude_km": 100.0, "body": name}})
        by_value = client.post("/v1/stability", json={**LAGRANGE, "orbit": {
            "altitude_km": 100.0, "mu_km3_s2": constants["mu_km3_s2"], "body_radius_km": constants["radius_km"]}})
        assert by_name.status_code == 200, by_name.json()
        assert by_name.json() == by_value.json()
        assert by_name.json()["orbit"]["mu_km3_s2"] == constants["mu_km3_s2"]


def test_the_moon_is_not_the_earth(client):
    moon = client.post("/v1/stability", json={**LAGRANGE, "orbit": {"altitude_km": 100.0, "body": "moon"}}).json()
    earth = client.post("/v1/stability", json={**LAGRANGE, "orbit": {"altitude_km": 100.0}}).json()
    assert moon["orbit"]["body_radius_km"] == pytest.approx(1737.4)  # exact constant, approx only for km rounding
    assert moon["orbit"]["period_s"] > earth["orbit"]["period_s"]


@pytest.mark.parametrize("extra, found", [
    ({"mu_km3_s2": 398600.4418}, "found mu_km3_s2 = 398600.4418"),
    ({"body_radius_km": 1000.0}, "found body_radius_km = 1000.0"),
])
def test_body_with_other_constants_is_refused(client, extra, found):
    r = client.post("/v1/stability", json={**LAGRANGE, "orbit": {"altitude_km": 100.0, "body": "moon", **extra}})
    assert r.status_code == 422
    detail = r.json()["detail"]
    assert "give body or mu_km3_s2 / body_radius_km, not both: body 'moon' sets mu_km3_s2 = 4902.800066" in detail
    assert found in detail


def test_an_unknown_body_names_the_known_ones(client):
    r = client.post("/v1/stability", json={**LAGRANGE, "orbit": {"altitude_km": 100.0, "body": "pluto"}})
    assert r.status_code == 422
    assert "orbit.body" in r.json()["detail"] and "'moon'" in r.json()["detail"]


def test_a_named_orbit_dumped_and_read_back_validates_again():
    """A sweep stores its spec as model_dump and validates it again when it runs."""
    orbit = OrbitIn.model_validate({"altitude_km": 100.0, "body": "mars"})
    again = OrbitIn.model_validate(orbit.model_dump(mode="json", exclude_none=True))
    assert again == orbit and again.to_core().mu_m3_s2 == BODIES["mars"][0]


def test_radius_is_checked_against_the_named_body():
    with pytest.raises(ValueError, match="radius_km = 2000 must exceed body_radius_km = 3396.19"):
        OrbitIn.model_validate({"radius_km": 2000.0, "body": "mars"})
    assert OrbitIn.model_validate({"radius_km": 2000.0, "body": "moon"}).to_core().altitude_m == pytest.approx(262.6e3)
