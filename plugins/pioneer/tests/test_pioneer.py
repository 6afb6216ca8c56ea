"""The Pioneer I body against Michaud & Mataric (1998), sec. 3."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ethogram import Command
from ethogram.testing import check_body, check_registered
from ethogram_pioneer import PIONEER_SONAR_ANGLES, SENSE_ACT_DELAY, PioneerBody
from ethogram_world2d import Arena, World
from ethogram_world2d.testing import check_observations_fit


def test_registered_and_conforming(ethogram_installed_pm):
    assert ethogram_installed_pm.bodies.by_plugin("pioneer") == ["pioneer"]
    check_registered(ethogram_installed_pm, "body", "pioneer")
    check_body(PioneerBody)


def test_seven_sonars_two_sides_five_forward_camera_and_bumper():
    body = PioneerBody()
    sensors = body.sensors()
    assert list(sensors) == ["sonar", "camera", "bump"]
    sonar = sensors["sonar"]
    assert len(sonar.mounts) == 7 and sonar.space.shape == (7,)
    axes = [round(math.degrees(m[2])) for m in sonar.mounts]
    assert axes == list(PIONEER_SONAR_ANGLES) == [90, 30, 15, 0, -15, -30, -90]
    assert sensors["camera"].classes == ("block", "home")
    assert sensors["camera"].miss == {"block": 0.2, "home": 0.1}  # sec. 3
    assert body.latency == SENSE_ACT_DELAY == 0.2
    xs = [x for x, _ in body.footprint]
    ys = [y for _, y in body.footprint]
    assert max(xs) - min(xs) == pytest.approx(0.425, abs=0.03)  # about 45 cm x 36 cm
    assert max(ys) - min(ys) == pytest.approx(0.36)


def pen(name, pm, pose, **body_kw):
    world = World(Arena.named(name, pm))
    world.add_robot("p", PioneerBody(wheel_noise=0.0, sonar_miss=0.0, **body_kw), pose)
    world.reset(0)
    return world


def test_front_sonar_reads_the_distance_to_the_wall(ethogram_installed_pm):
    world = pen("pen-center", ethogram_installed_pm, (3.6576 - 1.0, 0.6, 0.0))
    sonar = world.observe()["p"]["sonar"]
    assert sonar[3] == pytest.approx(1.0 - 0.225, abs=0.05)  # noise sd 1 cm
    assert sonar[6] == pytest.approx(0.6 - 0.18, abs=0.05)  # the right side sees the wall


def test_camera_sees_the_centre_block_and_home(ethogram_installed_pm):
    arena = Arena.named("pen-center", ethogram_installed_pm)
    block = arena.blocks[0].shape
    x, y = 0.9, 0.9
    world = pen("pen-center", ethogram_installed_pm,
                (x, y, math.atan2(block.y - y, block.x - x)))
    seen = np.zeros(2)
    for _ in range(400):
        world.step([Command(0.0, 0.0)])
        seen += world.observe()["p"]["camera"][:, 0]
    assert 0.72 < seen[0] / 400 < 0.88  # blocks missed about 20 % of the time
    turned = pen("pen-center", ethogram_installed_pm, (x, y, math.radians(-135)))
    seen = np.zeros(2)
    for _ in range(400):
        turned.step([Command(0.0, 0.0)])
        seen += turned.observe()["p"]["camera"][:, 0]
    assert seen[0] == 0 and 0.84 < seen[1] / 400 < 0.96  # home missed under 10 %


def test_sense_act_latency_delays_commands_by_two_periods(ethogram_installed_pm):
    world = pen("pen-center", ethogram_installed_pm, (1.0, 2.5, 0.0))
    world.step([Command(0.3, 0.3)])
    world.step([Command(0.3, 0.3)])
    assert world.pose("p").x == pytest.approx(1.0, abs=1e-9)
    world.step([Command(0.3, 0.3)])
    assert world.pose("p").x > 1.01


def test_the_pioneer_pushes_the_block(ethogram_installed_pm):
    arena = Arena.named("pen-center", ethogram_installed_pm)
    block = arena.blocks[0].shape
    world = pen("pen-center", ethogram_installed_pm, (block.x - 0.8, block.y, 0.0))
    for _ in range(40):
        world.step([Command(0.3, 0.3)])
    assert world.block_pose(0).x > block.x + 0.3
    assert ("block", 0) in world.touching("p")


def test_freezes_are_optional_and_hold_the_last_command(ethogram_installed_pm):
    assert PioneerBody().freeze_rate == 0.0
    world = pen("pen-center", ethogram_installed_pm, (1.0, 2.5, 0.0), latency=0.0,
                freeze_rate=1000.0)
    for _ in range(5):
        world.step([Command(0.3, 0.3)])
    assert world.pose("p").x == pytest.approx(1.0, abs=1e-9)  # frozen on the initial stop


def test_observations_fit_the_observation_space(ethogram_installed_pm):
    check_observations_fit(PioneerBody(), Arena.named("pen-multi", ethogram_installed_pm),
                           "pioneer_0", Command(0.5, 0.3))


def test_the_front_cradle_meets_walls_but_the_sonars_look_over_it(ethogram_installed_pm):
    from ethogram_pioneer import PIONEER_CRADLE

    tip = max(x for part in PIONEER_CRADLE for x, _ in part)
    world = pen("pen-center", ethogram_installed_pm, (3.6576 - 0.8, 1.6, 0.0))
    before = world.observe()["p"]["sonar"][3]
    assert before == pytest.approx(0.8 - 0.225, abs=0.05)  # the wall, not the arms 10 cm ahead
    for _ in range(40):
        world.step([Command(0.3, 0.3)])
    assert world.pose("p").x == pytest.approx(3.6576 - tip, abs=0.01)  # the arms stop it
    bare = pen("pen-center", ethogram_installed_pm, (3.6576 - 0.8, 1.6, 0.0), low_parts=())
    for _ in range(40):
        bare.step([Command(0.3, 0.3)])
    assert bare.pose("p").x == pytest.approx(3.6576 - 0.225, abs=0.01)  # the nose does
