"""The learning forager in the foraging pen: robot specs, and a short version of every
configuration of the reproduction (the full runs are ``python -m
ethogram_behavior_history.reproduce``)."""

from __future__ import annotations

import attrs
import pytest

from ethogram.testing import check_registered
from ethogram_behavior_history import BehaviorHistory
from ethogram_behavior_history.reproduce import (
    CONFIGURATIONS,
    delivery_times,
    experiment,
    learners_of,
    run_configuration,
    summarise,
)

pytest.importorskip("ethogram_foraging")


@pytest.fixture(scope="module")
def pm():
    from ethogram.plugins import get_plugin_manager

    return get_plugin_manager(environ={})


@pytest.mark.parametrize("name", ["pioneer-history", "pioneer-random"])
def test_robot_specs_are_registered_and_build(pm, name):
    from ethogram.spec import RobotSpec

    check_registered(pm, "robot", name)
    controller = RobotSpec.from_toml(pm.robots.get(name)).build(pm)
    learner = controller.learners()["history"]
    assert learner.options == ("observe", "follow_side", "rest", "turn_randomly")
    if name == "pioneer-history":
        assert isinstance(learner, BehaviorHistory)
        assert learner.task_behaviors == {"searching_block": "S", "homing": "H",
                                          "drop_block": "H"}
        assert controller.decision_points[0].when == "maintenance"


@pytest.mark.parametrize("name", list(CONFIGURATIONS))
def test_every_configuration_runs_a_short_version(pm, tmp_path, name):
    config = CONFIGURATIONS[name]
    if config.switch is not None:  # bring the switch into the short run
        config = attrs.evolve(config, switch=(1, config.switch[1]))
    result = run_configuration(config, tmp_path / name, seeds=[0], trials=2, max_cycles=150,
                               pm=pm, quiet=True)
    assert result.status == "completed" and result.completed == 2
    learners = learners_of(tmp_path / name)
    assert len(learners) == config.pioneers
    for learner in learners.values():
        assert "S" in learner.trees  # every trial starts searching
        symbols = {node.symbol for tree in learner.trees.values() for node in tree.nodes()}
        # Velocity-control and Drop-block are recorded as their task's letter (P2 sec. 3)
        assert symbols <= {"S", "H", "A", "F", "R", "T", "E"}
    rows = summarise(tmp_path / name)
    assert {r["agent"] for r in rows} == {f"pioneer_{i}" for i in range(config.pioneers)}


def test_comparison_variants_run_on_the_same_seeds(pm, tmp_path):
    times = {}
    for variant in ("none", "random"):
        run_configuration("e", tmp_path / variant, seeds=[0], trials=1, max_cycles=100,
                          variant=variant, pm=pm, quiet=True)
        times[variant] = delivery_times(tmp_path / variant)
        assert summarise(tmp_path / variant) == []
    assert times["none"]["sim_time"] == times["random"]["sim_time"] == pytest.approx(10.0)


def test_experiment_spec_of_the_switch_and_the_multi_robot_configurations(pm):
    from ethogram.spec import ExperimentSpec

    d = experiment(CONFIGURATIONS["d"], seeds=[0, 1])
    assert d["schedule"] == [{"trial": 60, "scene": {"arena": "pen-divided"},
                              "note": "configuration switched to pen-divided"}]
    assert d["scene"] == {"type": "foraging", "arena": "pen-center",
                          "end_on_delivery": "pioneer_0"}
    e2 = experiment(CONFIGURATIONS["e2"], seeds=[0])
    assert e2["robots"] == {"pioneer": {"spec": "pioneer-history", "count": 2},
                            "r1": {"spec": "r1-wanderer", "count": 3}}
    assert e2["scene"]["end_on_delivery"] == "any"
    for data in (d, e2):
        ExperimentSpec.from_dict(data, pm).validate(pm)


@pytest.mark.parametrize("name", ["pioneer-history", "pioneer-random"])
def test_learning_foragers_are_the_forager_plus_a_learner(pm, name):
    """The shipped specs repeat pioneer-forager's behaviors and wiring (TOML has no include);
    this catches the day they drift apart."""
    from ethogram.spec import load_toml

    ours = load_toml(pm.robots.get(name))
    forager = load_toml(pm.robots.get("pioneer-forager"))
    for key in ("body", "behaviors", "arbiter"):
        assert ours[key] == forager[key], (
            f"{name}.toml [{key}] differs from pioneer-forager.toml's; copy it over")
    assert set(ours) - set(forager) == {"learners"}


def test_seeds_run_in_worker_processes_and_are_joined(tmp_path, capsys):
    """``reproduce --jobs 2``: one process and run directory per seed, joined into the one the
    reports read; the per-seed metrics are those of a run of the same seeds in turn."""
    import json

    from ethogram_behavior_history.reproduce import main
    from ethogram_behavior_history.seeds import run_parallel

    out = tmp_path / "runs"
    run_parallel([("c", "history")], [0, 1], out, jobs=2, trials=1, max_cycles=60,
                 report=None)
    assert (out / "c-history-seeds" / "seed-1" / "metadata.json").is_file()
    joined = [json.loads(line) for line in (out / "c-history" / "metrics.jsonl").open()]
    assert [r["seed"] for r in joined] == [0, 1]
    run_configuration("c", tmp_path / "seq", seeds=[0, 1], trials=1, max_cycles=60,
                      quiet=True)
    sequential = [json.loads(line) for line in (tmp_path / "seq" / "metrics.jsonl").open()]
    assert joined == sequential
    assert main(["c", "--seeds", "0:2", "--jobs", "0", "--out", str(out)]) == 2
    assert "error: --jobs 0" in capsys.readouterr().out
