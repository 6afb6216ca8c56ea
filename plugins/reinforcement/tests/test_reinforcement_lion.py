"""The Lion algorithm and the block-stacking domain (P3 §3.3–3.7)."""

from __future__ import annotations

import numpy as np
import pytest

from ethogram_reinforcement import BlockStackingEnv, LionLearner
from ethogram_reinforcement.envs.blocks import all_worlds
from ethogram_reinforcement.experiments import aliasing

OPTIONS = ("look_a", "look_b", "grab", "drop")


def make(**params):
    learner = LionLearner(perceptual=["look_a", "look_b"], **params)
    learner.bind(OPTIONS)
    learner.reset(np.random.default_rng(0))
    return learner


def test_four_perceptual_actions_after_every_overt_one():
    learner = make()
    kinds = []
    for i in range(30):
        option = learner.choose({"state": i % 3})
        kinds.append("P" if option.startswith("look") else "O")
    assert "".join(kinds) == ("PPPPO" * 6)


def test_lion_is_suppressed_when_it_overestimates_the_one_step_return():
    learner = make(alpha=0.5, gamma=0.9, p=1.0, p_perceptual=1.0, cycle=1)
    learner.q = {"s": [0.8, 0.0], "t": [0.1, 0.0], "u": [0.5, 0.0]}
    learner.choose({"state": "s"})               # perceive
    assert learner.choose({"state": "t"}) == "grab"  # S_t = {s, t}: policy decision (s, grab)
    views, action, lion = learner._pending
    assert (lion, action) == ("s", 0)
    learner.choose({"state": "u"})               # perceive after the overt action
    learner.choose({"state": "u"})               # cycle complete: V(x_{t+1}) = 0.5
    # Q(lion) = 0.8 > r + gamma V = 0.45: suppressed (reset to 0); the non-lion (t, grab)
    # moves by non_lion_rate x the lion's error (0.45 - 0.8)
    assert learner.q["s"][0] == 0.0
    assert learner.q["t"][0] == pytest.approx(0.1 + 0.1 * (0.45 - 0.8))
    assert learner.suppressions == 1


def test_a_consistent_lion_gets_the_plain_update():
    learner = make(alpha=0.5, gamma=0.9, p=1.0, p_perceptual=1.0, cycle=1)
    learner.q = {"s": [0.2, 0.0], "u": [0.5, 0.0]}
    learner.choose({"state": "s"})
    learner.choose({"state": "s"})  # overt: grab from s
    learner.feedback(0.1)
    learner.choose({"state": "u"})
    learner.choose({"state": "u"})
    assert learner.q["s"][0] == pytest.approx(0.2 + 0.5 * (0.1 + 0.45 - 0.2))
    assert learner.suppressions == 0


def test_without_suppression_the_lion_gets_plain_q():
    learner = make(alpha=0.5, gamma=0.9, p=1.0, p_perceptual=1.0, cycle=1, suppress=False)
    learner.q = {"s": [0.8, 0.0], "t": [0.1, 0.0], "u": [0.5, 0.0]}
    learner.choose({"state": "s"})
    learner.choose({"state": "t"})
    learner.choose({"state": "u"})
    learner.choose({"state": "u"})
    assert learner.q["s"][0] == pytest.approx(0.8 + 0.5 * (0.45 - 0.8))
    assert learner.q["t"][0] == 0.1


def test_perceptual_values_learn_toward_the_utility_of_the_state_they_lead_to():
    learner = make(alpha=0.5, p_perceptual=1.0, cycle=4)
    learner.q = {"good": [0.6, 0.2]}
    learner.choose({"state": "x"})
    a = learner._prev_percept
    learner.choose({"state": "good"})
    assert learner.qp["x"][a] == pytest.approx(0.5 * 0.6)


def test_perceptual_names_must_be_options():
    learner = LionLearner(perceptual=["peek"])
    with pytest.raises(ValueError, match="perceptual: \\['peek'\\] are not options"):
        learner.bind(OPTIONS)


def test_fig_2_two_world_states_one_internal_state():
    """Attending the clear blue block on the table: green under red, or red under green."""
    env = BlockStackingEnv()
    red, green, blue = 0, 1, 2
    first = (((green, red), (blue,)), -1)   # red on green: green buried
    second = (((blue,), (red, green)), -1)  # green on red: green clear
    assert env.view(first, blue) == env.view(second, blue)
    assert env.optimal_overt_steps(first) == 4
    assert env.optimal_overt_steps(second) == 2


def test_the_lions_assumption_holds_for_three_blocks_only():
    three = BlockStackingEnv(n_blocks=3).aliasing()
    assert three["aliased_decisions"] > 0 and three["without_consistent"] == []
    assert BlockStackingEnv(n_blocks=4).aliasing()["without_consistent"]


def test_overt_actions_follow_the_rules():
    env = BlockStackingEnv()
    world = (((0, 1), (2,)), -1)
    names = env.overt_actions
    assert env.overt(world, names.index("pick_red")) == world  # covered: no-op
    held = env.overt(world, names.index("pick_blue"))
    assert held == (((0, 1),), 2)
    assert env.achieved(env.overt(held, names.index("place_on_green")))
    assert env.overt(held, names.index("drop")) == world
    assert len(all_worlds(3)) == 13 + 3 * 3


def test_perceptual_actions_do_not_change_the_world():
    env = BlockStackingEnv()
    _obs, info = env.reset(seed=1)
    for a in range(env.n):
        _obs, r, term, _trunc, after = env.step(a)
        assert after["world"] == info["world"] and after["perceptual"] and r == 0.0


def test_lion_solves_block_stacking_with_few_excess_steps():
    """Smoke version of the aliasing experiment (one seed, 600 trials)."""
    result = aliasing.run(seeds=1, trials=600, eval_every=300, learners=("lion",))
    assert result["excess"]["lion"][0, -1] < 0.5
    assert result["optimal"]["lion"][0, -1] >= 0.9
