"""The dashboard's files (app/static) without a browser: served as they should be, and the page's
script, markup and the served spec agree on every name (element ids, field paths).

The browser walk is tests/app/test_browser.py; these checks are fast and catch a renamed id or a
renamed API field before a browser is started.
"""

import json
import re

import pytest

from app.routers.dashboard import FILES, HEADERS, STATIC_DIR

HTML = (STATIC_DIR / "index.html").read_text()
MODULES = {p.name: p.read_text() for p in sorted((STATIC_DIR / "js").glob("*.js"))}
JS = "\n".join(MODULES.values())
ANTICIPATED: set[str] = set()
"""Field paths the page maps although today's spec lacks them: the panels of operations and fields other
branches are adding (each panel says so in its own message while the server lacks them)."""
ANTICIPATED_PATHS: set[str] = set()
"""Operations the page calls only when the served spec lists them (a 404 is the panel's message)."""


@pytest.mark.parametrize("name", sorted(FILES))
def test_each_static_file_is_served_with_its_type_and_policy(client, name):
    r = client.get(f"/static/{name}")
    assert r.status_code == 200
    assert r.headers["content-type"].split(";")[0] == FILES[name].split(";")[0]
    assert r.headers["content-security-policy"] == HEADERS["Content-Security-Policy"]
    assert r.headers["cache-control"] == "no-cache" and r.headers["x-content-type-options"] == "nosniff"


def test_every_module_is_served_as_javascript_and_every_import_resolves(client):
    """A <script type="module"> (and each module it imports) must come as JavaScript: the browser refuses
    a module of another type. Each relative import names a module that is served."""
    assert set(MODULES) >= {"main.js", "api.js", "design.js", "stability_panel.js", "motion_panel.js",
                            "budget_panel.js", "magnetics_panel.js", "optimisation_panel.js"}
    assert '<script type="module" src="/static/js/main.js"></script>' in HTML
    for name, text in MODULES.items():
        assert FILES[f"js/{name}"].startswith("text/javascript"), name
        for target in re.findall(r'from "\./([a-z_]+\.js)"', text):
            assert target in MODULES, f"{name} imports {target}, which app/static/js lacks"
    assert client.get("/static/js/no_such_module.js").status_code == 404
    assert client.get("/static/app.js").status_code == 404  # the one-file script is gone


def test_the_page_has_no_global_but_its_test_hook():
    """Modules keep their names to themselves; main.js puts one frozen object on window for the browser tests."""
    assert [name for name in MODULES if "window." in MODULES[name]] == ["main.js"]
    assert re.findall(r"window\.(\w+) =", JS) == ["ggDashboard"]


def test_the_page_is_served_at_the_root_and_other_names_are_not(client):
    r = client.get("/")
    assert r.status_code == 200 and "gg-attitude" in r.text
    assert "connect-src 'self'" in r.headers["content-security-policy"]
    r = client.get("/static/secrets.txt")
    assert r.status_code == 404 and "no static file 'secrets.txt'" in r.json()["detail"]


def test_the_presets_are_json_designs_of_three_moments():
    presets = json.loads((STATIC_DIR / "presets.json").read_text())
    assert list(presets)[0] == "lagrange", "the page opens on the first preset: the worked example"
    for key, preset in presets.items():
        assert set(preset) == {"label", "moments"}, key
        assert len(preset["moments"]) == 3 and all(isinstance(m, int | float) for m in preset["moments"]), key


def _missing_ids(js: str, html: str) -> list[str]:
    ids = set(re.findall(r'\bid="([^"]+)"', html))
    return sorted(set(re.findall(r'\$\("([^"]+)"\)', js)) - ids)


def test_every_element_the_script_names_is_in_the_page():
    missing = _missing_ids(JS, HTML)
    assert not missing, f"the modules name elements index.html lacks: {missing}"


def test_a_missing_element_is_caught():
    """The check above can fail: a made-up id is reported."""
    assert _missing_ids(JS + '$("no-such-element");', HTML) == ["no-such-element"]


def _request_properties(spec) -> set[str]:
    names = set()
    for schema in spec["components"]["schemas"].values():
        names |= set(schema.get("properties", {}))
    return names


def test_every_field_a_refusal_is_shown_beside_exists_in_the_spec(client):
    """Each data-field path of the page names fields of the served spec, segment by segment."""
    known = _request_properties(client.get("/openapi.json").json())
    paths = {p for attr in re.findall(r'data-field="([^"]+)"', HTML) for p in attr.split()}
    assert {"inertia_kg_m2", "orbit.altitude_km", "distributions.alpha_x_deg", "wheel_momentum_n_m_s"} <= paths
    assert {"orbit.body", "disturbances"} <= paths
    unknown = sorted(p for p in paths - ANTICIPATED if not all(seg in known for seg in p.split(".")))
    assert not unknown, f"index.html maps refusals of fields the API does not have: {unknown}"


def test_the_api_key_never_goes_into_the_link():
    keep = re.findall(r'<input id="api-key"[^>]*>', HTML)
    assert keep and "data-keep" not in keep[0]
    assert "sessionStorage" in JS and "localStorage" not in JS


def test_the_page_names_a_central_body_by_orbit_body_as_the_spec_takes_it(client):
    """orbitValue sends orbit.body when the served spec's OrbitIn lists it (it does): a non-Earth body
    goes by name (the browser walk reads the body sent for the Moon)."""
    orbit = client.get("/openapi.json").json()["components"]["schemas"]["OrbitIn"]["properties"]
    assert "body" in orbit
    assert 'specHas("OrbitIn", "body")' in JS and "orbit.body = body" in JS


def test_every_disturbance_kind_of_the_spec_has_inputs_on_the_page(client):
    """Each kind the API's disturbance entries take is built by the page (constant body/LVLH, harmonic
    body/LVLH, aerodynamic, magnetic dipole); a kind added to the spec fails here until it has inputs."""
    schemas = client.get("/openapi.json").json()["components"]["schemas"]
    kinds = set()
    for name in ("ConstantTorqueIn", "HarmonicTorqueIn", "AerodynamicIn", "MagneticDipoleIn"):
        kind = schemas[name]["properties"]["kind"]
        ref = kind.get("$ref") or next((a["$ref"] for a in kind.get("allOf", []) if "$ref" in a), None)
        target = schemas[ref.rsplit("/", 1)[1]] if ref else kind
        kinds |= set(target.get("enum", [target.get("const")]))
    assert kinds == {
        "constant_body",
        "constant_lvlh",
        "harmonic_body",
        "harmonic_lvlh",
        "aerodynamic",
        "magnetic_dipole",
    }
    built = set(re.findall(r'kind: "([a-z_]+)"', JS)) | set(re.findall(r'<option value="(harmonic_[a-z]+)"', HTML))
    missing = sorted(kinds - built)
    assert not missing, f"disturbance kinds the page cannot send: {missing}"


def _unknown_paths(js: str, spec_paths) -> list[str]:
    called = set(re.findall(r'"(/v1/[a-z0-9/_-]+)', js))
    return sorted(called - set(spec_paths) - ANTICIPATED_PATHS)


def test_every_endpoint_the_script_calls_is_in_the_spec(client):
    """The page calls each operation by a literal path (the eccentric analysis included); a renamed path fails here."""
    paths = client.get("/openapi.json").json()["paths"]
    assert {"/v1/eccentric/linear-model", "/v1/eccentric/pitch-libration", "/v1/simulate"} <= set(
        re.findall(r'"(/v1/[a-z0-9/_-]+)', JS))
    assert not _unknown_paths(JS, paths), f"the modules call paths the spec lacks: {_unknown_paths(JS, paths)}"
    assert _unknown_paths('api("/v1/no-such-operation")', paths) == ["/v1/no-such-operation"]  # the check can fail


def _panel_markup(panel: str) -> str:
    start = HTML.index(f'<section id="{panel}-panel"')
    return HTML[start:HTML.index("</section>", start)]


@pytest.mark.parametrize("panel", ["stability", "motion", "uncertainty", "magnetics", "optimisation"])
def test_each_answer_panel_says_why_not_in_its_own_message_element(panel):
    """A panel without an answer (an eccentric design with no libration, a refused model, an out-of-date answer)
    says so inside itself, one paragraph per message, never run together with another panel's."""
    assert f'id="{panel}-message"' in _panel_markup(panel)
    assert f'panelMessage("{panel}"' in JS
    assert 'textContent = texts.join(" ")' not in JS
