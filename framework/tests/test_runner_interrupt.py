"""Concurrency and interruption: one writer per directory, kills at random points lose nothing.

Kill tests run the real CLI in a subprocess (in its own session, so that the whole process
group — the sweep and its pool workers — can be watched), kill it, and compare what resuming
gives with what an uninterrupted command gives, byte for byte.
"""

from __future__ import annotations

import os
import random
import signal

import pytest

from ethogram import hookimpl
from ethogram.cli import main
from ethogram.runner import commands, rundir
from ethogram.runner.lock import LOCK_FILE, DirectoryLock, LockedError

from .conftest import load_toy
from .kills import (  # noqa: F401 (cli and no_orphans are fixtures)
    FACTORY,
    cli,
    finish,
    group_gone,
    lines,
    no_orphans,
    run_files,
    start,
    sweep_files,
    wait_for,
)

toy = load_toy()


# --- locks ------------------------------------------------------------------------------------


def test_a_second_writer_is_refused_while_the_first_runs(tmp_path, cli, capsys):
    spec_file = toy.write_specs(tmp_path, trials=100)
    out = tmp_path / "r"
    proc = start("run", spec_file, "--out", out, "--quiet")
    try:
        assert wait_for(proc, out, 5), finish(proc)
        assert cli("run", spec_file, "--out", out, "--resume", "--quiet") == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1
        assert err.startswith(f"error: {out}: this run directory is being written by process "
                              f"{proc.pid}; wait for it to finish"), err
        assert cli("run", spec_file, "--out", out, "--quiet") == 2
        assert "exists and is not empty" in capsys.readouterr().err
    finally:
        err = finish(proc)
    assert proc.returncode == 0, err
    assert lines(out) == 200  # the refused writers added nothing
    assert cli("run", spec_file, "--out", out, "--resume", "--quiet") == 0  # lock released
    assert lines(out) == 200


def test_ctrl_c_stops_a_run_and_says_how_to_resume(tmp_path, cli):
    spec_file = toy.write_specs(tmp_path, trials=100)
    out = tmp_path / "r"
    proc = start("run", spec_file, "--out", out, "--quiet", "--seeds", "0:2")
    assert wait_for(proc, out, 5)
    os.killpg(proc.pid, signal.SIGINT)
    err = finish(proc)
    assert proc.returncode == 130, err
    assert err.strip().splitlines()[-1] == (
        f"interrupted: every finished trial is kept in {out}; resume with: ethogram run "
        f"{spec_file} --out {out} --resume --seeds 0:2")
    assert cli("run", spec_file, "--out", out, "--resume", "--seeds", "0:2", "--quiet") == 0
    assert cli("run", spec_file, "--out", tmp_path / "whole", "--seeds", "0:2", "--quiet") == 0
    assert run_files(out) == run_files(tmp_path / "whole")


def test_a_lock_dies_with_its_process(tmp_path, cli):
    spec_file = toy.write_specs(tmp_path, trials=100)
    out = tmp_path / "r"
    proc = start("run", spec_file, "--out", out, "--quiet")
    assert wait_for(proc, out, 5)
    os.kill(proc.pid, signal.SIGKILL)
    finish(proc)
    with DirectoryLock(out) as lock:  # no stale lock to clean up
        assert lock.held
    assert cli("run", spec_file, "--out", out, "--resume", "--quiet") == 0
    assert lines(out) == 200


def test_a_sweep_directory_and_its_cells_are_locked(tmp_path, cli, capsys):
    spec_file = toy.write_specs(tmp_path, trials=2)
    out = tmp_path / "s"
    argv = ["sweep", spec_file, "--seeds", "0:2", "--set", "scene.goal=1.0,3.0", "--out", out,
            "--jobs", "1", "--quiet"]
    with DirectoryLock(out, "sweep directory"):
        assert cli(*argv) == 2
    err = capsys.readouterr().err
    assert f"{out}: this sweep directory is being written by process {os.getpid()}" in err
    cell = out / "000-scene.goal=1.0" / "seed-1"
    with DirectoryLock(cell):
        assert cli(*argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{cell}: this run directory is being written" in err
    assert cli(*argv) == 0  # the other cells were kept; this finishes the one refused
    assert len(list(rundir.read_jsonl(out / "000-scene.goal=1.0" / "seed-0" / rundir.METRICS))) \
        == 2


def test_lock_refuses_a_file_as_directory(tmp_path):
    target = tmp_path / "file"
    target.write_text("x")
    with pytest.raises(Exception, match="cannot write there"):
        DirectoryLock(target).acquire()
    assert issubclass(LockedError, Exception) and LOCK_FILE == ".lock"


# --- sweeps killed at random points -----------------------------------------------------------


def test_a_sweep_killed_at_random_points_resumes_to_the_uninterrupted_result(tmp_path, cli):
    spec_file = toy.write_specs(tmp_path, trials=40)
    out = tmp_path / "killed"
    grid = ["--seeds", "0:2", "--set", "scene.goal=1.0,3.0", "--jobs", "2", "--quiet"]
    total = 2 * 2 * 40
    rng = random.Random(14)
    kills = 0
    for attempt in range(4):
        argv = ["sweep", spec_file, "--out", out, *grid] + (["--resume"] if attempt else [])
        proc = start(*argv)
        target = lines(out) + rng.randint(5, 40)
        if not wait_for(proc, out, min(target, total - 1)):
            finish(proc)
            break
        os.kill(proc.pid, signal.SIGKILL)  # the sweep only; its workers must follow
        finish(proc)
        assert group_gone(proc.pid), "pool workers outlived the killed sweep"
        kills += 1
    assert kills >= 2
    assert cli("sweep", spec_file, "--out", out, *grid, "--resume") == 0
    assert cli("sweep", spec_file, "--out", tmp_path / "whole", *grid) == 0
    assert sweep_files(out) == sweep_files(tmp_path / "whole")
    assert lines(out) == total


def test_ctrl_c_stops_sweep_and_workers_and_says_how_to_resume(tmp_path, cli):
    spec_file = toy.write_specs(tmp_path, trials=60)
    out = tmp_path / "s"
    grid = ["--seeds", "0:2", "--set", "scene.goal=1.0,3.0", "--jobs", "2", "--quiet"]
    proc = start("sweep", spec_file, "--out", out, *grid)
    assert wait_for(proc, out, 20)
    os.killpg(proc.pid, signal.SIGINT)  # as a terminal does: the whole foreground group
    err = finish(proc)
    assert proc.returncode == 130, err
    assert group_gone(proc.pid)
    message = err.strip().splitlines()[-1]
    assert message.startswith(f"interrupted: every finished trial is kept in {out}; resume "
                              f"with: ethogram sweep {spec_file} --out {out} --resume")
    line = message.split("resume with: ", 1)[1].split()
    assert cli(*line[1:]) == 0
    assert cli("sweep", spec_file, "--out", tmp_path / "whole", *grid) == 0
    assert sweep_files(out) == sweep_files(tmp_path / "whole")


def test_compare_killed_resumes_to_the_uninterrupted_result(tmp_path, cli):
    spec_file = toy.write_specs(tmp_path, trials=25)
    out = tmp_path / "killed"
    args = ["--seeds", "0:1", "--jobs", "2", "--quiet"]
    proc = start("compare", spec_file, "--out", out, *args)
    if wait_for(proc, out, 15):
        os.kill(proc.pid, signal.SIGKILL)
        finish(proc)
        assert group_gone(proc.pid)
    else:
        finish(proc)
    assert cli("compare", spec_file, "--out", out, *args, "--resume") == 0
    assert cli("compare", spec_file, "--out", tmp_path / "whole", *args) == 0
    for name in ("results.csv", "compare.csv"):
        assert (out / name).read_bytes() == (tmp_path / "whole" / name).read_bytes()


def test_sweep_resume_of_a_directory_that_is_no_sweep_is_refused(tmp_path, cli, capsys):
    spec_file = toy.write_specs(tmp_path, trials=2)
    assert cli("sweep", spec_file, "--out", tmp_path / "none", "--resume", "--quiet") == 2
    assert "is not a sweep directory (no sweep.json)" in capsys.readouterr().err


# --- failing observers and half-made directories ----------------------------------------------


class Exploding:
    """An observer plugin whose trial-end hook raises at trial 3 (until it is fixed)."""

    fixed = False

    @staticmethod
    @hookimpl
    def ethogram_trial_end(run, trial, metrics):
        if trial == 3 and not Exploding.fixed:
            raise RuntimeError("disk on fire")


def test_an_observer_hook_that_raises_is_one_line_and_the_trials_are_kept(tmp_path, monkeypatch,
                                                                          capsys):
    def factory():
        pm = FACTORY()
        pm.add_plugin(Exploding, "exploding", distribution="ethogram-exploding")
        return pm

    monkeypatch.setattr(commands, "PM_FACTORY", factory)
    spec_file = toy.write_specs(tmp_path, trials=6)
    out = tmp_path / "r"
    assert main(["run", str(spec_file), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith("error: plugin 'exploding' raised in hook ethogram_trial_end: "
                          "RuntimeError: disk on fire; the 4 trials finished in this session "
                          "are kept; resume with --resume"), err
    assert lines(out) == 4
    monkeypatch.setattr(Exploding, "fixed", True)
    assert main(["run", str(spec_file), "--out", str(out), "--resume", "--quiet"]) == 0
    assert main(["run", str(spec_file), "--out", str(tmp_path / "whole"), "--quiet"]) == 0
    assert run_files(out) == run_files(tmp_path / "whole")
    assert lines(out) == 12


def test_a_command_failing_before_its_first_trial_leaves_nothing_behind(tmp_path, cli, capsys):
    spec_file = toy.write_specs(tmp_path, trials=2)
    out = tmp_path / "r"
    bad = spec_file.read_text().replace("goal = 3.0", "goal = 9.0")  # the scene refuses it
    spec_file.write_text(bad)
    assert cli("run", spec_file, "--out", out, "--quiet") == 2
    assert "scene 'toy_line' rejected its parameters: goal must be in (0, length]" in \
        capsys.readouterr().err
    assert not out.exists()
    spec_file.write_text(bad.replace("goal = 9.0", "goal = 3.0"))
    assert cli("run", spec_file, "--out", out, "--quiet") == 0  # the fixed spec, same --out
    assert lines(out) == 4
