"""The measurements behind the P2 reproduction page (analysis, summary, alternatives)."""

from __future__ import annotations

import math

import pytest

from ethogram_behavior_history import BehaviorHistory, analysis
from ethogram_behavior_history.streams import feed

OPTIONS = ["observe", "follow_side", "rest", "turn_randomly"]


def learner_with(*trials: str) -> BehaviorHistory:
    learner = BehaviorHistory(mode="maintenance")
    learner.bind(OPTIONS)
    for i, stream in enumerate(trials):
        learner.begin_trial(i)
        feed(learner, stream)
        learner.end_trial({})
    return learner


def test_tree_shape_counts_reuse_and_behavior_changes():
    learner = learner_with("S4 A3 S5", "S4 A3 S5", "S2 A1 S2 A1 S2")
    shape = analysis.tree_shape(learner, "S")
    assert shape["task trials"] == 3 and shape["run trials"] == 3
    assert shape["paths"] == 2 and shape["stored trials"] == 3
    assert shape["trials per path"] == 1.5                 # the first path was reused
    assert shape["behavior changes per path"] == (3 + 5) / 2   # S A S / S A S A S
    assert shape["cycles per task trial"] == pytest.approx((12 + 12 + 8) / 3)
    assert shape["nodes at task trial 60"] is None         # the run did not get there


def test_alternatives_are_counted_per_trial_and_per_unit_of_task_time():
    short = learner_with(*["S2 A1 S2"] * 4)
    rate = analysis.alternatives_rate(short, "S")
    assert rate["seconds in the task"] == pytest.approx(4 * 5 / 10)
    recommended = [c for c in short.choice_trace("S")
                   if c.criterion != "default" and c.option != "observe"]
    assert rate["per task trial"] == len(recommended) / 4
    assert rate["per 100 s of the task"] == pytest.approx(100 * len(recommended) / 2.0)


def test_criterion_shares_add_up_and_the_default_is_left_out():
    learner = learner_with(*["S3 A2 S3 A2 S1"] * 6)
    shares = analysis.criterion_shares(learner, "S")
    made = [c for c in learner.choice_trace("S") if c.criterion != "default"]
    assert shares["recommendations"] == len(made) > 0
    assert shares["default"] == len(learner.choice_trace("S")) - len(made)
    assert shares["TM"] + shares["UO"] + shares["GOT"] == pytest.approx(100.0)
    assert shares["depth"] == pytest.approx(sum(len(c.position) for c in made) / len(made))


def test_specialisation_is_measured_against_pioneers_of_separate_runs(monkeypatch):
    prefs = {"a": {"S": "rest", "H": "observe"}, "b": {"S": "observe", "H": "observe"}}

    class Fake:
        def __init__(self, kind):
            self.kind = kind
            self.trees = {}

    monkeypatch.setattr(analysis, "best_options", lambda lr: prefs[lr.kind])
    # every run has one Pioneer of each kind: same-run pairs differ, and so do separate-run
    # pairs (robot 0 of one run, an "a", with robot 1 of another, a "b")
    learners = {(s, f"pioneer_{i}", "h"): Fake(k) for s in range(3)
                for i, k in enumerate("ab")}
    s = analysis.specialisation(learners)
    assert s["within"] == 1.0 and s["between"] == 1.0 and s["seeds"] == 3
    # robots that differ by seed, not by run position: same-run pairs never differ
    learners = {(s, f"pioneer_{i}", "h"): Fake("ab"[s % 2]) for s in range(4) for i in (0, 1)}
    s = analysis.specialisation(learners)
    assert s["within"] == 0.0 and s["between"] == pytest.approx(8 / 12)
    assert s["p"] == 1.0                       # every pairing differs at least as often
    assert analysis.specialisation({(0, "pioneer_0", "h"): Fake("a")}) == {}


def test_variants_get_intervals_and_permutation_tests():
    def rows(seconds):
        return [{"seed": s, "trial": 0, "sim_time": v, "events.delivered": 1}
                for s, v in enumerate(seconds)]

    result = analysis.compare_variants({"history": rows([300, 310, 320, 330]),
                                        "none": rows([200, 205, 210, 215])})
    mean, low, high = result["summary"]["history"]
    assert mean == pytest.approx(3600 * sum(1 / v for v in (300, 310, 320, 330)) / 4)
    assert low < mean < high
    assert result["seconds"]["history"] == {0: 300, 1: 310, 2: 320, 3: 330}
    assert result["p"][("history", "none")] == pytest.approx(2 / 70)
    assert result["holm"][("history", "none")] == pytest.approx(2 / 70)  # one pair: unchanged
    three = analysis.compare_variants({"history": rows([300, 310, 320, 330]),
                                       "none": rows([200, 205, 210, 215]),
                                       "random": rows([301, 311, 321, 331])})
    assert three["holm"][("history", "none")] == pytest.approx(3 * 2 / 70)  # 3 pairs tested
    assert three["holm"][("none", "random")] == pytest.approx(3 * 2 / 70)  # never below it
    assert three["holm"][("history", "random")] == pytest.approx(three["p"][("history", "random")])
    assert math.isnan(analysis.seed_delivery_times(
        [{"seed": 0, "trial": 0, "sim_time": 9.0}])[0])
    # a seed without a delivery counts as 0 per hour: it is not dropped from the test
    failing = analysis.compare_variants({"history": rows([300, 310, 320, 330]),
                                         "random": rows([900, 950, 1000]) + [
                                             {"seed": 3, "trial": 0, "sim_time": 300.0}]})
    assert failing["per seed"]["random"][3] == 0.0
    assert math.isnan(failing["seconds"]["random"][3])
    assert failing["p"][("history", "random")] == pytest.approx(2 / 70)
    section = "\n".join(analysis.variants_section({"history": rows([300, 310, 320, 330]),
                                                   "random": rows([900, 950, 1000]) + [
                                                       {"seed": 3, "trial": 0,
                                                        "sim_time": 300.0}]}))
    assert "none delivered" in section and "| history | 4 | 11.44 | 10.70 .. 12.19 |" in section


def test_follow_side_keeps_searching_block_out_of_control_in_the_centre_pen():
    """P2 qualitative check on a short run of configuration (b) with random choice: the
    measured cause of the missing Follow-side strategy (the reproduction page)."""
    pytest.importorskip("ethogram_foraging")
    from ethogram_behavior_history.alternatives import measure, summarise_activations

    records = measure("b", seeds=[0], trials=2)
    rows = {r["option"]: r for r in summarise_activations(records, "S")}
    follow = rows["follow_side"]
    assert follow["option in control (% of window)"] > 30
    # Follow-side subsumes Searching-block (P2 sec. 3): while it runs, the robot never turns
    # to the block, whatever it sees
    assert follow["Searching-block in control (% of window)"] == 0.0
    assert {"observe", "rest", "turn_randomly"} <= set(rows)


def test_the_alternatives_command_writes_the_section_the_page_includes(tmp_path, capsys):
    pytest.importorskip("ethogram_foraging")
    from ethogram_behavior_history import alternatives
    from ethogram_behavior_history.reproduce import ALTERNATIVES_SUFFIX

    assert alternatives.main(["b", "--seeds", "0", "--trials", "1", "--docs",
                              str(tmp_path)]) == 0
    text = (tmp_path / f"b{ALTERNATIVES_SUFFIX}").read_text()
    assert text == capsys.readouterr().out
    assert text.startswith("#### What each option does where it is chosen (b)")
    assert "python -m ethogram_behavior_history.alternatives b --seeds 0 --trials 1" in text
    assert "| follow_side |" in text


def test_summary_verdicts_are_set_against_chance():
    """The summary calls a strategy reproduced only beyond chance: with P2 naming 3 of the 4
    options, 4 of 4 seeds in P2's set happen to a uniform preference 32 % of the time; a change
    of preference after the switch must beat the change without one (values as scipy's
    binomtest and fisher_exact give them)."""
    from ethogram_behavior_history.summary import binomial_tail, fisher_greater

    assert binomial_tail(4, 4, 0.75) == pytest.approx(0.31640625)
    assert binomial_tail(3, 3, 0.25) == pytest.approx(1 / 64)
    assert binomial_tail(0, 5, 0.3) == pytest.approx(1.0)
    assert fisher_greater(3, 4, 2, 8) == pytest.approx(0.15151515)
    assert fisher_greater(4, 4, 0, 8) == pytest.approx(1 / 495)
    assert fisher_greater(0, 4, 8, 8) == pytest.approx(1.0)
