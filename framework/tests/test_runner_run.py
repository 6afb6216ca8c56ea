"""``ethogram run``: the run directory, seeding, determinism, schedules, hooks, resumption."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from ethogram import hookimpl
from ethogram.cli import main
from ethogram.errors import SpecError, UserError
from ethogram.runner import commands, rundir, run_experiment, trial_seed
from ethogram.runner.sweep import PluginFile
from ethogram.spec import ExperimentSpec

from .conftest import TOY_FILE, load_toy

toy = load_toy()
RESULT_FILES = (rundir.METADATA, rundir.METRICS, rundir.EVENTS, rundir.RESUME)


@pytest.fixture
def pm(ethogram_pm):
    ethogram_pm.add_plugin(toy.PLUGIN, "toy", distribution="toy-tests", version="1.0")
    return ethogram_pm


@pytest.fixture
def cli(monkeypatch):
    """Run the real CLI in this process, with the toy plugin; returns (status, out, err)."""
    monkeypatch.setattr(commands, "PM_FACTORY",
                        PluginFile((str(TOY_FILE),), load_entrypoints=False))

    def run(*argv, capsys=None):
        return main([str(a) for a in argv])

    return run


def load(path, pm):
    return ExperimentSpec.from_toml(path, pm)


def result_files(run_dir: Path) -> dict[str, bytes]:
    files = {name: (run_dir / name).read_bytes() for name in RESULT_FILES}
    for sub in ("checkpoints", "snapshots"):
        for path in sorted((run_dir / sub).rglob("*.json*")):
            files[str(path.relative_to(run_dir))] = path.read_bytes()
    return files


def test_run_writes_metadata_metrics_events_and_checkpoints(tmp_path, pm):
    spec_file = toy.write_specs(tmp_path, trials=4, extra="[record]\ncheckpoint_every = 2\n")
    result = run_experiment(load(spec_file, pm), pm, tmp_path / "run")
    run = tmp_path / "run"
    assert result.status == "completed" and result.completed == 8
    meta = json.loads((run / rundir.METADATA).read_text())
    assert meta["seeds"] == [0, 1] and meta["trials"] == 4
    toy_info = next(p for p in meta["plugins"] if p["name"] == "toy")
    assert toy_info["version"] == "1.0" and "toy_line" in toy_info["components"]["scene"]
    assert meta["resolved"]["scene"] == {"type": "toy_line", "length": 4.0, "goal": 3.0,
                                         "max_cycles": 60}
    assert meta["resolved"]["robots"]["walker"]["behaviors"]["forward"]["jitter"] == 0.3
    rows = list(rundir.read_jsonl(run / rundir.METRICS))
    assert [(r["seed"], r["trial"]) for r in rows] == [(s, t) for s in (0, 1) for t in range(4)]
    for r in rows:
        assert r["cycles"] == 60 and r["robots"] == 2  # truncated by the scene (max_cycles)
        assert r["trial_seed"] == trial_seed(r["seed"], r["trial"])
        assert r["reward"] == r["events.delivered"] == r["reward.walker"]
    events = list(rundir.read_jsonl(run / rundir.EVENTS))
    delivered = sum(1 for e in events if e.get("event") == "delivered")
    assert delivered == sum(r["events.delivered"] for r in rows) > 0
    choices = [e for e in events if "learner" in e]
    assert choices and {e["option"] for e in choices} <= {"observe", "dash", "wait"}
    assert sorted(p.name for p in (run / "checkpoints").iterdir()) == [
        "seed-0-trial-1.json", "seed-0-trial-3.json", "seed-1-trial-1.json", "seed-1-trial-3.json"]
    checkpoint = json.loads((run / "checkpoints" / "seed-0-trial-3.json").read_text())
    counts = checkpoint["learners"]["walker_0"]["pick"]["counts"]
    assert sum(counts.values()) == sum(1 for e in choices if e["seed"] == 0
                                       and e["agent"] == "walker_0")
    assert len(list(rundir.read_jsonl(run / rundir.TIMING))) == 8


def test_trial_seeds_follow_the_documented_seed_sequence():
    expected = np.random.SeedSequence(7, spawn_key=(0, 3)).generate_state(1, np.uint32)[0]
    assert trial_seed(7, 3) == int(expected)
    assert len({trial_seed(s, t) for s in range(5) for t in range(20)}) == 100
    with pytest.raises(UserError, match="non-negative"):
        trial_seed(-1, 0)


def test_single_agent_gymnasium_scene_runs_as_group_0(tmp_path, pm):
    toy.write_specs(tmp_path)
    run = tmp_path / "run"
    run_experiment(load(tmp_path / "corridor.toml", pm), pm, run)
    rows = list(rundir.read_jsonl(run / rundir.METRICS))
    assert len(rows) == 4 and all(r["events.goal"] == 1 for r in rows)
    # terminated at the goal: reward 1 - 0.01 per earlier step
    for r in rows:
        assert r["cycles"] < 80
        assert r["reward"] == pytest.approx(1.0 - 0.01 * (r["cycles"] - 1))


def test_single_agent_scene_refuses_several_robots(tmp_path, pm):
    toy.write_specs(tmp_path)
    path = tmp_path / "corridor.toml"
    path.write_text(path.read_text().replace("count = 1", "count = 2"))
    with pytest.raises(SpecError, match="single-robot Gymnasium env.*2 robots"):
        run_experiment(load(path, pm), pm, tmp_path / "run")


def test_same_seed_same_files_other_seed_other_results(tmp_path, pm):
    spec_file = toy.write_specs(tmp_path, trials=3, extra="[record]\nsnapshots = [1]\n")
    spec = load(spec_file, pm)
    run_experiment(spec, pm, tmp_path / "a")
    run_experiment(spec, pm, tmp_path / "b")
    assert result_files(tmp_path / "a") == result_files(tmp_path / "b")
    run_experiment(spec, pm, tmp_path / "c", seeds=[5, 6])
    assert (tmp_path / "c" / rundir.METRICS).read_bytes() != \
        (tmp_path / "a" / rundir.METRICS).read_bytes()


def test_run_hooks_see_every_trial(tmp_path, pm):
    calls = []

    class Observer:
        @hookimpl
        def ethogram_run_start(self, run):
            calls.append(("start", run["name"]))

        @hookimpl
        def ethogram_trial_start(self, run, trial, seed):
            calls.append(("trial", trial, seed))

        @hookimpl
        def ethogram_trial_end(self, run, trial, metrics):
            calls.append(("end", trial, metrics["cycles"]))

        @hookimpl
        def ethogram_run_end(self, run, summary):
            calls.append(("done", summary["status"], summary["completed"]))

    pm.add_plugin(Observer(), "observer")
    run_experiment(load(toy.write_specs(tmp_path, trials=2), pm), pm, tmp_path / "r", seeds=[4])
    assert calls == [("start", "toy"), ("trial", 0, trial_seed(4, 0)), ("end", 0, 60),
                     ("trial", 1, trial_seed(4, 1)), ("end", 1, 60), ("done", "completed", 2)]


SCHEDULE = """
[[schedule]]
trial = 3
robots.walker = { count = 1 }
note = "one walker leaves"

[[schedule]]
trial = 1
scene = { goal = 1.0 }

[[schedule]]
trial = 4
robots.helper = { spec = "walker.toml", count = 2 }
"""


def test_schedule_changes_scene_and_robots_mid_run(tmp_path, pm):
    spec_file = toy.write_specs(tmp_path, trials=6, extra=SCHEDULE)
    run = tmp_path / "run"
    run_experiment(load(spec_file, pm), pm, run, seeds=[0])
    rows = list(rundir.read_jsonl(run / rundir.METRICS))
    assert [r["robots"] for r in rows] == [2, 2, 2, 1, 3, 3]
    assert "reward.helper" in rows[4] and "reward.helper" not in rows[3]
    # a nearer goal (trial 1 on) means more deliveries per robot than at goal 3.0
    assert rows[1]["events.delivered"] > rows[0]["events.delivered"]
    logged = [e["schedule"] for e in rundir.read_jsonl(run / rundir.EVENTS) if "schedule" in e]
    assert [c["trial"] for c in logged] == [1, 3, 4]
    assert logged[1]["note"] == "one walker leaves"
    meta = json.loads((run / rundir.METADATA).read_text())
    assert [c["trial"] for c in meta["schedule"]] == [1, 3, 4]


@pytest.mark.parametrize(("entry", "message"), [
    ("trial = 9", r"schedule\[0\]\.trial: trial 9 is outside the run \(trials 0\.\.5\)"),
    ("trial = 2\nscnee = { goal = 1.0 }",
     r"schedule\[0\]\.scnee: unknown key; did you mean 'scene'"),
    ("trial = 2\nscene = { gaol = 1.0 }",
     r"schedule\[0\]\.scene\.gaol: unknown parameter of scene 'toy_line'; did you mean 'goal'"),
    ("trial = 2\nscene = { type = \"toy_corridor\" }", "cannot change the scene type"),
    ("trial = 2\nrobots.walkr = { count = 1 }",
     r"no robot group 'walkr'; did you mean 'walker'\?.*a new group needs spec"),
    ("trial = 2\nrobots.walker = { count = -1 }", "expected a non-negative integer"),
    ("trial = \"two\"", "expected a trial number"),
])
def test_bad_schedules_are_reported_at_their_key(tmp_path, pm, entry, message):
    spec_file = toy.write_specs(tmp_path, trials=6, extra=f"[[schedule]]\n{entry}\n")
    with pytest.raises(SpecError, match=message):
        run_experiment(load(spec_file, pm), pm, tmp_path / "run")


def test_two_schedule_entries_for_one_trial_are_refused(tmp_path, pm):
    extra = "[[schedule]]\ntrial = 2\n[[schedule]]\ntrial = 2\n"
    with pytest.raises(SpecError, match="trial 2 already has a schedule entry"):
        run_experiment(load(toy.write_specs(tmp_path, extra=extra), pm), pm, tmp_path / "r")


@pytest.mark.parametrize(("record", "message"), [
    ("snapshot = [1]", "record.snapshot: unknown key; did you mean 'snapshots'"),
    ("snapshots = [99]", "outside the run"),
    ("snapshots = \"some\"", "cannot read 'some'"),
    ("checkpoint_every = 0", "expected a positive integer"),
])
def test_bad_record_tables_are_reported(tmp_path, pm, record, message):
    spec_file = toy.write_specs(tmp_path, extra=f"[record]\n{record}\n")
    with pytest.raises(SpecError, match=message):
        run_experiment(load(spec_file, pm), pm, tmp_path / "run")


def test_state_round_trips_exactly_through_plain_json():
    state = {"q": np.arange(6, dtype=np.float32).reshape(2, 3) / 3, "n": np.int64(4),
             "t": (1, 2), "i": np.array([1, 2], dtype=np.int16)}
    back = rundir.from_plain(json.loads(rundir.dumps(state)))
    assert back["q"].dtype == np.float32 and np.array_equal(back["q"], state["q"])
    assert back["i"].dtype == np.int16 and back["n"] == 4 and back["t"] == [1, 2]


# --- resuming ---------------------------------------------------------------------------------


class Interrupt(Exception):
    pass


def test_resume_after_an_interruption_gives_the_uninterrupted_files(tmp_path, pm):
    spec_file = toy.write_specs(tmp_path, trials=5, extra=SCHEDULE + "[record]\nsnapshots = [4]\n")
    spec = load(spec_file, pm)
    run_experiment(spec, pm, tmp_path / "whole")

    def stop_after_7(done, total, sim, wall):
        if done == 7:
            raise Interrupt

    with pytest.raises(Interrupt):
        run_experiment(spec, pm, tmp_path / "cut", progress=stop_after_7)
    assert len(list(rundir.read_jsonl(tmp_path / "cut" / rundir.METRICS))) == 7
    # a crash between the metrics append and the resume point leaves a half-written line
    with open(tmp_path / "cut" / rundir.METRICS, "a") as f:
        f.write('{"seed": 1, "trial": 2, "cyc')
    result = run_experiment(spec, pm, tmp_path / "cut", resume=True)
    assert result.completed == 10
    assert result_files(tmp_path / "cut") == result_files(tmp_path / "whole")


def test_resume_refuses_a_different_spec_and_a_missing_run(tmp_path, pm):
    spec_file = toy.write_specs(tmp_path, trials=2)
    run_experiment(load(spec_file, pm), pm, tmp_path / "r")
    with pytest.raises(UserError, match="different 'trials'"):
        run_experiment(load(spec_file, pm), pm, tmp_path / "r", resume=True, trials=3)
    with pytest.raises(UserError, match="not a run directory"):
        run_experiment(load(spec_file, pm), pm, tmp_path / "nothing", resume=True)
    with pytest.raises(UserError, match="exists and is not empty; continue it with --resume"):
        run_experiment(load(spec_file, pm), pm, tmp_path / "r")


KILLED_RUN = """
import sys
from ethogram.runner import commands
from ethogram.runner.sweep import PluginFile
commands.PM_FACTORY = PluginFile((sys.argv[1],), load_entrypoints=False)
from ethogram.cli import main
sys.exit(main(["run", sys.argv[2], "--out", sys.argv[3], "--quiet"]))
"""


def test_a_run_killed_with_sigkill_resumes_losslessly(tmp_path, cli):
    spec_file = toy.write_specs(tmp_path, trials=150, extra="[record]\ncheckpoint_every = 25\n")
    killed = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, "-c", KILLED_RUN, str(TOY_FILE), str(spec_file),
                             str(killed)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    metrics = killed / rundir.METRICS
    deadline = time.monotonic() + 30
    try:
        while time.monotonic() < deadline and proc.poll() is None:
            if metrics.exists() and metrics.read_bytes().count(b"\n") >= 40:
                os.kill(proc.pid, signal.SIGKILL)
                break
            time.sleep(0.002)
    finally:
        if proc.poll() is None and time.monotonic() >= deadline:
            proc.kill()
        _, err = proc.communicate(timeout=30)
    assert proc.returncode == -signal.SIGKILL, err.decode()
    done = metrics.read_bytes().count(b"\n")
    assert 40 <= done < 300
    assert cli("run", spec_file, "--out", killed, "--resume", "--quiet") == 0
    assert cli("run", spec_file, "--out", tmp_path / "whole", "--quiet") == 0
    assert result_files(killed) == result_files(tmp_path / "whole")
    trials = [(r["seed"], r["trial"]) for r in rundir.read_jsonl(killed / rundir.METRICS)]
    assert trials == [(s, t) for s in (0, 1) for t in range(150)]
    assert len(list(rundir.read_jsonl(killed / rundir.TIMING))) == 300


def test_run_cli_prints_a_summary_and_bad_input_is_one_line(tmp_path, cli, capsys):
    spec_file = toy.write_specs(tmp_path, trials=3)
    assert cli("run", spec_file, "--out", tmp_path / "r", "--seeds", "2:4", "--quiet") == 0
    out = capsys.readouterr().out
    assert "6 of 6 trials (2 seeds x 3) completed" in out and "events.delivered" in out
    for argv, message in [
        (("run", spec_file, "--seeds", "4:2"), "--seeds '4:2': write a range"),
        (("run", spec_file, "--trials", "0"), "--trials: expected a positive integer"),
        (("run", spec_file, "--resume"), "--resume needs --out DIR"),
        (("run", tmp_path / "missing.toml"), "no such file"),
        (("run", spec_file, "--set", "learner.explore=1,2"), "use 'ethogram sweep' for a grid"),
    ]:
        assert cli(*argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and message in err, err


def test_progress_bar_shows_trials_speed_factor_and_eta_only_on_a_terminal(capsys, monkeypatch):
    from ethogram.runner.progress import Progress

    with Progress("forage") as quiet:  # stderr is captured here: not a terminal
        quiet(1, 10, 5.0, 0.01)
    assert capsys.readouterr().err == ""
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    monkeypatch.setenv("COLUMNS", "120")
    monkeypatch.setenv("LINES", "40")
    with Progress("forage") as bar:
        bar(1, 10, 5.0, 0.01)
        bar(4, 10, 20.0, 0.04)
    err = capsys.readouterr().err
    assert "forage" in err and "4/10" in err and "sim/wall 500x" in err and "<" in err  # ETA
    with Progress("forage", enabled=False) as off:  # --quiet
        off(4, 10, 20.0, 0.04)
    assert capsys.readouterr().err == ""


# --- seeds side by side (--jobs) ---------------------------------------------------------------


class Calls:
    """An observer plugin recording the hooks' order."""

    def __init__(self):
        self.calls = []

    @hookimpl
    def ethogram_trial_start(self, trial, seed):
        self.calls.append(("start", trial, seed))

    @hookimpl
    def ethogram_trial_end(self, trial, metrics):
        self.calls.append(("end", trial, metrics["seed"]))


@pytest.mark.skipif(sys.platform != "linux", reason="workers are forked on Linux only")
def test_any_number_of_jobs_gives_the_same_run_directory(tmp_path, pm):
    spec_file = toy.write_specs(tmp_path, trials=5, extra=SCHEDULE + (
        "[record]\nsnapshots = [1, 4]\ncheckpoint_every = 2\n"))
    spec = load(spec_file, pm)
    seeds = [0, 1, 2]
    observed = {}
    for jobs in (1, 2, 3):
        calls = Calls()
        pm.register(calls, name=f"calls-{jobs}")
        done = []
        run_experiment(spec, pm, tmp_path / f"jobs-{jobs}", seeds=seeds, jobs=jobs,
                       progress=lambda d, total, sim, wall: done.append(d))
        pm.unregister(calls)
        observed[jobs] = (calls.calls, done)
    whole = result_files(tmp_path / "jobs-1")
    assert len(whole) > 5
    for jobs in (2, 3):
        assert result_files(tmp_path / f"jobs-{jobs}") == whole, jobs
        # the hooks and progress in the serial run's order: seed by seed, trial by trial
        assert observed[jobs] == observed[1]
    assert observed[1][1] == list(range(1, 16))

    def stop_after_5(done, total, sim, wall):
        if done == 5:
            raise Interrupt

    with pytest.raises(Interrupt):  # stopped in seed 1 while seed 2 runs ahead in a worker
        run_experiment(spec, pm, tmp_path / "cut", seeds=seeds, jobs=2, progress=stop_after_5)
    assert len(list(rundir.read_jsonl(tmp_path / "cut" / rundir.METRICS))) == 5
    result = run_experiment(spec, pm, tmp_path / "cut", seeds=seeds, jobs=3, resume=True)
    assert result.completed == 15 and result_files(tmp_path / "cut") == whole


def test_jobs_must_be_a_positive_integer(tmp_path, pm):
    spec_file = toy.write_specs(tmp_path, trials=2)
    with pytest.raises(UserError, match="--jobs: expected a positive integer, got 0"):
        run_experiment(load(spec_file, pm), pm, tmp_path / "r", jobs=0)


@pytest.mark.skipif(sys.platform != "linux", reason="workers are forked on Linux only")
def test_a_worker_that_dies_is_one_error_and_the_committed_trials_stay(tmp_path, pm):
    spec = load(toy.write_specs(tmp_path, trials=3), pm)

    from ethogram.runner.experiment import Runner

    runner = Runner(spec, pm, tmp_path / "r", seeds=[0, 1], jobs=2)
    real = runner._trial

    def trial(env, kwargs, seed, t, active):
        if seed == 1 and t == 1:
            os._exit(3)  # as an out-of-memory kill would end it
        return real(env, kwargs, seed, t, active)

    runner._trial = trial
    with pytest.raises(UserError, match=r"the worker running ethogram-seed-1 ended \(exit code "
                                        r"3\) before its last trial"):
        runner.run()
    rows = [(r["seed"], r["trial"]) for r in rundir.read_jsonl(tmp_path / "r" / rundir.METRICS)]
    # seed 0 whole; seed 1's first trial if it left the dying worker's pipe before the end
    assert rows in ([(0, 0), (0, 1), (0, 2)], [(0, 0), (0, 1), (0, 2), (1, 0)])
    result = run_experiment(spec, pm, tmp_path / "r", seeds=[0, 1], resume=True)
    assert result.completed == 6
