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


def test_set_up_learners_tell_situations_apart_in_a_short_run(ethogram_installed_pm, tmp_path):
    """What set-up changes, from one short trial of the demo: q_learning with the shipped
    discretiser visits several states (before, with the default one-state discretiser, it and
    three other learners gave identical numbers), and activates alternatives by its own
    choice, while no learning never does."""
    import attrs

    from ethogram.runner import rundir, run_experiment
    from ethogram.runner.compare import swap_learner

    pm = ethogram_installed_pm
    spec = ExperimentSpec.from_toml(DEMO, pm)
    group, point = find_point(spec, None)
    _serving, _rejected, used = candidates(spec, pm, group, point, ["q_learning"])
    states, chosen = {}, {}
    for name in ("q_learning", None):
        swapped = swap_learner(spec, pm, group, point, name, used.get(name))
        out = tmp_path / str(name)
        run_experiment(attrs.evolve(swapped, max_cycles=400), pm, out, seeds=[0], trials=1)
        checkpoint = next((out / "checkpoints").glob("*.json"))
        learners = rundir.read_json(checkpoint)["learners"]["pioneer_0"]
        states[name] = [entry[0] for entry in learners["history"]["q"]] if learners else []
        chosen[name] = [e["option"] for e in rundir.read_jsonl(out / rundir.EVENTS)
                        if e.get("learner") == "history"]
    assert len(states["q_learning"]) >= 2 and len(set(map(str, states["q_learning"]))) >= 2
    assert chosen["q_learning"] and not chosen[None]
