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
"""

from __future__ import annotations

import contextlib
import hashlib
import os
from pathlib import Path

__all__ = ["KERNEL_MODULES", "sources_digest", "refresh"]

HERE = Path(__file__).resolve().parent
#: every module whose code the cached kernels contain: the ones defining numba functions and
#: the ones whose plain functions they wrap (``models``); a test keeps the list complete
KERNEL_MODULES = ("_kernels", "_broadphase", "_observe", "models")
#: the file beside the cache entries that records the sources they were compiled from
STAMP = "ethogram-world2d-kernels.sha256"

_done: set[str] = set()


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
