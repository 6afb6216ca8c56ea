"""FWL / FWR (P1 §3.1) and the automatic BLK conflict detector (P1 §3.3)."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from ethogram_perceptive_graph import (
    MASTER_AGENT_INPUTS,
    WALL_LOST_STEPS,
    ConflictDetector,
    P1Signals,
    PerceptiveGraphLearner,
    WallKept,
    context_of,
)


def test_wall_is_lost_after_more_than_30_steps_below_10():
    signal = WallKept("d_left")
    for _ in range(WALL_LOST_STEPS):
        assert signal.update({"d_left": 9.0}) is True
    assert signal.update({"d_left": 9.0}) is False  # the 31st step: "more than 30"
    assert signal.update({"d_left": 9.0}) is True  # signalled once, counting again
    assert signal.update({"d_left": 10.0}) is True  # the wall is seen again
    signal.update({"d_left": 0.0})
    signal.reset()
    assert all(signal.update({"d_left": 0.0}) for _ in range(WALL_LOST_STEPS))


def a0() -> PerceptiveGraphLearner:
    learner = PerceptiveGraphLearner(inputs=list(MASTER_AGENT_INPUTS))
    learner.bind(("go_to_goal", "a1", "a1_prime"))
    return learner


def view(alpha=0.1, d_left=0.0, d_forward=0.0, d_right=0.0, goal_distance=1.0):
    return {"alpha": alpha, "d_left": d_left, "d_forward": d_forward, "d_right": d_right,
            "goal_distance": goal_distance}


# two A0 perceptive states that a conflict alternates between
NEAR, FREE = view(d_forward=900.0), view()


def test_a_cycle_with_context_switches_and_no_progress_punishes_go_to_goal():
    detector = ConflictDetector(a0(), window=0, repeats=2)
    sequence = [(FREE, "go_to_goal"), (NEAR, "a1"), (FREE, "go_to_goal"), (NEAR, "a1"),
                (FREE, "go_to_goal")]
    raised = [detector.update(o, c) for o, c in sequence]
    assert raised == [False, False, False, False, True]
    assert detector.conflicts == 1 and detector.raised == 1 and detector.pending is None


def test_the_punishment_waits_until_the_culprit_is_in_control():
    detector = ConflictDetector(a0(), window=0, repeats=2)
    for o, c in [(FREE, "go_to_goal"), (NEAR, "a1"), (FREE, "go_to_goal"), (NEAR, "a1")]:
        detector.update(o, c)
    # the cycle closes while a1 runs: not a1's fault, go_to_goal took part
    assert detector.update(FREE, "a1") is False
    assert detector.pending == "go_to_goal"
    assert detector.update(FREE, "go_to_goal") is True


def test_noise_flicker_without_a_context_switch_is_not_a_conflict():
    detector = ConflictDetector(a0(), window=0, repeats=2)
    assert not any(detector.update(o, "a1") for o in [FREE, NEAR] * 20)
    assert detector.conflicts == 0


def test_progress_toward_the_goal_forgets_the_cycles():
    detector = ConflictDetector(a0(), window=0, repeats=2, progress=0.02)
    distance = 1.0
    for _ in range(10):
        for o, c in [(FREE, "go_to_goal"), (NEAR, "a1")]:
            distance -= 0.05
            assert detector.update(o | {"goal_distance": distance}, c) is False
    assert detector.conflicts == 0


@pytest.mark.parametrize("d_left, d_right, culprit", [(100.0, 600.0, "a1"),
                                                      (600.0, 100.0, "a1_prime")])
def test_a_conflict_between_wall_followers_punishes_the_side_farther_from_the_wall(
        d_left, d_right, culprit):
    detector = ConflictDetector(a0(), window=0, repeats=2)
    one = view(d_left=d_left, d_right=d_right)
    two = one | {"d_forward": 900.0}
    steps = [(one, "a1"), (two, "a1_prime")] * 4
    punished = [c for o, c in steps if detector.update(o, c)]
    # P1 §3.3: "punish the left wall-following if the right side is nearer an obstacle"
    assert punished and set(punished) == {culprit}


def test_a_pending_punishment_expires():
    detector = ConflictDetector(a0(), window=0, repeats=1, patience=3)
    detector.update(FREE, "go_to_goal")
    detector.update(NEAR, "a1")
    detector.update(FREE, "a1")
    assert detector.pending == "go_to_goal"
    for _ in range(4):
        detector.update(FREE, "a1")
    assert detector.pending is None


def test_p1_signals_add_the_constraint_keys():
    signals = P1Signals()
    observation = signals(view(d_left=500.0))
    assert (observation["fwl"], observation["fwr"], observation["blk"]) == (True, True, False)
    for _ in range(WALL_LOST_STEPS):
        observation = signals(view(d_left=500.0))
    assert observation["fwr"] is False and observation["fwl"] is True
    signals.reset()
    assert signals(view())["fwr"] is True


def test_context_of_a_hierarchy_decision():
    assert context_of(SimpleNamespace(path=("a0", "a1", "a2"), winner="b1")) == "a1"
    assert context_of(SimpleNamespace(path=("a0",), winner="go_to_goal")) == "go_to_goal"
    assert context_of(None) is None


def test_a_conflict_needs_window_steps_without_progress():
    detector = ConflictDetector(a0(), repeats=2, window=50)
    sequence = [(FREE, "go_to_goal"), (NEAR, "a1")] * 30
    raised = [i for i, (o, c) in enumerate(sequence) if detector.update(o, c)]
    # cycles from the 4th step on, but a conflict only once 50 steps went without progress
    assert raised and raised[0] >= 49
    assert ConflictDetector(a0()).window == 1000
