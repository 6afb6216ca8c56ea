"""r1 — the IS Robotics R1 body (front IR, contact, floor darkness) and its P2 controller."""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

from ethogram_r1.behaviors import R1Escape, R1Forward, example_r1_observations
from ethogram_r1.body import R1_FLOOR_MOUNT, R1_FOOTPRINT, R1_IR_MOUNTS, R1Body

__all__ = [
    "R1Body",
    "R1Escape",
    "R1Forward",
    "R1_FLOOR_MOUNT",
    "R1_FOOTPRINT",
    "R1_IR_MOUNTS",
    "WANDERER_SPEC",
    "example_r1_observations",
]

#: the robot spec ``r1-wanderer`` (registered through ``ethogram_register_robots``)
WANDERER_SPEC = Path(str(files("ethogram_r1") / "robots" / "r1-wanderer.toml"))
