"""Figures and report from a run directory's checkpoints (the ``ethogram_figures`` hook)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ethogram import OBSERVE
from ethogram_behavior_history import BehaviorHistory
from ethogram_behavior_history.figures import (
    is_history_state,
    latest_checkpoints,
    learner_from_state,
    report,
    run_figures,
)
from ethogram_behavior_history.streams import feed

pytest.importorskip("matplotlib")

STREAMS = ["S3 A2 S4 H3 A1 H2", "S20 A1 F3 A2 S2 H2", "S2 A3 R2 A1 S2 H3 A2 H3",
           "S5 A1 T2 S1 A1 S3 H4"]


def learned(seed: int, trials: int) -> BehaviorHistory:
    learner = BehaviorHistory()
    learner.bind((OBSERVE, "follow_side", "rest", "turn_randomly"))
    learner.reset(np.random.default_rng(seed))
    for k in range(trials):
        learner.begin_trial(k)
        feed(learner, STREAMS[(k * 7 + seed) % len(STREAMS)])
        learner.end_trial({})
    return learner


@pytest.fixture
def run_dir(tmp_path):
    """A run directory as the runner writes it: checkpoints every 5 trials, two seeds."""
    d = tmp_path / "run"
    (d / "checkpoints").mkdir(parents=True)
    (d / "metadata.json").write_text("{}")
    for seed in (0, 1):
        for trial in (4, 9, 11):
            state = learned(seed, trial + 1).state_dict()
            data = {"seed": seed, "trial": trial,
                    "learners": {"pioneer_0": {"history": state}, "r1_0": {}}}
            (d / "checkpoints" / f"seed-{seed}-trial-{trial}.json").write_text(json.dumps(data))
    return d


def test_latest_checkpoint_per_seed(run_dir):
    found = latest_checkpoints(run_dir)
    assert {s: p.name for s, p in found.items()} == {0: "seed-0-trial-11.json",
                                                     1: "seed-1-trial-11.json"}


def test_hook_draws_figures_and_report(run_dir, tmp_path, ethogram_installed_pm):
    out = tmp_path / "figures"
    results = ethogram_installed_pm.hook.ethogram_figures(run_dir=run_dir, out_dir=out,
                                                          metadata={})
    written = [p for r in results if r for p in r]
    names = sorted(p.name for p in written if "behavior-history" in p.name)
    assert names == ["behavior-history-homing-first-junction.png", "behavior-history-homing-nodes.png",
                     "behavior-history-report.txt", "behavior-history-searching-first-junction.png",
                     "behavior-history-searching-nodes.png"]
    for path in written:
        assert path.stat().st_size > 0
    text = (out / "behavior-history-report.txt").read_text()
    assert "seed 0 pioneer_0 history" in text and "seed 1 pioneer_0 history" in text
    assert "Searching task tree (S)" in text and "evalGOT" in text
    assert "choices, Searching task" in text


def test_hook_ignores_runs_without_this_learner(tmp_path):
    d = tmp_path / "run"
    (d / "checkpoints").mkdir(parents=True)
    (d / "checkpoints" / "seed-0-trial-0.json").write_text(json.dumps(
        {"seed": 0, "trial": 0, "learners": {"a": {"q": {"table": [1, 2]}}}}))
    assert run_figures(d, tmp_path / "out") is None
    assert run_figures(tmp_path / "nothing", tmp_path / "out") is None


def test_restored_learner_reports_the_same(run_dir):
    original = learned(0, 12)
    records = json.loads(json.dumps(original.records()))  # as the runner writes them out
    state = json.loads(json.dumps(original.state_dict()))
    assert is_history_state(state)
    assert state["unsent"] == []  # the trace and log left through records()
    assert report(learner_from_state(state, original.options)) != report(original)
    restored = learner_from_state(state, original.options, records)
    assert report(restored) == report(original)
    assert "(2 observe TM" in report(original)


def test_figures_count_task_trials_and_say_so(tmp_path, monkeypatch):
    import ethogram_behavior_history.figures as figures

    drawn = []
    monkeypatch.setattr(figures, "_save", lambda fig, path: drawn.append(fig) or path)
    learner = learned(0, 6)
    logs = {"run": learner.trial_log("S")}
    run_trials = len({r["run_trial"] for r in logs["run"]})
    figures.plot_nodes(logs, tmp_path / "n.png", task="S")
    figures.plot_first_junction(logs, tmp_path / "j.png", task="S")
    for fig in drawn:
        assert fig.axes[0].get_xlabel().startswith("task trial (one period of the searching")
        note = " ".join(t.get_text() for t in fig.texts)
        assert f"{len(logs['run'])} searching task trials in {run_trials} run trials" in note
