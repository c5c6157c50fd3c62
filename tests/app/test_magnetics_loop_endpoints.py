"""POST /v1/magnetics/hysteresis-loop and POST /v1/plots/hysteresis-loop: the rod model's loop over HTTP."""

import math

import numpy as np
import pytest

from app.schemas.magnetics import HYSTERESIS_LOOP_EXAMPLES, MAX_LOOP_H_A_M, MAX_LOOP_SAMPLES, MIN_LOOP_SAMPLES

ROD = {"coercivity_a_m": 12.0, "remanence_t": 0.004, "saturation_t": 0.027}
"""Apparent values of a 95 mm HyMu-80 rod (docs/magnetics.md)."""
GRID_RTOL = 1e-12
"""The H grid is linspace(-h_max, h_max): exact but for the last bits of the arithmetic."""
BRANCH_ATOL_T = 1e-7
"""B(0) = +-Br and B(-+Hc) = 0 on the grid points nearest H = 0 and -+Hc: the branches' slope near there is at most
2 Bs k / pi ~ 6e-4 T per A/m, and with 12001 samples over +-600 A/m a point lies within 0.05 A/m of them; the
rod model's own integration error is far below that. Only odd samples put 0 and +-Hc on the grid; the test uses
such a grid, so what is left is the model's integration error (a small multiple of its tolerance)."""
TURN_RTOL = 5e-3
"""The traced loop's area against the limiting loop's at h_max = 50 Hc: the turn near +-h_max, where the
differential form leaves the branch for the other one, costs 0.16 % of the area; the area is nearly proportional to
Hc, so a coercivity 0.5 % off would already leave the band."""


def loop(client, **body):
    r = client.post("/v1/magnetics/hysteresis-loop", json={"rod": ROD, **body})
    assert r.status_code == 200, r.text
    return r.json()


def test_the_loop_has_its_invariants(client):
    out = loop(client, h_max_a_m=600.0, samples=12001)
    h = np.array(out["h_a_m"])
    down, up = np.array(out["b_descending_t"]), np.array(out["b_ascending_t"])
    assert out["samples"] == h.size == down.size == up.size == 12001
    assert h[0] == -600.0 and h[-1] == 600.0 and np.all(np.diff(h) > 0)
    assert h == pytest.approx(np.linspace(-600.0, 600.0, 12001), rel=GRID_RTOL)
    zero = int(np.argmin(np.abs(h)))
    assert down[zero] == pytest.approx(ROD["remanence_t"], abs=BRANCH_ATOL_T)
    assert up[zero] == pytest.approx(-ROD["remanence_t"], abs=BRANCH_ATOL_T)
    hc = ROD["coercivity_a_m"]
    assert down[int(np.argmin(np.abs(h + hc)))] == pytest.approx(0.0, abs=BRANCH_ATOL_T)
    assert up[int(np.argmin(np.abs(h - hc)))] == pytest.approx(0.0, abs=BRANCH_ATOL_T)
    assert np.all(np.abs(down) < ROD["saturation_t"]) and np.all(np.abs(up) < ROD["saturation_t"])
    assert np.all(down >= up - BRANCH_ATOL_T)  # the descending branch lies above the ascending one
    # the area is the integral of the two branches' difference, here by the trapezoid rule on the same grid
    assert out["loop_area_j_m3"] == pytest.approx(float(np.trapezoid(down - up, h)), rel=1e-3)
    assert out["loop_energy_j"] is None
    assert (out["coercivity_a_m"], out["remanence_t"], out["saturation_t"]) == (12.0, 0.004, 0.027)


def test_the_limiting_loop_area_matches_its_closed_form(client):
    """The limiting loop's branches are (2 Bs / pi) atan(k (H +- Hc)): the area between them has a closed form.
    The traced loop follows them but turns inside them near +-h_max (the differential form), so its area is a
    little smaller: within TURN_RTOL, and a traced loop that were not the model's would miss it."""
    out = loop(client, h_max_a_m=600.0, samples=4001)
    bs, br, hc, hm = ROD["saturation_t"], ROD["remanence_t"], ROD["coercivity_a_m"], 600.0
    k = math.tan(math.pi * br / (2 * bs)) / hc

    def primitive(x):  # integral of atan(k x) dx
        return x * math.atan(k * x) - math.log1p((k * x) ** 2) / (2 * k)

    area = 2 * bs / math.pi * (primitive(hm + hc) - primitive(-hm + hc) - primitive(hm - hc) + primitive(-hm - hc))
    assert out["limiting_area_j_m3"] == pytest.approx(area, rel=1e-6)  # trapezoids on 4001 points: ~1e-8
    assert area * (1 - TURN_RTOL) < out["loop_area_j_m3"] < area


def test_a_volume_gives_the_energy_per_cycle(client):
    out = loop(client, volume_m3=7.5e-8, samples=1001)
    assert out["loop_energy_j"] == pytest.approx(out["loop_area_j_m3"] * 7.5e-8, rel=1e-15)


def test_material_values_go_through_the_demagnetising_factor(client):
    """A long thin rod's apparent loop is far flatter than its material's: a smaller remanence at the same Bs."""
    body = HYSTERESIS_LOOP_EXAMPLES["material"]["value"]
    r = client.post("/v1/magnetics/hysteresis-loop", json=body)
    assert r.status_code == 200, r.text
    out = r.json()
    assert out["rod"]["parameters"] == "material"
    assert 0 < out["remanence_t"] < body["rod"]["remanence_t"]
    assert out["loop_energy_j"] == pytest.approx(out["loop_area_j_m3"] * body["volume_m3"], rel=1e-15)


@pytest.mark.parametrize("name", sorted(HYSTERESIS_LOOP_EXAMPLES))
def test_the_examples_are_answered(client, name):
    r = client.post("/v1/magnetics/hysteresis-loop", json=HYSTERESIS_LOOP_EXAMPLES[name]["value"])
    assert r.status_code == 200, r.text


@pytest.mark.parametrize(("body", "field", "message"), [
    ({"samples": MIN_LOOP_SAMPLES - 1}, "samples", f"must be >= {MIN_LOOP_SAMPLES}, found {MIN_LOOP_SAMPLES - 1}"),
    ({"samples": MAX_LOOP_SAMPLES + 1}, "samples", f"must be <= {MAX_LOOP_SAMPLES}"),
    ({"h_max_a_m": 0.0}, "h_max_a_m", "must be > 0"),
    ({"h_max_a_m": 2 * MAX_LOOP_H_A_M}, "h_max_a_m", f"must be <= {MAX_LOOP_H_A_M:g}"),
    ({"rod": {**ROD, "remanence_t": 0.03}}, "rod",
     "remanence_t must be less than saturation_t (the loop's atan reaches Br only below Bs); found remanence_t = "
     "0.03 T >= saturation_t = 0.027 T"),
    ({"rod": {**ROD, "parameters": "material", "length_m": 0.095}}, "rod",
     "material values need the rod's length_m and diameter_m (for its demagnetising factor); found no diameter_m"),
    ({"rod": {**ROD, "parameters": "material", "length_m": 0.001, "diameter_m": 0.01}}, "rod",
     "a rod's diameter_m must be less than its length_m; found diameter_m = 0.01 m >= length_m = 0.001 m"),
    ({"rod": {**ROD, "length_m": 0.095}}, "rod",
     "length_m and diameter_m go with parameters material (apparent values already hold the rod's shape); found "
     "parameters apparent"),
    ({"rod": {**ROD, "coercivity_a_m": 0.0}}, "rod.coercivity_a_m", "must be >= 1e-06"),
])
def test_refusals_name_the_field_and_say_why(client, body, field, message):
    r = client.post("/v1/magnetics/hysteresis-loop", json={"rod": ROD, **body})
    assert r.status_code == 422, r.text
    errors = r.json()["errors"]
    assert errors[0]["field"] == field and message in errors[0]["message"], errors


PICTURES = [("svg", "image/svg+xml", b"<?xml"), ("png", "image/png", b"\x89PNG")]


@pytest.mark.parametrize(("fmt", "media", "magic"), PICTURES)
def test_the_loop_as_a_picture(client, fmt, media, magic):
    body = {"rod": ROD, "samples": 801, "width_px": 400, "height_px": 300}
    r = client.post("/v1/plots/hysteresis-loop", json={**body, "format": fmt})
    assert r.status_code == 200 and r.headers["content-type"].startswith(media) and r.content.startswith(magic)
    assert r.headers["content-disposition"] == f'inline; filename="hysteresis-loop.{fmt}"'
    if fmt == "svg":
        assert b'width="400px" height="300px"' in r.content
        assert r.content == client.post("/v1/plots/hysteresis-loop", json={**body, "format": fmt}).content
    by_accept = client.post("/v1/plots/hysteresis-loop", json=body, headers={"Accept": media})
    assert by_accept.status_code == 200 and by_accept.headers["content-type"].startswith(media)


def test_the_picture_refuses_json_and_an_accept_it_cannot_meet(client):
    r = client.post("/v1/plots/hysteresis-loop", json={"rod": ROD, "format": "json"})
    assert r.status_code == 422 and r.json()["errors"][0]["field"] == "format"
    r = client.post("/v1/plots/hysteresis-loop", json={"rod": ROD}, headers={"Accept": "text/csv"})
    assert r.status_code == 406
