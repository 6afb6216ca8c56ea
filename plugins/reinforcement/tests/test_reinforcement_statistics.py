"""Planning with statistics (P3 §2)."""

from __future__ import annotations

import numpy as np
import pytest

from ethogram_reinforcement import StatisticalPlanner, non_dominated, wilson_interval
from ethogram_reinforcement.experiments import planning


@pytest.mark.parametrize("s, n, lo, hi", [
    (5, 10, 0.236593, 0.763407),
    (0, 10, 0.0, 0.277533),
    (10, 10, 0.722467, 1.0),
    (0, 0, 0.0, 1.0),           # no experience: [0, 1]
])
def test_wilson_interval(s, n, lo, hi):
    assert wilson_interval(s, n, 0.95) == pytest.approx((lo, hi), abs=1e-6)


def test_higher_confidence_gives_wider_intervals():
    narrow, wide = wilson_interval(30, 100, 0.8), wilson_interval(30, 100, 0.99)
    assert wide[0] < narrow[0] < narrow[1] < wide[1]


def test_the_set_is_every_action_no_lower_bound_exceeds():
    intervals = {"a": (0.6, 0.9), "b": (0.1, 0.5), "c": (0.55, 0.7), "d": (0.0, 1.0)}
    assert non_dominated(intervals) == ["a", "c", "d"]


def make(**params):
    planner = StatisticalPlanner(**params)
    planner.bind(("a", "b"))
    planner.reset(np.random.default_rng(0))
    return planner


def test_counts_outcomes_per_event_type_and_uses_the_most_specific_with_evidence():
    planner = make(state=[["room", []], ["light", []]], monitor_threshold=1.1)
    for _ in range(4):
        planner._pending = ((1, 0), "a")
        planner.feedback(1.0)
        planner.settle()
    planner._pending = ((2, 1), "a")
    planner.settle()
    assert planner.evidence((), "a") == (5, 4)
    assert planner.evidence((1,), "a") == (4, 4)
    assert planner.evidence((1, 0), "a") == (4, 4)
    assert planner.interval((1, 0), "a")[2] == (1, 0)
    assert planner.interval((1, 1), "a")[2] == (1,)     # falls back to the room
    assert planner.interval((3, 0), "a")[2] == ()       # ... to any situation
    assert planner.interval((3, 0), "b") == (0.0, 1.0, ())


def test_a_failure_means_the_effect_did_not_happen():
    planner = make()
    planner.choose({})
    planner.feedback(1.0)
    planner.feedback(failure=True)
    planner.settle()
    assert sum(planner.evidence((), o)[1] for o in "ab") == 0


def test_effect_key_reads_the_effect_from_the_next_observation():
    planner = make(effect_key="delivered")
    option = planner.choose({})
    planner.choose({"delivered": True})
    assert planner.evidence((), option) == (1, 1)


def test_strong_evidence_runs_unmonitored():
    planner = make(monitor_threshold=0.8, commit=3, tie_break="likelihood")
    planner.counts = {((), "a"): [200, 198], ((), "b"): [200, 20]}
    criteria = []
    for _ in range(6):
        assert planner.choose({}) == "a"
        criteria.append(planner.last_criterion)
        planner.feedback(1.0)
    assert criteria == ["monitored", "unmonitored", "unmonitored"] * 2
    weak = make(monitor_threshold=0.8)
    weak.choose({})
    weak.choose({})
    assert weak.unmonitored == 0


def test_bandit_sets_are_non_dominated_and_tighten():
    """Smoke version of the planning experiment."""
    run = planning.bandit(seed=0, pulls=1000, checkpoints=(10, 100, 1000))
    assert all(run["agrees"]) and all(run["best_in"])
    assert run["set_size"][0] == 5 and run["set_size"][-1] == 1
    assert run["width"][0] > run["width"][1] > run["width"][-1]


def test_the_default_takes_the_most_specific_action_of_the_set():
    """P3 §2: "the module then chooses the most specific of these actions"."""
    assert StatisticalPlanner().tie_break == "specific"
    planner = make(state=[["room", []]], monitor_threshold=1.1)
    planner.counts = {((), "a"): [3, 2], ((), "b"): [3, 2], ((1,), "b"): [2, 1]}
    # both intervals overlap: the set is {a, b}; only b answers from the room's own type
    assert [planner.request((1,)) for _ in range(20)] == ["b"] * 20
    assert planner.last_set == ("a", "b")
    # equally specific (no situation evidence for either): both are taken
    assert {planner.request((2,)) for _ in range(40)} == {"a", "b"}
    uniform = make(state=[["room", []]], monitor_threshold=1.1, tie_break="random")
    uniform.counts = dict(planner.counts)
    assert {uniform.request((1,)) for _ in range(40)} == {"a", "b"}


def test_most_common_set_does_not_depend_on_hash_order():
    sets = [("a2", "a4"), ("a3", "a4"), ("a3", "a4"), ("a2", "a4")]
    assert planning.most_common(sets) == ("a2", "a4")      # tied: the first met
    assert planning.most_common(list(reversed(sets))) == ("a2", "a4")
    assert planning.most_common(sets[1:]) == ("a3", "a4")


def test_the_specific_rule_stays_on_the_first_action_a_uniform_choice_explores():
    """The measured cost of P3's rule on the two-situation task (planning.md)."""
    for seed in range(3):
        specific = planning.contextual(seed=seed, pulls=1000)
        uniform = planning.contextual(seed=seed, pulls=1000, tie_break="random")
        # an action not tried first in a situation is rarely tried there again: its
        # interval stays the general one and the set does not shrink to one action
        assert len(specific["final"][0]) + len(specific["final"][1]) > 2
        assert uniform["final"] == {0: ["left"], 1: ["right"]} and uniform["better"] > 0.9
