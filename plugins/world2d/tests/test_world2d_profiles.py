"""The physics profiles: the swarm profile's force drive against the reference joints."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from ethogram import Command
from ethogram.errors import SpecError
from ethogram_world2d import Arena, ContactSensor, World
from ethogram_world2d.physics import PROFILES, Physics
from ethogram_world2d.testing import ProbeBody, box_arena

PROFILE_NAMES = tuple(PROFILES)


def robots_world(physics, arena, poses, seed=0, **body_kw):
    body_kw.setdefault("wheel_noise", 0.05)
    world = World(arena, physics=physics)
    for i, pose in enumerate(poses):
        world.add_robot(f"r{i}", ProbeBody(mounted={"bump": ContactSensor()}, **body_kw), pose)
    world.reset(seed)
    return world


def trajectory(world, steps=40, seed=1):
    rng = np.random.default_rng(seed)
    n = len(world.robots)
    out = []
    for _ in range(steps):
        world.step(rng.uniform(-0.1, 0.3, (n, 2)))
        out.append(world.pose_array.copy())
    return np.array(out)


def test_robots_that_touch_nothing_move_bit_for_bit_alike_under_both_drives():
    arena = box_arena(12.0, 12.0)
    poses = [(2.0 + 3.0 * i, 6.0, 0.4 * i) for i in range(4)]  # too far apart to meet
    worlds = [robots_world(p, arena, poses, latency=0.2) for p in ("reference", "swarm")]
    a, b = (trajectory(w) for w in worlds)
    assert np.array_equal(a, b)
    assert all(max(w.contact_counts()) == 0 for w in worlds)
    for key in ("bump",):
        assert np.array_equal(worlds[0].observe_arrays()[key], worlds[1].observe_arrays()[key])


@pytest.mark.parametrize("physics", PROFILE_NAMES)
def test_a_wall_stops_the_robot_under_either_drive(physics):
    world = robots_world(physics, box_arena(3.0, 2.0), [(2.5, 1.0, 0.0)], wheel_noise=0.0)
    for _ in range(30):
        world.step([Command(0.3, 0.3)])
    assert world.pose("r0").x == pytest.approx(3.0 - 0.1, abs=0.005)  # radius 0.1
    assert world.touching("r0") == (("wall", -1),)


@pytest.mark.parametrize("physics", PROFILE_NAMES)
def test_a_pushed_block_slides_and_a_heavy_one_does_not(physics):
    light = box_arena(3.0, 2.0, blocks=[{"name": "b", "x": 1.5, "y": 1.0, "mass": 0.3,
                                         "friction": 0.4}])
    world = robots_world(physics, light, [(1.0, 1.0, 0.0)], wheel_noise=0.0, mass=5.0)
    for _ in range(30):
        world.step([Command(0.25, 0.25)])
    assert world.block_pose(0).x > 1.5 + 0.35
    world.step([Command(-0.2, -0.2)])  # the robot backs off: friction stops the block
    rest = []
    for _ in range(5):
        world.step([Command(0.0, 0.0)])
        rest.append(world.block_pose(0).x)
    assert max(rest) - min(rest) < 1e-3
    heavy = box_arena(3.0, 2.0, blocks=[{"name": "b", "x": 1.5, "y": 1.0, "mass": 50.0,
                                         "friction": 0.8}])
    world = robots_world(physics, heavy, [(1.0, 1.0, 0.0)], wheel_noise=0.0, mass=1.0)
    for _ in range(20):
        world.step([Command(0.25, 0.25)])
    assert world.block_pose(0).x == pytest.approx(1.5, abs=0.01)


def test_the_force_drive_pushes_a_block_slower_and_converges_with_sub_steps():
    # the documented deviation (physics.py): the block's friction and the robot's drive act
    # before the contact is solved, so each sub-step the pair shares momentum anew
    arena = box_arena(4.0, 2.0, blocks=[{"name": "b", "x": 1.5, "y": 1.0, "mass": 0.5,
                                         "friction": 0.5}])
    ratio = {}
    for substeps in (2, 8):
        moved = {}
        for physics in PROFILE_NAMES:
            world = World(arena, physics=physics, substeps=substeps)
            world.add_robot("r", ProbeBody(wheel_noise=0.0, mass=2.5), (1.0, 1.0, 0.0))
            world.reset(0)
            for _ in range(40):
                world.step([Command(0.2, 0.2)])
            moved[physics] = world.block_pose(0).x - 1.5
        assert moved["reference"] == pytest.approx(0.475, abs=0.005)  # at the robot's speed
        ratio[substeps] = moved["swarm"] / moved["reference"]
    assert 0.8 < ratio[2] < 0.87 < ratio[8] < 0.97


@pytest.mark.parametrize("physics", PROFILE_NAMES)
def test_a_crowd_is_deterministic_and_never_overlaps(physics):
    arena = box_arena(3.0, 3.0, blocks=[{"name": f"b{j}", "x": 0.6 + 0.9 * j, "y": 1.5}
                                        for j in range(3)])
    poses = [(0.4 + 0.55 * (i % 5), 0.4 + 2.2 * (i // 5), 0.5 * i) for i in range(10)]
    runs = [trajectory(robots_world(physics, arena, poses, seed=3), steps=60) for _ in range(2)]
    assert np.array_equal(runs[0], runs[1])
    last = runs[0][-1][:10]
    gaps = [np.hypot(*(last[i, :2] - last[j, :2])) for i in range(10) for j in range(i)]
    assert min(gaps) > 2 * 0.1 - 0.01  # radius 0.1: contacts, no interpenetration


def test_the_arena_chooses_the_profile_and_a_world_may_override_it():
    data = {"arena": {"name": "s", "width": 3.0, "height": 3.0, "physics": "swarm"}}
    arena = Arena.from_dict(data)
    assert arena.physics == "swarm"
    assert World(arena).physics == PROFILES["swarm"]
    assert World(arena, physics="reference").physics == PROFILES["reference"]
    assert World(box_arena()).physics.drive == "joints"
    custom = Physics(name="mine", drive="forces", index="tree", iterations=8)
    world = robots_world(custom, arena, [(1.0, 1.0, 0.0)])
    assert world._space.iterations == 8
    copy = pickle.loads(pickle.dumps(world))
    assert copy.physics == custom


def test_a_bad_profile_is_an_error_naming_the_key():
    data = {"arena": {"name": "s", "width": 3.0, "height": 3.0, "physics": "swram"}}
    with pytest.raises(SpecError, match=r"arena\.physics.*did you mean 'swarm'"):
        Arena.from_dict(data)
    with pytest.raises(ValueError, match="physics: unknown profile 'fast'"):
        World(box_arena(), physics="fast")
    with pytest.raises(ValueError, match="drive"):
        Physics(drive="wheels")
