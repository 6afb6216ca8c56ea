"""khepera — the Khepera body (55 mm, 8 IR) and P1's basic behaviors B1..B5."""

from __future__ import annotations

from ethogram_khepera.behaviors import (
    BASIC_BEHAVIORS,
    MoveForward,
    MoveLeft,
    MoveRight,
    TurnLeft,
    TurnRight,
    example_khepera_observations,
)
from ethogram_khepera.body import (
    KHEPERA_IR_ANGLES,
    KHEPERA_IR_MOUNTS,
    KHEPERA_MAX_UNITS,
    KHEPERA_RADIUS,
    KHEPERA_SPEED_UNIT,
    KheperaBody,
    units_to_command,
)

__all__ = [
    "BASIC_BEHAVIORS",
    "KHEPERA_IR_ANGLES",
    "KHEPERA_IR_MOUNTS",
    "KHEPERA_MAX_UNITS",
    "KHEPERA_RADIUS",
    "KHEPERA_SPEED_UNIT",
    "KheperaBody",
    "MoveForward",
    "MoveLeft",
    "MoveRight",
    "TurnLeft",
    "TurnRight",
    "example_khepera_observations",
    "units_to_command",
]
