"""Bad input of every kind ends in one ``error:`` line and exit status 2, and leaves nothing.

One parametrised table per input kind: experiment specs, robot specs, the command line, and
run directories crafted or damaged after the fact (arenas are in the repository-level
``tests/test_bad_inputs_installed.py``, which needs the installed world plugins). Each case
edits the toy experiment of :mod:`test_runner_toy` (a two-robot line scene) one way, runs the
real CLI in this process and checks: exit 2, exactly one line on stderr, starting ``error:``,
containing the expected words, no traceback — and, for commands that would write a run, no
run directory left behind to block the fixed command.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import pytest

from ethogram import hookimpl
from ethogram.cli import main
from ethogram.runner import commands, rundir
from ethogram.runner.lock import DirectoryLock
from ethogram.runner.sweep import PluginFile

from .conftest import TOY_FILE, load_toy

toy = load_toy()
FACTORY = PluginFile((str(TOY_FILE),), load_entrypoints=False)


@pytest.fixture
def cli(monkeypatch, capsys):
    """Run the CLI; returns (status, stderr)."""
    monkeypatch.setattr(commands, "PM_FACTORY", FACTORY)

    def run(*argv):
        status = main([str(a) for a in argv])
        return status, capsys.readouterr().err

    return run


def one_error_line(status: int, err: str, expected: str) -> None:
    assert status == 2, err
    assert err.count("\n") == 1 and err.startswith("error: "), err
    assert "Traceback" not in err
    assert expected in err, err


def replace(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new)


# --- experiment specs -------------------------------------------------------------------------

NESTED = "deep = " + "[" * 40 + "1" + "]" * 40 + "\n"

EXPERIMENT_CASES = {
    "nan in a scene parameter": (("length = 4.0", "length = nan"),
                                 "scene.length: nan is not a finite number"),
    "inf in a scene parameter": (("goal = 3.0", "goal = inf"),
                                 "scene.goal: inf is not a finite number"),
    "-inf in a scene parameter": (("goal = 3.0", "goal = -inf"),
                                  "scene.goal: -inf is not a finite number"),
    "duplicate seeds": (("seeds = [0, 1]", "seeds = [0, 1, 0]"),
                        "experiment.seeds: seed 0 is given twice"),
    "huge seed range": (("seeds = [0, 1]", 'seeds = "0:1000000000000"'),
                        "more than the 100000 an experiment may have"),
    "name escaping runs/": (('name = "toy"', 'name = "../../x"'),
                            "experiment.name: '../../x' is not a plain name"),
    "absolute name": (('name = "toy"', 'name = "/tmp/x"'),
                      "experiment.name: '/tmp/x' is not a plain name"),
    "zero trials": (("trials = 4", "trials = 0"), "experiment.trials: expected a positive"),
    "negative max_cycles": (("max_cycles = 60", "max_cycles = -5"),
                            "experiment.max_cycles: expected a positive integer"),
    "huge robot count": (("count = 2", "count = 100000000"),
                         "robots.walker.count: 100000000 robots, more than the 10000"),
    "negative robot count": (("count = 2", "count = -1"),
                             "robots.walker.count: expected a non-negative integer"),
    "deeply nested TOML": (("[scene]", NESTED + "[scene]"),
                           "nested more than 32 tables or arrays deep"),
    "malformed TOML": (("[scene]", "[scene"), "malformed TOML"),
    "unknown scene": (('type = "toy_line"', 'type = "toy_lin"'),
                      "did you mean 'toy_line'?"),
    "scene value the scene rejects": (("goal = 3.0", "goal = 9.0"),
                                      "goal must be in (0, length]"),
}


@pytest.mark.parametrize("case", sorted(EXPERIMENT_CASES))
def test_bad_experiment_spec(tmp_path, cli, case):
    (old, new), expected = EXPERIMENT_CASES[case]
    spec_file = toy.write_specs(tmp_path, trials=4)
    spec_file.write_text(replace(spec_file.read_text(), old, new))
    out = tmp_path / "out"
    one_error_line(*cli("run", spec_file, "--out", out, "--quiet"), expected)
    assert not out.exists(), "a half-made run directory was left behind"
    status, err = cli("validate", spec_file)
    one_error_line(status, err, expected)  # what run refuses, validate refuses


# --- robot specs ------------------------------------------------------------------------------

ROBOT_CASES = {
    "nan control period": (("control_period = 0.1", "control_period = nan"),
                           "robot.control_period: expected a positive number of seconds"),
    "infinite control period": (("control_period = 0.1", "control_period = inf"),
                                "robot.control_period: expected a positive number"),
    "zero control period": (("control_period = 0.1", "control_period = 0"),
                            "robot.control_period: expected a positive number"),
    "zero duration": (('type = "toy_dash"', 'type = "toy_dash"\nduration = 0'),
                      "behaviors.dash.duration: a span of time must be positive, got 0"),
    "negative duration": (('type = "toy_wait"', 'type = "toy_wait"\nduration = -1.5'),
                          "behaviors.wait.duration: a span of time must be positive"),
    "nan behavior parameter": (('type = "toy_forward"', 'type = "toy_forward"\nspeed = nan'),
                               "behaviors.forward.speed: nan is not a finite number"),
    "inf in a list": (('options = ["observe", "dash", "wait"]',
                       'options = ["observe", "dash", "wait"]\nweights = [1.0, inf]'),
                      "inf] is not a finite number"),
    "unknown behavior": (('type = "toy_back"', 'type = "toy_bak"'), "did you mean 'toy_back'?"),
    "deeply nested robot TOML": (("[arbiter]", NESTED + "[arbiter]"), "nested more than 32"),
}


@pytest.mark.parametrize("case", sorted(ROBOT_CASES))
def test_bad_robot_spec(tmp_path, cli, case):
    (old, new), expected = ROBOT_CASES[case]
    spec_file = toy.write_specs(tmp_path, trials=4)
    robot = tmp_path / "walker.toml"
    robot.write_text(replace(robot.read_text(), old, new))
    out = tmp_path / "out"
    one_error_line(*cli("run", spec_file, "--out", out, "--quiet"), expected)
    assert not out.exists()
    one_error_line(*cli("validate", robot), expected)


# --- the command line -------------------------------------------------------------------------


def _file_out(tmp_path: Path) -> list:
    (tmp_path / "a-file").write_text("not a directory")
    return ["--out", tmp_path / "a-file"]


def _under_a_file(tmp_path: Path) -> list:
    (tmp_path / "a-file").write_text("not a directory")
    return ["--out", tmp_path / "a-file" / "run"]


CLI_CASES: dict[str, tuple[Callable[[Path], list], str]] = {
    "huge --seeds range": (lambda t: ["--seeds", "0:1000000000000"],
                           "--seeds '0:1000000000000': 1000000000000 seeds, more than the"),
    "duplicate --seeds": (lambda t: ["--seeds", "0,0"], "seeds are distinct"),
    "duplicate seeds via --set": (lambda t: ["--set", "experiment.seeds=[3, 3]"],
                                  "seed 3 is given twice"),
    "nan via --set": (lambda t: ["--set", "scene.length=nan"],
                      "scene.length: nan is not a finite number"),
    "zero duration via --set": (lambda t: ["--set", "behaviors.dash.duration=0.0"],
                                "duration: a span of time must be positive"),
    "escaping name via --set": (lambda t: ["--set", 'experiment.name="../x"'],
                                "is not a plain name"),
    "--out is a file": (_file_out, "is a file, not a directory"),
    "--out under a file": (_under_a_file, "cannot write there"),
    "--trials 0": (lambda t: ["--trials", "0"], "--trials: expected a positive integer"),
}


@pytest.mark.parametrize("case", sorted(CLI_CASES))
def test_bad_command_line(tmp_path, cli, case):
    extra, expected = CLI_CASES[case]
    spec_file = toy.write_specs(tmp_path, trials=2)
    argv = extra(tmp_path)
    if "--out" not in argv:
        argv += ["--out", tmp_path / "out"]
    one_error_line(*cli("run", spec_file, *argv, "--quiet"), expected)
    assert not (tmp_path / "out").exists()


def test_sweep_refuses_what_run_refuses(tmp_path, cli):
    spec_file = toy.write_specs(tmp_path, trials=2)
    one_error_line(*cli("sweep", spec_file, "--set", "scene.length=4.0,nan", "--out",
                        tmp_path / "s", "--quiet"), "scene.length: nan is not a finite number")
    assert not (tmp_path / "s").exists()


# --- run directories, crafted or damaged ------------------------------------------------------


@pytest.fixture
def finished(tmp_path, cli):
    """A finished 2-seed x 3-trial run, with trial 1 recorded; (spec file, run dir)."""
    spec_file = toy.write_specs(tmp_path, trials=3, extra="[record]\nsnapshots = [1]\n")
    out = tmp_path / "run"
    assert cli("run", spec_file, "--out", out, "--quiet")[0] == 0
    return spec_file, out


@pytest.fixture
def interrupted(tmp_path, cli):
    """A run stopped after trial 1 of seed 0 (as a kill would leave it); (spec, run dir)."""
    spec_file = toy.write_specs(tmp_path, trials=3)
    out = tmp_path / "run"
    assert cli("run", spec_file, "--out", out, "--quiet", "--trials", "3")[0] == 0
    return spec_file, out


def _set_json(path: Path, edit: Callable[[dict], object]) -> None:
    """Edit a JSON file in place (``edit`` mutates the object)."""
    data = json.loads(path.read_text())
    edit(data)
    path.write_text(json.dumps(data))


def _edit_lines(path: Path, edit: Callable[[list[dict]], object]) -> None:
    """Edit a JSON-lines file in place (``edit`` mutates the list of objects)."""
    lines = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    edit(lines)
    path.write_text("".join(json.dumps(line) + "\n" for line in lines))


SNAPSHOT = Path("snapshots") / "seed-0" / "trial-1.jsonl"


def _snapshot(edit: Callable[[list[dict]], object]) -> Callable[[Path], None]:
    """Damage the recorded trial's snapshot file: ``edit`` gets its lines (header first)."""
    return lambda d: _edit_lines(d / SNAPSHOT, edit)


def _metadata(edit: Callable[[dict], object]) -> Callable[[Path], None]:
    return lambda d: _set_json(d / rundir.METADATA, edit)


DAMAGED_SNAPSHOT = "trial-1.jsonl: damaged or not written by this version"
DAMAGED_METADATA = "metadata.json: damaged or not written by this version of ethogram"

RUN_DIR_CASES: dict[str, tuple[str, Callable[[Path], None], str]] = {
    "view: metadata seeds not a list": (
        "view", _metadata(lambda m: m.update(seeds=5)),
        f"{DAMAGED_METADATA} ('seeds' must be a list of non-negative integer seeds, got 5)"),
    "view: metadata control period a string": (
        "view", _metadata(lambda m: m["resolved"]["robots"]["walker"].update(
            control_period="x")), f"{DAMAGED_METADATA} ('resolved' must be a table"),
    "view: metadata schedule not a list": (
        "view", _metadata(lambda m: m.update(schedule=5)),
        f"{DAMAGED_METADATA} ('schedule' must be a list of changes"),
    "plot: metadata robots not a table": (
        "plot", _metadata(lambda m: m.update(robots=[1])),
        f"{DAMAGED_METADATA} ('robots' must be a table of robot groups"),
    "plot: metadata spec scene not a table": (
        "plot", _metadata(lambda m: m["spec"].update(scene="x")),
        f"{DAMAGED_METADATA} ('spec' must be a table whose experiment, scene and record"),
    "view: metrics.jsonl with a trial twice": (
        "view", lambda d: (d / rundir.METRICS).write_text(
            (d / rundir.METRICS).read_text() + (d / rundir.METRICS).read_text().splitlines()[0]
            + "\n"), "metrics.jsonl:7: trial 0 of seed 0 is listed twice"),
    "view: snapshot cycles out of order": (
        "view", _snapshot(lambda ls: ls[3].update(cycle=1)),
        "trial-1.jsonl:4: cycle 1 does not follow cycle 1 (snapshots are 1 cycle(s) apart)"),
    "view: snapshot cycle far beyond the run": (
        "view", _snapshot(lambda ls: ls[-1].update(cycle=10 ** 12)),
        "cycle 1000000000000 does not follow"),
    "view: snapshot cycle not a number": (
        "view", _snapshot(lambda ls: ls[2].update(cycle="x")), "cycle 'x' does not follow"),
    "view: snapshot header without its seed": (
        "view", _snapshot(lambda ls: ls[0].pop("seed")), DAMAGED_SNAPSHOT),
    "view: snapshot header decisions not a list": (
        "view", _snapshot(lambda ls: ls[0].update(decisions=5)),
        "trial-1.jsonl:1: the header's 'decisions' must be list, got 5"),
    "view: snapshot scene parameters not a table": (
        "view", _snapshot(lambda ls: ls[0].update(kwargs=[1])),
        "trial-1.jsonl:1: the header's 'kwargs' must be dict"),
    "view: snapshot pose of one number": (
        "view", _snapshot(lambda ls: ls[2]["snapshot"].update(robots={"walker_0": [1]})),
        DAMAGED_SNAPSHOT),
    "view: snapshot trace not a table": (
        "view", _snapshot(lambda ls: ls[2].update(trace=[1])), DAMAGED_SNAPSHOT),
    "view: snapshot file not JSON": (
        "view", lambda d: (d / SNAPSHOT).write_text("zz\n"), "trial-1.jsonl:1: not a JSON line"),
    "view: event log entry without its agent": (
        "view", lambda d: _edit_lines(d / rundir.EVENTS, lambda ls: ls.append(
            {"seed": 0, "trial": 1, "cycle": 3, "event": "bump"})),
        "events.jsonl:"),
    "metadata.json not JSON": (
        "plot", lambda d: (d / rundir.METADATA).write_text("{oops"),
        "metadata.json: cannot be read: not valid JSON"),
    "metadata.json a list": (
        "plot", lambda d: (d / rundir.METADATA).write_text("[1, 2]"),
        "metadata.json: expected a JSON object, got list"),
    "metrics.jsonl with a garbage line": (
        "plot", lambda d: (d / rundir.METRICS).write_text("{\"seed\": 0, \"trial\": 0}\nxx\n"),
        "metrics.jsonl:2: not a JSON line"),
    "metrics.jsonl line not an object": (
        "plot", lambda d: (d / rundir.METRICS).write_text("[1, 2, 3]\n"),
        "metrics.jsonl:1: expected a JSON object"),
    "metrics.jsonl trial not a number": (
        "plot", lambda d: (d / rundir.METRICS).write_text("{\"seed\": 0, \"trial\": \"x\"}\n"),
        "metrics.jsonl:1: 'seed' and 'trial' must be non-negative integers"),
    "metrics.jsonl with a trial twice": (
        "plot", lambda d: (d / rundir.METRICS).write_text(
            (d / rundir.METRICS).read_text() + (d / rundir.METRICS).read_text().splitlines()[0]
            + "\n"),
        "metrics.jsonl:7: trial 0 of seed 0 is listed twice (two processes wrote this run?)"),
    "replay: metadata without seeds": (
        "replay", lambda d: _set_json(d / rundir.METADATA, lambda m: m.pop("seeds")),
        "metadata.json: damaged or not written by this version"),
    "replay: snapshot file garbage": (
        "replay", lambda d: (d / "snapshots" / "seed-0" / "trial-1.jsonl").write_text("zz\n"),
        "trial-1.jsonl: damaged or not written by this version"),
    "resume.json claiming more trials than exist": (
        "resume", lambda d: _set_json(d / rundir.RESUME,
                                      lambda p: p.update(seed_index=0, next_trial=99)),
        "resume.json: it claims 99 of 6 trials done"),
    "resume.json past the last seed": (
        "resume", lambda d: _set_json(d / rundir.RESUME, lambda p: p.update(seed_index=7)),
        "resume.json: it claims 21 of 6 trials done"),
    "resume.json not JSON": (
        "resume", lambda d: (d / rundir.RESUME).write_text("\x00\x01"),
        "resume.json: cannot be read: not valid JSON"),
    "resume.json lengths not numbers": (
        "resume", lambda d: _set_json(d / rundir.RESUME,
                                      lambda p: p.update(lengths={"metrics.jsonl": "x"})),
        "resume.json: 'lengths' must be a table of non-negative file lengths"),
    "resume.json longer than the files": (
        "resume", lambda d: _set_json(d / rundir.RESUME,
                                      lambda p: p.update(lengths={"metrics.jsonl": 10 ** 9})),
        "metrics.jsonl: shorter than the resume point expects"),
    "metrics.jsonl removed": (
        "resume", lambda d: (d / rundir.METRICS).unlink(),
        "metrics.jsonl: missing, but the resume point expects"),
    "metadata.json of another spec": (
        "resume", lambda d: _set_json(d / rundir.METADATA, lambda m: m.update(trials=99)),
        "was made with a different 'trials' than this command gives"),
}


@pytest.mark.parametrize("case", sorted(RUN_DIR_CASES))
def test_bad_run_directory(tmp_path, cli, finished, case):
    command, damage, expected = RUN_DIR_CASES[case]
    spec_file, out = finished
    if command == "resume":
        # a resume point in the middle of seed 0, as a killed run leaves it
        assert cli("run", spec_file, "--out", tmp_path / "mid", "--quiet", "--seeds", "0,1")[0] \
            == 0
        out = tmp_path / "mid"
        point = json.loads((out / rundir.RESUME).read_text())
        assert point["seed_index"] == 2
    damage(out)
    if command == "plot":
        result = cli("plot", out)
    elif command == "view":
        result = cli("view", out, "--out", tmp_path / "page.html")
        assert not (tmp_path / "page.html").exists()
    elif command == "replay":
        result = cli("replay", out, "--trial", "1", "--out", tmp_path / "f.png")
    else:
        result = cli("run", spec_file, "--out", out, "--resume", "--quiet")
    one_error_line(*result, expected)
    with DirectoryLock(out):  # a refused command released its lock
        pass


def test_resume_state_that_does_not_fit_the_robots_is_one_line(tmp_path, cli):
    spec_file = toy.write_specs(tmp_path, trials=3)
    out = tmp_path / "run"
    assert cli("run", spec_file, "--out", out, "--quiet")[0] == 0
    point = json.loads((out / rundir.RESUME).read_text())
    checkpoint = json.loads((out / "checkpoints" / "seed-1-trial-2.json").read_text())
    robots = {a: {"group": "nobody", "built_at": 0, "state": s, "rng": {}}
              for a, s in checkpoint["learners"].items()}
    point.update(seed_index=1, next_trial=1, robots=robots)
    (out / rundir.RESUME).write_text(json.dumps(point))
    one_error_line(*cli("run", spec_file, "--out", out, "--resume", "--quiet"),
                   "--resume: cannot restore walker_0 from")


def test_sweep_resume_with_a_damaged_cell_names_the_file(tmp_path, cli):
    spec_file = toy.write_specs(tmp_path, trials=2)
    out = tmp_path / "s"
    argv = ["sweep", spec_file, "--set", "scene.goal=1.0,3.0", "--out", out, "--jobs", "1",
            "--quiet"]
    assert cli(*argv)[0] == 0
    cell = out / "001-scene.goal=3.0" / "seed-0"
    (cell / rundir.RESUME).write_text("{")
    one_error_line(*cli(*argv, "--resume"), f"{cell / rundir.RESUME}: cannot be read")
    (out / "sweep.json").write_text("[]")
    one_error_line(*cli("plot", out), "sweep.json: expected a JSON object")


class Stumbling:
    """A plugin whose figure and panel hooks trip over what they read (as over a damaged
    checkpoint)."""

    @staticmethod
    @hookimpl
    def ethogram_figures(run_dir, out_dir, metadata):
        return {}["checkpoint"]

    @staticmethod
    @hookimpl
    def ethogram_view_panels(run_dir, metadata):
        return [1][3]


@pytest.mark.parametrize(("command", "hook", "error"), [
    ("plot", "ethogram_figures", "KeyError: 'checkpoint'"),
    ("view", "ethogram_view_panels", "IndexError: list index out of range"),
])
def test_a_plugin_tripping_over_a_run_directory_is_one_line_naming_it(tmp_path, monkeypatch,
                                                                     capsys, finished, command,
                                                                     hook, error):
    def factory():
        pm = FACTORY()
        pm.add_plugin(Stumbling, "stumbling", distribution="ethogram-stumbling")
        return pm

    monkeypatch.setattr(commands, "PM_FACTORY", factory)
    _spec, out = finished
    status = main([command, str(out)])
    one_error_line(status, capsys.readouterr().err,
                   f"plugin 'stumbling' failed in hook {hook} reading {out} ({error}); the run "
                   f"directory may be damaged, or the plugin has a bug (leave it out with "
                   f"ETHOGRAM_BLOCK_PLUGINS=stumbling)")


@pytest.mark.parametrize(("command", "extra", "name"), [
    ("plot", [], "figures"),
    ("replay", ["--trial", "1"], "trial.gif"),
    ("view", [], "page.html"),
])
def test_an_out_that_cannot_be_written_is_one_line(tmp_path, cli, finished, command, extra, name):
    _spec, out = finished
    (tmp_path / "a-file").write_text("not a directory")
    target = tmp_path / "a-file" / name
    one_error_line(*cli(command, out, *extra, "--out", target),
                   f"--out {target}: cannot write there (a file is in the way)")
