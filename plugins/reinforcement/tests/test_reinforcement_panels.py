"""The panels ``ethogram view`` shows of this plugin's learners (``ethogram_view_panels``): the
tables as heat maps over checkpoints, the greedy action marked, states labelled by feature."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ethogram.runner.view import check_panel
from ethogram_reinforcement import LionLearner, ModularQ, QLearner, StatisticalPlanner
from ethogram_reinforcement.panels import MAX_ROWS, run_panels, state_label

FEATURES = [["x", [0.5]], ["flag", []]]


def drive(learner, observations, rewards) -> None:
    learner.begin_trial(0)
    for obs, r in zip(observations, rewards, strict=True):
        learner.choose(obs)
        learner.feedback(r)
    learner.end_trial({"success": 1.0})


def write_run(tmp_path, checkpoints, resolved=None):
    run = tmp_path / "run"
    (run / "checkpoints").mkdir(parents=True)
    for trial, learners in enumerate(checkpoints):
        (run / "checkpoints" / f"seed-0-trial-{trial}.json").write_text(json.dumps(
            {"seed": 0, "trial": trial, "learners": {"bot_0": learners}}))
    return run, {"resolved": {"robots": {"bot": resolved or {}}}}


def observations(rng, n):
    return [{"x": float(rng.random()), "flag": bool(rng.random() < 0.5),
             "goal": bool(rng.random() < 0.5)} for _ in range(n)]


def test_state_labels_name_the_features_and_bins():
    assert state_label([0, 1], FEATURES) == "x<0.5 flag=1"
    assert state_label([1, 0], FEATURES) == "x>=0.5 flag=0"
    assert state_label([1], [["sonar:min", [0.4, 1.0]]]) == "sonar:min in [0.4, 1)"
    assert state_label([2, 3], None) == "[2, 3]"  # no features known: the raw state


def test_a_q_table_per_checkpoint_with_the_greedy_action_marked(tmp_path):
    rng = np.random.default_rng(0)
    q = QLearner(state=FEATURES, p=0.5)
    q.bind(("a", "b", "c"))
    q.reset(np.random.default_rng(1))
    states = []
    for _trial in range(3):
        drive(q, observations(rng, 30), rng.normal(size=30).tolist())
        states.append({"q": q.state_dict(), "other": {"format": 1}})
    params = {"learners": {"q": {"type": "q_learning", "state": FEATURES,
                                 "options": ["a", "b", "c"]}}}
    run, metadata = write_run(tmp_path, states, params)
    heat, sizes = run_panels(run, metadata)
    assert heat["kind"] == "heatmap" and heat["title"] == "Q of seed 0 bot_0 q"
    assert [v["label"] for v in heat["versions"]][0].startswith("seed 0, trial 0: ")
    last = heat["versions"][-1]
    assert last["columns"] == ["a", "b", "c"]
    table = {state_label(list(s), FEATURES): row for s, row in q.q.items()}
    assert dict(zip(last["rows"], last["values"], strict=True)) == table
    for i, row in enumerate(last["values"]):
        marked = {c for r, c in last["marks"] if r == i}
        if min(row) < max(row):
            assert marked == {j for j, v in enumerate(row) if v == max(row)}
        else:
            assert not marked
    assert last["marks"]  # the rewards made some action greedy somewhere
    assert sizes["kind"] == "series" and sizes["lines"][0]["y"][-1] == len(q.q)
    for panel in (heat, sizes):
        check_panel(panel, "reinforcement")


def test_modular_lion_and_planner_tables(tmp_path):
    rng = np.random.default_rng(2)
    modular = ModularQ(state=FEATURES, goals=["goal"])
    lion = LionLearner(state=FEATURES, perceptual=["look"])
    planner = StatisticalPlanner(state=FEATURES)
    for learner, options in ((modular, ("a", "b")), (lion, ("look", "a", "b")),
                             (planner, ("a", "b"))):
        learner.bind(options)
        learner.reset(np.random.default_rng(3))
        drive(learner, observations(rng, 40), (rng.random(40) < 0.3).astype(float).tolist())
    # without resolved parameters the states are recognised by their own keys
    run, metadata = write_run(tmp_path, [{"m": modular.state_dict(), "l": lion.state_dict(),
                                          "s": planner.state_dict()}])
    panels = {p["title"]: p for p in run_panels(run, {})}
    assert set(panels) == {"module 0 of seed 0 bot_0 m", "Q (overt) of seed 0 bot_0 l",
                           "Qp (perceptual) of seed 0 bot_0 l", "counts of seed 0 bot_0 s",
                           "States in the tables"}
    (overt,) = panels["Q (overt) of seed 0 bot_0 l"]["versions"]
    assert overt["columns"] == ["a", "b"]
    assert panels["Qp (perceptual) of seed 0 bot_0 l"]["versions"][0]["columns"] == ["look"]
    (counts,) = panels["counts of seed 0 bot_0 s"]["versions"]
    n, s = planner.evidence((), "a")
    row = counts["rows"].index("[]")  # the event type of any situation
    assert counts["text"][row][counts["columns"].index("a")] == f"{s}/{n}"


def test_long_tables_are_cut_and_other_learners_ignored(tmp_path):
    table = [[[i], [float(i), 0.0]] for i in range(MAX_ROWS + 5)]
    run, metadata = write_run(tmp_path, [{"q": {"q": table, "options": ["a", "b"]},
                                          "h": {"tree": []}}])
    (heat, _sizes) = run_panels(run, {})
    (version,) = heat["versions"]
    assert len(version["rows"]) == MAX_ROWS and "the first 120 met shown" in version["label"]
    assert run_panels(tmp_path) is None


@pytest.mark.parametrize("hybrid", [False, True])
def test_the_merging_arbiter_s_learner_is_found_through_the_resolved_arbiter(tmp_path, hybrid):
    from ethogram_reinforcement import QMergingArbiter

    arbiter = QMergingArbiter(goals=["goal"], goal_values=[1.0], state=FEATURES, hybrid=hybrid)
    arbiter.learner.bind(("to_goal", "wander"))
    arbiter.learner.reset(np.random.default_rng(0))
    resolved = {"arbiter": {"type": "q_merging", "goals": ["goal"], "hybrid": hybrid,
                            "state": FEATURES, "learner_name": "q_merging"}}
    run, metadata = write_run(tmp_path, [{"q_merging": arbiter.learner.state_dict()}], resolved)
    titles = [p["title"] for p in run_panels(run, metadata)]
    assert titles[0] == "module goal of seed 0 bot_0 q_merging"
    assert ("monolithic Q of seed 0 bot_0 q_merging" in titles) is hybrid
