"""P1's five basic behaviors B1..B5 (Davesne & Barret 1999, Table 1).

Each is a constant wheel command in the Khepera's units (ls1 = left wheel, ls2 = right wheel):

    B1 move forward (3, 3)       B2 move to the right (2, 0)    B3 move to the left (0, 2)
    B4 turn on the right (2, -2) B5 turn on the left (-2, 2)

They are ``basic`` behaviors: always applicable, chosen by the task above them. The command
objects are built once per instance, so ``command`` allocates nothing. The trace symbols are
the behaviors' numbers in Table 1.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import attrs
import numpy as np

from ethogram import Behavior, BehaviorKind, Command
from ethogram.params import quantity
from ethogram_khepera.body import KHEPERA_SPEED_UNIT

__all__ = ["MoveForward", "MoveRight", "MoveLeft", "TurnRight", "TurnLeft", "BASIC_BEHAVIORS",
           "example_khepera_observations"]


def example_khepera_observations(rng: np.random.Generator) -> list[Mapping[str, Any]]:
    """Realistic Khepera observations: free space, a wall on the left, a wall ahead, a bump."""
    def ir(*values: float) -> np.ndarray:
        noisy = np.array(values) * (1 + 0.1 * rng.standard_normal(8))
        return np.clip(np.round(noisy), 0, 1023).astype(np.float32)

    return [
        {"ir": ir(0, 0, 0, 0, 0, 0, 0, 0), "bump": 0, "goal": np.float32([0.3, 0.6])},
        {"ir": ir(600, 250, 20, 0, 0, 0, 0, 0), "bump": 0, "goal": np.float32([-1.2, 0.4])},
        {"ir": ir(40, 300, 900, 880, 280, 30, 0, 0), "bump": 0, "goal": np.float32([0.0, 0.3])},
        {"ir": ir(0, 120, 1023, 1023, 90, 0, 0, 0), "bump": 1, "goal": np.float32([2.9, 0.2])},
    ]


@attrs.define
class _Constant(Behavior):
    kind: ClassVar[BehaviorKind] = BehaviorKind.BASIC
    #: (ls1, ls2), Davesne & Barret 1999, Table 1
    units: ClassVar[tuple[int, int]]

    #: m/s per wheel unit (10 units = about 40 mm/s, sec. 3.1)
    speed_unit: float = quantity(KHEPERA_SPEED_UNIT, "m/s")
    _command: Command = attrs.field(init=False)

    def __attrs_post_init__(self) -> None:
        if not self.speed_unit > 0:
            raise ValueError(f"speed_unit: must be positive, got {self.speed_unit}")
        self._command = Command(self.units[0] * self.speed_unit, self.units[1] * self.speed_unit)

    def command(self, observation: Mapping[str, Any]) -> Command:
        return self._command

    @classmethod
    def example_observations(cls, rng: np.random.Generator) -> list[Mapping[str, Any]]:
        return example_khepera_observations(rng)


@attrs.define
class MoveForward(_Constant):
    """B1, move forward: (3, 3)."""

    name: ClassVar[str] = "khepera_move_forward"
    symbol: ClassVar[str] = "1"
    units: ClassVar[tuple[int, int]] = (3, 3)


@attrs.define
class MoveRight(_Constant):
    """B2, move to the right: (2, 0)."""

    name: ClassVar[str] = "khepera_move_right"
    symbol: ClassVar[str] = "2"
    units: ClassVar[tuple[int, int]] = (2, 0)


@attrs.define
class MoveLeft(_Constant):
    """B3, move to the left: (0, 2)."""

    name: ClassVar[str] = "khepera_move_left"
    symbol: ClassVar[str] = "3"
    units: ClassVar[tuple[int, int]] = (0, 2)


@attrs.define
class TurnRight(_Constant):
    """B4, turn on the right: (2, -2)."""

    name: ClassVar[str] = "khepera_turn_right"
    symbol: ClassVar[str] = "4"
    units: ClassVar[tuple[int, int]] = (2, -2)


@attrs.define
class TurnLeft(_Constant):
    """B5, turn on the left: (-2, 2)."""

    name: ClassVar[str] = "khepera_turn_left"
    symbol: ClassVar[str] = "5"
    units: ClassVar[tuple[int, int]] = (-2, 2)


#: B1..B5 in Table 1 order
BASIC_BEHAVIORS = (MoveForward, MoveRight, MoveLeft, TurnRight, TurnLeft)
