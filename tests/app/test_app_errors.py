"""Bad requests: a table of (endpoint, body, status, field, message), limits, body size, CORS."""

import re
import threading
import time
from types import SimpleNamespace

import anyio
import pytest

from app.compute import install_limiter, run_heavy
from app.errors import ERROR_TABLE, ServerBusyError, error_response, lookup
from app.main import create_app
from app.settings import Settings
from core import errors as core_errors

from .conftest import LAGRANGE, make_client

LEO = {"altitude_km": 500.0}  # a circular orbit 500 km up
I3 = [100.0, 200.0, 250.0]

# (path, body, field, message regex); every one must be a 422 whose detail names the field
BAD = [
    ("/v1/stability", {"inertia_kg_m2": [50, 100, 200], "orbit": LEO}, "inertia_kg_m2",
     r"^inertia_kg_m2 violates the triangle inequality: Ix \+ Iy = 150 < Iz = 200$"),
    ("/v1/stability", {"inertia_kg_m2": [-1, 200, 250], "orbit": LEO}, "inertia_kg_m2",
     r"Ix must be positive, found -1"),
    ("/v1/stability", {"inertia_kg_m2": [100, 200], "orbit": LEO}, "inertia_kg_m2",
     r"must be \[Ix, Iy, Iz\] .* or a symmetric 3x3 tensor"),
    ("/v1/stability", {"inertia_kg_m2": [100, 200, "x"], "orbit": LEO}, "inertia_kg_m2",
     r"entry \[2\] must be a number"),
    ("/v1/stability", {"inertia_kg_m2": [100, True, 250], "orbit": LEO}, "inertia_kg_m2",
     r"entry \[1\] must be a number"),
    ("/v1/stability", {"inertia_kg_m2": [[1, 2, 3], [4, 5, 6], [7, 8, 9]], "orbit": LEO}, "inertia_kg_m2",
     r"must be symmetric"),
    ("/v1/stability", {"inertia_kg_m2": [[100, 0, 0], [0, 200, 0], [0, 0, -250]], "orbit": LEO}, "inertia_kg_m2",
     r"must be positive definite"),
    ("/v1/stability", {"inertia_kg_m2": [[1, 2, 3], [4, 5]], "orbit": LEO}, "inertia_kg_m2", r"must be \[Ix, Iy, Iz\]"),
    ("/v1/stability", {"inertia_kg_m2": [1e20, 1e20, 1e20], "orbit": LEO}, "inertia_kg_m2", r"must be at most 1e\+15"),
    ("/v1/stability", {"orbit": LEO}, "inertia_kg_m2", r"is required"),
    ("/v1/stability", {"inertia_kg_m2": I3}, "orbit", r"is required"),
    ("/v1/stability", {"inertia_kg_m2": I3, "orbit": {"altitude_km": 500, "radius_km": 7000}}, "orbit",
     r"give exactly one of altitude_km, radius_km, period_s, mean_motion_rad_s; found altitude_km, radius_km"),
    ("/v1/stability", {"inertia_kg_m2": I3, "orbit": {}}, "orbit", r"give exactly one of .*; found none"),
    ("/v1/stability", {"inertia_kg_m2": I3, "orbit": {"altitude_kms": 500}}, "orbit.altitude_kms",
     r"is not a known field \(did you mean altitude_km\?\); allowed fields are altitude_km, radius_km"),
    ("/v1/stability", {"inertia_kg_m2": I3, "orbit": LEO, "modle": "torque_free"}, "modle",
     r"is not a known field \(did you mean model\?\)"),
    ("/v1/stability", {"inertia_kg_m2": I3, "orbit": {"altitude_km": -5}}, "orbit.altitude_km",
     r"must be > 0, found -5"),
    ("/v1/stability", {"inertia_kg_m2": I3, "orbit": {"altitude_km": "500"}}, "orbit.altitude_km",
     r"must be a number, found \"500\""),
    ("/v1/stability", {"inertia_kg_m2": I3, "orbit": {"altitude_km": 1e300}}, "orbit.altitude_km",
     r"must be <= 1e\+09"),
    ("/v1/stability", {"inertia_kg_m2": I3, "orbit": {"radius_km": 6000}}, "orbit",
     r"radius_km = 6000 must exceed body_radius_km = 6378.137"),
    ("/v1/stability", {"inertia_kg_m2": I3, "orbit": {"period_s": 3000}}, "orbit",
     r"orbit radius must exceed the body radius .* \(from period_s\)"),
    ("/v1/stability", {"inertia_kg_m2": I3, "orbit": {"altitude_km": 500, "mu_km3_s2": 0}}, "orbit.mu_km3_s2",
     r"must be > 0"),
    ("/v1/stability", {"inertia_kg_m2": I3, "orbit": LEO, "model": "foo"}, "model",
     r"must be one of 'gravity_gradient' or 'torque_free'; found \"foo\""),
    ("/v1/stability", {"inertia_kg_m2": I3, "orbit": {"perigee_altitude_km": 500, "eccentricity": 0.1}},
     "orbit.eccentricity", r"eccentric orbits are supported by /v1/simulate, /v1/linear-model, "
                           r"/v1/plots/time-history and /v1/eccentric/\*, not here"),
    ("/v1/stability", {"inertia_kg_m2": I3, "orbit": {"altitude_km": 500, "eccentricity": 0.1}}, "orbit",
     r"an eccentric orbit \(eccentricity 0.1\) is sized by perigee_altitude_km alone; found altitude_km"),
    ("/v1/stability", {"inertia_kg_m2": I3, "orbit": {"perigee_altitude_km": 500, "eccentricity": 1.0}},
     "orbit.eccentricity", r"must be < 1"),
    ("/v1/linear-model", {"inertia_kg_m2": [50, 100, 200], "orbit": LEO}, "inertia_kg_m2", r"triangle inequality"),
    ("/v1/linear-model", {"inertia_kg_m2": I3, "orbit": LEO, "model": "nonlinear"}, "model", r"must be one of"),
    ("/v1/torque", {**LAGRANGE}, None, r"give alpha_rad or alpha_deg \(1-2-3 Euler angles"),
    ("/v1/torque", {**LAGRANGE, "alpha_rad": [0, 0, 0], "alpha_deg": [0, 0, 0]}, None,
     r"give alpha_rad or alpha_deg, not both"),
    ("/v1/torque", {**LAGRANGE, "alpha_deg": [1, 2]}, "alpha_deg", r"must have at least 3 entries, found 2"),
    ("/v1/torque", {**LAGRANGE, "alpha_deg": [1, 2, 3, 4]}, "alpha_deg", r"must have at most 3 entries, found 4"),
    ("/v1/torque", {**LAGRANGE, "alpha_rad": [0, 0, 1e9]}, "alpha_rad[2]", r"must be <= 10000"),
    ("/v1/torque", {**LAGRANGE, "alpha_rad": [0, 0, 0], "masses": []}, "masses", r"must have at least 1 entries"),
    ("/v1/torque", {**LAGRANGE, "alpha_rad": [0, 0, 0], "masses": [{"mass_kg": -1, "position_m": [0, 0, 0]}]},
     "masses[0].mass_kg", r"must be > 0"),
    ("/v1/torque", {**LAGRANGE, "alpha_rad": [0, 0, 0], "masses": [{"mass_g": 1, "position_m": [0, 0, 0]}]},
     "masses[0].mass_g", r"is not a known field \(did you mean mass_kg\?\)"),
    ("/v1/simulate", {**LAGRANGE, "initial": {"alpha_rad": [0, 0, 0], "alpha_deg": [0, 0, 0]}}, "initial",
     r"give alpha_rad or alpha_deg, not both"),
    ("/v1/simulate", {**LAGRANGE, "initial": {"alpha_degs": [0, 0, 0]}}, "initial.alpha_degs",
     r"did you mean alpha_deg\?"),
    ("/v1/simulate", {**LAGRANGE, "duration": {"orbits": 1, "seconds": 10}}, "duration",
     r"give exactly one of orbits or seconds; found both"),
    ("/v1/simulate", {**LAGRANGE, "duration": {}}, "duration", r"give exactly one of orbits or seconds; found neither"),
    ("/v1/simulate", {**LAGRANGE, "duration": {"orbits": -1}}, "duration.orbits", r"must be > 0"),
    ("/v1/simulate", {**LAGRANGE, "samples": 1}, "samples", r"must be >= 2, found 1"),
    ("/v1/simulate", {**LAGRANGE, "samples": 10.5}, "samples", r"must be an integer|whole number"),
    ("/v1/simulate", {**LAGRANGE, "model": "linear", "orbit": {"perigee_altitude_km": 500, "eccentricity": 0.1}},
     None, r"no periodic pitch solution on the branch continued from the circular orbit at Kz = 0.4, e = 0.1"),
    ("/v1/simulate", {**LAGRANGE, "torque": "magnetic"}, "torque", r"must be one of 'gravity_gradient' or 'none'"),
    ("/v1/simulate", {**LAGRANGE, "rtol": 0.5}, "rtol", r"must be <= 0.001"),
    ("/v1/stability-map", {}, None, r"give a grid \(kx and ky\) or a list of points"),
    ("/v1/stability-map", {"kx": {"num": 10}}, None, r"a grid needs both kx and ky; found only kx"),
    ("/v1/stability-map", {"kx": {}, "ky": {}, "points": [[0, 0]]}, None, r"either a grid .* or points, not both"),
    ("/v1/stability-map", {"points": [[2, 0]]}, "points[0][0]", r"must be <= 1, found 2"),
    ("/v1/stability-map", {"points": [[0.1]]}, "points[0]", r"must have at least 2 entries"),
    ("/v1/stability-map", {"kx": {"min": 0.5, "max": 0.1}, "ky": {}}, "kx", r"max must exceed min"),
    ("/v1/stability-map", {"kx": {"num": 1}, "ky": {}}, "kx", r"with num = 1 the one value is min, so max must"),
    ("/v1/stability-map", {"kx": {"num": 0}, "ky": {}}, "kx.num", r"must be >= 1"),
]


@pytest.mark.parametrize("path, body, field, message", BAD, ids=[f"{p}:{m[:30]}" for p, _, _, m in BAD])
def test_bad_request_gets_422_naming_the_field(client, path, body, field, message):
    r = client.post(path, json=body)
    assert r.status_code == 422, r.text
    out = r.json()
    assert set(out) == {"detail", "errors"}
    assert any(re.search(message, e["message"]) for e in out["errors"]), out
    if field is not None:
        assert field in [e["field"] for e in out["errors"]], out
        assert field.split(".")[0].split("[")[0] in out["detail"]
    assert re.search(message, out["detail"])


RAW = [
    (b'{"inertia_kg_m2": [NaN, 200, 250], "orbit": {"altitude_km": 500}}', "inertia_kg_m2",
     r"entry \[0\] must be a finite number, found NaN"),
    (b'{"inertia_kg_m2": [100, 200, 250], "orbit": {"altitude_km": Infinity}}', "orbit.altitude_km",
     r"must be a finite number, found Infinity"),
    (b'{"inertia_kg_m2": [100, 200, 250], "orbit": {"altitude_km": -Infinity}}', "orbit.altitude_km",
     r"must be a finite number, found -Infinity"),
    (b'{"inertia_kg_m2": [1e400, 200, 250], "orbit": {"altitude_km": 500}}', "inertia_kg_m2",
     r"must be a finite number, found Infinity"),
    (b'{"inertia_kg_m2": [100, 200, 250], "orbit": {"altitude_km": 1' + b"0" * 400 + b"}}", "orbit.altitude_km",
     r"is too large: a number with 401 digits"),
    (b'{"inertia_kg_m2": [100, 200, 250], "orbit": {"altitude_km": 500}, "alpha_rad": [0, 0, NaN]}',
     "alpha_rad[2]", r"must be a finite number, found NaN"),
    (b'{"inertia_kg_m2": [100, 200', None, r"the request body is not valid JSON"),
    (b"[1, 2, 3]", None, r"must be an object"),
]


@pytest.mark.parametrize("content, field, message", RAW)
def test_non_finite_huge_and_malformed_json_get_422(client, content, field, message):
    path = "/v1/torque" if b"alpha_rad" in content else "/v1/stability"
    r = client.post(path, content=content, headers={"Content-Type": "application/json"})
    assert r.status_code == 422, r.text
    errors = r.json()["errors"]
    assert any(re.search(message, e["message"]) for e in errors), errors
    if field:
        assert field in [e["field"] for e in errors]


def test_missing_content_type_is_explained(client):
    r = client.post("/v1/stability", content=b'{"inertia_kg_m2": [100, 200, 250]}')
    assert r.status_code == 422
    assert "Content-Type: application/json" in r.json()["detail"]


def test_not_acceptable(client):
    r = client.post("/v1/simulate", json=LAGRANGE, headers={"Accept": "application/xml"})
    assert r.status_code == 406
    assert "application/json, text/csv" in r.json()["detail"]


def test_unknown_path_and_method_keep_the_error_shape(client):
    r = client.get("/v1/nothing")
    assert r.status_code == 404 and set(r.json()) == {"detail", "errors"}
    r = client.get("/v1/stability")
    assert r.status_code == 405


# --- limits from the settings --------------------------------------------------------------


@pytest.fixture(scope="module")
def tight():
    with make_client(max_samples=50, max_orbits=2, max_rate_rad_s=0.01, max_map_points=100, max_point_masses=2,
                     max_body_bytes=2000) as c:
        yield c


LIMITS = [
    ("/v1/simulate", {**LAGRANGE, "samples": 51}, "samples",
     r"samples = 51 exceeds the limit of 50 \(GG_MAX_SAMPLES\)"),
    ("/v1/simulate", {**LAGRANGE, "samples": 10, "duration": {"orbits": 2.5}}, "duration",
     r"the duration is 2.5 orbits .*; the limit is 2 orbits \(GG_MAX_ORBITS\)"),
    ("/v1/simulate", {**LAGRANGE, "samples": 10, "duration": {"seconds": 5677 * 3}}, "duration",
     r"the limit is 2 orbits \(GG_MAX_ORBITS\)"),
    ("/v1/simulate", {**LAGRANGE, "samples": 10, "initial": {"alpha_dot_rad_s": [0, 0.02, 0]}},
     "initial.alpha_dot_rad_s", r"\|alpha_dot\| = 0.02 rad/s exceeds the limit of 0.01 rad/s \(GG_MAX_RATE_RAD_S\)"),
    ("/v1/stability-map", {"kx": {"num": 11}, "ky": {"num": 10}}, "kx.num",
     r"the map has 110 points; the limit is 100 \(GG_MAX_MAP_POINTS\)"),
    ("/v1/torque", {**LAGRANGE, "alpha_rad": [0, 0, 0],
                    "masses": [{"mass_kg": 1, "position_m": [i, 0, 0]} for i in range(3)]},
     "masses", r"3 point masses exceed the limit of 2 \(GG_MAX_POINT_MASSES\)"),
]


@pytest.mark.parametrize("path, body, field, message", LIMITS)
def test_limits_from_settings_get_422_stating_the_limit(tight, path, body, field, message):
    r = tight.post(path, json=body)
    assert r.status_code == 422, r.text
    assert r.json()["errors"][0]["field"] == field
    assert re.search(message, r.json()["detail"]), r.json()


def test_within_limits_is_fine(tight):
    r = tight.post("/v1/simulate", json={**LAGRANGE, "samples": 50, "duration": {"orbits": 2}})
    assert r.status_code == 200
    assert len(r.json()["series"]["time_s"]) == 50


def test_body_larger_than_the_limit_gets_413(tight):
    big = {**LAGRANGE, "alpha_rad": [0, 0, 0], "masses": [{"mass_kg": 1, "position_m": [0, 0, 0]}] * 100}
    r = tight.post("/v1/torque", json=big)
    assert r.status_code == 413
    assert re.search(r"the request body is \d+ bytes; the limit is 2000 bytes \(GG_MAX_BODY_BYTES\)",
                     r.json()["detail"])


def test_chunked_body_larger_than_the_limit_gets_413(tight):
    def chunks():
        yield b'{"inertia_kg_m2": [100, 200, 250], "orbit": {"altitude_km": 500}, "pad": "'
        for _ in range(10):
            yield b"x" * 500
        yield b'"}'

    r = tight.post("/v1/stability", content=chunks(), headers={"Content-Type": "application/json"})
    assert r.status_code == 413
    assert "more than 2000 bytes" in r.json()["detail"]


# --- the error table ---------------------------------------------------------------------


def test_every_core_error_class_is_in_the_table():
    classes = [c for c in vars(core_errors).values() if isinstance(c, type) and issubclass(c, core_errors.InputError)]
    assert classes
    for cls in classes:
        assert cls in ERROR_TABLE, cls
        assert lookup(cls("x"))[0] == 422


def test_a_later_core_subclass_maps_like_its_parent():
    class NewOrbitError(core_errors.OrbitNotPhysicalError):
        pass

    assert lookup(NewOrbitError("x")) == ERROR_TABLE[core_errors.OrbitNotPhysicalError]
    assert lookup(ValueError("x")) is None  # a plain ValueError is a bug, not user input


def test_server_busy_is_503_with_retry_after():
    r = error_response(ServerBusyError("busy", headers={"Retry-After": "1"}))
    assert r.status_code == 503 and r.headers["retry-after"] == "1"


def test_full_queue_refuses_heavy_work_at_once():
    app = create_app(Settings(warm_up=False, compute_threads=1, max_queued_jobs=0))
    request = SimpleNamespace(app=app)
    release = threading.Event()

    async def main():
        install_limiter(app)
        async with anyio.create_task_group() as tg:
            tg.start_soon(run_heavy, request, release.wait, 10)
            await anyio.sleep(0.2)
            t0 = time.perf_counter()
            with pytest.raises(ServerBusyError, match=r"GG_MAX_QUEUED_JOBS = 0"):
                await run_heavy(request, lambda: None)
            assert time.perf_counter() - t0 < 0.5
            release.set()
        assert await run_heavy(request, lambda x: x + 1, 1) == 2

    anyio.run(main)


def test_heavy_work_runs_off_the_event_loop():
    app = create_app(Settings(warm_up=False, compute_threads=2))
    request = SimpleNamespace(app=app)
    loop_thread = threading.get_ident()

    async def main():
        install_limiter(app)
        return await run_heavy(request, threading.get_ident)

    assert anyio.run(main) != loop_thread


# --- CORS ----------------------------------------------------------------------------------


def test_cors_is_off_by_default(client):
    r = client.options("/v1/stability", headers={"Origin": "https://dash.example.org",
                                                 "Access-Control-Request-Method": "POST"})
    assert "access-control-allow-origin" not in r.headers


def test_cors_origins_from_the_environment(monkeypatch):
    monkeypatch.setenv("GG_CORS_ORIGINS", "https://dash.example.org, https://other.example.org")
    settings = Settings(warm_up=False)
    assert settings.cors_origins == ["https://dash.example.org", "https://other.example.org"]
    monkeypatch.setenv("GG_CORS_ORIGINS", '["https://dash.example.org"]')
    assert Settings().cors_origins == ["https://dash.example.org"]
    with make_client(cors_origins=["https://dash.example.org"]) as c:
        pre = c.options("/v1/stability", headers={"Origin": "https://dash.example.org",
                                                  "Access-Control-Request-Method": "POST",
                                                  "Access-Control-Request-Headers": "content-type"})
        assert pre.status_code == 200
        assert pre.headers["access-control-allow-origin"] == "https://dash.example.org"
        r = c.post("/v1/stability", json={"orbit": LEO}, headers={"Origin": "https://dash.example.org"})
        assert r.status_code == 422  # error responses carry CORS headers too
        assert r.headers["access-control-allow-origin"] == "https://dash.example.org"
        other = c.post("/v1/stability", json=LAGRANGE, headers={"Origin": "https://evil.example.com"})
        assert "access-control-allow-origin" not in other.headers


def test_settings_limits_from_the_environment(monkeypatch):
    monkeypatch.setenv("GG_MAX_SAMPLES", "77")
    monkeypatch.setenv("GG_MAX_BODY_BYTES", "4096")
    s = Settings()
    assert (s.max_samples, s.max_body_bytes) == (77, 4096)


def test_absurdly_nested_json_is_a_4xx(client):
    r = client.post("/v1/stability", content=b"[" * 100_000 + b"]" * 100_000,
                    headers={"Content-Type": "application/json"})
    assert 400 <= r.status_code < 500
    assert set(r.json()) == {"detail", "errors"}


@pytest.mark.parametrize("value, text", [
    (5.0, "5"),
    (float("nan"), "NaN"),
    (float("-inf"), "-Infinity"),
    ("abc", '"abc"'),
    (b"ab", '"ab"'),
    ([1.0, 2.0], "[1.0, 2.0]"),
    ({1, 2}, "set"),
    (list(range(100)), "[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16..."),
])
def test_shown_quotes_a_value_in_json_notation_shortened_to_60_characters(value, text):
    from app.errors import SHOWN_CHARS, clip, shown

    assert shown(value) == text
    assert len(shown(value)) <= SHOWN_CHARS
    assert clip("x" * 61) == "x" * 57 + "..." and clip("x" * 60) == "x" * 60 and clip(None) is None
