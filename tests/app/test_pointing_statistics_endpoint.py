"""POST /v1/pointing-budget with `statistics`: the ECSS indices over HTTP, their 422s, the Monte Carlo beside them,
the picture, and the budget without statistics byte for byte as before."""

import copy
import math

import numpy as np
import pytest

from core.disturbances import models as dist
from core.orbit import circular_orbit
from core.pointing.budget import design_plant, pointing_budget
from core.pointing.sources import random_body_torque, scale_distribution, with_scale
from core.pointing.statistics import pointing_statistics, statistics_sources, statistics_spec

from .conftest import make_client

ROUNDING = 1e-12
"""JSON floats round-trip exactly (orjson's shortest repr): the same core call gives the same numbers."""

DAMPED = {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0},
          "damper": {"kind": "rate", "coefficients_n_m_s": [0.05, 0.05, 0.05]}}
"""The rate-damped Lagrange design: every mode decays, so white torque noise has a stationary variance."""
SOURCES = [
    {"kind": "constant_body", "name": "leak", "torque_n_m": [0.0, 0.0, 1e-7],
     "scale": {"kind": "uniform", "low": 0.5, "high": 1.5}},
    {"kind": "harmonic_body", "name": "orbit rate", "harmonic": 1, "cos_n_m": [1e-7, 0.0, 0.0],
     "sin_n_m": [0.0, 0.0, 0.0]},
    {"kind": "random_body", "name": "noise", "psd_n2_m2_per_hz": [1e-10, 1e-10, 1e-10]},
]
STATISTICS = {"indices": [{"index": "ape"}, {"index": "rpe", "window_s": 60.0}], "probability": 0.9,
              "interpretation": "mixed", "line_of_sight": [1.0, 0.0, 0.0],
              "requirements_deg": {"ape": [0.5, 0.5, 0.5]}}
BODY = {**DAMPED, "disturbances": SOURCES, "statistics": STATISTICS}

# the budget's answers on main before the statistics existed (2873f38; its nonlinear check names the simulator
# core.simulation.nonlinear), benchmarks/response_hashes.py --pointing-only
HASHES_BEFORE = {
    "/v1/pointing-budget (12 bodies)": "b9acb7d75ed8940a38113c201dfe1e6bc2ba1d10da8e2c0f56cbbc0dc9e51094",
    "/v1/plots/pointing-budget (12 bodies)": "f1482ed567b1c394254eb172bc3f0e86a81ceffc83f7843055d17259a0b62fd0",
}


def post(client, body, path="/v1/pointing-budget"):
    return client.post(path, json=body)


def core_statistics(spec_kwargs):
    """The same budget computed by core directly (principal axes, SI)."""
    orbit = circular_orbit(altitude_m=500e3)
    models = [with_scale(dist.constant_torque([0.0, 0.0, 1e-7], name="leak"),
                         scale_distribution("uniform", low=0.5, high=1.5)),
              dist.harmonic_torque(1, [1e-7, 0.0, 0.0], [0.0, 0.0, 0.0], name="orbit rate"),
              random_body_torque([1e-10, 1e-10, 1e-10], name="noise")]
    plant = design_plant([100.0, 200.0, 250.0], orbit.mean_motion_rad_s, [0.05, 0.05, 0.05])
    budget = pointing_budget([100.0, 200.0, 250.0], orbit, models, plant=plant)
    return pointing_statistics(plant, statistics_sources(budget, models), statistics_spec(**spec_kwargs))


def test_the_answer_is_cores_statistics_with_requirements(client):
    r = post(client, BODY)
    assert r.status_code == 200, r.text
    st = r.json()["statistics"]
    want = core_statistics({"indices": [("ape", None, None), ("rpe", 60.0, None)], "probability": 0.9,
                            "line_of_sight": [1.0, 0.0, 0.0],
                            "requirements_rad": {"ape": [math.radians(0.5)] * 3}})
    assert st["bounded"] is True and st["interpretation"] == "mixed" and st["method"] == "advanced"
    assert [ix["index"] for ix in st["indices"]] == ["ape", "rpe"]
    assert st["indices"][1]["window_s"] == 60.0 and st["indices"][0]["window_s"] is None
    for got, ix in zip(st["indices"], want.indices, strict=True):
        np.testing.assert_allclose(got["total_rad"], ix.total_rad, rtol=ROUNDING)
        assert got["line_of_sight_rad"] == pytest.approx(ix.line_of_sight_rad, rel=ROUNDING)
        assert [s["name"] for s in got["sources"]] == ["leak", "orbit rate", "noise"]
        for s, w in zip(got["sources"], ix.sources, strict=True):
            np.testing.assert_allclose(s["std_rad"], w.std_rad, rtol=ROUNDING, atol=1e-300)
    ape = st["indices"][0]
    assert ape["requirement_rad"] == pytest.approx([math.radians(0.5)] * 3, rel=ROUNDING)
    assert ape["compliant"] is True
    np.testing.assert_allclose(ape["margin_rad"], np.radians(0.5) - np.array(ape["total_rad"]), rtol=1e-12)
    assert st["indices"][1]["requirement_rad"] is None and st["indices"][1]["compliant"] is None
    assert st["monte_carlo"] is None and st["indices"][0]["monte_carlo"] is None


def test_without_statistics_the_answer_has_no_statistics_key(client):
    body = {k: v for k, v in BODY.items() if k != "statistics"}
    body["disturbances"] = SOURCES[:2]  # random_body needs statistics
    plain = post(client, body)
    assert plain.status_code == 200 and "statistics" not in plain.json()
    assert post(client, {**body, "statistics": None}).content == plain.content


def test_without_statistics_the_answers_are_byte_for_byte_those_before_statistics(client):
    from benchmarks.response_hashes import pointing_budget_digests

    assert dict(pointing_budget_digests(client)) == HASHES_BEFORE


@pytest.mark.parametrize(("change", "field", "message"), [
    (lambda b: (b["statistics"].update(interpretation="temporal"),
                b["disturbances"][0].update(scale={"kind": "normal", "mean": 1.0, "std": 0.1})),
     "statistics.interpretation",
     "the temporal interpretation takes the worst ensemble member, so every ensemble distribution must be bounded: "
     "expected a uniform scale (or none), found normal on source 'leak'"),
    (lambda b: b.pop("statistics"), "statistics",
     "a random_body torque has no steady response, only statistics: expected a statistics block with it, found none"),
    (lambda b: b["statistics"]["indices"].append({"index": "ape", "window_s": 10.0}), "statistics.indices[2]",
     "ape is the error itself: it takes no window_s or separation_s"),
    (lambda b: b["statistics"]["indices"].append({"index": "pde", "window_s": 10.0}), "statistics.indices[2]",
     "pde compares two windows: give separation_s (s)"),
    (lambda b: b["statistics"].update(requirements_deg={"mpe": [1.0, 1.0, 1.0]}), "statistics",
     "the requirements name mpe, which indices does not ask for"),
    (lambda b: b["disturbances"][2].update(psd_n2_m2_per_hz=[1e-10, -1e-12, 0.0]), "disturbances[2]",
     "psd_n2_m2_per_hz must be >= 0 on every axis"),
    (lambda b: b["disturbances"][0].update(scale={"kind": "uniform", "low": 2.0, "high": 1.0}),
     "disturbances[0].constant_body.scale", "uniform needs low <= high, found low = 2 > high = 1"),
])
def test_refused_statistics_say_what_was_expected(client, change, field, message):
    body = copy.deepcopy(BODY)
    change(body)
    r = post(client, body)
    assert r.status_code == 422, r.text
    errors = r.json()["errors"]
    assert any((e["field"] or "").startswith(field) and message in e["message"] for e in errors), errors


def test_simulate_refuses_an_ensemble_disturbance(client):
    body = {**DAMPED, "duration": {"orbits": 1}, "disturbances": [SOURCES[0]]}
    r = client.post("/v1/simulate", json=body)
    assert r.status_code == 422
    assert r.json()["errors"][0]["message"].startswith(
        "disturbances[0]: a random_body torque and a scale describe an ensemble: /v1/pointing-budget (statistics) "
        "and /v1/sweeps take them; found a scale")


def test_unbounded_noise_is_named_not_a_number(client):
    undamped = {k: v for k, v in BODY.items() if k != "damper"}
    st = post(client, undamped).json()["statistics"]
    assert st["bounded"] is False and st["source"] == "noise" and st["mode"] is not None
    assert all(ix["total_rad"] == [None, None, None] for ix in st["indices"])


def test_a_monte_carlo_over_the_work_limit_is_refused():
    body = copy.deepcopy(BODY)
    body["statistics"]["monte_carlo"] = {"runs": 1000, "seed": 1}
    with make_client(max_monte_carlo_work=1000) as c:
        r = post(c, body)
    assert r.status_code == 422
    e = r.json()["errors"][0]
    assert e["field"] == "statistics.monte_carlo.runs"
    assert "the limit is 1000 (GG_MAX_MONTE_CARLO_WORK)" in e["message"]


CONFIDENCE = 0.999
"""The intervals' level: the analytic quantile falls outside one of the 8 intervals below with probability
<= 8 x 0.001 for an unlucky seed; with this seed it does not."""


def test_the_linear_monte_carlo_brackets_the_analytic_quantile(client):
    """Mixed interpretation, advanced method: the analytic value is the exact quantile of the pooled distribution
    (uniform bias factor, orbit harmonic at a uniform time, Gaussian noise), and the Monte Carlo samples exactly
    that (one uniform instant per member), so its order-statistics interval must hold it, per axis and for the
    line of sight."""
    body = copy.deepcopy(BODY)
    body["statistics"]["monte_carlo"] = {"runs": 3000, "seed": 7, "confidence": CONFIDENCE}
    r = post(client, body)
    assert r.status_code == 200, r.text
    st = r.json()["statistics"]
    assert st["monte_carlo"]["runs"] == 3000 and st["monte_carlo"]["bounded"] is True
    for ix in st["indices"]:
        mc = ix["monte_carlo"]
        for lo, value, hi in zip(mc["lower_rad"], ix["total_rad"], mc["upper_rad"], strict=True):
            assert lo <= value <= hi, (ix["index"], lo, value, hi)
        assert mc["line_of_sight_lower_rad"] <= ix["line_of_sight_rad"] <= mc["line_of_sight_upper_rad"]


def test_the_monte_carlo_is_reproducible_and_depends_on_the_seed(client):
    body = copy.deepcopy(BODY)
    body["statistics"]["monte_carlo"] = {"runs": 50, "seed": 3}
    a, b = post(client, body).json(), post(client, body).json()
    assert a == b
    body["statistics"]["monte_carlo"]["seed"] = 4
    c = post(client, body).json()
    assert c["statistics"]["indices"][0]["monte_carlo"] != a["statistics"]["indices"][0]["monte_carlo"]


@pytest.mark.parametrize(("fmt", "media", "magic"), [("svg", "image/svg+xml", b"<?xml"), ("png", "image/png",
                                                                                         b"\x89PNG")])
def test_the_picture_draws_the_indices(client, fmt, media, magic):
    r = client.post("/v1/plots/pointing-budget", json={**BODY, "format": fmt})
    assert r.status_code == 200, r.text
    assert r.headers["content-type"] == media and r.content.startswith(magic)
    plain = client.post("/v1/plots/pointing-budget", json={**BODY, "format": fmt, "statistics": None,
                                                           "disturbances": SOURCES[:2]})
    assert plain.status_code == 200 and plain.content != r.content


@pytest.mark.slow
def test_the_nonlinear_monte_carlo_agrees_with_the_linear_one(client):
    """Small angles (~0.3 deg): the nonlinear simulator's members, their noise as sinusoids, give the linear
    model's quantiles to within the sampling error of 150 members (their intervals overlap) and the 3 % the
    spectral representation's finite band and the nonlinear terms may cost."""
    body = copy.deepcopy(BODY)
    body["statistics"]["monte_carlo"] = {"runs": 150, "seed": 2, "model": "nonlinear", "confidence": CONFIDENCE}
    r = post(client, body)
    assert r.status_code == 200, r.text
    st = r.json()["statistics"]
    assert st["monte_carlo"]["model"] == "nonlinear" and st["monte_carlo"]["failed_runs"] == 0
    assert "sinusoids" in st["monte_carlo"]["method"]
    for ix in st["indices"]:
        mc = ix["monte_carlo"]
        for lo, value, hi in zip(mc["lower_rad"], ix["total_rad"], mc["upper_rad"], strict=True):
            assert 0.97 * lo <= value <= 1.03 * hi, (ix["index"], lo, value, hi)


def test_given_axes_report_the_statistics_of_the_given_axes(client):
    """Structure axes turned 30 deg about z from the principal ones: every vector of the request given in them.
    The z axis is common, so its index is the principal one's; the line of sight is the same direction, so its
    error is too (rtol 1e-6: the tensor's eigenvectors and the turned torques round at ~1e-12, the quantile grid
    does not amplify that beyond 1e-6)."""
    c, s_ = math.cos(math.radians(30.0)), math.sin(math.radians(30.0))
    r = np.array([[c, -s_, 0.0], [s_, c, 0.0], [0.0, 0.0, 1.0]])
    given = copy.deepcopy(BODY)
    given.update(body_axes="given", inertia_kg_m2=(r @ np.diag([100.0, 200.0, 250.0]) @ r.T).tolist())
    given["disturbances"][1]["cos_n_m"] = (r @ [1e-7, 0.0, 0.0]).tolist()
    given["statistics"]["line_of_sight"] = r[:, 0].tolist()
    a, b = post(client, BODY), post(client, given)
    assert a.status_code == 200 and b.status_code == 200, b.text
    assert b.json()["statistics"]["bounded"] is True
    for p_ix, g_ix in zip(a.json()["statistics"]["indices"], b.json()["statistics"]["indices"], strict=True):
        assert g_ix["total_rad"][2] == pytest.approx(p_ix["total_rad"][2], rel=1e-6)
        assert g_ix["line_of_sight_rad"] == pytest.approx(p_ix["line_of_sight_rad"], rel=1e-6)
        assert g_ix["total_rad"][0] != pytest.approx(p_ix["total_rad"][0], rel=1e-3)  # x is another direction


def test_the_ensemble_interpretation_bounds_its_memory(client):
    body = copy.deepcopy(BODY)
    body["statistics"].update(interpretation="ensemble", monte_carlo={"runs": 100_000, "seed": 1})
    r = post(client, body)
    assert r.status_code == 422
    assert "the ensemble interpretation keeps every member at 256 instants" in r.json()["errors"][0]["message"]
    body["statistics"]["monte_carlo"]["runs"] = 300
    st = post(client, body).json()["statistics"]
    assert st["interpretation"] == "ensemble" and st["indices"][0]["monte_carlo"]["quantile_rad"][2] > 0


def test_a_monte_carlo_whose_histories_are_too_long_is_refused(client):
    body = copy.deepcopy(BODY)
    body["statistics"]["indices"].append({"index": "pde", "window_s": 10.0, "separation_s": 1e8})
    body["statistics"]["monte_carlo"] = {"runs": 2, "seed": 1}
    r = post(client, body)
    assert r.status_code == 422
    e = r.json()["errors"][0]
    assert e["field"] == "statistics.monte_carlo" and "(GG_MAX_SAMPLES): use shorter windows" in e["message"]
