"""The learner at a kernel controller's decision point, built by hand and from a robot spec."""

from __future__ import annotations

import types
from typing import ClassVar

import attrs
import numpy as np
import pytest

from ethogram import OBSERVE, Behavior, BehaviorKind, Command, Controller, DecisionPoint, hookimpl
from ethogram.spec import RobotSpec
from ethogram.subsumption import Subsumption
from ethogram_behavior_history import BehaviorHistory


class Search(Behavior):
    name = "search"
    symbol = "S"
    kind = BehaviorKind.TASK

    def command(self, observation):
        return Command(0.2, 0.2)


class Avoid(Behavior):
    name = "avoid"
    symbol = "A"
    kind = BehaviorKind.MAINTENANCE

    def applicable(self, observation):
        return bool(observation["near"])

    def command(self, observation):
        return Command(-0.1, 0.1)


@attrs.define
class Follow(Behavior):
    name: ClassVar[str] = "follow"
    symbol: ClassVar[str] = "F"
    kind: ClassVar[BehaviorKind] = BehaviorKind.ALTERNATIVE
    duration: float = 0.3

    def command(self, observation):
        return Command(0.2, 0.1)


@attrs.define
class Rest(Behavior):
    name: ClassVar[str] = "rest"
    symbol: ClassVar[str] = "R"
    kind: ClassVar[BehaviorKind] = BehaviorKind.ALTERNATIVE
    duration: float = 0.2

    def command(self, observation):
        return Command(0.0, 0.0)


def script(rng: np.random.Generator, cycles: int) -> list[dict]:
    """Obstacles now and then: runs of 'near' cycles."""
    near = []
    while len(near) < cycles:
        near += [False] * int(rng.integers(3, 9)) + [True] * int(rng.integers(1, 4))
    return [{"near": n} for n in near[:cycles]]


def run_controller(controller: Controller, trials: int, seed: int):
    """Run ``trials`` trials; returns the symbols in use per trial and the learner choices."""
    rng = np.random.default_rng(seed)
    controller.reset(seed)
    symbols, choices = [], []
    for k in range(trials):
        controller.begin_trial(k)
        used = []
        for obs in script(rng, int(rng.integers(20, 40))):
            controller.act(obs)
            used.append(controller.trace.symbol)
            choices += controller.trace.choices
        controller.end_trial({"cycles": float(len(used))})
        symbols.append("".join(used))
    return symbols, choices


def compress(symbols: str) -> str:
    return "".join(s for i, s in enumerate(symbols) if i == 0 or symbols[i - 1] != s)


@pytest.mark.parametrize("mode", ["maintenance", "cycle"])
def test_learner_follows_the_controllers_symbol_stream(mode):
    learner = BehaviorHistory(mode=mode)
    behaviors = {"avoid": Avoid(), "follow": Follow(), "rest": Rest(), "search": Search()}
    controller = Controller(
        behaviors, Subsumption(layers=["avoid", "follow", "rest", "search"]),
        [DecisionPoint("history", learner, (OBSERVE, "follow", "rest"), mode)])
    symbols, choices = run_controller(controller, 30, seed=4)
    tree = learner.trees["S"]
    assert tree.root.n == sum(e.n for e in tree.ends()) <= 30
    assert tree.paths <= 25
    # the last trial's path is the run-length compressed symbol stream
    last = max(tree.ends(), key=lambda e: e.trial)
    assert last.parent.path() == compress(symbols[-1])
    # recommendations reached the controller's trace, with the learner's criteria and values
    made = [c for c in choices if c.criterion]
    assert {c.criterion for c in made} <= {"default", "TM", "UO", "GOT"}
    assert len(made) == len(learner.choice_trace())
    assert all(dict(c.values).keys() == {"eval", "E(eval)"} for c in made)
    # alternative behaviors recommended were used and learned as options
    assert any(c.option in ("follow", "rest") for c in made)
    assert {learner.option_of("F"), learner.option_of("R")} <= {"follow", "rest", OBSERVE}
    assert "F" in "".join(symbols) or "R" in "".join(symbols)


def test_same_seed_same_run():
    def once():
        learner = BehaviorHistory()
        controller = Controller(
            {"avoid": Avoid(), "follow": Follow(), "rest": Rest(), "search": Search()},
            Subsumption(layers=["avoid", "follow", "rest", "search"]),
            [DecisionPoint("history", learner, (OBSERVE, "follow", "rest"))])
        run_controller(controller, 12, seed=9)
        return learner.state_dict()

    assert once() == once()


ROBOT = """
[robot]
name = "toy-history"

[behaviors.avoid]
[behaviors.follow]
duration = 0.5
[behaviors.rest]
[behaviors.search]

[arbiter]
type = "subsumption"
layers = ["avoid", "follow", "rest", "search"]

[learners.history]
type = "behavior_history"
options = ["observe", "follow", "rest"]
when = "maintenance"
deletion_threshold = 10
"""


def test_robot_spec_builds_the_learner(ethogram_pm, tmp_path):
    @hookimpl
    def ethogram_register_behaviors(registry):
        for cls in (Avoid, Follow, Rest, Search):
            registry.add(cls)

    @hookimpl
    def ethogram_register_learners(registry):
        registry.add(BehaviorHistory)

    plugin = types.SimpleNamespace(ethogram_register_behaviors=ethogram_register_behaviors,
                                   ethogram_register_learners=ethogram_register_learners)
    ethogram_pm.add_plugin(plugin, "toy")
    path = tmp_path / "toy.toml"
    path.write_text(ROBOT)
    controller = RobotSpec.from_toml(path).build(ethogram_pm)
    learner = controller.learners()["history"]
    assert isinstance(learner, BehaviorHistory)
    assert learner.deletion_threshold == 10
    run_controller(controller, 15, seed=1)
    assert learner.trees["S"].paths <= 10


def test_spec_parameter_typo_is_reported_at_its_key(ethogram_pm, tmp_path):
    @hookimpl
    def ethogram_register_behaviors(registry):
        for cls in (Avoid, Follow, Rest, Search):
            registry.add(cls)

    @hookimpl
    def ethogram_register_learners(registry):
        registry.add(BehaviorHistory)

    ethogram_pm.add_plugin(types.SimpleNamespace(
        ethogram_register_behaviors=ethogram_register_behaviors,
        ethogram_register_learners=ethogram_register_learners), "toy")
    path = tmp_path / "toy.toml"
    path.write_text(ROBOT.replace("deletion_threshold", "deletion_treshold"))
    with pytest.raises(Exception, match="learners.history.deletion_treshold.*did you mean "
                                        "'deletion_threshold'"):
        RobotSpec.from_toml(path).build(ethogram_pm)
