"""foraging_v0's options for RL libraries: one vector space for every agent, unit actions,
potential-based shaping, copies (SuperSuit and Ray copy the scene)."""

from __future__ import annotations

import math
import re
from pathlib import Path

import gymnasium
import numpy as np
import pytest
from ethogram.testing import check_scene_copies
from ethogram_foraging import foraging_v0
from ethogram_foraging._rl import HOME_WEIGHT, ROBOT_WEIGHT, SHAPING_GAMMA

PAGE = Path(__file__).parents[3] / "docs" / "scenes" / "foraging.md"
ONE = {"pioneer": ("pioneer", 1)}


def test_every_agent_has_one_finite_vector_space():
    env = foraging_v0.parallel_env(observation="vector", action_scale="unit")
    space = env.observation_space("pioneer_0")
    assert all(env.observation_space(a) == space for a in env.possible_agents)
    assert isinstance(space, gymnasium.spaces.Box) and space.shape == (18,)
    assert np.all(np.isfinite(space.low)) and np.all(np.isfinite(space.high))
    assert all(env.action_space(a) == env.action_space("r1_0") for a in env.possible_agents)
    obs, _ = env.reset(seed=0)
    for _ in range(5):
        obs, *_ = env.step({a: env.action_space(a).sample() for a in env.agents})
    assert all(space.contains(o) for o in obs.values())


def test_the_documented_layout_is_the_layout():
    env = foraging_v0.parallel_env(observation="vector")
    text = PAGE.read_text()
    section = text[text.index("### Vector observation"):]
    rows = re.findall(r"^\| (\d+) \| `([^`]+)`[^|]*\| `([^`]+)`", section, flags=re.M)
    assert [int(i) for i, _p, _r in rows] == list(range(18))
    assert tuple(p for _i, p, _r in rows) == env._rl.layouts["pioneer_0"].names()
    assert tuple(r for _i, _p, r in rows) == env._rl.layouts["r1_0"].names()


def test_shaping_is_potential_based():
    shaped = foraging_v0.parallel_env(arena="pen-corners", robots=ONE, reward="shaped")
    sparse = foraging_v0.parallel_env(arena="pen-corners", robots=ONE)
    shaped.reset(seed=2)
    sparse.reset(seed=2)

    def phi(env):
        pose = env.world.pose_array
        x0, y0, x1, y1 = env._home.bounds()
        best = math.inf
        for j, state in enumerate(env._block_state):
            if not state:
                bx, by = pose[1 + j][:2]
                home = math.hypot(max(x0 - bx, 0, bx - x1), max(y0 - by, 0, by - y1))
                best = min(best, ROBOT_WEIGHT * math.dist(pose[0][:2], (bx, by))
                           + HOME_WEIGHT * home)
        return -best

    before = phi(shaped)
    rng = np.random.default_rng(0)
    for _ in range(30):
        action = {"pioneer_0": rng.uniform(0.0, 0.6, 2)}
        r1 = shaped.step(action)[1]["pioneer_0"]
        r0 = sparse.step(action)[1]["pioneer_0"]
        after = phi(shaped)
        assert r1 - r0 == pytest.approx(SHAPING_GAMMA * after - before, abs=1e-9)
        before = after


def test_action_repeat_is_that_many_periods_of_one_action():
    """One step of ``action_repeat=5`` = five steps of the same behavior: the same poses, the
    rewards summed, the events in order; the shaping taken once, over the whole step."""
    kwargs = {"arena": "pen-corners", "robots": ONE, "action_type": "behavior",
              "max_cycles": 200, "reward": "shaped"}
    single = foraging_v0.parallel_env(**kwargs)
    held = foraging_v0.parallel_env(action_repeat=5, **kwargs)
    single.reset(seed=4)
    held.reset(seed=4)
    rng = np.random.default_rng(1)
    steps = 0
    while held.agents:
        action = {"pioneer_0": int(rng.integers(8))}
        before, delivered = held._rl.potential[0], held.deliveries[0]
        _o, reward, _t, truncated, info = held.step(action)
        events: tuple[str, ...] = ()
        for _ in range(5):
            _o, _r, _t, _tr, one = single.step(action)
            events += one["pioneer_0"]["events"]
        np.testing.assert_array_equal(held.world.pose_array, single.world.pose_array)
        assert info["pioneer_0"]["events"] == events
        after = held._rl.potential[0]
        sparse = held.reward_delivery * (held.deliveries[0] - delivered)
        assert reward["pioneer_0"] == pytest.approx(sparse + SHAPING_GAMMA * after - before,
                                                    abs=1e-9)
        steps += 1
    assert steps == 40 and truncated["pioneer_0"] and not single.agents


def test_action_repeat_must_be_a_positive_integer():
    with pytest.raises(ValueError, match="action_repeat: expected a positive integer"):
        foraging_v0.parallel_env(action_repeat=0)


def test_unit_actions_are_scaled_per_body():
    env = foraging_v0.parallel_env(action_scale="unit")
    got = env._rl.actions({"pioneer_0": [1.0, -1.0], "r1_0": [1.0, 0.0]})
    np.testing.assert_allclose(got["pioneer_0"], [0.6, -0.6], rtol=1e-6)
    np.testing.assert_allclose(got["r1_0"], [0.25, 0.0], rtol=1e-6)


@pytest.mark.parametrize("kwargs", [
    {"action_type": "behavior", "robots": {"pioneer": ("pioneer", 2), "r1": ("r1", 1)}},
    {"observation": "vector", "action_scale": "unit", "reward": "shaped"},
], ids=["behavior", "vector-unit-shaped"])
def test_copies_run_the_same_episodes(kwargs):
    check_scene_copies(lambda: foraging_v0.parallel_env(max_cycles=40, **kwargs), "foraging", 15)


def test_supersuit_takes_the_vector_scene_as_it_is():
    ss = pytest.importorskip("supersuit", reason="SuperSuit is in the dev dependency group")
    env = foraging_v0.parallel_env(observation="vector", action_scale="unit", reward="shaped",
                                   max_cycles=30)
    venv = ss.concat_vec_envs_v1(ss.pettingzoo_env_to_vec_env_v1(env), 2, num_cpus=0)
    obs, _ = venv.reset(seed=0)
    assert obs.shape == (10, 18)
    obs, rew, term, trunc, _ = venv.step(np.zeros((10, 2), np.float32))
    assert obs.shape == (10, 18) and rew.shape == (10,)
    venv.close()
