"""The reproduction commands run end to end and write their tables and figures; from short
runs, the qualitative results the pages report hold."""

from __future__ import annotations

import pytest

from ethogram_reinforcement.experiments import __main__ as cli
from ethogram_reinforcement.experiments import aliasing, multigoal, planning, social


@pytest.mark.parametrize("module, kwargs, files", [
    (aliasing, {"seeds": 2, "trials": 10, "eval_every": 10, "learners": ("q", "lion")},
     ["aliasing.md", "aliasing.png"]),
])
def test_experiment_writes_outputs(tmp_path, module, kwargs, files):
    module.run(out=tmp_path, **kwargs)
    _written(tmp_path, files)


def _written(out, files):
    for name in files:
        assert (out / name).stat().st_size > 100
    assert "Command: `python -m ethogram_reinforcement.experiments" in (
        out / files[0]).read_text()


def test_planning_sets_tighten_around_the_best_action_from_a_short_run(tmp_path):
    """P3 §2, qualitatively, from 2 seeds x 200 pulls: the non-dominated set starts as every
    action (intervals [0, 1]), shrinks as evidence comes in, always holds the best action (p =
    0.8) and is the set recomputed from the raw counts."""
    result = planning.run(seeds=2, pulls=200, out=tmp_path)
    _written(tmp_path, ["planning.md", "planning.png"])
    for run in result["runs"]:
        assert run["set_size"][0] == 5 and run["set_size"][-1] < 5
        assert all(run["best_in"]) and all(run["agrees"])
        assert run["width"] == sorted(run["width"], reverse=True)


def test_an_external_critic_learns_faster_than_plain_q_from_a_short_run(tmp_path):
    """P3 §5, qualitatively, from 2 seeds on 5x5 and 7x7 grids: with a mentor's reward (LEC)
    the greedy policy follows an optimal path after fewer steps than plain Q-learning, at every
    size (the page's full run: 20 seeds, up to 30x30)."""
    import numpy as np

    result = social.run(seeds=2, sizes=(5, 7), max_trials=30, out=tmp_path)
    _written(tmp_path, ["social.md", "social.png"])
    steps = result["steps"]
    assert np.all(np.median(steps["lec"], axis=0) < np.median(steps["q"], axis=0))


def test_multigoal_writes_outputs(tmp_path):
    multigoal.run(seeds=2, steps=800, window=400, out=tmp_path, cluster_steps=300)
    assert (tmp_path / "multigoal.md").read_text().count("|") > 40
    assert (tmp_path / "multigoal_learning.png").exists()
    assert (tmp_path / "multigoal_cluster.png").exists()


def test_cli_runs_one_experiment(tmp_path, capsys):
    assert cli.main(["planning", "--seeds", "2", "--pulls", "100", "--out", str(tmp_path)]) == 0
    assert "planning:" in capsys.readouterr().out
