"""Every example a user can copy runs, and lands where it says it does.

The examples: each request-body example of the served OpenAPI spec, the dashboard's presets,
and the curl and Python blocks of README.md and docs/*.md (tests/doc_examples.py collects them).
An example whose name, summary, label or introducing paragraph names a region ("Lagrange",
"DeBra-Delp", "region N") or a verdict ("pitch unstable", "roll-yaw unstable") must be that:
the design is sent to /v1/stability and its answer compared with the claim.
"""

import pytest
from fastapi.testclient import TestClient

from app.main import create_app
from app.settings import Settings

from . import doc_examples

SLOW_PATHS = ("/v1/simulate", "/v1/plots/time-history", "/v1/sweeps", "/v1/robustness")
"""Examples that run the nonlinear simulator (compiled on first use): marked slow."""


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    with TestClient(create_app(doc_examples.docs_settings(tmp_path_factory.mktemp("examples")))) as c:
        yield c


def _spec():
    return create_app(Settings(warm_up=False)).openapi()


SPEC_EXAMPLES = doc_examples.spec_examples(_spec())
MARKDOWN_EXAMPLES = [ex for path in doc_examples.MARKDOWN_FILES for ex in doc_examples.markdown_examples(path)]


def _param(ex):
    slow = any(r.path.startswith(SLOW_PATHS) for r in ex.requests) or (ex.python and "simulate" in ex.python)
    return pytest.param(ex, id=ex.id, marks=[pytest.mark.slow] if slow else [])


def _check_design(client, design: dict, claim: dict, where: str):
    """Send a design to /v1/stability and compare its verdicts with what the example claims."""
    body = {k: design[k] for k in ("inertia_kg_m2", "orbit") if k in design}
    body.setdefault("orbit", {"altitude_km": 500.0})
    if body["orbit"].get("eccentricity", 0) > 0:  # the region names the body (its K parameters), not the orbit
        body["orbit"] = {"altitude_km": body["orbit"]["perigee_altitude_km"]}
    answer = client.post("/v1/stability", json=body)
    assert answer.status_code == 200, f"{where}: {answer.text}"
    got = answer.json()
    found = {"region": got["region"]["id"], "verdict": got["verdict"], "pitch": got["mode_verdicts"]["pitch"],
             "roll_yaw": got["mode_verdicts"]["roll_yaw"]}
    for key, expected in claim.items():
        assert found[key] == expected, (
            f"{where} says {key} {expected!r}, but {body['inertia_kg_m2']} is {key} {found[key]!r} "
            f"(region {found['region']}: {got['region']['name']})")


def _check_claims(client, ex, req):
    """The claims of an example's text about the design(s) its request sends."""
    body = req.body and req.headers.get("content-type", "").startswith("application/json")
    if not body:
        return
    import json

    value = json.loads(req.body)
    if "designs" in value:  # a picture of labelled designs: each label is a claim
        for design in value["designs"]:
            claim = doc_examples.claims(design.get("label", ""))
            if claim and "inertia_kg_m2" in design:
                _check_design(client, design, claim, f"{ex.id} design {design['label']!r}")
        return
    claim = doc_examples.claims(ex.text)
    if claim and "inertia_kg_m2" in value and not req.path.startswith("/v1/batch"):
        _check_design(client, value, claim, ex.id)


def _run(client, ex):
    variables = {}
    doc_examples.run_captures_before(client, ex, variables)
    responses = []
    for i, req in enumerate(ex.requests):
        response = doc_examples.send(client, req, variables)
        last = i == len(ex.requests) - 1
        if last and ex.status is not None:  # an example of an error says which: '# answers 422'
            assert response.status_code == ex.status, f"{ex.id}: {response.status_code} {response.text}"
            continue
        assert response.status_code < 300, f"{ex.id}: {req.method} {req.path} -> {response.status_code} {response.text}"
        _check_claims(client, ex, req)
        responses.append(response)
    return responses


@pytest.mark.parametrize("ex", [_param(ex) for ex in SPEC_EXAMPLES])
def test_spec_example_runs_and_lands_where_it_says(client, ex):
    _run(client, ex)


def test_the_spec_has_examples_and_they_make_claims():
    """The collection is not empty and its checks are live: the regions named are found."""
    ids = {ex.id for ex in SPEC_EXAMPLES}
    assert "POST /v1/stability debra_delp (application/json)" in ids
    claimed = [ex for ex in SPEC_EXAMPLES if doc_examples.claims(ex.text).get("region") == 2]
    assert claimed, "no example claims the DeBra-Delp region"


def test_the_csv_response_example_is_the_answer_to_the_csv_request_example(client):
    op = _spec()["paths"]["/v1/batch/stability/table"]["post"]  # CSV bodies are declared on the table twin
    request = op["requestBody"]["content"]["text/csv"]["example"]
    pasted = op["responses"]["200"]["content"]["text/csv"]["example"]
    answer = client.post("/v1/batch/stability", content=request.encode(),
                         headers={"content-type": "text/csv", "accept": "text/csv"})
    assert answer.status_code == 200, answer.text
    assert answer.text == pasted


def test_the_old_debra_delp_example_is_caught(client):
    """The check fails on the example this file was written for: [200, 250, 100] is region 4."""
    with pytest.raises(AssertionError, match="region 2.*region 4"):
        _check_design(client, {"inertia_kg_m2": [200.0, 250.0, 100.0]}, {"region": 2}, "DeBra-Delp region")


PRESETS = doc_examples.dashboard_presets()


@pytest.mark.parametrize("key", sorted(PRESETS))
def test_dashboard_preset_lands_where_its_label_says(client, key):
    preset = PRESETS[key]
    claim = doc_examples.claims(preset["label"])
    assert claim, f"preset {key!r} ({preset['label']!r}) names no region or verdict"
    _check_design(client, {"inertia_kg_m2": preset["moments"]}, claim, f"dashboard preset {key!r}")


def test_presets_are_read_from_the_file_the_page_fetches():
    assert {"lagrange", "debra", "pitch"} <= set(PRESETS)
    assert PRESETS["debra"]["label"] == "DeBra-Delp"
    assert '"/static/presets.json"' in (doc_examples.ROOT / "app" / "static" / "js" / "form.js").read_text()


class _Borrowed:
    """httpx.Client(base_url=..., ...) in a docs example: this test's TestClient instead."""

    def __init__(self, client):
        self.client = client

    def __call__(self, *args, **kwargs):
        return self

    def __enter__(self):
        return self.client

    def __exit__(self, *exc):
        return False


def _exec_python(client, ex, monkeypatch, capsys):
    """Run a Python block; a comment line right after a print() is the line it must print."""
    import httpx

    monkeypatch.setattr(httpx, "Client", _Borrowed(client))
    exec(compile(ex.python, ex.id, "exec"), {"__name__": "__doc_example__"})  # noqa: S102 (the docs own code)
    printed = capsys.readouterr().out.splitlines()
    lines = ex.python.splitlines()
    expected = [lines[i + 1].strip()[2:] for i, line in enumerate(lines[:-1])
                if "print(" in line and lines[i + 1].strip().startswith("# ")]
    assert printed[: len(expected)] == expected, f"{ex.id}: printed {printed}, the block says {expected}"


@pytest.mark.parametrize("ex", [_param(ex) for ex in MARKDOWN_EXAMPLES])
def test_markdown_example_runs_and_lands_where_it_says(client, ex, tmp_path, monkeypatch, capsys):
    assert ex.error is None, f"{ex.id}: {ex.error}"
    if ex.python is not None:
        monkeypatch.chdir(tmp_path)
        _exec_python(client, ex, monkeypatch, capsys)
        return
    _run(client, ex)


def test_every_markdown_file_has_examples():
    files = {ex.id.split(":")[0] for ex in MARKDOWN_EXAMPLES}
    assert "README.md" in files
