"""The Ray backend of ``sweep`` killed and interrupted: no Ray worker outlives the sweep, and
``--resume`` gives the files of a sweep never interrupted.

Starting a Ray node is slow (~20 s on a loaded 2-core machine), so the module starts one
(:func:`ray_node`) and every command connects to it through ``RAY_ADDRESS``, as a sweep on a
cluster does: a killed sweep is then a dead Ray *driver* on a node that lives on, which is
what must not leave tasks running. A Ray worker is a child process of the node's raylet whose
process title is ``ray::<task>`` while it runs a task (``ray::_worker`` for a sweep's runs)
and ``ray::IDLE`` between tasks.
"""

from __future__ import annotations

import os
import random
import signal
import time
from pathlib import Path

import pytest

from ethogram.runner.lock import DirectoryLock, LockedError

from .conftest import load_toy
from .kills import (  # noqa: F401 (cli and no_orphans are fixtures)
    cli,
    finish,
    lines,
    no_orphans,
    start,
    sweep_files,
    wait_for,
)

toy = load_toy()
GRID = ["--seeds", "0:2", "--set", "scene.goal=1.0,3.0", "--backend", "ray", "--quiet"]
#: what the sweep's Ray workers show as their process title while they run a run
TASK_TITLE = "ray::_worker"
#: seconds a sweep subprocess may take to connect to the node and write its first lines
PROGRESS_TIMEOUT = 180


def _processes() -> dict[int, tuple[int, str]]:
    """``pid -> (parent pid, command line)`` of every process on this machine."""
    found = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode().strip()
        except OSError:
            continue
        parent = int(stat[stat.rindex(")") + 2:].split()[1])
        found[int(entry.name)] = (parent, cmdline)
    return found


def _alive(pid: int) -> bool:
    """Whether ``pid`` is a live process: an exiting one releases its memory (and its command
    line) before its files and locks, so only a zombie — or no process — has let go of all."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat[stat.rindex(")") + 2] != "Z"


class RayNode:
    """The Ray node this module started, and its worker processes."""

    def __init__(self, address: str, raylet: int) -> None:
        self.address = address
        self.raylet = raylet
        #: every worker pid seen by :meth:`workers`
        self.seen: set[int] = set()

    def workers(self) -> dict[int, str]:
        """The raylet's worker processes (not its agents): ``pid -> process title``."""
        found = {pid: cmd for pid, (parent, cmd) in _processes().items()
                 if parent == self.raylet and cmd.startswith("ray::")
                 and not cmd.startswith(("ray::DashboardAgent", "ray::RuntimeEnvAgent"))}
        self.seen |= set(found)
        return found

    def tasks(self) -> set[int]:
        """Pids of the workers running a sweep's task now."""
        return {p for p, title in self.workers().items() if title.startswith(TASK_TITLE)}

    def outliving(self, tasks: set[int], timeout: float = 30) -> set[int]:
        """Of ``tasks`` (pids) and any task running now, those still alive (not yet a
        zombie) after up to ``timeout`` seconds; empty when every one has ended."""
        deadline = time.monotonic() + timeout
        while True:
            alive = {p for p in tasks | self.tasks() if _alive(p)}
            if not alive or time.monotonic() > deadline:
                return alive
            time.sleep(0.05)

    def env(self) -> dict[str, str]:
        return {"RAY_ADDRESS": self.address}


@pytest.fixture(scope="module")
def ray_node():
    ray = pytest.importorskip(
        "ray", reason="Ray is not installed (pip install 'ethogram[ray]', or make setup-rl); "
                      "the Ray backend's kill tests need it")
    if not Path("/proc").is_dir():
        pytest.skip("the Ray kill tests find Ray's worker processes through /proc (Linux)")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False,
             configure_logging=False)
    try:
        raylets = [pid for pid, (parent, cmd) in _processes().items()
                   if parent == os.getpid() and "/raylet/raylet " in cmd]
        assert len(raylets) == 1, "the Ray node started here has no raylet process"
        node = RayNode(ray.get_runtime_context().gcs_address, raylets[0])
        yield node
    finally:
        ray.shutdown()
    deadline = time.monotonic() + 30
    while (alive := {p for p in node.seen if _alive(p)}) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not alive, f"Ray workers {sorted(alive)} outlived the Ray node"


@pytest.mark.parametrize(("address", "message"), [
    ("127.0.0.1:1", "error: --backend ray: nothing answers at RAY_ADDRESS=127.0.0.1:1 ("),
    ("nonsense", "error: --backend ray: RAY_ADDRESS='nonsense' is not host:port"),
])
def test_a_ray_address_where_nothing_answers_is_one_line_at_once(tmp_path, cli, capsys,
                                                                 monkeypatch, address, message):
    """Ray itself retries such an address for minutes, printing warnings; the sweep says so at
    once, and leaves no directory behind. (Before :func:`ray_node`: a process connected to
    Ray does not connect again.)"""
    ray = pytest.importorskip("ray", reason="Ray is not installed (pip install 'ethogram[ray]')")
    if ray.is_initialized():
        pytest.skip("this process is already connected to Ray")
    monkeypatch.setenv("RAY_ADDRESS", address)
    spec_file = toy.write_specs(tmp_path, trials=1)
    started = time.monotonic()
    for command in ("sweep", "compare"):
        assert cli(command, spec_file, "--backend", "ray", "--quiet", "--out",
                   tmp_path / command) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith(message), err
        assert not (tmp_path / command).exists()
    assert time.monotonic() - started < 60


def _cells_unlocked(out: Path, timeout: float = 30) -> None:
    """Every run directory of the sweep can be locked within ``timeout`` seconds (as long as
    its tasks may take to end): no process is writing any of them. (Once, under load, a cell
    was still locked just after the listed tasks had ended — presumably a task handed out as
    the driver died; it must end too, within the same time.)"""
    deadline = time.monotonic() + timeout
    for cell in sorted(out.glob("*/seed-*")):
        while True:
            try:
                with DirectoryLock(cell):
                    break
            except LockedError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.1)


def _interrupt(proc, how: str, node: RayNode, out: Path) -> str:
    """Stop the sweep ``proc`` by ``how`` (``"kill"``: SIGKILL to the driver alone, ``"ctrl-c"``:
    SIGINT to its process group, as a terminal sends it); check that its tasks end and nothing
    writes its runs after; its stderr."""
    tasks = node.tasks()
    if how == "kill":
        os.kill(proc.pid, signal.SIGKILL)  # the driver only: Ray and the tasks must follow
    else:
        os.killpg(proc.pid, signal.SIGINT)  # Ray's workers are not in the driver's group
    err = finish(proc)
    alive = node.outliving(tasks)
    assert not alive, f"Ray tasks {sorted(alive)} outlived the {how} of the sweep"
    _cells_unlocked(out)
    written = lines(out)
    time.sleep(0.5)
    assert lines(out) == written, "something still writes the interrupted sweep's runs"
    return err


@pytest.mark.slow
def test_a_ray_sweep_interrupted_at_random_points_resumes_to_the_uninterrupted_result(
        tmp_path, ray_node, cli):
    """kill -9, Ctrl-C, kill -9 at random points, resumed in between; then ``--resume`` to
    the end gives the files of a sweep never interrupted (run in this process, one run after
    the other: the Ray and local backends give the same files)."""
    spec_file = toy.write_specs(tmp_path, trials=60)
    out = tmp_path / "killed"
    total = 2 * 2 * 60
    rng = random.Random(14)
    done = []
    for attempt, how in enumerate(("kill", "ctrl-c", "kill")):
        argv = ["sweep", spec_file, "--out", out, *GRID] + (["--resume"] if attempt else [])
        proc = start(*argv, env=ray_node.env())
        target = lines(out) + rng.randint(5, 50)
        if not wait_for(proc, out, min(target, total - 1), timeout=PROGRESS_TIMEOUT):
            finish(proc)
            break
        err = _interrupt(proc, how, ray_node, out)
        if how == "ctrl-c":
            assert proc.returncode == 130, err
            assert err.strip().splitlines()[-1].startswith(
                f"interrupted: every finished trial is kept in {out}; resume with: ethogram "
                f"sweep {spec_file} --out {out} --resume"), err
        done.append(how)
    assert done == ["kill", "ctrl-c", "kill"]
    assert cli("sweep", spec_file, "--out", out, *GRID, "--resume") == 0
    local = [a for a in GRID if a not in ("--backend", "ray")]
    assert cli("sweep", spec_file, "--out", tmp_path / "whole", *local, "--jobs", "1") == 0
    assert sweep_files(out) == sweep_files(tmp_path / "whole")
    assert lines(out) == total
    assert not ray_node.outliving(set(), timeout=0)
