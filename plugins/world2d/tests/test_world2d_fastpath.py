"""The batched numba path gives the same readings as the plain per-ray pymunk reference."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ethogram import Command
from ethogram_world2d import (
    BlobCamera,
    ContactSensor,
    FloorSensor,
    InfraredSensor,
    SonarSensor,
    World,
)
from ethogram_world2d.raycast import batched_sweep, reference_sweep
from ethogram_world2d.testing import ProbeBody, box_arena

ARENA = dict(
    obstacles=[
        {"shape": "box", "x": 1.0, "y": 2.0, "w": 0.4, "h": 0.1, "theta": 0.3},
        {"shape": "circle", "x": 2.2, "y": 1.0, "radius": 0.15},
        {"shape": "polygon", "x": 0.7, "y": 0.8, "points": [[0, 0], [0.3, 0.05], [0.1, 0.25]]},
    ],
    blocks=[
        {"name": "a", "x": 1.6, "y": 1.6, "w": 0.15, "h": 0.15, "theta": 0.4},
        {"name": "b", "shape": "circle", "x": 2.5, "y": 2.4, "radius": 0.08},
        {"name": "c", "x": 0.4, "y": 2.5, "w": 0.3, "h": 0.1},
    ],
    landmarks=[{"name": "home", "class": "home", "x": 0.2, "y": 0.2}],
    regions=[{"name": "dark", "kind": "dark", "shape": "circle", "x": 1.5, "y": 1.5,
              "radius": 0.5}],
)


def ring(n, r, rng_angle=0.0):
    return [(r * math.cos(a), r * math.sin(a), a + rng_angle)
            for a in np.linspace(-math.pi, math.pi, n, endpoint=False)]


def body(kind):
    sensors = {
        "ir": InfraredSensor(mounts=ring(8, 0.1), d_max=0.6),  # long IR: many hits
        "sonar": SonarSensor(mounts=ring(7, 0.1)),
        "cam": BlobCamera(classes=("block", "home", "robot")),
        "bump": ContactSensor(arc=math.pi),
        "floor": FloorSensor(mount=(0.1, 0.0)),
    }
    if kind == "polygon":
        return ProbeBody(mounted=sensors, radius=0.13,
                         footprint=((-0.1, -0.08), (0.1, -0.08), (0.12, 0.0), (0.1, 0.08),
                                    (-0.1, 0.08)),
                         # arms below the sensors' plane: no ray of either path may see them
                         low_parts=(((0.1, 0.06), (0.25, 0.06), (0.25, 0.08), (0.1, 0.08)),
                                    ((0.1, -0.08), (0.25, -0.08), (0.25, -0.06),
                                     (0.1, -0.06))))
    return ProbeBody(mounted=sensors, radius=0.1)


def crowded_world(seed, n=6):
    rng = np.random.default_rng(seed)
    world = World(box_arena(3.0, 3.0, **ARENA))
    for i in range(n):
        world.add_robot(f"r{i}", body("polygon" if i % 2 else "circle"),
                        (rng.uniform(0.2, 2.8), rng.uniform(0.2, 2.8), rng.uniform(-3, 3)))
    world.reset(seed)
    return world, rng


def assert_same_observations(fast, slow):
    assert fast.keys() == slow.keys()
    for name in fast:
        assert fast[name].keys() == slow[name].keys()
        for key in fast[name]:
            a = np.asarray(fast[name][key], dtype=np.float64)
            b = np.asarray(slow[name][key], dtype=np.float64)
            assert a.shape == b.shape, (name, key)
            assert np.allclose(a, b, rtol=0, atol=1e-6), (name, key, a, b)


@pytest.mark.parametrize("seed", range(6))
def test_batched_sweep_equals_pymunk_segment_queries(seed):
    world, rng = crowded_world(seed)
    for _ in range(4):  # random layouts, including robots touching blocks and each other
        for name in world.robots:
            world.set_pose(name, (rng.uniform(0.15, 2.85), rng.uniform(0.15, 2.85),
                                  rng.uniform(-3.2, 3.2)))
        fast, slow = batched_sweep(world), reference_sweep(world)
        assert fast.shape == slow.shape == (6 * (8 + 7 * 3),)
        assert np.max(np.abs(fast - slow)) < 1e-6
        assert (fast < world._plan_data.ray_range).any()  # the rays do hit things


@pytest.mark.parametrize("seed", range(3))
def test_batched_observations_equal_the_reference_path_with_noise(seed):
    world, rng = crowded_world(seed)
    for _ in range(30):
        world.step([Command(*rng.uniform(-0.2, 0.4, 2)) for _ in world.robots])
        assert_same_observations(world.observe(), world.observe(reference=True))


def test_sensor_read_on_a_handle_is_the_reference_path():
    world, _ = crowded_world(7)
    obs = world.observe()
    for name in world.robots:
        handle = world.handle(name)
        for key, sensor in handle.body.sensors().items():
            assert np.allclose(np.asarray(sensor.read(handle), float),
                               np.asarray(obs[name][key], float), atol=1e-6)


GOAL_REGIONS = [
    {"name": "far", "kind": "goal", "shape": "circle", "x": 2.6, "y": 0.4, "radius": 0.1},
    {"name": "near", "kind": "floor", "shape": "box", "x": 0.5, "y": 2.5, "w": 0.2, "h": 0.2},
]


@pytest.mark.parametrize("regions", [GOAL_REGIONS, []], ids=["goals", "no-goal"])
def test_batched_goal_bearing_equals_its_read_bit_for_bit(regions):
    """The plan computes goal bearings itself; they must equal ``GoalBearingSensor.read``:
    by region name, by the first region of kind ``goal``, and ``(0, inf)`` without either."""
    from ethogram_world2d import GoalBearingSensor, raycast

    rng = np.random.default_rng(3)
    world = World(box_arena(3.0, 3.0, regions=regions))
    for i in range(3):
        sensors = {"goal": GoalBearingSensor(), "named": GoalBearingSensor(goal="near"),
                   "ir": InfraredSensor(mounts=ring(4, 0.1))}
        world.add_robot(f"r{i}", ProbeBody(mounted=sensors, radius=0.1),
                        (rng.uniform(0.2, 2.8), rng.uniform(0.2, 2.8), rng.uniform(-3, 3)))
    seen = set()
    for seed in range(2):
        world.reset(seed)
        # the fast path is taken: with goals each sensor is computed by the plan, and
        # without a goal the reading is a constant of the plan
        assert len(world._plan_data.goals) == (6 if regions else 0)
        assert not any(e[1] == raycast._READ for _n, mine in world._plan_data.entries
                       for e in mine)
        for _ in range(40):
            world.step([Command(*rng.uniform(-0.2, 0.4, 2)) for _ in world.robots])
            fast, slow = world.observe(), world.observe(reference=True)
            for name in world.robots:
                for key in ("goal", "named"):
                    a, b = fast[name][key], slow[name][key]
                    assert a.dtype == b.dtype == np.float32 and a.shape == b.shape == (2,)
                    assert np.array_equal(a, b), (name, key, a, b)
                    seen.add((key, tuple(b.tolist())) if not regions else key)
    if regions:
        assert seen == {"goal", "named"}
    else:
        assert seen == {("goal", (0.0, math.inf)), ("named", (0.0, math.inf))}


FLOOR_REGIONS = [
    {"name": "grey", "kind": "floor", "shape": "box", "x": 1.0, "y": 1.0, "w": 1.2, "h": 0.6,
     "theta": 0.5, "darkness": 0.4},
    {"name": "black", "kind": "dark", "shape": "circle", "x": 1.3, "y": 1.2, "radius": 0.35},
    {"name": "tape", "kind": "dark", "shape": "polygon", "x": 2.2, "y": 2.1, "theta": -0.7,
     "points": [[-0.3, -0.2], [0.35, -0.1], [0.2, 0.3], [-0.25, 0.25]], "darkness": 0.7},
]


def floor_world(seed):
    rng = np.random.default_rng(seed)
    world = World(box_arena(3.0, 3.0, regions=FLOOR_REGIONS))
    for i in range(5):
        sensors = {
            "floor": FloorSensor(mount=(0.08, 0.02 * i), noise_sd=0.1 * (i % 3)),
            "front": ContactSensor(bearing=0.2 * i, arc=math.radians(40 + 30 * i)),
            "bump": ContactSensor(),
        }
        world.add_robot(f"r{i}", ProbeBody(mounted=sensors, radius=0.1),
                        (rng.uniform(0.2, 2.8), rng.uniform(0.2, 2.8), rng.uniform(-3, 3)))
    world.reset(seed)
    return world, rng


@pytest.mark.parametrize("seed", range(3))
def test_batched_floor_and_contact_sensors_equal_the_reference_bit_for_bit(seed):
    world, rng = floor_world(seed)
    levels, touches = set(), {"front": set(), "bump": set()}
    for step in range(120):
        if step % 10 == 0:  # scattered over every region, some against the walls
            for k, name in enumerate(world.robots):
                x, y = rng.uniform(0.2, 2.8), rng.uniform(0.2, 2.8)
                if k % 2:
                    x = 0.12
                world.set_pose(name, (x, y, rng.uniform(-3.2, 3.2)))
        world.step([Command(*rng.uniform(-0.1, 0.5, 2)) for _ in world.robots])
        fast, slow = world.observe(), world.observe(reference=True)
        assert world.events_list() == [list(world.events(name)) for name in world.robots]
        assert world.events_by_robot() == {i: list(world.events(name))
                                           for i, name in enumerate(world.robots)
                                           if world.events(name)}
        assert [bool(c) for c in world.contact_counts()] == [
            bool(world.touching(name)) for name in world.robots]
        assert [world.touched_blocks(i) for i in range(len(world.robots))] == [
            [j for kind, j in world.touching(name) if kind == "block"] for name in world.robots]
        for name in world.robots:
            for key in ("floor", "front", "bump"):
                a, b = np.asarray(fast[name][key]), np.asarray(slow[name][key])
                assert a.dtype == b.dtype and a.shape == b.shape, (name, key)
                assert np.array_equal(a, b), (name, key, a, b)
            touches["front"].add(int(fast[name]["front"]))
            touches["bump"].add(int(fast[name]["bump"]))
            x, y, th = world.pose_tuple(world.robots.index(name))
            levels.add(world.darkness_at(x + 0.08 * math.cos(th), y + 0.08 * math.sin(th)))
    assert levels >= {0.0, 0.4, 1.0}  # the sensors did read bare, grey and black floor
    assert touches == {"front": {0, 1}, "bump": {0, 1}}  # and contacts, in and out of the arc


def test_direct_batch_calls_equal_pymunk_batch_bit_for_bit(monkeypatch):
    """World steps through its own batched-data structs; ``pymunk.batch`` is the fallback."""
    from ethogram_world2d._pymunk import Batch

    def run():
        world, rng = crowded_world(11)
        world.set_pose("r0", (1.38, 1.6, 0.0))  # facing block "a", which it then pushes
        poses, touching = [], []
        for _ in range(40):  # six robots in a 3 m pen: they bump walls, blocks and each other
            world.step([Command(0.3, 0.3)] + [Command(*rng.uniform(-0.2, 0.5, 2))
                                              for _ in world.robots[1:]])
            poses.append(world.pose_array.copy())
            touching.append((world._touch_n.copy(), world._bump.copy(),
                             world._block_bump.copy()))
            blocks = [world.touched_blocks(i) for i in range(len(world.robots))]
            assert blocks == [[j for kind, j in world.touching(name) if kind == "block"]
                              for name in world.robots]
            robots, touched = world.block_contacts()  # the same, as (robot, block) pairs
            assert robots.dtype == touched.dtype == np.intp
            assert list(zip(robots.tolist(), touched.tolist(), strict=True)) == [
                (i, j) for i, mine in enumerate(blocks) for j in mine]
            touched_blocks.update(j for b in blocks for j in b)
        return world, np.array(poses), touching

    touched_blocks = set()
    fast_world, fast, fast_touch = run()
    assert fast_world._batch.fast
    assert touched_blocks  # robots did push blocks
    monkeypatch.setattr(Batch, "_setup", lambda self: (_ for _ in ()).throw(
        AttributeError("pymunk internals differ")))
    slow_world, slow, slow_touch = run()
    assert not slow_world._batch.fast
    assert np.array_equal(fast, slow)
    for a, b in zip(fast_touch, slow_touch, strict=True):
        assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    assert sum(int(t[1].sum()) for t in fast_touch) > 0  # contacts did begin


def _contact_state(world):
    """The contact state after a step: counts, bumps, block bumps, the touch points with
    what they touch (as sets: pymunk's arbiter order follows memory addresses) and poses."""
    n = world._touch_n
    touches = [sorted((*map(float, world._touch_pt[i, k]), int(world._touch_other[i, k]))
                      for k in range(int(n[i]))) for i in range(len(n))]
    return (n.tolist(), world._bump.tolist(), world._block_bump.tolist(), touches,
            world.pose_array.tolist(), world.events_list())


@pytest.mark.parametrize("seed", [11, 12])
def test_period_contacts_equal_the_per_substep_poll(seed):
    """One contacts call per control period (none when nothing touches) gives the state that
    polling after every sub-step gives, contacts that begin and end within a period included."""

    def run(period_contacts):
        world, rng = crowded_world(seed)
        world.period_contacts = period_contacts
        world.set_pose("r0", (1.38, 1.6, 0.0))  # facing block "a", which it then pushes
        states, brief = [], 0
        for _ in range(300):
            world.step([Command(0.3, 0.3)] + [Command(*rng.uniform(-0.3, 0.5, 2))
                                              for _ in world.robots[1:]])
            states.append(_contact_state(world))
            brief += int(np.sum((world._bump == 1) & (world._touch_n == 0)))
        return world, states, brief

    fast_world, fast, brief = run(True)
    slow_world, slow, slow_brief = run(False)
    assert fast_world._loop is not None  # the per-period path did run
    assert fast == slow
    assert brief == slow_brief > 0  # some bumps began and ended within one control period
    assert sum(sum(s[1]) for s in fast) > 0 and sum(sum(s[2]) for s in fast) > 0


def test_period_contacts_skip_the_kernel_only_when_nothing_touches(monkeypatch):
    from ethogram_world2d import _kernels

    calls = []
    kernel = _kernels.contacts_period

    def counted(*args):
        calls.append(1)
        return kernel(*args)

    monkeypatch.setattr(_kernels, "contacts_period", counted)
    world = World(box_arena(1.0, 1.0), substeps=4)
    world.add_robot("r", ProbeBody(mounted={"bump": ContactSensor()}, radius=0.05),
                    (0.5, 0.5, 0.0))
    world.reset(0)
    for _ in range(5):  # free space: no arbiters, nothing to clear after the first period
        world.step([Command(0.1, 0.1)])
    free = len(calls)
    assert free <= 1 and world.contact_counts() == [0]
    for _ in range(60):  # up to the wall at x = 1: contacts, the kernel runs every period
        world.step([Command(0.5, 0.5)])
    assert world.contact_counts()[0] > 0 and world.touching("r") == (("wall", -1),)
    touching = len(calls)
    assert touching > free
    for _ in range(3):  # backing away: one more call clears the state, then none
        world.step([Command(-0.5, -0.5)])
    assert world.contact_counts() == [0] and world.events("r") == ()
    assert len(calls) <= touching + 2
    world.set_pose("r", (0.5, 0.5, 0.0))
    for _ in range(5):  # pymunk forgets the wall's cached arbiter: no more calls
        world.step([Command(0.0, 0.0)])
    quiet = len(calls)
    world.step([Command(0.0, 0.0)])
    assert len(calls) == quiet
    # a state left set is cleared by the next period even without arbiters (pymunk keeps an
    # ended contact's arbiter a few steps, so this is the guard, not the usual path)
    world._bump[0] = 1
    world._touch_n[0] = 1
    world._contact_set = True
    world.step([Command(0.0, 0.0)])
    assert len(calls) == quiet + 1
    assert world.events("r") == () and world.contact_counts() == [0]
