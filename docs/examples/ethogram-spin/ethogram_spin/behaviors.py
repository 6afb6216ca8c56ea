"""The Spin behavior: turn on the spot, in a direction drawn at each activation."""

from __future__ import annotations

from typing import ClassVar

import attrs
import numpy as np

from ethogram import Behavior, BehaviorKind, Command


@attrs.define
class Spin(Behavior):
    """Turn on the spot for ``duration`` seconds once a learner activates it.

    Args:
        speed: wheel speed in m/s (one wheel forward, the other backward).
        duration: seconds the behavior stays active once activated.
    """

    name: ClassVar[str] = "spin"
    symbol: ClassVar[str] = "P"
    kind: ClassVar[BehaviorKind] = BehaviorKind.ALTERNATIVE

    speed: float = attrs.field(default=0.1, validator=attrs.validators.gt(0))
    duration: float | None = 2.0
    _direction: float = attrs.field(init=False, default=1.0)

    def reset(self, rng: np.random.Generator) -> None:
        self._direction = 1.0 if rng.random() < 0.5 else -1.0

    def command(self, observation):
        return Command(-self._direction * self.speed, self._direction * self.speed)
