"""Robot and experiment specs: building controllers by name, and errors pinned to file + key."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

from ethogram.cli import main
from ethogram.errors import SpecError
from ethogram.spec import ExperimentSpec, RobotSpec, load_spec, parse_seeds

from . import conftest

GOOD = """
[robot]
name = "tester"
control_period = 0.1

[behaviors.avoid]
threshold = 0.3

[behaviors.rest]

[behaviors.forward]
speed = 0.25

[arbiter]
type = "subsumption"
layers = ["avoid", "rest", "forward"]

[learners.pick]
type = "random_choice"
options = ["observe", "rest"]
when = "maintenance"
"""


def write(tmp_path, text, name="robot.toml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def test_a_good_spec_builds_a_working_controller(pm, tmp_path):
    spec = RobotSpec.from_toml(write(tmp_path, GOOD))
    c = spec.build(pm)
    c.reset(0)
    assert c.act({"near": 1.0}) == (0.25, 0.25)
    assert c.act({"near": 0.1}) == (-0.1, 0.1)
    assert list(c.learners()) == ["pick"]


CASES = [
    # (replace this, by that, expected message after "<file>: ")
    ('speed = 0.25', 'speed = "fast"',
     "behaviors.forward.speed: expected a number, got str 'fast'; write speed = <a number>"),
    ('speed = 0.25', 'sped = 0.25',
     "behaviors.forward.sped: unknown parameter of behavior 'forward'; did you mean 'speed'? "
     "behavior 'forward' takes: speed"),
    ('[behaviors.rest]', '[behaviors.rset]',
     "behaviors.rset.type: unknown behavior 'rset'; did you mean 'rest'? installed behaviors: "
     "avoid, forward, rest, seek, wiggle"),
    ('type = "subsumption"', 'type = "subsumpton"',
     "arbiter.type: unknown arbiter 'subsumpton'; did you mean 'subsumption'? installed "
     "arbiters: hierarchy, subsumption"),
    ('layers = ["avoid", "rest", "forward"]', 'layers = ["avoid", "forward"]',
     "arbiter.layers: behaviors rest are in no layer; add them to the list (highest priority "
     "first)"),
    ('layers = ["avoid", "rest", "forward"]', '',
     "arbiter.layers: missing required parameter of arbiter 'subsumption'; "
     "add layers = <a list of strings>"),
    ('options = ["observe", "rest"]', 'options = ["observe", "nap"]',
     "learners.pick.options: 'nap' is not a behavior of tester (behaviors: avoid, rest, forward)"),
    ('when = "maintenance"', 'when = "sometimes"',
     "learners.pick.when: 'sometimes' is not a decision moment; use one of: maintenance, idle, "
     "cycle"),
    ('control_period = 0.1', 'control_period = -1',
     "robot.control_period: expected a positive number of seconds, got -1; write "
     "control_period = 0.1"),
    ('[robot]', '[robto]',
     "robto: unknown key; did you mean 'robot'? allowed here: robot, body, sensors, behaviors, arbiter, "
     "learners"),
    ('type = "random_choice"', 'type = "random_choise"',
     "learners.pick.type: unknown learner 'random_choise'; did you mean 'random_choice'? "
     "installed learners: random_choice"),
]


@pytest.mark.parametrize("old, new, message", CASES, ids=[c[2].split(":")[0] for c in CASES])
def test_errors_name_file_key_and_fix(pm, tmp_path, old, new, message):
    path = write(tmp_path, GOOD.replace(old, new, 1))
    with pytest.raises(SpecError) as err:
        RobotSpec.from_toml(path).build(pm)
    assert str(err.value) == f"{path}: {message}"


def test_malformed_toml_names_line_and_column(tmp_path):
    path = write(tmp_path, GOOD.replace('name = "tester"', 'name = "tester'))
    with pytest.raises(SpecError) as err:
        RobotSpec.from_toml(path)
    assert str(err.value).startswith(f"{path}: malformed TOML: ")
    assert "line 3" in str(err.value)


def test_missing_behaviors_table(tmp_path):
    path = write(tmp_path, '[arbiter]\ntype = "subsumption"\n')
    with pytest.raises(SpecError, match=r"behaviors: missing table; add a \[behaviors\] table"):
        RobotSpec.from_toml(path)


def test_cli_validate_ok_and_errors(pm, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr("ethogram.plugins.get_plugin_manager", lambda **kw: pm)
    good = write(tmp_path, GOOD)
    assert main(["validate", str(good)]) == 0
    assert "ok (robot 'tester': 3 behaviors, arbiter 'subsumption', 1 learners)" in \
        capsys.readouterr().out
    bad = write(tmp_path, GOOD.replace("speed = 0.25", "speed = []"), "bad.toml")
    assert main(["validate", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err == (f"error: {bad}: behaviors.forward.speed: expected a number, got list []; "
                   "write speed = <a number>\n")


def test_cli_exits_2_with_one_line_and_no_traceback(tmp_path):
    bad = write(tmp_path, "[behaviors.x\n")
    out = subprocess.run([sys.executable, "-m", "ethogram", "validate", str(bad)],
                         capture_output=True, text=True)
    assert out.returncode == 2
    assert out.stderr.count("\n") == 1 and "Traceback" not in out.stderr
    assert out.stderr.startswith(f"error: {bad}: malformed TOML")
    missing = subprocess.run([sys.executable, "-m", "ethogram", "validate", "nowhere.toml"],
                             capture_output=True, text=True)
    assert (missing.returncode, missing.stderr) == (2, "error: nowhere.toml: no such file; "
                                                       "check the path\n")


def _scene(robots=None, arena: str = "x", max_cycles: int = 100):
    return None


class Scenes:
    from ethogram import hookimpl

    @staticmethod
    @hookimpl
    def ethogram_register_scenes(registry):
        registry.add(_scene, name="toy")


EXPERIMENT = """
[experiment]
name = "e"
trials = 3
seeds = "0:4"

[scene]
type = "toy"
arena = "pen"

[robots.bot]
spec = "robot.toml"
count = 2
"""


def test_experiment_spec_resolves_robot_files_relative_to_it(pm, tmp_path):
    pm.add_plugin(Scenes, "scenes")
    write(tmp_path, GOOD)
    spec = load_spec(write(tmp_path, EXPERIMENT, "exp.toml"), pm)
    assert isinstance(spec, ExperimentSpec)
    assert spec.seeds == (0, 1, 2, 3) and spec.trials == 3
    assert spec.robots["bot"].count == 2 and spec.robots["bot"].spec.name == "tester"
    spec.validate(pm)


@pytest.mark.parametrize("old, new, message", [
    ('arena = "pen"', 'arena = 3', "scene.arena: expected a string, got int 3"),
    ('arena = "pen"', 'arean = "pen"', "scene.arean: unknown parameter of scene 'toy'; "
                                       "did you mean 'arena'?"),
    ('type = "toy"', 'type = "tyo"', "scene.type: unknown scene 'tyo'; did you mean 'toy'?"),
    ('spec = "robot.toml"', 'spec = "robto.toml"', "robots.bot.spec: robot spec file "
                                                   "'robto.toml' not found"),
    ('count = 2', 'count = -2', "robots.bot.count: expected a non-negative integer"),
    ('trials = 3', 'trials = 0', "experiment.trials: expected a positive integer"),
    ('seeds = "0:4"', 'seeds = "4:0"', "experiment.seeds: cannot read seeds from '4:0'"),
])
def test_experiment_errors(pm, tmp_path, old, new, message):
    pm.add_plugin(Scenes, "scenes")
    write(tmp_path, GOOD)
    path = write(tmp_path, EXPERIMENT.replace(old, new), "exp.toml")
    with pytest.raises(SpecError) as err:
        load_spec(path, pm).validate(pm)
    assert str(err.value).startswith(f"{path}: {message}")


@pytest.mark.parametrize("value, seeds", [(3, [3]), ([1, 5], [1, 5]), ("2:5", [2, 3, 4])])
def test_seed_forms(value, seeds):
    assert parse_seeds(value) == seeds


def test_conftest_behaviors_are_conformant():
    from ethogram.testing import check_behavior

    for cls in (conftest.Forward, conftest.Seek, conftest.Avoid, conftest.Rest, conftest.Wiggle):
        check_behavior(cls)
