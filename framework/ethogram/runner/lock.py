"""One writer per directory: an OS file lock held for as long as a run or a sweep writes.

A run directory is written by exactly one process at a time. Two writers on one directory
(``run`` and ``run --resume``, two sweeps with one ``--out``, a sweep re-run while the workers
of a killed one still live) interleave their appends and leave more metric lines than trials,
which ``plot`` would then draw. So every writer takes an exclusive, non-blocking lock on
``<dir>/.lock`` before it writes anything, and keeps it until it is done; a second writer is
refused with one clear line naming the holder's process id.

The lock is ``fcntl.flock`` (``msvcrt.locking`` on Windows): the operating system drops it when
the process dies, however it dies, so a ``kill -9`` never leaves a stale lock behind and no
clean-up is needed before ``--resume``. Rejected: a pid file checked by hand (a stale pid can
be reused by another process) and ``O_EXCL`` marker files (left behind by a kill). The pid
written into the file is only for the message; the lock itself is what counts.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from types import TracebackType

from ethogram.errors import UserError

__all__ = ["LOCK_FILE", "DirectoryLock", "LockedError"]

#: the lock file inside a locked directory (ignored when asking whether a directory is empty)
LOCK_FILE = ".lock"


class LockedError(UserError):
    """Another process is writing the directory."""


class DirectoryLock:
    """An exclusive lock on ``directory`` (created if missing), as a context manager.

    Args:
        directory: the run or sweep directory.
        what: how the refusal names the directory (``"run directory"``, ``"sweep directory"``).
    """

    def __init__(self, directory: str | Path, what: str = "run directory") -> None:
        self.directory = Path(directory)
        self.what = what
        self._fd: int | None = None

    @property
    def held(self) -> bool:
        return self._fd is not None

    def acquire(self) -> DirectoryLock:
        """Take the lock, or raise :class:`LockedError` at once if another process holds it."""
        if self._fd is not None:
            return self
        path = self.directory / LOCK_FILE
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise UserError(f"--out {self.directory}: cannot write there "
                            f"({exc.strerror or exc}); choose a writable directory") from None
        if not _try_lock(fd):
            holder = _read_pid(fd)
            os.close(fd)
            by = f"process {holder}" if holder else "another process"
            raise LockedError(f"{self.directory}: this {self.what} is being written by {by}; "
                              f"wait for it to finish (or stop it), then run again")
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self._fd = fd
        return self

    def release(self) -> None:
        """Drop the lock (the file stays: removing it would race with a new locker)."""
        if self._fd is None:
            return
        fd, self._fd = self._fd, None
        _unlock(fd)
        os.close(fd)

    def __enter__(self) -> DirectoryLock:
        return self.acquire()

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.release()


def _read_pid(fd: int) -> str:
    try:
        os.lseek(fd, 0, os.SEEK_SET)
        return os.read(fd, 32).decode(errors="replace").strip()
    except OSError:
        return ""


if sys.platform == "win32":  # pragma: no cover - exercised on Windows only
    import msvcrt

    def _try_lock(fd: int) -> bool:
        try:
            msvcrt.locking(fd, msvcrt.LK_NBLCK, 1)
        except OSError:
            return False
        return True

    def _unlock(fd: int) -> None:
        os.lseek(fd, 0, os.SEEK_SET)
        msvcrt.locking(fd, msvcrt.LK_UNLCK, 1)

else:
    import fcntl

    def _try_lock(fd: int) -> bool:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return False
        return True

    def _unlock(fd: int) -> None:
        fcntl.flock(fd, fcntl.LOCK_UN)
