"""The docs are true: pasted answers are live answers, the configuration table is current, links
resolve, and the README stays a front door.

A JSON block pasted after an ``sh`` block in README.md or docs/*.md is compared with the live
answer of that block's last request (tests/doc_examples.py runs it through a TestClient):

* an object must have the same keys as the answer, unless it holds ``"...": "..."``; then the
  keys it shows must exist;
* a list must have the same length, unless its last item is ``"..."``; then it shows a prefix;
* numbers agree to doc_examples.RTOL (pasted at 10 significant digits) or doc_examples.ATOL;
* ``"<varies>"`` matches anything, and is allowed only under the keys in doc_examples.VOLATILE
  (job ids and links, clocks, speeds).

A ``csv`` block is the answer's first lines, byte for byte. After changing a response, refresh
the pasted answers with ``python -m tests.doc_examples README.md docs/*.md``.
"""

import re

import pytest
from fastapi.testclient import TestClient

from app import config_doc
from app.main import create_app
from core.stability.classification import REGION_NAMES

from . import doc_examples
from .doc_examples import ROOT

README = ROOT / "README.md"
README_MAX_LINES = 300
FIRST_SCREEN_LINES = 40
"""A terminal or a repository page shows about this many lines before the reader scrolls."""

FILES = doc_examples.MARKDOWN_FILES
PASTED = [ex for path in FILES for ex in doc_examples.markdown_examples(path)
          if ex.pasted is not None or ex.pasted_csv is not None]
SLOW_PATHS = ("/v1/simulate", "/v1/sweeps", "/v1/robustness", "/v1/plots/time-history")


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    with TestClient(create_app(doc_examples.docs_settings(tmp_path_factory.mktemp("docs")))) as c:
        yield c


@pytest.fixture(scope="module")
def variables():
    """Shell variables of the docs ($loc), kept from block to block as a reader's shell keeps them."""
    return {}


def _param(ex):
    slow = any(r.path.startswith(SLOW_PATHS) or "$" in r.path for r in ex.requests)
    return pytest.param(ex, id=ex.id, marks=[pytest.mark.slow] if slow else [])


@pytest.mark.parametrize("ex", [_param(ex) for ex in PASTED])
def test_pasted_answer_is_the_live_answer(client, variables, ex):
    assert ex.error is None, f"{ex.id}: {ex.error}"
    doc_examples.run_captures_before(client, ex, variables)
    response = None
    for req in ex.requests:
        response = doc_examples.send_settled(client, req, variables)
    assert response is not None
    if ex.pasted_csv is not None:
        assert response.text.startswith(ex.pasted_csv), f"{ex.id}: the CSV pasted is not the answer's first lines"
        return
    problems = doc_examples.matches(ex.pasted, response.json())
    assert not problems, f"{ex.id} (refresh: python -m tests.doc_examples {ex.id.split(':')[0]}):\n" + "\n".join(
        problems[:20])


def test_the_comparison_can_fail():
    live = {"k": {"kx": 0.5, "ky": 0.75}, "region": {"id": 1, "name": "Lagrange"}, "request_id": "ab12"}
    assert not doc_examples.matches({"k": {"kx": 0.5, "...": "..."}, "region": {"id": 1, "name": "Lagrange"},
                                     "request_id": "<varies>"}, live)
    assert doc_examples.matches({"k": {"kx": 0.5}, "region": {"id": 1, "name": "Lagrange"},
                                 "request_id": "<varies>"}, live)  # ky left out without "..."
    assert doc_examples.matches({**live, "region": {"id": "<varies>", "name": "Lagrange"}}, live)  # not volatile
    assert doc_examples.matches({**live, "k": {"kx": 0.5000001, "ky": 0.75}}, live)
    assert not doc_examples.matches({**live, "k": {"kx": 0.5 + 1e-12, "ky": 0.75}}, live)
    assert doc_examples.matches([1, 2, "..."], [1])
    assert not doc_examples.matches([1, 2, "..."], [1, 2, 3])


def test_every_page_with_answers_is_checked():
    pages = {ex.id.split(":")[0] for ex in PASTED}
    assert {"docs/stability.md", "docs/simulation.md", "docs/design.md", "docs/sweeps.md", "docs/errors.md"} <= pages


def test_configuration_table_is_current():
    assert config_doc.is_current(), "docs/configuration.md is out of date: run python -m app.config_doc"


def test_configuration_check_can_fail(tmp_path):
    stale = tmp_path / "configuration.md"
    stale.write_text(config_doc.table().replace("GG_MAX_SAMPLES", "GG_MAX_SAMPLE"))
    assert not config_doc.is_current(stale)
    assert "`GG_MAX_SAMPLES` | `100001` |" in config_doc.table()


def test_readme_is_a_front_door():
    lines = README.read_text().splitlines()
    assert len(lines) < README_MAX_LINES, f"README.md has {len(lines)} lines; the reference belongs in docs/"
    first_screen = "\n".join(lines[:FIRST_SCREEN_LINES])
    assert "make serve" in first_screen and "make test" in first_screen


LINK = re.compile(r"\]\(([^)#\s]*)(#[^)\s]*)?\)")


def _anchors(text: str) -> set[str]:
    """GitHub's heading anchors: lower case, punctuation dropped, spaces to hyphens."""
    out = set()
    for heading in re.findall(r"^#+ (.+)$", text, re.MULTILINE):
        slug = re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")
        out.add(slug)
    return out | set(re.findall(r'<a id="([^"]+)"', text))


@pytest.mark.parametrize("path", FILES + [ROOT / "benchmarks" / "RESULTS.md"], ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_resolve(path):
    text = path.read_text()
    broken = []
    for target, anchor in LINK.findall(text):
        if re.match(r"^[a-z]+:", target):
            continue
        dest = (path.parent / target).resolve() if target else path
        if not dest.exists():
            broken.append(target)
        elif anchor and dest.suffix == ".md" and anchor[1:] not in _anchors(dest.read_text()):
            broken.append(target + anchor)
    assert not broken, f"{path.name}: broken links {broken}"


def test_region_names_tell_regions_apart():
    names = [REGION_NAMES[i] for i in range(9)]
    assert len(set(names)) == 9, names


def test_physics_page_names_the_regions_as_the_service_does():
    text = (ROOT / "docs" / "physics.md").read_text()
    missing = [f"| {i} | {REGION_NAMES[i]} |" for i in range(1, 9) if f"| {i} | {REGION_NAMES[i]} |" not in text]
    assert not missing, f"docs/physics.md#regions lacks the rows {missing}"


def _sections(path):
    """(heading, body) of every heading of a Markdown file; the body runs to the next heading."""
    text = path.read_text()
    parts = re.split(r"^(#+ .+)$", text, flags=re.MULTILINE)
    return [(parts[i].lstrip("#").strip(), parts[i + 1]) for i in range(1, len(parts) - 1, 2)]


def _calls(path_template: str, method: str, requests) -> bool:
    """Whether one of the requests is `method path_template`; {param} and shell $vars match a segment."""
    pattern = re.compile("^" + re.sub(r"\\\{\w+\\\}", r"[^/?]+", re.escape(path_template)) + r"(\?.*)?$")
    for req in requests:
        for job in ("/v1/sweeps/JOB", "/v1/design/optimize/JOB"):  # $loc: the job's own path, of either kind
            path = re.sub(r"^\$\{?\w+\}?", job, req.path)
            path = re.sub(r"\$\{?\w+\}?", "JOB", path)
            if req.method == method and pattern.match(path):
                return True
    return False


SPEC_OPERATIONS = sorted((m.upper(), p) for p, ops in create_app().openapi()["paths"].items()
                         for m in ops if m in ("get", "post", "put", "patch", "delete"))


@pytest.mark.parametrize(("method", "path"), SPEC_OPERATIONS, ids=[f"{m} {p}" for m, p in SPEC_OPERATIONS])
def test_every_operation_has_a_docs_section_with_a_runnable_example(method, path):
    """A heading that names the method and the path, and under it an sh block that calls it (the
    examples' tests run every such block)."""
    named = re.compile(rf"\b{method}\b.*(?<![\w/]){re.escape(path)}(?![\w/{{])")
    sections = [(doc, heading, body) for doc in FILES if doc.name != "README.md"
                for heading, body in _sections(doc) if named.search(heading)]
    assert sections, f"no docs/ heading names {method} {path}"
    examples = [r for doc, heading, body in sections for block in doc_examples.FENCE.finditer(body)
                if block.group(1) == "sh" for r in doc_examples.shell_requests(block.group(2))]
    assert _calls(path, method, examples), f"the docs section for {method} {path} has no example that calls it"
