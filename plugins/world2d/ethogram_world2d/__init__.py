"""world2d — a 2-D physics world (pymunk) for differential-drive robots.

Arenas (:class:`Arena`), a :class:`World` that simulates them with robots built from kernel
bodies, the sensor models (:mod:`ethogram_world2d.sensors`) and a headless renderer. See the
README's API section.
"""

from __future__ import annotations

from ethogram_world2d.arena import Arena, Block, Landmark, Obstacle, Region, Shape, Start
from ethogram_world2d.body import DriveBody, DriveParams, drive_params
from ethogram_world2d.sensors import (
    BlobCamera,
    ContactSensor,
    FloorSensor,
    GoalBearingSensor,
    InfraredSensor,
    OdometrySensor,
    RangeSensor,
    SonarSensor,
    WorldSensor,
)
from ethogram_world2d.world import RobotHandle, World

__all__ = [
    "Arena",
    "BlobCamera",
    "Block",
    "ContactSensor",
    "DriveBody",
    "DriveParams",
    "FloorSensor",
    "GoalBearingSensor",
    "InfraredSensor",
    "Landmark",
    "Obstacle",
    "OdometrySensor",
    "RangeSensor",
    "Region",
    "RobotHandle",
    "Shape",
    "SonarSensor",
    "Start",
    "World",
    "WorldSensor",
    "drive_params",
]
