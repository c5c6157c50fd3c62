"""numba's cache for the integrators split over files (core.integrators._cache): one stamp for the group.

numba stamps a cached function with the hash of its own file only, so a kernel that links another file's
code would stay stale after that file is edited. Every compiled function of the group must therefore be
located by the group's locators, and the stamp must change when any file of the group changes.
"""

from pathlib import Path

from numba.core.registry import CPUDispatcher

from core.eccentric import pitch as eccentric_pitch
from core.integrators import _cache, kernels, loop, metrics, rhs, rhs_pitch

MODULES = (loop, metrics, rhs, rhs_pitch, eccentric_pitch)


def _dispatchers(module):
    return [v for v in vars(module).values() if isinstance(v, CPUDispatcher) and v.__module__ == module.__name__]


def test_every_cached_kernel_of_the_group_carries_the_group_stamp():
    found = 0
    for module in MODULES:
        for disp in _dispatchers(module):
            locator = disp._cache._impl.locator
            assert isinstance(locator, _cache._GroupStamped), f"{module.__name__}.{disp.__name__}: {locator}"
            assert locator.get_source_stamp() == _cache.group_stamp(module.__file__)
            found += 1
    assert found >= 20  # the modules' kernels were all seen (not an empty loop)
    assert all(isinstance(d._cache._impl.locator, _cache._GroupStamped) for d in kernels._INTEGRATORS)


def test_the_stamp_changes_when_any_file_of_the_group_changes(tmp_path, monkeypatch):
    files = [tmp_path / f"{name}.py" for name in ("a", "b")]
    for f in files:
        f.write_text("x = 1\n")
    monkeypatch.setattr(_cache, "CACHE_GROUP", set(files))
    before = _cache.group_stamp(str(files[0]))
    files[1].write_text("x = 2\n")  # the other file, not the one whose kernel is stamped
    after = _cache.group_stamp(str(files[0]))
    assert before[0] == after[0] and before[1] != after[1]


def test_the_group_is_the_package_and_its_registered_callers():
    group = {p.name for p in _cache.CACHE_GROUP}
    assert {"loop.py", "rhs.py", "rhs_pitch.py", "metrics.py", "kernels.py"} <= group
    assert Path(eccentric_pitch.__file__).resolve() in _cache.CACHE_GROUP
