"""The Pioneer I (Real World Interface / ActivMedia) as P2 uses it.

Michaud & Mataric (1998, sec. 3): "a Real World Interface Pioneer I mobile robot ... equipped
with seven sonars and a Fast Track Vision System"; no gripper (it pushes the block); "the
delay between sensing and acting is 0.2 seconds"; "garbage collection freezes the commands
sent to the robot for 1 second". The geometry is not in the paper: footprint (about
45 cm x 36 cm), wheel base, mass and top speed are approximations of the Pioneer 1's published
specifications, and the sonar layout is the Pioneer 1's ring: one transducer on each side and
five forward, 15 degrees apart.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import ClassVar

import attrs

from ethogram import Sensor
from ethogram_world2d import BlobCamera, ContactSensor, DriveBody, SonarSensor

__all__ = [
    "PioneerBody",
    "PIONEER_FOOTPRINT",
    "PIONEER_CRADLE",
    "PIONEER_SONAR_ANGLES",
    "PIONEER_SONAR_MOUNTS",
    "SENSE_ACT_DELAY",
    "FREEZE_DURATION",
]

#: seconds between sensing and acting (Michaud & Mataric 1998, sec. 3)
SENSE_ACT_DELAY = 0.2
#: seconds a garbage-collection freeze holds the last command (sec. 3)
FREEZE_DURATION = 1.0
#: footprint in the body frame (x forward), metres: 45 cm long, 36 cm wide, chamfered nose
PIONEER_FOOTPRINT = (
    (-0.2, -0.18), (0.17, -0.18), (0.225, -0.1), (0.225, 0.1), (0.17, 0.18), (-0.2, 0.18),
)
#: the low front cradle (a plough of two short arms below the sensors' plane), body frame,
#: metres: each arm runs from the chamfer (x = 0.17) to a tip 10.5 cm ahead of the nose, its
#: inner face 10.5 cm off the axis (a 21 cm pocket for P2's 15 cm blocks), flaring 4 cm
#: outwards at the tip to catch a block met off-centre. P2's Pioneer had no gripper and pushed
#: the block (sec. 3); the shape of its front is not described. Without the cradle a block
#: pushed by the flat nose slides off when the robot turns at 0.2 rad/s; with it, a block
#: stays through 0.8 rad/s at 0.25 m/s (plugin README, "Deviations and choices").
#: The sonars and the camera look over the arms (``DriveBody.low_parts``).
PIONEER_CRADLE = (
    ((0.17, 0.105), (0.31, 0.105), (0.33, 0.145), (0.17, 0.175)),
    ((0.17, -0.175), (0.33, -0.145), (0.31, -0.105), (0.17, -0.105)),
)
#: sonar axes, degrees from the heading, in reading order: left side, the five front
#: transducers from left to right (15 degrees apart), right side
PIONEER_SONAR_ANGLES = (90.0, 30.0, 15.0, 0.0, -15.0, -30.0, -90.0)
#: ``(x, y, axis)`` of the seven sonars, metres and radians
PIONEER_SONAR_MOUNTS = (
    (0.0, 0.18, math.radians(90.0)),
    (0.2, 0.09, math.radians(30.0)),
    (0.225, 0.045, math.radians(15.0)),
    (0.225, 0.0, 0.0),
    (0.225, -0.045, math.radians(-15.0)),
    (0.2, -0.09, math.radians(-30.0)),
    (0.0, -0.18, math.radians(-90.0)),
)


@attrs.define(kw_only=True)
class PioneerBody(DriveBody):
    """Pioneer I: 7 sonars (``sonar``), a colour-blob camera (``camera``), a bumper (``bump``).

    Observation keys:
        sonar: ``float32[7]`` metres, in :data:`PIONEER_SONAR_ANGLES` order.
        camera: ``float32[2, 4]``, rows ``block`` and ``home``: ``(seen, bearing, distance,
            width)`` (:class:`~ethogram_world2d.BlobCamera`), missing blocks 20 % and home 10 %
            of the time (sec. 3).
        bump: 1 while the body touches something.
    """

    name: ClassVar[str] = "pioneer"
    #: P2's foraging behaviors (ethogram-foraging), offered as actions with
    #: ``action_type="behavior"``: the task-behaviors, Avoidance and the alternatives (sec. 3)
    repertoire: ClassVar[tuple[str, ...]] = (
        "searching_block", "homing", "drop_block", "velocity_control", "avoidance",
        "follow_side", "rest", "turn_randomly")
    #: P2's forager: the foraging scene keeps its block-in-front memory (sec. 3)
    roles: ClassVar[frozenset[str]] = frozenset({"forager"})

    radius: float = math.hypot(0.2, 0.18)
    wheel_base: float = 0.33
    max_wheel_speed: float = 0.6
    mass: float = 8.0
    footprint: tuple[tuple[float, float], ...] = PIONEER_FOOTPRINT
    #: the front cradle (:data:`PIONEER_CRADLE`); ``()`` for the bare flat nose
    low_parts: tuple[tuple[tuple[float, float], ...], ...] = PIONEER_CRADLE
    wheel_noise: float = 0.03
    latency: float = SENSE_ACT_DELAY
    #: freezes per second; 0 switches them off (the paper gives no rate)
    freeze_rate: float = 0.0
    freeze_duration: float = FREEZE_DURATION
    color: tuple[int, int, int] = (200, 60, 40)
    camera_class: str = "pioneer"
    #: camera field of view, radians
    camera_fov: float = math.radians(60.0)
    #: probability of missing a visible block / home (sec. 3: up to 20 %, under 10 %)
    block_miss: float = 0.2
    home_miss: float = 0.1
    #: probability a sonar misses its echo
    sonar_miss: float = 0.02

    def make_sensors(self) -> Mapping[str, Sensor]:
        return {
            "sonar": SonarSensor(mounts=PIONEER_SONAR_MOUNTS, miss_prob=self.sonar_miss),
            "camera": BlobCamera(mount=(0.15, 0.0, 0.0), fov=self.camera_fov,
                                 classes=("block", "home"),
                                 miss={"block": self.block_miss, "home": self.home_miss}),
            "bump": ContactSensor(),
        }
