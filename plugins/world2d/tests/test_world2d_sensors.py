"""Sensor readings pinned at known geometry: exact in noise-free mode, statistical with noise."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ethogram import Command
from ethogram_world2d import (
    BlobCamera,
    ContactSensor,
    FloorSensor,
    GoalBearingSensor,
    InfraredSensor,
    OdometrySensor,
    SonarSensor,
    World,
)
from ethogram_world2d.models import ir_response
from ethogram_world2d.testing import ProbeBody, box_arena


def one_robot(sensors, pose, arena=None, radius=0.005, **world_kw):
    world = World(arena or box_arena(), **world_kw)
    world.add_robot("r", ProbeBody(mounted=sensors, radius=radius, wheel_noise=0.0), pose)
    world.reset(0)
    return world


QUIET_IR = dict(mounts=[(0.0, 0.0, 0.0)], noise_rel=0.0, noise_abs=0.0)


@pytest.mark.parametrize(("distance", "expected"), [
    (0.005, 1023.0),  # closer than 1 cm: saturated (Davesne & Barret 1999, sec. 3.1)
    (0.01, 1023.0),
    (0.02, 384.0),  # 1023 (1/0.02 - 1/0.05) / (1/0.01 - 1/0.05) = 383.6
    (0.03, 171.0),  # 170.5
    (0.045, 28.0),  # 28.4
    (0.06, 0.0),  # beyond 5 cm: nothing
    (0.5, 0.0),
])
def test_infrared_reads_the_documented_curve(distance, expected):
    world = one_robot({"ir": InfraredSensor(**QUIET_IR)}, (2.0 - distance, 1.0, 0.0))
    for obs in (world.observe(), world.observe(reference=True)):
        assert obs["r"]["ir"][0] == expected


def test_infrared_is_monotone_over_its_range():
    values = [ir_response(d, 0.01, 0.05, 1023, 0, 0, 0) for d in np.linspace(0.005, 0.06, 60)]
    assert values[0] == 1023 and values[-1] == 0
    assert all(a >= b for a, b in zip(values, values[1:], strict=False))


def test_infrared_noise_has_the_documented_spread():
    world = one_robot({"ir": InfraredSensor(mounts=[(0.0, 0.0, 0.0)], noise_rel=0.1,
                                            noise_abs=2.0)}, (1.98, 1.0, 0.0))
    readings = []
    for _ in range(1500):
        world.step([Command(0.0, 0.0)])
        readings.append(world.observe()["r"]["ir"][0])
    readings = np.array(readings)
    assert abs(readings.mean() - 383.6) < 4.0
    assert abs(readings.std() - (0.1 * 383.6 + 2.0)) < 4.0
    assert np.all(readings == np.round(readings))  # integer A/D counts


def test_infrared_sees_a_wall_off_axis_and_not_behind():
    mounts = [(0.0, 0.0, math.pi / 2), (0.0, 0.0, -math.pi / 2)]
    world = one_robot({"ir": InfraredSensor(mounts=mounts, noise_rel=0, noise_abs=0)},
                      (1.0, 1.98, 0.0))
    left, right = world.observe()["r"]["ir"]
    assert left == 384.0 and right == 0.0


QUIET_SONAR = dict(beam_rays=1, noise_sd=0.0, miss_prob=0.0)


@pytest.mark.parametrize(("distance", "expected"), [(1.0, 1.0), (0.4, 0.4), (0.1, 0.15)])
def test_sonar_reads_metres_and_clips_at_the_blanking_distance(distance, expected):
    world = one_robot({"s": SonarSensor(mounts=[(0.0, 0.0, 0.0)], **QUIET_SONAR)},
                      (2.0 - distance, 1.0, 0.0))
    assert world.observe()["r"]["s"][0] == pytest.approx(expected, abs=1e-6)


def test_sonar_without_echo_reads_its_range():
    world = one_robot({"s": SonarSensor(mounts=[(0.0, 0.0, 0.0)], r_max=0.5, **QUIET_SONAR)},
                      (1.0, 1.0, 0.0))
    assert world.observe()["r"]["s"][0] == pytest.approx(0.5)


def test_a_range_sensor_without_a_finite_range_is_refused():
    # a beam is walked out until its nearest hit: an endless ray could never be done
    with pytest.raises(ValueError, match="s: a ray's length must be a finite distance"):
        one_robot({"s": SonarSensor(mounts=[(0.0, 0.0, 0.0)], r_max=math.inf)},
                  (1.0, 1.0, 0.0)).observe()


def test_sonar_beam_width_catches_off_axis_obstacles():
    arena = box_arena(4.0, 4.0, obstacles=[
        {"shape": "circle", "x": 1.0 + 0.8 * math.cos(0.2618), "y": 2.0 + 0.8 * math.sin(0.2618),
         "radius": 0.03}])
    wide = SonarSensor(mounts=[(0.0, 0.0, 0.0)], beam_width=math.radians(30), beam_rays=3,
                       noise_sd=0.0, miss_prob=0.0)
    narrow = SonarSensor(mounts=[(0.0, 0.0, 0.0)], **QUIET_SONAR)
    world = one_robot({"wide": wide, "narrow": narrow}, (1.0, 2.0, 0.0), arena)
    obs = world.observe()["r"]
    assert obs["narrow"][0] == pytest.approx(3.0)  # straight to the far wall
    assert obs["wide"][0] == pytest.approx(0.77, abs=0.01)  # the pillar, 15 degrees off axis


def test_sonar_misses_echoes_at_the_documented_rate():
    world = one_robot({"s": SonarSensor(mounts=[(0.0, 0.0, 0.0)], beam_rays=1, noise_sd=0.0,
                                        miss_prob=0.3)}, (1.0, 1.0, 0.0))
    missed = 0
    for _ in range(2000):
        world.step([Command(0.0, 0.0)])
        missed += world.observe()["r"]["s"][0] == pytest.approx(5.0)
    assert abs(missed / 2000 - 0.3) < 0.04


def camera_world(camera, pose=(0.5, 1.0, 0.0), obstacles=()):
    arena = box_arena(blocks=[{"name": "b", "x": 1.5, "y": 1.5, "w": 0.15, "h": 0.15}],
                      landmarks=[{"name": "h", "class": "home", "x": 1.5, "y": 0.6}],
                      obstacles=list(obstacles))
    return one_robot({"cam": camera}, pose, arena, radius=0.1)


EXACT = dict(bearing_noise=0.0, distance_noise=0.0, miss={})


def test_camera_reports_bearing_distance_and_width_per_class():
    world = camera_world(BlobCamera(**EXACT))
    reading = world.observe()["r"]["cam"]
    assert reading.shape == (2, 4) and reading.dtype == np.float32
    seen, bearing, dist, width = reading[0]  # block
    assert seen == 1.0
    assert bearing == pytest.approx(math.atan2(0.5, 1.0), abs=1e-6)
    assert dist == pytest.approx(math.hypot(1.0, 0.5), abs=1e-6)
    assert width == pytest.approx(2 * math.asin(0.075 / math.hypot(1.0, 0.5)), abs=1e-6)
    seen, bearing, dist, _ = reading[1]  # home landmark
    assert seen == 1.0 and bearing == pytest.approx(math.atan2(-0.4, 1.0), abs=1e-6)


def test_camera_field_of_view_and_range():
    narrow = camera_world(BlobCamera(fov=math.radians(50), **EXACT)).observe()["r"]["cam"]
    assert narrow[0, 0] == 0.0 and narrow[1, 0] == 1.0  # block at 26.6 deg, home at -21.8
    short = camera_world(BlobCamera(range=1.1, **EXACT)).observe()["r"]["cam"]
    assert short[0, 0] == 0.0 and short[1, 0] == 1.0  # block 1.118 m away, home 1.077 m
    behind = camera_world(BlobCamera(**EXACT), pose=(0.5, 1.0, math.pi)).observe()["r"]["cam"]
    assert not behind[:, 0].any()
    assert not behind.any()  # unseen rows are all zeros


def test_camera_is_occluded_by_obstacles():
    wall = {"shape": "box", "x": 1.0, "y": 1.25, "w": 0.05, "h": 0.2}
    reading = camera_world(BlobCamera(**EXACT), obstacles=[wall]).observe()["r"]["cam"]
    assert reading[0, 0] == 0.0 and reading[1, 0] == 1.0
    ref = camera_world(BlobCamera(**EXACT), obstacles=[wall]).observe(reference=True)["r"]
    assert ref["cam"][0, 0] == 0.0


def test_camera_misses_blocks_at_the_papers_rate():
    world = camera_world(BlobCamera(bearing_noise=0.0, distance_noise=0.0))  # P2 defaults
    seen = np.zeros(2)
    for _ in range(2000):
        world.step([Command(0.0, 0.0)])
        seen += world.observe()["r"]["cam"][:, 0]
    missed = 1 - seen / 2000
    assert abs(missed[0] - 0.2) < 0.04  # blocks missed up to 20 % (Michaud & Mataric 1998)
    assert abs(missed[1] - 0.1) < 0.03  # home under 10 %


def test_contact_fires_on_the_arc_that_touches():
    sensors = {"front": ContactSensor(arc=math.radians(90)),
               "back": ContactSensor(bearing=math.pi, arc=math.radians(90)),
               "all": ContactSensor()}
    world = one_robot(sensors, (1.0, 1.0, 0.0), radius=0.1)
    assert world.observe()["r"] == {"front": 0, "back": 0, "all": 0}
    for _ in range(40):
        world.step([Command(0.3, 0.3)])
    obs = world.observe()["r"]
    assert obs == {"front": 1, "back": 0, "all": 1}
    assert world.touching("r") == (("wall", -1),)


def test_floor_darkness_under_the_mount():
    arena = box_arena(regions=[
        {"name": "tile", "kind": "dark", "shape": "box", "x": 1.5, "y": 1.0, "w": 0.4, "h": 0.4},
        {"name": "grey", "kind": "floor", "darkness": 0.6, "shape": "circle", "x": 0.5,
         "y": 1.0, "radius": 0.2}])
    sensors = {"front": FloorSensor(mount=(0.1, 0.0), noise_sd=0.0),
               "centre": FloorSensor(noise_sd=0.0)}
    world = one_robot(sensors, (1.25, 1.0, 0.0), arena, radius=0.1)
    assert world.observe()["r"]["front"][0] == 1.0
    assert world.observe()["r"]["centre"][0] == 0.0
    world.set_pose("r", (0.5, 1.0, 0.0))
    assert world.observe()["r"]["centre"][0] == pytest.approx(0.6)
    assert world.robot_regions("r") == ("grey",)


def test_goal_bearing_is_the_angle_between_heading_and_goal():
    arena = box_arena(regions=[{"name": "goal", "kind": "goal", "shape": "circle", "x": 1.5,
                                "y": 1.5, "radius": 0.1}])
    world = one_robot({"goal": GoalBearingSensor()}, (0.5, 0.5, 0.0), arena)
    alpha, dist = world.observe()["r"]["goal"]
    assert alpha == pytest.approx(math.pi / 4) and dist == pytest.approx(math.sqrt(2))
    world.set_pose("r", (0.5, 0.5, math.pi / 2))
    assert world.observe()["r"]["goal"][0] == pytest.approx(-math.pi / 4)
    no_goal = one_robot({"goal": GoalBearingSensor()}, (0.5, 0.5, 0.0))
    assert list(no_goal.observe()["r"]["goal"]) == [0.0, np.inf]


def test_odometry_tracks_the_pose_exactly_without_noise_and_drifts_with_it():
    sensors = {"exact": OdometrySensor(distance_noise=0.0, rotation_noise=0.0),
               "noisy": OdometrySensor(distance_noise=0.1, rotation_noise=0.1)}
    world = one_robot(sensors, (0.5, 0.5, 0.0), radius=0.05)
    for _ in range(30):
        world.step([Command(0.1, 0.15)])
    pose = world.pose("r")
    obs = world.observe()["r"]
    assert obs["exact"] == pytest.approx([pose.x, pose.y, pose.theta], abs=2e-4)
    assert not np.allclose(obs["noisy"], obs["exact"], atol=1e-4)
    assert np.allclose(obs["noisy"], obs["exact"], atol=0.1)
