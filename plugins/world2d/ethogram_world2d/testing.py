"""Helpers for testing world2d components: a probe robot for the sensor conformance check.

``ethogram.testing.check_sensor`` reads a sensor from ``conformance_robot()`` when the class has
one; every world2d sensor returns :func:`probe_robot`: a robot mounting a default instance of
the sensor, in a small arena with something for each sensor to sense (a wall, a block, a home
landmark, a dark tile under the robot and a goal).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import ClassVar

import attrs

from ethogram import Command, Sensor
from ethogram.testing import build_default
from ethogram_world2d.arena import Arena
from ethogram_world2d.body import DriveBody
from ethogram_world2d.world import RobotHandle, World

__all__ = ["probe_robot", "ProbeBody", "PROBE_ARENA", "box_arena", "check_observations_fit"]

#: the probe's arena, as a TOML-shaped dict
PROBE_ARENA = {
    "arena": {"name": "probe", "width": 2.0, "height": 2.0},
    "obstacles": [{"name": "pillar", "shape": "box", "x": 1.0, "y": 1.25, "w": 0.2, "h": 0.2}],
    "blocks": [{"name": "block", "shape": "box", "x": 1.5, "y": 1.0, "w": 0.1, "h": 0.1}],
    "landmarks": [{"name": "home", "class": "home", "x": 1.7, "y": 1.3}],
    "regions": [{"name": "tile", "kind": "dark", "shape": "box", "x": 1.0, "y": 1.0, "w": 0.3,
                 "h": 0.3},
                {"name": "goal", "kind": "goal", "shape": "circle", "x": 1.8, "y": 1.8,
                 "radius": 0.1}],
    "starts": [{"name": "probe", "x": 1.0, "y": 1.0}],
}


@attrs.define(kw_only=True)
class ProbeBody(DriveBody):
    """A 10 cm-radius robot carrying the sensors it is given."""

    name: ClassVar[str] = "probe"
    mounted: dict[str, Sensor] = attrs.field(factory=dict)

    def make_sensors(self) -> Mapping[str, Sensor]:
        return self.mounted


def box_arena(width: float = 2.0, height: float = 2.0, **tables) -> Arena:
    """A walled ``width x height`` arena with the given tables (``blocks=[{...}]``...)."""
    data: dict = {"arena": {"name": "test", "width": width, "height": height}}
    data.update(tables)
    return Arena.from_dict(data)


def probe_robot(sensor_cls: type[Sensor], seed: int = 0) -> RobotHandle:
    """A reset world with one robot mounting ``build_default(sensor_cls)`` as ``"probe"``."""
    world = World(Arena.from_dict(PROBE_ARENA))
    handle = world.add_robot("probe", ProbeBody(mounted={"probe": build_default(sensor_cls)}),
                             "probe")
    world.reset(seed)
    return handle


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
