"""The critter's two behaviors: wander (task) and avoid (maintenance)."""

from collections.abc import Mapping
from typing import Any, ClassVar

import attrs
import numpy as np
from ethogram import Behavior, BehaviorKind, Command


def _example_observations(rng: np.random.Generator) -> list[Mapping[str, Any]]:
    """Free space, a wall on the left, a whisker touch, a bump."""
    free = {"ir": np.zeros(5, np.float32), "bump": 0, "whiskers": np.zeros(2, np.float32)}
    left = {**free, "ir": np.array([900, 400, 0, 0, 0], np.float32)}
    touch = {**free, "whiskers": np.array([0, 1], np.float32)}
    return [free, left, free, touch, {**free, "bump": 1}] + [free] * 10


@attrs.define
class CritterWander(Behavior):
    """Drive forward; every ``change_every`` seconds pick a new turn rate at random."""

    name: ClassVar[str] = "critter_wander"
    symbol: ClassVar[str] = "W"
    kind: ClassVar[BehaviorKind] = BehaviorKind.TASK

    #: forward speed, m/s
    speed: float = 0.2
    #: largest turn, as a difference of wheel speeds, m/s
    turn: float = 0.1
    #: seconds between new headings
    change_every: float = 3.0
    #: the robot's control period, seconds — handed in by the kernel, never set in a spec
    period: float = 0.1
    _left: int = attrs.field(init=False, default=0)
    _bias: float = attrs.field(init=False, default=0.0)
    _rng: np.random.Generator = attrs.field(init=False, factory=lambda: np.random.default_rng(0))

    def reset(self, rng: np.random.Generator) -> None:
        self._rng = rng
        self._left = 0

    def gain_control(self, observation: Mapping[str, Any]) -> None:
        self._left = 0  # back in control (after an avoidance): a fresh heading

    def command(self, observation: Mapping[str, Any]) -> Command:
        if self._left <= 0:
            self._bias = float(self._rng.uniform(-self.turn, self.turn))
            self._left = max(1, round(self.change_every / self.period))
        self._left -= 1
        return Command(self.speed - self._bias, self.speed + self._bias)

    @classmethod
    def example_observations(cls, rng):
        return _example_observations(rng)


@attrs.define
class CritterAvoid(Behavior):
    """Turn on the spot away from whatever the IR ring or a whisker (if fitted) feels."""

    name: ClassVar[str] = "critter_avoid"
    symbol: ClassVar[str] = "A"
    kind: ClassVar[BehaviorKind] = BehaviorKind.MAINTENANCE
    observes: ClassVar[tuple[str, ...]] = ("ir", "bump")

    #: IR reading (0..1023) above which the robot avoids
    threshold: float = 300.0
    #: turning wheel speed, m/s
    speed: float = 0.15
    #: observation key of the whiskers, if the robot has some ("": none)
    whiskers: str = "whiskers"

    def applicable(self, observation: Mapping[str, Any]) -> bool:
        touched = self.whiskers in observation and bool(np.any(observation[self.whiskers]))
        return bool(observation["bump"]) or touched or float(np.max(observation["ir"])) > self.threshold

    def command(self, observation: Mapping[str, Any]) -> Command:
        ir = observation["ir"]
        half = len(ir) // 2
        if float(np.sum(ir[:half])) >= float(np.sum(ir[-half:])):  # more on the left
            return Command(self.speed, -self.speed)  # turn right
        return Command(-self.speed, self.speed)

    @classmethod
    def example_observations(cls, rng):
        return _example_observations(rng)
