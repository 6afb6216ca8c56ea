"""Multiple goal tasks: the grid, modular Q, the merging arbiters, the hybrid (P3 §4)."""

from __future__ import annotations

import numpy as np
import pytest

from ethogram import Controller
from ethogram_reinforcement import HybridQ, ModularQ, MultiGoalGridEnv, QMergingArbiter
from ethogram_reinforcement.experiments import multigoal
from ethogram_reinforcement.modular import _Probe

ACTIONS = ("north", "east", "south", "west")


def modular(merge="nearest_neighbour", cls=ModularQ, **params):
    learner = cls(goals=["food", "water"], merge=merge, **params)
    learner.bind(("a", "b", "c"))
    learner.reset(np.random.default_rng(0))
    learner.modules = [{"x": [0.2, 0.9, 0.5]}, {"x": [0.8, 0.3, 0.6]}]
    return learner


@pytest.mark.parametrize("active, nn, gm", [
    ({"food": 1, "water": 1}, [0.8, 0.9, 0.6], [1.0, 1.2, 1.1]),   # eqs. 20 and 22
    ({"food": 1, "water": 0}, [0.2, 0.9, 0.5], [0.2, 0.9, 0.5]),
    ({"food": 0, "water": 0}, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
])
def test_nearest_neighbour_and_greatest_mass_merge_as_the_equations_say(active, nn, gm):
    obs = {"state": "x", **active}
    assert modular("nearest_neighbour").merged(obs) == pytest.approx(nn)
    assert modular("greatest_mass").merged(obs) == pytest.approx(gm)


def test_lann_simulates_nearest_neighbour_with_the_model():
    """A corridor 0-1-2-3; food at 3 (worth 1), water at 0 (worth 1). From 1 with both goals
    active, LANN's value of 'right' follows f_nn after it: right, right (food), then back
    left x3 to water: 1 gamma^1 + 1 gamma^4."""
    g = 0.9
    learner = ModularQ(goals=["food", "water"], merge="lann", gamma=g)
    learner.bind(("left", "right"))
    learner.reset(np.random.default_rng(0))
    food = {0: [g ** 3, g ** 2], 1: [g ** 2, g], 2: [g, 1.0], 3: [g, 1.0]}
    water = {0: [1.0, g], 1: [1.0, g], 2: [g, g ** 2], 3: [g ** 2, g ** 3]}
    learner.modules = [food, water]
    learner.model = {(s, 0): max(0, s - 1) for s in range(4)}
    learner.model.update({(s, 1): min(3, s + 1) for s in range(4)})
    learner.goal_states = [{3: 1.0}, {0: 1.0}]
    values = learner.merged({"state": 1, "food": 1, "water": 1})
    assert values[1] == pytest.approx(g + g ** 4)
    assert values[0] == pytest.approx(1.0 + g ** 3)  # left: water now, then food 3 away


def test_modules_learn_every_step_from_their_own_goal_only():
    learner = ModularQ(goals=["food", "water"], goal_rewards=["r_food", "r_water"], alpha=1.0,
                       p=1.0)
    learner.bind(ACTIONS)
    learner.reset(np.random.default_rng(0))
    learner.choose({"state": 0, "food": 1, "water": 0, "r_food": 0.0, "r_water": 0.0})
    a = learner._prev_action
    learner.choose({"state": 1, "food": 0, "water": 0, "r_food": 2.0, "r_water": 0.0})
    assert learner.modules[0][0][a] == 2.0
    assert learner.modules[1][0][a] == 0.0  # updated although inactive, with its own reward
    assert learner.goal_states[0] == {1: 2.0}


def test_a_dropped_activation_earns_its_goal_value():
    learner = ModularQ(goals=["food", "water"], goal_values=[3.0, 1.0], alpha=1.0, p=1.0)
    learner.bind(ACTIONS)
    learner.reset(np.random.default_rng(0))
    learner.choose({"state": 0, "food": 1, "water": 1})
    a = learner._prev_action
    learner.choose({"state": 1, "food": 1, "water": 0})
    assert learner.modules[1][0][a] == 1.0 and learner.modules[0][0][a] == 0.0


def test_without_goal_values_the_fed_back_reward_goes_to_the_achieved_goal():
    learner = ModularQ(goals=["food", "water"], alpha=1.0, p=1.0)
    learner.bind(ACTIONS)
    learner.reset(np.random.default_rng(0))
    learner.choose({"state": 0, "food": 1, "water": 1})
    a = learner._prev_action
    learner.feedback(0.7)
    learner.choose({"state": 1, "food": 0, "water": 1})
    assert learner.modules[0][0][a] == pytest.approx(0.7)
    assert learner.modules[1][0][a] == 0.0


def test_hybrid_takes_the_proposal_with_the_higher_estimate():
    learner = modular(cls=HybridQ, p=1.0)
    obs = {"state": "x", "food": 1, "water": 1}
    assert learner.choose(obs) == "b"   # Q_nn: b 0.9; monolithic all 0
    learner.release()
    learner.mono[("x", (1, 1))] = [0.0, 0.0, 2.0]
    assert learner.choose(obs) == "c"
    assert learner.taken == {"modular": 1, "monolithic": 1}


def test_goals_persist_until_achieved_and_activate_as_a_bernoulli_process():
    """Eqs. 14-15: the robot shuttles on and off the goal cell; an active goal is reset only
    by entering its cell, an inactive one turns active with probability p per step."""
    env = MultiGoalGridEnv(width=3, height=1, goals=[["food", [[1, 0]], 1.0]], start=[0, 0],
                           activation_prob=0.1, initial_active="none", max_steps=20_000)
    env.reset(seed=4)
    activations = inactive_steps = 0
    for t in range(20_000):
        was = env._active[0]
        entering = t % 2 == 0
        _obs, reward, _term, _trunc, _info = env.step(1 if entering else 3)
        if was:
            assert reward == (1.0 if entering else 0.0)
            assert env._active[0] == (0 if entering else 1)
        else:
            assert reward == 0.0
            inactive_steps += 1
            activations += env._active[0]
    assert activations / inactive_steps == pytest.approx(0.1, abs=0.01)


def test_entering_an_active_goal_pays_and_deactivates_it():
    env = MultiGoalGridEnv(width=4, height=3, goals=[["food", [[1, 0]], 2.0]], start=[0, 0],
                           activation_prob=0.0)
    env.reset(seed=0)
    _obs, reward, term, _t, info = env.step(1)
    assert reward == 2.0 and info["goal_rewards"] == [2.0] and env._active == [0]
    env.step(3)
    _obs, reward, *_ = env.step(1)
    assert reward == 0.0 and not term


def test_cluster_greatest_mass_beats_nearest_neighbour_and_lann_beats_both():
    """With exact goal modules (P3 §4.5 assumption 1): from the start, between one big goal and
    a cluster of small ones, greatest mass takes the cluster first, which is optimal here, and
    nearest neighbour does not; over all start cells LANN does best."""
    env = MultiGoalGridEnv(layout="cluster", width=12, height=7)
    fractions = {k: multigoal.conjunctive_fractions(multigoal.exact_learner(k, env), env)
                 for k in ("nearest_neighbour", "greatest_mass", "lann")}
    assert fractions["greatest_mass"][env.start] == pytest.approx(1.0)
    assert fractions["nearest_neighbour"][env.start] < 0.95
    means = {k: np.mean(list(f.values())) for k, f in fractions.items()}
    assert means["lann"] > means["greatest_mass"] > means["nearest_neighbour"]


def test_merging_arbiter_gives_control_to_a_proposing_behaviour_and_learns():
    behaviours = {n: _Probe() for n in ("to_food", "to_water", "wander")}
    arbiter = QMergingArbiter(goals=["food"], goal_values=[1.0], alpha=1.0, p=1.0)
    controller = Controller(behaviours, arbiter)
    controller.reset(0)
    controller.act({"state": 0, "food": 1})
    first = controller.trace.behavior
    controller.act({"state": 1, "food": 0})  # food achieved: the first choice earns 1
    learner = controller.learners()["q_merging"]
    assert learner.modules[0][0][arbiter.order.index(first)] == 1.0
    suppressed = {s.behavior for s in controller.trace.decision.suppressed}
    assert suppressed == set(behaviours) - {controller.trace.behavior}
    assert controller.state_dict()["q_merging"]["modules"]


def test_merging_arbiter_reports_its_learner_s_choices_in_the_trace():
    behaviours = {n: _Probe() for n in ("to_food", "to_water", "wander")}
    arbiter = QMergingArbiter(goals=["food"], goal_values=[1.0], p=1.0)
    controller = Controller(behaviours, arbiter)
    controller.reset(0)
    previous = None
    reported = 0
    for _ in range(12):  # equal values: the greedy choice breaks ties at random
        controller.act({"state": 0, "food": 1})
        winner, choices = controller.trace.behavior, controller.trace.choices
        if winner == previous:  # the same choice again (p = 1: always greedy): nothing said
            assert choices == ()
        else:
            (choice,) = choices
            assert (choice.learner, choice.option, choice.criterion) == (
                "q_merging", winner, "nearest_neighbour")
            assert dict(choice.values).keys() == {"Q"}
            reported += 1
        previous = winner
    assert 1 < reported < 12


def test_modular_learns_faster_early_than_monolithic():
    """Smoke version of the learning curves: 2 seeds, 6000 steps, 4 goals."""
    curves = multigoal.learning_curves(seeds=2, steps=6000, window=3000, goals=4,
                                       learners=("monolithic", "nearest_neighbour"))
    assert curves["nearest_neighbour"][:, 0].mean() > 1.3 * curves["monolithic"][:, 0].mean()


@pytest.mark.parametrize("params, message", [
    ({"goals": []}, "goals must name at least one"),
    ({"goals": ["a"], "merge": "closest"}, "merge must be one of"),
    ({"goals": ["a"], "goal_values": [1.0, 2.0]}, "one entry per goal"),
])
def test_bad_modular_parameters(params, message):
    with pytest.raises(ValueError, match=message):
        ModularQ(**params)
