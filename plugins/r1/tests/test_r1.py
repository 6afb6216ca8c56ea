"""The R1 body and its controller (Michaud & Mataric 1998, sec. 4.3)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ethogram import Command
from ethogram.spec import RobotSpec
from ethogram.testing import check_behavior, check_body, check_registered
from ethogram_r1 import WANDERER_SPEC, R1Body, R1Escape, R1Forward
from ethogram_world2d import Arena, World
from ethogram_world2d.testing import check_observations_fit


def test_registered_and_conforming(ethogram_installed_pm):
    pm = ethogram_installed_pm
    assert pm.bodies.by_plugin("r1") == ["r1"]
    assert pm.behaviors.by_plugin("r1") == ["r1_escape", "r1_forward"]
    assert pm.robots.by_plugin("r1") == ["r1-wanderer"]
    for kind, name in (("body", "r1"), ("behavior", "r1_escape"), ("behavior", "r1_forward"),
                       ("robot", "r1-wanderer")):
        check_registered(pm, kind, name)
    check_body(R1Body)
    check_behavior(R1Escape)
    check_behavior(R1Forward)


def test_sensors_are_at_the_front():
    sensors = R1Body().sensors()
    assert list(sensors) == ["ir", "contact", "floor"]
    assert all(x > 0.1 for x, _, _ in sensors["ir"].mounts)
    assert sensors["contact"].arc < math.pi and sensors["floor"].mount[0] > 0.1


def obs(ir=(0, 0, 0), contact=0, floor=0.0):
    return {"ir": np.array(ir, np.float32), "contact": contact,
            "floor": np.array([floor], np.float32)}


def run_escape(behavior, first):
    """Commands of the manoeuvre started by ``first``, then free observations."""
    behavior.reset(np.random.default_rng(0))
    out = []
    for o in [first] + [obs()] * 40:
        out.append(behavior.command(o) if behavior.applicable(o) else None)
    return out


def test_escape_backs_up_then_turns_away_from_the_obstacle():
    escape = R1Escape(back_time=1.0, turn_time=0.5, period=0.1)
    commands = run_escape(escape, obs(ir=(800, 100, 0)))  # obstacle on the left
    back, turn = commands[:10], commands[10:15]
    assert all(c.left < 0 and c.right < 0 for c in back)
    assert all(c.left > 0 > c.right for c in turn)  # clockwise: away from the left
    assert commands[15:] == [None] * 26  # then forward behavior takes over again
    commands = run_escape(escape, obs(ir=(0, 100, 900)))  # obstacle on the right
    assert all(c.right > 0 > c.left for c in commands[10:15])
    for trigger in (obs(contact=1), obs(floor=0.9)):
        assert run_escape(escape, trigger)[0].left < 0  # contact or dark floor: back up
    assert not R1Escape().applicable(obs(ir=(100, 150, 120), floor=0.2))


def test_the_wanderer_spec_builds(ethogram_installed_pm):
    spec = RobotSpec.from_toml(ethogram_installed_pm.robots.get("r1-wanderer"))
    assert spec.file == str(WANDERER_SPEC)
    controller = spec.build(ethogram_installed_pm)
    assert isinstance(spec.build_body(ethogram_installed_pm), R1Body)
    controller.reset(0)
    assert controller.act(obs()) == Command(0.15, 0.15)
    assert controller.trace.behavior == "r1_forward"
    controller.act(obs(contact=1))
    assert controller.trace.behavior == "r1_escape"


def test_wanderers_keep_out_of_the_dark_and_off_the_walls(ethogram_installed_pm):
    pm = ethogram_installed_pm
    spec = RobotSpec.from_toml(pm.robots.get("r1-wanderer"))
    world = World(Arena.named("pen-multi", pm))
    names = ["r1_0", "r1_1", "r1_2"]
    controllers = {}
    for i, name in enumerate(names):
        world.add_robot(name, spec.build_body(pm), name)
        controllers[name] = spec.build(pm, name)
        controllers[name].reset(i)
    observations = world.reset(0)
    dark = moved = 0.0
    start = {n: world.pose(n) for n in names}
    steps = 600  # one minute
    for _ in range(steps):
        world.step({n: controllers[n].act(observations[n]) for n in names})
        observations = world.observe()
        for n in names:
            x, y, _ = world.pose_tuple(names.index(n))
            dark += "dark" in world.region_kinds_at(x, y)
    for n in names:
        moved += world.pose(n).distance_to(start[n])
    assert dark / (steps * 3) < 0.1  # dark floor is forbidden (noise lets them in at times)
    assert moved > 0.5  # they wander rather than sit against a wall
    assert all(controllers[n].cycle == steps for n in names)


def test_observations_fit_the_observation_space(ethogram_installed_pm):
    check_observations_fit(R1Body(), Arena.named("pen-multi", ethogram_installed_pm), "r1_0",
                           Command(0.2, 0.25))


def test_a_swarm_of_wanderers_steps_as_arrays_exactly_as_one_by_one(ethogram_installed_pm):
    """ControllerBatch with the batched R1 behaviors on the world's observation arrays: the
    same commands, hence the same trajectories, as each controller on its own dict."""
    from ethogram.batch import ControllerBatch

    pm = ethogram_installed_pm
    spec = RobotSpec.from_toml(pm.robots.get("r1-wanderer"))
    arena = Arena.named("pen-multi", pm)
    names = [f"r1_{i}" for i in range(12)]
    poses = arena.free_poses([R1Body().radius] * len(names), seed=3, clearance=0.05)
    worlds, controllers = [], []
    for _ in range(2):
        world = World(arena)
        for name, pose in zip(names, poses, strict=True):
            world.add_robot(name, spec.build_body(pm), pose)
        world.reset(0)
        worlds.append(world)
        mine = [spec.build(pm, name) for name in names]
        for i, c in enumerate(mine):
            c.reset(i)
        controllers.append(mine)
    batch = ControllerBatch(controllers[1], min_group=2)
    assert [type(b).__name__ for b in batch.groups[0].batches] == ["_EscapeBatch",
                                                                  "_ForwardBatch"]
    escapes = 0
    for _ in range(300):
        observations = worlds[0].observe()
        alone = np.array([c.act(observations[n]) for n, c in zip(names, controllers[0],
                                                                 strict=True)])
        together = batch.act(worlds[1].observe_arrays())
        assert np.array_equal(together, alone)
        escapes += sum(c.trace.behavior == "r1_escape" for c in controllers[0])
        worlds[0].step(alone)
        worlds[1].step(together)
    assert np.array_equal(worlds[0].pose_array, worlds[1].pose_array)
    assert escapes > 100  # walls, one another and the dark floor made them escape
    batch.sync()
    for a, b in zip(controllers[0], controllers[1], strict=True):
        ea, eb = a.behaviors["r1_escape"], b.behaviors["r1_escape"]
        assert (ea._left, ea._direction, a.trace.behavior) == (eb._left, eb._direction,
                                                               b.trace.behavior)


@pytest.mark.parametrize("contact", [True, False])
def test_the_compiled_escape_rule_is_the_instances_rule(contact):
    """The escape batch's compiled loop against R1Escape instances on hard readings: ties
    (a random side), NaN IR readings, thresholds that float32 cannot hold (the instance
    compares in float64), manoeuvres running and starting, with and without the contact key;
    the same applicability, commands and draws every cycle. (A NaN contact is a robot without
    the key in the arrays, which the instance reads as no contact.)"""
    from ethogram.batch import row_view

    n = 40
    params = {"ir_threshold": 200.3, "dark_threshold": 0.3, "back_time": 0.3, "turn_time": 0.2}
    alone = [R1Escape(**params) for _ in range(n)]
    together = [R1Escape(**params) for _ in range(n)]
    for i, (a, b) in enumerate(zip(alone, together, strict=True)):
        a.reset(np.random.default_rng(i))
        b.reset(np.random.default_rng(i))
    batch = R1Escape.batched(together)
    rng = np.random.default_rng(5)
    levels = np.array([0.0, 200.0, np.float32(200.3), 200.3, 200.31, 700.0, np.nan], np.float32)
    started = 0
    for _ in range(80):
        ir = rng.choice(levels, (n, 3))
        ir[::7, 2] = ir[::7, 0]  # left and right equal: a tie
        obs = {"ir": ir, "floor": rng.choice(np.array([0.0, 0.3, np.float32(0.3), 0.31, 1.0],
                                                      np.float32), (n, 1))}
        if contact:
            obs["contact"] = rng.choice(np.array([0.0, 1.0], np.float32), n)
        rows = np.flatnonzero(rng.random(n) < 0.8)
        want = [alone[r].applicable(row_view(obs, r)) for r in rows.tolist()]
        got = batch.applicable(obs, rows)
        assert got.tolist() == want
        on = rows[got]
        wheels, has = batch.command(obs, on)
        assert has.all() and np.array_equal(wheels, [alone[r].command(row_view(obs, r))
                                                     for r in on.tolist()])
        started += sum(alone[r]._left == alone[r]._total - 1 for r in rows.tolist())
    batch.store()
    for a, b in zip(alone, together, strict=True):
        assert (a._left, a._direction, a._rng.random()) == (b._left, b._direction,
                                                            b._rng.random())
    assert started > 50
