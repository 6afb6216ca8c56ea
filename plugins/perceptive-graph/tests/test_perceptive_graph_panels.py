"""The panels ``ethogram view`` shows of perceptive-graph agents (``ethogram_view_panels``)."""

from __future__ import annotations

import json

import numpy as np

from ethogram_perceptive_graph import PerceptiveGraphLearner
from ethogram_perceptive_graph.panels import run_panels

FREE = {"d_left": 0.0, "d_forward": 0.0, "d_right": 0.0}


def test_nodes_and_blamed_failures_per_checkpoint(tmp_path, ethogram_installed_pm):
    learner = PerceptiveGraphLearner()
    learner.bind(("b1", "b2", "b4"))
    learner.reset(np.random.default_rng(0))
    run = tmp_path / "run"
    (run / "checkpoints").mkdir(parents=True)
    expected = []
    for trial in range(3):
        learner.begin_trial(trial)
        for step in range(4):  # new perceptive states, and one failure blamed per trial
            learner.choose(FREE | {"d_forward": 300.0 * step, "d_left": 300.0 * trial})
        learner.feedback(failure=True)
        state = learner.state_dict()
        expected.append((learner.summary()["nodes"], learner.failures))
        data = {"seed": 0, "trial": trial,
                "learners": {"khepera_0": {"a2": state, "other": {"format": 1}}}}
        (run / "checkpoints" / f"seed-0-trial-{trial}.json").write_text(json.dumps(data))
    nodes, failures, table = run_panels(run)
    assert nodes["kind"] == failures["kind"] == "series"
    (line,) = nodes["lines"]
    assert line["label"] == "seed 0 khepera_0 a2" and line["x"] == [0, 1, 2]
    assert line["y"] == [n for n, _f in expected] and line["y"][0] < line["y"][-1]
    assert failures["lines"][0]["y"] == [f for _n, f in expected] == [1, 2, 3]
    assert table["columns"][0] == "agent" and table["rows"][0][0] == "seed 0 khepera_0 a2"
    row = dict(zip(table["columns"], table["rows"][0], strict=True))
    assert row == {"agent": "seed 0 khepera_0 a2", **{k: learner.summary()[k]
                                                      for k in table["columns"][1:]}}
    from ethogram.runner.view import check_panel

    for result in ethogram_installed_pm.hook.ethogram_view_panels(run_dir=run, metadata={}):
        for panel in result or ():
            check_panel(panel, "perceptive_graph")
    assert run_panels(tmp_path) is None
