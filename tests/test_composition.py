"""Issue: any installed body, sensor and behavior composes, and nothing fails silently.

Each test pins one rule a third party relies on: start poses never shared across groups, a
learner that derives (or rejects) its configuration from the robot, body keys that either do
something or are errors, sensors attached by name, the control period and the lifecycle
handed to behaviors, spec-relative paths, and `validate` doing every check `run` does.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import ClassVar

import attrs
import numpy as np
import pytest

from ethogram import Behavior, BehaviorKind, Command
from ethogram.controller import Controller, DecisionPoint
from ethogram.errors import SpecError
from ethogram.learners import RandomChoice
from ethogram.spec import ExperimentSpec, RobotSpec, load_toml
from ethogram.subsumption import Subsumption

ROOT = Path(__file__).resolve().parents[1]
FORAGER = ROOT / "plugins" / "foraging" / "ethogram_foraging" / "robots" / "pioneer-forager.toml"
HISTORY = (ROOT / "plugins" / "behavior-history" / "ethogram_behavior_history" / "robots" /
           "pioneer-history.toml")


@pytest.fixture(scope="module")
def pm():
    from ethogram.plugins import get_plugin_manager

    return get_plugin_manager(environ={})


def _robot(tmp_path, text: str, name: str = "robot.toml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


# --- 1. start poses --------------------------------------------------------------------------


def test_two_groups_of_one_body_never_share_a_start_pose():
    from ethogram_foraging import foraging_v0

    env = foraging_v0.parallel_env(robots={"mine": ("pioneer", 2), "pioneer": ("pioneer", 1)})
    env.reset(seed=0)
    poses = [tuple(np.round(p[:2], 3)) for p in env.world.pose_array[:3]]
    assert len(set(poses)) == 3, poses
    for i in range(3):
        for j in range(i + 1, 3):
            assert math.dist(poses[i], poses[j]) > 0.4


def _arena(extra: str):
    from ethogram_world2d import Arena

    text = (ROOT / "arenas" / "ethogram_arenas" / "data" / "pen-corners.toml").read_text()
    import tomllib

    return Arena.from_dict(tomllib.loads(text + extra))


def test_a_pose_named_after_the_agent_is_used_first():
    from ethogram_foraging import foraging_v0

    arena = _arena('\n[[starts]]\nname = "mine_0"\nx = 2.0\ny = 2.0\ntheta = 0.0\n')
    env = foraging_v0.parallel_env(arena=arena, robots={"mine": ("pioneer", 1),
                                                        "pioneer": ("pioneer", 1)})
    env.reset(seed=0)
    assert env.world.pose_array[0][:2].tolist() == [2.0, 2.0]
    assert env.world.pose_array[1][:2].tolist() == pytest.approx([1.3, 0.6])  # pioneer_0


def test_a_start_pose_in_an_obstacle_or_on_a_robot_is_an_error():
    from ethogram_foraging import foraging_v0

    arena = _arena('\n[[obstacles]]\nname = "crate"\nshape = "box"\nx = 1.3\ny = 0.6\n'
                   'w = 0.2\nh = 0.2\n')
    with pytest.raises(ValueError, match="pioneer_0 .* overlaps obstacle 'crate'"):
        foraging_v0.parallel_env(arena=arena, robots={"pioneer": ("pioneer", 1)})


# --- 2. learners derive or reject -------------------------------------------------------------


def test_behavior_history_derives_its_tasks_from_the_behaviors(pm, tmp_path):
    text = HISTORY.read_text().replace(
        'task_behaviors = { searching_block = "S", homing = "H", drop_block = "H" }', "")
    spec = RobotSpec.from_toml(_robot(tmp_path, text))
    learner = spec.build(pm).learners()["history"]
    assert learner._task_of == {"searching_block": "S", "homing": "H", "drop_block": "H"}


@pytest.mark.parametrize(("setting", "message"), [
    ('task_behaviors = { searching_blok = "S" }',
     "learners.history.task_behaviors.searching_blok: not a behavior of this robot; did you "
     "mean 'searching_block'?"),
    ('task_behaviors = { avoidance = "S" }',
     "learners.history.task_behaviors.avoidance: is a maintenance behavior"),
    ('tasks = ["S", "X"]', "learners.history.tasks: 'X' is no task"),
])
def test_behavior_history_rejects_names_the_robot_does_not_have(pm, tmp_path, setting, message):
    text = HISTORY.read_text().replace(
        'task_behaviors = { searching_block = "S", homing = "H", drop_block = "H" }', setting)
    with pytest.raises(SpecError) as err:
        RobotSpec.from_toml(_robot(tmp_path, text)).build(pm)
    assert message in str(err.value)


# --- 3. and 5. body parameters and sensors ---------------------------------------------------


@pytest.mark.parametrize(("body", "message"), [
    ("zzz = 1", "body.zzz: unknown parameter of body 'pioneer'"),
    ("color = [1, 2, 300]", "color: must be three integers 0..255"),
    ('color = "red"', "body.color: expected"),
    ("radius = 0.1", "radius: 0.1 m is smaller than the footprint"),
])
def test_a_body_key_does_something_or_is_an_error(pm, tmp_path, body, message):
    text = FORAGER.read_text().replace('type = "pioneer"', f'type = "pioneer"\n{body}')
    with pytest.raises(SpecError) as err:
        RobotSpec.from_toml(_robot(tmp_path, text)).validate(pm)
    assert message in str(err.value)


def test_body_parameters_and_attached_sensors_reach_the_scene(pm, tmp_path):
    from ethogram.runner.experiment import make_scene, scene_kwargs
    from ethogram.runner.schedule import parse_schedule

    text = FORAGER.read_text().replace('type = "pioneer"', '''type = "pioneer"
color = [10, 200, 30]

[sensors.rear]
type = "sonar"
mounts = [[-0.2, 0.0, 3.14159]]''')
    robot = _robot(tmp_path, text)
    spec = ExperimentSpec.from_dict({
        "experiment": {"name": "x"}, "scene": {"type": "foraging"},
        "robots": {"p": {"spec": str(robot)}}}, pm, file=tmp_path / "exp.toml")
    factory = spec.scene.resolve(pm, "scene")
    kwargs = scene_kwargs(spec, factory, parse_schedule(spec, pm).at(0))
    env = make_scene("foraging", factory, kwargs, pm=pm)
    obs, _ = env.reset(seed=0)
    assert obs["p_0"]["rear"].shape == (1,)
    assert tuple(env._bodies[0].color) == (10, 200, 30)


def test_a_sensor_key_a_body_has_already_is_an_error(pm, tmp_path):
    text = FORAGER.read_text().replace('type = "pioneer"', '''type = "pioneer"

[sensors.sonar]
type = "sonar"''')
    with pytest.raises(SpecError, match=r"sensors\.sonar: body 'pioneer' already has"):
        RobotSpec.from_toml(_robot(tmp_path, text)).validate(pm)


# --- 6. what behaviors are handed ------------------------------------------------------------


@attrs.define
class Logger(Behavior):
    name: ClassVar[str] = "logger"
    symbol: ClassVar[str] = "L"
    kind: ClassVar[BehaviorKind] = BehaviorKind.ALTERNATIVE
    duration: float | None = 0.3
    period: float = 0.1
    log: list = attrs.field(factory=list)

    def gain_control(self, observation):
        self.log.append("gain")

    def lose_control(self):
        self.log.append("lose")

    def activated(self):
        self.log.append("on")

    def deactivated(self):
        self.log.append("off")

    def command(self, observation):
        return Command(0.1, 0.1)


@attrs.define
class Base(Behavior):
    name: ClassVar[str] = "base"
    symbol: ClassVar[str] = "B"
    kind: ClassVar[BehaviorKind] = BehaviorKind.TASK

    def command(self, observation):
        return Command(0.0, 0.0)


def test_a_behavior_is_told_when_it_gains_and_loses_control():
    logger = Logger()
    controller = Controller({"logger": logger, "base": Base()},
                            Subsumption(layers=["logger", "base"]),
                            [DecisionPoint("pick", RandomChoice(), ("logger",), "idle")],
                            control_period=0.1)
    controller.reset(0)
    for _ in range(4):
        controller.act({})
    # activated and in control for its 3 cycles (0.3 s); the idle decision point activates it
    # anew in the fourth, so it keeps control: no lose_control, no second gain_control
    assert logger.log == ["on", "gain", "off", "on"]
    controller.end_trial({})  # the trial ends control and the running activation
    assert logger.log[4:] == ["lose", "off"]


def test_the_control_period_is_handed_to_behaviors(pm, tmp_path):
    text = FORAGER.read_text().replace("control_period = 0.1", "control_period = 0.2")
    controller = RobotSpec.from_toml(_robot(tmp_path, text)).build(pm)
    assert controller.behaviors["homing"].period == 0.2
    assert controller.behaviors["avoidance"].period == 0.2


def test_a_spec_that_sets_period_is_told_where_it_comes_from(pm, tmp_path):
    text = FORAGER.read_text().replace("[behaviors.homing]", "[behaviors.homing]\nperiod = 0.1")
    with pytest.raises(SpecError) as err:
        RobotSpec.from_toml(_robot(tmp_path, text)).build(pm)
    assert "behaviors.homing.period: is the robot's control period" in str(err.value)
    assert "set [robot] control_period instead" in str(err.value)


# --- 7. and 9. paths, and validate = run's checks ---------------------------------------------


def _experiment(tmp_path, scene: str, robot: str = "pioneer-forager") -> Path:
    return _robot(tmp_path, f'[experiment]\nname = "x"\n[scene]\n{scene}\n'
                            f'[robots.g]\nspec = "{robot}"\n', "exp.toml")


def test_an_arena_path_is_relative_to_the_spec(pm, tmp_path):
    from ethogram.runner.experiment import Runner

    (tmp_path / "arenas").mkdir()
    (tmp_path / "arenas" / "mine.toml").write_text(
        (ROOT / "arenas" / "ethogram_arenas" / "data" / "pen-corners.toml").read_text())
    path = _experiment(tmp_path, 'type = "foraging"\narena = "arenas/mine.toml"')
    spec = ExperimentSpec.from_toml(path, pm)
    assert spec.scene.params["arena"] == str(tmp_path / "arenas" / "mine.toml")
    Runner(spec, pm, tmp_path / "out").preflight()


@pytest.mark.parametrize(("scene", "robot", "message"), [
    ('type = "foraging"\narena = "pen-mult"', "pioneer-forager",
     "unknown arena 'pen-mult'; did you mean 'pen-multi'?"),
    ('type = "foraging"\narena = "nowhere/x.toml"', "pioneer-forager",
     "scene.arena: arena file"),
    ('type = "foraging"\nrespawn = "anywhere"', "pioneer-forager",
     "respawn: 'anywhere' is not one of"),
    ('type = "navigation"', "khepera-goal-seeker", "arbiter: reads observation 'blk'"),
])
def test_validate_rejects_what_run_would(tmp_path, scene, robot, message):
    from ethogram.cli import main

    path = _experiment(tmp_path, scene, robot)
    import contextlib
    import io

    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        assert main(["validate", str(path)]) == 2
    assert message in err.getvalue()
    with contextlib.redirect_stderr(io.StringIO()) as run_err:
        assert main(["run", str(path), "--out", str(tmp_path / "run")]) == 2
    assert message in run_err.getvalue()


def test_a_robot_spec_with_a_role_the_scene_does_not_know_is_an_error(tmp_path):
    import contextlib
    import io

    from ethogram.cli import main

    robot = _robot(tmp_path, FORAGER.read_text().replace(
        'control_period = 0.1', 'control_period = 0.1\nroles = ["foragr"]'), "r.toml")
    path = _experiment(tmp_path, 'type = "foraging"', str(robot))
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        assert main(["validate", str(path)]) == 2
    assert "robot.roles: scene 'foraging' knows no role 'foragr'" in err.getvalue()


def test_no_scene_learner_or_runner_module_imports_a_body_plugin():
    bodies = ("ethogram_pioneer", "ethogram_r1", "ethogram_khepera")
    checked = [*ROOT.glob("plugins/foraging/ethogram_foraging/*.py"),
               *ROOT.glob("plugins/navigation/ethogram_navigation/*.py"),
               *ROOT.glob("plugins/behavior-history/ethogram_behavior_history/_*.py"),
               *ROOT.glob("plugins/reinforcement/ethogram_reinforcement/*.py"),
               *ROOT.glob("framework/ethogram/**/*.py")]
    offenders = [str(p.relative_to(ROOT)) for p in checked
                 if any(f"import {b}" in p.read_text() or f"from {b}" in p.read_text()
                        for b in bodies)]
    assert offenders == []


@pytest.mark.parametrize(("robot", "old", "new", "message"), [
    ("pioneer-q-learning.toml", '["sonar:min", [0.4, 1.0]]', '["sonr:min", [0.4, 1.0]]',
     "learners.q: reads observation 'sonr'"),
    ("pioneer-modular-q.toml", 'goals = ["block_in_front"]', 'goals = ["carrying"]',
     "reads observation 'carrying'"),
])
def test_a_learner_reading_a_key_the_scene_lacks_fails_validate(tmp_path, robot, old, new,
                                                                 message):
    import contextlib
    import io

    from ethogram.cli import main

    source = ROOT / "plugins" / "reinforcement" / "ethogram_reinforcement" / "robots" / robot
    text = source.read_text()
    assert old in text
    spec = _robot(tmp_path, text.replace(old, new), "r.toml")
    path = _experiment(tmp_path, 'type = "foraging"', str(spec))
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        assert main(["validate", str(path)]) == 2
    assert message in err.getvalue()


def test_a_behavior_loses_control_when_a_higher_layer_takes_it():
    @attrs.define
    class Bump(Behavior):
        name: ClassVar[str] = "bump"
        symbol: ClassVar[str] = "U"
        kind: ClassVar[BehaviorKind] = BehaviorKind.MAINTENANCE

        def applicable(self, observation):
            return bool(observation.get("bump"))

        def command(self, observation):
            return Command(-0.1, -0.1)

    @attrs.define
    class Cruise(Logger):
        kind: ClassVar[BehaviorKind] = BehaviorKind.TASK

    cruise = Cruise()
    controller = Controller({"bump": Bump(), "cruise": cruise},
                            Subsumption(layers=["bump", "cruise"]), control_period=0.1)
    controller.reset(0)
    for bump in (0, 0, 1, 1, 0):
        controller.act({"bump": bump})
    assert cruise.log == ["gain", "lose", "gain"]
