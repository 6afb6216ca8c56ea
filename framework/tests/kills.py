"""Helpers of the kill tests: the real CLI in a subprocess, waiting for its progress, killing
it, and the files to compare with an uninterrupted command.

Kill tests run the CLI in its own session, so that the whole process group — the sweep and
its pool workers — can be watched, and compare what resuming gives with what an uninterrupted
command gives, byte for byte.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ethogram.cli import main
from ethogram.runner import commands, rundir
from ethogram.runner.sweep import PluginFile

from .conftest import TOY_FILE

#: the plugins of the kill tests: the built-ins and the toy scenes
FACTORY = PluginFile((str(TOY_FILE),), load_entrypoints=False)
RESULT_FILES = (rundir.METADATA, rundir.METRICS, rundir.EVENTS, rundir.RESUME)

CLI = """
import sys
from ethogram.runner import commands
from ethogram.runner.sweep import PluginFile
commands.PM_FACTORY = PluginFile((sys.argv[1],), load_entrypoints=False)
from ethogram.cli import main
sys.exit(main(sys.argv[2:]))
"""


_STARTED: list[int] = []


@pytest.fixture
def cli(monkeypatch):
    """The CLI in this process, on :data:`FACTORY`'s plugins: ``cli(*argv) -> exit status``."""
    monkeypatch.setattr(commands, "PM_FACTORY", FACTORY)
    return lambda *argv: main([str(a) for a in argv])


@pytest.fixture(autouse=True)
def no_orphans():
    """Whatever a test started (and any worker it left) is killed when the test ends (autouse
    in every module that imports it)."""
    yield
    kill_started()


def kill_started() -> None:
    """Kill whatever :func:`start` started (and any worker it left) that is still there."""
    while _STARTED:
        pgid = _STARTED.pop()
        try:
            os.killpg(pgid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass


def start(*argv, env: dict[str, str] | None = None) -> subprocess.Popen:
    """The CLI in a new session (its own process group), stdout discarded; ``env`` is added
    to the environment.

    stderr goes to a file (``proc.err_file``): a pipe would be held open by any orphaned
    worker, and reading it would hang instead of failing the test.
    """
    import tempfile

    err = tempfile.NamedTemporaryFile(prefix="ethogram-cli-", suffix=".err", delete=False)
    proc = subprocess.Popen([sys.executable, "-c", CLI, str(TOY_FILE), *map(str, argv)],
                            stdout=subprocess.DEVNULL, stderr=err, start_new_session=True,
                            env={**os.environ, **(env or {})})
    err.close()
    proc.err_file = Path(err.name)
    _STARTED.append(proc.pid)
    return proc


def finish(proc: subprocess.Popen, timeout: float = 120) -> str:
    """Wait for ``proc``; its stderr."""
    proc.wait(timeout=timeout)
    text = proc.err_file.read_text(errors="replace")
    proc.err_file.unlink(missing_ok=True)
    return text


def lines(directory: Path) -> int:
    """Metric lines written so far under ``directory`` (every run in it)."""
    return sum(p.read_bytes().count(b"\n") for p in directory.rglob(rundir.METRICS))


def wait_for(proc: subprocess.Popen, directory: Path, at_least: int, timeout: float = 60) -> bool:
    """Wait until ``at_least`` metric lines exist (True) or the process ended (False)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            return False
        if directory.exists() and lines(directory) >= at_least:
            return True
        time.sleep(0.005)
    raise AssertionError("the command neither progressed nor ended")


def group_gone(pgid: int, timeout: float = 15) -> bool:
    """Whether every process of group ``pgid`` has ended within ``timeout`` seconds."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return True
        except PermissionError:
            pass
        time.sleep(0.05)
    return False


def run_files(run_dir: Path) -> dict[str, bytes]:
    files = {name: (run_dir / name).read_bytes() for name in RESULT_FILES}
    for path in sorted((run_dir / "checkpoints").rglob("*.json")):
        files[str(path.relative_to(run_dir))] = path.read_bytes()
    return files


def sweep_files(out: Path) -> dict[str, bytes]:
    files = {"results.csv": (out / "results.csv").read_bytes(),
             "summary.csv": (out / "summary.csv").read_bytes()}
    for metadata in sorted(out.rglob(rundir.METADATA)):
        run_dir = metadata.parent
        for name, data in run_files(run_dir).items():
            files[f"{run_dir.relative_to(out)}/{name}"] = data
    return files
