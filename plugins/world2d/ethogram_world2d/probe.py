"""The probe robot that world2d sensors hand to the kernel's sensor conformance check.

``ethogram.testing.check_sensor`` reads a sensor from ``conformance_robot()`` when the class has
one; every world2d sensor returns :func:`probe_robot`: a robot mounting a default instance of
the sensor, in a small arena with something for each sensor to sense (a wall, a block, a home
landmark, a dark tile under the robot and a goal). It is a module of its own, not part of
:mod:`ethogram_world2d.testing`, because the sensors (production code) call it: it is the
implementation of their ``conformance_robot()`` contract (``docs/contracts.md``). The robot
lives in a bare :class:`~ethogram_world2d.simulation.Simulation`, not a
:class:`~ethogram_world2d.World`: the check reads the sensor through its plain ``read``, which
needs the bodies and no sensor plan, and so the probe sits below the sensors, not above the
world that plans them (no import runs back up).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import ClassVar

import attrs

from ethogram import Sensor
from ethogram_world2d.arena import Arena
from ethogram_world2d.body import DriveBody
from ethogram_world2d.simulation import RobotHandle, Simulation

__all__ = ["probe_robot", "ProbeBody", "PROBE_ARENA"]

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


def probe_robot(sensor_cls: type[Sensor], seed: int = 0) -> RobotHandle:
    """A reset simulation with one robot mounting ``build_default(sensor_cls)`` as
    ``"probe"``."""
    params = (sensor_cls.conformance_params() if hasattr(sensor_cls, "conformance_params")
              else {})  # as ethogram.testing.build_default builds it
    sim = Simulation(Arena.from_dict(PROBE_ARENA))
    handle = sim.add_robot("probe", ProbeBody(mounted={"probe": sensor_cls(**params)}),
                             "probe")
    sim.reset(seed)
    return handle
