"""The critter: a round differential-drive robot, built on the 2-D world's ``DriveBody``."""

import math
from collections.abc import Mapping
from typing import ClassVar

import attrs
from ethogram import Sensor
from ethogram_world2d import ContactSensor, DriveBody, InfraredSensor

#: IR sensor axes, degrees from the heading, left to right
IR_ANGLES = (60.0, 30.0, 0.0, -30.0, -60.0)


@attrs.define(kw_only=True)
class CritterBody(DriveBody):
    """A round robot: five IR sensors (``ir``, 0..1023 within ``ir_range``), a bumper (``bump``).

    Any field is a body parameter a robot spec may set under ``[body]`` (``radius``,
    ``color``, ``ir_range``...); the world checks them when the robot is built.
    """

    name: ClassVar[str] = "critter"
    #: the behaviors a scene offers as actions for ``action_type="behavior"``
    repertoire: ClassVar[tuple[str, ...]] = ("critter_wander", "critter_avoid")

    radius: float = 0.12
    wheel_base: float = 0.2
    max_wheel_speed: float = 0.3
    mass: float = 2.0
    color: tuple[int, int, int] = (60, 150, 220)
    camera_class: str = "critter"
    #: metres over which the IR sensors respond
    ir_range: float = 0.25

    def make_sensors(self) -> Mapping[str, Sensor]:
        r = self.radius
        mounts = tuple((r * math.cos(math.radians(a)), r * math.sin(math.radians(a)),
                        math.radians(a)) for a in IR_ANGLES)
        return {
            "ir": InfraredSensor(mounts=mounts, d_min=0.01, d_max=self.ir_range),
            "bump": ContactSensor(),
        }
