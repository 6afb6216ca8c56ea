"""Pushing a block with the Pioneer's front cradle: it keeps the block through the turns the
forager makes, and the forager delivers in the pens where blocks lie by walls and dividers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ethogram import Command
from ethogram_foraging import foraging_v0
from ethogram_foraging.behaviors import WHEEL_BASE, Avoidance, Homing
from ethogram_foraging.drive import build_controllers, run_episode
from ethogram_pioneer import PIONEER_CRADLE, PioneerBody
from ethogram_world2d import World
from ethogram_world2d.testing import box_arena


HOMING, AVOIDANCE = Homing(), Avoidance()


def push_and_turn(v: float, w: float, seconds: float, seed: int = 0, **body_kw) -> tuple:
    """Push a block 2 s straight, then drive an arc (``v`` m/s, ``w`` rad/s) for ``seconds``;
    the block's centre in the robot's frame at the end, and the angle turned."""
    arena = box_arena(8.0, 8.0, blocks=[{"name": "b", "x": 2.0, "y": 4.0, "w": 0.15,
                                         "h": 0.15, "mass": 0.3, "friction": 0.4}])
    world = World(arena)
    world.add_robot("p", PioneerBody(latency=0.0, **body_kw), (1.4, 4.0, 0.0))
    world.reset(seed)
    for _ in range(20):
        world.step([Command(0.25, 0.25)])
    half = w * WHEEL_BASE / 2
    for _ in range(round(seconds / 0.1)):
        world.step([Command(v - half, v + half)])
    robot, block = world.pose("p"), world.block_pose(0)
    dx, dy = block.x - robot.x, block.y - robot.y
    c, s = math.cos(robot.theta), math.sin(robot.theta)
    return c * dx + s * dy, -s * dx + c * dy, robot.theta


def in_cradle(x: float, y: float) -> bool:
    return 0.25 < x < 0.4 and abs(y) < 0.1


@pytest.mark.parametrize(("v", "w"), [
    (HOMING.speed, HOMING.max_turn),                  # Homing turning home at its fastest
    (AVOIDANCE.carry_speed, AVOIDANCE.carry_turn),    # Avoidance turning away with a block
    (0.25, 0.8),
])
@pytest.mark.parametrize("seed", [0, 1])
def test_the_cradle_keeps_the_block_through_a_turn(v, w, seed):
    x, y, turned = push_and_turn(v, w, seconds=4.0, seed=seed)
    assert turned > 0.9 * w * 4.0  # the robot really turned (a block does not stop it)
    assert in_cradle(x, y), (x, y)


def test_without_the_cradle_the_block_slides_off_the_flat_nose():
    x, y, _ = push_and_turn(HOMING.speed, 0.3, seconds=4.0, low_parts=())
    assert not in_cradle(x, y)
    assert in_cradle(*push_and_turn(HOMING.speed, 0.05, seconds=4.0, low_parts=())[:2])


def test_the_cradle_is_below_the_sensors_and_inside_the_side_sonars():
    body = PioneerBody()
    assert body.low_parts == PIONEER_CRADLE
    arms = [p for part in PIONEER_CRADLE for p in part]
    assert max(abs(y) for _, y in arms) < 0.18  # no wider than the body: side sonars clear
    inner = min(abs(y) for x, y in arms if x > 0.225)
    assert 0.075 < inner < 0.12  # a pocket a little wider than the 15 cm block


def test_avoidance_turns_away_with_the_block_on_an_arc_the_cradle_holds():
    avoidance = Avoidance()
    avoidance.reset(np.random.default_rng(0))
    obs = {"sonar": np.array([0.12, 0.2, 0.15, 0.15, 0.15, 2.0, 2.0], np.float32),
           "camera": np.array([[1.0, 0.0, 0.15, 0.5], [0.0, 0.0, 0.0, 0.0]], np.float32),
           "bump": 0, "block_in_front": 1, "since_drop": np.array([1e4], np.float32)}
    assert avoidance.applicable(obs)
    cmd = avoidance.command(obs)  # a wall on the left: turn right, still moving forward
    v = (cmd[0] + cmd[1]) / 2
    w = (cmd[1] - cmd[0]) / WHEEL_BASE
    assert v == pytest.approx(avoidance.carry_speed)
    assert w == pytest.approx(-avoidance.carry_turn)
    obs["block_in_front"] = 0  # without a block it turns in place, as before
    avoidance.reset(np.random.default_rng(0))
    avoidance.applicable(obs)
    cmd = avoidance.command(obs)
    assert cmd[0] + cmd[1] < 0.2 and cmd[0] > cmd[1]


@pytest.mark.parametrize(("arena", "seed"), [("pen-corners", 0), ("pen-divided", 2)])
def test_the_forager_delivers_within_minutes(arena, seed):
    # without learning (pioneer-forager); the seeds' first deliveries take 1.7 and 2.4
    # simulated minutes; the bound leaves room for small changes in the physics
    env = foraging_v0.parallel_env(arena=arena, robots={"pioneer": ("pioneer", 1)},
                                   max_cycles=3000, end_on_delivery="pioneer_0")
    episode = run_episode(env, build_controllers(env, seed=seed), seed=seed)
    assert episode.deliveries["pioneer_0"] == 1
    assert episode.cycles * env.control_period < 5 * 60


def test_the_delivery_figure_tiles_the_frames_before_the_first_delivery(tmp_path):
    from ethogram_foraging.evidence import delivery_figure

    out = tmp_path / "delivery.png"
    cycle = delivery_figure("pen-corners", 0, out, every=2.0, frames=6, columns=3, width=120)
    assert 0 < cycle < 3000
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
