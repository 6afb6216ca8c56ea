"""Helpers for testing world2d components: ``box_arena`` and ``check_observations_fit``, and
the probe robot of the sensor conformance check (:mod:`ethogram_world2d.probe`, which the
sensors import, re-exported here for tests and plugin authors).
"""

from __future__ import annotations

from ethogram import Command
from ethogram_world2d.arena import Arena
from ethogram_world2d.body import DriveBody
from ethogram_world2d.probe import PROBE_ARENA, ProbeBody, probe_robot
from ethogram_world2d.world import World

__all__ = ["probe_robot", "ProbeBody", "PROBE_ARENA", "box_arena", "check_observations_fit"]


def box_arena(width: float = 2.0, height: float = 2.0, **tables) -> Arena:
    """A walled ``width x height`` arena with the given tables (``blocks=[{...}]``...)."""
    data: dict = {"arena": {"name": "test", "width": width, "height": height}}
    data.update(tables)
    return Arena.from_dict(data)


def check_observations_fit(body: DriveBody, arena: Arena, start: str, command: Command,
                           steps: int = 30, seed: int = 1) -> None:
    """Drive ``body`` alone in ``arena`` from the start ``start`` with ``command`` for
    ``steps`` periods; every observation, the first included, must lie in the body's
    ``observation_space`` (AssertionError naming the step otherwise)."""
    world = World(arena)
    world.add_robot("robot", body, start)
    space = body.observation_space
    obs = world.reset(seed)["robot"]
    for step in range(steps + 1):
        if step:
            world.step([command])
            obs = world.observe()["robot"]
        assert space.contains(obs), (f"{type(body).__name__} in {arena.name}: the observation "
                                     f"of step {step} is outside its observation_space: {obs}")
