"""Tabular Q-learning as P3 Fig. 1 states it."""

from __future__ import annotations

import numpy as np
import pytest

from ethogram_reinforcement import MonolithicQ, QLearner
from ethogram_reinforcement.qlearning import greedy


def make(**params):
    learner = QLearner(**params)
    learner.bind(("left", "right"))
    learner.reset(np.random.default_rng(0))
    return learner


def test_one_step_update_is_fig_1_eq_7():
    learner = make(alpha=0.5, gamma=0.9, p=1.0)
    learner.q = {"x": [0.0, 0.0], "y": [0.4, 0.8]}
    learner.choose({"state": "x"})
    a = learner._prev_action
    learner.feedback(1.0)
    learner.feedback(0.5)  # rewards between decisions add up
    learner.choose({"state": "y"})
    # Q(x,a) <- (1 - alpha) Q(x,a) + alpha [r + gamma U(y)],  U(y) = max_b Q(y, b)
    assert learner.q["x"][a] == pytest.approx(0.5 * 0.0 + 0.5 * (1.5 + 0.9 * 0.8))


def test_end_of_trial_is_terminal_and_failure_counts_as_its_reward():
    learner = make(alpha=1.0, p=1.0, failure_reward=-2.0)
    learner.choose({"state": "x"})
    a = learner._prev_action
    learner.feedback(failure=True)
    learner.end_trial({"success": 0.0})
    assert learner.q["x"][a] == -2.0
    assert learner._prev_state is None


def test_release_forgets_the_pending_decision():
    learner = make(alpha=1.0, p=1.0)
    learner.choose({"state": "x"})
    learner.feedback(5.0)
    learner.release()
    learner.choose({"state": "y"})
    assert learner.q["x"] == [0.0, 0.0]


def test_policy_with_probability_p_random_otherwise():
    learner = make(p=0.9)
    learner.q = {"x": [0.0, 1.0]}
    chosen = []
    for _ in range(4000):
        chosen.append(learner.choose({"state": "x"}))
        learner.release()
    # greedy ("right") with p = 0.9, plus half of the random 10 %
    assert chosen.count("right") / len(chosen) == pytest.approx(0.95, abs=0.015)


def test_greedy_breaks_ties_at_random():
    rng = np.random.default_rng(0)
    picks = {greedy([1.0, 0.0, 1.0], rng) for _ in range(50)}
    assert picks == {0, 2}


def test_learns_the_optimal_policy_on_a_chain():
    """A 6-state chain, reward at the right end: the greedy policy goes right everywhere and
    the values approach gamma^(distance - 1)."""
    learner = make(alpha=0.5, gamma=0.9, p=0.9)
    for _trial in range(300):
        s = 0
        for _ in range(100):
            a = learner.choose({"state": s})
            s = min(5, s + 1) if a == "right" else max(0, s - 1)
            if s == 5:
                learner.feedback(1.0)
                break
        learner.end_trial({})
    assert all(learner.policy(s) == 1 for s in range(5))
    assert learner.q[4][1] == pytest.approx(1.0, abs=1e-3)
    assert learner.q[0][1] == pytest.approx(0.9 ** 4, abs=0.02)


def test_monolithic_state_includes_goal_activations():
    learner = MonolithicQ(goals=["food", "water"])
    learner.bind(("n", "s"))
    learner.reset(np.random.default_rng(0))
    learner.choose({"state": 3, "food": True, "water": 0})
    assert list(learner.q) == [(3, (1, 0))]


@pytest.mark.parametrize("params, message", [
    ({"p": 1.5}, "p must be a probability"),
    ({"alpha": 0.0}, "alpha must be in"),
    ({"gamma": -0.1}, "gamma must be a probability"),
])
def test_bad_parameters_are_rejected(params, message):
    with pytest.raises(ValueError, match=message):
        QLearner(**params)
