"""Keep numba's on-disk cache of world2d's kernels in step with their source.

Why: numba's cache (``numba.njit(cache=True)``) checks only the file that defines a function,
but a cached kernel embeds the machine code of every kernel it calls, from other files too
(:mod:`._observe` calls :mod:`._broadphase`, which calls :mod:`._kernels`, which wraps
:mod:`.models`). After a ``git pull`` that edits one of those files, the others' cache entries
still load, and the old code meets the new: a segfault in the first ``reset``, or
``NRT_adapt_ndarray_to_python: 'descr' is NULL``. A pip upgrade replaces every file and is safe;
an editable checkout (the repository's ``make setup``) is not.

So the kernels' sources are hashed together when :mod:`._kernels` is imported, before any
kernel runs; when the hash differs from the one recorded beside the cache, the package's cache
entries are deleted and numba compiles them afresh (the one-line notice of :mod:`._notice`
says so). Hashing the few files takes well under a millisecond.

And numba's cache is not safe while several processes fill it at once (numba issue #4807): the
entries two processes write side by side can mix, and every later process that loads them
segfaults (seen here with ``make test``'s two workers and with ``ethogram run --jobs``, all
starting on a cold cache). :func:`guard` makes each kernel's compile-or-load hold a lock file
beside the cache (``fcntl.flock``; on systems without it, nothing is locked): the first process
compiles and writes, the others wait and then load what it wrote.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import threading
from collections.abc import Iterator, MutableMapping
from pathlib import Path
from typing import Any

try:
    import fcntl
except ImportError:  # Windows: no flock; numba's cache is then as safe as numba makes it
    fcntl = None  # type: ignore[assignment]

__all__ = ["KERNEL_MODULES", "sources_digest", "refresh", "guard", "locked"]

HERE = Path(__file__).resolve().parent
#: every module whose code the cached kernels contain: the ones defining numba functions and
#: the ones whose plain functions they wrap (``models``); a test keeps the list complete
KERNEL_MODULES = ("_kernels", "_broadphase", "_observe", "models")
#: the file beside the cache entries that records the sources they were compiled from
STAMP = "ethogram-world2d-kernels.sha256"
#: the lock file beside the cache entries that one process at a time holds to fill them
LOCK = "ethogram-world2d-kernels.lock"

_done: set[str] = set()
_thread_lock = threading.RLock()
_held = {"depth": 0, "fd": -1}


@contextlib.contextmanager
def locked(where: Path) -> Iterator[None]:
    """Hold the package's cache lock in ``where`` (re-entrant: compiling a kernel compiles
    the kernels it calls inside the same hold). A folder where the lock file cannot be made
    is not locked (numba cannot cache there either)."""
    with _thread_lock:
        if _held["depth"] == 0 and fcntl is not None:
            with contextlib.suppress(OSError):
                where.mkdir(parents=True, exist_ok=True)
                fd = os.open(where / LOCK, os.O_RDWR | os.O_CREAT, 0o644)
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX)
                except OSError:
                    os.close(fd)
                    raise
                _held["fd"] = fd
        _held["depth"] += 1
        try:
            yield
        finally:
            _held["depth"] -= 1
            if _held["depth"] == 0 and _held["fd"] >= 0:
                fcntl.flock(_held["fd"], fcntl.LOCK_UN)
                os.close(_held["fd"])
                _held["fd"] = -1


def guard(namespace: MutableMapping[str, Any]) -> None:
    """Make every cached numba kernel in a module's ``namespace`` (its ``globals()``) compile
    or load its cache entries holding :func:`locked`. Called at the end of each kernel module,
    before any of its kernels runs."""
    for value in list(namespace.values()):
        cache = getattr(value, "_cache", None)
        compile_ = getattr(value, "compile", None)
        if getattr(cache, "_cache_path", None) is None or not callable(compile_):
            continue
        if getattr(compile_, "_ethogram_locked", False):
            continue
        where = Path(cache._cache_path)

        def compile_locked(sig, _compile=compile_, _where=where):
            with locked(_where):
                return _compile(sig)

        compile_locked._ethogram_locked = True  # type: ignore[attr-defined]
        value.compile = compile_locked


def sources_digest() -> str:
    """The SHA-256 of the kernel modules' sources, in :data:`KERNEL_MODULES` order."""
    h = hashlib.sha256()
    for name in KERNEL_MODULES:
        h.update(name.encode())
        h.update((HERE / f"{name}.py").read_bytes())
    return h.hexdigest()


def cache_dir(dispatcher: object) -> Path:
    """Where numba keeps ``dispatcher``'s cache entries: the package's ``__pycache__``, or the
    folder numba chose instead (``NUMBA_CACHE_DIR``, or a user-wide one when the package's
    folder cannot be written)."""
    path = getattr(getattr(dispatcher, "_cache", None), "_cache_path", None)
    return Path(path) if path else HERE / "__pycache__"


def refresh(dispatcher: object) -> bool:
    """Delete the package's cache entries if they were compiled from other sources than
    these, and record these. ``dispatcher`` is any cached kernel of the package (it tells
    where numba keeps the entries). Returns whether entries were deleted. Once per process
    and folder; a folder that cannot be written is left alone (numba does not cache there)."""
    where = cache_dir(dispatcher)
    if str(where) in _done:
        return False
    _done.add(str(where))
    with locked(where):  # not while another process fills the cache
        return _refresh(where)


def _refresh(where: Path) -> bool:
    digest = sources_digest()
    stamp = where / STAMP
    with contextlib.suppress(OSError):
        if stamp.read_text().strip() == digest:
            return False
    purged = False
    with contextlib.suppress(OSError):
        for entry in where.iterdir():
            if entry.suffix in (".nbi", ".nbc") and entry.name.split(".")[0] in KERNEL_MODULES:
                with contextlib.suppress(FileNotFoundError):  # another process was first
                    entry.unlink()
                    purged = True
        where.mkdir(parents=True, exist_ok=True)
        tmp = where / f"{STAMP}.{os.getpid()}"
        tmp.write_text(digest + "\n")
        os.replace(tmp, stamp)
    return purged
