"""Learning with an External Critic, Learning By Watching, and their grid world (P3 §5)."""

from __future__ import annotations

import numpy as np
import pytest

from ethogram_reinforcement import ExternalCriticQ, GridWorldEnv, WatchingQ
from ethogram.errors import UserError
from ethogram_reinforcement.experiments import social

ACTIONS = social.ACTIONS


def test_the_mentor_judges_each_action_by_the_distance_to_the_goal():
    env = GridWorldEnv(size=6, start=(1, 1), goal=(4, 4))
    assert env.optimal_length == 6
    env.reset(seed=0)
    assert env.step(ACTIONS.index("north"))[4]["critic"] == 1.0
    assert env.step(ACTIONS.index("west"))[4]["critic"] == -1.0
    assert sorted(env.optimal_actions(env.start)) == [0, 1]


def test_a_noisy_critic_is_wrong_as_often_as_asked():
    env = GridWorldEnv(size=6, critic_noise=0.2)
    env.reset(seed=1)
    wrong = 0
    for _ in range(5000):
        pos = env._pos_now
        good = ACTIONS.index("north") in env.optimal_actions(pos)
        _o, _r, term, trunc, info = env.step(ACTIONS.index("north"))
        wrong += (info["critic"] > 0) != good
        if term or trunc or env._pos_now // env.size == env.size - 1:
            env.reset()
    assert wrong / 5000 == pytest.approx(0.2, abs=0.02)


def test_critic_verdicts_bias_the_policy_but_not_the_values():
    learner = ExternalCriticQ(p=1.0)
    learner.bind(("left", "right"))
    learner.reset(np.random.default_rng(0))
    learner.choose({"state": 0})
    a = learner._prev_action
    learner.choose({"state": 0, "critic": -1.0})  # the critic disapproves of a
    assert learner.bias[0][a] == -1.0 and learner.q[0] == [0.0, 0.0]
    assert all(learner.choose({"state": 0}) != learner.options[a] for _ in range(20))


def test_bias_fades_with_bias_decay():
    learner = ExternalCriticQ(p=1.0, bias_decay=0.5)
    learner.bind(("left", "right"))
    learner.reset(np.random.default_rng(0))
    learner.choose({"state": 0})
    a = learner._prev_action
    learner.choose({"state": 1, "critic": 1.0})
    for _ in range(3):
        learner.choose({"state": 1})
    # set before the decision of that call: four decisions have been made since
    assert learner._bias_row(0)[a] == pytest.approx(0.5 ** 4)


def test_watched_transitions_update_q_as_ones_own():
    learner = WatchingQ(alpha=1.0, gamma=0.9)
    learner.bind(ACTIONS)
    learner.reset(np.random.default_rng(0))
    learner.choose({"state": 0, "watched": [({"state": 5}, "east", 1.0, {"state": 6}, True),
                                            ({"state": 4}, "east", 0.0, {"state": 5}, False)]})
    assert learner.q[5][1] == 1.0 and learner.q[4][1] == pytest.approx(0.9)
    assert learner.watched == 2
    with pytest.raises(UserError, match="watched option 'jump' is not one of"):
        learner.watch({"state": 0}, "jump", 0.0, {"state": 1})


def test_interpretation_noise_misreads_watched_actions():
    learner = WatchingQ(alpha=1.0, interpretation_noise=1.0)
    learner.bind(ACTIONS)
    learner.reset(np.random.default_rng(0))
    for _ in range(200):
        learner.watch({"state": 0}, "east", 1.0, {"state": 1}, True)
    assert sum(v == 1.0 for v in learner.q[0]) == 4


def test_lec_learning_time_does_not_grow_with_the_grid_but_plain_q_does():
    """Smoke version of the social experiment: 6 seeds, two sizes (medians: plain Q's learning
    time is heavy-tailed)."""
    result = social.run(seeds=6, sizes=(6, 22), learners=("q", "lec"))
    q = np.median(result["steps"]["q"], axis=0)
    lec = np.median(result["steps"]["lec"], axis=0)
    assert q[1] > 3 * q[0]
    assert lec[1] < 1.5 * lec[0] and lec[1] < q[1] / 10
