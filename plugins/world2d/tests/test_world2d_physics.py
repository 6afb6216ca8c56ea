"""Driving, pushing, bumping, latency, freezes and determinism."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ethogram import Command
from ethogram_world2d import ContactSensor, InfraredSensor, World
from ethogram_world2d.models import ir_response
from ethogram_world2d.testing import ProbeBody, box_arena


def world_with(pose=(1.0, 1.0, 0.0), arena=None, **body_kw):
    body_kw.setdefault("wheel_noise", 0.0)
    world = World(arena or box_arena(3.0, 2.0))
    world.add_robot("r", ProbeBody(mounted={"bump": ContactSensor()}, **body_kw), pose)
    world.reset(0)
    return world


def test_a_free_robot_drives_straight_at_the_commanded_speed():
    world = world_with()
    for _ in range(10):
        world.step([Command(0.2, 0.2)])
    pose = world.pose("r")
    assert pose.x == pytest.approx(1.0 + 0.2 * 1.0, abs=1e-9)  # commands act at once
    assert pose.y == pytest.approx(1.0, abs=1e-6) and pose.theta == pytest.approx(0, abs=1e-6)


def test_a_turning_robot_follows_the_arc():
    world = world_with(pose=(1.5, 1.0, 0.0), wheel_base=0.2)
    v, w = 0.15, 0.5  # wheels v -+ w b / 2
    for _ in range(20):
        world.step([Command(v - w * 0.1, v + w * 0.1)])
    t = 2.0
    pose = world.pose("r")
    assert pose.theta == pytest.approx(w * t, abs=1e-9)
    assert pose.x == pytest.approx(1.5 + v / w * math.sin(w * t), abs=1e-9)  # on the arc
    assert pose.y == pytest.approx(1.0 + v / w * (1 - math.cos(w * t)), abs=1e-9)


def test_wheel_speeds_are_clipped_to_the_body_limit():
    world = world_with(max_wheel_speed=0.1)
    for _ in range(10):
        world.step([Command(5.0, 5.0)])
    assert world.pose("r").x == pytest.approx(1.1, abs=0.005)
    assert world.pose("r").x < 1.1


def test_driving_into_a_wall_stops_the_robot_and_fires_contact():
    world = world_with(pose=(2.5, 1.0, 0.0))
    events = []
    for _ in range(30):
        world.step([Command(0.3, 0.3)])
        events.append(world.events("r"))
    pose = world.pose("r")
    assert pose.x == pytest.approx(3.0 - 0.1, abs=0.005)  # the wall at x = 3 stops it
    assert world.observe()["r"]["bump"] == 1
    assert sum("bump" in e for e in events) == 1  # the contact began once
    assert world.touching("r") == (("wall", -1),)
    for _ in range(5):
        world.step([Command(-0.3, -0.3)])
    assert world.observe()["r"]["bump"] == 0 and world.touching("r") == ()


def test_low_parts_collide_but_sensors_look_over_them():
    # a plough 15 cm ahead of a 10 cm robot: the wall stops the plough, the bumper touches
    plough = (((0.05, -0.1), (0.25, -0.1), (0.25, 0.1), (0.05, 0.1)),)
    world = world_with(pose=(2.3, 1.0, 0.0), low_parts=plough)
    for _ in range(30):
        world.step([Command(0.3, 0.3)])
    assert world.pose("r").x == pytest.approx(3.0 - 0.25, abs=0.005)
    assert world.touching("r") == (("wall", -1),)
    other = World(box_arena(3.0, 2.0))
    other.add_robot("r", ProbeBody(mounted={"ir": InfraredSensor(mounts=[(0.1, 0.0, 0.0)],
                                                                 d_max=0.5)},
                                   low_parts=plough, wheel_noise=0.0), (1.0, 1.0, 0.0))
    other.add_robot("s", ProbeBody(mounted={"ir": InfraredSensor(mounts=[(0.1, 0.0, 0.0)],
                                                                 d_max=0.5, noise_rel=0.0,
                                                                 noise_abs=0.0)},
                                   wheel_noise=0.0), (1.6, 1.0, math.pi))
    other.reset(0)
    # s looks at r: its ray passes over r's plough (0.25 m ahead of r) to r's body at 0.1 m
    seen = other.observe()["s"]["ir"][0]
    assert seen == ir_response(1.5 - 1.1, 0.01, 0.5, 1023.0, 0.0, 0.0, 0.0)
    assert seen == other.observe(reference=True)["s"]["ir"][0]


def test_pushing_moves_a_block_and_it_stops_when_no_longer_pushed():
    arena = box_arena(3.0, 2.0, blocks=[{"name": "b", "x": 1.5, "y": 1.0, "mass": 0.3,
                                         "friction": 0.4}])
    world = world_with(pose=(1.0, 1.0, 0.0), arena=arena, mass=5.0)
    events = []
    for _ in range(30):
        world.step([Command(0.25, 0.25)])
        events.append(world.events("r"))
    block = world.block_pose(0)
    assert block.x > 1.5 + 0.35  # 0.75 m of driving, 0.325 m of it before the contact
    assert abs(block.y - 1.0) < 0.05
    assert any("block_contact" in e for e in events)
    assert ("block", 0) in world.touching("r")
    for _ in range(10):
        world.step([Command(-0.2, -0.2)])
    rest = world.block_pose(0).x
    for _ in range(10):
        world.step([Command(0.0, 0.0)])
    assert world.block_pose(0).x == pytest.approx(rest, abs=1e-3)  # floor friction stops it


def test_a_weak_robot_cannot_push_a_heavy_block():
    arena = box_arena(3.0, 2.0, blocks=[{"name": "b", "x": 1.5, "y": 1.0, "mass": 50.0,
                                         "friction": 0.8}])
    world = world_with(pose=(1.0, 1.0, 0.0), arena=arena, mass=1.0)
    for _ in range(20):
        world.step([Command(0.25, 0.25)])
    assert world.block_pose(0).x == pytest.approx(1.5, abs=0.01)


def test_move_block_and_regions():
    arena = box_arena(3.0, 2.0, blocks=[{"name": "b", "x": 1.5, "y": 1.0}], regions=[
        {"name": "home", "kind": "home", "shape": "box", "x": 0.3, "y": 0.3, "w": 0.6,
         "h": 0.6}])
    world = world_with(pose=(2.5, 1.5, 0.0), arena=arena)
    assert world.block_regions(0) == ()
    world.move_block(0, (0.3, 0.3, 0.0))
    assert world.block_regions(0) == ("home",)
    assert world.regions_at(0.1, 0.1) == ("home",) and world.region_kinds_at(2, 2) == ()


def test_latency_delays_commands_by_whole_control_periods():
    world = world_with(latency=0.2)
    world.step([Command(0.2, 0.2)])
    world.step([Command(0.2, 0.2)])
    assert world.pose("r").x == pytest.approx(1.0, abs=1e-9)  # still the initial stops
    world.step([Command(0.2, 0.2)])
    assert world.pose("r").x > 1.01


def test_freezes_hold_the_last_command():
    world = world_with(freeze_rate=1000.0, freeze_duration=1.0)  # freezes at once, 10 periods
    world.step([Command(0.2, 0.2)])  # the freeze starts: holds the initial stop
    for _ in range(5):
        world.step([Command(0.2, 0.2)])
    assert world.pose("r").x == pytest.approx(1.0, abs=1e-9)


def run(seed, steps=60, noise=0.05):
    arena = box_arena(3.0, 2.0, blocks=[{"name": "b", "x": 1.5, "y": 1.0}])
    world = World(arena)
    for i in range(3):
        world.add_robot(f"r{i}", ProbeBody(mounted={"bump": ContactSensor()},
                                           wheel_noise=noise), (0.5 + 0.8 * i, 0.6, 0.5 * i))
    world.reset(seed)
    rng = np.random.default_rng(99)
    trajectory = []
    for _ in range(steps):
        world.step([Command(*rng.uniform(-0.1, 0.3, 2)) for _ in range(3)])
        trajectory.append(world.pose_array.copy())
    return np.array(trajectory), world.snapshot()


def test_same_seed_gives_bit_identical_trajectories():
    (a, snap_a), (b, snap_b) = run(3), run(3)
    assert np.array_equal(a, b)
    assert snap_a == snap_b
    c, _ = run(4)
    assert not np.array_equal(a, c)  # the seed drives the wheel noise


def test_reset_restarts_the_episode_identically():
    arena = box_arena(3.0, 2.0, blocks=[{"name": "b", "x": 1.5, "y": 1.0}])
    world = World(arena)
    world.add_robot("r", ProbeBody(), (1.0, 1.0, 0.0))
    runs = []
    for _ in range(2):
        world.reset(5)
        for _ in range(20):
            world.step([Command(0.3, 0.28)])
        runs.append(world.pose_array.copy())
    assert np.array_equal(runs[0], runs[1]) and world.steps == 20


def test_bad_commands_are_refused_with_the_robot_named():
    world = world_with()
    with pytest.raises(ValueError, match="robot 'r': non-finite"):
        world.step([Command(math.nan, 0.0)])
    with pytest.raises(KeyError, match="unknown robots"):
        world.step({"nobody": Command(0, 0)})
    with pytest.raises(ValueError, match="expected 1 commands"):
        world.step([])
    with pytest.raises(ValueError, match="pairs"):
        world.step([(1.0, 2.0, 3.0)])
    fresh = World(box_arena())
    with pytest.raises(RuntimeError, match="reset"):
        fresh.step([])


def test_reset_poses_apply_to_one_episode():
    arena = box_arena(3.0, 2.0, starts=[{"name": "s", "x": 2.0, "y": 1.0}])
    world = World(arena)
    world.add_robot("r", ProbeBody(), (1.0, 1.0, 0.0))
    world.reset(0, poses={"r": (0.5, 0.5, 1.0)})
    assert (world.pose("r").x, world.pose("r").theta) == (0.5, 1.0)
    world.reset(0, poses={"r": "s"})
    assert world.pose("r").x == 2.0
    world.reset(0)
    assert world.pose("r").x == 1.0
    with pytest.raises(KeyError, match="unknown robots"):
        world.reset(0, poses={"q": (1, 1, 0)})


def test_robots_must_start_inside_the_arena():
    world = World(box_arena(3.0, 2.0))
    with pytest.raises(ValueError, match="outside arena 'test'"):
        world.add_robot("r", ProbeBody(), (3.5, 1.0, 0.0))
    with pytest.raises(RuntimeError, match="reset"):
        world.render()


def test_commands_as_arrays():
    world = world_with()
    world.step(np.array([0.2, 0.2]))  # one robot: a (2,) action, as a Gymnasium env passes it
    world.step(np.array([[0.2, 0.2]]))
    world.step({"r": np.array([0.2, 0.2], dtype=np.float32)})
    assert world.pose("r").x == pytest.approx(1.06, abs=1e-6)
    with pytest.raises(ValueError, match="shape"):
        world.step(np.zeros((2, 2)))


def test_every_command_form_drives_the_same_trajectory():
    """A one-robot tuple of a float ``Command`` takes a shortcut; every other form goes
    through the general conversion: all must give the same trajectory, bit for bit."""
    rng = np.random.default_rng(4)
    speeds = rng.uniform(-0.3, 0.5, (60, 2))
    forms = {
        "tuple of Command": lambda l, r: (Command(float(l), float(r)),),
        "list of Command": lambda l, r: [Command(float(l), float(r))],
        "tuple of pairs": lambda l, r: ((float(l), float(r)),),
        "Command of numpy floats": lambda l, r: (Command(np.float64(l), np.float64(r)),),
        "array": lambda l, r: np.array([l, r]),
        "mapping": lambda l, r: {"r": Command(float(l), float(r))},
    }
    runs = {}
    for name, form in forms.items():
        world = world_with()
        for left, right in speeds:
            world.step(form(left, right))
        runs[name] = world.pose_array.copy()
    first = runs.pop("tuple of Command")
    assert all(np.array_equal(first, other) for other in runs.values())
    world = world_with()
    with pytest.raises(ValueError, match="robot 'r': non-finite"):
        world.step((Command(math.inf, 0.0),))
    with pytest.raises(ValueError, match="pairs of numbers"):
        world.step((Command("fast", 0.0),))
