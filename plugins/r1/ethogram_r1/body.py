"""The IS Robotics R1 of P2's multi-robot experiments.

Michaud & Mataric (1998, sec. 3 and 4.3): "an IS Robotics R1 robot ... equipped with
infra-red and contact sensors", "mounted in the front and below their grippers", used to stay
out of forbidden areas "marked with dark tiles or tape". The paper gives no dimensions; the
R1 is the predecessor of IS Robotics' R2 (a small two-wheeled robot with a front gripper,
about 30 cm long), and the values below approximate that.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import ClassVar

import attrs

from ethogram import Sensor
from ethogram_world2d import ContactSensor, DriveBody, FloorSensor, InfraredSensor

__all__ = ["R1Body", "R1_FOOTPRINT", "R1_IR_MOUNTS", "R1_FLOOR_MOUNT"]

#: footprint in the body frame (x forward), metres: 27 cm long (gripper included), 20 cm wide
R1_FOOTPRINT = ((-0.12, -0.1), (0.15, -0.1), (0.15, 0.1), (-0.12, 0.1))
#: three front IR detectors: left, centre, right (``(x, y, axis)``)
R1_IR_MOUNTS = (
    (0.15, 0.08, math.radians(35.0)),
    (0.15, 0.0, 0.0),
    (0.15, -0.08, math.radians(-35.0)),
)
#: the downward floor sensor, below the gripper at the front
R1_FLOOR_MOUNT = (0.14, 0.0)


@attrs.define(kw_only=True)
class R1Body(DriveBody):
    """R1: front IR (``ir``), front contact switches (``contact``), floor darkness (``floor``).

    Observation keys:
        ir: ``float32[3]`` (left, centre, right), 0..1023 over ``ir_range``.
        contact: 1 while something touches the front (within 60 degrees either side).
        floor: ``float32[1]`` darkness under the gripper, 0..1.
    """

    name: ClassVar[str] = "r1"
    #: its own behaviors (sec. 4.3), offered as actions with ``action_type="behavior"``
    repertoire: ClassVar[tuple[str, ...]] = ("r1_forward", "r1_escape")

    radius: float = math.hypot(0.15, 0.1)
    wheel_base: float = 0.18
    max_wheel_speed: float = 0.25
    mass: float = 2.5
    footprint: tuple[tuple[float, float], ...] = R1_FOOTPRINT
    wheel_noise: float = 0.05
    color: tuple[int, int, int] = (230, 190, 40)
    camera_class: str = "r1"
    #: metres over which the IR detectors respond (saturated closer than 2 cm)
    ir_range: float = 0.2
    #: floor sensor noise: "sensor noise enabled them to occasionally enter those areas"
    floor_noise: float = 0.15

    def make_sensors(self) -> Mapping[str, Sensor]:
        return {
            "ir": InfraredSensor(mounts=R1_IR_MOUNTS, d_min=0.02, d_max=self.ir_range,
                                 noise_rel=0.1, noise_abs=5.0),
            "contact": ContactSensor(bearing=0.0, arc=math.radians(120.0)),
            "floor": FloorSensor(mount=R1_FLOOR_MOUNT, noise_sd=self.floor_noise),
        }
