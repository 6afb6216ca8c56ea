"""``ethogram compare`` on the foraging demo: every learner runs with what it ships for the
scene (issue: a comparison in which most contestants cannot see the state is not one)."""

from __future__ import annotations

from pathlib import Path

from ethogram.runner.compare import candidates, find_point
from ethogram.spec import ExperimentSpec

DEMO = Path(__file__).resolve().parents[1] / "docs" / "examples" / "demo.toml"


def test_every_reinforcement_learner_is_set_up_to_learn_or_says_why(ethogram_installed_pm):
    ethogram_pm = ethogram_installed_pm
    spec = ExperimentSpec.from_toml(DEMO, ethogram_pm)
    group, point = find_point(spec, None)
    serving, rejected, used = candidates(spec, ethogram_pm, group, point)
    for name in ("q_learning", "monolithic_q", "lion", "modular_q", "hybrid_q",
                 "statistical_planner"):
        assert name in serving, rejected.get(name)
        assert used[name]["state"], name          # a discretiser, not the one-state default
    for name in ("modular_q", "hybrid_q", "monolithic_q"):
        assert used[name]["goals"] == ["block_in_front"]
    assert "goals" not in used["q_learning"]   # monolithic_q = its state x the goal bit
    assert used["behavior_history"] == {}        # the spec's own learner keeps the spec's
    assert "no external critic" in rejected["lec_q"]
    assert "no watched transitions" in rejected["lbw_q"]
    assert "it needs other inputs" in rejected["perceptive_graph"]
