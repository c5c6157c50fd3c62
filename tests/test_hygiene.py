"""The suite keeps out of the user's data (tests/conftest.py), and that check can fail.

Each case runs a tiny pytest in a subprocess with the real plugin (``-p tests.conftest``) on a
test file written to tmp_path, and reads its outcome.
"""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from tests.conftest import REAL_HOME_ENV, REAL_HOMES

ROOT = Path(__file__).resolve().parents[1]


def inner_pytest(tmp_path, body: str, *args: str, **env: str) -> subprocess.CompletedProcess:
    """Run one test file with body (a module) under the suite's plugin; return the finished process."""
    (tmp_path / "inner").mkdir()
    (tmp_path / "inner" / "test_inner.py").write_text(textwrap.dedent(body))
    env = {**os.environ, "PYTHONPATH": str(ROOT), "PYTEST_DISABLE_PLUGIN_AUTOLOAD": "1", **env}  # faster start
    return subprocess.run(
        [sys.executable, "-m", "pytest", "-p", "tests.conftest", "-p", "no:cacheprovider", "-q", *args,
         "--basetemp", str(tmp_path / "inner-tmp"), "--rootdir", str(tmp_path / "inner"),
         str(tmp_path / "inner" / "test_inner.py")],
        cwd=tmp_path / "inner", env=env, capture_output=True, text=True, timeout=120,
    )


def test_the_real_home_is_known_and_not_the_tests_home():
    assert REAL_HOMES and os.environ[REAL_HOME_ENV] in REAL_HOMES
    assert not any(os.environ["HOME"].startswith(h + os.sep) or os.environ["HOME"] == h for h in REAL_HOMES)
    assert os.environ["GG_SWEEPS_DB_PATH"] != os.path.expanduser("~/.local/state/gg-attitude/sweeps.sqlite3")


def test_a_test_reading_the_users_state_directory_fails(tmp_path):
    run = inner_pytest(tmp_path, """
        import os
        from pathlib import Path

        def test_reads_the_users_state():
            path = os.path.join(os.environ["PYTEST_GG_ATTITUDE_REAL_HOME"], ".local/state/gg-attitude/x")
            try:
                Path(path).open().close()
            except OSError:
                pass  # absent or not: the attempt is what counts
    """)
    out = run.stdout + run.stderr
    assert run.returncode == 1, out
    assert "1 failed" in out and "touched the user's data" in out, out
    assert ".local/state/gg-attitude/x (under the real home directory)" in out, out


def test_a_sqlite_database_outside_the_temporary_directories_fails(tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    run = inner_pytest(tmp_path, f"""
        import sqlite3

        from pathlib import Path

        def test_opens_a_database_elsewhere():
            sqlite3.connect(Path({str(elsewhere / "db.sqlite3")!r})).close()  # a Path, as app/sweeps/store.py
    """)
    out = run.stdout + run.stderr
    assert run.returncode == 1, out
    assert "a database outside the test's temporary directory" in out, out


def test_a_test_keeping_to_its_tmp_path_passes(tmp_path):
    run = inner_pytest(tmp_path, """
        import os
        import sqlite3
        import tempfile

        from app.settings import Settings

        def test_keeps_to_its_own_files(tmp_path):
            sqlite3.connect(str(tmp_path / "db.sqlite3")).close()
            sqlite3.connect(":memory:").close()
            with tempfile.TemporaryDirectory() as scratch:  # as app/cli.py's local sweep does
                sqlite3.connect(os.path.join(scratch, "db.sqlite3")).close()
            (tmp_path / "f.txt").write_text("x")
            assert os.path.expanduser("~").startswith(str(tmp_path))
            assert Settings().sweeps_db_path == str(tmp_path / "sweeps.sqlite3")
    """)
    out = run.stdout + run.stderr
    assert run.returncode == 0, out
    assert "1 passed" in out, out


@pytest.mark.parametrize("event", ["open", "mkdir"])
def test_the_check_sees_the_real_home_in_this_process_too(event, tmp_path):
    """In-process, the hook records (the fixture then fails the test): here the record is taken back."""
    from tests import conftest

    target = os.path.join(REAL_HOMES[0], ".local", "state", "gg-attitude", "never-created", "x")
    conftest._take_offences()
    with pytest.raises(OSError):
        if event == "open":
            open(target)
        else:
            os.mkdir(target)  # its parent is absent: nothing is created
    assert conftest._take_offences() == [f"{'os.mkdir' if event == 'mkdir' else 'open'} {target} "
                                         "(under the real home directory)"]


@pytest.mark.parametrize("profile, derandomize", [("ci", True), ("random", False)])
def test_the_hypothesis_profiles_are_what_the_makefile_asks_for(tmp_path, profile, derandomize):
    """make test runs the suite on the ci profile, then the property tests on the random one (even with CI set)."""
    run = inner_pytest(tmp_path, f"""
        from hypothesis import given, settings, strategies as st

        @given(st.integers())
        def test_profile(request, x):
            s = settings.default
            assert s.derandomize is {derandomize}
            assert {derandomize} or s.database is None  # random: nothing replayed or saved
            assert request.node.get_closest_marker("property") is not None
    """, "-p", "_hypothesis_pytestplugin", f"--hypothesis-profile={profile}", "--hypothesis-seed=1", CI="true")
    out = run.stdout + run.stderr
    assert run.returncode == 0 and "1 passed" in out, out
