"""Every component of the plugin passes the kernel's conformance checks; the envs pass
Gymnasium's checker and are reachable by Gymnasium id and by scene name."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import ethogram_reinforcement
from ethogram.spec import RobotSpec
from ethogram.testing import build_default, check_arbiter, check_learner, check_registered
from ethogram_reinforcement import (
    GYMNASIUM_IDS,
    HybridQ,
    LionLearner,
    ModularQ,
    QMergingArbiter,
    StatisticalPlanner,
)

LEARNERS = ["q_learning", "monolithic_q", "lion", "modular_q", "hybrid_q", "lec_q", "lbw_q",
            "statistical_planner"]
SCENES = ["block_stacking", "multigoal_grid", "grid_world"]


ROBOTS = ["pioneer-modular-q", "pioneer-q-learning", "pioneer-statistical"]


def test_plugin_registers_everything(reinforcement_pm):
    assert reinforcement_pm.learners.by_plugin("reinforcement") == sorted(LEARNERS)
    assert reinforcement_pm.robots.by_plugin("reinforcement") == ROBOTS
    assert reinforcement_pm.arbiters.by_plugin("reinforcement") == ["q_merging"]
    assert reinforcement_pm.scenes.by_plugin("reinforcement") == sorted(SCENES)


@pytest.mark.parametrize("name", LEARNERS)
def test_learner_conforms(reinforcement_pm, name):
    check_registered(reinforcement_pm, "learner", name)


def test_arbiter_conforms(reinforcement_pm):
    check_registered(reinforcement_pm, "arbiter", "q_merging")


@pytest.mark.parametrize("name", SCENES)
def test_scene_conforms(reinforcement_pm, name):
    check_registered(reinforcement_pm, "scene", name)
    env = reinforcement_pm.scenes.get(name)()
    check_env(env, skip_render_check=True)


@pytest.mark.parametrize("name", ROBOTS)
def test_robot_specs_parse_and_use_this_plugins_learners(reinforcement_pm, name):
    """The Pioneer forager specs (their behaviours come from ethogram-foraging, which this
    plugin does not depend on, so they are parsed here, not built)."""
    check_registered(reinforcement_pm, "robot", name)
    spec = RobotSpec.from_toml(reinforcement_pm.robots.get(name))
    (ref, options, when), = spec.learners.values()
    assert when == "maintenance" and "observe" in options
    learner = ref.build(reinforcement_pm, "learner")
    learner.bind(options)
    learner.reset(np.random.default_rng(0))
    pioneer = {"block_in_front": 0, "camera": np.zeros((2, 4)), "sonar": np.full(7, 2.0),
               "bump": 0, "since_drop": np.array([1e4])}
    assert learner.choose(pioneer) in options


@pytest.mark.parametrize("merge", ["nearest_neighbour", "greatest_mass", "lann"])
@pytest.mark.parametrize("cls", [ModularQ, HybridQ])
def test_every_merging_strategy_conforms(cls, merge):
    check_learner(lambda: cls(merge=merge, **cls.conformance_params()))


def test_hybrid_arbiter_conforms():
    arbiter, behaviors, observations = QMergingArbiter.conformance_case()
    hybrid = QMergingArbiter(goals=["food", "water"], goal_values=[1.0, 1.0], hybrid=True,
                             merge="greatest_mass", state=[["x", [0.5]]])
    check_arbiter(hybrid, behaviors, observations)


@pytest.mark.parametrize("params", [{"suppress": False}, {"non_lion_rule": "own_error"},
                                    {"cycle": 0}])
def test_lion_variants_conform(params):
    check_learner(lambda: LionLearner(**LionLearner.conformance_params(), **params),
                  LionLearner.conformance_options())


@pytest.mark.parametrize("tie_break", ["random", "upper", "likelihood", "specific"])
def test_planner_tie_breaks_conform(tie_break):
    check_learner(lambda: StatisticalPlanner(tie_break=tie_break,
                                             **StatisticalPlanner.conformance_params()))


@pytest.mark.parametrize("env_id", sorted(GYMNASIUM_IDS))
def test_gymnasium_ids(env_id):
    assert ethogram_reinforcement.register() is None  # idempotent
    env = gymnasium.make(env_id)
    check_env(env.unwrapped)
    obs, _info = env.reset(seed=3)
    again, _info = env.reset(seed=3)
    assert np.all(np.asarray(obs["position"] if isinstance(obs, dict) else obs)
                  == np.asarray(again["position"] if isinstance(again, dict) else again))


@pytest.mark.parametrize("env_id", sorted(GYMNASIUM_IDS))
def test_same_seed_same_episode(env_id):
    def rollout():
        env = gymnasium.make(env_id)
        env.reset(seed=11)
        env.action_space.seed(5)
        out = []
        for _ in range(60):
            obs, r, term, trunc, _ = env.step(env.action_space.sample())
            out.append((str(obs), r, term, trunc))
            if term or trunc:
                env.reset()
        return out

    assert rollout() == rollout()


def test_default_learners_build():
    for cls in (ModularQ, HybridQ, LionLearner):
        assert build_default(cls).describe()
