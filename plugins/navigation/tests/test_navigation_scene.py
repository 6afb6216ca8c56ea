"""The navigation scene: Gymnasium API, P1's inputs, starts, events, determinism."""

from __future__ import annotations

import math
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import ethogram_navigation
from ethogram_navigation import GYMNASIUM_ID, NavigationEnv


@pytest.mark.parametrize("kwargs", [
    {}, {"arena": "khepera-free", "start": "random"}, {"action_type": "behavior"},
    {"arena": "khepera-free", "start": "wall_right", "max_steps": 50}])
def test_passes_the_gymnasium_env_checker(kwargs):
    env = gymnasium.make(GYMNASIUM_ID, **kwargs)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*infinity.*")  # the goal sensor's range
        check_env(env.unwrapped, skip_render_check=True)


def test_is_registered_as_an_ethogram_scene(ethogram_installed_pm):
    factory = ethogram_installed_pm.registry("scene").get("navigation")
    env = factory(robots={"khepera": 1}, arena="khepera-free")
    assert env.agent == "khepera_0"
    assert isinstance(env, NavigationEnv)


def test_observation_carries_p1_inputs():
    env = NavigationEnv(arena="khepera-goal")
    obs, _ = env.reset(seed=0)
    # the keys in the order of the documented table, after a reset and after a step
    order = ["ir", "bump", "goal", "alpha", "goal_distance", "d_left", "d_forward", "d_right"]
    assert list(obs) == order and list(env.step((0.01, 0.01))[0]) == order
    obs, _ = env.reset(seed=0)
    ir = obs["ir"]
    assert float(obs["d_left"]) == max(ir[0], ir[1])  # P1 §3.1
    assert float(obs["d_forward"]) == max(ir[2], ir[3])
    assert float(obs["d_right"]) == max(ir[4], ir[5])
    pose = env.pose
    gx, gy = 0.88, 0.88  # khepera-goal's goal region
    want = (math.atan2(gy - pose.y, gx - pose.x) - pose.theta + math.pi) % (2 * math.pi) - math.pi
    assert float(obs["alpha"]) == pytest.approx(want)
    assert float(obs["goal_distance"]) == pytest.approx(math.hypot(gx - pose.x, gy - pose.y))
    assert env.observation_space.contains(obs)


@pytest.mark.parametrize("sides", [None, {"d_left": (0, 1, 7), "d_back": (6,)}],
                         ids=["pairs", "other sides"])
def test_side_inputs_are_the_max_of_their_readings_along_a_run(sides):
    """P1's d_* (pairs of readings) take a shortcut; any other sides the general max: both
    give float64 0-d arrays equal to the max, near walls (ties at 1023 included) and away."""
    env = NavigationEnv(arena="khepera-goal", start="wall_left", max_steps=None,
                        terminate_on_bump=False, sides=sides)
    want = sides or {"d_left": (0, 1), "d_forward": (2, 3), "d_right": (4, 5)}
    rng = np.random.default_rng(2)
    obs, _ = env.reset(seed=3)
    lit = 0
    for _ in range(300):
        ir = obs["ir"].tolist()
        for key, slots in want.items():
            value = obs[key]
            assert isinstance(value, np.ndarray) and value.shape == ()
            assert value.dtype == np.float64
            assert float(value) == max(ir[i] for i in slots), key
        lit += any(ir)
        obs, *_ = env.step(rng.uniform(-0.02, 0.04, 2))
    assert lit > 50  # the sensors did see the wall


def test_goal_none_makes_the_goal_region_plain_floor():
    # P1 §3.2 trains the lower agents in the goal arena, where reaching the goal means nothing
    env = NavigationEnv(arena="khepera-goal", goal=None, start=[0.88, 0.88, 0.0],
                        max_steps=None)
    obs, _ = env.reset(seed=0)
    assert float(obs["alpha"]) == 0.0 and math.isinf(float(obs["goal_distance"]))
    _, _, terminated, _, info = env.step((0.0, 0.0))
    assert not terminated and "goal" not in info["events"]


def test_random_free_start_sees_nothing_and_wall_start_sees_its_wall():
    free = NavigationEnv(arena="khepera-free", start="random")
    for seed in range(5):
        obs, _ = free.reset(seed=seed)
        assert max(float(obs[k]) for k in ("d_left", "d_forward", "d_right")) < 50
    for side, key, other in (("wall_left", "d_left", "d_right"),
                             ("wall_right", "d_right", "d_left")):
        env = NavigationEnv(arena="khepera-free", start=side)
        for seed in range(5):
            obs, _ = env.reset(seed=seed)
            assert float(obs[key]) > 100 and float(obs[other]) < 50


def test_driving_into_a_wall_bumps_and_terminates():
    env = NavigationEnv(arena="khepera-free", start=[0.5, 0.5, 0.0], max_steps=None)
    env.reset(seed=0)
    for step in range(2000):
        obs, reward, terminated, truncated, info = env.step((0.04, 0.04))
        if terminated:
            break
    assert info["events"] == ("bump",) and reward == -1.0 and obs["bump"] == 1
    assert env.pose.x > 0.9  # it reached the right-hand wall
    assert 0.45 / 0.004 < step < 0.5 / 0.0035  # 0.47 m at 4 mm per step (40 mm/s, 0.1 s)


def test_reaching_the_goal_terminates_with_the_goal_event():
    env = NavigationEnv(arena="khepera-goal", start=[0.8, 0.88, 0.0], max_steps=None)
    env.reset(seed=0)
    for _ in range(200):
        obs, reward, terminated, truncated, info = env.step((0.04, 0.04))
        if terminated:
            break
    assert "goal" in info["events"] and reward >= 1.0
    assert float(obs["goal_distance"]) < env.goal_radius == pytest.approx(0.06)


def test_behavior_actions_apply_p1_basic_behaviors():
    env = NavigationEnv(arena="khepera-free", start=[0.5, 0.5, 0.0], action_type="behavior")
    assert env.behavior_names == ethogram_navigation.KHEPERA_BEHAVIORS
    env.reset(seed=0)
    for _ in range(50):
        env.step(3)  # B4 turn on the right: (2, -2), on the spot
    pose = env.pose
    assert math.hypot(pose.x - 0.5, pose.y - 0.5) < 0.01 and pose.theta < -0.5


def test_same_seed_same_episode():
    def run():
        env = NavigationEnv(arena="khepera-free", start="random")
        obs, _ = env.reset(seed=3)
        out = []
        for _ in range(30):
            obs, *_ = env.step((0.02, 0.01))
            out.append(obs["ir"].tolist())
        return env.pose, out

    assert run() == run()


def test_truncation_and_bad_arguments():
    env = NavigationEnv(arena="khepera-free", start="random", max_steps=3)
    env.reset(seed=0)
    results = [env.step((0.0, 0.0)) for _ in range(3)]
    assert [r[3] for r in results] == [False, False, True]
    with pytest.raises(ValueError, match="action_type: 'joystick'"):
        NavigationEnv(action_type="joystick")
    with pytest.raises(ValueError, match="navigation is a single-robot scene"):
        NavigationEnv(robots={"khepera": 2})
    with pytest.raises(Exception, match="nowhere"):
        NavigationEnv(start="nowhere")
    # a body with fewer range readings than the sides name: said when built, not an IndexError
    with pytest.raises(ValueError, match=r"sides.d_forward: readings \[2, 3\] of 'ir', but "
                                         r"body 'r1' has 3 \(0 to 2\)"):
        NavigationEnv(robots={"r1": 1})


def test_rgb_array_rendering():
    env = NavigationEnv(arena="khepera-goal", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8


def test_bump_when_moving_ignores_turns_on_the_spot():
    # the robot's rim 0.1 mm from the bottom wall, facing along it
    start = [0.5, 0.0276, 0.0]
    touching = NavigationEnv(arena="khepera-free", start=start, bump_when="moving")
    touching.reset(seed=0)
    assert not any(touching.step((0.008, -0.008))[2] for _ in range(300))  # B4, on the spot
    moving = NavigationEnv(arena="khepera-free", start=[0.5, 0.0276, -1.5707963],
                           bump_when="moving")
    moving.reset(seed=0)
    assert any(moving.step((0.012, 0.012))[2] for _ in range(20))  # B1 into the wall
    with pytest.raises(ValueError, match="bump_when"):
        NavigationEnv(bump_when="sometimes")


def test_the_docs_page_is_the_module_docstring():
    from pathlib import Path

    import ethogram_navigation.navigation_v0 as module

    page = Path(__file__).resolve().parents[3] / "docs" / "scenes" / "navigation.md"
    if not page.is_file():  # an installed copy of the plugin, outside the repository
        pytest.skip("docs/scenes/navigation.md is not next to this plugin")
    text = page.read_text(encoding="utf-8")
    assert module.__doc__.strip() in text


@pytest.mark.parametrize("arena", ["khepera-goal", "khepera-free"])
def test_free_space_test_skips_far_obstacles_without_changing_a_decision(arena):
    """Random and wall starts reject places near obstacles: the test skips the obstacles
    out of reach, and must decide as testing every one of them does."""
    env = NavigationEnv(arena=arena)
    rng = np.random.default_rng(0)

    def every_obstacle(x, y, clearance):
        r = env.body.radius + clearance
        for obstacle in env.arena.obstacles:
            shape = obstacle.shape
            if shape.contains(x, y) or any(
                    shape.contains(x + r * math.cos(k * math.pi / 12),
                                   y + r * math.sin(k * math.pi / 12)) for k in range(24)):
                return False
        return True

    decisions = set()
    for _ in range(3000):
        x, y = rng.uniform(0, env.arena.width), rng.uniform(0, env.arena.height)
        clearance = rng.choice([0.0, 0.01, 0.05])
        want = every_obstacle(x, y, clearance)
        assert env._free(x, y, clearance, skip_walls=True) == want, (x, y, clearance)
        decisions.add(want)
    assert decisions == {True, False}
