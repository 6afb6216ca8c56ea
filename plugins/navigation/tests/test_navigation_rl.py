"""Navigation-v0's options for RL libraries: vector observations, unit actions, shaped reward,
the registration's horizon, copies."""

from __future__ import annotations

import copy
import math
import pickle
import re
from pathlib import Path

import gymnasium
import numpy as np
import pytest
from ethogram.testing import check_scene_copies
from ethogram_navigation import GYMNASIUM_ID, HORIZON, NavigationEnv
from ethogram_navigation._rl import SHAPING_GAMMA, horizon
from ethogram_world2d.geodesic import DistanceField

PAGE = Path(__file__).parents[3] / "docs" / "scenes" / "navigation.md"


@pytest.fixture(scope="module")
def vector_env():
    return NavigationEnv(observation="vector", action_scale="unit", reward="shaped")


def test_vector_observation_is_a_finite_flat_box(vector_env):
    space = vector_env.observation_space
    assert isinstance(space, gymnasium.spaces.Box) and space.shape == (14,)
    assert np.all(np.isfinite(space.low)) and np.all(np.isfinite(space.high))
    obs, _ = vector_env.reset(seed=0)
    assert space.contains(obs)
    obs, *_ = vector_env.step(vector_env.action_space.sample())
    assert space.contains(obs)


def test_the_documented_layout_is_the_layout(vector_env):
    """The table of docs/scenes/navigation.md lists every element in order."""
    text = PAGE.read_text()
    section = text[text.index("### Vector observation"):]
    rows = re.findall(r"^\| (\d+) \| ``([^`]+)`` \|", section, flags=re.M)
    assert [int(i) for i, _ in rows] == list(range(len(rows)))
    assert tuple(name for _, name in rows) == vector_env._rl.layout.names()


def test_unit_actions_drive_at_top_speed():
    env = NavigationEnv(action_scale="unit")
    native = NavigationEnv()
    assert env.action_space == gymnasium.spaces.Box(-1, 1, (2,), np.float32)
    for e in (env, native):
        e.reset(seed=3)
    a, *_ = env.step(np.array([1.0, 1.0]))
    b, *_ = native.step(native.action_space.high)
    np.testing.assert_array_equal(a["ir"], b["ir"])
    assert env.pose == native.pose


def test_shaping_is_potential_based():
    """Shaped minus sparse reward is gamma * phi(s') - phi(s), phi = -(way to the goal)."""
    shaped = NavigationEnv(reward="shaped")
    sparse = NavigationEnv()
    field = shaped._rl.field
    rng = np.random.default_rng(0)
    shaped.reset(seed=1)
    sparse.reset(seed=1)
    phi = -field(shaped.pose.x, shaped.pose.y)
    for _ in range(40):
        action = rng.uniform(0.0, 0.04, 2)
        _o, r1, t1, _tr, _i = shaped.step(action)
        _o, r0, t0, _tr, _i = sparse.step(action)
        nxt = -field(shaped.pose.x, shaped.pose.y)
        assert r1 - r0 == pytest.approx(SHAPING_GAMMA * nxt - phi, abs=1e-12)
        phi = nxt
        if t1 or t0:
            break


def test_the_potential_goes_round_the_walls():
    env = NavigationEnv()
    field = DistanceField(env.arena, env._goal_point, env.body.radius)
    start = env._default_pose()
    straight = math.dist((start.x, start.y), env._goal_point)
    assert field(start.x, start.y) > straight + 0.1  # the L-shaped wall is in the way
    gx, gy = env._goal_point
    assert field(gx, gy) < 2 * field.cell  # bilinear between the cells around it


def test_registration_gives_the_documented_horizon():
    import ethogram_navigation  # noqa: F401 - registers the id

    assert gymnasium.spec(GYMNASIUM_ID).max_episode_steps == HORIZON
    assert abs(horizon(NavigationEnv()) - HORIZON) <= 0.05 * HORIZON


def test_make_by_module_needs_no_import():
    env = gymnasium.make(f"ethogram_navigation:{GYMNASIUM_ID}", observation="vector")
    assert env.observation_space.shape == (14,)


def test_bad_options_name_the_option():
    with pytest.raises(ValueError, match="observation: 'flat'; use one of 'dict', 'vector'"):
        NavigationEnv(observation="flat")
    with pytest.raises(ValueError, match="reward: 'shaped' needs a goal"):
        NavigationEnv(goal=None, reward="shaped")


@pytest.mark.parametrize("kwargs", [{"observation": "vector", "action_scale": "unit",
                                     "reward": "shaped"},
                                    {"observation": "vector", "action_type": "behavior"}],
                         ids=["vector-unit-shaped", "vector-behavior"])
def test_copies_run_the_same_episodes(kwargs):
    check_scene_copies(lambda: NavigationEnv(**kwargs), "navigation", steps=15)


def test_a_copy_must_be_reset_before_it_steps(vector_env):
    vector_env.reset(seed=0)
    other = copy.deepcopy(vector_env)
    with pytest.raises(RuntimeError, match=r"call reset\(\) before step\(\)"):
        other.step(np.zeros(2))
    again = pickle.loads(pickle.dumps(vector_env))
    assert again.reset(seed=0)[0].shape == (14,)
