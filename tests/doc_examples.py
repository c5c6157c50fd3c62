"""The examples a user can copy, collected for tests/test_examples.py and tests/test_docs.py.

Three sources:

* the OpenAPI spec: every ``examples`` entry (and single ``example``) of every request body;
* the dashboard's presets, read from ``app/static/presets.json`` (the file the page fetches);
* the Markdown of ``README.md`` and ``docs/*.md``: each ```` ```sh ```` block is a short shell
  session of ``curl`` commands against ``localhost:8000`` (or ``127.0.0.1:8000``), run here
  through a TestClient, and each ```` ```python ```` block is run with ``exec``. A ```` ```json ````
  block right after an ``sh`` block is the pasted response of that block's last ``curl``.

The shell understood is the one the docs use, nothing more: ``curl`` with ``-s``, ``-i``,
``-X METHOD``, ``-H 'Name: value'``, ``-d``/``--data-binary`` (a literal, or ``@-`` after
``printf '...' |``), ``-o FILE``; ``NAME=$(curl -si ... | sed -n 's/^location: //Ip' | tr -d '\\r')``
keeps a job's ``Location`` header in ``$NAME`` for the commands after it (in the same file).
"""

from __future__ import annotations

import json
import re
import shlex
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PRESETS_JSON = ROOT / "app" / "static" / "presets.json"
"""The dashboard's examples: the page fetches this file and offers each as a worked example."""
MARKDOWN_FILES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

VARIES = "<varies>"
"""A pasted JSON value that matches anything: request ids, timings, job ids, dates."""
ABRIDGED = "..."
"""A pasted JSON object holding the key "..." may leave out keys of the live response."""


@dataclass
class Request:
    """One HTTP request of an example."""

    method: str
    path: str
    headers: dict = field(default_factory=dict)
    body: bytes | None = None
    capture: str | None = None  # shell variable that receives the Location header
    output: str | None = None  # curl -o FILE


@dataclass
class Example:
    """An example: where it comes from, what it says of itself, its requests and pasted response."""

    id: str
    text: str  # name and summary (spec), label (preset), preceding prose line (Markdown)
    requests: list = field(default_factory=list)
    pasted: object = None  # the JSON pasted after the block, if any
    python: str | None = None  # a Python block's source
    error: str | None = None  # why the block could not be read
    pasted_csv: str | None = None  # the first lines of a CSV answer, pasted after the block
    status: int | None = None  # the status the block says its last request gets ('# answers 422')


# --- the OpenAPI spec -------------------------------------------------------------------------


def spec_examples(spec: dict) -> list[Example]:
    """Every request-body example of the spec, one Example each (id: 'METHOD path name')."""
    out = []
    for path, operations in spec["paths"].items():
        for method, op in operations.items():
            for media, content in op.get("requestBody", {}).get("content", {}).items():
                named = dict(content.get("examples", {}))
                if "example" in content:
                    named["example"] = {"value": content["example"]}
                for name, ex in named.items():
                    value = ex["value"]
                    body = value.encode() if isinstance(value, str) else json.dumps(value).encode()
                    text = f"{name} {ex.get('summary', '')}"
                    req = Request(method.upper(), path, {"content-type": media}, body)
                    out.append(Example(f"{method.upper()} {path} {name} ({media})", text, [req]))
    return out


# --- the dashboard presets --------------------------------------------------------------------


def dashboard_presets(source: str | None = None) -> dict:
    """The dashboard's presets (app/static/presets.json) as a dict {key: {"label": ..., "moments": [...]}}."""
    return json.loads(PRESETS_JSON.read_text() if source is None else source)


# --- Markdown ---------------------------------------------------------------------------------

FENCE = re.compile(r"^```(\w*)\n(.*?)^```$", re.DOTALL | re.MULTILINE)
HOST = re.compile(r"^(?:https?://)?(?:localhost|127\.0\.0\.1):8000")
CAPTURE = re.compile(r"^(\w+)=\$\((.*)\)$", re.DOTALL)


def _curl(words: list[str], stdin: bytes | None) -> Request:
    method, headers, body, output, url = None, {}, None, None, None
    it = iter(words[1:])
    for word in it:
        if word in ("-s", "-i", "-si", "-is", "-sS", "-f", "-fsS"):
            continue
        if word == "-X":
            method = next(it)
        elif word == "-H":
            name, _, value = next(it).partition(":")
            headers[name.strip().lower()] = value.strip()
        elif word in ("-d", "--data", "--data-binary"):
            data = next(it)
            if data == "@-":
                body = stdin
            elif data.startswith("@"):  # a file of the repository, as a reader at its top runs it
                body = (ROOT / data[1:]).read_bytes()
            else:
                body = data.encode()
        elif word == "-o":
            output = next(it)
        elif word.startswith("-"):
            raise ValueError(f"curl option {word!r} is not understood by tests/doc_examples.py")
        else:
            url = word
    if url is None or not HOST.match(url):
        raise ValueError(f"a docs curl must call localhost:8000; found {url!r}")
    method = method or ("POST" if body is not None else "GET")
    return Request(method, HOST.sub("", url), headers, body, output=output)


def _commands(script: str) -> list[str]:
    """The block's commands: continuation lines joined, a quoted argument may span lines."""
    out, buffer = [], ""
    for line in script.replace("\\\n", " ").splitlines():
        if not buffer and (not line.strip() or line.strip().startswith("#")):
            continue
        buffer = f"{buffer}\n{line}" if buffer else line
        try:
            shlex.split(buffer)
        except ValueError:  # a quote still open: the command goes on
            continue
        out.append(buffer.strip())
        buffer = ""
    if buffer:
        raise ValueError(f"unclosed quote in {buffer!r}")
    return out


def _words(command: str) -> list[list[str]]:
    """A pipeline's stages, each a list of words."""
    lexer = shlex.shlex(command, posix=True, punctuation_chars="|")
    lexer.whitespace_split = True
    stages = [[]]
    for token in lexer:
        if token == "|":
            stages.append([])
        else:
            stages[-1].append(token)
    return stages


def expected_status(script: str) -> int | None:
    """The status a block says it gets, from a comment line '# answers NNN' (else a 2xx)."""
    m = re.search(r"^#\s*answers (\d{3})\b", script, re.MULTILINE)
    return int(m.group(1)) if m else None


def shell_requests(script: str) -> list[Request]:
    """The requests of one sh block (variables are left as $NAME in the paths)."""
    requests = []
    for command in _commands(script):
        capture = None
        m = CAPTURE.match(command)
        if m:
            capture, command = m.group(1), m.group(2)
            if "sed -n 's/^location: //Ip'" not in command:
                raise ValueError(f"a captured command must keep the Location header: {command!r}")
        stages = _words(command)
        stdin = None
        if stages[0][0] == "printf":
            stdin = stages[0][1].encode().decode("unicode_escape").encode()
            stages = stages[1:]
        if stages[0][0] != "curl":
            raise ValueError(f"docs shell commands are curl commands; found {command!r}")
        req = _curl(stages[0], stdin)
        req.capture = capture
        requests.append(req)
    return requests


def markdown_examples(path: Path) -> list[Example]:
    """The sh and python blocks of a Markdown file, each with the JSON block pasted after it."""
    text = path.read_text()
    blocks = list(FENCE.finditer(text))
    out = []
    for i, block in enumerate(blocks):
        lang, body = block.group(1), block.group(2)
        if lang not in ("sh", "python"):
            continue
        line = text.count("\n", 0, block.start()) + 1
        before = text[: block.start()].rstrip().rsplit("\n\n", 1)[-1]  # the paragraph introducing it
        ex = Example(f"{path.relative_to(ROOT)}:{line}", before)
        if lang == "python":
            ex.python = body
        else:
            ex.status = expected_status(body)
            try:
                ex.requests = shell_requests(body)
            except (ValueError, IndexError, StopIteration) as exc:  # reported by its test, not at collection
                ex.error = str(exc)
        nxt = blocks[i + 1] if i + 1 < len(blocks) else None
        if nxt is not None and nxt.group(1) == "csv" and not text[block.end(): nxt.start()].strip():
            ex.pasted_csv = nxt.group(2)
        if nxt is not None and nxt.group(1) == "json" and not text[block.end(): nxt.start()].strip():
            try:
                ex.pasted = json.loads(nxt.group(2))
            except json.JSONDecodeError as exc:
                ex.error = f"the JSON pasted after it is not JSON: {exc}"
        out.append(ex)
    return out


# --- running ----------------------------------------------------------------------------------


def send(client, req: Request, variables: dict):
    """Send a request through a TestClient, substituting $NAME variables; keeps captures."""
    path = re.sub(r"\$\{?(\w+)\}?", lambda m: variables[m.group(1)], req.path)
    response = client.request(req.method, path, headers=req.headers, content=req.body)
    if req.capture:
        variables[req.capture] = response.headers.get("location", "")
    return response


# --- what an example says of itself -----------------------------------------------------------

REGION_WORDS = {"lagrange": 1, "debra-delp": 2, "debra_delp": 2}
VERDICT_WORDS = {
    "pitch unstable": ("pitch", "unstable"),
    "pitch-unstable": ("pitch", "unstable"),
    "roll-yaw unstable": ("roll_yaw", "unstable"),
}


def claims(text: str) -> dict:
    """What a text says a design is: {"region": id} and/or {"pitch"/"roll_yaw"/"verdict": verdict}."""
    low = text.lower()
    out = {}
    for word, rid in REGION_WORDS.items():
        if word in low:
            out["region"] = rid
    m = re.search(r"\bregion (\d)\b", low)
    if m:
        out["region"] = int(m.group(1))
    for phrase, (key, verdict) in VERDICT_WORDS.items():
        if phrase in low:
            out[key] = verdict
    if "region" in out and out["region"] in (1, 2):
        out["verdict"] = "stable"
    return out


# --- pasted responses -------------------------------------------------------------------------

VOLATILE = {"request_id", "id", "created_at", "started_at", "finished_at", "duration_ms", "rate_runs_s",
            "eta_s", "links", "backend"}
"""Keys whose values change from run to run (job ids and links, clocks, speeds, the worker count in
a sweep's backend name); pasted as "<varies>". An integer "id" (a region's) is not volatile."""
RTOL, ATOL = 1e-9, 1e-12
"""Pasted numbers are rounded to 10 significant digits (half a unit there is 5e-10 relative);
values below 1e-12 in magnitude are round-off (eigenvector noise ~1e-17, signed zeros)."""
LIST_KEEP = 2
"""A pasted list longer than LIST_KEEP + 1 shows its first LIST_KEEP elements, then "...", unless
it is a short vector (SHORT_VECTOR numbers or fewer: a quaternion, a row of a 6x6 matrix)."""
SHORT_VECTOR = 6


def _short_vector(value) -> bool:
    return len(value) <= SHORT_VECTOR and all(isinstance(v, (int, float, str)) or v is None for v in value)


def matches(pasted, live, where="$", key=None) -> list[str]:
    """Where the pasted value differs from the live one (empty: it matches). See the semantics
    in the module docstring of tests/test_docs.py."""
    if pasted == VARIES:
        volatile = key in VOLATILE and not (key == "id" and isinstance(live, int))
        return [] if volatile else [f"{where}: only the volatile fields {sorted(VOLATILE)} may be {VARIES!r}"]
    if isinstance(pasted, dict):
        if not isinstance(live, dict):
            return [f"{where}: pasted an object, the response has {type(live).__name__}"]
        keys = set(pasted) - {ABRIDGED}
        missing = sorted(keys - set(live))
        out = [f"{where}: key {k!r} is pasted but not in the response" for k in missing]
        if ABRIDGED not in pasted:
            out += [f"{where}: the response has key {k!r}, not pasted (add it or \"...\")"
                    for k in sorted(set(live) - keys)]
        for k in sorted(keys & set(live)):
            out += matches(pasted[k], live[k], f"{where}.{k}", k)
        return out
    if isinstance(pasted, list):
        if not isinstance(live, list):
            return [f"{where}: pasted a list, the response has {type(live).__name__}"]
        abridged = bool(pasted) and pasted[-1] == ABRIDGED
        head = pasted[:-1] if abridged else pasted
        if (len(live) < len(head)) if abridged else (len(live) != len(head)):
            return [f"{where}: pasted {len(head)} items{' and more' if abridged else ''}, the response has {len(live)}"]
        out = []
        for i, (p, v) in enumerate(zip(head, live, strict=False)):
            out += matches(p, v, f"{where}[{i}]")
        return out
    if isinstance(pasted, bool) or isinstance(live, bool) or not isinstance(pasted, (int, float)):
        return [] if pasted == live else [f"{where}: pasted {pasted!r}, the response has {live!r}"]
    if not isinstance(live, (int, float)):
        return [f"{where}: pasted {pasted!r}, the response has {live!r}"]
    import math

    ok = math.isclose(pasted, live, rel_tol=RTOL, abs_tol=ATOL)
    return [] if ok else [f"{where}: pasted {pasted!r}, the response has {live!r}"]


def abridge(value, key=None, depth=0):
    """What to paste for a live value: volatile keys, long lists and deep objects cut short."""
    if key in VOLATILE and value is not None and not (key == "id" and isinstance(value, int)):
        return VARIES
    if key == "conventions" and isinstance(value, dict):
        return {ABRIDGED: ABRIDGED}
    if isinstance(value, dict):
        if depth >= 5:
            return {ABRIDGED: ABRIDGED}
        return {k: abridge(v, k, depth + 1) for k, v in value.items()}
    if isinstance(value, list):
        if _short_vector(value):
            return [abridge(v, None, depth + 1) for v in value]
        items = [abridge(v, None, depth + 1) for v in value[:LIST_KEEP]]
        return items + [ABRIDGED] if len(value) > LIST_KEEP + 1 else [abridge(v, None, depth + 1) for v in value]
    if isinstance(value, float):
        return float(f"{value:.10g}")
    return value


def refill(template, live, key=None):
    """The pasted value for a live one, keeping the cuts a previous paste (or a hand) made:
    an empty object takes abridge(live); an object keeps its keys and its "..." marker."""
    if template == {} or template is None and isinstance(live, (dict, list)):
        return abridge(live, key)
    if template == VARIES:
        return VARIES
    if isinstance(template, dict) and isinstance(live, dict):
        out = {k: refill(v, live[k], k) for k, v in template.items() if k in live}
        if ABRIDGED in template:
            out[ABRIDGED] = ABRIDGED
        else:
            out.update({k: abridge(v, k) for k, v in live.items() if k not in template})
        return out
    if (isinstance(template, list) and isinstance(live, list) and template and template[-1] == ABRIDGED
            and not _short_vector(live)):
        return [refill(t, v) for t, v in zip(template[:-1], live, strict=False)] + [ABRIDGED]
    return abridge(live, key)


def dump(value, indent=0, width=100) -> str:
    """JSON, one line per object member when the object does not fit on one line."""
    flat = json.dumps(value)
    if len(flat) + indent <= width or not isinstance(value, (dict, list)):
        return flat
    pad = " " * (indent + 1)
    if isinstance(value, dict):
        items = [f"{json.dumps(k)}: {dump(v, indent + len(json.dumps(k)) + 3, width)}" for k, v in value.items()]
        return "{" + (",\n" + pad).join(items) + "}"
    items = [dump(v, indent + 1, width) for v in value]
    return "[" + (",\n" + pad).join(items) + "]"


def run_captures_before(client, ex: Example, variables: dict) -> None:
    """Send the earlier commands of ex's file that set the variables ex uses and that are unset
    (a sweep's $loc), as the reader's shell would have them."""
    used = {name for r in ex.requests for name in re.findall(r"\$\{?(\w+)", r.path)}
    if used <= set(variables):
        return
    for earlier in markdown_examples(ROOT / ex.id.split(":")[0]):
        if earlier.id == ex.id:
            break
        for req in earlier.requests:
            if req.capture in used:
                send(client, req, variables)


def docs_settings(tmp):
    """The settings the docs' answers come from: defaults, a sweeps DB in tmp, sweeps run inline
    (the same numbers as any backend), no access log on stdout (Python examples print there)."""
    from app.settings import Settings

    return Settings(warm_up=False, sweeps_db_path=f"{tmp}/sweeps.sqlite3", sweep_workers=0, access_log=False)


SWEEP_PATH = re.compile(r"^/v1/(sweeps|design/optimize)/[0-9a-f]+$")
SWEEP_WAIT_S = 120.0
"""How long a docs example waits for a sweep to finish before reading it."""


def send_settled(client, req: Request, variables: dict):
    """send(), and for GET /v1/sweeps/{id} (or /v1/design/optimize/{id}) wait until the job has stopped, so the
    answer is fixed."""
    import time

    response = send(client, req, variables)
    path = re.sub(r"\$\{?(\w+)\}?", lambda m: variables[m.group(1)], req.path)
    if req.method == "GET" and SWEEP_PATH.match(path):
        deadline = time.monotonic() + SWEEP_WAIT_S
        while response.json().get("state") in ("queued", "running") and time.monotonic() < deadline:
            time.sleep(0.2)
            response = send(client, req, variables)
    return response


def refresh(path: Path, client) -> int:
    """Rewrite the JSON and CSV blocks pasted in a Markdown file with live responses; returns how many."""
    text = path.read_text()
    blocks = list(FENCE.finditer(text))
    variables, edits = {}, []
    for i, block in enumerate(blocks):
        if block.group(1) != "sh":
            continue
        response = None
        for req in shell_requests(block.group(2)):
            response = send_settled(client, req, variables)
        nxt = blocks[i + 1] if i + 1 < len(blocks) else None
        if nxt is None or text[block.end(): nxt.start()].strip() or response is None:
            continue
        if nxt.group(1) == "json":
            old = json.loads(nxt.group(2) or "{}")
            edits.append((nxt.start(2), nxt.end(2), dump(refill(old, response.json())) + "\n"))
        elif nxt.group(1) == "csv":
            edits.append((nxt.start(2), nxt.end(2), "".join(response.text.splitlines(True)[:2])))
    for start, end, new in reversed(edits):
        text = text[:start] + new + text[end:]
    path.write_text(text)
    return len(edits)


if __name__ == "__main__":  # python -m tests.doc_examples docs/x.md ...: refresh the pasted answers
    import sys
    import tempfile

    from fastapi.testclient import TestClient

    from app.main import create_app

    with tempfile.TemporaryDirectory() as tmp, TestClient(create_app(docs_settings(tmp))) as c:
        for name in sys.argv[1:]:
            print(name, refresh(Path(name), c), "responses pasted")
