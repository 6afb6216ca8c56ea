"""The kernels' on-disk cache follows their sources: a stale entry (a ``git pull`` that edits one
kernel module) is dropped instead of crashing the first ``reset`` (seen as a segfault)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from ethogram_world2d import _jitcache

PACKAGE = Path(_jitcache.__file__).parent


def _is_numba_jit(node: ast.AST) -> bool:
    return (isinstance(node, ast.Attribute) and node.attr in ("njit", "jit")
            and isinstance(node.value, ast.Name) and node.value.id == "numba")


def _compiled_modules() -> set[str]:
    """Modules defining numba functions, and modules whose functions are wrapped by one."""
    found = set()
    for path in PACKAGE.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            call = node.func if isinstance(node, ast.Call) else None
            if _is_numba_jit(node):
                found.add(path.stem)
            if isinstance(call, ast.Call) and _is_numba_jit(call.func):
                for arg in node.args:  # numba.njit(...)(models.ir_response)
                    if isinstance(arg, ast.Attribute) and isinstance(arg.value, ast.Name):
                        found.add(arg.value.id)
    return found


def test_every_module_whose_code_is_compiled_is_hashed():
    assert _compiled_modules() <= set(_jitcache.KERNEL_MODULES), (
        "a module defines or feeds numba kernels but is not in _jitcache.KERNEL_MODULES: its "
        "edits would not refresh the cache of the kernels that call it")
    assert "models" in _compiled_modules()  # the check sees wrapped functions


class _Cache:
    def __init__(self, path: Path) -> None:
        self._cache_path = str(path)


class _Dispatcher:
    def __init__(self, path: Path) -> None:
        self._cache = _Cache(path)


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """A cache folder with entries of the kernel modules and of another module."""
    monkeypatch.setattr(_jitcache, "_done", set())
    names = ["_kernels.cast-305.py311.nbi", "_kernels.cast-305.py311.0.nbc",
             "_observe.observe_packed-48.py311.nbi", "models.wrap_angle-20.py311.nbi",
             "elsewhere.f-1.py311.nbi"]
    for name in names:
        (tmp_path / name).write_bytes(b"x")
    return tmp_path


def _entries(path: Path) -> set[str]:
    return {p.name for p in path.iterdir() if p.suffix in (".nbi", ".nbc")}


def test_entries_of_other_sources_are_dropped_once_and_the_sources_recorded(cache, monkeypatch):
    assert _jitcache.refresh(_Dispatcher(cache))  # no record: compiled from unknown sources
    assert _entries(cache) == {"elsewhere.f-1.py311.nbi"}  # not ours: left alone
    assert (cache / _jitcache.STAMP).read_text().strip() == _jitcache.sources_digest()
    (cache / "_kernels.cast-305.py311.nbi").write_bytes(b"new")  # numba compiles afresh
    assert not _jitcache.refresh(_Dispatcher(cache))  # once per process
    monkeypatch.setattr(_jitcache, "_done", set())  # the next process: sources unchanged
    assert not _jitcache.refresh(_Dispatcher(cache))
    assert "_kernels.cast-305.py311.nbi" in _entries(cache)


def test_an_edited_kernel_module_drops_the_entries(cache, monkeypatch):
    (cache / _jitcache.STAMP).write_text(_jitcache.sources_digest() + "\n")
    assert not _jitcache.refresh(_Dispatcher(cache))
    monkeypatch.setattr(_jitcache, "_done", set())
    monkeypatch.setattr(_jitcache, "sources_digest", lambda: "after a git pull")
    assert _jitcache.refresh(_Dispatcher(cache))
    assert _entries(cache) == {"elsewhere.f-1.py311.nbi"}


def test_a_folder_that_cannot_be_written_is_left_alone(tmp_path, monkeypatch):
    monkeypatch.setattr(_jitcache, "_done", set())
    blocked = tmp_path / "file-not-folder"
    blocked.write_text("")
    assert not _jitcache.refresh(_Dispatcher(blocked / "cache"))


def test_the_package_kernels_use_the_folder_numba_caches_in():
    from ethogram_world2d import _kernels

    where = _jitcache.cache_dir(_kernels._wrap)
    assert (where / _jitcache.STAMP).read_text().strip() == _jitcache.sources_digest()


def test_every_cached_kernel_compiles_holding_the_lock():
    from ethogram_world2d import _broadphase, _kernels, _observe

    for module in (_kernels, _broadphase, _observe):
        kernels = [v for v in vars(module).values() if getattr(v, "_cache", None) is not None
                   and hasattr(v, "compile")]
        assert kernels, module.__name__
        assert all(getattr(k.compile, "_ethogram_locked", False) for k in kernels)


_HOLDER = """
import sys, time
from pathlib import Path
from ethogram_world2d import _jitcache
log = Path(sys.argv[2])
with _jitcache.locked(Path(sys.argv[1])):
    with _jitcache.locked(Path(sys.argv[1])):  # re-entrant: a kernel compiling its callees
        with log.open("a") as f:
            f.write(f"in {sys.argv[3]}\\n")
        time.sleep(0.3)
        with log.open("a") as f:
            f.write(f"out {sys.argv[3]}\\n")
"""


@pytest.mark.skipif(_jitcache.fcntl is None, reason="no fcntl.flock on this system")
def test_processes_fill_the_cache_one_at_a_time(tmp_path):
    """numba issue #4807: entries written by processes side by side can mix and segfault every
    later load; the lock makes the second process wait for the first."""
    import subprocess
    import sys

    log = tmp_path / "log"
    procs = [subprocess.Popen([sys.executable, "-c", _HOLDER, str(tmp_path / "cache"),
                               str(log), str(i)]) for i in range(3)]
    assert [p.wait(timeout=120) for p in procs] == [0, 0, 0]
    lines = log.read_text().split()
    pairs = list(zip(lines[0::4], lines[1::4], lines[2::4], lines[3::4]))
    assert len(pairs) == 3 and all(a == "in" and c == "out" and b == d for a, b, c, d in pairs)
