"""The Khepera body and B1..B5 against Davesne & Barret (1999), sec. 3.1 and Table 1."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ethogram import BehaviorKind, Command
from ethogram.testing import check_behavior, check_body, check_registered
from ethogram_khepera import (
    BASIC_BEHAVIORS,
    KHEPERA_IR_ANGLES,
    KheperaBody,
    MoveForward,
    units_to_command,
)
from ethogram_world2d import Arena, World
from ethogram_world2d.testing import box_arena, check_observations_fit

NAMES = ["khepera_move_forward", "khepera_move_left", "khepera_move_right",
         "khepera_turn_left", "khepera_turn_right"]


def test_body_and_behaviors_are_registered(ethogram_installed_pm):
    pm = ethogram_installed_pm
    assert pm.bodies.by_plugin("khepera") == ["khepera"]
    assert pm.behaviors.by_plugin("khepera") == NAMES
    check_registered(pm, "body", "khepera")
    for name in NAMES:
        check_registered(pm, "behavior", name)


def test_dimensions_and_speed_are_the_papers():
    body = KheperaBody()
    check_body(KheperaBody)
    assert body.radius * 2 == pytest.approx(0.055)  # 55 mm diameter
    assert body.max_wheel_speed == pytest.approx(0.040)  # 10 units = about 40 mm/s
    assert units_to_command(10, -10) == Command(0.04, -0.04)
    sensors = body.sensors()
    assert list(sensors) == ["ir", "bump", "goal"]
    assert sensors["ir"].space.shape == (8,) and sensors["ir"].space.high[0] == 1023


@pytest.mark.parametrize(("cls", "units", "symbol"), [
    (BASIC_BEHAVIORS[0], (3, 3), "1"), (BASIC_BEHAVIORS[1], (2, 0), "2"),
    (BASIC_BEHAVIORS[2], (0, 2), "3"), (BASIC_BEHAVIORS[3], (2, -2), "4"),
    (BASIC_BEHAVIORS[4], (-2, 2), "5"),
])
def test_basic_behaviors_are_table_1(cls, units, symbol):
    check_behavior(cls)
    behavior = cls()
    assert cls.kind is BehaviorKind.BASIC and cls.symbol == symbol
    assert behavior.command({}) == units_to_command(*units)
    assert behavior.command({}) is behavior.command({})  # allocation-free
    assert behavior.applicable({})


def test_ir_sensor_angles_follow_the_numbering_of_fig_5():
    rim = [p for p, _ in KHEPERA_IR_ANGLES]
    assert rim[:6] == sorted(rim[:6], reverse=True)  # s1 left ... s6 right
    assert rim[0] == 90 and rim[5] == -90
    assert all(abs(a) == 180 for _, a in KHEPERA_IR_ANGLES[6:])  # s7, s8 look backwards


def quiet_khepera(pose, arena=None):
    world = World(arena or box_arena(1.0, 1.0))
    world.add_robot("k", KheperaBody(ir_noise=0.0, ir_noise_abs=0.0, wheel_noise=0.0), pose)
    world.reset(0)
    return world


def test_front_sensors_read_a_wall_two_centimetres_ahead():
    nose = 0.0275 * math.cos(math.radians(10))
    world = quiet_khepera((1.0 - 0.02 - nose, 0.5, 0.0))
    ir = world.observe()["k"]["ir"]
    assert ir[2] == ir[3] == 384.0  # d_forward = max(s3, s4)
    assert ir[0] == ir[5] == 0.0 and ir[6] == ir[7] == 0.0
    assert 0 < ir[1] == ir[4] < 384.0  # the diagonals see it farther away
    assert np.array_equal(ir, world.observe(reference=True)["k"]["ir"])


def test_left_wall_shows_on_s1_and_s2():
    side = 0.0275
    world = quiet_khepera((0.5, 1.0 - 0.015 - side, 0.0))
    ir = world.observe()["k"]["ir"]
    assert ir[0] > 500 and ir[1] > 0 and max(ir[2:]) == 0.0  # d_left = max(s1, s2)


def test_b1_drives_at_twelve_millimetres_per_second_and_bumps():
    world = quiet_khepera((0.3, 0.5, 0.0))
    forward = MoveForward().command({})
    for _ in range(100):
        world.step([forward])
    assert world.pose("k").x == pytest.approx(0.3 + 0.012 * 10.0, abs=1e-9)
    world.set_pose("k", (1.0 - 0.0275 - 0.0005, 0.5, 0.0))
    world.step([forward])
    assert world.observe()["k"]["bump"] == 1 and "bump" in world.events("k")


def test_goal_bearing_in_the_goal_arena(ethogram_installed_pm):
    arena = Arena.named("khepera-goal", ethogram_installed_pm)
    world = World(arena)
    world.add_robot("k", KheperaBody(), "start")
    obs = world.reset(0)["k"]
    start, goal = arena.start("start"), arena.region("goal").shape
    alpha = math.atan2(goal.y - start.y, goal.x - start.x) - start.theta
    assert obs["goal"][0] == pytest.approx(alpha, abs=1e-6)
    assert obs["goal"][1] == pytest.approx(math.hypot(goal.x - start.x, goal.y - start.y))


@pytest.mark.parametrize("arena", ["khepera-free", "khepera-goal"])
def test_observations_fit_the_observation_space(ethogram_installed_pm, arena):
    check_observations_fit(KheperaBody(), Arena.named(arena, ethogram_installed_pm), "near_wall",
                           Command(0.04, 0.03))
