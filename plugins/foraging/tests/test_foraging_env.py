"""foraging_v0 follows PettingZoo exactly, and its task (deliveries, respawn, episode end) works."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pettingzoo.test import (
    api_test,
    max_cycles_test,
    parallel_api_test,
    parallel_seed_test,
    render_test,
    seed_test,
)

from ethogram import Command, Pose
from ethogram_foraging import foraging_v0
from ethogram_world2d import Arena

SMALL = {"pioneer": ("pioneer", 1), "r1": ("r1", 1)}
#: the agents are named after their bodies, ``r1_2`` included (the issue's own example);
#: PettingZoo's naming advice wants letters only before the ``_<number>`` and warns about it
R1_NAMES = pytest.mark.filterwarnings(
    "ignore:We recommend agents to be named in the format:UserWarning")


def test_parallel_api():
    parallel_api_test(foraging_v0.parallel_env(max_cycles=60), num_cycles=60)


@R1_NAMES
def test_aec_api():
    api_test(foraging_v0.env(max_cycles=40), num_cycles=40)


@R1_NAMES
def test_aec_api_behavior_actions():
    api_test(foraging_v0.env(max_cycles=30, action_type="behavior"), num_cycles=30)


def test_seeds_make_episodes_identical():
    parallel_seed_test(lambda: foraging_v0.parallel_env(max_cycles=60, robots=SMALL),
                       num_cycles=60)
    seed_test(lambda: foraging_v0.env(max_cycles=30, robots=SMALL), num_cycles=30)


def test_render(monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    render_test(lambda render_mode=None: foraging_v0.env(render_mode=render_mode, robots=SMALL,
                                                          max_cycles=20, render_width=120))


def test_max_cycles():
    max_cycles_test(foraging_v0)


def test_metadata_agents_and_spaces():
    env = foraging_v0.parallel_env()
    assert env.metadata["name"] == "foraging_v0"
    assert set(env.metadata["render_modes"]) == {"human", "rgb_array"}
    assert env.metadata["render_fps"] == 10
    assert env.possible_agents == ["pioneer_0", "pioneer_1", "r1_0", "r1_1", "r1_2"]
    for agent in env.possible_agents:
        assert env.observation_space(agent) is env.observation_space(agent)
        assert env.action_space(agent) is env.action_space(agent)
    pioneer = env.observation_space("pioneer_0")
    assert set(pioneer.spaces) == {"sonar", "camera", "bump", "block_in_front", "since_drop"}
    assert set(env.observation_space("r1_0").spaces) == {"ir", "contact", "floor"}
    assert env.action_space("pioneer_0").shape == (2,)
    assert env.action_space("r1_0").high[0] == pytest.approx(0.25)
    obs, infos = env.reset(seed=3)
    assert all(env.observation_space(a).contains(obs[a]) for a in env.agents)
    assert infos == {a: {"events": ()} for a in env.agents}


def test_behavior_actions_run_the_chosen_behavior():
    env = foraging_v0.parallel_env(action_type="behavior", robots=SMALL, arena="pen-center")
    repertoire = ("searching_block", "homing", "drop_block", "velocity_control", "avoidance",
                  "follow_side", "rest", "turn_randomly")
    assert env.action_space("pioneer_0").n == len(repertoire)
    env.reset(seed=0)
    start = env.world.pose("pioneer_0")
    rest, velocity = repertoire.index("rest"), repertoire.index("velocity_control")
    _, _, _, _, infos = env.step({"pioneer_0": rest, "r1_0": 0})
    assert infos["pioneer_0"]["behavior"] == "rest"
    for _ in range(20):
        env.step({"pioneer_0": velocity, "r1_0": 0})
    moved = env.world.pose("pioneer_0").distance_to(start)
    assert moved > 0.3, "velocity_control drives the robot forward"
    with pytest.raises(ValueError, match="behavior index 8"):
        env.step({"pioneer_0": 8, "r1_0": 0})


def _push_home_env(**kwargs):
    """A Pioneer facing home with the block on its nose, 0.5 m from the home region."""
    env = foraging_v0.parallel_env(arena="pen-center", robots={"pioneer": ("pioneer", 1)},
                                   block_places=[[1.15, 1.15]], **kwargs)
    env.reset(seed=0)
    heading = math.atan2(0.15 - 1.15, 0.15 - 1.15)
    env.world.set_pose("pioneer_0", Pose(1.15 - 0.31 * math.cos(heading),
                                         1.15 - 0.31 * math.sin(heading), heading))
    return env


def test_a_block_pushed_home_is_delivered_rewarded_and_put_back():
    env = _push_home_env(respawn_delay=2.0, reward_delivery=2.5)
    push = Command(0.25, 0.25)
    delivered_at = None
    total = 0.0
    for cycle in range(1, 80):
        _, rewards, term, trunc, infos = env.step({"pioneer_0": push})
        total += rewards["pioneer_0"]
        if "delivered" in infos["pioneer_0"]["events"]:
            delivered_at = cycle
            break
    assert delivered_at is not None, "pushing the block into home delivers it"
    assert total == 2.5
    assert "home" in env.world.block_regions(0)
    assert not any(term.values()) and not any(trunc.values())
    for _ in range(10):
        env.step({"pioneer_0": Command(-0.2, -0.2)})
    assert "home" in env.world.block_regions(0), "it stays home for respawn_delay"
    env.world.set_pose("pioneer_0", Pose(1.3, 1.5, 0.0))  # standing on the start place...
    for _ in range(15):
        env.step({"pioneer_0": Command(0.0, 0.0)})
    assert "home" in env.world.block_regions(0), "...delays the respawn"
    env.world.set_pose("pioneer_0", Pose(3.0, 3.0, 0.0))
    env.step({"pioneer_0": Command(0.0, 0.0)})
    assert env.world.block_pose(0).distance_to(Pose(1.15, 1.15)) < 1e-6, "back at its start"
    assert env.deliveries == [1]


def test_a_block_is_delivered_once_per_trip_home():
    """Taking a delivered block out of home and in again before it is put back counts nothing
    (a policy crossing the boundary back and forth cannot farm deliveries); the next trip
    home, after the block is back at its start, counts again."""
    env = _push_home_env(respawn_delay=3.0)
    push = Command(0.25, 0.25)
    for _ in range(80):
        env.step({"pioneer_0": push})
        if env.deliveries == [1]:
            break
    assert env.deliveries == [1]
    inside = env.world.block_pose(0)
    for _ in range(5):  # out of home and back in, pushed by the robot each time
        env.world.move_block(0, Pose(1.15, 1.15, 0.0))
        env.step({"pioneer_0": push})
        env.world.move_block(0, inside)
        _, rewards, _, _, infos = env.step({"pioneer_0": push})
        assert "delivered" not in infos["pioneer_0"]["events"] and rewards["pioneer_0"] == 0
    assert env.deliveries == [1]
    env.world.set_pose("pioneer_0", Pose(3.0, 3.0, 0.0))
    for _ in range(40):  # respawn_delay: back at its start
        env.step({"pioneer_0": Command(0.0, 0.0)})
    assert env.world.block_pose(0).distance_to(Pose(1.15, 1.15)) < 1e-6
    heading = math.atan2(0.15 - 1.15, 0.15 - 1.15)
    env.world.set_pose("pioneer_0", Pose(1.15 - 0.31 * math.cos(heading),
                                         1.15 - 0.31 * math.sin(heading), heading))
    for _ in range(80):
        env.step({"pioneer_0": push})
        if env.deliveries == [2]:
            break
    assert env.deliveries == [2]


def test_end_on_delivery_ends_the_episode():
    env = _push_home_env(end_on_delivery="pioneer_0")
    for _ in range(80):
        _, _, term, _, infos = env.step({"pioneer_0": Command(0.25, 0.25)})
        if term["pioneer_0"]:
            break
    assert term == {"pioneer_0": True}
    assert "delivered" in infos["pioneer_0"]["events"]
    assert env.agents == []


def test_random_respawn_puts_the_block_at_a_free_place():
    env = _push_home_env(respawn="random", respawn_delay=0.5)
    for _ in range(80):
        _, _, _, _, infos = env.step({"pioneer_0": Command(0.25, 0.25)})
        if "delivered" in infos["pioneer_0"]["events"]:
            break
    for _ in range(10):
        env.step({"pioneer_0": Command(0.0, 0.0)})
    block = env.world.block_pose(0)
    assert "home" not in env.world.block_regions(0)
    assert block.distance_to(env.world.pose("pioneer_0")) > 0.4


def test_wedged_block_is_rescued():
    env = foraging_v0.parallel_env(arena="pen-center", robots={"pioneer": ("pioneer", 1)},
                                   rescue_after=1.0)
    env.reset(seed=0)
    env.world.move_block(0, Pose(3.5, 3.2))
    for _ in range(15):
        env.step({"pioneer_0": Command(0.0, 0.0)})
    assert env.world.block_pose(0).distance_to(Pose(1.8288, 1.6764)) < 1e-6
    assert env.rescues == 1
    env.world.move_block(0, Pose(2.6, 2.4))  # in the open: an experimenter leaves it there
    for _ in range(15):
        env.step({"pioneer_0": Command(0.0, 0.0)})
    assert env.world.block_pose(0).distance_to(Pose(2.6, 2.4)) < 1e-6
    assert env.rescues == 1


def test_block_memory_and_task_events():
    env = foraging_v0.parallel_env(arena="pen-center", robots={"pioneer": ("pioneer", 1)},
                                   block_places=[[2.0, 2.0]])
    obs, _ = env.reset(seed=1)
    env.world.set_pose("pioneer_0", Pose(1.4, 2.0, 0.0))
    events = []
    for _ in range(40):
        obs, _, _, _, infos = env.step({"pioneer_0": Command(0.2, 0.2)})
        events += infos["pioneer_0"]["events"]
    assert obs["pioneer_0"]["block_in_front"] == 1
    assert infos["pioneer_0"]["task"] == "home"
    assert "task_home" in events and "block_acquired" in events
    for _ in range(20):
        obs, _, _, _, infos = env.step({"pioneer_0": Command(-0.25, -0.25)})
        events += infos["pioneer_0"]["events"]
    assert obs["pioneer_0"]["block_in_front"] == 0
    assert "task_search" in events and "block_lost" in events
    assert obs["pioneer_0"]["since_drop"][0] == pytest.approx(1e4), "a loss far from home is no drop"


def test_snapshot_replays_without_touching_the_simulation():
    env = foraging_v0.parallel_env(robots=SMALL, render_width=160)
    env.reset(seed=0)
    for _ in range(5):
        env.step({a: env.action_space(a).sample() for a in env.agents})
    snap = env.snapshot()
    poses = env.world.pose_array.copy()
    frame = env.render_snapshot(snap, {"pioneer_0": "S"})
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[1] == 160
    assert np.array_equal(poses, env.world.pose_array)
    assert set(snap["block_in_front"]) == {"pioneer_0"}


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"arena": "pen-nowhere"}, "pen-nowhere"),
    ({"action_type": "joystick"}, "action_type"),
    ({"respawn": "elsewhere"}, "respawn"),
    ({"end_on_delivery": "pioneer_9"}, "end_on_delivery"),
    ({"max_cycles": 0}, "max_cycles"),
    ({"block_places": [[1, 1], [2, 2]]}, "block_places"),
    ({"render_mode": "ansi"}, "render_mode"),
])
def test_bad_arguments_say_what_and_how(kwargs, message):
    with pytest.raises(Exception, match=message):
        foraging_v0.parallel_env(**kwargs)


def test_actions_for_unknown_agents_are_refused():
    env = foraging_v0.parallel_env(robots=SMALL)
    env.reset(seed=0)
    with pytest.raises(KeyError, match="pioneer_7"):
        env.step({"pioneer_7": Command(0.1, 0.1)})


def test_supersuit_vectorised_steps():
    ss = pytest.importorskip("supersuit")
    from gymnasium.spaces import flatten, flatten_space

    env = foraging_v0.parallel_env(robots={"pioneer": ("pioneer", 2)}, max_cycles=100)
    # Dict observations -> one flat Box per agent, as RL libraries want them
    env = ss.observation_lambda_v0(env, lambda obs, space: flatten(space, obs),
                                   lambda space: flatten_space(space))
    vec = ss.pettingzoo_env_to_vec_env_v1(env)
    vec = ss.concat_vec_envs_v1(vec, 2, num_cpus=0, base_class="gymnasium")
    obs, _ = vec.reset(seed=0)
    assert obs.shape[0] == 4
    rng = np.random.default_rng(0)
    total = 0
    for _ in range(300):
        actions = rng.uniform(-0.6, 0.6, size=(4, 2)).astype(np.float32)
        obs, rewards, term, trunc, _ = vec.step(actions)
        assert np.all(np.isfinite(obs))
        total += 1
    assert total == 300
    vec.close()


def test_documentation_page_is_the_module_docstring():
    from pathlib import Path

    page = Path(__file__).resolve().parents[3] / "docs" / "scenes" / "foraging.md"
    if not page.is_file():
        pytest.skip("not in the repository checkout")
    text = page.read_text(encoding="utf-8")
    first, rest = foraging_v0.__doc__.split("\n\n", 1)
    assert first.strip() in text and rest.strip() in text, (
        "docs/scenes/foraging.md is out of date: regenerate it from foraging_v0's docstring")
    for heading in ("## Description", "## Agents", "## Observation space", "## Action space",
                    "## Rewards", "## Episode end", "## Arguments", "## Version history"):
        assert heading in text


def test_state():
    from pettingzoo.test import state_test

    state_test(foraging_v0.env(robots=SMALL, max_cycles=20),
               foraging_v0.parallel_env(robots=SMALL, max_cycles=20))


def test_a_block_pushed_into_any_home_of_several_is_delivered():
    homes = [{"name": f"home_{k}", "kind": "home", "shape": "circle", "x": x, "y": y,
              "radius": 0.35} for k, (x, y) in enumerate(((0.5, 0.5), (3.5, 2.5)))]
    arena = Arena.from_dict({"arena": {"name": "two-homes", "width": 4.0, "height": 3.0},
                             "regions": homes,
                             "blocks": [{"name": "block_0", "x": 2.9, "y": 1.9}]})
    env = foraging_v0.parallel_env(arena=arena, robots={"pioneer": ("pioneer", 1)})
    env.reset(seed=0)
    heading = math.atan2(2.5 - 1.9, 3.5 - 2.9)  # at the second home, away from the first
    env.world.set_pose("pioneer_0", Pose(2.9 - 0.31 * math.cos(heading),
                                         1.9 - 0.31 * math.sin(heading), heading))
    for _ in range(60):
        _, rewards, _, _, infos = env.step({"pioneer_0": Command(0.25, 0.25)})
        if "delivered" in infos["pioneer_0"]["events"]:
            break
    assert "delivered" in infos["pioneer_0"]["events"] and rewards["pioneer_0"] == 1.0
    assert env.world.block_regions(0) == ("home_1",) and env.deliveries == [1]


def test_the_many_blocks_home_test_agrees_with_the_plain_one():
    env = foraging_v0.parallel_env(arena="swarm-32", robots={"r1": ("r1", 4)})
    env.reset(seed=0)
    world = env.world
    n = len(world.robots)
    for j in range(0, len(world.blocks), 7):  # some blocks into (and onto the rim of) homes
        home = env._homes[j % len(env._homes)]
        world.move_block(j, (home.x + home.radius * (j % 3) / 2.5, home.y, 0.0))
    env._pose = world.pose_array.tolist()
    many = env._blocks_home()
    assert len(many) > 20
    env.MANY_BLOCKS = 10**9
    assert env._blocks_home() == many
    assert many == [j for j in range(len(world.blocks))
                    if "home" in world.region_kinds_at(*world.pose_array[n + j][:2])]
