"""numba's on-disk cache for compiled code spread over several files: one freshness stamp for the group.

numba keys a cached function's machine code by the hash of the file that defines it, not of the files
whose functions it calls (it links their code into its own): a kernel in loop.py that calls rhs.py's
right-hand side would keep running the old right-hand side after rhs.py is edited. The locators here
stamp every function of a file in CACHE_GROUP with the hashes of all the group's files, so an edit of
any of them recompiles every cached function of the group (cold compile, ~15 s), and a stale one can
never be loaded. Files outside the group keep numba's own locators.

The group: every file of this package, and the files of core that call its compiled code
(``register(__file__)``, before their first ``@njit(cache=True)``).
"""

import hashlib
from pathlib import Path

from numba.core import caching

PACKAGE = Path(__file__).resolve().parent
CACHE_GROUP: set[Path] = {p for p in PACKAGE.glob("*.py")}
"""Files whose compiled functions share the group stamp (absolute paths)."""


def register(py_file: str) -> None:
    """Add a file that calls this package's compiled code to the group (call it before its kernels)."""
    CACHE_GROUP.add(Path(py_file).resolve())


def group_stamp(py_file: str) -> tuple[str, str]:
    """(the file's own sha256, the sha256 of every file of the group in path order)."""
    group = hashlib.sha256()
    for p in sorted(CACHE_GROUP | {PACKAGE / "__init__.py"}):
        group.update(p.as_posix().encode() + b"\0" + p.read_bytes())
    return hashlib.sha256(Path(py_file).read_bytes()).hexdigest(), group.hexdigest()


class _GroupStamped:
    """The numba locator's behaviour, with the group's stamp for the group's files."""

    _py_file: str

    @classmethod
    def from_function(cls, py_func, py_file):
        if Path(py_file).resolve() not in CACHE_GROUP:
            return None
        return super().from_function(py_func, py_file)  # type: ignore[misc]

    def get_source_stamp(self):
        return group_stamp(self._py_file)


class UserProvidedGroupLocator(_GroupStamped, caching.UserProvidedCacheLocator):
    """NUMBA_CACHE_DIR set: numba's locator for it, group-stamped."""


class InTreeGroupLocator(_GroupStamped, caching.InTreeCacheLocator):
    """__pycache__ beside the source: numba's locator for it, group-stamped."""


def install() -> None:
    """Put the group's locators before numba's own (once per process)."""
    classes = caching.CacheImpl._locator_classes
    if UserProvidedGroupLocator not in classes:
        classes[0:0] = [UserProvidedGroupLocator, InTreeGroupLocator]


install()
