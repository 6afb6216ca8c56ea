"""P1's context 1, "go to the goal" (Fig. 6): a fixed steering rule over B1..B5's commands.

P1 trains A1, A1', A2, A2' and A0, but not "go to the goal": it is a context A0 can pick, with
the highest branching priority (§3.2), whose inner rule the paper does not give. Here it
steers by the goal bearing alpha with the commands of Table 1: straight on (B1) when the goal
is within ``tolerance`` of the heading, arc toward it (B3 / B2) when it is within a quarter
turn, turn on the spot (B5 / B4) when it is behind.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, ClassVar

import attrs
import numpy as np
from ethogram import Behavior, BehaviorKind, Command
from ethogram.params import quantity

__all__ = ["GoToGoal", "SPEED_UNIT"]

#: m/s per Khepera wheel unit: "-10 to 10, corresponding to a maximal speed of about 40 mm/s"
#: (P1 §3.1); the Khepera plugin uses the same value
SPEED_UNIT = 0.004


@attrs.define
class GoToGoal(Behavior):
    """Steer toward the goal with B1 / B2 / B3 / B4 / B5 (P1 Table 1) by the bearing alpha.

    Args:
        tolerance: radians either side of the heading where the robot goes straight on.
        speed_unit: m/s per Khepera wheel unit.
        key: observation key of alpha (radians, counter-clockwise positive).
    """

    name: ClassVar[str] = "go_to_goal"
    symbol: ClassVar[str] = "G"
    kind: ClassVar[BehaviorKind] = BehaviorKind.BASIC

    tolerance: float = math.pi / 8
    speed_unit: float = quantity(SPEED_UNIT, "m/s")
    key: str = "alpha"
    _commands: tuple[Command, ...] = attrs.field(init=False)

    def __attrs_post_init__(self) -> None:
        if not 0 < self.tolerance < math.pi / 2:
            raise ValueError(f"tolerance: must be in (0, pi/2) radians, got {self.tolerance}")
        if not self.speed_unit > 0:
            raise ValueError(f"speed_unit: must be positive, got {self.speed_unit}")
        u = self.speed_unit
        # B1 forward, B3 move left, B2 move right, B5 turn left, B4 turn right (P1 Table 1)
        self._commands = (Command(3 * u, 3 * u), Command(0.0, 2 * u), Command(2 * u, 0.0),
                          Command(-2 * u, 2 * u), Command(2 * u, -2 * u))

    def command(self, observation: Mapping[str, Any]) -> Command:
        alpha = float(observation[self.key])
        if abs(alpha) <= self.tolerance:
            return self._commands[0]
        if abs(alpha) <= math.pi / 2:
            return self._commands[1] if alpha > 0 else self._commands[2]
        return self._commands[3] if alpha > 0 else self._commands[4]

    @classmethod
    def example_observations(cls, rng: np.random.Generator) -> list[Mapping[str, Any]]:
        return [{"alpha": float(a)} for a in rng.uniform(-math.pi, math.pi, 12)]
