"""The generic discretiser, and tabular learners at a robot's decision point."""

from __future__ import annotations

import tomllib

import numpy as np
import pytest

from ethogram import Behavior, BehaviorKind, Command, hookimpl
from ethogram.errors import SpecError, UserError
from ethogram.spec import RobotSpec
from ethogram_reinforcement.discretise import Discretiser, from_plain, to_plain


def test_bins_follow_bisect_right():
    d = Discretiser([["sonar:min", [0.3, 1.0]]])
    assert [d({"sonar": [v, 5.0]}) for v in (0.1, 0.3, 0.99, 1.0, 4.0)] == [
        (0,), (1,), (1,), (2,), (2,)]


def test_keys_elements_and_reductions():
    d = Discretiser([("carrying", []), {"key": "blob[1]", "edges": [0.5]},
                     ("sonar:max", [2.0]), ("sonar:mean", [1.0])])
    obs = {"carrying": True, "blob": np.array([0.9, 0.7]), "sonar": [0.5, 3.0]}
    assert d(obs) == (1, 1, 1, 1)
    assert d.levels() == [None, 2, 2, 2]


def test_chained_indices_then_a_reduction():
    camera = np.array([[1.0, 0.3, 2.0, 0.1], [0.0, -0.2, 4.0, 0.0]])
    d = Discretiser([["camera[0][0]", []], ["camera[1][2]", [3.0]], ["camera[0]:max", [1.5]]])
    assert d({"camera": camera}) == (1, 1, 1)


def test_without_pairs_the_state_key_is_the_state():
    assert Discretiser()({"state": np.array([1, 2])}) == (1, 2)
    assert Discretiser(state_key="cell")({"cell": 7}) == 7
    assert Discretiser()({}) == ()


def test_missing_key_names_the_key_and_what_is_there():
    d = Discretiser([["sonar:min", [0.3]]], where="learner q: state")
    with pytest.raises(UserError, match=r"learner q: state: observation has no key 'sonar' "
                                        r"\(from 'sonar:min'\); it has bump, camera"):
        d({"bump": False, "camera": 0.0})


@pytest.mark.parametrize("spec, message", [
    ([["x", [1.0, 0.5]]], "strictly increasing"),
    ([["x", ["a"]]], "list of numbers"),
    ([["x[a]", []]], "is not 'name'"),
    ([["x:median", []]], "is not 'name'"),
    ([["x"]], "expected a pair"),
])
def test_bad_specs_are_rejected(spec, message):
    with pytest.raises(ValueError, match=message):
        Discretiser(spec)


def test_states_round_trip_as_json_data():
    state = (1, (2, 3), "a")
    assert from_plain(to_plain(state)) == state


class _Rest(Behavior):
    name = "rest"
    symbol = "R"
    kind = BehaviorKind.ALTERNATIVE
    duration = 0.1

    def command(self, observation):
        return Command(0.0, 0.0)


class _Search(_Rest):
    name = "search"
    symbol = "S"

    def command(self, observation):
        return Command(0.2, 0.2)


class _Behaviors:
    @hookimpl
    def ethogram_register_behaviors(self, registry):
        registry.add(_Rest)
        registry.add(_Search)


ROBOT = """
[robot]
name = "forager"
control_period = 0.1

[behaviors.search]
[behaviors.rest]

[arbiter]
type = "subsumption"
layers = ["search", "rest"]

[learners.{name}]
type = "{name}"
options = ["search", "rest"]
when = "cycle"
state = [["carrying", []], ["sonar:min", [0.3, 1.0]]]
{extra}
"""


def foraging_observations(rng, n):
    """Synthetic observation dicts of a forager: keys are not fixed by any scene yet."""
    return [{"carrying": bool(rng.random() < 0.5), "sonar": rng.uniform(0.1, 3.0, 7),
             "bump": False} for _ in range(n)]


@pytest.mark.parametrize("name, extra", [
    ("q_learning", ""),
    ("modular_q", 'goals = ["carrying"]\ngoal_values = [1.0]'),
    ("statistical_planner", ""),
    ("lec_q", ""),
])
def test_learners_run_at_a_robot_decision_point(reinforcement_pm, name, extra):
    reinforcement_pm.add_plugin(_Behaviors(), "test-behaviors")
    spec = RobotSpec.from_dict(tomllib.loads(ROBOT.format(name=name, extra=extra)))
    controller = spec.build(reinforcement_pm)
    controller.reset(0)
    rng = np.random.default_rng(1)
    used = set()
    for trial in range(3):
        controller.begin_trial(trial)
        for obs in foraging_observations(rng, 40):
            controller.act(obs)
            controller.feedback(1.0 if obs["carrying"] else 0.0)
            used.add(controller.trace.behavior)
        controller.end_trial({"success": 1.0})
    assert used == {"search", "rest"}
    learner = controller.learners()[name]
    assert learner.decisions if hasattr(learner, "decisions") else learner.counts
    controller.load_state_dict(controller.state_dict())


def test_a_wrong_state_spec_is_reported_at_its_key(reinforcement_pm):
    reinforcement_pm.add_plugin(_Behaviors(), "test-behaviors")
    text = ROBOT.format(name="q_learning", extra="").replace("[0.3, 1.0]", "[1.0, 0.3]")
    with pytest.raises(SpecError, match="learners.q_learning.*strictly increasing"):
        RobotSpec.from_dict(tomllib.loads(text)).build(reinforcement_pm)
