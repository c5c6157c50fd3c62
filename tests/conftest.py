"""Suite-wide test settings: hypothesis profiles, the ``property`` marker, and the user's data kept out.

Hypothesis: no per-example deadline (the machines are shared and timing is not what these
tests check; speed is measured by benchmarks/). Profiles, chosen with
``--hypothesis-profile=NAME`` (the Makefile's ``test`` target runs both):

- ``ci``: derandomised, so a run is repeatable; loaded when CI is set.
- ``default``: local runs keep exploring new examples (and replay failures from .hypothesis/).
- ``random``: fresh random examples and no example database (nothing replayed, nothing saved),
  so a test that passes only on the seeds seen so far surfaces; the failing example is printed
  with its ``@reproduce_failure`` blob, and ``--hypothesis-seed=N`` replays the whole run.

Every test that uses hypothesis gets the ``property`` marker (``-m property`` selects them).

The user's data: every test runs with HOME, XDG_*_HOME and GG_SWEEPS_DB_PATH in a temporary
directory (set at import, so module- and session-scoped fixtures and subprocesses get it too,
and per test in its tmp_path), and with tempfile's directory one of its own. An audit hook
(sys.addaudithook, "open", "os.mkdir" and "sqlite3.connect" events) records any path under the
real home directory (other than the interpreter, the repository and sys.path) and any sqlite
database outside the suite's temporary directories; such a test fails, naming the paths.
tests/test_hygiene.py shows it can. Run as a plugin elsewhere with ``-p tests.conftest``.
"""

import os
import pwd
import shutil
import sys
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile("default", deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("ci", parent=settings.get_profile("default"), derandomize=True, print_blob=True)
settings.register_profile("random", parent=settings.get_profile("default"), derandomize=False, database=None,
                          print_blob=True)
settings.load_profile("ci" if os.environ.get("CI") else "default")

# --- the user's data ------------------------------------------------------------------------------

REAL_HOME_ENV = "PYTEST_GG_ATTITUDE_REAL_HOME"
"""The home directory of the user running the suite, kept for nested runs (whose HOME is already
a temporary one)."""

XDG_DIRS = {"XDG_CONFIG_HOME": ".config", "XDG_CACHE_HOME": ".cache", "XDG_DATA_HOME": ".local/share",
            "XDG_STATE_HOME": ".local/state"}


def _real_homes() -> tuple[str, ...]:
    homes = {os.environ.get(REAL_HOME_ENV) or os.path.expanduser("~"), pwd.getpwuid(os.getuid()).pw_dir}
    homes = {form(h) for h in homes if h for form in (os.path.abspath, os.path.realpath)}  # as given and resolved
    return tuple(sorted(h for h in homes if h != "/"))


REAL_HOMES = _real_homes()
REPO = os.path.realpath(Path(__file__).resolve().parents[1])
ALLOWED_UNDER_HOME = tuple(sorted({
    os.path.realpath(p) for p in (REPO, sys.prefix, sys.base_prefix, sys.exec_prefix,
                                  os.environ.get("NUMBA_CACHE_DIR", ""), *sys.path) if p
} - set(REAL_HOMES)))
"""Read and written freely even if under the real home: the repository (hypothesis' database,
numba's cache), the interpreter and everything importable."""

SESSION_DIR = os.path.realpath(tempfile.mkdtemp(prefix="gg-attitude-tests-"))
"""HOME and the sweeps database of anything built outside a test (module/session fixtures)."""


def point_environment_into(env, root) -> dict:
    """Set HOME, XDG_*_HOME and GG_SWEEPS_DB_PATH in the mapping ``env`` to places under ``root``."""
    root = Path(root)
    home = root / "home"
    home.mkdir(parents=True, exist_ok=True)
    env["HOME"] = str(home)
    for name, sub in XDG_DIRS.items():
        env[name] = str(home / sub)
    env["GG_SWEEPS_DB_PATH"] = str(root / "sweeps.sqlite3")
    return env


os.environ.setdefault(REAL_HOME_ENV, REAL_HOMES[0] if REAL_HOMES else "")
point_environment_into(os.environ, SESSION_DIR)

_temp_roots = [SESSION_DIR]
"""Directories a sqlite database may live in: this module's and pytest's temporary directories."""
_offences: list[str] = []
"""Offending accesses since the last check: 'event path'."""


def _under(path: str, roots) -> bool:
    return any(path == r or path.startswith(r + os.sep) for r in roots)


def _offence(event: str, path: str) -> str | None:
    p = os.path.abspath(path)
    if event == "sqlite3.connect" and not _under(os.path.realpath(p), _temp_roots):
        return f"{event} {path} (a database outside the test's temporary directory)"
    if _under(p, REAL_HOMES) and not _under(os.path.realpath(p), ALLOWED_UNDER_HOME):
        return f"{event} {path} (under the real home directory)"
    return None


def _audit(event, args):
    if event not in ("open", "os.mkdir", "sqlite3.connect"):
        return
    path = args[0] if args else None
    if isinstance(path, os.PathLike):
        path = os.fspath(path)
    if isinstance(path, bytes):
        path = os.fsdecode(path)
    if not isinstance(path, str) or not path:
        return  # a file descriptor
    if event == "sqlite3.connect":
        if path.startswith("file:"):
            path = path[5:].split("?", 1)[0]
        if path in ("", ":memory:") or "mode=memory" in str(args[0]):
            return
    found = _offence(event, path)  # relative paths are taken from the working directory (abspath)
    if found is not None:
        _offences.append(found)


sys.addaudithook(_audit)


def _take_offences() -> list[str]:
    found = list(dict.fromkeys(_offences))
    _offences.clear()
    return found


def pytest_configure(config):
    config.addinivalue_line("markers", "property: uses hypothesis (applied automatically; make test re-runs "
                                       "these on a random seed)")


def pytest_collection_modifyitems(items):
    for item in items:
        if getattr(getattr(item, "obj", None), "is_hypothesis_test", False):
            item.add_marker(pytest.mark.property)


def pytest_sessionfinish(session):
    left = _take_offences()
    if left:
        session.config.get_terminal_writer().line(
            "tests touched the user's data outside any test:\n  " + "\n  ".join(left), red=True)
        session.exitstatus = pytest.ExitCode.TESTS_FAILED


def pytest_unconfigure(config):
    shutil.rmtree(SESSION_DIR, ignore_errors=True)


@pytest.hookimpl(wrapper=True)
def pytest_runtest_call(item):
    """An offence during the test itself fails it (rather than erroring its teardown)."""
    result = yield
    during = _take_offences()
    if during:
        pytest.fail("touched the user's data:\n  " + "\n  ".join(during))
    return result


@pytest.fixture(scope="session", autouse=True)
def _pytest_temp_is_the_suites_own(tmp_path_factory):
    """pytest's base temporary directory is the suite's own from the start, so a module-scoped fixture's
    database under tmp_path_factory (set up before any function-scoped fixture runs) is not an offence."""
    base = os.path.realpath(tmp_path_factory.getbasetemp())
    if base not in _temp_roots:
        _temp_roots.append(base)


@pytest.fixture(autouse=True)
def _no_user_data(tmp_path, tmp_path_factory, monkeypatch):
    """Own HOME, XDG dirs and sweeps database in tmp_path; fail on any access to the user's data."""
    base = os.path.realpath(tmp_path_factory.getbasetemp())
    if base not in _temp_roots:
        _temp_roots.append(base)
    before = _take_offences()
    if before:
        pytest.fail("touched the user's data before this test (a wider-scoped fixture?):\n  " + "\n  ".join(before))
    env = point_environment_into({}, tmp_path)
    for name, value in env.items():
        monkeypatch.setenv(name, value)
    # tempfile's directory too (in this process: a short path, for the sockets some libraries put there)
    monkeypatch.setattr(tempfile, "tempdir", tempfile.mkdtemp(prefix="t", dir=SESSION_DIR))
    yield
    after = _take_offences()
    if after:
        pytest.fail("touched the user's data in teardown:\n  " + "\n  ".join(after))

